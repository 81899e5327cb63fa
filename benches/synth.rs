//! Rendering speed of the synthetic world: the bundled walk at 640×480,
//! with and without motion blur (4 sub-frames), PNG writing and truth
//! included, all cores.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sillywalk::synth::{synthesize, SynthParams};
use std::path::Path;

fn bench(c: &mut Criterion) {
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap/deepmimic/humanoid3d_walk.txt");
    let out = std::env::temp_dir().join(format!("sillywalk-bench-synth-{}", std::process::id()));
    let mut g = c.benchmark_group("synth/640x480/walk");
    let frames = 10;
    g.throughput(Throughput::Elements(frames as u64));
    for (name, blur) in [("no-blur", 1), ("blur-4", 4)] {
        let p = SynthParams { frames: Some(frames), blur_samples: blur, ..Default::default() };
        g.bench_function(name, |b| {
            b.iter(|| synthesize(&walk, &out, &p, &mut |_, _| {}).expect("renders").frames.len())
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
