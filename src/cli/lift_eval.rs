//! `sillywalk lift-eval`: the lifting experiment's table.

use super::{Printer, Summary};
use sillywalk::lab::lift_experiment::{lift_table, TABLE_HEADER};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Motion files (default: the bundled CMU 01_01 and DeepMimic walk)
    #[arg(long, num_args = 1..)]
    motion: Vec<PathBuf>,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    let files: Vec<PathBuf> = if a.motion.is_empty() {
        vec![sillywalk::assets::mocap("cmu/01_01.amc"), sillywalk::assets::mocap("deepmimic/humanoid3d_walk.txt")]
    } else {
        a.motion.clone()
    };
    let t = lift_table(&files, a.seed)?;
    for l in TABLE_HEADER {
        p.line(l);
    }
    for r in &t.rows {
        p.line(r);
    }
    // Where the automatic signs go wrong: the segments wrong in over 10% of their frames.
    p.line("");
    p.line("| clip | adapt rounds | signs right | segments wrong in over 10% of their frames |");
    p.line("| --- | ---: | ---: | --- |");
    for n in &t.sign_notes {
        p.line(n);
    }
    Ok(Summary::new("lift_eval")
        .val("clips", files.len())
        .num("ortho_true_sign_rel_mpjpe_mm_max", t.worst_true_sign_mm, 2)
        .num("ortho_auto_sign_accuracy_min", t.worst_sign_accuracy, 3)
        .num("ortho_auto_unadapted_sign_accuracy_min", t.worst_unadapted_accuracy, 3))
}
