//! Motion-capture import and retargeting on the bundled real captures.

use glam::Vec3;
use sillywalk::body;
use sillywalk::mocap::{self, bvh, retarget, LoadOptions};
use std::path::{Path, PathBuf};

fn asset(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap").join(p)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sillywalk-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn deepmimic_walk_reads_and_retargets() {
    let clip = mocap::load(&asset("deepmimic/humanoid3d_walk.txt"), &LoadOptions::default()).unwrap();
    assert_eq!(clip.frames.len(), 39);
    assert!((clip.fps - 30.0).abs() < 0.01, "fps {}", clip.fps);
    let rt = retarget::retarget(&clip, None).unwrap();
    assert_eq!(rt.rig, "deepmimic");
    assert!(rt.mean_error < 0.010, "mean retarget error {} m", rt.mean_error);
    // The walk goes forward: the pelvis moves along +x, about 1.3 m/s.
    let d = rt.source.last().unwrap()[0] - rt.source[0][0];
    assert!(d.x > 1.0 && d.x < 2.5, "{d}");
    // Joint lengths are those of the DeepMimic humanoid (urdf × 0.25).
    assert!((rt.shape.thigh[0] - 0.4215).abs() < 1e-3, "thigh {}", rt.shape.thigh[0]);
    assert!(rt.poses.iter().all(body::is_valid), "retargeted walk stays within the joint limits");
}

#[test]
fn cmu_01_01_reads_and_retargets() {
    let clip = mocap::load(&asset("cmu/01_01.amc"), &LoadOptions::default()).unwrap();
    assert_eq!(clip.frames.len(), 2751);
    assert_eq!(clip.fps, 120.0);
    assert_eq!(clip.joint_names.len(), 31);
    let rt = retarget::retarget(&clip, None).unwrap();
    assert_eq!(rt.rig, "cmu-asf");
    assert!(rt.mean_error < 0.010, "mean retarget error {} m", rt.mean_error);
    // Subject 01 is an adult: legs (thigh + shin) between 0.7 and 1.0 m.
    let leg = rt.shape.thigh[0] + rt.shape.shin[0];
    assert!(leg > 0.7 && leg < 1.0, "leg {leg}");
    // Upright on the ground: the ankles near the floor in the first frame.
    let j = rt.source[0];
    assert!(j[body::joint::L_ANKLE].y < 0.2 && j[body::joint::HEAD].y > 1.3, "{:?}", j);
}

#[test]
fn bvh_round_trip_of_the_cmu_clip() {
    let clip = mocap::load(&asset("cmu/01_01.amc"), &LoadOptions::default()).unwrap();
    let rt = retarget::retarget(&clip, None).unwrap();
    let out = tmp("cmu.bvh");
    bvh::write(&out, &rt.shape, &rt.poses, clip.fps).unwrap();
    let back = mocap::load(&out, &LoadOptions::default()).unwrap();
    assert_eq!(back.frames.len(), clip.frames.len());
    assert!((back.fps - 120.0).abs() < 1e-3);
    let rb = retarget::retarget(&back, None).unwrap();
    assert_eq!(rb.rig, "sillywalk");
    let mut worst = 0.0f32;
    for (p, src) in rt.poses.iter().zip(&rb.source) {
        let sk = body::forward_kinematics(&rt.shape, p);
        for (a, b) in sk.joints.iter().zip(src) {
            worst = worst.max(a.distance(*b));
        }
    }
    assert!(worst < 0.001, "read-back joints {worst} m from the converted pose");
}

/// Our BVH with its joints renamed, to stand in for other rigs' files.
fn renamed_bvh(names: &[(&str, &str)], file: &str) -> PathBuf {
    let clip = mocap::load(&asset("deepmimic/humanoid3d_walk.txt"), &LoadOptions::default()).unwrap();
    let rt = retarget::retarget(&clip, None).unwrap();
    let mut text = bvh::to_string(Path::new("t.bvh"), &rt.shape, &rt.poses, clip.fps).unwrap();
    for (from, to) in names {
        text = text.replace(&format!("ROOT {from}\n"), &format!("ROOT {to}\n"));
        text = text.replace(&format!("JOINT {from}\n"), &format!("JOINT {to}\n"));
    }
    let p = tmp(file);
    std::fs::write(&p, text).unwrap();
    p
}

const BVH_STYLE: [(&str, &str); 16] = [
    ("pelvis", "Hips"),
    ("spine", "Spine"),
    ("thorax", "Neck"),
    ("head", "Head"),
    ("l_shoulder", "LeftArm"),
    ("l_elbow", "LeftForeArm"),
    ("l_wrist", "LeftHand"),
    ("r_shoulder", "RightArm"),
    ("r_elbow", "RightForeArm"),
    ("r_wrist", "RightHand"),
    ("l_hip", "LeftUpLeg"),
    ("l_knee", "LeftLeg"),
    ("l_ankle", "LeftFoot"),
    ("r_hip", "RightUpLeg"),
    ("r_knee", "RightLeg"),
    ("r_ankle", "RightFoot"),
];

#[test]
fn lafan1_and_mixamo_names_are_recognised() {
    let lafan = renamed_bvh(&BVH_STYLE, "lafan.bvh");
    let mixamo_names: Vec<(String, String)> =
        BVH_STYLE.iter().map(|(a, b)| (a.to_string(), format!("mixamorig:{b}"))).collect();
    let m: Vec<(&str, &str)> = mixamo_names.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let mixamo = renamed_bvh(&m, "mixamo.bvh");
    for p in [lafan, mixamo] {
        let clip = mocap::load(&p, &LoadOptions::default()).unwrap();
        let rt = retarget::retarget(&clip, None).unwrap();
        assert!(rt.rig.starts_with("bvh"), "{}", rt.rig);
        assert!(rt.mean_error < 0.001, "{}: {}", p.display(), rt.mean_error);
    }
}

#[test]
fn an_unmappable_rig_names_the_missing_joints() {
    let mut names = BVH_STYLE.to_vec();
    names[6] = ("l_wrist", "LeftPaw");
    names[12] = ("l_ankle", "LeftHoof");
    let p = renamed_bvh(&names, "odd.bvh");
    let clip = mocap::load(&p, &LoadOptions::default()).unwrap();
    let e = retarget::retarget(&clip, None).unwrap_err().to_string();
    assert!(e.contains("odd.bvh") && e.contains("l_wrist") && e.contains("l_ankle"), "{e}");
    assert!(!e.contains("r_wrist"), "{e}");
    // A joint map fixes it.
    let map = tmp("odd-map.json");
    let mut m = serde_json::Map::new();
    for (sw, src) in &names {
        if *sw != "pelvis" && *sw != "spine" {
            m.insert(sw.to_string(), serde_json::Value::String(src.to_string()));
        }
    }
    m.insert("head".into(), "Head_end".into());
    std::fs::write(&map, serde_json::to_string(&m).unwrap()).unwrap();
    let rig = retarget::read_joint_map(&map).unwrap();
    let rt = retarget::retarget(&clip, Some(&rig)).unwrap();
    assert!(rt.mean_error < 0.001);
}

#[test]
fn retargeting_recovers_a_known_pose() {
    // Joints made by our own forward kinematics retarget back to the same joints.
    let shape = body::BodyShape::from_stature(1.8);
    let mut p = body::rest_pose(Vec3::new(0.2, 1.0, 0.5));
    let vals = [
        (3, 0.7),
        (6, 0.2),
        (7, -0.1),
        (8, 0.3),
        (9, 0.2),
        (12, -0.8),
        (13, 0.4),
        (14, 0.3),
        (15, 1.1),
        (20, -0.6),
        (22, 0.2),
        (23, 0.9),
        (26, -0.3),
        (27, 0.4),
    ];
    for (k, v) in vals {
        p[k] = v;
    }
    let j = body::forward_kinematics(&shape, &p).joints;
    let q = retarget::Retargeter::default().solve(&j);
    let j2 = body::forward_kinematics(&shape, &q).joints;
    for (a, b) in j.iter().zip(&j2) {
        assert!(a.distance(*b) < 1e-4, "{a} vs {b}");
    }
}

#[test]
fn lafan1_walk_from_the_cache() {
    // Fetched by assets/fetch-lafan1.sh (CC BY-NC-ND: never committed).
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("cache/lafan1/walk.bvh");
    if !p.exists() {
        // Straight to stderr, past the test harness's capture, so the skip shows.
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "skipped: {} is absent (run bash assets/fetch-lafan1.sh)", p.display());
        return;
    }
    let clip = mocap::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(clip.frames.len(), 3945);
    assert!((clip.fps - 30.0).abs() < 0.01);
    assert_eq!(clip.unit_m, 0.01, "LaFAN1 is in centimetres");
    let rt = retarget::retarget(&clip, None).unwrap();
    assert!(rt.rig.starts_with("bvh"), "{}", rt.rig);
    assert!(rt.mean_error < 0.015, "mean retarget error {} m", rt.mean_error);
}
