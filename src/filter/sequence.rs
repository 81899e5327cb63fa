//! Tracking a folder of frames end to end: the set-up from files (frames,
//! cameras, body, starting hypotheses), cues per frame, the filter, and
//! the outputs (`poses.json`, `track.bvh`, overlays).

use super::{FilterOptions, FrameEstimate, ParticleFilter};
use crate::body::{self, BodyShape, Pose, JOINT_NAMES, LIMB_JOINTS, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::cues::{self, CueParams, FrameCues};
use crate::error::{write_all_atomic, Error, Result};
use crate::formats::{PoseFrame, PosesFile};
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
pub fn track_sequence<'l>(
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

/// The `poses.json` of a track.
pub fn poses_file(setup: &TrackSetup, r: &TrackResult, backend: &str, particles: usize) -> PosesFile {
    let frames = r
        .estimates
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
            PoseFrame {
                map_pose: Some(e.map.to_vec()),
                ess: Some(e.ess),
                temperature: Some(e.temperature),
                log_likelihood: Some(e.log_likelihood).filter(|v| v.is_finite()),
                lost: Some(e.lost),
                ..PoseFrame::of_pose(k, &setup.shape, &e.mean, |j| cam.project(j).map(|p| [p.x, p.y]))
            }
        })
        .collect();
    PosesFile {
        fps: setup.fps,
        joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        backend: backend.into(),
        particles,
        shape: Some(setup.shape.clone()),
        frames,
    }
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

/// Writes `od/NNNNNN.png`: the frame with the estimated skeleton
/// (the weighted mean, red) and a sample of the particle cloud's joints (blue).
pub(crate) fn write_overlays(od: &Path, setup: &TrackSetup, r: &TrackResult) -> Result<()> {
    std::fs::create_dir_all(od).map_err(|e| Error::file(od, format!("cannot create: {e}")))?;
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

/// Writes the track's outputs into `dir`: `poses.json`, `track.bvh`,
/// `overlay/`. All are made and checked first (the overlays in a
/// temporary folder), then put in place, so that a failure leaves none.
pub fn write_outputs(dir: &Path, setup: &TrackSetup, r: &TrackResult, backend: &str, particles: usize) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create the output folder: {e}")))?;
    let (poses_path, bvh_path, overlay) = (dir.join("poses.json"), dir.join("track.bvh"), dir.join("overlay"));
    if overlay.exists() && !overlay.is_dir() {
        return Err(Error::file(&overlay, "is a file, not a folder"));
    }
    let json = poses_file(setup, r, backend, particles).to_json(&poses_path)?;
    let poses: Vec<Pose> = r.estimates.iter().map(|e| e.mean).collect();
    let bvh = crate::mocap::bvh::to_string(&bvh_path, &setup.shape, &poses, setup.fps)?;
    let staged = dir.join(".overlay.tmp");
    let _ = std::fs::remove_dir_all(&staged);
    let done = write_overlays(&staged, setup, r)
        .and_then(|_| write_all_atomic(&[(&poses_path, json.as_bytes()), (&bvh_path, bvh.as_bytes())]));
    if let Err(e) = done {
        let _ = std::fs::remove_dir_all(&staged);
        return Err(e);
    }
    let _ = std::fs::remove_dir_all(&overlay);
    std::fs::rename(&staged, &overlay).map_err(|e| Error::file(&overlay, e.to_string()))
}

/// How a track starts.
#[derive(Debug, Clone)]
pub enum Start {
    /// From a truth's first pose, in its cameras, with its body (for measuring).
    Truth(PathBuf),
    /// From the first frame's 2D keypoints, lifted in the camera of
    /// `camera` (a truth.json) or a default one, with a generic body.
    Keypoints { keypoints: PathBuf, camera: Option<PathBuf>, stature: f32 },
}

/// The files a track is set up from.
#[derive(Debug, Clone)]
pub struct TrackSpec {
    pub frames_dir: PathBuf,
    pub start: Start,
    /// Likelihood model (default: the bundled one).
    pub model: Option<PathBuf>,
    /// Motion-prior file (default: the bundled one).
    pub prior_model: Option<PathBuf>,
    /// The prior's name in it.
    pub prior: String,
    /// Frame rate; default: the truth's, else [`DEFAULT_FPS`].
    pub fps: Option<f32>,
}

/// The frame rate a folder of frames is taken at when nothing says otherwise.
pub const DEFAULT_FPS: f32 = 30.0;
/// Without a calibrated camera: the focal length as a multiple of the image width.
pub const DEFAULT_FOCAL_PER_WIDTH: f32 = 1.25;

/// A track ready to run.
pub struct Prepared {
    pub setup: TrackSetup,
    pub prior: Box<dyn MotionPrior>,
    pub model: crate::likelihood::LikelihoodModel,
}

/// Reads everything a track needs and checks that it fits together.
pub fn prepare(spec: &TrackSpec) -> Result<Prepared> {
    use crate::likelihood::LikelihoodModel;
    let frames = cues::read_frame_dir(&spec.frames_dir)?;
    let model = match &spec.model {
        Some(m) => LikelihoodModel::read(m)?,
        None => LikelihoodModel::bundled()?,
    };
    let prior_path = spec.prior_model.clone().unwrap_or_else(crate::assets::motion_priors);
    let prior = crate::prior::MotionModels::read(&prior_path)?
        .prior(&spec.prior)
        .map_err(|e| Error::file(&prior_path, e.to_string()))?;
    let (w, h) = image::image_dimensions(&frames[0]).map_err(|e| Error::file(&frames[0], e.to_string()))?;
    let (cameras, shape, init, truth_fps) = match &spec.start {
        Start::Truth(t) => {
            let truth = crate::formats::truth::read(t)?;
            let cams = truth.frames.iter().map(|f| f.camera).collect();
            (cams, truth.shape.clone(), vec![truth.frames[0].pose()], Some(truth.fps))
        }
        Start::Keypoints { keypoints, camera, stature } => {
            let shape = BodyShape::from_stature(*stature);
            let (cams, fps) = match camera {
                Some(c) => {
                    let truth = crate::formats::truth::read(c)?;
                    (truth.frames.iter().map(|f| f.camera).collect::<Vec<_>>(), Some(truth.fps))
                }
                None => {
                    let focal = DEFAULT_FOCAL_PER_WIDTH * w as f32;
                    (vec![PinholeCamera::look_at(Vec3::ZERO, Vec3::Z, focal, w, h)], None)
                }
            };
            let k2d = crate::formats::joints2d::read(keypoints)?;
            let hyps = crate::lift::start_hypotheses(&k2d[0], &shape, &cams[0]);
            (cams, shape, hyps, fps)
        }
    };
    if (cameras[0].width, cameras[0].height) != (w, h) {
        return Err(Error::file(
            &frames[0],
            format!("frames are {w}×{h} but the camera's image is {}×{}", cameras[0].width, cameras[0].height),
        ));
    }
    let fps = spec.fps.or(truth_fps).unwrap_or(DEFAULT_FPS);
    let setup = TrackSetup { frames, cameras, shape, init, cue_params: model.cues.clone(), fps };
    Ok(Prepared { setup, prior, model })
}
