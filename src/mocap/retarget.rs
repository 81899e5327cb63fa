//! Retargeting: any source skeleton onto the sillywalk body.
//!
//! A rig map names, for each sillywalk joint but the pelvis, the source
//! joint at the same place; the pelvis is always the midpoint of the hips.
//! Segment lengths are fitted as the mean source distances, the fixed hip
//! and shoulder offsets as the mean source offsets in the pelvis and thorax
//! frames, and each frame's joint angles are solved from segment directions:
//! the pelvis frame from the hip line and the world's up, the thorax frame
//! from the spine and the shoulder line, each limb's swing from its
//! direction and its twist from the plane its child segment bends in.

use super::Clip;
use crate::body::{self, joint as J, BodyShape, Dof, Pose, JOINT_NAMES, NUM_JOINTS, POSE_DIM};
use crate::error::{read_text, Error, Result};
use glam::{Mat3, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// Source joint names for the 14 sillywalk joints after the pelvis (in
/// [`JOINT_NAMES`] order), each a list of alternatives tried in turn.
#[derive(Debug, Clone)]
pub struct RigMap {
    pub name: String,
    pub names: Vec<Vec<String>>,
}

fn rig(name: &str, names: [&[&str]; NUM_JOINTS - 1]) -> RigMap {
    RigMap { name: name.into(), names: names.iter().map(|a| a.iter().map(|s| s.to_string()).collect()).collect() }
}

/// The rigs recognised without a joint map: sillywalk's own BVH, CMU's ASF,
/// BVH rigs named like CMU's BVH conversions and LaFAN1 (`Hips, LeftUpLeg,
/// …`), Mixamo (`mixamorig:` prefixes; fingers are ignored) and DeepMimic.
pub(crate) fn builtin_rigs() -> Vec<RigMap> {
    let head: &[&str] = &["head_end", "headtop_end", "head"];
    vec![
        rig("sillywalk", {
            let mut a: [&[&str]; 14] = [&[]; 14];
            for (i, n) in JOINT_NAMES[1..].iter().enumerate() {
                a[i] = std::slice::from_ref(n);
            }
            a
        }),
        rig(
            "cmu-asf",
            [
                &["thorax"],
                &["head"],
                &["lclavicle"],
                &["lhumerus"],
                &["lradius"],
                &["rclavicle"],
                &["rhumerus"],
                &["rradius"],
                &["lhipjoint"],
                &["lfemur"],
                &["ltibia"],
                &["rhipjoint"],
                &["rfemur"],
                &["rtibia"],
            ],
        ),
        rig(
            "bvh (CMU/LaFAN1/Mixamo names)",
            [
                &["neck"],
                head,
                &["leftarm"],
                &["leftforearm"],
                &["lefthand"],
                &["rightarm"],
                &["rightforearm"],
                &["righthand"],
                &["leftupleg"],
                &["leftleg"],
                &["leftfoot"],
                &["rightupleg"],
                &["rightleg"],
                &["rightfoot"],
            ],
        ),
        rig(
            "deepmimic",
            [
                &["neck"],
                &["head"],
                &["left_shoulder"],
                &["left_elbow"],
                &["left_wrist"],
                &["right_shoulder"],
                &["right_elbow"],
                &["right_wrist"],
                &["left_hip"],
                &["left_knee"],
                &["left_ankle"],
                &["right_hip"],
                &["right_knee"],
                &["right_ankle"],
            ],
        ),
    ]
}

/// A source joint name as rigs are matched: lower case, without a
/// namespace prefix (`mixamorig:Hips`, `mixamorig_Hips` → `hips`).
pub(crate) fn normalize_name(n: &str) -> String {
    let n = n.rsplit(':').next().unwrap_or(n).to_lowercase();
    n.strip_prefix("mixamorig_").map(str::to_string).unwrap_or(n)
}

/// Reads a joint map: a JSON object from sillywalk joint names (all but
/// `pelvis`, which is the hips' midpoint) to source joint names.
pub fn read_joint_map(path: &Path) -> Result<RigMap> {
    let text = read_text(path)?;
    let map: HashMap<String, String> = serde_json::from_str(&text).map_err(|e| {
        Error::file(path, format!("a joint map is a JSON object of sillywalk joint → source joint names: {e}"))
    })?;
    let mut names = vec![Vec::new(); NUM_JOINTS - 1];
    for (k, v) in &map {
        match body::joint_index(k) {
            Some(0) => {
                return Err(Error::file(path, "'pelvis' cannot be mapped: it is always the midpoint of the hips"))
            }
            Some(j) => names[j - 1] = vec![v.clone()],
            None => {
                return Err(Error::file(
                    path,
                    format!("unknown sillywalk joint '{k}' (the joints are {})", JOINT_NAMES[1..].join(", ")),
                ))
            }
        }
    }
    Ok(RigMap { name: format!("joint map {}", path.display()), names })
}

/// For a clip, the index of the source joint behind each of the 14
/// non-pelvis sillywalk joints under `rig`, or the sillywalk joints it
/// could not find.
fn resolve(clip: &Clip, rig: &RigMap) -> std::result::Result<[usize; NUM_JOINTS - 1], Vec<String>> {
    let index: HashMap<String, usize> =
        clip.joint_names.iter().enumerate().rev().map(|(i, n)| (normalize_name(n), i)).collect();
    let mut out = [0; NUM_JOINTS - 1];
    let mut missing = Vec::new();
    for (k, alts) in rig.names.iter().enumerate() {
        match alts.iter().find_map(|a| index.get(&normalize_name(a))) {
            Some(&i) => out[k] = i,
            None => missing.push(if alts.is_empty() {
                format!("{} (not in the map)", JOINT_NAMES[k + 1])
            } else {
                format!("{} ({})", JOINT_NAMES[k + 1], alts.join("|"))
            }),
        }
    }
    if missing.is_empty() {
        Ok(out)
    } else {
        Err(missing)
    }
}

/// Chooses the rig: the given joint map, or the first built-in rig whose
/// joints the clip has all of. The error lists the sillywalk joints the
/// closest rig could not find.
pub(crate) fn choose_rig(clip: &Clip, map: Option<&RigMap>) -> Result<(RigMap, [usize; NUM_JOINTS - 1])> {
    let candidates = match map {
        Some(m) => vec![m.clone()],
        None => builtin_rigs(),
    };
    let mut best: Option<(String, Vec<String>)> = None;
    for r in candidates {
        match resolve(clip, &r) {
            Ok(idx) => return Ok((r, idx)),
            Err(missing) => {
                if best.as_ref().is_none_or(|b| missing.len() < b.1.len()) {
                    best = Some((r.name.clone(), missing));
                }
            }
        }
    }
    let (name, missing) = best.unwrap_or_default();
    Err(Error::Rig {
        path: clip.path.clone(),
        msg: format!(
            "cannot map the skeleton onto sillywalk's joints (closest rig: {name}); not found: {} — give --joint-map FILE",
            missing.join(", ")
        ),
    })
}

/// The 15 sillywalk joints of every frame of a clip under a resolved rig.
pub(crate) fn source_joints(clip: &Clip, idx: &[usize; NUM_JOINTS - 1]) -> Vec<[Vec3; NUM_JOINTS]> {
    clip.frames
        .iter()
        .map(|f| {
            let mut j = [Vec3::ZERO; NUM_JOINTS];
            for (k, &i) in idx.iter().enumerate() {
                j[k + 1] = f[i];
            }
            j[J::PELVIS] = 0.5 * (j[J::L_HIP] + j[J::R_HIP]);
            j
        })
        .collect()
}

fn ortho_frame(x_hint: Vec3, y: Vec3) -> Mat3 {
    let y = y.normalize_or(Vec3::Y);
    let mut x = x_hint - y * x_hint.dot(y);
    if x.length_squared() < 1e-12 {
        x = y.any_orthonormal_vector();
    }
    let x = x.normalize();
    Mat3::from_cols(x, y, x.cross(y))
}

/// The pelvis frame of source joints: x along the hip line (right to left
/// hip), y the world's up made perpendicular to it.
fn pelvis_frame(j: &[Vec3; NUM_JOINTS]) -> Mat3 {
    let x = (j[J::L_HIP] - j[J::R_HIP]).normalize_or(Vec3::X);
    let mut y = Vec3::Y - x * x.y;
    if y.length_squared() < 1e-8 {
        y = x.any_orthonormal_vector();
    }
    let y = y.normalize();
    Mat3::from_cols(x, y, x.cross(y))
}

/// The thorax frame of source joints: y along the spine, x along the
/// shoulder line made perpendicular to it.
fn thorax_frame(j: &[Vec3; NUM_JOINTS]) -> Mat3 {
    ortho_frame(j[J::L_SHOULDER] - j[J::R_SHOULDER], j[J::THORAX] - j[J::PELVIS])
}

/// Fits the body to source joints: mean segment lengths, mean hip and
/// shoulder offsets; radii from the stature those lengths imply.
pub fn fit_shape(frames: &[[Vec3; NUM_JOINTS]]) -> BodyShape {
    let n = frames.len().max(1) as f32;
    let mean_dist = |a: usize, b: usize| frames.iter().map(|j| j[a].distance(j[b])).sum::<f32>() / n;
    let mean_local = |joint: usize, origin: usize, frame: &dyn Fn(&[Vec3; NUM_JOINTS]) -> Mat3| {
        let s: Vec3 = frames.iter().map(|j| frame(j).transpose() * (j[joint] - j[origin])).sum();
        (s / n).to_array()
    };
    let mut shape = BodyShape {
        torso: mean_dist(J::PELVIS, J::THORAX),
        head: mean_dist(J::THORAX, J::HEAD),
        upper_arm: [mean_dist(J::L_SHOULDER, J::L_ELBOW), mean_dist(J::R_SHOULDER, J::R_ELBOW)],
        lower_arm: [mean_dist(J::L_ELBOW, J::L_WRIST), mean_dist(J::R_ELBOW, J::R_WRIST)],
        thigh: [mean_dist(J::L_HIP, J::L_KNEE), mean_dist(J::R_HIP, J::R_KNEE)],
        shin: [mean_dist(J::L_KNEE, J::L_ANKLE), mean_dist(J::R_KNEE, J::R_ANKLE)],
        hip_offset: [mean_local(J::L_HIP, J::PELVIS, &pelvis_frame), mean_local(J::R_HIP, J::PELVIS, &pelvis_frame)],
        shoulder_offset: [
            mean_local(J::L_SHOULDER, J::THORAX, &thorax_frame),
            mean_local(J::R_SHOULDER, J::THORAX, &thorax_frame),
        ],
        radii: BodyShape::default().radii,
    };
    shape.radii = BodyShape::from_stature(shape.stature()).radii;
    shape
}

/// Solves joint angles frame by frame; remembers each limb's bend plane so
/// that a straight limb keeps the twist it had.
#[derive(Debug, Clone, Default)]
pub struct Retargeter {
    bend_axis: [Option<Vec3>; 4],
}

impl Retargeter {
    /// The pose whose joints point along the source's segments.
    pub fn solve(&mut self, j: &[Vec3; NUM_JOINTS]) -> Pose {
        let mut p = [0.0f32; POSE_DIM];
        let mut set = |d: Dof, v: f32| p[d as usize] = v;
        let root = pelvis_frame(j);
        let (yaw, pitch, roll) = body::root_angles(root);
        set(Dof::RootTx, j[J::PELVIS].x);
        set(Dof::RootTy, j[J::PELVIS].y);
        set(Dof::RootTz, j[J::PELVIS].z);
        set(Dof::RootYaw, yaw);
        set(Dof::RootPitch, pitch);
        set(Dof::RootRoll, roll);
        let torso = thorax_frame(j);
        let (sx, sz, tw) = body::swing_twist_angles(root.transpose() * torso, Vec3::Y);
        set(Dof::TorsoSwingX, sx);
        set(Dof::TorsoSwingZ, sz);
        set(Dof::TorsoTwist, tw);
        // The head is one point: the neck's twist is unobservable and left at zero.
        let dir = torso.transpose() * (j[J::HEAD] - j[J::THORAX]).normalize_or(Vec3::Y);
        let (sx, sz, _) = body::swing_twist_angles(swing_to(dir, Vec3::Y), Vec3::Y);
        set(Dof::NeckSwingX, sx);
        set(Dof::NeckSwingZ, sz);
        // (slot, parent frame, proximal, middle, distal, bend sign, dofs)
        // The elbow bends toward the upper arm's +z, the knee toward the thigh's −z.
        let limbs = [
            (
                0,
                torso,
                J::L_SHOULDER,
                J::L_ELBOW,
                J::L_WRIST,
                1.0,
                [Dof::LShoulderSwingX, Dof::LShoulderSwingZ, Dof::LShoulderTwist, Dof::LElbowFlex],
            ),
            (
                1,
                torso,
                J::R_SHOULDER,
                J::R_ELBOW,
                J::R_WRIST,
                1.0,
                [Dof::RShoulderSwingX, Dof::RShoulderSwingZ, Dof::RShoulderTwist, Dof::RElbowFlex],
            ),
            (
                2,
                root,
                J::L_HIP,
                J::L_KNEE,
                J::L_ANKLE,
                -1.0,
                [Dof::LHipSwingX, Dof::LHipSwingZ, Dof::LHipTwist, Dof::LKneeFlex],
            ),
            (
                3,
                root,
                J::R_HIP,
                J::R_KNEE,
                J::R_ANKLE,
                -1.0,
                [Dof::RHipSwingX, Dof::RHipSwingZ, Dof::RHipTwist, Dof::RKneeFlex],
            ),
        ];
        for (slot, parent, a, b, c, sign, dofs) in limbs {
            let u = (j[b] - j[a]).normalize_or(Vec3::NEG_Y);
            let f = (j[c] - j[b]).normalize_or(u);
            let perp = f - u * f.dot(u);
            let z = if perp.length() > 1e-3 {
                perp.normalize() * sign
            } else {
                // Straight limb: keep the last bend plane, or the parent's z.
                let hint = self.bend_axis[slot].unwrap_or(parent.z_axis);
                let h = hint - u * hint.dot(u);
                if h.length_squared() > 1e-8 {
                    h.normalize()
                } else {
                    u.any_orthonormal_vector()
                }
            };
            self.bend_axis[slot] = Some(z);
            let y = -u;
            let frame = Mat3::from_cols(y.cross(z), y, z);
            let (sx, sz, tw) = body::swing_twist_angles(parent.transpose() * frame, Vec3::NEG_Y);
            let flex = u.cross(f).length().atan2(u.dot(f));
            for (d, v) in dofs.iter().zip([sx, sz, tw, flex]) {
                p[*d as usize] = v;
            }
        }
        p
    }
}

/// The minimal rotation taking `from` to the unit vector `to`.
fn swing_to(to: Vec3, from: Vec3) -> Mat3 {
    let axis = from.cross(to);
    let s = axis.length();
    let c = from.dot(to);
    if s < 1e-7 {
        return if c > 0.0 { Mat3::IDENTITY } else { Mat3::from_rotation_x(std::f32::consts::PI) };
    }
    Mat3::from_axis_angle(axis / s, s.atan2(c))
}

/// A clip retargeted onto the sillywalk body.
#[derive(Debug, Clone)]
pub struct Retargeted {
    pub rig: String,
    pub shape: BodyShape,
    pub poses: Vec<Pose>,
    /// The source's 15 joints per frame (metres).
    pub source: Vec<[Vec3; NUM_JOINTS]>,
    /// Mean and max distance (metres) between the fitted skeleton's joints and the source's.
    pub mean_error: f32,
    pub max_error: f32,
}

/// Retargets a clip: chooses the rig, fits the shape, solves every frame
/// and measures how far the fitted skeleton's joints are from the source's.
pub fn retarget(clip: &Clip, map: Option<&RigMap>) -> Result<Retargeted> {
    let (rig, idx) = choose_rig(clip, map)?;
    let source = source_joints(clip, &idx);
    let shape = fit_shape(&source);
    let mut solver = Retargeter::default();
    let poses: Vec<Pose> = source.iter().map(|j| solver.solve(j)).collect();
    let (mean_error, max_error) = joint_errors(&shape, &poses, &source);
    // A skeleton of absurd sizes (a root at 1e30, bones of 1e-38) fits to
    // no body: say so rather than hand NaN on.
    let finite = mean_error.is_finite() && max_error.is_finite() && poses.iter().flatten().all(|v| v.is_finite());
    if let Err(e) = shape.validate().and_then(|_| if finite { Ok(()) } else { Err("not finite".to_string()) }) {
        return Err(Error::Rig {
            path: clip.path.clone(),
            msg: format!("the skeleton does not fit a human body ({e})"),
        });
    }
    Ok(Retargeted { rig: rig.name, shape, poses, source, mean_error, max_error })
}

/// Mean and max joint distance (metres) between poses and target joints.
pub fn joint_errors(shape: &BodyShape, poses: &[Pose], target: &[[Vec3; NUM_JOINTS]]) -> (f32, f32) {
    let mut sum = 0.0f64;
    let mut max = 0.0f32;
    let mut n = 0usize;
    for (p, t) in poses.iter().zip(target) {
        let sk = body::forward_kinematics(shape, p);
        for (a, b) in sk.joints.iter().zip(t.iter()) {
            let d = a.distance(*b);
            sum += d as f64;
            max = max.max(d);
            n += 1;
        }
    }
    ((sum / n.max(1) as f64) as f32, max)
}
