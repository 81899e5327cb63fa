//! The body: the 15 joints (HumanEva's order), the 14 segments, the pose
//! vector (one table of names and limits), body shape, forward kinematics.
//!
//! Conventions (DESIGN.md): metres, right-handed, y up. The body's own frame
//! has x to the person's left, y up and z forward, so a person at zero yaw
//! faces +z. The zero pose stands upright with the arms hanging down.
//!
//! Joint rotations of the 3-dof joints are swing-twist: a swing given as a
//! rotation vector `(swing_x, 0, swing_z)` (which tilts the limb's rest
//! direction, ±y, without a singularity short of pointing it straight back
//! on itself) followed by a twist about the limb's own axis:
//! `R = Swing(swing_x, swing_z) · Ry(twist)`. This keeps the parameters
//! continuous through the T-pose and arm-forward poses where Euler angles
//! lock. `shaders/shared/body.wgsl` computes exactly the same functions.

use glam::{Mat3, Vec3};
use serde::{Deserialize, Serialize};

/// Number of joints (HumanEva's 15 markers).
pub const NUM_JOINTS: usize = 15;
/// Number of segments (edges of the joint tree).
pub(crate) const NUM_SEGMENTS: usize = 14;
/// Number of limbs drawn as truncated cones.
pub const NUM_LIMBS: usize = 10;

/// Joint indices, in HumanEva's order.
pub mod joint {
    pub const PELVIS: usize = 0;
    pub const THORAX: usize = 1;
    pub const HEAD: usize = 2;
    pub const L_SHOULDER: usize = 3;
    pub const L_ELBOW: usize = 4;
    pub const L_WRIST: usize = 5;
    pub const R_SHOULDER: usize = 6;
    pub const R_ELBOW: usize = 7;
    pub const R_WRIST: usize = 8;
    pub const L_HIP: usize = 9;
    pub const L_KNEE: usize = 10;
    pub const L_ANKLE: usize = 11;
    pub const R_HIP: usize = 12;
    pub const R_KNEE: usize = 13;
    pub const R_ANKLE: usize = 14;
}

/// Joint names, in HumanEva's order (the order of every joint array).
pub const JOINT_NAMES: [&str; NUM_JOINTS] = [
    "pelvis",
    "thorax",
    "head",
    "l_shoulder",
    "l_elbow",
    "l_wrist",
    "r_shoulder",
    "r_elbow",
    "r_wrist",
    "l_hip",
    "l_knee",
    "l_ankle",
    "r_hip",
    "r_knee",
    "r_ankle",
];

/// Parent of each joint in the tree (the pelvis is the root).
pub const JOINT_PARENT: [Option<usize>; NUM_JOINTS] = [
    None,
    Some(joint::PELVIS),
    Some(joint::THORAX),
    Some(joint::THORAX),
    Some(joint::L_SHOULDER),
    Some(joint::L_ELBOW),
    Some(joint::THORAX),
    Some(joint::R_SHOULDER),
    Some(joint::R_ELBOW),
    Some(joint::PELVIS),
    Some(joint::L_HIP),
    Some(joint::L_KNEE),
    Some(joint::PELVIS),
    Some(joint::R_HIP),
    Some(joint::R_KNEE),
];

/// The 14 segments as (parent joint, child joint): segment `i` ends at joint `i + 1`.
pub fn segments() -> [(usize, usize); NUM_SEGMENTS] {
    let mut s = [(0, 0); NUM_SEGMENTS];
    for (i, seg) in s.iter_mut().enumerate() {
        *seg = (JOINT_PARENT[i + 1].unwrap(), i + 1);
    }
    s
}

/// Limb (truncated cone) indices; each limb runs from a proximal to a distal joint.
pub mod limb {
    pub const TORSO: usize = 0;
    pub const HEAD: usize = 1;
    pub const L_UPPER_ARM: usize = 2;
    pub const L_LOWER_ARM: usize = 3;
    pub const R_UPPER_ARM: usize = 4;
    pub const R_LOWER_ARM: usize = 5;
    pub const L_THIGH: usize = 6;
    pub const L_SHIN: usize = 7;
    pub const R_THIGH: usize = 8;
    pub const R_SHIN: usize = 9;
}

/// Limb names, in limb index order.
pub const LIMB_NAMES: [&str; NUM_LIMBS] = [
    "torso",
    "head",
    "l_upper_arm",
    "l_lower_arm",
    "r_upper_arm",
    "r_lower_arm",
    "l_thigh",
    "l_shin",
    "r_thigh",
    "r_shin",
];

/// (proximal joint, distal joint) of each limb.
pub const LIMB_JOINTS: [(usize, usize); NUM_LIMBS] = [
    (joint::PELVIS, joint::THORAX),
    (joint::THORAX, joint::HEAD),
    (joint::L_SHOULDER, joint::L_ELBOW),
    (joint::L_ELBOW, joint::L_WRIST),
    (joint::R_SHOULDER, joint::R_ELBOW),
    (joint::R_ELBOW, joint::R_WRIST),
    (joint::L_HIP, joint::L_KNEE),
    (joint::L_KNEE, joint::L_ANKLE),
    (joint::R_HIP, joint::R_KNEE),
    (joint::R_KNEE, joint::R_ANKLE),
];

/// Index of a joint by name.
pub(crate) fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|n| *n == name)
}

/// One entry of the pose vector: its name and limits (radians, or metres for
/// the translation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DofSpec {
    pub name: &'static str,
    pub lower: f32,
    pub upper: f32,
}

macro_rules! pose_table {
    ($($variant:ident = $name:literal, $lo:expr, $hi:expr;)*) => {
        /// Index of each entry of the pose vector. Generated from the same
        /// list as [`POSE_TABLE`], so the two cannot disagree.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[repr(usize)]
        pub enum Dof { $($variant,)* }
        /// The pose vector: name, lower and upper limit of every entry, in order.
        pub const POSE_TABLE: &[DofSpec] = &[$(DofSpec { name: $name, lower: $lo, upper: $hi },)*];
    };
}

const PI: f32 = std::f32::consts::PI;

// Limits: hips and shoulders after the ranges of motion in Kapandji's
// "Physiology of the Joints" and the CMU ASF limits, widened a little so
// that real capture retargets inside them. Signs follow the swing-twist
// convention above: for limbs hanging down (rest −y), swing_x > 0 moves the
// limb backward and swing_z > 0 moves it toward the person's left; for the
// torso and neck (rest +y), swing_x > 0 leans forward and swing_z > 0 leans
// to the person's right.
pose_table! {
    RootTx = "root_tx", -50.0, 50.0;
    RootTy = "root_ty", -2.0, 5.0;
    RootTz = "root_tz", -50.0, 50.0;
    RootYaw = "root_yaw", -PI, PI;
    RootPitch = "root_pitch", -1.5, 1.5;
    RootRoll = "root_roll", -1.5, 1.5;
    TorsoSwingX = "torso_swing_x", -0.8, 1.8;
    TorsoSwingZ = "torso_swing_z", -0.8, 0.8;
    TorsoTwist = "torso_twist", -1.0, 1.0;
    NeckSwingX = "neck_swing_x", -1.0, 1.3;
    NeckSwingZ = "neck_swing_z", -0.9, 0.9;
    NeckTwist = "neck_twist", -1.4, 1.4;
    LShoulderSwingX = "l_shoulder_swing_x", -3.1, 1.4;
    LShoulderSwingZ = "l_shoulder_swing_z", -0.8, 3.1;
    LShoulderTwist = "l_shoulder_twist", -1.8, 1.8;
    LElbowFlex = "l_elbow_flex", 0.0, 2.8;
    RShoulderSwingX = "r_shoulder_swing_x", -3.1, 1.4;
    RShoulderSwingZ = "r_shoulder_swing_z", -3.1, 0.8;
    RShoulderTwist = "r_shoulder_twist", -1.8, 1.8;
    RElbowFlex = "r_elbow_flex", 0.0, 2.8;
    LHipSwingX = "l_hip_swing_x", -2.5, 0.8;
    LHipSwingZ = "l_hip_swing_z", -0.6, 1.4;
    LHipTwist = "l_hip_twist", -1.2, 1.2;
    LKneeFlex = "l_knee_flex", 0.0, 2.8;
    RHipSwingX = "r_hip_swing_x", -2.5, 0.8;
    RHipSwingZ = "r_hip_swing_z", -1.4, 0.6;
    RHipTwist = "r_hip_twist", -1.2, 1.2;
    RKneeFlex = "r_knee_flex", 0.0, 2.8;
}

/// Length of the pose vector.
pub const POSE_DIM: usize = POSE_TABLE.len();
/// The pose entries before this one are the root's translation (metres),
/// the rest angles (radians).
pub const NUM_TRANSLATION: usize = 3;

/// A pose: the values of [`POSE_TABLE`] in order.
pub type Pose = [f32; POSE_DIM];

/// Index of a pose entry by name.
pub fn dof_index(name: &str) -> Option<usize> {
    POSE_TABLE.iter().position(|d| d.name == name)
}

/// The zero pose at a given pelvis position: upright, facing +z, arms down.
pub fn rest_pose(pelvis: Vec3) -> Pose {
    let mut p = [0.0; POSE_DIM];
    p[Dof::RootTx as usize] = pelvis.x;
    p[Dof::RootTy as usize] = pelvis.y;
    p[Dof::RootTz as usize] = pelvis.z;
    p
}

/// One entry of the pose outside its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    pub dof: &'static str,
    pub value: f32,
    pub lower: f32,
    pub upper: f32,
}

/// Checks a pose against the limits of [`POSE_TABLE`]; NaN counts as a violation.
pub fn check_limits(pose: &Pose) -> Vec<LimitViolation> {
    POSE_TABLE
        .iter()
        .zip(pose.iter())
        .filter(|(d, v)| !(**v >= d.lower && **v <= d.upper))
        .map(|(d, v)| LimitViolation { dof: d.name, value: *v, lower: d.lower, upper: d.upper })
        .collect()
}

/// True when every entry is finite and inside its limits.
pub fn is_valid(pose: &Pose) -> bool {
    check_limits(pose).is_empty()
}

/// Body shape: segment lengths, fixed offsets and truncated-cone radii, metres.
///
/// Left/right pairs are stored `[left, right]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyShape {
    /// Pelvis to thorax.
    pub torso: f32,
    /// Thorax to the top of the head.
    pub head: f32,
    pub upper_arm: [f32; 2],
    pub lower_arm: [f32; 2],
    pub thigh: [f32; 2],
    pub shin: [f32; 2],
    /// Hip joint centres in the pelvis frame.
    pub hip_offset: [[f32; 3]; 2],
    /// Shoulder joint centres in the thorax frame.
    pub shoulder_offset: [[f32; 3]; 2],
    /// Truncated-cone radii (proximal, distal) of each limb, in limb order.
    pub radii: [[f32; 2]; NUM_LIMBS],
}

/// Segment proportions of stature, after Winter, "Biomechanics and Motor
/// Control of Human Movement" (4th ed., fig. 4.1, from Drillis & Contini):
/// hip joint at 0.530 H, knee 0.285 H, ankle 0.039 H, shoulder 0.818 H,
/// upper arm 0.186 H, forearm 0.146 H. The hip and shoulder joint centres'
/// half-spacings (0.055 H, 0.105 H) are those of joint centres, narrower
/// than Winter's body widths (0.191 H hips, 0.259 H shoulders).
mod proportion {
    pub const TORSO: f32 = 0.818 - 0.530;
    pub const HEAD: f32 = 1.0 - 0.818;
    pub const UPPER_ARM: f32 = 0.186;
    pub const LOWER_ARM: f32 = 0.146;
    pub const THIGH: f32 = 0.530 - 0.285;
    pub const SHIN: f32 = 0.285 - 0.039;
    pub const HIP_HALF_WIDTH: f32 = 0.055;
    pub const SHOULDER_HALF_WIDTH: f32 = 0.105;
    /// Cone radii (proximal, distal) as fractions of stature: circular
    /// approximations of the girths in Winter's table 4.1 / Dempster's data.
    pub const RADII: [[f32; 2]; super::NUM_LIMBS] = [
        [0.072, 0.080], // torso
        [0.035, 0.050], // head (neck to crown)
        [0.026, 0.021], // upper arms
        [0.021, 0.016], // lower arms
        [0.026, 0.021],
        [0.021, 0.016],
        [0.046, 0.031], // thighs
        [0.031, 0.021], // shins
        [0.046, 0.031],
        [0.031, 0.021],
    ];
    /// Pelvis to ankle plus pelvis to crown, as fractions of stature.
    pub const LEG_PLUS_TRUNK: f32 = THIGH + SHIN + TORSO + HEAD;
}

/// Default stature, metres.
pub(crate) const DEFAULT_STATURE: f32 = 1.75;

impl Default for BodyShape {
    fn default() -> Self {
        Self::from_stature(DEFAULT_STATURE)
    }
}

impl BodyShape {
    /// What forward kinematics and the cones assume: every length and
    /// radius finite and positive, up to 3 m; offsets finite, up to 1 m.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let lengths = [self.torso, self.head]
            .into_iter()
            .chain(self.upper_arm)
            .chain(self.lower_arm)
            .chain(self.thigh)
            .chain(self.shin);
        for l in lengths {
            if !(l.is_finite() && l > 0.0 && l <= 3.0) {
                return Err(format!("segment length {l} is not a positive number up to 3 m"));
            }
        }
        for o in self.hip_offset.iter().chain(&self.shoulder_offset).flatten() {
            if !(o.is_finite() && o.abs() <= 1.0) {
                return Err(format!("joint offset {o} is not a finite number up to 1 m"));
            }
        }
        for r in self.radii.iter().flatten() {
            if !(r.is_finite() && *r >= 0.0 && *r <= 3.0) {
                return Err(format!("limb radius {r} is not a number from 0 to 3 m"));
            }
        }
        Ok(())
    }

    /// The generic body of a given stature (metres), from published proportions.
    pub fn from_stature(h: f32) -> Self {
        use proportion as p;
        let radii = p::RADII.map(|r| [r[0] * h, r[1] * h]);
        BodyShape {
            torso: p::TORSO * h,
            head: p::HEAD * h,
            upper_arm: [p::UPPER_ARM * h; 2],
            lower_arm: [p::LOWER_ARM * h; 2],
            thigh: [p::THIGH * h; 2],
            shin: [p::SHIN * h; 2],
            hip_offset: [[p::HIP_HALF_WIDTH * h, 0.0, 0.0], [-p::HIP_HALF_WIDTH * h, 0.0, 0.0]],
            shoulder_offset: [[p::SHOULDER_HALF_WIDTH * h, 0.0, 0.0], [-p::SHOULDER_HALF_WIDTH * h, 0.0, 0.0]],
            radii,
        }
    }

    /// The same body `f` times as large: every length, offset and radius × `f`.
    pub fn scaled(&self, f: f32) -> BodyShape {
        let x2 = |v: [f32; 2]| v.map(|x| x * f);
        let x3 = |v: [[f32; 3]; 2]| v.map(|o| o.map(|x| x * f));
        BodyShape {
            torso: self.torso * f,
            head: self.head * f,
            upper_arm: x2(self.upper_arm),
            lower_arm: x2(self.lower_arm),
            thigh: x2(self.thigh),
            shin: x2(self.shin),
            hip_offset: x3(self.hip_offset),
            shoulder_offset: x3(self.shoulder_offset),
            radii: self.radii.map(x2),
        }
    }

    /// Stature implied by the leg and trunk lengths (inverse of [`Self::from_stature`]).
    pub fn stature(&self) -> f32 {
        let leg = 0.5 * (self.thigh[0] + self.thigh[1] + self.shin[0] + self.shin[1]);
        (leg + self.torso + self.head) / proportion::LEG_PLUS_TRUNK
    }

    /// Length of each limb (proximal to distal joint), in limb order.
    pub fn limb_lengths(&self) -> [f32; NUM_LIMBS] {
        [
            self.torso,
            self.head,
            self.upper_arm[0],
            self.lower_arm[0],
            self.upper_arm[1],
            self.lower_arm[1],
            self.thigh[0],
            self.shin[0],
            self.thigh[1],
            self.shin[1],
        ]
    }

    /// Every length and offset finite and positive where it must be.
    pub fn is_valid(&self) -> bool {
        self.limb_lengths().iter().all(|l| l.is_finite() && *l > 0.0)
            && self.radii.iter().flatten().all(|r| r.is_finite() && *r > 0.0)
            && self.hip_offset.iter().chain(self.shoulder_offset.iter()).flatten().all(|v| v.is_finite())
    }
}

/// Rotation about x by `a` radians.
pub(crate) fn rot_x(a: f32) -> Mat3 {
    Mat3::from_rotation_x(a)
}

/// Rotation about y by `a` radians.
pub(crate) fn rot_y(a: f32) -> Mat3 {
    Mat3::from_rotation_y(a)
}

/// Rotation about z by `a` radians.
pub(crate) fn rot_z(a: f32) -> Mat3 {
    Mat3::from_rotation_z(a)
}

/// The global rotation: `Ry(yaw) · Rx(pitch) · Rz(roll)`.
pub fn root_rotation(yaw: f32, pitch: f32, roll: f32) -> Mat3 {
    rot_y(yaw) * rot_x(pitch) * rot_z(roll)
}

/// Inverse of [`root_rotation`]: (yaw, pitch, roll) of a rotation matrix.
pub fn root_angles(r: Mat3) -> (f32, f32, f32) {
    // Row 1 of Ry·Rx·Rz is (cx·sz, cx·cz, −sx); column 2 is (sy·cx, −sx, cy·cx).
    let pitch = (-r.z_axis.y).clamp(-1.0, 1.0).asin();
    let yaw = r.z_axis.x.atan2(r.z_axis.z);
    let roll = r.x_axis.y.atan2(r.y_axis.y);
    (yaw, pitch, roll)
}

/// Swing as a rotation vector `(sx, 0, sz)`, by Rodrigues' formula written
/// with the unnormalised vector so that it stays smooth through zero.
pub(crate) fn swing(sx: f32, sz: f32) -> Mat3 {
    let a2 = sx * sx + sz * sz;
    let (s, c) = if a2 < 1e-8 {
        // Taylor series of sin(a)/a and (1 − cos a)/a².
        (1.0 - a2 / 6.0, 0.5 - a2 / 24.0)
    } else {
        let a = a2.sqrt();
        (a.sin() / a, (1.0 - a.cos()) / a2)
    };
    // K = [k]× for k = (sx, 0, sz); R = I + s K + c K².
    let k = Mat3::from_cols(Vec3::new(0.0, sz, 0.0), Vec3::new(-sz, 0.0, sx), Vec3::new(0.0, -sx, 0.0));
    Mat3::IDENTITY + k * s + (k * k) * c
}

/// Swing-twist rotation of a 3-dof joint: `Swing(sx, sz) · Ry(twist)`.
pub fn swing_twist(sx: f32, sz: f32, twist: f32) -> Mat3 {
    swing(sx, sz) * rot_y(twist)
}

/// Inverse of [`swing_twist`] for a limb whose rest direction is `rest`
/// (`Vec3::Y` or `Vec3::NEG_Y`): (swing_x, swing_z, twist).
pub fn swing_twist_angles(r: Mat3, rest: Vec3) -> (f32, f32, f32) {
    let d = r * rest;
    let axis = rest.cross(d);
    let sin_a = axis.length();
    let cos_a = rest.dot(d);
    let a = sin_a.atan2(cos_a);
    let s = if sin_a > 1e-7 {
        axis * (a / sin_a)
    } else if cos_a > 0.0 {
        Vec3::ZERO
    } else {
        Vec3::new(a, 0.0, 0.0)
    };
    let t = swing(s.x, s.z).transpose() * r;
    // t = Ry(twist): its column 0 is (cos, 0, −sin).
    let twist = (-t.x_axis.z).atan2(t.x_axis.x);
    (s.x, s.z, twist)
}

/// The result of forward kinematics: joint positions and each limb's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Skeleton {
    /// Joint positions, metres, HumanEva order.
    pub joints: [Vec3; NUM_JOINTS],
    /// Orientation of each limb (columns: the limb's x, y, z axes in the
    /// world); the limb runs along −y for arms and legs and +y for the torso
    /// and head, from `joints[LIMB_JOINTS[i].0]`.
    pub limb_frames: [Mat3; NUM_LIMBS],
    /// The pelvis frame (the global rotation).
    pub root: Mat3,
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

/// Forward kinematics: the 15 joints and the 10 limb frames of a pose.
pub fn forward_kinematics(shape: &BodyShape, p: &Pose) -> Skeleton {
    use Dof as D;
    let g = |d: Dof| p[d as usize];
    let pelvis = Vec3::new(g(D::RootTx), g(D::RootTy), g(D::RootTz));
    let root = root_rotation(g(D::RootYaw), g(D::RootPitch), g(D::RootRoll));
    let torso = root * swing_twist(g(D::TorsoSwingX), g(D::TorsoSwingZ), g(D::TorsoTwist));
    let thorax = pelvis + torso * Vec3::new(0.0, shape.torso, 0.0);
    let neck = torso * swing_twist(g(D::NeckSwingX), g(D::NeckSwingZ), g(D::NeckTwist));
    let head = thorax + neck * Vec3::new(0.0, shape.head, 0.0);

    let down = |len: f32| Vec3::new(0.0, -len, 0.0);
    // Arms: the elbow bends forward, about the upper arm's −x.
    let arm = |side: usize, sx: Dof, sz: Dof, tw: Dof, flex: Dof| {
        let shoulder = thorax + torso * v3(shape.shoulder_offset[side]);
        let upper = torso * swing_twist(g(sx), g(sz), g(tw));
        let elbow = shoulder + upper * down(shape.upper_arm[side]);
        let lower = upper * rot_x(-g(flex));
        let wrist = elbow + lower * down(shape.lower_arm[side]);
        (shoulder, elbow, wrist, upper, lower)
    };
    // Legs: the knee bends backward, about the thigh's +x.
    let leg = |side: usize, sx: Dof, sz: Dof, tw: Dof, flex: Dof| {
        let hip = pelvis + root * v3(shape.hip_offset[side]);
        let upper = root * swing_twist(g(sx), g(sz), g(tw));
        let knee = hip + upper * down(shape.thigh[side]);
        let lower = upper * rot_x(g(flex));
        let ankle = knee + lower * down(shape.shin[side]);
        (hip, knee, ankle, upper, lower)
    };
    let (ls, le, lw, lua, lla) = arm(0, D::LShoulderSwingX, D::LShoulderSwingZ, D::LShoulderTwist, D::LElbowFlex);
    let (rs, re, rw, rua, rla) = arm(1, D::RShoulderSwingX, D::RShoulderSwingZ, D::RShoulderTwist, D::RElbowFlex);
    let (lh, lk, la, lth, lsh) = leg(0, D::LHipSwingX, D::LHipSwingZ, D::LHipTwist, D::LKneeFlex);
    let (rh, rk, ra, rth, rsh) = leg(1, D::RHipSwingX, D::RHipSwingZ, D::RHipTwist, D::RKneeFlex);
    Skeleton {
        joints: [pelvis, thorax, head, ls, le, lw, rs, re, rw, lh, lk, la, rh, rk, ra],
        limb_frames: [torso, neck, lua, lla, rua, rla, lth, lsh, rth, rsh],
        root,
    }
}

/// Puts a pose inside the limits: the yaw wraps round, every other entry
/// reflects off its limits (so that probability mass is not piled on them).
pub fn enforce_limits(p: &mut Pose) {
    for (k, d) in POSE_TABLE.iter().enumerate() {
        if k == Dof::RootYaw as usize {
            p[k] = crate::math::wrap_angle(p[k]);
            continue;
        }
        let mut v = p[k];
        for _ in 0..4 {
            if v < d.lower {
                v = 2.0 * d.lower - v;
            } else if v > d.upper {
                v = 2.0 * d.upper - v;
            } else {
                break;
            }
        }
        p[k] = v.clamp(d.lower, d.upper);
    }
}

/// Where a pose puts the nose, the toes and the heels ([`crate::formats::keypoints::FaceFeet::NAMES`]'s
/// order): the nose in front of the head segment's middle, each toe in
/// front of and below its ankle, each heel behind it, in the frames of the
/// neck and the shins (a foot at right angles to its shin: the body has no
/// ankle joint), in proportion to the segments.
pub fn face_feet_points(sk: &Skeleton, shape: &BodyShape) -> [Vec3; crate::formats::keypoints::NUM_FACE_FEET] {
    use joint as J;
    let neck = sk.limb_frames[limb::HEAD];
    let nose =
        sk.joints[J::THORAX] + neck * Vec3::new(0.0, NOSE_ALONG_HEAD * shape.head, NOSE_FORWARD_HEAD * shape.head);
    let foot = |limb: usize, ankle: usize, side: usize, along: f32| {
        sk.joints[ankle] + sk.limb_frames[limb] * (shape.shin[side] * Vec3::new(0.0, -FOOT_BELOW_SHIN, along))
    };
    [
        nose,
        foot(limb::L_SHIN, J::L_ANKLE, 0, TOE_FORWARD_SHIN),
        foot(limb::L_SHIN, J::L_ANKLE, 0, -HEEL_BACK_SHIN),
        foot(limb::R_SHIN, J::R_ANKLE, 1, TOE_FORWARD_SHIN),
        foot(limb::R_SHIN, J::R_ANKLE, 1, -HEEL_BACK_SHIN),
    ]
}

/// Where [`face_feet_points`] puts the nose, as fractions of the head
/// segment: along it from the neck point, and forward of it (shared with
/// `shaders/likelihood.wgsl`).
pub const NOSE_ALONG_HEAD: f32 = 0.5;
pub const NOSE_FORWARD_HEAD: f32 = 0.35;
/// Where it puts the toes and heels, as fractions of the shin: below the
/// ankle, and forward of it (a toe) or behind it (a heel).
pub const FOOT_BELOW_SHIN: f32 = 0.15;
pub const TOE_FORWARD_SHIN: f32 = 0.35;
pub const HEEL_BACK_SHIN: f32 = 0.12;
