//! The smooth-motion prior ("Temporal Model: Smooth Motion"): damped
//! constant velocity plus learned Gaussian noise per pose entry.

use super::poses_at;
use super::{MotionPrior, Particle};
use crate::body::enforce_limits;
use crate::body::{self, Pose, POSE_DIM};
use crate::error::{Error, Result};
use crate::math::wrap_angle;
use crate::mocap::Clip;
use crate::random::normal;
use serde::{Deserialize, Serialize};

/// Version of the prior model file.
pub const FORMAT_VERSION: u32 = 1;

/// Constant velocity (damped) plus Gaussian noise per entry of the pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SmoothPrior {
    pub format_version: u32,
    /// Frame rate the noise was learned at.
    pub fps: f32,
    /// Fraction of the last frame's angular velocity carried on (1 = constant velocity).
    pub damping: f32,
    /// The same for the root's translation (a walker keeps its speed).
    #[serde(default = "one")]
    pub damping_translation: f32,
    /// Noise σ per entry (metres for the translation, radians for angles), per frame.
    pub sigma: Vec<f32>,
    pub trained_on: Vec<String>,
}

fn one() -> f32 {
    1.0
}

impl SmoothPrior {
    /// Learns the noise from clips resampled to `fps`: σ of each entry's
    /// second difference (its acceleration per frame²), × `inflate`, with
    /// floors (5 mm, 0.005 rad).
    pub fn learn(clips: &[Clip], fps: f32, inflate: f32) -> Result<SmoothPrior> {
        let mut seqs = Vec::with_capacity(clips.len());
        for clip in clips {
            seqs.push((clip.path.display().to_string(), poses_at(clip, fps)?.1));
        }
        SmoothPrior::learn_from_poses(&seqs, fps, inflate)
    }

    /// [`learn`](Self::learn) from named sequences of poses already at `fps`.
    pub fn learn_from_poses(seqs: &[(String, Vec<Pose>)], fps: f32, inflate: f32) -> Result<SmoothPrior> {
        let mut sums = vec![0.0f64; POSE_DIM];
        let mut n = 0usize;
        let mut names = Vec::new();
        for (name, poses) in seqs {
            for w in poses.windows(3) {
                for k in 0..POSE_DIM {
                    let mut a = w[2][k] - 2.0 * w[1][k] + w[0][k];
                    if k == crate::body::Dof::RootYaw as usize {
                        a = wrap_angle(a);
                    }
                    sums[k] += (a * a) as f64;
                }
                n += 1;
            }
            names.push(name.clone());
        }
        if n == 0 {
            return Err(Error::Invalid("the clips are too short to learn a prior (3 frames at least)".into()));
        }
        let sigma = sums.iter().map(|s| (((s / n as f64).sqrt() as f32) * inflate).max(0.005)).collect();
        Ok(SmoothPrior {
            format_version: FORMAT_VERSION,
            fps,
            damping: 0.5,
            damping_translation: 1.0,
            sigma,
            trained_on: names,
        })
    }
}

impl SmoothPrior {
    fn next_pose(&self, current: &Pose, previous: &Pose, mut noise: Option<(f32, &mut dyn rand::Rng)>) -> Pose {
        let mut p = *current;
        for k in 0..POSE_DIM {
            let mut v = current[k] - previous[k];
            if k == crate::body::Dof::RootYaw as usize {
                v = wrap_angle(v);
            }
            let d = if k < body::NUM_TRANSLATION { self.damping_translation } else { self.damping };
            let z = match noise.as_mut() {
                Some((s, rng)) => *s * self.sigma[k] * normal(*rng),
                None => 0.0,
            };
            p[k] += d * v + z;
        }
        enforce_limits(&mut p);
        p
    }
}

impl MotionPrior for SmoothPrior {
    fn propose(&self, p: &Particle, spread: f32, rng: &mut dyn rand::Rng) -> Particle {
        p.advanced(self.next_pose(&p.pose, &p.prev, Some((spread, rng))))
    }

    fn predict(&self, history: &[Pose]) -> Pose {
        let cur = history.last().expect("a history");
        let prev = if history.len() >= 2 { &history[history.len() - 2] } else { cur };
        self.next_pose(cur, prev, None)
    }

    fn name(&self) -> &'static str {
        "smooth"
    }
}
