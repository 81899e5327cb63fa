//! `sillywalk eval`: a track (`poses.json`) against the truth (`truth.json`).

use super::{mpjpe, procrustes_mpjpe, root_aligned_mpjpe};
use crate::body::NUM_JOINTS;
use crate::error::{read_text, Error, Result};
use crate::synth::Truth;
use glam::Vec3;
use std::path::Path;

/// Per-frame and mean errors.
#[derive(Debug, Clone)]
pub struct EvalReport {
    pub frames: usize,
    pub mpjpe_mm: f32,
    pub rel_mpjpe_mm: f32,
    pub pa_mpjpe_mm: f32,
    pub err2d_px: f32,
    /// Fraction of joints within 150 mm (root-aligned).
    pub pck150: f32,
    pub per_frame_rel_mm: Vec<f32>,
}

fn joints_of(v: &serde_json::Value, key: &str, path: &Path, k: usize) -> Result<Vec<[f32; 3]>> {
    serde_json::from_value::<Vec<[f32; 3]>>(v[key].clone())
        .map_err(|e| Error::file(path, format!("frame {k}: {key}: {e}")))
}

/// Compares the frames both files have (by index).
pub fn evaluate(truth: &Truth, poses_path: &Path) -> Result<EvalReport> {
    let text = read_text(poses_path)?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::file(poses_path, format!("not a poses.json: {e}")))?;
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(poses_path, "no \"frames\" array"))?;
    let n = frames.len().min(truth.frames.len());
    if n == 0 {
        return Err(Error::file(poses_path, "no frames to compare"));
    }
    let (mut a, mut r, mut p, mut e2, mut pck) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut per = Vec::with_capacity(n);
    for k in 0..n {
        let est = joints_of(&frames[k], "joints3d_mm", poses_path, k)?;
        if est.len() != NUM_JOINTS {
            return Err(Error::file(poses_path, format!("frame {k}: {} joints, not {NUM_JOINTS}", est.len())));
        }
        let est: [Vec3; NUM_JOINTS] = std::array::from_fn(|j| Vec3::from_array(est[j]) / 1000.0);
        let tru: [Vec3; NUM_JOINTS] =
            std::array::from_fn(|j| Vec3::from_array(truth.frames[k].joints3d_mm[j]) / 1000.0);
        a += mpjpe(&est, &tru) as f64;
        let rel = root_aligned_mpjpe(&est, &tru);
        r += rel as f64;
        per.push(rel * 1000.0);
        p += procrustes_mpjpe(&est, &tru) as f64;
        let d = tru[0] - est[0];
        pck += est.iter().zip(&tru).filter(|(x, y)| (**x + d).distance(**y) <= 0.150).count();
        let cam = &truth.frames[k].camera;
        let mut err2 = 0.0;
        for j in 0..NUM_JOINTS {
            let t2 = truth.frames[k].joints2d_px[j];
            let q = cam.project(est[j]).map(|q| [q.x, q.y]).unwrap_or([f32::NAN; 2]);
            err2 += ((q[0] - t2[0]).powi(2) + (q[1] - t2[1]).powi(2)).sqrt();
        }
        e2 += (err2 / NUM_JOINTS as f32) as f64;
    }
    let nf = n as f64;
    Ok(EvalReport {
        frames: n,
        mpjpe_mm: (a / nf * 1000.0) as f32,
        rel_mpjpe_mm: (r / nf * 1000.0) as f32,
        pa_mpjpe_mm: (p / nf * 1000.0) as f32,
        err2d_px: (e2 / nf) as f32,
        pck150: pck as f32 / (n * NUM_JOINTS) as f32,
        per_frame_rel_mm: per,
    })
}

/// A plot of the root-aligned error per frame (640×240 PNG bytes).
pub fn plot(per_frame_mm: &[f32]) -> image::RgbImage {
    let (w, h) = (640u32, 240u32);
    let mut img = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let max = per_frame_mm.iter().copied().fold(50.0f32, f32::max) * 1.1;
    let (x0, y0, x1, y1) = (40.0f32, 10.0f32, w as f32 - 10.0, h as f32 - 30.0);
    let to = |k: usize, v: f32| {
        let x = x0 + (x1 - x0) * k as f32 / (per_frame_mm.len().max(2) - 1) as f32;
        let y = y1 - (y1 - y0) * (v / max).clamp(0.0, 1.0);
        (x, y)
    };
    let mut dot = |x: f32, y: f32, c: [u8; 3]| {
        if x >= 0.0 && y >= 0.0 && (x as u32) < w && (y as u32) < h {
            img.put_pixel(x as u32, y as u32, image::Rgb(c));
        }
    };
    for i in 0..=((x1 - x0) as i32) {
        dot(x0 + i as f32, y1, [0, 0, 0]);
    }
    for i in 0..=((y1 - y0) as i32) {
        dot(x0, y0 + i as f32, [0, 0, 0]);
    }
    // Grid lines every 50 mm.
    let mut g = 50.0;
    while g < max {
        let (_, y) = to(0, g);
        for i in (0..(x1 - x0) as i32).step_by(4) {
            dot(x0 + i as f32, y, [180, 180, 180]);
        }
        g += 50.0;
    }
    for k in 1..per_frame_mm.len() {
        let (xa, ya) = to(k - 1, per_frame_mm[k - 1]);
        let (xb, yb) = to(k, per_frame_mm[k]);
        for t in 0..=20 {
            let f = t as f32 / 20.0;
            dot(xa + (xb - xa) * f, ya + (yb - ya) * f, [200, 30, 30]);
            dot(xa + (xb - xa) * f, ya + (yb - ya) * f + 1.0, [200, 30, 30]);
        }
    }
    img
}

/// How far two tracks of the same frames are apart.
#[derive(Debug, Clone)]
pub struct CompareReport {
    pub frames: usize,
    /// Mean and largest per-frame mean joint distance, mm.
    pub mean_mm: f32,
    pub max_mm: f32,
    /// Frames from the start over which the tracks stay within 10 mm.
    pub agree_frames: usize,
    /// The mean with both skeletons' pelvises put together (the poses
    /// without the depth along the viewing ray, which one camera
    /// determines least), mm.
    pub rel_mean_mm: f32,
}

fn track_joints(path: &Path) -> Result<Vec<[Vec3; NUM_JOINTS]>> {
    let text = read_text(path)?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a poses.json: {e}")))?;
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(path, "no \"frames\" array"))?;
    frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let j = joints_of(f, "joints3d_mm", path, k)?;
            if j.len() != NUM_JOINTS {
                return Err(Error::file(path, format!("frame {k}: {} joints, not {NUM_JOINTS}", j.len())));
            }
            Ok(std::array::from_fn(|q| Vec3::from_array(j[q])))
        })
        .collect()
}

/// Compares two tracks (`poses.json`) frame by frame: the mean distance
/// between their joints (e.g. the GPU and the CPU backend's tracks).
pub fn compare(a: &Path, b: &Path) -> Result<CompareReport> {
    let (ja, jb) = (track_joints(a)?, track_joints(b)?);
    let n = ja.len().min(jb.len());
    if n == 0 {
        return Err(Error::file(a, "no frames to compare"));
    }
    let per: Vec<f32> =
        (0..n).map(|k| (0..NUM_JOINTS).map(|q| ja[k][q].distance(jb[k][q])).sum::<f32>() / NUM_JOINTS as f32).collect();
    let rel: f32 = (0..n).map(|k| root_aligned_mpjpe(&ja[k], &jb[k])).sum();
    Ok(CompareReport {
        rel_mean_mm: rel / n as f32,
        frames: n,
        mean_mm: per.iter().sum::<f32>() / n as f32,
        max_mm: per.iter().copied().fold(0.0, f32::max),
        agree_frames: per.iter().take_while(|d| **d <= 10.0).count(),
    })
}
