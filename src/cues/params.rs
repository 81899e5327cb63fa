//! What the filter bank computes: its channels, the contrast normalisation and the bank's parameters.

use serde::{Deserialize, Serialize};

/// The channels of a [`FrameCues`](super::FrameCues), per scale.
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
        ContrastNorm::factor_of(c, self.exponent(c).exp())
    }

    /// The exponent of [`Self::factor`] at `c`: (1 + tanh z)/2 = 1/(1 +
    /// e^(−2z)), the same function with one exponential.
    #[inline(always)]
    pub(crate) fn exponent(&self, c: f32) -> f32 {
        -2.0 * (self.slope * c - self.offset)
    }

    /// [`Self::factor`] at `c` from `t`, the exponential of [`Self::exponent`].
    #[inline(always)]
    pub(crate) fn factor_of(c: f32, t: f32) -> f32 {
        1.0 / ((1.0 + t) * c.max(1e-6))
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
pub(crate) const MAX_SCALE_PX: f32 = 256.0;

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
