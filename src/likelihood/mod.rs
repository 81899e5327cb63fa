//! The learned likelihood: p_on / p_off of steered filter responses
//! (Sidenbladh & Black, ICCV 2001), and the CPU reference of the
//! per-particle log-likelihood that `shaders/likelihood.wgsl` mirrors.
//!
//! For a pose: forward kinematics → each limb's cone outline (its two
//! image boundary lines) and axis → sample points at a fixed spacing in
//! pixels → steered responses by bilinear sampling → `log p_on − log p_off`
//! read from learned tables → mixed with the occlusion term
//! `p = q·p_on + (1 − q)·p_off` (so a point contributes `ln(q·r + 1 − q)`,
//! `r = p_on/p_off`) → summed over points, cues and limbs.
//!
//! Every step is continuous in the pose so that GPU and CPU agree and the
//! filter sees a smooth surface: the last sample point of a line enters
//! with the fractional part of its length as weight, points fade out over
//! the last 2 px of the image, occlusion is a 1 px / 3 cm soft step, the
//! outline of a limb turning end-on fades with `√(1 − c²)`, the ridge scale
//! blends between the two scales nearest the limb's width, and tables are
//! read by linear interpolation between bin centres.

pub mod train;

mod evaluate;
mod model;
mod views;

pub use evaluate::*;
pub use model::*;
pub use views::*;
