//! `sillywalk baseline`: what a track of real footage must beat, measured on the same frames.

use super::inputs::{CameraArgs, KeypointArgs};
use super::{check_count, Printer, Summary};
use sillywalk::formats::truth;
use sillywalk::lab::baselines;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The truth (e.g. `sillywalk import pose2sim`'s)
    #[arg(long)]
    truth: PathBuf,
    /// The keypoints the flat skeleton is made of
    #[command(flatten)]
    keypoints: KeypointArgs,
    #[command(flatten)]
    camera: CameraArgs,
    /// MediaPipe's output with its 3D world landmarks
    #[arg(long)]
    mediapipe: Option<PathBuf>,
    /// Every K-th frame of the truth from its first
    #[arg(long, default_value_t = 1)]
    every: usize,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    check_count("every", a.every, 1..=10_000)?;
    let t = truth::read(&a.truth)?;
    let first = t.frames[0].index;
    let indices: Vec<usize> = t.frames.iter().map(|f| f.index).filter(|i| (i - first) % a.every == 0).collect();
    let calib = a.camera.calibration()?;
    let mut s = Summary::new("baseline").val("frames", indices.len());
    // Not checked against the truth's frames: the flat skeleton is aligned
    // in scale, so a truth imported at another scale serves as well.
    if let Some(kp) = a.keypoints.read(calib.as_ref(), 1.0, None, p)? {
        let f = baselines::flat_skeleton(&t, &kp, &indices)
            .ok_or_else(|| anyhow::anyhow!("no frame with all 15 keypoints among the truth's"))?;
        s = s.val("flat_frames", f.frames).num("flat_pa_mpjpe_mm", f.pa_mpjpe_mm, 1);
    }
    if let (Some(m), Some(k)) = (&a.mediapipe, &a.keypoints.keypoints) {
        // MediaPipe's 2D against the keypoints, as `detect --against-keypoints` compares (both as read, in the files' pixels).
        use sillywalk::formats::keypoints::{read, PersonChoice};
        let (ours, reference) = (read(m, None, PersonChoice::Auto)?, read(k, None, PersonChoice::Auto)?);
        if let Some((median, n)) = sillywalk::detect::compare::limb_joints(&ours, &reference) {
            s = s.val("mediapipe_keypoints_joints", n).num("mediapipe_keypoints_median_px", median, 1);
        }
    }
    if let Some(m) = &a.mediapipe {
        let r = baselines::mediapipe_world(&t, m, &indices)?
            .ok_or_else(|| anyhow::anyhow!("{}: no frame in common with the truth", m.display()))?;
        s = s.val("mediapipe_frames", r.frames).num("mediapipe_pa_mpjpe_mm", r.pa_mpjpe_mm, 1);
    }
    Ok(s)
}
