//! `sillywalk eval`: a track against the truth, or against another track.

use super::{Printer, Summary};
use sillywalk::formats::{poses, truth};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The sequence's truth.json
    #[arg(long, required_unless_present = "against")]
    truth: Option<PathBuf>,
    /// The track (poses.json)
    #[arg(long)]
    poses: PathBuf,
    /// Instead of the truth: another track of the same frames to compare with (e.g. the other backend's)
    #[arg(long, conflicts_with = "truth")]
    against: Option<PathBuf>,
    /// Plot the root-aligned and PA error per video frame into this SVG (labelled axes, a legend)
    #[arg(long, conflicts_with = "against")]
    plot: Option<PathBuf>,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    let track = poses::read(&a.poses)?;
    if let Some(other) = &a.against {
        let r = sillywalk::eval::compare(&track, &poses::read(other)?)?;
        return Ok(Summary::new("eval")
            .val("against", other.display())
            .val("frames", r.frames)
            .num("mean_mm", r.mean_mm, 1)
            .num("rel_mean_mm", r.rel_mean_mm, 1)
            .num("max_mm", r.max_mm, 1)
            .val("agree_frames", r.agree_frames));
    }
    let truth_path = a.truth.as_ref().ok_or_else(|| anyhow::anyhow!("give --truth FILE or --against FILE"))?;
    let t = truth::read(truth_path)?;
    let r = sillywalk::eval::evaluate(&t, &track)?;
    p.line("| joint | root-aligned mm | PA mm |");
    p.line("| --- | ---: | ---: |");
    for (j, name) in sillywalk::body::JOINT_NAMES.iter().enumerate() {
        p.line(format!("| {name} | {:.1} | {:.1} |", r.per_joint_rel_mm[j], r.per_joint_pa_mm[j]));
    }
    if let Some(p) = &a.plot {
        sillywalk::eval::write_plot(p, &r)?;
    }
    Ok(Summary::new("eval")
        .val("frames", r.frames)
        .num("mpjpe_mm", r.mpjpe_mm, 1)
        .num("rel_mpjpe_mm", r.rel_mpjpe_mm, 1)
        .num("pa_mpjpe_mm", r.pa_mpjpe_mm, 1)
        .num("err2d_px", r.err2d_px, 1)
        .num("pck150", r.pck150, 3)
        .val("off_person_frames", r.off_person_frames)
        .num("accel_mm", r.accel_mm, 1)
        .num("truth_accel_mm", r.truth_accel_mm, 1)
        .num("limb_cv_pct", r.limb_length_cv_pct, 2))
}
