//! Real footage in: the bundled Pose2Sim cameras (video, OpenPose
//! keypoints with a bystander, calibration, triangulated 3D), and small
//! fixtures of the other keypoint layouts made from them.

mod common;

use common::{assert_clean_failure, field, sillywalk, summary_line, tmpdir};
use glam::{Vec2, Vec3};
use serde_json::{json, Value};
use sillywalk::formats::calib::Calibration;
use sillywalk::formats::keypoints::{self, KeypointFormat, PersonChoice};
use sillywalk::video::{FrameSelection, FrameSource};
use std::path::{Path, PathBuf};

fn real(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/real/pose2sim").join(p)
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

#[test]
fn a_calibrated_camera_projects_a_known_point_where_a_hand_computation_puts_it() {
    let d = tmpdir("calib-hand");
    // y-up world, no rotation, the camera 5 m behind the origin: a world
    // point (0.1, 0.2, 0) is (0.1, 0.2, 5) in the camera, so it lands at
    // u = 1000·0.1/5 + 500 = 520, v = 1000·0.2/5 + 400 = 440 (OpenCV
    // pixels), 520.5, 440.5 in sillywalk's.
    let c = d.join("cam.json");
    std::fs::write(
        &c,
        json!({"fx": 1000, "fy": 1000, "cx": 500, "cy": 400, "width": 1000, "height": 800,
               "rotation": [0, 0, 0], "translation": [0, 0, 5], "world_up": "y"})
        .to_string(),
    )
    .unwrap();
    let cal = Calibration::read(&c, None).unwrap();
    let cam = cal.camera(1000, 800, 1.0);
    let q = cam.project(Vec3::new(0.1, 0.2, 0.0)).unwrap();
    assert!(q.distance(Vec2::new(520.5, 440.5)) < 1e-3, "{q}");
    // At half size every pixel coordinate halves.
    let q2 = cal.camera(500, 400, 0.5).project(Vec3::new(0.1, 0.2, 0.0)).unwrap();
    assert!(q2.distance(Vec2::new(260.25, 220.25)) < 1e-3, "{q2}");
    // Pose2Sim's TOML: the numbers of the file, the camera centre −Rᵀt.
    let cal = Calibration::read(&real("calibration/Calib.toml"), Some("cam_02")).unwrap();
    assert_eq!((cal.width, cal.height), (1088, 1920));
    assert!((cal.fx - 1673.7296).abs() < 1e-3 && (cal.cy - 963.2259).abs() < 1e-3);
    let (r, c) = cal.extrinsics.unwrap();
    // The world origin seen from the camera is t (world → camera), whatever the axes.
    let origin_cam = r * (Vec3::ZERO - c);
    assert!(origin_cam.distance(Vec3::new(-0.111528, 0.776618, 3.067552)) < 1e-4, "{origin_cam}");
}

#[test]
fn lens_distortion_is_undone_on_the_keypoints() {
    let d = tmpdir("calib-dist");
    let c = d.join("cam.json");
    std::fs::write(
        &c,
        json!({"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480,
               "distortion": [-0.25, 0.08, 0.001, -0.0005]})
        .to_string(),
    )
    .unwrap();
    let cal = Calibration::read(&c, None).unwrap();
    let cam = cal.camera(640, 480, 1.0);
    for p in [Vec3::new(0.5, -0.35, 1.5), Vec3::new(-0.6, 0.4, 1.6), Vec3::new(0.0, 0.0, 3.0)] {
        // Where the lens puts the point (OpenCV pixels), undistorted and
        // moved to sillywalk's pixels: where the pinhole camera puts it.
        let seen = cal.distort_project(cam.to_camera(p)).unwrap();
        let pin = cam.project(p).unwrap();
        let back = cal.keypoint_to_frame(seen, 1.0);
        assert!(back.distance(pin) < 0.05, "{p}: undistorted {back}, pinhole {pin}");
        if p.x != 0.0 {
            assert!(seen.distance(pin - Vec2::splat(0.5)) > 2.0, "{p}: the lens moved it too little to test");
        }
    }
}

#[test]
fn the_bundled_video_decodes_at_its_rate_and_size() {
    let v = real("videos/cam01.mp4");
    let info = sillywalk::video::probe(&v).unwrap();
    assert_eq!((info.width, info.height, info.frames), (1080, 1920, 100));
    assert!((info.fps - 60.0).abs() < 1e-3);
    let sel = FrameSelection { start: 4, count: Some(3), every: 2, scale: 0.5 };
    let src = FrameSource::video(&v, &sel).unwrap();
    assert_eq!(src.indices(), &[4, 6, 8]);
    assert_eq!(src.size(), (540, 960));
    assert!((src.fps().unwrap() - 30.0).abs() < 1e-3);
    let frames: Vec<_> = src.frames().unwrap().map(|f| f.unwrap()).collect();
    assert_eq!(frames.len(), 3);
    for f in &frames {
        assert_eq!((f.width, f.height), (540, 960));
        let mean = f.data.iter().sum::<f32>() / f.data.len() as f32;
        let var = f.data.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / f.data.len() as f32;
        assert!(var > 1e-3, "a decoded frame with no content");
    }
    assert_ne!(frames[0].data, frames[2].data, "frames 4 and 8 are the same picture");
    // The whole video: 100 frames, no more.
    let all = FrameSource::video(&v, &FrameSelection { scale: 0.25, ..Default::default() }).unwrap();
    assert_eq!(all.frames().unwrap().count(), 100);
    let past = FrameSelection { start: 90, count: Some(6), every: 2, scale: 1.0 };
    assert!(FrameSource::video(&v, &past).unwrap_err().to_string().contains("run past"));
}

/// The first `n` bundled BODY_25B frames of camera 1, every person.
fn body25b_frames(n: usize) -> Vec<Value> {
    (0..n)
        .map(|i| {
            let p = real(&format!("pose/cam01/cam01.{i:04}.json"));
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
        })
        .collect()
}

/// A BODY_25B frame's people in another layout (`order[k]` = the BODY_25B
/// keypoint at position k, `None` = the mid-hip; the positions in `zero`
/// not seen), each as its (x, y, confidence) triples.
fn layout_people(f: &Value, order: &[Option<usize>], zero: &[usize]) -> Vec<Vec<[f64; 3]>> {
    f["people"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let k: Vec<f64> = p["pose_keypoints_2d"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let at = |j: usize| [k[3 * j], k[3 * j + 1], k[3 * j + 2]];
            order
                .iter()
                .enumerate()
                .map(|(pos, o)| match o {
                    _ if zero.contains(&pos) => [0.0; 3],
                    Some(j) => at(*j),
                    None => {
                        let (a, b) = (at(11), at(12));
                        [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, a[2].min(b[2])]
                    }
                })
                .collect()
        })
        .collect()
}

/// The same frames written as another layout (as [`layout_people`]), an OpenPose folder.
fn write_layout(dir: &Path, frames: &[Value], order: &[Option<usize>], zero: &[usize]) {
    std::fs::create_dir_all(dir).unwrap();
    for (i, f) in frames.iter().enumerate() {
        let people: Vec<Value> = layout_people(f, order, zero)
            .into_iter()
            .map(|k| json!({"person_id": [-1], "pose_keypoints_2d": k.concat()}))
            .collect();
        std::fs::write(
            dir.join(format!("frame_{i:012}_keypoints.json")),
            json!({"version": 1.3, "people": people}).to_string(),
        )
        .unwrap();
    }
}

const BODY25_FROM_25B: [Option<usize>; 25] = [
    Some(0),
    Some(17),
    Some(6),
    Some(8),
    Some(10),
    Some(5),
    Some(7),
    Some(9),
    None,
    Some(12),
    Some(14),
    Some(16),
    Some(11),
    Some(13),
    Some(15),
    Some(2),
    Some(1),
    Some(4),
    Some(3),
    Some(19),
    Some(20),
    Some(21),
    Some(22),
    Some(23),
    Some(24),
];
const COCO18_FROM_25B: [Option<usize>; 18] = [
    Some(0),
    Some(17),
    Some(6),
    Some(8),
    Some(10),
    Some(5),
    Some(7),
    Some(9),
    Some(12),
    Some(14),
    Some(16),
    Some(11),
    Some(13),
    Some(15),
    Some(2),
    Some(1),
    Some(4),
    Some(3),
];

#[test]
fn each_keypoint_layout_is_read_and_body25_is_told_from_body25b() {
    let d = tmpdir("kp-layouts");
    let b = keypoints::read(&real("pose/cam01"), None, PersonChoice::Auto).unwrap();
    assert_eq!(b.format, KeypointFormat::Body25B);
    assert!(b.format_note.as_deref().unwrap().contains("BODY_25B"));
    assert_eq!((b.first_index, b.frames.len(), b.missing_frames), (0, 100, 0));
    assert!(b.max_people >= 2, "the bystander is in the bundled frames");
    let frames = body25b_frames(3);
    write_layout(&d.join("b25"), &frames, &BODY25_FROM_25B, &[]);
    write_layout(&d.join("coco18"), &frames, &COCO18_FROM_25B, &[]);
    let b25 = keypoints::read(&d.join("b25"), None, PersonChoice::Auto).unwrap();
    assert_eq!(b25.format, KeypointFormat::Body25);
    let coco = keypoints::read(&d.join("coco18"), None, PersonChoice::Auto).unwrap();
    assert_eq!(coco.format, KeypointFormat::Coco18);
    // The same person, the same joints (the head aside: only BODY_25B has its top).
    for k in 0..3 {
        for other in [&b25, &coco] {
            for j in (0..15).filter(|&j| j != sillywalk::body::joint::HEAD) {
                let (p, q) = (b.frames[k].joints[j], other.frames[k].joints[j]);
                assert!(p.distance(q) < 1e-2, "{:?} frame {k} joint {j}: {p} vs {q}", other.format);
            }
        }
    }
    // With neither neck seen, 25 keypoints cannot be told apart: an error, unless the format is given.
    write_layout(&d.join("blind"), &frames, &BODY25_FROM_25B, &[1, 8, 17]);
    let e = keypoints::read(&d.join("blind"), None, PersonChoice::Auto).unwrap_err().to_string();
    assert!(e.contains("cannot be told apart") && e.contains("blind"), "{e}");
    let given = keypoints::read(&d.join("blind"), Some(KeypointFormat::Body25), PersonChoice::Auto).unwrap();
    assert_eq!(given.format, KeypointFormat::Body25);
    // The wrong count for the format given.
    let e = keypoints::read(&d.join("coco18"), Some(KeypointFormat::Body25B), PersonChoice::Auto).unwrap_err();
    assert!(e.to_string().contains("18 keypoints"), "{e}");
    // MediaPipe's 33 landmarks: the same man, a few centimetres' worth of pixels from OpenPose's joints.
    let m = keypoints::read(&real("mediapipe/cam01.json"), None, PersonChoice::Auto).unwrap();
    assert_eq!((m.format, m.frames.len()), (KeypointFormat::MediaPipe33, 100));
    let hip = sillywalk::body::joint::L_HIP;
    let dist = m.frames[0].joints[hip].distance(b.frames[0].joints[hip]);
    assert!(dist < 60.0, "MediaPipe's left hip {dist} px from OpenPose's");
    // COCO-17 results and joints2d.json are read as before.
    // COCO-17 results of two frames, frame 7 with a second, smaller person: the larger is followed.
    let person = |x0: f64, size: f64| -> Vec<f64> {
        (0..17).flat_map(|k| [x0 + size * (k % 4) as f64, 100.0 + size * k as f64, 0.9]).collect()
    };
    let coco17 = json!([
        {"image_id": 7, "keypoints": person(100.0, 10.0)},
        {"image_id": 7, "keypoints": person(600.0, 3.0)},
        {"image_id": 8, "keypoints": person(102.0, 10.0)},
    ]);
    std::fs::write(d.join("coco17.json"), coco17.to_string()).unwrap();
    let c17 = keypoints::read(&d.join("coco17.json"), None, PersonChoice::Auto).unwrap();
    assert_eq!((c17.format, c17.first_index, c17.frames.len(), c17.max_people), (KeypointFormat::Coco17, 7, 2, 2));
    assert!(
        c17.at(8).joints[sillywalk::body::joint::L_SHOULDER].x < 200.0,
        "the larger person is not the one followed"
    );
}

/// A frame's people as MMPose's instances (as [`layout_people`]).
fn mmpose_instances(f: &Value, order: &[Option<usize>], zero: &[usize]) -> Vec<Value> {
    layout_people(f, order, zero)
        .into_iter()
        .map(|k| {
            let points: Vec<[f64; 2]> = k.iter().map(|t| [t[0], t[1]]).collect();
            let scores: Vec<f64> = k.iter().map(|t| t[2]).collect();
            json!({"keypoints": points, "keypoint_scores": scores, "bbox": [[0.0, 0.0, 10.0, 10.0]], "bbox_score": 0.9})
        })
        .collect()
}

/// The same frames as MMPose's predictions of a video, numbered from `first`.
fn write_mmpose(path: &Path, frames: &[Value], order: &[Option<usize>], zero: &[usize], first: usize) {
    let out: Vec<Value> = frames
        .iter()
        .enumerate()
        .map(|(i, f)| json!({"frame_id": first + i, "instances": mmpose_instances(f, order, zero)}))
        .collect();
    std::fs::write(path, Value::Array(out).to_string()).unwrap();
}

/// Halpe-26 (RTMPose's, as Pose2Sim writes it) from BODY_25B: COCO's 17,
/// the head's top, the neck, the hips' middle, the big toes, the small
/// toes, the heels.
fn halpe_from_25b() -> Vec<Option<usize>> {
    let mut o: Vec<Option<usize>> = (0..17).map(Some).collect();
    o.extend([Some(18), Some(17), None, Some(19), Some(22), Some(20), Some(23), Some(21), Some(24)]);
    o
}

/// COCO-WholeBody-133 from BODY_25B: COCO's 17, the feet's six, the face and hands not seen.
fn wholebody_from_25b() -> (Vec<Option<usize>>, Vec<usize>) {
    let mut o: Vec<Option<usize>> = (0..17).map(Some).collect();
    o.extend([Some(19), Some(20), Some(21), Some(22), Some(23), Some(24)]);
    o.extend(std::iter::repeat_n(Some(0), 110));
    (o, (23..133).collect())
}

#[test]
fn rtmpose_and_alphapose_layouts_and_mmpose_predictions_read_as_the_same_person() {
    use sillywalk::body::joint as J;
    let d = tmpdir("kp-mmpose");
    let frames = body25b_frames(6);
    let b = keypoints::read(&real("pose/cam01"), None, PersonChoice::Auto).unwrap();
    let near = |a: Vec2, c: Vec2, what: &str| assert!(a.distance(c) < 1e-2, "{what}: {a} vs {c}");
    let same = |k: &keypoints::Keypoints, joints: &[usize], feet: bool, first: usize| {
        assert_eq!((k.first_index, k.frames.len()), (first, 6), "{:?}", k.format);
        assert!(k.max_people >= 2, "{:?}: the bystander is in these frames", k.format);
        for t in 0..6 {
            let (p, q) = (&b.frames[t], &k.frames[t]);
            for &j in joints {
                assert_eq!(p.confidence[j] > 0.0, q.confidence[j] > 0.0, "{:?} frame {t} joint {j}", k.format);
                near(p.joints[j], q.joints[j], &format!("{:?} frame {t} joint {j}", k.format));
            }
            if feet {
                for i in 0..5 {
                    assert_eq!(b.face_feet[t].confidence[i], k.face_feet[t].confidence[i], "{:?} frame {t}", k.format);
                    near(b.face_feet[t].points[i], k.face_feet[t].points[i], &format!("{:?} face_feet {i}", k.format));
                }
            }
        }
    };
    let every: Vec<usize> = (0..15).collect();
    let limbs: Vec<usize> = (0..15).filter(|&j| j != J::THORAX && j != J::HEAD).collect();
    // Halpe-26 in an OpenPose folder (Pose2Sim, Sports2D), told by its count: every joint, neck and head's top its own.
    write_layout(&d.join("halpe"), &frames, &halpe_from_25b(), &[]);
    let h = keypoints::read(&d.join("halpe"), None, PersonChoice::Auto).unwrap();
    assert_eq!(h.format, KeypointFormat::Halpe26);
    assert!(h.format_note.as_deref().unwrap().contains("halpe26"));
    same(&h, &every, true, 0);
    // MMPose's predictions of a video, Halpe-26, numbered from frame 5.
    write_mmpose(&d.join("halpe.json"), &frames, &halpe_from_25b(), &[], 5);
    let m = keypoints::read(&d.join("halpe.json"), None, PersonChoice::Auto).unwrap();
    assert_eq!(m.format, KeypointFormat::Halpe26);
    same(&m, &every, true, 5);
    // MMPose's predictions of single images, a file a frame in a folder.
    let imgs = d.join("halpe-images");
    std::fs::create_dir_all(&imgs).unwrap();
    for (i, f) in frames.iter().enumerate() {
        let people = Value::Array(mmpose_instances(f, &halpe_from_25b(), &[]));
        std::fs::write(imgs.join(format!("frame_{i:06}.json")), people.to_string()).unwrap();
    }
    let mi = keypoints::read(&imgs, None, PersonChoice::Auto).unwrap();
    assert_eq!(mi.format, KeypointFormat::Halpe26);
    same(&mi, &every, true, 0);
    // AlphaPose's Halpe-26 results: COCO-style entries, the frame an image's file name.
    let alpha: Vec<Value> = frames
        .iter()
        .enumerate()
        .flat_map(|(i, f)| {
            layout_people(f, &halpe_from_25b(), &[]).into_iter().map(move |k| {
                json!({"image_id": format!("{i}.jpg"), "category_id": 1, "keypoints": k.concat(), "score": 2.5})
            })
        })
        .collect();
    std::fs::write(d.join("alphapose.json"), Value::Array(alpha).to_string()).unwrap();
    let a = keypoints::read(&d.join("alphapose.json"), None, PersonChoice::Auto).unwrap();
    assert_eq!(a.format, KeypointFormat::Halpe26);
    same(&a, &every, true, 0);
    // COCO-WholeBody-133: COCO's thorax and head (from the shoulders and the ears), its feet.
    let (order, zero) = wholebody_from_25b();
    write_mmpose(&d.join("wholebody.json"), &frames, &order, &zero, 0);
    let w = keypoints::read(&d.join("wholebody.json"), None, PersonChoice::Auto).unwrap();
    assert_eq!(w.format, KeypointFormat::WholeBody133);
    same(&w, &limbs, true, 0);
    // COCO-17 (MMPose's `human`): the limbs, the nose alone of the face and feet.
    let coco: Vec<Option<usize>> = (0..17).map(Some).collect();
    write_mmpose(&d.join("coco.json"), &frames, &coco, &[], 0);
    let c = keypoints::read(&d.join("coco.json"), None, PersonChoice::Auto).unwrap();
    assert_eq!(c.format, KeypointFormat::Coco17);
    same(&c, &limbs, false, 0);
    assert!(c.face_feet.iter().all(|f| f.confidence[1..].iter().all(|&x| x == 0.0)));
    // The bystander is followed in the MMPose file as in the OpenPose folder.
    let at = PersonChoice::At(Vec2::new(60.0, 500.0));
    let (bb, mb) = (
        keypoints::read(&real("pose/cam01"), None, at).unwrap(),
        keypoints::read(&d.join("halpe.json"), None, at).unwrap(),
    );
    for t in 0..6 {
        near(bb.frames[t].joints[J::L_HIP], mb.frames[t].joints[J::L_HIP], "the bystander's left hip");
    }
    // A format given that the file is not; a count that is no layout: one line naming the file.
    let e = keypoints::read(&d.join("halpe.json"), Some(KeypointFormat::Coco17), PersonChoice::Auto)
        .unwrap_err()
        .to_string();
    assert!(e.contains("halpe.json") && e.contains("halpe26") && e.contains("coco17"), "{e}");
    let twenty: Vec<Option<usize>> = (0..20).map(Some).collect();
    write_mmpose(&d.join("twenty.json"), &frames, &twenty, &[], 0);
    let e = keypoints::read(&d.join("twenty.json"), None, PersonChoice::Auto).unwrap_err().to_string();
    assert!(e.contains("twenty.json") && e.contains("20 keypoints") && !e.contains('\n'), "{e}");
    write_layout(&d.join("twenty"), &frames, &twenty, &[]);
    let e = keypoints::read(&d.join("twenty"), None, PersonChoice::Auto).unwrap_err().to_string();
    assert!(e.contains("20 keypoints"), "{e}");
    // Through the command line: lift reads the MMPose file with the calibration.
    let out = d.join("lift.json");
    let o = sillywalk(&[
        "lift",
        "--keypoints",
        &s(&d.join("halpe.json")),
        "--calib",
        &s(&real("calibration/Calib.toml")),
        "--cam",
        "cam_01",
        "--fps",
        "60",
        "--out",
        &s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let poses: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(poses["frames"].as_array().unwrap().len(), 6);
    assert_eq!(poses["frames"][0]["index"], 5, "the frames keep the video's numbering");
}

/// Ultralytics' pose labels of BODY_25B frames (COCO's 17 first): a file a
/// frame `cam01_<N>.txt`, N from 1 as Ultralytics numbers a video's frames,
/// a line a person (class 0, the box, 17 × (x, y, confidence), the box's
/// confidence), every coordinate a fraction of a `w × h` frame, six
/// digits as `%g` writes them; no file for the frames in `skip` (nobody).
fn write_yolo(dir: &Path, frames: &[Value], (w, h): (f64, f64), skip: &[usize]) {
    std::fs::create_dir_all(dir).unwrap();
    for (i, f) in frames.iter().enumerate().filter(|(i, _)| !skip.contains(i)) {
        let lines: Vec<String> = layout_people(f, &(0..17).map(Some).collect::<Vec<_>>(), &[])
            .iter()
            .map(|k| {
                let seen: Vec<&[f64; 3]> = k.iter().filter(|p| p[2] > 0.0).collect();
                let (x0, x1) = seen.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
                let (y0, y1) = seen.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
                let mut v = vec![0.0, (x0 + x1) / 2.0 / w, (y0 + y1) / 2.0 / h, (x1 - x0) / w, (y1 - y0) / h];
                v.extend(k.iter().flat_map(|p| [p[0] / w, p[1] / h, p[2]]));
                v.push(0.87);
                v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(" ")
            })
            .collect();
        std::fs::write(dir.join(format!("cam01_{}.txt", i + 1)), lines.join("\n") + "\n").unwrap();
    }
}

#[test]
fn ultralytics_pose_labels_read_as_the_same_person_in_the_videos_pixels() {
    use sillywalk::body::joint as J;
    let d = tmpdir("kp-yolo");
    let frames = body25b_frames(6);
    let b = keypoints::read(&real("pose/cam01"), None, PersonChoice::Auto).unwrap();
    let limbs: Vec<usize> = (0..15).filter(|&j| j != J::THORAX && j != J::HEAD).collect();
    // The video's frames are 1080 × 1920; frame 3 has no file (Ultralytics writes none for nobody).
    let labels = d.join("labels");
    write_yolo(&labels, &frames, (1080.0, 1920.0), &[3]);
    let y = keypoints::read_sized(&labels, None, PersonChoice::Auto, Some((1080, 1920))).unwrap();
    assert_eq!((y.format, y.first_index, y.frames.len()), (KeypointFormat::Coco17, 0, 6));
    assert!(y.max_people >= 2 && y.format_note.as_deref().unwrap().contains("Ultralytics"));
    for t in [0, 1, 2, 4, 5] {
        for &j in &limbs {
            let (p, q) = (&b.frames[t], &y.frames[t]);
            assert_eq!(p.confidence[j] > 0.0, q.confidence[j] > 0.0, "frame {t} joint {j}");
            // Six digits of a fraction of 1920 px: within 0.01 px.
            assert!(
                p.joints[j].distance(q.joints[j]) < 1e-2,
                "frame {t} joint {j}: {} vs {}",
                p.joints[j],
                q.joints[j]
            );
        }
    }
    assert!(y.frames[3].confidence.iter().all(|&c| c == 0.0), "frame 3 has nobody");
    // Without the frame's size they cannot be put in pixels: one line saying so.
    let e = keypoints::read(&labels, None, PersonChoice::Auto).unwrap_err().to_string();
    assert!(e.contains("labels") && e.contains("fractions of the frame") && !e.contains('\n'), "{e}");
    // A line of another length: one line naming the file and the line.
    let bad = d.join("bad");
    write_yolo(&bad, &frames[..2], (1080.0, 1920.0), &[]);
    std::fs::write(bad.join("cam01_2.txt"), "0 0.5 0.5 0.1 0.2 0.4 0.3\n").unwrap();
    let e = keypoints::read_sized(&bad, None, PersonChoice::Auto, Some((1080, 1920))).unwrap_err().to_string();
    assert!(e.contains("cam01_2.txt") && e.contains("line 1: 7 numbers"), "{e}");
    // Through the command line: `track` puts them in the video's pixels (and
    // checks they lie in its frames), `lift` in the calibration's image.
    let (calib, video) = (s(&real("calibration/Calib.toml")), s(&real("videos/cam01.mp4")));
    let out = d.join("lift.json");
    let o = sillywalk(&["lift", "--keypoints", &s(&labels), "--calib", &calib, "--cam", "cam_01", "--out", &s(&out)]);
    let l = summary_line(&o, "lift");
    assert!(l.contains(" frames=6 "), "{l}");
    let track_out = d.join("track");
    let o = sillywalk(&[
        "track",
        "--video",
        &video,
        "--keypoints",
        &s(&labels),
        "--count",
        "6",
        "--scale",
        "0.5",
        "--backend",
        "cpu",
        "--particles",
        "100",
        "--no-depth-hints",
        "--out",
        &s(&track_out),
    ]);
    let l = summary_line(&o, "track");
    assert!(l.contains(" frames=6 "), "{l}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("Ultralytics' pose labels (coco17) of 1080×1920 frames"), "{err}");
}

#[test]
fn the_subject_is_followed_past_the_bystander() {
    // The bystander stands at the left edge (x ≈ 10–120 px); the subject near the middle.
    let subject = keypoints::read(&real("pose/cam01"), None, PersonChoice::Auto).unwrap();
    let bystander = keypoints::read(&real("pose/cam01"), None, PersonChoice::At(Vec2::new(60.0, 500.0))).unwrap();
    let mean_x = |k: &keypoints::Keypoints| {
        let xs: Vec<f32> = k
            .frames
            .iter()
            .flat_map(|f| (0..15).filter(|&j| f.confidence[j] > 0.0).map(|j| f.joints[j].x).collect::<Vec<_>>())
            .collect();
        xs.iter().sum::<f32>() / xs.len() as f32
    };
    assert!(mean_x(&subject) > 300.0, "the subject's mean x {}", mean_x(&subject));
    assert!(mean_x(&bystander) < 200.0, "the bystander's mean x {}", mean_x(&bystander));
    // Every frame of the subject stays on the subject: no jump to the bystander.
    for (k, f) in subject.frames.iter().enumerate() {
        if f.confidence[0] > 0.0 {
            assert!(f.joints[0].x > 250.0, "frame {k}: the pelvis at x {}", f.joints[0].x);
        }
    }
}

/// A standing figure 95 px tall in BODY_25's 25 keypoints, its mid-hip at (x, y).
fn body25_figure(x: f64, y: f64) -> Vec<f64> {
    const AT: [(f64, f64); 25] = [
        (0.0, -45.0),
        (0.0, -35.0),
        (-10.0, -35.0),
        (-12.0, -20.0),
        (-13.0, -5.0),
        (10.0, -35.0),
        (12.0, -20.0),
        (13.0, -5.0),
        (0.0, 0.0),
        (-6.0, 0.0),
        (-6.0, 22.0),
        (-6.0, 45.0),
        (6.0, 0.0),
        (6.0, 22.0),
        (6.0, 45.0),
        (-2.0, -47.0),
        (2.0, -47.0),
        (-4.0, -46.0),
        (4.0, -46.0),
        (8.0, 48.0),
        (9.0, 48.0),
        (6.0, 47.0),
        (-8.0, 48.0),
        (-9.0, 48.0),
        (-6.0, 47.0),
    ];
    AT.iter().flat_map(|(dx, dy)| [x + dx, y + dy, 0.9]).collect()
}

#[test]
fn the_subject_is_followed_past_frames_the_detector_missed() {
    // An OpenPose folder: the subject walks 30 px a frame (his box's
    // half-diagonal is about 49 px), unseen in frames 8–11 (an occlusion),
    // while a bystander stands 800 px to the right. After the four frames
    // he is 150 px from where he was last seen: still the subject.
    let d = tmpdir("follow-gap");
    let x = |t: usize| 100.0 + 30.0 * t as f64;
    for t in 0..20 {
        let mut people = vec![json!({"person_id": [-1], "pose_keypoints_2d": body25_figure(900.0, 300.0)})];
        if !(8..12).contains(&t) {
            people.push(json!({"person_id": [-1], "pose_keypoints_2d": body25_figure(x(t), 300.0)}));
        }
        let f = json!({"version": 1.3, "people": people});
        std::fs::write(d.join(format!("walk_{t:012}_keypoints.json")), f.to_string()).unwrap();
    }
    let kp = keypoints::read(&d, Some(KeypointFormat::Body25), PersonChoice::At(Vec2::new(100.0, 300.0))).unwrap();
    assert_eq!((kp.frames.len(), kp.missing_frames), (20, 4));
    for (t, f) in kp.frames.iter().enumerate() {
        if (8..12).contains(&t) {
            assert!(f.confidence.iter().all(|&c| c == 0.0), "frame {t}: nobody to follow");
        } else {
            let px = f.joints[0].x as f64;
            assert!(f.confidence[0] > 0.0 && (px - x(t)).abs() < 1.0, "frame {t}: the pelvis at x {px}, not {}", x(t));
        }
    }
}

#[test]
fn the_imported_truth_lands_on_the_openpose_keypoints() {
    let trc = sillywalk::mocap::trc::read(&real("Balancing_for_IK.trc")).unwrap();
    assert_eq!((trc.frames.len(), trc.markers.len()), (100, 21));
    for (cam, limit) in [("cam_01", 20.0), ("cam_02", 12.0)] {
        let cal = Calibration::read(&real("calibration/Calib.toml"), Some(cam)).unwrap();
        let imp = sillywalk::mocap::import::pose2sim_truth(&trc, &cal, 1080, 1920, 1.0).unwrap();
        assert_eq!(imp.truth.frames[0].index, 0);
        assert_eq!(imp.truth.frames[99].index, 99);
        assert!((imp.truth.fps - 60.0).abs() < 1e-3);
        let n = cam.trim_start_matches("cam_");
        let mut kp = keypoints::read(&real(&format!("pose/cam{n}")), None, PersonChoice::Auto).unwrap();
        kp.to_frame_pixels(Some(&cal), 1.0);
        let r = sillywalk::eval::reprojection(&imp.truth, &kp, 0.5);
        assert!(r.points > 1000, "{cam}: only {} keypoints compared", r.points);
        assert!(r.median_px < limit, "{cam}: median {} px (limit {limit})", r.median_px);
        // The body fitted to the markers is a man's: 1.5–2.0 m.
        let st = imp.truth.shape.stature();
        assert!((1.5..2.0).contains(&st), "stature {st}");
    }
}

#[test]
fn a_real_video_is_tracked_at_its_own_rate_and_scored_on_its_own_frames() {
    let d = tmpdir("real-track");
    let (out, truth) = (d.join("track"), d.join("truth.json"));
    let calib = s(&real("calibration/Calib.toml"));
    let o = sillywalk(&[
        "import",
        "pose2sim",
        "--calib",
        &calib,
        "--cam",
        "cam_01",
        "--trc",
        &s(&real("Balancing_for_IK.trc")),
        "--video",
        &s(&real("videos/cam01.mp4")),
        "--scale",
        "0.25",
        "--out",
        &s(&truth),
    ]);
    let l = summary_line(&o, "import");
    assert_eq!(field(&l, "frames"), 100.0);
    let o = sillywalk(&[
        "track",
        "--video",
        &s(&real("videos/cam01.mp4")),
        "--calib",
        &calib,
        "--cam",
        "cam_01",
        "--keypoints",
        &s(&real("pose/cam01")),
        "--every",
        "10",
        "--scale",
        "0.25",
        "--particles",
        "60",
        "--backend",
        "cpu",
        "--out",
        &s(&out),
    ]);
    let l = summary_line(&o, "track");
    assert_eq!(field(&l, "frames"), 10.0);
    // From keypoints the default leaves every frame with keypoints enough to them.
    assert!(l.contains(" cues=auto "), "{l}");
    // Each limb's depth signs weighed by the built-in detector's 3D on the
    // video (it finds the man in every frame taken), its landmarks kept.
    assert_eq!(field(&l, "depth_hint_frames"), 10.0, "{l}");
    // The detector (on the full-size video) saw the limbs where OpenPose
    // did (the track's quarter-size pixels): nearly all its hints count.
    assert!(field(&l, "depth_hints_agreeing") > 0.9, "{l}");
    assert!(out.join("depth-hints.json").is_file());
    assert_eq!(field(&l, "image_frames"), 0.0, "{l}");
    // The calibration places the camera in the world: the feet are stood on
    // a ground, reported (at a quarter of the size and ten frames the first
    // fit's feet float: measured 0.26 m, the triangulation's standing
    // ankles 0.14; the full-size lifting test holds it closer).
    assert!((-0.5..0.5).contains(&field(&l, "ground_m")), "{l}");
    assert!((field(&l, "fps") - 6.0).abs() < 1e-6, "{l}");
    let poses: Value = serde_json::from_str(&std::fs::read_to_string(out.join("poses.json")).unwrap()).unwrap();
    assert!((poses["fps"].as_f64().unwrap() - 6.0).abs() < 1e-6);
    let idx: Vec<u64> = poses["frames"].as_array().unwrap().iter().map(|f| f["index"].as_u64().unwrap()).collect();
    assert_eq!(idx, (0..10).map(|k| 10 * k).collect::<Vec<_>>());
    let bvh = std::fs::read_to_string(out.join("track.bvh")).unwrap();
    let ft: f64 = bvh.lines().find_map(|l| l.strip_prefix("Frame Time:")).unwrap().trim().parse().unwrap();
    assert!((ft - 1.0 / 6.0).abs() < 1e-6, "the BVH's frame time {ft} is not 1/6 s");
    assert!(out.join("overlay/000090.png").exists(), "overlays are named by video frame");
    // The probe reads the video too, its frames matched to the truth's by index.
    let o = sillywalk(&[
        "probe",
        "--video",
        &s(&real("videos/cam01.mp4")),
        "--every",
        "10",
        "--count",
        "3",
        "--scale",
        "0.25",
        "--truth",
        &s(&truth),
        "--probe-frames",
        "2",
    ]);
    let l = summary_line(&o, "probe");
    assert!(field(&l, "pairs") > 0.0 && (0.0..=1.0).contains(&field(&l, "true_wins")), "{l}");
    // The one-joint pairs, joint by joint: every group of the pose listed,
    // their wins and pairs adding up to the summary's fraction.
    let text = String::from_utf8_lossy(&o.stdout);
    let per: Vec<(f64, f64)> = text
        .lines()
        .filter_map(|t| t.strip_prefix("one joint moved, "))
        .map(|t| {
            let (wins, rest) = t.split_once(": the truth wins ").unwrap().1.split_once(" of ").unwrap();
            let (pairs, unseen) = rest.split_once(" (").unwrap();
            let unseen: f64 = unseen.strip_suffix(" move no joint a pixel)").unwrap().parse().unwrap();
            assert!(unseen <= pairs.parse::<f64>().unwrap(), "{t}");
            (wins.parse().unwrap(), pairs.parse().unwrap())
        })
        .collect();
    assert_eq!(per.len(), 11, "{text}");
    let (wins, pairs) = per.iter().fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    assert!(pairs > 0.0 && per.iter().all(|p| p.0 <= p.1), "{text}");
    assert!((wins / pairs - field(&l, "true_wins_per_joint")).abs() < 6e-4, "{text}\n{l}");
    // The same frames with their OpenPose keypoints (undistorted through
    // the calibration, as `track` reads them), the keypoint term alone: a
    // pose with every joint moved misses the keypoints the truth projects
    // onto, in nearly every pair; without keypoints, `--cues keypoints` is refused.
    let (video, kp, calib) = (s(&real("videos/cam01.mp4")), s(&real("pose/cam01")), s(&real("calibration/Calib.toml")));
    let probe_kp = |cues: &str, with_kp: bool| {
        let t = s(&truth);
        let mut args = vec!["probe", "--video", &video, "--every", "10", "--count", "3", "--scale", "0.25"];
        args.extend(["--truth", &t, "--probe-frames", "2", "--cues", cues]);
        if with_kp {
            args.extend(["--keypoints", &kp, "--calib", &calib, "--cam", "cam_01"]);
        }
        sillywalk(&args)
    };
    let lk = summary_line(&probe_kp("keypoints", true), "probe");
    assert!(lk.contains(" cues=keypoints keypoints=scored "), "{lk}");
    assert!(field(&lk, "true_wins_all_at_once") >= 0.9, "{lk}");
    assert_eq!(field(&lk, "pairs"), field(&l, "pairs"), "{lk}\n{l}");
    let la = summary_line(&probe_kp("all", true), "probe");
    assert!(la.contains(" cues=all keypoints=scored "), "{la}");
    assert!(l.contains(" keypoints=none "), "{l}");
    let o = probe_kp("keypoints", false);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--cues keypoints: give the keypoints"), "{err}");
    let plot = d.join("error.svg");
    let o = sillywalk(&["eval", "--truth", &s(&truth), "--poses", &s(&out.join("poses.json")), "--plot", &s(&plot)]);
    let l = summary_line(&o, "eval");
    let svg = std::fs::read_to_string(&plot).unwrap();
    for text in ["\nvideo frame\n", "\nerror (mm)\n", "\nroot-aligned MPJPE\n", "\nPA-MPJPE\n", "\n90\n"] {
        assert!(svg.contains(text), "the plot has no '{text}'");
    }
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("| joint | root-aligned mm | PA mm | depth against its parent: wrong side |"), "{table}");
    assert!(table.contains("| r_ankle |") && table.contains("| pelvis | 0.0 |"), "{table}");
    assert!((0.0..=1.0).contains(&field(&l, "limb_depth_sign_wrong")), "{l}");
    assert_eq!(field(&l, "frames"), 10.0);
    assert!(field(&l, "pa_mpjpe_mm") > 0.0 && field(&l, "pa_mpjpe_mm") < 1000.0, "{l}");
}

#[test]
fn bad_real_inputs_fail_in_one_line() {
    let d = tmpdir("real-bad");
    let calib = real("calibration/Calib.toml");
    let out = d.join("out.json");
    let import = |calib: &Path, cam: &str, trc: &Path| {
        sillywalk(&["import", "pose2sim", "--calib", &s(calib), "--cam", cam, "--trc", &s(trc), "--out", &s(&out)])
    };
    let trc = real("Balancing_for_IK.trc");
    // A truncated TOML.
    let text = std::fs::read_to_string(&calib).unwrap();
    let cut = d.join("cut.toml");
    std::fs::write(&cut, &text[..text.len() / 3]).unwrap();
    assert_clean_failure(&import(&cut, "cam_01", &trc), "cut.toml", "", Some(&out));
    // A camera the file does not have.
    assert_clean_failure(&import(&calib, "cam_07", &trc), "Calib.toml", "no camera 'cam_07'", Some(&out));
    // A truncated TRC.
    let t = std::fs::read_to_string(&trc).unwrap();
    let short = d.join("short.trc");
    std::fs::write(&short, &t[..300]).unwrap();
    assert_clean_failure(&import(&calib, "cam_01", &short), "short.trc", "", Some(&out));
    // A keypoints folder with a missing frame.
    let gap = d.join("gap");
    std::fs::create_dir_all(&gap).unwrap();
    for i in [0, 1, 3] {
        let f = format!("cam01.{i:04}.json");
        std::fs::copy(real(&format!("pose/cam01/{f}")), gap.join(f)).unwrap();
    }
    let track_out = d.join("track");
    // Camera 1's video tracked from `keypoints`, with more arguments.
    let track = |keypoints: &Path, more: &[&str]| {
        let (video, calib, keypoints, out) = (s(&real("videos/cam01.mp4")), s(&calib), s(keypoints), s(&track_out));
        let mut args =
            vec!["track", "--video", &video, "--calib", &calib, "--cam", "cam_01", "--keypoints", &keypoints];
        args.extend_from_slice(more);
        args.extend(["--out", &out]);
        sillywalk(&args)
    };
    assert_clean_failure(&track(&gap, &[]), "gap", "frame 2 is missing", Some(&track_out));
    // Depth hints from a file without world landmarks (an OpenPose frame).
    let no_world = s(&real("pose/cam01/cam01.0000.json"));
    let o = track(&real("pose/cam01"), &["--depth-hints", &no_world]);
    assert_clean_failure(&o, "cam01.0000.json", "no frame has world landmarks", Some(&track_out));
    // A video that is not a video.
    let fake = d.join("fake.mp4");
    std::fs::write(&fake, b"this is not a video").unwrap();
    let o =
        sillywalk(&["track", "--video", &s(&fake), "--keypoints", &s(&real("pose/cam01")), "--out", &s(&track_out)]);
    assert_clean_failure(&o, "fake.mp4", "not a video", Some(&track_out));
    // A file with sound and no pictures (made by ffmpeg, which the video reader needs anyway).
    let audio = d.join("sound.mp4");
    let made = std::process::Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-f", "lavfi", "-i", "anullsrc=r=8000:cl=mono", "-t", "0.2", "-c:a", "aac"])
        .arg(&audio)
        .status()
        .expect("ffmpeg runs");
    assert!(made.success());
    let o =
        sillywalk(&["track", "--video", &s(&audio), "--keypoints", &s(&real("pose/cam01")), "--out", &s(&track_out)]);
    assert_clean_failure(&o, "sound.mp4", "no video stream", Some(&track_out));
    // A frame size far from the calibration's.
    let cam = d.join("small.json");
    std::fs::write(&cam, json!({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480}).to_string())
        .unwrap();
    let o = sillywalk(&[
        "track",
        "--video",
        &s(&real("videos/cam01.mp4")),
        "--calib",
        &s(&cam),
        "--keypoints",
        &s(&real("pose/cam01")),
        "--out",
        &s(&track_out),
    ]);
    assert_clean_failure(&o, "cam01.mp4", "calibrated at 640×480", Some(&track_out));
    // Keypoints found on a video of three times the size (real frames,
    // every pixel tripled): refused by `track` and `lift`, not fitted; at
    // 2.3 times, more than a quarter of them outside (45%), said; the same
    // frames as found are read without a word. (At twice the size this
    // subject, in the frame's upper left, still fits it: not told.)
    let (thrice, twice, asis) = (d.join("thrice"), d.join("twice"), d.join("asis"));
    for (dir, k) in [(&thrice, 3.0), (&twice, 2.3), (&asis, 1.0)] {
        std::fs::create_dir_all(dir).unwrap();
        for (i, mut f) in body25b_frames(4).into_iter().enumerate() {
            for p in f["people"].as_array_mut().unwrap() {
                for (n, v) in p["pose_keypoints_2d"].as_array_mut().unwrap().iter_mut().enumerate() {
                    if n % 3 != 2 {
                        *v = json!(v.as_f64().unwrap() * k);
                    }
                }
            }
            std::fs::write(dir.join(format!("cam01.{i:04}.json")), f.to_string()).unwrap();
        }
    }
    let outside = "of the subject's keypoints lie outside the video's frames (1080×1920)";
    assert_clean_failure(&track(&thrice, &["--count", "4"]), "thrice", outside, Some(&track_out));
    let lift = |k: &Path| {
        let (c, k, o) = (s(&calib), s(k), s(&out));
        sillywalk(&["lift", "--keypoints", &k, "--calib", &c, "--cam", "cam_01", "--out", &o])
    };
    let o = lift(&thrice);
    assert_clean_failure(&o, "thrice", "lie outside the calibration's image (1088×1920)", Some(&out));
    let said = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).contains("keypoints lie outside");
    let o = lift(&twice);
    summary_line(&o, "lift");
    assert!(said(&o), "{}", String::from_utf8_lossy(&o.stderr));
    let o = lift(&asis);
    summary_line(&o, "lift");
    assert!(!said(&o), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn lifting_the_real_keypoints_in_their_camera_beats_the_flat_skeleton() {
    // The OpenPose keypoints of cameras 1 and 2, every frame, fitted in the
    // calibrated camera with the subject's own body (measured from the
    // keypoints and the ground), the feet on the ground the calibration
    // shows: nearer the 4-camera triangulation than the keypoints laid
    // flat, on both cameras; the nose and toes the fit uses are read.
    let trc = sillywalk::mocap::trc::read(&real("Balancing_for_IK.trc")).unwrap();
    for cam in ["cam_01", "cam_02"] {
        let cal = Calibration::read(&real("calibration/Calib.toml"), Some(cam)).unwrap();
        let truth = sillywalk::mocap::import::pose2sim_truth(&trc, &cal, 1080, 1920, 1.0).unwrap().truth;
        let n = cam.trim_start_matches("cam_");
        let mut kp = keypoints::read(&real(&format!("pose/cam{n}")), None, PersonChoice::Auto).unwrap();
        kp.to_frame_pixels(Some(&cal), 1.0);
        let seen = |q: usize| kp.face_feet.iter().filter(|f| f.confidence[q] > 0.0).count();
        assert!(seen(0) > 90 && seen(1) > 90 && seen(3) > 90, "{cam}: nose and toes seen in too few frames");
        let indices: Vec<usize> = (0..100).collect();
        let flat = sillywalk::lab::baselines::flat_skeleton(&truth, &kp, &indices).unwrap().pa_mpjpe_mm;
        let cam_ = cal.camera(1080, 1920, 1.0);
        let generic = sillywalk::body::BodyShape::from_stature(1.75);
        let shape = sillywalk::lift::own_body(&kp.frames, &[cam_], &generic).unwrap();
        assert!((1.6..1.9).contains(&shape.stature()), "{cam}: own stature {}", shape.stature());
        // The calibration places the camera in the world: the feet stand on its ground.
        assert!(sillywalk::lift::ground_in_view(&kp.frames, &[cam_], shape.stature()), "{cam}: no ground in view");
        // A camera of unknown place (as `track` assumes without a calibration: at the origin).
        let unplaced = sillywalk::camera::PinholeCamera {
            cx: cam_.cx,
            cy: cam_.cy,
            ..sillywalk::camera::PinholeCamera::look_at(
                glam::Vec3::ZERO,
                glam::Vec3::Z,
                cam_.fx,
                cam_.width,
                cam_.height,
            )
        };
        assert!(
            !sillywalk::lift::ground_in_view(&kp.frames, &[unplaced], shape.stature()),
            "{cam}: a ground at the origin"
        );
        // The fit as `lift` runs it: its hypotheses weighed by the bundled body parts.
        let parts = sillywalk::prior::PoseParts::read(&sillywalk::assets::pose_parts()).unwrap();
        let o = sillywalk::lift::FitOptions { pose_parts: Some(std::sync::Arc::new(parts)), ..Default::default() };
        let fit = sillywalk::lift::fit_sequence(
            &kp.frames,
            &kp.face_feet,
            &shape,
            &[cam_],
            &sillywalk::lift::FitOptions { ground: sillywalk::lift::Ground::Estimated, ..o.clone() },
        );
        let g = fit.ground.expect("a ground estimated");
        assert!((0.0..0.25).contains(&g), "{cam}: the standing ankles {g} m above the calibration's floor");
        let pa = fit
            .joints
            .iter()
            .zip(&truth.frames)
            .map(|(j, t)| sillywalk::math::procrustes_mpjpe(j, &t.joints3d_m()))
            .sum::<f32>()
            * 1000.0
            / 100.0;
        assert!(pa < 0.85 * flat, "{cam}: fitted {pa:.1} mm PA against the flat skeleton's {flat:.1}");
        // That camera placed from the keypoints (the calibration's
        // intrinsics alone): near the calibration's height and tilt (this
        // man leans and stands on one leg, which tilts the estimate: here
        // by a few degrees), and the fit there on its ground with the own
        // body measured there beats the flat skeleton as well.
        let placed = sillywalk::lift::place_camera(&kp.frames, &kp.face_feet, &generic, &unplaced, &o).expect("placed");
        let tilt = (-cam_.rotation[2][1]).asin().to_degrees();
        let report = format!(
            "{cam}: placed {:.2} m up, {:.1}° down; the calibration {:.2} m, {tilt:.1}°",
            placed.height_m, placed.tilt_deg, cam_.center[1]
        );
        assert!((placed.height_m - cam_.center[1]).abs() < 0.4 && (placed.tilt_deg - tilt).abs() < 6.0, "{report}");
        let shape = sillywalk::lift::own_body(&kp.frames, &[placed.camera], &generic).expect("the own body");
        let fit = sillywalk::lift::fit_sequence(
            &kp.frames,
            &kp.face_feet,
            &shape,
            &[placed.camera],
            &sillywalk::lift::FitOptions { ground: sillywalk::lift::Ground::Estimated, ..o },
        );
        let pa = fit
            .joints
            .iter()
            .zip(&truth.frames)
            .map(|(j, t)| sillywalk::math::procrustes_mpjpe(j, &t.joints3d_m()))
            .sum::<f32>()
            * 1000.0
            / 100.0;
        eprintln!("{report}; fitted {pa:.1} mm PA, the flat skeleton {flat:.1}");
        assert!(pa < 0.85 * flat, "{report}; fitted {pa:.1} mm PA against the flat skeleton's {flat:.1}");
    }
}

#[test]
fn the_likelihood_is_learned_from_real_frames_and_their_imported_truth() {
    let d = tmpdir("real-learn");
    let calib = real("calibration/Calib.toml");
    let video = real("videos/cam02.mp4");
    let truth = d.join("truth.json");
    let o = sillywalk(&[
        "import",
        "pose2sim",
        "--calib",
        &s(&calib),
        "--cam",
        "cam_02",
        "--trc",
        &s(&real("Balancing_for_IK.trc")),
        "--video",
        &s(&video),
        "--scale",
        "0.25",
        "--out",
        &s(&truth),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let model = d.join("lik.json");
    // The frames taken: 12 of camera 2 from frame 10, every 4th.
    let video_arg = s(&video);
    let take = ["--video", video_arg.as_str(), "--start", "10", "--count", "12", "--every", "4"];
    let learn = |truth: &Path, scale: &str, out: &Path| {
        let (t, o) = (s(truth), s(out));
        let rest = ["--truth", t.as_str(), "--scale", scale, "--frames-per-seq", "11", "--out", o.as_str()];
        sillywalk(&[&["learn", "likelihood"][..], &take, &rest].concat())
    };
    let o = learn(&truth, "0.25", &model);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = summary_line(&o, "learn");
    assert_eq!(field(&line, "real_sequences"), 1.0, "{line}");
    let m = sillywalk::likelihood::LikelihoodModel::read(&model).unwrap();
    assert_eq!(m.notes["trained_on"][0].as_str().unwrap(), s(&video));
    // The limbs' edges are told from the rest: the tables of the edge scales
    // the model uses separate on- and off-limb responses.
    let b: Vec<f64> =
        m.notes["bhattacharyya"]["edge"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    for &k in &m.edge_scales {
        assert!(b[k as usize] > 0.01, "edge scale {k}: Bhattacharyya {} (on and off alike)", b[k as usize]);
    }
    // And the model prefers the truth on those frames more often than not.
    let (t, m) = (s(&truth), s(&model));
    let rest = ["--scale", "0.25", "--truth", t.as_str(), "--model", m.as_str(), "--probe-frames", "3"];
    let o = sillywalk(&[&["probe"][..], &take, &rest].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wins = field(&summary_line(&o, "probe"), "true_wins");
    assert!(wins > 0.6, "the truth wins {wins} of the probe's pairs");

    // Bad input: a truth of another frame size, one with a frame missing,
    // a video without its truth.
    let bad = d.join("bad.json");
    assert_clean_failure(&learn(&truth, "0.5", &bad), "truth.json", "import it at the same scale", Some(&bad));
    let mut t: Value = serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    t["frames"].as_array_mut().unwrap().retain(|f| f["index"] != 30);
    let holed = d.join("holed.json");
    std::fs::write(&holed, t.to_string()).unwrap();
    assert_clean_failure(&learn(&holed, "0.25", &bad), "holed.json", "no frame 30", Some(&bad));
    // More frames than training can hold (100 at twice the size: 3.2 GB), refused before decoding.
    let (t, b) = (s(&truth), s(&bad));
    let o = sillywalk(&["learn", "likelihood", "--video", &video_arg, "--truth", &t, "--scale", "2", "--out", &b]);
    assert_clean_failure(&o, "cam02.mp4", "too many to hold", Some(&bad));
    let o = sillywalk(&["learn", "likelihood", "--video", &s(&video), "--out", &s(&bad)]);
    assert_clean_failure(&o, "", "each --video needs its --truth", Some(&bad));
}

#[test]
fn a_camera_without_extrinsics_is_placed_and_the_summary_says_so() {
    // The calibration's intrinsics alone (sillywalk's calibration JSON):
    // `track` and `lift` place the camera from the keypoints, near where
    // the calibration has it (1.90 m up), and say so; with neither the
    // ground nor the own body wanted it stays where it is; the full
    // calibration's camera is given.
    let d = tmpdir("real-place");
    let k = d.join("intrinsics.json");
    std::fs::write(
        &k,
        r#"{"fx": 1681.244873046875, "fy": 1681.075439453125, "cx": 532.97369384375, "cy": 948.137390140625, "width": 1088, "height": 1920}"#,
    )
    .unwrap();
    let out = d.join("out");
    let (video, keypoints) = (s(&real("videos/cam01.mp4")), s(&real("pose/cam01")));
    let base =
        ["track", "--video", &video, "--keypoints", &keypoints, "--count", "40", "--every", "2", "--scale", "0.5"];
    let rest = ["--no-depth-hints", "--particles", "200", "--backend", "cpu", "--out", &s(&out)];
    let track = |extra: &[&str]| summary_line(&sillywalk(&[&base[..], extra, &rest].concat()), "track");
    let l = track(&["--calib", &s(&k)]);
    assert!(l.contains(" camera=placed ") && l.contains(" body=own "), "{l}");
    assert!((1.3..2.5).contains(&field(&l, "camera_height_m")), "{l}");
    assert!((10.0..35.0).contains(&field(&l, "camera_tilt_deg")), "{l}");
    let l = track(&["--calib", &s(&k), "--no-ground", "--generic-body"]);
    assert!(
        l.contains(" camera=unplaced ") && l.contains(" camera_height_m=none ") && l.contains(" body=generic "),
        "{l}"
    );
    let calib = s(&real("calibration/Calib.toml"));
    let l = track(&["--calib", &calib, "--cam", "cam_01"]);
    assert!(l.contains(" camera=given ") && l.contains(" camera_height_m=none "), "{l}");
    let o = sillywalk(&[
        "lift",
        "--keypoints",
        &keypoints,
        "--calib",
        &s(&k),
        "--no-depth-hints",
        "--out",
        &s(&d.join("lift.json")),
    ]);
    let l = summary_line(&o, "lift");
    assert!(l.contains(" camera=placed ") && l.contains(" body=own "), "{l}");
    assert!((1.3..2.5).contains(&field(&l, "camera_height_m")), "{l}");
}
