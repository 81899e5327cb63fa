//! Keypoints of the common detectors, every frame, one person followed:
//! OpenPose folders (one JSON a frame: BODY_25, BODY_25B or COCO-18, and
//! the same files with COCO-17, Halpe-26 or COCO-WholeBody-133 people, as
//! Pose2Sim and Sports2D write RTMPose's), MMPose's predictions of a video
//! (RTMPose and the rest: COCO-17, Halpe-26 or COCO-WholeBody-133),
//! MediaPipe's 33 landmarks (the layout of the bundled `mediapipe/*.json`),
//! COCO-style results (COCO-17, AlphaPose's Halpe-26, COCO-WholeBody-133),
//! Ultralytics' pose labels (YOLO-pose's `save_txt`, COCO-17 in fractions
//! of the frame: [`read_sized`] puts them in pixels), and joints2d.json
//! ([`super::joints2d`]).
//!
//! BODY_25 and BODY_25B both have 25 keypoints in different orders. They are
//! told apart by `format` or, where the layout is unambiguous, by where the
//! neck lies: BODY_25's keypoint 1 (and 8, the mid-hip) sit between the
//! shoulders (and the hips), BODY_25B's 17 between its shoulders 5 and 6.
//! When neither reading fits clearly better, the reader refuses to guess.
//!
//! Coordinates are the detector's pixels, unchanged; confidences below
//! [`MIN_CONFIDENCE`] and frames without the subject are missing
//! (confidence 0), never a keypoint at (0, 0).

use super::joints2d::{self, Frame2d, MAX_COORD_PX, MIN_CONFIDENCE};
use crate::body::NUM_JOINTS;
use crate::error::{read_text, Error, Result};
use crate::math::median;
use glam::Vec2;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The keypoint layouts read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeypointFormat {
    Body25,
    Body25B,
    Coco18,
    Coco17,
    /// Halpe's 26: COCO's 17, then the head's top, the neck, the hips' middle, the big and small toes and the heels.
    Halpe26,
    /// COCO-WholeBody's 133: COCO's 17, the feet's six, then the face's 68 and the hands' 42.
    WholeBody133,
    MediaPipe33,
    Joints2d,
}

impl KeypointFormat {
    /// Its name on the command line and in messages.
    pub fn name(self) -> &'static str {
        match self {
            KeypointFormat::Body25 => "body25",
            KeypointFormat::Body25B => "body25b",
            KeypointFormat::Coco18 => "coco18",
            KeypointFormat::Coco17 => "coco17",
            KeypointFormat::Halpe26 => "halpe26",
            KeypointFormat::WholeBody133 => "wholebody133",
            KeypointFormat::MediaPipe33 => "mediapipe33",
            KeypointFormat::Joints2d => "joints2d",
        }
    }

    /// Keypoints per person.
    pub fn count(self) -> usize {
        match self {
            KeypointFormat::Body25 | KeypointFormat::Body25B => 25,
            KeypointFormat::Coco18 => 18,
            KeypointFormat::Coco17 => 17,
            KeypointFormat::Halpe26 => 26,
            KeypointFormat::WholeBody133 => 133,
            KeypointFormat::MediaPipe33 => 33,
            KeypointFormat::Joints2d => NUM_JOINTS,
        }
    }
}

/// Which person of a crowded frame is the subject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PersonChoice {
    /// The largest, most confident person of the first frame.
    Auto,
    /// The person of the first frame nearest this pixel.
    At(Vec2),
}

/// The keypoints of one person over a sequence.
#[derive(Debug, Clone)]
pub struct Keypoints {
    pub format: KeypointFormat,
    /// The frame number (in the video) of `frames[0]`.
    pub first_index: usize,
    /// One entry per frame from `first_index` on; a frame without the subject has every confidence 0.
    pub frames: Vec<Frame2d>,
    /// The nose, toes and heels of the same person in the same frames, where the format has them.
    pub face_feet: Vec<FaceFeet>,
    /// The most people seen in one frame.
    pub max_people: usize,
    /// Frames where the subject was not found.
    pub missing_frames: usize,
    /// How the format was told, for the user (None when it was given).
    pub format_note: Option<String>,
}

impl Keypoints {
    /// The subject's keypoints at video frame `index` (missing outside the sequence).
    pub fn at(&self, index: usize) -> Frame2d {
        index
            .checked_sub(self.first_index)
            .and_then(|k| self.frames.get(k))
            .cloned()
            .unwrap_or(Frame2d { joints: [Vec2::ZERO; NUM_JOINTS], confidence: [0.0; NUM_JOINTS] })
    }

    /// The nose, toes and heels at video frame `index` (missing outside the sequence or where the format lacks them).
    pub fn face_feet_at(&self, index: usize) -> FaceFeet {
        index.checked_sub(self.first_index).and_then(|k| self.face_feet.get(k)).copied().unwrap_or(FaceFeet::MISSING)
    }

    /// Every keypoint moved by `f`.
    pub fn map_pixels(&mut self, f: impl Fn(Vec2) -> Vec2) {
        for fr in &mut self.frames {
            for j in fr.joints.iter_mut() {
                *j = f(*j);
            }
        }
        for fr in &mut self.face_feet {
            for j in fr.points.iter_mut() {
                *j = f(*j);
            }
        }
    }

    /// Whether the subject's seen joints lie in a frame of `w × h` pixels
    /// (within a tenth of its size past its border): keypoints found on a
    /// video of another size, or on other footage, would be fitted without
    /// a word. Most of them outside is an error; more than a quarter a
    /// note for the user (a person near the frame's edge has some joints
    /// past it, which detectors such as RTMPose place there). `frame`
    /// names the frame for the message ("the video's frames").
    pub fn check_within(&self, path: &Path, w: u32, h: u32, frame: &str) -> Result<Option<String>> {
        let (mx, my) = (0.1 * w as f32, 0.1 * h as f32);
        let (mut seen, mut outside) = (0usize, 0usize);
        for f in &self.frames {
            for (q, &c) in f.joints.iter().zip(&f.confidence) {
                if c > 0.0 {
                    seen += 1;
                    outside += usize::from(!(q.x >= -mx && q.x <= w as f32 + mx && q.y >= -my && q.y <= h as f32 + my));
                }
            }
        }
        let say = || {
            format!(
                "{:.0}% of the subject's keypoints lie outside {frame} ({w}×{h}): were they found on a video of another size?",
                100.0 * outside as f32 / seen as f32
            )
        };
        if 2 * outside > seen {
            return Err(Error::file(path, say()));
        }
        Ok((4 * outside > seen).then(|| format!("{}: {}", path.display(), say())))
    }

    /// Into the pixels of frames read at `scale` of the recording,
    /// undistorted through `calib` where given: the detectors put pixel
    /// centres at integers (OpenCV's convention), sillywalk's own
    /// joints2d.json is in sillywalk's pixels already (centres at half-integers).
    pub fn to_frame_pixels(&mut self, calib: Option<&super::Calibration>, scale: f32) {
        let to_opencv = if self.format == KeypointFormat::Joints2d { Vec2::splat(-0.5) } else { Vec2::ZERO };
        match calib {
            Some(c) => self.map_pixels(|q| c.keypoint_to_frame(q + to_opencv, scale)),
            None => self.map_pixels(|q| super::calib::keypoint_to_frame(q + to_opencv, scale)),
        }
    }
}

/// The keypoints beyond the 15 joints that tell which way the body faces:
/// the nose (the head's front) and each foot's big toe and heel (the
/// foot's direction), in the order of [`FaceFeet::NAMES`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceFeet {
    pub points: [Vec2; NUM_FACE_FEET],
    /// 0 where not seen (or the format has no such keypoint).
    pub confidence: [f32; NUM_FACE_FEET],
}

/// How many [`FaceFeet`] keypoints there are.
pub const NUM_FACE_FEET: usize = 5;

impl FaceFeet {
    /// The keypoints' names, in order.
    pub const NAMES: [&'static str; NUM_FACE_FEET] = ["nose", "l_toe", "l_heel", "r_toe", "r_heel"];
    /// None seen.
    pub const MISSING: FaceFeet = FaceFeet { points: [Vec2::ZERO; NUM_FACE_FEET], confidence: [0.0; NUM_FACE_FEET] };
}

/// A person's nose, big toes and heels, where `format` has them.
fn face_feet(format: KeypointFormat, k: &Raw) -> FaceFeet {
    use KeypointFormat::*;
    let idx: [Option<usize>; NUM_FACE_FEET] = match format {
        Body25 | Body25B => [Some(0), Some(19), Some(21), Some(22), Some(24)],
        Coco18 | Coco17 => [Some(0), None, None, None, None],
        Halpe26 => [Some(0), Some(20), Some(24), Some(21), Some(25)],
        WholeBody133 => [Some(0), Some(17), Some(19), Some(20), Some(22)],
        MediaPipe33 => [Some(0), Some(31), Some(29), Some(32), Some(30)],
        Joints2d => [None; NUM_FACE_FEET],
    };
    let mut out = FaceFeet::MISSING;
    for (q, i) in idx.iter().enumerate() {
        if let Some((p, c)) = i.and_then(|i| k.get(i)) {
            if p.is_finite() && *c >= MIN_CONFIDENCE {
                out.points[q] = *p;
                out.confidence[q] = c.min(1.0);
            }
        }
    }
    out
}

pub(crate) type Raw = Vec<(Vec2, f32)>;

fn mid(a: (Vec2, f32), b: (Vec2, f32)) -> (Vec2, f32) {
    (0.5 * (a.0 + b.0), a.1.min(b.1))
}

/// The crown above the ears: their midpoint moved away from the thorax by half its distance to it.
fn crown(ears: (Vec2, f32), thorax: (Vec2, f32)) -> (Vec2, f32) {
    (ears.0 + 0.5 * (ears.0 - thorax.0), ears.1.min(thorax.1))
}

fn frame_of(points: [(Vec2, f32); NUM_JOINTS]) -> Frame2d {
    let mut f = Frame2d { joints: [Vec2::ZERO; NUM_JOINTS], confidence: [0.0; NUM_JOINTS] };
    for (j, (p, c)) in points.iter().enumerate() {
        f.joints[j] = if p.is_finite() { *p } else { Vec2::ZERO };
        f.confidence[j] = if *c >= MIN_CONFIDENCE && p.is_finite() { c.min(1.0) } else { 0.0 };
    }
    f
}

/// Pelvis, thorax and head, then the arms and legs of COCO's keypoints
/// 5–16 (which BODY_25B shares): the 15 joints.
fn coco_limbs(k: &Raw, pelvis: (Vec2, f32), thorax: (Vec2, f32), head: (Vec2, f32)) -> [(Vec2, f32); NUM_JOINTS] {
    let p = |i: usize| k[i];
    [pelvis, thorax, head, p(5), p(7), p(9), p(6), p(8), p(10), p(11), p(13), p(15), p(12), p(14), p(16)]
}

/// MediaPipe's landmarks of the arms and legs, in the order of the 15
/// joints from the left shoulder on (shoulder, elbow, wrist; hip, knee,
/// ankle; left then right), for its 2D landmarks and its world landmarks alike.
pub(crate) const MEDIAPIPE_LIMBS: [usize; 12] = [11, 13, 15, 12, 14, 16, 23, 25, 27, 24, 26, 28];

/// A person's keypoints onto the 15 joints (pelvis, thorax, head, left
/// arm, right arm, left leg, right leg).
pub(crate) fn to_joints(format: KeypointFormat, k: &Raw) -> Frame2d {
    use KeypointFormat::*;
    let p = |i: usize| k[i];
    let pts = match format {
        Body25 => {
            let ears = mid(p(17), p(18));
            let head = if ears.1 >= MIN_CONFIDENCE { crown(ears, p(1)) } else { p(0) };
            [p(8), p(1), head, p(5), p(6), p(7), p(2), p(3), p(4), p(12), p(13), p(14), p(9), p(10), p(11)]
        }
        Body25B => coco_limbs(k, mid(p(11), p(12)), p(17), p(18)),
        Coco18 => {
            let head = crown(mid(p(16), p(17)), p(1));
            [mid(p(8), p(11)), p(1), head, p(5), p(6), p(7), p(2), p(3), p(4), p(11), p(12), p(13), p(8), p(9), p(10)]
        }
        Coco17 | WholeBody133 => {
            let thorax = mid(p(5), p(6));
            coco_limbs(k, mid(p(11), p(12)), thorax, crown(mid(p(3), p(4)), thorax))
        }
        Halpe26 => {
            // Its own neck, hips' middle and head's top where seen, else as COCO's.
            let or = |a: (Vec2, f32), b: (Vec2, f32)| if a.1 >= MIN_CONFIDENCE { a } else { b };
            let thorax = or(p(18), mid(p(5), p(6)));
            let head = or(p(17), crown(mid(p(3), p(4)), thorax));
            coco_limbs(k, or(p(19), mid(p(11), p(12))), thorax, head)
        }
        MediaPipe33 => {
            let thorax = mid(p(11), p(12));
            let head = crown(mid(p(7), p(8)), thorax);
            let pelvis = mid(p(23), p(24));
            std::array::from_fn(|q| match q {
                0 => pelvis,
                1 => thorax,
                2 => head,
                q => p(MEDIAPIPE_LIMBS[q - crate::body::joint::L_SHOULDER]),
            })
        }
        Joints2d => std::array::from_fn(p),
    };
    frame_of(pts)
}

/// How badly a reading of 25 keypoints fits: the neck's (and for BODY_25
/// the mid-hip's) distance from the midpoint of the points it lies
/// between, over the torso's length. `None` where those points are not all seen.
fn misfit(format: KeypointFormat, k: &Raw) -> Option<f32> {
    let seen = |i: &[usize]| i.iter().all(|&i| k[i].1 >= 0.3);
    let m = |a: usize, b: usize| 0.5 * (k[a].0 + k[b].0);
    match format {
        KeypointFormat::Body25 if seen(&[1, 2, 5, 8, 9, 12]) => {
            let torso = m(2, 5).distance(m(9, 12)).max(1.0);
            Some((k[1].0.distance(m(2, 5)) + k[8].0.distance(m(9, 12))) / (2.0 * torso))
        }
        KeypointFormat::Body25B if seen(&[5, 6, 11, 12, 17]) => {
            let torso = m(5, 6).distance(m(11, 12)).max(1.0);
            Some(k[17].0.distance(m(5, 6)) / torso)
        }
        _ => None,
    }
}

/// BODY_25 or BODY_25B from the layout, or an error saying it cannot tell.
fn tell_25(path: &Path, people: &[Vec<Raw>]) -> Result<(KeypointFormat, String)> {
    let all: Vec<&Raw> = people.iter().flatten().collect();
    let a = median(all.iter().filter_map(|k| misfit(KeypointFormat::Body25, k)).collect());
    let b = median(all.iter().filter_map(|k| misfit(KeypointFormat::Body25B, k)).collect());
    let say = |x: Option<f32>| x.map_or("not measurable".to_string(), |v| format!("{v:.2}"));
    let why = format!("neck off its shoulders' midpoint by {} of the torso as BODY_25, {} as BODY_25B", say(a), say(b));
    match (a, b) {
        (Some(a), Some(b)) if b < 0.15 && a > 2.0 * b => Ok((KeypointFormat::Body25B, why)),
        (Some(a), Some(b)) if a < 0.15 && b > 2.0 * a => Ok((KeypointFormat::Body25, why)),
        (None, Some(b)) if b < 0.15 => Ok((KeypointFormat::Body25B, why)),
        (Some(a), None) if a < 0.15 => Ok((KeypointFormat::Body25, why)),
        _ => Err(Error::file(
            path,
            format!("25 keypoints a person, but BODY_25 or BODY_25B cannot be told apart ({why}): give the format"),
        )),
    }
}

fn triples(path: &Path, arr: &[Value], what: &str) -> Result<Raw> {
    if arr.len() % 3 != 0 {
        return Err(Error::file(path, format!("{what}: {} numbers, not x, y, confidence triples", arr.len())));
    }
    arr.chunks(3)
        .enumerate()
        .map(|(k, c)| {
            let n = |v: &Value| v.as_f64().map(|x| x as f32).filter(|x| x.is_finite() && x.abs() <= MAX_COORD_PX);
            match (n(&c[0]), n(&c[1]), n(&c[2])) {
                (Some(x), Some(y), Some(conf)) => Ok((Vec2::new(x, y), conf)),
                _ => Err(Error::file(
                    path,
                    format!("{what}: keypoint {k} is not three finite numbers within ±{MAX_COORD_PX}"),
                )),
            }
        })
        .collect()
}

/// The number in a frame file's name: the last run of digits in its stem
/// (`cam01.0042.json`, `video_000000000042_keypoints.json`).
fn frame_number(p: &Path) -> Option<usize> {
    let stem = p.file_stem()?.to_string_lossy().into_owned();
    let digits: String = stem
        .chars()
        .rev()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(|c| c.is_ascii_digit())
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    digits.parse().ok()
}

/// The people of every frame of an OpenPose folder (or of a folder of
/// MMPose's predictions of single images, a list of people a file), with
/// the first frame's number.
fn read_openpose_dir(dir: &Path) -> Result<(usize, Vec<Vec<Raw>>, Vec<PathBuf>)> {
    let files = text_files(dir, "json")?;
    for w in files.windows(2) {
        if w[1].0 != w[0].0 + 1 {
            return Err(Error::file(
                dir,
                format!(
                    "frame {} is missing (the files go from {} to {})",
                    w[0].0 + 1,
                    w[0].1.display(),
                    w[1].1.display()
                ),
            ));
        }
    }
    let mut people = Vec::with_capacity(files.len());
    for (_, p) in &files {
        let v: Value = serde_json::from_str(&read_text(p)?)
            .map_err(|e| Error::file(p, format!("not an OpenPose keypoint file (JSON): {e}")))?;
        // MMPose's predictions of one image: the list of its people.
        if let Some(instances) = v.as_array() {
            let frame = instances
                .iter()
                .enumerate()
                .map(|(j, inst)| mmpose_instance(p, inst, &format!("instance {j}")))
                .collect::<Result<Vec<Raw>>>()?;
            people.push(frame);
            continue;
        }
        let list = v.get("people").and_then(|l| l.as_array()).ok_or_else(|| Error::file(p, "no \"people\" list"))?;
        let mut frame = Vec::with_capacity(list.len());
        for (i, person) in list.iter().enumerate() {
            let kp = person
                .get("pose_keypoints_2d")
                .and_then(|k| k.as_array())
                .ok_or_else(|| Error::file(p, format!("person {i}: no pose_keypoints_2d")))?;
            frame.push(triples(p, kp, &format!("person {i}"))?);
        }
        people.push(frame);
    }
    Ok((files[0].0, people, files.into_iter().map(|f| f.1).collect()))
}

/// MediaPipe landmarks: `{"frames": [{"index", "landmarks_px": [[x, y, z, visibility] × 33] | null}]}`.
fn read_mediapipe(path: &Path, v: &Value) -> Result<(usize, Vec<Vec<Raw>>)> {
    let frames = v["frames"].as_array().ok_or_else(|| Error::file(path, "\"frames\" is not a list"))?;
    let mut out = Vec::with_capacity(frames.len());
    let mut first = None;
    for (k, f) in frames.iter().enumerate() {
        let index = f.get("index").and_then(|i| i.as_u64()).map(|i| i as usize).unwrap_or(k);
        let first_index = *first.get_or_insert(index);
        if index != first_index + k {
            return Err(Error::file(
                path,
                format!("frames[{k}]: index {index}, expected {} (frames must follow on)", first_index + k),
            ));
        }
        match f.get("landmarks_px") {
            None | Some(Value::Null) => out.push(vec![]),
            Some(Value::Array(l)) => {
                if l.len() != 33 {
                    return Err(Error::file(path, format!("frames[{k}]: {} landmarks, MediaPipe has 33", l.len())));
                }
                let mut person = Vec::with_capacity(33);
                for (j, lm) in l.iter().enumerate() {
                    let n = |i: usize| {
                        lm.get(i)
                            .and_then(|x| x.as_f64())
                            .map(|x| x as f32)
                            .filter(|x| x.is_finite() && x.abs() <= MAX_COORD_PX)
                    };
                    match (n(0), n(1), n(3)) {
                        (Some(x), Some(y), Some(vis)) => person.push((Vec2::new(x, y), vis)),
                        _ => {
                            return Err(Error::file(
                                path,
                                format!("frames[{k}]: landmark {j} is not [x, y, z, visibility] of finite numbers"),
                            ))
                        }
                    }
                }
                out.push(vec![person]);
            }
            Some(_) => return Err(Error::file(path, format!("frames[{k}].landmarks_px is not a list"))),
        }
    }
    if out.is_empty() {
        return Err(Error::file(path, "no frames"));
    }
    Ok((first.unwrap_or(0), out))
}

/// COCO-style results: `[{"image_id" | "frame": n, "keypoints": [x, y, v] × K}, …]`,
/// any number of people a frame, K = 17 (COCO), 26 (Halpe: AlphaPose's)
/// or 133 (COCO-WholeBody), the frames numbered by `image_id` (or
/// `frame`): a number, or an image's file name whose last digits are its
/// number (AlphaPose's `"0.jpg"`); without either, one entry a frame in order.
fn read_coco_results(path: &Path, v: &Value) -> Result<(usize, Vec<Vec<Raw>>, KeypointFormat)> {
    let arr = v.as_array().ok_or_else(|| Error::file(path, "not a list of COCO results"))?;
    let mut by_frame: std::collections::BTreeMap<usize, Vec<Raw>> = Default::default();
    let mut count = None;
    for (i, r) in arr.iter().enumerate() {
        let key = r.get("frame").or_else(|| r.get("image_id"));
        let number = |k: &Value| match k {
            Value::String(name) => frame_number(Path::new(name)),
            k => k.as_u64().map(|n| n as usize),
        };
        let frame = match key {
            Some(k) => number(k)
                .filter(|n| *n <= 10_000_000)
                .ok_or_else(|| Error::file(path, format!("entry {i}: image_id / frame {k} is not a frame number")))?,
            None => i,
        };
        let kp = r
            .get("keypoints")
            .and_then(|k| k.as_array())
            .ok_or_else(|| Error::file(path, format!("entry {i}: no keypoints list")))?;
        let person = triples(path, kp, &format!("entry {i}"))?;
        if *count.get_or_insert(person.len()) != person.len() {
            return Err(Error::file(
                path,
                format!("entry {i}: {} keypoints where the first has {}", person.len(), count.unwrap_or(0)),
            ));
        }
        by_frame.entry(frame).or_default().push(person);
    }
    if by_frame.is_empty() {
        return Err(Error::file(path, "no results"));
    }
    coco_style_frames(path, by_frame, count.unwrap_or(0), "results", "a result")
}

/// The frames of a COCO-style file, its people by frame number, in order
/// from the first (a frame between without people empty), and their
/// layout told by `n`, the keypoints a person (`unit` names one in the
/// messages, `many` the file's entries).
fn coco_style_frames(
    path: &Path,
    mut by_frame: std::collections::BTreeMap<usize, Vec<Raw>>,
    n: usize,
    many: &str,
    unit: &str,
) -> Result<(usize, Vec<Vec<Raw>>, KeypointFormat)> {
    let (&first, _) = by_frame.iter().next().ok_or_else(|| Error::file(path, format!("no {many}")))?;
    let last = *by_frame.keys().last().unwrap_or(&first);
    if last - first + 1 > 4 * by_frame.len() + 100 {
        return Err(Error::file(
            path,
            format!("frames {first} to {last} for {} {many}: not frame numbers", by_frame.len()),
        ));
    }
    let format = by_count(n)
        .filter(|f| matches!(f, KeypointFormat::Coco17 | KeypointFormat::Halpe26 | KeypointFormat::WholeBody133))
        .ok_or_else(|| {
            Error::file(path, format!("{n} keypoints {unit}: not COCO-17, Halpe-26 or COCO-WholeBody-133"))
        })?;
    let frames = (first..=last).map(|f| by_frame.remove(&f).unwrap_or_default()).collect();
    Ok((first, frames, format))
}

/// Ultralytics' pose labels (YOLO-pose, `save_txt`): a folder of one text
/// file a frame, `<stem>_<N>.txt`, a line a person: the class, the box's
/// centre and size, then the 17 COCO keypoints' x, y and confidence
/// (without the confidences where the model gives none), and perhaps the
/// box's confidence and a track's number, every coordinate a fraction of
/// the frame's width or height, put in pixels of a frame `w × h`.
/// Ultralytics numbers a video's frames from 1 and writes no file for a
/// frame without people: a folder with no file numbered 0 starts at 1
/// (the video's frame 0 here), and a frame without its file has nobody.
fn read_yolo_dir(dir: &Path, (w, h): (u32, u32)) -> Result<(usize, Vec<Vec<Raw>>, KeypointFormat)> {
    let files = text_files(dir, "txt")?;
    let from_one = files.iter().all(|(n, _)| *n > 0);
    let mut by_frame: std::collections::BTreeMap<usize, Vec<Raw>> = Default::default();
    for (n, p) in &files {
        let mut people = Vec::new();
        for (i, line) in read_text(p)?.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let v = line
                .split_whitespace()
                .map(|t| t.parse::<f32>().ok().filter(|x| x.is_finite() && x.abs() <= 100.0))
                .collect::<Option<Vec<f32>>>()
                .ok_or_else(|| Error::file(p, format!("line {}: not numbers (fractions of the frame)", i + 1)))?;
            let per = match v.len() {
                56..=58 => 3,
                39..=41 => 2,
                n => {
                    return Err(Error::file(
                        p,
                        format!("line {}: {n} numbers, not a pose label of 17 keypoints (5 + 17 × 3, or 5 + 17 × 2, and the box's confidence and a track's number)", i + 1),
                    ))
                }
            };
            people.push(
                v[5..5 + 17 * per]
                    .chunks_exact(per)
                    .map(|k| (Vec2::new(k[0] * w as f32, k[1] * h as f32), if per == 3 { k[2] } else { 1.0 }))
                    .collect(),
            );
        }
        by_frame.insert(if from_one { n - 1 } else { *n }, people);
    }
    coco_style_frames(dir, by_frame, 17, "label files", "a label")
}

/// The files of a folder ending in `.ext`, by the frame number in their
/// names, in order; none, or a number twice, an error.
fn text_files(dir: &Path, ext: &str) -> Result<Vec<(usize, PathBuf)>> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| Error::file(dir, format!("cannot read the keypoints folder: {e}")))?;
    let mut files: Vec<(usize, PathBuf)> = Vec::new();
    for e in entries.filter_map(|e| e.ok()) {
        let p = e.path();
        if p.extension().is_some_and(|x| x.eq_ignore_ascii_case(ext)) {
            let n = frame_number(&p).ok_or_else(|| Error::file(&p, "no frame number in the file's name"))?;
            files.push((n, p));
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(Error::file(dir, format!("no keypoint files (*.{ext}) in the folder")));
    }
    if let Some(w) = files.windows(2).find(|w| w[1].0 == w[0].0) {
        return Err(Error::file(&w[1].1, format!("frame {} again (also {})", w[1].0, w[0].1.display())));
    }
    Ok(files)
}

/// Whether a folder holds Ultralytics' labels (text files, no JSON).
fn is_label_folder(dir: &Path) -> bool {
    let has = |ext: &str| {
        std::fs::read_dir(dir).is_ok_and(|es| {
            es.filter_map(|e| e.ok()).any(|e| e.path().extension().is_some_and(|x| x.eq_ignore_ascii_case(ext)))
        })
    };
    has("txt") && !has("json")
}

/// The layout of a detector's people of `n` keypoints, where the count
/// tells it (25: BODY_25, which a folder's reader tells from BODY_25B).
fn by_count(n: usize) -> Option<KeypointFormat> {
    use KeypointFormat::*;
    [Body25, Coco18, Coco17, Halpe26, WholeBody133].into_iter().find(|f| f.count() == n)
}

/// One person of MMPose's predictions: `{"keypoints": [[x, y] × K],
/// "keypoint_scores": [s × K], …}`.
fn mmpose_instance(path: &Path, inst: &Value, what: &str) -> Result<Raw> {
    let points = inst
        .get("keypoints")
        .and_then(|k| k.as_array())
        .ok_or_else(|| Error::file(path, format!("{what}: no keypoints list")))?;
    let scores = inst
        .get("keypoint_scores")
        .and_then(|k| k.as_array())
        .ok_or_else(|| Error::file(path, format!("{what}: no keypoint_scores list")))?;
    if scores.len() != points.len() {
        return Err(Error::file(
            path,
            format!("{what}: {} keypoints but {} keypoint_scores", points.len(), scores.len()),
        ));
    }
    let n = |v: Option<&Value>| {
        v.and_then(|x| x.as_f64()).map(|x| x as f32).filter(|x| x.is_finite() && x.abs() <= MAX_COORD_PX)
    };
    points
        .iter()
        .zip(scores)
        .enumerate()
        .map(|(k, (p, s))| match (n(p.get(0)), n(p.get(1)), n(Some(s))) {
            (Some(x), Some(y), Some(c)) => Ok((Vec2::new(x, y), c)),
            _ => Err(Error::file(
                path,
                format!("{what}: keypoint {k} is not [x, y] and a score, finite numbers within ±{MAX_COORD_PX}"),
            )),
        })
        .collect()
}

/// MMPose's predictions of a video (`MMPoseInferencer` with
/// `pred_out_dir`; RTMPose's among them): `[{"frame_id": n, "instances":
/// [{"keypoints": [[x, y] × K], "keypoint_scores": [s × K], …}, …]}, …]`,
/// every person of each frame, K = 17 (COCO), 26 (Halpe) or 133
/// (COCO-WholeBody), the frames numbered by `frame_id` from the video's first.
fn read_mmpose(path: &Path, v: &Value) -> Result<(usize, Vec<Vec<Raw>>, KeypointFormat)> {
    let arr = v.as_array().ok_or_else(|| Error::file(path, "not a list of MMPose frames"))?;
    let mut by_frame: std::collections::BTreeMap<usize, Vec<Raw>> = Default::default();
    let mut count = None;
    for (i, f) in arr.iter().enumerate() {
        let frame = f
            .get("frame_id")
            .and_then(|k| k.as_u64())
            .filter(|n| *n <= 10_000_000)
            .ok_or_else(|| Error::file(path, format!("entry {i}: no frame_id that is a frame number")))?
            as usize;
        let instances = f
            .get("instances")
            .and_then(|x| x.as_array())
            .ok_or_else(|| Error::file(path, format!("frame_id {frame}: \"instances\" is not a list")))?;
        let mut people = Vec::with_capacity(instances.len());
        for (j, inst) in instances.iter().enumerate() {
            let what = format!("frame_id {frame}, instance {j}");
            let person = mmpose_instance(path, inst, &what)?;
            if *count.get_or_insert(person.len()) != person.len() {
                return Err(Error::file(
                    path,
                    format!("{what}: {} keypoints where the first instance has {}", person.len(), count.unwrap_or(0)),
                ));
            }
            people.push(person);
        }
        if by_frame.insert(frame, people).is_some() {
            return Err(Error::file(path, format!("frame_id {frame} twice")));
        }
    }
    if by_frame.is_empty() {
        return Err(Error::file(path, "no frames"));
    }
    let n = count.ok_or_else(|| Error::file(path, "no person in any frame"))?;
    coco_style_frames(path, by_frame, n, "frames", "an instance")
}

fn bbox(f: &Frame2d) -> Option<(Vec2, Vec2)> {
    let seen: Vec<Vec2> = (0..NUM_JOINTS).filter(|&j| f.confidence[j] > 0.0).map(|j| f.joints[j]).collect();
    if seen.len() < 3 {
        return None;
    }
    let lo = seen.iter().fold(Vec2::splat(f32::MAX), |a, p| a.min(*p));
    let hi = seen.iter().fold(Vec2::splat(f32::MIN), |a, p| a.max(*p));
    Some((lo, hi))
}

fn mean_conf(f: &Frame2d) -> f32 {
    f.confidence.iter().sum::<f32>() / NUM_JOINTS as f32
}

/// Mean distance of the joints both frames see, or `None` with fewer than three.
fn distance(a: &Frame2d, b: &Frame2d) -> Option<f32> {
    let d: Vec<f32> = (0..NUM_JOINTS)
        .filter(|&j| a.confidence[j] > 0.0 && b.confidence[j] > 0.0)
        .map(|j| a.joints[j].distance(b.joints[j]))
        .collect();
    (d.len() >= 3).then(|| d.iter().sum::<f32>() / d.len() as f32)
}

/// The most frames unseen that widen the subject's gate ([`follow`]):
/// after that a person found is as likely another as the subject.
const FOLLOW_MAX_UNSEEN: usize = 10;

/// Chooses the subject in the first frame that has anyone, then follows
/// them: in each frame the person nearest the subject's last place, if
/// within half the diagonal of the subject's box for every frame since
/// they were last seen (a person moves less than that a frame; an
/// occlusion or a detector's miss of a few frames must not lose them for
/// good), up to [`FOLLOW_MAX_UNSEEN`] frames; else the frame is missing.
fn follow(path: &Path, people: &[Vec<Frame2d>], choice: PersonChoice) -> Result<(Vec<Option<usize>>, usize)> {
    let start = people
        .iter()
        .position(|f| f.iter().any(|p| bbox(p).is_some()))
        .ok_or_else(|| Error::file(path, "no person with three or more keypoints in any frame"))?;
    let candidates: Vec<(usize, &Frame2d)> =
        people[start].iter().enumerate().filter(|(_, p)| bbox(p).is_some()).collect();
    let first = match choice {
        PersonChoice::Auto => candidates.iter().max_by(|(_, a), (_, b)| {
            let score = |p: &Frame2d| {
                let (lo, hi) = bbox(p).unwrap_or_default();
                let d = hi - lo;
                d.x * d.y * mean_conf(p)
            };
            score(a).total_cmp(&score(b))
        }),
        PersonChoice::At(at) => candidates.iter().min_by(|(_, a), (_, b)| {
            let dist = |p: &Frame2d| {
                let (lo, hi) = bbox(p).unwrap_or_default();
                (at.clamp(lo, hi)).distance(at) + 1e-3 * (0.5 * (lo + hi)).distance(at)
            };
            dist(a).total_cmp(&dist(b))
        }),
    };
    let (k0, p0) = *first.expect("a frame with a person has a candidate");
    let mut last = p0.clone();
    let mut unseen = 0usize;
    let mut out = vec![None; start];
    let mut lost = start;
    out.push(Some(k0));
    for frame in &people[start + 1..] {
        unseen += 1;
        let (lo, hi) = bbox(&last).unwrap_or_default();
        let gate = 0.5 * (hi - lo).length() * unseen.min(FOLLOW_MAX_UNSEEN) as f32;
        let best = frame
            .iter()
            .enumerate()
            .filter_map(|(k, p)| distance(p, &last).map(|d| (d, (k, p))))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .filter(|(d, _)| *d <= gate);
        match best {
            Some((_, (k, p))) => {
                last = p.clone();
                unseen = 0;
                out.push(Some(k));
            }
            None => {
                lost += 1;
                out.push(None);
            }
        }
    }
    Ok((out, lost))
}

/// Reads keypoints: an OpenPose folder, a MediaPipe landmark file, or a
/// file [`joints2d::read`] reads; `format` says which layout a folder's
/// 25 keypoints are (or any file's), else it is told from the file.
pub fn read(path: &Path, format: Option<KeypointFormat>, person: PersonChoice) -> Result<Keypoints> {
    read_sized(path, format, person, None)
}

/// [`read`], where keypoints given as fractions of the frame (Ultralytics'
/// labels) are put in pixels of a frame of `size` (the recording's, as the
/// detector saw it); without a size they are an error.
pub fn read_sized(
    path: &Path,
    format: Option<KeypointFormat>,
    person: PersonChoice,
    size: Option<(u32, u32)>,
) -> Result<Keypoints> {
    let (first_index, raw, fmt, note) = if path.is_dir() && is_label_folder(path) {
        let size = size.ok_or_else(|| {
            Error::file(
                path,
                "Ultralytics' labels are fractions of the frame: give the video or a calibration, for its size",
            )
        })?;
        let (first, raw, found) = read_yolo_dir(path, size)?;
        if let Some(f) = format.filter(|f| *f != found) {
            return Err(Error::file(path, format!("Ultralytics' pose labels (coco17), not {}", f.name())));
        }
        (
            first,
            raw,
            found,
            Some(format!("keypoints read as Ultralytics' pose labels (coco17) of {}×{} frames", size.0, size.1)),
        )
    } else if path.is_dir() {
        let (first, raw, files) = read_openpose_dir(path)?;
        let counts: std::collections::BTreeSet<usize> = raw.iter().flatten().map(|p| p.len()).collect();
        let count = match counts.len() {
            0 => return Err(Error::file(path, "no person in any frame")),
            1 => *counts.iter().next().unwrap_or(&0),
            _ => {
                return Err(Error::file(
                    path,
                    format!("people with different keypoint counts ({counts:?}) in one folder"),
                ))
            }
        };
        let (fmt, note) = match (format, count) {
            (Some(f), n) if f.count() == n && !matches!(f, KeypointFormat::MediaPipe33 | KeypointFormat::Joints2d) => {
                (f, None)
            }
            (Some(f), n) => {
                return Err(Error::file(&files[0], format!("{n} keypoints a person, not {} ({})", f.count(), f.name())))
            }
            (None, 25) => {
                let (f, why) = tell_25(path, &raw)?;
                (f, Some(format!("keypoints read as {} ({why})", f.name())))
            }
            (None, n) => match by_count(n).filter(|f| *f != KeypointFormat::Body25) {
                Some(f) => (f, Some(format!("keypoints read as {} ({n} a person)", f.name()))),
                None => {
                    return Err(Error::file(
                        &files[0],
                        format!(
                            "{n} keypoints a person: not BODY_25, BODY_25B, COCO-18, COCO-17, Halpe-26 or COCO-WholeBody-133"
                        ),
                    ))
                }
            },
        };
        (first, raw, fmt, note)
    } else {
        let text = read_text(path)?;
        let v: Value =
            serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a keypoint file (JSON): {e}")))?;
        let is_mediapipe = v["frames"]
            .as_array()
            .and_then(|f| f.iter().find(|x| !x.is_null()))
            .is_some_and(|f| f.get("landmarks_px").is_some());
        let is_coco = v.as_array().is_some_and(|a| a.first().is_some_and(|x| x.get("keypoints").is_some()));
        let is_mmpose = v.as_array().is_some_and(|a| a.first().is_some_and(|x| x.get("instances").is_some()));
        if is_mmpose {
            let (first, raw, found) = read_mmpose(path, &v)?;
            if let Some(f) = format.filter(|f| *f != found) {
                return Err(Error::file(
                    path,
                    format!("MMPose predictions of {} keypoints ({}), not {}", found.count(), found.name(), f.name()),
                ));
            }
            (first, raw, found, Some(format!("keypoints read as MMPose's {}", found.name())))
        } else if is_coco {
            let (first, raw, found) = read_coco_results(path, &v)?;
            if let Some(f) = format.filter(|f| *f != found) {
                return Err(Error::file(
                    path,
                    format!("COCO-style results of {} keypoints ({}), not {}", found.count(), found.name(), f.name()),
                ));
            }
            (first, raw, found, None)
        } else if is_mediapipe {
            if format.is_some_and(|f| f != KeypointFormat::MediaPipe33) {
                return Err(Error::file(path, "a MediaPipe landmark file, not the format given"));
            }
            let (first, raw) = read_mediapipe(path, &v)?;
            (first, raw, KeypointFormat::MediaPipe33, None)
        } else {
            let frames = joints2d::read(path)?;
            let n = frames.len();
            let face_feet = if v.get("frames").is_some() {
                joints2d::read_face_feet(path, &v)?
            } else {
                vec![FaceFeet::MISSING; n]
            };
            return Ok(Keypoints {
                format: if v.get("frames").is_some() {
                    KeypointFormat::Joints2d
                } else if v.is_array() && v.get(0).is_some_and(|x| x.get("keypoints").is_some()) {
                    KeypointFormat::Coco17
                } else {
                    KeypointFormat::Body25
                },
                first_index: 0,
                face_feet,
                frames,
                max_people: usize::from(n > 0),
                missing_frames: 0,
                format_note: None,
            });
        }
    };
    let max_people = raw.iter().map(|f| f.len()).max().unwrap_or(0);
    let mapped: Vec<Vec<Frame2d>> = raw.iter().map(|f| f.iter().map(|p| to_joints(fmt, p)).collect()).collect();
    let (chosen, missing_frames) = follow(path, &mapped, person)?;
    let missing = Frame2d { joints: [Vec2::ZERO; NUM_JOINTS], confidence: [0.0; NUM_JOINTS] };
    let frames = chosen.iter().zip(&mapped).map(|(c, m)| c.map_or(missing.clone(), |k| m[k].clone())).collect();
    let face_feet =
        chosen.iter().zip(&raw).map(|(c, r)| c.map_or(FaceFeet::MISSING, |k| face_feet(fmt, &r[k]))).collect();
    Ok(Keypoints { format: fmt, first_index, frames, face_feet, max_people, missing_frames, format_note: note })
}

/// Parses a format name (`body25`, `body25b`, `coco18`, `coco17`, `halpe26`, `wholebody133`, `mediapipe33`, `joints2d`).
pub fn parse_format(s: &str) -> Option<KeypointFormat> {
    use KeypointFormat::*;
    [Body25, Body25B, Coco18, Coco17, Halpe26, WholeBody133, MediaPipe33, Joints2d]
        .into_iter()
        .find(|f| f.name() == s.to_ascii_lowercase())
}
