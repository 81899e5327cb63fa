//! Forward kinematics on the GPU (lavapipe in CI) against its CPU mirror.

use rand::{RngExt, SeedableRng};
use sillywalk::body::{self, BodyShape, Pose, JOINT_NAMES, LIMB_NAMES, POSE_DIM, POSE_TABLE};
use sillywalk::gpu::forward_kinematics::{GpuBody, GpuForwardKinematics};
use sillywalk::gpu::{mirror, GpuContext};

fn gpu() -> Option<GpuContext> {
    sillywalk::gpu::context_or_skip()
}

/// Random valid poses: every angle uniform within its limits, the pelvis within a few metres.
fn random_poses(n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let mut p = [0.0f32; POSE_DIM];
            for (k, d) in POSE_TABLE.iter().enumerate() {
                let (lo, hi) = if k < 3 { (d.lower.max(-3.0), d.upper.min(3.0)) } else { (d.lower, d.upper) };
                p[k] = (lo + rng.random::<f32>() * (hi - lo)).clamp(lo, hi);
            }
            assert!(body::is_valid(&p));
            p
        })
        .collect()
}

#[test]
fn gpu_and_cpu_forward_kinematics_agree() {
    let Some(ctx) = gpu() else { return };
    eprintln!("adapter: {}", ctx.adapter_name());
    let mut shape = BodyShape::from_stature(1.68);
    shape.shoulder_offset[0][1] = -0.03; // an offset with every component in use
    shape.hip_offset[1][2] = 0.01;
    let poses = random_poses(4096, 7);
    let mut fk = GpuForwardKinematics::new(&ctx).unwrap();
    let gpu = fk.run(&ctx, &shape, &poses).unwrap();
    let cpu =
        mirror::forward_kinematics::forward_kinematics(&GpuBody::from_shape(&shape), bytemuck::cast_slice(&poses));
    assert_eq!(gpu.len(), poses.len());
    let mut worst = 0.0f32;
    for (i, (g, c)) in gpu.iter().zip(&cpu).enumerate() {
        for j in 0..15 {
            let d = (0..3).map(|k| (g.joints[j][k] - c.joints[j][k]).powi(2)).sum::<f32>().sqrt();
            worst = worst.max(d);
            assert!(
                d <= 1e-5,
                "pose {i}, joint {}: GPU {:?} CPU {:?} ({d} m)",
                JOINT_NAMES[j],
                g.joints[j],
                c.joints[j]
            );
        }
        for (l, name) in LIMB_NAMES.iter().enumerate() {
            for a in 0..3 {
                for k in 0..3 {
                    let d = (g.frames[3 * l + a][k] - c.frames[3 * l + a][k]).abs();
                    assert!(d <= 1e-5, "pose {i}, limb {name}: frame axis {a} differs by {d}");
                }
            }
        }
    }
    eprintln!("worst joint difference over 4096 poses: {worst:e} m");
    // Buffers are reused: a smaller batch afterwards gives the same numbers.
    let again = fk.run(&ctx, &shape, &poses[..100]).unwrap();
    assert_eq!(&again[..], &gpu[..100]);
}
