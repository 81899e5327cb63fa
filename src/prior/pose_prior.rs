//! The distribution of single poses the lifting chooses depth signs by
//! (not a motion prior: it has no time in it).

use crate::body::{Pose, POSE_DIM};
use crate::error::{read_text, write_atomic, Error, Result};
use crate::mocap::{retarget, Clip};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the pose-prior file.
pub(crate) const POSE_PRIOR_VERSION: u32 = 1;
/// The first pose entry the pose prior speaks of: the joint angles after
/// the root's translation and rotation.
pub(crate) const FIRST_JOINT_ANGLE: usize = 6;
/// σ floor of every angle, radians.
pub(crate) const SIGMA_FLOOR: f32 = 0.05;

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
        let sigma = (0..POSE_DIM)
            .map(|k| (all.iter().map(|p| (p[k] - mean[k]).powi(2)).sum::<f32>() / n).sqrt().max(SIGMA_FLOOR))
            .collect();
        Ok(PosePrior { format_version: POSE_PRIOR_VERSION, mean, sigma, trained_on: names })
    }

    /// This distribution updated by a sequence's own poses: every angle's
    /// mean and variance are the sequence's, pooled with this prior's as if
    /// it were `pseudo_frames` frames (so that a long sequence speaks for
    /// itself and one frame barely moves it). σ floored as in [`learn`](Self::learn).
    pub fn adapted(&self, poses: &[Pose], pseudo_frames: f32) -> PosePrior {
        let n = poses.len() as f32;
        if n == 0.0 {
            return self.clone();
        }
        let a = n / (n + pseudo_frames.max(0.0));
        let mut out = self.clone();
        for k in FIRST_JOINT_ANGLE..POSE_DIM {
            let m = poses.iter().map(|p| p[k]).sum::<f32>() / n;
            let v = poses.iter().map(|p| (p[k] - m).powi(2)).sum::<f32>() / n;
            let mean = (1.0 - a) * self.mean[k] + a * m;
            // The pooled second moment about the pooled mean.
            let var =
                (1.0 - a) * (self.sigma[k].powi(2) + (self.mean[k] - mean).powi(2)) + a * (v + (m - mean).powi(2));
            out.mean[k] = mean;
            out.sigma[k] = var.sqrt().max(SIGMA_FLOOR);
        }
        out
    }

    /// ½ Σ ((v − μ)/σ)² over the entries `dofs` (all angles when empty).
    pub fn cost(&self, pose: &Pose, dofs: &[usize]) -> f32 {
        let one = |k: usize| 0.5 * ((pose[k] - self.mean[k]) / self.sigma[k]).powi(2);
        if dofs.is_empty() {
            (FIRST_JOINT_ANGLE..POSE_DIM).map(one).sum()
        } else {
            dofs.iter().map(|&k| one(k)).sum()
        }
    }

    /// Reads and checks a pose-prior file: its version, 28 means and σ,
    /// finite, σ positive.
    pub fn read(path: &Path) -> Result<PosePrior> {
        let text = read_text(path)?;
        let p: PosePrior =
            serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a pose prior: {e}")))?;
        p.validate().map_err(|e| Error::file(path, e))?;
        Ok(p)
    }

    fn validate(&self) -> std::result::Result<(), String> {
        if self.format_version != POSE_PRIOR_VERSION {
            return Err(format!("format_version {}, this build reads {POSE_PRIOR_VERSION}", self.format_version));
        }
        if self.mean.len() != POSE_DIM || self.sigma.len() != POSE_DIM {
            return Err(format!("a pose prior needs {POSE_DIM} means and σ"));
        }
        if self.mean.iter().any(|m| !(m.is_finite() && m.abs() <= 100.0)) {
            return Err("mean: not finite numbers up to 100".into());
        }
        if self.sigma.iter().any(|s| !(s.is_finite() && *s >= SIGMA_FLOOR && *s <= 100.0)) {
            return Err(format!("sigma: not numbers from {SIGMA_FLOOR} to 100"));
        }
        Ok(())
    }

    /// Writes the pose prior as JSON, atomically, after checking it.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.validate().map_err(|e| Error::file(path, e))?;
        let s = serde_json::to_string_pretty(self).map_err(|e| Error::file(path, e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }
}
