//! `sillywalk lift`: 2D joints to a 3D skeleton (Lao, Han & de With).

use super::inputs::{CameraArgs, KeypointArgs};
use super::{check_count, check_range, Printer, Summary};
use sillywalk::body::BodyShape;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The keypoints of every frame (as `track --keypoints`; `--joints2d` is another name)
    #[command(flatten)]
    keypoints: KeypointArgs,
    /// A calibration: the keypoints are undistorted through it
    #[command(flatten)]
    camera: CameraArgs,
    /// poses.json to write
    #[arg(long)]
    out: PathBuf,
    /// Also write the poses as BVH
    #[arg(long)]
    bvh: Option<PathBuf>,
    /// Key frames every K frames, eq. 5 between them
    #[arg(long, default_value_t = 1)]
    keyframe_step: usize,
    /// Stature of the generic body whose segment lengths are used, metres
    #[arg(long, default_value_t = 1.75)]
    stature: f32,
    /// Frame rate written to poses.json and the BVH
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Trajectory smoothing half-width in frames (0: none)
    #[arg(long, default_value_t = 0)]
    smooth: usize,
    /// Pose distribution to choose depth signs by (default: assets/models/pose_prior.json)
    #[arg(long)]
    pose_prior: Option<PathBuf>,
    /// With --calib: rebuild every frame in perspective, each joint on its pixel's ray (the signs and scale as lifted)
    #[arg(long, requires = "calib")]
    perspective: bool,
    /// Rounds of adapting the pose prior to the sequence's own clear frames (0: the learned prior as it is)
    #[arg(long, default_value_t = 5)]
    adapt_rounds: usize,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    check_range("stature", a.stature, 0.5..=3.0)?;
    check_range("fps", a.fps, 1.0..=1000.0)?;
    check_count("keyframe-step", a.keyframe_step, 1..=10_000)?;
    check_count("smooth", a.smooth, 0..=sillywalk::lift::MAX_SMOOTH)?;
    check_count("adapt-rounds", a.adapt_rounds, 0..=100)?;
    let calib = a.camera.calibration()?;
    let kp = a.keypoints.read(calib.as_ref(), 1.0, p)?.ok_or_else(|| anyhow::anyhow!("give --keypoints PATH"))?;
    let frames = &kp.frames;
    let pp_path = a.pose_prior.clone().unwrap_or_else(sillywalk::assets::pose_prior);
    let pose_prior = sillywalk::prior::PosePrior::read(&pp_path)?;
    let opts = sillywalk::lift::LiftOptions {
        shape: BodyShape::from_stature(a.stature),
        keyframe_step: a.keyframe_step,
        smooth: a.smooth,
        pose_prior: Some(pose_prior),
        adapt_rounds: a.adapt_rounds,
        ..Default::default()
    };
    let mut lifted = sillywalk::lift::lift(frames, &opts);
    if a.perspective {
        let c = calib.as_ref().ok_or_else(|| anyhow::anyhow!("--perspective needs --calib"))?;
        let cam = c.camera(c.width, c.height, 1.0);
        lifted = sillywalk::lift::in_camera(&lifted, frames, &sillywalk::lift::segment_lengths(&opts.shape), &cam);
    }
    let mut file = lifted.to_poses_file(frames, &opts.shape, a.fps);
    for f in &mut file.frames {
        f.index += kp.first_index;
    }
    // Everything is made and checked before anything is written, so that a
    // failure leaves neither file.
    let json = file.to_json(&a.out)?;
    let bvh = match &a.bvh {
        Some(b) => Some((b, sillywalk::mocap::bvh::to_string(b, &opts.shape, &lifted.poses, a.fps)?)),
        None => None,
    };
    sillywalk::error::write_all_atomic(
        &std::iter::once((a.out.as_path(), json.as_bytes()))
            .chain(bvh.iter().map(|(p, t)| (p.as_path(), t.as_bytes())))
            .collect::<Vec<_>>(),
    )?;
    Ok(Summary::new("lift")
        .val("frames", lifted.joints.len())
        .val("ambiguous_signs", lifted.ambiguous.iter().filter(|a| **a).count())
        .val("clamped_segments", lifted.clamped)
        .val("prior_adapt_rounds", lifted.adapt_rounds)
        .path("out", &a.out))
}
