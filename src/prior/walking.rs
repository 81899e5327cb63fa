//! The learned cyclic walking model (the seed talk's "Learning Temporal
//! Models" and "Temporal Model: Walking"; Ormoneit, Sidenbladh, Black &
//! Hastie; Sidenbladh, Black & Fleet, ECCV 2000).
//!
//! Cycles found in walking capture are resampled on a common phase and
//! summarised by a mean curve and principal basis curves (the iterative
//! Fourier-domain SVD of [`super::fourier_svd`]). A walker's state is
//! `[c, ψ, ψ̇, position, heading]`: the basis coefficients `c`, the phase
//! ψ (in cycles) and its rate ψ̇ (cycles per frame), and the root's place
//! and heading, which the curve's step entries move on. The dynamics are
//! the slide's: `c ← c + N(0, σ_c·√λ)`, `ψ ← ψ + ψ̇ + N(σ_ψ)`,
//! `ψ̇ ← ψ̇ + N(σ_ψ̇)`, the root moved by the curve's step rotated into the
//! heading, the heading turned by the curve's turn. A pose's departure
//! from the curve (what the basis cannot say) is carried on with the
//! learned per-entry persistence ρ and innovation σ, so the prior follows a
//! walker whose gait differs from the training subjects'.

use super::cycles::{self, apply_step, Cycle, Period, F_FORWARD, F_SIDE, F_TURN, STEP_ENTRIES};
use super::fourier_svd::{self, CycleCurve};
use super::{MotionPrior, Particle, STATE_LEN};
use crate::body::enforce_limits;
use crate::body::{BodyShape, Dof, Pose, POSE_DIM};
use crate::error::{Error, Result};
use crate::math::linalg::solve_spd;
use crate::random::normal;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// The residual variance a state fit assumes, in the weighted space (a
/// pose departs from the curve by half an entry's spread).
const FIT_NOISE: f64 = 0.25;

/// The most frames of a history the walking state is fitted to (the newest).
const FIT_WINDOW: usize = 12;

/// The frame rate the walker's random walks (its coefficients, phase and
/// rate) have their steps chosen at.
const RANDOM_WALK_FPS: f32 = 30.0;

/// The root's height: the walker's level. Where a walker stands says
/// where the camera is and how tall the walker is, not how it walks (a
/// camera that neither a calibration nor the keypoints placed sits at the
/// origin with its own axes, the ground somewhere below it; the capture's
/// ground is at height 0), so the curve gives only its change from frame
/// to frame and each walker keeps its own level: its departure from the
/// curve carried on whole, and its fit to a history blind to a constant
/// offset. (The root's pitch and roll were tried here too and are not:
/// the rendered demo walk went 46.9 → 66.5 mm.)
pub(crate) const LEVEL_ENTRIES: [usize; 1] = [Dof::RootTy as usize];

/// Where the camera is not placed, the time constant (seconds) with which a
/// walker's sideways step, past the curve's, carries on: a crab angle
/// between the way it faces and the way it goes, kept rather than pulled
/// back within the capture's ~0.4 s. A walker's facing is what a side
/// view's keypoints and image tell least of (a detector's shoulders and
/// hips of a small figure in profile put it 42–54° off its path on the
/// real walkers of `assets/real-walker.sh`), its path across the image
/// what they tell best; with the facing alone to steer its steps it
/// walked off its path and turned back past it. Chosen among 2 s, 10 s and
/// for ever on two real walkers; measured on two more and on rendered
/// walks ("A real walker", README). Where a calibration or the keypoints
/// place the camera the capture's persistence stands (in the render's own
/// camera it cost the rendered walks 3–7 mm).
pub const UNPLACED_SIDE_STEP_TAU_S: f32 = 10.0;

/// Where the camera is not placed, the range of the camera's downward
/// tilt (degrees) that a walker's ground slope is drawn from, one guess a
/// particle. The camera's axes are then the world's: a ground that the
/// camera looks down on at θ rises tan θ metres per metre of depth in
/// them, so that a walker coming towards such a camera sinks in them as it
/// comes (a raised camera's walker, coming nearer, moves down the image).
/// Each walker's height follows its own slope over its steps in depth;
/// the image chooses among the guesses. From looking 10° up to a steep
/// 50° down; fixed before any track ran with it.
pub const UNPLACED_TILT_DEG: (f32, f32) = (-10.0, 50.0);
/// How far a particle's ground slope wanders per frame (at
/// [`RANDOM_WALK_FPS`]), so that the cloud keeps guesses near the one the
/// image has chosen.
const SLOPE_WALK: f32 = 0.01;

/// Most basis curves a particle's state holds (its state is ψ, ψ̇, c and the ground's slope).
pub const MAX_RANK: usize = STATE_LEN - 3;
/// The most Fourier harmonics a walking model may keep (the curve's
/// basis is evaluated into a fixed buffer of `2·MAX_HARMONICS + 1`).
pub const MAX_HARMONICS: usize = 31;

/// How to learn the walking model.
#[derive(Debug, Clone)]
pub struct WalkingOptions {
    /// Frame rate the model runs at.
    pub fps: f32,
    /// Phases per resampled cycle.
    pub phases: usize,
    /// Fourier harmonics kept per entry.
    pub harmonics: usize,
    /// Basis curves kept (at most [`MAX_RANK`], and fewer than the cycles).
    pub rank: usize,
    /// Cycle lengths searched, in seconds.
    pub period_s: (f32, f32),
    /// Noise inflation over the learned innovation σ (the tracker needs more diffusion).
    pub inflate: f32,
}

impl Default for WalkingOptions {
    fn default() -> Self {
        WalkingOptions { fps: 30.0, phases: 32, harmonics: 6, rank: 4, period_s: (0.6, 2.0), inflate: 1.5 }
    }
}

/// A cycle the model was learned from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleInfo {
    pub clip: String,
    /// First frame (at the model's frame rate; negative for a partial cycle cut by the clip's start).
    pub start: f32,
    pub frames: f32,
    /// Fraction of its phases the clip covers (1 for a whole cycle).
    pub observed: f32,
}

/// What the cycle search found in one sequence.
#[derive(Debug, Clone)]
pub struct ClipCycles {
    pub period: Option<Period>,
    pub cycles: Vec<Cycle>,
    /// The sequence's features (the unrolled loop for a looped clip).
    pub features: Vec<Pose>,
}

/// Finds the cycles of a sequence of poses at `fps`. A looped clip (one
/// cycle) is unrolled four times first, so that its period can be found
/// the same way as a long capture's.
pub fn find_cycles(poses: &[Pose], looped: bool, fps: f32, period_s: (f32, f32)) -> ClipCycles {
    let seq = if looped { cycles::unroll_loop(poses, 4) } else { poses.to_vec() };
    let features = cycles::features(&seq);
    let min = (period_s.0 * fps).floor().max(2.0) as usize;
    let max = (period_s.1 * fps).ceil() as usize;
    let mut period = cycles::detect_period(&features, min, max);
    if period.is_none() && features.len() > 4 * max {
        // Long real capture walks, stops and turns: look for the period in
        // windows of about three cycles and take the median of those found.
        let win = 2 * max;
        let mut found: Vec<Period> = (0..=features.len() - win)
            .step_by(max / 2)
            .filter_map(|s| cycles::detect_period(&features[s..s + win], min, max))
            .collect();
        if found.len() >= 2 {
            found.sort_by(|a, b| a.frames.total_cmp(&b.frames));
            period = Some(found[found.len() / 2]);
        }
    }
    let cycles = period.map(|p| cycles::segment(&features, p.frames)).unwrap_or_default();
    ClipCycles { period, cycles, features }
}

/// The learned walking model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkingModel {
    pub fps: f32,
    pub phases: usize,
    pub harmonics: usize,
    /// The mean cycle length (frames at `fps`).
    pub period_frames: f32,
    /// Each feature entry's weight in the space the SVD ran in (1/σ over the training frames).
    pub weight: Vec<f32>,
    /// Mean curve and basis curves: Fourier coefficients, harmonic-major, weighted.
    pub mean: Vec<f32>,
    pub components: Vec<Vec<f32>>,
    /// The cycles' variance along each basis curve.
    pub variances: Vec<f32>,
    /// Per entry: persistence of a pose's departure from the curve, and the innovation σ.
    pub rho: Vec<f32>,
    pub sigma: Vec<f32>,
    /// Random walk of the coefficients per frame, as a fraction of their spread.
    pub sigma_coeff: f32,
    /// Noise of the phase (cycles per frame) and of its rate (cycles per frame²).
    pub sigma_phase: f32,
    pub sigma_rate: f32,
    /// The first walking clip's body (the generator's skeleton).
    pub shape: BodyShape,
    pub cycles: Vec<CycleInfo>,
    /// Iterations of the Fourier-domain SVD and its last change.
    pub iterations: usize,
    pub last_change: f32,
    /// The track's ground is not known (a camera neither a calibration nor
    /// the keypoints placed: its axes are the world's, the ground somewhere
    /// below and tilted): the walker's height then keeps its last step's
    /// departure from the curve's, as the forward step does, and its
    /// sideways step's departure is carried on with the time constant
    /// [`UNPLACED_SIDE_STEP_TAU_S`] (see [`advance`](Self::advance)). Set
    /// by the track, not learned.
    #[serde(skip)]
    pub ground_unseen: bool,
}

/// The walking state of a particle: phase (cycles), rate (cycles per
/// frame), coefficients, and where the camera is not placed the ground's
/// slope in the camera's axes (metres of height per metre of depth; 0 on
/// a ground seen level, [`UNPLACED_TILT_DEG`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkState {
    pub phase: f32,
    pub rate: f32,
    pub coeffs: [f32; MAX_RANK],
    pub slope: f32,
}

impl WalkState {
    pub fn to_array(&self) -> [f32; STATE_LEN] {
        let mut s = [0.0; STATE_LEN];
        s[0] = self.phase;
        s[1] = self.rate;
        s[2..2 + MAX_RANK].copy_from_slice(&self.coeffs);
        s[2 + MAX_RANK] = self.slope;
        s
    }
    pub fn from_array(s: &[f32; STATE_LEN]) -> WalkState {
        let mut coeffs = [0.0; MAX_RANK];
        coeffs.copy_from_slice(&s[2..2 + MAX_RANK]);
        WalkState { phase: s[0], rate: s[1], coeffs, slope: s[2 + MAX_RANK] }
    }
}

/// One retargeted clip to learn from.
pub struct WalkingClip<'a> {
    pub name: String,
    pub poses: &'a [Pose],
    pub looped: bool,
    pub shape: &'a BodyShape,
}

impl WalkingModel {
    /// Learns the model from walking clips (already at `opts.fps`): finds
    /// their cycles, resamples them (partial cycles at a clip's ends with
    /// their unseen phases missing), runs the iterative SVD and learns the
    /// residual dynamics.
    pub fn learn(clips: &[WalkingClip], opts: &WalkingOptions) -> Result<WalkingModel> {
        let m = opts.phases;
        let d = POSE_DIM;
        if opts.harmonics > MAX_HARMONICS || m <= 2 * opts.harmonics {
            return Err(Error::Invalid(format!(
                "{} harmonics over {m} phases: at most {MAX_HARMONICS}, and fewer than half the phases",
                opts.harmonics
            )));
        }
        // (features, start, frames, clip name) of every cycle.
        let mut found: Vec<(Vec<Pose>, f32, f32, String)> = Vec::new();
        for c in clips {
            if c.looped {
                // One known cycle: the clip itself (its last frame is its first again).
                let feats = cycles::features(&cycles::unroll_loop(c.poses, 2));
                found.push((feats, 0.0, (c.poses.len() - 1) as f32, c.name.clone()));
                continue;
            }
            let cc = find_cycles(c.poses, false, opts.fps, opts.period_s);
            let Some(p) = cc.period else { continue };
            let (Some(first), Some(last)) = (cc.cycles.first(), cc.cycles.last()) else { continue };
            for cy in &cc.cycles {
                found.push((cc.features.clone(), cy.start as f32, cy.frames as f32, c.name.clone()));
            }
            // Partial cycles where the clip starts or ends inside one.
            if first.start as f32 >= 0.4 * p.frames {
                found.push((cc.features.clone(), first.start as f32 - p.frames, p.frames, c.name.clone()));
            }
            let end = (last.start + last.frames) as f32;
            if cc.features.len() as f32 - end >= 0.4 * p.frames {
                found.push((cc.features.clone(), end, p.frames, c.name.clone()));
            }
        }
        if found.len() < 2 {
            return Err(Error::Invalid(format!(
                "the walking model needs at least two cycles; found {} in {} clips",
                found.len(),
                clips.len()
            )));
        }
        let mut curves = Vec::new();
        let mut infos = Vec::new();
        for (f, start, frames, name) in &found {
            let (vals, seen) = cycles::resample_cycle(f, *start, *frames, m);
            let observed = seen.iter().filter(|s| **s).count() as f32 / m as f32;
            curves.push((vals, seen));
            infos.push(CycleInfo { clip: name.clone(), start: *start, frames: *frames, observed });
        }
        // Weights: 1/σ of each entry over every observed phase sample.
        let mut weight = vec![1.0f32; d];
        for k in 0..d {
            let xs: Vec<f32> =
                curves.iter().flat_map(|(v, s)| v.iter().zip(s).filter(|(_, s)| **s).map(move |(p, _)| p[k])).collect();
            let mean = xs.iter().sum::<f32>() / xs.len().max(1) as f32;
            let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / xs.len().max(1) as f32).sqrt();
            weight[k] = 1.0 / sd.max(0.02);
        }
        let data: Vec<CycleCurve> = curves
            .iter()
            .map(|(v, s)| CycleCurve {
                values: v.iter().flat_map(|p| (0..d).map(|k| (p[k] * weight[k]) as f64)).collect(),
                observed: s.iter().flat_map(|&o| std::iter::repeat_n(o, d)).collect(),
            })
            .collect();
        let rank = opts.rank.min(MAX_RANK);
        let basis = fourier_svd::iterative_svd(&data, m, d, opts.harmonics, rank, 1e-6, 200);
        let whole: Vec<usize> = (0..infos.len()).filter(|&i| infos[i].observed >= 1.0).collect();
        let period_frames = whole.iter().map(|&i| infos[i].frames).sum::<f32>() / whole.len().max(1) as f32;
        // The random walks' steps were chosen at 30 frames/s; at another
        // rate each frame's step is scaled so that a second of them spreads
        // as far (√ of the frames a second).
        let per_frame = (RANDOM_WALK_FPS / opts.fps).sqrt();
        let mut model = WalkingModel {
            fps: opts.fps,
            phases: m,
            harmonics: opts.harmonics,
            period_frames,
            weight,
            mean: basis.mean.iter().map(|&x| x as f32).collect(),
            components: basis.components.iter().map(|v| v.iter().map(|&x| x as f32).collect()).collect(),
            variances: basis.variances.iter().map(|&x| x as f32).collect(),
            rho: vec![0.0; d],
            sigma: vec![0.0; d],
            sigma_coeff: 0.05 * per_frame,
            sigma_phase: 0.004 * per_frame,
            sigma_rate: 0.02 * per_frame / period_frames.max(1.0),
            shape: clips[0].shape.clone(),
            cycles: infos,
            iterations: basis.iterations,
            last_change: basis.last_change as f32,
            ground_unseen: false,
        };
        // Residual dynamics, learned the way the model meets a new walker:
        // each whole cycle against the basis learned from the other cycles
        // (leave one out), so that what is particular to a subject's gait
        // shows as a persistent departure from the curve.
        let (mut num, mut den, mut pairs) = (vec![0.0f64; d], vec![0.0f64; d], Vec::new());
        for &i in &whole {
            let (f, start, frames, _) = &found[i];
            let others: Vec<CycleCurve> = (0..data.len()).filter(|&j| j != i).map(|j| data[j].clone()).collect();
            let (loo, a) = if others.len() >= 2 {
                let b = fourier_svd::iterative_svd(&others, m, d, opts.harmonics, rank, 1e-6, 200);
                let a = b.project(&basis.completed[i], m);
                let mut lm = model.clone();
                lm.mean = b.mean.iter().map(|&x| x as f32).collect();
                lm.components = b.components.iter().map(|v| v.iter().map(|&x| x as f32).collect()).collect();
                lm.variances = b.variances.iter().map(|&x| x as f32).collect();
                (lm, a)
            } else {
                (model.clone(), basis.coefficients[i].clone())
            };
            let a: Vec<f32> = a.iter().map(|&x| x as f32).collect();
            let (s0, len) = (*start as usize, *frames as usize);
            let rate = 1.0 / *frames;
            let mut last: Option<Pose> = None;
            for t in s0..(s0 + len).min(f.len()) {
                let g = loo.curve((t - s0) as f32 * rate, &a);
                let mut r = [0.0f32; POSE_DIM];
                for k in 0..d {
                    r[k] = if STEP_ENTRIES.contains(&k) { f[t][k] - g[k] * rate } else { f[t][k] - g[k] };
                }
                if let Some(l) = last {
                    for k in 0..d {
                        num[k] += (r[k] * l[k]) as f64;
                        den[k] += (l[k] * l[k]) as f64;
                    }
                    pairs.push((l, r));
                }
                last = Some(r);
            }
        }
        for k in 0..d {
            model.rho[k] = if den[k] <= 0.0 { 0.0 } else { (num[k] / den[k]).clamp(0.0, 0.98) as f32 };
        }
        for k in 0..d {
            let n = pairs.len().max(1) as f32;
            let v = pairs.iter().map(|(l, r)| (r[k] - model.rho[k] * l[k]).powi(2)).sum::<f32>() / n;
            let floor = if STEP_ENTRIES.contains(&k) { 0.002 } else { 0.005 };
            model.sigma[k] = (v.sqrt() * opts.inflate).max(floor);
        }
        Ok(model)
    }

    /// Checks a model read from a file.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let h = fourier_svd::coefficient_count(self.harmonics);
        let d = POSE_DIM;
        if self.harmonics > MAX_HARMONICS {
            return Err(format!(
                "the walking model keeps {} harmonics, at most {MAX_HARMONICS} are read",
                self.harmonics
            ));
        }
        if self.phases <= 2 * self.harmonics
            || self.mean.len() != h * d
            || self.weight.len() != d
            || self.rho.len() != d
            || self.sigma.len() != d
        {
            return Err("the walking model's sizes do not fit together".into());
        }
        if self.components.len() > MAX_RANK
            || self.components.iter().any(|c| c.len() != h * d)
            || self.variances.len() != self.components.len()
        {
            return Err(format!("the walking model needs at most {MAX_RANK} basis curves of {} coefficients", h * d));
        }
        let all = self
            .mean
            .iter()
            .chain(self.components.iter().flatten())
            .chain(&self.variances)
            .chain(&self.weight)
            .chain(&self.rho)
            .chain(&self.sigma);
        if all.into_iter().any(|x| !x.is_finite()) || !(self.period_frames > 1.0) {
            return Err("the walking model has non-finite values or no period".into());
        }
        Ok(())
    }

    /// Basis curves in use.
    pub fn rank(&self) -> usize {
        self.components.len()
    }

    /// The features at phase `psi` (cycles) with coefficients `c`: the pose
    /// entries as angles and heights, the step entries per whole cycle.
    pub fn curve(&self, psi: f32, c: &[f32]) -> Pose {
        let h = fourier_svd::coefficient_count(self.harmonics);
        let mut b = [0.0f64; 2 * MAX_HARMONICS + 1];
        fourier_svd::basis_at(psi as f64, self.harmonics, self.phases, &mut b[..h]);
        let d = POSE_DIM;
        // Each entry's sums in the order of one entry after another (over
        // the harmonics, each coefficient over the components), the entries
        // side by side so that the loops run in vectors.
        let mut s = [0.0f32; POSE_DIM];
        let mut coef = [0.0f32; POSE_DIM];
        for (r, &br) in b[..h].iter().enumerate() {
            coef.copy_from_slice(&self.mean[r * d..(r + 1) * d]);
            for (v, &a) in self.components.iter().zip(c) {
                for (cf, &vk) in coef.iter_mut().zip(&v[r * d..(r + 1) * d]) {
                    *cf += a * vk;
                }
            }
            for (sk, &cf) in s.iter_mut().zip(&coef) {
                *sk += br as f32 * cf;
            }
        }
        let mut out = [0.0f32; POSE_DIM];
        for ((o, &sk), &wk) in out.iter_mut().zip(&s).zip(&self.weight) {
            *o = sk / wk;
        }
        out
    }

    /// The pose one frame on from `pose` in state `st` (the state moved
    /// too); with `noise` the slide's Gaussian dynamics at `spread` × the
    /// learned σ, without it the most probable next pose.
    ///
    /// `prev` (the pose before, when known) lets the root's step carry on
    /// its own departure from the curve's step, as the angles do: a walker
    /// faster or slower than the mean keeps its speed.
    pub fn advance(
        &self,
        pose: &Pose,
        prev: Option<&Pose>,
        st: &WalkState,
        noise: Option<(f32, &mut dyn rand::Rng)>,
    ) -> (Pose, WalkState) {
        let q = self.rank();
        let mut next_st = *st;
        let g = self.curve(st.phase, &st.coeffs[..q]);
        let mut z = [0.0f32; POSE_DIM];
        let mut spread = 0.0;
        if let Some((s, rng)) = noise {
            spread = s;
            for k in 0..q {
                next_st.coeffs[k] += s * self.sigma_coeff * self.variances[k].sqrt() * normal(rng);
            }
            next_st.rate =
                (st.rate + s * self.sigma_rate * normal(rng)).clamp(0.5 / self.period_frames, 2.0 / self.period_frames);
            next_st.phase = st.phase + st.rate + s * self.sigma_phase * normal(rng);
            for zk in z.iter_mut() {
                *zk = normal(rng);
            }
            if self.ground_unseen {
                next_st.slope += SLOPE_WALK * (RANDOM_WALK_FPS / self.fps).sqrt() * normal(rng);
            }
        } else {
            next_st.phase = st.phase + st.rate;
        }
        next_st.phase = next_st.phase.rem_euclid(1.0);
        let g1 = self.curve(next_st.phase, &next_st.coeffs[..q]);
        // The root's height and depth (the slope and the height's carry-on).
        let (ty, tz) = (Dof::RootTy as usize, Dof::RootTz as usize);
        let mut p = *pose;
        for k in 0..POSE_DIM {
            if STEP_ENTRIES.contains(&k) {
                continue;
            }
            let persistence = if LEVEL_ENTRIES.contains(&k) { 1.0 } else { self.rho[k] };
            p[k] = g1[k] + persistence * (pose[k] - g[k]) + spread * self.sigma[k] * z[k];
        }
        // The last step's departure from the curve's step at the phase before.
        let mut last = [0.0f32; 3];
        if let Some(pp) = prev {
            let g0 = self.curve(st.phase - st.rate, &st.coeffs[..q]);
            let (a, b, c) = cycles::body_step(pp, pose);
            last = [a - g0[F_FORWARD] * st.rate, b - g0[F_SIDE] * st.rate, c - g0[F_TURN] * st.rate];
            // On a ground the camera's axes see tilted (a camera not placed)
            // a walker climbs or sinks in them as it walks: the height's last
            // step, past the curve's bob, carries on as the forward step's
            // departure does. Where the ground is the world's, it is level.
            // Its slope's share (below) is not carried on twice.
            if self.ground_unseen {
                let sloped = st.slope * (pose[tz] - pp[tz]);
                p[ty] += self.rho[F_FORWARD] * ((pose[ty] - pp[ty]) - (g[ty] - g0[ty]) - sloped);
            }
        }
        let step =
            |k: usize, i: usize| g[k] * st.rate + self.step_persistence(k) * last[i] + spread * self.sigma[k] * z[k];
        let (fw, sd, tn) = (step(F_FORWARD, 0), step(F_SIDE, 1), step(F_TURN, 2));
        apply_step(&mut p, fw, sd, tn);
        // On a ground the camera's axes see sloping (a camera not placed),
        // the walker's height follows its slope over its step in depth.
        if self.ground_unseen {
            p[ty] += next_st.slope * (p[tz] - pose[tz]);
        }
        enforce_limits(&mut p);
        (p, next_st)
    }

    /// How much of a step entry's last departure from the curve's step
    /// carries on to the next: the learned persistence, but for the
    /// sideways step where the ground is unseen ([`UNPLACED_SIDE_STEP_TAU_S`]).
    pub fn step_persistence(&self, k: usize) -> f32 {
        if self.ground_unseen && k == F_SIDE {
            (-1.0 / (self.fps * UNPLACED_SIDE_STEP_TAU_S)).exp().max(self.rho[k])
        } else {
            self.rho[k]
        }
    }

    /// The walking state that best explains a known past (newest last):
    /// phase, rate and coefficients fitted to the last frames' poses and
    /// steps by least squares (a ridge towards the mean walker), over a
    /// grid of phases and rates, then a finer grid around the best.
    pub fn fit_state(&self, history: &[Pose]) -> WalkState {
        self.fit_state_cost(history).0
    }

    /// [`fit_state`](Self::fit_state) and its cost: the weighted squared
    /// misfit of the history to the curve (in units of each entry's spread
    /// over the training walks) plus the coefficients' ridge.
    pub fn fit_state_cost(&self, history: &[Pose]) -> (WalkState, f32) {
        let w = history.len().min(FIT_WINDOW);
        let hist = &history[history.len() - w..];
        let steps: Vec<(f32, f32, f32)> = hist.windows(2).map(|p| cycles::body_step(&p[0], &p[1])).collect();
        let t0 = self.period_frames;
        let mut best = (f32::INFINITY, WalkState { phase: 0.0, rate: 1.0 / t0, coeffs: [0.0; MAX_RANK], slope: 0.0 });
        // One pose says nothing of the rate.
        let rates = if w >= 2 { 9 } else { 1 };
        let coarse_rates: Vec<f32> = (0..rates)
            .map(|i| if rates == 1 { 1.0 / t0 } else { (0.8f32 * (1.25f32 / 0.8).powf(i as f32 / 8.0)) / t0 })
            .collect();
        let coarse_phases: Vec<f32> = (0..64).map(|i| i as f32 / 64.0).collect();
        for &r in &coarse_rates {
            for &ph in &coarse_phases {
                let (cost, st) = self.state_cost(hist, &steps, ph, r);
                if cost < best.0 {
                    best = (cost, st);
                }
            }
        }
        let (c_ph, c_r) = (best.1.phase, best.1.rate);
        let js = if w >= 2 { 3 } else { 0 };
        for i in -4..=4 {
            for j in -js..=js {
                let ph = (c_ph + i as f32 / 256.0).rem_euclid(1.0);
                let r = c_r * (1.0 + 0.02 * j as f32);
                let (cost, st) = self.state_cost(hist, &steps, ph, r);
                if cost < best.0 {
                    best = (cost, st);
                }
            }
        }
        (best.1, best.0.max(0.0))
    }

    /// Cost of phase `ph` (at the newest frame) and rate `r` for a history,
    /// with the coefficients solved for; returns the cost and the state.
    fn state_cost(&self, hist: &[Pose], steps: &[(f32, f32, f32)], ph: f32, r: f32) -> (f32, WalkState) {
        let q = self.rank();
        let h = fourier_svd::coefficient_count(self.harmonics);
        let d = POSE_DIM;
        let n = hist.len();
        // Normal equations of the weighted residual in c.
        let mut ata = vec![0.0f64; q * q];
        let mut atb = vec![0.0f64; q];
        let mut bb = 0.0f64;
        let mut b = [0.0f64; 2 * MAX_HARMONICS + 1];
        let mut basis_k = [0.0f64; MAX_RANK];
        // The level entries' residuals and basis values frame by frame,
        // centred over the history before they count (their offset is free).
        // (On the stack: this runs some 600 times a fit, a fit per particle started.)
        let mut level_frames = [[(0.0f64, [0.0f64; MAX_RANK]); LEVEL_ENTRIES.len()]; FIT_WINDOW];
        let level = &mut level_frames[..n];
        let mut accumulate = |e: f64, basis_k: &[f64; MAX_RANK], bb: &mut f64| {
            *bb += e * e;
            for a in 0..q {
                atb[a] += basis_k[a] * e;
                for c in 0..q {
                    ata[a * q + c] += basis_k[a] * basis_k[c];
                }
            }
        };
        for (i, pose) in hist.iter().enumerate() {
            let psi = ph - (n - 1 - i) as f32 * r;
            fourier_svd::basis_at(psi as f64, self.harmonics, self.phases, &mut b[..h]);
            for k in 0..d {
                let y = if STEP_ENTRIES.contains(&k) {
                    let Some(s) = steps.get(i) else { continue };
                    let v = match k {
                        F_FORWARD => s.0,
                        F_SIDE => s.1,
                        _ => s.2,
                    };
                    v / r
                } else if k == Dof::RootYaw as usize {
                    continue;
                } else {
                    pose[k]
                };
                let y = (y * self.weight[k]) as f64;
                let mut mu = 0.0f64;
                for rr in 0..h {
                    mu += b[rr] * self.mean[rr * d + k] as f64;
                }
                for (kk, v) in self.components.iter().enumerate() {
                    let mut s = 0.0f64;
                    for rr in 0..h {
                        s += b[rr] * v[rr * d + k] as f64;
                    }
                    basis_k[kk] = s;
                }
                let e = y - mu;
                match LEVEL_ENTRIES.iter().position(|&l| l == k) {
                    Some(j) => level[i][j] = (e, basis_k),
                    None => accumulate(e, &basis_k, &mut bb),
                }
            }
        }
        for j in 0..LEVEL_ENTRIES.len() {
            let (mut e_mean, mut b_mean) = (0.0f64, [0.0f64; MAX_RANK]);
            for f in level.iter() {
                e_mean += f[j].0 / n as f64;
                for a in 0..q {
                    b_mean[a] += f[j].1[a] / n as f64;
                }
            }
            for f in level.iter() {
                let mut b = f[j].1;
                for a in 0..q {
                    b[a] -= b_mean[a];
                }
                accumulate(f[j].0 - e_mean, &b, &mut bb);
            }
        }
        // Ridge: the coefficients' prior N(0, λ) against the residual variance.
        let noise = FIT_NOISE;
        for a in 0..q {
            ata[a * q + a] += noise / (self.variances[a] as f64).max(1e-9);
        }
        let c = if q > 0 { solve_spd(&ata, &atb).unwrap_or_else(|| vec![0.0; q]) } else { Vec::new() };
        let mut cost = bb;
        for a in 0..q {
            cost -= c[a] * atb[a];
        }
        let mut coeffs = [0.0f32; MAX_RANK];
        for a in 0..q {
            coeffs[a] = c[a] as f32;
        }
        (cost as f32, WalkState { phase: ph.rem_euclid(1.0), rate: r, coeffs, slope: 0.0 })
    }

    /// A walk of `frames` frames whose coefficients are `epsilon` × a draw
    /// from the learned spread (ε = 0: the mean walker), from phase 0 at the
    /// origin facing +z, at the mean cadence; every pose inside the limits.
    pub fn generate(&self, epsilon: f32, frames: usize, rng: &mut dyn rand::Rng) -> Vec<Pose> {
        let q = self.rank();
        let mut c = [0.0f32; MAX_RANK];
        for k in 0..q {
            c[k] = epsilon * self.variances[k].sqrt() * normal(rng);
        }
        let rate = 1.0 / self.period_frames;
        let mut out = Vec::with_capacity(frames);
        let mut pose = self.curve(0.0, &c[..q]);
        pose[0] = 0.0;
        pose[2] = 0.0;
        pose[Dof::RootYaw as usize] = 0.0;
        enforce_limits(&mut pose);
        for f in 0..frames {
            out.push(pose);
            let psi = f as f32 * rate;
            let g = self.curve(psi, &c[..q]);
            let mut next = self.curve(psi + rate, &c[..q]);
            next[0] = pose[0];
            next[2] = pose[2];
            next[Dof::RootYaw as usize] = pose[Dof::RootYaw as usize];
            apply_step(&mut next, g[F_FORWARD] * rate, g[F_SIDE] * rate, g[F_TURN] * rate);
            enforce_limits(&mut next);
            pose = next;
        }
        out
    }
}

impl MotionPrior for WalkingModel {
    /// A new particle's state: the state fitted to its known poses, the
    /// phase, rate and coefficients then spread (a fifth of the particles
    /// anywhere in the cycle); returns how walking-like its pose is.
    fn init(&self, p: &mut Particle, rng: &mut dyn rand::Rng) -> f32 {
        // A first frame's `prev` is a guess (`known` = 1): fit the pose alone then.
        let hist = if p.known <= 1 { vec![p.pose] } else { p.history() };
        let (fitted, cost) = self.fit_state_cost(&hist);
        let q = self.rank();
        let mut st = fitted;
        st.phase = (fitted.phase + 0.03 * normal(rng)).rem_euclid(1.0);
        st.rate = fitted.rate * (1.0 + 0.1 * normal(rng));
        for k in 0..q {
            st.coeffs[k] =
                if p.known <= 1 { 0.0 } else { fitted.coeffs[k] } + 0.5 * self.variances[k].sqrt() * normal(rng);
        }
        // A few particles are thrown anywhere in the cycle, so that a
        // wrong fit of the first frame can be recovered from.
        if rng.random::<f32>() < 0.2 {
            st.phase = rng.random::<f32>();
        }
        if self.ground_unseen {
            let (lo, hi) = UNPLACED_TILT_DEG;
            st.slope = (lo + (hi - lo) * rng.random::<f32>()).to_radians().tan();
        }
        p.state = st.to_array();
        // How walking-like the pose is: the fit's misfit as a Gaussian log
        // density, with the residual variance the fit assumes (¼ of an
        // entry's spread squared). A limb mirrored through the image plane
        // breaks the arms' and legs' counter-swing and scores low.
        -0.5 * cost / FIT_NOISE as f32
    }

    fn propose(&self, p: &Particle, spread: f32, rng: &mut dyn rand::Rng) -> Particle {
        let st = WalkState::from_array(&p.state);
        let prev = (p.known >= 2).then_some(&p.prev);
        let (pose, st) = self.advance(&p.pose, prev, &st, Some((spread, rng)));
        let mut n = p.advanced(pose);
        n.state = st.to_array();
        n
    }

    fn predict(&self, history: &[Pose]) -> Pose {
        let st = self.fit_state(history);
        let n = history.len();
        let prev = (n >= 2).then(|| &history[n - 2]);
        self.advance(&history[n - 1], prev, &st, None).0
    }

    fn name(&self) -> &'static str {
        "walking"
    }
}
