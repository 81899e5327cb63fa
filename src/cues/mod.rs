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

pub mod gauss;
pub use crate::video::{load_gray, read_frame_dir, GrayImage};

mod bank;
mod params;
mod sample;

pub use bank::*;
pub use gauss::Isa;
pub use params::*;
pub use sample::*;
