//! How far a detector's output lies from another's: landmark files of
//! MediaPipe's layout against each other (the 33 landmarks in pixels, the
//! world landmarks in millimetres), and the arms' and legs' joints against
//! any keypoint file (e.g. OpenPose's).

use crate::body::{joint as J, NUM_JOINTS};
use crate::error::{read_text, Error, Result};
use crate::formats::keypoints::Keypoints;
use serde_json::Value;
use std::path::Path;

/// Landmark files compared frame by frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkAgreement {
    /// Frames both have a person in.
    pub frames: usize,
    /// Frames one has a person in and the other not.
    pub disagree: usize,
    /// The 33 landmarks' distance, pixels: median and 90th percentile over landmarks and frames.
    pub median_px: f32,
    pub p90_px: f32,
    /// The world landmarks' distance, mm: median and 90th percentile.
    pub world_median_mm: f32,
    pub world_p90_mm: f32,
}

fn frames_by_index(path: &Path) -> Result<std::collections::HashMap<u64, Value>> {
    let v: Value = serde_json::from_str(&read_text(path)?)
        .map_err(|e| Error::file(path, format!("not a landmark file (JSON): {e}")))?;
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(path, "\"frames\" is not a list"))?;
    Ok(frames.iter().filter_map(|f| Some((f["index"].as_u64()?, f.clone()))).collect())
}

fn points(path: &Path, f: &Value, key: &str, dims: usize) -> Result<Option<Vec<Vec<f32>>>> {
    let Some(a) = f[key].as_array() else { return Ok(None) };
    let p: Vec<Vec<f32>> = a
        .iter()
        .map(|p| {
            p.as_array().map(|c| c.iter().filter_map(|x| x.as_f64()).map(|x| x as f32).collect()).unwrap_or_default()
        })
        .collect();
    if p.len() != 33 || p.iter().any(|c: &Vec<f32>| c.len() < dims || c.iter().any(|x| !x.is_finite())) {
        return Err(Error::file(path, format!("frame {}: {key} is not 33 points of finite numbers", f["index"])));
    }
    Ok(Some(p))
}

fn quantile(v: &mut [f32], q: f32) -> f32 {
    if v.is_empty() {
        return f32::NAN;
    }
    v.sort_by(f32::total_cmp);
    v[((v.len() - 1) as f32 * q).round() as usize]
}

/// `ours` against `theirs` on the frames both files have.
pub fn landmarks(ours: &Path, theirs: &Path) -> Result<LandmarkAgreement> {
    let (a, b) = (frames_by_index(ours)?, frames_by_index(theirs)?);
    let (mut px, mut mm, mut frames, mut disagree) = (Vec::new(), Vec::new(), 0, 0);
    let mut keys: Vec<&u64> = a.keys().collect();
    keys.sort();
    for i in keys {
        let Some(fb) = b.get(i) else { continue };
        let fa = &a[i];
        match (points(ours, fa, "landmarks_px", 2)?, points(theirs, fb, "landmarks_px", 2)?) {
            (Some(p), Some(q)) => {
                frames += 1;
                px.extend(p.iter().zip(&q).map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()));
                if let (Some(w), Some(v)) = (points(ours, fa, "world_m", 3)?, points(theirs, fb, "world_m", 3)?) {
                    mm.extend(
                        w.iter()
                            .zip(&v)
                            .map(|(w, v)| 1000.0 * (0..3).map(|k| (w[k] - v[k]).powi(2)).sum::<f32>().sqrt()),
                    );
                }
            }
            (None, None) => {}
            _ => disagree += 1,
        }
    }
    if frames == 0 {
        return Err(Error::file(theirs, format!("no frame with a person in common with {}", ours.display())));
    }
    Ok(LandmarkAgreement {
        frames,
        disagree,
        median_px: quantile(&mut px.clone(), 0.5),
        p90_px: quantile(&mut px, 0.9),
        world_median_mm: quantile(&mut mm.clone(), 0.5),
        world_p90_mm: quantile(&mut mm, 0.9),
    })
}

/// The confidence both keypoints need to be compared (OpenPose's own
/// comparison with the triangulation uses the same).
pub const MIN_COMPARED_CONFIDENCE: f32 = 0.5;

/// The median distance, pixels, of the shoulders, elbows, wrists, hips,
/// knees and ankles of `ours` from `reference` over the frames both have
/// (each joint where both are at least [`MIN_COMPARED_CONFIDENCE`] sure),
/// and how many joints were compared.
pub fn limb_joints(ours: &Keypoints, reference: &Keypoints) -> Option<(f32, usize)> {
    let first = ours.first_index.max(reference.first_index);
    let last = (ours.first_index + ours.frames.len()).min(reference.first_index + reference.frames.len());
    let mut d = Vec::new();
    for i in first..last {
        let (a, b) = (ours.at(i), reference.at(i));
        for j in J::L_SHOULDER..NUM_JOINTS {
            if a.confidence[j] >= MIN_COMPARED_CONFIDENCE && b.confidence[j] >= MIN_COMPARED_CONFIDENCE {
                d.push(a.joints[j].distance(b.joints[j]));
            }
        }
    }
    let n = d.len();
    (n > 0).then(|| (quantile(&mut d, 0.5), n))
}
