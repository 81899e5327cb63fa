//! `poses.json` (written by `track` and `lift`, read by `eval`): per frame
//! the estimated joints, their projections and the pose.
//!
//! `{fps, joint_names, backend, particles, shape?, frames: [{index,
//! joints3d_mm: [[x,y,z]; 15], joints2d_px: [[u,v] | null; 15], pose: [..; 28],
//! …}]}`; a track adds `map_pose, ess, temperature, log_likelihood, lost,
//! recovered, judged`,
//! a lifting `scale_px_per_m, depth_signs, ambiguous`.

use super::check;
use crate::body::{self, BodyShape, Pose, NUM_JOINTS, POSE_DIM};
use crate::error::{write_atomic, Error, Result};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest joint coordinate read or written, millimetres.
pub const MAX_MM: f32 = 1e6;

/// One frame of a track or a lifting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseFrame {
    /// The video frame's index.
    pub index: usize,
    pub joints3d_mm: Vec<[f32; 3]>,
    /// The joints' pixels; `null` for a joint behind the camera.
    pub joints2d_px: Vec<Option<[f32; 2]>>,
    pub pose: Vec<f32>,
    /// A track's most probable particle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_pose: Option<Vec<f32>>,
    /// A track's effective sample size before tempering.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ess: Option<f32>,
    /// A track's tempering temperature β (1: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<f32>,
    /// A track's best log-likelihood (`null`: no likelihood).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_likelihood: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lost: Option<bool>,
    /// A track's cloud was started again from the frame's keypoint-fitted hypotheses (after a loss).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recovered: Option<bool>,
    /// The frame had keypoints to judge loss by.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judged: Option<bool>,
    /// A lifting's scale, pixels per metre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_px_per_m: Option<f32>,
    /// A lifting's depth sign per joint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_signs: Option<Vec<i8>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ambiguous: Option<bool>,
}

impl PoseFrame {
    /// A frame of `shape` at `pose`; the joints projected by `project`.
    pub fn of_pose(
        index: usize,
        shape: &BodyShape,
        pose: &Pose,
        project: impl Fn(Vec3) -> Option<[f32; 2]>,
    ) -> PoseFrame {
        let joints = body::forward_kinematics(shape, pose).joints;
        PoseFrame {
            index,
            joints3d_mm: joints.iter().map(|j| (*j * 1000.0).to_array()).collect(),
            joints2d_px: joints.iter().map(|j| project(*j)).collect(),
            pose: pose.to_vec(),
            map_pose: None,
            ess: None,
            temperature: None,
            log_likelihood: None,
            lost: None,
            recovered: None,
            judged: None,
            scale_px_per_m: None,
            depth_signs: None,
            ambiguous: None,
        }
    }

    /// The joints in metres.
    pub fn joints3d_m(&self) -> [Vec3; NUM_JOINTS] {
        std::array::from_fn(|j| Vec3::from_array(self.joints3d_mm[j]) / 1000.0)
    }
}

/// A whole `poses.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosesFile {
    pub fps: f32,
    pub joint_names: Vec<String>,
    /// `gpu`, `cpu`, `none` (the prior alone) or `lift`.
    pub backend: String,
    pub particles: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<BodyShape>,
    pub frames: Vec<PoseFrame>,
}

impl PosesFile {
    /// Everything `eval` and the other readers assume: the 15 joints in
    /// order, at least one frame, 15 joints and 28 pose entries per frame,
    /// finite numbers.
    pub fn validate(&self, path: &Path) -> Result<()> {
        check::header(path, self.fps, &self.joint_names, self.frames.len())?;
        if let Some(s) = &self.shape {
            s.validate().map_err(|e| Error::file(path, format!("shape: {e}")))?;
        }
        for (k, f) in self.frames.iter().enumerate() {
            let at = |field: &str| format!("frames[{k}].{field}");
            check::count(path, &at("joints3d_mm"), &f.joints3d_mm, NUM_JOINTS)?;
            check::count(path, &at("joints2d_px"), &f.joints2d_px, NUM_JOINTS)?;
            check::count(path, &at("pose"), &f.pose, POSE_DIM)?;
            check::finite(path, &at("joints3d_mm"), f.joints3d_mm.iter().flatten().copied(), MAX_MM)?;
            check::finite(path, &at("joints2d_px"), f.joints2d_px.iter().flatten().flatten().copied(), f32::MAX)?;
            check::finite(path, &at("pose"), f.pose.iter().copied(), MAX_MM)?;
            if let Some(m) = &f.map_pose {
                check::count(path, &at("map_pose"), m, POSE_DIM)?;
                check::finite(path, &at("map_pose"), m.iter().copied(), MAX_MM)?;
            }
            let scalars = [f.ess, f.temperature, f.scale_px_per_m];
            check::finite(path, &at("ess, temperature or scale"), scalars.into_iter().flatten(), f32::MAX)?;
        }
        Ok(())
    }

    /// The file's JSON text, after checking it as `read` would (a writer
    /// never writes what its reader rejects).
    pub fn to_json(&self, path: &Path) -> Result<String> {
        self.validate(path)?;
        serde_json::to_string(self).map_err(|e| Error::file(path, e.to_string()))
    }
}

/// Reads and checks a `poses.json`.
pub fn read(path: &Path) -> Result<PosesFile> {
    let p: PosesFile = check::parse(path, "a poses.json")?;
    p.validate(path)?;
    Ok(p)
}

/// Writes a `poses.json` atomically, after checking it.
pub fn write(path: &Path, poses: &PosesFile) -> Result<()> {
    let s = poses.to_json(path)?;
    write_atomic(path, s.as_bytes())
}
