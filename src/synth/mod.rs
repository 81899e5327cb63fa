//! The synthetic world: motion capture rendered into grayscale video with
//! ground truth (`truth.json`), hard in the ways real video is hard:
//! cluttered real backgrounds, textured clothing, self-occlusion, sensor
//! noise, motion blur, a moving camera.
//!
//! The camera is placed around the person: `view_deg` 0 looks at the
//! person's front, 90 at their left side (their right arm then the far
//! one), 180 at their back.

pub mod render;

use crate::body::{self, BodyShape, Pose, JOINT_NAMES, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::cues::{load_gray, GrayImage};
use crate::error::{Error, Result};
use crate::formats::truth::{Truth, TruthFrame};
use crate::mocap::{self, retarget, Clip};
use glam::Vec3;
use rand::SeedableRng;
use std::path::{Path, PathBuf};

/// Bundled photographs (in `assets/images/`), by name.
pub const BUNDLED_IMAGES: [&str; 8] =
    ["motorcycle_left", "coffee", "rocket", "chelsea", "astronaut", "brick", "grass", "gravel"];

/// How to render a sequence.
#[derive(Debug, Clone)]
pub struct SynthParams {
    pub width: u32,
    pub height: u32,
    /// First source frame (in the clip's own frames).
    pub start: usize,
    /// Frames to render (default: to the end of the clip, one cycle of a looped clip).
    pub frames: Option<usize>,
    /// Output frame rate (default: the clip's).
    pub fps: Option<f32>,
    pub view_deg: f32,
    /// Horizontal distance from the camera to the person's mean position, metres.
    pub distance: f32,
    /// Height of the camera above the ground, metres.
    pub camera_height: f32,
    /// Downward tilt in degrees (default: look at the person's mean pelvis).
    pub tilt_deg: Option<f32>,
    /// Focal length in pixels (default 1.25 × width).
    pub focal_px: Option<f32>,
    /// A bundled image name, or an image file.
    pub background: String,
    /// A different bundled background, chosen by the seed, instead of `background`.
    pub random_background: bool,
    /// Sensor noise σ in grey levels (0..255).
    pub noise: f32,
    /// Motion blur: sub-frame renders averaged per frame (1 = none).
    pub blur_samples: usize,
    /// Pan to follow the person and dolly in and out over the sequence.
    pub moving_camera: bool,
    pub seed: u64,
}

impl Default for SynthParams {
    fn default() -> Self {
        SynthParams {
            width: 640,
            height: 480,
            start: 0,
            frames: None,
            fps: None,
            view_deg: 45.0,
            distance: 4.0,
            camera_height: 1.3,
            tilt_deg: None,
            focal_px: None,
            background: "motorcycle_left".into(),
            random_background: false,
            noise: 4.0,
            blur_samples: 1,
            moving_camera: false,
            seed: 1,
        }
    }
}

/// The source joints at fractional source frame `s`; a looped clip repeats,
/// each cycle moved on by one cycle's horizontal travel.
fn joints_at(src: &[[Vec3; NUM_JOINTS]], looped: bool, s: f32) -> Option<[Vec3; NUM_JOINTS]> {
    let n = src.len();
    let k = s.floor() as usize;
    let frac = s - k as f32;
    let fetch = |i: usize| -> Option<[Vec3; NUM_JOINTS]> {
        if !looped {
            return src.get(i).copied();
        }
        let period = n - 1;
        let (cycle, idx) = (i / period, i % period);
        let mut travel = src[period][0] - src[0][0];
        travel.y = 0.0;
        let mut j = src[idx];
        for p in j.iter_mut() {
            *p += travel * cycle as f32;
        }
        Some(j)
    };
    let a = fetch(k)?;
    if frac < 1e-6 {
        return Some(a);
    }
    let b = fetch(k + 1)?;
    let mut out = a;
    for (o, q) in out.iter_mut().zip(b.iter()) {
        *o = o.lerp(*q, frac);
    }
    Some(out)
}

/// The poses to render: per output frame, the poses of its sub-frames
/// (one without blur), in sillywalk's body fitted to the subject.
pub struct Motion {
    pub fps: f32,
    pub shape: BodyShape,
    pub frames: Vec<Vec<Pose>>,
}

/// Samples a clip at the output rate from `start`; checks the clip is long enough.
pub fn sample_motion(clip: &Clip, params: &SynthParams) -> Result<Motion> {
    let rt = retarget::retarget(clip, None)?;
    let fps = params.fps.unwrap_or(clip.fps);
    if !(fps > 0.0) {
        return Err(Error::Invalid(format!("--fps must be positive, got {fps}")));
    }
    let n_src = clip.frames.len();
    if params.start >= n_src {
        return Err(Error::file(&clip.path, format!("--start {} is beyond the clip's {n_src} frames", params.start)));
    }
    let step = clip.fps / fps;
    let available =
        if clip.looped { usize::MAX } else { ((n_src - 1 - params.start) as f32 / step).floor() as usize + 1 };
    let default_frames = if clip.looped { (((n_src - 1) as f32) / step).round().max(1.0) as usize } else { available };
    let frames = params.frames.unwrap_or(default_frames);
    if frames == 0 {
        return Err(Error::Invalid("--frames must be at least 1".into()));
    }
    if frames > available {
        return Err(Error::file(
            &clip.path,
            format!(
                "--frames {frames} at {fps} fps from frame {} runs past the clip's end (at most {available})",
                params.start
            ),
        ));
    }
    let subs = params.blur_samples.max(1);
    let mut solver = retarget::Retargeter::default();
    let mut out = Vec::with_capacity(frames);
    for k in 0..frames {
        let mut poses = Vec::with_capacity(subs);
        for s in 0..subs {
            // Sub-frames spread over the shutter interval, centred on the frame time.
            let dt = if subs == 1 { 0.0 } else { (s as f32 + 0.5) / subs as f32 - 0.5 };
            let t = (params.start as f32 + (k as f32 + dt * 0.5) * step).clamp(0.0, f32::MAX);
            let t = if clip.looped { t } else { t.min((n_src - 1) as f32) };
            let j = joints_at(&rt.source, clip.looped, t).expect("checked against the clip's length");
            poses.push(solver.solve(&j));
        }
        out.push(poses);
    }
    Ok(Motion { fps, shape: rt.shape, frames: out })
}

/// A bundled image by name, or an image file.
pub fn image_path(name_or_file: &str) -> PathBuf {
    if BUNDLED_IMAGES.contains(&name_or_file) {
        let dir = crate::assets::images_dir();
        let png = dir.join(format!("{name_or_file}.png"));
        if png.exists() {
            png
        } else {
            dir.join(format!("{name_or_file}.jpg"))
        }
    } else {
        PathBuf::from(name_or_file)
    }
}

/// Scales and crops an image to cover `w × h`, the crop placed by `pick` in [0, 1]².
pub fn cover(img: &GrayImage, w: u32, h: u32, pick: (f32, f32)) -> GrayImage {
    let s = (w as f32 / img.width as f32).max(h as f32 / img.height as f32) * 1.1;
    let (sw, sh) = (img.width as f32 * s, img.height as f32 * s);
    let (ox, oy) = ((sw - w as f32) * pick.0, (sh - h as f32) * pick.1);
    let mut out = GrayImage::filled(w, h, 0.0);
    for y in 0..h {
        for x in 0..w {
            let u = (x as f32 + 0.5 + ox) / s;
            let v = (y as f32 + 0.5 + oy) / s;
            out.data[(y * w + x) as usize] = crate::cues::bilinear(
                &img.data,
                img.width,
                img.height,
                u.clamp(0.5, img.width as f32 - 0.5),
                v.clamp(0.5, img.height as f32 - 0.5),
            )
            .unwrap_or(0.0);
        }
    }
    out
}

fn heading(p: &Pose) -> Vec3 {
    let yaw = p[body::Dof::RootYaw as usize];
    Vec3::new(yaw.sin(), 0.0, yaw.cos())
}

/// The camera of each frame.
fn cameras(motion: &Motion, params: &SynthParams) -> Vec<PinholeCamera> {
    let firsts: Vec<&Pose> = motion.frames.iter().map(|f| &f[f.len() / 2]).collect();
    let pelvis = |p: &Pose| Vec3::new(p[0], p[1], p[2]);
    let n = firsts.len() as f32;
    let mean: Vec3 = firsts.iter().map(|p| pelvis(p)).sum::<Vec3>() / n;
    let fwd = firsts.iter().map(|p| heading(p)).sum::<Vec3>().normalize_or(Vec3::Z);
    let dir = glam::Mat3::from_rotation_y(params.view_deg.to_radians()) * fwd;
    let focal = params.focal_px.unwrap_or(1.25 * params.width as f32);
    firsts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (centre, dist) = if params.moving_camera {
                // Pan: follow the pelvis most of the way; dolly: ±15% of the distance.
                let phase = k as f32 / n.max(1.0) * std::f32::consts::TAU;
                (mean.lerp(pelvis(p), 0.7), params.distance * (1.0 + 0.15 * phase.sin()))
            } else {
                (mean, params.distance)
            };
            let mut eye = centre + dir * dist;
            eye.y = params.camera_height;
            let target = match params.tilt_deg {
                Some(t) => {
                    let horiz = Vec3::new(centre.x - eye.x, 0.0, centre.z - eye.z).normalize_or(Vec3::Z);
                    eye + horiz * t.to_radians().cos() - Vec3::Y * t.to_radians().sin()
                }
                None => centre,
            };
            PinholeCamera::look_at(eye, target, focal, params.width, params.height)
        })
        .collect()
}

/// Loads the clothing textures (the bundled photographs).
fn textures() -> Result<Vec<GrayImage>> {
    ["brick", "gravel", "grass", "astronaut", "coffee"].iter().map(|n| load_gray(&image_path(n))).collect()
}

/// What a seed draws before the frames: the background (scaled and
/// cropped), the clothing textures and the actor.
pub struct Setup {
    pub background: GrayImage,
    pub background_path: PathBuf,
    pub textures: Vec<GrayImage>,
    pub actor: render::Actor,
}

impl Setup {
    /// Draws the scene from the seed's stream (the first draws of `rng`).
    pub fn new(params: &SynthParams, rng: &mut rand::rngs::StdRng) -> Result<Setup> {
        use rand::RngExt;
        let bg_name = if params.random_background {
            BUNDLED_IMAGES[rng.random_range(0..BUNDLED_IMAGES.len())].to_string()
        } else {
            params.background.clone()
        };
        let background_path = image_path(&bg_name);
        let bg_img = load_gray(&background_path)?;
        let textures = textures()?;
        let actor = render::Actor::random(rng, textures.len());
        let pick = (rng.random::<f32>(), rng.random::<f32>());
        let background = cover(&bg_img, params.width, params.height, pick);
        Ok(Setup { background, background_path, textures, actor })
    }
}

/// Renders a motion file into `out/frames/NNNNNN.png` and `out/truth.json`.
/// Everything is written under temporary names and renamed at the end, so
/// a failure leaves no half-written sequence. `progress` is called per frame.
pub fn synthesize(
    motion_file: &Path,
    out: &Path,
    params: &SynthParams,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Truth> {
    if params.width < 16 || params.height < 16 || params.width > 8192 || params.height > 8192 {
        return Err(Error::Invalid(format!(
            "frame size {}×{} must be 16..8192 pixels a side",
            params.width, params.height
        )));
    }
    if !(params.distance > 0.1)
        || !(params.noise >= 0.0)
        || !params.view_deg.is_finite()
        || !params.camera_height.is_finite()
    {
        return Err(Error::Invalid(
            "--distance must be over 0.1 m, --noise at least 0, angles and heights finite".into(),
        ));
    }
    let clip = mocap::load(motion_file, &Default::default())?;
    let motion = sample_motion(&clip, params)?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(params.seed);
    let setup = Setup::new(params, &mut rng)?;
    let cams = cameras(&motion, params);
    let (background, texs, actor, bg_path) = (&setup.background, &setup.textures, &setup.actor, &setup.background_path);

    std::fs::create_dir_all(out).map_err(|e| Error::file(out, format!("cannot create the output folder: {e}")))?;
    let tmp_frames = out.join(".frames.tmp");
    let _ = std::fs::remove_dir_all(&tmp_frames);
    std::fs::create_dir_all(&tmp_frames)
        .map_err(|e| Error::file(out, format!("cannot write into the output folder: {e}")))?;
    let result = render_all(&motion, &cams, background, texs, actor, params, &tmp_frames, &mut rng, progress);
    let frames = match result {
        Ok(f) => f,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp_frames);
            return Err(e);
        }
    };
    let truth = Truth {
        fps: motion.fps,
        width: params.width,
        height: params.height,
        camera: cams[0],
        joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        shape: motion.shape.clone(),
        motion: motion_file.display().to_string(),
        background: bg_path.display().to_string(),
        seed: params.seed,
        frames,
    };
    // The truth is checked and written beside its final name before the
    // frames replace the old ones, so that a failure leaves the old sequence.
    let truth_path = out.join("truth.json");
    let staged = out.join(".truth.json.staged");
    let written = truth.validate(&truth_path).and_then(|_| crate::formats::truth::write(&staged, &truth));
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&tmp_frames);
        return Err(e);
    }
    let final_frames = out.join("frames");
    let _ = std::fs::remove_dir_all(&final_frames);
    std::fs::rename(&tmp_frames, &final_frames).map_err(|e| Error::file(&final_frames, e.to_string()))?;
    std::fs::rename(&staged, &truth_path).map_err(|e| Error::file(&truth_path, e.to_string()))?;
    Ok(truth)
}

#[allow(clippy::too_many_arguments)]
fn render_all(
    motion: &Motion,
    cams: &[PinholeCamera],
    background: &GrayImage,
    texs: &[GrayImage],
    actor: &render::Actor,
    params: &SynthParams,
    dir: &Path,
    rng: &mut rand::rngs::StdRng,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<TruthFrame>> {
    let n = motion.frames.len();
    let mut truth = Vec::with_capacity(n);
    for (k, subs) in motion.frames.iter().enumerate() {
        let scene = render::Scene { camera: cams[k], background, textures: texs, actor };
        let mut img = vec![0.0f32; (params.width * params.height) as usize];
        let wgt = 1.0 / subs.len() as f32;
        for p in subs {
            let sk = body::forward_kinematics(&motion.shape, p);
            let parts = render::body_parts(&sk, &motion.shape, actor);
            render::render_into(&scene, &parts, &mut img, wgt);
        }
        // The truth is the frame's own time: the middle sub-frame.
        let pose = subs[subs.len() / 2];
        let sk = body::forward_kinematics(&motion.shape, &pose);
        let parts = render::body_parts(&sk, &motion.shape, actor);
        let vis = render::visibility(&cams[k], &parts, &sk.joints);
        let mut bytes = Vec::with_capacity(img.len());
        for v in &img {
            let g = v * 255.0 + params.noise * crate::random::normal(rng);
            bytes.push(g.round().clamp(0.0, 255.0) as u8);
        }
        let frame = image::GrayImage::from_raw(params.width, params.height, bytes).expect("sizes agree");
        let path = dir.join(format!("{k:06}.png"));
        frame.save(&path).map_err(|e| Error::file(&path, format!("cannot write the frame: {e}")))?;
        let mut j2d = [[0.0f32; 2]; NUM_JOINTS];
        for (j, p) in sk.joints.iter().enumerate() {
            let q = cams[k]
                .project(*p)
                .ok_or_else(|| Error::Invalid(format!("frame {k}: the {} is behind the camera", JOINT_NAMES[j])))?;
            j2d[j] = [q.x, q.y];
        }
        truth.push(TruthFrame {
            index: k,
            joints3d_mm: sk.joints.iter().map(|j| (*j * 1000.0).to_array()).collect(),
            joints2d_px: j2d.to_vec(),
            visible: vis.to_vec(),
            pose: pose.to_vec(),
            camera: cams[k],
        });
        progress(k + 1, n);
    }
    Ok(truth)
}
