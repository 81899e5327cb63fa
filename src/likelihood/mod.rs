//! The learned likelihood: p_on / p_off of steered filter responses
//! (Sidenbladh & Black, ICCV 2001), and the CPU reference of the
//! per-particle log-likelihood that `shaders/likelihood.wgsl` mirrors.
//!
//! For a pose: forward kinematics → each limb's cone outline (its two
//! image boundary lines) and axis → sample points at a fixed spacing in
//! pixels → steered responses by bilinear sampling → `log p_on − log p_off`
//! read from learned tables → mixed with the occlusion term
//! `p = q·p_on + (1 − q)·p_off` (so a point contributes `ln(q·r + 1 − q)`,
//! `r = p_on/p_off`) → summed over points, cues and limbs.
//!
//! Every step is continuous in the pose so that GPU and CPU agree and the
//! filter sees a smooth surface: the last sample point of a line enters
//! with the fractional part of its length as weight, points fade out over
//! the last 2 px of the image, occlusion is a 1 px / 3 cm soft step, the
//! outline of a limb turning end-on fades with `√(1 − c²)`, the ridge scale
//! blends between the two scales nearest the limb's width, and tables are
//! read by linear interpolation between bin centres.

use crate::body::{self, BodyShape, Pose, LIMB_JOINTS, NUM_LIMBS};
use crate::camera::{silhouette, Cone, PinholeCamera};
pub mod train;

use crate::cues::{steer_edge_dir, steer_ridge_dir, Channel, CueParams, FrameCues};
use crate::error::{read_text, write_atomic, Error, Result};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the model file format this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// A learned log-ratio `ln p_on(f) − ln p_off(f)` at the centres of equal bins on `[lo, hi]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub lo: f32,
    pub hi: f32,
    pub log_ratio: Vec<f32>,
}

impl Table {
    /// Linear interpolation between bin centres, constant beyond the outer ones.
    pub fn lookup(&self, f: f32) -> f32 {
        let n = self.log_ratio.len();
        let x = ((f - self.lo) / (self.hi - self.lo) * n as f32 - 0.5).clamp(0.0, (n - 1) as f32);
        let i0 = (x.floor() as usize).min(n.saturating_sub(2));
        let t = x - i0 as f32;
        let a = self.log_ratio[i0];
        let b = self.log_ratio[(i0 + 1).min(n - 1)];
        a + t * (b - a)
    }
}

/// Which cues take part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CueSet {
    pub edge: bool,
    pub ridge: bool,
    pub motion: bool,
}

impl CueSet {
    pub const ALL: CueSet = CueSet { edge: true, ridge: true, motion: true };
    pub const EDGE: CueSet = CueSet { edge: true, ridge: false, motion: false };
    pub const RIDGE: CueSet = CueSet { edge: false, ridge: true, motion: false };
    pub const MOTION: CueSet = CueSet { edge: false, ridge: false, motion: true };

    /// Parses `edge,ridge,motion` (any subset) or `all`.
    pub fn parse(s: &str) -> Result<CueSet> {
        if s == "all" {
            return Ok(CueSet::ALL);
        }
        let mut c = CueSet { edge: false, ridge: false, motion: false };
        for part in s.split(',') {
            match part.trim() {
                "edge" | "edges" => c.edge = true,
                "ridge" | "ridges" => c.ridge = true,
                "motion" => c.motion = true,
                other => return Err(Error::Invalid(format!("unknown cue '{other}' (edge, ridge, motion, all)"))),
            }
        }
        Ok(c)
    }
}

/// A trained likelihood model (`assets/models/likelihood.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LikelihoodModel {
    pub format_version: u32,
    /// The filter bank the tables were learned under (contrast normalisation fitted).
    pub cues: CueParams,
    /// Spacing of sample points along lines, pixels.
    pub spacing_px: f32,
    /// At most this many points a line; longer lines space them wider.
    pub max_points: u32,
    /// q of a point the model says is seen, and of one it says is hidden.
    pub q_visible: f32,
    pub q_occluded: f32,
    /// Scale indices the edge cue reads (one term per scale).
    pub edge_scales: Vec<u32>,
    /// Scale index of the smoothed frames the motion cue compares.
    pub motion_scale: u32,
    /// Edge log-ratio of |steered edge response|, one table per scale of `cues.scales`.
    pub edge: Vec<Table>,
    /// Ridge log-ratio of the steered ridge response, one table per scale.
    pub ridge: Vec<Table>,
    /// Motion log-ratio of the brightness difference I_t(x_t) − I_{t−1}(x_{t−1}).
    pub motion: Table,
    /// How it was trained, for the record.
    pub notes: serde_json::Value,
}

impl LikelihoodModel {
    /// Reads a model, checking its version.
    pub fn read(path: &Path) -> Result<LikelihoodModel> {
        let text = read_text(path)?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::file(path, format!("not a likelihood model (JSON): {e}")))?;
        match v.get("format_version").and_then(|x| x.as_u64()) {
            Some(n) if n == FORMAT_VERSION as u64 => {}
            Some(n) => {
                return Err(Error::file(
                    path,
                    format!("likelihood model format_version {n}, this build reads {FORMAT_VERSION}"),
                ))
            }
            None => return Err(Error::file(path, "not a likelihood model: no format_version")),
        }
        let m: LikelihoodModel =
            serde_json::from_value(v).map_err(|e| Error::file(path, format!("malformed likelihood model: {e}")))?;
        m.check().map_err(|e| Error::file(path, e))?;
        Ok(m)
    }

    fn check(&self) -> std::result::Result<(), String> {
        let n = self.cues.scales.len();
        if n == 0 || self.edge.len() != n || self.ridge.len() != n {
            return Err(format!("tables for {} / {} scales, the bank has {n}", self.edge.len(), self.ridge.len()));
        }
        if self.edge_scales.iter().any(|&s| s as usize >= n) || self.motion_scale as usize >= n {
            return Err("a scale index is out of range".into());
        }
        let tables = self.edge.iter().chain(self.ridge.iter()).chain(std::iter::once(&self.motion));
        for t in tables {
            if t.log_ratio.len() < 2 || !(t.hi > t.lo) || t.log_ratio.iter().any(|v| !v.is_finite()) {
                return Err("a table is empty, inverted or not finite".into());
            }
        }
        if !(self.spacing_px > 0.0 && self.spacing_px <= 1000.0) || self.max_points == 0 || self.max_points > 100_000 {
            return Err("spacing_px must be 0 to 1000 pixels and max_points 1 to 100 000".into());
        }
        self.cues.validate()
    }

    /// Writes the model as JSON (atomically).
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self).map_err(|e| Error::Invalid(e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }

    /// The bundled model.
    pub fn bundled() -> Result<LikelihoodModel> {
        LikelihoodModel::read(&crate::assets::likelihood_model())
    }
}

/// One frame as the likelihood sees it: its cues, the previous frame's
/// (for the motion cue) and the cameras.
pub struct FrameObs<'a> {
    pub cues: &'a FrameCues,
    pub prev: Option<&'a FrameCues>,
    pub camera: PinholeCamera,
    pub prev_camera: PinholeCamera,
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
        let (ja, jb) = LIMB_JOINTS[l];
        let a = cam.to_camera(sk.joints[ja]);
        let b = cam.to_camera(sk.joints[jb]);
        let (ra, rb) = (shape.radii[l][0], shape.radii[l][1]);
        let valid = a.z > NEAR_M && b.z > NEAR_M;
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
    let full = (n.floor() as u32).min(max_points);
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
    let (la, lb) = LIMB_JOINTS[l];
    let mut occ = 0.0f32;
    for (m, v) in views.iter().enumerate() {
        let (ma, mb) = LIMB_JOINTS[m];
        if m == l || !v.valid || ma == la || ma == lb || mb == la || mb == lb {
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

/// The occlusion term: `ln(q·e^lr + 1 − q)` with q between `q_visible`
/// and `q_occluded` by how hidden the point is.
pub fn mix_term(lr: f32, hidden: f32, model: &LikelihoodModel) -> f32 {
    let q = model.q_visible + (model.q_occluded - model.q_visible) * hidden;
    (q * lr.exp() + 1.0 - q).ln()
}

/// The two scales (indices) and blend weight for a ridge of projected
/// width `w_px`: the scale the bar theory wants is `σ = w/√6` (γ = 3/4),
/// interpolated in log σ between the bank's scales.
pub fn ridge_scales(scales: &[f32], w_px: f32) -> (usize, usize, f32) {
    let target = (w_px / 6f32.sqrt()).max(1e-3).ln();
    let n = scales.len();
    if n == 1 || target <= scales[0].ln() {
        return (0, 0, 0.0);
    }
    for k in 0..n - 1 {
        let (a, b) = (scales[k].ln(), scales[k + 1].ln());
        if target <= b {
            return (k, k + 1, (target - a) / (b - a));
        }
    }
    (n - 1, n - 1, 0.0)
}

/// Per-limb contributions of one particle, each cue apart.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Breakdown {
    pub edge: [f32; NUM_LIMBS],
    pub ridge: [f32; NUM_LIMBS],
    pub motion: [f32; NUM_LIMBS],
}

impl Breakdown {
    /// The total log-likelihood.
    pub fn total(&self) -> f32 {
        self.edge.iter().chain(self.ridge.iter()).chain(self.motion.iter()).sum()
    }

    /// Limb `l`'s total.
    pub fn limb(&self, l: usize) -> f32 {
        self.edge[l] + self.ridge[l] + self.motion[l]
    }
}

/// The log-likelihood of one particle, by limb and cue: the CPU reference.
pub fn evaluate(
    model: &LikelihoodModel,
    frame: &FrameObs,
    shape: &BodyShape,
    pose: &Pose,
    prev: &Pose,
    cues: CueSet,
) -> Breakdown {
    let cam = &frame.camera;
    let views = limb_views(shape, pose, cam);
    let (w, h) = (frame.cues.width, frame.cues.height);
    let mut out = Breakdown::default();
    let mut pts = Vec::with_capacity(64);
    let prev_views =
        if cues.motion && frame.prev.is_some() { Some(limb_views(shape, prev, &frame.prev_camera)) } else { None };
    for l in 0..NUM_LIMBS {
        let v = &views[l];
        if !v.valid {
            continue;
        }
        if cues.edge && v.side > 0.0 {
            let mut acc = 0.0f32;
            for (p0, p1) in v.lines {
                let d = p1 - p0;
                let len = d.length();
                line_samples(len, model.spacing_px, model.max_points, &mut pts);
                if pts.is_empty() {
                    continue;
                }
                let (dc, ds) = (d.x / len, d.y / len);
                for &(t, wgt) in &pts {
                    let p = p0 + d * t;
                    let fade = border_fade(p.x, p.y, w, h);
                    if fade <= 0.0 {
                        continue;
                    }
                    let z = v.a.z + t * (v.b.z - v.a.z);
                    // End-on limbs and hidden points both lean on the occlusion term.
                    let hidden = 1.0 - (1.0 - occlusion(&views, l, p, z, cam)) * v.side;
                    for &s in &model.edge_scales {
                        let b = frame.cues.edge_basis(s as usize, p.x, p.y).expect("inside: faded points are skipped");
                        let lr = model.edge[s as usize].lookup(steer_edge_dir(&b, dc, ds).abs());
                        acc += wgt * fade * mix_term(lr, hidden, model);
                    }
                }
            }
            out.edge[l] = acc;
        }
        if cues.ridge || (cues.motion && prev_views.is_some()) {
            let d = v.pb - v.pa;
            let len = d.length();
            line_samples(len, model.spacing_px, model.max_points, &mut pts);
            let (dc, ds) = if len > 1e-6 { (d.x / len, d.y / len) } else { (1.0, 0.0) };
            let zmid = 0.5 * (v.a.z + v.b.z);
            let w_px = (v.ra + v.rb) * cam.fx / zmid;
            let (s0, s1, bw) = ridge_scales(&frame.cues.scales, w_px);
            let (mut racc, mut macc) = (0.0f32, 0.0f32);
            for &(t, wgt) in &pts {
                let p = v.pa + d * t;
                let fade = border_fade(p.x, p.y, w, h);
                if fade <= 0.0 {
                    continue;
                }
                let z = v.a.z + t * (v.b.z - v.a.z);
                let hidden = occlusion(&views, l, p, z, cam);
                if cues.ridge {
                    let b0 = frame.cues.ridge_basis(s0, p.x, p.y).expect("inside");
                    let b1 = frame.cues.ridge_basis(s1, p.x, p.y).expect("inside");
                    let lr0 = model.ridge[s0].lookup(steer_ridge_dir(&b0, dc, ds));
                    let lr1 = model.ridge[s1].lookup(steer_ridge_dir(&b1, dc, ds));
                    racc += wgt * fade * mix_term(lr0 + bw * (lr1 - lr0), hidden, model);
                }
                if let (true, Some(pv), Some(prev_cues)) = (cues.motion, prev_views.as_ref(), frame.prev) {
                    // The same 3D point of the limb, a fraction t along its
                    // axis, at t (this pose) and at t − 1 (the previous pose).
                    let pvl = &pv[l];
                    if !pvl.valid {
                        continue;
                    }
                    let xc = v.a.lerp(v.b, t);
                    let xp = pvl.a.lerp(pvl.b, t);
                    let pc = Vec2::new(cam.fx * xc.x / xc.z + cam.cx, cam.fy * xc.y / xc.z + cam.cy);
                    let pcam = &frame.prev_camera;
                    let pp = Vec2::new(pcam.fx * xp.x / xp.z + pcam.cx, pcam.fy * xp.y / xp.z + pcam.cy);
                    let fade2 = fade.min(border_fade(pc.x, pc.y, w, h)).min(border_fade(pp.x, pp.y, w, h));
                    if fade2 <= 0.0 {
                        continue;
                    }
                    let ms = model.motion_scale as usize;
                    let now = frame.cues.sample(Channel::Smooth, ms, pc.x, pc.y).expect("inside");
                    let then = prev_cues.sample(Channel::Smooth, ms, pp.x, pp.y).expect("inside");
                    macc += wgt * fade2 * mix_term(model.motion.lookup(now - then), hidden, model);
                }
            }
            out.ridge[l] = racc;
            out.motion[l] = macc;
        }
    }
    out
}

/// Scores a batch of particles on one frame into log-weights.
pub trait Likelihood {
    /// `out[i]` = log-likelihood of `poses[i]` (previous pose `prev[i]`).
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()>;
    /// What runs it (`cpu`, or the adapter's name).
    fn backend(&self) -> String;
}

/// The CPU path: the reference, one particle per task on all cores.
pub struct CpuLikelihood {
    pub model: LikelihoodModel,
    pub cues: CueSet,
}

impl Likelihood for CpuLikelihood {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()> {
        if poses.len() != prev.len() || poses.len() != out.len() {
            return Err(Error::Invalid("poses, previous poses and outputs differ in number".into()));
        }
        let (m, c) = (&self.model, self.cues);
        out.par_iter_mut()
            .zip(poses.par_iter().zip(prev.par_iter()))
            .for_each(|(o, (p, q))| *o = evaluate(m, frame, shape, p, q, c).total());
        Ok(())
    }

    fn backend(&self) -> String {
        "cpu".into()
    }
}
