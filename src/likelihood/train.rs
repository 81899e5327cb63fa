//! Learning the likelihood from sequences whose truth is known: rendered
//! ones, or real footage with an imported truth.
//!
//! p_on: steered edge responses on the true limb boundaries, ridge
//! responses on the true axes at the scale matched to the limb's width, and
//! brightness differences of true limb points between frames. p_off: the
//! same measurements at random places and orientations and under wrongly
//! placed limbs. Histograms, smoothed, with a floor; the contrast
//! normalisation is chosen from a grid by the Bhattacharyya distance of
//! p_on and p_off, as the seed talk does.

use super::{border_fade, limb_views, line_samples, occlusion, ridge_scales, LikelihoodModel, Table, FORMAT_VERSION};
use crate::body::{BodyShape, Pose, NUM_LIMBS, POSE_TABLE};
use crate::cues::{
    steer_edge, steer_edge_dir, steer_ridge, steer_ridge_dir, Channel, ContrastNorm, CueParams, FrameCues,
};
use crate::error::{Error, Result};
use crate::formats::TruthFrame;
use crate::video::{FrameSelection, FrameSource, GrayImage};
use glam::Vec2;
use rand::{Rng, RngExt, SeedableRng};
use std::path::{Path, PathBuf};

/// A training sequence: frames (a `synth` output folder, or a video) and
/// their truth, one truth frame per frame taken.
pub struct TrainSeq {
    /// Where it comes from (for messages and the model's notes).
    pub name: PathBuf,
    pub shape: BodyShape,
    /// The truth of each frame taken, in order.
    pub truth: Vec<TruthFrame>,
    frames: Frames,
}

/// The most a real sequence's decoded frames may take (they are held for training).
pub const MAX_DECODED_BYTES: u64 = 2 << 30;

/// A sequence's frames: a folder's read as they are needed, a video's
/// decoded once (training reads them several times over, and a video only
/// decodes in order).
enum Frames {
    Folder(FrameSource),
    Decoded(Vec<GrayImage>),
}

impl TrainSeq {
    /// How many frames it has.
    pub fn len(&self) -> usize {
        self.truth.len()
    }

    /// Whether it has none (never, once made).
    pub fn is_empty(&self) -> bool {
        self.truth.is_empty()
    }

    /// Calls `f(k, frame)` for the frames in order, up to frame `last`.
    fn each_frame(&self, last: usize, f: &mut dyn FnMut(usize, &GrayImage) -> Result<()>) -> Result<()> {
        match &self.frames {
            Frames::Folder(src) => {
                for (k, img) in src.frames()?.enumerate().take(last + 1) {
                    f(k, &img?)?;
                }
            }
            Frames::Decoded(all) => {
                for (k, img) in all.iter().enumerate().take(last + 1) {
                    f(k, img)?;
                }
            }
        }
        Ok(())
    }
}

impl TrainSeq {
    /// Reads `DIR/truth.json` and `DIR/frames/` (a `synth` output).
    pub fn open(dir: &Path) -> Result<TrainSeq> {
        let truth = crate::formats::truth::read(&dir.join("truth.json"))?;
        let frames = FrameSource::folder(&dir.join("frames"), &FrameSelection::default())?;
        if frames.len() != truth.frames.len() {
            return Err(Error::file(dir, format!("{} frames but truth.json has {}", frames.len(), truth.frames.len())));
        }
        Ok(TrainSeq {
            name: dir.to_path_buf(),
            shape: truth.shape,
            truth: truth.frames,
            frames: Frames::Folder(frames),
        })
    }

    /// Real footage: the frames of a video (or folder) taken by `frames`,
    /// and a truth of them (`sillywalk import pose2sim` at the same scale),
    /// matched by the video frame index.
    pub fn real(frames: FrameSource, truth_path: &Path) -> Result<TrainSeq> {
        let (w, h) = frames.size();
        let bytes = frames.len() as u64 * w as u64 * h as u64 * std::mem::size_of::<f32>() as u64;
        if bytes > MAX_DECODED_BYTES {
            return Err(Error::file(
                frames.origin(0),
                format!(
                    "{} frames of {w}×{h} are too many to hold for training ({} MB, at most {} MB): take fewer with --every, --count or --scale",
                    frames.len(),
                    bytes >> 20,
                    MAX_DECODED_BYTES >> 20
                ),
            ));
        }
        let truth = crate::formats::truth::read(truth_path)?;
        if (truth.width, truth.height) != frames.size() {
            let (w, h) = frames.size();
            return Err(Error::file(
                truth_path,
                format!(
                    "the truth is of {}×{} frames but the frames taken are {w}×{h} (import it at the same scale)",
                    truth.width, truth.height
                ),
            ));
        }
        let matched = frames
            .indices()
            .iter()
            .map(|&i| {
                truth.frames.iter().find(|f| f.index == i).cloned().ok_or_else(|| {
                    Error::file(
                        truth_path,
                        format!("has no frame {i} of the frames taken (matched by video frame index)"),
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?;
        if frames.len() < 2 {
            return Err(Error::file(frames.origin(0), "a training sequence needs at least two frames"));
        }
        let decoded = frames.frames()?.collect::<Result<Vec<_>>>()?;
        Ok(TrainSeq { name: frames.origin(0), shape: truth.shape, truth: matched, frames: Frames::Decoded(decoded) })
    }
}

/// Samples of one cue, per scale.
#[derive(Default, Clone)]
struct Samples {
    edge_on: Vec<Vec<f32>>,
    edge_off: Vec<Vec<f32>>,
    ridge_on: Vec<Vec<f32>>,
    ridge_off: Vec<Vec<f32>>,
    motion_on: Vec<f32>,
    motion_off: Vec<f32>,
}

impl Samples {
    fn new(n: usize) -> Self {
        Samples {
            edge_on: vec![vec![]; n],
            edge_off: vec![vec![]; n],
            ridge_on: vec![vec![]; n],
            ridge_off: vec![vec![]; n],
            ..Default::default()
        }
    }
}

/// A pose moved off the truth: the root by 10–30 cm, every angle by N(0, 0.25 rad).
fn wrong_pose(p: &Pose, rng: &mut impl Rng) -> Pose {
    let mut q = *p;
    let a = std::f32::consts::TAU * rng.random::<f32>();
    let d = 0.1 + 0.2 * rng.random::<f32>();
    q[0] += a.cos() * d;
    q[2] += a.sin() * d;
    for (k, spec) in POSE_TABLE.iter().enumerate().skip(3) {
        let n = crate::random::normal(rng);
        q[k] = (q[k] + 0.25 * n).clamp(spec.lower, spec.upper);
    }
    q
}

struct FrameData<'a> {
    cues: FrameCues,
    prev: Option<FrameCues>,
    truth: &'a TruthFrame,
    prev_truth: Option<&'a TruthFrame>,
    shape: &'a BodyShape,
}

fn pose_of(f: &TruthFrame) -> Pose {
    f.pose()
}

/// Spacing of the training's sample points along a limb's lines, pixels,
/// and the most points a line gets.
const SAMPLE_SPACING_PX: f32 = 6.0;
const SAMPLE_MAX_POINTS: u32 = 64;
/// Wrong poses (the truth disturbed) sampled per frame for the off-limb
/// distributions, beside the background samples.
const WRONG_POSES_PER_FRAME: usize = 3;
/// Background samples per frame at random places and orientations.
const BACKGROUND_SAMPLES_PER_FRAME: usize = 3000;
/// Bins of each learned log-ratio table.
const TABLE_BINS: usize = 48;
/// Frames per sequence on which the contrast normalisation is chosen.
const NORM_FIT_FRAMES: usize = 3;
/// The edge tables' scales (indices into the bank: σ = 2 and 4), and the
/// motion cue's. The edges at σ = 2 alone read half as much and the probe
/// prefers the truth more with them, on the renders and the real frames
/// alike, but the tracks from the image alone lose the real walkers more
/// often (`assets/edge-scales.sh`; README, "The likelihood"): the coarse
/// scale is what draws a track back onto a limb a few pixels off.
pub const EDGE_SCALES: [u32; 2] = [1, 2];
const MOTION_SCALE: usize = 1;

/// Edge and ridge samples along a pose's limbs (on: visible points of the
/// truth; off: any point of a wrong pose).
fn limb_samples(fd: &FrameData, pose: &Pose, on: bool, edge_scales: &[u32], s: &mut Samples) {
    let cam = &fd.truth.camera;
    let views = limb_views(fd.shape, pose, cam);
    let (w, h) = (fd.cues.width, fd.cues.height);
    let mut pts = Vec::new();
    for l in 0..NUM_LIMBS {
        let v = &views[l];
        if !v.valid || (on && v.side < 0.5) {
            continue;
        }
        for (p0, p1) in v.lines {
            let d = p1 - p0;
            let len = d.length();
            line_samples(len, SAMPLE_SPACING_PX, SAMPLE_MAX_POINTS, &mut pts);
            let (dc, ds) = (d.x / len.max(1e-6), d.y / len.max(1e-6));
            for &(t, _) in &pts {
                let p = p0 + d * t;
                let z = v.a.z + t * (v.b.z - v.a.z);
                if border_fade(p.x, p.y, w, h) < 1.0 || (on && occlusion(&views, l, p, z, cam) > 0.2) {
                    continue;
                }
                for &k in edge_scales {
                    let b = fd.cues.edge_basis(k as usize, p.x, p.y).expect("inside");
                    let f = steer_edge_dir(&b, dc, ds).abs();
                    if on {
                        s.edge_on[k as usize].push(f)
                    } else {
                        s.edge_off[k as usize].push(f)
                    }
                }
            }
        }
        let d = v.pb - v.pa;
        let len = d.length();
        line_samples(len, SAMPLE_SPACING_PX, SAMPLE_MAX_POINTS, &mut pts);
        let (dc, ds) = (d.x / len.max(1e-6), d.y / len.max(1e-6));
        let w_px = (v.ra + v.rb) * cam.fx / (0.5 * (v.a.z + v.b.z));
        let (s0, s1, bw) = ridge_scales(&fd.cues.scales, w_px);
        let k = if bw < 0.5 { s0 } else { s1 };
        for &(t, _) in &pts {
            let p = v.pa + d * t;
            let z = v.a.z + t * (v.b.z - v.a.z);
            if border_fade(p.x, p.y, w, h) < 1.0 || (on && occlusion(&views, l, p, z, cam) > 0.2) {
                continue;
            }
            let f = steer_ridge_dir(&fd.cues.ridge_basis(k, p.x, p.y).expect("inside"), dc, ds);
            if on {
                s.ridge_on[k].push(f)
            } else {
                s.ridge_off[k].push(f)
            }
        }
    }
}

/// Motion samples: the brightness difference of a limb's axis points
/// between the previous frame (pose `then`) and this one (pose `now`).
fn motion_samples(fd: &FrameData, now: &Pose, then: &Pose, scale: usize, on: bool, s: &mut Samples) {
    let (Some(prev), Some(pt)) = (&fd.prev, fd.prev_truth) else { return };
    let cam = &fd.truth.camera;
    let pcam = &pt.camera;
    let views = limb_views(fd.shape, now, cam);
    let pviews = limb_views(fd.shape, then, pcam);
    let (w, h) = (fd.cues.width, fd.cues.height);
    let mut pts = Vec::new();
    for l in 0..NUM_LIMBS {
        let (v, pv) = (&views[l], &pviews[l]);
        if !v.valid || !pv.valid {
            continue;
        }
        line_samples((v.pb - v.pa).length(), SAMPLE_SPACING_PX, SAMPLE_MAX_POINTS, &mut pts);
        for &(t, _) in &pts {
            let xc = v.a.lerp(v.b, t);
            let xp = pv.a.lerp(pv.b, t);
            let pc = Vec2::new(cam.fx * xc.x / xc.z + cam.cx, cam.fy * xc.y / xc.z + cam.cy);
            let pp = Vec2::new(pcam.fx * xp.x / xp.z + pcam.cx, pcam.fy * xp.y / xp.z + pcam.cy);
            if border_fade(pc.x, pc.y, w, h) < 1.0 || border_fade(pp.x, pp.y, w, h) < 1.0 {
                continue;
            }
            if on && occlusion(&views, l, pc, xc.z, cam) > 0.2 {
                continue;
            }
            let a = fd.cues.sample(Channel::Smooth, scale, pc.x, pc.y).expect("inside");
            let b = prev.sample(Channel::Smooth, scale, pp.x, pp.y).expect("inside");
            if on {
                s.motion_on.push(a - b)
            } else {
                s.motion_off.push(a - b)
            }
        }
    }
}

/// Background samples at random places and orientations.
fn background_samples(
    fd: &FrameData,
    n: usize,
    edge_scales: &[u32],
    motion_scale: usize,
    rng: &mut impl Rng,
    s: &mut Samples,
) {
    let (w, h) = (fd.cues.width as f32, fd.cues.height as f32);
    for _ in 0..n {
        let u = 2.5 + (w - 5.0) * rng.random::<f32>();
        let v = 2.5 + (h - 5.0) * rng.random::<f32>();
        let theta = std::f32::consts::PI * rng.random::<f32>();
        for &k in edge_scales {
            let b = fd.cues.basis(k as usize, u, v).expect("inside");
            s.edge_off[k as usize].push(steer_edge(&b, theta).abs());
        }
        let k = rng.random_range(0..fd.cues.scales.len());
        s.ridge_off[k].push(steer_ridge(&fd.cues.basis(k, u, v).expect("inside"), theta));
        if let Some(prev) = &fd.prev {
            // The background at a place that did not move (half the draws)
            // and at a displaced one: a hypothesis resting on static clutter
            // must not look like a limb that moved as predicted.
            let still = rng.random::<bool>();
            let (du, dv) = if still {
                (0.0, 0.0)
            } else {
                (10.0 * (rng.random::<f32>() - 0.5), 10.0 * (rng.random::<f32>() - 0.5))
            };
            if let (Some(a), Some(b)) = (
                fd.cues.sample(Channel::Smooth, motion_scale, u, v),
                prev.sample(Channel::Smooth, motion_scale, u + du, v + dv),
            ) {
                s.motion_off.push(a - b);
            }
        }
    }
}

/// Histograms of p_on and p_off on a common range (the 0.5–99.5% quantiles
/// of both), Laplace-floored and smoothed; the table of their log-ratio and
/// their Bhattacharyya distance.
fn fit_table(on: &[f32], off: &[f32], bins: usize) -> (Table, f32) {
    let mut all: Vec<f32> = on.iter().chain(off.iter()).copied().filter(|v| v.is_finite()).collect();
    if on.len() < 20 || off.len() < 20 || all.is_empty() {
        return (Table { lo: -1.0, hi: 1.0, log_ratio: vec![0.0; bins] }, 0.0);
    }
    all.sort_by(f32::total_cmp);
    let q = |f: f32| all[((all.len() - 1) as f32 * f) as usize];
    let (lo, mut hi) = (q(0.005), q(0.995));
    if hi <= lo {
        hi = lo + 1e-3;
    }
    let hist = |xs: &[f32]| {
        let mut c = vec![1.0f64; bins]; // Laplace floor
        for &x in xs {
            let i = (((x - lo) / (hi - lo)) * bins as f32).floor().clamp(0.0, (bins - 1) as f32) as usize;
            c[i] += 1.0;
        }
        // Smooth with [1 2 1]/4, twice.
        for _ in 0..2 {
            let src = c.clone();
            for i in 0..bins {
                let a = src[i.saturating_sub(1)];
                let b = src[(i + 1).min(bins - 1)];
                c[i] = 0.25 * a + 0.5 * src[i] + 0.25 * b;
            }
        }
        let total: f64 = c.iter().sum();
        c.iter().map(|v| v / total).collect::<Vec<f64>>()
    };
    let (pon, poff) = (hist(on), hist(off));
    let bc: f64 = pon.iter().zip(&poff).map(|(a, b)| (a * b).sqrt()).sum();
    let log_ratio = pon.iter().zip(&poff).map(|(a, b)| ((a.ln() - b.ln()) as f32).clamp(-4.0, 4.0)).collect();
    (Table { lo, hi, log_ratio }, (-bc.ln()) as f32)
}

/// Options of training.
pub struct TrainOptions {
    /// Frames used per sequence (evenly spread).
    pub frames_per_seq: usize,
    pub seed: u64,
    /// Contrast normalisation candidates (slope, offset) to choose from.
    pub norm_grid: Vec<(f32, f32)>,
    /// The scales (indices into the bank's) the edge tables are learned
    /// at and the model reads edges at: 1 to 4 of them, none twice.
    pub edge_scales: Vec<u32>,
}

impl Default for TrainOptions {
    fn default() -> Self {
        let mut grid = Vec::new();
        for s in [10.0, 25.0, 60.0] {
            for o in [0.5, 1.5, 3.0] {
                grid.push((s, o));
            }
        }
        TrainOptions { frames_per_seq: 10, seed: 1, norm_grid: grid, edge_scales: EDGE_SCALES.to_vec() }
    }
}

fn collect(
    seqs: &[TrainSeq],
    params: &CueParams,
    opts: &TrainOptions,
    with_motion: bool,
    motion_scale: usize,
) -> Result<Samples> {
    let edge_scales = &opts.edge_scales[..];
    let mut rng = rand::rngs::StdRng::seed_from_u64(opts.seed);
    let mut s = Samples::new(params.scales.len());
    for seq in seqs {
        let n = seq.len();
        let step = ((n - 1) / opts.frames_per_seq.max(1)).max(1);
        let first = 1.min(n - 1);
        let last = first + (n - 1 - first) / step * step;
        // The frames are read in order (a video decodes no other way); the
        // previous one's cues are computed where the motion cue needs them.
        let mut prev_img: Option<GrayImage> = None;
        seq.each_frame(last, &mut |k, img| {
            if k >= first && (k - first) % step == 0 {
                let prev = match (&prev_img, with_motion) {
                    (Some(p), true) => Some(FrameCues::compute(p, params)),
                    _ => None,
                };
                let fd = FrameData {
                    cues: FrameCues::compute(img, params),
                    prev,
                    truth: &seq.truth[k],
                    prev_truth: if k > 0 { Some(&seq.truth[k - 1]) } else { None },
                    shape: &seq.shape,
                };
                let truth = pose_of(fd.truth);
                limb_samples(&fd, &truth, true, edge_scales, &mut s);
                for _ in 0..WRONG_POSES_PER_FRAME {
                    let wrong = wrong_pose(&truth, &mut rng);
                    limb_samples(&fd, &wrong, false, edge_scales, &mut s);
                }
                background_samples(&fd, BACKGROUND_SAMPLES_PER_FRAME, edge_scales, motion_scale, &mut rng, &mut s);
                if let Some(pt) = fd.prev_truth {
                    let then = pose_of(pt);
                    motion_samples(&fd, &truth, &then, motion_scale, true, &mut s);
                    for _ in 0..WRONG_POSES_PER_FRAME {
                        let (a, b) = (wrong_pose(&truth, &mut rng), wrong_pose(&then, &mut rng));
                        motion_samples(&fd, &a, &b, motion_scale, false, &mut s);
                    }
                }
            }
            // Kept only where the next frame is taken and needs it.
            prev_img = (with_motion && k + 1 >= first && (k + 1 - first) % step == 0).then(|| img.clone());
            Ok(())
        })?;
    }
    Ok(s)
}

fn tables(s: &Samples, bins: usize) -> (Vec<Table>, Vec<Table>, Table, Vec<f32>, Vec<f32>, f32) {
    let (edge, eb): (Vec<Table>, Vec<f32>) =
        s.edge_on.iter().zip(&s.edge_off).map(|(a, b)| fit_table(a, b, bins)).unzip();
    let (ridge, rb): (Vec<Table>, Vec<f32>) =
        s.ridge_on.iter().zip(&s.ridge_off).map(|(a, b)| fit_table(a, b, bins)).unzip();
    let (motion, mb) = fit_table(&s.motion_on, &s.motion_off, bins);
    (edge, ridge, motion, eb, rb, mb)
}

/// Trains a model on sequences whose truth is known (rendered, or real
/// footage with an imported truth). `log` receives progress lines.
pub fn train(seqs: &[TrainSeq], opts: &TrainOptions, log: &mut dyn FnMut(String)) -> Result<LikelihoodModel> {
    if seqs.is_empty() {
        return Err(Error::Invalid("learn likelihood needs at least one training sequence".into()));
    }
    let base = CueParams::default();
    let edge_scales = opts.edge_scales.clone();
    let n_scales = base.scales.len() as u32;
    let mut seen = 0u64;
    for &k in &edge_scales {
        if k >= n_scales || seen & (1 << k) != 0 {
            return Err(Error::Invalid(format!(
                "edge scales {edge_scales:?}: each an index of the bank's {n_scales} scales, none twice"
            )));
        }
        seen |= 1 << k;
    }
    if edge_scales.is_empty() || edge_scales.len() > 4 {
        return Err(Error::Invalid(format!("edge scales {edge_scales:?}: 1 to 4 of them")));
    }
    let motion_scale = MOTION_SCALE;
    let bins = TABLE_BINS;
    // Choose the contrast normalisation on a few frames per sequence, by the
    // mean Bhattacharyya distance of the edge and ridge tables.
    let fit_opts = TrainOptions {
        frames_per_seq: NORM_FIT_FRAMES,
        seed: opts.seed,
        norm_grid: vec![],
        edge_scales: edge_scales.clone(),
    };
    let mut best = (f32::MIN, base.norm.unwrap_or_default());
    for &(slope, offset) in &opts.norm_grid {
        let params =
            CueParams { norm: Some(ContrastNorm { slope, offset, ..ContrastNorm::default() }), ..base.clone() };
        let s = collect(seqs, &params, &fit_opts, false, motion_scale)?;
        let (_, _, _, eb, rb, _) = tables(&s, bins);
        let score = edge_scales.iter().map(|&k| eb[k as usize]).sum::<f32>() / edge_scales.len() as f32
            + rb.iter().sum::<f32>() / rb.len() as f32;
        log(format!("contrast normalisation slope={slope} offset={offset}: Bhattacharyya edge+ridge {score:.4}"));
        if score > best.0 {
            best = (score, params.norm.unwrap());
        }
    }
    let params = CueParams { norm: Some(best.1), ..base };
    log(format!("chose slope={} offset={}", best.1.slope, best.1.offset));
    let s = collect(seqs, &params, opts, true, motion_scale)?;
    let (edge, ridge, motion, eb, rb, mb) = tables(&s, bins);
    let counts = serde_json::json!({
        "edge_on": s.edge_on.iter().map(|v| v.len()).collect::<Vec<_>>(),
        "edge_off": s.edge_off.iter().map(|v| v.len()).collect::<Vec<_>>(),
        "ridge_on": s.ridge_on.iter().map(|v| v.len()).collect::<Vec<_>>(),
        "ridge_off": s.ridge_off.iter().map(|v| v.len()).collect::<Vec<_>>(),
        "motion_on": s.motion_on.len(), "motion_off": s.motion_off.len(),
    });
    log(format!("bhattacharyya edge {eb:?} ridge {rb:?} motion {mb:.4}"));
    let notes = serde_json::json!({
        "trained_on": seqs.iter().map(|q| q.name.display().to_string()).collect::<Vec<_>>(),
        "samples": counts,
        "bhattacharyya": {"edge": eb, "ridge": rb, "motion": mb},
        "seed": opts.seed,
    });
    Ok(LikelihoodModel {
        format_version: FORMAT_VERSION,
        cues: params,
        spacing_px: 8.0,
        max_points: 24,
        q_visible: 0.9,
        q_occluded: 0.05,
        edge_scales,
        motion_scale: motion_scale as u32,
        edge,
        ridge,
        motion,
        notes,
        keypoints: Default::default(),
    })
}
