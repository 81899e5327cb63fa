//! The probe: does the likelihood prefer the truth, and where does it peak?
//!
//! Around the true pose of each probed frame: pairs of (truth, perturbed)
//! poses — every joint at once (root moved 5 cm, every angle 10°) and one
//! joint at a time (its angles 10°) — and, per angle of the pose, a scan
//! of offsets ±30° to find where the likelihood peaks. Apart from those,
//! the truth against its limbs' depth mirrors ([`depth_mirrors`]): poses
//! with the same joints in the image, which keypoints cannot tell apart.

use crate::body::{BodyShape, Pose, NUM_JOINTS, POSE_DIM, POSE_TABLE};
use crate::cues::{self, FrameCues};
use crate::error::{Error, Result};
use crate::formats::keypoints::Keypoints;
use crate::formats::Truth;
use crate::likelihood::{evaluate, CueSet, FrameObs, LikelihoodModel};
use crate::random::normal;
use crate::video::FrameSource;
use rand::{RngExt, SeedableRng};

/// Joint groups of the pose vector: (name, first index, count).
pub(crate) const GROUPS: [(&str, usize, usize); 11] = [
    ("root_rotation", 3, 3),
    ("torso", 6, 3),
    ("neck", 9, 3),
    ("l_shoulder", 12, 3),
    ("l_elbow", 15, 1),
    ("r_shoulder", 16, 3),
    ("r_elbow", 19, 1),
    ("l_hip", 20, 3),
    ("l_knee", 23, 1),
    ("r_hip", 24, 3),
    ("r_knee", 27, 1),
];

/// What the probe measured.
#[derive(Debug, Clone)]
pub struct ProbeReport {
    pub pairs: usize,
    /// Fraction of pairs where the truth scored higher.
    pub true_wins: f32,
    pub true_wins_all_at_once: f32,
    pub true_wins_per_joint: f32,
    /// Median over angles of each angle's median (over frames) |offset of the peak| in degrees.
    pub peak_offset_deg_median: f32,
    /// Median |peak offset| per angle name.
    pub per_dof: Vec<(String, f32)>,
    /// Of the one-joint pairs, per joint group of the pose (the root's rotation, the torso, …): its name, the
    /// truth's wins, the pairs, and how many of those pairs move no joint
    /// of the body a pixel in the image (a limb's twist about its own axis:
    /// its cones are round, so no image cue can tell such a pair apart).
    pub per_joint: Vec<JointPairs>,
    /// The truth against each of its limbs' depth mirrors (not in `pairs`).
    pub mirror_pairs: usize,
    /// Fraction of those where the truth scored higher (0.5: the image cannot tell).
    pub true_wins_mirrors: f32,
    pub evals: usize,
    pub evals_per_s: f64,
}

/// The one-joint pairs of a joint group ([`ProbeReport::per_joint`]).
#[derive(Debug, Clone, Copy)]
pub struct JointPairs {
    pub name: &'static str,
    pub wins: usize,
    pub pairs: usize,
    pub unseen: usize,
}

/// A pose's joints in the image (`None` behind the camera).
fn joints_px(shape: &BodyShape, pose: &Pose, cam: &crate::camera::PinholeCamera) -> [Option<glam::Vec2>; NUM_JOINTS] {
    crate::body::forward_kinematics(shape, pose).joints.map(|j| cam.project(j))
}

/// The most any joint moves between two poses' pixels ([`joints_px`]); a
/// joint behind the camera in either counts as moved far.
fn moved_px(a: &[Option<glam::Vec2>; NUM_JOINTS], b: &[Option<glam::Vec2>; NUM_JOINTS]) -> f32 {
    a.iter().zip(b).fold(0.0f32, |m, (p, q)| match (p, q) {
        (Some(u), Some(v)) => m.max(u.distance(*v)),
        _ => f32::INFINITY,
    })
}

/// The poses that differ from `pose` in one limb chain's depth signs (an
/// arm or a leg): its elbow or knee moved along its camera ray to the other
/// point at the upper segment's length from the shoulder or hip, and its
/// wrist or ankle along its ray to either point at the lower segment's
/// length from there — the same joints in the image. Those whose two
/// joints move less than 5 cm (summed) are left out, and those past the
/// joint limits (poses the tracker never holds).
pub fn depth_mirrors(shape: &BodyShape, pose: &Pose, cam: &crate::camera::PinholeCamera) -> Vec<Pose> {
    use crate::lift::{depth_sign_alternatives, LIMB_CHAINS};
    let joints = crate::body::forward_kinematics(shape, pose).joints;
    let eye = cam.center();
    let ray = |q: usize| (joints[q] - eye).normalize();
    let mut out = Vec::new();
    for (c, (mid, end, dofs)) in LIMB_CHAINS.iter().enumerate() {
        for (m, e, q) in depth_sign_alternatives(pose, &joints, c, eye, [ray(*mid), ray(*end)]) {
            let moved = m.distance(joints[*mid]) + e.distance(joints[*end]) >= 0.05;
            let inside = dofs.iter().all(|&d| (POSE_TABLE[d].lower..=POSE_TABLE[d].upper).contains(&q[d]));
            if moved && inside {
                out.push(q);
            }
        }
    }
    out
}

fn clamp_pose(p: &mut Pose) {
    for (v, d) in p.iter_mut().zip(POSE_TABLE) {
        *v = v.clamp(d.lower, d.upper);
    }
}

/// Probes a sequence (rendered, or real with an imported truth): the
/// frames are matched to the truth's by their video frame index, and to
/// `keypoints`' (the subject's, in the frames' pixels) the same way; their
/// term is scored where `cueset` has it.
pub fn probe(
    model: &LikelihoodModel,
    frames: &FrameSource,
    truth: &Truth,
    cueset: CueSet,
    keypoints: Option<&Keypoints>,
    n_frames: usize,
    seed: u64,
) -> Result<ProbeReport> {
    let at = |i: usize| {
        truth.frames.iter().find(|f| f.index == i).ok_or_else(|| {
            Error::Invalid(format!("the truth has no frame {i} of the frames probed (its frames are matched by index)"))
        })
    };
    for &i in frames.indices() {
        at(i)?;
    }
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let n = frames.len();
    let step = ((n.max(2) - 1) / n_frames.max(1)).max(1);
    let shape: &BodyShape = &truth.shape;
    let (mut wins_all, mut pairs_all, mut wins_one, mut pairs_one) = (0usize, 0usize, 0usize, 0usize);
    let (mut wins_mirror, mut pairs_mirror) = (0usize, 0usize);
    let mut offsets: Vec<Vec<f32>> = vec![Vec::new(); POSE_DIM];
    let mut per_joint: Vec<JointPairs> =
        GROUPS.iter().map(|g| JointPairs { name: g.0, wins: 0, pairs: 0, unseen: 0 }).collect();
    let mut evals = 0usize;
    let t0 = std::time::Instant::now();
    // Frames 1, 1 + step, … (frame 0 too when there is only one), each with the one before it.
    let probed = |k: usize| if n == 1 { k == 0 } else { k >= 1 && (k - 1) % step == 0 };
    let mut previous: Option<cues::GrayImage> = None;
    for (k, img) in frames.frames()?.enumerate() {
        let img = img?;
        if !probed(k) {
            previous = Some(img);
            continue;
        }
        // The channels the cues read (none for the keypoints alone): the same numbers as the whole bank's.
        let bank = |im: &cues::GrayImage| {
            FrameCues::compute_with(im, &model.cues, model.bank_needs(cueset), None, cues::Isa::best())
        };
        let now = bank(&img);
        let prev = previous.as_ref().map(bank);
        previous = Some(img);
        let tf = at(frames.indices()[k])?;
        let tp = if k > 0 { at(frames.indices()[k - 1])? } else { tf };
        let kp = keypoints.map(|kps| kps.at(frames.indices()[k]));
        let ff = keypoints.map(|kps| kps.face_feet_at(frames.indices()[k]));
        let obs = FrameObs {
            cues: &now,
            keypoints: kp.as_ref(),
            face_feet: ff.as_ref(),
            prev: prev.as_ref(),
            camera: tf.camera,
            prev_camera: tp.camera,
            image_cues: true,
        };
        let pose = tf.pose();
        let before = tp.pose();
        let score = |p: &Pose| evaluate(model, &obs, shape, p, &before, cueset).total();
        let truth_score = score(&pose);
        let truth_px = joints_px(shape, &pose, &tf.camera);
        evals += 1;
        for q in depth_mirrors(shape, &pose, &tf.camera) {
            wins_mirror += (truth_score > score(&q)) as usize;
            pairs_mirror += 1;
            evals += 1;
        }
        let ten = 10f32.to_radians();
        for _ in 0..20 {
            // Every joint at once: the root 5 cm in a random horizontal direction, every angle ±10°.
            let mut q = pose;
            let a = std::f32::consts::TAU * rng.random::<f32>();
            q[0] += 0.05 * a.cos();
            q[2] += 0.05 * a.sin();
            for v in q.iter_mut().skip(3) {
                *v += if rng.random::<bool>() { ten } else { -ten };
            }
            clamp_pose(&mut q);
            wins_all += (truth_score > score(&q)) as usize;
            pairs_all += 1;
            evals += 1;
        }
        for (g, &(_, first, count)) in GROUPS.iter().enumerate() {
            for _ in 0..3 {
                // One joint: its angles moved 10° in a random direction.
                let mut q = pose;
                let dir: Vec<f32> = (0..count).map(|_| normal(&mut rng)).collect();
                let norm = dir.iter().map(|d| d * d).sum::<f32>().sqrt().max(1e-6);
                for (i, d) in dir.iter().enumerate() {
                    q[first + i] += ten * d / norm;
                }
                clamp_pose(&mut q);
                if q == pose {
                    continue;
                }
                let won = (truth_score > score(&q)) as usize;
                wins_one += won;
                pairs_one += 1;
                let j = &mut per_joint[g];
                j.wins += won;
                j.pairs += 1;
                j.unseen += (moved_px(&truth_px, &joints_px(shape, &q, &tf.camera)) < 1.0) as usize;
                evals += 1;
            }
        }
        // Peak of each angle, the others at the truth.
        for dof in 3..POSE_DIM {
            let mut best = (f32::MIN, 0.0f32);
            let (mut lo, mut hi) = (f32::MAX, f32::MIN);
            for step_deg in (-30..=30).step_by(2) {
                let mut q = pose;
                q[dof] += (step_deg as f32).to_radians();
                let spec = &POSE_TABLE[dof];
                if q[dof] < spec.lower || q[dof] > spec.upper {
                    continue;
                }
                let s = score(&q);
                evals += 1;
                lo = lo.min(s);
                hi = hi.max(s);
                if s > best.0 {
                    best = (s, step_deg as f32);
                }
            }
            // A flat response (an angle the image cannot see, such as the
            // twist of a straight limb) has no peak to report.
            if hi - lo > 1e-3 {
                offsets[dof].push(best.1.abs());
            }
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    let median = |v: &mut Vec<f32>| {
        if v.is_empty() {
            return f32::NAN;
        }
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    };
    let mut per_dof = Vec::new();
    let mut medians = Vec::new();
    for (dof, v) in offsets.iter_mut().enumerate() {
        if v.is_empty() {
            continue;
        }
        let m = median(v);
        medians.push(m);
        per_dof.push((POSE_TABLE[dof].name.to_string(), m));
    }
    let pairs = pairs_all + pairs_one;
    Ok(ProbeReport {
        pairs,
        true_wins: (wins_all + wins_one) as f32 / pairs.max(1) as f32,
        true_wins_all_at_once: wins_all as f32 / pairs_all.max(1) as f32,
        true_wins_per_joint: wins_one as f32 / pairs_one.max(1) as f32,
        peak_offset_deg_median: median(&mut medians),
        per_dof,
        per_joint,
        mirror_pairs: pairs_mirror,
        true_wins_mirrors: wins_mirror as f32 / pairs_mirror.max(1) as f32,
        evals,
        evals_per_s: evals as f64 / secs,
    })
}
