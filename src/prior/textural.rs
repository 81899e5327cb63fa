//! The implicit empirical ("textural") motion model (the seed talk's "Key
//! Idea #3"; Sidenbladh, Black & Sigal, "Implicit probabilistic models of
//! human motion for synthesis and tracking", ECCV 2002).
//!
//! Every window of `n` consecutive training frames (the newest frame's
//! angles and the angular velocities before it) is projected onto a
//! low-dimensional linear model (PCA), and the coefficients go into a
//! k-d tree. On-line, a particle's last frames are projected the same way,
//! the `k` best approximate matches are found in logarithmic time, and the
//! next pose is sampled from what followed them in the capture: one match
//! drawn at random, its step applied to the particle, plus a little noise.
//! A particle with fewer than `n` frames of history is matched by a model
//! of the windows as long as the history it has (one per length).

use super::cycles::{self, apply_step, F_FORWARD, F_SIDE, F_TURN, SHAPE_FROM, STEP_ENTRIES};
use super::kdtree::KdTree;
use super::{MotionPrior, Particle, OLDER};
use crate::body::enforce_limits;
use crate::body::{Pose, POSE_DIM};
use crate::error::{Error, Result};
use crate::math::linalg::sym_eigen;
use crate::random::normal;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Longest window a particle's history allows (the current pose and `OLDER + 1` before it).
pub const MAX_WINDOW: usize = OLDER + 2;
/// Angles per frame in a window (pitch, roll and the joints).
const ANGLES: usize = POSE_DIM - SHAPE_FROM;
/// Leaves the approximate search examines.
pub const SEARCH_LEAVES: usize = 24;

/// How to learn the textural model.
#[derive(Debug, Clone)]
pub struct TexturalOptions {
    pub fps: f32,
    /// Frames per window (at most [`MAX_WINDOW`]).
    pub window: usize,
    /// Coefficients kept per window.
    pub dims: usize,
    /// Matches a step is drawn from.
    pub k: usize,
    /// Noise inflation over the learned σ.
    pub inflate: f32,
}

impl Default for TexturalOptions {
    fn default() -> Self {
        TexturalOptions { fps: 30.0, window: 3, dims: 16, k: 8, inflate: 1.5 }
    }
}

/// The windows of one length: the linear model and every training window's
/// coefficients, with the step that followed it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Level {
    pub frames: usize,
    pub mean: Vec<f32>,
    pub components: Vec<Vec<f32>>,
    /// Coefficients, one row of `components.len()` per window.
    pub coords: Vec<f32>,
    /// The step after each window, in feature layout (see [`cycles`]).
    pub next: Vec<Pose>,
}

/// The learned model (what is written to disk).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TexturalModel {
    pub fps: f32,
    pub window: usize,
    pub k: usize,
    /// Weight of an angular velocity against an angle in a window.
    pub velocity_weight: f32,
    pub levels: Vec<Level>,
    /// Noise σ per entry added to a drawn step.
    pub sigma: Vec<f32>,
}

/// The model with its search trees, ready to propose.
pub struct TexturalPrior {
    pub model: TexturalModel,
    trees: Vec<KdTree>,
}

/// The raw window vector of a history (newest last; `frames` of them used).
fn window_vector(hist: &[Pose], frames: usize, vw: f32) -> Vec<f32> {
    let h = &hist[hist.len() - frames..];
    let cur = h[frames - 1];
    let mut v = Vec::with_capacity(ANGLES * frames);
    v.extend_from_slice(&cur[SHAPE_FROM..]);
    for j in (1..frames).rev() {
        for k in SHAPE_FROM..POSE_DIM {
            v.push(vw * (h[j][k] - h[j - 1][k]));
        }
    }
    v
}

fn project(v: &[f32], mean: &[f32], comps: &[Vec<f32>]) -> Vec<f32> {
    comps.iter().map(|c| c.iter().zip(v).zip(mean).map(|((a, x), m)| a * (x - m)).sum()).collect()
}

/// The step from `a` to `b` in feature layout: pose entries as differences,
/// the root's as a step in `a`'s heading frame.
fn step_between(a: &Pose, b: &Pose) -> Pose {
    let mut s = [0.0; POSE_DIM];
    for k in 0..POSE_DIM {
        s[k] = b[k] - a[k];
    }
    let (fw, sd, tn) = cycles::body_step(a, b);
    s[F_FORWARD] = fw;
    s[F_SIDE] = sd;
    s[F_TURN] = tn;
    s
}

/// `pose` moved on by a step in feature layout.
fn apply(pose: &Pose, step: &Pose) -> Pose {
    let mut p = *pose;
    for k in 0..POSE_DIM {
        if !STEP_ENTRIES.contains(&k) {
            p[k] += step[k];
        }
    }
    apply_step(&mut p, step[F_FORWARD], step[F_SIDE], step[F_TURN]);
    p
}

impl TexturalModel {
    /// Learns the model from sequences of poses at `opts.fps` (a looped
    /// clip unrolled first by the caller).
    pub fn learn(seqs: &[Vec<Pose>], opts: &TexturalOptions) -> Result<TexturalModel> {
        let n = opts.window.clamp(1, MAX_WINDOW);
        // Velocity weight: angles and velocities count alike overall.
        let (mut va, mut vv, mut ca, mut cv) = (0.0f64, 0.0f64, 0usize, 0usize);
        for s in seqs {
            for w in s.windows(2) {
                for k in SHAPE_FROM..POSE_DIM {
                    va += (w[1][k] as f64).powi(2);
                    vv += ((w[1][k] - w[0][k]) as f64).powi(2);
                }
                ca += 1;
                cv += 1;
            }
        }
        if ca == 0 {
            return Err(Error::Invalid("the textural model needs clips of two frames at least".into()));
        }
        let vw = ((va / ca as f64) / (vv / cv as f64).max(1e-12)).sqrt().min(50.0) as f32 * 0.5;
        let mut levels = Vec::new();
        let mut origin_n: Vec<(usize, usize)> = Vec::new();
        for frames in 1..=n {
            let mut raw = Vec::new();
            let mut next = Vec::new();
            let mut origin = Vec::new();
            for (si, s) in seqs.iter().enumerate() {
                for t in frames - 1..s.len().saturating_sub(1) {
                    raw.push(window_vector(&s[..=t], frames, vw));
                    next.push(step_between(&s[t], &s[t + 1]));
                    origin.push((si, t));
                }
            }
            if raw.len() < 2 {
                return Err(Error::Invalid(format!("the textural model needs more than {frames} frames of capture")));
            }
            let dim = raw[0].len();
            let cnt = raw.len() as f64;
            let mean: Vec<f64> = (0..dim).map(|k| raw.iter().map(|v| v[k] as f64).sum::<f64>() / cnt).collect();
            let mut cov = vec![0.0f64; dim * dim];
            for v in &raw {
                for i in 0..dim {
                    let a = v[i] as f64 - mean[i];
                    for j in 0..=i {
                        cov[i * dim + j] += a * (v[j] as f64 - mean[j]) / cnt;
                    }
                }
            }
            for i in 0..dim {
                for j in 0..i {
                    cov[j * dim + i] = cov[i * dim + j];
                }
            }
            let (_vals, vecs) = sym_eigen(&cov, dim);
            let keep = opts.dims.min(dim);
            let components: Vec<Vec<f32>> =
                vecs.iter().take(keep).map(|v| v.iter().map(|&x| x as f32).collect()).collect();
            let mean: Vec<f32> = mean.iter().map(|&x| x as f32).collect();
            let coords: Vec<f32> = raw.iter().flat_map(|v| project(v, &mean, &components)).collect();
            levels.push(Level { frames, mean, components, coords, next });
            if frames == n {
                origin_n = origin;
            }
        }
        let mut model = TexturalModel {
            fps: opts.fps,
            window: n,
            k: opts.k.max(1),
            velocity_weight: vw,
            levels,
            sigma: vec![0.0; POSE_DIM],
        };
        // Noise: how far a window's true step is from the mean step of its
        // matches elsewhere in the capture (its own neighbourhood in time left out).
        let lvl = &model.levels[n - 1];
        let d = lvl.components.len();
        let tree = KdTree::build(lvl.coords.clone(), d);
        let mut sq = [0.0f64; POSE_DIM];
        let mut cnt = 0usize;
        for (i, &(si, t)) in origin_n.iter().enumerate() {
            let q = &lvl.coords[i * d..(i + 1) * d];
            let found = tree.knn(q, model.k + 2 * n + 3, None);
            let others: Vec<usize> = found
                .iter()
                .map(|x| x.1)
                .filter(|&j| origin_n[j].0 != si || origin_n[j].1.abs_diff(t) > n + 1)
                .take(model.k)
                .collect();
            if others.is_empty() {
                continue;
            }
            for k in 0..POSE_DIM {
                let m: f32 = others.iter().map(|&j| lvl.next[j][k]).sum::<f32>() / others.len() as f32;
                sq[k] += ((lvl.next[i][k] - m) as f64).powi(2);
            }
            cnt += 1;
        }
        for k in 0..POSE_DIM {
            let floor = if STEP_ENTRIES.contains(&k) { 0.002 } else { 0.003 };
            model.sigma[k] = (((sq[k] / cnt.max(1) as f64).sqrt() as f32) * opts.inflate).max(floor);
        }
        Ok(model)
    }

    /// Checks a model read from a file.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.window == 0
            || self.window > MAX_WINDOW
            || self.levels.len() != self.window
            || self.sigma.len() != POSE_DIM
        {
            return Err(format!("the textural model needs 1–{MAX_WINDOW} window levels and {POSE_DIM} σ"));
        }
        for (i, l) in self.levels.iter().enumerate() {
            let dim = ANGLES * (i + 1);
            let d = l.components.len();
            if l.frames != i + 1
                || l.mean.len() != dim
                || d == 0
                || l.components.iter().any(|c| c.len() != dim)
                || l.coords.len() != d * l.next.len()
                || l.next.is_empty()
            {
                return Err(format!("the textural model's level {} has inconsistent sizes", i + 1));
            }
        }
        let windows = self.levels.last().map(|l| l.next.len()).unwrap_or(0);
        if self.k == 0 || self.k > windows {
            return Err(format!("the textural model's k is {}, not 1 to its {windows} windows", self.k));
        }
        Ok(())
    }
}

impl TexturalPrior {
    /// Builds the search trees of a model.
    pub fn new(model: TexturalModel) -> TexturalPrior {
        let trees = model.levels.iter().map(|l| KdTree::build(l.coords.clone(), l.components.len())).collect();
        TexturalPrior { model, trees }
    }

    /// The matches of a history (newest last): indices into the level
    /// of the history's length, nearest first, and that level.
    pub fn matches(&self, hist: &[Pose]) -> (usize, Vec<usize>) {
        let frames = hist.len().min(self.model.window).max(1);
        let lvl = &self.model.levels[frames - 1];
        let v = window_vector(hist, frames, self.model.velocity_weight);
        let q = project(&v, &lvl.mean, &lvl.components);
        let found = self.trees[frames - 1].knn(&q, self.model.k, Some(SEARCH_LEAVES));
        (frames - 1, found.into_iter().map(|x| x.1).collect())
    }
}

impl MotionPrior for TexturalPrior {
    fn propose(&self, p: &Particle, spread: f32, rng: &mut dyn rand::Rng) -> Particle {
        let hist = p.history();
        let (lvl, found) = self.matches(&hist);
        let mut step = self.model.levels[lvl].next[found[rng.random_range(0..found.len())]];
        for k in 0..POSE_DIM {
            step[k] += spread * self.model.sigma[k] * normal(rng);
        }
        let mut next = apply(&p.pose, &step);
        enforce_limits(&mut next);
        p.advanced(next)
    }

    fn predict(&self, history: &[Pose]) -> Pose {
        let (lvl, found) = self.matches(history);
        let mut step = [0.0f32; POSE_DIM];
        for &j in &found {
            for k in 0..POSE_DIM {
                step[k] += self.model.levels[lvl].next[j][k] / found.len() as f32;
            }
        }
        let mut next = apply(history.last().expect("a history"), &step);
        enforce_limits(&mut next);
        next
    }

    fn name(&self) -> &'static str {
        "textural"
    }
}
