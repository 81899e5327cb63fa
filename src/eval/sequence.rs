//! A track against the truth (MPJPE, root- and Procrustes-aligned, 2D
//! error, PCK), or against another track.

use crate::body::NUM_JOINTS;
use crate::error::{Error, Result};
use crate::formats::{PosesFile, Truth};
use crate::math::{mpjpe, procrustes_align, procrustes_mpjpe, root_aligned_mpjpe};
use glam::Vec3;

/// Per-frame and mean errors.
#[derive(Debug, Clone)]
pub struct EvalReport {
    pub frames: usize,
    pub mpjpe_mm: f32,
    pub rel_mpjpe_mm: f32,
    pub pa_mpjpe_mm: f32,
    pub err2d_px: f32,
    /// Fraction of joints within 150 mm (root-aligned).
    pub pck150: f32,
    /// The video frame index of each frame compared.
    pub per_frame_index: Vec<usize>,
    pub per_frame_rel_mm: Vec<f32>,
    pub per_frame_pa_mm: Vec<f32>,
    /// Each joint's mean root-aligned and Procrustes-aligned error, mm.
    pub per_joint_rel_mm: [f32; NUM_JOINTS],
    pub per_joint_pa_mm: [f32; NUM_JOINTS],
    /// Jitter: the mean magnitude of the root-relative joints' second
    /// difference between consecutive frames compared, mm per frame², of
    /// the track and of the truth on the same frames.
    pub accel_mm: f32,
    pub truth_accel_mm: f32,
    /// How much the track's segments change length: each segment's σ over
    /// its mean across the frames, averaged over the segments, percent.
    pub limb_length_cv_pct: f32,
    /// Frames whose projected joints miss the truth's 2D joints, at their
    /// median, by more than [`LOST_FRACTION`](crate::filter::loss::LOST_FRACTION)
    /// of their extent: the test the tracker applies to keypoints, here
    /// against the truth (how many frames were really lost).
    pub off_person_frames: usize,
    /// Each joint's depth sign against its parent's, after the Procrustes
    /// alignment, in the truth frame's camera axes: of the frames where
    /// the truth's joint lies at least [`DEPTH_SIGN_MIN_M`] nearer or
    /// farther than its parent, the fraction where the estimate's lies on
    /// the other side (none for the pelvis and where no frame counts) —
    /// the monocular ambiguity a limb's reprojection cannot tell.
    pub per_joint_depth_sign_wrong: [Option<f32>; NUM_JOINTS],
    /// The same over the limbs' joints (elbows, wrists, knees, ankles) together.
    pub limb_depth_sign_wrong: Option<f32>,
}

/// How far in depth (m) a joint must lie from its parent for its depth sign to count.
pub const DEPTH_SIGN_MIN_M: f32 = 0.05;

/// The limbs' joints, whose depth signs the keypoints leave open: the
/// middle and end joints of the lifting's limb chains (elbows, wrists,
/// knees, ankles).
fn limb_joints() -> impl Iterator<Item = usize> {
    crate::lift::LIMB_CHAINS.into_iter().flat_map(|(mid, end, _)| [mid, end])
}

/// Mean `|j(t+1) − 2 j(t) + j(t−1)|` of root-relative joints, mm (0 under three frames).
pub fn root_relative_acceleration_mm(frames: &[[Vec3; NUM_JOINTS]]) -> f32 {
    if frames.len() < 3 {
        return 0.0;
    }
    let rel = |f: &[Vec3; NUM_JOINTS]| f.map(|p| p - f[0]);
    let r: Vec<[Vec3; NUM_JOINTS]> = frames.iter().map(rel).collect();
    let mut sum = 0.0f64;
    for t in 1..r.len() - 1 {
        for j in 1..NUM_JOINTS {
            sum += (r[t + 1][j] - 2.0 * r[t][j] + r[t - 1][j]).length() as f64;
        }
    }
    (sum / ((r.len() - 2) * (NUM_JOINTS - 1)) as f64 * 1000.0) as f32
}

/// Each segment's length σ / mean over the frames, averaged over the segments, percent.
pub fn limb_length_cv_pct(frames: &[[Vec3; NUM_JOINTS]]) -> f32 {
    if frames.is_empty() {
        return 0.0;
    }
    let mut total = 0.0f64;
    for j in 1..NUM_JOINTS {
        let p = crate::body::JOINT_PARENT[j].expect("every joint but the pelvis has a parent");
        let l: Vec<f64> = frames.iter().map(|f| f[j].distance(f[p]) as f64).collect();
        let m = l.iter().sum::<f64>() / l.len() as f64;
        let v = l.iter().map(|x| (x - m).powi(2)).sum::<f64>() / l.len() as f64;
        total += if m > 0.0 { v.sqrt() / m } else { 0.0 };
    }
    (total / (NUM_JOINTS - 1) as f64 * 100.0) as f32
}

/// `part` of `whole` as a fraction, none of nothing.
fn share(part: usize, whole: usize) -> Option<f32> {
    (whole > 0).then(|| part as f32 / whole as f32)
}

/// Compares the frames both files have, matched by their video frame
/// index (a track of every second frame is scored on those frames).
pub fn evaluate(truth: &Truth, poses: &PosesFile) -> Result<EvalReport> {
    let pairs: Vec<(usize, usize)> = poses
        .frames
        .iter()
        .enumerate()
        .filter_map(|(k, f)| truth.frames.iter().position(|t| t.index == f.index).map(|t| (k, t)))
        .collect();
    let n = pairs.len();
    if n == 0 {
        return Err(Error::Invalid("no frame of the track is in the truth (no video frame index in common)".into()));
    }
    let (mut a, mut r, mut p, mut e2, mut pck, mut off) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0usize, 0usize);
    let (mut per, mut per_pa, mut idx) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut joint_rel, mut joint_pa) = ([0.0f64; NUM_JOINTS], [0.0f64; NUM_JOINTS]);
    let (mut sign_seen, mut sign_wrong) = ([0usize; NUM_JOINTS], [0usize; NUM_JOINTS]);
    for &(k, t) in &pairs {
        let est = poses.frames[k].joints3d_m();
        let tf = &truth.frames[t];
        let tru = tf.joints3d_m();
        idx.push(tf.index);
        a += mpjpe(&est, &tru) as f64;
        let rel = root_aligned_mpjpe(&est, &tru);
        r += rel as f64;
        per.push(rel * 1000.0);
        let pa = procrustes_mpjpe(&est, &tru);
        p += pa as f64;
        per_pa.push(pa * 1000.0);
        let d = tru[0] - est[0];
        pck += est.iter().zip(&tru).filter(|(x, y)| (**x + d).distance(**y) <= 0.150).count();
        let aligned = procrustes_align(&est, &tru);
        for j in 0..NUM_JOINTS {
            joint_rel[j] += ((est[j] + d).distance(tru[j]) * 1000.0) as f64;
            joint_pa[j] += (aligned[j].distance(tru[j]) * 1000.0) as f64;
        }
        let to_cam = tf.camera.rotation_matrix();
        for j in 1..NUM_JOINTS {
            let q = crate::body::JOINT_PARENT[j].expect("every joint but the pelvis has a parent");
            let dz = (to_cam * (tru[j] - tru[q])).z;
            if dz.abs() >= DEPTH_SIGN_MIN_M {
                sign_seen[j] += 1;
                sign_wrong[j] += ((to_cam * (aligned[j] - aligned[q])).z * dz < 0.0) as usize;
            }
        }
        // In the image: the estimate's own pixels (its joints as the camera
        // it was made in sees them), which are the truth camera's where the
        // estimate is in the truth's world, and still the image's where its
        // camera was placed in a world of its own (a calibration without
        // extrinsics); a joint behind that camera is no pixel, and counts
        // as far off as the likelihood counts it (the most a joint counts).
        let est2d: [Option<glam::Vec2>; NUM_JOINTS] =
            std::array::from_fn(|j| poses.frames[k].joints2d_px.get(j).copied().flatten().map(glam::Vec2::from));
        let mut err2 = 0.0;
        for j in 0..NUM_JOINTS {
            let t2 = glam::Vec2::from(tf.joints2d_px[j]);
            let far = crate::likelihood::KEYPOINT_FAR_PX;
            err2 += est2d[j].map_or(far, |q| q.distance(t2).min(far));
        }
        let truth2d = crate::formats::Frame2d {
            joints: std::array::from_fn(|j| glam::Vec2::new(tf.joints2d_px[j][0], tf.joints2d_px[j][1])),
            confidence: [1.0; NUM_JOINTS],
        };
        let miss = crate::filter::loss::keypoint_miss(&truth2d, &est2d);
        off += miss.is_some_and(|m| !(m <= crate::filter::loss::LOST_FRACTION)) as usize;
        e2 += (err2 / NUM_JOINTS as f32) as f64;
    }
    let nf = n as f64;
    let est_frames: Vec<[Vec3; NUM_JOINTS]> = pairs.iter().map(|&(k, _)| poses.frames[k].joints3d_m()).collect();
    let truth_frames: Vec<[Vec3; NUM_JOINTS]> = pairs.iter().map(|&(_, t)| truth.frames[t].joints3d_m()).collect();
    Ok(EvalReport {
        accel_mm: root_relative_acceleration_mm(&est_frames),
        truth_accel_mm: root_relative_acceleration_mm(&truth_frames),
        limb_length_cv_pct: limb_length_cv_pct(&est_frames),
        off_person_frames: off,
        frames: n,
        mpjpe_mm: (a / nf * 1000.0) as f32,
        rel_mpjpe_mm: (r / nf * 1000.0) as f32,
        pa_mpjpe_mm: (p / nf * 1000.0) as f32,
        err2d_px: (e2 / nf) as f32,
        pck150: pck as f32 / (n * NUM_JOINTS) as f32,
        per_frame_index: idx,
        per_frame_rel_mm: per,
        per_frame_pa_mm: per_pa,
        per_joint_rel_mm: joint_rel.map(|v| (v / nf) as f32),
        per_joint_pa_mm: joint_pa.map(|v| (v / nf) as f32),
        per_joint_depth_sign_wrong: std::array::from_fn(|j| share(sign_wrong[j], sign_seen[j])),
        limb_depth_sign_wrong: share(
            limb_joints().map(|j| sign_wrong[j]).sum(),
            limb_joints().map(|j| sign_seen[j]).sum(),
        ),
    })
}

/// How far two tracks of the same frames are apart.
#[derive(Debug, Clone)]
pub struct CompareReport {
    pub frames: usize,
    /// Mean and largest per-frame mean joint distance, mm.
    pub mean_mm: f32,
    pub max_mm: f32,
    /// Frames from the start over which the tracks stay within 10 mm.
    pub agree_frames: usize,
    /// The mean with both skeletons' pelvises put together (the poses
    /// without the depth along the viewing ray, which one camera
    /// determines least), mm.
    pub rel_mean_mm: f32,
}

/// Compares two tracks (`poses.json`) frame by frame: the mean distance
/// between their joints (e.g. the GPU and the CPU backend's tracks).
pub fn compare(a: &PosesFile, b: &PosesFile) -> Result<CompareReport> {
    // Frames matched by their video frame index.
    let (ja, jb): (Vec<[Vec3; NUM_JOINTS]>, Vec<[Vec3; NUM_JOINTS]>) = a
        .frames
        .iter()
        .filter_map(|f| {
            let g = b.frames.iter().find(|g| g.index == f.index)?;
            Some((f.joints3d_m().map(|j| j * 1000.0), g.joints3d_m().map(|j| j * 1000.0)))
        })
        .unzip();
    let n = ja.len();
    if n == 0 {
        return Err(Error::Invalid("the two tracks have no video frame index in common".into()));
    }
    let per: Vec<f32> =
        (0..n).map(|k| (0..NUM_JOINTS).map(|q| ja[k][q].distance(jb[k][q])).sum::<f32>() / NUM_JOINTS as f32).collect();
    let rel: f32 = (0..n).map(|k| root_aligned_mpjpe(&ja[k], &jb[k])).sum();
    Ok(CompareReport {
        rel_mean_mm: rel / n as f32,
        frames: n,
        mean_mm: per.iter().sum::<f32>() / n as f32,
        max_mm: per.iter().copied().fold(0.0, f32::max),
        agree_frames: per.iter().take_while(|d| **d <= 10.0).count(),
    })
}

/// How far a track's joints lie in the image from a detector's keypoints
/// (where there is no 3D truth: most real footage), frame by frame.
#[derive(Debug, Clone)]
pub struct KeypointReport {
    /// Frames compared: those of the track where the keypoints have at
    /// least one joint at [`KEYPOINT_MIN_CONFIDENCE`].
    pub frames: usize,
    /// The mean over frames of each frame's mean joint distance, pixels.
    pub err2d_px: f32,
    /// The same over the first and the last third of the frames compared
    /// (a track that loses the person ends far off).
    pub first_third_px: f32,
    pub last_third_px: f32,
    /// The farthest frame's mean distance, and its video frame index.
    pub worst_px: f32,
    pub worst_index: usize,
    /// Per joint, the mean distance over the frames where it counted.
    pub per_joint_px: [f32; NUM_JOINTS],
}

/// The confidence from which a keypoint counts in [`against_keypoints`].
pub const KEYPOINT_MIN_CONFIDENCE: f32 = 0.5;

/// A track's joints in its own pixels (`joints2d_px`) against keypoints
/// in the same frames' pixels, matched by video frame index.
pub fn against_keypoints(track: &PosesFile, kp: &crate::formats::keypoints::Keypoints) -> Result<KeypointReport> {
    let mut per = Vec::new();
    let (mut sum_j, mut n_j) = ([0.0f32; NUM_JOINTS], [0usize; NUM_JOINTS]);
    for f in &track.frames {
        let k = kp.at(f.index);
        let (mut s, mut n) = (0.0f32, 0usize);
        for j in 0..NUM_JOINTS {
            let Some([u, v]) = f.joints2d_px.get(j).copied().flatten() else { continue };
            if k.confidence[j] < KEYPOINT_MIN_CONFIDENCE {
                continue;
            }
            let d = glam::Vec2::new(u, v).distance(k.joints[j]);
            (s, n) = (s + d, n + 1);
            sum_j[j] += d;
            n_j[j] += 1;
        }
        if n > 0 {
            per.push((f.index, s / n as f32));
        }
    }
    if per.is_empty() {
        return Err(Error::Invalid(
            "the track and the keypoints have no video frame in common with a confident keypoint".into(),
        ));
    }
    let mean =
        |xs: &[(usize, f32)]| if xs.is_empty() { 0.0 } else { xs.iter().map(|x| x.1).sum::<f32>() / xs.len() as f32 };
    let third = per.len().div_ceil(3);
    let worst = per.iter().copied().fold((0, f32::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    Ok(KeypointReport {
        frames: per.len(),
        err2d_px: mean(&per),
        first_third_px: mean(&per[..third]),
        last_third_px: mean(&per[per.len() - third..]),
        worst_px: worst.1,
        worst_index: worst.0,
        per_joint_px: std::array::from_fn(|j| if n_j[j] == 0 { f32::NAN } else { sum_j[j] / n_j[j] as f32 }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jitter_and_length_change_are_measured_as_defined() {
        // Joints moving at constant velocity (and the root with them): no acceleration.
        let base: [Vec3; NUM_JOINTS] = std::array::from_fn(|j| Vec3::new(0.1 * j as f32, 1.0, 0.0));
        let steady: Vec<[Vec3; NUM_JOINTS]> =
            (0..5).map(|t| base.map(|p| p + Vec3::new(0.0, 0.0, 0.01 * t as f32))).collect();
        assert!(root_relative_acceleration_mm(&steady) < 1e-3);
        // One joint 1 cm off in the middle frame of three: |+1 −2·… | = 20 mm for it, 0 for the 13 others.
        let mut bumped = vec![base; 3];
        bumped[1][5].x += 0.01;
        let a = root_relative_acceleration_mm(&bumped);
        assert!((a - 20.0 / 14.0).abs() < 1e-3, "{a}");
        // A rigid skeleton keeps its lengths; one stretched in one frame of two does not.
        assert!(limb_length_cv_pct(&steady) < 1e-3);
        let mut stretched = vec![base; 2];
        for p in stretched[1].iter_mut() {
            *p *= 1.1;
        }
        let cv = limb_length_cv_pct(&stretched);
        assert!((cv - 100.0 * 0.05 / 1.05).abs() < 0.01, "{cv}");
    }

    #[test]
    fn a_forearm_mirrored_in_depth_is_counted_as_its_wrists_wrong_sign_and_nothing_else() {
        use crate::body::joint::{L_ELBOW, L_WRIST, R_WRIST};
        use crate::formats::{PoseFrame, TruthFrame};
        let shape = crate::body::BodyShape::default();
        let pose = crate::body::rest_pose(Vec3::new(0.0, 0.95, 0.0));
        let cam =
            crate::camera::PinholeCamera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 1.0, 0.0), 800.0, 640, 480);
        let toward = (cam.center() - Vec3::new(0.0, 1.0, 0.0)).normalize();
        // The truth reaches towards the camera: its left wrist 0.2 m nearer than its elbow.
        let mut joints = crate::body::forward_kinematics(&shape, &pose).joints;
        joints[L_WRIST] = joints[L_ELBOW] + Vec3::new(0.0, -0.15, 0.0) + toward * 0.2;
        // The estimate: the same forearm mirrored in depth about the elbow.
        let mut mirrored = joints;
        mirrored[L_WRIST] = joints[L_ELBOW] + Vec3::new(0.0, -0.15, 0.0) - toward * 0.2;
        let mm = |j: &[Vec3; NUM_JOINTS]| j.iter().map(|p| (*p * 1000.0).to_array()).collect::<Vec<_>>();
        let frames = 3;
        let truth = Truth {
            fps: 30.0,
            width: 640,
            height: 480,
            camera: cam,
            joint_names: crate::body::JOINT_NAMES.iter().map(|n| n.to_string()).collect(),
            shape: shape.clone(),
            motion: String::new(),
            background: String::new(),
            seed: 0,
            frames: (0..frames)
                .map(|index| TruthFrame {
                    index,
                    joints3d_mm: mm(&joints),
                    joints2d_px: joints.iter().map(|p| cam.project(*p).map_or([0.0; 2], |q| [q.x, q.y])).collect(),
                    visible: vec![true; NUM_JOINTS],
                    pose: pose.to_vec(),
                    camera: cam,
                })
                .collect(),
        };
        let track = |j: [Vec3; NUM_JOINTS]| PosesFile {
            fps: 30.0,
            joint_names: truth.joint_names.clone(),
            backend: "cpu".into(),
            particles: 0,
            shape: None,
            frames: (0..frames)
                .map(|index| PoseFrame {
                    joints3d_mm: mm(&j),
                    joints2d_px: j.iter().map(|p| cam.project(*p).map(|q| [q.x, q.y])).collect(),
                    ..PoseFrame::of_pose(index, &shape, &pose, |_| None)
                })
                .collect(),
        };
        let right = evaluate(&truth, &track(joints)).unwrap();
        assert_eq!(right.limb_depth_sign_wrong, Some(0.0));
        let wrong = evaluate(&truth, &track(mirrored)).unwrap();
        assert_eq!(wrong.per_joint_depth_sign_wrong[L_WRIST], Some(1.0));
        for j in 1..NUM_JOINTS {
            if j != L_WRIST {
                assert!(matches!(wrong.per_joint_depth_sign_wrong[j], None | Some(0.0)), "joint {j}");
            }
        }
        // The right wrist hangs level with its elbow in depth: not counted.
        assert_eq!(wrong.per_joint_depth_sign_wrong[R_WRIST], None);
        let counted = limb_joints().filter(|&j| wrong.per_joint_depth_sign_wrong[j].is_some()).count();
        let limbs = wrong.limb_depth_sign_wrong.expect("the left wrist counts");
        assert!((limbs - 1.0 / counted as f32).abs() < 1e-6, "{limbs} over {counted} limb joints counted");
    }
}
