//! `sillywalk demo`: render the bundled walk, track it from its first frame's 2D joints, measure the track;
//! then track the bundled real video from its keypoints, and again from the bare video (the built-in
//! detector), and measure both against the triangulation.

use super::{track, Printer, PriorArg, Summary};
use sillywalk::lab::demo::{render_demo_sequence, DEMO_FRAMES};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Output folder
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
    /// Particles of the tracker
    #[arg(long, default_value_t = 2000)]
    pub particles: usize,
    /// Use the CPU path only
    #[arg(long)]
    pub cpu: bool,
    /// Motion prior
    #[arg(long, value_enum, default_value_t = PriorArg::Walking)]
    pub prior: PriorArg,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Motion prior of the real video (a man balancing, not walking)
    #[arg(long, value_enum, default_value_t = PriorArg::Smooth)]
    pub real_prior: PriorArg,
    /// Leave out the real video
    #[arg(long)]
    pub no_real: bool,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    p.note("demo: renders 60 frames of the bundled DeepMimic walk (three-quarter view, a cluttered real");
    p.note("      background, sensor noise), tracks it from the first frame's 2D joints with the particle");
    p.note("      filter (learned motion prior, learned likelihood), and measures the track against the truth.");
    let t = Instant::now();
    let pb = p.progress(DEMO_FRAMES as u64, "synth");
    let seq = render_demo_sequence(&a.out, DEMO_FRAMES, a.seed, &mut |k, _| pb.set_position(k as u64))?;
    pb.finish_and_clear();
    p.note(format!(
        "      rendered {} frames with truth into {} in {:.2} s",
        seq.truth.frames.len(),
        a.out.display(),
        t.elapsed().as_secs_f64()
    ));
    let targs = track::Args::from_keypoints(&seq, a.particles, a.cpu, a.prior, a.seed, a.out.join("track"));
    let tracked = track::run(&targs, p)?;
    p.note(format!("      {}", tracked.summary.finish()?));
    let r = sillywalk::eval::evaluate(&seq.truth, &sillywalk::formats::poses::read(&targs.out.join("poses.json"))?)?;
    let plot = targs.out.join("error.svg");
    sillywalk::eval::write_plot(&plot, &r)?;
    p.note(format!("      overlays in {}, error plot {}", targs.out.join("overlay").display(), plot.display()));
    let mut s = Summary::new("demo")
        .val("frames", tracked.frames)
        .val("particles", a.particles)
        .val("prior", a.prior.name())
        .val("backend", &tracked.backend)
        .num("rel_mpjpe_mm", r.rel_mpjpe_mm, 1)
        .num("pa_mpjpe_mm", r.pa_mpjpe_mm, 1)
        .num("mpjpe_mm", r.mpjpe_mm, 1)
        .num("err2d_px", r.err2d_px, 1)
        .num("pck150", r.pck150, 3)
        .num("frames_per_s", tracked.frames_per_s, 2)
        .num("mean_ess", tracked.mean_ess, 1)
        .num("mean_temperature", tracked.mean_temperature, 3);
    if !a.no_real {
        let real = run_real(a, p)?;
        s = s
            .val("real_frames", real.frames)
            .num("real_pa_mpjpe_mm", real.pa_mpjpe_mm, 1)
            .num("real_flat_pa_mpjpe_mm", real.flat_pa_mpjpe_mm, 1)
            .num("real_rel_mpjpe_mm", real.rel_mpjpe_mm, 1)
            .num("real_err2d_px", real.err2d_px, 1)
            .num("real_detected_pa_mpjpe_mm", real.detected_pa_mpjpe_mm, 1);
    }
    Ok(s.path("out", &a.out))
}

struct RealFigures {
    frames: usize,
    pa_mpjpe_mm: f32,
    flat_pa_mpjpe_mm: f32,
    rel_mpjpe_mm: f32,
    err2d_px: f32,
    /// The same video tracked with no keypoints given (the built-in detector's).
    detected_pa_mpjpe_mm: f32,
}

/// The bundled real video (Pose2Sim camera 1, every second frame at half
/// size) tracked from its OpenPose keypoints in its calibration, scored
/// against the triangulation of all four cameras, beside a flat skeleton;
/// then tracked again from the bare video (the built-in detector's keypoints).
fn run_real(a: &Args, p: &Printer) -> anyhow::Result<RealFigures> {
    use sillywalk::assets::pose2sim;
    use sillywalk::formats::{calib::Calibration, keypoints};
    p.note("demo: the real video: the Pose2Sim demo's camera 1 (a man balancing, a bystander behind him), every");
    p.note("      second frame at half size, tracked from its OpenPose keypoints in its calibration, scored");
    p.note("      against the triangulation of all four cameras (PA-MPJPE), beside the keypoints with no depth.");
    let dir = a.out.join("real");
    std::fs::create_dir_all(&dir).map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", dir.display()))?;
    let calib = Calibration::read(&pose2sim("calibration/Calib.toml"), Some("cam_01"))?;
    let markers = sillywalk::mocap::trc::read(&pose2sim("Balancing_for_IK.trc"))?;
    let info = sillywalk::video::probe(&pose2sim("videos/cam01.mp4"))?;
    let half = |d: u32| ((d as f32 * 0.5).round() as u32).max(1);
    let imported =
        sillywalk::mocap::import::pose2sim_truth(&markers, &calib, half(info.width), half(info.height), 0.5)?;
    sillywalk::formats::truth::write(&dir.join("truth.json"), &imported.truth)?;
    let targs = track::Args::real_demo(a.particles, a.cpu, a.real_prior, a.seed, dir.join("track"));
    let tracked = track::run(&targs, p)?;
    p.note(format!("      {}", tracked.summary.finish()?));
    let poses = sillywalk::formats::poses::read(&targs.out.join("poses.json"))?;
    let r = sillywalk::eval::evaluate(&imported.truth, &poses)?;
    sillywalk::eval::write_plot(&targs.out.join("error.svg"), &r)?;
    let mut kp = keypoints::read(&pose2sim("pose/cam01"), None, keypoints::PersonChoice::Auto)?;
    kp.to_frame_pixels(Some(&calib), 0.5);
    let indices: Vec<usize> = poses.frames.iter().map(|f| f.index).collect();
    let flat = sillywalk::lab::baselines::flat_skeleton(&imported.truth, &kp, &indices)
        .ok_or_else(|| anyhow::anyhow!("no frame of the real video has all 15 keypoints"))?;
    p.note(format!("      overlays in {}", targs.out.join("overlay").display()));
    // The bare video: the same track with the built-in detector's keypoints.
    p.note("demo: the same video again with no keypoints given: sillywalk's own detector (BlazePose) finds them.");
    let mut dargs = track::Args::real_demo(a.particles, a.cpu, a.real_prior, a.seed, dir.join("track-detected"));
    dargs.keypoints = super::inputs::KeypointArgs::default();
    let detected = track::run(&dargs, p)?;
    p.note(format!("      {}", detected.summary.finish()?));
    let dposes = sillywalk::formats::poses::read(&dargs.out.join("poses.json"))?;
    let dr = sillywalk::eval::evaluate(&imported.truth, &dposes)?;
    Ok(RealFigures {
        frames: r.frames,
        pa_mpjpe_mm: r.pa_mpjpe_mm,
        flat_pa_mpjpe_mm: flat.pa_mpjpe_mm,
        rel_mpjpe_mm: r.rel_mpjpe_mm,
        err2d_px: r.err2d_px,
        detected_pa_mpjpe_mm: dr.pa_mpjpe_mm,
    })
}
