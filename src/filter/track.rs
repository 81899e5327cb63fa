//! Tracking a folder of frames end to end: cues per frame, the filter,
//! and the outputs (`poses.json`, `track.bvh`, overlays).

use super::{FilterOptions, FrameEstimate, ParticleFilter};
use crate::body::{self, BodyShape, Pose, JOINT_NAMES, LIMB_JOINTS, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::cues::{self, CueParams, FrameCues};
use crate::error::{write_atomic, Error, Result};
use crate::likelihood::{FrameObs, Likelihood};
use crate::prior::MotionPrior;
use glam::Vec3;
use std::path::{Path, PathBuf};

/// What a track needs besides the frames.
pub struct TrackSetup {
    pub frames: Vec<PathBuf>,
    /// The camera of each frame (one repeated for a still camera).
    pub cameras: Vec<PinholeCamera>,
    pub shape: BodyShape,
    /// Starting hypotheses (the cloud is spread around them in turn).
    pub init: Vec<Pose>,
    pub cue_params: CueParams,
    pub fps: f32,
}

/// The track.
pub struct TrackResult {
    pub estimates: Vec<FrameEstimate>,
    /// A sample of each frame's cloud (after resampling), for overlays.
    pub clouds: Vec<Vec<Pose>>,
    pub seconds: f64,
}

/// Runs the filter over every frame. The first frame is weighed too: the
/// initial cloud is predicted (at rest) and scored like any other.
pub fn run<'l>(
    setup: &TrackSetup,
    opts: &FilterOptions,
    prior: &dyn MotionPrior,
    mut likelihood: Option<&mut (dyn Likelihood + 'l)>,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TrackResult> {
    if setup.init.is_empty() {
        return Err(Error::Invalid("no initial pose".into()));
    }
    let t0 = std::time::Instant::now();
    let mut filter = ParticleFilter::from_hypotheses(&setup.init, opts.clone());
    let mut prev_cues: Option<FrameCues> = None;
    let mut estimates = Vec::with_capacity(setup.frames.len());
    let mut clouds = Vec::new();
    let (w, h) = (setup.cameras[0].width, setup.cameras[0].height);
    for (k, path) in setup.frames.iter().enumerate() {
        let img = cues::load_gray(path)?;
        if (img.width, img.height) != (w, h) {
            return Err(Error::file(
                path,
                format!("frame is {}×{} but the camera's image is {w}×{h}", img.width, img.height),
            ));
        }
        let now = if likelihood.is_some() { FrameCues::compute(&img, &setup.cue_params) } else { empty_cues(&img) };
        let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
        let prev_cam = setup.cameras[k.saturating_sub(1).min(setup.cameras.len() - 1)];
        let obs = FrameObs { cues: &now, prev: prev_cues.as_ref(), camera: cam, prev_camera: prev_cam };
        let est = filter.step(prior, likelihood.as_deref_mut(), &obs, &setup.shape)?;
        estimates.push(est);
        clouds.push(filter.particles.iter().step_by((filter.particles.len() / 40).max(1)).map(|p| p.pose).collect());
        prev_cues = Some(now);
        progress(k + 1, setup.frames.len());
    }
    Ok(TrackResult { estimates, clouds, seconds: t0.elapsed().as_secs_f64() })
}

fn empty_cues(img: &cues::GrayImage) -> FrameCues {
    FrameCues { id: cues::next_id(), width: img.width, height: img.height, scales: vec![], index: vec![], data: vec![] }
}

/// `poses.json` (DESIGN.md) of a track.
pub fn poses_json(setup: &TrackSetup, r: &TrackResult, backend: &str, particles: usize) -> serde_json::Value {
    let frames: Vec<serde_json::Value> = r
        .estimates
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let sk = body::forward_kinematics(&setup.shape, &e.mean);
            let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
            serde_json::json!({
                "index": k,
                "joints3d_mm": sk.joints.iter().map(|j| (*j * 1000.0).to_array()).collect::<Vec<_>>(),
                "joints2d_px": sk.joints.iter().map(|j| cam.project(*j).map(|p| [p.x, p.y]).unwrap_or([f32::NAN; 2])).collect::<Vec<_>>(),
                "pose": e.mean.to_vec(),
                "map_pose": e.map.to_vec(),
                "ess": e.ess,
                "log_likelihood": if e.log_likelihood.is_finite() { serde_json::json!(e.log_likelihood) } else { serde_json::Value::Null },
                "lost": e.lost,
            })
        })
        .collect();
    serde_json::json!({
        "fps": setup.fps,
        "joint_names": JOINT_NAMES,
        "backend": backend,
        "particles": particles,
        "shape": setup.shape,
        "frames": frames,
    })
}

fn put(img: &mut image::RgbImage, x: i32, y: i32, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, image::Rgb(c));
    }
}

fn line(img: &mut image::RgbImage, a: glam::Vec2, b: glam::Vec2, c: [u8; 3]) {
    let n = (a.distance(b).ceil() as usize).clamp(1, 4000);
    for i in 0..=n {
        let p = a.lerp(b, i as f32 / n as f32);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
            put(img, p.x as i32 + dx, p.y as i32 + dy, c);
        }
    }
}

/// Writes `dir/overlay/NNNNNN.png`: the frame with the estimated skeleton
/// (the weighted mean, red) and a sample of the particle cloud's joints (blue).
pub fn write_overlays(dir: &Path, setup: &TrackSetup, r: &TrackResult) -> Result<()> {
    let od = dir.join("overlay");
    std::fs::create_dir_all(&od).map_err(|e| Error::file(&od, format!("cannot create: {e}")))?;
    for (k, e) in r.estimates.iter().enumerate() {
        let base = image::open(&setup.frames[k]).map_err(|er| Error::file(&setup.frames[k], er.to_string()))?.to_rgb8();
        let mut img = base;
        let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
        for p in &r.clouds[k] {
            for j in body::forward_kinematics(&setup.shape, p).joints {
                if let Some(q) = cam.project(j) {
                    put(&mut img, q.x as i32, q.y as i32, [60, 120, 255]);
                }
            }
        }
        let j: [Vec3; NUM_JOINTS] = body::forward_kinematics(&setup.shape, &e.mean).joints;
        for (a, b) in LIMB_JOINTS.iter().chain(
            [
                (body::joint::THORAX, body::joint::L_SHOULDER),
                (body::joint::THORAX, body::joint::R_SHOULDER),
                (body::joint::PELVIS, body::joint::L_HIP),
                (body::joint::PELVIS, body::joint::R_HIP),
            ]
            .iter(),
        ) {
            if let (Some(p), Some(q)) = (cam.project(j[*a]), cam.project(j[*b])) {
                line(&mut img, p, q, [255, 40, 40]);
            }
        }
        let path = od.join(format!("{k:06}.png"));
        img.save(&path).map_err(|er| Error::file(&path, er.to_string()))?;
    }
    Ok(())
}

/// Writes the track's outputs into `dir`: `poses.json`, `track.bvh`, `overlay/`.
pub fn write_outputs(dir: &Path, setup: &TrackSetup, r: &TrackResult, backend: &str, particles: usize) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create the output folder: {e}")))?;
    let json = poses_json(setup, r, backend, particles);
    write_atomic(&dir.join("poses.json"), json.to_string().as_bytes())?;
    let poses: Vec<Pose> = r.estimates.iter().map(|e| e.mean).collect();
    crate::mocap::bvh::write(&dir.join("track.bvh"), &setup.shape, &poses, setup.fps)?;
    write_overlays(dir, setup, r)
}
