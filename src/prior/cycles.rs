//! Walking features, cycle length and cycle segmentation (Ormoneit,
//! Sidenbladh, Black & Hastie: detect the period, cut the capture into
//! cycles, align them on a common phase).
//!
//! A frame's *features* have the pose's layout, except that the root's
//! absolute place and heading (which a cycle does not repeat) are replaced
//! by the step to the next frame in the body's own frame: entry 0 the step
//! forward, 2 the step sideways, 3 the turn; entry 1 (height), 4–5 (pitch,
//! roll) and the joint angles are the pose's own.

use crate::body::{rot_y, Dof, Pose, POSE_DIM};
use crate::math::wrap_angle;
use glam::Vec3;

/// Feature entry: the step along the body's facing direction (m per frame).
pub(crate) const F_FORWARD: usize = Dof::RootTx as usize;
/// Feature entry: the step to the body's side (m per frame).
pub(crate) const F_SIDE: usize = Dof::RootTz as usize;
/// Feature entry: the turn about the vertical (rad per frame).
pub(crate) const F_TURN: usize = Dof::RootYaw as usize;
/// The step entries (moved by the phase rate); the others are poses.
pub(crate) const STEP_ENTRIES: [usize; 3] = [F_FORWARD, F_SIDE, F_TURN];
/// First entry of the angles (pitch onwards).
pub(crate) const SHAPE_FROM: usize = Dof::RootPitch as usize;
/// The entries compared when looking for the gait's repetition: the legs'
/// swings and bends (arms, torso and twists vary more from cycle to cycle
/// in real capture than the legs do).
pub(crate) const GAIT_ENTRIES: [usize; 6] = [
    Dof::LHipSwingX as usize,
    Dof::LHipSwingZ as usize,
    Dof::LKneeFlex as usize,
    Dof::RHipSwingX as usize,
    Dof::RHipSwingZ as usize,
    Dof::RKneeFlex as usize,
];

/// The step from `a` to `b` in `a`'s heading frame: (forward, side, turn).
pub(crate) fn body_step(a: &Pose, b: &Pose) -> (f32, f32, f32) {
    let yaw = a[Dof::RootYaw as usize];
    let d = Vec3::new(b[0] - a[0], 0.0, b[2] - a[2]);
    let local = rot_y(yaw).transpose() * d;
    (local.z, local.x, wrap_angle(b[Dof::RootYaw as usize] - yaw))
}

/// Moves `pose`'s root on by a step given in its heading frame.
pub(crate) fn apply_step(pose: &mut Pose, forward: f32, side: f32, turn: f32) {
    let yaw = pose[Dof::RootYaw as usize];
    let d = rot_y(yaw) * Vec3::new(side, 0.0, forward);
    pose[0] += d.x;
    pose[2] += d.z;
    pose[Dof::RootYaw as usize] = wrap_angle(yaw + turn);
}

/// Features of every frame but the last (whose step is unknown).
pub fn features(poses: &[Pose]) -> Vec<Pose> {
    poses
        .windows(2)
        .map(|w| {
            let mut f = w[0];
            let (fw, sd, tn) = body_step(&w[0], &w[1]);
            f[F_FORWARD] = fw;
            f[F_SIDE] = sd;
            f[F_TURN] = tn;
            f
        })
        .collect()
}

/// Squared distance of two frames' gaits (the legs' angles).
pub(crate) fn shape_dist2(a: &Pose, b: &Pose) -> f32 {
    GAIT_ENTRIES.iter().map(|&k| (a[k] - b[k]).powi(2)).sum()
}

/// Total variance of the shape entries over a sequence (floored).
fn shape_variance(x: &[Pose]) -> f32 {
    let n = x.len().max(1) as f32;
    let mut v = 0.0;
    for k in GAIT_ENTRIES {
        let m: f32 = x.iter().map(|p| p[k]).sum::<f32>() / n;
        v += x.iter().map(|p| (p[k] - m).powi(2)).sum::<f32>() / n;
    }
    v.max(1e-9)
}

/// The normalised self-difference at lag `lag`: mean ‖x(t+lag) − x(t)‖²
/// over 2 × the total variance (0 for a perfectly periodic signal, about
/// 1 for unrelated frames).
pub(crate) fn lag_difference(x: &[Pose], lag: usize) -> f32 {
    if lag == 0 || lag >= x.len() {
        return f32::INFINITY;
    }
    let n = x.len() - lag;
    let s: f32 = (0..n).map(|t| shape_dist2(&x[t + lag], &x[t])).sum();
    s / n as f32 / (2.0 * shape_variance(x))
}

/// The found period: its length in frames (refined between frames) and
/// how well the motion repeats at it (the normalised self-difference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Period {
    pub frames: f32,
    pub score: f32,
}

/// Finds the cycle length of a sequence among lags `min..=max` frames: the
/// shortest lag at a local minimum of the self-difference that is nearly as
/// good as the best one (so that two cycles are not taken for one), refined
/// by a parabola through its neighbours. `None` when nothing repeats
/// (score above 0.35) or the sequence holds fewer than two such cycles.
pub(crate) fn detect_period(x: &[Pose], min: usize, max: usize) -> Option<Period> {
    let max = max.min(x.len() / 2);
    if min < 2 || max <= min {
        return None;
    }
    let d: Vec<f32> =
        (0..=max + 1).map(|l| if l >= min.saturating_sub(1) { lag_difference(x, l) } else { f32::INFINITY }).collect();
    let best = (min..=max).map(|l| d[l]).fold(f32::INFINITY, f32::min);
    if !(best <= 0.35) {
        return None;
    }
    let lag = (min..=max).find(|&l| d[l] <= d[l - 1] && d[l] <= d[l + 1] && d[l] <= 1.5 * best + 0.02)?;
    let (a, b, c) = (d[lag - 1], d[lag], d[lag + 1]);
    let denom = a - 2.0 * b + c;
    let shift =
        if a.is_finite() && c.is_finite() && denom > 1e-12 { (0.5 * (a - c) / denom).clamp(-0.5, 0.5) } else { 0.0 };
    Some(Period { frames: lag as f32 + shift, score: b })
}

/// One cycle found in a sequence: frames `start .. start + frames`, and how
/// closely its end matches the reference pose it starts from (normalised).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    pub start: usize,
    pub frames: usize,
    pub mismatch: f32,
}

/// Cuts a sequence into cycles of about `period` frames. Every cycle starts
/// where the motion comes back to one reference frame (the frame that best
/// repeats itself a period later): the boundaries are the local minima of
/// the distance to it that are close enough (under 0.15 of the signal's
/// spread) within a third of a period on both sides, and two boundaries
/// 0.7–1.4 periods apart make a cycle. Stops,
/// turns or anything else that does not repeat make no cycle.
pub fn segment(x: &[Pose], period: f32) -> Vec<Cycle> {
    let p = period.round() as usize;
    if p < 2 || x.len() <= p {
        return Vec::new();
    }
    let var = 2.0 * shape_variance(x);
    let reference = (0..x.len() - p)
        .min_by(|&a, &b| shape_dist2(&x[a + p], &x[a]).total_cmp(&shape_dist2(&x[b + p], &x[b])))
        .unwrap();
    let dist: Vec<f32> = x.iter().map(|f| shape_dist2(f, &x[reference]) / var).collect();
    let half = (p / 3).max(1);
    let mut bounds = Vec::new();
    // Only where the whole neighbourhood is in the sequence: a minimum
    // cut off by its start or end is not known to be one.
    for t in half..x.len().saturating_sub(half) {
        let (lo, hi) = (t - half, t + half);
        let is_min = (lo..=hi).all(|u| dist[t] < dist[u] || (dist[t] == dist[u] && u >= t));
        if is_min && dist[t] < 0.15 {
            bounds.push(t);
        }
    }
    let mut out = Vec::new();
    for w in bounds.windows(2) {
        let len = w[1] - w[0];
        if (len as f32) >= 0.7 * period && (len as f32) <= 1.4 * period {
            out.push(Cycle { start: w[0], frames: len, mismatch: dist[w[1]] });
        }
    }
    out
}

/// A looped clip (one cycle whose last frame is its first again) repeated
/// `times` times: the shape repeats, the root moves on by each cycle's step.
pub fn unroll_loop(poses: &[Pose], times: usize) -> Vec<Pose> {
    let period = poses.len().saturating_sub(1).max(1);
    let mut out: Vec<Pose> = Vec::with_capacity(period * times + 1);
    out.push(poses[0]);
    for i in 1..=period * times {
        let a = poses[(i - 1) % period];
        let b = poses[((i - 1) % period) + 1];
        let (fw, sd, tn) = body_step(&a, &b);
        let mut next = b;
        let mut prev = *out.last().unwrap();
        apply_step(&mut prev, fw, sd, tn);
        next[0] = prev[0];
        next[2] = prev[2];
        next[Dof::RootYaw as usize] = prev[Dof::RootYaw as usize];
        out.push(next);
    }
    out
}

/// A cycle resampled at `phases` equally spaced phases: per phase, the
/// features (steps scaled to a whole cycle's worth: per-frame step × cycle
/// length) and which were observed. `start` may be negative and the end
/// may run past the data (a partial cycle at a sequence's ends): those
/// phases are marked missing.
pub(crate) fn resample_cycle(f: &[Pose], start: f32, frames: f32, phases: usize) -> (Vec<Pose>, Vec<bool>) {
    let mut vals = Vec::with_capacity(phases);
    let mut seen = Vec::with_capacity(phases);
    for j in 0..phases {
        let s = start + j as f32 * frames / phases as f32;
        let k = s.floor();
        if k < 0.0 || (k as usize) + 1 >= f.len() + usize::from(s == k) {
            vals.push([0.0; POSE_DIM]);
            seen.push(false);
            continue;
        }
        let k = k as usize;
        let t = s - k as f32;
        let a = f[k];
        let b = if t > 0.0 { f[k + 1] } else { a };
        let mut v = [0.0; POSE_DIM];
        for d in 0..POSE_DIM {
            v[d] = a[d] + t * (b[d] - a[d]);
        }
        for d in STEP_ENTRIES {
            v[d] *= frames;
        }
        vals.push(v);
        seen.push(true);
    }
    (vals, seen)
}
