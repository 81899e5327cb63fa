//! `sillywalk agreement`: the GPU backend against the CPU one on the demo's sequence.

use super::{check_count, check_range, Printer, PriorArg, Summary};
use sillywalk::lab::agreement::{agreement, AgreementOptions, TABLE_HEADER};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Output folder (each seed's sequence and tracks)
    #[arg(long, default_value = "agreement-out")]
    out: PathBuf,
    #[arg(long, default_value_t = 2000)]
    particles: usize,
    /// Filter seeds 1..=N, on the one rendering of the demo (its seed 1)
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// Frames of each sequence
    #[arg(long, default_value_t = 60)]
    frames: usize,
    #[arg(long, value_enum, default_value_t = PriorArg::Walking)]
    prior: PriorArg,
    /// The filter's tempering floor (as track's)
    #[arg(long, default_value_t = 0.2)]
    min_ess_fraction: f32,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    check_count("seeds", a.seeds as usize, 1..=1000)?;
    check_count("frames", a.frames, 2..=10_000)?;
    check_count("particles", a.particles, 1..=sillywalk::filter::MAX_PARTICLES)?;
    check_range("min-ess-fraction", a.min_ess_fraction, 0.0..=0.99)?;
    let opts = AgreementOptions {
        out: a.out.clone(),
        particles: a.particles,
        seeds: a.seeds,
        frames: a.frames,
        prior: a.prior.name().to_string(),
        min_ess_fraction: a.min_ess_fraction,
    };
    let pb = p.progress(0, "agreement");
    let r = agreement(&opts, &mut |done, total| {
        pb.set_length(total as u64);
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    for s in &r.seed_notes {
        p.note(s);
    }
    for l in TABLE_HEADER {
        p.line(l);
    }
    for row in &r.rows {
        p.line(row);
    }
    let [gpu_cpu, perturbed, perturbed_small, other_seed] = r.mean_mm;
    let [gpu_cpu_rel, perturbed_rel, perturbed_small_rel, other_seed_rel] = r.mean_rel_mm;
    Ok(Summary::new("agreement")
        .val("seeds", a.seeds)
        .val("frames", a.frames)
        .val("particles", a.particles)
        .val("prior", a.prior.name())
        .val("adapter", &r.adapter)
        .sci("likelihood_rel_rms", r.likelihood_rel_rms, 2)
        .sci("likelihood_rel_max", r.likelihood_rel_max, 2)
        .num("same_cloud_estimate_mm_max", r.same_cloud_estimate_mm_max, 3)
        .num("gpu_cpu_mm", gpu_cpu, 1)
        .num("cpu_perturbed_mm", perturbed, 1)
        .num("cpu_perturbed_small_mm", perturbed_small, 1)
        .num("cpu_other_seed_mm", other_seed, 1)
        .num("gpu_cpu_rel_mm", gpu_cpu_rel, 1)
        .num("cpu_perturbed_rel_mm", perturbed_rel, 1)
        .num("cpu_perturbed_small_rel_mm", perturbed_small_rel, 1)
        .num("cpu_other_seed_rel_mm", other_seed_rel, 1)
        .num("gpu_rel_mpjpe_mm", r.gpu_rel_mpjpe_mm, 1)
        .num("cpu_rel_mpjpe_mm", r.cpu_rel_mpjpe_mm, 1))
}
