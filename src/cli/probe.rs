//! `sillywalk probe`: score poses around the truth — does the likelihood prefer it, and where does it peak?

use super::inputs::{FrameArgs, KeypointArgs};
use super::{check_count, cue_names, cue_set, CueArg, Printer, Summary};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The frames (a synth output's frames/, or a video with an imported truth)
    #[command(flatten)]
    input: FrameArgs,
    /// The sequence's truth.json
    #[arg(long)]
    truth: PathBuf,
    /// Likelihood model (default: assets/models/likelihood.json)
    #[arg(long)]
    model: Option<PathBuf>,
    /// Image cues to use (any of edge, ridge, motion, comma-separated, or all)
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    cues: Vec<CueArg>,
    /// Frames to probe, spread over the sequence
    #[arg(long, default_value_t = 6)]
    probe_frames: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The subject's keypoints of the same frames: their term of the
    /// likelihood (`track`'s) scored beside the image cues (`--cues
    /// keypoints`: alone), each probed frame with its own keypoints
    #[command(flatten)]
    keypoints: KeypointArgs,
    /// Calibration the keypoints are undistorted through (as `track`'s)
    #[arg(long, requires = "keypoints")]
    calib: Option<PathBuf>,
    /// The camera's name in a calibration file of several
    #[arg(long, requires = "calib")]
    cam: Option<String>,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    check_count("probe-frames", a.probe_frames, 1..=10_000)?;
    if a.cues.contains(&CueArg::Auto) {
        anyhow::bail!("--cues auto: the probe scores the cues it is given (edge, ridge, motion, keypoints, all)");
    }
    if a.cues.contains(&CueArg::Keypoints) && a.keypoints.keypoints.is_none() {
        anyhow::bail!("--cues keypoints: give the keypoints to score (--keypoints PATH)");
    }
    let model = match &a.model {
        Some(m) => sillywalk::likelihood::LikelihoodModel::read(m)?,
        None => sillywalk::likelihood::LikelihoodModel::bundled()?,
    };
    let truth = sillywalk::formats::truth::read(&a.truth)?;
    let frames = a.input.source()?;
    let calib = match &a.calib {
        Some(c) => Some(sillywalk::formats::calib::Calibration::read(c, a.cam.as_deref())?),
        None => None,
    };
    let kp = a.keypoints.read(calib.as_ref(), frames.scale(), Some((frames.size(), "the probed frames")), p)?;
    // The keypoints' term beside whichever image cues are asked for (`--cues keypoints`: none).
    let cues = sillywalk::likelihood::CueSet { keypoints: kp.is_some(), ..cue_set(&a.cues) };
    let r = sillywalk::lab::probe::probe(&model, &frames, &truth, cues, kp.as_ref(), a.probe_frames, a.seed)?;
    for (name, m) in &r.per_dof {
        p.line(format!("peak |offset| {name}: {m:.0} deg"));
    }
    for j in &r.per_joint {
        p.line(format!(
            "one joint moved, {}: the truth wins {} of {} ({} move no joint a pixel)",
            j.name, j.wins, j.pairs, j.unseen
        ));
    }
    Ok(Summary::new("probe")
        .val("cues", cue_names(&a.cues))
        .val("keypoints", if kp.is_some() { "scored" } else { "none" })
        .val("pairs", r.pairs)
        .num("true_wins", r.true_wins, 3)
        .num("true_wins_all_at_once", r.true_wins_all_at_once, 3)
        .num("true_wins_per_joint", r.true_wins_per_joint, 3)
        .num("peak_offset_deg_median", r.peak_offset_deg_median, 1)
        .val("mirror_pairs", r.mirror_pairs)
        .num("true_wins_mirrors", r.true_wins_mirrors, 3)
        .num("evals_per_s", r.evals_per_s, 0))
}
