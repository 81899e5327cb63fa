//! A learned distribution of body parts' configurations: for the torso with
//! the head, each arm and each leg, the nearest configuration of real
//! motion capture (mirrored left for right as well), so that a hypothesis
//! can be scored by how far each part lies from anything people do. The
//! fit weighs its depth-sign hypotheses by it: a limb mirrored through the
//! image plane reprojects as well as the real one, but an arm reaching back
//! behind the shoulder, a thigh swung behind the body while the knee bends
//! forward, a trunk leaning back over the heels are far from the capture.
//!
//! By part rather than whole poses: capture of a few clips has seen each arm
//! in most of its places, but not each arm in every place beside each leg in
//! every other (a dance nobody captured is made of arm and leg configurations
//! somebody did capture).

use crate::body::{forward_kinematics, joint as J, BodyShape, Pose, Skeleton};
use crate::error::{read_text, write_atomic, Error, Result};
use crate::mocap::{retarget, Clip};
use crate::prior::kdtree::KdTree;
use glam::Mat3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The parts: torso with head, left arm, right arm, left leg, right leg.
pub const NUM_PARTS: usize = 5;
/// Names of the parts, in order.
pub const PART_NAMES: [&str; NUM_PARTS] = ["torso", "l_arm", "r_arm", "l_leg", "r_leg"];
/// Coordinates of a part's configuration: two joints, three coordinates each.
pub const PART_DIM: usize = 6;
/// Frames per second the capture is sampled at (denser is near-duplicates).
pub const SAMPLE_FPS: f32 = 30.0;

/// Version of the pose-parts file.
pub const POSE_PARTS_VERSION: u32 = 1;

/// A part's configuration: its two distal joints relative to its base joint,
/// in its base's frame (the pelvis for the torso and legs, the torso for the
/// arms), in statures. Left is +x in both frames.
fn part_features(sk: &Skeleton, stature: f32, part: usize) -> [f32; PART_DIM] {
    let torso = sk.limb_frames[crate::body::limb::TORSO];
    let (frame, base, a, b): (Mat3, usize, usize, usize) = match part {
        0 => (sk.root, J::PELVIS, J::THORAX, J::HEAD),
        1 => (torso, J::L_SHOULDER, J::L_ELBOW, J::L_WRIST),
        2 => (torso, J::R_SHOULDER, J::R_ELBOW, J::R_WRIST),
        3 => (sk.root, J::L_HIP, J::L_KNEE, J::L_ANKLE),
        _ => (sk.root, J::R_HIP, J::R_KNEE, J::R_ANKLE),
    };
    let inv = frame.transpose();
    let p = inv * (sk.joints[a] - sk.joints[base]) / stature;
    let q = inv * (sk.joints[b] - sk.joints[base]) / stature;
    [p.x, p.y, p.z, q.x, q.y, q.z]
}

/// The same configuration seen in a mirror (left for right): x negated.
fn mirrored(f: [f32; PART_DIM]) -> [f32; PART_DIM] {
    [-f[0], f[1], f[2], -f[3], f[4], f[5]]
}

/// The part a part's mirror image belongs to.
const MIRROR_PART: [usize; NUM_PARTS] = [0, 2, 1, 4, 3];

/// The learned parts: every configuration seen, per part, and the scale of
/// a new person's distance to the nearest (from capture held out).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PoseParts {
    pub format_version: u32,
    /// The motion files learned from.
    pub trained_on: Vec<String>,
    /// Per part, the configurations, [`PART_DIM`] numbers each.
    pub examples: Vec<Vec<f32>>,
    /// Per part, the root-mean-square distance of held-out capture to its
    /// nearest configuration (statures): the scale of the cost.
    pub scale: Vec<f32>,
    #[serde(skip)]
    trees: Vec<KdTree>,
}

impl PartialEq for PoseParts {
    fn eq(&self, o: &Self) -> bool {
        self.trained_on == o.trained_on && self.examples == o.examples && self.scale == o.scale
    }
}

/// Every part's configurations of a clip's frames, sampled at [`SAMPLE_FPS`], with their mirror images.
fn clip_features(clip: &Clip) -> Result<Vec<Vec<f32>>> {
    let r = retarget::retarget(clip, None)?;
    let step = (clip.fps / SAMPLE_FPS).round().max(1.0) as usize;
    let stature = r.shape.stature();
    let mut out = vec![Vec::new(); NUM_PARTS];
    for pose in r.poses.iter().step_by(step) {
        let sk = forward_kinematics(&r.shape, pose);
        for part in 0..NUM_PARTS {
            let f = part_features(&sk, stature, part);
            out[part].extend_from_slice(&f);
            out[MIRROR_PART[part]].extend_from_slice(&mirrored(f));
        }
    }
    Ok(out)
}

/// Squared distance from `q` to the nearest of `points` (flat, [`PART_DIM`] a point):
/// through its tree where built (parts deserialized other than by `read` have none).
fn nearest_sq(tree: Option<&KdTree>, points: &[f32], q: &[f32; PART_DIM]) -> f32 {
    match tree {
        Some(t) => t.knn(q, 1, None).first().map(|x| x.0).unwrap_or(f32::INFINITY),
        None => points
            .chunks_exact(PART_DIM)
            .map(|p| p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum::<f32>())
            .fold(f32::INFINITY, f32::min),
    }
}

impl PoseParts {
    /// Learns the parts from clips: their configurations, and the cost's
    /// scale from each clip's distances to the other clips' (leave one
    /// clip out), so that the scale is that of motion not captured.
    pub fn learn(clips: &[Clip]) -> Result<PoseParts> {
        if clips.len() < 2 {
            return Err(Error::Invalid("the pose parts need at least two clips (one held out at a time)".into()));
        }
        let per_clip: Vec<Vec<Vec<f32>>> = clips.iter().map(clip_features).collect::<Result<_>>()?;
        if let Some(c) = per_clip.iter().position(|f| f[0].is_empty()) {
            return Err(Error::file(&clips[c].path, "has no frames to learn the pose parts from"));
        }
        let mut scale = vec![0.0f32; NUM_PARTS];
        for part in 0..NUM_PARTS {
            let (mut sum, mut n) = (0.0f64, 0usize);
            for (c, own) in per_clip.iter().enumerate() {
                let others: Vec<f32> =
                    per_clip.iter().enumerate().filter(|(k, _)| *k != c).flat_map(|(_, f)| f[part].clone()).collect();
                let tree = KdTree::build(others.clone(), PART_DIM);
                for q in own[part].chunks_exact(PART_DIM) {
                    let q: [f32; PART_DIM] = std::array::from_fn(|i| q[i]);
                    sum += nearest_sq(Some(&tree), &others, &q) as f64;
                    n += 1;
                }
            }
            scale[part] = ((sum / n.max(1) as f64).sqrt() as f32).max(MIN_SCALE);
        }
        // Stored to a tenth of a millimetre on a 1.75 m body.
        let round = |v: f32| (v * 1e4).round() / 1e4;
        let examples =
            (0..NUM_PARTS).map(|p| per_clip.iter().flat_map(|f| f[p].iter().map(|v| round(*v))).collect()).collect();
        let trained_on = clips.iter().map(|c| c.path.display().to_string()).collect();
        let mut out = PoseParts { format_version: POSE_PARTS_VERSION, trained_on, examples, scale, trees: Vec::new() };
        out.build_trees();
        Ok(out)
    }

    fn build_trees(&mut self) {
        self.trees = self.examples.iter().map(|e| KdTree::build(e.clone(), PART_DIM)).collect();
    }

    /// Reads and checks a pose-parts file (`sillywalk learn pose-parts`).
    pub fn read(path: &Path) -> Result<PoseParts> {
        let text = read_text(path)?;
        let p: PoseParts =
            serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a pose-parts file: {e}")))?;
        p.validated().map_err(|e| Error::file(path, e))
    }

    /// Writes the parts as JSON, atomically, after checking them.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.clone().validated().map_err(|e| Error::file(path, e))?;
        let s = serde_json::to_string(self).map_err(|e| Error::file(path, e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }

    /// Checks the parts, and builds their search trees.
    fn validated(mut self) -> std::result::Result<PoseParts, String> {
        if self.format_version != POSE_PARTS_VERSION {
            return Err(format!("format_version {}, this build reads {POSE_PARTS_VERSION}", self.format_version));
        }
        if self.examples.len() != NUM_PARTS || self.scale.len() != NUM_PARTS {
            return Err(format!("parts: {NUM_PARTS} example lists and scales needed"));
        }
        for (p, e) in self.examples.iter().enumerate() {
            if e.is_empty() || e.len() % PART_DIM != 0 {
                return Err(format!("parts: {}'s examples are not a whole number of {PART_DIM}", PART_NAMES[p]));
            }
            if e.iter().any(|v| !(v.is_finite() && v.abs() <= 10.0)) {
                return Err(format!("parts: {}'s examples are not finite numbers up to 10", PART_NAMES[p]));
            }
        }
        if self.scale.iter().any(|s| !(s.is_finite() && *s >= MIN_SCALE && *s <= 10.0)) {
            return Err(format!("parts: scales not numbers from {MIN_SCALE} to 10"));
        }
        self.build_trees();
        Ok(self)
    }

    /// The cost of a pose of `shape`: Σ over parts of ½ (d / scale)², d the
    /// part's distance to its nearest configuration in statures.
    pub fn cost(&self, shape: &BodyShape, pose: &Pose) -> f32 {
        let sk = forward_kinematics(shape, pose);
        let stature = shape.stature();
        (0..NUM_PARTS).map(|part| self.part_cost(&sk, stature, part)).sum()
    }

    /// One part's share of [`PoseParts::cost`] (`part` indexes [`PART_NAMES`]) for a skeleton of `stature`.
    pub fn part_cost(&self, sk: &Skeleton, stature: f32, part: usize) -> f32 {
        let q = part_features(sk, stature, part);
        let d2 = nearest_sq(self.trees.get(part), &self.examples[part], &q);
        0.5 * d2 / (self.scale[part] * self.scale[part])
    }
}

/// The smallest cost scale, statures (a centimetre and a half on a 1.75 m body).
pub const MIN_SCALE: f32 = 0.01;

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn an_arm_reaching_forward_is_likelier_than_its_mirror_image_behind_the_back() {
        // The bundled parts (learned from walks, turns, a run, jumps, a
        // dance, a kick, a punch, a spin): an arm raised 80° forward (as a
        // punch does) and the same arm mirrored through the body's frontal
        // plane, raised 80° backward (as nobody does), project alike from
        // the side; the parts tell them apart.
        let parts = PoseParts::read(&crate::assets::pose_parts()).unwrap();
        let shape = BodyShape::from_stature(1.75);
        let at = |swing_x: f32| {
            let mut p = crate::body::rest_pose(Vec3::ZERO);
            p[crate::body::Dof::LShoulderSwingX as usize] = swing_x;
            parts.cost(&shape, &p)
        };
        let (rest, forward, backward) = (at(0.0), at(-1.4), at(1.4));
        assert!(rest < 5.0, "rest {rest}");
        // The mirror image at least e⁴ (55) times less likely.
        assert!(backward > forward + 4.0, "forward {forward}, backward {backward}");
        // Written and read back, the same parts.
        let path = std::env::temp_dir().join(format!("sillywalk-parts-{}.json", std::process::id()));
        parts.write(&path).unwrap();
        let back = PoseParts::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(back, parts);
        assert!((back.cost(&shape, &crate::body::rest_pose(Vec3::ZERO)) - rest).abs() < 1e-3);
    }

    #[test]
    fn a_mirror_image_is_the_other_sides_configuration() {
        let shape = BodyShape::from_stature(1.75);
        let sk = forward_kinematics(&shape, &crate::body::rest_pose(Vec3::ZERO));
        for part in 0..NUM_PARTS {
            let f = mirrored(part_features(&sk, 1.75, part));
            let g = part_features(&sk, 1.75, MIRROR_PART[part]);
            for (a, b) in f.iter().zip(&g) {
                assert!((a - b).abs() < 1e-5, "part {part}: {f:?} vs {g:?}");
            }
        }
    }
}
