//! The whole filter bank for one 640×480 frame at four scales (σ = 1, 2, 4,
//! 8 px; exact separable kernels; contrast normalisation on), all cores.
//! The frame is a real photograph (assets/images/coffee.png) resized. Also
//! computed into the buffer of an old bank, as the tracker computes it,
//! and of the channels alone that a tracker's cues read; those also at a
//! quarter and four times the pixels (the same photograph resized), to
//! tell whether a pixel's time grows with the planes' size (memory) or
//! not (arithmetic).

use criterion::{criterion_group, criterion_main, Criterion};
use sillywalk::cues::{CueParams, FrameCues, GrayImage, Isa};
use sillywalk::likelihood::{CueSet, LikelihoodModel};
use std::path::Path;

fn frame() -> GrayImage {
    frame_of(640, 480)
}

fn frame_of(w: u32, h: u32) -> GrayImage {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/images/coffee.png");
    let img = image::open(p).expect("bundled photo").to_luma8();
    let img = image::imageops::resize(&img, w, h, image::imageops::FilterType::Triangle);
    GrayImage::from_luma8(&img)
}

fn bench(c: &mut Criterion) {
    let img = frame();
    let params = CueParams::default();
    eprintln!("threads: {}", rayon::current_num_threads());
    c.bench_function("cues/640x480/4-scales", |b| b.iter(|| FrameCues::compute(&img, &params).data.len()));
    // As a tracker computes it: into the buffer of a bank no longer read.
    let mut spare = Some(FrameCues::compute(&img, &params));
    c.bench_function("cues/640x480/4-scales-into-an-old-buffer", |b| {
        b.iter(|| {
            let f = FrameCues::compute_reusing(&img, &params, spare.take());
            let n = f.data.len();
            spare = Some(f);
            n
        })
    });
    // As a tracker with every cue computes it: the bundled model's filter
    // bank, the channels its cues read (edges at two scales, the smoothed
    // frame at one, ridges at the two whose tables are not one value), into
    // an old buffer.
    let model = LikelihoodModel::bundled().expect("the bundled model");
    let needs = model.bank_needs(CueSet::ALL);
    let mut spare = Some(FrameCues::compute(&img, &model.cues));
    c.bench_function("cues/640x480/the-channels-every-cue-reads-into-an-old-buffer", |b| {
        b.iter(|| {
            let f = FrameCues::compute_with(&img, &model.cues, needs, spare.take(), Isa::best());
            let n = f.data.len();
            spare = Some(f);
            n
        })
    });
    for (w, h) in [(320, 240), (1280, 960)] {
        let img = frame_of(w, h);
        let mut spare = Some(FrameCues::compute(&img, &model.cues));
        c.bench_function(&format!("cues/{w}x{h}/the-channels-every-cue-reads-into-an-old-buffer"), |b| {
            b.iter(|| {
                let f = FrameCues::compute_with(&img, &model.cues, needs, spare.take(), Isa::best());
                let n = f.data.len();
                spare = Some(f);
                n
            })
        });
    }
    let raw = CueParams::unnormalised(params.scales.clone());
    c.bench_function("cues/640x480/4-scales-no-contrast-norm", |b| {
        b.iter(|| FrameCues::compute(&img, &raw).data.len())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
