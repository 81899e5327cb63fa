//! `sillywalk detect`: the built-in BlazePose detector on a video or a
//! folder of frames; per frame the 33 landmarks, the world landmarks and
//! the 15 joints, in MediaPipe's layout (which `--keypoints` reads).

use super::inputs::FrameArgs;
use super::{Printer, Summary};
use sillywalk::detect::blazepose::{BlazePose, RgbFrame};
use sillywalk::detect::file;
use sillywalk::detect::video::{Found, VideoMode};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: FrameArgs,
    /// The landmark file to write (JSON)
    #[arg(long)]
    pub out: PathBuf,
    /// The detection model (default: assets/models/pose_detection.tflite)
    #[arg(long)]
    pub detector: Option<PathBuf>,
    /// The landmark model (default: assets/models/pose_landmark_full.tflite)
    #[arg(long)]
    pub landmarker: Option<PathBuf>,
    /// Where the models run: the CPU path, or the GPU kernels (on a software adapter such as lavapipe far slower than the CPU path)
    #[arg(long, value_enum, default_value_t = super::BackendArg::Cpu)]
    pub backend: super::BackendArg,
    /// The subject: the person detected nearest this pixel "X,Y" in the first frame (default: the best scored), then in each frame the one nearest the subject's last place (looked for in smaller squares about it too; nobody rather than someone far from it)
    #[arg(long)]
    pub person_at: Option<String>,
    /// How frames after the first are found: `video`, MediaPipe's video mode (the region the last frame's landmarks give, the detector only where the person is lost); `image`, MediaPipe's static-image mode (every frame detected afresh)
    #[arg(long, value_enum, default_value_t = Mode::Video)]
    pub mode: Mode,
    /// Video mode: the frame rate its region filter assumes (default: the video's, after --every; 30 for a folder of frames)
    #[arg(long)]
    pub fps: Option<f64>,
    /// Keep every frame's left and right as detected (else the sequence's motion decides which way round each frame is labelled)
    #[arg(long)]
    pub no_side_fix: bool,
    /// Then compare with another landmark file of MediaPipe's layout (e.g. MediaPipe's own output): the 33 landmarks' and the world landmarks' distance
    #[arg(long)]
    pub against_landmarks: Option<PathBuf>,
    /// Then compare the arms' and legs' joints with a keypoint file (e.g. OpenPose's), where both are at least 0.5 sure
    #[arg(long)]
    pub against_keypoints: Option<PathBuf>,
}

/// How the frames after the first are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// MediaPipe's video mode: each frame's region from the last frame's landmarks
    Video,
    /// MediaPipe's static-image mode: every frame detected afresh
    Image,
}

/// How `detect` runs, beyond the frames it reads.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// The detection and landmark models (default: the bundled ones).
    pub models: (Option<PathBuf>, Option<PathBuf>),
    /// Whether left and right are made consistent over the sequence.
    pub side_fix: bool,
    /// Where the subject is in the first frame.
    pub person_at: Option<[f32; 2]>,
    /// Where the whole frame gives no pose near the subject's place, whether
    /// smaller squares about it are searched too ([`BlazePose::pose_about`];
    /// `detect --person-at`; the depth hints' detection keeps the whole
    /// frame's, which their weight was measured with).
    pub look_closer: bool,
    /// The GPU kernels rather than the CPU path.
    pub gpu: bool,
    /// Static-image mode rather than video mode.
    pub image_mode: bool,
    /// The frame rate video mode's filter assumes.
    pub fps: Option<f64>,
}

/// A sequence's detections, not yet written.
pub struct Detections {
    /// The landmark file's JSON ([`file::to_json`]).
    pub json: serde_json::Value,
    /// The summary line, but its output.
    pub summary: Summary,
}

impl Detections {
    /// Writes the landmark file (atomically); the summary line with it.
    pub fn write(self, out: &Path) -> anyhow::Result<Summary> {
        file::write_json(out, &self.json)?;
        Ok(self.summary.path("out", out))
    }
}

/// Detects the person in every frame `input` selects and writes `out`; the summary line.
pub fn detect(input: &FrameArgs, o: &Options, out: &Path, p: &Printer) -> anyhow::Result<Summary> {
    find(input, o, p)?.write(out)
}

/// Detects the person in every frame `input` selects.
pub fn find(input: &FrameArgs, o: &Options, p: &Printer) -> anyhow::Result<Detections> {
    let (dd, dl) = sillywalk::assets::blazepose_models();
    let mut bp = BlazePose::load(o.models.0.as_deref().unwrap_or(&dd), o.models.1.as_deref().unwrap_or(&dl))?;
    if o.gpu {
        match sillywalk::gpu::GpuContext::new() {
            Ok(ctx) => bp.use_gpu(std::sync::Arc::new(ctx))?,
            Err(e) => p.warn(format!("detect: no GPU ({e}); using the CPU path")),
        }
    }
    let source = input.source()?;
    let (w, h) = source.size();
    let fps = match o.fps {
        Some(f) if !(f.is_finite() && f > 0.0) => anyhow::bail!("--fps {f}: must be a positive frame rate"),
        Some(f) => f,
        None => source.fps().map_or(30.0, f64::from),
    };
    let pb = p.progress(source.len() as u64, "detect");
    let t0 = std::time::Instant::now();
    let mut frames = Vec::with_capacity(source.len());
    // The subject: where it was last seen (at first, where the user says).
    let mut last = o.person_at;
    // Seconds since the subject was last found, `None` before it first was
    // (image mode; video mode keeps its own).
    let mut lost_for: Option<f32> = None;
    let mut video = VideoMode::new();
    video.look_closer = o.look_closer;
    let (mut detected, mut tracked) = (0usize, 0usize);
    for (k, data) in source.rgb_frames()?.enumerate() {
        let frame = RgbFrame { width: w as usize, height: h as usize, data: data? };
        let found = if o.image_mode {
            if let Some(s) = &mut lost_for {
                *s += (1.0 / fps) as f32;
            }
            bp.pose_looking(&frame, last, o.look_closer, lost_for).map(|l| {
                let how = if l.is_some() { Found::Detected } else { Found::Missing };
                (l, how)
            })
        } else {
            video.next(&bp, &frame, 1.0 / fps, last)
        };
        let (pose, how) = found.map_err(|e| anyhow::anyhow!("{}: {e}", source.origin(k).display()))?;
        match how {
            Found::Detected => detected += 1,
            Found::Tracked => tracked += 1,
            Found::Missing => {}
        }
        if let Some(l) = &pose {
            lost_for = Some(0.0);
            last = Some(sillywalk::detect::blazepose::hips_centre(l));
        }
        frames.push((source.indices()[k], pose));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let relabelled = if o.side_fix { sillywalk::detect::sides::make_consistent(&mut frames) } else { Vec::new() };
    let secs = t0.elapsed().as_secs_f64();
    let found = frames.iter().filter(|(_, l)| l.is_some()).count();
    let what = match (&input.video, &input.frames) {
        (Some(v), _) => v.display().to_string(),
        (None, Some(d)) => d.display().to_string(),
        _ => String::new(),
    };
    let desc = format!(
        "sillywalk detect {} (BlazePose full: MediaPipe's pose_detection and pose_landmark_full models, {}), {what}",
        env!("CARGO_PKG_VERSION"),
        if o.image_mode { "static-image mode".to_string() } else { format!("video mode at {fps:.2} frames/s") }
    );
    let summary = Summary::new("detect")
        .val("backend", if bp.adapter().is_some() { "gpu" } else { "cpu" })
        .val("frames", frames.len())
        .val("found", found)
        .val("missing", frames.len() - found)
        .val("mode", if o.image_mode { "image" } else { "video" })
        .val("detected_frames", detected)
        .val("tracked_frames", tracked)
        .val("sides_swapped", relabelled.len())
        .num("frames_per_s", frames.len() as f64 / secs.max(1e-9), 2);
    Ok(Detections { json: file::to_json(&desc, &frames, &relabelled), summary })
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    if a.out.is_dir() {
        anyhow::bail!("{}: is a folder; --out names the landmark file to write", a.out.display());
    }
    let person_at = a.person_at.as_deref().map(super::inputs::parse_person_at).transpose()?.map(|v| [v.x, v.y]);
    let options = Options {
        models: (a.detector.clone(), a.landmarker.clone()),
        side_fix: !a.no_side_fix,
        person_at,
        look_closer: person_at.is_some(),
        gpu: a.backend == super::BackendArg::Gpu,
        image_mode: a.mode == Mode::Image,
        fps: a.fps,
    };
    let mut s = detect(&a.input, &options, &a.out, p)?;
    if let Some(f) = &a.against_landmarks {
        let c = sillywalk::detect::compare::landmarks(&a.out, f)?;
        s = s
            .val("against_frames", c.frames)
            .val("against_disagree", c.disagree)
            .num("against_median_px", c.median_px, 2)
            .num("against_p90_px", c.p90_px, 2)
            .num("against_world_median_mm", c.world_median_mm, 1)
            .num("against_world_p90_mm", c.world_p90_mm, 1);
    }
    if let Some(k) = &a.against_keypoints {
        use sillywalk::formats::keypoints::{read, PersonChoice};
        let ours = read(&a.out, None, PersonChoice::Auto)?;
        let reference = read(k, None, PersonChoice::Auto)?;
        let (median, n) = sillywalk::detect::compare::limb_joints(&ours, &reference)
            .ok_or_else(|| anyhow::anyhow!("{}: no joint seen surely by both in any frame", k.display()))?;
        s = s.val("keypoints_joints", n).num("keypoints_median_px", median, 1);
    }
    Ok(s)
}
