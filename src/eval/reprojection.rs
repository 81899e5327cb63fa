//! How far a truth's 2D joints land from a detector's keypoints: the check
//! that a camera, a triangulation and a video belong together.

use crate::body::NUM_JOINTS;
use crate::formats::keypoints::Keypoints;
use crate::formats::Truth;

/// Distances (pixels of the truth's frames) between the truth's projected
/// joints and the keypoints of the same video frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Reprojection {
    pub points: usize,
    pub median_px: f32,
    pub p90_px: f32,
}

/// Over every joint of every truth frame whose keypoint has at least `min_confidence`.
pub fn reprojection(truth: &Truth, kp: &Keypoints, min_confidence: f32) -> Reprojection {
    let mut d: Vec<f32> = Vec::new();
    for f in &truth.frames {
        let k = kp.at(f.index);
        for j in 0..NUM_JOINTS {
            if k.confidence[j] >= min_confidence {
                d.push(glam::Vec2::from(f.joints2d_px[j]).distance(k.joints[j]));
            }
        }
    }
    d.sort_by(f32::total_cmp);
    let q = |p: f32| if d.is_empty() { f32::NAN } else { d[((d.len() - 1) as f32 * p).round() as usize] };
    Reprojection { points: d.len(), median_px: q(0.5), p90_px: q(0.9) }
}
