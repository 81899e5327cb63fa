//! A triangulated real recording as a truth: Pose2Sim's TRC of the
//! BODY_25B keypoints seen by a calibrated camera, in the `truth.json`
//! that `synth` writes, so that every command that measures against a
//! truth measures real footage unchanged.

use super::retarget::{fit_shape, joint_errors, Retargeter};
use super::trc::Trc;
use crate::body::{joint as J, Pose, JOINT_NAMES, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::error::{Error, Result};
use crate::formats::{Calibration, Truth, TruthFrame};
use glam::Vec3;

/// The BODY_25B markers of the 15 joints (the pelvis is the hips' midpoint).
pub const BODY25B_MARKERS: [(usize, &str); 14] = [
    (J::THORAX, "Neck"),
    (J::HEAD, "Head"),
    (J::L_SHOULDER, "LShoulder"),
    (J::L_ELBOW, "LElbow"),
    (J::L_WRIST, "LWrist"),
    (J::R_SHOULDER, "RShoulder"),
    (J::R_ELBOW, "RElbow"),
    (J::R_WRIST, "RWrist"),
    (J::L_HIP, "LHip"),
    (J::L_KNEE, "LKnee"),
    (J::L_ANKLE, "LAnkle"),
    (J::R_HIP, "RHip"),
    (J::R_KNEE, "RKnee"),
    (J::R_ANKLE, "RAnkle"),
];

/// Pose2Sim's TRC axes to sillywalk's world: Pose2Sim writes the
/// calibration's Z-up world (X, Y, Z) as TRC (y, z, x) — so a TRC point
/// (x, y, z) is (X, Y, Z) = (z, x, y) — and sillywalk's y-up world is
/// (X, Z, −Y) (see [`crate::formats::calib::z_up_to_y_up`]): (z, y, −x).
pub fn pose2sim_trc_to_world(p: Vec3) -> Vec3 {
    Vec3::new(p.z, p.y, -p.x)
}

/// What an import made, beside the truth.
#[derive(Debug, Clone)]
pub struct Imported {
    pub truth: Truth,
    /// Mean and largest distance (m) of the fitted body's joints from the triangulated ones.
    pub fit_mean_m: f32,
    pub fit_max_m: f32,
}

/// The 15 joints of a TRC frame in sillywalk's world, or the marker it lacks.
fn joints_of(trc: &Trc, idx: &[(usize, usize)], lhip: usize, rhip: usize, f: usize) -> Result<[Vec3; NUM_JOINTS]> {
    let (no, pts) = &trc.frames[f];
    let get = |m: usize| {
        pts[m]
            .map(pose2sim_trc_to_world)
            .ok_or_else(|| Error::file(&trc.path, format!("frame {no}: marker {} is missing", trc.markers[m])))
    };
    let mut j = [Vec3::ZERO; NUM_JOINTS];
    for &(joint, m) in idx {
        j[joint] = get(m)?;
    }
    j[J::PELVIS] = 0.5 * (get(lhip)? + get(rhip)?);
    Ok(j)
}

/// The truth of a Pose2Sim recording seen by one calibrated camera, for
/// frames of `width × height` read at `scale` of the recorded size. The
/// TRC's `Frame#` 1, 2, … are video frames 0, 1, ….
pub fn pose2sim_truth(trc: &Trc, calib: &Calibration, width: u32, height: u32, scale: f32) -> Result<Imported> {
    if calib.extrinsics.is_none() {
        return Err(Error::Invalid(format!(
            "camera {} has no extrinsics: a triangulated recording needs the camera's place in its world",
            calib.name
        )));
    }
    let find = |name: &str| {
        trc.marker(name).ok_or_else(|| {
            Error::file(
                &trc.path,
                format!("no marker {name} (BODY_25B markers: Neck, Head, LShoulder, …, LHip, RHip, …)"),
            )
        })
    };
    let idx: Vec<(usize, usize)> =
        BODY25B_MARKERS.iter().map(|(j, name)| Ok((*j, find(name)?))).collect::<Result<_>>()?;
    let (lhip, rhip) = (find("LHip")?, find("RHip")?);
    let source: Vec<[Vec3; NUM_JOINTS]> =
        (0..trc.frames.len()).map(|f| joints_of(trc, &idx, lhip, rhip, f)).collect::<Result<_>>()?;
    let shape = fit_shape(&source);
    shape.validate().map_err(|e| Error::file(&trc.path, format!("the markers do not fit a human body ({e})")))?;
    let mut solver = Retargeter::default();
    let poses: Vec<Pose> = source.iter().map(|j| solver.solve(j)).collect();
    let (fit_mean_m, fit_max_m) = joint_errors(&shape, &poses, &source);
    let camera: PinholeCamera = calib.camera(width, height, scale);
    camera.validate().map_err(|e| Error::Invalid(format!("camera {}: {e}", calib.name)))?;
    let mut frames = Vec::with_capacity(source.len());
    for (f, (j, pose)) in source.iter().zip(&poses).enumerate() {
        let no = trc.frames[f].0;
        if no == 0 {
            return Err(Error::file(&trc.path, "Frame# 0: Pose2Sim counts frames from 1"));
        }
        let mut joints2d_px = Vec::with_capacity(NUM_JOINTS);
        let mut visible = Vec::with_capacity(NUM_JOINTS);
        for p in j {
            let q = camera.project(*p).ok_or_else(|| {
                Error::file(&trc.path, format!("frame {no}: a joint is behind camera {}", calib.name))
            })?;
            visible.push(q.x >= 0.0 && q.y >= 0.0 && q.x < width as f32 && q.y < height as f32);
            joints2d_px.push([q.x, q.y]);
        }
        frames.push(TruthFrame {
            index: no - 1,
            joints3d_mm: j.iter().map(|p| (*p * 1000.0).to_array()).collect(),
            joints2d_px,
            visible,
            pose: pose.to_vec(),
            camera,
        });
    }
    let truth = Truth {
        fps: trc.fps,
        width,
        height,
        camera,
        joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        shape,
        motion: trc.path.display().to_string(),
        background: format!("real footage, camera {}", calib.name),
        seed: 0,
        frames,
    };
    Ok(Imported { truth, fit_mean_m, fit_max_m })
}
