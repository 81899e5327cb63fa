//! 2D joints → 3D skeleton under a scaled orthographic camera (Lao, Han &
//! de With): the scale from the arm and leg segments (eqs. 3–4), each
//! segment's relative depth (eq. 2) with its sign chosen automatically, the
//! temporal filter between key frames (eq. 5) and trajectory smoothing.
//!
//! The lifted skeleton lives in the camera's axes, y up: x = u/s,
//! y = −v/s, z toward the camera (so depth away from it is −z).

pub use crate::formats::joints2d::Frame2d;

mod fit;
mod options;
mod own_body;
mod perspective;
mod place;
mod scale;
mod sequence;
mod signs;
mod start;

pub use fit::*;
pub use options::*;
pub use own_body::*;
pub use perspective::*;
pub use place::*;
pub use scale::*;
pub use sequence::*;
pub use signs::*;
pub use start::*;
