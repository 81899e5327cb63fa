//! `sillywalk detect`'s output: MediaPipe's landmark layout (the one the
//! bundled `mediapipe/*.json` has, so every keypoint reader of sillywalk
//! reads it), with each frame's 15 joints in joints2d.json's terms beside.

use super::blazepose::Landmarks;
use crate::body::{JOINT_NAMES, NUM_JOINTS};
use crate::formats::keypoints::{to_joints, KeypointFormat};
use crate::Result;
use glam::Vec2;
use serde_json::{json, Value};
use std::path::Path;

/// BlazePose's 33 landmarks, in order.
pub const LANDMARK_ORDER: &str = "BlazePose 33: 0 nose, 1 left_eye_inner, 2 left_eye, 3 left_eye_outer, 4 right_eye_inner, 5 right_eye, 6 right_eye_outer, 7 left_ear, 8 right_ear, 9 mouth_left, 10 mouth_right, 11 left_shoulder, 12 right_shoulder, 13 left_elbow, 14 right_elbow, 15 left_wrist, 16 right_wrist, 17 left_pinky, 18 right_pinky, 19 left_index, 20 right_index, 21 left_thumb, 22 right_thumb, 23 left_hip, 24 right_hip, 25 left_knee, 26 right_knee, 27 left_ankle, 28 right_ankle, 29 left_heel, 30 right_heel, 31 left_foot_index, 32 right_foot_index";

/// The 15 joints of a frame's landmarks (the same mapping the MediaPipe reader
/// makes), in sillywalk's pixels (centres at half-integers), and their confidences.
pub fn joints_of(l: &Landmarks) -> ([Vec2; NUM_JOINTS], [f32; NUM_JOINTS]) {
    let raw: Vec<(Vec2, f32)> = l.image.iter().map(|p| (Vec2::new(p[0], p[1]), p[3])).collect();
    let f = to_joints(KeypointFormat::MediaPipe33, &raw);
    (f.joints.map(|j| j + Vec2::splat(0.5)), f.confidence)
}

fn round(v: f32, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (v as f64 * s).round() / s
}

/// The file's JSON for `frames` (video frame index, the pose or `None`): every
/// index from the first to the last, the ones not detected (or skipped) `null`.
/// `swapped` lists the positions in `frames` whose left and right were relabelled ([`super::sides`]).
pub fn to_json(source: &str, frames: &[(usize, Option<Landmarks>)], swapped: &[usize]) -> Value {
    let (first, last) = match (frames.first(), frames.last()) {
        (Some(a), Some(b)) => (a.0, b.0),
        _ => (0, 0),
    };
    let by_index: std::collections::HashMap<usize, &Option<Landmarks>> = frames.iter().map(|(i, l)| (*i, l)).collect();
    let relabelled: std::collections::HashSet<usize> = swapped.iter().map(|&k| frames[k].0).collect();
    let out: Vec<Value> = (first..=last.max(first))
        .filter(|_| !frames.is_empty())
        .map(|i| match by_index.get(&i) {
            Some(Some(l)) => {
                let (j, c) = joints_of(l);
                json!({
                    "index": i,
                    "landmarks_px": l.image.iter().map(|p| [round(p[0], 2), round(p[1], 2), round(p[2], 4), round(p[3], 4)]).collect::<Vec<_>>(),
                    "world_m": l.world.iter().map(|p| [round(p[0], 4), round(p[1], 4), round(p[2], 4)]).collect::<Vec<_>>(),
                    "joints2d_px": j.iter().map(|p| [round(p.x, 2), round(p.y, 2)]).collect::<Vec<_>>(),
                    "confidence": c.iter().map(|&c| round(c, 4)).collect::<Vec<_>>(),
                    "pose_flag": round(l.flag, 4),
                    "sides_swapped": relabelled.contains(&i),
                })
            }
            Some(None) => json!({"index": i, "landmarks_px": null, "world_m": null, "joints2d_px": null, "confidence": null, "missing": "no person"}),
            None => json!({"index": i, "landmarks_px": null, "world_m": null, "joints2d_px": null, "confidence": null, "missing": "not detected (skipped)"}),
        })
        .collect();
    json!({
        "source": source,
        "landmark_order": LANDMARK_ORDER,
        "units": "landmarks_px: [x, y] in the frames' pixels (MediaPipe's: normalised × size), z (MediaPipe's relative depth, image-width units), visibility; world_m: metres, hip-centred, MediaPipe's axes (x right, y down, z away from the camera); joints2d_px: the 15 joints in sillywalk's pixels (centres at half-integers), confidence the landmarks' visibility",
        "joint_names": JOINT_NAMES,
        "frames": out,
    })
}

/// Writes the file atomically.
pub fn write(path: &Path, source: &str, frames: &[(usize, Option<Landmarks>)], swapped: &[usize]) -> Result<()> {
    write_json(path, &to_json(source, frames, swapped))
}

/// Writes [`to_json`]'s JSON atomically.
pub fn write_json(path: &Path, v: &Value) -> Result<()> {
    let text = serde_json::to_string(v).expect("JSON of numbers");
    crate::error::write_atomic(path, text.as_bytes())
}

/// A single-frame 3D detector's joints in one frame.
#[derive(Debug, Clone)]
pub struct DetectedJoints {
    /// The 15 joints in 3D ([`world_joints`]: metres, its camera's axes).
    pub world: [glam::Vec3; NUM_JOINTS],
    /// Where it saw them in the image (the file's `landmarks_px` as the 15
    /// joints, in its frames' pixels, sillywalk's convention as
    /// [`joints_of`]), where the file has them.
    pub image: Option<crate::formats::joints2d::Frame2d>,
}

/// A single-frame 3D detector's joints by video frame index.
pub type WorldJoints = std::collections::HashMap<usize, DetectedJoints>;

/// BlazePose's 33 world landmarks as the 15 joints: the hips' and
/// shoulders' midpoints for the pelvis and thorax, the head's crown above
/// the ears' midpoint (as the 2D reader places it), the limbs' landmarks.
pub fn world_joints(w: &[glam::Vec3; 33]) -> [glam::Vec3; NUM_JOINTS] {
    use crate::body::joint as J;
    let thorax = 0.5 * (w[11] + w[12]);
    let ears = 0.5 * (w[7] + w[8]);
    let mut e = [glam::Vec3::ZERO; NUM_JOINTS];
    e[J::PELVIS] = 0.5 * (w[23] + w[24]);
    e[J::THORAX] = thorax;
    e[J::HEAD] = ears + 0.5 * (ears - thorax);
    for (j, k) in (J::L_SHOULDER..NUM_JOINTS).zip(crate::formats::keypoints::MEDIAPIPE_LIMBS) {
        e[j] = w[k];
    }
    e
}

/// A frame's 33 `landmarks_px` ([x, y, z, visibility]) as the 15 joints
/// in sillywalk's pixels, as [`joints_of`] makes them; `None` where they
/// are not 33 landmarks of finite numbers.
fn image_joints(l: &Value) -> Option<crate::formats::joints2d::Frame2d> {
    use crate::formats::joints2d::MAX_COORD_PX;
    let raw: Vec<(Vec2, f32)> = l
        .as_array()?
        .iter()
        .map(|q| {
            let n = |i: usize| {
                q.get(i).and_then(Value::as_f64).map(|x| x as f32).filter(|x| x.is_finite() && x.abs() <= MAX_COORD_PX)
            };
            Some((Vec2::new(n(0)?, n(1)?), n(3)?))
        })
        .collect::<Option<_>>()?;
    if raw.len() != 33 {
        return None;
    }
    let mut f = to_joints(KeypointFormat::MediaPipe33, &raw);
    f.joints = f.joints.map(|j| j + Vec2::splat(0.5));
    Some(f)
}

/// Each frame's world landmarks of a landmark file (MediaPipe's layout,
/// `world_m`: metres, its camera's axes) as [`world_joints`], by video
/// frame index; frames without them left out. `None` where the file has
/// no world landmarks at all (another keypoint layout).
pub fn read_world_joints(path: &Path) -> Result<Option<WorldJoints>> {
    use crate::Error;
    let text = crate::error::read_text(path)?;
    let v: Value = serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not JSON: {e}")))?;
    world_joints_in(&v).map_err(|e| Error::file(path, e))
}

/// [`read_world_joints`] of a landmark file's JSON (e.g. [`to_json`]'s,
/// before it is written: the joints exactly as the file will have them).
pub fn world_joints_in(v: &Value) -> std::result::Result<Option<WorldJoints>, String> {
    let Some(frames) = v.get("frames").and_then(Value::as_array) else { return Ok(None) };
    let mut out = WorldJoints::new();
    for f in frames {
        let Some(w) = f.get("world_m").filter(|w| !w.is_null()) else { continue };
        let index = f.get("index").and_then(Value::as_u64);
        let p: Option<Vec<glam::Vec3>> = w.as_array().map(|a| {
            a.iter()
                .filter_map(|q| {
                    let c: Vec<f32> = q.as_array()?.iter().filter_map(|x| x.as_f64()).map(|x| x as f32).collect();
                    (c.len() == 3 && c.iter().all(|x| x.is_finite() && x.abs() <= 100.0))
                        .then(|| glam::Vec3::new(c[0], c[1], c[2]))
                })
                .collect()
        });
        let (Some(index), Some(p)) = (index, p.and_then(|p| <[glam::Vec3; 33]>::try_from(p).ok())) else {
            return Err(format!(
                "frame {}: world_m is not 33 points of 3 finite numbers (metres) under an index",
                f["index"]
            ));
        };
        let image = match f.get("landmarks_px") {
            None | Some(Value::Null) => None,
            Some(l) => Some(image_joints(l).ok_or_else(|| {
                format!("frame {index}: landmarks_px is not 33 landmarks of [x, y, z, visibility], finite numbers")
            })?),
        };
        out.insert(index as usize, DetectedJoints { world: world_joints(&p), image });
    }
    Ok((!out.is_empty()).then_some(out))
}

/// [`read_world_joints`] where they are asked for (`--depth-hints FILE`):
/// a file without them is an error.
pub fn read_depth_hints(path: &Path) -> Result<WorldJoints> {
    read_world_joints(path)?
        .ok_or_else(|| crate::Error::file(path, "no frame has world landmarks (\"world_m\") to take depth hints from"))
}
