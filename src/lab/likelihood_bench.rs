//! `sillywalk bench`: particles per second of the likelihood, the CPU path
//! (all cores) against the GPU path (upload, dispatch and readback, timed
//! up to the device's completion), on a real rendered frame.

use crate::body::{BodyShape, Pose};
use crate::cues::{self, BankNeeds, FrameCues, Isa};
use crate::error::Result;
use crate::gpu::likelihood::{Decomposition, GpuLikelihood};
use crate::gpu::GpuContext;
use crate::likelihood::{limb_views, line_samples, CpuLikelihood, CueSet, FrameObs, Likelihood, LikelihoodModel};
use crate::synth::{self, SynthParams};
use rand::SeedableRng;
use serde::Serialize;
use std::time::Instant;

/// One device's speed at one particle count.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// What ran it: `cpu (N threads)` or the adapter's name.
    pub device: String,
    /// `cpu`, `gpu`, or `gpu-per-limb` (one invocation per (particle, limb)).
    pub path: String,
    pub particles: usize,
    /// The median over the rounds.
    pub per_s: f64,
    /// The slowest and the fastest round (this machine's speed varies
    /// between runs; one round: both `per_s`).
    pub per_s_min: f64,
    pub per_s_max: f64,
    pub rounds: usize,
}

/// The whole measurement.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub adapter: Option<String>,
    pub gpu_error: Option<String>,
    pub cpu_threads: usize,
    /// A row per device and particle count.
    pub rows: Vec<BenchRow>,
    /// The filter bank on the bench's 640×480 frame as a tracker with
    /// every cue computes it (the channels the cues read, all cores, into
    /// the last one's buffer), ms: the median of 5 a round, the median over the rounds.
    pub cue_bank_ms: f64,
    /// The fastest and the slowest round's of those medians.
    pub cue_bank_ms_min: f64,
    pub cue_bank_ms_max: f64,
    /// The same with every channel (as the probe and the training compute it), ms.
    pub cue_bank_every_channel_ms: f64,
    /// Mean bilinear reads per particle (all cues).
    pub reads_per_particle: f64,
    /// Measured memory bandwidth of this machine (all cores), GB/s.
    pub bandwidth_gb_s: f64,
    /// Particles/s if every bilinear read cost two 64-byte cache lines from memory.
    pub bandwidth_bound_per_s: f64,
    /// Time to upload one frame's cue planes (once per frame), ms.
    pub cue_upload_ms: Option<f64>,
}

/// Bilinear reads one particle makes with all cues (edge: 2 channels × edge
/// scales; ridge: 3 channels × each of the 2 blended scales whose table is
/// not one value; motion: 2).
pub fn reads_per_particle(model: &LikelihoodModel, obs: &FrameObs, shape: &BodyShape, pose: &Pose) -> usize {
    let views = limb_views(shape, pose, &obs.camera);
    let mut pts = Vec::new();
    let mut reads = 0;
    let read = |s: usize| model.ridge[s].constant().is_none() as usize;
    for v in views.iter().filter(|v| v.valid) {
        for (p0, p1) in v.lines {
            line_samples((p1 - p0).length(), model.spacing_px, model.max_points, &mut pts);
            reads += pts.len() * 2 * model.edge_scales.len();
        }
        line_samples((v.pb - v.pa).length(), model.spacing_px, model.max_points, &mut pts);
        let w_px = (v.ra + v.rb) * obs.camera.fx / (0.5 * (v.a.z + v.b.z));
        let (s0, s1, _) = crate::likelihood::ridge_scales(&obs.cues.scales, w_px);
        let ridge = if s0 == s1 { read(s0) } else { read(s0) + read(s1) };
        reads += pts.len() * (3 * ridge + 2);
    }
    reads
}

/// Memory bandwidth by summing a 256 MiB buffer on all cores.
pub(crate) fn measure_bandwidth() -> f64 {
    use rayon::prelude::*;
    let n = 64 << 20; // f32s
    let buf = vec![1.0f32; n];
    let mut best = 0.0f64;
    for _ in 0..3 {
        let t = Instant::now();
        let s: f32 = buf.par_chunks(1 << 16).map(|c| c.iter().sum::<f32>()).sum();
        let dt = t.elapsed().as_secs_f64();
        std::hint::black_box(s);
        best = best.max((n * 4) as f64 / dt / 1e9);
    }
    best
}

fn time_per_s(n: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    f()?; // warm-up
    let t = Instant::now();
    let mut reps = 0;
    while reps < 2 || t.elapsed().as_secs_f64() < 0.5 {
        f()?;
        reps += 1;
    }
    Ok((reps * n) as f64 / t.elapsed().as_secs_f64())
}

/// The median of a nonempty list.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The least and the largest of a list (of rounds' figures).
fn spread(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

/// Runs the benchmark for each particle count, `rounds` times over (each
/// round every count and path in turn, so that the paths share the
/// machine's slow and fast minutes).
pub fn bench_likelihood(
    counts: &[usize],
    use_gpu: bool,
    both_decompositions: bool,
    rounds: usize,
    log: &mut dyn FnMut(String),
) -> Result<BenchReport> {
    let rounds = rounds.max(1);
    let model = LikelihoodModel::bundled()?;
    let out = std::env::temp_dir().join(format!("sillywalk-bench-{}", std::process::id()));
    let walk = crate::assets::mocap("deepmimic/humanoid3d_walk.txt");
    let truth = synth::synthesize(&walk, &out, &SynthParams { frames: Some(2), ..Default::default() }, &mut |_, _| {})?;
    let frames = cues::read_frame_dir(&out.join("frames"))?;
    let now_img = cues::load_gray(&frames[1])?;
    // The banks as a tracker with every cue computes them: the channels they read.
    let needs = model.bank_needs(CueSet::ALL);
    let now = FrameCues::compute_with(&now_img, &model.cues, needs, None, Isa::best());
    let prev = FrameCues::compute_with(&cues::load_gray(&frames[0])?, &model.cues, needs, None, Isa::best());
    let _ = std::fs::remove_dir_all(&out);
    let obs = FrameObs {
        cues: &now,
        keypoints: None,
        face_feet: None,
        prev: Some(&prev),
        camera: truth.frames[1].camera,
        prev_camera: truth.frames[0].camera,
        image_cues: true,
    };
    let shape = truth.shape.clone();
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let max_n = counts.iter().copied().max().unwrap_or(0);
    let around = |p: &[f32], rng: &mut rand::rngs::StdRng| crate::random::pose_around(p, 0.05, 0.15, rng);
    let poses: Vec<Pose> = (0..max_n).map(|_| around(&truth.frames[1].pose, &mut rng)).collect();
    let before: Vec<Pose> = (0..max_n).map(|_| around(&truth.frames[0].pose, &mut rng)).collect();
    let sample = poses.len().min(256);
    let reads = poses[..sample].iter().map(|p| reads_per_particle(&model, &obs, &shape, p)).sum::<usize>() as f64
        / sample.max(1) as f64;

    let (mut gpu, gpu_error) = if use_gpu {
        match GpuContext::new().and_then(|ctx| GpuLikelihood::new(ctx, model.clone(), CueSet::ALL)) {
            Ok(g) => (Some(g), None),
            Err(e) => (None, Some(e.to_string())),
        }
    } else {
        (None, Some("not asked for (--cpu)".into()))
    };
    let adapter = gpu.as_ref().map(|g| g.backend());
    let mut split = match (&gpu, both_decompositions) {
        (Some(g), true) => Some(GpuLikelihood::with_decomposition(
            GpuContext {
                device: g.ctx.device.clone(),
                queue: g.ctx.queue.clone(),
                adapter_info: g.ctx.adapter_info.clone(),
            },
            model.clone(),
            CueSet::ALL,
            Decomposition::PerLimb,
        )?),
        _ => None,
    };
    let cue_upload_ms = match gpu.as_mut() {
        Some(g) => {
            // Warm up (lavapipe compiles the kernel at its first dispatch),
            // then time a fresh frame's upload as a track makes it once per
            // frame: its previous frame the one uploaded a frame before.
            g.run(&obs, &shape, &poses[..1], &before[..1], false)?;
            let fresh = FrameCues { id: cues::next_id(), ..now.clone() };
            let o = FrameObs {
                cues: &fresh,
                keypoints: None,
                face_feet: None,
                prev: Some(&now),
                camera: obs.camera,
                prev_camera: obs.prev_camera,
                image_cues: true,
            };
            let t = Instant::now();
            g.run(&o, &shape, &poses[..1], &before[..1], false)?;
            Some(t.elapsed().as_secs_f64() * 1000.0)
        }
        None => None,
    };
    let mut cpu = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
    // The processor named, since this machine's kind changes under it from day to day.
    let cpu_device = match processor_name() {
        Some(name) => format!("cpu ({name}, {} threads)", rayon::current_num_threads()),
        None => format!("cpu ({} threads)", rayon::current_num_threads()),
    };
    // Each (device, path, count)'s particles/s, round by round, in the order first timed.
    let mut timed: Vec<(String, &'static str, usize, Vec<f64>)> = Vec::new();
    let mut record = |device: &str, path: &'static str, n: usize, per_s: f64, log: &mut dyn FnMut(String)| {
        log(format!("device=\"{device}\" path={path} particles={n} per_s={per_s:.0}"));
        match timed.iter_mut().find(|t| t.0 == device && t.1 == path && t.2 == n) {
            Some(t) => t.3.push(per_s),
            None => timed.push((device.to_string(), path, n, vec![per_s])),
        }
    };
    // As a tracker computes it: into the buffer of a bank no longer needed.
    let mut spare = None;
    let mut bank_ms = |needs: BankNeeds| {
        let ms: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                let f = FrameCues::compute_with(&now_img, &model.cues, needs, spare.take(), Isa::best());
                let ms = t.elapsed().as_secs_f64() * 1000.0;
                spare = Some(std::hint::black_box(f));
                ms
            })
            .collect();
        median(ms)
    };
    let (mut bank, mut bank_all) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        if rounds > 1 {
            log(format!("round {} of {rounds}", round + 1));
        }
        for &n in counts {
            let (p, b) = (&poses[..n], &before[..n]);
            let mut outv = vec![0.0f32; n];
            record(&cpu_device, "cpu", n, time_per_s(n, || cpu.log_likelihood(&obs, &shape, p, b, &mut outv))?, log);
            if let Some(g) = gpu.as_mut() {
                let per_s = time_per_s(n, || g.log_likelihood(&obs, &shape, p, b, &mut outv))?;
                record(&g.backend(), "gpu", n, per_s, log);
            }
            if let Some(g) = split.as_mut() {
                let per_s = time_per_s(n, || g.log_likelihood(&obs, &shape, p, b, &mut outv))?;
                record(&g.backend(), "gpu-per-limb", n, per_s, log);
            }
        }
        bank.push(bank_ms(cpu.bank_needs()));
        bank_all.push(bank_ms(BankNeeds::ALL));
    }
    let rows = timed
        .into_iter()
        .map(|(device, path, particles, v)| {
            let (per_s_min, per_s_max) = spread(&v);
            BenchRow { device, path: path.into(), particles, per_s_min, per_s_max, rounds: v.len(), per_s: median(v) }
        })
        .collect();
    let (cue_bank_ms_min, cue_bank_ms_max) = spread(&bank);
    let (cue_bank_ms, cue_bank_every_channel_ms) = (median(bank), median(bank_all));
    let bandwidth_gb_s = measure_bandwidth();
    Ok(BenchReport {
        adapter,
        gpu_error,
        cpu_threads: rayon::current_num_threads(),
        rows,
        cue_bank_ms,
        cue_bank_ms_min,
        cue_bank_ms_max,
        cue_bank_every_channel_ms,
        reads_per_particle: reads,
        bandwidth_gb_s,
        bandwidth_bound_per_s: bandwidth_gb_s * 1e9 / (reads * 128.0),
        cue_upload_ms,
    })
}

/// The processor's model name and its widest vectors, where Linux's
/// `/proc/cpuinfo` says (`AMD EPYC, AVX-512`), for the bench's CPU rows.
pub fn processor_name() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let field = |key: &str| {
        info.lines().find_map(|l| {
            let (k, v) = l.split_once(':')?;
            (k.trim() == key).then(|| v.trim().to_string())
        })
    };
    let name = field("model name").filter(|n| !n.is_empty())?;
    let flags = field("flags").unwrap_or_default();
    let has = |f: &str| flags.split_whitespace().any(|x| x == f);
    let vectors = if has("avx512f") {
        ", AVX-512"
    } else if has("avx2") {
        ", AVX2"
    } else {
        ""
    };
    Some(format!("{name}{vectors}"))
}
