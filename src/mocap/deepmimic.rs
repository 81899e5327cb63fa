//! DeepMimic motion files (`{"Loop": …, "Frames": [[44 numbers], …]}`) on
//! the DeepMimic humanoid.
//!
//! Each frame: duration (s); root position (m, y up); root, chest and neck
//! quaternions (w, x, y, z); right hip quaternion, knee angle, ankle
//! quaternion, shoulder quaternion, elbow angle; the same for the left side.
//! Rotations are relative to the parent; knees and elbows turn about their
//! z axis. The humanoid faces +x with its right side toward +z.

use super::Clip;
use crate::error::{read_text, Error, Result};
use glam::{Mat3, Quat, Vec3};
use std::path::Path;

/// Numbers per frame.
pub(crate) const FRAME_LEN: usize = 44;

/// Scale of `humanoid.urdf`'s lengths in the motion files (pybullet loads
/// the humanoid with `globalScaling=0.25`).
const S: f32 = 0.25;

// Joint origins relative to the parent link, from `humanoid.urdf` (× S).
const CHEST: [f32; 3] = [0.0, 0.944604, 0.0];
const NECK: [f32; 3] = [0.0, 0.895576, 0.0];
/// Crown of the head: the neck link's sphere centre (0.70) plus its radius (0.41).
const CROWN: [f32; 3] = [0.0, 1.11, 0.0];
const HIP: [f32; 3] = [0.0, 0.0, 0.339548];
const KNEE: [f32; 3] = [0.0, -1.686184, 0.0];
const ANKLE: [f32; 3] = [0.0, -1.639_48, 0.0];
const SHOULDER: [f32; 3] = [-0.096200, 0.974000, 0.732440];
const ELBOW: [f32; 3] = [0.0, -1.099152, 0.0];
const WRIST: [f32; 3] = [0.0, -1.035788, 0.0];

/// Names of the positions a DeepMimic clip yields.
pub(crate) const JOINTS: [&str; 16] = [
    "root",
    "chest",
    "neck",
    "head",
    "right_hip",
    "right_knee",
    "right_ankle",
    "right_shoulder",
    "right_elbow",
    "right_wrist",
    "left_hip",
    "left_knee",
    "left_ankle",
    "left_shoulder",
    "left_elbow",
    "left_wrist",
];

fn off(v: [f32; 3], side: f32) -> Vec3 {
    Vec3::new(v[0], v[1], v[2] * side) * S
}

fn quat(f: &[f32], i: usize) -> Mat3 {
    Mat3::from_quat(Quat::from_xyzw(f[i + 1], f[i + 2], f[i + 3], f[i]).normalize())
}

/// Joint positions of one frame, in [`JOINTS`] order.
pub(crate) fn frame_positions(f: &[f32]) -> Vec<Vec3> {
    let root = Vec3::new(f[1], f[2], f[3]);
    let r_root = quat(f, 4);
    let chest = root + r_root * off(CHEST, 1.0);
    let r_chest = r_root * quat(f, 8);
    let neck = chest + r_chest * off(NECK, 1.0);
    let r_neck = r_chest * quat(f, 12);
    let head = neck + r_neck * off(CROWN, 1.0);
    // (hip quat, knee angle, shoulder quat, elbow angle) offsets; right side is +z.
    let side = |hq: usize, ka: usize, sq: usize, ea: usize, s: f32| {
        let hip = root + r_root * off(HIP, s);
        let r_hip = r_root * quat(f, hq);
        let knee = hip + r_hip * off(KNEE, s);
        let r_knee = r_hip * Mat3::from_rotation_z(f[ka]);
        let ankle = knee + r_knee * off(ANKLE, s);
        let shoulder = chest + r_chest * off(SHOULDER, s);
        let r_sh = r_chest * quat(f, sq);
        let elbow = shoulder + r_sh * off(ELBOW, s);
        let r_el = r_sh * Mat3::from_rotation_z(f[ea]);
        let wrist = elbow + r_el * off(WRIST, s);
        [hip, knee, ankle, shoulder, elbow, wrist]
    };
    let r = side(16, 20, 25, 29, 1.0);
    let l = side(30, 34, 39, 43, -1.0);
    let mut v = vec![root, chest, neck, head];
    v.extend_from_slice(&r);
    v.extend_from_slice(&l);
    v
}

/// Reads a DeepMimic motion file.
pub fn read(path: &Path) -> Result<Clip> {
    let text = read_text(path)?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        Error::file(path, format!("not a motion file this program reads (BVH, AMC or DeepMimic JSON): {e}"))
    })?;
    let frames = json
        .get("Frames")
        .and_then(|f| f.as_array())
        .ok_or_else(|| Error::file(path, "a DeepMimic motion needs a \"Frames\" array"))?;
    let mut out = Vec::with_capacity(frames.len());
    let mut duration = None;
    for (i, fr) in frames.iter().enumerate() {
        let nums: Vec<f32> = fr
            .as_array()
            .ok_or_else(|| Error::file(path, format!("frame {i} is not an array")))?
            .iter()
            .map(|v| v.as_f64().map(|x| x as f32).filter(|x| x.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .ok_or_else(|| Error::file(path, format!("frame {i} has a value that is not a number")))?;
        if nums.len() != FRAME_LEN {
            return Err(Error::file(
                path,
                format!("frame {i} has {} numbers, a DeepMimic frame has {FRAME_LEN}", nums.len()),
            ));
        }
        // The last frame of a looped clip may have duration 0: it only closes the loop.
        let last = i + 1 == frames.len();
        if nums[0] < 0.0 || (nums[0] == 0.0 && !last) {
            return Err(Error::file(path, format!("frame {i} has a non-positive duration {}", nums[0])));
        }
        duration.get_or_insert(nums[0]);
        out.push(frame_positions(&nums));
    }
    let duration = duration.ok_or_else(|| Error::file(path, "the motion has no frames"))?;
    Ok(Clip {
        path: path.to_path_buf(),
        format: "deepmimic",
        fps: 1.0 / duration,
        joint_names: JOINTS.iter().map(|s| s.to_string()).collect(),
        frames: out,
        unit_m: 1.0,
        looped: json.get("Loop").and_then(|l| l.as_str()) == Some("wrap"),
    })
}
