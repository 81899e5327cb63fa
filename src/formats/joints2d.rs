//! 2D keypoint files: sillywalk's `joints2d.json`, COCO-17 and OpenPose
//! BODY_25, mapped onto the 15 joints.
//!
//! - `joints2d.json`: `{joint_names, face_feet_names?, frames: [{index, joints2d_px: [[u, v]; 15], confidence?: [c; 15],
//!   face_feet_px?: [[u, v]; 5], face_feet_confidence?: [c; 5]}]}` (the nose, toes and heels beside the joints).
//! - COCO-17: a JSON array of `{"keypoints": [x, y, v] × 17, "image_id"|"frame"?}`, one per frame.
//! - OpenPose BODY_25: `{"people": [{"pose_keypoints_2d": [x, y, c] × 25}]}`, or an array of them, one per frame.
//!
//! Thorax and pelvis come from the shoulders' and hips' midpoints when the
//! format has none; COCO's head (which it lacks) is the crown estimated
//! above the ears (the ears' midpoint moved away from the thorax by half
//! its distance to it); a joint with confidence below 0.05 is missing.

use super::keypoints::{FaceFeet, KeypointFormat, NUM_FACE_FEET};
use crate::body::{JOINT_NAMES, NUM_JOINTS};
use crate::error::{read_text, Error, Result};
use glam::Vec2;
use serde_json::Value;
use std::path::Path;

/// One frame of 2D joints, pixels, with confidences in [0, 1] (0 = missing).
#[derive(Debug, Clone)]
pub struct Frame2d {
    pub joints: [Vec2; NUM_JOINTS],
    pub confidence: [f32; NUM_JOINTS],
}

/// The largest keypoint coordinate read, pixels (a frame is never a million pixels wide).
pub const MAX_COORD_PX: f32 = 1e6;

/// Below this confidence a keypoint counts as missing.
pub const MIN_CONFIDENCE: f32 = 0.05;

fn in_range(x: f32) -> bool {
    x.is_finite() && x.abs() <= MAX_COORD_PX
}

fn num(v: &Value) -> Option<f32> {
    v.as_f64().map(|x| x as f32)
}

fn triples(path: &Path, arr: &[Value], want: usize, what: &str, frame: usize) -> Result<Vec<(Vec2, f32)>> {
    if arr.len() != 3 * want {
        return Err(Error::file(
            path,
            format!("frame {frame}: {what} needs {} numbers ({want} joints × 3), found {}", 3 * want, arr.len()),
        ));
    }
    let mut out = Vec::with_capacity(want);
    for k in 0..want {
        let (x, y, c) = (num(&arr[3 * k]), num(&arr[3 * k + 1]), num(&arr[3 * k + 2]));
        match (x, y, c) {
            (Some(x), Some(y), Some(c)) if in_range(x) && in_range(y) && c.is_finite() => {
                out.push((Vec2::new(x, y), c))
            }
            _ => {
                return Err(Error::file(
                    path,
                    format!("frame {frame}: keypoint {k} is not three finite numbers within ±{MAX_COORD_PX} px"),
                ))
            }
        }
    }
    Ok(out)
}

/// A person's keypoints of a layout onto the 15 joints (one mapping for every reader: [`super::keypoints`]'s).
fn frame_from(format: KeypointFormat, k: &[(Vec2, f32)]) -> Frame2d {
    super::keypoints::to_joints(format, &k.to_vec())
}

/// Reads any of the three formats: at least one frame, every keypoint finite.
pub fn read(path: &Path) -> Result<Vec<Frame2d>> {
    let text = read_text(path)?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a keypoint file (JSON): {e}")))?;
    let frames = if v.get("frames").is_some() {
        read_joints2d(path, &v)?
    } else if let Some(arr) = v.as_array().filter(|a| a.first().is_some_and(|x| x.get("keypoints").is_some())) {
        arr.iter()
            .enumerate()
            .map(|(i, f)| {
                let kp = f
                    .get("keypoints")
                    .and_then(|k| k.as_array())
                    .ok_or_else(|| Error::file(path, format!("frame {i}: no keypoints array")))?;
                Ok(frame_from(KeypointFormat::Coco17, &triples(path, kp, 17, "a COCO-17 pose", i)?))
            })
            .collect::<Result<Vec<_>>>()?
    } else if v.get("people").is_some()
        || v.as_array().is_some_and(|a| a.first().is_some_and(|x| x.get("people").is_some()))
    {
        let list: Vec<&Value> = match v.as_array() {
            Some(a) => a.iter().collect(),
            None => vec![&v],
        };
        list.iter()
            .enumerate()
            .map(|(i, f)| {
                let kp = f
                    .get("people")
                    .and_then(|p| p.as_array())
                    .and_then(|p| p.first())
                    .and_then(|p| p.get("pose_keypoints_2d"))
                    .and_then(|k| k.as_array())
                    .ok_or_else(|| Error::file(path, format!("frame {i}: no person with pose_keypoints_2d")))?;
                Ok(frame_from(KeypointFormat::Body25, &triples(path, kp, 25, "an OpenPose BODY_25 pose", i)?))
            })
            .collect::<Result<Vec<_>>>()?
    } else {
        return Err(Error::file(path, "unknown keypoint format (joints2d.json with \"frames\", a COCO-17 array with \"keypoints\", or OpenPose with \"people\")"));
    };
    if frames.is_empty() {
        return Err(Error::file(path, "no frames"));
    }
    Ok(frames)
}

fn read_joints2d(path: &Path, v: &Value) -> Result<Vec<Frame2d>> {
    if let Some(names) = v.get("joint_names").and_then(|n| n.as_array()) {
        let names: Vec<&str> = names.iter().filter_map(|n| n.as_str()).collect();
        if names != JOINT_NAMES {
            return Err(Error::file(
                path,
                format!("joint_names must be the 15 sillywalk joints in order ({})", JOINT_NAMES.join(", ")),
            ));
        }
    }
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(path, "\"frames\" is not an array"))?;
    frames
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let pts = f
                .get("joints2d_px")
                .and_then(|p| p.as_array())
                .ok_or_else(|| Error::file(path, format!("frame {i}: no joints2d_px")))?;
            if pts.len() != NUM_JOINTS {
                return Err(Error::file(
                    path,
                    format!("frame {i}: {} joints, joints2d.json has {NUM_JOINTS}", pts.len()),
                ));
            }
            let conf: Vec<f32> = match f.get("confidence").and_then(|c| c.as_array()) {
                Some(c) if c.len() == NUM_JOINTS => c.iter().map(|x| num(x).unwrap_or(f32::NAN)).collect(),
                Some(c) => {
                    return Err(Error::file(
                        path,
                        format!("frame {i}: {} confidences for {NUM_JOINTS} joints", c.len()),
                    ))
                }
                None => vec![1.0; NUM_JOINTS],
            };
            let mut out = [(Vec2::ZERO, 0.0f32); NUM_JOINTS];
            for j in 0..NUM_JOINTS {
                let xy =
                    pts[j].as_array().filter(|a| a.len() == 2).and_then(|a| Some(Vec2::new(num(&a[0])?, num(&a[1])?)));
                match xy {
                    Some(p) if in_range(p.x) && in_range(p.y) && conf[j].is_finite() => out[j] = (p, conf[j]),
                    _ => {
                        return Err(Error::file(
                            path,
                            format!(
                                "frame {i}: joint {} is not two finite numbers within ±{MAX_COORD_PX} px",
                                JOINT_NAMES[j]
                            ),
                        ))
                    }
                }
            }
            Ok(frame_from(KeypointFormat::Joints2d, &out))
        })
        .collect()
}

/// `joints2d.json` text for frames of 2D joints.
pub fn to_json(frames: &[[Vec2; NUM_JOINTS]]) -> String {
    let v = serde_json::json!({
        "joint_names": JOINT_NAMES,
        "frames": frames.iter().enumerate().map(|(i, f)| serde_json::json!({
            "index": i,
            "joints2d_px": f.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    });
    v.to_string()
}

/// `joints2d.json` of `frames` (each with its video frame index), missing
/// joints at confidence 0; with `face_feet` (one per frame, or none) each
/// frame's nose, toes and heels beside them.
pub fn to_json_with_confidence(frames: &[(usize, Frame2d)], face_feet: &[FaceFeet]) -> String {
    let frames: Vec<Value> = frames
        .iter()
        .enumerate()
        .map(|(k, (i, f))| {
            let mut v = serde_json::json!({
                "index": i,
                "joints2d_px": f.joints.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
                "confidence": f.confidence.to_vec(),
            });
            if let Some(ff) = face_feet.get(k) {
                v["face_feet_px"] = serde_json::json!(ff.points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
                v["face_feet_confidence"] = serde_json::json!(ff.confidence.to_vec());
            }
            v
        })
        .collect();
    let mut v = serde_json::json!({ "joint_names": JOINT_NAMES, "frames": frames });
    if !face_feet.is_empty() {
        v["face_feet_names"] = serde_json::json!(FaceFeet::NAMES);
    }
    v.to_string()
}

/// The nose, toes and heels of a `joints2d.json` (`face_feet_names`, then
/// each frame's `face_feet_px` and `face_feet_confidence`), one per frame,
/// [`FaceFeet::MISSING`] where a frame has none; a point below
/// [`MIN_CONFIDENCE`] missing.
pub fn read_face_feet(path: &Path, v: &Value) -> Result<Vec<FaceFeet>> {
    if let Some(names) = v.get("face_feet_names") {
        let names: Vec<&str> = names.as_array().into_iter().flatten().filter_map(|n| n.as_str()).collect();
        if names != FaceFeet::NAMES {
            return Err(Error::file(path, format!("face_feet_names must be {} in order", FaceFeet::NAMES.join(", "))));
        }
    }
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(path, "\"frames\" is not an array"))?;
    frames
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let Some(pts) = f.get("face_feet_px") else {
                return Ok(FaceFeet::MISSING);
            };
            let bad = || {
                Error::file(
                    path,
                    format!(
                        "frame {i}: face_feet_px and face_feet_confidence must be {NUM_FACE_FEET} points of two finite numbers within ±{MAX_COORD_PX} px and {NUM_FACE_FEET} finite confidences"
                    ),
                )
            };
            let pts = pts.as_array().filter(|p| p.len() == NUM_FACE_FEET).ok_or_else(bad)?;
            let conf = f
                .get("face_feet_confidence")
                .and_then(|c| c.as_array())
                .filter(|c| c.len() == NUM_FACE_FEET)
                .ok_or_else(bad)?;
            let mut out = FaceFeet::MISSING;
            for q in 0..NUM_FACE_FEET {
                let xy =
                    pts[q].as_array().filter(|a| a.len() == 2).and_then(|a| Some(Vec2::new(num(&a[0])?, num(&a[1])?)));
                match (xy, num(&conf[q])) {
                    (Some(p), Some(c)) if in_range(p.x) && in_range(p.y) && c.is_finite() => {
                        if c >= MIN_CONFIDENCE {
                            out.points[q] = p;
                            out.confidence[q] = c.min(1.0);
                        }
                    }
                    _ => return Err(bad()),
                }
            }
            Ok(out)
        })
        .collect()
}
