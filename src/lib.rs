//! sillywalk: 3D articulated human motion from monocular grayscale video.
//!
//! A Bayesian particle-filter tracker after Sidenbladh & Black ("The
//! Science of Silly Walks"), with the 2D→3D lifting of Lao, Han & de With.
//! `DESIGN.md` in the repository is the map; the modules are listed lowest
//! layer first, and a module uses only those above it in this list.

pub mod assets;
pub mod body;
pub mod camera;
pub mod cues;
pub mod detect;
pub mod error;
pub mod eval;
pub mod filter;
pub mod formats;
pub mod gpu;
pub mod lab;
pub mod lift;
pub mod likelihood;
pub mod math;
pub mod mocap;
pub mod prior;
pub mod random;
pub mod synth;
pub mod video;

pub use error::{Error, Result};
