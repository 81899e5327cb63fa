//! `sillywalk detect`: the built-in BlazePose detector on a video or a
//! folder of frames; per frame the 33 landmarks, the world landmarks and
//! the 15 joints, in MediaPipe's layout (which `--keypoints` reads).

use super::inputs::FrameArgs;
use super::{Printer, Summary};
use sillywalk::detect::blazepose::{BlazePose, RgbFrame};
use sillywalk::detect::file;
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
    /// The subject: the person detected nearest this pixel "X,Y" in the first frame (default: the best scored), then in each frame the one nearest the subject's last place
    #[arg(long)]
    pub person_at: Option<String>,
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

/// Detects the person in every frame `input` selects and writes `out`; the summary line.
pub fn detect(
    input: &FrameArgs,
    models: (Option<&Path>, Option<&Path>),
    side_fix: bool,
    person_at: Option<[f32; 2]>,
    gpu: bool,
    out: &Path,
    p: &Printer,
) -> anyhow::Result<Summary> {
    let (dd, dl) = sillywalk::assets::blazepose_models();
    let mut bp = BlazePose::load(models.0.unwrap_or(&dd), models.1.unwrap_or(&dl))?;
    if gpu {
        match sillywalk::gpu::GpuContext::new() {
            Ok(ctx) => bp.use_gpu(std::sync::Arc::new(ctx))?,
            Err(e) => p.warn(format!("detect: no GPU ({e}); using the CPU path")),
        }
    }
    let source = input.source()?;
    let (w, h) = source.size();
    let pb = p.progress(source.len() as u64, "detect");
    let t0 = std::time::Instant::now();
    let mut frames = Vec::with_capacity(source.len());
    // The subject: where it was last seen (at first, where the user says).
    let mut last = person_at;
    for (k, data) in source.rgb_frames()?.enumerate() {
        let frame = RgbFrame { width: w as usize, height: h as usize, data: data? };
        let pose = bp.pose_near(&frame, last).map_err(|e| anyhow::anyhow!("{}: {e}", source.origin(k).display()))?;
        if let Some(l) = &pose {
            last = Some(sillywalk::detect::blazepose::hips_centre(l));
        }
        frames.push((source.indices()[k], pose));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let relabelled = if side_fix { sillywalk::detect::sides::make_consistent(&mut frames) } else { Vec::new() };
    let secs = t0.elapsed().as_secs_f64();
    let found = frames.iter().filter(|(_, l)| l.is_some()).count();
    let what = match (&input.video, &input.frames) {
        (Some(v), _) => v.display().to_string(),
        (None, Some(d)) => d.display().to_string(),
        _ => String::new(),
    };
    let desc = format!(
        "sillywalk detect {} (BlazePose full: MediaPipe's pose_detection and pose_landmark_full models, static-image mode), {what}",
        env!("CARGO_PKG_VERSION")
    );
    file::write(out, &desc, &frames, &relabelled)?;
    Ok(Summary::new("detect")
        .val("backend", if bp.adapter().is_some() { "gpu" } else { "cpu" })
        .val("frames", frames.len())
        .val("found", found)
        .val("missing", frames.len() - found)
        .val("sides_swapped", relabelled.len())
        .num("frames_per_s", frames.len() as f64 / secs.max(1e-9), 2)
        .path("out", out))
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    if a.out.is_dir() {
        anyhow::bail!("{}: is a folder; --out names the landmark file to write", a.out.display());
    }
    let person_at = a.person_at.as_deref().map(super::inputs::parse_person_at).transpose()?.map(|v| [v.x, v.y]);
    let mut s = detect(
        &a.input,
        (a.detector.as_deref(), a.landmarker.as_deref()),
        !a.no_side_fix,
        person_at,
        a.backend == super::BackendArg::Gpu,
        &a.out,
        p,
    )?;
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
