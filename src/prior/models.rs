//! The motion-prior file: the three priors learned together, read, checked and written as one.

use super::{cycles, textural, walking, MotionPrior, SmoothPrior, OLDER};
use crate::body::{Pose, POSE_DIM};
use crate::error::{read_text, write_atomic, Error, Result};
use crate::mocap::{retarget, Clip};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A clip retargeted and resampled at `fps` (every `clip.fps / fps`-th frame).
pub fn poses_at(clip: &Clip, fps: f32) -> Result<(retarget::Retargeted, Vec<Pose>)> {
    let rt = retarget::retarget(clip, None)?;
    let step = (clip.fps / fps).round().max(1.0) as usize;
    let poses = rt.poses.iter().step_by(step).copied().collect();
    Ok((rt, poses))
}

/// The noise inflation over the learned σ (`learn prior --inflate`'s default, the bundled file's).
pub const DEFAULT_INFLATE: f32 = 1.5;

/// How far a track's frame rate may be from the rate its priors were
/// learned at (as a ratio, either way) before the bundled priors are
/// learned again at the track's: a prior's dynamics are per frame.
pub const PRIOR_RATE_TOLERANCE: f32 = 0.25;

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
        let fps_ok = |f: f32| f.is_finite() && (1.0..=1000.0).contains(&f);
        if !fps_ok(m.fps) || !fps_ok(m.textural.fps) || m.walking.as_ref().is_some_and(|w| !fps_ok(w.fps)) {
            return Err(Error::file(path, "fps: a frame rate from 1 to 1000"));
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
    pub fn bundled() -> Result<MotionModels> {
        MotionModels::read(&crate::assets::motion_priors())
    }

    /// The bundled models' capture ([`crate::assets::prior_capture`])
    /// learned at `fps`, as the bundled file was at its rate (the same
    /// clips, settings and sums: at the bundled file's rate, the same
    /// model). About a tenth of a second.
    pub fn learn_bundled(fps: f32) -> Result<MotionModels> {
        let (all, walker) = crate::assets::prior_capture();
        let clips = all.iter().map(|m| crate::mocap::load(m, &Default::default())).collect::<Result<Vec<_>>>()?;
        let walking: Vec<usize> = walker.iter().filter_map(|w| all.iter().position(|m| m == w)).collect();
        MotionModels::learn(
            &LearnInput { clips: &clips, walking: &walking, walking_optional: false },
            fps,
            DEFAULT_INFLATE,
        )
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
        sum += crate::math::mpjpe(&a, &b) as f64;
    }
    Some((sum / (poses.len() - first) as f64) as f32)
}
