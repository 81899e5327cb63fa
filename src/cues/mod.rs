//! Image cues: the steered filter bank the likelihood looks through.
//!
//! Scale-normalised Gaussian derivatives (Lindeberg) at a set of scales,
//! by exact separable convolution; the basis responses `fx, fy, fxx, fxy,
//! fyy` are stored, and steering to a limb's orientation happens where the
//! likelihood samples ([`steer_edge`], [`steer_ridge`]). Local contrast
//! normalisation (Sidenbladh & Black's tanh form) is applied to the basis,
//! which steering, being linear, commutes with. The smoothed frame at each
//! scale is kept for the motion (brightness constancy) cue.
//!
//! Image axes: x = u to the right, y = v down; a pixel `(i, j)` covers
//! `[i, i+1) × [j, j+1)`, so its centre is at `(i + 0.5, j + 0.5)`.
//! Orientation θ of a limb is measured from +u toward +v (clockwise on the
//! screen); its direction is `d = (cos θ, sin θ)` and its normal
//! `n = (sin θ, −cos θ)`.

pub mod frames;
pub mod gauss;

pub use frames::{load_gray, read_frame_dir, GrayImage};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The channels of a [`FrameCues`], per scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u32)]
pub enum Channel {
    /// σ^γe ∂I/∂u, contrast-normalised.
    Fx = 0,
    /// σ^γe ∂I/∂v, contrast-normalised.
    Fy = 1,
    /// σ^2γr ∂²I/∂u², contrast-normalised.
    Fxx = 2,
    /// σ^2γr ∂²I/∂u∂v, contrast-normalised.
    Fxy = 3,
    /// σ^2γr ∂²I/∂v², contrast-normalised.
    Fyy = 4,
    /// The frame smoothed by G_σ (grey levels 0..1), for the motion cue.
    Smooth = 5,
}

/// Number of channels per scale.
pub const NUM_CHANNELS: usize = 6;

/// Every channel, in index order.
pub const CHANNELS: [Channel; NUM_CHANNELS] =
    [Channel::Fx, Channel::Fy, Channel::Fxx, Channel::Fxy, Channel::Fyy, Channel::Smooth];

/// Local contrast normalisation of the seed talk ("Contrast
/// Normalization", after Lee, Mumford & Huang): a response `f` where the
/// local contrast is `c` becomes `f · (1 + tanh(slope·c − offset)) / (2c)`,
/// so that strong edges are divided by their contrast while weak, noisy
/// ones are damped. `c` is the Gaussian-weighted RMS of the response
/// magnitude in a window of `window × σ` (a three-box approximation of a
/// Gaussian of that σ). The likelihood fits `slope` and
/// `offset` by maximising the Bhattacharyya distance of p_on and p_off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContrastNorm {
    pub slope: f32,
    pub offset: f32,
    pub window: f32,
}

impl Default for ContrastNorm {
    fn default() -> Self {
        ContrastNorm { slope: 40.0, offset: 1.0, window: 2.0 }
    }
}

impl ContrastNorm {
    /// The factor a response is multiplied by where the local contrast is `c`.
    pub fn factor(&self, c: f32) -> f32 {
        // (1 + tanh z)/2 = 1/(1 + e^(−2z)): the same function, one exp.
        let z = self.slope * c - self.offset;
        1.0 / ((1.0 + (-2.0 * z).exp()) * c.max(1e-6))
    }
}

/// Parameters of the filter bank.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CueParams {
    /// Gaussian scales σ in pixels.
    pub scales: Vec<f32>,
    /// γ of the first-order normalisation σ^γ (1: a step edge gives the same
    /// response at every scale).
    pub edge_gamma: f32,
    /// γ of the second-order normalisation σ^2γ (Lindeberg's 3/4 for ridges:
    /// a bar of width w peaks at σ = w/√6).
    pub ridge_gamma: f32,
    /// Contrast normalisation, or none (raw normalised derivatives).
    pub norm: Option<ContrastNorm>,
}

/// The largest filter scale σ, pixels.
pub const MAX_SCALE_PX: f32 = 256.0;

impl CueParams {
    /// What the filter bank assumes: 1 to 16 increasing scales from 0.3 to
    /// 256 pixels, finite normalisation exponents, a positive contrast window.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let n = self.scales.len();
        let increasing = self.scales.windows(2).all(|w| w[0] < w[1]);
        if !(1..=16).contains(&n) || !increasing || self.scales.iter().any(|s| !(0.3..=MAX_SCALE_PX).contains(s)) {
            return Err(format!("scales: 1 to 16 increasing values from 0.3 to {MAX_SCALE_PX} pixels"));
        }
        if ![self.edge_gamma, self.ridge_gamma].iter().all(|g| (0.0..=2.0).contains(g)) {
            return Err("edge_gamma and ridge_gamma: numbers from 0 to 2".into());
        }
        if let Some(c) = &self.norm {
            if !(c.slope.is_finite() && c.offset.is_finite() && c.slope.abs() <= 1e6 && c.offset.abs() <= 1e6) {
                return Err("norm: slope and offset must be finite".into());
            }
            if !(c.window.is_finite() && c.window > 0.0 && c.window <= MAX_SCALE_PX) {
                return Err(format!("norm.window: a positive number up to {MAX_SCALE_PX} pixels"));
            }
        }
        Ok(())
    }
}

impl Default for CueParams {
    fn default() -> Self {
        CueParams {
            scales: vec![1.0, 2.0, 4.0, 8.0],
            edge_gamma: 1.0,
            ridge_gamma: 0.75,
            norm: Some(ContrastNorm::default()),
        }
    }
}

impl CueParams {
    /// Raw scale-normalised derivatives, without contrast normalisation.
    pub fn unnormalised(scales: Vec<f32>) -> Self {
        CueParams { scales, norm: None, ..Default::default() }
    }
}

/// Where one channel × scale image lies in [`FrameCues::data`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlaneIndex {
    /// Offset in f32 elements.
    pub offset: u32,
    pub width: u32,
    pub height: u32,
}

/// One frame's responses: planar f32 images in one contiguous buffer, with
/// an index of (channel, scale) → offset, width, height. These bytes are
/// what the GPU samples.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameCues {
    /// Unique per computed frame (so a GPU upload can be reused while the frame stays).
    pub id: u64,
    pub width: u32,
    pub height: u32,
    pub scales: Vec<f32>,
    /// `index[scale * NUM_CHANNELS + channel]`.
    pub index: Vec<PlaneIndex>,
    pub data: Vec<f32>,
}

impl FrameCues {
    /// Runs the filter bank on a grayscale frame (grey levels 0..1), using all cores.
    pub fn compute(img: &GrayImage, params: &CueParams) -> FrameCues {
        let (w, h) = (img.width as usize, img.height as usize);
        let plane = w * h;
        let n = params.scales.len() * NUM_CHANNELS;
        let mut data = vec![0.0f32; n * plane];
        let mut index = Vec::with_capacity(n);
        for i in 0..n {
            index.push(PlaneIndex { offset: (i * plane) as u32, width: w as u32, height: h as u32 });
        }
        data.par_chunks_mut(NUM_CHANNELS * plane).zip(params.scales.par_iter()).for_each(|(out, &sigma)| {
            scale_planes(img, sigma, params, out);
        });
        FrameCues { id: next_id(), width: img.width, height: img.height, scales: params.scales.clone(), index, data }
    }

    /// The image of one channel at one scale (by scale index).
    pub fn plane(&self, channel: Channel, scale: usize) -> (&[f32], PlaneIndex) {
        let ix = self.index[scale * NUM_CHANNELS + channel as usize];
        let start = ix.offset as usize;
        (&self.data[start..start + (ix.width * ix.height) as usize], ix)
    }

    /// Bilinear sample of a channel at image point (u, v) (pixel centres at
    /// +0.5). `None` outside the image: beyond the outermost pixel centres
    /// no sample is made up.
    pub fn sample(&self, channel: Channel, scale: usize, u: f32, v: f32) -> Option<f32> {
        let (p, ix) = self.plane(channel, scale);
        bilinear(p, ix.width, ix.height, u, v)
    }

    /// Several channels of one scale at one point, sharing the bilinear
    /// weights (all planes of a frame have one size). `None` outside.
    pub fn sample_channels<const N: usize>(
        &self,
        channels: [Channel; N],
        scale: usize,
        u: f32,
        v: f32,
    ) -> Option<[f32; N]> {
        let first = self.index[scale * NUM_CHANNELS];
        let (i00, i01, i10, i11, fx, fy) = bilinear_weights(first.width, first.height, u, v)?;
        Some(channels.map(|c| {
            let p = &self.data[self.index[scale * NUM_CHANNELS + c as usize].offset as usize..];
            let top = p[i00] + fx * (p[i01] - p[i00]);
            let bot = p[i10] + fx * (p[i11] - p[i10]);
            top + fy * (bot - top)
        }))
    }

    /// `[fx, fy]` at a point (the edge cue's basis).
    pub fn edge_basis(&self, scale: usize, u: f32, v: f32) -> Option<[f32; 2]> {
        self.sample_channels([Channel::Fx, Channel::Fy], scale, u, v)
    }

    /// `[fxx, fxy, fyy]` at a point (the ridge cue's basis).
    pub fn ridge_basis(&self, scale: usize, u: f32, v: f32) -> Option<[f32; 3]> {
        self.sample_channels([Channel::Fxx, Channel::Fxy, Channel::Fyy], scale, u, v)
    }

    /// The five basis responses at a point, `[fx, fy, fxx, fxy, fyy]`.
    pub fn basis(&self, scale: usize, u: f32, v: f32) -> Option<[f32; 5]> {
        let mut b = [0.0; 5];
        for (k, c) in CHANNELS[..5].iter().enumerate() {
            b[k] = self.sample(*c, scale, u, v)?;
        }
        Some(b)
    }

    /// The scale index nearest (in log σ) to `sigma`.
    pub fn nearest_scale(&self, sigma: f32) -> usize {
        let mut best = 0;
        for (i, s) in self.scales.iter().enumerate() {
            if (s.ln() - sigma.ln()).abs() < (self.scales[best].ln() - sigma.ln()).abs() {
                best = i;
            }
        }
        best
    }
}

/// A fresh frame id (never 0).
pub fn next_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The four pixel indices and two weights of a bilinear read at (u, v):
/// inside the square of the outermost pixel centres `[0.5, w − 0.5] ×
/// [0.5, h − 0.5]` only, else `None`.
pub fn bilinear_weights(w: u32, h: u32, u: f32, v: f32) -> Option<(usize, usize, usize, usize, f32, f32)> {
    let x = u - 0.5;
    let y = v - 0.5;
    let (wf, hf) = ((w - 1) as f32, (h - 1) as f32);
    if !(x >= 0.0 && y >= 0.0 && x <= wf && y <= hf) {
        return None;
    }
    // The last row/column: step back one so that x1 stays inside, with fx = 1.
    let x0 = (x.floor() as u32).min(w.saturating_sub(2));
    let y0 = (y.floor() as u32).min(h.saturating_sub(2));
    let fx = x - x0 as f32;
    let fy = y - y0 as f32;
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let at = |xx: u32, yy: u32| (yy * w + xx) as usize;
    Some((at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1), fx, fy))
}

/// Bilinear interpolation with explicit borders (see [`bilinear_weights`]).
pub fn bilinear(p: &[f32], w: u32, h: u32, u: f32, v: f32) -> Option<f32> {
    let (i00, i01, i10, i11, fx, fy) = bilinear_weights(w, h, u, v)?;
    let top = p[i00] + fx * (p[i01] - p[i00]);
    let bot = p[i10] + fx * (p[i11] - p[i10]);
    Some(top + fy * (bot - top))
}

/// The edge response steered to orientation θ (seed talk, "Edge filters"):
/// `f_e = sin θ · fx − cos θ · fy`, the derivative along the normal
/// `n = (sin θ, −cos θ)`: largest for θ along an edge, zero across it.
pub fn steer_edge(b: &[f32; 5], theta: f32) -> f32 {
    let (s, c) = theta.sin_cos();
    steer_edge_dir(b, c, s)
}

/// [`steer_edge`] for the direction `(cos θ, sin θ)` given as a unit
/// vector, from `[fx, fy]` (the first two basis responses).
pub fn steer_edge_dir(b: &[f32], c: f32, s: f32) -> f32 {
    s * b[0] - c * b[1]
}

/// The ridge response steered to θ (seed talk, "Ridge Features"):
/// `f_r = |sin²θ fxx + cos²θ fyy − 2 sinθ cosθ fxy| − |cos²θ fxx + sin²θ fyy + 2 sinθ cosθ fxy|`,
/// i.e. |second derivative across (along n)| − |second derivative along d|,
/// with the signs that follow from n = (sin θ, −cos θ), d = (cos θ, sin θ)
/// in u-right, v-down axes.
pub fn steer_ridge(b: &[f32; 5], theta: f32) -> f32 {
    let (s, c) = theta.sin_cos();
    steer_ridge_dir(&b[2..], c, s)
}

/// [`steer_ridge`] for the direction `(cos θ, sin θ)` given as a unit
/// vector, from `[fxx, fxy, fyy]`.
pub fn steer_ridge_dir(h: &[f32], c: f32, s: f32) -> f32 {
    let (fxx, fxy, fyy) = (h[0], h[1], h[2]);
    let across = s * s * fxx + c * c * fyy - 2.0 * s * c * fxy;
    let along = c * c * fxx + s * s * fyy + 2.0 * s * c * fxy;
    across.abs() - along.abs()
}

/// The six planes of one scale: derivatives by separable convolution with
/// sampled Gaussian-derivative kernels (3 horizontal passes, 6 vertical),
/// then scale normalisation and contrast normalisation.
fn scale_planes(img: &GrayImage, sigma: f32, params: &CueParams, out: &mut [f32]) {
    let (w, h) = (img.width as usize, img.height as usize);
    let plane = w * h;
    let k = gauss::Kernels::new(sigma);
    let mut hg = vec![0.0f32; plane];
    let mut hd = vec![0.0f32; plane];
    let mut hdd = vec![0.0f32; plane];
    gauss::horizontal3(&img.data, w, h, &k, &mut hg, &mut hd, &mut hdd);
    let (fx, rest) = out.split_at_mut(plane);
    let (fy, rest) = rest.split_at_mut(plane);
    let (fxx, rest) = rest.split_at_mut(plane);
    let (fxy, rest) = rest.split_at_mut(plane);
    let (fyy, smooth) = rest.split_at_mut(plane);
    gauss::vertical3(&hg, w, h, &k, smooth, fy, fyy);
    gauss::vertical2(&hd, w, h, &k, fx, fxy);
    gauss::vertical1(&hdd, w, h, &k.g, fxx);
    let se = sigma.powf(params.edge_gamma);
    let sr = sigma.powf(2.0 * params.ridge_gamma);
    fx.iter_mut().chain(fy.iter_mut()).for_each(|v| *v *= se);
    fxx.iter_mut().chain(fxy.iter_mut()).chain(fyy.iter_mut()).for_each(|v| *v *= sr);
    if let Some(norm) = params.norm {
        // Local contrast: windowed RMS of the gradient (edges) and of the
        // Hessian's Frobenius norm (ridges), at this scale.
        let mut e2 = vec![0.0f32; plane];
        let mut r2 = vec![0.0f32; plane];
        e2.par_chunks_mut(w).zip(r2.par_chunks_mut(w)).enumerate().for_each(|(y, (e, r))| {
            let o = y * w;
            for x in 0..w {
                let i = o + x;
                e[x] = fx[i] * fx[i] + fy[i] * fy[i];
                r[x] = fxx[i] * fxx[i] + 2.0 * fxy[i] * fxy[i] + fyy[i] * fyy[i];
            }
        });
        let mut tmp = vec![0.0f32; plane];
        // The window is wide (2σ by default: 129 taps at σ = 8), so it is
        // smoothed by three box passes, whose cost does not grow with σ.
        gauss::box_smooth(&mut e2, w, h, norm.window * sigma, &mut tmp);
        gauss::box_smooth(&mut r2, w, h, norm.window * sigma, &mut tmp);
        let rows = fx.par_chunks_mut(w).zip(fy.par_chunks_mut(w)).zip(fxx.par_chunks_mut(w));
        rows.zip(fxy.par_chunks_mut(w)).zip(fyy.par_chunks_mut(w)).enumerate().for_each(
            |(y, ((((fx, fy), fxx), fxy), fyy))| {
                for x in 0..w {
                    let fe = norm.factor(e2[y * w + x].max(0.0).sqrt());
                    fx[x] *= fe;
                    fy[x] *= fe;
                    let fr = norm.factor(r2[y * w + x].max(0.0).sqrt());
                    fxx[x] *= fr;
                    fxy[x] *= fr;
                    fyy[x] *= fr;
                }
            },
        );
    }
}
