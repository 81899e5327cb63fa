//! The scaled orthographic step: segment lengths, the per-frame scale (eq. 3–4), relative depths (eq. 2) and the skeleton built from them.

use super::{Frame2d, ScaleRule};
use crate::body::{self, joint as J, BodyShape, JOINT_PARENT, NUM_JOINTS};
use glam::Vec3;

/// The length of the segment ending at each joint (`len[0]` unused).
pub fn segment_lengths(shape: &BodyShape) -> [f32; NUM_JOINTS] {
    let sk = body::forward_kinematics(shape, &body::rest_pose(Vec3::ZERO));
    let mut len = [0.0; NUM_JOINTS];
    for j in 1..NUM_JOINTS {
        len[j] = sk.joints[j].distance(sk.joints[JOINT_PARENT[j].unwrap()]);
    }
    len
}

/// The eight arm and leg segments of eq. 3 (by child joint).
pub(crate) const LIMB_SEGMENTS: [usize; 8] =
    [J::L_ELBOW, J::L_WRIST, J::R_ELBOW, J::R_WRIST, J::L_KNEE, J::L_ANKLE, J::R_KNEE, J::R_ANKLE];

/// The per-frame scale bound of eq. 3 under a rule.
pub fn frame_scale(f: &Frame2d, len: &[f32; NUM_JOINTS], rule: ScaleRule) -> f32 {
    let mut s: Vec<f32> = LIMB_SEGMENTS
        .iter()
        .filter(|&&j| f.confidence[j] > 0.0 && f.confidence[JOINT_PARENT[j].unwrap()] > 0.0 && len[j] > 0.0)
        .map(|&j| f.joints[j].distance(f.joints[JOINT_PARENT[j].unwrap()]) / len[j])
        .collect();
    if s.is_empty() {
        return f32::NAN;
    }
    s.sort_by(f32::total_cmp);
    match rule {
        ScaleRule::Median => s[s.len() / 2],
        ScaleRule::Max => s[s.len() - 1],
    }
}

/// Relative depth of each segment by eq. 2: `ΔZ² = len² − |Δp|²/s²`,
/// clamped at 0 where noise makes it negative. Index = child joint.
pub fn relative_depths(f: &Frame2d, len: &[f32; NUM_JOINTS], s: f32) -> ([f32; NUM_JOINTS], usize) {
    let mut dz = [0.0; NUM_JOINTS];
    let mut clamped = 0;
    for j in 1..NUM_JOINTS {
        let p = JOINT_PARENT[j].unwrap();
        let d = f.joints[j].distance(f.joints[p]) / s;
        let v = len[j] * len[j] - d * d;
        // Rounding of a segment that lies in the image plane is not noise.
        if v < -(1e-3 * len[j]).powi(2) {
            clamped += 1;
        }
        dz[j] = v.max(0.0).sqrt();
    }
    (dz, clamped)
}

/// 3D joints from 2D joints, scale, depths and signs (+1: child farther from the camera).
pub fn build(f: &Frame2d, s: f32, dz: &[f32; NUM_JOINTS], signs: &[i8; NUM_JOINTS]) -> [Vec3; NUM_JOINTS] {
    let mut out = [Vec3::ZERO; NUM_JOINTS];
    let mut depth = [0.0f32; NUM_JOINTS]; // away from the camera
    for j in 0..NUM_JOINTS {
        if let Some(p) = JOINT_PARENT[j] {
            depth[j] = depth[p] + signs[j] as f32 * dz[j];
        }
        out[j] = Vec3::new(f.joints[j].x / s, -f.joints[j].y / s, -depth[j]);
    }
    out
}
