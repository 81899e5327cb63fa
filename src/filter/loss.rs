//! Loss: where the filter's estimate has left the person, judged online
//! from what the frame says (its keypoints, else its image), so that the
//! tracker can count it honestly and start again from the keypoints.
//!
//! A frame's estimate is judged
//! - lost where every particle was impossible (no finite log-likelihood),
//!   or fewer than half of its joints project into the image, or the frame
//!   has keypoints enough to judge by
//!   ([`MIN_FIT_KEYPOINTS`](crate::lift::MIN_FIT_KEYPOINTS)) and the
//!   estimate's joints lie, at their median, further from them than
//!   [`LOST_FRACTION`] of the keypoints' extent (the diagonal of their
//!   box). A wrong depth sign moves no joint in the image and a swapped or
//!   stray keypoint moves the median little; a collapse moves them all;
//! - on the person where the keypoints say so;
//! - unjudged where the frame has no keypoints enough (the image alone).
//!   The image term is no judge: measured on a 600-frame rendered walk
//!   tracked from the image alone, the drifting estimate (off the person by
//!   the keypoint test in 80% of the frames) scored higher on the image
//!   cues (median 95) than a track from keypoints that stayed on the person
//!   scored there (27): the learned likelihood's peak is not on the person
//!   often enough to tell.

use crate::body::NUM_JOINTS;
use crate::formats::Frame2d;
use glam::Vec2;

/// The median keypoint miss, over the keypoints' extent, past which a frame is lost.
pub const LOST_FRACTION: f32 = 0.1;

/// How far projected joints miss a frame's keypoints: the median distance
/// over the keypoints given (confidence above zero), divided by the
/// diagonal of their bounding box; `None` where fewer than
/// [`MIN_FIT_KEYPOINTS`](crate::lift::MIN_FIT_KEYPOINTS) are given. A joint
/// behind the camera (`None`) misses by the box's diagonal.
pub fn keypoint_miss(kp: &Frame2d, joints: &[Option<Vec2>; NUM_JOINTS]) -> Option<f32> {
    let given: Vec<usize> = (0..NUM_JOINTS).filter(|&j| kp.confidence[j] > 0.0).collect();
    if given.len() < crate::lift::MIN_FIT_KEYPOINTS {
        return None;
    }
    let (mut lo, mut hi) = (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN));
    for &j in &given {
        lo = lo.min(kp.joints[j]);
        hi = hi.max(kp.joints[j]);
    }
    let extent = lo.distance(hi).max(1.0);
    let mut d: Vec<f32> =
        given.iter().map(|&j| joints[j].map_or(extent, |p| p.distance(kp.joints[j])).min(1e6)).collect();
    d.sort_by(f32::total_cmp);
    let m = d.len() / 2;
    let median = if d.len() % 2 == 1 { d[m] } else { 0.5 * (d[m - 1] + d[m]) };
    Some(median / extent)
}

/// The fraction of joints that project inside a `w`×`h` image.
pub fn in_view(joints: &[Option<Vec2>; NUM_JOINTS], w: u32, h: u32) -> f32 {
    let inside = joints
        .iter()
        .filter(|p| p.is_some_and(|p| p.x >= 0.0 && p.y >= 0.0 && p.x < w as f32 && p.y < h as f32))
        .count();
    inside as f32 / NUM_JOINTS as f32
}

/// What a frame's evidence says of its estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    OnPerson,
    Lost,
    /// No keypoints to judge by.
    Unjudged,
}

/// Judges one frame's estimate (see the module's doc): `impossible` where
/// every particle was, `joints` its projected joints, `keypoints` the
/// frame's where given, the image `w`×`h`.
pub fn judge(
    impossible: bool,
    joints: &[Option<Vec2>; NUM_JOINTS],
    keypoints: Option<&Frame2d>,
    w: u32,
    h: u32,
) -> Verdict {
    if impossible || in_view(joints, w, h) < 0.5 {
        return Verdict::Lost;
    }
    match keypoints.and_then(|kp| keypoint_miss(kp, joints)) {
        Some(m) if m <= LOST_FRACTION => Verdict::OnPerson,
        Some(_) => Verdict::Lost,
        None => Verdict::Unjudged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(points: [Vec2; NUM_JOINTS]) -> Frame2d {
        Frame2d { joints: points, confidence: [1.0; NUM_JOINTS] }
    }

    #[test]
    fn a_collapse_is_lost_a_stray_keypoint_is_not() {
        // A 300 px tall figure: joints down a line with a little spread.
        let pts: [Vec2; NUM_JOINTS] = std::array::from_fn(|j| Vec2::new(100.0 + 5.0 * j as f32, 20.0 * j as f32));
        let kp = frame(pts);
        let on = pts.map(Some);
        assert!(keypoint_miss(&kp, &on).unwrap() < 1e-6);
        // Three joints wildly wrong (swaps, a bystander): the median holds.
        let mut stray = on;
        for j in [3, 7, 11] {
            stray[j] = Some(pts[j] + Vec2::new(200.0, 0.0));
        }
        assert_eq!(judge(false, &stray, Some(&kp), 640, 480), Verdict::OnPerson);
        // The whole body 60 px off (a fifth of its size): lost.
        let off = pts.map(|p| Some(p + Vec2::new(60.0, 0.0)));
        assert!(keypoint_miss(&kp, &off).unwrap() > LOST_FRACTION);
        assert_eq!(judge(false, &off, Some(&kp), 640, 480), Verdict::Lost);
        // Without keypoints: unjudged, unless it has left the image or every particle was impossible.
        assert_eq!(judge(false, &off, None, 640, 480), Verdict::Unjudged);
        assert_eq!(judge(true, &on, Some(&kp), 640, 480), Verdict::Lost);
        let away = pts.map(|p| Some(p + Vec2::new(700.0, 0.0)));
        assert_eq!(judge(false, &away, None, 640, 480), Verdict::Lost);
        // Too few keypoints to judge by.
        let mut few = kp;
        few.confidence[5..].fill(0.0);
        assert!(keypoint_miss(&few, &off).is_none());
    }
}
