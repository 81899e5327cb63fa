//! The rendered person: ellipsoids with elliptical cross-sections (torso,
//! hips, neck, head, upper and lower limbs, hands, feet) ray-cast per
//! sub-pixel, textured from photographs, Lambert-shaded, antialiased by
//! 2×2 supersampling, self-occluding by depth. Deliberately not the
//! tracker's truncated cones.

use crate::body::{joint as J, limb as L, BodyShape, Skeleton, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::cues::GrayImage;
use glam::{Mat3, Vec3};
use rand::{Rng, RngExt};
use rayon::prelude::*;

/// What a part is dressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dress {
    Shirt,
    Trousers,
    Skin,
    Shoes,
}

/// One ellipsoid of the rendered body.
#[derive(Debug, Clone)]
pub struct Part {
    pub centre: Vec3,
    /// Columns: the part's axes (y along the limb).
    pub axes: Mat3,
    /// Semi-axes along the part's x, y, z.
    pub semi: Vec3,
    pub dress: Dress,
    /// Joints this part surrounds (for visibility tolerances).
    pub joints: [usize; 2],
}

impl Part {
    /// Nearest intersection parameter `t > 0` of the ray `o + t·d`, if any.
    pub fn hit(&self, o: Vec3, d: Vec3) -> Option<f32> {
        let inv = Vec3::ONE / self.semi;
        let lo = (self.axes.transpose() * (o - self.centre)) * inv;
        let ld = (self.axes.transpose() * d) * inv;
        let a = ld.dot(ld);
        let b = lo.dot(ld);
        let c = lo.dot(lo) - 1.0;
        let disc = b * b - a * c;
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        let t0 = (-b - sq) / a;
        let t1 = (-b + sq) / a;
        if t0 > 1e-6 {
            Some(t0)
        } else if t1 > 1e-6 {
            Some(t1)
        } else {
            None
        }
    }

    /// Unit-sphere coordinates of a world point on the surface.
    fn local(&self, p: Vec3) -> Vec3 {
        (self.axes.transpose() * (p - self.centre)) / self.semi
    }

    /// Outward surface normal at a world point on the surface.
    fn normal(&self, p: Vec3) -> Vec3 {
        let q = self.local(p) / self.semi;
        (self.axes * q).normalize_or(Vec3::Y)
    }

    fn bound_radius(&self) -> f32 {
        self.semi.max_element()
    }
}

/// A seeded actor: body proportions varied ±15%, clothing textures and
/// their brightness, and the light.
#[derive(Debug, Clone)]
pub struct Actor {
    /// Per-part scale of the cross-section semi-axes, in [0.85, 1.15].
    pub radius_scale: [f32; 16],
    /// Texture of each dress kind (index into the texture list), its crop offset, mean and contrast.
    pub dress: [(usize, f32, f32, f32, f32); 4],
    /// Direction toward the light.
    pub light: Vec3,
    pub ambient: f32,
}

impl Actor {
    /// Draws an actor from a seed's random stream.
    pub fn random(rng: &mut impl Rng, n_textures: usize) -> Self {
        let mut radius_scale = [1.0; 16];
        for r in radius_scale.iter_mut() {
            *r = 0.85 + 0.3 * rng.random::<f32>();
        }
        let mut dress = [(0, 0.0, 0.0, 0.5, 0.5); 4];
        for (k, d) in dress.iter_mut().enumerate() {
            let mean = match k {
                2 => 0.45 + 0.3 * rng.random::<f32>(), // skin
                3 => 0.1 + 0.2 * rng.random::<f32>(),  // shoes: dark
                _ => 0.2 + 0.6 * rng.random::<f32>(),
            };
            let contrast = if k >= 2 { 0.15 } else { 0.4 + 0.5 * rng.random::<f32>() };
            *d = (
                rng.random_range(0..n_textures.max(1)),
                1000.0 * rng.random::<f32>(),
                1000.0 * rng.random::<f32>(),
                mean,
                contrast,
            );
        }
        // Light from a random azimuth, 30–60° above the horizon.
        let az = std::f32::consts::TAU * rng.random::<f32>();
        let el = (30.0 + 30.0 * rng.random::<f32>()).to_radians();
        let light = Vec3::new(az.cos() * el.cos(), el.sin(), az.sin() * el.cos());
        Actor { radius_scale, dress, light, ambient: 0.45 + 0.15 * rng.random::<f32>() }
    }
}

fn part(a: Vec3, b: Vec3, frame: Mat3, cross: (f32, f32), extend: f32, dress: Dress, joints: [usize; 2]) -> Part {
    let len = a.distance(b);
    Part { centre: 0.5 * (a + b), axes: frame, semi: Vec3::new(cross.0, 0.5 * len + extend, cross.1), dress, joints }
}

/// The ellipsoids of one pose.
pub(crate) fn body_parts(sk: &Skeleton, shape: &BodyShape, actor: &Actor) -> Vec<Part> {
    let j = &sk.joints;
    let f = &sk.limb_frames;
    let rs = &actor.radius_scale;
    let r = |limb: usize| 0.5 * (shape.radii[limb][0] + shape.radii[limb][1]);
    let shoulder_half = 0.5 * j[J::L_SHOULDER].distance(j[J::R_SHOULDER]);
    let hip_half = 0.5 * j[J::L_HIP].distance(j[J::R_HIP]);
    let mut parts = Vec::with_capacity(16);
    // Torso: wide and shallow (an elliptical cross-section), from just
    // above the hips to the shoulders.
    let up = f[L::TORSO].y_axis;
    let chest_top = j[J::THORAX] + up * 0.02;
    let waist = j[J::PELVIS] + up * (0.25 * shape.torso);
    parts.push(part(
        waist,
        chest_top,
        f[L::TORSO],
        (shoulder_half * 0.95 * rs[0], 0.11 * rs[0]),
        0.04,
        Dress::Shirt,
        [J::THORAX, J::PELVIS],
    ));
    parts.push(Part {
        centre: j[J::PELVIS] + up * 0.02,
        axes: sk.root,
        semi: Vec3::new((hip_half + r(L::L_THIGH)) * rs[1], 0.13 * rs[1], 0.11 * rs[1]),
        dress: Dress::Trousers,
        joints: [J::PELVIS, J::PELVIS],
    });
    // Neck and head: the head an upright ellipsoid ending at the crown.
    let hd = f[L::HEAD].y_axis;
    let head_len = shape.head;
    let neck_a = j[J::THORAX];
    let neck_b = j[J::THORAX] + hd * (0.35 * head_len);
    parts.push(part(neck_a, neck_b, f[L::HEAD], (0.05 * rs[2], 0.05 * rs[2]), 0.02, Dress::Skin, [J::THORAX, J::HEAD]));
    let head_semi_y = 0.32 * head_len;
    parts.push(Part {
        centre: j[J::HEAD] - hd * head_semi_y,
        axes: f[L::HEAD],
        semi: Vec3::new(0.075 * rs[3], head_semi_y, 0.095 * rs[3]),
        dress: Dress::Skin,
        joints: [J::HEAD, J::HEAD],
    });
    // Arms and legs: ellipsoids overlapping at the joints, cross-sections
    // a little flatter front to back.
    let limbs = [
        (J::L_SHOULDER, J::L_ELBOW, L::L_UPPER_ARM, Dress::Shirt, 4),
        (J::L_ELBOW, J::L_WRIST, L::L_LOWER_ARM, Dress::Skin, 5),
        (J::R_SHOULDER, J::R_ELBOW, L::R_UPPER_ARM, Dress::Shirt, 6),
        (J::R_ELBOW, J::R_WRIST, L::R_LOWER_ARM, Dress::Skin, 7),
        (J::L_HIP, J::L_KNEE, L::L_THIGH, Dress::Trousers, 8),
        (J::L_KNEE, J::L_ANKLE, L::L_SHIN, Dress::Trousers, 9),
        (J::R_HIP, J::R_KNEE, L::R_THIGH, Dress::Trousers, 10),
        (J::R_KNEE, J::R_ANKLE, L::R_SHIN, Dress::Trousers, 11),
    ];
    for (a, b, limb, dress, k) in limbs {
        let rr = r(limb) * rs[k];
        parts.push(part(j[a], j[b], f[limb], (rr * 1.1, rr * 0.9), 0.5 * rr, dress, [a, b]));
    }
    // Hands and feet, which the tracker's body does not have.
    for (wrist, limb, k) in [(J::L_WRIST, L::L_LOWER_ARM, 12), (J::R_WRIST, L::R_LOWER_ARM, 13)] {
        let fr = f[limb];
        parts.push(Part {
            centre: j[wrist] - fr.y_axis * 0.08,
            axes: fr,
            semi: Vec3::new(0.025, 0.085, 0.045) * rs[k],
            dress: Dress::Skin,
            joints: [wrist, wrist],
        });
    }
    for (ankle, limb, k) in [(J::L_ANKLE, L::L_SHIN, 14), (J::R_ANKLE, L::R_SHIN, 15)] {
        let fr = f[limb];
        parts.push(Part {
            centre: j[ankle] - fr.y_axis * 0.045 + fr.z_axis * 0.06,
            axes: fr,
            semi: Vec3::new(0.045, 0.04, 0.125) * rs[k],
            dress: Dress::Shoes,
            joints: [ankle, ankle],
        });
    }
    parts
}

/// What the renderer needs besides the pose.
pub struct Scene<'a> {
    pub camera: PinholeCamera,
    pub background: &'a GrayImage,
    pub textures: &'a [GrayImage],
    pub actor: &'a Actor,
}

struct Screen {
    part: usize,
    bbox: [f32; 4], // u0, v0, u1, v1
}

fn screen_bounds(cam: &PinholeCamera, parts: &[Part]) -> Vec<Screen> {
    let mut out = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let pc = cam.to_camera(p.centre);
        let rad = p.bound_radius();
        if pc.z - rad <= 0.01 {
            // Reaches behind the camera: test it everywhere.
            out.push(Screen { part: i, bbox: [f32::MIN, f32::MIN, f32::MAX, f32::MAX] });
            continue;
        }
        let c = cam.project_camera(pc).unwrap_or_default();
        let rpx = cam.fx.max(cam.fy) * rad / (pc.z - rad) + 1.0;
        out.push(Screen { part: i, bbox: [c.x - rpx, c.y - rpx, c.x + rpx, c.y + rpx] });
    }
    out
}

/// The nearest part hit by a ray, with its parameter.
fn nearest(parts: &[Part], cands: &[usize], o: Vec3, d: Vec3) -> Option<(usize, f32)> {
    let mut best: Option<(usize, f32)> = None;
    for &i in cands {
        if let Some(t) = parts[i].hit(o, d) {
            if best.is_none_or(|b| t < b.1) {
                best = Some((i, t));
            }
        }
    }
    best
}

fn shade(scene: &Scene, p: &Part, x: Vec3) -> f32 {
    let n = p.normal(x);
    let q = p.local(x);
    let kind = match p.dress {
        Dress::Shirt => 0,
        Dress::Trousers => 1,
        Dress::Skin => 2,
        Dress::Shoes => 3,
    };
    let (tex, ox, oy, mean, contrast) = scene.actor.dress[kind];
    let albedo = match scene.textures.get(tex) {
        Some(t) => {
            // Cloth coordinates: around the part and along it, in texture pixels.
            let around = q.z.atan2(q.x) / std::f32::consts::TAU * 240.0;
            let along = q.y * p.semi.y * 600.0;
            let tx = (around + ox).rem_euclid(t.width as f32) as u32;
            let ty = (along + oy).rem_euclid(t.height as f32) as u32;
            mean + contrast * (t.at(tx.min(t.width - 1), ty.min(t.height - 1)) - 0.5)
        }
        None => mean,
    };
    let lambert = n.dot(scene.actor.light).max(0.0);
    (albedo.clamp(0.02, 0.98)) * (scene.actor.ambient + (1.0 - scene.actor.ambient) * lambert)
}

const SUBPIXELS: [(f32, f32); 4] = [(0.375, 0.125), (0.875, 0.375), (0.625, 0.875), (0.125, 0.625)];

/// Renders one image (grey levels 0..1) of the parts over the background,
/// accumulating into `out` with weight `weight` (for motion blur).
pub(crate) fn render_into(scene: &Scene, parts: &[Part], out: &mut [f32], weight: f32) {
    let cam = &scene.camera;
    let w = cam.width as usize;
    let bounds = screen_bounds(cam, parts);
    let rot_t = cam.rotation_matrix().transpose();
    let origin = cam.center();
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let vy = y as f32;
        let row_cands: Vec<&Screen> = bounds.iter().filter(|s| s.bbox[1] <= vy + 1.0 && s.bbox[3] >= vy).collect();
        let mut cands = Vec::with_capacity(row_cands.len());
        for (x, px) in row.iter_mut().enumerate() {
            let bg = scene.background.at(x as u32, y as u32);
            let ux = x as f32;
            cands.clear();
            cands.extend(row_cands.iter().filter(|s| s.bbox[0] <= ux + 1.0 && s.bbox[2] >= ux).map(|s| s.part));
            if cands.is_empty() {
                *px += weight * bg;
                continue;
            }
            let mut sum = 0.0;
            for (sx, sy) in SUBPIXELS {
                let (u, v) = (ux + sx, vy + sy);
                let dc = Vec3::new((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
                let d = rot_t * dc;
                sum += match nearest(parts, &cands, origin, d) {
                    Some((i, t)) => shade(scene, &parts[i], origin + d * t),
                    None => bg,
                };
            }
            *px += weight * 0.25 * sum;
        }
    });
}

/// Whether each joint is seen: inside the image and not behind a body
/// surface. The joint lies inside its own parts, so a surface in front of
/// it counts only when it is farther from the joint than the thickness of
/// the parts around that joint.
pub(crate) fn visibility(cam: &PinholeCamera, parts: &[Part], joints: &[Vec3; NUM_JOINTS]) -> [bool; NUM_JOINTS] {
    let all: Vec<usize> = (0..parts.len()).collect();
    let mut vis = [false; NUM_JOINTS];
    for (jn, p) in joints.iter().enumerate() {
        let inside = cam
            .project(*p)
            .is_some_and(|q| q.x >= 0.0 && q.y >= 0.0 && q.x < cam.width as f32 && q.y < cam.height as f32);
        if !inside {
            continue;
        }
        let tol = parts
            .iter()
            .filter(|pt| pt.joints.contains(&jn))
            .map(|pt| pt.semi.x.max(pt.semi.z))
            .fold(0.03f32, f32::max)
            * 1.2
            + 0.02;
        let o = cam.center();
        let d = *p - o;
        vis[jn] = match nearest(parts, &all, o, d) {
            Some((_, t)) if t < 1.0 => (o + d * t).distance(*p) <= tol,
            _ => true,
        };
    }
    vis
}
