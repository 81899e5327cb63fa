//! The estimates a tracker on real footage has to beat, measured the way
//! its own tracks are: PA-MPJPE against the truth on the same frames.
//!
//! - A flat skeleton: the 2D keypoints with no depth at all, `(u, −v, 0)`
//!   (Procrustes supplies the scale and the turn).
//! - MediaPipe BlazePose's 3D world landmarks (the bundled output), onto
//!   the 15 joints as its 2D landmarks are (pelvis and thorax the hips' and
//!   shoulders' midpoints, the head the crown above the ears).

use crate::body::NUM_JOINTS;
use crate::error::Result;
use crate::formats::keypoints::Keypoints;
use crate::formats::Truth;
use crate::math::procrustes_mpjpe;
use glam::Vec3;
use std::path::Path;

/// A baseline's error over the frames it has.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineError {
    pub frames: usize,
    pub pa_mpjpe_mm: f32,
}

fn mean_pa(pairs: &[([Vec3; NUM_JOINTS], [Vec3; NUM_JOINTS])]) -> Option<BaselineError> {
    if pairs.is_empty() {
        return None;
    }
    let sum: f32 = pairs.iter().map(|(e, t)| procrustes_mpjpe(e, t)).sum();
    Some(BaselineError { frames: pairs.len(), pa_mpjpe_mm: 1000.0 * sum / pairs.len() as f32 })
}

/// The flat skeleton of the keypoints at each of `indices` (video frames)
/// where the truth has the frame and the keypoints all 15 joints.
pub fn flat_skeleton(truth: &Truth, kp: &Keypoints, indices: &[usize]) -> Option<BaselineError> {
    let pairs: Vec<_> = indices
        .iter()
        .filter_map(|&i| {
            let t = truth.frames.iter().find(|f| f.index == i)?;
            let k = kp.at(i);
            k.confidence
                .iter()
                .all(|c| *c > 0.0)
                .then(|| (std::array::from_fn(|j| Vec3::new(k.joints[j].x, -k.joints[j].y, 0.0)), t.joints3d_m()))
        })
        .collect();
    mean_pa(&pairs)
}

/// MediaPipe's world landmarks (`frames[].world_m`, 33 × [x, y, z] metres)
/// at each of `indices`, as the 15 joints ([`crate::detect::file::world_joints`]).
pub fn mediapipe_world(truth: &Truth, path: &Path, indices: &[usize]) -> Result<Option<BaselineError>> {
    let world = crate::detect::file::read_world_joints(path)?.unwrap_or_default();
    let pairs: Vec<_> = indices
        .iter()
        .filter_map(|i| {
            let t = truth.frames.iter().find(|f| f.index == *i)?;
            Some((world.get(i)?.world, t.joints3d_m()))
        })
        .collect();
    Ok(mean_pa(&pairs))
}
