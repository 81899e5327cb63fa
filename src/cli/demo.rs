//! `sillywalk demo`: render the bundled walk, track it from its first frame's 2D joints, measure the track.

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
    let plot = targs.out.join("error.png");
    sillywalk::eval::write_plot(&plot, &r.per_frame_rel_mm)?;
    p.note(format!("      overlays in {}, error plot {}", targs.out.join("overlay").display(), plot.display()));
    Ok(Summary::new("demo")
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
        .num("mean_temperature", tracked.mean_temperature, 3)
        .path("out", &a.out))
}
