//! The likelihood on images a reader can picture.

mod common;
use glam::Vec3;
use sillywalk::body::{self, limb, BodyShape, Dof, Pose, POSE_DIM, POSE_TABLE};
use sillywalk::camera::PinholeCamera;
use sillywalk::cues::{FrameCues, GrayImage};
use sillywalk::likelihood::{evaluate, limb_views, CpuLikelihood, CueSet, FrameObs, Likelihood, LikelihoodModel};
use std::path::Path;

fn model() -> LikelihoodModel {
    LikelihoodModel::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/likelihood.json")).unwrap()
}

fn camera() -> PinholeCamera {
    PinholeCamera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 1.0, 0.0), 800.0, 640, 480)
}

/// A standing pose, its left thigh swung sideways so it stands clear of the body.
fn pose() -> Pose {
    let mut p = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    p[Dof::LHipSwingZ as usize] = 0.6;
    p
}

/// The image of one limb, filled bright over a grey blank: the quadrilateral
/// between its two outline lines.
fn draw_limb(shape: &BodyShape, p: &Pose, cam: &PinholeCamera, l: usize) -> GrayImage {
    let v = limb_views(shape, p, cam)[l];
    let mut img = GrayImage::filled(cam.width, cam.height, 0.4);
    let quad = [v.lines[0].0, v.lines[0].1, v.lines[1].1, v.lines[1].0];
    for y in 0..cam.height {
        for x in 0..cam.width {
            let q = glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            // Inside a convex quadrilateral: the same side of all four edges.
            let sides: Vec<f32> = (0..4).map(|i| (quad[(i + 1) % 4] - quad[i]).perp_dot(q - quad[i])).collect();
            if sides.iter().all(|s| *s > 0.0) || sides.iter().all(|s| *s < 0.0) {
                img.data[(y * cam.width + x) as usize] = 0.8;
            }
        }
    }
    img
}

/// The model, the generic body, the camera, the pose and the cues of its
/// left thigh drawn on a blank image: what every test here scores against.
fn drawn_thigh() -> (LikelihoodModel, BodyShape, PinholeCamera, Pose, FrameCues) {
    let m = model();
    let shape = BodyShape::default();
    let cam = camera();
    let p = pose();
    let cues = FrameCues::compute(&draw_limb(&shape, &p, &cam, limb::L_THIGH), &m.cues);
    (m, shape, cam, p, cues)
}

#[test]
fn a_drawn_limb_scores_best_in_its_place() {
    let (m, shape, cam, p, cues) = drawn_thigh();
    let obs = FrameObs::image_only(&cues, None, cam);
    // (cues, the margin by which the true place must win)
    for (cueset, margin) in [
        (CueSet::EDGE, 1.0),
        (CueSet::RIDGE, 0.2),
        (CueSet { edge: true, ridge: true, motion: false, keypoints: false }, 1.0),
    ] {
        let here = evaluate(&m, &obs, &shape, &p, &p, cueset).limb(limb::L_THIGH);
        // Moved sideways by the limb's own width (two mean radii).
        let width = shape.radii[limb::L_THIGH][0] + shape.radii[limb::L_THIGH][1];
        for dir in [-1.0f32, 1.0] {
            let mut q = p;
            q[Dof::RootTx as usize] += dir * width;
            let there = evaluate(&m, &obs, &shape, &q, &q, cueset).limb(limb::L_THIGH);
            assert!(here > there + margin, "{cueset:?}: in place {here}, moved {dir}×width {there}");
        }
    }
}

#[test]
fn finite_for_any_valid_pose() {
    let (m, shape, cam, _, cues) = drawn_thigh();
    let obs = FrameObs::image_only(&cues, Some(&cues), cam);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    use rand::RngExt;
    for i in 0..400 {
        let mut p = [0.0f32; POSE_DIM];
        for (k, d) in POSE_TABLE.iter().enumerate() {
            p[k] = (d.lower + rng.random::<f32>() * (d.upper - d.lower)).clamp(d.lower, d.upper);
        }
        // Some near, some far, some out of view or behind the camera.
        if i % 4 == 0 {
            p[2] = 3.9 + rng.random::<f32>() * 0.3;
        } else if i % 4 == 1 {
            p[0] = 0.0;
            p[2] = 0.0;
        }
        let b = evaluate(&m, &obs, &shape, &p, &p, CueSet::ALL);
        assert!(b.total().is_finite(), "pose {i}: {:?}", b);
    }
}

#[test]
fn the_same_inputs_give_the_same_numbers_and_the_surface_is_continuous() {
    let (m, shape, cam, p, cues) = drawn_thigh();
    let obs = FrameObs::image_only(&cues, Some(&cues), cam);
    let poses: Vec<Pose> = (0..64)
        .map(|i| {
            let mut q = p;
            q[Dof::LHipSwingZ as usize] += i as f32 * 2e-4;
            q
        })
        .collect();
    let mut a = vec![0.0; 64];
    let mut b = vec![0.0; 64];
    let mut cpu = CpuLikelihood { model: m.clone(), cues: CueSet::ALL };
    cpu.log_likelihood(&obs, &shape, &poses, &poses, &mut a).unwrap();
    cpu.log_likelihood(&obs, &shape, &poses, &poses, &mut b).unwrap();
    assert_eq!(a, b);
    for (i, q) in poses.iter().enumerate() {
        assert_eq!(a[i], evaluate(&m, &obs, &shape, q, q, CueSet::ALL).total(), "parallel = sequential");
    }
    // Steps of 2e-4 rad (a twentieth of a pixel at the ankle) move the
    // score a little, never by a jump such as a sample point appearing
    // whole or a table read snapping to a bin would make.
    for w in a.windows(2) {
        assert!((w[1] - w[0]).abs() < 0.15, "jump {} → {}", w[0], w[1]);
    }
}

#[test]
fn a_bad_model_file_is_one_line() {
    let d = common::tmpdir("model");
    let e = LikelihoodModel::read(&d.join("missing.json")).unwrap_err().to_string();
    assert!(e.contains("missing.json") && e.contains("no such file"), "{e}");
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/likelihood.json")).unwrap();
    let old = d.join("old.json");
    std::fs::write(&old, text.replacen("\"format_version\": 1", "\"format_version\": 99", 1)).unwrap();
    let e = LikelihoodModel::read(&old).unwrap_err().to_string();
    assert!(e.contains("old.json") && e.contains("format_version 99"), "{e}");
    assert_eq!(e.lines().count(), 1);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_sillywalk"))
        .args(["probe", "--frames", d.to_str().unwrap(), "--truth", "x.json", "--model", old.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("format_version 99"), "{err}");
}

#[test]
fn the_keypoint_term_is_a_students_t_a_reader_can_work_out() {
    use sillywalk::likelihood::{keypoint_term, KeypointTerm};
    let shape = BodyShape::default();
    let pose = sillywalk::body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    let cam =
        sillywalk::camera::PinholeCamera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 1.0, 0.0), 500.0, 640, 480);
    let joints = sillywalk::body::forward_kinematics(&shape, &pose).joints;
    let mut kp = sillywalk::formats::Frame2d { joints: joints.map(|j| cam.project(j).unwrap()), confidence: [1.0; 15] };
    let t = KeypointTerm { sigma_px: 5.0, nu: 3.0, weight: 2.0, face_feet_weight: 0.5 };
    assert!(keypoint_term(&t, &kp, None, &shape, &pose, &cam).abs() < 1e-4, "keypoints on the joints: no penalty");
    // One joint 10 px off with confidence 0.5: −w·c·(ν+2)/2·ln(1 + d²/(ν σ²)) = −2·0.5·2.5·ln(1 + 100/75).
    kp.joints[3].x += 10.0;
    kp.confidence[3] = 0.5;
    let want = -2.0 * 0.5 * 2.5 * (1.0f32 + 100.0 / 75.0).ln();
    let got = keypoint_term(&t, &kp, None, &shape, &pose, &cam);
    assert!((got - want).abs() < 1e-3, "{got} against {want}");
    // Heavy tails: 1000 px costs about 11 times the 10 px penalty, where a Gaussian's would be 10 000 times.
    kp.joints[3].x += 990.0;
    let far = keypoint_term(&t, &kp, None, &shape, &pose, &cam);
    assert!(far < got && far > 20.0 * got, "a blunder of 1000 px: {far} (10 px: {got})");
    // A missing keypoint is neutral.
    kp.confidence[3] = 0.0;
    assert!(keypoint_term(&t, &kp, None, &shape, &pose, &cam).abs() < 1e-4);
    // The nose, toes and heels where the pose puts them: no penalty; the
    // nose 10 px off with confidence 0.8 costs as a joint of confidence
    // 0.8 × the face-feet weight 0.5 would.
    let sk = sillywalk::body::forward_kinematics(&shape, &pose);
    let points = sillywalk::body::face_feet_points(&sk, &shape);
    let mut ff = sillywalk::formats::keypoints::FaceFeet {
        points: points.map(|p| cam.project(p).unwrap()),
        confidence: [1.0; sillywalk::formats::keypoints::NUM_FACE_FEET],
    };
    assert!(keypoint_term(&t, &kp, Some(&ff), &shape, &pose, &cam).abs() < 1e-4, "on their points: no penalty");
    ff.points[0].y -= 10.0;
    ff.confidence[0] = 0.8;
    let want = -2.0 * 0.8 * 0.5 * 2.5 * (1.0f32 + 100.0 / 75.0).ln();
    let got = keypoint_term(&t, &kp, Some(&ff), &shape, &pose, &cam);
    assert!((got - want).abs() < 1e-3, "{got} against {want}");
    // The nose is the head's: turning the head about its axis moves it (and no joint), and costs.
    let mut turned = pose;
    turned[sillywalk::body::Dof::NeckTwist as usize] += 0.3;
    ff.points[0].y += 10.0;
    let turned_cost = keypoint_term(&t, &kp, Some(&ff), &shape, &turned, &cam);
    assert!(turned_cost < -0.1 && keypoint_term(&t, &kp, None, &shape, &turned, &cam).abs() < 1e-4, "{turned_cost}");
}

#[test]
fn a_frame_left_to_its_keypoints_weighs_them_alone() {
    let (m, shape, cam, p, cues) = drawn_thigh();
    let joints = body::forward_kinematics(&shape, &p).joints;
    let mut kp = sillywalk::formats::Frame2d { joints: joints.map(|j| cam.project(j).unwrap()), confidence: [1.0; 15] };
    kp.joints[body::joint::L_KNEE].x += 12.0;
    let mut moved = p;
    moved[Dof::LHipSwingZ as usize] = 0.45;
    let obs = |image_cues| FrameObs {
        cues: &cues,
        keypoints: Some(&kp),
        face_feet: None,
        prev: Some(&cues),
        camera: cam,
        prev_camera: cam,
        image_cues,
    };
    for q in [&p, &moved] {
        let left = evaluate(&m, &obs(false), &shape, q, q, CueSet::ALL);
        let kp_only = evaluate(&m, &obs(true), &shape, q, q, CueSet::KEYPOINTS);
        let every = evaluate(&m, &obs(true), &shape, q, q, CueSet::ALL);
        assert_eq!(
            left.total(),
            kp_only.total(),
            "every cue on a frame left to its keypoints: the keypoint term alone"
        );
        assert!(left.keypoints < 0.0, "the keypoint 12 px off costs something");
        assert!(
            (every.total() - left.total()).abs() > 0.1,
            "the drawn thigh's image cues weigh where the frame has them: {} vs {}",
            every.total(),
            left.total()
        );
    }
}

#[test]
fn a_limbs_depth_mirrors_project_where_it_does() {
    use sillywalk::lab::probe::depth_mirrors;
    let shape = BodyShape::default();
    let mut p = body::rest_pose(Vec3::new(0.2, 1.0, 0.0));
    p[Dof::RootYaw as usize] = 0.5;
    p[Dof::LElbowFlex as usize] = 1.0;
    p[Dof::RElbowFlex as usize] = 0.6;
    p[Dof::LKneeFlex as usize] = 0.4;
    p[Dof::LShoulderSwingX as usize] = -0.7;
    p[Dof::RHipSwingX as usize] = -0.5;
    let cam = camera();
    let joints = body::forward_kinematics(&shape, &p).joints;
    let mirrors = depth_mirrors(&shape, &p, &cam);
    assert!(mirrors.len() >= 4, "only {} mirrors of four bent limbs", mirrors.len());
    for q in &mirrors {
        let mj = body::forward_kinematics(&shape, q).joints;
        let moved: f32 = (0..15).map(|j| mj[j].distance(joints[j])).sum();
        assert!(moved >= 0.05, "a mirror {moved} m from the pose");
        for j in 0..15 {
            let (a, b) = (cam.project(joints[j]).unwrap(), cam.project(mj[j]).unwrap());
            assert!(a.distance(b) < 0.5, "joint {j} of a mirror lands {} px off", a.distance(b));
        }
    }
}

/// Random poses of the whole range, in front of the camera: limbs crossing
/// in front of each other, some partly out of view.
fn random_poses(n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(seed);
    use rand::RngExt;
    (0..n)
        .map(|_| {
            let mut p = [0.0f32; POSE_DIM];
            for (k, d) in POSE_TABLE.iter().enumerate() {
                p[k] = (d.lower + rng.random::<f32>() * (d.upper - d.lower)).clamp(d.lower, d.upper);
            }
            p[Dof::RootTx as usize] = rng.random::<f32>() * 2.0 - 1.0;
            p[Dof::RootTy as usize] = 0.6 + rng.random::<f32>() * 0.8;
            p[Dof::RootTz as usize] = rng.random::<f32>() * 2.0 - 1.0;
            p
        })
        .collect()
}

#[test]
fn the_occluders_a_limb_keeps_give_its_occlusion_to_the_bit() {
    use sillywalk::likelihood::{line_samples, occluders, occlusion, occlusion_among};
    let cam = camera();
    let shape = BodyShape::default();
    let (mut hidden, mut dropped, mut points) = (0, 0, 0);
    for p in random_poses(300, 11) {
        let views = limb_views(&shape, &p, &cam);
        for l in 0..body::NUM_LIMBS {
            let v = views[l];
            if !v.valid {
                continue;
            }
            let mask = occluders(&views, l);
            dropped += 9 - mask.count_ones() as usize;
            let mut pts = Vec::new();
            for (p0, p1) in [v.lines[0], v.lines[1], (v.pa, v.pb)] {
                line_samples((p1 - p0).length(), 2.0, 64, &mut pts);
                for &(t, _) in &pts {
                    let q = p0 + (p1 - p0) * t;
                    let z = v.a.z + t * (v.b.z - v.a.z);
                    let all = occlusion(&views, l, q, z, &cam);
                    let some = occlusion_among(&views, mask, q, z, &cam);
                    assert_eq!(all.to_bits(), some.to_bits(), "limb {l} at {q}: {all} against {some}");
                    hidden += (all > 0.0) as usize;
                    points += 1;
                }
            }
        }
    }
    // Not vacuous: points were hidden, and limbs were left out.
    assert!(hidden > points / 50, "{hidden} of {points} points hidden");
    assert!(dropped > 0);
}

#[test]
fn the_cpu_path_in_batches_is_the_reference_to_the_bit() {
    let m = model();
    let shape = BodyShape::default();
    let cam = camera();
    // A textured frame and a different previous one, so that every cue reads something.
    let noise = |seed: u64| {
        let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(seed);
        use rand::RngExt;
        let mut img = GrayImage::filled(cam.width, cam.height, 0.0);
        img.data.iter_mut().for_each(|v| *v = rng.random::<f32>());
        FrameCues::compute(&img, &m.cues)
    };
    let (now, before) = (noise(1), noise(2));
    let obs = FrameObs::image_only(&now, Some(&before), cam);
    let poses = random_poses(333, 5);
    let prev: Vec<Pose> = poses.iter().rev().copied().collect();
    for cues in [CueSet::ALL, CueSet::EDGE, CueSet::RIDGE, CueSet::MOTION] {
        let mut out = vec![0.0; poses.len()];
        CpuLikelihood { model: m.clone(), cues }.log_likelihood(&obs, &shape, &poses, &prev, &mut out).unwrap();
        for (i, (p, q)) in poses.iter().zip(&prev).enumerate() {
            let one = evaluate(&m, &obs, &shape, p, q, cues).total();
            assert_eq!(out[i].to_bits(), one.to_bits(), "{cues:?} particle {i}: {} against {one}", out[i]);
        }
    }
}

#[test]
fn a_ridge_scale_whose_table_is_one_value_is_neither_computed_nor_read() {
    use sillywalk::cues::{BankNeeds, Isa};
    let m = model();
    let shape = BodyShape::default();
    let cam = camera();
    // The bundled model learned nothing of ridges at σ = 1 and 2 (no limb
    // that thin in its training): those tables are one value, left out.
    let constant: Vec<bool> = m.ridge.iter().map(|t| t.constant().is_some()).collect();
    assert_eq!(constant, [true, true, false, false]);
    let lean = m.bank_needs(CueSet::ALL);
    assert_eq!(lean.ridge & 0b1111, 0b1100);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    let noise = |rng: &mut rand::rngs::StdRng| {
        use rand::RngExt;
        let mut img = GrayImage::filled(cam.width, cam.height, 0.0);
        img.data.iter_mut().for_each(|v| *v = rng.random::<f32>());
        img
    };
    let (img, before) = (noise(&mut rng), FrameCues::compute(&noise(&mut rng), &m.cues));
    let full = FrameCues::compute_with(&img, &m.cues, BankNeeds::ALL, None, Isa::best());
    let part = FrameCues::compute_with(&img, &m.cues, lean, None, Isa::best());
    // Not computed: σ = 1 holds nothing, σ = 2 its edges and smoothed frame, σ = 4 five, σ = 8 the ridges.
    assert_eq!(part.data.len(), (3 + 5 + 3) * (cam.width * cam.height) as usize);
    let obs = |c| FrameObs::image_only(c, Some(&before), cam);
    // Poses near and far (up to 20 m: limbs under 5 px wide read σ = 1 and 2).
    let mut poses = random_poses(200, 8);
    for (i, p) in poses.iter_mut().enumerate().skip(100) {
        p[Dof::RootTz as usize] = -2.0 - 0.14 * (i - 100) as f32;
    }
    let prev: Vec<Pose> = poses.iter().rev().copied().collect();
    for (i, (p, q)) in poses.iter().zip(&prev).enumerate() {
        let (x, y) = (
            evaluate(&m, &obs(&full), &shape, p, q, CueSet::ALL),
            evaluate(&m, &obs(&part), &shape, p, q, CueSet::ALL),
        );
        assert_eq!(x.total().to_bits(), y.total().to_bits(), "pose {i}: {} against {}", x.total(), y.total());
    }
    // A table that varies is read, and its planes computed.
    let mut other = m.clone();
    other.ridge[1].log_ratio[0] = 0.5;
    assert_eq!(other.bank_needs(CueSet::ALL).ridge & 0b1111, 0b1110);
    assert_eq!(other.ridge[1].constant(), None);
}
