//! Random draws beyond rand's uniform ones (rand 0.10 has no distributions
//! of its own; this keeps the dependency list short).

use rand::{Rng, RngExt};

/// A standard normal draw by the Box–Muller transform, from any generator
/// (also a `dyn Rng`).
pub fn normal<R: Rng + ?Sized>(rng: &mut R) -> f32 {
    let u1: f32 = rng.random::<f32>().max(1e-12);
    let u2: f32 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}
