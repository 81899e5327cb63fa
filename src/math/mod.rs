//! Small linear algebra, angle wrapping and the error measures (MPJPE, Procrustes).

mod angles;
pub mod linalg;
mod metrics;

pub use angles::wrap_angle;
pub use linalg::{solve_spd, sym_eigen};
pub use metrics::{median, mpjpe, procrustes_align, procrustes_mpjpe, root_aligned_mpjpe};
