//! Do the GPU and CPU backends give the same track? The pieces of
//! `sillywalk agreement`: a likelihood that runs both backends on the same
//! particles and records how far they differ (and what that does to the
//! frame's estimate), and a likelihood perturbed by a relative amount (to
//! ask what a difference of that size does to a whole track). The tracks
//! are compared by [`crate::eval::compare`]; [`agreement`] runs the whole experiment.
//!
//! A particle filter's resampling is a threshold on cumulative weights:
//! two backends whose log-likelihoods differ in the fifth digit choose a
//! few different survivors after some frames, and from then on the clouds
//! (and tracks) are two samples of the same posterior, not one. So the
//! question the experiment answers is whether the GPU's track differs from
//! the CPU's by more than a CPU track differs from itself when its
//! likelihood is perturbed by the GPU–CPU difference measured on the same
//! particles.

use crate::body::{forward_kinematics, BodyShape, Pose};
use crate::error::Result;
use crate::filter::{anneal_beta, normalise, weighted_mean, Particle};
use crate::likelihood::{CueSet, FrameObs, Likelihood};
use crate::math::mpjpe;
use rand::SeedableRng;

/// What [`Paired`] saw in one call (one frame's particles).
#[derive(Debug, Clone, Default)]
pub struct PairedFrame {
    /// RMS and largest of |gpu − cpu| / max(|cpu|, 1) over the particles.
    pub rel_rms: f32,
    pub rel_max: f32,
    /// Distance (mm, mean over the joints) between the frame's weighted
    /// mean pose under the primary backend's weights and under the other's,
    /// both tempered as the filter tempers them: the two backends' estimate
    /// from one and the same cloud.
    pub estimate_mm: f32,
}

/// Runs `primary` (whose values are returned) and `other` on the same
/// particles and records their difference per call.
pub struct Paired<'a> {
    pub primary: &'a mut dyn Likelihood,
    pub other: &'a mut dyn Likelihood,
    /// The filter's tempering floor, a fraction of the particles (its `min_ess_fraction`).
    pub min_ess_fraction: f32,
    pub frames: Vec<PairedFrame>,
}

impl Likelihood for Paired<'_> {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()> {
        self.primary.log_likelihood(frame, shape, poses, prev, out)?;
        let mut theirs = vec![0.0f32; out.len()];
        self.other.log_likelihood(frame, shape, poses, prev, &mut theirs)?;
        let (mut sq, mut max, mut n) = (0.0f64, 0.0f32, 0usize);
        for (a, b) in out.iter().zip(&theirs) {
            if a.is_finite() && b.is_finite() {
                let r = (a - b).abs() / b.abs().max(1.0);
                sq += (r as f64).powi(2);
                max = max.max(r);
                n += 1;
            }
        }
        let particles: Vec<Particle> = poses.iter().zip(prev).map(|(p, q)| Particle::new(*p, *q)).collect();
        let floor = self.min_ess_fraction.clamp(0.0, 1.0);
        let estimate = |lw: &[f32]| -> Option<Pose> {
            let beta = anneal_beta(lw, floor);
            let w = normalise(&lw.iter().map(|v| v * beta).collect::<Vec<_>>())?;
            Some(weighted_mean(&particles, &w))
        };
        let estimate_mm = match (estimate(out), estimate(&theirs)) {
            (Some(a), Some(b)) => {
                1000.0 * mpjpe(&forward_kinematics(shape, &a).joints, &forward_kinematics(shape, &b).joints)
            }
            _ => f32::NAN,
        };
        self.frames.push(PairedFrame { rel_rms: (sq / n.max(1) as f64).sqrt() as f32, rel_max: max, estimate_mm });
        Ok(())
    }

    fn backend(&self) -> String {
        format!("{} (checked against {})", self.primary.backend(), self.other.backend())
    }

    fn cues(&self) -> CueSet {
        self.primary.cues().union(self.other.cues())
    }

    fn bank_needs(&self) -> crate::cues::BankNeeds {
        self.primary.bank_needs().union(self.other.bank_needs())
    }
}

/// A likelihood whose every finite value is multiplied by `1 + rel·z`,
/// z standard normal from its own generator (the filter's draws are not
/// touched).
pub struct Perturbed<'a> {
    pub inner: &'a mut dyn Likelihood,
    pub rel: f32,
    rng: rand::rngs::StdRng,
}

impl<'a> Perturbed<'a> {
    pub fn new(inner: &'a mut dyn Likelihood, rel: f32, seed: u64) -> Self {
        Perturbed { inner, rel, rng: rand::rngs::StdRng::seed_from_u64(seed) }
    }
}

impl Likelihood for Perturbed<'_> {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()> {
        self.inner.log_likelihood(frame, shape, poses, prev, out)?;
        for v in out.iter_mut() {
            let z = crate::random::normal(&mut self.rng);
            if v.is_finite() {
                *v *= 1.0 + self.rel * z;
            }
        }
        Ok(())
    }

    fn backend(&self) -> String {
        format!("{} ×(1 + {:e}·z)", self.inner.backend(), self.rel)
    }

    fn cues(&self) -> CueSet {
        self.inner.cues()
    }

    fn bank_needs(&self) -> crate::cues::BankNeeds {
        self.inner.bank_needs()
    }
}

/// The experiment's settings (`sillywalk agreement`).
#[derive(Debug, Clone)]
pub struct AgreementOptions {
    /// Output folder: the sequence, and each seed's tracks as poses.json.
    pub out: std::path::PathBuf,
    pub particles: usize,
    /// Filter seeds 1..=seeds, on the one rendering of the demo (its seed 1).
    pub seeds: u64,
    pub frames: usize,
    /// The motion prior's name.
    pub prior: String,
    pub min_ess_fraction: f32,
}

/// The table's header rows (Markdown).
pub const TABLE_HEADER: [&str; 2] = [
    "| seed | tracks | ε | distance mm | root-aligned mm | max mm | frames within 10 mm | rel. MPJPE mm (first) | rel. MPJPE mm (CPU) |",
    "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
];

/// The experiment's figures.
#[derive(Debug, Clone, Default)]
pub struct AgreementReport {
    /// Markdown rows: per seed, each pair of tracks against the CPU track.
    pub rows: Vec<String>,
    /// Per seed: the likelihoods' difference on the same particles.
    pub seed_notes: Vec<String>,
    pub adapter: String,
    /// RMS over seeds of the per-seed RMS relative likelihood difference.
    pub likelihood_rel_rms: f64,
    pub likelihood_rel_max: f32,
    /// The largest distance between the two backends' estimates from one cloud, mm.
    pub same_cloud_estimate_mm_max: f32,
    /// Mean over seeds of the distance to the CPU track (mm): GPU, CPU with
    /// the likelihood perturbed by the measured ε, by ε/100, CPU with other draws.
    pub mean_mm: [f32; 4],
    /// The same with the pelvises put together.
    pub mean_rel_mm: [f32; 4],
    pub gpu_rel_mpjpe_mm: f32,
    pub cpu_rel_mpjpe_mm: f32,
}

/// Runs the experiment: per filter seed, the demo's sequence tracked on the
/// GPU (every frame's likelihoods also computed on the CPU on the same
/// particles), on the CPU, on the CPU perturbed by the GPU–CPU difference
/// just measured (and by a hundredth of it), and on the CPU with other
/// draws; the tracks compared with the CPU's and with the truth.
pub fn agreement(opts: &AgreementOptions, progress: &mut dyn FnMut(usize, usize)) -> Result<AgreementReport> {
    use crate::eval::{compare, evaluate};
    use crate::filter::sequence::{prepare, track_sequence, CameraSource, Start, TrackSpec};
    use crate::filter::FilterOptions;
    use crate::formats::keypoints::{self, PersonChoice};
    use crate::likelihood::{CpuLikelihood, CueSet};
    use crate::video::{FrameSelection, FrameSource};
    const TRACKS_PER_SEED: usize = 5;
    let seq = crate::lab::demo::render_demo_sequence(&opts.out, opts.frames, 1, &mut |_, _| {})?;
    let spec = TrackSpec {
        frames: FrameSource::folder(&seq.frames, &FrameSelection::default())?,
        start: Start::Keypoints {
            keypoints: keypoints::read(&seq.keypoints, None, PersonChoice::Auto)?,
            camera: CameraSource::Truth(seq.truth_path.clone()),
            stature: 1.75,
            own_body: false,
            pose_parts: None,
            ground: true,
            depth_hints: None,
            depth_hint_nats: crate::lift::DEPTH_HINT_NATS,
        },
        model: None,
        prior_model: None,
        prior: opts.prior.clone(),
        fps: None,
    };
    let prepared = prepare(spec)?;
    let (setup, motion, model) = (&prepared.setup, prepared.prior.as_ref(), &prepared.model);
    let total = TRACKS_PER_SEED * opts.seeds as usize * setup.frames.len();
    let mut rep = AgreementReport::default();
    let (mut rel_sq_sum, mut cpu_err_sum) = (0.0f64, 0.0f32);
    let mut done = 0usize;
    for seed in 1..=opts.seeds {
        let dir = opts.out.join(format!("seed{seed}"));
        std::fs::create_dir_all(&dir).map_err(|e| crate::Error::file(&dir, format!("cannot create: {e}")))?;
        let fopts = FilterOptions {
            particles: opts.particles,
            seed,
            min_ess_fraction: opts.min_ess_fraction,
            ..Default::default()
        };
        let ctx = crate::gpu::GpuContext::new()
            .map_err(|e| crate::Error::Gpu(format!("agreement needs a GPU adapter to compare with ({e})")))?;
        let mut gpu = crate::gpu::likelihood::GpuLikelihood::new(ctx, model.clone(), CueSet::ALL)?;
        rep.adapter = gpu.backend();
        let mut cpu = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
        // Each track is written as a poses.json, as eval reads them.
        let mut run = |lk: &mut dyn Likelihood, o: &FilterOptions, name: &str| -> Result<crate::formats::PosesFile> {
            let r = track_sequence(setup, o, motion, Some(lk), &mut |k, _| progress(done + k, total))?;
            done += setup.frames.len();
            let file = crate::filter::sequence::poses_file(setup, &r, name, o.particles);
            crate::formats::poses::write(&dir.join(format!("poses-{name}.json")), &file)?;
            Ok(file)
        };
        let mut paired =
            Paired { primary: &mut gpu, other: &mut cpu, min_ess_fraction: fopts.min_ess_fraction, frames: vec![] };
        let g = run(&mut paired, &fopts, "gpu")?;
        let checked = std::mem::take(&mut paired.frames);
        let rel_rms = (checked.iter().map(|f| (f.rel_rms as f64).powi(2)).sum::<f64>() / checked.len().max(1) as f64)
            .sqrt() as f32;
        let rel_max = checked.iter().map(|f| f.rel_max).fold(0.0, f32::max);
        let est_max = checked.iter().map(|f| f.estimate_mm).fold(0.0, f32::max);
        rel_sq_sum += (rel_rms as f64).powi(2);
        rep.likelihood_rel_max = rep.likelihood_rel_max.max(rel_max);
        rep.same_cloud_estimate_mm_max = rep.same_cloud_estimate_mm_max.max(est_max);
        let c = run(&mut cpu, &fopts, "cpu")?;
        let p1 = run(&mut Perturbed::new(&mut cpu, rel_rms, 1000 + seed), &fopts, "cpu-perturbed")?;
        let p2 = run(&mut Perturbed::new(&mut cpu, rel_rms / 100.0, 2000 + seed), &fopts, "cpu-perturbed-small")?;
        let other = FilterOptions { seed: fopts.seed + 1000, ..fopts.clone() };
        let o = run(&mut cpu, &other, "cpu-other-seed")?;
        let cpu_err = evaluate(&seq.truth, &c)?.rel_mpjpe_mm;
        cpu_err_sum += cpu_err;
        let pairs = [
            ("GPU vs CPU", &g, format!("{rel_rms:.1e}")),
            ("CPU vs CPU, likelihood × (1 + ε·z)", &p1, format!("{rel_rms:.1e}")),
            ("CPU vs CPU, likelihood × (1 + ε/100·z)", &p2, format!("{:.1e}", rel_rms / 100.0)),
            ("CPU vs CPU, other filter seed", &o, "–".to_string()),
        ];
        for (i, (name, r, eps)) in pairs.iter().enumerate() {
            let d = compare(r, &c)?;
            let first_err = evaluate(&seq.truth, r)?.rel_mpjpe_mm;
            rep.mean_mm[i] += d.mean_mm / opts.seeds as f32;
            rep.mean_rel_mm[i] += d.rel_mean_mm / opts.seeds as f32;
            if i == 0 {
                rep.gpu_rel_mpjpe_mm += first_err / opts.seeds as f32;
            }
            rep.rows.push(format!(
                "| {seed} | {name} | {eps} | {:.1} | {:.1} | {:.1} | {} | {first_err:.1} | {cpu_err:.1} |",
                d.mean_mm, d.rel_mean_mm, d.max_mm, d.agree_frames
            ));
        }
        rep.seed_notes.push(format!(
            "agreement: seed {seed}: GPU vs CPU likelihood on the same particles: relative difference rms {rel_rms:.2e}, max {rel_max:.2e}; the frame's estimate from the same cloud differs by at most {est_max:.3} mm"
        ));
    }
    rep.likelihood_rel_rms = (rel_sq_sum / opts.seeds.max(1) as f64).sqrt();
    rep.cpu_rel_mpjpe_mm = cpu_err_sum / opts.seeds.max(1) as f32;
    Ok(rep)
}
