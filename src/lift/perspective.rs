//! Perspective lifting in a known camera: each joint on its pixel's ray at
//! its segment's length from its parent (of the two points, the nearer or
//! the farther by the depth sign the orthographic step chose), the pelvis
//! at the depth its scale implies (`fx / s`).

use super::{fill_missing, Frame2d, Lifted};
use crate::body::{JOINT_PARENT, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::mocap::retarget::Retargeter;
use glam::{Vec2, Vec3};

/// The nearest a joint may come to the camera, metres.
const MIN_DEPTH_M: f32 = 0.1;

/// One frame's joints, camera axes (x right, y down, z forward), metres.
pub fn on_rays(
    f: &Frame2d,
    cam: &PinholeCamera,
    root_depth: f32,
    len: &[f32; NUM_JOINTS],
    signs: &[i8; NUM_JOINTS],
) -> [Vec3; NUM_JOINTS] {
    let ray = |p: Vec2| Vec3::new((p.x - cam.cx) / cam.fx, (p.y - cam.cy) / cam.fy, 1.0).normalize();
    let mut out = [Vec3::ZERO; NUM_JOINTS];
    let r0 = ray(f.joints[0]);
    out[0] = r0 * (root_depth / r0.z);
    for j in 1..NUM_JOINTS {
        let parent = out[JOINT_PARENT[j].expect("every joint but the pelvis has a parent")];
        let d = ray(f.joints[j]);
        // |t·d − P|² = L²: t = d·P ± √((d·P)² − |P|² + L²); where the ray
        // passes farther than L from the parent, its nearest point.
        let b = d.dot(parent);
        let disc = b * b - parent.length_squared() + len[j] * len[j];
        let t = if disc > 0.0 { b + signs[j] as f32 * disc.sqrt() } else { b };
        out[j] = d * t.max(MIN_DEPTH_M);
    }
    out
}

/// A lifted sequence rebuilt in perspective through `cam` (whose pixels
/// the frames' are), with the lifting's signs and scales and the lengths
/// `len`; joints in the lifting's axes (x right, y up, z toward the camera).
pub fn in_camera(lifted: &Lifted, frames: &[Frame2d], len: &[f32; NUM_JOINTS], cam: &PinholeCamera) -> Lifted {
    let mut filled = frames.to_vec();
    fill_missing(&mut filled);
    let joints: Vec<[Vec3; NUM_JOINTS]> = filled
        .iter()
        .zip(&lifted.scale)
        .zip(&lifted.signs)
        .map(|((f, s), sg)| on_rays(f, cam, cam.fx / s, len, sg).map(|p| Vec3::new(p.x, -p.y, -p.z)))
        .collect();
    let mut solver = Retargeter::default();
    let poses = joints.iter().map(|j| solver.solve(j)).collect();
    Lifted { joints, poses, ..lifted.clone() }
}
