//! Principal curves of periodic data with missing entries: the iterative
//! SVD in the Fourier domain of Ormoneit, Sidenbladh, Black & Hastie
//! ("Learning and tracking cyclic human motion", NIPS 2000).
//!
//! Every cycle is a curve sampled at `m` phases in `d` dimensions. Each
//! dimension is projected onto the first `harmonics` Fourier harmonics (so
//! every curve is periodic and smooth), the cycles' coefficient vectors are
//! approximated by their mean plus a rank-`q` basis (the SVD), transformed
//! back, and the missing entries replaced by that reconstruction; repeated
//! until the imputed values stop changing.

use crate::math::linalg::sym_eigen;
use std::f64::consts::TAU;

/// One cycle: `m × d` values (phase-major) and which were observed.
#[derive(Debug, Clone)]
pub struct CycleCurve {
    pub values: Vec<f64>,
    pub observed: Vec<bool>,
}

/// The learned curves: the mean and the principal basis curves as Fourier
/// coefficients (`(2·harmonics + 1) × d`, harmonic-major), the variance of
/// the cycles along each basis curve, and each cycle's coefficients.
#[derive(Debug, Clone)]
pub struct PeriodicBasis {
    pub harmonics: usize,
    pub dims: usize,
    pub mean: Vec<f64>,
    pub components: Vec<Vec<f64>>,
    pub variances: Vec<f64>,
    pub coefficients: Vec<Vec<f64>>,
    /// The cycles with their missing entries filled in.
    pub completed: Vec<Vec<f64>>,
    pub iterations: usize,
    /// Largest change of an imputed entry in the last iteration.
    pub last_change: f64,
}

/// Number of real Fourier coefficients per dimension.
pub(crate) fn coefficient_count(harmonics: usize) -> usize {
    2 * harmonics + 1
}

/// The real Fourier basis at phase `psi` (cycles, any real): 1/√m,
/// √(2/m)·cos(2πhψ), √(2/m)·sin(2πhψ). At the sample phases j/m the rows
/// are orthonormal, so distances between coefficient vectors are distances
/// between the low-passed curves.
pub(crate) fn basis_at(psi: f64, harmonics: usize, m: usize, out: &mut [f64]) {
    let a = (1.0 / m as f64).sqrt();
    let b = (2.0 / m as f64).sqrt();
    out[0] = a;
    for h in 1..=harmonics {
        let (s, c) = (TAU * h as f64 * psi).sin_cos();
        out[2 * h - 1] = b * c;
        out[2 * h] = b * s;
    }
}

fn forward(curve: &[f64], m: usize, d: usize, harmonics: usize, table: &[f64]) -> Vec<f64> {
    let h = coefficient_count(harmonics);
    let mut c = vec![0.0; h * d];
    for j in 0..m {
        for r in 0..h {
            let bj = table[j * h + r];
            for k in 0..d {
                c[r * d + k] += bj * curve[j * d + k];
            }
        }
    }
    c
}

fn inverse(coef: &[f64], m: usize, d: usize, harmonics: usize, table: &[f64]) -> Vec<f64> {
    let h = coefficient_count(harmonics);
    let mut x = vec![0.0; m * d];
    for j in 0..m {
        for r in 0..h {
            let bj = table[j * h + r];
            for k in 0..d {
                x[j * d + k] += bj * coef[r * d + k];
            }
        }
    }
    x
}

/// Runs the iterative SVD. `rank` is capped at one less than the number of
/// cycles. Missing entries start at the mean of the observed values at
/// that phase and dimension (or of the dimension, where no cycle saw it).
pub fn iterative_svd(
    cycles: &[CycleCurve],
    m: usize,
    d: usize,
    harmonics: usize,
    rank: usize,
    tol: f64,
    max_iter: usize,
) -> PeriodicBasis {
    assert!(2 * harmonics < m, "need more phases than 2 × harmonics");
    let n = cycles.len();
    let h = coefficient_count(harmonics);
    let mut table = vec![0.0; m * h];
    for j in 0..m {
        basis_at(j as f64 / m as f64, harmonics, m, &mut table[j * h..(j + 1) * h]);
    }
    // Start values for the missing entries: the mean of the observed
    // values at that phase and dimension, else of that dimension (one pass).
    let (mut sum, mut cnt) = (vec![0.0f64; m * d], vec![0usize; m * d]);
    for c in cycles {
        for e in 0..m * d {
            if c.observed[e] {
                sum[e] += c.values[e];
                cnt[e] += 1;
            }
        }
    }
    let dim_mean: Vec<f64> = (0..d)
        .map(|k| {
            let (s, n) = (0..m).fold((0.0, 0usize), |(s, n), j| (s + sum[j * d + k], n + cnt[j * d + k]));
            if n > 0 {
                s / n as f64
            } else {
                0.0
            }
        })
        .collect();
    let mut x: Vec<Vec<f64>> = cycles.iter().map(|c| c.values.clone()).collect();
    for (xi, c) in x.iter_mut().zip(cycles) {
        for e in 0..m * d {
            if !c.observed[e] {
                xi[e] = if cnt[e] > 0 { sum[e] / cnt[e] as f64 } else { dim_mean[e % d] };
            }
        }
    }
    let q = rank.min(n.saturating_sub(1));
    let mut result = None;
    let mut last_change = f64::INFINITY;
    let mut iterations = 0;
    for it in 0..max_iter.max(1) {
        iterations = it + 1;
        let coefs: Vec<Vec<f64>> = x.iter().map(|c| forward(c, m, d, harmonics, &table)).collect();
        let len = h * d;
        let mut mean = vec![0.0; len];
        for c in &coefs {
            for (a, b) in mean.iter_mut().zip(c) {
                *a += b / n as f64;
            }
        }
        let z: Vec<Vec<f64>> = coefs.iter().map(|c| c.iter().zip(&mean).map(|(a, b)| a - b).collect()).collect();
        // The SVD through the small n×n Gram matrix of the centred cycles.
        let mut gram = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                let s: f64 = z[i].iter().zip(&z[j]).map(|(a, b)| a * b).sum();
                gram[i * n + j] = s;
                gram[j * n + i] = s;
            }
        }
        let (vals, vecs) = sym_eigen(&gram, n);
        let mut components = Vec::new();
        let mut variances = Vec::new();
        for k in 0..q {
            if vals[k] <= 1e-12 * vals[0].max(1e-300) {
                break;
            }
            let s = vals[k].sqrt();
            let v: Vec<f64> = (0..len).map(|e| (0..n).map(|i| vecs[k][i] * z[i][e]).sum::<f64>() / s).collect();
            components.push(v);
            variances.push(vals[k] / n as f64);
        }
        let coefficients: Vec<Vec<f64>> = z
            .iter()
            .map(|zi| components.iter().map(|v| zi.iter().zip(v).map(|(a, b)| a * b).sum()).collect())
            .collect();
        let mut change = 0.0f64;
        for (i, c) in cycles.iter().enumerate() {
            let mut rec = mean.clone();
            for (v, a) in components.iter().zip(&coefficients[i]) {
                for (r, ve) in rec.iter_mut().zip(v) {
                    *r += a * ve;
                }
            }
            let back = inverse(&rec, m, d, harmonics, &table);
            for e in 0..m * d {
                if !c.observed[e] {
                    change = change.max((back[e] - x[i][e]).abs());
                    x[i][e] = back[e];
                }
            }
        }
        last_change = change;
        result = Some((mean, components, variances, coefficients));
        if change <= tol {
            break;
        }
    }
    let (mean, components, variances, coefficients) = result.expect("at least one iteration");
    PeriodicBasis {
        harmonics,
        dims: d,
        mean,
        components,
        variances,
        coefficients,
        completed: x,
        iterations,
        last_change,
    }
}

impl PeriodicBasis {
    /// The coefficients of a complete cycle (`m × d` values) along this
    /// basis: its Fourier coefficients, less the mean, onto each component.
    pub fn project(&self, curve: &[f64], m: usize) -> Vec<f64> {
        let h = coefficient_count(self.harmonics);
        let mut table = vec![0.0; m * h];
        for j in 0..m {
            basis_at(j as f64 / m as f64, self.harmonics, m, &mut table[j * h..(j + 1) * h]);
        }
        let c = forward(curve, m, self.dims, self.harmonics, &table);
        self.components
            .iter()
            .map(|v| v.iter().zip(c.iter().zip(&self.mean)).map(|(a, (x, mu))| a * (x - mu)).sum())
            .collect()
    }
}
