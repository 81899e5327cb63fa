//! A detector's keypoints made from a truth: the true 2D joints with the
//! errors a real detector makes — Gaussian jitter, joints it misses, and
//! left and right swapped — so that a rendered sequence can be tracked "from
//! keypoints" the way real footage is.

use crate::body::{forward_kinematics, joint as J, NUM_JOINTS};
use crate::formats::{
    joints2d::Frame2d,
    keypoints::{FaceFeet, NUM_FACE_FEET},
    Truth,
};
use crate::lift::face_feet_points;
use crate::random::normal;
use glam::Vec2;
use rand::{RngExt, SeedableRng};

/// The detector's errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeypointNoise {
    /// σ of each coordinate's Gaussian jitter, pixels.
    pub sigma_px: f32,
    /// The chance that a joint is missed (confidence 0).
    pub drop: f32,
    /// The chance that a left–right pair (shoulders, elbows, wrists, hips,
    /// knees, ankles) is swapped in a frame.
    pub swap: f32,
    /// Frames (from, count) of the sequence in which the detector finds
    /// nobody (every joint missed): an occlusion, or a detector that lost
    /// the person. The other frames draw the same errors as without it.
    pub gap: Option<(usize, usize)>,
}

impl Default for KeypointNoise {
    /// The suite's: σ = 3 px, 5% of the joints missed, 2% of the pairs swapped.
    fn default() -> Self {
        KeypointNoise { sigma_px: 3.0, drop: 0.05, swap: 0.02, gap: None }
    }
}

/// The left–right joint pairs a detector can swap.
pub const LEFT_RIGHT: [(usize, usize); 6] = [
    (J::L_SHOULDER, J::R_SHOULDER),
    (J::L_ELBOW, J::R_ELBOW),
    (J::L_WRIST, J::R_WRIST),
    (J::L_HIP, J::R_HIP),
    (J::L_KNEE, J::R_KNEE),
    (J::L_ANKLE, J::R_ANKLE),
];

/// Every truth frame's joints as a detector with `noise` would report them
/// (joints outside the image, or hidden per the truth, missed), seeded.
pub fn noisy_keypoints(truth: &Truth, noise: &KeypointNoise, seed: u64) -> Vec<Frame2d> {
    noisy_detections(truth, noise, seed).0
}

/// [`noisy_keypoints`] (the same joints for the same seed) and beside them
/// the nose, toes and heels a BODY_25 detector reports
/// ([`FaceFeet::NAMES`]): where the truth's pose puts them
/// ([`crate::lift::face_feet_points`]), with the same jitter and misses
/// (drawn from a stream of their own), outside the image missed, and each
/// foot's toe and heel swapped with the other foot's where the ankles are.
pub fn noisy_detections(truth: &Truth, noise: &KeypointNoise, seed: u64) -> (Vec<Frame2d>, Vec<FaceFeet>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x6b65_7970_6f69_6e74);
    let mut feet_rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x6e6f_7365_666f_6f74);
    let (w, h) = (truth.width as f32, truth.height as f32);
    let inside = |p: Vec2| p.x >= 0.0 && p.y >= 0.0 && p.x < w && p.y < h;
    truth
        .frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let blind = noise.gap.is_some_and(|(from, count)| k >= from && k - from < count);
            let mut joints: [Vec2; NUM_JOINTS] = std::array::from_fn(|j| Vec2::from(f.joints2d_px[j]));
            let mut ankles_swapped = false;
            for (a, b) in LEFT_RIGHT {
                if rng.random::<f32>() < noise.swap {
                    joints.swap(a, b);
                    ankles_swapped |= a == J::L_ANKLE;
                }
            }
            let mut confidence = [0.0f32; NUM_JOINTS];
            for j in 0..NUM_JOINTS {
                joints[j] += noise.sigma_px * Vec2::new(normal(&mut rng), normal(&mut rng));
                let missed = rng.random::<f32>() < noise.drop;
                confidence[j] = if inside(joints[j]) && !missed && !blind { 0.9 } else { 0.0 };
            }
            let points = face_feet_points(&forward_kinematics(&truth.shape, &f.pose()), &truth.shape);
            let mut ff = FaceFeet::MISSING;
            for q in 0..NUM_FACE_FEET {
                // 1..=4: l_toe, l_heel, r_toe, r_heel; a swap trades the feet.
                let from = if ankles_swapped && q > 0 { 1 + (q + 1) % 4 } else { q };
                let jitter = noise.sigma_px * Vec2::new(normal(&mut feet_rng), normal(&mut feet_rng));
                let missed = feet_rng.random::<f32>() < noise.drop;
                if let Some(uv) = f.camera.project(points[from]).map(|uv| uv + jitter) {
                    if inside(uv) && !missed && !blind {
                        ff.points[q] = uv;
                        ff.confidence[q] = 0.9;
                    }
                }
            }
            (Frame2d { joints, confidence }, ff)
        })
        .unzip()
}
