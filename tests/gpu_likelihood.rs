//! The likelihood kernel on the GPU (lavapipe in CI) against its CPU
//! mirror, particle by particle and limb by limb, on rendered frames.

use rand::SeedableRng;
use sillywalk::body::{Pose, LIMB_NAMES, NUM_LIMBS};
use sillywalk::cues::{self, FrameCues};
use sillywalk::formats::keypoints::FaceFeet;
use sillywalk::gpu::forward_kinematics::GpuBody;
use sillywalk::gpu::likelihood::{cue_layers, flatten_tables, params_for, GpuLikelihood};
use sillywalk::gpu::{mirror, GpuContext};
use sillywalk::likelihood::{CueSet, FrameObs, LikelihoodModel};
use sillywalk::synth::{self, SynthParams};
use std::path::{Path, PathBuf};

fn gpu() -> Option<GpuContext> {
    sillywalk::gpu::context_or_skip()
}

/// Noisy keypoints of a truth frame: ±3 px, the left wrist missing, the
/// right ankle 150 px off (a detector's blunder), confidences below 1.
fn keypoints_of(j2d: &[[f32; 2]], k: usize) -> sillywalk::formats::Frame2d {
    use sillywalk::body::joint as J;
    let mut f = sillywalk::formats::Frame2d {
        joints: std::array::from_fn(|j| {
            let w = (j * 7 + k * 3) as f32;
            glam::Vec2::new(j2d[j][0] + 3.0 * w.sin(), j2d[j][1] + 3.0 * w.cos())
        }),
        confidence: std::array::from_fn(|j| 0.5 + 0.03 * j as f32),
    };
    f.confidence[J::L_WRIST] = 0.0;
    f.joints[J::R_ANKLE].x += 150.0;
    f
}

/// The nose, toes and heels of a truth frame as a detector gives them:
/// where its pose puts them, ±2 px, the left heel missing, the right toe
/// 120 px off.
fn face_feet_of(f: &sillywalk::formats::TruthFrame, shape: &sillywalk::body::BodyShape, k: usize) -> FaceFeet {
    let sk = sillywalk::body::forward_kinematics(shape, &f.pose());
    let points = sillywalk::body::face_feet_points(&sk, shape);
    let mut ff = FaceFeet {
        points: std::array::from_fn(|i| {
            let w = (i * 5 + k) as f32;
            f.camera.project(points[i]).expect("in front of the camera") + glam::Vec2::new(2.0 * w.sin(), 2.0 * w.cos())
        }),
        confidence: std::array::from_fn(|i| 0.6 + 0.05 * i as f32),
    };
    ff.confidence[2] = 0.0;
    ff.points[3].x += 120.0;
    ff
}

fn around(p: &[f32], rng: &mut impl rand::Rng) -> Pose {
    sillywalk::random::pose_around(p, 0.05, 0.15, rng)
}

/// The bundled likelihood model and a rendered walk of `frames` frames at
/// 320×240 (seed `seed`): its truth and its frames' paths.
fn model_and_walk(name: &str, frames: usize, seed: u64) -> (LikelihoodModel, sillywalk::formats::Truth, Vec<PathBuf>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = LikelihoodModel::read(&root.join("assets/models/likelihood.json")).unwrap();
    let out = std::env::temp_dir().join(format!("sillywalk-gpu-{name}-{}", std::process::id()));
    let params = SynthParams {
        width: 320,
        height: 240,
        focal_px: Some(400.0),
        frames: Some(frames),
        seed,
        ..Default::default()
    };
    let truth =
        synth::synthesize(&root.join("assets/mocap/deepmimic/humanoid3d_walk.txt"), &out, &params, &mut |_, _| {})
            .unwrap();
    let frames = cues::read_frame_dir(&out.join("frames")).unwrap();
    (model, truth, frames)
}

#[test]
fn gpu_and_cpu_likelihoods_agree() {
    let Some(ctx) = gpu() else { return };
    let adapter = ctx.adapter_name().to_string();
    let (model, truth, frames) = model_and_walk("lk", 6, 21);
    let mut lk = GpuLikelihood::new(ctx, model.clone(), CueSet::ALL).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let shape = &truth.shape;
    let body = GpuBody::from_shape(shape);
    let (tables, _, _) = flatten_tables(&model);
    let mut worst = 0.0f32;
    for k in [1usize, 3, 5] {
        let img = cues::load_gray(&frames[k]).unwrap();
        let now = FrameCues::compute(&img, &model.cues);
        // (And the banks a tracker computes: the channels the cues read, the
        // ridges not where their table is one value, in their compact layout.)
        let lean = FrameCues::compute_with(&img, &model.cues, model.bank_needs(CueSet::ALL), None, cues::Isa::best());
        let prev_img = cues::load_gray(&frames[k - 1]).unwrap();
        let prev = FrameCues::compute(&prev_img, &model.cues);
        let lean_prev =
            FrameCues::compute_with(&prev_img, &model.cues, model.bank_needs(CueSet::ALL), None, cues::Isa::best());
        // Keypoints as a detector gives them: the truth's joints moved a few
        // pixels, one missing, one on the wrong side of the body.
        let kp = keypoints_of(&truth.frames[k].joints2d_px, k);
        let ff = face_feet_of(&truth.frames[k], shape, k);
        let obs = FrameObs {
            cues: &now,
            keypoints: Some(&kp),
            face_feet: Some(&ff),
            prev: Some(&prev),
            camera: truth.frames[k].camera,
            prev_camera: truth.frames[k - 1].camera,
            image_cues: true,
        };
        let poses: Vec<Pose> = (0..4096).map(|_| around(&truth.frames[k].pose, &mut rng)).collect();
        let before: Vec<Pose> = (0..4096).map(|_| around(&truth.frames[k - 1].pose, &mut rng)).collect();
        let mut both: Vec<f32> = bytemuck::cast_slice(&poses).to_vec();
        both.extend_from_slice(bytemuck::cast_slice(&before));
        // (The last: every cue on a frame left to its keypoints, `track --cues auto`.)
        let left = FrameObs { image_cues: false, ..obs };
        // (And the same where the tracker did not compute the banks no cue reads.)
        let (unread_now, unread_prev) = (
            FrameCues::unread(now.width, now.height, &model.cues, cues::BankNeeds::ALL),
            FrameCues::unread(now.width, now.height, &model.cues, cues::BankNeeds::ALL),
        );
        let unread = FrameObs { cues: &unread_now, prev: Some(&unread_prev), ..left };
        let tracked = FrameObs { cues: &lean, prev: Some(&lean_prev), ..obs };
        for (name, cueset, obs) in [
            ("edge", CueSet::EDGE, &obs),
            ("ridge", CueSet::RIDGE, &obs),
            ("motion", CueSet::MOTION, &obs),
            ("keypoints", CueSet::KEYPOINTS, &obs),
            ("all", CueSet::ALL, &obs),
            ("all, the image left out", CueSet::ALL, &left),
            ("all, the image left out, its banks not computed", CueSet::ALL, &unread),
            ("all, the bank's channels the cues read", CueSet::ALL, &tracked),
        ] {
            lk.cues = cueset;
            let (g_total, g_limb) = lk.run(obs, shape, &poses, &before, true).unwrap();
            let p = params_for(&model, cueset, obs, poses.len(), true).unwrap();
            let (c_total, c_limb) = mirror::likelihood::likelihood(
                &p,
                &body,
                &tables,
                &cue_layers(obs.cues),
                &cue_layers(obs.prev.expect("a previous frame")),
                &both,
            );
            for i in 0..poses.len() {
                let tol = std::env::var("LK_TOL").ok().and_then(|v| v.parse().ok()).unwrap_or(1e-3f32)
                    * (1.0 + c_total[i].abs());
                let d = (g_total[i] - c_total[i]).abs();
                worst = worst.max(d / (1.0 + c_total[i].abs()));
                if d > tol {
                    let l = (0..NUM_LIMBS)
                        .max_by(|&a, &b| {
                            let da = (g_limb[i * NUM_LIMBS + a] - c_limb[i * NUM_LIMBS + a]).abs();
                            let db = (g_limb[i * NUM_LIMBS + b] - c_limb[i * NUM_LIMBS + b]).abs();
                            da.total_cmp(&db)
                        })
                        .unwrap();
                    panic!(
                        "frame {k}, cues {name}, particle {i}: GPU {} CPU {} (limb {}: GPU {} CPU {}) on {adapter}",
                        g_total[i],
                        c_total[i],
                        LIMB_NAMES[l],
                        g_limb[i * NUM_LIMBS + l],
                        c_limb[i * NUM_LIMBS + l]
                    );
                }
            }
            assert!(c_total.iter().any(|v| *v != 0.0), "cues {name}: the particles score something");
        }
    }
    eprintln!("worst relative difference {worst:e} on {adapter}");
    // The pipeline is specialised to the model it was built with: a model
    // changed afterwards is refused, not weighed with the old one's numbers.
    lk.model.q_visible = 0.8;
    let obs = FrameObs {
        cues: &FrameCues::compute(&cues::load_gray(&frames[1]).unwrap(), &model.cues),
        keypoints: None,
        face_feet: None,
        prev: None,
        camera: truth.frames[1].camera,
        prev_camera: truth.frames[1].camera,
        image_cues: true,
    };
    let one = [around(&truth.frames[1].pose, &mut rng)];
    let e = lk.run(&obs, shape, &one, &one, false).unwrap_err().to_string();
    assert!(e.contains("changed after its GPU pipeline was built"), "{e}");
}

#[test]
fn the_per_limb_decomposition_gives_the_same_numbers() {
    use sillywalk::gpu::likelihood::Decomposition;
    let Some(ctx) = gpu() else { return };
    let (model, truth, frames) = model_and_walk("split", 2, 22);
    let now = FrameCues::compute(&cues::load_gray(&frames[1]).unwrap(), &model.cues);
    let prev = FrameCues::compute(&cues::load_gray(&frames[0]).unwrap(), &model.cues);
    let kp = keypoints_of(&truth.frames[1].joints2d_px, 1);
    let ff = face_feet_of(&truth.frames[1], &truth.shape, 1);
    let obs = FrameObs {
        cues: &now,
        keypoints: Some(&kp),
        face_feet: Some(&ff),
        prev: Some(&prev),
        camera: truth.frames[1].camera,
        prev_camera: truth.frames[0].camera,
        image_cues: true,
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(6);
    let poses: Vec<Pose> = (0..1000).map(|_| around(&truth.frames[1].pose, &mut rng)).collect();
    let before: Vec<Pose> = (0..1000).map(|_| around(&truth.frames[0].pose, &mut rng)).collect();
    let ctx2 =
        GpuContext { device: ctx.device.clone(), queue: ctx.queue.clone(), adapter_info: ctx.adapter_info.clone() };
    let mut a = GpuLikelihood::new(ctx, model.clone(), CueSet::ALL).unwrap();
    let mut b = GpuLikelihood::with_decomposition(ctx2, model, CueSet::ALL, Decomposition::PerLimb).unwrap();
    let (ta, la) = a.run(&obs, &truth.shape, &poses, &before, true).unwrap();
    let (tb, lb) = b.run(&obs, &truth.shape, &poses, &before, true).unwrap();
    assert_eq!(la, lb, "each limb's sum is computed by the same code either way");
    for i in 0..poses.len() {
        assert!((ta[i] - tb[i]).abs() <= 1e-4 * (1.0 + ta[i].abs()), "particle {i}: {} vs {}", ta[i], tb[i]);
    }
}

#[test]
fn frames_of_another_size_get_textures_of_their_own() {
    // One GpuLikelihood given a frame at half size, then at full size (the
    // cue textures, too small, made again), then at half size again (made
    // again, the bind groups with them): each time the CPU's numbers.
    let Some(ctx) = gpu() else { return };
    let (model, truth, frames) = model_and_walk("sizes", 2, 23);
    let images: Vec<cues::GrayImage> = frames.iter().map(|f| cues::load_gray(f).unwrap()).collect();
    let half = |img: &cues::GrayImage| {
        let (w, h) = (img.width / 2, img.height / 2);
        let data = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| img.data[(2 * y * img.width + 2 * x) as usize]);
        cues::GrayImage { width: w, height: h, data: data.collect() }
    };
    let halve = |c: &sillywalk::camera::PinholeCamera| sillywalk::camera::PinholeCamera {
        fx: c.fx / 2.0,
        fy: c.fy / 2.0,
        cx: c.cx / 2.0,
        cy: c.cy / 2.0,
        width: c.width / 2,
        height: c.height / 2,
        ..*c
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let poses: Vec<Pose> = (0..512).map(|_| around(&truth.frames[1].pose, &mut rng)).collect();
    let before: Vec<Pose> = (0..512).map(|_| around(&truth.frames[0].pose, &mut rng)).collect();
    let mut lk = GpuLikelihood::new(ctx, model.clone(), CueSet::ALL).unwrap();
    for small in [true, false, true] {
        let img = |k: usize| if small { half(&images[k]) } else { images[k].clone() };
        let cam = |k: usize| if small { halve(&truth.frames[k].camera) } else { truth.frames[k].camera };
        let needs = model.bank_needs(CueSet::ALL);
        let now = FrameCues::compute_with(&img(1), &model.cues, needs, None, cues::Isa::best());
        let prev = FrameCues::compute_with(&img(0), &model.cues, needs, None, cues::Isa::best());
        let obs = FrameObs {
            cues: &now,
            keypoints: None,
            face_feet: None,
            prev: Some(&prev),
            camera: cam(1),
            prev_camera: cam(0),
            image_cues: true,
        };
        let (g, _) = lk.run(&obs, &truth.shape, &poses, &before, false).unwrap();
        for (i, (pose, b)) in poses.iter().zip(&before).enumerate() {
            let c = sillywalk::likelihood::evaluate(&model, &obs, &truth.shape, pose, b, CueSet::ALL).total();
            assert!((g[i] - c).abs() <= 1e-3 * (1.0 + c.abs()), "{}: particle {i}: GPU {} CPU {c}", now.width, g[i]);
        }
        assert!(g.iter().any(|v| *v != 0.0), "the particles score something at {}×{}", now.width, now.height);
    }
}
