//! How the textural prior's search scales: the k-d tree's approximate
//! search against looking at every window, over databases that grow
//! tenfold. The windows are the bundled model's real ones, replicated with
//! noise where the capture runs out.

use crate::prior::kdtree::KdTree;
use crate::prior::textural::{TexturalModel, SEARCH_LEAVES};
use crate::random::normal;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::time::Instant;

/// One database size's figures.
#[derive(Debug, Clone, Serialize)]
pub struct KnnRow {
    pub windows: usize,
    pub tree_us_per_query: f64,
    pub brute_us_per_query: f64,
    /// Fraction of the true k nearest the approximate search returned.
    pub recall: f64,
    pub build_s: f64,
}

/// `size` window coordinates (row-major, `dim` each): the model's longest
/// windows, then copies of them moved by Gaussian noise of 5% of each
/// coordinate's spread.
pub fn replicated_windows(model: &TexturalModel, size: usize, seed: u64) -> (Vec<f32>, usize) {
    let lvl = model.levels.last().expect("a level");
    let dim = lvl.components.len();
    let n = lvl.next.len();
    let sd: Vec<f32> = (0..dim)
        .map(|k| {
            let m: f32 = (0..n).map(|i| lvl.coords[i * dim + k]).sum::<f32>() / n as f32;
            ((0..n).map(|i| (lvl.coords[i * dim + k] - m).powi(2)).sum::<f32>() / n as f32).sqrt()
        })
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(size * dim);
    for i in 0..size {
        let src = &lvl.coords[(i % n) * dim..(i % n + 1) * dim];
        for k in 0..dim {
            let noise = if i < n { 0.0 } else { 0.05 * sd[k] * normal(&mut rng) };
            out.push(src[k] + noise);
        }
    }
    (out, dim)
}

/// Queries: real windows moved by 10% noise (a particle near, not on, the capture).
pub fn queries(model: &TexturalModel, count: usize, seed: u64) -> Vec<Vec<f32>> {
    let lvl = model.levels.last().expect("a level");
    let (base, dim) = (&lvl.coords, lvl.components.len());
    let n = lvl.next.len();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let i = rng.random_range(0..n);
            base[i * dim..(i + 1) * dim].iter().map(|v| v + 0.1 * v.abs().max(0.1) * normal(&mut rng)).collect()
        })
        .collect()
}

/// Times both searches at each size (`k` neighbours, `count` queries).
pub fn bench_knn(
    model: &TexturalModel,
    sizes: &[usize],
    count: usize,
    progress: &mut dyn FnMut(&KnnRow),
) -> Vec<KnnRow> {
    let qs = queries(model, count, 7);
    let k = model.k;
    let mut rows = Vec::new();
    for &size in sizes {
        let (pts, dim) = replicated_windows(model, size, 3);
        let t = Instant::now();
        let tree = KdTree::build(pts, dim);
        let build_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let approx: Vec<Vec<(f32, usize)>> = qs.iter().map(|q| tree.knn(q, k, Some(SEARCH_LEAVES))).collect();
        let tree_us = t.elapsed().as_secs_f64() * 1e6 / count as f64;
        let t = Instant::now();
        let exact: Vec<Vec<(f32, usize)>> = qs.iter().map(|q| tree.brute_force(q, k)).collect();
        let brute_us = t.elapsed().as_secs_f64() * 1e6 / count as f64;
        let hits: usize =
            approx.iter().zip(&exact).map(|(a, e)| a.iter().filter(|x| e.iter().any(|y| y.1 == x.1)).count()).sum();
        let row = KnnRow {
            windows: size,
            tree_us_per_query: tree_us,
            brute_us_per_query: brute_us,
            recall: hits as f64 / (count * k) as f64,
            build_s,
        };
        progress(&row);
        rows.push(row);
    }
    rows
}
