//! `truth.json` (written by `synth` and by importing a real recording):
//! the cameras, the body and per frame the true joints and pose.
//!
//! `{fps, width, height, camera, joint_names, shape, motion, background,
//! seed, frames: [{index, joints3d_mm: [[x,y,z]; 15], joints2d_px: [[u,v]; 15],
//! visible: [bool; 15], pose: [..; 28], camera}]}`.

use super::check;
use crate::body::{BodyShape, Pose, NUM_JOINTS, POSE_DIM};
use crate::camera::PinholeCamera;
use crate::error::{write_atomic, Error, Result};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest joint coordinate read, millimetres (1 km from the origin).
pub const MAX_MM: f32 = 1e6;
/// The largest pixel coordinate read.
pub const MAX_PX: f32 = 1e6;
/// The largest pose entry read (metres or radians).
pub const MAX_POSE: f32 = 1e3;

/// One frame as `truth.json` stores it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TruthFrame {
    pub index: usize,
    pub joints3d_mm: Vec<[f32; 3]>,
    pub joints2d_px: Vec<[f32; 2]>,
    pub visible: Vec<bool>,
    pub pose: Vec<f32>,
    /// The camera of this frame (it moves with `--moving-camera`).
    pub camera: PinholeCamera,
}

/// `truth.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Truth {
    pub fps: f32,
    pub width: u32,
    pub height: u32,
    /// The first frame's camera (every frame's own is in `frames[i].camera`).
    pub camera: PinholeCamera,
    pub joint_names: Vec<String>,
    /// The body the poses are of (fitted to the motion capture subject).
    pub shape: BodyShape,
    pub motion: String,
    pub background: String,
    pub seed: u64,
    pub frames: Vec<TruthFrame>,
}

impl TruthFrame {
    /// The pose vector.
    pub fn pose(&self) -> Pose {
        std::array::from_fn(|k| self.pose[k])
    }

    /// The joints in metres.
    pub fn joints3d_m(&self) -> [Vec3; NUM_JOINTS] {
        std::array::from_fn(|j| Vec3::from_array(self.joints3d_mm[j]) / 1000.0)
    }
}

impl Truth {
    /// Everything the rest of the code assumes: the 15 joints in order, at
    /// least one frame, 15 joints and 28 pose entries per frame, finite
    /// numbers, cameras and a body that make sense.
    pub fn validate(&self, path: &Path) -> Result<()> {
        check::header(path, self.fps, &self.joint_names, self.frames.len())?;
        self.camera.validate().map_err(|e| Error::file(path, format!("camera: {e}")))?;
        if (self.camera.width, self.camera.height) != (self.width, self.height) {
            return Err(Error::file(path, "camera: its image size is not the frames' width and height"));
        }
        self.shape.validate().map_err(|e| Error::file(path, format!("shape: {e}")))?;
        for (k, f) in self.frames.iter().enumerate() {
            let at = |field: &str| format!("frames[{k}].{field}");
            check::count(path, &at("joints3d_mm"), &f.joints3d_mm, NUM_JOINTS)?;
            check::count(path, &at("joints2d_px"), &f.joints2d_px, NUM_JOINTS)?;
            check::count(path, &at("visible"), &f.visible, NUM_JOINTS)?;
            check::count(path, &at("pose"), &f.pose, POSE_DIM)?;
            check::finite(path, &at("joints3d_mm"), f.joints3d_mm.iter().flatten().copied(), MAX_MM)?;
            check::finite(path, &at("joints2d_px"), f.joints2d_px.iter().flatten().copied(), MAX_PX)?;
            check::finite(path, &at("pose"), f.pose.iter().copied(), MAX_POSE)?;
            f.camera.validate().map_err(|e| Error::file(path, format!("{}: {e}", at("camera"))))?;
            if (f.camera.width, f.camera.height) != (self.width, self.height) {
                return Err(Error::file(path, format!("{}: its image size is not the frames'", at("camera"))));
            }
        }
        Ok(())
    }
}

/// Reads and checks a `truth.json`.
pub fn read(path: &Path) -> Result<Truth> {
    let t: Truth = check::parse(path, "a truth.json")?;
    t.validate(path)?;
    Ok(t)
}

/// Writes a `truth.json` atomically, after checking it as `read` would.
pub fn write(path: &Path, truth: &Truth) -> Result<()> {
    truth.validate(path)?;
    let s = serde_json::to_string(truth).map_err(|e| Error::file(path, e.to_string()))?;
    write_atomic(path, s.as_bytes())
}
