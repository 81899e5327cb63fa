//! Motion priors: how a particle's pose moves from one frame to the next.
//!
//! The filter knows only the [`MotionPrior`] trait. Built here: the smooth
//! motion prior of the seed talk ("Temporal Model: Smooth Motion"):
//! constant angular velocity plus Gaussian noise per degree of freedom,
//! with the noise scales learned from real capture's accelerations, and
//! hard joint limits.

use crate::body::{Pose, POSE_DIM, POSE_TABLE};
use crate::error::{read_text, write_atomic, Error, Result};
use crate::mocap::{retarget, Clip};
use crate::random::normal;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Proposes a particle's next pose from its current and previous ones.
pub trait MotionPrior: Sync {
    /// The next pose; `spread` scales the noise (1 = as learned).
    fn propose(&self, current: &Pose, previous: &Pose, spread: f32, rng: &mut dyn rand::Rng) -> Pose;
    /// The prior's name.
    fn name(&self) -> &'static str;
}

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

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let mut x = (a + std::f32::consts::PI).rem_euclid(t) - std::f32::consts::PI;
    if x <= -std::f32::consts::PI {
        x += t;
    }
    x
}


/// Puts a pose inside the limits: the yaw wraps round, every other entry
/// reflects off its limits (so that probability mass is not piled on them).
pub fn enforce_limits(p: &mut Pose) {
    for (k, d) in POSE_TABLE.iter().enumerate() {
        if k == crate::body::Dof::RootYaw as usize {
            p[k] = wrap_angle(p[k]);
            continue;
        }
        let mut v = p[k];
        for _ in 0..4 {
            if v < d.lower {
                v = 2.0 * d.lower - v;
            } else if v > d.upper {
                v = 2.0 * d.upper - v;
            } else {
                break;
            }
        }
        p[k] = v.clamp(d.lower, d.upper);
    }
}

impl SmoothPrior {
    /// Learns the noise from clips resampled to `fps`: σ of each entry's
    /// second difference (its acceleration per frame²), × `inflate`, with
    /// floors (5 mm, 0.005 rad).
    pub fn learn(clips: &[Clip], fps: f32, inflate: f32) -> Result<SmoothPrior> {
        let mut sums = vec![0.0f64; POSE_DIM];
        let mut n = 0usize;
        let mut names = Vec::new();
        for clip in clips {
            let rt = retarget::retarget(clip, None)?;
            let step = (clip.fps / fps).round().max(1.0) as usize;
            let poses: Vec<&Pose> = rt.poses.iter().step_by(step).collect();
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
            names.push(clip.path.display().to_string());
        }
        if n == 0 {
            return Err(Error::Invalid("the clips are too short to learn a prior (3 frames at least)".into()));
        }
        let sigma = sums
            .iter()
            .map(|s| (((s / n as f64).sqrt() as f32) * inflate).max(0.005))
            .collect();
        Ok(SmoothPrior { format_version: FORMAT_VERSION, fps, damping: 0.5, damping_translation: 1.0, sigma, trained_on: names })
    }

    /// Reads a prior file, checking its version.
    pub fn read(path: &Path) -> Result<SmoothPrior> {
        let text = read_text(path)?;
        let p: SmoothPrior = serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a smooth prior model: {e}")))?;
        if p.format_version != FORMAT_VERSION {
            return Err(Error::file(path, format!("prior format_version {}, this build reads {FORMAT_VERSION}", p.format_version)));
        }
        if p.sigma.len() != POSE_DIM || p.sigma.iter().any(|s| !s.is_finite() || *s < 0.0) {
            return Err(Error::file(path, format!("a smooth prior needs {POSE_DIM} finite, non-negative σ")));
        }
        Ok(p)
    }

    /// Writes the prior as JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self).map_err(|e| Error::Invalid(e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }

    /// The bundled prior (`assets/models/smooth_prior.json`).
    pub fn bundled() -> Result<SmoothPrior> {
        SmoothPrior::read(&crate::synth::assets_dir().join("models/smooth_prior.json"))
    }
}

impl MotionPrior for SmoothPrior {
    fn propose(&self, current: &Pose, previous: &Pose, spread: f32, rng: &mut dyn rand::Rng) -> Pose {
        let mut p = *current;
        for k in 0..POSE_DIM {
            let mut v = current[k] - previous[k];
            if k == crate::body::Dof::RootYaw as usize {
                v = wrap_angle(v);
            }
            let d = if k < 3 { self.damping_translation } else { self.damping };
            p[k] += d * v + spread * self.sigma[k] * normal(rng);
        }
        enforce_limits(&mut p);
        p
    }

    fn name(&self) -> &'static str {
        "smooth"
    }
}

/// A learned distribution of single poses: each joint angle's mean and σ
/// over real capture. The lifting uses it to tell a limb from its mirror
/// image (Lao et al.'s "learning-based approach" to the depth signs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosePrior {
    pub format_version: u32,
    pub mean: Vec<f32>,
    pub sigma: Vec<f32>,
    pub trained_on: Vec<String>,
}

impl PosePrior {
    /// Mean and σ (floored at 0.05 rad) of every angle over the clips' frames.
    pub fn learn(clips: &[Clip]) -> Result<PosePrior> {
        let mut all: Vec<Pose> = Vec::new();
        let mut names = Vec::new();
        for c in clips {
            all.extend(retarget::retarget(c, None)?.poses);
            names.push(c.path.display().to_string());
        }
        if all.is_empty() {
            return Err(Error::Invalid("no frames to learn a pose prior from".into()));
        }
        let n = all.len() as f32;
        let mean: Vec<f32> = (0..POSE_DIM).map(|k| all.iter().map(|p| p[k]).sum::<f32>() / n).collect();
        let sigma = (0..POSE_DIM).map(|k| (all.iter().map(|p| (p[k] - mean[k]).powi(2)).sum::<f32>() / n).sqrt().max(0.05)).collect();
        Ok(PosePrior { format_version: FORMAT_VERSION, mean, sigma, trained_on: names })
    }

    /// ½ Σ ((v − μ)/σ)² over the entries `dofs` (all angles when empty).
    pub fn cost(&self, pose: &Pose, dofs: &[usize]) -> f32 {
        let one = |k: usize| 0.5 * ((pose[k] - self.mean[k]) / self.sigma[k]).powi(2);
        if dofs.is_empty() {
            (6..POSE_DIM).map(one).sum()
        } else {
            dofs.iter().map(|&k| one(k)).sum()
        }
    }
}
