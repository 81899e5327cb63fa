//! `sillywalk walk`: sample a (silly) walk from the learned walking model into BVH.

use super::{check_count, check_range, Printer, Summary};
use rand::SeedableRng;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Scale of the walk's basis coefficients: 0 the mean walker, 1 a typical one, large values sillier
    #[arg(long, default_value_t = 1.0)]
    epsilon: f32,
    #[arg(long, default_value_t = 120)]
    frames: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Motion-prior file (default: assets/models/motion_priors.json)
    #[arg(long)]
    model: Option<PathBuf>,
    /// Output BVH file
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: &Args, _p: &Printer) -> anyhow::Result<Summary> {
    check_range("epsilon", a.epsilon, 0.0..=100.0)?;
    check_count("frames", a.frames, 1..=1_000_000)?;
    let path = a.model.clone().unwrap_or_else(sillywalk::assets::motion_priors);
    let models = sillywalk::prior::MotionModels::read(&path)?;
    let w =
        models.walking.as_ref().ok_or_else(|| anyhow::anyhow!("{}: the file has no walking model", path.display()))?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(a.seed);
    let poses = w.generate(a.epsilon, a.frames, &mut rng);
    sillywalk::mocap::bvh::write(&a.out, &w.shape, &poses, w.fps)?;
    let (first, last) = (poses[0], poses[poses.len() - 1]);
    let travel = glam::Vec2::new(last[0] - first[0], last[2] - first[2]).length();
    Ok(Summary::new("walk")
        .val("epsilon", a.epsilon)
        .val("frames", a.frames)
        .val("seed", a.seed)
        .val("fps", w.fps)
        .num("travel_m", travel, 2)
        .path("out", &a.out))
}
