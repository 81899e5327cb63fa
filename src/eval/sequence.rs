//! A track against the truth (MPJPE, root- and Procrustes-aligned, 2D
//! error, PCK), or against another track.

use crate::body::NUM_JOINTS;
use crate::error::{Error, Result};
use crate::formats::{PosesFile, Truth};
use crate::math::{mpjpe, procrustes_mpjpe, root_aligned_mpjpe};
use glam::Vec3;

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

/// Compares the frames both files have (by index).
pub fn evaluate(truth: &Truth, poses: &PosesFile) -> Result<EvalReport> {
    let n = poses.frames.len().min(truth.frames.len());
    if n == 0 {
        return Err(Error::Invalid("no frames to compare".into()));
    }
    let (mut a, mut r, mut p, mut e2, mut pck) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut per = Vec::with_capacity(n);
    for k in 0..n {
        let est = poses.frames[k].joints3d_m();
        let tru = truth.frames[k].joints3d_m();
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

/// Compares two tracks (`poses.json`) frame by frame: the mean distance
/// between their joints (e.g. the GPU and the CPU backend's tracks).
pub fn compare(a: &PosesFile, b: &PosesFile) -> Result<CompareReport> {
    let ja: Vec<[Vec3; NUM_JOINTS]> = a.frames.iter().map(|f| f.joints3d_m().map(|j| j * 1000.0)).collect();
    let jb: Vec<[Vec3; NUM_JOINTS]> = b.frames.iter().map(|f| f.joints3d_m().map(|j| j * 1000.0)).collect();
    let n = ja.len().min(jb.len());
    if n == 0 {
        return Err(Error::Invalid("no frames to compare".into()));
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
