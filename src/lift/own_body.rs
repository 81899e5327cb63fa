//! The subject's own body from the 2D keypoints of a sequence seen by a
//! calibrated camera whose place in a y-up world is known: in each frame
//! the standing foot from the lower ankle on the ground (its pixel's ray
//! meets the plane a standing ankle's height above y = 0), every joint's
//! depth where its ray passes the vertical through that foot (a camera
//! looking down sees the head much nearer than the feet), each segment at
//! least as long as its longest projection at its depth (the 90th
//! percentile over the frames, against a detector's outliers), left and
//! right pooled, the shoulders' width and drop below the neck point and
//! the hips' width measured the same way, then pooled with the generic
//! body of the stature the legs and trunk imply (the anthropometric prior).

use super::Frame2d;
use crate::body::{joint as J, BodyShape};
use crate::camera::PinholeCamera;
use glam::{Vec2, Vec3};

/// A standing ankle's height above the ground, as a fraction of stature.
pub(crate) const ANKLE_HEIGHT_PER_STATURE: f32 = 0.045;
/// Which percentile of a segment's per-frame bound is taken as its length.
const LENGTH_PERCENTILE: f32 = 0.9;
/// The standard normal's quantile at [`LENGTH_PERCENTILE`]: how many σ of
/// noise a high percentile of noisy lengths sits above the true one.
const LENGTH_PERCENTILE_Z: f32 = 1.281_551_6;
/// The weight of the measured lengths against the anthropometric prior.
const MEASURED_WEIGHT: f32 = 0.7;
/// The frames either side of a frame whose projected lengths are averaged with its own.
const LENGTH_SMOOTH_FRAMES: usize = 3;
/// The frames either side of a frame whose ground points give its standing foot (their median).
const FOOT_WINDOW: usize = 15;
/// Frames needed with both ends of a segment seen.
pub(crate) const MIN_FRAMES: usize = 5;

/// The standing ankle in a frame, in the world: the lower ankle's ray met
/// with the plane `ankle_height` above the ground; `None` when no ankle is
/// seen or its ray does not come down to that plane in front of the camera.
pub fn ground_ankle(f: &Frame2d, cam: &PinholeCamera, ankle_height: f32) -> Option<Vec3> {
    let seen = [J::L_ANKLE, J::R_ANKLE].into_iter().filter(|&j| f.confidence[j] > 0.0);
    let j = seen.max_by(|&a, &b| f.joints[a].y.total_cmp(&f.joints[b].y))?;
    let dir = world_ray(f.joints[j], cam);
    let c = cam.center();
    if dir.y >= -1e-6 {
        return None;
    }
    let t = (ankle_height - c.y) / dir.y; // camera z = t, since the ray's camera z is 1
    (t > 0.1).then(|| c + t * dir)
}

/// Whether the camera's place in the world shows a ground under the
/// person: the lower ankle's ray comes down to the ground plane in front
/// of the camera ([`ground_ankle`], a body of `stature`) in at least five
/// frames. A camera of unknown place (at the origin, the world's y up)
/// sees none.
pub fn ground_in_view(frames: &[Frame2d], cams: &[PinholeCamera], stature: f32) -> bool {
    let ankle = ANKLE_HEIGHT_PER_STATURE * stature;
    let cam_at = |t: usize| cams.get(t.min(cams.len().saturating_sub(1)));
    frames.iter().enumerate().filter(|(t, f)| cam_at(*t).is_some_and(|c| ground_ankle(f, c, ankle).is_some())).count()
        >= MIN_FRAMES
}

/// The person's depth along the camera's axis in a frame: the standing ankle's ([`ground_ankle`]).
pub fn ground_depth(f: &Frame2d, cam: &PinholeCamera, ankle_height: f32) -> Option<f32> {
    ground_ankle(f, cam, ankle_height).map(|a| cam.to_camera(a).z)
}

/// A pixel's ray in the world, scaled so that its camera z is 1.
fn world_ray(p: Vec2, cam: &PinholeCamera) -> Vec3 {
    cam.rotation_matrix().transpose() * Vec3::new((p.x - cam.cx) / cam.fx, (p.y - cam.cy) / cam.fy, 1.0)
}

/// Every joint's depth (camera z) where its ray passes nearest the vertical through `foot`.
fn joint_depths(f: &Frame2d, cam: &PinholeCamera, foot: Vec3) -> [f32; crate::body::NUM_JOINTS] {
    let c = cam.center();
    std::array::from_fn(|j| {
        let d = world_ray(f.joints[j], cam);
        let h = Vec2::new(d.x, d.z);
        let g = Vec2::new(foot.x - c.x, foot.z - c.z);
        // The ray's camera z is its parameter t; a ray nearly vertical keeps the foot's depth.
        if h.length_squared() < 1e-8 {
            return cam.to_camera(foot).z;
        }
        (g.dot(h) / h.length_squared()).max(0.1)
    })
}

/// Each joint's keypoint jitter, pixels: the σ of white noise that would
/// give its second differences between consecutive frames (robustly: the
/// median absolute second difference, both coordinates pooled, / 0.6745 /
/// √6), 0 where a joint is seen in fewer than five runs of three frames.
/// The body's own acceleration adds to it; at video rates it is small
/// beside a detector's jitter.
pub fn keypoint_jitter_px(frames: &[Frame2d]) -> [f32; crate::body::NUM_JOINTS] {
    std::array::from_fn(|j| {
        let mut d: Vec<f32> = frames
            .windows(3)
            .filter(|w| w.iter().all(|f| f.confidence[j] > 0.0))
            .flat_map(|w| {
                let a = w[2].joints[j] - 2.0 * w[1].joints[j] + w[0].joints[j];
                [a.x.abs(), a.y.abs()]
            })
            .collect();
        if d.len() < 2 * MIN_FRAMES {
            return 0.0;
        }
        d.sort_by(f32::total_cmp);
        d[d.len() / 2] / 0.6745 / 6f32.sqrt()
    })
}

/// A segment's length from its per-frame projections (pixels, metres per
/// pixel at its depth; `None` where unseen): each frame's averaged with its
/// seen neighbours within ±[`LENGTH_SMOOTH_FRAMES`] (a length changes
/// slowly, a detector's jitter does not), less what the remaining jitter
/// adds to a high percentile (its quantile × the average's σ, from the
/// keypoints' jitter `sigma_px`), then the [`LENGTH_PERCENTILE`] over the frames.
fn high_length(v: &[Option<(f32, f32)>], sigma_px: f32) -> Option<f32> {
    let smoothed: Vec<f32> = (0..v.len())
        .filter(|&t| v[t].is_some())
        .map(|t| {
            let lo = t.saturating_sub(LENGTH_SMOOTH_FRAMES);
            let hi = (t + LENGTH_SMOOTH_FRAMES + 1).min(v.len());
            let near: Vec<(f32, f32)> = v[lo..hi].iter().flatten().copied().collect();
            let n = near.len() as f32;
            let px = near.iter().map(|(l, _)| l).sum::<f32>() / n;
            let m_per_px = near.iter().map(|(_, m)| m).sum::<f32>() / n;
            (px - LENGTH_PERCENTILE_Z * sigma_px / n.sqrt()).max(0.0) * m_per_px
        })
        .collect();
    percentile(smoothed, LENGTH_PERCENTILE)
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
pub fn own_body(frames: &[Frame2d], cams: &[PinholeCamera], generic: &BodyShape) -> Option<BodyShape> {
    if cams.is_empty() {
        return None;
    }
    let cam_at = |t: usize| &cams[t.min(cams.len() - 1)];
    let ankle = ANKLE_HEIGHT_PER_STATURE * generic.stature();
    // The standing foot of each frame: the median of the ground points over
    // the frames around it (an ankle off the ground — a jump, a kick — meets
    // the ground plane far behind the person; within half a second at 30
    // fps most frames have a foot down).
    let ground: Vec<Option<Vec3>> = frames.iter().enumerate().map(|(t, f)| ground_ankle(f, cam_at(t), ankle)).collect();
    let depths: Vec<Option<[f32; crate::body::NUM_JOINTS]>> = frames
        .iter()
        .enumerate()
        .map(|(t, f)| {
            ground[t]?;
            let lo = t.saturating_sub(FOOT_WINDOW);
            let hi = (t + FOOT_WINDOW + 1).min(frames.len());
            let near: Vec<Vec3> = ground[lo..hi].iter().flatten().copied().collect();
            let med = |k: usize| {
                let mut v: Vec<f32> = near.iter().map(|p| p[k]).collect();
                v.sort_by(f32::total_cmp);
                v[v.len() / 2]
            };
            Some(joint_depths(f, cam_at(t), Vec3::new(med(0), med(1), med(2))))
        })
        .collect();
    if depths.iter().flatten().count() < MIN_FRAMES {
        return None;
    }
    let f_px = 0.5 * (cams[0].fx + cams[0].fy);
    let sigma = keypoint_jitter_px(frames);
    let bound = |a: usize, b: usize| -> Option<f32> {
        let v: Vec<Option<(f32, f32)>> = frames
            .iter()
            .zip(&depths)
            .map(|(f, z)| {
                let z = (*z)?;
                (f.confidence[a] > 0.0 && f.confidence[b] > 0.0)
                    .then(|| (f.joints[a].distance(f.joints[b]), 0.5 * (z[a] + z[b]) / f_px))
            })
            .collect();
        high_length(&v, (sigma[a] * sigma[a] + sigma[b] * sigma[b]).sqrt())
    };
    // Left and right pooled (a body is nearly symmetric): their mean.
    let pair = |l: (usize, usize), r: (usize, usize)| match (bound(l.0, l.1), bound(r.0, r.1)) {
        (Some(a), Some(b)) => Some(0.5 * (a + b)),
        (a, b) => a.or(b),
    };
    let mid = |f: &Frame2d, a: usize, b: usize| 0.5 * (f.joints[a] + f.joints[b]);
    let torso = {
        let v: Vec<Option<(f32, f32)>> = frames
            .iter()
            .zip(&depths)
            .map(|(f, z)| {
                let z = (*z)?;
                let ok = [J::L_HIP, J::R_HIP, J::THORAX].iter().all(|&j| f.confidence[j] > 0.0);
                let zm = 0.25 * (z[J::L_HIP] + z[J::R_HIP]) + 0.5 * z[J::THORAX];
                ok.then(|| (mid(f, J::L_HIP, J::R_HIP).distance(f.joints[J::THORAX]), zm / f_px))
            })
            .collect();
        let s = (0.25 * (sigma[J::L_HIP].powi(2) + sigma[J::R_HIP].powi(2)) + sigma[J::THORAX].powi(2)).sqrt();
        high_length(&v, s)
    };
    let thigh = pair((J::L_HIP, J::L_KNEE), (J::R_HIP, J::R_KNEE))?;
    let shin = pair((J::L_KNEE, J::L_ANKLE), (J::R_KNEE, J::R_ANKLE))?;
    let upper_arm = pair((J::L_SHOULDER, J::L_ELBOW), (J::R_SHOULDER, J::R_ELBOW));
    let lower_arm = pair((J::L_ELBOW, J::L_WRIST), (J::R_ELBOW, J::R_WRIST));
    let head = bound(J::THORAX, J::HEAD);
    let shoulder_width = bound(J::L_SHOULDER, J::R_SHOULDER);
    let hip_width = bound(J::L_HIP, J::R_HIP);
    // The shoulders' drop below the neck point, as a fraction of the trunk
    // (both foreshortened alike): the median over the frames of the neck
    // point's height above the shoulders' midpoint along the trunk.
    let drop = {
        let v: Vec<f32> = frames
            .iter()
            .filter_map(|f| {
                let ok = [J::L_HIP, J::R_HIP, J::THORAX, J::L_SHOULDER, J::R_SHOULDER]
                    .iter()
                    .all(|&j| f.confidence[j] > 0.0);
                let up = f.joints[J::THORAX] - mid(f, J::L_HIP, J::R_HIP);
                (ok && up.length() > 1.0)
                    .then(|| (f.joints[J::THORAX] - mid(f, J::L_SHOULDER, J::R_SHOULDER)).dot(up) / up.length_squared())
            })
            .collect();
        percentile(v, 0.5).map(|d| d.clamp(-0.2, 0.3))
    };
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
    if let Some(w) = shoulder_width {
        // A width is seen foreshortened unless the body faces the camera:
        // the measurement bounds it from below.
        let half = (0.5 * w).max(prior.shoulder_offset[0][0]);
        let dy = -drop.unwrap_or(0.0) * out.torso;
        out.shoulder_offset = [[half, dy, 0.0], [-half, dy, 0.0]];
    }
    if let Some(w) = hip_width {
        let half = (0.5 * w).max(prior.hip_offset[0][0]);
        out.hip_offset = [[half, 0.0, 0.0], [-half, 0.0, 0.0]];
    }
    out.radii = BodyShape::from_stature(out.stature()).radii;
    out.validate().ok().map(|_| out)
}
