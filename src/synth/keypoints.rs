//! A detector's keypoints made from a truth: the true 2D joints with the
//! errors a real detector makes — Gaussian jitter, joints it misses, and
//! left and right swapped — so that a rendered sequence can be tracked "from
//! keypoints" the way real footage is.

use crate::body::{joint as J, NUM_JOINTS};
use crate::formats::{joints2d::Frame2d, Truth};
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
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x6b65_7970_6f69_6e74);
    let (w, h) = (truth.width as f32, truth.height as f32);
    truth
        .frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let blind = noise.gap.is_some_and(|(from, count)| k >= from && k - from < count);
            let mut joints: [Vec2; NUM_JOINTS] = std::array::from_fn(|j| Vec2::from(f.joints2d_px[j]));
            for (a, b) in LEFT_RIGHT {
                if rng.random::<f32>() < noise.swap {
                    joints.swap(a, b);
                }
            }
            let mut confidence = [0.0f32; NUM_JOINTS];
            for j in 0..NUM_JOINTS {
                joints[j] += noise.sigma_px * Vec2::new(normal(&mut rng), normal(&mut rng));
                let inside = joints[j].x >= 0.0 && joints[j].y >= 0.0 && joints[j].x < w && joints[j].y < h;
                let missed = rng.random::<f32>() < noise.drop;
                confidence[j] = if inside && !missed && !blind { 0.9 } else { 0.0 };
            }
            Frame2d { joints, confidence }
        })
        .collect()
}
