//! `sillywalk track`: track a folder of frames or a video from its first frame's keypoints (or a truth's pose).

use super::inputs::{CameraArgs, FrameArgs, KeypointArgs};
use super::{check_count, check_range, cue_names, cue_set, BackendArg, CueArg, Printer, PriorArg, Summary};
use sillywalk::detect::file::WorldJoints;
use sillywalk::filter::sequence::{
    depth_sign_flips, prepare, track_sequence, write_outputs, CameraSource, Start, TrackSpec,
};
use sillywalk::filter::FilterOptions;
use sillywalk::gpu::{likelihood::GpuLikelihood, GpuContext};
use sillywalk::likelihood::{CpuLikelihood, Likelihood};
use std::path::PathBuf;

#[derive(clap::Args, Clone)]
pub struct Args {
    #[command(flatten)]
    pub input: FrameArgs,
    /// The subject's keypoints: the sequence is fitted to them in the camera to start from and to propose particles from
    #[command(flatten)]
    pub keypoints: KeypointArgs,
    /// Start from the truth's pose at the first frame instead (for measuring); its cameras and body are used.
    /// With neither --keypoints nor --truth, the built-in detector finds the keypoints (`sillywalk detect`, written to OUT/detections.json)
    #[arg(long, conflicts_with = "keypoints")]
    pub truth: Option<PathBuf>,
    #[command(flatten)]
    pub camera_args: CameraArgs,
    /// A truth.json whose cameras and frame rate to use with --keypoints (a rendered sequence's)
    #[arg(long, conflicts_with_all = ["calib", "fov_deg"])]
    pub camera: Option<PathBuf>,
    #[arg(long, default_value_t = 2000)]
    pub particles: usize,
    /// Motion prior
    #[arg(long, value_enum, default_value_t = PriorArg::Smooth)]
    pub prior: PriorArg,
    /// Motion-prior file (default: assets/models/motion_priors.json)
    #[arg(long)]
    pub prior_model: Option<PathBuf>,
    /// With --keypoints: the body parts' configurations the fit weighs its hypotheses by (default: assets/models/pose_parts.json)
    #[arg(long, conflicts_with = "no_pose_parts")]
    pub pose_parts: Option<PathBuf>,
    /// With --keypoints: weigh the fit's hypotheses by their keypoints and motion alone
    #[arg(long)]
    pub no_pose_parts: bool,
    /// With --keypoints: no ground under the feet (else, where the camera's place in the world shows one, the fit stands the lower ankle on the ground the sequence's feet give)
    #[arg(long)]
    pub no_ground: bool,
    /// With --keypoints: a landmark file of MediaPipe's layout (`sillywalk detect`'s, MediaPipe's own) whose 3D world landmarks each limb's depth signs are weighed by (default: the keypoint file's own where it has them, else the built-in detector's on the frames, written to OUT/depth-hints.json)
    #[arg(long, conflicts_with = "no_depth_hints")]
    pub depth_hints: Option<PathBuf>,
    /// With --keypoints: no depth hints (the limbs' depth signs from the keypoints, the body parts' prior and the motion alone)
    #[arg(long)]
    pub no_depth_hints: bool,
    /// How surely the depth hints are taken: the nats between a segment's two depth signs where it and its hint lie wholly in depth
    #[arg(long, default_value_t = sillywalk::lift::DEPTH_HINT_NATS)]
    pub depth_hint_nats: f32,
    /// Annealing layers per frame
    #[arg(long, default_value_t = 1)]
    pub layers: usize,
    /// Annealing layers of the first frame (a search from the initial cloud)
    #[arg(long, default_value_t = 1)]
    pub first_layers: usize,
    /// On frames the image alone steers (no keypoints): each particle's root place spread further by this × the predicted cloud's spread in it (at most 5 cm a frame at 30 frames/s), before the frame is weighed (default: 0.5 with the walking prior, 0 with the others)
    #[arg(long)]
    pub place_spread: Option<f32>,
    /// Where the likelihood runs
    #[arg(long, value_enum, default_value_t = BackendArg::Gpu)]
    pub backend: BackendArg,
    /// Track with the prior alone (the control: how much does the image matter?)
    #[arg(long)]
    pub no_likelihood: bool,
    /// The likelihood's cues: edge, ridge, motion, keypoints (the --keypoints of every frame), all, or auto (the keypoints, and the image cues on frames without keypoints enough; the default with --keypoints, else edge,ridge,motion)
    #[arg(long, value_enum, value_delimiter = ',')]
    pub cues: Option<Vec<CueArg>>,
    /// The keypoint term's error scale at the frames' resolution, pixels (default: the model's)
    #[arg(long)]
    pub keypoint_sigma_px: Option<f32>,
    /// The keypoint term's weight against the image cues (default: the model's)
    #[arg(long)]
    pub keypoint_weight: Option<f32>,
    /// With --keypoints: the fraction of the particles proposed each frame from its keypoint-fitted hypotheses (0: the motion prior alone)
    #[arg(long, default_value_t = 0.3)]
    pub proposals: f32,
    /// Likelihood model (default: the bundled one)
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Stature of the generic body with --init, metres
    #[arg(long, default_value_t = 1.75)]
    pub stature: f32,
    /// With --keypoints: the generic body of --stature instead of the subject's own (measured from the keypoints and the ground where the camera's place in the world is known or placed from the keypoints)
    #[arg(long)]
    pub generic_body: bool,
    /// Frame rate of the frames (default: the truth's, else 30)
    #[arg(long)]
    pub fps: Option<f32>,
    /// The prior's noise × this
    #[arg(long, default_value_t = 1.0)]
    pub prior_spread: f32,
    /// Extra diffusion at the start: the spread × (1 + B·e^(−t/T)) at frame t (T: --start-frames)
    #[arg(long, default_value_t = 0.0)]
    pub start_boost: f32,
    #[arg(long, default_value_t = 10.0)]
    pub start_frames: f32,
    /// Temper the likelihood so that at least this fraction of the particles stays effective (0: plain Condensation)
    #[arg(long, default_value_t = 0.2)]
    pub min_ess_fraction: f32,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// What `track` measured, for the demo.
pub struct Tracked {
    pub frames: usize,
    pub backend: String,
    pub frames_per_s: f64,
    /// The effective sample size before tempering, mean over frames.
    pub mean_ess: f32,
    /// The tempering's temperature β (1: none), mean over frames.
    pub mean_temperature: f32,
    pub summary: Summary,
}

impl Args {
    /// The demo's track: from the sequence's first-frame keypoints, in its cameras.
    /// The demo's rendered walk, from its first frame's 2D joints in its cameras.
    pub fn from_keypoints(
        seq: &sillywalk::lab::demo::DemoSequence,
        particles: usize,
        cpu: bool,
        prior: PriorArg,
        seed: u64,
        out: PathBuf,
    ) -> Args {
        let mut a = Args::defaults(particles, cpu, prior, seed, out);
        a.input = FrameArgs { frames: Some(seq.frames.clone()), every: 1, scale: 1.0, ..Default::default() };
        a.keypoints = KeypointArgs { keypoints: Some(seq.keypoints.clone()), ..Default::default() };
        a.camera = Some(seq.truth_path.clone());
        a
    }

    /// Every option at its default.
    fn defaults(particles: usize, cpu: bool, prior: PriorArg, seed: u64, out: PathBuf) -> Args {
        Args {
            input: FrameArgs::default(),
            keypoints: KeypointArgs::default(),
            truth: None,
            camera_args: CameraArgs::default(),
            camera: None,
            particles,
            prior,
            prior_model: None,
            pose_parts: None,
            no_pose_parts: false,
            layers: 1,
            first_layers: 1,
            place_spread: None,
            backend: if cpu { BackendArg::Cpu } else { BackendArg::Gpu },
            no_likelihood: false,
            cues: Some(vec![CueArg::Edge, CueArg::Ridge, CueArg::Motion]),
            keypoint_sigma_px: None,
            keypoint_weight: None,
            proposals: 0.3,
            model: None,
            stature: 1.75,
            generic_body: false,
            no_ground: false,
            depth_hints: None,
            no_depth_hints: false,
            depth_hint_nats: sillywalk::lift::DEPTH_HINT_NATS,
            fps: None,
            prior_spread: 1.0,
            start_boost: 0.0,
            start_frames: 10.0,
            min_ess_fraction: 0.2,
            out,
            seed,
        }
    }

    /// The demo's real footage: the bundled camera 1 video, every second
    /// frame at half size, from its OpenPose keypoints in its calibration.
    pub fn real_demo(particles: usize, cpu: bool, prior: PriorArg, seed: u64, out: PathBuf) -> Args {
        let r = sillywalk::assets::pose2sim;
        let mut a = Args::defaults(particles, cpu, prior, seed, out);
        a.input = FrameArgs { video: Some(r("videos/cam01.mp4")), every: 2, scale: 0.5, ..Default::default() };
        a.keypoints = KeypointArgs { keypoints: Some(r("pose/cam01")), ..Default::default() };
        a.camera_args =
            CameraArgs { calib: Some(r("calibration/Calib.toml")), cam: Some("cam_01".into()), fov_deg: None };
        a.camera = None;
        a.cues = None; // the default: the keypoints, the image where they fail
        a
    }

    /// The depth hints a track from keypoints weighs its limbs by: the
    /// file given, or the keypoint file's own world landmarks, or the
    /// built-in detector's on the frames (the person nearest the first
    /// frame's keypoints; its detections returned too, to be written with
    /// the track's outputs), or none.
    fn depth_hints_for(
        &self,
        frames: &sillywalk::video::FrameSource,
        keypoints: &sillywalk::formats::keypoints::Keypoints,
        p: &Printer,
    ) -> anyhow::Result<(Option<WorldJoints>, Option<super::detect::Detections>)> {
        use sillywalk::detect::file::{read_depth_hints, read_world_joints, world_joints_in};
        if self.no_depth_hints {
            return Ok((None, None));
        }
        if let Some(f) = &self.depth_hints {
            return Ok((Some(read_depth_hints(f)?), None));
        }
        if let Some(k) = self.keypoints.keypoints.as_ref().filter(|k| k.is_file()) {
            if let Ok(Some(h)) = read_world_joints(k) {
                return Ok((Some(h), None));
            }
        }
        // The built-in detector on the frames as recorded, the subject the
        // person nearest the first frame's keypoints (their hips' centre);
        // static-image mode, in which the hints' weight was measured.
        let k0 = keypoints.at(frames.indices()[0]);
        let (l, r) = (sillywalk::body::joint::L_HIP, sillywalk::body::joint::R_HIP);
        let near = (k0.confidence[l] > 0.0 && k0.confidence[r] > 0.0)
            .then(|| 0.5 * (k0.joints[l] + k0.joints[r]) / frames.scale())
            .map(|c| [c.x, c.y]);
        let input = FrameArgs { scale: 1.0, ..self.input.clone() };
        let options =
            super::detect::Options { side_fix: true, image_mode: true, person_at: near, ..Default::default() };
        // The hints as the file written will have them (rounded), so that
        // `--depth-hints OUT/depth-hints.json` tracks the same.
        let d = super::detect::find(&input, &options, p)?;
        let joints = world_joints_in(&d.json).map_err(|e| anyhow::anyhow!("the detector's depth hints: {e}"))?;
        Ok((joints, Some(d)))
    }

    /// The track's set-up, and the built-in detector's detections where it
    /// ran for the depth hints (written as `OUT/depth-hints.json` once the
    /// track has succeeded).
    fn spec(&self, p: &Printer) -> anyhow::Result<(TrackSpec, Option<super::detect::Detections>)> {
        self.keypoints.check_person_at()?;
        check_count("particles", self.particles, 1..=sillywalk::filter::MAX_PARTICLES)?;
        check_count("layers", self.layers, 1..=50)?;
        check_count("first-layers", self.first_layers, 1..=50)?;
        if let Some(x) = self.place_spread {
            check_range("place-spread", x, 0.0..=100.0)?;
        }
        check_range("min-ess-fraction", self.min_ess_fraction, 0.0..=0.99)?;
        check_range("proposals", self.proposals, 0.0..=1.0)?;
        check_range("stature", self.stature, 0.5..=3.0)?;
        check_range("prior-spread", self.prior_spread, 0.0..=100.0)?;
        check_range("start-boost", self.start_boost, 0.0..=1000.0)?;
        check_range("start-frames", self.start_frames, 0.001..=1e6)?;
        if let Some(f) = self.fps {
            check_range("fps", f, 1.0..=1000.0)?;
        }
        let frames = self.input.source()?;
        let calib = self.camera_args.calibration()?;
        let mut hint_detections = None;
        let start = match &self.truth {
            Some(t) => Start::Truth(t.clone()),
            None => {
                // The camera first: a set-up that does not fit fails before anything else is said.
                let camera = match &self.camera {
                    Some(t) => CameraSource::Truth(t.clone()),
                    None => {
                        let cam = self.camera_args.camera(
                            calib.as_ref(),
                            &frames.origin(0),
                            frames.size(),
                            frames.scale(),
                            p,
                        )?;
                        if calib.as_ref().is_some_and(|c| c.extrinsics.is_some()) {
                            CameraSource::Fixed(cam)
                        } else {
                            CameraSource::Unplaced(cam)
                        }
                    }
                };
                let keypoints = self
                    .keypoints
                    .read(calib.as_ref(), frames.scale(), Some((frames.size(), "the video's frames")), p)?
                    .ok_or_else(|| anyhow::anyhow!("give --keypoints PATH (2D joints) or --truth FILE"))?;
                check_range("depth-hint-nats", self.depth_hint_nats, 0.0..=100.0)?;
                let depth_hints;
                (depth_hints, hint_detections) = self.depth_hints_for(&frames, &keypoints, p)?;
                Start::Keypoints {
                    keypoints,
                    camera,
                    stature: self.stature,
                    own_body: !self.generic_body,
                    pose_parts: super::inputs::pose_parts_path(&self.pose_parts, self.no_pose_parts),
                    ground: !self.no_ground,
                    depth_hints,
                    depth_hint_nats: self.depth_hint_nats,
                }
            }
        };
        let spec = TrackSpec {
            frames,
            start,
            model: self.model.clone(),
            prior_model: self.prior_model.clone(),
            prior: self.prior.name().to_string(),
            fps: self.fps,
        };
        Ok((spec, hint_detections))
    }

    /// The filter's options for a track at `fps` frames/s.
    fn filter_options(&self, fps: f32) -> FilterOptions {
        FilterOptions {
            particles: self.particles,
            layers: self.layers,
            first_layers: self.first_layers,
            place_spread: self.place_spread.unwrap_or(sillywalk::filter::default_place_spread(self.prior.name())),
            place_spread_max_m: sillywalk::filter::place_spread_max_at(fps),
            seed: self.seed,
            prior_spread: self.prior_spread,
            start_boost: self.start_boost,
            start_frames: self.start_frames,
            min_ess_fraction: self.min_ess_fraction,
            proposal_fraction: self.proposals,
            ..Default::default()
        }
    }
}

/// Where the track's camera stands in the world, as the summary says it:
/// `given` (a calibration's extrinsics, a truth's cameras), `placed` from
/// the keypoints, or `unplaced` (at the origin, upright).
fn camera_place(prepared: &sillywalk::filter::sequence::Prepared) -> &'static str {
    match (prepared.unplaced, prepared.placement.is_some()) {
        (false, _) => "given",
        (true, true) => "placed",
        (true, false) => "unplaced",
    }
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Tracked> {
    if a.keypoints.keypoints.is_none() && a.truth.is_none() {
        // A bare video: the built-in detector first, on the frames as recorded.
        if a.out.is_file() {
            anyhow::bail!("{}: is a file; --out names the folder to write", a.out.display());
        }
        std::fs::create_dir_all(&a.out).map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", a.out.display()))?;
        let detections = a.out.join("detections.json");
        let input = FrameArgs { scale: 1.0, ..a.input.clone() };
        // Video mode (detect's default): with the landmarks' own depth hints
        // its tracks are the better on the mean of the bundled cameras and on
        // the worse of them, a wash (README, Detection).
        // With --person-at, the person nearest that pixel, looked for about
        // it too where the whole frame gives no pose near it (as `detect --person-at`).
        let person_at = a.keypoints.person_at.as_deref().map(super::inputs::parse_person_at).transpose()?;
        let person_at = person_at.map(|v| [v.x, v.y]);
        let options = super::detect::Options {
            side_fix: true,
            person_at,
            look_closer: person_at.is_some(),
            ..Default::default()
        };
        let s = super::detect::detect(&input, &options, &detections, p)?;
        p.note(format!("track: no --keypoints, so the built-in detector found them: {}", s.finish()?));
        let mut with = a.clone();
        with.keypoints.keypoints = Some(detections);
        return run(&with, p);
    }
    let (spec, hint_detections) = a.spec(p)?;
    let mut prepared = prepare(spec)?;
    if let Some(s) = a.keypoint_sigma_px {
        check_range("keypoint-sigma-px", s, 0.1..=1000.0)?;
        prepared.model.keypoints.sigma_px = s;
    }
    if let Some(w) = a.keypoint_weight {
        check_range("keypoint-weight", w, 0.0..=1000.0)?;
        prepared.model.keypoints.weight = w;
    }
    let (track_fps, prior_fps) = (prepared.setup.fps, prepared.prior_fps);
    if prepared.prior_relearned {
        p.note(format!("track: the bundled motion priors learned again from their capture at {track_fps:.1} frames/s"));
    }
    if (track_fps / prior_fps - 1.0).abs() > sillywalk::prior::PRIOR_RATE_TOLERANCE {
        p.warn(format!(
            "track: {track_fps:.1} frames/s, the motion priors were learned at {prior_fps:.1}: their per-frame dynamics are used as learned (try --every {})",
            ((track_fps / prior_fps).round() as usize).max(1)
        ));
    }
    let opts = a.filter_options(track_fps);
    let cue_args = a.cues.clone().unwrap_or_else(|| {
        if a.keypoints.keypoints.is_some() {
            vec![CueArg::Auto]
        } else {
            vec![CueArg::Edge, CueArg::Ridge, CueArg::Motion]
        }
    });
    let cues = cue_set(&cue_args);
    if cue_args.contains(&CueArg::Auto) {
        prepared.setup.image_cues = sillywalk::filter::sequence::ImageCues::WithoutKeypoints;
    }
    if cues.keypoints && a.truth.is_some() {
        p.warn("track: --cues keypoints with --truth: there are no keypoints to compare with");
    }
    let mut cpu = CpuLikelihood { model: prepared.model.clone(), cues };
    let mut gpu = None;
    if !a.no_likelihood && a.backend == BackendArg::Gpu {
        match GpuContext::new().and_then(|ctx| GpuLikelihood::new(ctx, prepared.model.clone(), cues)) {
            Ok(g) => gpu = Some(g),
            Err(e) => p.warn(format!("track: no GPU ({e}); using the CPU path")),
        }
    }
    let (backend, adapter) = match (&gpu, a.no_likelihood) {
        (_, true) => ("none".to_string(), "none".to_string()),
        (Some(g), _) => ("gpu".to_string(), g.backend()),
        (None, _) => ("cpu".to_string(), "none".to_string()),
    };
    let lk: Option<&mut dyn Likelihood> = match (a.no_likelihood, gpu.as_mut()) {
        (true, _) => None,
        (false, Some(g)) => Some(g),
        (false, None) => Some(&mut cpu),
    };
    let setup = &prepared.setup;
    if let Some(c) = &prepared.placement {
        p.note(format!("track: {}", c.describe()));
    } else if prepared.unplaced {
        p.note("track: the camera's place in the world is unknown and the keypoints could not place it: no ground, the generic body");
    }
    if prepared.own_body {
        let b = &setup.shape;
        p.note(format!(
            "track: the subject's own body: stature {:.2} m, torso {:.2}, head {:.2}, upper arm {:.2}, forearm {:.2}, thigh {:.2}, shin {:.2} m",
            b.stature(), b.torso, b.head, b.upper_arm[0], b.lower_arm[0], b.thigh[0], b.shin[0]
        ));
    }
    let pb = p.progress(setup.frames.len() as u64, "track");
    let r = track_sequence(setup, &opts, prepared.prior.as_ref(), lk, &mut |k, _| pb.set_position(k as u64))?;
    pb.finish_and_clear();
    let lost = r.estimates.iter().filter(|e| e.lost).count();
    let recovered = r.estimates.iter().filter(|e| e.recovered).count();
    let unjudged = r.estimates.iter().filter(|e| !e.judged).count();
    if lost > 0 {
        p.warn(format!(
            "track: the estimate left the person in {lost} frames (its particles impossible, out of view, or off the keypoints); started again from the keypoints in {recovered} of them"
        ));
    }
    write_outputs(&a.out, setup, &r, &backend, a.particles)?;
    if let Some(d) = hint_detections {
        let s = d.write(&a.out.join("depth-hints.json"))?;
        p.note(format!("track: depth hints from the built-in detector: {}", s.finish()?));
    }
    let n = r.estimates.len() as f32;
    let mean_ess = r.estimates.iter().map(|e| e.ess).sum::<f32>() / n;
    let mean_temperature = r.estimates.iter().map(|e| e.temperature).sum::<f32>() / n;
    let frames_per_s = r.estimates.len() as f64 / r.seconds;
    let summary = Summary::new("track")
        .val("frames", r.estimates.len())
        .val("particles", a.particles)
        .val("layers", opts.layers)
        .num("place_spread", opts.place_spread, 2)
        .val("prior", prepared.prior.name())
        .val("backend", &backend)
        .val("cues", if a.no_likelihood { "none".to_string() } else { cue_names(&cue_args) })
        .val("adapter", &adapter)
        .val("camera", camera_place(&prepared))
        .val("camera_height_m", prepared.placement.map_or("none".to_string(), |c| format!("{:.2}", c.height_m)))
        .val("camera_tilt_deg", prepared.placement.map_or("none".to_string(), |c| format!("{:.1}", c.tilt_deg)))
        .val("body", if prepared.own_body { "own" } else { "generic" })
        .val("ground_m", sillywalk::lift::Ground::describe(prepared.setup.ground))
        .val(
            "depth_hint_frames",
            setup.depth_hints.as_ref().map_or(0, |h| h.frames.iter().filter(|f| f.is_some()).count()),
        )
        .num("depth_hints_agreeing", setup.depth_hints.as_ref().and_then(|h| h.agreeing()).unwrap_or(0.0), 2)
        .num("fps", setup.fps, 2)
        .num("prior_fps", prepared.prior_fps, 2)
        .num("frames_per_s", frames_per_s, 2)
        .num("mean_ess", mean_ess, 1)
        .num("mean_temperature", mean_temperature, 3)
        .val("lost_frames", lost)
        .val("recoveries", recovered)
        .val("unjudged_frames", unjudged)
        .val("sign_flips", depth_sign_flips(setup, &r))
        .val("image_frames", if cues.any_image() { r.image_frames } else { 0 })
        .path("out", &a.out);
    Ok(Tracked { frames: r.estimates.len(), backend, frames_per_s, mean_ess, mean_temperature, summary })
}
