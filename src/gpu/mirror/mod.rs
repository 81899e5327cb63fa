//! CPU mirrors of the kernels in `shaders/`, one a file with the kernel's
//! name, reading and writing the same bytes, so that a GPU result can be
//! compared with the CPU's pose by pose.

pub mod forward_kinematics;
pub mod likelihood;
