//! The particle filter (Condensation, Isard & Blake; the seed talk's
//! "Particle Filter" slides) with optional annealing layers (Deutscher,
//! Blake & Reid): selection by systematic resampling, prediction from a
//! [`MotionPrior`](crate::prior::MotionPrior), update by a
//! [`Likelihood`](crate::likelihood::Likelihood), normalisation in log space.

pub mod loss;
pub mod sequence;
pub use crate::prior::Particle;

mod particle_filter;
mod weights;

pub use particle_filter::*;
pub use weights::*;
