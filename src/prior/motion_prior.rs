//! The seam between the filter and the motion priors.

use super::Particle;
use crate::body::Pose;

/// Proposes a particle's next state from its history.
pub trait MotionPrior: Sync {
    /// Sets up a new particle's state from its poses (the walking phase;
    /// by default there is none) and returns the log of the prior's
    /// density of its pose up to a constant (0: no opinion), by which the
    /// filter weighs the initial cloud.
    fn init(&self, _particle: &mut Particle, _rng: &mut dyn rand::Rng) -> f32 {
        0.0
    }
    /// The next state; `spread` scales the noise (1 = as learned).
    fn propose(&self, particle: &Particle, spread: f32, rng: &mut dyn rand::Rng) -> Particle;
    /// The most probable next pose after a known past (oldest first, at
    /// least one pose): the one-step-ahead prediction the priors are
    /// compared by.
    fn predict(&self, history: &[Pose]) -> Pose;
    /// The prior's name.
    fn name(&self) -> &'static str;
}
