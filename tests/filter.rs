//! The particle filter: resampling, angle means, impossible frames, and a
//! short track end to end on the GPU (lavapipe in CI).

use glam::Vec3;
use rand::{RngExt, SeedableRng};
use sillywalk::body::{self, BodyShape, Dof, Pose};
use sillywalk::cues::BankNeeds;
use sillywalk::filter::{self, sequence as track, FilterOptions, Particle, ParticleFilter};
use sillywalk::gpu::likelihood::GpuLikelihood;
use sillywalk::likelihood::{CpuLikelihood, CueSet, FrameObs, Likelihood, LikelihoodModel};
use sillywalk::synth::{self, SynthParams};
use std::path::Path;
use std::process::Command;

#[test]
fn systematic_resampling_keeps_the_weights() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let raw: Vec<f32> = (0..50).map(|_| rng.random::<f32>().powi(3)).collect();
    let s: f32 = raw.iter().sum();
    let w: Vec<f32> = raw.iter().map(|x| x / s).collect();
    let n = 10_000;
    for _ in 0..20 {
        let idx = filter::systematic_resample(&w, n, rng.random::<f32>());
        let mut count = vec![0usize; w.len()];
        for i in idx {
            count[i] += 1;
        }
        // Systematic resampling gives every particle floor or ceil of n·w copies.
        for (c, wi) in count.iter().zip(&w) {
            let e = n as f32 * wi;
            assert!((*c as f32 - e).abs() <= 1.0 + 1e-3, "{c} copies for an expected {e}");
        }
    }
}

#[test]
fn weights_normalise_in_log_space() {
    // Log-weights far below zero (as real likelihoods give) normalise without underflow.
    let w = filter::normalise(&[-10_000.0, -10_001.0, f32::NEG_INFINITY]).unwrap();
    assert!((w[0] - 1.0 / (1.0 + (-1.0f32).exp())).abs() < 1e-6 && w[2] == 0.0);
    assert!(filter::normalise(&[f32::NEG_INFINITY, f32::NAN]).is_none());
    assert!((filter::ess(&[0.25; 4]) - 4.0).abs() < 1e-5);
}

#[test]
fn the_mean_of_angles_across_pi() {
    let mut a = body::rest_pose(Vec3::ZERO);
    let mut b = a;
    a[Dof::RootYaw as usize] = 3.1;
    b[Dof::RootYaw as usize] = -3.1;
    let ps = [Particle::new(a, a), Particle::new(b, b)];
    let m = filter::weighted_mean(&ps, &[0.5, 0.5]);
    let yaw = m[Dof::RootYaw as usize];
    assert!((yaw.abs() - std::f32::consts::PI).abs() < 1e-3, "mean yaw {yaw}, not 0");
    // Unequal weights lean toward the heavier, still across the seam.
    let m = filter::weighted_mean(&ps, &[0.75, 0.25]);
    assert!(m[Dof::RootYaw as usize] > 3.1 || m[Dof::RootYaw as usize] < -3.1);
}

/// A likelihood of each pose alone, whatever the frame: its log and its name.
struct PerPose(fn(&Pose) -> f32, &'static str);
impl Likelihood for PerPose {
    fn log_likelihood(
        &mut self,
        _: &FrameObs,
        _: &BodyShape,
        poses: &[Pose],
        _: &[Pose],
        out: &mut [f32],
    ) -> sillywalk::Result<()> {
        for (o, p) in out.iter_mut().zip(poses) {
            *o = (self.0)(p);
        }
        Ok(())
    }
    fn backend(&self) -> String {
        self.1.into()
    }
}

/// A blank 32×24 frame's cues and a camera 4 m off looking at it.
fn blank_frame() -> (sillywalk::cues::FrameCues, sillywalk::camera::PinholeCamera) {
    let img = sillywalk::cues::GrayImage::filled(32, 24, 0.5);
    let cues = sillywalk::cues::FrameCues::compute(&img, &Default::default());
    let cam =
        sillywalk::camera::PinholeCamera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 1.0, 0.0), 40.0, 32, 24);
    (cues, cam)
}

#[test]
fn an_impossible_frame_is_reported_not_nan() {
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let pose = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    let mut f = ParticleFilter::new(&pose, FilterOptions { particles: 64, ..Default::default() });
    let (cues, cam) = blank_frame();
    let obs = FrameObs::image_only(&cues, None, cam);
    let mut lk = PerPose(|_| f32::NEG_INFINITY, "impossible");
    let e = f.step(&prior, Some(&mut lk), &obs, &BodyShape::default()).unwrap();
    assert!(e.lost && e.ess == 0.0);
    assert!(e.mean.iter().all(|v| v.is_finite()));
}

#[test]
fn the_place_spread_moves_the_root_s_place_alone_and_only_where_the_image_alone_steers() {
    // The smooth prior without noise from a cloud at rest: each particle is
    // predicted where it stands, so every particle after the frame is some
    // starting particle exactly, in whatever entries no layer moved.
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let pose = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    let (cues, cam) = blank_frame();
    let place = |p: &Pose| p[..body::NUM_TRANSLATION].to_vec();
    let rest = |p: &Pose| p[body::NUM_TRANSLATION..].to_vec();
    // Weights that prefer poses near one point (every entry 0.1), sharply
    // enough that a spread cloud's differ.
    let mut bowl = PerPose(|p| -50.0 * p.iter().map(|v| (v - 0.1).powi(2)).sum::<f32>(), "bowl");
    // Keypoints enough to fit (wherever they lie: the bowl does not read them).
    let kp = sillywalk::formats::Frame2d {
        joints: [glam::Vec2::new(16.0, 12.0); body::NUM_JOINTS],
        confidence: [1.0; body::NUM_JOINTS],
    };
    // (place spread, annealing layers, keypoints on the frame) → (the
    // place moved, the limbs and the facing moved).
    let cases = [
        (0.5, 1, false, (true, false)),
        (0.5, 1, true, (false, false)),
        (0.0, 2, false, (true, true)),
        (0.0, 1, false, (false, false)),
    ];
    for (place_spread, layers, with_keypoints, expected) in cases {
        let opts = FilterOptions { particles: 64, layers, place_spread, prior_spread: 0.0, ..Default::default() };
        let mut f = ParticleFilter::new(&pose, opts);
        let before: Vec<Pose> = f.particles.iter().map(|p| p.pose).collect();
        let mut obs = FrameObs::image_only(&cues, None, cam);
        if with_keypoints {
            obs.keypoints = Some(&kp);
        }
        f.step(&prior, Some(&mut bowl), &obs, &BodyShape::default()).unwrap();
        let moved = |part: &dyn Fn(&Pose) -> Vec<f32>| {
            f.particles.iter().any(|p| before.iter().all(|b| part(b) != part(&p.pose)))
        };
        let got = (moved(&place), moved(&rest));
        assert_eq!(
            got, expected,
            "place_spread={place_spread} layers={layers} keypoints={with_keypoints}: (place moved, the rest moved)"
        );
    }
}

#[test]
fn the_place_spread_is_capped() {
    // A cloud spread a metre about its place: half its spread would move
    // each particle by half a metre; capped at a millimetre, each moves by
    // at most a few. Each particle's origin is the starting particle with
    // its limbs (the prior predicts without noise, the spread leaves them).
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let pose = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    let (cues, cam) = blank_frame();
    let obs = FrameObs::image_only(&cues, None, cam);
    let mut flat = PerPose(|_| 0.0, "flat");
    for (cap, within) in [(0.001, true), (f32::INFINITY, false)] {
        let opts = FilterOptions {
            particles: 64,
            init_spread: (1.0, 0.1),
            place_spread: 0.5,
            place_spread_max_m: cap,
            prior_spread: 0.0,
            ..Default::default()
        };
        let mut f = ParticleFilter::new(&pose, opts);
        let before: Vec<Pose> = f.particles.iter().map(|p| p.pose).collect();
        f.step(&prior, Some(&mut flat), &obs, &BodyShape::default()).unwrap();
        let most = f
            .particles
            .iter()
            .map(|p| {
                let origin = before.iter().find(|b| b[body::NUM_TRANSLATION..] == p.pose[body::NUM_TRANSLATION..]);
                let o = origin.expect("every particle's limbs are a starting particle's");
                (0..body::NUM_TRANSLATION).map(|k| (p.pose[k] - o[k]).abs()).fold(0.0f32, f32::max)
            })
            .fold(0.0f32, f32::max);
        assert_eq!(most < 0.006, within, "cap {cap}: the most a place moved, {most} m");
    }
}

/// Four frames of the walk rendered into a fresh folder `name`, and the
/// set-up that tracks them from the true first pose.
fn short_sequence(
    name: &str,
    seed: u64,
) -> (std::path::PathBuf, sillywalk::formats::Truth, track::TrackSetup, LikelihoodModel) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("sillywalk-{name}-{}", std::process::id()));
    let p = SynthParams { width: 320, height: 240, focal_px: Some(400.0), frames: Some(4), seed, ..Default::default() };
    let truth =
        synth::synthesize(&root.join("assets/mocap/deepmimic/humanoid3d_walk.txt"), &out, &p, &mut |_, _| {}).unwrap();
    let model = LikelihoodModel::bundled().unwrap();
    let init = truth.frames[0].pose();
    let setup = track::TrackSetup {
        frames: sillywalk::video::FrameSource::folder(&out.join("frames"), &Default::default()).unwrap(),
        keypoints: None,
        proposals: None,
        face_feet: Vec::new(),
        pose_parts: None,
        cameras: truth.frames.iter().map(|f| f.camera).collect(),
        shape: truth.shape.clone(),
        init: vec![init],
        cue_params: model.cues.clone(),
        fps: truth.fps,
        image_cues: track::ImageCues::Every,
        ground: None,
        depth_hints: None,
    };
    (out, truth, setup, model)
}

#[test]
fn a_short_sequence_tracks_end_to_end_on_the_gpu() {
    let Some(ctx) = sillywalk::gpu::context_or_skip() else { return };
    let (out, truth, setup, model) = short_sequence("track", 3);
    let mut lk = GpuLikelihood::new(ctx, model.clone(), CueSet::ALL).unwrap();
    let models = sillywalk::prior::MotionModels::bundled().unwrap();
    for name in ["smooth", "walking", "textural"] {
        let prior = models.prior(name).unwrap();
        let r = track::track_sequence(
            &setup,
            &FilterOptions { particles: 200, ..Default::default() },
            prior.as_ref(),
            Some(&mut lk),
            &mut |_, _| {},
        )
        .unwrap();
        assert_eq!(r.estimates.len(), 4);
        assert!(r.estimates.iter().all(|e| !e.lost && e.log_likelihood.is_finite()), "{name}");
        // Tempering acts exactly where the untempered weights leave fewer
        // than the floor's share of the particles effective.
        let floor = FilterOptions::default().min_ess_fraction * 200.0;
        for e in &r.estimates {
            assert!(e.temperature > 0.0 && e.temperature <= 1.0, "{name}: temperature {}", e.temperature);
            if e.temperature < 1.0 {
                assert!(e.ess < floor, "{name}: tempered at ESS {} (floor {floor})", e.ess);
            } else {
                assert!(e.ess >= floor * 0.99, "{name}: untempered at ESS {} (floor {floor})", e.ess);
            }
        }
        let dir = out.join(format!("track-{name}"));
        track::write_outputs(&dir, &setup, &r, &lk.backend(), 200).unwrap();
        let poses = sillywalk::formats::poses::read(&dir.join("poses.json")).unwrap();
        assert_eq!(poses.fps, truth.fps, "{name}: poses.json carries the sequence's frame rate");
        let rep = sillywalk::eval::evaluate(&truth, &poses).unwrap();
        assert_eq!(rep.frames, 4);
        // Four frames from the true start: the estimate stays on the person.
        assert!(rep.err2d_px < 40.0, "{name}: 2D error {} px", rep.err2d_px);
        assert!(dir.join("track.bvh").exists() && dir.join("overlay/000003.png").exists());
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_track_computes_only_the_channels_its_cues_read_and_is_the_same_to_the_bit() {
    // The channels left out have no places (a read of one would read
    // another channel's value, and show in the track; a build with debug
    // assertions stops at it): the track is the one of a bank with every
    // channel, to the bit.
    let (out, _, setup, model) = short_sequence("needs", 5);
    let prior = sillywalk::prior::MotionModels::bundled().unwrap().smooth;
    let opts = FilterOptions { particles: 96, ..Default::default() };
    for cues in [CueSet::IMAGE, CueSet::EDGE, CueSet::RIDGE, CueSet::MOTION] {
        let needs = model.bank_needs(cues);
        assert_ne!(needs, BankNeeds::ALL, "{cues:?} reads every channel");
        let mut lean = CpuLikelihood { model: model.clone(), cues };
        let a = track::track_sequence(&setup, &opts, &prior, Some(&mut lean), &mut |_, _| {}).unwrap();
        // The witness leaves the bank's channels at the default: every one.
        let mut inner = CpuLikelihood { model: model.clone(), cues };
        let mut full = BankWitness { inner: &mut inner, seen: Vec::new(), needs: Vec::new() };
        let b = track::track_sequence(&setup, &opts, &prior, Some(&mut full), &mut |_, _| {}).unwrap();
        assert!(!full.needs.is_empty() && full.needs.iter().all(|&n| n == BankNeeds::ALL));
        for (x, y) in a.estimates.iter().zip(&b.estimates) {
            let bits = |e: &filter::FrameEstimate| e.mean.map(f32::to_bits);
            assert_eq!(bits(x), bits(y), "{cues:?}");
            assert_eq!(x.log_likelihood.to_bits(), y.log_likelihood.to_bits(), "{cues:?}");
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

fn one_line_error(args: &[&str], needle: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_sillywalk")).args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{args:?}");
    let e = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = e.lines().filter(|l| !l.contains("XDG_RUNTIME_DIR")).collect();
    assert_eq!(lines.len(), 1, "{e}");
    assert!(lines[0].contains(needle), "'{needle}' not in {e}");
}

/// The bundled DeepMimic walk (no model is trained on it).
fn walk_clip() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap/deepmimic/humanoid3d_walk.txt")
}

/// A fresh folder of the test's own with two tiny rendered frames of the
/// walk in `a/` (160×120), and their parameters.
fn two_tiny_frames(test: &str, seed: u64) -> (std::path::PathBuf, SynthParams) {
    let d = std::env::temp_dir().join(format!("sillywalk-track-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let p = SynthParams { width: 160, height: 120, focal_px: Some(200.0), frames: Some(2), seed, ..Default::default() };
    synth::synthesize(&walk_clip(), &d.join("a"), &p, &mut |_, _| {}).unwrap();
    (d, p)
}

#[test]
fn bad_track_input_is_one_line() {
    let (d, p) = two_tiny_frames("bad", 3);
    let p2 = SynthParams { width: 200, height: 120, ..p.clone() };
    synth::synthesize(&walk_clip(), &d.join("b"), &p2, &mut |_, _| {}).unwrap();
    let s = |x: &std::path::PathBuf| x.to_str().unwrap().to_string();
    let out = d.join("out");
    // Frames that do not match the camera's image size.
    one_line_error(
        &[
            "track",
            "--frames",
            &s(&d.join("a/frames")),
            "--truth",
            &s(&d.join("b/truth.json")),
            "--backend",
            "cpu",
            "--out",
            &s(&out),
        ],
        "160×120",
    );
    // A frame past the first that is no image: named, though the track
    // decodes each frame while it tracks the one before.
    let c = d.join("c");
    std::fs::create_dir_all(&c).unwrap();
    let mut names: Vec<_> = std::fs::read_dir(d.join("a/frames")).unwrap().map(|e| e.unwrap().path()).collect();
    names.sort();
    assert_eq!(names.len(), 2);
    for f in &names {
        std::fs::copy(f, c.join(f.file_name().unwrap())).unwrap();
    }
    let second = c.join(names[1].file_name().unwrap());
    std::fs::write(&second, b"not a picture").unwrap();
    one_line_error(
        &["track", "--frames", &s(&c), "--truth", &s(&d.join("a/truth.json")), "--backend", "cpu", "--out", &s(&out)],
        &second.file_name().unwrap().to_string_lossy(),
    );
    // An init file without the needed joints.
    let init = d.join("init.json");
    std::fs::write(&init, r#"{"frames": [{"index": 0, "joints2d_px": [[1, 2], [3, 4]]}]}"#).unwrap();
    one_line_error(
        &["track", "--frames", &s(&d.join("a/frames")), "--init", &s(&init), "--backend", "cpu", "--out", &s(&out)],
        "2 joints",
    );
    // Keypoints without the subject in the first frame: where to start instead.
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/truth.json")).unwrap()).unwrap();
    let frames: Vec<serde_json::Value> = (0..2)
        .map(|k| {
            let joints = &truth["frames"][k]["joints2d_px"];
            let seen = if k == 0 { 0.0 } else { 0.9 };
            serde_json::json!({"index": k, "joints2d_px": joints, "confidence": vec![seen; 15]})
        })
        .collect();
    let late = d.join("late.json");
    std::fs::write(&late, serde_json::json!({ "frames": frames }).to_string()).unwrap();
    let args = ["track", "--frames", &s(&d.join("a/frames")), "--keypoints", &s(&late), "--camera"];
    let camera = s(&d.join("a/truth.json"));
    one_line_error(&[&args[..], &[&camera, "--backend", "cpu", "--out", &s(&out)]].concat(), "--start 1)");
    // An empty frames folder.
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    one_line_error(
        &["track", "--frames", &s(&empty), "--truth", &s(&d.join("a/truth.json")), "--out", &s(&out)],
        "no frames",
    );
    assert!(!out.join("poses.json").exists());
}

/// A likelihood that gives every particle the same value.
struct Constant(f32);
impl Likelihood for Constant {
    fn log_likelihood(
        &mut self,
        _: &FrameObs,
        _: &BodyShape,
        _: &[Pose],
        _: &[Pose],
        out: &mut [f32],
    ) -> sillywalk::Result<()> {
        out.fill(self.0);
        Ok(())
    }
    fn backend(&self) -> String {
        "constant".into()
    }
}

#[test]
fn a_perturbed_likelihood_moves_each_value_by_its_relative_amount() {
    use sillywalk::lab::agreement::Perturbed;
    let img = sillywalk::cues::GrayImage::filled(32, 24, 0.5);
    let cues = sillywalk::cues::FrameCues::compute(&img, &Default::default());
    let cam =
        sillywalk::camera::PinholeCamera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 1.0, 0.0), 40.0, 32, 24);
    let obs = FrameObs::image_only(&cues, None, cam);
    let poses = vec![body::rest_pose(Vec3::ZERO); 4000];
    let mut out = vec![0.0f32; poses.len()];
    let mut c = Constant(-200.0);
    Perturbed::new(&mut c, 0.0, 5).log_likelihood(&obs, &BodyShape::default(), &poses, &poses, &mut out).unwrap();
    assert!(out.iter().all(|v| *v == -200.0));
    Perturbed::new(&mut c, 1e-3, 5).log_likelihood(&obs, &BodyShape::default(), &poses, &poses, &mut out).unwrap();
    let rel: Vec<f32> = out.iter().map(|v| v / -200.0 - 1.0).collect();
    let rms = (rel.iter().map(|r| r * r).sum::<f32>() / rel.len() as f32).sqrt();
    assert!((rms - 1e-3).abs() < 1e-4, "relative rms {rms}");
    assert!(rel.iter().all(|r| r.abs() < 6e-3));
    // An impossible particle stays impossible.
    let mut i = PerPose(|_| f32::NEG_INFINITY, "impossible");
    Perturbed::new(&mut i, 1e-3, 5).log_likelihood(&obs, &BodyShape::default(), &poses, &poses, &mut out).unwrap();
    assert!(out.iter().all(|v| *v == f32::NEG_INFINITY));
}

#[test]
fn gpu_and_cpu_weigh_the_same_cloud_alike_along_a_track() {
    use sillywalk::eval::compare;
    use sillywalk::lab::agreement::Paired;
    use sillywalk::likelihood::CpuLikelihood;
    let Some(ctx) = sillywalk::gpu::context_or_skip() else { return };
    let (out, _, setup, model) = short_sequence("agree", 5);
    let mut gpu = GpuLikelihood::new(ctx, model.clone(), CueSet::ALL).unwrap();
    let mut cpu = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let opts = FilterOptions { particles: 300, ..Default::default() };
    let mut paired =
        Paired { primary: &mut gpu, other: &mut cpu, min_ess_fraction: opts.min_ess_fraction, frames: vec![] };
    let g = track::track_sequence(&setup, &opts, &prior, Some(&mut paired), &mut |_, _| {}).unwrap();
    assert_eq!(paired.frames.len(), 4);
    for (k, f) in paired.frames.iter().enumerate() {
        // The kernel and its mirror agree on every particle, and the frame's
        // estimate from one cloud is the same under either's weights.
        assert!(
            f.rel_max < 1e-3 && f.rel_rms < 1e-4,
            "frame {k}: relative difference rms {} max {}",
            f.rel_rms,
            f.rel_max
        );
        assert!(f.estimate_mm < 0.1, "frame {k}: estimates {} mm apart", f.estimate_mm);
    }
    // The first frame's cloud is the same on both paths (same seed, same draws), so its estimate is too.
    let c = track::track_sequence(&setup, &opts, &prior, Some(&mut cpu), &mut |_, _| {}).unwrap();
    let write = |name: &str, r: &track::TrackResult, frames: usize| {
        let part = track::TrackResult {
            estimates: r.estimates[..frames].to_vec(),
            clouds: vec![],
            seconds: r.seconds,
            image_frames: r.image_frames,
        };
        track::poses_file(&setup, &part, name, opts.particles)
    };
    let first = compare(&write("gpu-first", &g, 1), &write("cpu-first", &c, 1)).unwrap();
    assert!(first.mean_mm < 0.1, "first frame {} mm apart", first.mean_mm);
    let all = write("cpu", &c, 4);
    let same = compare(&all, &all).unwrap();
    assert!(same.mean_mm == 0.0 && same.rel_mean_mm == 0.0 && same.agree_frames == 4);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_limb_swinging_through_the_image_plane_is_one_sign_flip_and_jitter_none() {
    use sillywalk::body::joint as J;
    use sillywalk::filter::sequence::sign_flips;
    let base = body::forward_kinematics(&BodyShape::default(), &body::rest_pose(Vec3::new(0.0, 1.0, 3.0))).joints;
    // The right wrist swings from 20 cm in front of its elbow to 20 cm behind, once; the left jitters ±2 cm.
    let frames: Vec<[Vec3; 15]> = (0..21)
        .map(|k| {
            let mut j = base;
            j[J::R_WRIST].z = j[J::R_ELBOW].z - 0.2 + 0.02 * k as f32;
            j[J::L_WRIST].z = j[J::L_ELBOW].z + if k % 2 == 0 { 0.02 } else { -0.02 };
            j
        })
        .collect();
    assert_eq!(sign_flips(&frames), 1);
    assert_eq!(sign_flips(&frames[..10]), 0, "not yet past 5 cm on the other side");
}

#[test]
fn a_track_off_the_person_is_counted_lost_and_restarted_from_the_keypoints() {
    use sillywalk::likelihood::CpuLikelihood;
    let (out, truth, mut setup, model) = short_sequence("loss", 7);
    let noise = synth::KeypointNoise { sigma_px: 1.0, drop: 0.0, swap: 0.0, gap: None };
    setup.keypoints = Some(synth::noisy_keypoints(&truth, &noise, 7));
    // Started 1.5 m to the side of the person, no particle proposed from the
    // keypoints while tracking: only a restart can bring it back.
    let mut wrong = truth.frames[0].pose();
    wrong[0] += 1.5;
    setup.init = vec![wrong];
    let opts = FilterOptions { particles: 200, proposal_fraction: 0.0, ..Default::default() };
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let mut lk = CpuLikelihood { model: model.clone(), cues: CueSet::parse("keypoints").unwrap() };
    // The control: nothing to restart from, so it stays lost, and says so.
    setup.proposals = Some(vec![Vec::new(); 4]);
    let r = track::track_sequence(&setup, &opts, &prior, Some(&mut lk), &mut |_, _| {}).unwrap();
    assert!(r.estimates[0].lost && r.estimates.iter().all(|e| e.judged && !e.recovered));
    let lost = r.estimates.iter().filter(|e| e.lost).count();
    // With the frames' fitted hypotheses (here the truth): lost in the first
    // frame, started again from them there, on the person from then on.
    setup.proposals = Some(truth.frames.iter().map(|f| vec![(f.pose(), 1.0)]).collect());
    let r = track::track_sequence(&setup, &opts, &prior, Some(&mut lk), &mut |_, _| {}).unwrap();
    let flags: Vec<(bool, bool)> = r.estimates.iter().map(|e| (e.lost, e.recovered)).collect();
    assert_eq!(flags, [(true, true), (false, false), (false, false), (false, false)], "control lost {lost} of 4");
    assert!(lost >= 2, "without a restart the track was lost in only {lost} of 4 frames");
    let poses = track::poses_file(&setup, &r, "cpu", 200);
    let rep = sillywalk::eval::evaluate(&truth, &poses).unwrap();
    assert!(rep.off_person_frames == 0 && rep.err2d_px < 10.0, "2D error {} px", rep.err2d_px);
    // poses.json says which frames were lost and started again.
    let file = out.join("loss-poses.json");
    sillywalk::formats::poses::write(&file, &poses).unwrap();
    let back = sillywalk::formats::poses::read(&file).unwrap();
    let said: Vec<_> = back.frames.iter().map(|f| (f.lost, f.recovered, f.judged)).collect();
    assert_eq!(said[0], (Some(true), Some(true), Some(true)));
    assert!(said[1..].iter().all(|s| *s == (Some(false), Some(false), Some(true))), "{said:?}");
    // Without keypoints nothing judges it (the image is no judge), and no frame is called lost.
    setup.keypoints = None;
    setup.init = vec![truth.frames[0].pose()];
    let mut image = CpuLikelihood { model, cues: CueSet::parse("edge,ridge,motion").unwrap() };
    let r = track::track_sequence(&setup, &opts, &prior, Some(&mut image), &mut |_, _| {}).unwrap();
    assert!(r.estimates.iter().all(|e| !e.judged && !e.lost));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn the_image_cues_carry_only_the_frames_the_keypoints_leave() {
    use sillywalk::likelihood::CpuLikelihood;
    let (out, truth, mut setup, model) = short_sequence("image-frames", 8);
    let noise = synth::KeypointNoise { sigma_px: 1.0, drop: 0.0, swap: 0.0, gap: None };
    let mut kp = synth::noisy_keypoints(&truth, &noise, 8);
    // Frame 1: the detector found nobody; frame 3: too few joints to fit.
    kp[1].confidence = [0.0; 15];
    kp[3].confidence = std::array::from_fn(|j| if j < sillywalk::lift::MIN_FIT_KEYPOINTS - 1 { 1.0 } else { 0.0 });
    setup.keypoints = Some(kp);
    let opts = FilterOptions { particles: 100, ..Default::default() };
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let mut lk = CpuLikelihood { model, cues: CueSet::ALL };
    let mut run = |image_cues| {
        setup.image_cues = image_cues;
        track::track_sequence(&setup, &opts, &prior, Some(&mut lk), &mut |_, _| {}).unwrap()
    };
    let every = run(track::ImageCues::Every);
    let left = run(track::ImageCues::WithoutKeypoints);
    assert_eq!((every.image_frames, left.image_frames), (4, 2));
    // Frame 0 is scored by its keypoints alone in the one and by both in the other.
    let (a, b) = (every.estimates[0].log_likelihood, left.estimates[0].log_likelihood);
    assert!((a - b).abs() > 1e-3, "frame 0 scored {a} with every cue and {b} with the keypoints alone");
    std::fs::remove_dir_all(&out).ok();
}

/// A likelihood that records, for each frame it weighs, whether the frame
/// weighed its image cues and whether its filter bank and its previous
/// frame's were computed (an unread bank holds one number), and which of
/// the bank's channels were, then weighs it as `inner` does. It asks for
/// every channel (the default of `bank_needs`).
struct BankWitness<'a> {
    inner: &'a mut dyn Likelihood,
    seen: Vec<(bool, bool, Option<bool>)>,
    needs: Vec<BankNeeds>,
}

impl Likelihood for BankWitness<'_> {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> sillywalk::Result<()> {
        let computed = |c: &sillywalk::cues::FrameCues| c.data.len() > 1;
        self.seen.push((frame.image_cues, computed(frame.cues), frame.prev.map(computed)));
        self.needs.push(frame.cues.needs);
        self.inner.log_likelihood(frame, shape, poses, prev, out)
    }
    fn backend(&self) -> String {
        self.inner.backend()
    }
    fn cues(&self) -> CueSet {
        self.inner.cues()
    }
}

#[test]
fn a_frame_bank_is_computed_only_where_a_cue_reads_it() {
    // Four frames, the last with too few keypoints: with --cues auto only it
    // weighs the image, so only it and the frame before it (its motion
    // cue's) have their banks computed; a keypoints-only likelihood, none.
    use sillywalk::likelihood::CpuLikelihood;
    let (out, truth, mut setup, model) = short_sequence("bank-read", 9);
    let noise = synth::KeypointNoise { sigma_px: 1.0, drop: 0.0, swap: 0.0, gap: None };
    let mut kp = synth::noisy_keypoints(&truth, &noise, 9);
    kp[3].confidence = std::array::from_fn(|j| if j < sillywalk::lift::MIN_FIT_KEYPOINTS - 1 { 1.0 } else { 0.0 });
    setup.keypoints = Some(kp);
    setup.image_cues = track::ImageCues::WithoutKeypoints;
    let opts = FilterOptions { particles: 100, ..Default::default() };
    let prior = sillywalk::prior::MotionModels::bundled().map(|m| m.smooth).unwrap();
    let mut lk = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
    let mut w = BankWitness { inner: &mut lk, seen: Vec::new(), needs: Vec::new() };
    track::track_sequence(&setup, &opts, &prior, Some(&mut w), &mut |_, _| {}).unwrap();
    let image: Vec<bool> = w.seen.iter().map(|s| s.0).collect();
    let banks: Vec<bool> = w.seen.iter().map(|s| s.1).collect();
    assert_eq!(image, [false, false, false, true]);
    assert_eq!(banks, [false, false, true, true], "only the frames a cue reads");
    assert_eq!(w.seen[3].2, Some(true), "the motion cue compares with a computed frame");
    let mut kp_only = CpuLikelihood { model, cues: CueSet::KEYPOINTS };
    let mut w = BankWitness { inner: &mut kp_only, seen: Vec::new(), needs: Vec::new() };
    setup.image_cues = track::ImageCues::Every;
    track::track_sequence(&setup, &opts, &prior, Some(&mut w), &mut |_, _| {}).unwrap();
    assert!(w.seen.iter().all(|s| !s.1), "no bank for the keypoints alone: {:?}", w.seen);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_track_far_from_the_priors_rate_learns_them_at_its_own() {
    // The priors' dynamics are per frame: at 10 frames/s the bundled ones
    // (learned at 30) are learned again from their capture at 10; a prior
    // file the user names is used as it is, with a warning.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (d, _) = two_tiny_frames("rate", 4);
    let s = |x: &std::path::PathBuf| x.to_str().unwrap().to_string();
    let (frames, truth) = (s(&d.join("a/frames")), s(&d.join("a/truth.json")));
    let bundled = s(&root.join("assets/models/motion_priors.json"));
    let run = |fps: &str, extra: &[&str]| {
        let out = s(&d.join(format!("out-{fps}-{}", extra.len())));
        let mut args = vec!["track", "--frames", &frames, "--truth", &truth, "--fps", fps, "--particles", "64"];
        args.extend_from_slice(&[
            "--prior",
            "walking",
            "--backend",
            "cpu",
            "--no-likelihood",
            "--quiet",
            "--out",
            &out,
        ]);
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_sillywalk")).args(&args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        let line = String::from_utf8_lossy(&o.stdout).lines().last().unwrap_or_default().to_string();
        let rate = line.split(' ').find_map(|kv| kv.strip_prefix("prior_fps=")).unwrap_or("none").to_string();
        (rate, String::from_utf8_lossy(&o.stderr).contains("the motion priors were learned at"))
    };
    assert_eq!(run("10", &[]), ("10.00".to_string(), false));
    assert_eq!(run("30", &[]), ("30.00".to_string(), false));
    assert_eq!(run("10", &["--prior-model", &bundled]), ("30.00".to_string(), true));
    std::fs::remove_dir_all(&d).ok();
}
