//! Random draws beyond rand's uniform ones (rand 0.10 has no distributions
//! of its own; this keeps the dependency list short).

use rand::{Rng, RngExt};

/// A standard normal draw by the Box–Muller transform, from any generator
/// (also a `dyn Rng`).
pub(crate) fn normal<R: Rng + ?Sized>(rng: &mut R) -> f32 {
    let u1: f32 = rng.random::<f32>().max(1e-12);
    let u2: f32 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

/// A pose drawn around `p` (a particle near the truth): every entry moved
/// by Gaussian noise, σ `trans` metres for the translation and `angle`
/// radians for the angles, then clamped into the limits.
pub fn pose_around<R: Rng + ?Sized>(p: &[f32], trans: f32, angle: f32, rng: &mut R) -> crate::body::Pose {
    let mut q = [0.0f32; crate::body::POSE_DIM];
    for (k, d) in crate::body::POSE_TABLE.iter().enumerate() {
        let s = if k < crate::body::NUM_TRANSLATION { trans } else { angle };
        q[k] = (p[k] + s * normal(rng)).clamp(d.lower, d.upper);
    }
    q
}
