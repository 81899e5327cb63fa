//! The likelihood, CPU path (all cores) against the GPU path (upload,
//! dispatch and readback, timed to completion), on a real rendered frame —
//! the same measurement as `sillywalk bench`, under criterion.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::SeedableRng;
use sillywalk::body::Pose;
use sillywalk::cues::{self, FrameCues};
use sillywalk::gpu::likelihood::GpuLikelihood;
use sillywalk::gpu::GpuContext;
use sillywalk::likelihood::{CpuLikelihood, CueSet, FrameObs, Likelihood, LikelihoodModel};
use sillywalk::synth::{self, SynthParams};

fn bench(c: &mut Criterion) {
    let model = LikelihoodModel::bundled().expect("bundled model");
    let out = std::env::temp_dir().join(format!("sillywalk-bench-lk-{}", std::process::id()));
    let walk = sillywalk::assets::mocap("deepmimic/humanoid3d_walk.txt");
    let truth = synth::synthesize(&walk, &out, &SynthParams { frames: Some(2), ..Default::default() }, &mut |_, _| {})
        .expect("renders");
    let frames = cues::read_frame_dir(&out.join("frames")).expect("frames");
    let now = FrameCues::compute(&cues::load_gray(&frames[1]).unwrap(), &model.cues);
    let prev = FrameCues::compute(&cues::load_gray(&frames[0]).unwrap(), &model.cues);
    let obs = FrameObs {
        cues: &now,
        keypoints: None,
        face_feet: None,
        prev: Some(&prev),
        camera: truth.frames[1].camera,
        prev_camera: truth.frames[0].camera,
        image_cues: true,
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let mut around = |p: &[f32]| -> Pose { sillywalk::random::pose_around(p, 0.05, 0.15, &mut rng) };
    let n = 4096;
    let poses: Vec<Pose> = (0..n).map(|_| around(&truth.frames[1].pose)).collect();
    let before: Vec<Pose> = (0..n).map(|_| around(&truth.frames[0].pose)).collect();
    let mut outv = vec![0.0f32; n];
    let mut g = c.benchmark_group("likelihood");
    g.throughput(Throughput::Elements(n as u64));
    let mut cpu = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
    g.bench_with_input(BenchmarkId::new("cpu", n), &n, |b, _| {
        b.iter(|| cpu.log_likelihood(&obs, &truth.shape, &poses, &before, &mut outv).unwrap())
    });
    match GpuContext::new().and_then(|ctx| GpuLikelihood::new(ctx, model, CueSet::ALL)) {
        Ok(mut gpu) => {
            eprintln!("adapter: {}", gpu.backend());
            g.bench_with_input(BenchmarkId::new("gpu", n), &n, |b, _| {
                b.iter(|| gpu.log_likelihood(&obs, &truth.shape, &poses, &before, &mut outv).unwrap())
            });
        }
        Err(e) => eprintln!("GPU case skipped: {e}"),
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
