//! The tracker's starting hypotheses from one frame's 2D joints in a known camera, refined in that camera.

use super::{build, fill_missing, lift, relative_depths, segment_lengths, Frame2d, LiftOptions, LIMB_CHAINS};
use crate::body::{self, joint as J, BodyShape, Pose, NUM_JOINTS, NUM_TRANSLATION};
use crate::mocap::retarget::Retargeter;
use glam::Vec3;

/// Starting poses for the tracker from one frame of 2D joints seen by a
/// calibrated camera: the frame lifted (its depth signs chosen
/// automatically), put at the depth its scale implies (`f / s`) and
/// back-projected through the camera joint by joint, then the same with
/// each limb chain and the torso's facing mirrored through the image
/// plane — the ambiguities the lifting cannot settle, left for the
/// likelihood to judge.
pub(crate) fn initial_hypotheses(frame: &Frame2d, shape: &BodyShape, cam: &crate::camera::PinholeCamera) -> Vec<Pose> {
    let opts = LiftOptions { shape: shape.clone(), scale_window: 0, ..Default::default() };
    let lifted = lift(std::slice::from_ref(frame), &opts);
    let s = lifted.scale[0];
    let len = segment_lengths(shape);
    let mut filled = vec![frame.clone()];
    fill_missing(&mut filled);
    let f = &filled[0];
    let (dz, _) = relative_depths(f, &len, s);
    let base = lifted.signs[0];
    let pelvis_depth = cam.fx / s;
    let rot_t = cam.rotation_matrix().transpose();
    let to_pose = |signs: &[i8; NUM_JOINTS]| -> Pose {
        let j = build(f, s, &dz, signs);
        let world: [Vec3; NUM_JOINTS] = std::array::from_fn(|q| {
            // Depth away from the camera: the pelvis at f/s, the others by their relative depth.
            let d = (pelvis_depth - (j[q].z - j[0].z)).max(0.1);
            let c = Vec3::new((f.joints[q].x - cam.cx) / cam.fx * d, (f.joints[q].y - cam.cy) / cam.fy * d, d);
            cam.center() + rot_t * c
        });
        Retargeter::default().solve(&world)
    };
    let mut out = Vec::new();
    for torso_flip in [false, true] {
        for mask in 0..16usize {
            let mut sg = base;
            if torso_flip {
                for q in [J::L_SHOULDER, J::R_SHOULDER, J::L_HIP, J::R_HIP, J::THORAX, J::HEAD] {
                    sg[q] = -sg[q];
                }
            }
            for (c, (a, b, _)) in LIMB_CHAINS.iter().enumerate() {
                if mask >> c & 1 == 1 {
                    sg[*a] = -sg[*a];
                    sg[*b] = -sg[*b];
                }
            }
            let mut p = to_pose(&sg);
            // Inside the limits (clamped: a mirrored limb may reach past them).
            for (v, d) in p.iter_mut().zip(body::POSE_TABLE) {
                *v = if v.is_finite() { v.clamp(d.lower, d.upper) } else { 0.0f32.clamp(d.lower, d.upper) };
            }
            out.push(p);
        }
    }
    out
}

/// Levenberg–Marquardt iterations of the start's refinement in the camera.
pub(crate) const START_REFINE_ITERATIONS: usize = 30;
/// The refinement's pull of every angle towards the lifted one, pixels per radian.
pub(crate) const START_PULL_PX_PER_RAD: f32 = 20.0;
/// The largest trajectory smoothing half-width, frames (the smoothing costs
/// grow with its square).
pub const MAX_SMOOTH: usize = 30;

/// The tracker's starting hypotheses from one frame's 2D joints in a known
/// camera: every depth-sign alternative of the lifting, each refined in
/// the camera ([`refine_in_camera`]).
pub(crate) fn start_hypotheses(frame: &Frame2d, shape: &BodyShape, cam: &crate::camera::PinholeCamera) -> Vec<Pose> {
    initial_hypotheses(frame, shape, cam)
        .iter()
        .map(|h| refine_in_camera(h, frame, shape, cam, START_REFINE_ITERATIONS, START_PULL_PX_PER_RAD))
        .collect()
}

/// Refines a pose in a known camera so that its joints fall on the 2D
/// joints: Levenberg–Marquardt on the reprojection error (pixels, each
/// joint by its confidence) with a weak pull of every angle towards the
/// start (`pull_px_per_rad`), so that a limb settles where it is rather
/// than flipping through the image plane to its mirror image. The scaled
/// orthographic lifting ignores perspective and assumes the generic
/// lengths; this takes up what that leaves. Stays within the limits.
pub fn refine_in_camera(
    start: &Pose,
    frame: &Frame2d,
    shape: &BodyShape,
    cam: &crate::camera::PinholeCamera,
    iterations: usize,
    pull_px_per_rad: f32,
) -> Pose {
    use crate::body::{forward_kinematics, POSE_DIM};
    let residuals = |p: &Pose| -> Vec<f64> {
        let j = forward_kinematics(shape, p).joints;
        let mut r = Vec::with_capacity(2 * NUM_JOINTS + POSE_DIM);
        for q in 0..NUM_JOINTS {
            let c = frame.confidence[q].clamp(0.0, 1.0) as f64;
            match cam.project(j[q]) {
                Some(uv) => {
                    r.push(c * (uv.x - frame.joints[q].x) as f64);
                    r.push(c * (uv.y - frame.joints[q].y) as f64);
                }
                None => {
                    r.push(c * 1e3);
                    r.push(c * 1e3);
                }
            }
        }
        for k in NUM_TRANSLATION..POSE_DIM {
            let mut d = p[k] - start[k];
            if k == crate::body::Dof::RootYaw as usize {
                d = crate::math::wrap_angle(d);
            }
            r.push((pull_px_per_rad * d) as f64);
        }
        r
    };
    levenberg_marquardt(start, residuals, iterations)
}

/// Levenberg–Marquardt over a pose from `start`: numeric Jacobian
/// (forward differences), damping adapted, every step kept within the
/// limits; stops after `iterations` or when no step lowers the cost.
pub(crate) fn levenberg_marquardt(start: &Pose, residuals: impl Fn(&Pose) -> Vec<f64>, iterations: usize) -> Pose {
    let all: [usize; crate::body::POSE_DIM] = std::array::from_fn(|k| k);
    levenberg_marquardt_over(start, &all, residuals, iterations)
}

/// [`levenberg_marquardt`] over the entries `dofs` of the pose only (the rest kept as in `start`).
pub(crate) fn levenberg_marquardt_over(
    start: &Pose,
    dofs: &[usize],
    residuals: impl Fn(&Pose) -> Vec<f64>,
    iterations: usize,
) -> Pose {
    let n = dofs.len();
    let cost = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    let mut p = *start;
    let mut r = residuals(&p);
    let mut c = cost(&r);
    let mut mu = 1e-2f64;
    for _ in 0..iterations {
        // Numeric Jacobian (forward differences).
        let m = r.len();
        let mut jac = vec![0.0f64; m * n];
        for (k, &d) in dofs.iter().enumerate() {
            let h = 1e-3;
            let mut q = p;
            q[d] += h;
            let rq = residuals(&q);
            for i in 0..m {
                jac[i * n + k] = (rq[i] - r[i]) / h as f64;
            }
        }
        let mut jtj = vec![0.0f64; n * n];
        let mut jtr = vec![0.0f64; n];
        for i in 0..m {
            for a in 0..n {
                let ja = jac[i * n + a];
                if ja == 0.0 {
                    continue;
                }
                jtr[a] -= ja * r[i];
                for b in 0..n {
                    jtj[a * n + b] += ja * jac[i * n + b];
                }
            }
        }
        let mut improved = false;
        for _ in 0..6 {
            let mut a = jtj.clone();
            for k in 0..n {
                a[k * n + k] += mu * (1.0 + jtj[k * n + k]);
            }
            let Some(step) = crate::math::linalg::solve_spd(&a, &jtr) else {
                mu *= 10.0;
                continue;
            };
            let mut q = p;
            for (k, &d) in dofs.iter().enumerate() {
                q[d] += step[k] as f32;
            }
            crate::body::enforce_limits(&mut q);
            let rq = residuals(&q);
            let cq = cost(&rq);
            if cq < c {
                p = q;
                r = rq;
                c = cq;
                mu = (mu * 0.3).max(1e-6);
                improved = true;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    p
}
