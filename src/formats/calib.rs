//! Calibrated cameras: the Pose2Sim / OpenCV TOML and sillywalk's own JSON.
//!
//! - Pose2Sim TOML: one table per camera with `matrix` (K, pixels),
//!   `distortions` (k1, k2, p1, p2), `rotation` (Rodrigues vector) and
//!   `translation` (metres) of world → camera in OpenCV's axes (x right,
//!   y down, z forward), `size` ([width, height] calibrated); the world is Z-up.
//! - sillywalk's JSON: `{"fx", "fy", "cx", "cy", "width", "height",
//!   "distortion"?: [k1, k2, p1, p2], "rotation"?: [rx, ry, rz] (Rodrigues,
//!   world → camera, OpenCV axes), "translation"?: [tx, ty, tz] (m),
//!   "world_up"?: "z" | "y" (default "z")}`.
//!
//! Pixel coordinates: OpenCV (and the keypoint detectors) put a pixel's
//! centre at integers; sillywalk at half-integers (a pixel covers
//! `[i, i + 1)`). The principal point and every keypoint are moved by half a
//! pixel on reading, then scaled with the frames. Lens distortion is
//! honoured by undistorting the keypoints (OpenCV's iteration), so that the
//! pinhole model holds for them; the images are not undistorted (the
//! bundled cameras' distortion moves no pixel by more than half a pixel).

use crate::camera::PinholeCamera;
use crate::error::{read_text, Error, Result};
use glam::{Mat3, Vec2, Vec3};
use serde_json::Value;
use std::path::Path;

/// A camera as calibrated, and what it takes to use it on frames read at
/// another size.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The camera's name in the file (the TOML table), or the file's stem.
    pub name: String,
    /// Intrinsics in the calibration's own pixels (OpenCV convention: pixel centres at integers).
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    /// The image size calibrated.
    pub width: u32,
    pub height: u32,
    /// k1, k2, p1, p2.
    pub distortion: [f32; 4],
    /// World → camera rotation and camera centre in sillywalk's world
    /// (y up), if the file has extrinsics.
    pub extrinsics: Option<(Mat3, Vec3)>,
}

/// How far (pixels a side, at the calibration's size) a frame may differ
/// from the calibrated size and still be taken as a crop of it.
pub const MAX_CROP_PX: u32 = 16;

/// The rotation of a Rodrigues vector (axis × angle, radians).
pub fn rodrigues(r: Vec3) -> Mat3 {
    let angle = r.length();
    if angle < 1e-12 {
        return Mat3::IDENTITY;
    }
    // glam's rotation matrices act on column vectors, as OpenCV's do.
    Mat3::from_axis_angle(r / angle, angle)
}

/// Z-up world (OpenCV calibrations, Pose2Sim) → sillywalk's y-up world:
/// (X, Y, Z) ↦ (X, Z, −Y), a proper rotation.
pub fn z_up_to_y_up() -> Mat3 {
    Mat3::from_cols(Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 1.0, 0.0))
}

fn nums(path: &Path, what: &str, v: Option<&Value>, n: usize) -> Result<Vec<f32>> {
    let arr =
        v.and_then(|v| v.as_array()).ok_or_else(|| Error::file(path, format!("{what}: missing or not a list")))?;
    let flat: Vec<&Value> =
        arr.iter().flat_map(|x| if let Some(row) = x.as_array() { row.iter().collect() } else { vec![x] }).collect();
    if flat.len() != n {
        return Err(Error::file(path, format!("{what}: {} numbers, not {n}", flat.len())));
    }
    flat.iter()
        .map(|x| {
            x.as_f64()
                .map(|f| f as f32)
                .filter(|f| f.is_finite() && f.abs() <= 1e7)
                .ok_or_else(|| Error::file(path, format!("{what}: {x} is not a finite number within ±1e7")))
        })
        .collect()
}

fn extrinsics(path: &Path, what: &str, r: Vec<f32>, t: Vec<f32>, z_up: bool) -> Result<(Mat3, Vec3)> {
    let r_cv = rodrigues(Vec3::new(r[0], r[1], r[2]));
    let t = Vec3::new(t[0], t[1], t[2]);
    if t.length() > 1e5 {
        return Err(Error::file(path, format!("{what}: the camera is more than 100 km away")));
    }
    let m = if z_up { z_up_to_y_up() } else { Mat3::IDENTITY };
    // x_cam = R X + t with X = Mᵀ X_sw: the rotation from sillywalk's world is R Mᵀ;
    // the centre is where x_cam = 0, X = −Rᵀ t, carried into sillywalk's world by M.
    Ok((r_cv * m.transpose(), m * (-(r_cv.transpose() * t))))
}

impl Calibration {
    fn check(self, path: &Path) -> Result<Calibration> {
        let ok = |f: f32| f.is_finite() && f > 0.0 && f <= 1e6;
        if !(ok(self.fx) && ok(self.fy)) {
            return Err(Error::file(
                path,
                format!("{}: focal length {} × {} is not positive", self.name, self.fx, self.fy),
            ));
        }
        if !(1..=crate::camera::MAX_IMAGE_SIDE).contains(&self.width)
            || !(1..=crate::camera::MAX_IMAGE_SIDE).contains(&self.height)
        {
            return Err(Error::file(
                path,
                format!("{}: image size {}×{} is not 1 to 16384 a side", self.name, self.width, self.height),
            ));
        }
        if self.distortion.iter().any(|d| d.abs() > 10.0) {
            return Err(Error::file(path, format!("{}: distortion {:?} is beyond ±10", self.name, self.distortion)));
        }
        Ok(self)
    }

    /// The camera of a calibration file: a Pose2Sim TOML (`.toml`; `cam`
    /// names the table, needed when it holds several) or sillywalk's JSON.
    pub fn read(path: &Path, cam: Option<&str>) -> Result<Calibration> {
        let text = read_text(path)?;
        let is_toml = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if is_toml {
            let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                Error::file(path, format!("not a TOML calibration: {}", one_line(&e.to_string())))
            })?;
            let v: Value = serde_json::to_value(&table).map_err(|e| Error::file(path, e.to_string()))?;
            Self::from_pose2sim(path, &v, cam)?.check(path)
        } else {
            let v: Value =
                serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not a JSON calibration: {e}")))?;
            if cam.is_some() {
                return Err(Error::file(
                    path,
                    "a camera name is for a TOML file of several cameras; this JSON holds one",
                ));
            }
            Self::from_json(path, &v)?.check(path)
        }
    }

    fn from_pose2sim(path: &Path, v: &Value, cam: Option<&str>) -> Result<Calibration> {
        let obj = v.as_object().ok_or_else(|| Error::file(path, "not a table of cameras"))?;
        let cams: Vec<(&String, &Value)> = obj.iter().filter(|(_, c)| c.get("matrix").is_some()).collect();
        if cams.is_empty() {
            return Err(Error::file(path, "no camera in it (a table with a `matrix`)"));
        }
        let names: Vec<String> = cams.iter().map(|(k, _)| k.to_string()).collect();
        let (key, c) = match cam {
            Some(want) => *cams
                .iter()
                .find(|(k, c)| k.as_str() == want || c.get("name").and_then(|n| n.as_str()) == Some(want))
                .ok_or_else(|| Error::file(path, format!("no camera '{want}' in it (it has {})", names.join(", "))))?,
            None if cams.len() == 1 => cams[0],
            None => {
                return Err(Error::file(
                    path,
                    format!("holds {} cameras ({}): say which", cams.len(), names.join(", ")),
                ))
            }
        };
        let k = nums(path, &format!("{key}.matrix"), c.get("matrix"), 9)?;
        if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
            return Err(Error::file(path, format!("{key}.matrix: not a camera matrix [[fx 0 cx] [0 fy cy] [0 0 1]]")));
        }
        let d = match c.get("distortions") {
            Some(_) => nums(path, &format!("{key}.distortions"), c.get("distortions"), 4)?,
            None => vec![0.0; 4],
        };
        let size = nums(path, &format!("{key}.size"), c.get("size"), 2)?;
        if c.get("fisheye").and_then(|f| f.as_bool()) == Some(true) {
            return Err(Error::file(path, format!("{key}: fisheye cameras are not read")));
        }
        let ext = match (c.get("rotation"), c.get("translation")) {
            (Some(_), Some(_)) => Some(extrinsics(
                path,
                key,
                nums(path, &format!("{key}.rotation"), c.get("rotation"), 3)?,
                nums(path, &format!("{key}.translation"), c.get("translation"), 3)?,
                true,
            )?),
            _ => None,
        };
        Ok(Calibration {
            name: key.clone(),
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
            width: size[0].round().max(0.0) as u32,
            height: size[1].round().max(0.0) as u32,
            distortion: [d[0], d[1], d[2], d[3]],
            extrinsics: ext,
        })
    }

    fn from_json(path: &Path, v: &Value) -> Result<Calibration> {
        let one = |k: &str| -> Result<f32> {
            Ok(nums(path, k, Some(&Value::Array(vec![v.get(k).cloned().unwrap_or(Value::Null)])), 1)?[0])
        };
        let d = match v.get("distortion") {
            Some(_) => nums(path, "distortion", v.get("distortion"), 4)?,
            None => vec![0.0; 4],
        };
        let z_up = match v.get("world_up").map(|u| u.as_str()) {
            None | Some(Some("z")) => true,
            Some(Some("y")) => false,
            Some(_) => return Err(Error::file(path, "world_up: \"z\" or \"y\"")),
        };
        let ext = match (v.get("rotation"), v.get("translation")) {
            (Some(_), Some(_)) => Some(extrinsics(
                path,
                "extrinsics",
                nums(path, "rotation", v.get("rotation"), 3)?,
                nums(path, "translation", v.get("translation"), 3)?,
                z_up,
            )?),
            (None, None) => None,
            _ => return Err(Error::file(path, "rotation and translation come together")),
        };
        let (w, h) = (one("width")?, one("height")?);
        Ok(Calibration {
            name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            fx: one("fx")?,
            fy: one("fy")?,
            cx: one("cx")?,
            cy: one("cy")?,
            width: w.round().max(0.0) as u32,
            height: h.round().max(0.0) as u32,
            distortion: [d[0], d[1], d[2], d[3]],
            extrinsics: ext,
        })
    }

    /// A keypoint as detected (the calibration's pixels, OpenCV
    /// convention, distorted) to undistorted calibration pixels.
    pub fn undistort(&self, p: Vec2) -> Vec2 {
        let [k1, k2, p1, p2] = self.distortion;
        if self.distortion == [0.0; 4] {
            return p;
        }
        let xd = Vec2::new((p.x - self.cx) / self.fx, (p.y - self.cy) / self.fy);
        let mut x = xd;
        // OpenCV's fixed-point iteration (undistortPoints): x = (x_d − tangential(x)) / radial(x).
        for _ in 0..20 {
            let r2 = x.length_squared();
            let radial = 1.0 + k1 * r2 + k2 * r2 * r2;
            let dx = 2.0 * p1 * x.x * x.y + p2 * (r2 + 2.0 * x.x * x.x);
            let dy = p1 * (r2 + 2.0 * x.y * x.y) + 2.0 * p2 * x.x * x.y;
            x = Vec2::new((xd.x - dx) / radial, (xd.y - dy) / radial);
        }
        Vec2::new(x.x * self.fx + self.cx, x.y * self.fy + self.cy)
    }

    /// Where a point of the camera frame lands in the calibration's
    /// pixels through the lens (OpenCV's model; for checks).
    pub fn distort_project(&self, pc: Vec3) -> Option<Vec2> {
        if pc.z <= 0.0 {
            return None;
        }
        let [k1, k2, p1, p2] = self.distortion;
        let x = Vec2::new(pc.x / pc.z, pc.y / pc.z);
        let r2 = x.length_squared();
        let radial = 1.0 + k1 * r2 + k2 * r2 * r2;
        let xd = x.x * radial + 2.0 * p1 * x.x * x.y + p2 * (r2 + 2.0 * x.x * x.x);
        let yd = x.y * radial + p1 * (r2 + 2.0 * x.y * x.y) + 2.0 * p2 * x.x * x.y;
        Some(Vec2::new(self.fx * xd + self.cx, self.fy * yd + self.cy))
    }

    /// Checks frames of `width × height`, read at `scale` of the recorded
    /// size, against the calibration: `Ok(Some(note))` when they differ by
    /// a few pixels (a crop, the principal point kept as given), an error
    /// when they differ by more.
    pub fn check_frames(&self, path: &Path, width: u32, height: u32, scale: f32) -> Result<Option<String>> {
        let (rw, rh) = ((width as f32 / scale).round() as i64, (height as f32 / scale).round() as i64);
        let (dw, dh) = ((rw - self.width as i64).abs(), (rh - self.height as i64).abs());
        let tol = MAX_CROP_PX as i64 + (1.0 / scale).ceil() as i64;
        if dw > tol || dh > tol {
            return Err(Error::file(
                path,
                format!(
                    "camera {} was calibrated at {}×{}, the frames are {rw}×{rh} as recorded: not the same camera set-up",
                    self.name, self.width, self.height
                ),
            ));
        }
        Ok((dw > 0 || dh > 0).then(|| {
            format!(
                "camera {} was calibrated at {}×{}, the video is {rw}×{rh}: taken as a crop, principal point as calibrated",
                self.name, self.width, self.height
            )
        }))
    }

    /// The pinhole camera of frames `width × height` read at `scale` of the
    /// recorded size, in sillywalk's pixels and world.
    pub fn camera(&self, width: u32, height: u32, scale: f32) -> PinholeCamera {
        // Without extrinsics: at the origin, upright, looking along +z.
        let rotation = match self.extrinsics {
            Some((rot, _)) => {
                let rows = rot.transpose(); // glam is column-major: the rows of R are the columns of Rᵀ
                [rows.x_axis.to_array(), rows.y_axis.to_array(), rows.z_axis.to_array()]
            }
            None => PinholeCamera::look_at(Vec3::ZERO, Vec3::Z, 1.0, width, height).rotation,
        };
        let centre = self.extrinsics.map_or(Vec3::ZERO, |e| e.1);
        PinholeCamera {
            fx: self.fx * scale,
            fy: self.fy * scale,
            cx: (self.cx + 0.5) * scale,
            cy: (self.cy + 0.5) * scale,
            rotation,
            center: centre.to_array(),
            width,
            height,
        }
    }

    /// A detected keypoint (calibration pixels, OpenCV convention,
    /// distorted) in the pixels of frames read at `scale`, undistorted.
    pub fn keypoint_to_frame(&self, p: Vec2, scale: f32) -> Vec2 {
        (self.undistort(p) + Vec2::splat(0.5)) * scale
    }
}

/// A keypoint without a calibration: OpenCV pixels to sillywalk's, scaled.
pub fn keypoint_to_frame(p: Vec2, scale: f32) -> Vec2 {
    (p + Vec2::splat(0.5)) * scale
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
