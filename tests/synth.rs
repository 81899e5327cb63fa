//! The synthetic world: truth that agrees with the camera, occlusion,
//! determinism, and a person who is really there in the pixels.

use sillywalk::body::{joint as J, LIMB_JOINTS};
use sillywalk::formats::Truth;
use sillywalk::synth::{self, SynthParams};
use std::path::{Path, PathBuf};
use std::process::Command;

fn walk() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap/deepmimic/humanoid3d_walk.txt")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sillywalk-synth-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small(view: f32, seed: u64) -> SynthParams {
    SynthParams {
        width: 320,
        height: 240,
        focal_px: Some(400.0),
        view_deg: view,
        frames: Some(20),
        seed,
        ..Default::default()
    }
}

fn render(p: &SynthParams, name: &str) -> (PathBuf, Truth) {
    let out = tmp(name);
    let t = synth::synthesize(&walk(), &out, p, &mut |_, _| {}).unwrap();
    (out, t)
}

#[test]
fn truth_projections_are_the_cameras() {
    let p = SynthParams { moving_camera: true, ..small(30.0, 2) };
    let (out, t) = render(&p, "proj");
    let back = sillywalk::formats::truth::read(&out.join("truth.json")).unwrap();
    assert_eq!(back.frames.len(), 20);
    assert_eq!(back.joint_names.len(), 15);
    let mut worst = 0.0f32;
    for f in &back.frames {
        for (j3, j2) in f.joints3d_mm.iter().zip(&f.joints2d_px) {
            let p = f.camera.project(glam::Vec3::from_array(*j3) / 1000.0).unwrap();
            worst = worst.max((p.x - j2[0]).abs()).max((p.y - j2[1]).abs());
        }
    }
    assert!(worst < 0.01, "worst {worst} px");
    // The camera moves with --moving-camera.
    assert_ne!(t.frames[0].camera.center, t.frames[10].camera.center);
    assert_eq!(std::fs::read_dir(out.join("frames")).unwrap().count(), 20);
}

#[test]
fn the_far_arm_of_a_side_view_is_hidden() {
    // From the person's left (view 90°) the right shoulder is behind the torso.
    let (_, t) = render(&small(90.0, 3), "side");
    let n = t.frames.len() as f32;
    let frac = |j: usize| t.frames.iter().filter(|f| f.visible[j]).count() as f32 / n;
    assert!(frac(J::R_SHOULDER) < 0.2, "far shoulder visible in {}", frac(J::R_SHOULDER));
    assert!(frac(J::L_SHOULDER) > 0.8, "near shoulder visible in {}", frac(J::L_SHOULDER));
    assert!(frac(J::L_KNEE) > 0.8);
    // From the front, both shoulders are seen.
    let (_, f) = render(&small(0.0, 3), "front");
    assert!(f.frames.iter().all(|f| f.visible[J::R_SHOULDER] && f.visible[J::L_SHOULDER]));
}

#[test]
fn the_same_seed_gives_the_same_bytes() {
    let p = SynthParams { frames: Some(4), blur_samples: 2, ..small(45.0, 9) };
    let (a, _) = render(&p, "seed-a");
    let (b, _) = render(&p, "seed-b");
    for k in 0..4 {
        let name = format!("frames/{k:06}.png");
        assert_eq!(std::fs::read(a.join(&name)).unwrap(), std::fs::read(b.join(&name)).unwrap(), "{name}");
    }
    let (c, _) = render(&SynthParams { seed: 10, ..p.clone() }, "seed-c");
    assert_ne!(
        std::fs::read(a.join("frames/000000.png")).unwrap(),
        std::fs::read(c.join("frames/000000.png")).unwrap()
    );
}

#[test]
fn limbs_stand_out_from_the_background() {
    let p = SynthParams { noise: 0.0, ..small(45.0, 4) };
    let (out, t) = render(&p, "limbs");
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(p.seed);
    let setup = synth::Setup::new(&p, &mut rng).unwrap();
    let (mut differ, mut total) = (0, 0);
    for f in &t.frames {
        let img = image::open(out.join(format!("frames/{:06}.png", f.index))).unwrap().to_luma8();
        for (a, b) in LIMB_JOINTS {
            let (pa, pb) = (f.joints2d_px[a], f.joints2d_px[b]);
            let (u, v) = (0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]));
            let (x, y) = (u as u32, v as u32);
            let px = img.get_pixel(x, y).0[0] as f32;
            let bg = (setup.background.at(x, y) * 255.0).round();
            total += 1;
            if (px - bg).abs() > 2.0 {
                differ += 1;
            }
        }
    }
    assert!(differ as f32 >= 0.9 * total as f32, "{differ} of {total} limb axis pixels differ from the background");
}

fn sillywalk(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sillywalk")).args(args).output().unwrap()
}

fn one_line_error(o: &std::process::Output, needle: &str) {
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains(needle), "'{needle}' not in: {e}");
    assert!(!e.contains("panicked"));
}

#[test]
fn bad_input_leaves_nothing_behind() {
    let out = tmp("bad");
    let o = out.to_str().unwrap();
    let w = walk();
    let wp = w.to_str().unwrap();
    let nothing_written = || {
        assert!(!out.join("truth.json").exists() && !out.join("frames").exists(), "output was written");
    };
    let junk = std::env::temp_dir().join(format!("sillywalk-junk-{}.png", std::process::id()));
    std::fs::write(&junk, b"not an image").unwrap();
    one_line_error(
        &sillywalk(&["synth", "--motion", wp, "--out", o, "--background", junk.to_str().unwrap()]),
        "not a readable image",
    );
    nothing_written();
    let bad_motion = std::env::temp_dir().join(format!("sillywalk-bad-{}.bvh", std::process::id()));
    std::fs::write(&bad_motion, "HIERARCHY\nROOT x\n{\n OFFSET 0 0\n").unwrap();
    one_line_error(&sillywalk(&["synth", "--motion", bad_motion.to_str().unwrap(), "--out", o]), "sillywalk-bad-");
    nothing_written();
    let cmu = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap/cmu/01_01.amc");
    one_line_error(
        &sillywalk(&["synth", "--motion", cmu.to_str().unwrap(), "--out", o, "--frames", "5000"]),
        "run past the clip's end",
    );
    nothing_written();
    let blocked = junk.join("sub");
    one_line_error(
        &sillywalk(&["synth", "--motion", wp, "--out", blocked.to_str().unwrap(), "--frames", "2"]),
        "cannot create the output folder",
    );
}

#[test]
fn the_synth_command_prints_its_summary() {
    let out = tmp("cmd");
    let o = sillywalk(&[
        "synth",
        "--motion",
        walk().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "3",
        "--width",
        "160",
        "--height",
        "120",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.lines().any(|l| l.starts_with("synth: frames=3 width=160 height=120")), "{s}");
    assert!(out.join("frames/000002.png").exists() && out.join("truth.json").exists());
}

#[test]
fn detector_keypoints_have_the_errors_asked_for() {
    // 20 frames × 15 joints: the jitter's σ, the missed fraction and the
    // swapped pairs as asked (a large swap rate so that swaps are seen),
    // seeded, and nothing asked gives the truth's own 2D joints back.
    let (out, t) = render(&small(30.0, 3), "keypoints");
    let _ = std::fs::remove_dir_all(&out);
    let clean = synth::noisy_keypoints(&t, &synth::KeypointNoise { sigma_px: 0.0, drop: 0.0, swap: 0.0, gap: None }, 1);
    for (f, tf) in clean.iter().zip(&t.frames) {
        for j in 0..15 {
            let inside = (0.0..320.0).contains(&tf.joints2d_px[j][0]) && (0.0..240.0).contains(&tf.joints2d_px[j][1]);
            assert_eq!(f.confidence[j] > 0.0, inside, "joint {j}: seen exactly where it is in the image");
            assert_eq!(f.joints[j].to_array(), tf.joints2d_px[j]);
        }
    }
    let noise = synth::KeypointNoise { sigma_px: 3.0, drop: 0.05, swap: 0.0, gap: None };
    let a = synth::noisy_keypoints(&t, &noise, 5);
    let again = synth::noisy_keypoints(&t, &noise, 5);
    assert!(a.iter().zip(&again).all(|(x, y)| x.joints == y.joints), "seeded");
    let (mut sq, mut n, mut missed) = (0.0f64, 0usize, 0usize);
    for ((f, c), tf) in a.iter().zip(&clean).zip(&t.frames) {
        for j in 0..15 {
            sq += (f.joints[j] - glam::Vec2::from(tf.joints2d_px[j])).length_squared() as f64;
            n += 1;
            missed += usize::from(f.confidence[j] == 0.0 && c.confidence[j] > 0.0);
        }
    }
    let sigma = (sq / (2 * n) as f64).sqrt();
    assert!((sigma - 3.0).abs() < 0.3, "jitter σ {sigma:.2} px");
    assert!(missed > 0 && missed < n / 8, "{missed} of {n} missed at a rate of 0.05");
    // A gap: nobody found in frames 4–9, the other frames' errors the same draws as without it.
    let gap = synth::noisy_keypoints(&t, &synth::KeypointNoise { gap: Some((4, 6)), ..noise }, 5);
    for (k, (g, f)) in gap.iter().zip(&a).enumerate() {
        if (4..10).contains(&k) {
            assert!(g.confidence.iter().all(|c| *c == 0.0), "frame {k} is in the gap");
        } else {
            assert!(g.joints == f.joints && g.confidence == f.confidence, "frame {k} as without the gap");
        }
    }
    // Every pair swapped, no jitter: each side carries the other's joint.
    let all = synth::noisy_keypoints(&t, &synth::KeypointNoise { sigma_px: 0.0, drop: 0.0, swap: 1.0, gap: None }, 5);
    for (f, tf) in all.iter().zip(&t.frames) {
        for (l, r) in synth::LEFT_RIGHT {
            assert_eq!(f.joints[l].to_array(), tf.joints2d_px[r]);
            assert_eq!(f.joints[r].to_array(), tf.joints2d_px[l]);
        }
    }
}

#[test]
fn detector_keypoints_have_a_nose_toes_and_heels_where_the_truth_puts_them() {
    // As a BODY_25 detector reports them: without noise exactly where the
    // truth's pose puts them (the fit's own face_feet_points), with the same
    // 15 joints as noisy_keypoints for the seed; the feet traded where the
    // ankles are swapped; written to and read back from joints2d.json.
    use sillywalk::formats::keypoints::{self, FaceFeet, PersonChoice};
    let (out, t) = render(&small(30.0, 3), "face-feet");
    let none = synth::KeypointNoise { sigma_px: 0.0, drop: 0.0, swap: 0.0, gap: None };
    let (joints, ff) = synth::noisy_detections(&t, &none, 1);
    let mut seen = 0;
    for ((f, tf), j) in ff.iter().zip(&t.frames).zip(&joints) {
        assert_eq!(j.joints.map(|p| p.to_array()).to_vec(), tf.joints2d_px);
        let sk = sillywalk::body::forward_kinematics(&t.shape, &tf.pose());
        let truth = sillywalk::lift::face_feet_points(&sk, &t.shape);
        for q in 0..5 {
            let uv = tf.camera.project(truth[q]).unwrap();
            let inside = (0.0..320.0).contains(&uv.x) && (0.0..240.0).contains(&uv.y);
            assert_eq!(f.confidence[q] > 0.0, inside, "{} seen where it is in the image", FaceFeet::NAMES[q]);
            if inside {
                assert!(f.points[q].distance(uv) < 1e-4, "{}", FaceFeet::NAMES[q]);
                seen += 1;
            }
        }
        // The toe lies more than 10 cm from the heel: a foot, not a point.
        assert!(truth[1].distance(truth[2]) > 0.1 && truth[3].distance(truth[4]) > 0.1);
    }
    assert!(seen > 5 * 20 / 2, "most of them in view: {seen}");
    let noise = synth::KeypointNoise::default();
    assert!(
        synth::noisy_detections(&t, &noise, 5)
            .0
            .iter()
            .zip(&synth::noisy_keypoints(&t, &noise, 5))
            .all(|(a, b)| a.joints == b.joints && a.confidence == b.confidence),
        "the 15 joints drawn as without the nose, toes and heels"
    );
    let (_, swapped) = synth::noisy_detections(&t, &synth::KeypointNoise { swap: 1.0, ..none }, 5);
    for (s, f) in swapped.iter().zip(&ff) {
        assert_eq!(s.points[0], f.points[0], "the nose stays");
        for (a, b) in [(1, 3), (2, 4), (3, 1), (4, 2)] {
            assert_eq!(s.points[a], f.points[b], "the feet traded with the ankles");
        }
    }
    let (kp, ff) = synth::noisy_detections(&t, &noise, 5);
    let indexed: Vec<_> = t.frames.iter().map(|f| f.index).zip(kp).collect();
    let path = out.join("keypoints-ff.json");
    std::fs::write(&path, sillywalk::formats::joints2d::to_json_with_confidence(&indexed, &ff)).unwrap();
    let back = keypoints::read(&path, None, PersonChoice::Auto).unwrap();
    assert_eq!(back.face_feet, ff, "read back as written");
    assert!(ff.iter().any(|f| f.confidence.contains(&0.0)) && ff.iter().any(|f| f.confidence[1] > 0.0));
    std::fs::write(&path, sillywalk::formats::joints2d::to_json_with_confidence(&indexed, &[])).unwrap();
    let back = keypoints::read(&path, None, PersonChoice::Auto).unwrap();
    assert!(back.face_feet.iter().all(|f| *f == FaceFeet::MISSING), "none written, none read");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_moving_camera_keeps_a_long_walk_in_view() {
    // Ten seconds of the looped walk (about 13 m of travel), panning: the
    // camera aims at the pelvis's 2 s average, so the person stays in the
    // frame to the end (aimed at the whole clip's mean, it left the frame
    // after 15 s of a 20 s walk).
    let p = SynthParams {
        width: 80,
        height: 60,
        focal_px: Some(100.0),
        fps: Some(30.0),
        frames: Some(300),
        view_deg: 60.0,
        distance: 5.0,
        moving_camera: true,
        ..Default::default()
    };
    let (out, t) = render(&p, "long-pan");
    let _ = std::fs::remove_dir_all(&out);
    assert_eq!(t.frames.len(), 300);
    let first = t.frames[0].pose();
    let last = t.frames[299].pose();
    let travel = ((last[0] - first[0]).powi(2) + (last[2] - first[2]).powi(2)).sqrt();
    assert!(travel > 8.0, "the walk covers {travel:.1} m");
    for f in &t.frames {
        let pelvis = f.joints2d_px[0];
        assert!(
            (10.0..70.0).contains(&pelvis[0]) && (5.0..55.0).contains(&pelvis[1]),
            "frame {}: the pelvis at {pelvis:?} px of 80×60",
            f.index
        );
    }
}
