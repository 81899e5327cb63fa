//! Fitting a whole sequence of 2D keypoints in a known camera: every
//! frame's depth-sign alternatives refined onto its keypoints through a
//! heavy-tailed error, the hypotheses carried over from the previous frame
//! beside them, each frame's posterior over them (forward–backward, the
//! motion between frames the link) and its posterior mean pose, then the
//! poses smoothed against their neighbours. The lifting in a camera
//! (`sillywalk lift --calib`), and the tracker's keypoint proposals.

use super::{levenberg_marquardt, levenberg_marquardt_over, start_hypotheses, Frame2d, LIMB_CHAINS};
pub use crate::body::face_feet_points;
use crate::body::{forward_kinematics, BodyShape, Pose, NUM_JOINTS, POSE_DIM};
use crate::camera::PinholeCamera;
use crate::formats::keypoints::{FaceFeet, NUM_FACE_FEET};
use crate::mocap::retarget::Retargeter;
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
    /// The smoothing's pull of every joint towards its neighbours' mean
    /// along the camera's ray through the joint (its depth, which the
    /// keypoints do not see), pixels per metre.
    pub smooth_px_per_m: f32,
    /// The same pull across the ray, where the keypoints see the motion
    /// (see [`SMOOTH_ACROSS_PX_PER_M`]).
    pub smooth_across_px_per_m: f32,
    /// Rounds of smoothing (each frame refined once a round; 8 chosen on the
    /// real camera 1: its jitter 22 → 17 mm/frame² from 3 rounds, the same accuracy).
    pub smooth_rounds: usize,
    /// Then a Gaussian in time over the poses, σ in frames (0: none; see [`SMOOTH_SECONDS`]).
    pub smooth_sigma_frames: f32,
    /// The weight of the nose, toes and heels against a joint's, on each
    /// residual (see [`FACE_FEET_WEIGHT`]).
    pub face_feet_weight: f32,
    /// Hypotheses kept per frame.
    pub max_candidates: usize,
    /// Hypotheses of a frame carried to the next as starting points.
    pub carried: usize,
    /// Levenberg–Marquardt iterations per refinement.
    pub iterations: usize,
    /// Then each arm and leg chosen on its own among its depth-sign
    /// alternatives (after the whole bodies' choice, the rest of the pose
    /// kept), where there are `pose_parts` to choose by (the alternatives
    /// of a limb reproject alike: without a prior the choice would follow the noise).
    pub limb_by_limb: bool,
    /// The learned body parts' configurations the hypotheses are weighed by
    /// (their cost a negative log prior beside the reprojection's; `None`: no pose prior).
    pub pose_parts: Option<std::sync::Arc<crate::prior::PoseParts>>,
    /// The ground the feet stand on ([`Ground`]).
    pub ground: Ground,
    /// Each frame's joints as a single-frame 3D detector saw them
    /// ([`DepthHints`]), where given: which way each arm's and leg's
    /// segments point in depth.
    pub depth_hints: Option<std::sync::Arc<DepthHints>>,
}

/// A single-frame 3D detector's joints per frame (BlazePose's world
/// landmarks, `sillywalk detect`'s or MediaPipe's own), in its camera's
/// axes (x right, y down, z away from the camera), metres, about any
/// origin; `None` where it found nobody. Monocular depth is ambiguous a limb
/// at a time (its mirror image through the plane facing the camera
/// reprojects alike); such a detector, having learned how people stand
/// and move, is right more often than not about which way each segment
/// points. The fit weighs each limb's depth-sign alternatives by agreement
/// with it: per segment, softplus(−`nats`·x) nats, x the
/// product of the segment's depth over its length in the alternative and
/// in the hint (1: both wholly towards the camera or both away, −1:
/// opposite, 0: either across the view, neutral) — where the detector saw
/// the segment where the keypoints put it (both ends [`DepthHint::agrees`]).
#[derive(Debug, Clone)]
pub struct DepthHints {
    pub frames: Vec<Option<DepthHint>>,
    /// How surely they are taken ([`DEPTH_HINT_NATS`] by default).
    pub nats: f32,
}

/// One frame's depth hint.
#[derive(Debug, Clone, Copy)]
pub struct DepthHint {
    /// The detector's 15 joints in 3D.
    pub joints: [Vec3; NUM_JOINTS],
    /// Which joints it saw in the image where the keypoints the fit
    /// follows put them ([`DepthHints::at`]): a segment's hint counts
    /// only where both its ends do. A detector that has found another
    /// person, or another pose of this one (a limb on the wrong side, a
    /// guess at a figure it was not trained on), says nothing about the
    /// keypoints' limbs' depth.
    pub agrees: [bool; NUM_JOINTS],
}

/// How surely a depth hint is taken by default (`track`/`lift
/// --depth-hint-nats`): the two depth signs of a segment differ by this
/// many nats × |x| (x as in [`DepthHints`]), 1 nat where
/// both the alternative and the hint lie wholly in depth. A single frame's
/// hint is right about 4 times in 5 on the real footage (MediaPipe's world
/// landmarks against the triangulation, segments over 5 cm in depth:
/// 0.85 and 0.79 on the two cameras, 0.84–1.0 where the hint's segment is
/// over 0.4 of its length in depth; `assets/depth-sign-agreement.py`), but
/// its errors last for runs of frames (a limb
/// mislabelled in depth for a second), which the fit's links between frames
/// would add up as if they were independent: so a weak weight. Chosen among
/// 0.5, 1 and 2 on the real footage's two cameras (the only footage with a
/// truth and a person BlazePose finds; `assets/keypoint-figures.sh`), where
/// 1 is the better on both and 2 the better on camera 1 alone.
pub const DEPTH_HINT_NATS: f32 = 1.0;

/// How near the keypoints a detector's joint must be seen for its depth
/// hint to count ([`DepthHint::agrees`]): this fraction of the keypoints'
/// spread in the frame (the limb joints' root-mean-square distance from
/// their centroid, about a third of the body's height). On the real
/// footage the built-in detector's limb joints lie a median 0.05 of it
/// from OpenPose's (cameras 1 and 2; 99% within 0.25 and 0.64), and 98%
/// of its segments count; on the rendered suite, where it guesses at a
/// figure it was not trained on, a median 0.3–1.6 off, a fifth of its
/// segments count, and its depth signs are right 0.65 of the time where
/// they count and 0.54 overall (`assets/depth-sign-agreement.py` with the
/// keypoints).
pub const HINT_AGREEMENT: f32 = 0.3;

/// The 12 joints of the arms and legs, the ones every detector places
/// alike (the pelvis, thorax and head are each format's own construction).
const LIMB_JOINTS: std::ops::Range<usize> = crate::body::joint::L_SHOULDER..NUM_JOINTS;

/// The limb joints both see (`a`'s and `b`'s confidence over 0): their
/// centroids and root-mean-square spreads about them, `a`'s then `b`'s;
/// `None` under 4 joints or with no spread.
fn centroid_spread(a: &Frame2d, b: &Frame2d) -> Option<((glam::Vec2, f32), (glam::Vec2, f32))> {
    let both: Vec<usize> = LIMB_JOINTS.filter(|&j| a.confidence[j] > 0.0 && b.confidence[j] > 0.0).collect();
    if both.len() < 4 {
        return None;
    }
    let n = both.len() as f32;
    let of = |f: &Frame2d| {
        let c = both.iter().map(|&j| f.joints[j]).sum::<glam::Vec2>() / n;
        (c, (both.iter().map(|&j| f.joints[j].distance_squared(c)).sum::<f32>() / n).sqrt())
    };
    let (ca, cb) = (of(a), of(b));
    (ca.1 > 1e-3 && cb.1 > 1e-3).then_some((ca, cb))
}

/// A limb chain's two segments (of [`LIMB_CHAINS`]), each as (parent joint, child joint).
fn chain_segments(chain: usize) -> [(usize, usize); 2] {
    let (mid, end, _) = LIMB_CHAINS[chain];
    [(crate::body::JOINT_PARENT[mid].unwrap_or(0), mid), (mid, end)]
}

impl DepthHints {
    /// The hints of the frames `indices` (video frame indices) from a
    /// detector's joints by frame, taken `nats` surely; `keypoints[k]` the
    /// 2D joints the fit follows in frame `indices[k]`. The detector's
    /// image joints are mapped onto the keypoints' pixels by one scale and
    /// offset for the whole sequence (the medians over its frames: the two
    /// may come from frames of different sizes), and a joint
    /// [`DepthHint::agrees`] where it lies within [`HINT_AGREEMENT`] of the
    /// frame's keypoint spread of the keypoint. A detector's file without
    /// image joints cannot be checked: its hints all count.
    pub fn at(joints: &crate::detect::file::WorldJoints, indices: &[usize], keypoints: &[Frame2d], nats: f32) -> Self {
        // Each frame's detection, keypoints, and their centroids and spreads.
        let pairs: Vec<_> = indices
            .iter()
            .zip(keypoints)
            .map(|(i, k)| joints.get(i).map(|d| (d, k, d.image.as_ref().and_then(|image| centroid_spread(image, k)))))
            .collect();
        let spreads: Vec<_> = pairs.iter().flatten().filter_map(|(_, _, cs)| *cs).collect();
        let scale = crate::math::median(spreads.iter().map(|(d, k)| k.1 / d.1).collect());
        let offset = scale.and_then(|s| {
            let along =
                |axis: usize| crate::math::median(spreads.iter().map(|(d, k)| k.0[axis] - s * d.0[axis]).collect());
            Some(glam::Vec2::new(along(0)?, along(1)?))
        });
        let frames = pairs
            .into_iter()
            .map(|p| {
                let (d, k, cs) = p?;
                let agrees = match (&d.image, scale.zip(offset).zip(cs)) {
                    (None, _) => [true; NUM_JOINTS],
                    (Some(image), Some(((s, o), (_, (_, spread))))) => std::array::from_fn(|j| {
                        image.confidence[j] > 0.0
                            && k.confidence[j] > 0.0
                            && (s * image.joints[j] + o).distance(k.joints[j]) <= HINT_AGREEMENT * spread
                    }),
                    (Some(_), None) => [false; NUM_JOINTS],
                };
                Some(DepthHint { joints: d.world, agrees })
            })
            .collect();
        DepthHints { frames, nats }
    }

    /// The fraction of the hints' limb segments that count (both ends
    /// [`DepthHint::agrees`]); `None` without hints.
    pub fn agreeing(&self) -> Option<f32> {
        let (mut n, mut counted) = (0usize, 0usize);
        for h in self.frames.iter().flatten() {
            for (a, b) in (0..LIMB_CHAINS.len()).flat_map(chain_segments) {
                n += 1;
                counted += (h.agrees[a] && h.agrees[b]) as usize;
            }
        }
        (n > 0).then(|| counted as f32 / n as f32)
    }

    /// The nats a limb chain's alternative (`joints`, world, seen by `cam`)
    /// costs against frame `t`'s hint (0 without one); `chain` 0–3: the
    /// left arm, the right arm, the left leg, the right leg (upper and lower
    /// segment each).
    pub fn chain_nats(&self, t: usize, chain: usize, joints: &[Vec3; NUM_JOINTS], cam: &PinholeCamera) -> f32 {
        let Some(Some(h)) = self.frames.get(t) else { return 0.0 };
        let mut nats = 0.0;
        for (a, b) in chain_segments(chain) {
            let hint = &h.joints;
            let (lc, lh) = (joints[a].distance(joints[b]), hint[a].distance(hint[b]));
            if lc < 1e-6 || lh < 1e-6 || !(h.agrees[a] && h.agrees[b]) {
                continue;
            }
            let dc = cam.to_camera(joints[b]).z - cam.to_camera(joints[a]).z;
            let x = (dc / lc) * ((hint[b].z - hint[a].z) / lh);
            let z = -self.nats * x;
            nats += z.max(0.0) + (-z.abs()).exp().ln_1p(); // softplus(z)
        }
        nats
    }
}

/// The ground in a fit: a flat floor in a y-up world, where the camera's
/// place in the world is known. No ankle goes below it, and the lower
/// ankle stands on it unless the person is in the air ([`contact_nats`]).
/// A wrong depth sign of a leg puts its ankle elsewhere on the ankle's
/// ray, higher or lower, wherever the camera looks down or up at the feet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ground {
    /// No ground (the camera's place in the world unknown).
    None,
    /// A standing ankle's height, world y, metres.
    At(f32),
    /// Estimated from the sequence: fitted once without the ground, the
    /// standing ankles' height taken as the median of every frame's lower
    /// ankle ([`standing_ankle_height`]), then fitted on it. Without
    /// [`MIN_GROUND_FRAMES`] frames fitted from their keypoints, no ground.
    Estimated,
}

impl Ground {
    /// [`Ground::Estimated`] where `wanted` and the cameras show a ground
    /// under the person ([`super::ground_in_view`], a body of `stature`), else [`Ground::None`].
    pub fn where_seen(wanted: bool, frames: &[Frame2d], cams: &[PinholeCamera], stature: f32) -> Ground {
        if wanted && super::ground_in_view(frames, cams, stature) {
            Ground::Estimated
        } else {
            Ground::None
        }
    }

    /// A fit's ground as a summary line says it: metres, or `none`.
    pub fn describe(ground: Option<f32>) -> String {
        ground.map_or("none".to_string(), |g| format!("{g:.3}"))
    }
}

/// The fewest frames fitted from their keypoints that [`Ground::Estimated`] estimates the ground from.
pub const MIN_GROUND_FRAMES: usize = 5;

/// How far a standing ankle's height spreads about the ground's, metres:
/// the contact's σ (a heel rising, the ground not quite flat).
pub const CONTACT_SIGMA_M: f32 = 0.03;
/// The prior probability that neither foot is on the ground (a jump, a run's flight).
pub const AIRBORNE_PROBABILITY: f32 = 0.05;
/// How high an airborne lower ankle may be, metres (uniform up to it).
pub const AIRBORNE_RANGE_M: f32 = 1.0;
/// The cost of an ankle below the ground, pixels per metre.
pub const BELOW_GROUND_PX_PER_M: f32 = 1000.0;

/// The negative log-likelihood (nats, 0 on the ground) of the lower ankle
/// `h` metres above the ground: a mixture of standing (a Gaussian of
/// [`CONTACT_SIGMA_M`]) and airborne (uniform over [`AIRBORNE_RANGE_M`],
/// probability [`AIRBORNE_PROBABILITY`]), so that a jump costs a few nats
/// at most, not its height's square.
pub fn contact_nats(h: f32) -> f32 {
    let h = h.max(0.0) as f64;
    let (c, pa) = (CONTACT_SIGMA_M as f64, AIRBORNE_PROBABILITY as f64);
    let stand = (1.0 - pa) / ((2.0 * std::f64::consts::PI).sqrt() * c);
    let air = pa / AIRBORNE_RANGE_M as f64;
    let p = stand * (-0.5 * (h / c).powi(2)).exp() + air;
    (-(p / (stand + air)).ln()).max(0.0) as f32
}

/// The standing ankles' height of fitted joints: the median over the frames of the lower ankle's world y.
pub fn standing_ankle_height(joints: &[[Vec3; NUM_JOINTS]]) -> Option<f32> {
    use crate::body::joint as J;
    let mut low: Vec<f32> = joints.iter().map(|j| j[J::L_ANKLE].y.min(j[J::R_ANKLE].y)).collect();
    if low.is_empty() {
        return None;
    }
    low.sort_by(f32::total_cmp);
    Some(low[low.len() / 2])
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

/// The smoothing's pull across the camera's rays, pixels per metre (at
/// [`REFERENCE_FOCAL_PX`]): half the pull along them (300). Across a ray a
/// joint's motion is seen by its keypoints, and a pull as strong as the
/// depth's cut the peaks off fast motion (a dancer's arm raised overhead
/// held 40 px below its keypoints, which were within 5 px of the truth).
/// Chosen on a tuning set of 15 rendered sequences of the walker, turn,
/// run and CMU clips (not the suite's; `assets/tuning-set.sh`) among 300,
/// 150, 90 and 30 (and 150 and 75 with the pull along the rays at 600 and
/// 1200): lifting 52.0 → 50.8 mm root-aligned on average, the worst 92.7 → 90.8.
pub const SMOOTH_ACROSS_PX_PER_M: f32 = 150.0;

/// The weight of the nose, big toes and heels against a joint's, on each
/// residual: the same as a joint's. Chosen on the tuning set
/// (`assets/face-feet-weight.sh`, three seeds of its keypoints' noise)
/// among 0.5 (the weight before, chosen on the real camera 1 during
/// development), 0.75, 1 and 1.5. Its rendered keypoints put the toes and
/// heels where [`face_feet_points`] does, which flatters a high weight; a
/// real foot bends at the ankle, which the body has not, and on the real
/// camera 1 OpenPose's toes lie several times farther from the fitted
/// ones than its joints do (README, "Lifting 2D joints to 3D").
pub const FACE_FEET_WEIGHT: f32 = 1.0;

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
            smooth_across_px_per_m: self.smooth_across_px_per_m * k,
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
            smooth_across_px_per_m: SMOOTH_ACROSS_PX_PER_M,
            smooth_rounds: 8,
            smooth_sigma_frames: 0.0,
            face_feet_weight: FACE_FEET_WEIGHT,
            max_candidates: 12,
            carried: 4,
            iterations: 15,
            limb_by_limb: true,
            pose_parts: None,
            ground: Ground::None,
            depth_hints: None,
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
    /// The standing ankles' height the fit stood the feet on ([`Ground`]), if any.
    pub ground: Option<f32>,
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

impl<'a> FrameFit<'a> {
    /// Frame `t` of a sequence (its nose, toes and heels where given; the
    /// last camera for frames past the cameras given).
    fn at(
        t: usize,
        frames: &'a [Frame2d],
        face_feet: &'a [FaceFeet],
        shape: &'a BodyShape,
        cams: &'a [PinholeCamera],
        o: &'a FitOptions,
    ) -> FrameFit<'a> {
        FrameFit {
            frame: &frames[t],
            ff: face_feet.get(t).unwrap_or(&FaceFeet::MISSING),
            shape,
            cam: &cams[t.min(cams.len() - 1)],
            o,
        }
    }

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
        if let Ground::At(g) = self.o.ground {
            // In the reprojection's units: a cost × 1 / (2·robust_px²) is in nats.
            use crate::body::joint as J;
            let h = [j[J::L_ANKLE].y - g, j[J::R_ANKLE].y - g];
            let below = BELOW_GROUND_PX_PER_M * self.cam.fx / REFERENCE_FOCAL_PX;
            out.extend(h.map(|v| (below * v.min(0.0)) as f64));
            let nats = contact_nats(h[0].min(h[1])) as f64;
            out.push((2.0 * nats).sqrt() * self.o.robust_px as f64);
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

    /// Refines `start` on the frame, with an optional pull of every joint
    /// towards `target` (pixels per metre along the camera's ray through
    /// the joint, then across it).
    fn refine(&self, start: &Pose, target: Option<(&[Vec3; NUM_JOINTS], f32, f32)>) -> Pose {
        let eye = self.cam.center();
        levenberg_marquardt(
            start,
            |p| {
                let mut r = Vec::with_capacity(2 * NUM_JOINTS + POSE_DIM + 3 * NUM_JOINTS);
                let j = self.residuals(p, &mut r);
                if let Some((t, along, across)) = target {
                    for (a, b) in j.iter().zip(t) {
                        let d = pull(*a, *b, eye, along, across);
                        r.extend([d.x as f64, d.y as f64, d.z as f64]);
                    }
                }
                r
            },
            self.o.iterations,
        )
    }
}

/// The smoothing's residual of a joint at `joint` pulled towards `target`
/// as seen from `eye`: the offset's part along the ray from the eye through
/// the joint × `along`, its part across the ray × `across`.
fn pull(joint: Vec3, target: Vec3, eye: Vec3, along: f32, across: f32) -> Vec3 {
    let ray = (joint - eye).normalize_or_zero();
    let d = joint - target;
    let depth = ray * d.dot(ray);
    depth * along + (d - depth) * across
}

/// The fewest keypoints a frame is fitted from (fewer: it carries the previous frame's hypotheses).
pub const MIN_FIT_KEYPOINTS: usize = 6;

/// Whether a frame has keypoints enough to be fitted.
pub fn enough_keypoints(frame: &Frame2d) -> bool {
    frame.confidence.iter().filter(|c| **c > 0.0).count() >= MIN_FIT_KEYPOINTS
}

/// Keeps the cheapest of hypotheses that lie within 2 cm of each other, at most `n`, best first.
fn distinct(c: Vec<Candidate>, n: usize) -> Vec<Candidate> {
    distinct_by(c, n, |h| h.joints)
}

/// [`distinct`], the hypotheses compared by the mean distance of the joints `key` picks.
fn distinct_by<const K: usize>(
    mut c: Vec<Candidate>,
    n: usize,
    key: impl Fn(&Candidate) -> [Vec3; K],
) -> Vec<Candidate> {
    c.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let mut out: Vec<Candidate> = Vec::new();
    for h in c {
        if out.len() >= n {
            break;
        }
        let kh = key(&h);
        let apart = |o: &Candidate| key(o).iter().zip(&kh).map(|(a, b)| a.distance(*b)).sum::<f32>() / K as f32 > 0.02;
        if out.iter().all(apart) {
            out.push(h);
        }
    }
    out
}

/// Fits `frames` seen through `cams` (one camera, or one per frame) with
/// the body `shape`. Frames with fewer than 6 keypoints seen take the
/// previous frame's hypotheses as they are. With [`Ground::Estimated`],
/// fitted twice: without the ground, then on the ground the first fit's
/// feet stand on ([`Fit::ground`] says which was used).
pub fn fit_sequence(
    frames: &[Frame2d],
    face_feet: &[FaceFeet],
    shape: &BodyShape,
    cams: &[PinholeCamera],
    o: &FitOptions,
) -> Fit {
    if o.ground == Ground::Estimated {
        let first = fit_sequence(frames, face_feet, shape, cams, &FitOptions { ground: Ground::None, ..o.clone() });
        let fitted: Vec<[Vec3; NUM_JOINTS]> =
            first.joints.iter().zip(frames).filter(|(_, f)| enough_keypoints(f)).map(|(j, _)| *j).collect();
        return match standing_ankle_height(&fitted) {
            Some(g) if fitted.len() >= MIN_GROUND_FRAMES => {
                fit_sequence(frames, face_feet, shape, cams, &FitOptions { ground: Ground::At(g), ..o.clone() })
            }
            _ => first,
        };
    }
    let ground = match o.ground {
        Ground::At(g) => Some(g),
        _ => None,
    };
    let n = frames.len();
    let o = &o.in_pixels_of(cams[0].fx);
    let at = |t: usize| FrameFit::at(t, frames, face_feet, shape, cams, o);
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
            ground,
        };
    }
    let weights = marginals(&candidates, shape, o);
    let mut poses: Vec<Pose> = (0..n).map(|t| mean_pose(&candidates[t], &weights[t])).collect();
    let others: Vec<Vec<Pose>> = candidates.iter().map(|c| c.iter().map(|h| h.pose).collect()).collect();
    resolve_limbs(&mut poses, &others, o, &at);
    smooth(&mut poses, frames, face_feet, shape, cams, o);
    let joints: Vec<[Vec3; NUM_JOINTS]> = poses.iter().map(|p| forward_kinematics(shape, p).joints).collect();
    Fit { poses, joints, candidates, weights, ground }
}

/// Smooths a sequence of poses against its keypoints (the fit's last
/// steps): where [`FitOptions::limb_by_limb`], each limb chosen on its own
/// among its alternatives and those of `others` (per frame: other poses of
/// the frame, e.g. the fit's hypotheses), then
/// [`FitOptions::smooth_rounds`] rounds in which every frame is refined
/// onto its keypoints with its joints pulled towards the mean of its
/// neighbours' (Jacobi rounds, in parallel). The tracker's fixed-interval smoother.
pub fn smooth_in_camera(
    poses: &mut [Pose],
    others: &[Vec<Pose>],
    frames: &[Frame2d],
    face_feet: &[FaceFeet],
    shape: &BodyShape,
    cams: &[PinholeCamera],
    o: &FitOptions,
) {
    let o = &o.in_pixels_of(cams[0].fx);
    let n = poses.len().min(frames.len());
    let at = |t: usize| FrameFit::at(t, frames, face_feet, shape, cams, o);
    resolve_limbs(&mut poses[..n], others, o, &at);
    smooth(poses, frames, face_feet, shape, cams, o);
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
    bridge_gaps(&mut poses[..n], &frames[..n]);
    let at = |t: usize| FrameFit::at(t, frames, face_feet, shape, cams, o);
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
                at(t).refine(&poses[t], Some((&target, o.smooth_px_per_m, o.smooth_across_px_per_m)))
            })
            .collect();
        poses[..n].copy_from_slice(&next);
    }
    gaussian_smooth_poses(poses, o.smooth_sigma_frames);
}

/// Each run of frames with too few keypoints to fit, with frames that
/// have them on both sides, bridged by the poses interpolated between
/// those two (the root's yaw the short way round): there the smoothing's
/// rounds have no data to pull towards and reach only a few frames in.
fn bridge_gaps(poses: &mut [Pose], frames: &[Frame2d]) {
    let yaw = crate::body::Dof::RootYaw as usize;
    let seen: Vec<usize> = (0..poses.len()).filter(|&t| enough_keypoints(&frames[t])).collect();
    for w in seen.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b - a < 2 {
            continue;
        }
        let (pa, pb) = (poses[a], poses[b]);
        for t in a + 1..b {
            let s = (t - a) as f32 / (b - a) as f32;
            let mut q: Pose = std::array::from_fn(|k| pa[k] + s * (pb[k] - pa[k]));
            q[yaw] = crate::math::wrap_angle(pa[yaw] + s * crate::math::wrap_angle(pb[yaw] - pa[yaw]));
            crate::body::enforce_limits(&mut q);
            poses[t] = q;
        }
    }
}

/// Each frame's posterior over its hypotheses (forward–backward), the
/// costs read as negative log-likelihoods of errors `robust_px` wide.
fn marginals(c: &[Vec<Candidate>], shape: &BodyShape, o: &FitOptions) -> Vec<Vec<f32>> {
    let nat = 1.0 / (2.0 * o.robust_px * o.robust_px);
    let w2 = o.motion_px_per_m * o.motion_px_per_m;
    let prior = |h: &Candidate| o.pose_parts.as_ref().map(|pp| pp.cost(shape, &h.pose)).unwrap_or(0.0);
    let un: Vec<Vec<f32>> = c.par_iter().map(|f| f.iter().map(|h| -nat * h.cost - prior(h)).collect()).collect();
    forward_backward(&un, |t, k, i| {
        nat * w2 * c[t][k].joints.iter().zip(&c[t + 1][i].joints).map(|(p, q)| p.distance_squared(*q)).sum::<f32>()
    })
}

/// Each frame's posterior over its states, from their log-likelihoods
/// `un[t][i]` and the cost `pair(t, k, i)` of state `k` at `t` followed by `i` at `t + 1`.
fn forward_backward(un: &[Vec<f32>], pair: impl Fn(usize, usize, usize) -> f32) -> Vec<Vec<f32>> {
    let n = un.len();
    let lse = |v: &mut dyn Iterator<Item = f32>| -> f32 {
        let v: Vec<f32> = v.collect();
        let m = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        m + v.iter().map(|x| (x - m).exp()).sum::<f32>().ln()
    };
    let mut fw = vec![un[0].clone()];
    for t in 1..n {
        let f: Vec<f32> = (0..un[t].len())
            .map(|i| un[t][i] + lse(&mut (0..un[t - 1].len()).map(|k| fw[t - 1][k] - pair(t - 1, k, i))))
            .collect();
        fw.push(f);
    }
    let mut bw = vec![Vec::new(); n];
    bw[n - 1] = vec![0.0; un[n - 1].len()];
    for t in (0..n - 1).rev() {
        bw[t] = (0..un[t].len())
            .map(|i| lse(&mut (0..un[t + 1].len()).map(|k| bw[t + 1][k] + un[t + 1][k] - pair(t, i, k))))
            .collect();
    }
    (0..n)
        .map(|t| {
            let l: Vec<f32> = (0..un[t].len()).map(|i| fw[t][i] + bw[t][i]).collect();
            let z = lse(&mut l.iter().copied());
            l.iter().map(|x| (x - z).exp()).collect()
        })
        .collect()
}

/// Where a ray from `origin` along the unit `dir` meets the sphere of
/// radius `r` about `centre`: its two points (twice the ray's nearest to
/// the centre where it passes outside).
fn ray_sphere(origin: Vec3, dir: Vec3, centre: Vec3, r: f32) -> [Vec3; 2] {
    let oc = centre - origin;
    let b = dir.dot(oc);
    let disc = (b * b - (oc.length_squared() - r * r)).max(0.0).sqrt();
    [origin + dir * (b - disc).max(0.0), origin + dir * (b + disc)]
}

/// A limb chain's four depth-sign alternatives (`chain` of
/// [`LIMB_CHAINS`]): its middle joint where the ray from `eye` along
/// `rays[0]` meets the sphere of its upper segment about its base joint,
/// its end joint where `rays[1]` meets the lower segment's sphere about
/// that — the segments' lengths and the other joints those of `joints`, the
/// joints of `pose` — each as (middle, end, `pose` with the chain's angles
/// solved to them, the rest kept).
pub(crate) fn depth_sign_alternatives(
    pose: &Pose,
    joints: &[Vec3; NUM_JOINTS],
    chain: usize,
    eye: Vec3,
    rays: [Vec3; 2],
) -> Vec<(Vec3, Vec3, Pose)> {
    let (mid, end, dofs) = LIMB_CHAINS[chain];
    let [(base, _), _] = chain_segments(chain);
    let upper = joints[base].distance(joints[mid]);
    let lower = joints[mid].distance(joints[end]);
    let mut out = Vec::with_capacity(4);
    for m in ray_sphere(eye, rays[0], joints[base], upper) {
        for e in ray_sphere(eye, rays[1], m, lower) {
            let mut world = *joints;
            world[mid] = m;
            world[end] = e;
            let solved = Retargeter::default().solve(&world);
            let mut p = *pose;
            for d in dofs {
                p[d] = solved[d];
            }
            out.push((m, e, p));
        }
    }
    out
}

/// Each limb chosen on its own. The fit's hypotheses are whole bodies, and
/// a dozen cannot hold every arm's and leg's two depth signs beside every
/// other limb's: measured on rendered clips, the best hypothesis of each
/// limb is half as far from the truth as the chosen whole body's. So for
/// each limb chain (arms, legs) and frame, the rest of the frame's pose
/// kept: the chain as `poses[t]` has it, as each of `others[t]` has it,
/// and its four depth-sign alternatives (the middle joint where its
/// keypoint's ray meets the sphere of the upper segment about the base
/// joint, the end joint where its ray meets the lower segment's about the
/// middle one), each refined on the keypoints over the chain's angles and
/// costed by its reprojection and its part's learned configurations; then
/// the chain's most probable alternative per frame (forward–backward over
/// the sequence, the motion of its two joints the link). Nothing unless
/// [`FitOptions::limb_by_limb`] and there are `pose_parts` to choose by.
fn resolve_limbs<'a>(
    poses: &mut [Pose],
    others: &[Vec<Pose>],
    o: &FitOptions,
    at: &(dyn Fn(usize) -> FrameFit<'a> + Sync),
) {
    let n = poses.len();
    if !o.limb_by_limb || o.pose_parts.is_none() || n == 0 {
        return;
    }
    let nat = 1.0 / (2.0 * o.robust_px * o.robust_px);
    let w2 = o.motion_px_per_m * o.motion_px_per_m;
    for (c, (mid, end, dofs)) in LIMB_CHAINS.iter().enumerate() {
        let (mid, end) = (*mid, *end);
        let part = c + 1; // LIMB_CHAINS and the parts after the torso: left arm, right arm, left leg, right leg.
        let alternatives: Vec<Vec<Candidate>> = (0..n)
            .into_par_iter()
            .map(|t| {
                let f = at(t);
                let with = |from: &Pose| {
                    let mut p = poses[t];
                    for d in dofs {
                        p[*d] = from[*d];
                    }
                    p
                };
                let mut starts: Vec<Pose> =
                    std::iter::once(&poses[t]).chain(others.get(t).into_iter().flatten()).map(&with).collect();
                let k = f.frame;
                if enough_keypoints(k) && k.confidence[mid] > 0.0 && k.confidence[end] > 0.0 {
                    let sk = forward_kinematics(f.shape, &poses[t]);
                    let to_world = f.cam.rotation_matrix().transpose();
                    let ray = |q: usize| {
                        let uv = k.joints[q];
                        (to_world * Vec3::new((uv.x - f.cam.cx) / f.cam.fx, (uv.y - f.cam.cy) / f.cam.fy, 1.0))
                            .normalize()
                    };
                    let alts = depth_sign_alternatives(&poses[t], &sk.joints, c, f.cam.center(), [ray(mid), ray(end)]);
                    starts.extend(alts.into_iter().map(|(_, _, p)| p));
                }
                let stature = f.shape.stature();
                let hs: Vec<Candidate> = starts
                    .iter()
                    .map(|s| {
                        let residuals = |p: &Pose| {
                            let mut r = Vec::with_capacity(2 * (NUM_JOINTS + NUM_FACE_FEET));
                            f.residuals(p, &mut r);
                            r
                        };
                        let mut h = f.candidate(levenberg_marquardt_over(s, dofs, residuals, f.o.iterations));
                        if let Some(pp) = &f.o.pose_parts {
                            // In the reprojection's units: cost × nat is the negative log-likelihood.
                            let sk = forward_kinematics(f.shape, &h.pose);
                            h.cost += pp.part_cost(&sk, stature, part) / nat;
                        }
                        if let Some(hints) = &f.o.depth_hints {
                            h.cost += hints.chain_nats(t, c, &h.joints, f.cam) / nat;
                        }
                        h
                    })
                    .collect();
                distinct_by(hs, f.o.max_candidates, |h| [h.joints[mid], h.joints[end]])
            })
            .collect();
        let un: Vec<Vec<f32>> = alternatives.iter().map(|f| f.iter().map(|h| -nat * h.cost).collect()).collect();
        let weights = forward_backward(&un, |t, k, i| {
            let (a, b) = (&alternatives[t][k].joints, &alternatives[t + 1][i].joints);
            nat * w2 * (a[mid].distance_squared(b[mid]) + a[end].distance_squared(b[end]))
        });
        for (t, (hs, w)) in alternatives.iter().zip(&weights).enumerate() {
            let best = w.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i);
            if let Some(i) = best {
                for d in dofs {
                    poses[t][*d] = hs[i].pose[*d];
                }
            }
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_of_frames_without_keypoints_is_bridged_from_the_frames_on_both_sides() {
        use crate::body::{Dof, POSE_DIM};
        let (x, yaw) = (Dof::RootTx as usize, Dof::RootYaw as usize);
        let seen = Frame2d { joints: [glam::Vec2::ZERO; NUM_JOINTS], confidence: [1.0; NUM_JOINTS] };
        let none = Frame2d { confidence: [0.0; NUM_JOINTS], ..seen.clone() };
        // Keypoints on frames 0–2 and 6–7, none on 3–5 and 8–9 (no frame after).
        let frames: Vec<Frame2d> =
            (0..10).map(|t| if t <= 2 || t == 6 || t == 7 { seen.clone() } else { none.clone() }).collect();
        let mut poses: Vec<Pose> = (0..10)
            .map(|t| {
                let mut p = crate::body::rest_pose(Vec3::new(10.0 + t as f32, 1.0, 0.0));
                p[yaw] = 0.1 * t as f32;
                p
            })
            .collect();
        (poses[2][x], poses[6][x]) = (1.0, 3.0);
        // The yaw across ±π: the short way round, through π, not through 0.
        (poses[2][yaw], poses[6][yaw]) = (3.0, -3.0);
        let before = poses.clone();
        bridge_gaps(&mut poses, &frames);
        for t in [0, 1, 2, 6, 7, 8, 9] {
            assert_eq!(poses[t], before[t], "frame {t} is not in a bounded run");
        }
        for (t, want) in [(3, 1.5), (4, 2.0), (5, 2.5)] {
            assert!((poses[t][x] - want).abs() < 1e-6, "frame {t}: {}", poses[t][x]);
            assert!(poses[t][yaw].abs() > 3.0, "frame {t}'s yaw {} went the long way", poses[t][yaw]);
        }
        assert!((poses[4][yaw].abs() - std::f32::consts::PI).abs() < 1e-5);
        assert_eq!(poses[4].len(), POSE_DIM);
    }

    #[test]
    fn standing_costs_nothing_a_jump_a_few_nats_at_most() {
        // On the ground (or a heel's rise under σ) next to nothing; 10 cm up
        // (a leg's wrong depth sign, seen from 1.3 m up) several nats; the
        // height of a jump no more than the airborne mixture's bound.
        let bound = ((1.0 - AIRBORNE_PROBABILITY) / ((2.0 * std::f32::consts::PI).sqrt() * CONTACT_SIGMA_M)
            * AIRBORNE_RANGE_M
            / AIRBORNE_PROBABILITY
            + 1.0)
            .ln();
        assert!(contact_nats(0.0).abs() < 1e-6 && contact_nats(-0.2).abs() < 1e-6);
        assert!(contact_nats(0.5 * CONTACT_SIGMA_M) < 0.2);
        let (a, b, c) = (contact_nats(0.05), contact_nats(0.1), contact_nats(0.6));
        assert!(a < b && b <= c + 1e-6 && b > 3.0, "{a} {b} {c}");
        assert!(c <= bound + 1e-4 && c > bound - 0.05, "{c} against {bound}");
    }

    #[test]
    fn the_smoothings_pull_weighs_depth_along_the_ray_and_motion_across_it_apart() {
        let eye = Vec3::new(1.0, 1.5, -4.0);
        let joint = Vec3::new(0.2, 1.0, 0.5);
        let ray = (joint - eye).normalize();
        let across = ray.cross(Vec3::Y).normalize();
        // An offset wholly in depth is weighed by the pull along the ray, one across it by the other.
        let r = pull(joint, joint - 0.1 * ray, eye, 300.0, 150.0);
        assert!((r - 30.0 * ray).length() < 1e-3, "{r}");
        let r = pull(joint, joint - 0.1 * across, eye, 300.0, 150.0);
        assert!((r - 15.0 * across).length() < 1e-3, "{r}");
        // Both at once: each part by its own weight, the parts at right angles.
        let r = pull(joint, joint - 0.1 * ray - 0.2 * across, eye, 300.0, 150.0);
        assert!((r.dot(ray) - 30.0).abs() < 1e-3 && (r.dot(across) - 30.0).abs() < 1e-3, "{r}");
        // Equal weights: the plain pull of the offset.
        let d = Vec3::new(0.03, -0.02, 0.05);
        assert!((pull(joint, joint - d, eye, 300.0, 300.0) - 300.0 * d).length() < 1e-3);
    }

    #[test]
    fn the_standing_ankles_are_the_lower_ankles_median() {
        use crate::body::joint as J;
        let frame = |l: f32, r: f32| {
            let mut j = [Vec3::ZERO; NUM_JOINTS];
            j[J::L_ANKLE].y = l;
            j[J::R_ANKLE].y = r;
            j
        };
        // A walk's lower ankle near 0.08; one frame in the air does not move it.
        let joints = [frame(0.08, 0.3), frame(0.25, 0.09), frame(0.07, 0.2), frame(0.6, 0.7), frame(0.08, 0.1)];
        assert_eq!(standing_ankle_height(&joints), Some(0.08));
        assert_eq!(standing_ankle_height(&[]), None);
    }

    #[test]
    fn a_ray_meets_a_sphere_at_its_two_depths_or_passes_at_its_nearest() {
        let eye = Vec3::ZERO;
        let dir = Vec3::Z;
        // Through a sphere of radius 0.5 about (0.3, 0, 4): depths 4 ∓ 0.4.
        let [near, far] = ray_sphere(eye, dir, Vec3::new(0.3, 0.0, 4.0), 0.5);
        assert!(near.distance(Vec3::new(0.0, 0.0, 3.6)) < 1e-5 && far.distance(Vec3::new(0.0, 0.0, 4.4)) < 1e-5);
        // Past a sphere it does not reach: both at the ray's point nearest the centre.
        let [a, b] = ray_sphere(eye, dir, Vec3::new(1.0, 0.0, 4.0), 0.5);
        assert!(a.distance(Vec3::new(0.0, 0.0, 4.0)) < 1e-5 && b.distance(a) < 1e-5);
    }
}

#[cfg(test)]
mod depth_hint_tests {
    use super::*;

    /// A camera at the origin looking along +z (its axes the world's).
    fn camera() -> PinholeCamera {
        PinholeCamera::look_at(Vec3::ZERO, Vec3::Z, 500.0, 640, 480)
    }

    #[test]
    fn an_alternative_agreeing_with_the_hint_costs_less_than_its_mirror_and_a_flat_hint_is_neutral() {
        use crate::body::joint as J;
        let cam = camera();
        let chain = LIMB_CHAINS.iter().position(|c| c.0 == J::R_KNEE).expect("the right leg's chain");
        let mut joints = [Vec3::new(0.0, 0.0, 4.0); NUM_JOINTS];
        joints[J::R_HIP] = Vec3::new(0.1, 0.0, 4.0);
        // The knee towards the camera (its thigh half in depth), the ankle below it.
        let towards = |s: f32| {
            let mut j = joints;
            j[J::R_KNEE] = j[J::R_HIP] + Vec3::new(0.0, 0.35, -0.2 * s);
            j[J::R_ANKLE] = j[J::R_KNEE] + Vec3::new(0.0, 0.4, 0.0);
            j
        };
        let hint = |s: f32| DepthHints {
            frames: vec![Some(DepthHint { joints: towards(s), agrees: [true; NUM_JOINTS] })],
            nats: DEPTH_HINT_NATS,
        };
        let (near, far) = (towards(1.0), towards(-1.0));
        let h = hint(1.0);
        let (a, b) = (h.chain_nats(0, chain, &near, &cam), h.chain_nats(0, chain, &far, &cam));
        assert!(a < b, "agreeing {a} nats, mirrored {b}");
        // The difference is DEPTH_HINT_NATS × the product of the thigh's depth fractions.
        let f = 0.2 / (0.35f32 * 0.35 + 0.2 * 0.2).sqrt();
        assert!((b - a - DEPTH_HINT_NATS * f * f).abs() < 1e-4, "{}", b - a);
        // A hint whose thigh lies across the view says nothing.
        let flat = hint(0.0);
        assert!((flat.chain_nats(0, chain, &near, &cam) - flat.chain_nats(0, chain, &far, &cam)).abs() < 1e-6);
        // No hint for the frame: nothing.
        assert_eq!(DepthHints { frames: vec![None], nats: 1.0 }.chain_nats(0, chain, &near, &cam), 0.0);
        assert_eq!(h.chain_nats(5, chain, &near, &cam), 0.0);
    }

    /// A standing figure's 15 joints in 2D (pixels) and a detector's hint
    /// of it: its 3D with its image joints `scale`× larger and shifted (as
    /// a detector run on frames of another size sees them), the right
    /// knee `knee_off` pixels away from the keypoints' (in the keypoints' pixels).
    fn seen(scale: f32, knee_off: f32) -> (Frame2d, crate::detect::file::DetectedJoints) {
        use crate::body::joint as J;
        let mut px = [glam::Vec2::ZERO; NUM_JOINTS];
        let place = [
            (J::PELVIS, 320.0, 240.0),
            (J::THORAX, 320.0, 150.0),
            (J::HEAD, 320.0, 100.0),
            (J::L_SHOULDER, 290.0, 150.0),
            (J::L_ELBOW, 285.0, 200.0),
            (J::L_WRIST, 282.0, 245.0),
            (J::R_SHOULDER, 350.0, 150.0),
            (J::R_ELBOW, 355.0, 200.0),
            (J::R_WRIST, 358.0, 245.0),
            (J::L_HIP, 305.0, 240.0),
            (J::L_KNEE, 303.0, 310.0),
            (J::L_ANKLE, 302.0, 380.0),
            (J::R_HIP, 335.0, 240.0),
            (J::R_KNEE, 337.0, 310.0),
            (J::R_ANKLE, 338.0, 380.0),
        ];
        for (j, x, y) in place {
            px[j] = glam::Vec2::new(x, y);
        }
        let keypoints = Frame2d { joints: px, confidence: [0.9; NUM_JOINTS] };
        let mut image = keypoints.clone();
        image.joints[J::R_KNEE].x += knee_off;
        image.joints = image.joints.map(|p| scale * p + glam::Vec2::new(7.0, -3.0));
        let world = std::array::from_fn(|j| Vec3::new(px[j].x / 200.0, px[j].y / 200.0, 0.1 * j as f32));
        (keypoints, crate::detect::file::DetectedJoints { world, image: Some(image) })
    }

    #[test]
    fn a_hint_counts_where_the_detector_saw_the_joints_where_the_keypoints_are_at_any_image_scale() {
        use crate::body::joint as J;
        let right_leg = LIMB_CHAINS.iter().position(|c| c.0 == J::R_KNEE).expect("the right leg's chain");
        let left_leg = LIMB_CHAINS.iter().position(|c| c.0 == J::L_KNEE).expect("the left leg's chain");
        let cam = camera();
        let mut near = [Vec3::new(0.0, 0.0, 4.0); NUM_JOINTS];
        near[J::R_KNEE] = Vec3::new(0.0, 0.35, 3.8);
        near[J::L_KNEE] = Vec3::new(0.0, 0.35, 3.8);
        // The detector's image twice the keypoints' size: every joint agrees.
        let (k, d) = seen(2.0, 0.0);
        let joints: crate::detect::file::WorldJoints = [(10, d.clone())].into();
        let h = DepthHints::at(&joints, &[10], std::slice::from_ref(&k), 1.0);
        let agrees = h.frames[0].expect("a hint for frame 10").agrees;
        assert!(agrees[J::L_SHOULDER..].iter().all(|a| *a), "{agrees:?}");
        assert_eq!(h.agreeing(), Some(1.0));
        assert!(h.chain_nats(0, right_leg, &near, &cam) > 0.0);
        // Its right knee 40 pixels (of the keypoints') off, half the limb
        // joints' spread (about 80 pixels): the right leg's hint says
        // nothing, the left's still counts.
        let (k, d) = seen(2.0, 40.0);
        let joints: crate::detect::file::WorldJoints = [(10, d)].into();
        let h = DepthHints::at(&joints, &[10], std::slice::from_ref(&k), 1.0);
        let agrees = h.frames[0].expect("a hint for frame 10").agrees;
        assert!(!agrees[J::R_KNEE] && agrees[J::R_HIP] && agrees[J::L_KNEE], "{agrees:?}");
        assert_eq!(h.chain_nats(0, right_leg, &near, &cam), 0.0);
        assert!(h.chain_nats(0, left_leg, &near, &cam) > 0.0);
        assert_eq!(h.agreeing(), Some(6.0 / 8.0));
        // A keypoint missing: its segments cannot be checked, and do not count.
        let mut blind = k;
        blind.confidence[J::L_KNEE] = 0.0;
        let (_, d) = seen(2.0, 0.0);
        let h = DepthHints::at(&[(10, d)].into(), &[10], &[blind], 1.0);
        assert!(!h.frames[0].expect("a hint").agrees[J::L_KNEE]);
        // A detector's file without image joints: its hints all count.
        let (k, mut d) = seen(1.0, 0.0);
        d.image = None;
        let h = DepthHints::at(&[(3, d)].into(), &[3, 4], &[k.clone(), k], 1.0);
        assert!(h.frames[0].expect("a hint for frame 3").agrees.iter().all(|a| *a));
        assert!(h.frames[1].is_none());
    }
}
