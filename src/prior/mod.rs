//! Motion priors: how a particle's pose moves from one frame to the next.
//!
//! The filter knows only the [`MotionPrior`] trait: propose a particle's
//! next state from its history. Three priors, all learned from real motion
//! capture, as the seed talk describes them:
//! - [`SmoothPrior`] ("Temporal Model: Smooth Motion"): constant angular
//!   velocity (damped) plus Gaussian noise per degree of freedom, the noise
//!   learned from the capture's accelerations, hard joint limits;
//! - [`walking::WalkingModel`] ("Learning Temporal Models", "Temporal
//!   Model: Walking"): cycles found automatically, principal basis curves
//!   by the iterative Fourier-domain SVD, a phase-driven walker;
//! - [`textural::TexturalPrior`] ("Key Idea #3"): the next pose drawn from
//!   what followed the best-matching windows of the capture, found in a
//!   k-d tree.

pub mod bench;
pub mod cycles;
pub mod fourier_svd;
pub mod kdtree;
pub mod linalg;
pub mod textural;
pub mod walking;

use crate::body::{Pose, POSE_DIM, POSE_TABLE};
use crate::error::{read_text, write_atomic, Error, Result};
use crate::mocap::{retarget, Clip};
use crate::random::normal;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Poses a particle remembers before its previous one.
pub const OLDER: usize = 2;
/// Numbers a prior may keep per particle (the walking prior's phase, rate
/// and basis coefficients).
pub const STATE_LEN: usize = 8;

/// One particle: its pose, the poses before it, and its prior's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    pub pose: Pose,
    /// The previous frame's pose (the motion cue and the velocity need it).
    pub prev: Pose,
    /// The poses before `prev`, newest first.
    pub older: [Pose; OLDER],
    /// How many poses of history are real (1 = only `prev`, and that may
    /// be a guess); the rest repeat the oldest known.
    pub known: u8,
    pub state: [f32; STATE_LEN],
}

impl Particle {
    /// A particle at `pose` that came from `prev`.
    pub fn new(pose: Pose, prev: Pose) -> Particle {
        Particle { pose, prev, older: [prev; OLDER], known: 1, state: [0.0; STATE_LEN] }
    }

    /// The particle moved on to `next`: its history shifts by one.
    pub fn advanced(&self, next: Pose) -> Particle {
        let mut older = [self.prev; OLDER];
        older[1..].copy_from_slice(&self.older[..OLDER - 1]);
        Particle { pose: next, prev: self.pose, older, known: (self.known + 1).min(OLDER as u8 + 1), state: self.state }
    }

    /// Its known poses, oldest first, ending with the current one.
    pub fn history(&self) -> Vec<Pose> {
        let mut h: Vec<Pose> =
            self.older[..(self.known as usize).saturating_sub(1).min(OLDER)].iter().rev().copied().collect();
        h.push(self.prev);
        h.push(self.pose);
        h
    }

    /// Moves the particle and its history by the same displacement (a
    /// search at this frame that keeps its velocities).
    pub fn shift_to(&mut self, q: Pose) {
        for k in 0..POSE_DIM {
            let d = q[k] - self.pose[k];
            self.prev[k] += d;
            for o in self.older.iter_mut() {
                o[k] += d;
            }
        }
        self.pose = q;
    }
}

/// Proposes a particle's next state from its history.
pub trait MotionPrior: Sync {
    /// Sets up a new particle's state from its poses (the walking phase;
    /// by default there is none) and returns the log of the prior's
    /// density of its pose up to a constant (0: no opinion), by which the
    /// filter weighs the initial cloud.
    fn init(&self, _particle: &mut Particle, _rng: &mut dyn rand::Rng) -> f32 {
        0.0
    }
    /// The next state; `spread` scales the noise (1 = as learned).
    fn propose(&self, particle: &Particle, spread: f32, rng: &mut dyn rand::Rng) -> Particle;
    /// The most probable next pose after a known past (oldest first, at
    /// least one pose): the one-step-ahead prediction the priors are
    /// compared by.
    fn predict(&self, history: &[Pose]) -> Pose;
    /// The prior's name.
    fn name(&self) -> &'static str;
}

/// A clip retargeted and resampled at `fps` (every `clip.fps / fps`-th frame).
pub fn poses_at(clip: &Clip, fps: f32) -> Result<(retarget::Retargeted, Vec<Pose>)> {
    let rt = retarget::retarget(clip, None)?;
    let step = (clip.fps / fps).round().max(1.0) as usize;
    let poses = rt.poses.iter().step_by(step).copied().collect();
    Ok((rt, poses))
}

/// Version of the prior model file.
pub const FORMAT_VERSION: u32 = 1;

/// Constant velocity (damped) plus Gaussian noise per entry of the pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SmoothPrior {
    pub format_version: u32,
    /// Frame rate the noise was learned at.
    pub fps: f32,
    /// Fraction of the last frame's angular velocity carried on (1 = constant velocity).
    pub damping: f32,
    /// The same for the root's translation (a walker keeps its speed).
    #[serde(default = "one")]
    pub damping_translation: f32,
    /// Noise σ per entry (metres for the translation, radians for angles), per frame.
    pub sigma: Vec<f32>,
    pub trained_on: Vec<String>,
}

fn one() -> f32 {
    1.0
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let mut x = (a + std::f32::consts::PI).rem_euclid(t) - std::f32::consts::PI;
    if x <= -std::f32::consts::PI {
        x += t;
    }
    x
}

/// Puts a pose inside the limits: the yaw wraps round, every other entry
/// reflects off its limits (so that probability mass is not piled on them).
pub fn enforce_limits(p: &mut Pose) {
    for (k, d) in POSE_TABLE.iter().enumerate() {
        if k == crate::body::Dof::RootYaw as usize {
            p[k] = wrap_angle(p[k]);
            continue;
        }
        let mut v = p[k];
        for _ in 0..4 {
            if v < d.lower {
                v = 2.0 * d.lower - v;
            } else if v > d.upper {
                v = 2.0 * d.upper - v;
            } else {
                break;
            }
        }
        p[k] = v.clamp(d.lower, d.upper);
    }
}

impl SmoothPrior {
    /// Learns the noise from clips resampled to `fps`: σ of each entry's
    /// second difference (its acceleration per frame²), × `inflate`, with
    /// floors (5 mm, 0.005 rad).
    pub fn learn(clips: &[Clip], fps: f32, inflate: f32) -> Result<SmoothPrior> {
        let mut seqs = Vec::with_capacity(clips.len());
        for clip in clips {
            seqs.push((clip.path.display().to_string(), poses_at(clip, fps)?.1));
        }
        SmoothPrior::learn_from_poses(&seqs, fps, inflate)
    }

    /// [`learn`](Self::learn) from named sequences of poses already at `fps`.
    pub fn learn_from_poses(seqs: &[(String, Vec<Pose>)], fps: f32, inflate: f32) -> Result<SmoothPrior> {
        let mut sums = vec![0.0f64; POSE_DIM];
        let mut n = 0usize;
        let mut names = Vec::new();
        for (name, poses) in seqs {
            for w in poses.windows(3) {
                for k in 0..POSE_DIM {
                    let mut a = w[2][k] - 2.0 * w[1][k] + w[0][k];
                    if k == crate::body::Dof::RootYaw as usize {
                        a = wrap_angle(a);
                    }
                    sums[k] += (a * a) as f64;
                }
                n += 1;
            }
            names.push(name.clone());
        }
        if n == 0 {
            return Err(Error::Invalid("the clips are too short to learn a prior (3 frames at least)".into()));
        }
        let sigma = sums.iter().map(|s| (((s / n as f64).sqrt() as f32) * inflate).max(0.005)).collect();
        Ok(SmoothPrior {
            format_version: FORMAT_VERSION,
            fps,
            damping: 0.5,
            damping_translation: 1.0,
            sigma,
            trained_on: names,
        })
    }

    /// Reads a prior file, checking its version.
    pub fn read(path: &Path) -> Result<SmoothPrior> {
        let text = read_text(path)?;
        let p: SmoothPrior =
            serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a smooth prior model: {e}")))?;
        if p.format_version != FORMAT_VERSION {
            return Err(Error::file(
                path,
                format!("prior format_version {}, this build reads {FORMAT_VERSION}", p.format_version),
            ));
        }
        if p.sigma.len() != POSE_DIM || p.sigma.iter().any(|s| !s.is_finite() || *s < 0.0) {
            return Err(Error::file(path, format!("a smooth prior needs {POSE_DIM} finite, non-negative σ")));
        }
        Ok(p)
    }

    /// Writes the prior as JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self).map_err(|e| Error::Invalid(e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }

    /// The bundled smooth prior (from `assets/models/motion_priors.json`).
    pub fn bundled() -> Result<SmoothPrior> {
        Ok(MotionModels::read(&MotionModels::bundled_path())?.smooth)
    }
}

impl SmoothPrior {
    fn next_pose(&self, current: &Pose, previous: &Pose, mut noise: Option<(f32, &mut dyn rand::Rng)>) -> Pose {
        let mut p = *current;
        for k in 0..POSE_DIM {
            let mut v = current[k] - previous[k];
            if k == crate::body::Dof::RootYaw as usize {
                v = wrap_angle(v);
            }
            let d = if k < 3 { self.damping_translation } else { self.damping };
            let z = match noise.as_mut() {
                Some((s, rng)) => *s * self.sigma[k] * normal(*rng),
                None => 0.0,
            };
            p[k] += d * v + z;
        }
        enforce_limits(&mut p);
        p
    }
}

impl MotionPrior for SmoothPrior {
    fn propose(&self, p: &Particle, spread: f32, rng: &mut dyn rand::Rng) -> Particle {
        p.advanced(self.next_pose(&p.pose, &p.prev, Some((spread, rng))))
    }

    fn predict(&self, history: &[Pose]) -> Pose {
        let cur = history.last().expect("a history");
        let prev = if history.len() >= 2 { &history[history.len() - 2] } else { cur };
        self.next_pose(cur, prev, None)
    }

    fn name(&self) -> &'static str {
        "smooth"
    }
}

/// A learned distribution of single poses: each joint angle's mean and σ
/// over real capture. The lifting uses it to tell a limb from its mirror
/// image (Lao et al.'s "learning-based approach" to the depth signs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosePrior {
    pub format_version: u32,
    pub mean: Vec<f32>,
    pub sigma: Vec<f32>,
    pub trained_on: Vec<String>,
}

impl PosePrior {
    /// Mean and σ (floored at 0.05 rad) of every angle over the clips' frames.
    pub fn learn(clips: &[Clip]) -> Result<PosePrior> {
        let mut all: Vec<Pose> = Vec::new();
        let mut names = Vec::new();
        for c in clips {
            all.extend(retarget::retarget(c, None)?.poses);
            names.push(c.path.display().to_string());
        }
        if all.is_empty() {
            return Err(Error::Invalid("no frames to learn a pose prior from".into()));
        }
        let n = all.len() as f32;
        let mean: Vec<f32> = (0..POSE_DIM).map(|k| all.iter().map(|p| p[k]).sum::<f32>() / n).collect();
        let sigma = (0..POSE_DIM)
            .map(|k| (all.iter().map(|p| (p[k] - mean[k]).powi(2)).sum::<f32>() / n).sqrt().max(0.05))
            .collect();
        Ok(PosePrior { format_version: FORMAT_VERSION, mean, sigma, trained_on: names })
    }

    /// This distribution updated by a sequence's own poses: every angle's
    /// mean and variance are the sequence's, pooled with this prior's as if
    /// it were `pseudo_frames` frames (so that a long sequence speaks for
    /// itself and one frame barely moves it). σ floored as in [`learn`](Self::learn).
    pub fn adapted(&self, poses: &[Pose], pseudo_frames: f32) -> PosePrior {
        let n = poses.len() as f32;
        if n == 0.0 {
            return self.clone();
        }
        let a = n / (n + pseudo_frames.max(0.0));
        let mut out = self.clone();
        for k in 6..POSE_DIM {
            let m = poses.iter().map(|p| p[k]).sum::<f32>() / n;
            let v = poses.iter().map(|p| (p[k] - m).powi(2)).sum::<f32>() / n;
            let mean = (1.0 - a) * self.mean[k] + a * m;
            // The pooled second moment about the pooled mean.
            let var =
                (1.0 - a) * (self.sigma[k].powi(2) + (self.mean[k] - mean).powi(2)) + a * (v + (m - mean).powi(2));
            out.mean[k] = mean;
            out.sigma[k] = var.sqrt().max(0.05);
        }
        out
    }

    /// ½ Σ ((v − μ)/σ)² over the entries `dofs` (all angles when empty).
    pub fn cost(&self, pose: &Pose, dofs: &[usize]) -> f32 {
        let one = |k: usize| 0.5 * ((pose[k] - self.mean[k]) / self.sigma[k]).powi(2);
        if dofs.is_empty() {
            (6..POSE_DIM).map(one).sum()
        } else {
            dofs.iter().map(|&k| one(k)).sum()
        }
    }
}

/// Version of the combined motion-prior file.
pub const MODELS_VERSION: u32 = 2;

/// The three motion priors learned together, as one file
/// (`assets/models/motion_priors.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionModels {
    pub format_version: u32,
    pub fps: f32,
    pub smooth: SmoothPrior,
    /// Absent when the walking clips held fewer than two cycles.
    pub walking: Option<walking::WalkingModel>,
    pub textural: textural::TexturalModel,
    pub trained_on: Vec<String>,
    pub walking_trained_on: Vec<String>,
}

/// What to learn the priors from.
pub struct LearnInput<'a> {
    /// Every clip (the smooth and textural priors learn from all of them).
    pub clips: &'a [Clip],
    /// Indices into `clips` of the walking clips (the walking model's).
    pub walking: &'a [usize],
    /// Learn the others when the walking clips hold too few cycles (rather than fail).
    pub walking_optional: bool,
}

impl MotionModels {
    /// Learns all three priors at `fps`.
    pub fn learn(input: &LearnInput, fps: f32, inflate: f32) -> Result<MotionModels> {
        // Each clip retargeted once, for all three priors.
        let mut seqs = Vec::new();
        let mut retargeted = Vec::new();
        for c in input.clips {
            let (rt, poses) = poses_at(c, fps)?;
            seqs.push(if c.looped { cycles::unroll_loop(&poses, 2) } else { poses.clone() });
            retargeted.push((rt, poses));
        }
        let named: Vec<(String, Vec<Pose>)> =
            input.clips.iter().zip(&retargeted).map(|(c, (_, p))| (c.path.display().to_string(), p.clone())).collect();
        let smooth = SmoothPrior::learn_from_poses(&named, fps, inflate)?;
        let textural =
            textural::TexturalModel::learn(&seqs, &textural::TexturalOptions { fps, inflate, ..Default::default() })?;
        let wclips: Vec<walking::WalkingClip> = input
            .walking
            .iter()
            .map(|&i| walking::WalkingClip {
                name: input.clips[i].path.display().to_string(),
                poses: &retargeted[i].1,
                looped: input.clips[i].looped,
                shape: &retargeted[i].0.shape,
            })
            .collect();
        let walking = if wclips.is_empty() {
            None
        } else {
            match walking::WalkingModel::learn(&wclips, &walking::WalkingOptions { fps, inflate, ..Default::default() })
            {
                Ok(w) => Some(w),
                Err(_) if input.walking_optional => None,
                Err(e) => return Err(e),
            }
        };
        let walking_trained_on =
            if walking.is_some() { wclips.iter().map(|c| c.name.clone()).collect() } else { Vec::new() };
        Ok(MotionModels {
            format_version: MODELS_VERSION,
            fps,
            smooth,
            walking,
            textural,
            trained_on: input.clips.iter().map(|c| c.path.display().to_string()).collect(),
            walking_trained_on,
        })
    }

    /// Reads and checks a motion-prior file.
    pub fn read(path: &Path) -> Result<MotionModels> {
        let text = read_text(path)?;
        let m: MotionModels =
            serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a motion-prior file: {e}")))?;
        if m.format_version != MODELS_VERSION {
            return Err(Error::file(
                path,
                format!("motion-prior format_version {}, this build reads {MODELS_VERSION}", m.format_version),
            ));
        }
        if m.smooth.sigma.len() != POSE_DIM || m.smooth.sigma.iter().any(|s| !s.is_finite() || *s < 0.0) {
            return Err(Error::file(path, format!("the smooth prior needs {POSE_DIM} finite, non-negative σ")));
        }
        if let Some(w) = &m.walking {
            w.validate().map_err(|e| Error::file(path, e))?;
        }
        m.textural.validate().map_err(|e| Error::file(path, e))?;
        Ok(m)
    }

    /// Writes the models as JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string(self).map_err(|e| Error::Invalid(e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }

    /// The bundled models (`assets/models/motion_priors.json`).
    pub fn bundled_path() -> std::path::PathBuf {
        crate::synth::assets_dir().join("models/motion_priors.json")
    }

    /// The prior called `name` (smooth, walking, textural).
    pub fn prior(&self, name: &str) -> Result<Box<dyn MotionPrior>> {
        match name {
            "smooth" => Ok(Box::new(self.smooth.clone())),
            "walking" => match &self.walking {
                Some(w) => Ok(Box::new(w.clone())),
                None => Err(Error::Invalid(
                    "this motion-prior file has no walking model (no walking cycles were found)".into(),
                )),
            },
            "textural" => Ok(Box::new(textural::TexturalPrior::new(self.textural.clone()))),
            other => Err(Error::Invalid(format!("unknown prior '{other}' (smooth, walking, textural)"))),
        }
    }
}

/// Mean one-step-ahead error (metres, over the 15 joints) of a prior on a
/// sequence: each frame from the fourth on predicted from every frame
/// before it. Frames of the first cycle of a looped clip are enough.
pub fn one_step_error(prior: &dyn MotionPrior, shape: &crate::body::BodyShape, poses: &[Pose]) -> Option<f32> {
    let first = OLDER + 1;
    if poses.len() <= first {
        return None;
    }
    let mut sum = 0.0f64;
    for t in first..poses.len() {
        let pred = prior.predict(&poses[..t]);
        let a = crate::body::forward_kinematics(shape, &pred).joints;
        let b = crate::body::forward_kinematics(shape, &poses[t]).joints;
        sum += crate::eval::mpjpe(&a, &b) as f64;
    }
    Some((sum / (poses.len() - first) as f64) as f32)
}
