//! Every reader of an outside file against deterministic mutations of the
//! bundled files (truncations, byte flips, numbers made NaN / inf / huge /
//! negative, keys removed, array entries dropped): no panic, and a failure
//! is one line naming the file. Then the same through the command line:
//! exit 1, one line, no output file. And, one by one, the bad inputs that
//! once panicked, hung or wrote garbage.

mod common;

use common::{assert_clean_failure, asset, mutations, sillywalk, tmpdir};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// Mutations of each kind per file.
const PER_KIND: usize = 12;

/// Runs `read` on every mutation of `good` (written as `name` in `dir`):
/// it may succeed, or fail with one line naming the file; it never panics.
/// Returns how many mutations were rejected.
fn fuzz_reader(dir: &Path, name: &str, good: &str, read: &dyn Fn(&Path) -> Result<(), String>) -> usize {
    let path = dir.join(name);
    let mut rejected = 0;
    let muts = mutations(good, PER_KIND);
    assert!(muts.len() > 4 * PER_KIND, "{name}: only {} mutations", muts.len());
    for (what, bytes) in &muts {
        std::fs::write(&path, bytes).unwrap();
        match catch_unwind(AssertUnwindSafe(|| read(&path))) {
            Err(_) => panic!("{name}, {what}: the reader panicked"),
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                rejected += 1;
                assert!(e.contains(name) && !e.contains('\n'), "{name}, {what}: error '{e}'");
            }
        }
    }
    rejected
}

/// A small rendered sequence, its truth and poses written as files.
fn sequence(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let p = sillywalk::synth::SynthParams { width: 64, height: 48, frames: Some(3), ..Default::default() };
    let truth =
        sillywalk::synth::synthesize(Path::new(&asset("deepmimic/humanoid3d_walk.txt")), dir, &p, &mut |_, _| {})
            .unwrap();
    let poses = sillywalk::formats::PosesFile {
        fps: truth.fps,
        joint_names: sillywalk::body::JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        backend: "cpu".into(),
        particles: 10,
        shape: Some(truth.shape.clone()),
        frames: truth
            .frames
            .iter()
            .map(|f| {
                sillywalk::formats::PoseFrame::of_pose(f.index, &truth.shape, &f.pose(), |j| {
                    f.camera.project(j).map(|q| [q.x, q.y])
                })
            })
            .collect(),
    };
    let poses_path = dir.join("poses.json");
    sillywalk::formats::poses::write(&poses_path, &poses).unwrap();
    let j2d: Vec<[glam::Vec2; 15]> =
        truth.frames.iter().map(|f| std::array::from_fn(|j| glam::Vec2::from(f.joints2d_px[j]))).collect();
    let j2d_path = dir.join("joints2d.json");
    std::fs::write(&j2d_path, sillywalk::formats::joints2d::to_json(&j2d)).unwrap();
    (dir.join("truth.json"), poses_path, j2d_path)
}

fn err_string<T, E: std::fmt::Display>(r: Result<T, E>) -> Result<(), String> {
    r.map(|_| ()).map_err(|e| e.to_string())
}

#[test]
fn the_file_format_readers_never_panic() {
    let d = tmpdir("fuzz-formats");
    let (truth, poses, j2d) = sequence(&d);
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    let m = tmpdir("fuzz-formats-m");
    let n = fuzz_reader(&m, "truth.json", &read(&truth), &|p| err_string(sillywalk::formats::truth::read(p)));
    assert!(n > 3 * PER_KIND, "truth.json: only {n} mutations rejected");
    let n = fuzz_reader(&m, "poses.json", &read(&poses), &|p| err_string(sillywalk::formats::poses::read(p)));
    assert!(n > 3 * PER_KIND, "poses.json: only {n} rejected");
    let n = fuzz_reader(&m, "joints2d.json", &read(&j2d), &|p| err_string(sillywalk::formats::joints2d::read(p)));
    assert!(n > 2 * PER_KIND, "joints2d.json: only {n} rejected");
    // The same with each frame's nose, toes and heels (synth's keypoints.json), read as lift and track read it.
    let t = sillywalk::formats::truth::read(&truth).unwrap();
    let (kp, ff) = sillywalk::synth::noisy_detections(&t, &sillywalk::synth::KeypointNoise::default(), 1);
    let indexed: Vec<_> = t.frames.iter().map(|f| f.index).zip(kp).collect();
    let text = sillywalk::formats::joints2d::to_json_with_confidence(&indexed, &ff);
    use sillywalk::formats::keypoints::{self, PersonChoice};
    let n = fuzz_reader(&m, "keypoints.json", &text, &|p| err_string(keypoints::read(p, None, PersonChoice::Auto)));
    assert!(n > 2 * PER_KIND, "keypoints.json with the nose, toes and heels: only {n} rejected");
}

#[test]
fn the_model_readers_never_panic() {
    let m = tmpdir("fuzz-models");
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    let text = |f: &str| std::fs::read_to_string(models.join(f)).unwrap();
    fuzz_reader(&m, "pose_prior.json", &text("pose_prior.json"), &|p| err_string(sillywalk::prior::PosePrior::read(p)));
    fuzz_reader(&m, "pose_parts.json", &text("pose_parts.json"), &|p| {
        // Parts that read are used: a pose is scored.
        let parts = sillywalk::prior::PoseParts::read(p).map_err(|e| e.to_string())?;
        let shape = sillywalk::body::BodyShape::from_stature(1.75);
        let c = parts.cost(&shape, &sillywalk::body::rest_pose(glam::Vec3::ZERO));
        if c.is_finite() {
            Ok(())
        } else {
            Err(format!("read, then scored the rest pose {c}"))
        }
    });
    fuzz_reader(&m, "likelihood.json", &text("likelihood.json"), &|p| {
        err_string(sillywalk::likelihood::LikelihoodModel::read(p))
    });
    fuzz_reader(&m, "motion_priors.json", &text("motion_priors.json"), &|p| {
        // A model that reads is used: every prior proposes a step.
        let models = sillywalk::prior::MotionModels::read(p).map_err(|e| e.to_string())?;
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        for name in ["smooth", "walking", "textural"] {
            if let Ok(prior) = models.prior(name) {
                let pose = sillywalk::body::rest_pose(glam::Vec3::new(0.0, 0.9, 4.0));
                let mut part = sillywalk::prior::Particle::new(pose, pose);
                prior.init(&mut part, &mut rng);
                prior.propose(&part, 1.0, &mut rng);
            }
        }
        Ok(())
    });
}

use rand::SeedableRng;

#[test]
fn the_motion_readers_never_panic() {
    let m = tmpdir("fuzz-mocap");
    let load = |p: &Path| {
        let clip = sillywalk::mocap::load(p, &Default::default()).map_err(|e| e.to_string())?;
        err_string(sillywalk::mocap::retarget::retarget(&clip, None))
    };
    let walk = std::fs::read_to_string(asset("deepmimic/humanoid3d_walk.txt")).unwrap();
    fuzz_reader(&m, "walk.txt", &walk, &load);
    let bvh = m.join("good.bvh");
    assert!(sillywalk(&["mocap", "convert", &asset("deepmimic/humanoid3d_walk.txt"), "--out", bvh.to_str().unwrap()])
        .status
        .success());
    fuzz_reader(&m, "walk.bvh", &std::fs::read_to_string(&bvh).unwrap(), &load);
    // An ASF with a short AMC beside it; the ASF mutated.
    let amc = std::fs::read_to_string(asset("cmu/01_01.amc")).unwrap();
    let short: String = amc.split_inclusive('\n').take(200).collect();
    std::fs::write(m.join("01_01.amc"), &short).unwrap();
    let asf = std::fs::read_to_string(asset("cmu/01.asf")).unwrap();
    fuzz_reader(&m, "01.asf", &asf, &|_| load(&m.join("01_01.amc")).map_err(|e| e.replace("01_01.amc", "01.asf")));
}

#[test]
fn bad_files_fail_cleanly_through_the_command_line() {
    let d = tmpdir("fuzz-cli");
    let (truth, poses, j2d) = sequence(&d);
    let m = tmpdir("fuzz-cli-m");
    let out = m.join("out.json");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let mut failures = 0;
    for (file, good) in [("truth.json", &truth), ("poses.json", &poses), ("joints2d.json", &j2d)] {
        let text = std::fs::read_to_string(good).unwrap();
        for (what, bytes) in mutations(&text, 4) {
            let bad = m.join(file);
            std::fs::write(&bad, &bytes).unwrap();
            let o = match file {
                "truth.json" => sillywalk(&["eval", "--truth", &s(&bad), "--poses", &s(&poses), "--plot", &s(&out)]),
                "poses.json" => sillywalk(&["eval", "--truth", &s(&truth), "--poses", &s(&bad), "--plot", &s(&out)]),
                _ => sillywalk(&["lift", "--joints2d", &s(&bad), "--out", &s(&out)]),
            };
            assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"), "{file}, {what}: panicked");
            if !o.status.success() {
                failures += 1;
                assert_clean_failure(&o, file, "", Some(&out));
            } else {
                std::fs::remove_file(&out).ok();
            }
        }
    }
    assert!(failures > 20, "only {failures} mutations failed");
}

/// The bad inputs that once panicked, hung or wrote what their readers reject.
#[test]
fn inputs_that_once_broke_it_now_fail_cleanly() {
    let d = tmpdir("fuzz-regress");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let out = d.join("out.bvh");
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    // A walking model keeping 32 harmonics (its basis once overran a buffer of 64).
    let priors = std::fs::read_to_string(sillywalk::assets::motion_priors()).unwrap();
    assert!(priors.contains("\"harmonics\":6"));
    let h32 = d.join("h32.json");
    std::fs::write(&h32, priors.replacen("\"harmonics\":6", "\"harmonics\":32", 1)).unwrap();
    let e = sillywalk::prior::MotionModels::read(&h32).expect_err("32 harmonics read").to_string();
    assert!(e.contains("h32.json") && e.contains("harmonics") && !e.contains('\n'), "{e}");
    let bvh_head = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\n";
    let zero = write("zero.bvh", &format!("{bvh_head}Frames: 1e30\nFrame Time: 0.03\n"));
    assert_clean_failure(&sillywalk(&["mocap", "info", &zero]), "zero.bvh", "", None);
    let many = write(
        "many.bvh",
        &format!(
            "{}Frames: 1000000000\nFrame Time: 0.03\n",
            bvh_head.replace("CHANNELS 0", "CHANNELS 3 Xrotation Yrotation Zrotation")
        ),
    );
    assert_clean_failure(&sillywalk(&["mocap", "info", &many]), "many.bvh", "number", None);
    let mut deep = String::from("HIERARCHY\nROOT j\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n");
    for _ in 0..20_000 {
        deep.push_str("JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n");
    }
    let deep = write("deep.bvh", &deep);
    assert_clean_failure(&sillywalk(&["mocap", "info", &deep]), "deep.bvh", "deep", None);
    // ASF axis orders of four letters and repeated dofs.
    let asf = std::fs::read_to_string(asset("cmu/01.asf")).unwrap();
    let amc: String =
        std::fs::read_to_string(asset("cmu/01_01.amc")).unwrap().split_inclusive('\n').take(100).collect();
    for (name, bad) in
        [("axis", asf.replacen(" XYZ", " XYZX", 3)), ("dof", asf.replacen("dof rx ry rz", "dof rx ry rz rx", 1))]
    {
        let sub = d.join(name);
        std::fs::create_dir_all(&sub).unwrap();
        std::fs::write(sub.join("01.asf"), &bad).unwrap();
        std::fs::write(sub.join("01_01.amc"), &amc).unwrap();
        let o = sillywalk(&["mocap", "convert", &s(&sub.join("01_01.amc")), "--out", &s(&out)]);
        assert_clean_failure(&o, "01.asf", "", Some(&out));
    }
    // A root 3.4e38 away: no NaN written.
    let huge = std::fs::read_to_string(asset("deepmimic/humanoid3d_walk.txt")).unwrap();
    // The first frame's root x: the number after the frame time.
    let at = huge.find("[        0.0333").unwrap();
    let comma = at + huge[at..].find(',').unwrap();
    let next = comma + 1 + huge[comma + 1..].find(',').unwrap();
    let huge = format!("{},3.4e38{}", &huge[..comma], &huge[next..]);
    let huge = write("huge.txt", &huge);
    let o = sillywalk(&["mocap", "convert", &huge, "--out", &s(&out)]);
    assert_clean_failure(&o, "huge.txt", "", Some(&out));
    // Arguments out of range: one line, exit 1.
    for args in [
        vec!["mocap", "cycles", "--sample-fps", "0"],
        vec!["mocap", "cycles", "--sample-fps", "NaN"],
        vec!["mocap", "convert", "--fps", "0", "--out"],
    ] {
        let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        if a.last().map(|s| s == "--out").unwrap_or(false) {
            a.push(s(&out));
        }
        a.insert(2, asset("cmu/01_01.amc"));
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        let o = sillywalk(&a);
        assert_eq!(o.status.code(), Some(1), "{a:?}");
        assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1, "{a:?}");
        assert!(!out.exists());
    }
    // A file name with a newline: the error stays on one line.
    let nl = d.join("two\nlines.json");
    let o = sillywalk(&["lift", "--joints2d", &s(&nl), "--out", &s(&d.join("p.json"))]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1, "{}", String::from_utf8_lossy(&o.stderr));
    // lift --bvh into a missing folder leaves no poses.json.
    let (_, _, j2d) = sequence(&d.join("seq"));
    let poses = d.join("lifted.json");
    let o = sillywalk(&["lift", "--joints2d", &s(&j2d), "--out", &s(&poses), "--bvh", &s(&d.join("missing/x.bvh"))]);
    assert_clean_failure(&o, "x.bvh", "", Some(&poses));
    // lift with a keypoint at 1e38, and a smoothing beyond its range.
    let far = std::fs::read_to_string(&j2d).unwrap();
    let first = far.find("[[").unwrap() + 2;
    let far = write("far.json", &format!("{}1e38{}", &far[..first], &far[first + far[first..].find(',').unwrap()..]));
    assert_clean_failure(&sillywalk(&["lift", "--joints2d", &far, "--out", &s(&poses)]), "far.json", "", Some(&poses));
    let o = sillywalk(&["lift", "--joints2d", &s(&j2d), "--out", &s(&poses), "--smooth", "65"]);
    assert_clean_failure(&o, "--smooth", "", Some(&poses));
}

/// A PNG with its header's width and height replaced (the CRC recomputed).
fn png_with_size(png: &[u8], w: u32, h: u32) -> Vec<u8> {
    let mut out = png.to_vec();
    // Signature (8), IHDR length (4), "IHDR" (4), then width and height.
    out[16..20].copy_from_slice(&w.to_be_bytes());
    out[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&out[12..29]);
    out[29..33].copy_from_slice(&crc.to_be_bytes());
    out
}

/// The CRC-32 of PNG chunks (ISO 3309), bit by bit: small inputs only.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn the_frame_reader_never_panics() {
    let d = tmpdir("fuzz-png");
    let (truth, _, _) = sequence(&d);
    let frames = d.join("frames");
    let good = std::fs::read(frames.join("000000.png")).unwrap();
    let (w0, h0) = image::image_dimensions(frames.join("000000.png")).unwrap();
    // The header rewrite must give back the same image when the size is kept.
    assert_eq!(png_with_size(&good, w0, h0), good, "the CRC is not PNG's");
    let path = d.join("bad.png");
    let mut cases: Vec<(String, Vec<u8>)> = Vec::new();
    for k in 1..24 {
        cases.push((format!("cut at {k}/24"), good[..good.len() * k / 24].to_vec()));
    }
    for k in 0..64 {
        let mut b = good.clone();
        let at = (k * 7919) % b.len();
        b[at] ^= 0x5a;
        cases.push((format!("byte {at} flipped"), b));
    }
    for (w, h) in [(16000, 16000), (u32::MAX, 1), (0, 48), (1 << 20, 1 << 20)] {
        cases.push((format!("declares {w}×{h}"), png_with_size(&good, w, h)));
    }
    let mut rejected = 0;
    for (what, bytes) in &cases {
        std::fs::write(&path, bytes).unwrap();
        match catch_unwind(AssertUnwindSafe(|| sillywalk::cues::load_gray(&path))) {
            Err(_) => panic!("{what}: the frame reader panicked"),
            Ok(Ok(img)) => assert!(img.width > 0 && img.height > 0, "{what}: an empty image read"),
            Ok(Err(e)) => {
                rejected += 1;
                let e = e.to_string();
                assert!(e.contains("bad.png") && !e.contains('\n'), "{what}: error '{e}'");
            }
        }
    }
    assert!(rejected >= 30, "only {rejected} of {} broken frames rejected", cases.len());
    // A 700 KB file that declares 16000 × 16000 is refused by its header,
    // through the command line too, before anything is decoded.
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let big = d.join("big");
    std::fs::create_dir_all(&big).unwrap();
    std::fs::write(big.join("000000.png"), png_with_size(&good, 16000, 16000)).unwrap();
    let out = d.join("out");
    let o = sillywalk(&["track", "--frames", &s(&big), "--truth", &s(&truth), "--out", &s(&out), "--quiet"]);
    assert_clean_failure(&o, "000000.png", "pixels", Some(&out));
}

/// A keypoint folder of three frames read with its middle one, `middle`,
/// mutated: it reads as three frames or fails in one line naming the
/// folder (`name`, its last component), never panics.
fn fuzz_folder(dir: &Path, middle: &str, name: &str, size: Option<(u32, u32)>) {
    let good = std::fs::read_to_string(dir.join(middle)).unwrap();
    let mut rejected = 0;
    for (what, bytes) in mutations(&good, PER_KIND) {
        std::fs::write(dir.join(middle), &bytes).unwrap();
        match catch_unwind(AssertUnwindSafe(|| {
            sillywalk::formats::keypoints::read_sized(
                dir,
                None,
                sillywalk::formats::keypoints::PersonChoice::Auto,
                size,
            )
        })) {
            Err(_) => panic!("{name}, {what}: the reader panicked"),
            Ok(Ok(k)) => assert_eq!(k.frames.len(), 3, "{name}, {what}"),
            Ok(Err(e)) => {
                rejected += 1;
                let e = e.to_string();
                assert!(e.contains(name) && !e.contains('\n'), "{name}, {what}: error '{e}'");
            }
        }
    }
    assert!(rejected > PER_KIND, "{name}: only {rejected} rejected");
    std::fs::write(dir.join(middle), good).unwrap();
}

fn real(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/real/pose2sim").join(p)
}

#[test]
fn the_real_footage_readers_never_panic() {
    use sillywalk::formats::calib::Calibration;
    use sillywalk::formats::keypoints::{self, PersonChoice};
    let m = tmpdir("fuzz-real");
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    let toml = read(&real("calibration/Calib.toml"));
    let n = fuzz_reader(&m, "Calib.toml", &toml, &|p| err_string(Calibration::read(p, Some("cam_01"))));
    assert!(n > 2 * PER_KIND, "Calib.toml: only {n} rejected");
    let json = serde_json::json!({"fx": 800, "fy": 810, "cx": 320, "cy": 240, "width": 640, "height": 480,
        "distortion": [-0.1, 0.01, 0.0, 0.0], "rotation": [0.1, 0.2, 0.3], "translation": [0.0, 1.0, 4.0]});
    let n = fuzz_reader(&m, "cam.json", &json.to_string(), &|p| err_string(Calibration::read(p, None)));
    assert!(n > 2 * PER_KIND, "cam.json: only {n} rejected");
    // The TRC's header and first ten frames.
    let trc: String = read(&real("Balancing_for_IK.trc")).split_inclusive('\n').take(15).collect();
    let n = fuzz_reader(&m, "walk.trc", &trc, &|p| err_string(sillywalk::mocap::trc::read(p)));
    assert!(n > PER_KIND, "walk.trc: only {n} rejected");
    // MediaPipe's file cut to its first five frames.
    let mut mp: serde_json::Value = serde_json::from_str(&read(&real("mediapipe/cam01.json"))).unwrap();
    mp["frames"].as_array_mut().unwrap().truncate(5);
    let n = fuzz_reader(&m, "mp.json", &mp.to_string(), &|p| err_string(keypoints::read(p, None, PersonChoice::Auto)));
    assert!(n > PER_KIND, "mp.json: only {n} rejected");
    // The same file's world landmarks, as depth hints (track/lift --depth-hints).
    let n =
        fuzz_reader(&m, "hints.json", &mp.to_string(), &|p| err_string(sillywalk::detect::file::read_world_joints(p)));
    assert!(n > PER_KIND, "hints.json: only {n} rejected");
    // MMPose's predictions of a video (RTMPose's), made of the first three
    // OpenPose frames' people: their 17 COCO keypoints as instances.
    let mmpose: Vec<serde_json::Value> = (0..3)
        .map(|i| {
            let f: serde_json::Value =
                serde_json::from_str(&read(&real(&format!("pose/cam01/cam01.{i:04}.json")))).unwrap();
            let instances: Vec<serde_json::Value> = f["people"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    let k = p["pose_keypoints_2d"].as_array().unwrap();
                    let points: Vec<[&serde_json::Value; 2]> = (0..17).map(|j| [&k[3 * j], &k[3 * j + 1]]).collect();
                    let scores: Vec<&serde_json::Value> = (0..17).map(|j| &k[3 * j + 2]).collect();
                    serde_json::json!({"keypoints": points, "keypoint_scores": scores})
                })
                .collect();
            serde_json::json!({"frame_id": i, "instances": instances})
        })
        .collect();
    // The same frames as MMPose's predictions of single images, a folder of them.
    let images = m.join("mmpose-images");
    std::fs::create_dir_all(&images).unwrap();
    for (i, f) in mmpose.iter().enumerate() {
        std::fs::write(images.join(format!("frame_{i:06}.json")), f["instances"].to_string()).unwrap();
    }
    let good = serde_json::Value::Array(mmpose.clone()).to_string();
    let n = fuzz_reader(&m, "mmpose.json", &good, &|p| err_string(keypoints::read(p, None, PersonChoice::Auto)));
    assert!(n > PER_KIND, "mmpose.json: only {n} rejected");
    // An OpenPose folder of three frames with the middle one mutated: the
    // error names the file or the folder.
    let op = m.join("openpose");
    std::fs::create_dir_all(&op).unwrap();
    for i in 0..3 {
        std::fs::copy(real(&format!("pose/cam01/cam01.{i:04}.json")), op.join(format!("cam01.{i:04}.json"))).unwrap();
    }
    fuzz_folder(&op, "cam01.0001.json", "openpose", None);
    fuzz_folder(&images, "frame_000001.json", "mmpose-images", None);
    // The same frames' people as Ultralytics' pose labels (fractions of a
    // 1080 × 1920 frame, 17 × (x, y, confidence)), a text file a frame.
    let labels = m.join("yolo-labels");
    std::fs::create_dir_all(&labels).unwrap();
    for (i, f) in mmpose.iter().enumerate() {
        let lines: Vec<String> = f["instances"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let mut v = vec![0.0, 0.5, 0.5, 0.2, 0.6];
                for (xy, c) in p["keypoints"].as_array().unwrap().iter().zip(p["keypoint_scores"].as_array().unwrap()) {
                    v.extend([xy[0].as_f64().unwrap() / 1080.0, xy[1].as_f64().unwrap() / 1920.0, c.as_f64().unwrap()]);
                }
                v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(" ")
            })
            .collect();
        std::fs::write(labels.join(format!("clip_{}.txt", i + 1)), lines.join("\n")).unwrap();
    }
    fuzz_folder(&labels, "clip_2.txt", "yolo-labels", Some((1080, 1920)));
    // The video: cut and flipped bytes decode or fail in one line naming it.
    let video = std::fs::read(real("videos/cam01.mp4")).unwrap();
    let path = m.join("v.mp4");
    let sel = sillywalk::video::FrameSelection { count: Some(2), scale: 0.125, ..Default::default() };
    for k in 1..6 {
        let mut b = video[..video.len() * k / 6].to_vec();
        if k % 2 == 0 {
            let at = b.len() / 3;
            b[at] ^= 0x5a;
        }
        std::fs::write(&path, &b).unwrap();
        let r = sillywalk::video::FrameSource::video(&path, &sel)
            .and_then(|s| s.frames()?.collect::<sillywalk::Result<Vec<_>>>().map(|_| ()));
        if let Err(e) = r {
            let e = e.to_string();
            assert!(e.contains("v.mp4") && !e.contains('\n'), "video cut at {k}/6: error '{e}'");
        }
    }
}
