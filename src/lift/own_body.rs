//! The subject's own body from the 2D keypoints of a sequence seen by a
//! calibrated camera whose place in a y-up world is known: the person's
//! depth in each frame from the lower ankle standing on the ground (its
//! pixel's ray meets the plane a standing ankle's height above y = 0), each
//! segment at least as long as its longest projection at that depth (the
//! 90th percentile over the frames, against a detector's outliers), left
//! and right pooled, then pooled with the generic body of the stature the
//! legs and trunk imply (the anthropometric prior).

use super::Frame2d;
use crate::body::{joint as J, BodyShape};
use crate::camera::PinholeCamera;
use glam::{Vec2, Vec3};

/// A standing ankle's height above the ground, as a fraction of stature.
const ANKLE_HEIGHT_PER_STATURE: f32 = 0.045;
/// Which percentile of a segment's per-frame bound is taken as its length.
const LENGTH_PERCENTILE: f32 = 0.9;
/// The weight of the measured lengths against the anthropometric prior.
const MEASURED_WEIGHT: f32 = 0.7;
/// Frames needed with both ends of a segment seen.
const MIN_FRAMES: usize = 5;

/// The person's depth along the camera's axis in a frame, from the lower
/// ankle on the ground; `None` when no ankle is seen or its ray does not
/// come down to the ground in front of the camera.
pub fn ground_depth(f: &Frame2d, cam: &PinholeCamera, ankle_height: f32) -> Option<f32> {
    let seen = [J::L_ANKLE, J::R_ANKLE].into_iter().filter(|&j| f.confidence[j] > 0.0);
    let j = seen.max_by(|&a, &b| f.joints[a].y.total_cmp(&f.joints[b].y))?;
    let p: Vec2 = f.joints[j];
    let dir_cam = Vec3::new((p.x - cam.cx) / cam.fx, (p.y - cam.cy) / cam.fy, 1.0);
    let r = cam.rotation_matrix();
    let dir = r.transpose() * dir_cam; // into the world
    let c = cam.center();
    if dir.y >= -1e-6 {
        return None;
    }
    let t = (ankle_height - c.y) / dir.y; // camera z = t, since dir_cam.z = 1
    (t > 0.1).then_some(t)
}

fn percentile(mut v: Vec<f32>, q: f32) -> Option<f32> {
    if v.len() < MIN_FRAMES {
        return None;
    }
    v.sort_by(f32::total_cmp);
    Some(v[((v.len() - 1) as f32 * q).round() as usize])
}

/// The body estimated from `frames` in `cam`, or `None` where the ground
/// gives no depth in enough frames. `generic` supplies the proportions the
/// measurements are pooled with and what they cannot see.
pub fn own_body(frames: &[Frame2d], cam: &PinholeCamera, generic: &BodyShape) -> Option<BodyShape> {
    let ankle = ANKLE_HEIGHT_PER_STATURE * generic.stature();
    let depths: Vec<Option<f32>> = frames.iter().map(|f| ground_depth(f, cam, ankle)).collect();
    if depths.iter().flatten().count() < MIN_FRAMES {
        return None;
    }
    let f_px = 0.5 * (cam.fx + cam.fy);
    let bound = |a: usize, b: usize| -> Option<f32> {
        let v: Vec<f32> = frames
            .iter()
            .zip(&depths)
            .filter_map(|(f, z)| {
                let z = (*z)?;
                (f.confidence[a] > 0.0 && f.confidence[b] > 0.0).then(|| f.joints[a].distance(f.joints[b]) * z / f_px)
            })
            .collect();
        percentile(v, LENGTH_PERCENTILE)
    };
    // Left and right pooled (a body is nearly symmetric; one side is often foreshortened).
    let pair = |l: (usize, usize), r: (usize, usize)| match (bound(l.0, l.1), bound(r.0, r.1)) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    let mid = |f: &Frame2d, a: usize, b: usize| 0.5 * (f.joints[a] + f.joints[b]);
    let torso = {
        let v: Vec<f32> = frames
            .iter()
            .zip(&depths)
            .filter_map(|(f, z)| {
                let z = (*z)?;
                let ok = [J::L_HIP, J::R_HIP, J::THORAX].iter().all(|&j| f.confidence[j] > 0.0);
                ok.then(|| mid(f, J::L_HIP, J::R_HIP).distance(f.joints[J::THORAX]) * z / f_px)
            })
            .collect();
        percentile(v, LENGTH_PERCENTILE)
    };
    let thigh = pair((J::L_HIP, J::L_KNEE), (J::R_HIP, J::R_KNEE))?;
    let shin = pair((J::L_KNEE, J::L_ANKLE), (J::R_KNEE, J::R_ANKLE))?;
    let upper_arm = pair((J::L_SHOULDER, J::L_ELBOW), (J::R_SHOULDER, J::R_ELBOW));
    let lower_arm = pair((J::L_ELBOW, J::L_WRIST), (J::R_ELBOW, J::R_WRIST));
    let head = bound(J::THORAX, J::HEAD);
    // The prior: the generic body at the stature the measured legs and trunk imply.
    let mut measured = generic.clone();
    measured.thigh = [thigh; 2];
    measured.shin = [shin; 2];
    if let Some(t) = torso {
        measured.torso = t;
    }
    if let Some(h) = head {
        measured.head = h;
    }
    let prior = BodyShape::from_stature(measured.stature().clamp(1.3, 2.2));
    let pool = |m: Option<f32>, g: f32| m.map_or(g, |m| MEASURED_WEIGHT * m + (1.0 - MEASURED_WEIGHT) * g);
    let mut out = prior.clone();
    out.torso = pool(torso, prior.torso);
    out.head = pool(head, prior.head);
    out.thigh = [pool(Some(thigh), prior.thigh[0]); 2];
    out.shin = [pool(Some(shin), prior.shin[0]); 2];
    out.upper_arm = [pool(upper_arm, prior.upper_arm[0]); 2];
    out.lower_arm = [pool(lower_arm, prior.lower_arm[0]); 2];
    out.radii = BodyShape::from_stature(out.stature()).radii;
    out.validate().ok().map(|_| out)
}
