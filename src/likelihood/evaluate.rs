//! The per-particle log-likelihood (the CPU reference of `shaders/likelihood.wgsl`): the occlusion mix, the ridge scale blend, the breakdown by limb and cue, and the CPU backend.

use super::{
    border_fade, limb_axes, limb_views, line_samples, occluders, occlusion_among, CueSet, FrameObs, KeypointTerm,
    LikelihoodModel, LimbAxis, LimbView, KEYPOINT_FAR_PX, NEAR_M,
};
use crate::body::{self, BodyShape, Pose, NUM_JOINTS, NUM_LIMBS};
use crate::camera::PinholeCamera;
use crate::cues::{steer_edge_dir, steer_ridge_dir, BankNeeds, Channel};
use crate::error::{Error, Result};
use glam::Vec2;
use rayon::prelude::*;

/// The occlusion term: `ln(q·e^lr + 1 − q)` with q between `q_visible`
/// and `q_occluded` by how hidden the point is.
pub(crate) fn mix_term(lr: f32, hidden: f32, model: &LikelihoodModel) -> f32 {
    let q = model.q_visible + (model.q_occluded - model.q_visible) * hidden;
    (q * lr.exp() + 1.0 - q).ln()
}

/// The two scales (indices) and blend weight for a ridge of projected
/// width `w_px`: the scale the bar theory wants is `σ = w/√6` (γ = 3/4),
/// interpolated in log σ between the bank's scales.
pub(crate) fn ridge_scales(scales: &[f32], w_px: f32) -> (usize, usize, f32) {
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
    /// The keypoint term (a whole-body term, carried by limb 0 in per-limb sums).
    pub keypoints: f32,
}

impl Breakdown {
    /// The total log-likelihood.
    pub fn total(&self) -> f32 {
        self.edge.iter().chain(self.ridge.iter()).chain(self.motion.iter()).sum::<f32>() + self.keypoints
    }

    /// Limb `l`'s total.
    pub fn limb(&self, l: usize) -> f32 {
        self.edge[l] + self.ridge[l] + self.motion[l] + if l == 0 { self.keypoints } else { 0.0 }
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
    let cues = cues.on(frame);
    let seen = Seen::of(frame, shape, pose, prev, cues);
    let mut out = Breakdown::default();
    let mut sc = Scratch::default();
    for l in 0..NUM_LIMBS {
        (out.edge[l], out.ridge[l], out.motion[l]) = limb_terms(model, frame, &seen, l, cues, &mut sc);
    }
    out.keypoints = keypoints_of(model, frame, shape, pose, cues);
    out
}

/// One particle's limbs as this frame and the previous one see them (the
/// previous only where the motion cue reads it).
pub(crate) struct Seen {
    views: [LimbView; NUM_LIMBS],
    prev: Option<[LimbAxis; NUM_LIMBS]>,
}

impl Seen {
    /// `cues` as [`CueSet::on`] gives them for the frame.
    pub(crate) fn of(frame: &FrameObs, shape: &BodyShape, pose: &Pose, prev: &Pose, cues: CueSet) -> Seen {
        let views = limb_views(shape, pose, &frame.camera);
        let prev =
            if cues.motion && frame.prev.is_some() { Some(limb_axes(shape, prev, &frame.prev_camera)) } else { None };
        Seen { views, prev }
    }
}

/// The keypoint term of a particle where `cues` (as [`CueSet::on`] gives
/// them) and the frame have it, else 0.
fn keypoints_of(model: &LikelihoodModel, frame: &FrameObs, shape: &BodyShape, pose: &Pose, cues: CueSet) -> f32 {
    match (cues.keypoints, frame.keypoints) {
        (true, Some(kp)) => keypoint_term(&model.keypoints, kp, frame.face_feet, shape, pose, &frame.camera),
        _ => 0.0,
    }
}

/// Scratch of [`limb_terms`]: a line's sample points, then per kept point
/// its place, weight × fade and how hidden, and its table reads.
#[derive(Default)]
pub(crate) struct Scratch {
    pts: Vec<(f32, f32)>,
    at: Vec<Vec2>,
    wf: Vec<f32>,
    hidden: Vec<f32>,
    lr: Vec<f32>,
    /// The motion cue's: the point now and before, weight × fade and the
    /// table read, per point it reads.
    mat: Vec<(Vec2, Vec2)>,
    mwf: Vec<f32>,
    mhidden: Vec<f32>,
    mlr: Vec<f32>,
    /// The model's ridge tables' [`Table::constant`](super::Table::constant)s, once a scratch.
    ridge_constant: Option<Vec<Option<f32>>>,
}

impl Scratch {
    /// Empties everything but the sample points.
    fn clear_points(&mut self) {
        let Scratch { pts: _, at, wf, hidden, lr, mat, mwf, mhidden, mlr, ridge_constant: _ } = self;
        at.clear();
        mat.clear();
        for v in [wf, hidden, lr, mwf, mhidden, mlr] {
            v.clear();
        }
    }
}

/// Limb `l`'s edge, ridge and motion terms (`cues` as [`CueSet::on`] gives
/// them for the frame). Each line's points go through the steps in turn —
/// where they are, their reads and table lookups, their occlusion mix —
/// so that the steps of neighbouring points, independent of each other,
/// overlap in the processor; every point's arithmetic and the order of the
/// sums are those of one point after the other.
pub(crate) fn limb_terms(
    model: &LikelihoodModel,
    frame: &FrameObs,
    seen: &Seen,
    l: usize,
    cues: CueSet,
    sc: &mut Scratch,
) -> (f32, f32, f32) {
    let cam = &frame.camera;
    let views = &seen.views;
    let prev_views = seen.prev.as_ref();
    let (w, h) = (frame.cues.width, frame.cues.height);
    let v = &views[l];
    let (mut edge, mut ridge, mut motion) = (0.0f32, 0.0f32, 0.0f32);
    if !v.valid {
        return (edge, ridge, motion);
    }
    let occ = occluders(views, l);
    if cues.edge && v.side > 0.0 {
        let mut acc = 0.0f32;
        let ns = model.edge_scales.len();
        for (p0, p1) in v.lines {
            let d = p1 - p0;
            let len = d.length();
            line_samples(len, model.spacing_px, model.max_points, &mut sc.pts);
            if sc.pts.is_empty() {
                continue;
            }
            let (dc, ds) = (d.x / len, d.y / len);
            sc.clear_points();
            for &(t, wgt) in sc.pts.iter() {
                let p = p0 + d * t;
                let fade = border_fade(p.x, p.y, w, h);
                if fade <= 0.0 {
                    continue;
                }
                let z = v.a.z + t * (v.b.z - v.a.z);
                // End-on limbs and hidden points both lean on the occlusion term.
                sc.hidden.push(1.0 - (1.0 - occlusion_among(views, occ, p, z, cam)) * v.side);
                sc.at.push(p);
                sc.wf.push(wgt * fade);
            }
            for p in &sc.at {
                for &s in &model.edge_scales {
                    let b = frame.cues.edge_basis(s as usize, p.x, p.y).expect("inside: faded points are skipped");
                    sc.lr.push(steer_edge_dir(&b, dc, ds).abs());
                }
            }
            for (i, f) in sc.lr.iter_mut().enumerate() {
                *f = model.edge[model.edge_scales[i % ns] as usize].lookup(*f);
            }
            for (i, (&wf, &hidden)) in sc.wf.iter().zip(&sc.hidden).enumerate() {
                for &lr in &sc.lr[i * ns..(i + 1) * ns] {
                    acc += wf * mix_term(lr, hidden, model);
                }
            }
        }
        edge = acc;
    }
    if cues.ridge || (cues.motion && prev_views.is_some()) {
        let d = v.pb - v.pa;
        let len = d.length();
        line_samples(len, model.spacing_px, model.max_points, &mut sc.pts);
        let (dc, ds) = if len > 1e-6 { (d.x / len, d.y / len) } else { (1.0, 0.0) };
        let zmid = 0.5 * (v.a.z + v.b.z);
        let w_px = (v.ra + v.rb) * cam.fx / zmid;
        let (s0, s1, bw) = ridge_scales(&frame.cues.scales, w_px);
        sc.clear_points();
        // The same 3D point of the limb, a fraction t along its axis, at t
        // (this pose) and at t − 1 (the previous pose), for the motion cue.
        let motion_of = match (cues.motion, prev_views, frame.prev) {
            (true, Some(pv), Some(prev_cues)) if pv[l].valid => Some((&pv[l], prev_cues)),
            _ => None,
        };
        for &(t, wgt) in sc.pts.iter() {
            let p = v.pa + d * t;
            let fade = border_fade(p.x, p.y, w, h);
            if fade <= 0.0 {
                continue;
            }
            let z = v.a.z + t * (v.b.z - v.a.z);
            let hidden = occlusion_among(views, occ, p, z, cam);
            if cues.ridge {
                sc.at.push(p);
                sc.wf.push(wgt * fade);
                sc.hidden.push(hidden);
            }
            if let Some((pvl, _)) = motion_of {
                let xc = v.a.lerp(v.b, t);
                let xp = pvl.a.lerp(pvl.b, t);
                let pc = Vec2::new(cam.fx * xc.x / xc.z + cam.cx, cam.fy * xc.y / xc.z + cam.cy);
                let pcam = &frame.prev_camera;
                let pp = Vec2::new(pcam.fx * xp.x / xp.z + pcam.cx, pcam.fy * xp.y / xp.z + pcam.cy);
                let fade2 = fade.min(border_fade(pc.x, pc.y, w, h)).min(border_fade(pp.x, pp.y, w, h));
                if fade2 <= 0.0 {
                    continue;
                }
                sc.mat.push((pc, pp));
                sc.mwf.push(wgt * fade2);
                sc.mhidden.push(hidden);
            }
        }
        // A scale whose table is one value is not read (nor computed: `bank_needs`).
        let constant = sc.ridge_constant.get_or_insert_with(|| model.ridge.iter().map(|t| t.constant()).collect());
        let (c0, c1) = (constant[s0], constant[s1]);
        let read = |s: usize, p: Vec2| steer_ridge_dir(&frame.cues.ridge_basis(s, p.x, p.y).expect("inside"), dc, ds);
        for &p in &sc.at {
            let r0 = if c0.is_some() { 0.0 } else { read(s0, p) };
            // A limb past the bank's outer scales reads one scale twice: once here.
            let r1 = if s1 == s0 {
                r0
            } else if c1.is_some() {
                0.0
            } else {
                read(s1, p)
            };
            sc.lr.push(r0);
            sc.lr.push(r1);
        }
        for f in sc.lr.chunks_exact_mut(2) {
            let lr0 = c0.unwrap_or_else(|| model.ridge[s0].lookup(f[0]));
            let lr1 = c1.unwrap_or_else(|| model.ridge[s1].lookup(f[1]));
            f[0] = lr0 + bw * (lr1 - lr0);
        }
        if let Some((_, prev_cues)) = motion_of {
            let ms = model.motion_scale as usize;
            for &(pc, pp) in &sc.mat {
                let now = frame.cues.sample(Channel::Smooth, ms, pc.x, pc.y).expect("inside");
                let then = prev_cues.sample(Channel::Smooth, ms, pp.x, pp.y).expect("inside");
                sc.mlr.push(now - then);
            }
            for f in sc.mlr.iter_mut() {
                *f = model.motion.lookup(*f);
            }
        }
        for ((&wf, &hidden), lr) in sc.wf.iter().zip(&sc.hidden).zip(sc.lr.chunks_exact(2)) {
            ridge += wf * mix_term(lr[0], hidden, model);
        }
        for ((&wf, &hidden), &lr) in sc.mwf.iter().zip(&sc.mhidden).zip(&sc.mlr) {
            motion += wf * mix_term(lr, hidden, model);
        }
    }
    (edge, ridge, motion)
}

/// The keypoint term of one pose (see [`KeypointTerm`]): its joints
/// against `kp`, its nose, toes and heels against `face_feet` where given.
pub fn keypoint_term(
    term: &KeypointTerm,
    kp: &crate::formats::Frame2d,
    face_feet: Option<&crate::formats::keypoints::FaceFeet>,
    shape: &BodyShape,
    pose: &Pose,
    cam: &PinholeCamera,
) -> f32 {
    let sk = body::forward_kinematics(shape, pose);
    let inv = 1.0 / (term.nu * term.sigma_px * term.sigma_px);
    let miss = |p: glam::Vec3, seen: Vec2| {
        let xc = cam.to_camera(p);
        if xc.z < NEAR_M {
            KEYPOINT_FAR_PX * KEYPOINT_FAR_PX
        } else {
            Vec2::new(cam.fx * xc.x / xc.z + cam.cx, cam.fy * xc.y / xc.z + cam.cy).distance_squared(seen)
        }
    };
    let mut acc = 0.0f32;
    for j in 0..NUM_JOINTS {
        let c = kp.confidence[j];
        if c > 0.0 {
            acc += c * (1.0 + miss(sk.joints[j], kp.joints[j]) * inv).ln();
        }
    }
    if let Some(ff) = face_feet {
        let points = body::face_feet_points(&sk, shape);
        for (i, p) in points.iter().enumerate() {
            let c = ff.confidence[i] * term.face_feet_weight;
            if c > 0.0 {
                acc += c * (1.0 + miss(*p, ff.points[i]) * inv).ln();
            }
        }
    }
    -term.weight * 0.5 * (term.nu + 2.0) * acc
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
    /// The cues it weighs where a frame lets it ([`CueSet::on`]): a frame's
    /// filter bank need not be computed where none of them reads it. By
    /// default every cue.
    fn cues(&self) -> CueSet {
        CueSet::ALL
    }
    /// The channels of a frame's filter bank it reads: those left out
    /// need not be computed. By default every one.
    fn bank_needs(&self) -> BankNeeds {
        BankNeeds::ALL
    }
}

/// At most this many particles a CPU task scores together, limb by limb
/// (measured by `sillywalk bench`: 64 a task 20 k particles/s, 256 27 k,
/// 1024 29 k, one particle a task 16 k).
const CPU_BATCH: usize = 1024;

/// The CPU path: the reference, batches of particles on all cores.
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
        let (m, c) = (&self.model, self.cues.on(frame));
        // Limb by limb over a batch of particles, so that the cue planes
        // around one limb stay in cache while every particle of the batch
        // reads them; each particle's sums as `evaluate` makes them.
        let batch = poses.len().div_ceil(rayon::current_num_threads()).clamp(1, CPU_BATCH);
        out.par_chunks_mut(batch).zip(poses.par_chunks(batch).zip(prev.par_chunks(batch))).for_each(|(o, (p, q))| {
            let seen: Vec<Seen> = p.iter().zip(q).map(|(p, q)| Seen::of(frame, shape, p, q, c)).collect();
            let mut bd = vec![Breakdown::default(); p.len()];
            let mut sc = Scratch::default();
            for l in 0..NUM_LIMBS {
                for (b, s) in bd.iter_mut().zip(&seen) {
                    (b.edge[l], b.ridge[l], b.motion[l]) = limb_terms(m, frame, s, l, c, &mut sc);
                }
            }
            for ((o, b), p) in o.iter_mut().zip(&mut bd).zip(p) {
                b.keypoints = keypoints_of(m, frame, shape, p, c);
                *o = b.total();
            }
        });
        Ok(())
    }

    fn backend(&self) -> String {
        "cpu".into()
    }

    fn cues(&self) -> CueSet {
        self.cues
    }

    fn bank_needs(&self) -> BankNeeds {
        self.model.bank_needs(self.cues)
    }
}
