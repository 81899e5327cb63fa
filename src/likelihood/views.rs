//! Limbs as the image sees them: projected outlines and axes, the sample points along a line, the border fade and the occlusion between limbs.

use crate::body::{self, BodyShape, Pose, LIMB_JOINTS, NUM_LIMBS};
use crate::camera::{silhouette, Cone, PinholeCamera};
use crate::cues::FrameCues;
use glam::{Vec2, Vec3};

/// One frame as the likelihood sees it: its cues, the previous frame's
/// (for the motion cue) and the cameras.
pub struct FrameObs<'a> {
    pub cues: &'a FrameCues,
    /// The frame's 2D keypoints of the subject (in the frame's pixels), if any.
    pub keypoints: Option<&'a crate::formats::Frame2d>,
    /// Its nose, toes and heels (in the frame's pixels), where the keypoints have them.
    pub face_feet: Option<&'a crate::formats::keypoints::FaceFeet>,
    pub prev: Option<&'a FrameCues>,
    pub camera: PinholeCamera,
    pub prev_camera: PinholeCamera,
    /// Whether the image cues (edge, ridge, motion) are weighed on this
    /// frame; `false` leaves it to its keypoints (`track --cues auto`).
    pub image_cues: bool,
}

impl<'a> FrameObs<'a> {
    /// A frame seen through `camera` (the previous frame through the same),
    /// its image cues alone: no keypoints.
    pub fn image_only(cues: &'a FrameCues, prev: Option<&'a FrameCues>, camera: PinholeCamera) -> FrameObs<'a> {
        FrameObs { cues, keypoints: None, face_feet: None, prev, camera, prev_camera: camera, image_cues: true }
    }
}

/// Near plane: limbs with an end closer to the camera than this are left out.
pub const NEAR_M: f32 = 0.05;

/// A limb in the camera frame, projected.
#[derive(Debug, Clone, Copy)]
pub struct LimbView {
    /// End points in camera coordinates.
    pub a: Vec3,
    pub b: Vec3,
    pub pa: Vec2,
    pub pb: Vec2,
    pub ra: f32,
    pub rb: f32,
    /// The two boundary lines (zero-length when there are none).
    pub lines: [(Vec2, Vec2); 2],
    /// √(1 − c²): how much outline the limb shows (0 end-on).
    pub side: f32,
    /// Both ends in front of the near plane.
    pub valid: bool,
    /// Where the limb can hide anything: its axis' bounding box grown by
    /// its largest projected radius + ½ px, and its nearest depth. Outside
    /// these the occlusion term is exactly zero, so tests can stop early.
    pub reach_min: Vec2,
    pub reach_max: Vec2,
    pub z_min: f32,
}

/// The projected limbs of a pose.
pub fn limb_views(shape: &BodyShape, pose: &Pose, cam: &PinholeCamera) -> [LimbView; NUM_LIMBS] {
    let sk = body::forward_kinematics(shape, pose);
    let project = |p: Vec3| Vec2::new(cam.fx * p.x / p.z + cam.cx, cam.fy * p.y / p.z + cam.cy);
    std::array::from_fn(|l| {
        let LimbAxis { a, b, valid } = limb_axis(&sk, cam, l);
        let (ra, rb) = (shape.radii[l][0], shape.radii[l][1]);
        if !valid {
            let z = Vec2::ZERO;
            return LimbView {
                a,
                b,
                pa: z,
                pb: z,
                ra,
                rb,
                lines: [(z, z); 2],
                side: 0.0,
                valid,
                reach_min: z,
                reach_max: z,
                z_min: 0.0,
            };
        }
        let cone = Cone { a, b, ra, rb };
        // In camera coordinates the camera centre is the origin, so w = a.
        let (gens, c) = silhouette(&cone, a, ra);
        let side = (1.0 - c * c).max(0.0).sqrt();
        let lines = match gens {
            Some(g) if g.iter().all(|(p, q)| p.z > NEAR_M && q.z > NEAR_M) => g.map(|(p, q)| (project(p), project(q))),
            _ => [(Vec2::ZERO, Vec2::ZERO); 2],
        };
        let (pa, pb) = (project(a), project(b));
        let z_min = a.z.min(b.z);
        let grow = Vec2::splat(ra.max(rb) * cam.fx / z_min + 0.5);
        LimbView {
            a,
            b,
            pa,
            pb,
            ra,
            rb,
            lines,
            side,
            valid,
            reach_min: pa.min(pb) - grow,
            reach_max: pa.max(pb) + grow,
            z_min,
        }
    })
}

/// A limb's axis in the camera frame: what the motion cue needs of the
/// previous frame's pose ([`LimbView`]'s `a`, `b` and `valid`, to the bit,
/// without its outline).
#[derive(Debug, Clone, Copy)]
pub struct LimbAxis {
    pub a: Vec3,
    pub b: Vec3,
    pub valid: bool,
}

/// Limb `l`'s axis in the camera frame (both [`limb_views`] and [`limb_axes`] place it so).
fn limb_axis(sk: &body::Skeleton, cam: &PinholeCamera, l: usize) -> LimbAxis {
    let (ja, jb) = LIMB_JOINTS[l];
    let a = cam.to_camera(sk.joints[ja]);
    let b = cam.to_camera(sk.joints[jb]);
    LimbAxis { a, b, valid: a.z > NEAR_M && b.z > NEAR_M }
}

/// The limbs' axes of a pose, as [`limb_views`] places them.
pub fn limb_axes(shape: &BodyShape, pose: &Pose, cam: &PinholeCamera) -> [LimbAxis; NUM_LIMBS] {
    let sk = body::forward_kinematics(shape, pose);
    std::array::from_fn(|l| limb_axis(&sk, cam, l))
}

/// Sample points along a 2D line: `(fraction along it, weight)`. Points sit
/// at `(i + ½)·s` with spacing `s = max(spacing, len / max_points)`; the last,
/// partial one carries the fractional part of `len / s` as its weight and
/// moves with it, so the sum is continuous in the line's length.
pub fn line_samples(len: f32, spacing: f32, max_points: u32, out: &mut Vec<(f32, f32)>) {
    out.clear();
    if !(len > 1e-6) {
        return;
    }
    let s = spacing.max(len / max_points as f32);
    let n = len / s;
    let full = (n as u32).min(max_points); // n ≥ 0: the cast is its floor
    let frac = (n - full as f32).max(0.0);
    for i in 0..full {
        out.push(((i as f32 + 0.5) * s / len, 1.0));
    }
    if frac > 0.0 && full < max_points {
        out.push(((full as f32 + 0.5 * frac) * s / len, frac));
    }
}

/// Fade of a point near the image border: 0 beyond the outermost pixel
/// centres, 1 from 2 px inside them.
pub fn border_fade(u: f32, v: f32, w: u32, h: u32) -> f32 {
    let m = (u - 0.5).min(v - 0.5).min(w as f32 - 0.5 - u).min(h as f32 - 0.5 - v);
    (m * 0.5).clamp(0.0, 1.0)
}

/// How hidden a point of limb `l` at image point `p`, depth `z` is behind
/// the other limbs (those not sharing a joint with it): the largest, over
/// nearer limbs, of a 1 px soft step at the occluder's outline times a 3 cm
/// soft step in depth.
pub fn occlusion(views: &[LimbView; NUM_LIMBS], l: usize, p: Vec2, z: f32, cam: &PinholeCamera) -> f32 {
    occlusion_among(views, others(l), p, z, cam)
}

/// The limbs that share no joint with limb `l` (bit m for limb m): those
/// that may hide its points.
fn others(l: usize) -> u32 {
    let (la, lb) = LIMB_JOINTS[l];
    (0..NUM_LIMBS)
        .filter(|&m| {
            let (ma, mb) = LIMB_JOINTS[m];
            m != l && ma != la && ma != lb && mb != la && mb != lb
        })
        .fold(0, |acc, m| acc | 1 << m)
}

/// Of the limbs sharing no joint with limb `l`, those that may hide some
/// point of it in these views (bit m for limb m): [`occlusion`]'s early outs, taken once for the whole limb (the
/// bounding box of its outline and axis, its depth range) rather than at
/// each point, with a margin (1 px, 1 cm) beyond any rounding of a point
/// between them. [`occlusion_among`] with them is [`occlusion`], to the bit.
pub fn occluders(views: &[LimbView; NUM_LIMBS], l: usize) -> u32 {
    let v = &views[l];
    let ends = [v.pa, v.pb, v.lines[0].0, v.lines[0].1, v.lines[1].0, v.lines[1].1];
    let lo = ends.iter().fold(Vec2::splat(f32::INFINITY), |a, &e| a.min(e)) - Vec2::ONE;
    let hi = ends.iter().fold(Vec2::splat(f32::NEG_INFINITY), |a, &e| a.max(e)) + Vec2::ONE;
    let z_far = v.a.z.max(v.b.z) + 0.01;
    let mut mask = others(l);
    for (m, o) in views.iter().enumerate() {
        let apart = !o.valid
            || o.z_min >= z_far
            || hi.x < o.reach_min.x
            || hi.y < o.reach_min.y
            || lo.x > o.reach_max.x
            || lo.y > o.reach_max.y;
        if apart {
            mask &= !(1 << m);
        }
    }
    mask
}

/// [`occlusion`] over the limbs of `mask` only (bit m for limb m; a subset
/// of those sharing no joint with the point's limb).
pub fn occlusion_among(views: &[LimbView; NUM_LIMBS], mask: u32, p: Vec2, z: f32, cam: &PinholeCamera) -> f32 {
    let mut occ = 0.0f32;
    let mut bits = mask;
    while bits != 0 {
        let m = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let v = &views[m];
        if !v.valid {
            continue;
        }
        // Exact early outs: the occluder is wholly behind the point, or the
        // point is beyond its reach (both make `front` or `inside` zero).
        if v.z_min >= z || p.x < v.reach_min.x || p.y < v.reach_min.y || p.x > v.reach_max.x || p.y > v.reach_max.y {
            continue;
        }
        let d = v.pb - v.pa;
        let dd = d.dot(d);
        let t = if dd > 1e-9 { ((p - v.pa).dot(d) / dd).clamp(0.0, 1.0) } else { 0.0 };
        let q = v.pa + d * t;
        let dist = p.distance(q);
        let zm = v.a.z + t * (v.b.z - v.a.z);
        let r_px = (v.ra + t * (v.rb - v.ra)) * cam.fx / zm;
        let inside = (r_px - dist + 0.5).clamp(0.0, 1.0);
        let front = ((z - zm) / 0.03).clamp(0.0, 1.0);
        occ = occ.max(inside * front);
    }
    occ
}
