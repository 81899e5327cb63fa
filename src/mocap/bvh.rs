//! BVH (Biovision hierarchy): reader for any rig, writer for the sillywalk skeleton.

use super::{Clip, Tokens};
use crate::body::{self, BodyShape, Dof, Pose, Skeleton};
use crate::error::{read_text, write_atomic, Error, Result};
use glam::{Mat3, Vec3};
use std::fmt::Write as _;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Channel {
    Pos(usize),
    Rot(usize),
}

#[derive(Debug, Clone)]
struct Joint {
    name: String,
    parent: Option<usize>,
    offset: Vec3,
    channels: Vec<Channel>,
}

/// Length units a BVH file may use, metres per unit: metres, centimetres,
/// inches, the CMU/Acclaim unit (inch / 0.45) and millimetres.
const UNITS: [(f32, &str); 5] = [(1.0, "m"), (0.01, "cm"), (0.0254, "in"), (0.0254 / 0.45, "cmu"), (0.001, "mm")];

/// Reads a BVH file. End sites are named after their joint, `NAME_end`.
/// With `unit_m` absent, the length unit is the one of `UNITS` that makes
/// the rest skeleton's extent closest to a 1.6 m adult.
pub fn read(path: &Path, unit_m: Option<f32>) -> Result<Clip> {
    let text = read_text(path)?;
    let mut t = Tokens::new(path, &text);
    t.expect("HIERARCHY")?;
    t.expect("ROOT")?;
    let mut joints = Vec::new();
    let name = t.next()?.to_string();
    parse_joint(&mut t, &mut joints, name, None, 0)?;
    t.expect("MOTION")?;
    t.expect("Frames:")?;
    let n_frames = t.number()?;
    if n_frames < 0.0 || n_frames.fract() != 0.0 {
        return Err(t.err(format!("bad frame count {n_frames}")));
    }
    let n_frames = n_frames as usize;
    t.expect("Frame")?;
    t.expect("Time:")?;
    let frame_time = t.number()?;
    if frame_time <= 0.0 {
        return Err(t.err(format!("frame time must be positive, found {frame_time}")));
    }
    let n_channels: usize = joints.iter().map(|j| j.channels.len()).sum();
    if n_channels == 0 {
        return Err(Error::file(path, "no joint has a channel: the file holds no motion"));
    }
    let want = n_frames.saturating_mul(n_channels);
    if t.remaining() < want {
        return Err(Error::file(
            path,
            format!(
                "truncated motion: {n_frames} frames of {n_channels} channels need {want} numbers, found {}",
                t.remaining()
            ),
        ));
    }
    let rest: Vec<Vec3> = global_positions(&joints, &vec![0.0; n_channels]);
    let unit = match unit_m {
        Some(u) => u,
        None => infer_unit(&rest),
    };
    let mut values = vec![0.0f32; n_channels];
    let mut frames = Vec::with_capacity(n_frames);
    for _ in 0..n_frames {
        for v in values.iter_mut() {
            *v = t.number()?;
        }
        frames.push(global_positions(&joints, &values).into_iter().map(|p| p * unit).collect());
    }
    if t.remaining() > 0 {
        return Err(t.err(format!("{} numbers after the {n_frames} frames the header announced", t.remaining())));
    }
    Ok(Clip {
        path: path.to_path_buf(),
        format: "bvh",
        fps: 1.0 / frame_time,
        joint_names: joints.into_iter().map(|j| j.name).collect(),
        frames,
        unit_m: unit,
        looped: false,
    })
}

fn infer_unit(rest: &[Vec3]) -> f32 {
    let mut extent = 0.0f32;
    for a in rest {
        for b in rest {
            extent = extent.max(a.distance(*b));
        }
    }
    if extent <= 0.0 {
        return 1.0;
    }
    UNITS
        .iter()
        .min_by(|a, b| {
            let ea = (extent * a.0 / 1.6).ln().abs();
            let eb = (extent * b.0 / 1.6).ln().abs();
            ea.total_cmp(&eb)
        })
        .map(|u| u.0)
        .unwrap_or(1.0)
}

/// The deepest joint nesting read (a human rig is about 10 deep).
const MAX_DEPTH: usize = 256;
/// The most joints read (a rig with fingers and face has a few hundred).
const MAX_JOINTS: usize = 2000;

fn parse_joint(
    t: &mut Tokens,
    joints: &mut Vec<Joint>,
    name: String,
    parent: Option<usize>,
    depth: usize,
) -> Result<()> {
    if depth > MAX_DEPTH || joints.len() >= MAX_JOINTS {
        return Err(t.err(format!("over {MAX_JOINTS} joints or nested over {MAX_DEPTH} deep")));
    }
    t.expect("{")?;
    t.expect("OFFSET")?;
    let offset = Vec3::new(t.number()?, t.number()?, t.number()?);
    t.expect("CHANNELS")?;
    let n = t.number()?;
    if !(0.0..=6.0).contains(&n) || n.fract() != 0.0 {
        return Err(t.err(format!("joint '{name}': bad channel count {n}")));
    }
    let mut channels = Vec::new();
    for _ in 0..n as usize {
        let c = t.next()?;
        channels.push(match c.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Pos(0),
            "yposition" => Channel::Pos(1),
            "zposition" => Channel::Pos(2),
            "xrotation" => Channel::Rot(0),
            "yrotation" => Channel::Rot(1),
            "zrotation" => Channel::Rot(2),
            _ => return Err(t.err(format!("joint '{name}': unknown channel '{c}'"))),
        });
    }
    let me = joints.len();
    joints.push(Joint { name: name.clone(), parent, offset, channels });
    loop {
        match t.next()? {
            "JOINT" => {
                let child = t.next()?.to_string();
                parse_joint(t, joints, child, Some(me), depth + 1)?;
            }
            "End" => {
                t.expect("Site")?;
                t.expect("{")?;
                t.expect("OFFSET")?;
                let offset = Vec3::new(t.number()?, t.number()?, t.number()?);
                t.expect("}")?;
                joints.push(Joint { name: format!("{name}_end"), parent: Some(me), offset, channels: vec![] });
            }
            "}" => return Ok(()),
            other => return Err(t.err(format!("joint '{name}': unexpected '{other}'"))),
        }
    }
}

fn axis_rotation(axis: usize, deg: f32) -> Mat3 {
    let a = deg.to_radians();
    match axis {
        0 => Mat3::from_rotation_x(a),
        1 => Mat3::from_rotation_y(a),
        _ => Mat3::from_rotation_z(a),
    }
}

/// Global joint positions for one frame of channel values (file units).
/// A joint's rotation channels compose in the order written, and its
/// position channels add to its offset.
fn global_positions(joints: &[Joint], values: &[f32]) -> Vec<Vec3> {
    let mut pos = vec![Vec3::ZERO; joints.len()];
    let mut rot = vec![Mat3::IDENTITY; joints.len()];
    let mut k = 0;
    for (i, j) in joints.iter().enumerate() {
        let mut local_t = j.offset;
        let mut local_r = Mat3::IDENTITY;
        for c in &j.channels {
            let v = values[k];
            k += 1;
            match *c {
                Channel::Pos(a) => local_t[a] += v,
                Channel::Rot(a) => local_r *= axis_rotation(a, v),
            }
        }
        match j.parent {
            None => {
                pos[i] = local_t;
                rot[i] = local_r;
            }
            Some(p) => {
                pos[i] = pos[p] + rot[p] * local_t;
                rot[i] = rot[p] * local_r;
            }
        }
    }
    pos
}

/// Euler angles (degrees) of `r = Rz(z) · Rx(x) · Ry(y)`, the order the
/// writer's `Zrotation Xrotation Yrotation` channels compose in.
fn zxy_degrees(r: Mat3) -> [f32; 3] {
    // Rz·Rx·Ry has row 2 = (−cx·sy, sx, cx·cy) and column 1 = (−sz·cx, cz·cx, sx).
    let x = r.y_axis.z.clamp(-1.0, 1.0).asin();
    let (z, y) = if r.y_axis.z.abs() < 0.999_999 {
        ((-r.y_axis.x).atan2(r.y_axis.y), (-r.x_axis.z).atan2(r.z_axis.z))
    } else {
        // Gimbal lock: put all of the remaining rotation into z.
        (r.x_axis.y.atan2(r.x_axis.x), 0.0)
    };
    [z.to_degrees(), x.to_degrees(), y.to_degrees()]
}

/// The writer's hierarchy: (name, parent index, which rotation drives its
/// children). `spine` sits on the pelvis and carries the torso rotation so
/// that the hips (on the pelvis) and the thorax (on the torso) can differ.
const WRITER_JOINTS: [(&str, Option<usize>); 16] = [
    ("pelvis", None),
    ("l_hip", Some(0)),
    ("l_knee", Some(1)),
    ("l_ankle", Some(2)),
    ("r_hip", Some(0)),
    ("r_knee", Some(4)),
    ("r_ankle", Some(5)),
    ("spine", Some(0)),
    ("thorax", Some(7)),
    ("head", Some(8)),
    ("l_shoulder", Some(7)),
    ("l_elbow", Some(10)),
    ("l_wrist", Some(11)),
    ("r_shoulder", Some(7)),
    ("r_elbow", Some(13)),
    ("r_wrist", Some(14)),
];

/// Writes poses of the sillywalk skeleton as BVH (metres, y up; root with
/// six channels, every other joint `Zrotation Xrotation Yrotation`), which
/// [`read`] reads back to the same joints under the `sillywalk` rig.
pub fn write(path: &Path, shape: &BodyShape, poses: &[Pose], fps: f32) -> Result<()> {
    let text = to_string(path, shape, poses, fps)?;
    write_atomic(path, text.as_bytes())
}

/// The BVH text of [`write()`].
pub fn to_string(path: &Path, shape: &BodyShape, poses: &[Pose], fps: f32) -> Result<String> {
    if !(fps.is_finite() && (0.1..=1000.0).contains(&fps)) {
        return Err(Error::file(path, format!("frame rate {fps} is not 0.1 to 1000 frames a second")));
    }
    if poses.is_empty() {
        return Err(Error::file(path, "no frames to write"));
    }
    shape.validate().map_err(|e| Error::file(path, format!("the body: {e}")))?;
    let offsets = writer_offsets(shape);
    let mut s = String::from("HIERARCHY\n");
    write_joint(&mut s, 0, 0, &offsets);
    let _ = writeln!(s, "MOTION\nFrames: {}\nFrame Time: {:.8}", poses.len(), 1.0 / fps);
    for p in poses {
        let sk = body::forward_kinematics(shape, p);
        let globals = writer_rotations(&sk);
        let mut row: Vec<f32> = vec![p[Dof::RootTx as usize], p[Dof::RootTy as usize], p[Dof::RootTz as usize]];
        for (i, (_, parent)) in WRITER_JOINTS.iter().enumerate() {
            let local = match parent {
                None => globals[i],
                Some(q) => globals[*q].transpose() * globals[i],
            };
            row.extend_from_slice(&zxy_degrees(local));
        }
        if let Some(v) = row.iter().find(|v| !(v.is_finite() && v.abs() <= MAX_WRITTEN)) {
            return Err(Error::file(path, format!("a pose holds {v}, not a finite number up to {MAX_WRITTEN}")));
        }
        let line: Vec<String> = row.iter().map(|v| format!("{v:.6}")).collect();
        s.push_str(&line.join(" "));
        s.push('\n');
    }
    Ok(s)
}

/// The largest channel value written (metres or degrees).
const MAX_WRITTEN: f32 = 1e6;

fn writer_offsets(shape: &BodyShape) -> [Vec3; 16] {
    let v = Vec3::from_array;
    let down = |l: f32| Vec3::new(0.0, -l, 0.0);
    let up = Vec3::new(0.0, shape.torso, 0.0);
    [
        Vec3::ZERO,
        v(shape.hip_offset[0]),
        down(shape.thigh[0]),
        down(shape.shin[0]),
        v(shape.hip_offset[1]),
        down(shape.thigh[1]),
        down(shape.shin[1]),
        Vec3::ZERO,
        up,
        Vec3::new(0.0, shape.head, 0.0),
        up + v(shape.shoulder_offset[0]),
        down(shape.upper_arm[0]),
        down(shape.lower_arm[0]),
        up + v(shape.shoulder_offset[1]),
        down(shape.upper_arm[1]),
        down(shape.lower_arm[1]),
    ]
}

/// Global rotation of each writer joint: the frame its children hang from.
fn writer_rotations(sk: &Skeleton) -> [Mat3; 16] {
    use body::limb as l;
    let f = &sk.limb_frames;
    [
        sk.root,
        f[l::L_THIGH],
        f[l::L_SHIN],
        f[l::L_SHIN],
        f[l::R_THIGH],
        f[l::R_SHIN],
        f[l::R_SHIN],
        f[l::TORSO],
        f[l::HEAD],
        f[l::HEAD],
        f[l::L_UPPER_ARM],
        f[l::L_LOWER_ARM],
        f[l::L_LOWER_ARM],
        f[l::R_UPPER_ARM],
        f[l::R_LOWER_ARM],
        f[l::R_LOWER_ARM],
    ]
}

fn write_joint(s: &mut String, i: usize, depth: usize, offsets: &[Vec3; 16]) {
    let ind = "  ".repeat(depth);
    let (name, parent) = WRITER_JOINTS[i];
    let o = offsets[i];
    if parent.is_none() {
        let _ = writeln!(s, "ROOT {name}\n{{\n{ind}  OFFSET 0 0 0");
        let _ = writeln!(s, "{ind}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
    } else {
        let _ = writeln!(s, "{ind}JOINT {name}\n{ind}{{\n{ind}  OFFSET {:.6} {:.6} {:.6}", o.x, o.y, o.z);
        let _ = writeln!(s, "{ind}  CHANNELS 3 Zrotation Xrotation Yrotation");
    }
    let children: Vec<usize> = (0..WRITER_JOINTS.len()).filter(|c| WRITER_JOINTS[*c].1 == Some(i)).collect();
    if children.is_empty() {
        let _ = writeln!(s, "{ind}  End Site\n{ind}  {{\n{ind}    OFFSET 0 0 0\n{ind}  }}");
    }
    for c in children {
        write_joint(s, c, depth + 1, offsets);
    }
    let _ = writeln!(s, "{ind}}}");
}
