//! CPU mirror of `shaders/forward_kinematics.wgsl`: the same bytes in
//! (`GpuBody`, poses as `f32 × POSE_DIM`), the same bytes out (`FkPose`),
//! through the one CPU forward kinematics, [`crate::body::forward_kinematics`].

use crate::body::{self, Pose, POSE_DIM};
use crate::gpu::forward_kinematics::{FkPose, GpuBody};

/// Forward kinematics of every pose, as the kernel computes it.
pub fn forward_kinematics(body: &GpuBody, poses: &[f32]) -> Vec<FkPose> {
    let shape = body.to_shape();
    poses
        .chunks_exact(POSE_DIM)
        .map(|p| {
            let pose: &Pose = p.try_into().expect("chunks_exact gives POSE_DIM values");
            let sk = body::forward_kinematics(&shape, pose);
            let mut out = FkPose { joints: [[0.0; 4]; body::NUM_JOINTS], frames: [[0.0; 4]; 3 * body::NUM_LIMBS] };
            for (o, j) in out.joints.iter_mut().zip(sk.joints.iter()) {
                *o = [j.x, j.y, j.z, 1.0];
            }
            for (l, m) in sk.limb_frames.iter().enumerate() {
                for (k, c) in [m.x_axis, m.y_axis, m.z_axis].iter().enumerate() {
                    out.frames[3 * l + k] = [c.x, c.y, c.z, 0.0];
                }
            }
            out
        })
        .collect()
}
