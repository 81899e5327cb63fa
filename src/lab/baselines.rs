//! The estimates a tracker on real footage has to beat, measured the way
//! its own tracks are: PA-MPJPE against the truth on the same frames.
//!
//! - A flat skeleton: the 2D keypoints with no depth at all, `(u, −v, 0)`
//!   (Procrustes supplies the scale and the turn).
//! - MediaPipe BlazePose's 3D world landmarks (the bundled output), onto
//!   the 15 joints as its 2D landmarks are (pelvis and thorax the hips' and
//!   shoulders' midpoints, the head the crown above the ears).

use crate::body::{joint as J, NUM_JOINTS};
use crate::error::{read_text, Error, Result};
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

/// MediaPipe's world landmarks (`frames[].world_m`, 33 × [x, y, z] metres) at each of `indices`.
pub fn mediapipe_world(truth: &Truth, path: &Path, indices: &[usize]) -> Result<Option<BaselineError>> {
    let v: serde_json::Value = serde_json::from_str(&read_text(path)?)
        .map_err(|e| Error::file(path, format!("not a MediaPipe landmark file (JSON): {e}")))?;
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(path, "\"frames\" is not a list"))?;
    let mut pairs = Vec::new();
    for &i in indices {
        let Some(t) = truth.frames.iter().find(|f| f.index == i) else { continue };
        let Some(f) = frames.iter().find(|f| f["index"].as_u64() == Some(i as u64)) else { continue };
        let Some(w) = f["world_m"].as_array() else { continue };
        if w.len() != 33 {
            return Err(Error::file(path, format!("frame {i}: {} world landmarks, not 33", w.len())));
        }
        let p = |k: usize| -> Result<Vec3> {
            let c: Vec<f32> = w[k]
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_f64()).map(|x| x as f32).collect())
                .unwrap_or_default();
            if c.len() != 3 || c.iter().any(|x| !x.is_finite() || x.abs() > 100.0) {
                return Err(Error::file(path, format!("frame {i}: world landmark {k} is not three finite numbers")));
            }
            Ok(Vec3::new(c[0], c[1], c[2]))
        };
        let thorax = 0.5 * (p(11)? + p(12)?);
        let ears = 0.5 * (p(7)? + p(8)?);
        let mut e = [Vec3::ZERO; NUM_JOINTS];
        e[J::PELVIS] = 0.5 * (p(23)? + p(24)?);
        e[J::THORAX] = thorax;
        e[J::HEAD] = ears + 0.5 * (ears - thorax);
        for (j, k) in (J::L_SHOULDER..NUM_JOINTS).zip(crate::formats::keypoints::MEDIAPIPE_LIMBS) {
            e[j] = p(k)?;
        }
        pairs.push((e, t.joints3d_m()));
    }
    Ok(mean_pa(&pairs))
}
