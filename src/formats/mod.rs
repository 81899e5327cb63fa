//! One typed, validated reader per file format (and one atomic writer for those sillywalk writes): truth.json, poses.json, joints2d.json, keypoint files, calibrations.

pub mod calib;
mod check;
pub mod joints2d;
pub mod keypoints;
pub mod poses;
pub mod truth;

pub use calib::Calibration;
pub use joints2d::Frame2d;
pub use poses::{PoseFrame, PosesFile};
pub use truth::{Truth, TruthFrame};
