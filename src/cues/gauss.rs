//! Separable Gaussian and Gaussian-derivative convolution with replicated
//! borders, the building block of the filter bank. Kernels are sampled
//! and then corrected so that they are exact on polynomials: the smoothing
//! kernel sums to 1, the first derivative of `x` is 1, the second
//! derivative of `x²/2` is 1. Rows are processed in parallel, and the loops
//! run over whole rows so that they vectorise.

use rayon::prelude::*;

/// Half-kernels (taps 0..=radius) of G, G' and G'' at one σ. The full
/// kernels are even (G, G'') or odd (G') about tap 0, used as correlation
/// `out[x] = Σ_j k[j] · in[x + j]`.
#[derive(Debug, Clone)]
pub struct Kernels {
    pub radius: usize,
    pub g: Vec<f32>,
    pub d: Vec<f32>,
    pub dd: Vec<f32>,
}

impl Kernels {
    /// The three kernels at σ, truncated at 4σ (relative tail below 4e-4).
    pub fn new(sigma: f32) -> Self {
        let radius = (4.0 * sigma).ceil().max(1.0) as usize;
        let s2 = (sigma * sigma) as f64;
        let g: Vec<f64> = (0..=radius).map(|j| (-((j * j) as f64) / (2.0 * s2)).exp()).collect();
        let sum_g = g[0] + 2.0 * g[1..].iter().sum::<f64>();
        let g: Vec<f64> = g.iter().map(|v| v / sum_g).collect();
        // G' (as correlation: +j/σ² g, odd), scaled so that Σ j·k[j] over the full kernel = 1.
        let d: Vec<f64> = (0..=radius).map(|j| j as f64 / s2 * g[j]).collect();
        let m1: f64 = 2.0 * (1..=radius).map(|j| j as f64 * d[j]).sum::<f64>();
        let d: Vec<f64> = d.iter().map(|v| v / m1).collect();
        // G'' (even): zero sum, and Σ j²/2 · k[j] = 1.
        let mut dd: Vec<f64> = (0..=radius).map(|j| ((j * j) as f64 / s2 - 1.0) / s2 * g[j]).collect();
        let sum_dd = dd[0] + 2.0 * dd[1..].iter().sum::<f64>();
        for (j, v) in dd.iter_mut().enumerate() {
            *v -= sum_dd * g[j]; // remove the DC part along the Gaussian
        }
        let m2: f64 = (1..=radius).map(|j| (j * j) as f64 * dd[j]).sum::<f64>(); // = Σ_full j²/2 k
        let dd: Vec<f64> = dd.iter().map(|v| v / m2).collect();
        let f = |v: Vec<f64>| v.into_iter().map(|x| x as f32).collect();
        Kernels { radius, g: f(g), d: f(d), dd: f(dd) }
    }

    /// The smoothing kernel alone.
    pub fn smoothing(sigma: f32) -> Vec<f32> {
        Kernels::new(sigma).g
    }
}

fn padded_row(src: &[f32], r: usize, buf: &mut Vec<f32>) {
    let w = src.len();
    buf.clear();
    buf.extend(std::iter::repeat_n(src[0], r));
    buf.extend_from_slice(src);
    buf.extend(std::iter::repeat_n(src[w - 1], r));
}

/// Horizontal passes of G, G' and G'' over every row at once.
pub(crate) fn horizontal3(
    src: &[f32],
    w: usize,
    _h: usize,
    k: &Kernels,
    og: &mut [f32],
    od: &mut [f32],
    odd: &mut [f32],
) {
    let r = k.radius;
    og.par_chunks_mut(w).zip(od.par_chunks_mut(w)).zip(odd.par_chunks_mut(w)).zip(src.par_chunks(w)).for_each_init(
        Vec::new,
        |buf, (((g, d), dd), row)| {
            padded_row(row, r, buf);
            let p = &buf[..];
            let c = &p[r..r + w];
            for x in 0..w {
                g[x] = k.g[0] * c[x];
                d[x] = 0.0;
                dd[x] = k.dd[0] * c[x];
            }
            for j in 1..=r {
                let (a, b) = (&p[r + j..r + j + w], &p[r - j..r - j + w]);
                let (kg, kd, kdd) = (k.g[j], k.d[j], k.dd[j]);
                for x in 0..w {
                    let s = a[x] + b[x];
                    g[x] += kg * s;
                    d[x] += kd * (a[x] - b[x]);
                    dd[x] += kdd * s;
                }
            }
        },
    );
}

fn row(src: &[f32], w: usize, h: usize, y: isize) -> &[f32] {
    let y = y.clamp(0, h as isize - 1) as usize;
    &src[y * w..(y + 1) * w]
}

/// Vertical passes of G, G' and G'' of one image.
pub(crate) fn vertical3(src: &[f32], w: usize, h: usize, k: &Kernels, og: &mut [f32], od: &mut [f32], odd: &mut [f32]) {
    let r = k.radius as isize;
    og.par_chunks_mut(w).zip(od.par_chunks_mut(w)).zip(odd.par_chunks_mut(w)).enumerate().for_each(
        |(y, ((g, d), dd))| {
            let y = y as isize;
            let c = row(src, w, h, y);
            for x in 0..w {
                g[x] = k.g[0] * c[x];
                d[x] = 0.0;
                dd[x] = k.dd[0] * c[x];
            }
            for j in 1..=r {
                let (a, b) = (row(src, w, h, y + j), row(src, w, h, y - j));
                let ju = j as usize;
                let (kg, kd, kdd) = (k.g[ju], k.d[ju], k.dd[ju]);
                for x in 0..w {
                    let s = a[x] + b[x];
                    g[x] += kg * s;
                    d[x] += kd * (a[x] - b[x]);
                    dd[x] += kdd * s;
                }
            }
        },
    );
}

/// Vertical passes of G and G' of one image.
pub(crate) fn vertical2(src: &[f32], w: usize, h: usize, k: &Kernels, og: &mut [f32], od: &mut [f32]) {
    let r = k.radius as isize;
    og.par_chunks_mut(w).zip(od.par_chunks_mut(w)).enumerate().for_each(|(y, (g, d))| {
        let y = y as isize;
        let c = row(src, w, h, y);
        for x in 0..w {
            g[x] = k.g[0] * c[x];
            d[x] = 0.0;
        }
        for j in 1..=r {
            let (a, b) = (row(src, w, h, y + j), row(src, w, h, y - j));
            let ju = j as usize;
            let (kg, kd) = (k.g[ju], k.d[ju]);
            for x in 0..w {
                g[x] += kg * (a[x] + b[x]);
                d[x] += kd * (a[x] - b[x]);
            }
        }
    });
}

/// Vertical pass of one even kernel.
pub(crate) fn vertical1(src: &[f32], w: usize, h: usize, k: &[f32], out: &mut [f32]) {
    let r = (k.len() - 1) as isize;
    out.par_chunks_mut(w).enumerate().for_each(|(y, o)| {
        let y = y as isize;
        let c = row(src, w, h, y);
        for x in 0..w {
            o[x] = k[0] * c[x];
        }
        for j in 1..=r {
            let (a, b) = (row(src, w, h, y + j), row(src, w, h, y - j));
            let kj = k[j as usize];
            for x in 0..w {
                o[x] += kj * (a[x] + b[x]);
            }
        }
    });
}

/// Horizontal pass of one even kernel.
fn horizontal1(src: &[f32], w: usize, k: &[f32], out: &mut [f32]) {
    let r = k.len() - 1;
    out.par_chunks_mut(w).zip(src.par_chunks(w)).for_each_init(Vec::new, |buf, (o, row)| {
        padded_row(row, r, buf);
        let p = &buf[..];
        for x in 0..w {
            o[x] = k[0] * p[r + x];
        }
        for j in 1..=r {
            let (a, b) = (&p[r + j..r + j + w], &p[r - j..r - j + w]);
            for x in 0..w {
                o[x] += k[j] * (a[x] + b[x]);
            }
        }
    });
}

/// Smooths an image in place with an even kernel (`tmp` is scratch of the same size).
pub fn smooth(img: &mut [f32], w: usize, h: usize, k: &[f32], tmp: &mut [f32]) {
    horizontal1(img, w, k, tmp);
    vertical1(tmp, w, h, k, img);
}

/// Radius of each of three box passes approximating G_σ (Wells 1986: three
/// boxes of width `w` have variance `3·(w² − 1)/12`, so `w = √(4σ² + 1)`).
pub(crate) fn box_radius(sigma: f32) -> usize {
    let w = (4.0 * sigma * sigma + 1.0).sqrt();
    (((w - 1.0) / 2.0).round() as usize).max(1)
}

/// Smooths in place by three box passes each way: an approximation of G_σ
/// whose cost does not grow with σ, used for the wide contrast windows.
pub fn box_smooth(img: &mut [f32], w: usize, h: usize, sigma: f32, tmp: &mut [f32]) {
    let r = box_radius(sigma);
    let inv = 1.0 / (2 * r + 1) as f32;
    for _ in 0..3 {
        // Rows: a running sum along each row, with replicated borders.
        img.par_chunks_mut(w).for_each_init(Vec::new, |buf: &mut Vec<f32>, row| {
            padded_row(row, r + 1, buf);
            let p = &buf[..];
            let mut acc: f32 = p[1..2 * r + 2].iter().sum();
            for x in 0..w {
                row[x] = acc * inv;
                acc += p[x + 2 * r + 2] - p[x + 1];
            }
        });
        // Columns: a running sum of whole rows, vectorised across x.
        tmp.copy_from_slice(img);
        let mut acc = vec![0.0f32; w];
        for j in -(r as isize)..=(r as isize) {
            let src = row(tmp, w, h, j);
            for x in 0..w {
                acc[x] += src[x];
            }
        }
        for y in 0..h as isize {
            let out = &mut img[y as usize * w..(y as usize + 1) * w];
            for x in 0..w {
                out[x] = acc[x] * inv;
            }
            let (add, sub) = (row(tmp, w, h, y + r as isize + 1), row(tmp, w, h, y - r as isize));
            for x in 0..w {
                acc[x] += add[x] - sub[x];
            }
        }
    }
}
