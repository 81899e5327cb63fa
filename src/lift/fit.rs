//! Fitting a whole sequence of 2D keypoints in a known camera: every
//! frame's depth-sign alternatives refined onto its keypoints through a
//! heavy-tailed error, the hypotheses carried over from the previous frame
//! beside them, each frame's posterior over them (forward–backward, the
//! motion between frames the link) and its posterior mean pose, then the
//! poses smoothed against their neighbours. The lifting in a camera
//! (`sillywalk lift --calib`), and the tracker's keypoint proposals.

use super::{levenberg_marquardt, start_hypotheses, Frame2d};
use crate::body::{forward_kinematics, BodyShape, Pose, NUM_JOINTS, POSE_DIM};
use crate::camera::PinholeCamera;
use crate::formats::keypoints::{FaceFeet, NUM_FACE_FEET};
use glam::Vec3;
use rayon::prelude::*;

/// The fit's weights. Pixels are those of a camera whose focal length is
/// [`REFERENCE_FOCAL_PX`]; other cameras' are scaled by their focal length,
/// so that a video read at half size is fitted alike.
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// The scale of the reprojection error's Cauchy tail, pixels: an error
    /// well past it (a swapped or wandering keypoint) costs only its logarithm.
    pub robust_px: f32,
    /// The cost of moving between frames, pixels per metre of each joint's motion.
    pub motion_px_per_m: f32,
    /// The smoothing's pull of every joint towards its neighbours' mean, pixels per metre.
    pub smooth_px_per_m: f32,
    /// Rounds of smoothing (each frame refined once a round; 8 chosen on the
    /// real camera 1: its jitter 22 → 17 mm/frame² from 3 rounds, the same accuracy).
    pub smooth_rounds: usize,
    /// Then a Gaussian in time over the poses, σ in frames (0: none; see [`SMOOTH_SECONDS`]).
    pub smooth_sigma_frames: f32,
    /// The weight of the nose, toes and heels against a joint's.
    pub face_feet_weight: f32,
    /// Hypotheses kept per frame.
    pub max_candidates: usize,
    /// Hypotheses of a frame carried to the next as starting points.
    pub carried: usize,
    /// Levenberg–Marquardt iterations per refinement.
    pub iterations: usize,
    /// The learned body parts' configurations the hypotheses are weighed by
    /// (their cost a negative log prior beside the reprojection's; `None`: no pose prior).
    pub pose_parts: Option<std::sync::Arc<crate::prior::PoseParts>>,
}

/// The σ of the Gaussian in time the fit's poses are smoothed with, seconds
/// (× the frame rate: [`FitOptions::smooth_sigma_frames`]). Chosen on the real
/// camera 1 (every second frame): the jitter 17 → 5 mm/frame² (the
/// triangulation's 10) at the same accuracy.
pub const SMOOTH_SECONDS: f32 = 0.03;

impl FitOptions {
    /// The defaults, with the Gaussian smoothing of [`SMOOTH_SECONDS`] at `fps`.
    pub fn at_fps(fps: f32) -> FitOptions {
        FitOptions { smooth_sigma_frames: SMOOTH_SECONDS * fps, ..Default::default() }
    }
}

/// The focal length the pixels of [`FitOptions`] are measured at.
pub const REFERENCE_FOCAL_PX: f32 = 1000.0;

impl FitOptions {
    /// The pixel quantities in the pixels of a camera of focal length `focal_px`.
    fn in_pixels_of(&self, focal_px: f32) -> FitOptions {
        let k = (focal_px / REFERENCE_FOCAL_PX).max(1e-3);
        FitOptions {
            robust_px: self.robust_px * k,
            motion_px_per_m: self.motion_px_per_m * k,
            smooth_px_per_m: self.smooth_px_per_m * k,
            ..self.clone()
        }
    }
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            robust_px: 8.0,
            motion_px_per_m: 10.0,
            smooth_px_per_m: 300.0,
            smooth_rounds: 8,
            smooth_sigma_frames: 0.0,
            face_feet_weight: 0.5,
            max_candidates: 12,
            carried: 4,
            iterations: 15,
            pose_parts: None,
        }
    }
}

/// One frame's hypothesis: a pose, its cost (reprojection, pixels²) and its joints.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub pose: Pose,
    pub cost: f32,
    pub joints: [Vec3; NUM_JOINTS],
}

/// A fitted sequence.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Every frame's posterior mean pose, smoothed (world coordinates of the camera).
    pub poses: Vec<Pose>,
    /// Their joints, metres.
    pub joints: Vec<[Vec3; NUM_JOINTS]>,
    /// Every frame's hypotheses, best first (before smoothing).
    pub candidates: Vec<Vec<Candidate>>,
    /// Their posterior weights (forward–backward), summing to 1 in each frame.
    pub weights: Vec<Vec<f32>>,
}

/// Mean distance between two sets of joints, metres.
fn joint_distance(a: &[Vec3; NUM_JOINTS], b: &[Vec3; NUM_JOINTS]) -> f32 {
    a.iter().zip(b).map(|(p, q)| p.distance(*q)).sum::<f32>() / NUM_JOINTS as f32
}

/// Where a pose puts the nose, the toes and the heels ([`FaceFeet::NAMES`]'s
/// order): the nose in front of the head segment's middle, each toe in
/// front of and below its ankle, each heel behind it, in the frames of the
/// neck and the shins (a foot at right angles to its shin: the body has no
/// ankle joint), in proportion to the segments.
pub fn face_feet_points(sk: &crate::body::Skeleton, shape: &BodyShape) -> [Vec3; NUM_FACE_FEET] {
    use crate::body::joint as J;
    let neck = sk.limb_frames[1];
    let nose = sk.joints[J::THORAX] + neck * Vec3::new(0.0, 0.5 * shape.head, 0.35 * shape.head);
    let foot = |limb: usize, ankle: usize, side: usize, along: f32| {
        sk.joints[ankle] + sk.limb_frames[limb] * (shape.shin[side] * Vec3::new(0.0, -0.15, along))
    };
    [
        nose,
        foot(7, J::L_ANKLE, 0, 0.35),
        foot(7, J::L_ANKLE, 0, -0.12),
        foot(9, J::R_ANKLE, 1, 0.35),
        foot(9, J::R_ANKLE, 1, -0.12),
    ]
}

/// Pushes the reprojection residuals of `points` against `seen` (pixels,
/// confidences scaled by `weight`) through a Cauchy tail: two components
/// per point whose squares sum to `ρ(e) = c²·s²·ln(1 + e²/s²)`.
fn push_robust(
    points: &[Vec3],
    seen: &[glam::Vec2],
    conf: &[f32],
    weight: f32,
    cam: &PinholeCamera,
    s: f64,
    out: &mut Vec<f64>,
) {
    for ((p, k), c) in points.iter().zip(seen).zip(conf) {
        let c = (c.clamp(0.0, 1.0) * weight) as f64;
        if c == 0.0 {
            out.extend([0.0, 0.0]);
            continue;
        }
        let (dx, dy) = match cam.project(*p) {
            Some(uv) => ((uv.x - k.x) as f64, (uv.y - k.y) as f64),
            None => (1e3, 1e3),
        };
        let e2 = dx * dx + dy * dy;
        let f = if e2 > 1e-12 { c * (s * s * (1.0 + e2 / (s * s)).ln() / e2).sqrt() } else { c };
        out.push(f * dx);
        out.push(f * dy);
    }
}

/// One frame as the fit sees it: its keypoints, nose, toes and heels, the
/// body, the camera and the options.
struct FrameFit<'a> {
    frame: &'a Frame2d,
    ff: &'a FaceFeet,
    shape: &'a BodyShape,
    cam: &'a PinholeCamera,
    o: &'a FitOptions,
}

impl FrameFit<'_> {
    /// Residuals of a pose against the frame's keypoints: per joint (and per
    /// nose, toe and heel seen) the reprojection error through a Cauchy tail.
    fn residuals(&self, p: &Pose, out: &mut Vec<f64>) -> [Vec3; NUM_JOINTS] {
        let sk = forward_kinematics(self.shape, p);
        let j = sk.joints;
        let s = self.o.robust_px as f64;
        push_robust(&j, &self.frame.joints, &self.frame.confidence, 1.0, self.cam, s, out);
        let ff = self.ff;
        if ff.confidence.iter().any(|c| *c > 0.0) {
            let points = face_feet_points(&sk, self.shape);
            push_robust(&points, &ff.points, &ff.confidence, self.o.face_feet_weight, self.cam, s, out);
        }
        j
    }

    /// A pose as a hypothesis of this frame: its costs and joints.
    fn candidate(&self, pose: Pose) -> Candidate {
        let mut r = Vec::with_capacity(2 * NUM_JOINTS + POSE_DIM);
        let joints = self.residuals(&pose, &mut r);
        let cost = r.iter().map(|x| x * x).sum::<f64>() as f32;
        Candidate { pose, cost, joints }
    }

    /// Refines `start` on the frame, with an optional pull of every joint towards `target` (pixels per metre).
    fn refine(&self, start: &Pose, target: Option<(&[Vec3; NUM_JOINTS], f32)>) -> Pose {
        levenberg_marquardt(
            start,
            |p| {
                let mut r = Vec::with_capacity(2 * NUM_JOINTS + POSE_DIM + 3 * NUM_JOINTS);
                let j = self.residuals(p, &mut r);
                if let Some((t, w)) = target {
                    for (a, b) in j.iter().zip(t) {
                        let d = (*a - *b) * w;
                        r.extend([d.x as f64, d.y as f64, d.z as f64]);
                    }
                }
                r
            },
            self.o.iterations,
        )
    }
}

/// The fewest keypoints a frame is fitted from (fewer: it carries the previous frame's hypotheses).
pub const MIN_FIT_KEYPOINTS: usize = 6;

/// Whether a frame has keypoints enough to be fitted.
pub fn enough_keypoints(frame: &Frame2d) -> bool {
    frame.confidence.iter().filter(|c| **c > 0.0).count() >= MIN_FIT_KEYPOINTS
}

/// Keeps the cheapest of hypotheses that lie within 2 cm of each other, at most `n`, best first.
fn distinct(mut c: Vec<Candidate>, n: usize) -> Vec<Candidate> {
    c.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let mut out: Vec<Candidate> = Vec::new();
    for h in c {
        if out.len() >= n {
            break;
        }
        if out.iter().all(|o| joint_distance(&o.joints, &h.joints) > 0.02) {
            out.push(h);
        }
    }
    out
}

/// Fits `frames` seen through `cams` (one camera, or one per frame) with
/// the body `shape`. Frames with fewer than 6 keypoints seen take the
/// previous frame's hypotheses as they are.
pub fn fit_sequence(
    frames: &[Frame2d],
    face_feet: &[FaceFeet],
    shape: &BodyShape,
    cams: &[PinholeCamera],
    o: &FitOptions,
) -> Fit {
    let n = frames.len();
    let o = &o.in_pixels_of(cams[0].fx);
    let at = |t: usize| FrameFit {
        frame: &frames[t],
        ff: face_feet.get(t).unwrap_or(&FaceFeet::MISSING),
        shape,
        cam: &cams[t.min(cams.len() - 1)],
        o,
    };
    // Every frame's own hypotheses, independently (in parallel).
    let own: Vec<Vec<Candidate>> = (0..n)
        .into_par_iter()
        .map(|t| {
            if !enough_keypoints(&frames[t]) {
                return Vec::new();
            }
            let f = at(t);
            let hs = start_hypotheses(f.frame, shape, f.cam);
            let c = hs.iter().map(|h| f.candidate(f.refine(h, None))).collect();
            distinct(c, o.max_candidates)
        })
        .collect();
    // The previous frame's best carried forward and refined on this one.
    let mut candidates: Vec<Vec<Candidate>> = Vec::with_capacity(n);
    for t in 0..n {
        let mut c = own[t].clone();
        if t > 0 {
            let prev: Vec<Candidate> = candidates[t - 1].iter().take(o.carried).cloned().collect();
            if !enough_keypoints(&frames[t]) {
                c = prev;
            } else {
                let f = at(t);
                let carried: Vec<Candidate> = prev.par_iter().map(|h| f.candidate(f.refine(&h.pose, None))).collect();
                c.extend(carried);
            }
        }
        candidates.push(distinct(c, o.max_candidates));
    }
    // Frames before the first with hypotheses take its own.
    if let Some(first) = candidates.iter().position(|c| !c.is_empty()) {
        for t in 0..first {
            candidates[t] = candidates[first].clone();
        }
    } else {
        let rest = crate::body::rest_pose(Vec3::ZERO);
        let joints = forward_kinematics(shape, &rest).joints;
        return Fit {
            poses: vec![rest; n],
            joints: vec![joints; n],
            candidates: vec![Vec::new(); n],
            weights: vec![Vec::new(); n],
        };
    }
    let weights = marginals(&candidates, shape, o);
    let mut poses: Vec<Pose> = (0..n).map(|t| mean_pose(&candidates[t], &weights[t])).collect();
    smooth(&mut poses, frames, face_feet, shape, cams, o);
    let joints: Vec<[Vec3; NUM_JOINTS]> = poses.iter().map(|p| forward_kinematics(shape, p).joints).collect();
    Fit { poses, joints, candidates, weights }
}

/// Smooths a sequence of poses against its keypoints (the fit's last step):
/// [`FitOptions::smooth_rounds`] rounds in which every frame is refined
/// onto its keypoints with its joints pulled towards the mean of its
/// neighbours' (Jacobi rounds, in parallel). The tracker's fixed-interval smoother.
pub fn smooth_in_camera(
    poses: &mut [Pose],
    frames: &[Frame2d],
    face_feet: &[FaceFeet],
    shape: &BodyShape,
    cams: &[PinholeCamera],
    o: &FitOptions,
) {
    smooth(poses, frames, face_feet, shape, cams, &o.in_pixels_of(cams[0].fx));
}

/// [`smooth_in_camera`] with the options already in the camera's pixels.
fn smooth(
    poses: &mut [Pose],
    frames: &[Frame2d],
    face_feet: &[FaceFeet],
    shape: &BodyShape,
    cams: &[PinholeCamera],
    o: &FitOptions,
) {
    let n = poses.len().min(frames.len());
    let at = |t: usize| FrameFit {
        frame: &frames[t],
        ff: face_feet.get(t).unwrap_or(&FaceFeet::MISSING),
        shape,
        cam: &cams[t.min(cams.len() - 1)],
        o,
    };
    for _ in 0..o.smooth_rounds {
        if n < 3 {
            break;
        }
        let joints: Vec<[Vec3; NUM_JOINTS]> = poses.iter().map(|p| forward_kinematics(shape, p).joints).collect();
        let next: Vec<Pose> = (0..n)
            .into_par_iter()
            .map(|t| {
                let lo = t.saturating_sub(1);
                let hi = (t + 1).min(n - 1);
                let target: [Vec3; NUM_JOINTS] = std::array::from_fn(|q| 0.5 * (joints[lo][q] + joints[hi][q]));
                at(t).refine(&poses[t], Some((&target, o.smooth_px_per_m)))
            })
            .collect();
        poses[..n].copy_from_slice(&next);
    }
    gaussian_smooth_poses(poses, o.smooth_sigma_frames);
}

/// Each frame's posterior over its hypotheses (forward–backward), the
/// costs read as negative log-likelihoods of errors `robust_px` wide.
fn marginals(c: &[Vec<Candidate>], shape: &BodyShape, o: &FitOptions) -> Vec<Vec<f32>> {
    let n = c.len();
    let nat = 1.0 / (2.0 * o.robust_px * o.robust_px);
    let w2 = o.motion_px_per_m * o.motion_px_per_m;
    let pair = |a: &Candidate, b: &Candidate| -> f32 {
        nat * w2 * a.joints.iter().zip(&b.joints).map(|(p, q)| p.distance_squared(*q)).sum::<f32>()
    };
    let lse = |v: &mut dyn Iterator<Item = f32>| -> f32 {
        let v: Vec<f32> = v.collect();
        let m = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        m + v.iter().map(|x| (x - m).exp()).sum::<f32>().ln()
    };
    let prior = |h: &Candidate| o.pose_parts.as_ref().map(|pp| pp.cost(shape, &h.pose)).unwrap_or(0.0);
    let un: Vec<Vec<f32>> = c.par_iter().map(|f| f.iter().map(|h| -nat * h.cost - prior(h)).collect()).collect();
    let mut fw = vec![un[0].clone()];
    for t in 1..n {
        let f: Vec<f32> = (0..c[t].len())
            .map(|i| un[t][i] + lse(&mut (0..c[t - 1].len()).map(|k| fw[t - 1][k] - pair(&c[t - 1][k], &c[t][i]))))
            .collect();
        fw.push(f);
    }
    let mut bw = vec![Vec::new(); n];
    bw[n - 1] = vec![0.0; c[n - 1].len()];
    for t in (0..n - 1).rev() {
        bw[t] = (0..c[t].len())
            .map(|i| lse(&mut (0..c[t + 1].len()).map(|k| bw[t + 1][k] + un[t + 1][k] - pair(&c[t][i], &c[t + 1][k]))))
            .collect();
    }
    (0..n)
        .map(|t| {
            let l: Vec<f32> = (0..c[t].len()).map(|i| fw[t][i] + bw[t][i]).collect();
            let z = lse(&mut l.iter().copied());
            l.iter().map(|x| (x - z).exp()).collect()
        })
        .collect()
}

/// The weighted mean of hypotheses' poses (the yaw averaged on the circle).
fn mean_pose(c: &[Candidate], w: &[f32]) -> Pose {
    let mut p = [0.0f32; POSE_DIM];
    let yaw = crate::body::Dof::RootYaw as usize;
    let (mut sy, mut cy) = (0.0f32, 0.0f32);
    for (h, wi) in c.iter().zip(w) {
        for k in 0..POSE_DIM {
            p[k] += wi * h.pose[k];
        }
        sy += wi * h.pose[yaw].sin();
        cy += wi * h.pose[yaw].cos();
    }
    p[yaw] = sy.atan2(cy);
    p
}

/// Smooths poses in time with a Gaussian of `sigma_frames` (the root's yaw
/// unwrapped first, then wrapped back; the window cut at 3σ and
/// renormalised at the ends), every entry kept within its limits.
pub fn gaussian_smooth_poses(poses: &mut [Pose], sigma_frames: f32) {
    let n = poses.len();
    if n < 2 || sigma_frames <= 0.0 {
        return;
    }
    let yaw = crate::body::Dof::RootYaw as usize;
    let mut src = poses.to_vec();
    for t in 1..n {
        let d = crate::math::wrap_angle(src[t][yaw] - src[t - 1][yaw]);
        src[t][yaw] = src[t - 1][yaw] + d;
    }
    let half = (3.0 * sigma_frames).ceil() as isize;
    let w: Vec<f32> = (-half..=half).map(|k| (-0.5 * (k as f32 / sigma_frames).powi(2)).exp()).collect();
    for (t, out) in poses.iter_mut().enumerate() {
        let mut acc = [0.0f32; POSE_DIM];
        let mut total = 0.0f32;
        for (i, k) in (-half..=half).enumerate() {
            let s = t as isize + k;
            if s < 0 || s >= n as isize {
                continue;
            }
            for (a, v) in acc.iter_mut().zip(&src[s as usize]) {
                *a += w[i] * v;
            }
            total += w[i];
        }
        for a in acc.iter_mut() {
            *a /= total;
        }
        acc[yaw] = crate::math::wrap_angle(acc[yaw]);
        crate::body::enforce_limits(&mut acc);
        *out = acc;
    }
}
