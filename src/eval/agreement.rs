//! Do the GPU and CPU backends give the same track? The pieces of
//! `sillywalk agreement`: a likelihood that runs both backends on the same
//! particles and records how far they differ (and what that does to the
//! frame's estimate), and a likelihood perturbed by a relative amount (to
//! ask what a difference of that size does to a whole track). The tracks
//! are compared by [`super::sequence::compare`].
//!
//! A particle filter's resampling is a threshold on cumulative weights:
//! two backends whose log-likelihoods differ in the fifth digit choose a
//! few different survivors after some frames, and from then on the clouds
//! (and tracks) are two samples of the same posterior, not one. So the
//! question the experiment answers is whether the GPU's track differs from
//! the CPU's by more than a CPU track differs from itself when its
//! likelihood is perturbed by the GPU–CPU difference measured on the same
//! particles.

use super::mpjpe;
use crate::body::{forward_kinematics, BodyShape, Pose};
use crate::error::Result;
use crate::filter::{anneal_beta, normalise, weighted_mean, Particle};
use crate::likelihood::{FrameObs, Likelihood};
use rand::SeedableRng;

/// What [`Paired`] saw in one call (one frame's particles).
#[derive(Debug, Clone, Default)]
pub struct PairedFrame {
    /// RMS and largest of |gpu − cpu| / max(|cpu|, 1) over the particles.
    pub rel_rms: f32,
    pub rel_max: f32,
    /// Distance (mm, mean over the joints) between the frame's weighted
    /// mean pose under the primary backend's weights and under the other's,
    /// both tempered as the filter tempers them: the two backends' estimate
    /// from one and the same cloud.
    pub estimate_mm: f32,
}

/// Runs `primary` (whose values are returned) and `other` on the same
/// particles and records their difference per call.
pub struct Paired<'a> {
    pub primary: &'a mut dyn Likelihood,
    pub other: &'a mut dyn Likelihood,
    /// The filter's tempering floor, a fraction of the particles (its `min_ess_fraction`).
    pub min_ess_fraction: f32,
    pub frames: Vec<PairedFrame>,
}

impl Likelihood for Paired<'_> {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()> {
        self.primary.log_likelihood(frame, shape, poses, prev, out)?;
        let mut theirs = vec![0.0f32; out.len()];
        self.other.log_likelihood(frame, shape, poses, prev, &mut theirs)?;
        let (mut sq, mut max, mut n) = (0.0f64, 0.0f32, 0usize);
        for (a, b) in out.iter().zip(&theirs) {
            if a.is_finite() && b.is_finite() {
                let r = (a - b).abs() / b.abs().max(1.0);
                sq += (r as f64).powi(2);
                max = max.max(r);
                n += 1;
            }
        }
        let particles: Vec<Particle> = poses.iter().zip(prev).map(|(p, q)| Particle::new(*p, *q)).collect();
        let floor = self.min_ess_fraction.clamp(0.0, 1.0);
        let estimate = |lw: &[f32]| -> Option<Pose> {
            let beta = anneal_beta(lw, floor);
            let w = normalise(&lw.iter().map(|v| v * beta).collect::<Vec<_>>())?;
            Some(weighted_mean(&particles, &w))
        };
        let estimate_mm = match (estimate(out), estimate(&theirs)) {
            (Some(a), Some(b)) => {
                1000.0 * mpjpe(&forward_kinematics(shape, &a).joints, &forward_kinematics(shape, &b).joints)
            }
            _ => f32::NAN,
        };
        self.frames.push(PairedFrame { rel_rms: (sq / n.max(1) as f64).sqrt() as f32, rel_max: max, estimate_mm });
        Ok(())
    }

    fn backend(&self) -> String {
        format!("{} (checked against {})", self.primary.backend(), self.other.backend())
    }
}

/// A likelihood whose every finite value is multiplied by `1 + rel·z`,
/// z standard normal from its own generator (the filter's draws are not
/// touched).
pub struct Perturbed<'a> {
    pub inner: &'a mut dyn Likelihood,
    pub rel: f32,
    rng: rand::rngs::StdRng,
}

impl<'a> Perturbed<'a> {
    pub fn new(inner: &'a mut dyn Likelihood, rel: f32, seed: u64) -> Self {
        Perturbed { inner, rel, rng: rand::rngs::StdRng::seed_from_u64(seed) }
    }
}

impl Likelihood for Perturbed<'_> {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()> {
        self.inner.log_likelihood(frame, shape, poses, prev, out)?;
        for v in out.iter_mut() {
            let z = crate::random::normal(&mut self.rng);
            if v.is_finite() {
                *v *= 1.0 + self.rel * z;
            }
        }
        Ok(())
    }

    fn backend(&self) -> String {
        format!("{} ×(1 + {:e}·z)", self.inner.backend(), self.rel)
    }
}
