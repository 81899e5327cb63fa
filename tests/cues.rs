//! The filter bank on images whose responses a reader can work out.

mod common;
use sillywalk::cues::{self, steer_edge, steer_ridge, BankNeeds, Channel, CueParams, FrameCues, GrayImage, Isa};
use std::f32::consts::{FRAC_PI_2, PI};
use std::path::Path;

fn step_image(n: u32, at: u32, lo: f32, hi: f32) -> GrayImage {
    let mut img = GrayImage::filled(n, n, lo);
    for y in 0..n {
        for x in at..n {
            img.data[(y * n + x) as usize] = hi;
        }
    }
    img
}

#[test]
fn a_vertical_step_edge() {
    // Step of height h between columns 31 and 32: the edge is the line u = 32.
    let h = 0.5f32;
    let img = step_image(64, 32, 0.2, 0.2 + h);
    let cues = FrameCues::compute(&img, &CueParams::unnormalised(vec![1.0, 2.0, 4.0]));
    let mut peaks = Vec::new();
    for s in 0..3 {
        let sigma = cues.scales[s];
        let b = cues.basis(s, 32.0, 32.0).unwrap();
        // Largest for θ along the edge (vertical, θ = 90°), zero across it.
        let along = steer_edge(&b, FRAC_PI_2);
        let across = steer_edge(&b, 0.0);
        for k in 0..36 {
            let t = k as f32 * PI / 36.0;
            assert!(steer_edge(&b, t).abs() <= along.abs() + 1e-6, "σ={sigma}: θ={t} beats the edge direction");
        }
        assert!(across.abs() < 1e-5 * along.abs().max(1.0), "σ={sigma}: across {across}");
        // σ·∂I/∂u of a step of height h is h·g_σ(d)·σ = h/√(2π)·exp(−d²/2σ²) at
        // distance d from it; the sample at u = 32 averages the pixel centres
        // at d = 0.5 on either side.
        let want = h / (2.0 * PI).sqrt() * (-0.125 / (sigma * sigma)).exp();
        assert!((along - want).abs() < 0.04 * want, "σ={sigma}: {along} vs {want}");
        // Far from the edge, nothing.
        let far = steer_edge(&cues.basis(s, 5.5, 32.0).unwrap(), FRAC_PI_2);
        assert!(far.abs() < 1e-3 * want, "σ={sigma}: {far} far from the edge");
        peaks.push(along / (h / (2.0 * PI).sqrt()));
    }
    // Comparable across scales: σ-normalised responses within 15% of each other.
    let (mn, mx) = peaks.iter().fold((f32::MAX, 0.0f32), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(mx / mn < 1.15, "{peaks:?}");
}

fn photo_crop(n: u32) -> GrayImage {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/images/coffee.png");
    let img = cues::load_gray(&p).unwrap();
    let mut out = GrayImage::filled(n, n, 0.0);
    for y in 0..n {
        for x in 0..n {
            out.data[(y * n + x) as usize] = img.at(x + 200, y + 100);
        }
    }
    out
}

#[test]
fn rotating_image_and_angle_by_90_degrees_gives_the_same_responses() {
    let n = 48u32;
    let img = photo_crop(n);
    // Rotate by +90° in (u, v): (u, v) → (−v, u) about the centre, i.e.
    // new(x' = n−1−y, y' = x) = old(x, y); a direction θ becomes θ + 90°.
    let mut rot = GrayImage::filled(n, n, 0.0);
    for y in 0..n {
        for x in 0..n {
            rot.data[(x * n + (n - 1 - y)) as usize] = img.at(x, y);
        }
    }
    let params = CueParams { scales: vec![1.0, 2.0, 4.0], ..Default::default() };
    let a = FrameCues::compute(&img, &params);
    let b = FrameCues::compute(&rot, &params);
    let mut worst = 0.0f32;
    let mut largest = 0.0f32;
    for s in 0..3 {
        for &(x, y) in &[(10u32, 20u32), (24, 24), (30, 7), (3, 40), (40, 44)] {
            let (u, v) = (x as f32 + 0.5, y as f32 + 0.5);
            let (u2, v2) = ((n - 1 - y) as f32 + 0.5, x as f32 + 0.5);
            let ba = a.basis(s, u, v).unwrap();
            let bb = b.basis(s, u2, v2).unwrap();
            for k in 0..8 {
                let t = k as f32 * PI / 8.0;
                let (e1, e2) = (steer_edge(&ba, t), steer_edge(&bb, t + FRAC_PI_2));
                let (r1, r2) = (steer_ridge(&ba, t), steer_ridge(&bb, t + FRAC_PI_2));
                worst = worst.max((e1 - e2).abs()).max((r1 - r2).abs());
                largest = largest.max(e1.abs()).max(r1.abs());
            }
            let (m1, m2) = (a.sample(Channel::Smooth, s, u, v).unwrap(), b.sample(Channel::Smooth, s, u2, v2).unwrap());
            worst = worst.max((m1 - m2).abs());
        }
    }
    assert!(largest > 0.05, "the photo crop has structure ({largest})");
    assert!(worst < 1e-4 * largest.max(1.0), "worst difference {worst} (largest response {largest})");
}

#[test]
fn a_bar_peaks_at_the_scale_its_width_predicts() {
    // A bright vertical bar of width w: with σ^(2γ) normalisation, γ = 3/4
    // (Lindeberg), the second derivative across it at its centre is
    // ∝ σ^(2γ−3)·exp(−w²/8σ²), largest at σ = w/√(4(3 − 2γ)) = w/√6.
    for &w in &[8u32, 12, 16] {
        let n = 160u32;
        let mut img = GrayImage::filled(n, n, 0.3);
        let x0 = n / 2 - w / 2;
        for y in 0..n {
            for x in x0..x0 + w {
                img.data[(y * n + x) as usize] = 0.8;
            }
        }
        let scales: Vec<f32> = (4..=56).map(|k| k as f32 * 0.25).collect();
        let cues = FrameCues::compute(&img, &CueParams::unnormalised(scales.clone()));
        let centre = (x0 + w / 2) as f32; // the bar's centre line u = x0 + w/2
        let resp: Vec<f32> =
            (0..scales.len()).map(|s| steer_ridge(&cues.basis(s, centre, 80.0).unwrap(), FRAC_PI_2)).collect();
        let best = (0..scales.len()).max_by(|&a, &b| resp[a].total_cmp(&resp[b])).unwrap();
        let want = w as f32 / 6f32.sqrt();
        assert!((scales[best] - want).abs() <= 0.3, "w={w}: peak at σ={} want {want}", scales[best]);
        // Across the bar (θ = 0) the steered ridge response is negative.
        assert!(steer_ridge(&cues.basis(best, centre, 80.0).unwrap(), 0.0) < 0.0);
    }
}

#[test]
fn planes_index_and_bilinear_borders() {
    let mut img = GrayImage::filled(8, 6, 0.0);
    for (i, v) in img.data.iter_mut().enumerate() {
        *v = i as f32 / 48.0;
    }
    let cues = FrameCues::compute(&img, &CueParams::unnormalised(vec![1.0, 2.0]));
    assert_eq!(cues.index.len(), 2 * cues::NUM_CHANNELS);
    let nc = cues::NUM_CHANNELS;
    // Scale after scale, each scale's groups (the edge's two channels, the
    // ridge's three, the smoothed frame) after each other, each group
    // interleaved pixel by pixel.
    let groups: [&[Channel]; 3] =
        [&[Channel::Fx, Channel::Fy], &[Channel::Fxx, Channel::Fxy, Channel::Fyy], &[Channel::Smooth]];
    for (i, ix) in cues.index.iter().enumerate() {
        let (s, c) = (i / nc, cues::CHANNELS[i % nc]);
        let g = groups.iter().position(|g| g.contains(&c)).unwrap();
        let before: usize = groups[..g].iter().map(|g| g.len()).sum();
        let k = groups[g].iter().position(|&d| d == c).unwrap();
        assert_eq!(ix.offset as usize, s * nc * 48 + before * 48 + k, "{c:?} of scale {s}");
        assert_eq!((ix.width, ix.height, ix.stride as usize), (8, 6, groups[g].len()), "{c:?} of scale {s}");
    }
    assert_eq!(cues.data.len(), 2 * cues::NUM_CHANNELS * 48);
    let (p, _) = cues.plane(Channel::Smooth, 1);
    // At a pixel centre the sample is the pixel; halfway between, the mean.
    assert_eq!(cues.sample(Channel::Smooth, 1, 3.5, 2.5), Some(p[2 * 8 + 3]));
    let mid = cues.sample(Channel::Smooth, 1, 4.0, 2.5).unwrap();
    assert!((mid - 0.5 * (p[2 * 8 + 3] + p[2 * 8 + 4])).abs() < 1e-6);
    // The outermost centres are inside; beyond them is outside.
    assert_eq!(cues.sample(Channel::Smooth, 1, 7.5, 5.5), Some(p[47]));
    assert!(cues.sample(Channel::Smooth, 1, 7.6, 3.0).is_none());
    assert!(cues.sample(Channel::Smooth, 1, 0.4, 3.0).is_none());
    assert!(cues.sample(Channel::Smooth, 1, f32::NAN, 3.0).is_none());
}

#[test]
fn contrast_normalisation_divides_strong_edges_by_their_contrast() {
    // The same edge at two clear contrasts (steps of 0.5 and 0.3) gives
    // nearly the same normalised response, though the raw ones differ 5:3;
    // a faint one (0.08) is damped by the tanh rather than blown up.
    let p = CueParams { scales: vec![2.0], ..Default::default() };
    let e = |lo: f32, hi: f32| {
        steer_edge(&FrameCues::compute(&step_image(64, 32, lo, hi), &p).basis(0, 32.0, 32.0).unwrap(), FRAC_PI_2)
    };
    let (ea, eb, ec) = (e(0.2, 0.7), e(0.3, 0.6), e(0.4, 0.48));
    assert!((ea / eb - 1.0).abs() < 0.1, "{ea} vs {eb}");
    assert!(ec < 0.5 * eb, "faint edge {ec} vs {eb}");
    // And a flat image stays at zero rather than blowing up noise.
    let flat =
        FrameCues::compute(&GrayImage::filled(32, 32, 0.5), &CueParams { scales: vec![2.0], ..Default::default() });
    assert!(flat.data.iter().all(|v| v.is_finite()));
}

#[test]
fn bad_frame_folders_name_the_frame() {
    let d = common::tmpdir("cues");
    let e = cues::read_frame_dir(&d).unwrap_err().to_string();
    assert!(e.contains("no frames") && e.contains(&d.display().to_string()), "{e}");
    GrayImage::filled(16, 12, 0.5).to_luma8().save(d.join("000000.png")).unwrap();
    GrayImage::filled(16, 10, 0.5).to_luma8().save(d.join("000001.png")).unwrap();
    let e = cues::read_frame_dir(&d).unwrap_err().to_string();
    assert!(e.contains("000001.png") && e.contains("16×10") && e.contains("16×12"), "{e}");
    std::fs::remove_file(d.join("000001.png")).unwrap();
    std::fs::write(d.join("000002.png"), b"not a png at all").unwrap();
    let e = cues::read_frame_dir(&d).unwrap_err().to_string();
    assert!(e.contains("000002.png") && e.contains("not a readable image"), "{e}");
    let e = cues::load_gray(&d.join("000002.png")).unwrap_err().to_string();
    assert!(e.contains("000002.png"), "{e}");
}

#[test]
fn box_smoothing_approximates_the_gaussian() {
    // The contrast window's three-box approximation against the exact
    // separable Gaussian on a real photograph: RMS error under 2.5% of
    // the image's RMS, at the window widths the bank uses.
    use sillywalk::cues::gauss;
    let img = photo_crop(96);
    let (w, h) = (96usize, 96usize);
    for sigma in [2.0f32, 4.0, 8.0] {
        let mut exact = img.data.clone();
        let mut tmp = vec![0.0; w * h];
        gauss::smooth(&mut exact, w, h, &gauss::Kernels::smoothing(sigma), &mut tmp);
        let mut approx = img.data.clone();
        gauss::box_smooth(&mut approx, w, h, sigma, &mut tmp);
        let rms = |v: &[f32]| (v.iter().map(|x| x * x).sum::<f32>() / v.len() as f32).sqrt();
        let diff: Vec<f32> = exact.iter().zip(&approx).map(|(a, b)| a - b).collect();
        let rel = rms(&diff) / rms(&exact);
        assert!(rel < 0.025, "σ={sigma}: relative RMS error {rel}");
        eprintln!("σ={sigma}: box approximation relative RMS error {rel:.4}");
    }
}

#[test]
fn a_bank_computed_into_an_old_frames_buffer_is_the_fresh_bank_to_the_bit() {
    // As a tracker computes them: each frame's bank into the buffer of the
    // one before, the threads' scratch kept from frame to frame — here
    // across frames of two sizes (a buffer of the wrong size replaced, a
    // larger scratch reused) and in another order than the banks they are
    // compared with, so that anything left over from the frame before
    // would show.
    let params = CueParams::default();
    let imgs = [photo_crop(96), step_image(96, 40, 0.1, 0.8), photo_crop(48)];
    let want: Vec<FrameCues> = imgs.iter().map(|img| FrameCues::compute(img, &params)).collect();
    let mut spare = None;
    for k in [1, 2, 0, 1, 0, 2, 2] {
        let got = FrameCues::compute_reusing(&imgs[k], &params, spare.take());
        assert_eq!((got.width, got.height, &got.index), (want[k].width, want[k].height, &want[k].index));
        assert_eq!(got.data.len(), want[k].data.len());
        assert!(got.data.iter().zip(&want[k].data).all(|(x, y)| x.to_bits() == y.to_bits()), "frame {k}");
        spare = Some(got);
    }
}

#[test]
fn the_bank_is_the_same_to_the_bit_with_the_processors_widest_instructions_and_without() {
    let best = Isa::best();
    if !best.avx2() {
        eprintln!("SKIPPED: this processor has no AVX2, so the bank has only its baseline instructions");
        return;
    }
    for params in [CueParams::default(), CueParams::unnormalised(vec![0.7, 3.0, 9.0])] {
        for img in [photo_crop(97), step_image(33, 12, 0.2, 0.9)] {
            let a = FrameCues::compute_with(&img, &params, BankNeeds::ALL, None, Isa::PORTABLE);
            let b = FrameCues::compute_with(&img, &params, BankNeeds::ALL, None, best);
            assert_eq!(a.data.len(), b.data.len());
            assert!(a.data.iter().zip(&b.data).all(|(x, y)| x.to_bits() == y.to_bits()), "{params:?}");
        }
    }
}

#[test]
fn a_bank_of_some_channels_is_the_full_banks_there_and_holds_nothing_else() {
    let img = photo_crop(61);
    for params in [CueParams::default(), CueParams::unnormalised(vec![1.0, 2.0, 4.0])] {
        let full = FrameCues::compute(&img, &params);
        for needs in [
            BankNeeds { edge: 0b0110, ridge: 0b1111, smooth: 0b0010 },
            BankNeeds { edge: 0b0001, ridge: 0, smooth: 0 },
            BankNeeds { edge: 0, ridge: 0b0100, smooth: 0b0001 },
            BankNeeds { edge: 0, ridge: 0, smooth: 0b0100 },
            BankNeeds::NONE,
        ] {
            let some = FrameCues::compute_with(&img, &params, needs, None, Isa::best());
            assert_eq!(some.needs, needs);
            let mut places = 0;
            for s in 0..params.scales.len() {
                for c in cues::CHANNELS.into_iter().filter(|&c| needs.has(s, c)) {
                    let (a, ix) = some.plane(c, s);
                    let (b, _) = full.plane(c, s);
                    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "{needs:?}: {c:?} {s}");
                    places += 1;
                    // Its group's channels, and they alone, interleaved.
                    let group = match c {
                        Channel::Fx | Channel::Fy => 2,
                        Channel::Fxx | Channel::Fxy | Channel::Fyy => 3,
                        Channel::Smooth => 1,
                    };
                    assert_eq!(ix.stride as usize, group);
                }
            }
            // The channels left out take no room (nor a buffer the others
            // would have to be interleaved past).
            assert_eq!(some.data.len(), places * (img.width * img.height) as usize, "{needs:?}");
        }
    }
}
