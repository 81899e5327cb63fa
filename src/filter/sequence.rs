//! Tracking frames (a folder or a video) end to end: the set-up from files
//! (frames, cameras, body, starting hypotheses), cues per frame, the
//! filter, and the outputs (`poses.json`, `track.bvh`, overlays).

use super::{loss, FilterOptions, FrameEstimate, ParticleFilter};
use crate::body::{self, BodyShape, Pose, JOINT_NAMES, LIMB_JOINTS, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::cues::{self, CueParams, FrameCues};
use crate::error::{write_all_atomic, Error, Result};
use crate::formats::keypoints::Keypoints;
use crate::formats::{Frame2d, PoseFrame, PosesFile};
use crate::likelihood::{FrameObs, Likelihood};
use crate::prior::MotionPrior;
use crate::video::FrameSource;
use glam::Vec3;
use std::path::{Path, PathBuf};

/// What a track needs besides the frames.
pub struct TrackSetup {
    pub frames: FrameSource,
    /// The subject's keypoints of each frame taken, where given (drawn on the overlays).
    pub keypoints: Option<Vec<Frame2d>>,
    /// The camera of each frame (one repeated for a still camera).
    pub cameras: Vec<PinholeCamera>,
    pub shape: BodyShape,
    /// Starting hypotheses (the cloud is spread around them in turn).
    pub init: Vec<Pose>,
    pub cue_params: CueParams,
    pub fps: f32,
    /// Each frame's keypoint-fitted hypotheses with their posterior weights
    /// (the sequence fitted in the camera, [`crate::lift::fit_sequence`]), where
    /// the track starts from keypoints: the filter proposes particles from them.
    pub proposals: Option<Vec<Vec<(Pose, f32)>>>,
    /// The nose, toes and heels of each frame taken, where the keypoints have them.
    pub face_feet: Vec<crate::formats::keypoints::FaceFeet>,
    /// The learned body parts the keypoint fit weighs its hypotheses by, and
    /// the final smoother its limbs' alternatives (`None`: no pose prior).
    pub pose_parts: Option<std::sync::Arc<crate::prior::PoseParts>>,
    /// Which frames the image cues are weighed on.
    pub image_cues: ImageCues,
    /// The standing ankles' height the keypoint fit stood the feet on
    /// ([`crate::lift::Ground`]), which the final smoother keeps (`None`: no ground).
    pub ground: Option<f32>,
    /// Each frame's single-frame 3D joints the keypoint fit and the final
    /// smoother weigh each limb's depth signs by ([`crate::lift::DepthHints`]), where given.
    pub depth_hints: Option<std::sync::Arc<crate::lift::DepthHints>>,
}

/// Which frames of a track the likelihood's image cues (edge, ridge,
/// motion) are weighed on, where its cue set has them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageCues {
    /// Every frame.
    Every,
    /// Only frames without keypoints enough to fit
    /// ([`MIN_FIT_KEYPOINTS`](crate::lift::MIN_FIT_KEYPOINTS)): elsewhere the
    /// keypoint term alone (`track --cues auto`, the default from keypoints).
    WithoutKeypoints,
}

/// The track.
pub struct TrackResult {
    pub estimates: Vec<FrameEstimate>,
    /// A sample of each frame's cloud (after resampling), for overlays.
    pub clouds: Vec<Vec<Pose>>,
    pub seconds: f64,
    /// The frames on which the image cues were weighed (of a track with a likelihood).
    pub image_frames: usize,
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
    let mut image_frames = 0;
    let (w, h) = (setup.cameras[0].width, setup.cameras[0].height);
    let kp_at = |k: usize| setup.keypoints.as_ref().and_then(|kp| kp.get(k));
    let weighs_image = |k: usize| match setup.image_cues {
        ImageCues::Every => true,
        ImageCues::WithoutKeypoints => !kp_at(k).is_some_and(crate::lift::enough_keypoints),
    };
    // A frame's filter bank is read where its image cues are weighed, and
    // by the next frame's motion cue where that one's are: elsewhere it is
    // not computed (the keypoints carry those frames).
    let set = likelihood.as_ref().map(|l| l.cues());
    let likelihood_none = likelihood.is_none();
    let needs = likelihood.as_ref().map_or(cues::BankNeeds::ALL, |l| l.bank_needs());
    let reads_bank = |k: usize| {
        set.is_some_and(|c| {
            (weighs_image(k) && c.any_image()) || (k + 1 < setup.frames.len() && weighs_image(k + 1) && c.motion)
        })
    };
    // Frame k's decoding and filter bank, into the buffer of a bank no
    // longer read (`spare`), or a fresh one where there is none yet.
    let prepare = |k: usize, img: Result<cues::GrayImage>, spare: Option<FrameCues>| -> Result<FrameCues> {
        let img = img?;
        if (img.width, img.height) != (w, h) {
            return Err(Error::file(
                setup.frames.origin(k),
                format!("frame is {}×{} but the camera's image is {w}×{h}", img.width, img.height),
            ));
        }
        Ok(if likelihood_none {
            empty_cues(&img)
        } else if reads_bank(k) {
            FrameCues::compute_with(&img, &setup.cue_params, needs, spare, cues::Isa::best())
        } else {
            FrameCues::unread(img.width, img.height, &setup.cue_params, needs)
        })
    };
    let mut frames = setup.frames.frames()?.enumerate();
    let mut next = frames.next().map(|(k, img)| prepare(k, img, None));
    // Banks whose buffers no frame reads any more.
    let mut free: Vec<FrameCues> = Vec::new();
    while let Some(now) = next.take() {
        let now = now?;
        let k = estimates.len();
        // The next frame is decoded and its bank computed while this one is
        // tracked (the filter's serial steps leave a core idle), into the
        // buffer of a bank neither this frame nor the one before reads: the
        // same banks, to the bit, as one after the other.
        let (frames, prepare, spare) = (&mut frames, &prepare, free.pop());
        let upcoming = std::thread::scope(|sc| -> Result<_> {
            let ahead = sc.spawn(move || frames.next().map(|(k, img)| prepare(k, img, spare)));
            let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
            let prev_cam = setup.cameras[k.saturating_sub(1).min(setup.cameras.len() - 1)];
            let keypoints = kp_at(k);
            let image_cues = weighs_image(k);
            image_frames += (image_cues && likelihood.is_some()) as usize;
            let obs = FrameObs {
                cues: &now,
                keypoints,
                face_feet: keypoints.and(setup.face_feet.get(k)),
                prev: prev_cues.as_ref(),
                camera: cam,
                prev_camera: prev_cam,
                image_cues,
            };
            let props = setup.proposals.as_ref().and_then(|p| p.get(k)).map_or(&[][..], |p| p.as_slice());
            let mut est = filter.step_with(prior, likelihood.as_deref_mut(), &obs, &setup.shape, props)?;
            // Loss, judged from the frame's keypoints (see `loss`); from
            // keypoints the cloud starts again from their fitted hypotheses.
            let joints2d = body::forward_kinematics(&setup.shape, &est.mean).joints.map(|j| cam.project(j));
            let verdict = loss::judge(est.lost, &joints2d, keypoints, w, h);
            est.lost = verdict == loss::Verdict::Lost;
            est.judged = verdict != loss::Verdict::Unjudged;
            if est.lost {
                if let Some(m) = filter.restart_from(prior, props) {
                    est.mean = m;
                    est.map = m;
                    est.recovered = true;
                }
            }
            estimates.push(est);
            clouds
                .push(filter.particles.iter().step_by((filter.particles.len() / 40).max(1)).map(|p| p.pose).collect());
            Ok(ahead.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
        })?;
        // The bank two frames back is no longer read: its buffer is a later one's.
        free.extend(prev_cues.replace(now));
        next = upcoming;
        progress(k + 1, setup.frames.len());
    }
    // From keypoints: the filtered means smoothed over the sequence against
    // the keypoints (a fixed-interval smoother; the filter alone jitters
    // from frame to frame where its proposals jump between hypotheses).
    if let Some(kp) = &setup.keypoints {
        let mut means: Vec<Pose> = estimates.iter().map(|e| e.mean).collect();
        // Each limb's alternatives: the fit's hypotheses of the frame beside the filter's mean.
        let others: Vec<Vec<Pose>> = setup
            .proposals
            .as_ref()
            .map(|p| p.iter().map(|f| f.iter().map(|(pose, _)| *pose).collect()).collect())
            .unwrap_or_default();
        crate::lift::smooth_in_camera(
            &mut means,
            &others,
            kp,
            &setup.face_feet,
            &setup.shape,
            &setup.cameras,
            &crate::lift::FitOptions {
                pose_parts: setup.pose_parts.clone(),
                ground: setup.ground.map_or(crate::lift::Ground::None, crate::lift::Ground::At),
                depth_hints: setup.depth_hints.clone(),
                ..crate::lift::FitOptions::at_fps(setup.fps)
            },
        );
        for (e, m) in estimates.iter_mut().zip(means) {
            e.mean = m;
        }
    }
    Ok(TrackResult { estimates, clouds, seconds: t0.elapsed().as_secs_f64(), image_frames })
}

/// A segment's depth (child less parent, along the camera's axis) must
/// pass this far to the other side for its sign to count as flipped, metres.
pub const SIGN_FLIP_M: f32 = 0.05;

/// How often the estimate's depth signs flip over a track: per segment, a
/// change of side counted once its depth difference is past
/// [`SIGN_FLIP_M`] on the new side (so that a segment lying in the image
/// plane does not count its jitter).
pub fn depth_sign_flips(setup: &TrackSetup, r: &TrackResult) -> usize {
    let joints: Vec<[Vec3; NUM_JOINTS]> = r
        .estimates
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
            body::forward_kinematics(&setup.shape, &e.mean).joints.map(|p| cam.to_camera(p))
        })
        .collect();
    sign_flips(&joints)
}

/// [`depth_sign_flips`] of joints in the camera's frame (z along its axis), frame by frame.
pub fn sign_flips(joints: &[[Vec3; NUM_JOINTS]]) -> usize {
    let mut last: [i8; NUM_JOINTS] = [0; NUM_JOINTS];
    let mut flips = 0;
    for j in joints {
        for (q, side) in last.iter_mut().enumerate().skip(1) {
            let dz = j[q].z - j[body::JOINT_PARENT[q].expect("a parent")].z;
            if dz.abs() < SIGN_FLIP_M {
                continue;
            }
            let now = if dz > 0.0 { 1 } else { -1 };
            if *side != 0 && *side != now {
                flips += 1;
            }
            *side = now;
        }
    }
    flips
}

fn empty_cues(img: &cues::GrayImage) -> FrameCues {
    FrameCues {
        id: cues::next_id(),
        width: img.width,
        height: img.height,
        scales: vec![],
        index: vec![],
        needs: cues::BankNeeds::NONE,
        data: vec![],
    }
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
                recovered: Some(e.recovered),
                judged: Some(e.judged),
                ..PoseFrame::of_pose(setup.frames.indices()[k], &setup.shape, &e.mean, |j| {
                    cam.project(j).map(|p| [p.x, p.y])
                })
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

/// Writes `od/NNNNNN.png` (the video frame's number): the frame with the
/// estimated skeleton (the weighted mean, red), a sample of the particle
/// cloud's joints (blue) and, where given, the keypoints (green).
pub(crate) fn write_overlays(od: &Path, setup: &TrackSetup, r: &TrackResult) -> Result<()> {
    std::fs::create_dir_all(od).map_err(|e| Error::file(od, format!("cannot create: {e}")))?;
    for ((k, e), frame) in r.estimates.iter().enumerate().zip(setup.frames.frames()?) {
        let mut img = image::DynamicImage::ImageLuma8(frame?.to_luma8()).to_rgb8();
        let cam = setup.cameras[k.min(setup.cameras.len() - 1)];
        for p in &r.clouds[k] {
            for j in body::forward_kinematics(&setup.shape, p).joints {
                if let Some(q) = cam.project(j) {
                    put(&mut img, q.x as i32, q.y as i32, [60, 120, 255]);
                }
            }
        }
        if let Some(kp) = setup.keypoints.as_ref().and_then(|kp| kp.get(k)) {
            for (q, c) in kp.joints.iter().zip(&kp.confidence) {
                if *c > 0.0 {
                    for (dx, dy) in [(-2, 0), (2, 0), (0, -2), (0, 2), (-1, 0), (1, 0), (0, -1), (0, 1), (0, 0)] {
                        put(&mut img, q.x as i32 + dx, q.y as i32 + dy, [40, 220, 60]);
                    }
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
        let path = od.join(format!("{:06}.png", setup.frames.indices()[k]));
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
// One value per track: its variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
pub enum Start {
    /// From a truth's pose at the first frame taken, in its cameras, with its body (for measuring).
    Truth(PathBuf),
    /// From the keypoints, fitted in `camera`; with the subject's own body
    /// where `own_body` and the camera's place in the world allow it, else
    /// the generic body of `stature`; the fit's hypotheses weighed by the
    /// learned body parts of `pose_parts` where given
    /// ([`crate::prior::PoseParts`]); on the ground the keypoints show
    /// ([`crate::lift::Ground::Estimated`]) where `ground` and the camera's
    /// place in the world allow it; each limb's depth signs weighed by
    /// agreement with `depth_hints` (a single-frame 3D detector's joints by
    /// video frame index, [`crate::lift::DepthHints`]) where given.
    Keypoints {
        keypoints: Keypoints,
        camera: CameraSource,
        stature: f32,
        own_body: bool,
        pose_parts: Option<PathBuf>,
        ground: bool,
        depth_hints: Option<crate::detect::file::WorldJoints>,
        /// How surely the depth hints are taken ([`crate::lift::DEPTH_HINT_NATS`] by default).
        depth_hint_nats: f32,
    },
}

/// Where the camera of a track from keypoints comes from.
#[derive(Debug, Clone)]
pub enum CameraSource {
    /// A calibrated camera placed in the world, still.
    Fixed(PinholeCamera),
    /// A still camera whose place in the world is not known (a calibration
    /// without extrinsics, or an assumed focal length): at the origin,
    /// upright, until placed from the keypoints ([`crate::lift::place_camera`])
    /// where the own body or the ground want a place.
    Unplaced(PinholeCamera),
    /// The cameras and frame rate of a truth.json (a rendered sequence's).
    Truth(PathBuf),
}

/// The files a track is set up from.
#[derive(Debug, Clone)]
pub struct TrackSpec {
    pub frames: FrameSource,
    pub start: Start,
    /// Likelihood model (default: the bundled one).
    pub model: Option<PathBuf>,
    /// Motion-prior file (default: the bundled one).
    pub prior_model: Option<PathBuf>,
    /// The prior's name in it.
    pub prior: String,
    /// Frame rate; default: the video's (÷ every), else the truth's, else [`DEFAULT_FPS`].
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
    /// The motion priors' own frame rate (they are used per frame, at the track's rate).
    pub prior_fps: f32,
    /// The bundled priors were learned again at the track's rate ([`crate::prior::PRIOR_RATE_TOLERANCE`]).
    pub prior_relearned: bool,
    /// The body was measured from the keypoints ([`crate::lift::own_body`]).
    pub own_body: bool,
    /// The camera came without its place in the world ([`CameraSource::Unplaced`]).
    pub unplaced: bool,
    /// Where that place was then estimated from the keypoints, the placement.
    pub placement: Option<crate::lift::Placement>,
}

/// A truth's camera per frame taken (matched by video frame index; a truth
/// of one frame per index from 0 for a folder of rendered frames).
fn truth_cameras(path: &Path, truth: &crate::formats::Truth, indices: &[usize]) -> Result<Vec<PinholeCamera>> {
    indices
        .iter()
        .map(|i| {
            truth.frames.iter().find(|f| f.index == *i).map(|f| f.camera).ok_or_else(|| {
                Error::file(
                    path,
                    format!("has no frame {i} (the frames taken run {:?}…)", &indices[..indices.len().min(3)]),
                )
            })
        })
        .collect()
}

/// Reads everything a track needs and checks that it fits together.
pub fn prepare(spec: TrackSpec) -> Result<Prepared> {
    use crate::likelihood::LikelihoodModel;
    let frames = spec.frames;
    let model = match &spec.model {
        Some(m) => LikelihoodModel::read(m)?,
        None => LikelihoodModel::bundled()?,
    };
    let prior_path = spec.prior_model.clone().unwrap_or_else(crate::assets::motion_priors);
    let mut models = crate::prior::MotionModels::read(&prior_path)?;
    let (w, h) = frames.size();
    let first = frames.indices()[0];
    let every = frames.indices().get(1).map_or(1, |i| i - first) as f32;
    let mut measured = false;
    let mut placement = None;
    let mut unplaced = false;
    let (cameras, shape, init, truth_fps, keypoints) = match spec.start {
        Start::Truth(t) => {
            let truth = crate::formats::truth::read(&t)?;
            let cams = truth_cameras(&t, &truth, frames.indices())?;
            let f0 = truth.frames.iter().find(|f| f.index == first).map(|f| f.pose());
            let f0 = f0.ok_or_else(|| Error::file(&t, format!("has no frame {first} to start from")))?;
            (cams, truth.shape.clone(), vec![f0], Some(truth.fps / every), None)
        }
        Start::Keypoints { keypoints, camera, stature, own_body, pose_parts, ground, depth_hints, depth_hint_nats } => {
            measured = false;
            let mut shape = BodyShape::from_stature(stature);
            use crate::lift::{enough_keypoints, MIN_FIT_KEYPOINTS as MIN};
            let enough = |i: usize| enough_keypoints(&keypoints.at(i));
            if !enough(first) {
                let hint = match frames.indices().iter().find(|i| enough(**i)) {
                    Some(i) => format!(" (the first frame taken with {MIN} or more is {i}: --start {i})"),
                    None => format!(" (no frame taken has {MIN} or more)"),
                };
                return Err(Error::Invalid(format!(
                    "the keypoints have the subject in frame {first} with fewer than {MIN} joints: nothing to start from{hint}"
                )));
            }
            let per_frame: Vec<Frame2d> = frames.indices().iter().map(|i| keypoints.at(*i)).collect();
            let face_feet: Vec<_> = frames.indices().iter().map(|i| keypoints.face_feet_at(*i)).collect();
            let parts = pose_parts.as_deref().map(crate::prior::PoseParts::read).transpose()?.map(std::sync::Arc::new);
            let hints = depth_hints.map(|h| {
                std::sync::Arc::new(crate::lift::DepthHints::at(&h, frames.indices(), &per_frame, depth_hint_nats))
            });
            let fit_opts = crate::lift::FitOptions {
                pose_parts: parts.clone(),
                ground: crate::lift::Ground::None,
                depth_hints: hints.clone(),
                ..Default::default()
            };
            let (cams, fps) = match camera {
                CameraSource::Truth(c) => {
                    let truth = crate::formats::truth::read(&c)?;
                    (truth_cameras(&c, &truth, frames.indices())?, Some(truth.fps / every))
                }
                CameraSource::Fixed(cam) => (vec![cam], None),
                CameraSource::Unplaced(cam) => {
                    unplaced = true;
                    placement = (own_body || ground)
                        .then(|| crate::lift::place_camera(&per_frame, &face_feet, &shape, &cam, &fit_opts))
                        .flatten();
                    (vec![placement.map_or(cam, |p| p.camera)], None)
                }
            };
            if own_body {
                if let Some(own) = crate::lift::own_body(&per_frame, &cams, &shape) {
                    shape = own;
                    measured = true;
                }
            }
            let fit_opts = crate::lift::FitOptions {
                ground: crate::lift::Ground::where_seen(ground, &per_frame, &cams, shape.stature()),
                ..fit_opts
            };
            let fit = crate::lift::fit_sequence(&per_frame, &face_feet, &shape, &cams, &fit_opts);
            // Proposals only where the frame's own keypoints were fitted (a
            // frame with too few carries the previous frame's hypotheses).
            let proposals: Vec<Vec<(Pose, f32)>> = fit
                .candidates
                .iter()
                .zip(&fit.weights)
                .zip(&per_frame)
                .map(|((c, w), f)| {
                    if crate::lift::enough_keypoints(f) {
                        c.iter().zip(w).map(|(h, w)| (h.pose, *w)).collect()
                    } else {
                        Vec::new()
                    }
                })
                .collect();
            // The start: the fitted first frame, then its other hypotheses.
            let mut hyps = vec![fit.poses[0]];
            hyps.extend(fit.candidates[0].iter().map(|c| c.pose));
            (cams, shape, hyps, fps, Some((per_frame, proposals, face_feet, parts, fit.ground, hints)))
        }
    };
    if (cameras[0].width, cameras[0].height) != (w, h) {
        return Err(Error::file(
            frames.origin(0),
            format!("frames are {w}×{h} but the camera's image is {}×{}", cameras[0].width, cameras[0].height),
        ));
    }
    let fps = spec.fps.or(frames.fps()).or(truth_fps).unwrap_or(DEFAULT_FPS);
    // The priors' dynamics are per frame: the bundled ones are learned
    // again at a rate far from theirs (a 10 frames/s video would otherwise
    // be tracked by a walker a third as fast as the capture's).
    let relearned = spec.prior_model.is_none() && (fps / models.fps - 1.0).abs() > crate::prior::PRIOR_RATE_TOLERANCE;
    if relearned {
        models = crate::prior::MotionModels::learn_bundled(fps)?;
    }
    if let (true, None, Some(w)) = (unplaced, placement, models.walking.as_mut()) {
        w.ground_unseen = true;
    }
    let prior = models.prior(&spec.prior).map_err(|e| Error::file(&prior_path, e.to_string()))?;
    let (keypoints, proposals, face_feet, pose_parts, ground, depth_hints) = keypoints
        .map_or((None, None, Vec::new(), None, None, None), |(k, p, f, parts, g, h)| {
            (Some(k), Some(p), f, parts, g, h)
        });
    let setup = TrackSetup {
        frames,
        keypoints,
        cameras,
        shape,
        init,
        cue_params: model.cues.clone(),
        fps,
        proposals,
        face_feet,
        pose_parts,
        image_cues: ImageCues::Every,
        ground,
        depth_hints,
    };
    Ok(Prepared {
        setup,
        prior,
        model,
        prior_fps: models.fps,
        prior_relearned: relearned,
        own_body: measured,
        unplaced,
        placement,
    })
}
