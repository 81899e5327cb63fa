//! A camera of unknown place in the world — intrinsics only, or none but an
//! assumed focal length: at the origin, upright — placed from the
//! keypoints of a sequence, so that the fit can stand the feet on a ground
//! and measure the subject's own body as it does with a calibration.
//!
//! The sequence is fitted once in the camera as it is (the generic body, no
//! ground). Its 3D says which way is up — the person's body axis, from the
//! ankles' midpoint to the pelvis, is vertical on the whole (the median of
//! its direction over the frames: a walk swings it about the vertical, a
//! lean or a stance on one leg tilts it by a few degrees) — and how far
//! below the camera the ground lies (the lower ankle's median height along
//! that axis, less a standing ankle's height). The camera is then turned
//! and raised into a y-up world with that ground at y = 0; the fit's
//! scale, and so the height, comes from the generic body's stature.

use super::{fit_sequence, FitOptions, Frame2d, Ground, ANKLE_HEIGHT_PER_STATURE, MIN_FRAMES};
use crate::body::{joint as J, BodyShape};
use crate::camera::PinholeCamera;
use crate::formats::keypoints::FaceFeet;
use glam::{Mat3, Vec3};

/// The fewest frames with the pelvis and both ankles fitted from their keypoints that a placement needs.
pub const MIN_PLACE_FRAMES: usize = 2 * MIN_FRAMES;
/// The most the estimated up may lean from the camera's own up (its y axis
/// reversed): beyond it the estimate is taken as wrong (a camera looking
/// straight down is not placed this way).
pub const MAX_PLACE_LEAN_DEG: f32 = 60.0;
/// The camera heights above the ground a placement accepts, metres.
pub const PLACE_HEIGHT_M: std::ops::RangeInclusive<f32> = 0.2..=30.0;

/// A camera placed in the world ([`place_camera`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The camera, turned and raised: the world y up, the ground at y = 0,
    /// the camera above the world's origin.
    pub camera: PinholeCamera,
    /// Its height above the ground, metres.
    pub height_m: f32,
    /// How far its optical axis looks below the horizon, degrees (negative: above).
    pub tilt_deg: f32,
    /// How far its x axis is turned about the optical axis from level, degrees.
    pub roll_deg: f32,
}

impl Placement {
    /// The placement in a line, as `track` and `lift` report it.
    pub fn describe(&self) -> String {
        format!(
            "the camera placed from the keypoints: {:.2} m above the ground, looking {:.1}° down, rolled {:.1}°",
            self.height_m, self.tilt_deg, self.roll_deg
        )
    }
}

/// `cam` (its place in the world unknown: what a calibration without
/// extrinsics gives) placed from the keypoints `frames` of a sequence, or
/// `None` where too few frames show the pelvis and both ankles or the
/// estimate is implausible. `o`'s ground is ignored.
pub fn place_camera(
    frames: &[Frame2d],
    face_feet: &[FaceFeet],
    shape: &BodyShape,
    cam: &PinholeCamera,
    o: &FitOptions,
) -> Option<Placement> {
    let fit = fit_sequence(
        frames,
        face_feet,
        shape,
        std::slice::from_ref(cam),
        &FitOptions { ground: Ground::None, ..o.clone() },
    );
    let seen = |f: &Frame2d| [J::PELVIS, J::L_ANKLE, J::R_ANKLE].iter().all(|&j| f.confidence[j] > 0.0);
    let used: Vec<usize> =
        (0..frames.len()).filter(|&t| super::enough_keypoints(&frames[t]) && seen(&frames[t])).collect();
    if used.len() < MIN_PLACE_FRAMES {
        return None;
    }
    // `used` is not empty: every median has values.
    let median = |v: Vec<f32>| crate::math::median(v).expect("frames used");
    // Each frame's body axis in the fit, from the ankles' midpoint to the pelvis.
    let axes: Vec<Vec3> = used
        .iter()
        .map(|&t| {
            let j = &fit.joints[t];
            (j[J::PELVIS] - 0.5 * (j[J::L_ANKLE] + j[J::R_ANKLE])).normalize_or_zero()
        })
        .collect();
    let up = Vec3::new(
        median(axes.iter().map(|a| a.x).collect()),
        median(axes.iter().map(|a| a.y).collect()),
        median(axes.iter().map(|a| a.z).collect()),
    )
    .normalize_or_zero();
    if up == Vec3::ZERO {
        return None;
    }
    let cam_up = -Vec3::from_array(cam.rotation[1]);
    if up.dot(cam_up) < MAX_PLACE_LEAN_DEG.to_radians().cos() {
        return None;
    }
    let eye = cam.center();
    let lower = median(
        used.iter()
            .map(|&t| up.dot(fit.joints[t][J::L_ANKLE] - eye).min(up.dot(fit.joints[t][J::R_ANKLE] - eye)))
            .collect(),
    );
    let height_m = ANKLE_HEIGHT_PER_STATURE * shape.stature() - lower;
    if !PLACE_HEIGHT_M.contains(&height_m) {
        return None;
    }
    // The new world's axes in the old: y the estimated up, x the old x made level, z = x × y.
    let old_x = if up.x.abs() < 0.9 { Vec3::X } else { Vec3::Z };
    let x = (old_x - up * up.dot(old_x)).normalize();
    let z = x.cross(up);
    let to_new = Mat3::from_cols(x, up, z).transpose();
    let rows = cam.rotation.map(|r| (to_new * Vec3::from_array(r)).to_array());
    let camera = PinholeCamera { rotation: rows, center: [0.0, height_m, 0.0], ..*cam };
    let (right, forward) = (Vec3::from_array(rows[0]), Vec3::from_array(rows[2]));
    Some(Placement {
        camera,
        height_m,
        tilt_deg: (-forward.y).clamp(-1.0, 1.0).asin().to_degrees(),
        roll_deg: right.y.clamp(-1.0, 1.0).asin().to_degrees(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{forward_kinematics, Pose, POSE_DIM};

    #[test]
    fn a_camera_of_unknown_place_is_placed_where_the_keypoints_were_seen_from() {
        // A person standing and swinging the legs in opposition (the ankles'
        // midpoint under the pelvis), seen by a camera
        // 1.8 m up looking down at them; the keypoints are their joints'
        // pixels. The same intrinsics at the origin, upright, are placed.
        let shape = BodyShape::from_stature(1.75);
        let seen_from = PinholeCamera::look_at(Vec3::new(0.6, 1.8, 3.4), Vec3::new(0.0, 0.9, 0.0), 800.0, 640, 480);
        let frames: Vec<Frame2d> = (0..30)
            .map(|t| {
                let mut pose: Pose = [0.0; POSE_DIM];
                pose[1] = 0.88;
                let s = (t as f32 * 0.3).sin();
                pose[20] = 0.25 * s; // the hips' swing, the legs in opposition
                pose[24] = -0.25 * s;
                let joints = forward_kinematics(&shape, &pose).joints;
                Frame2d {
                    joints: joints.map(|j| seen_from.project(j).unwrap()),
                    confidence: [1.0; crate::body::NUM_JOINTS],
                }
            })
            .collect();
        let unplaced = PinholeCamera::look_at(Vec3::ZERO, Vec3::Z, 800.0, 640, 480);
        let face_feet = vec![FaceFeet::MISSING; frames.len()];
        let p = place_camera(&frames, &face_feet, &shape, &unplaced, &FitOptions::default()).expect("placed");
        let tilt = (seen_from.center().y - 0.9).atan2(Vec3::new(0.6, 0.0, 3.4).length()).to_degrees();
        assert!((p.height_m - 1.8).abs() < 0.15, "height {} m, the camera's 1.8", p.height_m);
        assert!((p.tilt_deg - tilt).abs() < 4.0, "tilt {}°, the camera's {tilt}°", p.tilt_deg);
        assert!(p.roll_deg.abs() < 4.0, "roll {}°, the camera's 0", p.roll_deg);
        // The change of world moves no pixel: the fit's joints, carried into
        // the placed world, project where they did.
        let fit = fit_sequence(&frames, &face_feet, &shape, &[p.camera], &FitOptions::default());
        let err: f32 = fit.joints[0]
            .iter()
            .zip(&frames[0].joints)
            .map(|(j, k)| p.camera.project(*j).unwrap().distance(*k))
            .sum::<f32>()
            / 15.0;
        assert!(err < 3.0, "the fit in the placed camera is {err} px from the keypoints");
        // A sequence with no ankles seen is not placed.
        let mut blind = frames.clone();
        for f in &mut blind {
            f.confidence[J::L_ANKLE] = 0.0;
        }
        assert!(place_camera(&blind, &face_feet, &shape, &unplaced, &FitOptions::default()).is_none());
    }
}
