//! The synthetic world: motion capture rendered into grayscale video with
//! ground truth (`truth.json`), hard in the ways real video is hard:
//! cluttered real backgrounds, textured clothing, self-occlusion, sensor
//! noise, motion blur, a moving camera.
//!
//! The camera is placed around the person: `view_deg` 0 looks at the
//! person's front, 90 at their left side (their right arm then the far
//! one), 180 at their back.

pub mod render;

mod keypoints;
mod motion;
mod params;
mod scene;
mod sequence;

pub use keypoints::*;
pub use motion::*;
pub use params::*;
pub use scene::*;
pub use sequence::*;
