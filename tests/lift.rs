//! Lifting 2D joints to 3D, on poses a reader can check by hand.

mod common;
use glam::{Vec2, Vec3};
use sillywalk::body::{self, joint as J, BodyShape, Dof, NUM_JOINTS};
use sillywalk::lift::{self, Frame2d, LiftOptions, ScaleRule};
use std::process::Command;

/// Eq. 1 with s = 100 px/m and the camera looking along −z: u = 100x, v = −100y.
fn project(j: &[Vec3; NUM_JOINTS]) -> Frame2d {
    Frame2d { joints: j.map(|p| Vec2::new(100.0 * p.x, -100.0 * p.y)), confidence: [1.0; NUM_JOINTS] }
}

#[test]
fn a_hand_made_pose_lifts_to_its_depths() {
    // The left knee bent 90° (the shin straight back, along −z) and the right
    // arm raised forward 90° (along +z): both segments lie along the view
    // axis, so their image lengths are 0 and eq. 2 gives their full length
    // as depth.
    let shape = BodyShape::from_stature(1.75);
    let mut p = body::rest_pose(Vec3::new(0.0, 1.0, 0.0));
    p[Dof::LKneeFlex as usize] = std::f32::consts::FRAC_PI_2;
    p[Dof::RShoulderSwingX as usize] = -std::f32::consts::FRAC_PI_2;
    let j = body::forward_kinematics(&shape, &p).joints;
    let f = project(&j);
    let len = lift::segment_lengths(&shape);
    assert!(
        (lift::frame_scale(&f, &len, ScaleRule::Max) - 100.0).abs() < 1e-3,
        "straight segments in the image plane give s exactly"
    );
    let (dz, clamped) = lift::relative_depths(&f, &len, 100.0);
    assert_eq!(clamped, 0);
    assert!((dz[J::L_ANKLE] - 0.246 * 1.75).abs() < 1e-4, "the shin, end-on: {}", dz[J::L_ANKLE]);
    assert!((dz[J::R_ELBOW] - 0.186 * 1.75).abs() < 1e-4, "the upper arm, end-on: {}", dz[J::R_ELBOW]);
    assert!(dz[J::L_KNEE] < 1e-3, "the thigh lies in the image plane");
    // With the true signs the skeleton comes back.
    let opts = LiftOptions {
        shape: shape.clone(),
        sign_hint: Some(vec![lift::true_signs(&j)]),
        scale_window: 0,
        ..Default::default()
    };
    let l = lift::lift(std::slice::from_ref(&f), &opts);
    for (a, b) in l.joints[0].iter().zip(&j) {
        assert!((*a - l.joints[0][0]).distance(*b - j[0]) < 1e-3, "{a} vs {b}");
    }
    // And the automatic choice bends the knee backward, not forward.
    let auto = lift::lift(&[f], &LiftOptions { shape, scale_window: 0, ..Default::default() });
    let knee = auto.joints[0][J::L_KNEE];
    let ankle = auto.joints[0][J::L_ANKLE];
    assert!(ankle.z < knee.z - 0.3, "the shin goes back (−z): knee {knee} ankle {ankle}");
}

#[test]
fn noise_that_makes_eq2_negative_is_clamped() {
    let shape = BodyShape::default();
    let j = body::forward_kinematics(&shape, &body::rest_pose(Vec3::new(0.0, 1.0, 0.0))).joints;
    let mut f = project(&j);
    // The forearm stretched in the image beyond what its length allows.
    f.joints[J::L_WRIST].y += 12.0;
    let len = lift::segment_lengths(&shape);
    let (dz, clamped) = lift::relative_depths(&f, &len, 100.0);
    assert_eq!(clamped, 1);
    assert_eq!(dz[J::L_WRIST], 0.0);
    let l = lift::lift(&[f], &LiftOptions { shape, scale_window: 0, ..Default::default() });
    assert!(l.joints[0].iter().all(|p| p.is_finite()));
    assert!(l.poses[0].iter().all(|v| v.is_finite()));
}

#[test]
fn missing_joints_are_filled_not_fatal() {
    let shape = BodyShape::default();
    let j = body::forward_kinematics(&shape, &body::rest_pose(Vec3::new(0.0, 1.0, 0.0))).joints;
    let mut a = project(&j);
    let b = a.clone();
    a.confidence[J::R_WRIST] = 0.0;
    a.joints[J::R_WRIST] = Vec2::new(f32::NAN, f32::NAN);
    let l = lift::lift(&[a, b], &LiftOptions { shape, ..Default::default() });
    assert!(l.joints[0][J::R_WRIST].is_finite(), "filled from the next frame");
}

fn one_line(file_text: &str, needle: &str) {
    let d = common::tmpdir(&format!("kp-{}", needle.len()));
    let f = d.join("kp.json");
    std::fs::write(&f, file_text).unwrap();
    let out = d.join("poses.json");
    let o = Command::new(env!("CARGO_BIN_EXE_sillywalk"))
        .args(["lift", "--joints2d", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("kp.json") && e.contains(needle), "'{needle}' not in {e}");
    assert!(!out.exists());
}

#[test]
fn bad_keypoint_files_are_one_line() {
    one_line(r#"{"skeleton": []}"#, "unknown keypoint format");
    one_line(r#"{"frames": [{"index": 0, "joints2d_px": [[1, 2], [3, 4]]}]}"#, "2 joints");
    let mut pts: Vec<String> = (0..15).map(|i| format!("[{i}, 1]")).collect();
    pts[4] = "[NaN, 1]".into();
    one_line(&format!(r#"{{"frames": [{{"index": 0, "joints2d_px": [{}]}}]}}"#, pts.join(",")), "not a keypoint file");
    let coco: Vec<String> = (0..16 * 3).map(|i| i.to_string()).collect();
    one_line(&format!(r#"[{{"keypoints": [{}]}}]"#, coco.join(",")), "COCO-17");
}

#[test]
fn coco_and_openpose_map_onto_the_15_joints() {
    let d = common::tmpdir("kp-ok");
    let coco: Vec<String> =
        (0..17).flat_map(|k| [format!("{}", 100 + k), format!("{}", 200 + 10 * k), "0.9".into()]).collect();
    let f = d.join("coco.json");
    std::fs::write(&f, format!(r#"[{{"keypoints": [{}]}}]"#, coco.join(","))).unwrap();
    let fr = &sillywalk::formats::joints2d::read(&f).unwrap()[0];
    // Thorax = the shoulders' midpoint (COCO 5, 6); l_ankle = COCO 15.
    assert_eq!(fr.joints[J::THORAX], Vec2::new(105.5, 255.0));
    assert_eq!(fr.joints[J::L_ANKLE], Vec2::new(115.0, 350.0));
    let op: Vec<String> = (0..25).flat_map(|k| [format!("{}", k), format!("{}", 2 * k), "0.8".into()]).collect();
    let g = d.join("op.json");
    std::fs::write(&g, format!(r#"{{"people": [{{"pose_keypoints_2d": [{}]}}]}}"#, op.join(","))).unwrap();
    let fr = &sillywalk::formats::joints2d::read(&g).unwrap()[0];
    assert_eq!(fr.joints[J::PELVIS], Vec2::new(8.0, 16.0), "BODY_25 mid-hip");
    assert_eq!(fr.joints[J::R_WRIST], Vec2::new(4.0, 8.0));
}

#[test]
fn refinement_in_the_camera_puts_the_joints_on_their_2d_positions() {
    use sillywalk::camera::PinholeCamera;
    let shape = BodyShape::from_stature(1.75);
    let mut truth = body::rest_pose(Vec3::new(0.2, 0.95, 0.0));
    truth[Dof::LHipSwingX as usize] = -0.4;
    truth[Dof::RKneeFlex as usize] = 0.6;
    truth[Dof::LElbowFlex as usize] = 0.8;
    truth[Dof::RootYaw as usize] = 0.7;
    let cam = PinholeCamera::look_at(Vec3::new(0.5, 1.4, 4.0), Vec3::new(0.2, 0.9, 0.0), 800.0, 640, 480);
    let j = body::forward_kinematics(&shape, &truth).joints;
    let frame = Frame2d { joints: std::array::from_fn(|q| cam.project(j[q]).unwrap()), confidence: [1.0; NUM_JOINTS] };
    // A start 10 cm and about 0.15 rad off everywhere.
    let mut start = truth;
    for (k, v) in start.iter_mut().enumerate() {
        *v += if k < 3 { 0.1 } else { 0.15 * if k % 2 == 0 { 1.0 } else { -1.0 } };
    }
    sillywalk::body::enforce_limits(&mut start);
    let reproj = |p: &body::Pose| -> f32 {
        let jp = body::forward_kinematics(&shape, p).joints;
        (0..NUM_JOINTS).map(|q| cam.project(jp[q]).unwrap().distance(frame.joints[q])).sum::<f32>() / NUM_JOINTS as f32
    };
    let before = reproj(&start);
    let refined = lift::refine_in_camera(&start, &frame, &shape, &cam, 40, 2.0);
    let after = reproj(&refined);
    assert!(before > 10.0 && after < 0.2 * before && after < 3.0, "reprojection {before:.2} px → {after:.2} px");
    assert!(body::is_valid(&refined));
}

#[test]
fn signs_of_real_capture_come_out_right_once_the_prior_adapts_to_the_subject() {
    use sillywalk::lab::lift_experiment::{lift_setting as run, Setting, View};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap");
    let load = |p: &str| sillywalk::mocap::load(&root.join(p), &Default::default()).unwrap();
    // A prior learned from the DeepMimic walkers only: never the clip lifted.
    let walkers: Vec<_> = ["0walk_forward", "turn_left0", "turn_left1", "turn_right0", "turn_right1"]
        .iter()
        .map(|n| load(&format!("deepmimic/walker/{n}.txt")))
        .collect();
    let prior = sillywalk::prior::PosePrior::learn(&walkers).unwrap();
    let cmu = load("cmu/01_01.amc");
    let set = |adapt_rounds| Setting {
        view: View::Orthographic { s: 200.0, yaw_deg: 30.0 },
        noise_px: 0.0,
        shape: None,
        true_signs: false,
        scale_rule: lift::ScaleRule::Max,
        adapt_rounds,
    };
    let learned = run(&cmu, &set(0), Some(&prior), 1).unwrap();
    let adapted = run(&cmu, &set(5), Some(&prior), 1).unwrap();
    // The walkers' posture misleads the signs of the CMU subject's spine and
    // arms; the subject's own clear frames set them right.
    assert!(adapted.sign_accuracy >= 0.95, "adapted: {:.3} of the signs right", adapted.sign_accuracy);
    assert!(
        adapted.sign_accuracy > learned.sign_accuracy + 0.03,
        "adapted {:.3}, as learned {:.3}",
        adapted.sign_accuracy,
        learned.sign_accuracy
    );
    assert!(adapted.rel_mpjpe_mm < 15.0, "{} mm", adapted.rel_mpjpe_mm);
}

#[test]
fn an_adapted_pose_prior_follows_the_sequence_as_far_as_its_length_allows() {
    let mut learned = sillywalk::prior::PosePrior {
        format_version: 1,
        mean: vec![0.0; body::POSE_DIM],
        sigma: vec![0.1; body::POSE_DIM],
        trained_on: vec![],
    };
    learned.mean[6] = 0.2;
    let mut pose = body::rest_pose(Vec3::ZERO);
    pose[6] = -0.1;
    // Ten frames against ten pseudo-frames: halfway.
    let a = learned.adapted(&vec![pose; 10], 10.0);
    assert!((a.mean[6] - 0.05).abs() < 1e-5, "{}", a.mean[6]);
    // σ² pooled about the pooled mean: ½(0.1² + 0.15²) + ½(0 + 0.15²).
    assert!((a.sigma[6] - (0.5f32 * (0.01 + 0.0225) + 0.5 * 0.0225).sqrt()).abs() < 1e-5, "{}", a.sigma[6]);
    // A long sequence speaks for itself; no frames leave the prior as it was.
    assert!((learned.adapted(&vec![pose; 100_000], 10.0).mean[6] + 0.1).abs() < 1e-3);
    assert_eq!(learned.adapted(&[], 10.0).mean, learned.mean);
}

#[test]
fn perspective_lifting_puts_every_joint_back_on_its_ray() {
    // A bent pose 2.5 m in front of a camera whose rays diverge (fx = 800 on
    // a 640-wide image: a 44° view), projected exactly: with the true
    // lengths, depth signs and pelvis depth, every joint comes back to
    // within a millimetre (f32 rounding grows where a ray passes nearly at
    // the segment's length from the parent).
    let shape = BodyShape::from_stature(1.75);
    let mut p = body::rest_pose(Vec3::new(0.3, 1.0, 2.5));
    p[Dof::LKneeFlex as usize] = 1.2;
    p[Dof::RShoulderSwingX as usize] = -1.0;
    p[Dof::RootYaw as usize] = 0.7;
    let world = body::forward_kinematics(&shape, &p).joints;
    let cam =
        sillywalk::camera::PinholeCamera::look_at(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 1.0), 800.0, 640, 480);
    let in_cam = world.map(|q| cam.to_camera(q));
    let f = Frame2d { joints: in_cam.map(|q| cam.project_camera(q).unwrap()), confidence: [1.0; NUM_JOINTS] };
    let len = lift::segment_lengths(&shape);
    // +1: the farther of the two points on the child's ray at the segment's
    // length from the parent (beyond the parent's foot on that ray).
    let mut signs = [1i8; NUM_JOINTS];
    for j in 1..NUM_JOINTS {
        let parent = body::JOINT_PARENT[j].unwrap();
        let d = in_cam[j].normalize();
        signs[j] = if in_cam[j].length() >= d.dot(in_cam[parent]) { 1 } else { -1 };
    }
    let back = lift::on_rays(&f, &cam, in_cam[0].z, &len, &signs);
    for j in 0..NUM_JOINTS {
        assert!(back[j].distance(in_cam[j]) < 1e-3, "joint {j}: {} from {}", back[j], in_cam[j]);
    }
}

/// The bundled DeepMimic walk rendered with `p` into a temporary folder (removed again): its truth.
fn render_walk(name: &str, p: &sillywalk::synth::SynthParams) -> sillywalk::formats::Truth {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("sillywalk-{name}-{}", std::process::id()));
    let truth =
        sillywalk::synth::synthesize(&root.join("assets/mocap/deepmimic/humanoid3d_walk.txt"), &out, p, &mut |_, _| {})
            .unwrap();
    let _ = std::fs::remove_dir_all(&out);
    truth
}

#[test]
fn the_subjects_own_lengths_come_from_its_keypoints_on_the_ground() {
    // A rendered walk (the DeepMimic actor, stature about 1.6 m, its lengths
    // not the generic 1.75 m body's) seen by its camera: the legs and the
    // stature measured from the 2D joints and the ground come within 5% of
    // the actor's, and the stature nearer than the generic body's (whose
    // thigh happens to be the actor's within 2%).
    let p = sillywalk::synth::SynthParams { width: 320, height: 240, frames: Some(39), ..Default::default() };
    let truth = render_walk("own-body", &p);
    let frames: Vec<Frame2d> = truth
        .frames
        .iter()
        .map(|f| Frame2d {
            joints: std::array::from_fn(|j| Vec2::from(f.joints2d_px[j])),
            confidence: [1.0; NUM_JOINTS],
        })
        .collect();
    let generic = BodyShape::from_stature(1.75);
    let own = lift::own_body(&frames, &[truth.frames[0].camera], &generic).expect("the ankles are seen");
    let t = &truth.shape;
    let rel = |a: f32, b: f32| (a - b).abs() / b;
    for (name, est, want, gen) in [
        ("thigh", own.thigh[0], 0.5 * (t.thigh[0] + t.thigh[1]), generic.thigh[0]),
        ("shin", own.shin[0], 0.5 * (t.shin[0] + t.shin[1]), generic.shin[0]),
        ("stature", own.stature(), t.stature(), generic.stature()),
    ] {
        assert!(rel(est, want) < 0.05, "{name}: {est:.3} m against the actor's {want:.3}");
        if name == "stature" {
            assert!(rel(est, want) < rel(gen, want), "{name}: {est:.3} no nearer {want:.3} than the generic {gen:.3}");
        }
    }
    // A detector's jitter (σ = 2 px on a figure 100 px tall) is measured
    // from the keypoints' second differences and taken off the lengths'
    // high percentile, which it would otherwise lengthen by a tenth; the
    // widths, foreshortened, are at least the prior's.
    let noise = sillywalk::synth::KeypointNoise { sigma_px: 2.0, drop: 0.0, swap: 0.0, gap: None };
    let noisy = sillywalk::synth::noisy_keypoints(&truth, &noise, 3);
    let jitter = lift::keypoint_jitter_px(&noisy);
    assert!(jitter.iter().all(|s| (1.5..3.0).contains(s)), "jitter {jitter:?} px against 2 (and the motion)");
    let own = lift::own_body(&noisy, &[truth.frames[0].camera], &generic).expect("the ankles are seen");
    for (name, est, want) in [
        ("upper arm", own.upper_arm[0], t.upper_arm[0]),
        ("forearm", own.lower_arm[0], t.lower_arm[0]),
        ("thigh", own.thigh[0], t.thigh[0]),
        ("shin", own.shin[0], t.shin[0]),
        ("stature", own.stature(), t.stature()),
    ] {
        assert!(rel(est, want) < 0.08, "noisy {name}: {est:.3} m against the actor's {want:.3}");
    }
    let prior = BodyShape::from_stature(own.stature());
    assert!(own.shoulder_offset[0][0] >= prior.shoulder_offset[0][0] && own.hip_offset[0][0] >= prior.hip_offset[0][0]);
}

#[test]
fn fitting_in_the_camera_beats_the_orthographic_lifting_on_noisy_keypoints() {
    // A rendered walk (the DeepMimic actor) seen by its camera at 60° from
    // the front, its keypoints as a detector gives them (σ = 3 px, 5% missed,
    // 2% of the left–right pairs swapped): the sequence fitted in the camera
    // with the generic body comes much nearer the truth than the scaled
    // orthographic lifting, and its joints fall on the keypoints.
    use sillywalk::math::procrustes_mpjpe;
    let p = sillywalk::synth::SynthParams {
        width: 320,
        height: 240,
        frames: Some(30),
        view_deg: 60.0,
        ..Default::default()
    };
    let truth = render_walk("fit", &p);
    let frames = sillywalk::synth::noisy_keypoints(&truth, &sillywalk::synth::KeypointNoise::default(), 7);
    assert!(frames.iter().any(|f| f.confidence.contains(&0.0)), "some joints are missed");
    let cams: Vec<_> = truth.frames.iter().map(|f| f.camera).collect();
    let shape = BodyShape::from_stature(1.75);
    let fit = lift::fit_sequence(&frames, &[], &shape, &cams, &lift::FitOptions::default());
    let lao = lift::lift(&frames, &LiftOptions { shape: shape.clone(), ..Default::default() });
    let pa = |j: &[[Vec3; NUM_JOINTS]]| {
        j.iter().zip(&truth.frames).map(|(a, t)| procrustes_mpjpe(a, &t.joints3d_m())).sum::<f32>() * 1000.0
            / j.len() as f32
    };
    let (fit_pa, lao_pa) = (pa(&fit.joints), pa(&lao.joints));
    assert!(fit_pa < 80.0, "fit: PA-MPJPE {fit_pa:.1} mm");
    assert!(fit_pa < 0.5 * lao_pa, "fit {fit_pa:.1} mm against the orthographic lifting's {lao_pa:.1}");
    // On the keypoints: the median reprojection error of the seen joints within 2σ.
    let mut e: Vec<f32> = Vec::new();
    for ((j, f), c) in fit.joints.iter().zip(&frames).zip(&cams) {
        for q in 0..NUM_JOINTS {
            if f.confidence[q] > 0.0 {
                e.push(c.project(j[q]).unwrap().distance(f.joints[q]));
            }
        }
    }
    e.sort_by(f32::total_cmp);
    assert!(e[e.len() / 2] < 6.0, "median reprojection error {:.1} px", e[e.len() / 2]);
}

#[test]
fn a_fit_without_a_fitting_camera_is_one_line() {
    // `--method fit` with no camera; a truth's cameras that lack a frame the keypoints have.
    let p = sillywalk::synth::SynthParams { width: 160, height: 120, frames: Some(3), ..Default::default() };
    let truth = render_walk("fit-cam-render", &p);
    let d = common::tmpdir("fit-cam");
    let truth_path = d.join("truth.json");
    sillywalk::formats::truth::write(&truth_path, &truth).unwrap();
    let frames: Vec<[Vec2; NUM_JOINTS]> =
        (0..5).map(|k| std::array::from_fn(|j| Vec2::from(truth.frames[k.min(2)].joints2d_px[j]))).collect();
    let kp = d.join("kp.json");
    std::fs::write(&kp, sillywalk::formats::joints2d::to_json(&frames)).unwrap();
    let out = d.join("poses.json");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_sillywalk"))
            .args(["lift", "--keypoints", kp.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    for (o, needle) in [
        (run(&["--method", "fit"]), "need --calib or --camera"),
        (run(&["--camera", truth_path.to_str().unwrap()]), "truth.json: has no frame 3"),
    ] {
        assert_eq!(o.status.code(), Some(1));
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(needle), "'{needle}' not in {e}");
        assert!(!out.exists());
    }
    // The three frames the truth has fit.
    let three: Vec<[Vec2; NUM_JOINTS]> = frames[..3].to_vec();
    std::fs::write(&kp, sillywalk::formats::joints2d::to_json(&three)).unwrap();
    let o = run(&["--camera", truth_path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("method=fit"));
    // A pose-parts file that is none: one line naming it, nothing written.
    std::fs::remove_file(&out).unwrap();
    let bad = d.join("parts.json");
    std::fs::write(&bad, "{\"format_version\": 1, \"examples\": []}").unwrap();
    let o = run(&["--camera", truth_path.to_str().unwrap(), "--pose-parts", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.lines().count() == 1 && e.contains("parts.json") && e.contains("not a pose-parts file"), "{e}");
    assert!(!out.exists());
}

/// The bundled body parts (learned from all the capture at hand but the DeepMimic walk).
fn bundled_parts() -> std::sync::Arc<sillywalk::prior::PoseParts> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    std::sync::Arc::new(sillywalk::prior::PoseParts::read(&root.join("assets/models/pose_parts.json")).unwrap())
}

/// The DeepMimic walk rendered small at `view_deg` (38 frames), its noisy
/// keypoints (synth's defaults, `seed`), and a fit's root-aligned MPJPE (mm)
/// against its truth with its true body, for each of `options`.
fn walk_fit_errors(name: &str, view_deg: f32, seed: u64, options: &[lift::FitOptions]) -> Vec<f32> {
    use sillywalk::math::root_aligned_mpjpe;
    let p = sillywalk::synth::SynthParams { width: 320, height: 240, frames: Some(38), view_deg, ..Default::default() };
    let truth = render_walk(&format!("{name}-{seed}"), &p);
    let frames = sillywalk::synth::noisy_keypoints(&truth, &sillywalk::synth::KeypointNoise::default(), seed);
    let cams: Vec<_> = truth.frames.iter().map(|f| f.camera).collect();
    options
        .iter()
        .map(|o| {
            let fit = lift::fit_sequence(&frames, &[], &truth.shape, &cams, o);
            fit.joints.iter().zip(&truth.frames).map(|(a, t)| root_aligned_mpjpe(a, &t.joints3d_m())).sum::<f32>()
                * 1000.0
                / frames.len() as f32
        })
        .collect()
}

#[test]
fn the_learned_body_parts_bring_the_fit_nearer_the_truth_of_motion_they_never_saw() {
    // The DeepMimic walk (which the bundled parts are not learned from) at
    // 30° and at 75° from the front, its keypoints as a detector gives them:
    // the fit's hypotheses weighed by the learned parts as well as by their
    // keypoints and motion choose fewer limbs mirrored through the image
    // plane (root-aligned, where a mirrored limb shows).
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let parts = sillywalk::prior::PoseParts::read(&root.join("assets/models/pose_parts.json")).unwrap();
    assert!(parts.trained_on.iter().all(|c| !c.ends_with("humanoid3d_walk.txt")), "{:?}", parts.trained_on);
    let parts = std::sync::Arc::new(parts);
    let mut report = Vec::new();
    for (view_deg, seed) in [(30.0, 11), (75.0, 12)] {
        let with_parts = lift::FitOptions { pose_parts: Some(parts.clone()), ..lift::FitOptions::at_fps(30.0) };
        let e = walk_fit_errors("parts", view_deg, seed, &[lift::FitOptions::at_fps(30.0), with_parts]);
        let (without, with) = (e[0], e[1]);
        report.push(format!("{view_deg}°: {without:.1} mm without the parts, {with:.1} with"));
        assert!(with < 0.9 * without, "{}", report.join("; "));
    }
    eprintln!("{}", report.join("; "));
}

#[test]
fn choosing_each_limb_on_its_own_brings_the_fit_nearer_the_truth() {
    // The DeepMimic walk (not in the bundled parts) from the front and at
    // 45°, noisy keypoints: the fit's whole-body hypotheses cannot hold
    // every limb's two depth signs beside every other's; each limb chain
    // chosen among its own alternatives afterwards comes nearer the truth.
    let parts = bundled_parts();
    let mut report = Vec::new();
    for (view_deg, seed) in [(0.0, 21), (45.0, 22)] {
        let o = |limb_by_limb| lift::FitOptions {
            pose_parts: Some(parts.clone()),
            limb_by_limb,
            ..lift::FitOptions::at_fps(30.0)
        };
        let e = walk_fit_errors("limbs", view_deg, seed, &[o(false), o(true)]);
        let (whole, limbs) = (e[0], e[1]);
        report.push(format!("{view_deg}°: {whole:.1} mm whole bodies, {limbs:.1} limb by limb"));
        assert!(limbs < 0.95 * whole, "{}", report.join("; "));
    }
    eprintln!("{}", report.join("; "));
}

#[test]
fn standing_the_feet_on_the_ground_brings_the_fit_nearer_the_truth() {
    // The DeepMimic walk at 0° and 45°, seen by its camera 1.3 m up (its
    // place in the world known): fitted with the ground the keypoints show
    // (the first fit's standing ankles), no ankle goes more than 2 cm below
    // it, and the legs' depth signs the ground tells apart bring the whole
    // fit nearer the truth than without it. (The ground it finds is printed
    // beside the truth's standing ankles: the first fit's feet float a few
    // centimetres where a leg's sign is wrong.)
    use sillywalk::body::joint as J;
    let parts = bundled_parts();
    let mut report = Vec::new();
    for (view_deg, seed) in [(0.0, 31), (45.0, 32)] {
        let p =
            sillywalk::synth::SynthParams { width: 320, height: 240, frames: Some(38), view_deg, ..Default::default() };
        let truth = render_walk(&format!("ground-{seed}"), &p);
        let frames = sillywalk::synth::noisy_keypoints(&truth, &sillywalk::synth::KeypointNoise::default(), seed);
        let cams: Vec<_> = truth.frames.iter().map(|f| f.camera).collect();
        assert!(lift::ground_in_view(&frames, &cams, truth.shape.stature()));
        let o = |ground| lift::FitOptions { pose_parts: Some(parts.clone()), ground, ..lift::FitOptions::at_fps(30.0) };
        let error = |fit: &lift::Fit| {
            fit.joints
                .iter()
                .zip(&truth.frames)
                .map(|(a, t)| sillywalk::math::root_aligned_mpjpe(a, &t.joints3d_m()))
                .sum::<f32>()
                * 1000.0
                / frames.len() as f32
        };
        let flat = lift::fit_sequence(&frames, &[], &truth.shape, &cams, &o(lift::Ground::None));
        let on = lift::fit_sequence(&frames, &[], &truth.shape, &cams, &o(lift::Ground::Estimated));
        assert_eq!(flat.ground, None);
        let g = on.ground.expect("a ground estimated");
        let true_joints: Vec<_> = truth.frames.iter().map(|f| f.joints3d_m()).collect();
        let true_g = lift::standing_ankle_height(&true_joints).unwrap();
        let lowest = on.joints.iter().map(|j| j[J::L_ANKLE].y.min(j[J::R_ANKLE].y)).fold(f32::INFINITY, f32::min);
        let (e_flat, e_on) = (error(&flat), error(&on));
        report.push(format!(
            "{view_deg}°: ground {g:.3} m (truth {true_g:.3}), lowest ankle {lowest:.3}; {e_flat:.1} mm without, {e_on:.1} on it"
        ));
        assert!(lowest > g - 0.02, "{}", report.join("; "));
        assert!(e_on < e_flat, "{}", report.join("; "));
    }
    eprintln!("{}", report.join("; "));
}

#[test]
fn a_camera_known_only_by_its_intrinsics_is_placed_from_the_keypoints() {
    // The DeepMimic walk at 45°, seen from 2 m up looking down at it, its
    // noisy keypoints given with the camera's intrinsics alone (at the
    // origin, upright: what a calibration without extrinsics gives). The
    // placement finds the camera's tilt within 5° and its height within a
    // fifth (its scale is the generic body's, taller than the actor), and
    // the fit in the placed camera — the own body, the feet on the ground —
    // comes nearer the truth (PA-MPJPE) than the fit in the unplaced one.
    let p = sillywalk::synth::SynthParams {
        width: 320,
        height: 240,
        frames: Some(38),
        view_deg: 45.0,
        camera_height: 2.0,
        ..Default::default()
    };
    let truth = render_walk("place", &p);
    let frames = sillywalk::synth::noisy_keypoints(&truth, &sillywalk::synth::KeypointNoise::default(), 41);
    let seen = truth.frames[0].camera;
    let unplaced = sillywalk::camera::PinholeCamera {
        rotation: [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
        center: [0.0; 3],
        ..seen
    };
    let generic = BodyShape::from_stature(1.75);
    let o = lift::FitOptions { pose_parts: Some(bundled_parts()), ..lift::FitOptions::at_fps(30.0) };
    let placed = lift::place_camera(&frames, &[], &generic, &unplaced, &o).expect("placed");
    let forward = Vec3::from_array(seen.rotation[2]);
    let tilt = (-forward.y).asin().to_degrees();
    let report = format!(
        "placed {:.2} m up, {:.1}° down, rolled {:.1}°; the camera {:.2} m, {tilt:.1}°",
        placed.height_m, placed.tilt_deg, placed.roll_deg, seen.center[1]
    );
    assert!((placed.tilt_deg - tilt).abs() < 5.0 && placed.roll_deg.abs() < 5.0, "{report}");
    assert!((placed.height_m / seen.center[1] - 1.0).abs() < 0.2, "{report}");
    let pa = |fit: &lift::Fit| {
        fit.joints
            .iter()
            .zip(&truth.frames)
            .map(|(a, t)| sillywalk::math::procrustes_mpjpe(a, &t.joints3d_m()))
            .sum::<f32>()
            * 1000.0
            / frames.len() as f32
    };
    let cams = [placed.camera];
    assert!(lift::ground_in_view(&frames, &cams, generic.stature()), "{report}");
    let own = lift::own_body(&frames, &cams, &generic).expect("the ankles are seen");
    let on = lift::fit_sequence(
        &frames,
        &[],
        &own,
        &cams,
        &lift::FitOptions { ground: lift::Ground::Estimated, ..o.clone() },
    );
    let off = lift::fit_sequence(&frames, &[], &generic, &[unplaced], &o);
    let (e_on, e_off) = (pa(&on), pa(&off));
    eprintln!("{report}; PA-MPJPE {e_on:.1} mm placed, {e_off:.1} unplaced");
    assert!(e_on < e_off, "{report}; PA-MPJPE {e_on:.1} mm placed, {e_off:.1} unplaced");
    // `eval` scores the placed fit in the image by its own pixels: its
    // world is not the truth's (the truth's camera would see its joints
    // elsewhere, or behind it), its image is.
    let poses = sillywalk::formats::PosesFile {
        fps: 30.0,
        joint_names: sillywalk::body::JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        backend: "lift".into(),
        particles: 0,
        shape: Some(own.clone()),
        frames: on
            .poses
            .iter()
            .zip(&truth.frames)
            .map(|(pose, t)| {
                sillywalk::formats::PoseFrame::of_pose(t.index, &own, pose, |j| {
                    placed.camera.project(j).map(|p| [p.x, p.y])
                })
            })
            .collect(),
    };
    let rep = sillywalk::eval::evaluate(&truth, &poses).unwrap();
    assert!(
        rep.err2d_px < 6.0 && rep.off_person_frames == 0,
        "2D error {} px, {} off",
        rep.err2d_px,
        rep.off_person_frames
    );
    assert!((rep.pa_mpjpe_mm - e_on).abs() < 0.5, "eval's PA-MPJPE {} against {e_on}", rep.pa_mpjpe_mm);
}
