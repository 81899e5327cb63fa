//! Weights of a particle cloud: normalisation in log space, effective sample size, systematic resampling, the weighted mean pose, the annealing temperature and the cloud's spread.

use super::Particle;
use crate::body::{Pose, NUM_TRANSLATION, POSE_DIM};

/// Normalised weights from log-weights, in log space (max subtracted).
/// `None` when no particle has a finite log-weight.
pub fn normalise(logw: &[f32]) -> Option<Vec<f32>> {
    let m = logw.iter().copied().filter(|v| v.is_finite()).fold(f32::NEG_INFINITY, f32::max);
    if !m.is_finite() {
        return None;
    }
    let w: Vec<f64> = logw.iter().map(|&v| if v.is_finite() { ((v - m) as f64).exp() } else { 0.0 }).collect();
    let s: f64 = w.iter().sum();
    Some(w.iter().map(|x| (x / s) as f32).collect())
}

/// Effective sample size 1 / Σ w².
pub fn ess(w: &[f32]) -> f32 {
    1.0 / w.iter().map(|x| x * x).sum::<f32>().max(1e-30)
}

/// Systematic resampling: `n` indices drawn with one uniform offset.
pub fn systematic_resample(w: &[f32], n: usize, u0: f32) -> Vec<usize> {
    let mut out = Vec::with_capacity(n);
    let mut c = w[0] as f64;
    let mut i = 0;
    for k in 0..n {
        let u = (u0 as f64 + k as f64) / n as f64;
        while u > c && i + 1 < w.len() {
            i += 1;
            c += w[i] as f64;
        }
        out.push(i);
    }
    out
}

/// The weighted mean pose: the translation linearly, every angle as an
/// angle (the argument of the weighted sum of unit vectors), so that
/// angles on both sides of ±π average correctly.
pub fn weighted_mean(particles: &[Particle], w: &[f32]) -> Pose {
    let mut mean = [0.0f32; POSE_DIM];
    for k in 0..POSE_DIM {
        if k < NUM_TRANSLATION {
            mean[k] = particles.iter().zip(w).map(|(p, wi)| p.pose[k] * wi).sum();
        } else {
            let (s, c) = particles
                .iter()
                .zip(w)
                .fold((0.0f32, 0.0f32), |(s, c), (p, wi)| (s + wi * p.pose[k].sin(), c + wi * p.pose[k].cos()));
            mean[k] = s.atan2(c);
        }
    }
    mean
}

/// The temperature β ∈ (0, 1] at which `exp(β·logw)` keeps about `target`
/// of the particles (by effective sample size), found by bisection.
pub(crate) fn anneal_beta(logw: &[f32], target: f32) -> f32 {
    let scaled = |b: f32| -> f32 {
        let lw: Vec<f32> = logw.iter().map(|v| v * b).collect();
        normalise(&lw).map(|w| ess(&w) / w.len() as f32).unwrap_or(0.0)
    };
    if scaled(1.0) >= target {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if scaled(mid) >= target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo.max(1e-6)
}

/// Weighted standard deviation of each pose entry over a cloud.
pub(super) fn spread_of(particles: &[Particle], w: &[f32]) -> [f32; POSE_DIM] {
    let mut sd = [0.0f32; POSE_DIM];
    for k in 0..POSE_DIM {
        let m: f32 = particles.iter().zip(w).map(|(p, wi)| p.pose[k] * wi).sum();
        let v: f32 = particles.iter().zip(w).map(|(p, wi)| wi * (p.pose[k] - m).powi(2)).sum();
        sd[k] = v.max(0.0).sqrt();
    }
    sd
}
