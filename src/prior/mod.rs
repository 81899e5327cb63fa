//! Motion priors (smooth, the learned walking cycle, the "textural" k-NN model of capture) and the lifting's pose distribution.
//!
//! The filter knows only the [`MotionPrior`] trait: propose a particle's
//! next state from its history. Three priors, all learned from real motion
//! capture, as the seed talk describes them: [`SmoothPrior`] ("Temporal
//! Model: Smooth Motion"), [`walking::WalkingModel`] ("Learning Temporal
//! Models", "Temporal Model: Walking") and [`textural::TexturalPrior`]
//! ("Key Idea #3").

pub mod cycles;
pub mod fourier_svd;
pub mod kdtree;
mod models;
mod motion_prior;
mod particle;
pub mod pose_parts;
mod pose_prior;
mod smooth;
pub mod textural;
pub mod walking;

pub use models::{
    one_step_error, poses_at, LearnInput, MotionModels, DEFAULT_INFLATE, MODELS_VERSION, PRIOR_RATE_TOLERANCE,
};
pub use motion_prior::MotionPrior;
pub use particle::{Particle, OLDER, STATE_LEN};
pub use pose_parts::PoseParts;
pub use pose_prior::PosePrior;
pub use smooth::{SmoothPrior, FORMAT_VERSION};
