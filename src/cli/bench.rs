//! `sillywalk bench`: particles per second of the likelihood, CPU path
//! against GPU path; with `--knn`, the textural prior's k-NN search.

use super::{Printer, Summary};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Particle counts, comma-separated
    #[arg(long, default_value = "256,1024,4096,16384,65536", value_delimiter = ',')]
    particles: Vec<usize>,
    /// Also write the figures as JSON
    #[arg(long)]
    json: Option<PathBuf>,
    /// The CPU path only
    #[arg(long)]
    cpu: bool,
    /// Also time the GPU kernel split one invocation per (particle, limb)
    #[arg(long)]
    both_decompositions: bool,
    /// Time every count and path this many times over, in turn, and give each one's median and range
    #[arg(long, default_value_t = 1)]
    rounds: usize,
    /// Instead: time the textural prior's k-NN search (k-d tree against every window) over these database sizes
    #[arg(long, value_delimiter = ',')]
    knn: Vec<usize>,
    /// Instead: time the built-in detector (BlazePose, static-image mode) on this many frames of the bundled 1080×1920 video
    #[arg(long)]
    detect: Option<usize>,
}

/// The largest particle count or k-NN database the bench sets up.
const MAX_BENCH_SIZE: usize = 10_000_000;

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    if let Some(n) = a.detect {
        return detect(n, a, p);
    }
    if a.knn.is_empty() {
        likelihood(a, p)
    } else {
        knn(a, p)
    }
}

/// The detector's frames per second on the CPU path: each frame decoded
/// first (timed apart), then the detection model, the region and the
/// landmark model, timed per frame; the median over the frames.
fn detect(n: usize, a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    use sillywalk::detect::blazepose::{detection_to_roi, BlazePose, RgbFrame};
    super::check_count("detect", n, 1..=100)?;
    let video = sillywalk::assets::pose2sim("videos/cam01.mp4");
    let src = sillywalk::video::FrameSource::video(
        &video,
        &sillywalk::video::FrameSelection { count: Some(n), ..Default::default() },
    )?;
    let (w, h) = src.size();
    let t = std::time::Instant::now();
    let frames: Vec<RgbFrame> = src
        .rgb_frames()?
        .map(|d| d.map(|data| RgbFrame { width: w as usize, height: h as usize, data }))
        .collect::<sillywalk::Result<_>>()?;
    let decode_ms = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    // Per frame: detection, landmarks, both (ms), and video mode's frame (ms), medians.
    let fps = src.fps().map_or(30.0, f64::from);
    let time = |bp: &BlazePose, frames: &[RgbFrame]| -> anyhow::Result<[f64; 4]> {
        let (mut det, mut lmk, mut all, mut vid) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for f in frames {
            let t0 = std::time::Instant::now();
            let d = bp.detect(f)?;
            let t1 = std::time::Instant::now();
            if let Some(d) = d.first() {
                bp.landmarks(f, &detection_to_roi(d, f.width, f.height))?;
            }
            let t2 = std::time::Instant::now();
            det.push((t1 - t0).as_secs_f64() * 1e3);
            lmk.push((t2 - t1).as_secs_f64() * 1e3);
            all.push((t2 - t0).as_secs_f64() * 1e3);
        }
        let mut video = sillywalk::detect::video::VideoMode::new();
        for f in frames {
            let t0 = std::time::Instant::now();
            video.next(bp, f, 1.0 / fps, None)?;
            vid.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        Ok([median(det), median(lmk), median(all), median(vid)])
    };
    let mut bp = BlazePose::bundled()?;
    let [det, lmk, all, vid] = time(&bp, &frames)?;
    // The GPU path on at most 2 frames (on a software adapter a frame takes seconds).
    let gpu = if a.cpu {
        None
    } else {
        match sillywalk::gpu::GpuContext::new() {
            Ok(ctx) => {
                let name = ctx.adapter_name().to_string();
                bp.use_gpu(std::sync::Arc::new(ctx))?;
                bp.detect(&frames[0])?; // the first dispatches build the driver's pipelines
                let k = n.min(2);
                Some((name, k, time(&bp, &frames[..k])?))
            }
            Err(e) => {
                p.warn(format!("bench: no GPU path ({e}); the CPU path only"));
                None
            }
        }
    };
    let threads = rayon::current_num_threads();
    p.line(format!(
        "| path | frames/s ({w}×{h}, static-image mode) | frames/s (video mode) | detection ms | landmarks ms | frames timed |"
    ));
    p.line("| --- | ---: | ---: | ---: | ---: | ---: |");
    p.line(format!("| CPU ({threads} threads) | {:.1} | {:.1} | {det:.1} | {lmk:.1} | {n} |", 1e3 / all, 1e3 / vid));
    match &gpu {
        Some((name, k, [gd, gl, ga, gv])) => {
            p.line(format!("| GPU ({name}) | {:.2} | {:.2} | {gd:.1} | {gl:.1} | {k} |", 1e3 / ga, 1e3 / gv))
        }
        None => p.line("| GPU | – (no adapter, or --cpu) | – | – | – | – |"),
    }
    p.line(format!("(decoding by ffmpeg, apart: {decode_ms:.1} ms a frame)"));
    if let Some(path) = &a.json {
        let mut rows = vec![
            serde_json::json!({"device": "cpu", "path": "cpu", "frames_per_s": 1e3 / all, "video_frames_per_s": 1e3 / vid, "detect_ms": det, "landmarks_ms": lmk, "frames": n}),
        ];
        if let Some((name, k, [gd, gl, ga, gv])) = &gpu {
            rows.push(serde_json::json!({"device": name, "path": "gpu", "frames_per_s": 1e3 / ga, "video_frames_per_s": 1e3 / gv, "detect_ms": gd, "landmarks_ms": gl, "frames": k}));
        }
        let v = serde_json::json!({"kind": "detect", "size": [w, h], "rows": rows, "decode_ms": decode_ms});
        sillywalk::error::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    Ok(Summary::new("bench")
        .val("kind", "detect")
        .val("frames", n)
        .val("size", format!("{w}x{h}"))
        .num("cpu_frames_per_s", 1e3 / all, 1)
        .num("cpu_video_frames_per_s", 1e3 / vid, 1)
        .num("detect_ms", det, 1)
        .num("landmarks_ms", lmk, 1)
        .num("decode_ms", decode_ms, 1)
        .val("threads", threads)
        .opt_num("gpu_frames_per_s", gpu.as_ref().map(|g| 1e3 / g.2[2]), 2))
}

fn knn(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    if a.knn.iter().any(|&n| n == 0 || n > MAX_BENCH_SIZE) {
        anyhow::bail!("--knn needs database sizes from 1 to {MAX_BENCH_SIZE}");
    }
    let models = sillywalk::prior::MotionModels::read(&sillywalk::assets::motion_priors())?;
    let rows = sillywalk::lab::knn_bench::bench_knn(&models.textural, &a.knn, 500, &mut |r| {
        p.note(format!(
            "bench: windows={} tree_us={:.2} brute_us={:.1} recall={:.3} build_s={:.2}",
            r.windows, r.tree_us_per_query, r.brute_us_per_query, r.recall, r.build_s
        ))
    });
    if let Some(path) = &a.json {
        sillywalk::error::write_atomic(path, serde_json::to_string_pretty(&rows)?.as_bytes())?;
    }
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    Ok(Summary::new("bench")
        .val("kind", "knn")
        .val("windows", format!("{}..{}", first.windows, last.windows))
        .val("tree_us", format!("{:.2}..{:.2}", first.tree_us_per_query, last.tree_us_per_query))
        .val("brute_us", format!("{:.1}..{:.1}", first.brute_us_per_query, last.brute_us_per_query))
        .val("k", models.textural.k)
        .val("leaves", sillywalk::prior::textural::SEARCH_LEAVES))
}

fn likelihood(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    if a.particles.is_empty() || a.particles.iter().any(|&n| n == 0 || n > MAX_BENCH_SIZE) {
        anyhow::bail!("--particles needs counts from 1 to {MAX_BENCH_SIZE}");
    }
    super::check_count("rounds", a.rounds, 1..=20)?;
    let r = sillywalk::lab::likelihood_bench::bench_likelihood(
        &a.particles,
        !a.cpu,
        a.both_decompositions,
        a.rounds,
        &mut |l| p.note(format!("bench: {l}")),
    )?;
    if let Some(e) = &r.gpu_error {
        p.warn(format!("bench: no GPU path ({e}); the CPU path only"));
    }
    p.line(format!("| particles | CPU ({} threads) particles/s | GPU particles/s | GPU/CPU |", r.cpu_threads));
    p.line("| ---: | ---: | ---: | ---: |");
    let row = |n: usize, path: &str| r.rows.iter().find(|x| x.particles == n && x.path == path);
    let at = |n: usize, path: &str| row(n, path).map(|x| x.per_s);
    // A cell: the median, and over several rounds the range beside it.
    let cell = |n: usize, path: &str| {
        row(n, path).map(|x| {
            if x.rounds > 1 {
                format!("{:.0} ({:.0}–{:.0})", x.per_s, x.per_s_min, x.per_s_max)
            } else {
                format!("{:.0}", x.per_s)
            }
        })
    };
    let mut last = (0, 0.0, None);
    for &n in &a.particles {
        let cpu = at(n, "cpu").unwrap_or(f64::NAN);
        let c = cell(n, "cpu").unwrap_or_else(|| "-".into());
        let gpu = at(n, "gpu");
        p.line(match (cell(n, "gpu"), cell(n, "gpu-per-limb"), gpu) {
            (Some(g), Some(gl), Some(gv)) => format!("| {n} | {c} | {g} (per limb: {gl}) | {:.2} |", gv / cpu),
            (Some(g), None, Some(gv)) => format!("| {n} | {c} | {g} | {:.2} |", gv / cpu),
            _ => format!("| {n} | {c} | - | - |"),
        });
        last = (n, cpu, gpu);
    }
    p.line(format!(
        "reads per particle {:.0}; memory bandwidth {:.1} GB/s; bound if every read missed cache: {:.0} particles/s; cue upload {} ms a frame; filter bank {:.1} ms a 640x480 frame (the channels every cue reads; {:.1} with every channel)",
        r.reads_per_particle,
        r.bandwidth_gb_s,
        r.bandwidth_bound_per_s,
        r.cue_upload_ms.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into()),
        r.cue_bank_ms,
        r.cue_bank_every_channel_ms
    ));
    if a.rounds > 1 {
        p.line(format!(
            "{} rounds: each cell the median (the slowest–the fastest round); the filter bank {:.1}–{:.1} ms over the rounds",
            a.rounds, r.cue_bank_ms_min, r.cue_bank_ms_max
        ));
    }
    if let Some(path) = &a.json {
        sillywalk::error::write_atomic(path, serde_json::to_string_pretty(&r)?.as_bytes())?;
    }
    let (n, cpu, gpu) = last;
    Ok(Summary::new("bench")
        .val("kind", "likelihood")
        .val("particles", n)
        .num("cpu_per_s", cpu, 0)
        .opt_num("gpu_per_s", gpu, 0)
        .opt_num("ratio", gpu.map(|g| g / cpu), 2)
        .num("cue_bank_ms", r.cue_bank_ms, 1)
        .val("rounds", a.rounds)
        .val("adapter", r.adapter.as_deref().unwrap_or("none")))
}
