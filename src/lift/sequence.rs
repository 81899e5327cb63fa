//! Lifting a whole sequence: missing joints filled, scale, depths and signs per frame, the temporal filter between key frames (eq. 5) and trajectory smoothing.

use super::{
    build, choose_all_signs, frame_scale, relative_depths, segment_lengths, Frame2d, LiftOptions, Lifted,
    ADAPT_PSEUDO_FRAMES,
};
use crate::body::{Pose, JOINT_PARENT, NUM_JOINTS};
use crate::mocap::retarget::Retargeter;
use glam::{Vec2, Vec3};

/// Fills missing joints (confidence 0) by linear interpolation in time,
/// or, where a joint is never seen, at its parent.
pub(crate) fn fill_missing(frames: &mut [Frame2d]) {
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
pub(crate) fn smooth_trajectories(joints: &[[Vec3; NUM_JOINTS]], h: usize) -> Vec<[Vec3; NUM_JOINTS]> {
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
