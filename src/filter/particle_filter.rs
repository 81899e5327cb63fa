//! The filter's options and state, and one frame's select → predict → update, with annealing layers.

use super::{anneal_beta, ess, normalise, spread_of, systematic_resample, weighted_mean, Particle};
use crate::body::enforce_limits;
use crate::body::BodyShape;
use crate::body::{Pose, NUM_TRANSLATION, POSE_DIM};
use crate::error::{Error, Result};
use crate::likelihood::{FrameObs, Likelihood};
use crate::prior::MotionPrior;
use crate::random::normal;
use rand::{RngExt, SeedableRng};

/// The most particles a filter takes (memory: about 1 KB each with history).
pub const MAX_PARTICLES: usize = 1_000_000;
/// The fraction of the initial cloud the prior's opinion of the starting
/// poses keeps (by effective sample size) when it weighs them.
pub(crate) const START_KEEP: f32 = 0.25;
/// The fraction of the cloud an intermediate annealing layer keeps
/// (Deutscher et al.'s survival rate α = 0.5).
pub(crate) const LAYER_KEEP: f32 = 0.5;
/// The walking prior's [`FilterOptions::place_spread`] by default; the
/// other priors spread nothing more (the smooth prior's place already
/// wanders freely, and spread further it went astray on the real walkers:
/// "A real walker", README).
pub const WALKING_PLACE_SPREAD: f32 = 0.5;

/// The most a particle's place is spread a frame on each axis
/// ([`FilterOptions::place_spread_max_m`]), metres at 30 frames/s (at
/// another rate × √(30/fps), so that a second of it spreads as far): a
/// walker's place departs from its steps by a part of a stride; a cloud
/// spread wider than that is already off the person, and spread in
/// proportion it scatters further (the long rendered walk from the image
/// alone, 2D 28 → 137 px uncapped; capped at 0.1 m 100 px, at 0.05 m
/// 34: chosen on it; "A real walker", README).
pub const PLACE_SPREAD_MAX_M: f32 = 0.05;

/// [`PLACE_SPREAD_MAX_M`] at `fps` frames/s.
pub fn place_spread_max_at(fps: f32) -> f32 {
    PLACE_SPREAD_MAX_M * (30.0 / fps.max(1e-3)).sqrt()
}

/// The [`FilterOptions::place_spread`] a prior (by its name) runs with by
/// default: [`WALKING_PLACE_SPREAD`] for the walking prior, 0 for the others.
pub fn default_place_spread(prior: &str) -> f32 {
    if prior == "walking" {
        WALKING_PLACE_SPREAD
    } else {
        0.0
    }
}

/// Options of the filter.
#[derive(Debug, Clone)]
pub struct FilterOptions {
    pub particles: usize,
    /// Annealing layers per frame (1 = plain Condensation).
    pub layers: usize,
    /// Annealing layers of the first frame, where the cloud starts wide (a
    /// lifted pose and its mirror images): a search before the tracking.
    pub first_layers: usize,
    /// Diffusion of each further layer relative to the one before.
    pub layer_shrink: f32,
    /// On a frame that the image alone steers (no keypoints enough to
    /// fit), each predicted particle's root place is spread further by
    /// this × the predicted cloud's own spread in it (each axis), before
    /// the frame is weighed: room to find where the person is for a prior
    /// whose steps follow a facing that the image of a small figure hardly
    /// tells (the walking prior: "A real walker", README). The limbs and
    /// the facing are left where the prior put them (its facing spread
    /// too, a frontal walk turned round). 0: nothing more.
    pub place_spread: f32,
    /// The most that spread moves a particle's place on each axis (σ,
    /// metres a frame; [`place_spread_max_at`] the track's rate).
    pub place_spread_max_m: f32,
    /// Spread of the initial cloud: σ of the translation (m) and of every angle (rad).
    pub init_spread: (f32, f32),
    /// σ of the initial cloud's velocities per frame (m, rad): the first
    /// frames can then be followed from a standing start.
    pub init_velocity: (f32, f32),
    /// The prior's noise × this (Condensation needs more diffusion than
    /// the capture's own accelerations).
    pub prior_spread: f32,
    /// Extra diffusion at the start: the spread is × (1 + boost·e^(−t/frames)) at frame t.
    pub start_boost: f32,
    pub start_frames: f32,
    /// Tempering: where the likelihood would leave fewer than this
    /// fraction of the particles effective, its log is scaled down (by
    /// bisection) until it leaves that many; 0 for the plain filter.
    pub min_ess_fraction: f32,
    /// The fraction of the particles proposed each frame from that frame's
    /// keypoint-fitted hypotheses (where the track has them) instead of the
    /// motion prior alone: each such particle is moved, with its history,
    /// to a hypothesis drawn by its posterior weight, spread by
    /// `proposal_spread`. A mixture proposal (Isard & Blake's importance
    /// sampling from a detector) not weighted back: the hypotheses are
    /// treated as the prior's own guesses.
    pub proposal_fraction: f32,
    /// σ of a proposed particle around its hypothesis: translation (m) and every angle (rad).
    pub proposal_spread: (f32, f32),
    pub seed: u64,
}

impl Default for FilterOptions {
    fn default() -> Self {
        FilterOptions {
            particles: 2000,
            layers: 1,
            first_layers: 1,
            layer_shrink: 0.5,
            place_spread: 0.0,
            place_spread_max_m: PLACE_SPREAD_MAX_M,
            init_spread: (0.05, 0.1),
            init_velocity: (0.03, 0.05),
            prior_spread: 1.0,
            start_boost: 0.0,
            start_frames: 10.0,
            min_ess_fraction: 0.2,
            proposal_fraction: 0.0,
            proposal_spread: (0.02, 0.05),
            seed: 1,
        }
    }
}

/// What a frame's update produced.
#[derive(Debug, Clone)]
pub struct FrameEstimate {
    pub mean: Pose,
    pub map: Pose,
    /// Effective sample size of the frame's likelihood weights before
    /// tempering (tempering pins the tempered one at its floor).
    pub ess: f32,
    /// The tempering's temperature β ∈ (0, 1] (1: the likelihood as it is).
    pub temperature: f32,
    /// Log-likelihood of the most probable particle.
    pub log_likelihood: f32,
    /// The estimate has left the person: every particle was impossible
    /// here, or (set by the sequence, [`loss::judge`](super::loss::judge))
    /// it left the image or the frame's keypoints say so.
    pub lost: bool,
    /// The frame had keypoints to judge loss by (else only an impossible
    /// frame or one out of view is known lost).
    pub judged: bool,
    /// The cloud was started again from the frame's keypoint-fitted
    /// hypotheses after a loss (the estimate is then theirs).
    pub recovered: bool,
}

/// The filter's state between frames.
pub struct ParticleFilter {
    pub opts: FilterOptions,
    pub particles: Vec<Particle>,
    rng: rand::rngs::StdRng,
    /// Frames stepped so far (0: the prior has not set up the particles yet).
    frames_done: usize,
}

impl ParticleFilter {
    /// A cloud around an initial pose (also its previous pose: at rest).
    pub fn new(init: &Pose, opts: FilterOptions) -> Self {
        let mut rng = rand::rngs::StdRng::seed_from_u64(opts.seed);
        let mut particles = Vec::with_capacity(opts.particles);
        for i in 0..opts.particles.max(1) {
            let mut p = *init;
            if i > 0 {
                for k in 0..POSE_DIM {
                    let s = if k < NUM_TRANSLATION { opts.init_spread.0 } else { opts.init_spread.1 };
                    p[k] += s * normal(&mut rng);
                }
                enforce_limits(&mut p);
            }
            particles.push(Particle::new(p, p));
        }
        ParticleFilter { opts, particles, rng, frames_done: 0 }
    }

    /// A cloud drawn from several starting poses in turn (e.g. a lifted
    /// pose and its depth-mirrored alternatives), each spread as in [`new`](Self::new).
    pub fn from_hypotheses(inits: &[Pose], opts: FilterOptions) -> Self {
        let mut f = ParticleFilter::new(&inits[0], opts);
        for (i, p) in f.particles.iter_mut().enumerate() {
            let h = inits[i % inits.len()];
            let mut q = h;
            let mut before = h;
            if i >= inits.len() {
                for k in 0..POSE_DIM {
                    let (s, v) = if k < NUM_TRANSLATION {
                        (f.opts.init_spread.0, f.opts.init_velocity.0)
                    } else {
                        (f.opts.init_spread.1, f.opts.init_velocity.1)
                    };
                    q[k] += s * normal(&mut f.rng);
                    before[k] = q[k] - v * normal(&mut f.rng);
                }
                enforce_limits(&mut q);
                enforce_limits(&mut before);
            }
            *p = Particle::new(q, before);
        }
        f
    }

    /// Moves a [`FilterOptions::proposal_fraction`] of the particles (every
    /// k-th, so that the rest keep the prior's predictions) to hypotheses
    /// drawn by weight, each spread by [`FilterOptions::proposal_spread`].
    fn propose_from(&mut self, proposals: &[(Pose, f32)]) {
        let total: f32 = proposals.iter().map(|(_, w)| w.max(0.0)).sum();
        let frac = self.opts.proposal_fraction.clamp(0.0, 1.0);
        if proposals.is_empty() || !(total > 0.0) || frac == 0.0 {
            return;
        }
        let stride = (1.0 / frac).round().max(1.0) as usize;
        for i in (0..self.particles.len()).step_by(stride) {
            let mut u = self.rng.random::<f32>() * total;
            let mut pick = proposals.len() - 1;
            for (k, (_, w)) in proposals.iter().enumerate() {
                u -= w.max(0.0);
                if u <= 0.0 {
                    pick = k;
                    break;
                }
            }
            let q = self.spread(proposals[pick].0);
            self.particles[i].shift_to(q);
        }
    }

    /// A hypothesis spread by [`FilterOptions::proposal_spread`] (translation, every angle), within the joint limits.
    fn spread(&mut self, mut q: Pose) -> Pose {
        let (st, sa) = self.opts.proposal_spread;
        for (k, v) in q.iter_mut().enumerate() {
            *v += if k < NUM_TRANSLATION { st } else { sa } * normal(&mut self.rng);
        }
        enforce_limits(&mut q);
        q
    }

    /// Starts the cloud again from hypotheses (pose, weight) after a loss:
    /// every particle drawn from them by weight, spread by
    /// [`FilterOptions::proposal_spread`], at rest (its history the same
    /// pose), its prior state set up anew. Returns the new cloud's mean;
    /// nothing changes where there are no hypotheses of positive weight.
    pub fn restart_from(&mut self, prior: &dyn MotionPrior, hypotheses: &[(Pose, f32)]) -> Option<Pose> {
        let w: Vec<f32> = hypotheses.iter().map(|(_, w)| w.max(0.0)).collect();
        let w = normalise(&w.iter().map(|v| v.ln()).collect::<Vec<_>>())?;
        let u0: f32 = self.rng.random::<f32>();
        let idx = systematic_resample(&w, self.particles.len(), u0);
        for (k, &i) in idx.iter().enumerate() {
            let q = self.spread(hypotheses[i].0);
            let mut p = Particle::new(q, q);
            prior.init(&mut p, &mut self.rng);
            self.particles[k] = p;
        }
        let n = self.particles.len();
        Some(weighted_mean(&self.particles, &vec![1.0 / n as f32; n]))
    }

    fn resample(&mut self, w: &[f32]) {
        let u0: f32 = self.rng.random::<f32>();
        let idx = systematic_resample(w, self.particles.len(), u0);
        self.particles = idx.iter().map(|&i| self.particles[i]).collect();
    }

    /// One frame: predict every particle from the prior, then weigh and
    /// resample through the annealing layers. Without a likelihood (the
    /// prior alone, the seed's control), weights stay uniform.
    pub fn step<'l>(
        &mut self,
        prior: &dyn MotionPrior,
        likelihood: Option<&mut (dyn Likelihood + 'l)>,
        frame: &FrameObs,
        shape: &BodyShape,
    ) -> Result<FrameEstimate> {
        self.step_with(prior, likelihood, frame, shape, &[])
    }

    /// [`step`](Self::step) with this frame's hypotheses (pose, weight) to
    /// propose [`FilterOptions::proposal_fraction`] of the particles from.
    pub fn step_with<'l>(
        &mut self,
        prior: &dyn MotionPrior,
        likelihood: Option<&mut (dyn Likelihood + 'l)>,
        frame: &FrameObs,
        shape: &BodyShape,
        proposals: &[(Pose, f32)],
    ) -> Result<FrameEstimate> {
        let n = self.particles.len();
        // Prediction from the prior.
        if self.frames_done == 0 {
            let mut lw = Vec::with_capacity(n);
            for p in self.particles.iter_mut() {
                lw.push(prior.init(p, &mut self.rng));
            }
            // The prior's opinion of the starting poses (p(x₀) ∝ the prior ×
            // the initial cloud), tempered to keep a quarter of the cloud.
            if lw.iter().any(|v| *v != lw[0]) {
                let beta = anneal_beta(&lw, START_KEEP);
                let scaled: Vec<f32> = lw.iter().map(|v| v * beta).collect();
                if let Some(w) = normalise(&scaled) {
                    self.resample(&w);
                }
            }
        }
        // More diffusion while the cloud is still finding the person (the
        // first frames after a rough start), the learned amount after.
        let t = self.frames_done as f32;
        let spread_now =
            self.opts.prior_spread * (1.0 + self.opts.start_boost * (-t / self.opts.start_frames.max(1e-3)).exp());
        self.frames_done += 1;
        let mut next = Vec::with_capacity(n);
        for p in &self.particles {
            next.push(prior.propose(p, spread_now, &mut self.rng));
        }
        self.particles = next;
        self.propose_from(proposals);
        let Some(lk) = likelihood else {
            let w = vec![1.0 / n as f32; n];
            let mean = weighted_mean(&self.particles, &w);
            return Ok(FrameEstimate {
                mean,
                map: mean,
                ess: n as f32,
                temperature: 1.0,
                log_likelihood: f32::NAN,
                lost: false,
                recovered: false,
                judged: false,
            });
        };
        // Where the image alone steers, the root's place spread further
        // (by the predicted cloud's own spread in it, up to a most), the
        // history with it.
        let image_alone = frame.image_cues && !frame.keypoints.is_some_and(crate::lift::enough_keypoints);
        if image_alone && self.opts.place_spread > 0.0 {
            let sd = spread_of(&self.particles, &vec![1.0 / n as f32; n]);
            for p in self.particles.iter_mut() {
                let mut q = p.pose;
                for (v, s) in q.iter_mut().zip(&sd).take(NUM_TRANSLATION) {
                    *v += (self.opts.place_spread * s).min(self.opts.place_spread_max_m) * normal(&mut self.rng);
                }
                enforce_limits(&mut q);
                p.shift_to(q);
            }
        }
        let layers =
            if self.frames_done == 1 { self.opts.layers.max(self.opts.first_layers) } else { self.opts.layers }.max(1);
        let mut logw = vec![0.0f32; n];
        let mut spread = 1.0f32;
        for layer in 0..layers {
            let poses: Vec<Pose> = self.particles.iter().map(|p| p.pose).collect();
            let prevs: Vec<Pose> = self.particles.iter().map(|p| p.prev).collect();
            lk.log_likelihood(frame, shape, &poses, &prevs, &mut logw)?;
            if logw.iter().all(|v| !v.is_finite()) {
                let w = vec![1.0 / n as f32; n];
                let mean = weighted_mean(&self.particles, &w);
                return Ok(FrameEstimate {
                    mean,
                    map: mean,
                    ess: 0.0,
                    temperature: 1.0,
                    log_likelihood: f32::NEG_INFINITY,
                    lost: true,
                    recovered: false,
                    judged: false,
                });
            }
            let last = layer + 1 == layers;
            let floor = self.opts.min_ess_fraction.clamp(0.0, 1.0);
            let beta = if last { anneal_beta(&logw, floor) } else { anneal_beta(&logw, LAYER_KEEP) };
            let scaled: Vec<f32> = logw.iter().map(|v| v * beta).collect();
            let w = normalise(&scaled).ok_or_else(|| Error::Invalid("no finite log-weight".into()))?;
            if last {
                let e = normalise(&logw).map(|w| ess(&w)).unwrap_or(0.0);
                let best = (0..n).max_by(|&a, &b| logw[a].total_cmp(&logw[b])).unwrap();
                let est = FrameEstimate {
                    mean: weighted_mean(&self.particles, &w),
                    map: self.particles[best].pose,
                    ess: e,
                    temperature: beta,
                    log_likelihood: logw[best],
                    lost: false,
                    recovered: false,
                    judged: false,
                };
                self.resample(&w);
                return Ok(est);
            }
            // An annealing layer (Deutscher et al.): resample at temperature
            // β, then diffuse each entry by the cloud's own spread in it,
            // shrinking layer by layer.
            let sd = spread_of(&self.particles, &w);
            self.resample(&w);
            spread *= self.opts.layer_shrink;
            for p in self.particles.iter_mut() {
                let mut q = p.pose;
                for k in 0..POSE_DIM {
                    q[k] += spread * sd[k] * normal(&mut self.rng);
                }
                enforce_limits(&mut q);
                // The history moves with it: a layer's diffusion is a
                // search at this frame, not a change of velocity.
                p.shift_to(q);
            }
        }
        unreachable!("the last layer returns")
    }
}
