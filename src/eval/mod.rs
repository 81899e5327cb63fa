//! Measuring a track against a truth (or another track): metrics per frame and joint, the error plot.

mod plot;
mod reprojection;
mod sequence;

pub use plot::{plot, write_plot, Series};
pub use reprojection::{reprojection, Reprojection};
pub use sequence::{
    against_keypoints, compare, evaluate, limb_length_cv_pct, root_relative_acceleration_mm, CompareReport, EvalReport,
    KeypointReport, DEPTH_SIGN_MIN_M, KEYPOINT_MIN_CONFIDENCE,
};
