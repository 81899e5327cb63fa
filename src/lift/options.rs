//! What a lifting is asked for and what it gives: the scale rule, the options, the result.

use super::Frame2d;
use crate::body::{BodyShape, Pose, NUM_JOINTS};
use glam::Vec3;

/// How the scale s is taken from the per-segment bounds `s_i = |Δp_i| / len_i` (eq. 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleRule {
    /// Lao et al. eq. 4: the median of the eight bounds. Each bound is
    /// `s·cos(tilt_i)`, so the median underestimates s.
    Median,
    /// The tightest bound: the largest `s_i` (exact as soon as one segment
    /// lies in the image plane), the default.
    Max,
}

/// Options of lifting.
#[derive(Debug, Clone)]
pub struct LiftOptions {
    /// Segment lengths (and the pose's body).
    pub shape: BodyShape,
    pub scale_rule: ScaleRule,
    /// Frames over which the scale is taken as constant (its bound's
    /// running maximum over ±window frames); 0 for frame by frame.
    pub scale_window: usize,
    /// Key frames every K frames, eq. 5 between them (1: every frame lifted).
    pub keyframe_step: usize,
    /// Smoothing of every joint's trajectory: half-width of a [1 2 1]-style
    /// binomial filter in frames (0 for none).
    pub smooth: usize,
    /// Signs forced per frame and segment (+1 child farther from the camera, −1 nearer), e.g. the truth's.
    pub sign_hint: Option<Vec<[i8; NUM_JOINTS]>>,
    /// A learned pose distribution to score sign hypotheses by (instead of
    /// the generic pull toward unsplayed poses).
    pub pose_prior: Option<crate::prior::PosePrior>,
    /// With a pose prior: rounds of adapting it to the sequence (the signs
    /// chosen; the prior re-estimated from the poses of the frames whose
    /// signs were clear, pooled with the learned one; the signs chosen
    /// again), until the signs no longer change. 0 keeps the learned prior
    /// as it is.
    pub adapt_rounds: usize,
}

/// Weight of the learned pose prior against the sequence's own poses when
/// it is adapted, in frames.
pub(crate) const ADAPT_PSEUDO_FRAMES: f32 = 10.0;

impl Default for LiftOptions {
    fn default() -> Self {
        LiftOptions {
            shape: BodyShape::default(),
            scale_rule: ScaleRule::Max,
            scale_window: 15,
            keyframe_step: 1,
            smooth: 0,
            sign_hint: None,
            pose_prior: None,
            adapt_rounds: 5,
        }
    }
}

/// The result of lifting one sequence.
#[derive(Debug, Clone)]
pub struct Lifted {
    /// 3D joints per frame, metres, camera axes, y up.
    pub joints: Vec<[Vec3; NUM_JOINTS]>,
    /// The sillywalk pose of each frame (through retargeting).
    pub poses: Vec<Pose>,
    /// Scale (pixels per metre) per frame.
    pub scale: Vec<f32>,
    /// Depth sign chosen per frame and segment (index = child joint; +1 child farther).
    pub signs: Vec<[i8; NUM_JOINTS]>,
    /// Frames where some sign could not be told from validity or the previous frame.
    pub ambiguous: Vec<bool>,
    /// Segments whose eq. 2 came out negative (projected longer than the segment allows), clamped to 0.
    pub clamped: usize,
    /// Rounds the pose prior was adapted to the sequence (0: none).
    pub adapt_rounds: usize,
}

impl Lifted {
    /// A lifting's poses.json: the lifted joints, the 2D they came from.
    pub fn to_poses_file(&self, frames: &[Frame2d], shape: &BodyShape, fps: f32) -> crate::formats::PosesFile {
        let frames = self
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| crate::formats::PoseFrame {
                index: k,
                joints3d_mm: j.iter().map(|p| (*p * 1000.0).to_array()).collect(),
                joints2d_px: frames[k].joints.iter().map(|p| Some([p.x, p.y])).collect(),
                pose: self.poses[k].to_vec(),
                scale_px_per_m: Some(self.scale[k]),
                depth_signs: Some(self.signs[k].to_vec()),
                ambiguous: Some(self.ambiguous[k]),
                ..crate::formats::PoseFrame::of_pose(k, shape, &self.poses[k], |_| None)
            })
            .collect();
        crate::formats::PosesFile {
            fps,
            joint_names: crate::body::JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
            backend: "lift".into(),
            particles: 0,
            shape: Some(shape.clone()),
            frames,
        }
    }
}
