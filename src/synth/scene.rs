//! The scene around the actor: the background and clothing photographs, the cameras, and what a seed draws before the frames.

use super::{render, Motion, SynthParams, BUNDLED_IMAGES};
use crate::body::{self, Pose};
use crate::camera::PinholeCamera;
use crate::cues::{load_gray, GrayImage};
use crate::error::Result;
use glam::Vec3;
use std::path::PathBuf;

/// A bundled image by name, or an image file.
pub(crate) fn image_path(name_or_file: &str) -> PathBuf {
    if BUNDLED_IMAGES.contains(&name_or_file) {
        let dir = crate::assets::images_dir();
        let png = dir.join(format!("{name_or_file}.png"));
        if png.exists() {
            png
        } else {
            dir.join(format!("{name_or_file}.jpg"))
        }
    } else {
        PathBuf::from(name_or_file)
    }
}

/// Scales and crops an image to cover `w × h`, the crop placed by `pick` in [0, 1]².
pub(crate) fn cover(img: &GrayImage, w: u32, h: u32, pick: (f32, f32)) -> GrayImage {
    let s = (w as f32 / img.width as f32).max(h as f32 / img.height as f32) * 1.1;
    let (sw, sh) = (img.width as f32 * s, img.height as f32 * s);
    let (ox, oy) = ((sw - w as f32) * pick.0, (sh - h as f32) * pick.1);
    let mut out = GrayImage::filled(w, h, 0.0);
    for y in 0..h {
        for x in 0..w {
            let u = (x as f32 + 0.5 + ox) / s;
            let v = (y as f32 + 0.5 + oy) / s;
            out.data[(y * w + x) as usize] = crate::cues::bilinear(
                &img.data,
                img.width,
                img.height,
                u.clamp(0.5, img.width as f32 - 0.5),
                v.clamp(0.5, img.height as f32 - 0.5),
            )
            .unwrap_or(0.0);
        }
    }
    out
}

fn heading(p: &Pose) -> Vec3 {
    let yaw = p[body::Dof::RootYaw as usize];
    Vec3::new(yaw.sin(), 0.0, yaw.cos())
}

/// The span of time a moving camera's aim averages the pelvis over, seconds.
const PAN_WINDOW_S: f32 = 2.0;

/// The camera of each frame.
pub(super) fn cameras(motion: &Motion, params: &SynthParams) -> Vec<PinholeCamera> {
    let firsts: Vec<&Pose> = motion.frames.iter().map(|f| &f[f.len() / 2]).collect();
    let pelvis = |p: &Pose| Vec3::new(p[0], p[1], p[2]);
    let n = firsts.len() as f32;
    let mean: Vec3 = firsts.iter().map(|p| pelvis(p)).sum::<Vec3>() / n;
    let fwd = firsts.iter().map(|p| heading(p)).sum::<Vec3>().normalize_or(Vec3::Z);
    let dir = glam::Mat3::from_rotation_y(params.view_deg.to_radians()) * fwd;
    let focal = params.focal_px.unwrap_or(1.25 * params.width as f32);
    let half = (PAN_WINDOW_S * 0.5 * motion.fps).round() as usize;
    firsts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (centre, dist) = if params.moving_camera {
                // Pan like an operator: aim at the pelvis's average over the
                // surrounding PAN_WINDOW_S, most of the way to where it is now
                // (so a long walk stays in view); dolly: ±15% of the distance.
                let phase = k as f32 / n.max(1.0) * std::f32::consts::TAU;
                let lo = k.saturating_sub(half);
                let hi = (k + half + 1).min(firsts.len());
                let near: Vec3 = firsts[lo..hi].iter().map(|p| pelvis(p)).sum::<Vec3>() / (hi - lo) as f32;
                (near.lerp(pelvis(p), 0.7), params.distance * (1.0 + 0.15 * phase.sin()))
            } else {
                (mean, params.distance)
            };
            let mut eye = centre + dir * dist;
            eye.y = params.camera_height;
            let target = match params.tilt_deg {
                Some(t) => {
                    let horiz = Vec3::new(centre.x - eye.x, 0.0, centre.z - eye.z).normalize_or(Vec3::Z);
                    eye + horiz * t.to_radians().cos() - Vec3::Y * t.to_radians().sin()
                }
                None => centre,
            };
            PinholeCamera::look_at(eye, target, focal, params.width, params.height)
        })
        .collect()
}

/// Loads the clothing textures (the bundled photographs).
fn textures() -> Result<Vec<GrayImage>> {
    ["brick", "gravel", "grass", "astronaut", "coffee"].iter().map(|n| load_gray(&image_path(n))).collect()
}

/// What a seed draws before the frames: the background (scaled and
/// cropped), the clothing textures and the actor.
pub struct Setup {
    pub background: GrayImage,
    pub background_path: PathBuf,
    pub textures: Vec<GrayImage>,
    pub actor: render::Actor,
}

impl Setup {
    /// Draws the scene from the seed's stream (the first draws of `rng`).
    pub fn new(params: &SynthParams, rng: &mut rand::rngs::StdRng) -> Result<Setup> {
        use rand::RngExt;
        let bg_name = if params.random_background {
            BUNDLED_IMAGES[rng.random_range(0..BUNDLED_IMAGES.len())].to_string()
        } else {
            params.background.clone()
        };
        let background_path = image_path(&bg_name);
        let bg_img = load_gray(&background_path)?;
        let textures = textures()?;
        let actor = render::Actor::random(rng, textures.len());
        let pick = (rng.random::<f32>(), rng.random::<f32>());
        let background = cover(&bg_img, params.width, params.height, pick);
        Ok(Setup { background, background_path, textures, actor })
    }
}
