//! Forward kinematics of a batch of poses: the CPU (one core, the mirror's
//! code path) against the GPU kernel, upload, dispatch and readback
//! included, timed up to the device's completion (the readback waits on it).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sillywalk::body::{self, BodyShape, Pose};
use sillywalk::gpu::{forward_kinematics::GpuForwardKinematics, GpuContext};
use sillywalk::mocap::{self, retarget};
use std::path::Path;

fn poses(n: usize) -> (BodyShape, Vec<Pose>) {
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap/deepmimic/humanoid3d_walk.txt");
    let clip = mocap::load(&walk, &Default::default()).expect("bundled walk");
    let rt = retarget::retarget(&clip, None).expect("retargets");
    let p = (0..n).map(|i| rt.poses[i % rt.poses.len()]).collect();
    (rt.shape, p)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("forward_kinematics");
    let gpu = match GpuContext::new() {
        Ok(ctx) => Some(ctx),
        Err(e) => {
            eprintln!("GPU cases skipped: {e}");
            None
        }
    };
    if let Some(ctx) = &gpu {
        eprintln!("adapter: {}", ctx.adapter_name());
    }
    for n in [1024usize, 16384] {
        let (shape, ps) = poses(n);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("cpu", n), &ps, |b, ps| {
            b.iter(|| ps.iter().map(|p| body::forward_kinematics(&shape, p).joints[2].y).sum::<f32>())
        });
        if let Some(ctx) = &gpu {
            let mut fk = GpuForwardKinematics::new(ctx).expect("pipeline");
            fk.run(ctx, &shape, &ps).expect("warm-up");
            g.bench_with_input(BenchmarkId::new("gpu", n), &ps, |b, ps| {
                b.iter(|| fk.run(ctx, &shape, ps).expect("runs").len())
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
