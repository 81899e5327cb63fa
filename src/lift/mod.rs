//! 2D joints → 3D skeleton under a scaled orthographic camera (Lao, Han &
//! de With): the scale from the arm and leg segments (eqs. 3–4), each
//! segment's relative depth (eq. 2) with its sign chosen automatically, the
//! temporal filter between key frames (eq. 5) and trajectory smoothing.
//!
//! The lifted skeleton lives in the camera's axes, y up: x = u/s,
//! y = −v/s, z toward the camera (so depth away from it is −z).

pub use crate::formats::joints2d::Frame2d;

use crate::body::{self, joint as J, BodyShape, Pose, JOINT_PARENT, NUM_JOINTS};
use crate::mocap::retarget::Retargeter;
use glam::{Vec2, Vec3};

/// How the scale s is taken from the per-segment bounds `s_i = |Δp_i| / len_i` (eq. 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleRule {
    /// Lao et al. eq. 4: the median of the eight bounds. Each bound is
    /// `s·cos(tilt_i)`, so the median underestimates s.
    Median,
    /// The tightest bound: the largest `s_i` (exact as soon as one segment
    /// lies in the image plane), the default.
    Max,
}

/// Options of lifting.
#[derive(Debug, Clone)]
pub struct LiftOptions {
    /// Segment lengths (and the pose's body).
    pub shape: BodyShape,
    pub scale_rule: ScaleRule,
    /// Frames over which the scale is taken as constant (its bound's
    /// running maximum over ±window frames); 0 for frame by frame.
    pub scale_window: usize,
    /// Key frames every K frames, eq. 5 between them (1: every frame lifted).
    pub keyframe_step: usize,
    /// Smoothing of every joint's trajectory: half-width of a [1 2 1]-style
    /// binomial filter in frames (0 for none).
    pub smooth: usize,
    /// Signs forced per frame and segment (+1 child farther from the camera, −1 nearer), e.g. the truth's.
    pub sign_hint: Option<Vec<[i8; NUM_JOINTS]>>,
    /// A learned pose distribution to score sign hypotheses by (instead of
    /// the generic pull toward unsplayed poses).
    pub pose_prior: Option<crate::prior::PosePrior>,
    /// With a pose prior: rounds of adapting it to the sequence (the signs
    /// chosen; the prior re-estimated from the poses of the frames whose
    /// signs were clear, pooled with the learned one; the signs chosen
    /// again), until the signs no longer change. 0 keeps the learned prior
    /// as it is.
    pub adapt_rounds: usize,
}

/// Weight of the learned pose prior against the sequence's own poses when
/// it is adapted, in frames.
pub const ADAPT_PSEUDO_FRAMES: f32 = 10.0;

impl Default for LiftOptions {
    fn default() -> Self {
        LiftOptions {
            shape: BodyShape::default(),
            scale_rule: ScaleRule::Max,
            scale_window: 15,
            keyframe_step: 1,
            smooth: 0,
            sign_hint: None,
            pose_prior: None,
            adapt_rounds: 5,
        }
    }
}

/// The result of lifting one sequence.
#[derive(Debug, Clone)]
pub struct Lifted {
    /// 3D joints per frame, metres, camera axes, y up.
    pub joints: Vec<[Vec3; NUM_JOINTS]>,
    /// The sillywalk pose of each frame (through retargeting).
    pub poses: Vec<Pose>,
    /// Scale (pixels per metre) per frame.
    pub scale: Vec<f32>,
    /// Depth sign chosen per frame and segment (index = child joint; +1 child farther).
    pub signs: Vec<[i8; NUM_JOINTS]>,
    /// Frames where some sign could not be told from validity or the previous frame.
    pub ambiguous: Vec<bool>,
    /// Segments whose eq. 2 came out negative (projected longer than the segment allows), clamped to 0.
    pub clamped: usize,
    /// Rounds the pose prior was adapted to the sequence (0: none).
    pub adapt_rounds: usize,
}

/// The length of the segment ending at each joint (`len[0]` unused).
pub fn segment_lengths(shape: &BodyShape) -> [f32; NUM_JOINTS] {
    let sk = body::forward_kinematics(shape, &body::rest_pose(Vec3::ZERO));
    let mut len = [0.0; NUM_JOINTS];
    for j in 1..NUM_JOINTS {
        len[j] = sk.joints[j].distance(sk.joints[JOINT_PARENT[j].unwrap()]);
    }
    len
}

/// The eight arm and leg segments of eq. 3 (by child joint).
pub const LIMB_SEGMENTS: [usize; 8] =
    [J::L_ELBOW, J::L_WRIST, J::R_ELBOW, J::R_WRIST, J::L_KNEE, J::L_ANKLE, J::R_KNEE, J::R_ANKLE];

/// The per-frame scale bound of eq. 3 under a rule.
pub fn frame_scale(f: &Frame2d, len: &[f32; NUM_JOINTS], rule: ScaleRule) -> f32 {
    let mut s: Vec<f32> = LIMB_SEGMENTS
        .iter()
        .filter(|&&j| f.confidence[j] > 0.0 && f.confidence[JOINT_PARENT[j].unwrap()] > 0.0 && len[j] > 0.0)
        .map(|&j| f.joints[j].distance(f.joints[JOINT_PARENT[j].unwrap()]) / len[j])
        .collect();
    if s.is_empty() {
        return f32::NAN;
    }
    s.sort_by(f32::total_cmp);
    match rule {
        ScaleRule::Median => s[s.len() / 2],
        ScaleRule::Max => s[s.len() - 1],
    }
}

/// Relative depth of each segment by eq. 2: `ΔZ² = len² − |Δp|²/s²`,
/// clamped at 0 where noise makes it negative. Index = child joint.
pub fn relative_depths(f: &Frame2d, len: &[f32; NUM_JOINTS], s: f32) -> ([f32; NUM_JOINTS], usize) {
    let mut dz = [0.0; NUM_JOINTS];
    let mut clamped = 0;
    for j in 1..NUM_JOINTS {
        let p = JOINT_PARENT[j].unwrap();
        let d = f.joints[j].distance(f.joints[p]) / s;
        let v = len[j] * len[j] - d * d;
        // Rounding of a segment that lies in the image plane is not noise.
        if v < -(1e-3 * len[j]).powi(2) {
            clamped += 1;
        }
        dz[j] = v.max(0.0).sqrt();
    }
    (dz, clamped)
}

/// 3D joints from 2D joints, scale, depths and signs (+1: child farther from the camera).
pub fn build(f: &Frame2d, s: f32, dz: &[f32; NUM_JOINTS], signs: &[i8; NUM_JOINTS]) -> [Vec3; NUM_JOINTS] {
    let mut out = [Vec3::ZERO; NUM_JOINTS];
    let mut depth = [0.0f32; NUM_JOINTS]; // away from the camera
    for j in 0..NUM_JOINTS {
        if let Some(p) = JOINT_PARENT[j] {
            depth[j] = depth[p] + signs[j] as f32 * dz[j];
        }
        out[j] = Vec3::new(f.joints[j].x / s, -f.joints[j].y / s, -depth[j]);
    }
    out
}

/// How far a pose lies outside the joint limits (radians, summed), over the
/// entries `dofs` (all when empty).
fn limit_cost(pose: &Pose, dofs: &[usize]) -> f32 {
    body::POSE_TABLE
        .iter()
        .enumerate()
        .filter(|(k, _)| dofs.is_empty() || dofs.contains(k))
        .map(|(k, d)| {
            let v = pose[k];
            if !v.is_finite() {
                10.0
            } else if v < d.lower {
                d.lower - v
            } else if v > d.upper {
                v - d.upper
            } else {
                0.0
            }
        })
        .sum()
}

/// A weak pull toward upright, unsplayed poses: |abduction| and |twist| of
/// a limb chain (its swing_z and twist), or the torso's lean and twist and
/// the root's pitch and roll. It settles the mirror ambiguities that the
/// limits cannot (a leg mirrored through the image plane of a side view is
/// still a valid leg, but one that crosses over the other).
fn splay_cost(pose: &Pose, dofs: &[usize], prior: Option<&crate::prior::PosePrior>) -> f32 {
    if let Some(p) = prior {
        return POSE_PRIOR_WEIGHT * p.cost(pose, dofs);
    }
    let w = 0.3;
    if dofs.is_empty() {
        let torso = [4usize, 5, 6, 7, 8];
        return w * torso.iter().map(|&k| pose[k].abs()).sum::<f32>();
    }
    w * (pose[dofs[1]].abs() + 0.5 * pose[dofs[2]].abs())
}

fn seg_dist(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let d = b - a;
    let t = if d.length_squared() > 1e-12 { ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + d * t)
}

/// Interpenetration, metres × 10: an arm's elbow, forearm and wrist inside
/// the torso (a 12 cm capsule), a leg's knee, shin and ankle inside the
/// other leg (two 6 cm capsules). A limb mirrored through the image plane
/// often passes through the body; a real one does not.
fn collision_cost(j: &[Vec3; NUM_JOINTS], chain: usize) -> f32 {
    let (a, b, _) = LIMB_CHAINS[chain];
    let pts = [j[a], 0.5 * (j[a] + j[b]), j[b]];
    let pen = |p: Vec3, x: Vec3, y: Vec3, r: f32| (r - seg_dist(p, x, y)).max(0.0);
    let mut c = 0.0;
    for p in pts {
        c += if chain < 2 {
            pen(p, j[J::PELVIS], j[J::THORAX], 0.12)
        } else {
            let (h, k, an) =
                if chain == 2 { (J::R_HIP, J::R_KNEE, J::R_ANKLE) } else { (J::L_HIP, J::L_KNEE, J::L_ANKLE) };
            pen(p, j[h], j[k], 0.12).max(pen(p, j[k], j[an], 0.12))
        };
    }
    10.0 * c
}

/// Weight of a unit of the pose prior's ½χ² against a radian outside the limits.
const POSE_PRIOR_WEIGHT: f32 = 4.0;

/// The cost of one sign hypothesis: its skeleton's pose solved once, then
/// limits, splay (or the pose prior) and interpenetration — for one limb
/// chain, or for the whole body (`None`: every entry's limits, the torso's
/// splay and every chain's splay and collisions).
fn sign_cost(j: &[Vec3; NUM_JOINTS], chain: Option<usize>, prior: Option<&crate::prior::PosePrior>) -> f32 {
    let pose = Retargeter::default().solve(j);
    match chain {
        Some(c) => {
            let dofs = &LIMB_CHAINS[c].2;
            limit_cost(&pose, dofs) + splay_cost(&pose, dofs, prior) + collision_cost(j, c)
        }
        None => {
            let limbs: f32 = LIMB_CHAINS
                .iter()
                .enumerate()
                .map(|(ci, (_, _, d))| splay_cost(&pose, d, prior) + collision_cost(j, ci))
                .sum();
            limit_cost(&pose, &[]) + splay_cost(&pose, &[], prior) + limbs
        }
    }
}

/// Limb chains (upper, lower segment by child joint) and the pose entries they move.
const LIMB_CHAINS: [(usize, usize, [usize; 4]); 4] = [
    (J::L_ELBOW, J::L_WRIST, [12, 13, 14, 15]),
    (J::R_ELBOW, J::R_WRIST, [16, 17, 18, 19]),
    (J::L_KNEE, J::L_ANKLE, [20, 21, 22, 23]),
    (J::R_KNEE, J::R_ANKLE, [24, 25, 26, 27]),
];

const TORSO_JOINTS: [usize; 6] = [J::THORAX, J::HEAD, J::L_SHOULDER, J::R_SHOULDER, J::L_HIP, J::R_HIP];

/// Signs of a torso hypothesis (spine, head, the shoulder pair and the hip
/// pair, each pair on opposite sides of the torso's plane).
fn torso_signs(code: usize) -> [i8; NUM_JOINTS] {
    let bit = |b: usize| if code >> b & 1 == 1 { -1i8 } else { 1 };
    let mut sg = [1i8; NUM_JOINTS];
    sg[J::THORAX] = bit(0);
    sg[J::HEAD] = bit(1);
    sg[J::L_SHOULDER] = bit(2);
    sg[J::R_SHOULDER] = -bit(2);
    sg[J::L_HIP] = bit(3);
    sg[J::R_HIP] = -bit(3);
    sg
}

fn set_chain(sg: &mut [i8; NUM_JOINTS], chain: usize, state: usize) {
    let (a, b, _) = LIMB_CHAINS[chain];
    sg[a] = if state & 1 == 1 { -1 } else { 1 };
    sg[b] = if state & 2 == 2 { -1 } else { 1 };
}

/// How far joints `which` (relative to the pelvis) are from where constant
/// velocity from the two previous frames puts them, metres.
fn accel(j: [&[Vec3; NUM_JOINTS]; 3], which: &[usize]) -> f32 {
    which
        .iter()
        .map(|&k| {
            let r = |f: &[Vec3; NUM_JOINTS]| f[k] - f[0];
            (r(j[2]) - (2.0 * r(j[1]) - r(j[0]))).length()
        })
        .sum()
}

/// Weight of a metre of acceleration misfit against a radian outside the limits.
const ACCEL_WEIGHT: f32 = 20.0;

/// Second-order Viterbi over `n` frames with `m` states: `unary(k, s)` and
/// `joints(k, s)` give each state's cost and skeleton; the transition cost
/// is the acceleration misfit of `which`. Returns the best state per frame
/// and, per frame, whether another state came within `margin`.
fn viterbi(
    n: usize,
    m: usize,
    unary: &dyn Fn(usize, usize) -> f32,
    joints: &dyn Fn(usize, usize) -> [Vec3; NUM_JOINTS],
    which: &[usize],
) -> (Vec<usize>, Vec<bool>) {
    if n == 0 {
        return (vec![], vec![]);
    }
    let sk: Vec<Vec<[Vec3; NUM_JOINTS]>> = (0..n).map(|k| (0..m).map(|s| joints(k, s)).collect()).collect();
    let un: Vec<Vec<f32>> = (0..n).map(|k| (0..m).map(|s| unary(k, s)).collect()).collect();
    if n == 1 {
        let best = (0..m).min_by(|&a, &b| un[0][a].total_cmp(&un[0][b])).unwrap();
        let close = (0..m).any(|s| s != best && un[0][s] - un[0][best] < 0.05);
        return (vec![best], vec![close]);
    }
    // Pair states (previous, current) at frame k ≥ 1.
    let mut cost = vec![f32::MAX; m * m];
    for a in 0..m {
        for b in 0..m {
            cost[a * m + b] = un[0][a] + un[1][b];
        }
    }
    let mut back: Vec<Vec<usize>> = vec![vec![0; m * m]; n];
    for k in 2..n {
        let mut next = vec![f32::MAX; m * m];
        for b in 0..m {
            for c in 0..m {
                let mut best = (f32::MAX, 0);
                for a in 0..m {
                    let v = cost[a * m + b] + ACCEL_WEIGHT * accel([&sk[k - 2][a], &sk[k - 1][b], &sk[k][c]], which);
                    if v < best.0 {
                        best = (v, a);
                    }
                }
                next[b * m + c] = best.0 + un[k][c];
                back[k][b * m + c] = best.1;
            }
        }
        cost = next;
    }
    let last = (0..m * m).min_by(|&x, &y| cost[x].total_cmp(&cost[y])).unwrap();
    let mut states = vec![0; n];
    states[n - 1] = last % m;
    states[n - 2] = last / m;
    for k in (2..n).rev() {
        states[k - 2] = back[k][states[k - 2] * m + states[k - 1]];
    }
    // Ambiguous: another state at frame k, its neighbours kept, costs within the margin.
    let local = |k: usize, s: usize| -> f32 {
        let mut c = un[k][s];
        if k >= 2 {
            c += ACCEL_WEIGHT * accel([&sk[k - 2][states[k - 2]], &sk[k - 1][states[k - 1]], &sk[k][s]], which);
        }
        if k + 1 < n && k >= 1 {
            c += ACCEL_WEIGHT * accel([&sk[k - 1][states[k - 1]], &sk[k][s], &sk[k + 1][states[k + 1]]], which);
        }
        if k + 2 < n {
            c += ACCEL_WEIGHT * accel([&sk[k][s], &sk[k + 1][states[k + 1]], &sk[k + 2][states[k + 2]]], which);
        }
        c
    };
    let amb = (0..n)
        .map(|k| {
            let c0 = local(k, states[k]);
            (0..m).any(|s| s != states[k] && local(k, s) - c0 < 0.05 && sk[k][s] != sk[k][states[k]])
        })
        .collect();
    (states, amb)
}

/// Chooses every frame's depth signs: first the torso (16 hypotheses a
/// frame, each scored with its limbs at their best), then each limb chain
/// (4 a frame), each by a second-order Viterbi over the sequence whose
/// costs are the joint limits (knees and elbows do not bend backwards,
/// hips and shoulders do not twist half round) and the misfit to constant
/// velocity, which tells a segment that passes through the image plane
/// from one that bounces off it and pools a run's evidence.
fn choose_all_signs(
    frames: &[Frame2d],
    scale: &[f32],
    dz: &[[f32; NUM_JOINTS]],
    prior: Option<&crate::prior::PosePrior>,
) -> (Vec<[i8; NUM_JOINTS]>, Vec<bool>) {
    let n = frames.len();
    let best_limbs = |k: usize, torso: [i8; NUM_JOINTS]| -> [i8; NUM_JOINTS] {
        let mut sg = torso;
        for c in 0..LIMB_CHAINS.len() {
            let mut best = (f32::MAX, 0);
            for st in 0..4 {
                let mut t = sg;
                set_chain(&mut t, c, st);
                let cost = sign_cost(&build(&frames[k], scale[k], &dz[k], &t), Some(c), prior);
                if cost < best.0 {
                    best = (cost, st);
                }
            }
            set_chain(&mut sg, c, best.1);
        }
        sg
    };
    let torso_full: Vec<Vec<[i8; NUM_JOINTS]>> =
        (0..n).map(|k| (0..16).map(|c| best_limbs(k, torso_signs(c))).collect()).collect();
    let (torso, mut amb) = viterbi(
        n,
        16,
        &|k, c| sign_cost(&build(&frames[k], scale[k], &dz[k], &torso_full[k][c]), None, prior),
        &|k, c| build(&frames[k], scale[k], &dz[k], &torso_full[k][c]),
        &TORSO_JOINTS,
    );
    let mut signs: Vec<[i8; NUM_JOINTS]> = (0..n).map(|k| torso_full[k][torso[k]]).collect();
    for (c, (a, b, _)) in LIMB_CHAINS.iter().enumerate() {
        let with = |k: usize, st: usize| {
            let mut sg = signs[k];
            set_chain(&mut sg, c, st);
            build(&frames[k], scale[k], &dz[k], &sg)
        };
        let (states, a_amb) = viterbi(n, 4, &|k, st| sign_cost(&with(k, st), Some(c), prior), &with, &[*a, *b]);
        for k in 0..n {
            set_chain(&mut signs[k], c, states[k]);
            // A toss-up only matters where the segments have depth to flip.
            amb[k] |= a_amb[k] && (dz[k][*a] > 0.02 || dz[k][*b] > 0.02);
        }
    }
    (signs, amb)
}

/// Fills missing joints (confidence 0) by linear interpolation in time,
/// or, where a joint is never seen, at its parent.
pub fn fill_missing(frames: &mut [Frame2d]) {
    for j in 0..NUM_JOINTS {
        let seen: Vec<usize> = (0..frames.len()).filter(|&k| frames[k].confidence[j] > 0.0).collect();
        for k in 0..frames.len() {
            if frames[k].confidence[j] > 0.0 {
                continue;
            }
            let before = seen.iter().rev().find(|&&i| i < k).copied();
            let after = seen.iter().find(|&&i| i > k).copied();
            frames[k].joints[j] = match (before, after) {
                (Some(a), Some(b)) => {
                    let t = (k - a) as f32 / (b - a) as f32;
                    frames[a].joints[j].lerp(frames[b].joints[j], t)
                }
                (Some(a), None) => frames[a].joints[j],
                (None, Some(b)) => frames[b].joints[j],
                (None, None) => match JOINT_PARENT[j] {
                    Some(p) => frames[k].joints[p],
                    None => Vec2::ZERO,
                },
            };
        }
    }
}

/// Lifts a sequence of 2D joints.
pub fn lift(frames_in: &[Frame2d], opts: &LiftOptions) -> Lifted {
    let mut frames = frames_in.to_vec();
    fill_missing(&mut frames);
    let len = segment_lengths(&opts.shape);
    let n = frames.len();
    let raw: Vec<f32> = frames.iter().map(|f| frame_scale(f, &len, opts.scale_rule)).collect();
    let w = opts.scale_window;
    let scale: Vec<f32> = (0..n)
        .map(|k| {
            let lo = k.saturating_sub(w);
            let hi = (k + w + 1).min(n);
            let v = raw[lo..hi].iter().copied().filter(|v| v.is_finite()).fold(f32::NAN, f32::max);
            if v.is_finite() && v > 0.0 {
                v
            } else {
                1.0
            }
        })
        .collect();
    let step = opts.keyframe_step.max(1);
    let mut joints = vec![[Vec3::ZERO; NUM_JOINTS]; n];
    let mut signs = vec![[1i8; NUM_JOINTS]; n];
    let mut ambiguous = vec![false; n];
    let mut clamped = 0;
    let mut keys: Vec<usize> = (0..n).step_by(step).chain(std::iter::once(n.saturating_sub(1))).collect();
    keys.dedup();
    let key_frames: Vec<Frame2d> = keys.iter().map(|&k| frames[k].clone()).collect();
    let key_scale: Vec<f32> = keys.iter().map(|&k| scale[k]).collect();
    let key_dz: Vec<[f32; NUM_JOINTS]> = keys
        .iter()
        .map(|&k| {
            let (dz, c) = relative_depths(&frames[k], &len, scale[k]);
            clamped += c;
            dz
        })
        .collect();
    let mut rounds = 0;
    let (key_signs, key_amb) = match &opts.sign_hint {
        Some(h) => {
            (keys.iter().map(|&k| h.get(k).copied().unwrap_or([1; NUM_JOINTS])).collect(), vec![false; keys.len()])
        }
        None => {
            let mut chosen = choose_all_signs(&key_frames, &key_scale, &key_dz, opts.pose_prior.as_ref());
            if let Some(learned) = &opts.pose_prior {
                // The learned prior describes other people; the sequence's
                // own poses (most of whose signs are right) say how this
                // person stands and moves.
                let mut solver = Retargeter::default();
                for _ in 0..opts.adapt_rounds {
                    // From the frames whose signs were clear (no close alternative).
                    let poses: Vec<Pose> = (0..keys.len())
                        .filter(|&i| !chosen.1[i])
                        .map(|i| solver.solve(&build(&key_frames[i], key_scale[i], &key_dz[i], &chosen.0[i])))
                        .collect();
                    rounds += 1;
                    let adapted = learned.adapted(&poses, ADAPT_PSEUDO_FRAMES);
                    let next = choose_all_signs(&key_frames, &key_scale, &key_dz, Some(&adapted));
                    let settled = next.0 == chosen.0;
                    chosen = next;
                    if settled {
                        break;
                    }
                }
            }
            chosen
        }
    };
    for (i, &k) in keys.iter().enumerate() {
        joints[k] = build(&frames[k], scale[k], &key_dz[i], &key_signs[i]);
        signs[k] = key_signs[i];
        ambiguous[k] = key_amb[i];
    }
    // Lao et al. eq. 5 between key frames i < k < j: P_k = P_i + (k − i)/(j − i)·(P_j − P_i),
    // the 3D points carried linearly (the image positions of k, known exactly, set x and y).
    for w in keys.windows(2) {
        let (i, j) = (w[0], w[1]);
        for k in i + 1..j {
            let t = (k - i) as f32 / (j - i) as f32;
            let s = scale[k];
            for q in 0..NUM_JOINTS {
                let z = joints[i][q].z + t * (joints[j][q].z - joints[i][q].z);
                let zr = z - (joints[i][0].z + t * (joints[j][0].z - joints[i][0].z));
                joints[k][q] = Vec3::new(frames[k].joints[q].x / s, -frames[k].joints[q].y / s, zr);
            }
            signs[k] = signs[i];
        }
    }
    if opts.smooth > 0 {
        joints = smooth_trajectories(&joints, opts.smooth);
    }
    let mut solver = Retargeter::default();
    let poses = joints.iter().map(|j| solver.solve(j)).collect();
    Lifted { joints, poses, scale, signs, ambiguous, clamped, adapt_rounds: rounds }
}

/// Binomial smoothing of every joint's trajectory (half-width `h` frames).
pub fn smooth_trajectories(joints: &[[Vec3; NUM_JOINTS]], h: usize) -> Vec<[Vec3; NUM_JOINTS]> {
    let n = joints.len();
    // Binomial weights C(2h, h + d).
    let mut w = vec![1.0f32];
    for _ in 0..2 * h {
        let mut nw = vec![0.0; w.len() + 1];
        for (i, v) in w.iter().enumerate() {
            nw[i] += v;
            nw[i + 1] += v;
        }
        w = nw;
    }
    (0..n)
        .map(|k| {
            let mut acc = [Vec3::ZERO; NUM_JOINTS];
            let mut tot = 0.0;
            for (i, wi) in w.iter().enumerate() {
                let idx = k as isize + i as isize - h as isize;
                if idx < 0 || idx >= n as isize {
                    continue;
                }
                for q in 0..NUM_JOINTS {
                    acc[q] += joints[idx as usize][q] * *wi;
                }
                tot += wi;
            }
            acc.map(|v| v / tot)
        })
        .collect()
}

/// The true depth signs of 3D joints seen along −z (+1: child farther).
pub fn true_signs(j: &[Vec3; NUM_JOINTS]) -> [i8; NUM_JOINTS] {
    let mut s = [1i8; NUM_JOINTS];
    for q in 1..NUM_JOINTS {
        let p = JOINT_PARENT[q].unwrap();
        // Depth away from the camera is −z.
        s[q] = if -j[q].z >= -j[p].z { 1 } else { -1 };
    }
    s
}

/// Starting poses for the tracker from one frame of 2D joints seen by a
/// calibrated camera: the frame lifted (its depth signs chosen
/// automatically), put at the depth its scale implies (`f / s`) and
/// back-projected through the camera joint by joint, then the same with
/// each limb chain and the torso's facing mirrored through the image
/// plane — the ambiguities the lifting cannot settle, left for the
/// likelihood to judge.
pub fn initial_hypotheses(frame: &Frame2d, shape: &BodyShape, cam: &crate::camera::PinholeCamera) -> Vec<Pose> {
    let opts = LiftOptions { shape: shape.clone(), scale_window: 0, ..Default::default() };
    let lifted = lift(std::slice::from_ref(frame), &opts);
    let s = lifted.scale[0];
    let len = segment_lengths(shape);
    let mut filled = vec![frame.clone()];
    fill_missing(&mut filled);
    let f = &filled[0];
    let (dz, _) = relative_depths(f, &len, s);
    let base = lifted.signs[0];
    let pelvis_depth = cam.fx / s;
    let rot_t = cam.rotation_matrix().transpose();
    let to_pose = |signs: &[i8; NUM_JOINTS]| -> Pose {
        let j = build(f, s, &dz, signs);
        let world: [Vec3; NUM_JOINTS] = std::array::from_fn(|q| {
            // Depth away from the camera: the pelvis at f/s, the others by their relative depth.
            let d = (pelvis_depth - (j[q].z - j[0].z)).max(0.1);
            let c = Vec3::new((f.joints[q].x - cam.cx) / cam.fx * d, (f.joints[q].y - cam.cy) / cam.fy * d, d);
            cam.center() + rot_t * c
        });
        Retargeter::default().solve(&world)
    };
    let mut out = Vec::new();
    for torso_flip in [false, true] {
        for mask in 0..16usize {
            let mut sg = base;
            if torso_flip {
                for q in [J::L_SHOULDER, J::R_SHOULDER, J::L_HIP, J::R_HIP, J::THORAX, J::HEAD] {
                    sg[q] = -sg[q];
                }
            }
            for (c, (a, b, _)) in LIMB_CHAINS.iter().enumerate() {
                if mask >> c & 1 == 1 {
                    sg[*a] = -sg[*a];
                    sg[*b] = -sg[*b];
                }
            }
            let mut p = to_pose(&sg);
            // Inside the limits (clamped: a mirrored limb may reach past them).
            for (v, d) in p.iter_mut().zip(body::POSE_TABLE) {
                *v = if v.is_finite() { v.clamp(d.lower, d.upper) } else { 0.0f32.clamp(d.lower, d.upper) };
            }
            out.push(p);
        }
    }
    out
}

/// Levenberg–Marquardt iterations of the start's refinement in the camera.
pub const START_REFINE_ITERATIONS: usize = 30;
/// The refinement's pull of every angle towards the lifted one, pixels per radian.
pub const START_PULL_PX_PER_RAD: f32 = 20.0;
/// The largest trajectory smoothing half-width, frames (the smoothing costs
/// grow with its square).
pub const MAX_SMOOTH: usize = 30;

/// The tracker's starting hypotheses from one frame's 2D joints in a known
/// camera: every depth-sign alternative of the lifting, each refined in
/// the camera ([`refine_in_camera`]).
pub fn start_hypotheses(frame: &Frame2d, shape: &BodyShape, cam: &crate::camera::PinholeCamera) -> Vec<Pose> {
    initial_hypotheses(frame, shape, cam)
        .iter()
        .map(|h| refine_in_camera(h, frame, shape, cam, START_REFINE_ITERATIONS, START_PULL_PX_PER_RAD))
        .collect()
}

/// Refines a pose in a known camera so that its joints fall on the 2D
/// joints: Levenberg–Marquardt on the reprojection error (pixels, each
/// joint by its confidence) with a weak pull of every angle towards the
/// start (`pull_px_per_rad`), so that a limb settles where it is rather
/// than flipping through the image plane to its mirror image. The scaled
/// orthographic lifting ignores perspective and assumes the generic
/// lengths; this takes up what that leaves. Stays within the limits.
pub fn refine_in_camera(
    start: &Pose,
    frame: &Frame2d,
    shape: &BodyShape,
    cam: &crate::camera::PinholeCamera,
    iterations: usize,
    pull_px_per_rad: f32,
) -> Pose {
    use crate::body::{forward_kinematics, POSE_DIM};
    let residuals = |p: &Pose| -> Vec<f64> {
        let j = forward_kinematics(shape, p).joints;
        let mut r = Vec::with_capacity(2 * NUM_JOINTS + POSE_DIM);
        for q in 0..NUM_JOINTS {
            let c = frame.confidence[q].clamp(0.0, 1.0) as f64;
            match cam.project(j[q]) {
                Some(uv) => {
                    r.push(c * (uv.x - frame.joints[q].x) as f64);
                    r.push(c * (uv.y - frame.joints[q].y) as f64);
                }
                None => {
                    r.push(c * 1e3);
                    r.push(c * 1e3);
                }
            }
        }
        for k in 3..POSE_DIM {
            let mut d = p[k] - start[k];
            if k == crate::body::Dof::RootYaw as usize {
                d = crate::math::wrap_angle(d);
            }
            r.push((pull_px_per_rad * d) as f64);
        }
        r
    };
    let cost = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    let mut p = *start;
    let mut r = residuals(&p);
    let mut c = cost(&r);
    let mut mu = 1e-2f64;
    for _ in 0..iterations {
        // Numeric Jacobian (forward differences).
        let m = r.len();
        let mut jac = vec![0.0f64; m * POSE_DIM];
        for k in 0..POSE_DIM {
            let h = 1e-3;
            let mut q = p;
            q[k] += h;
            let rq = residuals(&q);
            for i in 0..m {
                jac[i * POSE_DIM + k] = (rq[i] - r[i]) / h as f64;
            }
        }
        let mut jtj = vec![0.0f64; POSE_DIM * POSE_DIM];
        let mut jtr = vec![0.0f64; POSE_DIM];
        for i in 0..m {
            for a in 0..POSE_DIM {
                let ja = jac[i * POSE_DIM + a];
                if ja == 0.0 {
                    continue;
                }
                jtr[a] -= ja * r[i];
                for b in 0..POSE_DIM {
                    jtj[a * POSE_DIM + b] += ja * jac[i * POSE_DIM + b];
                }
            }
        }
        let mut improved = false;
        for _ in 0..6 {
            let mut a = jtj.clone();
            for k in 0..POSE_DIM {
                a[k * POSE_DIM + k] += mu * (1.0 + jtj[k * POSE_DIM + k]);
            }
            let Some(step) = crate::math::linalg::solve_spd(&a, &jtr) else {
                mu *= 10.0;
                continue;
            };
            let mut q = p;
            for k in 0..POSE_DIM {
                q[k] += step[k] as f32;
            }
            crate::body::enforce_limits(&mut q);
            let rq = residuals(&q);
            let cq = cost(&rq);
            if cq < c {
                p = q;
                r = rq;
                c = cq;
                mu = (mu * 0.3).max(1e-6);
                improved = true;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    p
}

impl Lifted {
    /// A lifting's poses.json: the lifted joints, the 2D they came from.
    pub fn to_poses_file(&self, frames: &[Frame2d], shape: &BodyShape, fps: f32) -> crate::formats::PosesFile {
        let frames = self
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| crate::formats::PoseFrame {
                index: k,
                joints3d_mm: j.iter().map(|p| (*p * 1000.0).to_array()).collect(),
                joints2d_px: frames[k].joints.iter().map(|p| Some([p.x, p.y])).collect(),
                pose: self.poses[k].to_vec(),
                scale_px_per_m: Some(self.scale[k]),
                depth_signs: Some(self.signs[k].to_vec()),
                ambiguous: Some(self.ambiguous[k]),
                ..crate::formats::PoseFrame::of_pose(k, shape, &self.poses[k], |_| None)
            })
            .collect();
        crate::formats::PosesFile {
            fps,
            joint_names: crate::body::JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
            backend: "lift".into(),
            particles: 0,
            shape: Some(shape.clone()),
            frames,
        }
    }
}
