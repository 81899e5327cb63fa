//! One typed, validated reader and one atomic writer per file format: truth.json, poses.json, joints2d.json.

mod check;
pub mod joints2d;
pub mod poses;
pub mod truth;

pub use joints2d::Frame2d;
pub use poses::{PoseFrame, PosesFile};
pub use truth::{Truth, TruthFrame};
