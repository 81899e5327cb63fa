//! The body model, checked by hand: positions a reader can work out on paper.

use glam::Vec3;
use sillywalk::body::{self, joint as J, BodyShape, Dof, Pose, POSE_DIM, POSE_TABLE};
use std::f32::consts::FRAC_PI_2;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    a.distance(b) <= tol
}

fn shape() -> BodyShape {
    BodyShape::from_stature(1.75)
}

#[test]
fn the_table_is_the_order() {
    assert_eq!(POSE_DIM, 28);
    assert_eq!(POSE_TABLE[Dof::RootTx as usize].name, "root_tx");
    assert_eq!(POSE_TABLE[Dof::LElbowFlex as usize].name, "l_elbow_flex");
    assert_eq!(POSE_TABLE[Dof::RKneeFlex as usize].name, "r_knee_flex");
    assert_eq!(body::dof_index("r_hip_twist"), Some(Dof::RHipTwist as usize));
    for d in POSE_TABLE {
        assert!(d.lower < d.upper, "{}: limits out of order", d.name);
    }
    let names: std::collections::HashSet<_> = POSE_TABLE.iter().map(|d| d.name).collect();
    assert_eq!(names.len(), POSE_DIM, "pose entry names are unique");
    assert_eq!(body::segments().len(), 14);
    assert_eq!(body::segments()[0], (J::PELVIS, J::THORAX));
}

#[test]
fn rest_pose_joints() {
    let s = shape();
    let p = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    let sk = body::forward_kinematics(&s, &p);
    let j = sk.joints;
    // 0.288 H of torso above the pelvis; 0.182 H of head above that.
    assert!(close(j[J::THORAX], Vec3::new(0.0, 1.0 + 0.288 * 1.75, 0.0), 1e-5));
    assert!(close(j[J::HEAD], Vec3::new(0.0, 1.0 + 0.47 * 1.75, 0.0), 1e-5));
    // Left is +x in the body frame; a leg hangs straight down: 0.245 H + 0.246 H.
    let hw = 0.055 * 1.75;
    assert!(close(j[J::L_HIP], Vec3::new(hw, 1.0, 0.0), 1e-6));
    assert!(close(j[J::R_ANKLE], Vec3::new(-hw, 1.0 - 0.491 * 1.75, 0.0), 1e-5));
    // Arms hang down from the shoulders: 0.186 H + 0.146 H.
    let sw = 0.105 * 1.75;
    let sh_y = 1.0 + 0.288 * 1.75;
    assert!(close(j[J::L_WRIST], Vec3::new(sw, sh_y - 0.332 * 1.75, 0.0), 1e-5));
}

#[test]
fn t_pose_joints() {
    // Arms raised sideways by 90°: swing_z = +90° lifts the left arm toward +x,
    // −90° the right arm toward −x.
    let s = shape();
    let mut p = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    p[Dof::LShoulderSwingZ as usize] = FRAC_PI_2;
    p[Dof::RShoulderSwingZ as usize] = -FRAC_PI_2;
    assert!(body::is_valid(&p));
    let j = body::forward_kinematics(&s, &p).joints;
    let sh_y = 1.0 + 0.288 * 1.75;
    let arm = (0.186 + 0.146) * 1.75;
    let sw = 0.105 * 1.75;
    assert!(close(j[J::L_ELBOW], Vec3::new(sw + 0.186 * 1.75, sh_y, 0.0), 1e-5), "{:?}", j[J::L_ELBOW]);
    assert!(close(j[J::L_WRIST], Vec3::new(sw + arm, sh_y, 0.0), 1e-5), "{:?}", j[J::L_WRIST]);
    assert!(close(j[J::R_WRIST], Vec3::new(-sw - arm, sh_y, 0.0), 1e-5), "{:?}", j[J::R_WRIST]);
}

#[test]
fn one_known_bend() {
    // Knee bent 90°: the shin points backward (−z) from the knee; the
    // elbow bent 90° points the forearm forward (+z).
    let s = shape();
    let mut p = body::rest_pose(Vec3::ZERO);
    p[Dof::LKneeFlex as usize] = FRAC_PI_2;
    p[Dof::RElbowFlex as usize] = FRAC_PI_2;
    let j = body::forward_kinematics(&s, &p).joints;
    let knee = j[J::L_KNEE];
    assert!(close(knee, Vec3::new(0.055 * 1.75, -0.245 * 1.75, 0.0), 1e-5));
    assert!(close(j[J::L_ANKLE], knee + Vec3::new(0.0, 0.0, -0.246 * 1.75), 1e-5), "{:?}", j[J::L_ANKLE]);
    assert!(close(j[J::R_WRIST], j[J::R_ELBOW] + Vec3::new(0.0, 0.0, 0.146 * 1.75), 1e-5));
    // A quarter turn of yaw turns the body to face +x: its left goes to −z.
    let mut q = body::rest_pose(Vec3::ZERO);
    q[Dof::RootYaw as usize] = FRAC_PI_2;
    let j = body::forward_kinematics(&s, &q).joints;
    assert!(close(j[J::L_HIP], Vec3::new(0.0, 0.0, -0.055 * 1.75), 1e-5), "{:?}", j[J::L_HIP]);
}

#[test]
fn segment_lengths_survive_any_pose() {
    let s = shape();
    let mut p: Pose = body::rest_pose(Vec3::new(0.3, 1.0, -2.0));
    for (k, d) in POSE_TABLE.iter().enumerate().skip(3) {
        p[k] = d.lower + 0.37 * (d.upper - d.lower);
    }
    let j = body::forward_kinematics(&s, &p).joints;
    let lengths = s.limb_lengths();
    for (l, (a, b)) in body::LIMB_JOINTS.iter().enumerate() {
        assert!((j[*a].distance(j[*b]) - lengths[l]).abs() < 1e-5, "limb {}", body::LIMB_NAMES[l]);
    }
}

#[test]
fn limits_are_checked() {
    let mut p = body::rest_pose(Vec3::ZERO);
    assert!(body::is_valid(&p));
    p[Dof::LKneeFlex as usize] = -0.3; // a knee bent backwards
    let v = body::check_limits(&p);
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].dof, "l_knee_flex");
    p[Dof::LKneeFlex as usize] = 0.5;
    p[Dof::NeckTwist as usize] = f32::NAN;
    assert!(!body::is_valid(&p), "NaN is outside every limit");
}

#[test]
fn swing_twist_round_trips() {
    for &(sx, sz, tw) in
        &[(0.3f32, -0.4f32, 0.7f32), (-1.2, 0.9, -1.1), (0.0, 0.0, 0.5), (1e-5, 2e-5, -0.2), (-2.5, 1.0, 1.5)]
    {
        let r = body::swing_twist(sx, sz, tw);
        for rest in [Vec3::Y, Vec3::NEG_Y] {
            let (a, b, c) = body::swing_twist_angles(r, rest);
            let r2 = body::swing_twist(a, b, c);
            assert!((r2 - r).abs().to_cols_array().iter().all(|d| *d < 1e-5), "{sx} {sz} {tw} rest {rest}");
        }
    }
    let (y, p, r) = body::root_angles(body::root_rotation(2.5, -0.4, 0.3));
    assert!((y - 2.5).abs() < 1e-5 && (p + 0.4).abs() < 1e-5 && (r - 0.3).abs() < 1e-5);
}

#[test]
fn limb_chains_in_closed_form() {
    // likelihood.wgsl relies on these: limb l joins joints 3(l/2) + l%2 and
    // the next, and two limbs share a joint exactly when l/2 == m/2.
    for (l, &(a, b)) in body::LIMB_JOINTS.iter().enumerate() {
        assert_eq!((a, b), (3 * (l / 2) + l % 2, 3 * (l / 2) + l % 2 + 1), "limb {l}");
    }
    for l in 0..10 {
        for m in 0..10 {
            let (la, lb) = body::LIMB_JOINTS[l];
            let (ma, mb) = body::LIMB_JOINTS[m];
            let share = l == m || la == ma || la == mb || lb == ma || lb == mb;
            assert_eq!(share, l / 2 == m / 2, "limbs {l} and {m}");
        }
    }
}

#[test]
fn the_translation_entries_come_first_and_are_the_only_ones() {
    for (k, d) in POSE_TABLE.iter().enumerate() {
        let is_t = ["root_tx", "root_ty", "root_tz"].contains(&d.name);
        assert_eq!(k < body::NUM_TRANSLATION, is_t, "entry {k} ({})", d.name);
    }
}
