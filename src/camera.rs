//! Cameras: the perspective pinhole and the scaled orthographic camera
//! (Lao, Han & de With eq. 1), projection of points and of truncated cones.
//!
//! Camera frame: x right, y down, z forward (the camera looks along +z), so
//! image pixels have the origin top-left, u to the right and v down.

use glam::{Mat3, Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// A perspective pinhole camera: focal lengths and principal point in
/// pixels, and its pose as a world-to-camera rotation and the centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PinholeCamera {
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    /// Rows: the camera's x (right), y (down) and z (forward) axes in world coordinates.
    pub rotation: [[f32; 3]; 3],
    /// Camera centre in world coordinates, metres.
    pub center: [f32; 3],
    pub width: u32,
    pub height: u32,
}

/// A truncated cone: axis from `a` to `b` (world, metres), radius `ra` at `a`, `rb` at `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    pub a: Vec3,
    pub b: Vec3,
    pub ra: f32,
    pub rb: f32,
}

/// One image boundary line of a projected cone: from the image of its
/// point on the `a` end to the image of its point on the `b` end.
pub type Segment2 = (Vec2, Vec2);

/// The largest image side a camera may have, pixels.
pub(crate) const MAX_IMAGE_SIDE: u32 = 16384;
/// The farthest a camera centre may be from the origin, metres.
pub(crate) const MAX_CENTER_M: f32 = 1e5;

impl PinholeCamera {
    /// What projection assumes: a positive focal length, finite numbers, an
    /// orthonormal rotation, an image of 1 to 16 384 pixels a side.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let focal_ok = |f: f32| f.is_finite() && f > 0.0 && f <= 1e6;
        if !(focal_ok(self.fx) && focal_ok(self.fy)) {
            return Err(format!("focal length {} × {} is not a positive number up to 1e6 pixels", self.fx, self.fy));
        }
        if !(self.cx.is_finite() && self.cy.is_finite() && self.cx.abs() <= 1e6 && self.cy.abs() <= 1e6) {
            return Err(format!("principal point ({}, {}) is not finite", self.cx, self.cy));
        }
        if !(1..=MAX_IMAGE_SIDE).contains(&self.width) || !(1..=MAX_IMAGE_SIDE).contains(&self.height) {
            return Err(format!("image {}×{} is not 1 to {MAX_IMAGE_SIDE} pixels a side", self.width, self.height));
        }
        if !self.center.iter().all(|c| c.is_finite() && c.abs() <= MAX_CENTER_M) {
            return Err(format!("centre {:?} is not within {MAX_CENTER_M} m of the origin", self.center));
        }
        let r = glam::Mat3::from_cols_array_2d(&self.rotation);
        let orthonormal = self.rotation.iter().flatten().all(|v| v.is_finite())
            && (r * r.transpose() - glam::Mat3::IDENTITY).to_cols_array().iter().all(|e| e.abs() < 1e-3);
        if !orthonormal {
            return Err("rotation is not an orthonormal matrix".into());
        }
        Ok(())
    }

    /// A camera at `eye` looking at `target`, with the world's +y up in the image.
    pub fn look_at(eye: Vec3, target: Vec3, focal_px: f32, width: u32, height: u32) -> Self {
        let f = (target - eye).normalize();
        let mut r = f.cross(Vec3::Y);
        if r.length_squared() < 1e-12 {
            r = Vec3::X; // looking straight up or down
        }
        let r = r.normalize();
        let d = f.cross(r);
        PinholeCamera {
            fx: focal_px,
            fy: focal_px,
            cx: width as f32 / 2.0,
            cy: height as f32 / 2.0,
            rotation: [r.to_array(), d.to_array(), f.to_array()],
            center: eye.to_array(),
            width,
            height,
        }
    }

    /// World-to-camera rotation as a matrix (rows are the camera axes).
    pub fn rotation_matrix(&self) -> Mat3 {
        Mat3::from_cols(
            Vec3::from_array(self.rotation[0]),
            Vec3::from_array(self.rotation[1]),
            Vec3::from_array(self.rotation[2]),
        )
        .transpose()
    }

    /// Camera centre.
    pub fn center(&self) -> Vec3 {
        Vec3::from_array(self.center)
    }

    /// A world point in camera coordinates.
    pub fn to_camera(&self, p: Vec3) -> Vec3 {
        self.rotation_matrix() * (p - self.center())
    }

    /// Pixel position of a camera-frame point; `None` behind (or at) the camera.
    pub fn project_camera(&self, pc: Vec3) -> Option<Vec2> {
        if pc.z <= 1e-6 {
            return None;
        }
        Some(Vec2::new(self.fx * pc.x / pc.z + self.cx, self.fy * pc.y / pc.z + self.cy))
    }

    /// Pixel position of a world point; `None` behind the camera.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        self.project_camera(self.to_camera(p))
    }

    /// The two boundary lines of a truncated cone's outline under this
    /// perspective camera.
    ///
    /// The silhouette of a surface of revolution is where the surface normal
    /// is perpendicular to the viewing ray. For a cone with `r(l) = ra + k·l`
    /// and radial direction `e(φ)`, the normal is `e − k·axis` and the ray to
    /// a surface point is `w + l·axis + r(l)·e` with `w = a − centre`, so the
    /// condition `e·w + ra − k·(axis·w) = 0` does not depend on `l`: the
    /// outline is two whole generator lines, at the azimuths solving
    /// `ρ cos(φ − β) = k·(axis·w) − ra`. `None` when no such line exists (the
    /// camera sees the cone end-on) or an end is behind the camera.
    pub fn project_cone(&self, cone: &Cone) -> Option<[Segment2; 2]> {
        let w = cone.a - self.center();
        let gens = cone_silhouette_generators(cone, w, cone.ra)?;
        let mut out = [(Vec2::ZERO, Vec2::ZERO); 2];
        for (o, (pa, pb)) in out.iter_mut().zip(gens) {
            *o = (self.project(pa)?, self.project(pb)?);
        }
        Some(out)
    }
}

/// The two silhouette generators of a cone (world end points), for a view
/// direction term `w` and offset `r0`: the azimuths where
/// `e·w + r0 − k·(axis·w) = 0` (see [`PinholeCamera::project_cone`]).
fn cone_silhouette_generators(cone: &Cone, w: Vec3, r0: f32) -> Option<[(Vec3, Vec3); 2]> {
    let (gens, _) = silhouette(cone, w, r0);
    gens
}

/// The silhouette generators of a cone and the cosine `c = (k·(axis·w) − r0)/ρ`
/// that places them (`φ = β ± acos c`). `|c| → 1` as the cone turns end-on,
/// where the two lines merge and then vanish; `√(1 − c²)` is a continuous
/// measure of how much outline there is.
pub(crate) fn silhouette(cone: &Cone, w: Vec3, r0: f32) -> (Option<[(Vec3, Vec3); 2]>, f32) {
    let axis_v = cone.b - cone.a;
    let len = axis_v.length();
    if len < 1e-9 {
        return (None, 1.0);
    }
    let axis = axis_v / len;
    let k = (cone.rb - cone.ra) / len;
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let (w1, w2) = (w.dot(e1), w.dot(e2));
    let rho = (w1 * w1 + w2 * w2).sqrt();
    if rho < 1e-9 {
        return (None, 1.0);
    }
    let c = (k * axis.dot(w) - r0) / rho;
    if c.abs() >= 1.0 {
        return (None, c.clamp(-1.0, 1.0));
    }
    // φ = β ± δ with (cos β, sin β) = (w1, w2)/ρ and cos δ = c, written
    // without transcendental functions (cos(β ± δ) = cos β·c ∓ sin β·sin δ).
    let (cb, sb) = (w1 / rho, w2 / rho);
    let sd = (1.0 - c * c).max(0.0).sqrt();
    let gen = |cp: f32, sp: f32| {
        let e = e1 * cp + e2 * sp;
        (cone.a + e * cone.ra, cone.b + e * cone.rb)
    };
    (Some([gen(cb * c - sb * sd, sb * c + cb * sd), gen(cb * c + sb * sd, sb * c - cb * sd)]), c)
}

/// The scaled orthographic camera of Lao et al. eq. 1: `(u, v) = s·(X, Y) +
/// (u0, v0)` in the camera frame given by `rotation` (the identity reads
/// world coordinates directly; note that v then grows with Y).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScaledOrthographic {
    /// Pixels per metre.
    pub scale: f32,
    pub u0: f32,
    pub v0: f32,
    /// Rows: the camera's x, y, z axes in world coordinates.
    pub rotation: [[f32; 3]; 3],
}

impl ScaledOrthographic {
    /// Eq. 1 exactly: identity rotation, no offset.
    pub fn new(scale: f32) -> Self {
        ScaledOrthographic { scale, u0: 0.0, v0: 0.0, rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] }
    }

    fn rotation_matrix(&self) -> Mat3 {
        Mat3::from_cols(
            Vec3::from_array(self.rotation[0]),
            Vec3::from_array(self.rotation[1]),
            Vec3::from_array(self.rotation[2]),
        )
        .transpose()
    }

    /// Pixel position of a world point.
    pub fn project(&self, p: Vec3) -> Vec2 {
        let q = self.rotation_matrix() * p;
        Vec2::new(self.scale * q.x + self.u0, self.scale * q.y + self.v0)
    }

    /// Depth of a world point along the viewing direction (camera z).
    pub fn depth(&self, p: Vec3) -> f32 {
        (self.rotation_matrix() * p).z
    }

    /// The two boundary lines of a truncated cone under parallel projection:
    /// the same silhouette condition as the pinhole camera's with the viewing
    /// ray replaced by the constant view direction (`ρ cos(φ − β) = k·(axis·v)`).
    pub fn project_cone(&self, cone: &Cone) -> Option<[Segment2; 2]> {
        let view = Vec3::from_array(self.rotation[2]);
        let gens = cone_silhouette_generators(cone, view, 0.0)?;
        Some(gens.map(|(a, b)| (self.project(a), self.project(b))))
    }
}
