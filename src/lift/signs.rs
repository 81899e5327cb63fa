//! The depth signs: costs of a sign hypothesis (limits, splay or pose prior, interpenetration, acceleration) and the second-order Viterbi that chooses them over a sequence.

use super::{build, Frame2d};
use crate::body::{self, joint as J, Pose, JOINT_PARENT, NUM_JOINTS};
use crate::mocap::retarget::Retargeter;
use glam::Vec3;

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

/// The torso as a capsule round the pelvis–thorax axis, metres of radius.
const TORSO_RADIUS_M: f32 = 0.12;
/// How close a point of one leg may come to the other leg's axis: two legs
/// of 6 cm radius touch when their axes are 12 cm apart.
const LEG_CONTACT_M: f32 = 0.12;

/// Interpenetration, metres × 10: an arm's elbow, forearm and wrist within
/// [`TORSO_RADIUS_M`] of the torso's axis, a leg's knee, shin and ankle
/// within [`LEG_CONTACT_M`] of the other leg's thigh or shin. A limb
/// mirrored through the image plane often passes through the body; a real
/// one does not.
fn collision_cost(j: &[Vec3; NUM_JOINTS], chain: usize) -> f32 {
    let (a, b, _) = LIMB_CHAINS[chain];
    let pts = [j[a], 0.5 * (j[a] + j[b]), j[b]];
    let pen = |p: Vec3, x: Vec3, y: Vec3, r: f32| (r - seg_dist(p, x, y)).max(0.0);
    let mut c = 0.0;
    for p in pts {
        c += if chain < 2 {
            pen(p, j[J::PELVIS], j[J::THORAX], TORSO_RADIUS_M)
        } else {
            let (h, k, an) =
                if chain == 2 { (J::R_HIP, J::R_KNEE, J::R_ANKLE) } else { (J::L_HIP, J::L_KNEE, J::L_ANKLE) };
            pen(p, j[h], j[k], LEG_CONTACT_M).max(pen(p, j[k], j[an], LEG_CONTACT_M))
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
pub(crate) const LIMB_CHAINS: [(usize, usize, [usize; 4]); 4] = [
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
pub(super) fn choose_all_signs(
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
