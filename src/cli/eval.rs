//! `sillywalk eval`: a track against the truth, against another track, or against a detector's keypoints.

use super::inputs::KeypointArgs;
use super::{check_range, Printer, Summary};
use sillywalk::formats::{poses, truth};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The sequence's truth.json
    #[arg(long, required_unless_present_any = ["against", "keypoints"], conflicts_with = "keypoints")]
    truth: Option<PathBuf>,
    /// The track (poses.json)
    #[arg(long)]
    poses: PathBuf,
    /// Instead of the truth: another track of the same frames to compare with (e.g. the other backend's)
    #[arg(long, conflicts_with_all = ["truth", "keypoints"])]
    against: Option<PathBuf>,
    /// Instead of the truth: how far the track's joints lie in the image from these keypoints (a detector's, of the same frames)
    #[command(flatten)]
    kp: KeypointArgs,
    /// The scale the track read its frames at (`track --scale`), for the keypoints' pixels
    #[arg(long, default_value_t = 1.0, requires = "keypoints")]
    scale: f32,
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
    a.kp.check_person_at()?;
    if let Some(kp_path) = &a.kp.keypoints {
        check_range("scale", a.scale, 0.01..=4.0)?;
        let kp = a.kp.read(None, a.scale, None, p)?.expect("--keypoints given");
        let r = sillywalk::eval::against_keypoints(&track, &kp)?;
        p.line("| joint | mean 2D px |");
        p.line("| --- | ---: |");
        for (j, name) in sillywalk::body::JOINT_NAMES.iter().enumerate() {
            p.line(format!("| {name} | {:.1} |", r.per_joint_px[j]));
        }
        return Ok(Summary::new("eval")
            .path("keypoints", kp_path)
            .val("frames", r.frames)
            .num("err2d_px", r.err2d_px, 1)
            .num("first_third_px", r.first_third_px, 1)
            .num("last_third_px", r.last_third_px, 1)
            .num("worst_px", r.worst_px, 1)
            .val("worst_frame", r.worst_index));
    }
    let truth_path =
        a.truth.as_ref().ok_or_else(|| anyhow::anyhow!("give --truth FILE, --against FILE or --keypoints PATH"))?;
    let t = truth::read(truth_path)?;
    let r = sillywalk::eval::evaluate(&t, &track)?;
    p.line("| joint | root-aligned mm | PA mm | depth against its parent: wrong side |");
    p.line("| --- | ---: | ---: | ---: |");
    for (j, name) in sillywalk::body::JOINT_NAMES.iter().enumerate() {
        let w = r.per_joint_depth_sign_wrong[j].map_or("–".to_string(), |w| format!("{:.0}%", 100.0 * w));
        p.line(format!("| {name} | {:.1} | {:.1} | {w} |", r.per_joint_rel_mm[j], r.per_joint_pa_mm[j]));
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
        .num("limb_cv_pct", r.limb_length_cv_pct, 2)
        .opt_num("limb_depth_sign_wrong", r.limb_depth_sign_wrong.map(f64::from), 3))
}
