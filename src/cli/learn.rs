//! `sillywalk learn`: fit the pose prior, the motion priors or the likelihood tables.

use super::{check_count, check_range, Printer, Summary};
use sillywalk::mocap;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Subcommand)]
pub enum Cmd {
    /// Learn the pose distribution the lifting scores depth signs by
    PosePrior {
        /// Motion files to learn from
        #[arg(long, num_args = 1.., required = true)]
        motion: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Learn the body parts' configurations the fit weighs its depth-sign hypotheses by
    PoseParts {
        /// Motion files to learn from (two at least: the cost's scale is measured on each held out from the others)
        #[arg(long, num_args = 2.., required = true)]
        motion: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Learn the motion priors (smooth, walking, textural) from motion capture
    Prior(PriorArgs),
    /// Learn p_on/p_off tables of the filter responses from rendered sequences or real footage with a truth
    Likelihood {
        /// synth output folders to learn from (not those you evaluate on)
        #[arg(long, num_args = 1..)]
        train: Vec<PathBuf>,
        /// Real videos to learn from, each with its --truth (in the same order)
        #[arg(long, num_args = 1..)]
        video: Vec<PathBuf>,
        /// The truth of each --video (`sillywalk import pose2sim` at the same --scale), matched by video frame index
        #[arg(long, num_args = 1..)]
        truth: Vec<PathBuf>,
        /// Of each --video: the first frame taken
        #[arg(long, default_value_t = 0)]
        start: usize,
        /// Of each --video: how many frames are taken (default: to the end)
        #[arg(long)]
        count: Option<usize>,
        /// Of each --video: every K-th frame (the rate the tracker runs at)
        #[arg(long, default_value_t = 1)]
        every: usize,
        /// Of each --video: the resize factor on decode
        #[arg(long, default_value_t = 1.0)]
        scale: f32,
        /// Model file to write
        #[arg(long)]
        out: PathBuf,
        /// Frames used per sequence
        #[arg(long, default_value_t = 10)]
        frames_per_seq: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The scales (σ, px: of the filter bank's 1, 2, 4, 8) the edges are learned and read at
        #[arg(long, value_delimiter = ',', default_values_t = default_edge_sigmas())]
        edge_sigmas: Vec<f32>,
    },
}

/// The bundled model's edge scales as σ in pixels.
fn default_edge_sigmas() -> Vec<f32> {
    let scales = sillywalk::cues::CueParams::default().scales;
    sillywalk::likelihood::train::EDGE_SCALES.iter().map(|&k| scales[k as usize]).collect()
}

#[derive(clap::Args)]
pub struct PriorArgs {
    /// Motion files to learn from (the smooth and textural priors learn from all)
    #[arg(long, num_args = 1.., required = true)]
    motion: Vec<PathBuf>,
    /// The walking clips among them, which the walking model learns from (default: all of --motion)
    #[arg(long, num_args = 1..)]
    walking: Vec<PathBuf>,
    #[arg(long)]
    out: PathBuf,
    /// Frame rate the tracker runs at
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Noise inflation over the learned σ
    #[arg(long, default_value_t = sillywalk::prior::DEFAULT_INFLATE)]
    inflate: f32,
    /// Clips not trained on: report each prior's one-step-ahead prediction error on each
    #[arg(long, num_args = 1..)]
    holdout: Vec<PathBuf>,
}

pub fn run(cmd: &Cmd, p: &Printer) -> anyhow::Result<Summary> {
    match cmd {
        Cmd::PosePrior { motion, out } => {
            let clips = motion.iter().map(|m| mocap::load(m, &Default::default())).collect::<Result<Vec<_>, _>>()?;
            let pp = sillywalk::prior::PosePrior::learn(&clips)?;
            pp.write(out)?;
            Ok(Summary::new("learn").val("model", "pose_prior").val("clips", clips.len()).path("out", out))
        }
        Cmd::PoseParts { motion, out } => {
            let clips = motion.iter().map(|m| mocap::load(m, &Default::default())).collect::<Result<Vec<_>, _>>()?;
            let parts = sillywalk::prior::PoseParts::learn(&clips)?;
            parts.write(out)?;
            let mut s = Summary::new("learn").val("model", "pose_parts").val("clips", clips.len());
            const KEYS: [&str; sillywalk::prior::pose_parts::NUM_PARTS] =
                ["torso_scale", "l_arm_scale", "r_arm_scale", "l_leg_scale", "r_leg_scale"];
            for (key, scale) in KEYS.iter().zip(&parts.scale) {
                s = s.num(key, *scale, 3);
            }
            Ok(s.val("examples", parts.examples[0].len() / sillywalk::prior::pose_parts::PART_DIM).path("out", out))
        }
        Cmd::Prior(a) => prior(a, p),
        Cmd::Likelihood { train, video, truth, start, count, every, scale, out, frames_per_seq, seed, edge_sigmas } => {
            use sillywalk::likelihood::train::TrainSeq;
            use sillywalk::video::{FrameSelection, FrameSource};
            check_count("frames-per-seq", *frames_per_seq, 1..=10_000)?;
            check_count("every", *every, 1..=10_000)?;
            check_range("scale", *scale, 0.01..=4.0)?;
            if let Some(n) = count {
                check_count("count", *n, 2..=10_000_000)?;
            }
            if video.len() != truth.len() {
                anyhow::bail!("each --video needs its --truth: {} videos, {} truths", video.len(), truth.len());
            }
            if train.is_empty() && video.is_empty() {
                anyhow::bail!("nothing to learn from: give --train DIR… or --video FILE… --truth FILE…");
            }
            let bank = sillywalk::cues::CueParams::default().scales;
            let mut edge_scales = Vec::new();
            for &sigma in edge_sigmas {
                let k = bank.iter().position(|&b| b == sigma).ok_or_else(|| {
                    anyhow::anyhow!("--edge-sigmas {sigma}: not a scale of the filter bank ({bank:?} px)")
                })?;
                if edge_scales.contains(&(k as u32)) {
                    anyhow::bail!("--edge-sigmas: {sigma} given twice");
                }
                edge_scales.push(k as u32);
            }
            let sel = FrameSelection { start: *start, count: *count, every: *every, scale: *scale };
            let mut seqs = train.iter().map(|d| TrainSeq::open(d)).collect::<Result<Vec<_>, _>>()?;
            for (v, t) in video.iter().zip(truth) {
                seqs.push(TrainSeq::real(FrameSource::video(v, &sel)?, t)?);
            }
            let opts = sillywalk::likelihood::train::TrainOptions {
                frames_per_seq: *frames_per_seq,
                seed: *seed,
                edge_scales,
                ..Default::default()
            };
            let t = Instant::now();
            let model = sillywalk::likelihood::train::train(&seqs, &opts, &mut |l| p.note(format!("learn: {l}")))?;
            model.write(out)?;
            Ok(Summary::new("learn")
                .val("model", "likelihood")
                .val("sequences", seqs.len())
                .val("real_sequences", video.len())
                .num("seconds", t.elapsed().as_secs_f64(), 1)
                .path("out", out))
        }
    }
}

fn prior(a: &PriorArgs, p: &Printer) -> anyhow::Result<Summary> {
    use sillywalk::lab::prior_holdout::{holdout_errors, HOLDOUT_HEADER};
    use sillywalk::prior::{LearnInput, MotionModels};
    check_range("fps", a.fps, 1.0..=1000.0)?;
    check_range("inflate", a.inflate, 0.01..=100.0)?;
    let clips = a.motion.iter().map(|m| mocap::load(m, &Default::default())).collect::<Result<Vec<_>, _>>()?;
    let mut widx = Vec::new();
    for w in &a.walking {
        let i = a.motion.iter().position(|m| m == w);
        widx.push(i.ok_or_else(|| anyhow::anyhow!("{}: a walking clip must also be a motion clip", w.display()))?);
    }
    if a.walking.is_empty() {
        widx = (0..clips.len()).collect();
    }
    let input = LearnInput { clips: &clips, walking: &widx, walking_optional: a.walking.is_empty() };
    let models = MotionModels::learn(&input, a.fps, a.inflate)?;
    if models.walking.is_none() {
        p.warn("learn: no walking model (the clips hold fewer than two walking cycles); name the walking clips");
    }
    // Held-out clips are read and measured before the model is written.
    let holdout = holdout_errors(&models, &a.holdout, a.fps)?;
    models.write(&a.out)?;
    if !holdout.is_empty() {
        for l in HOLDOUT_HEADER {
            p.line(l);
        }
        for r in &holdout {
            p.line(r.row());
        }
    }
    let w = models.walking.as_ref();
    Ok(Summary::new("learn")
        .val("model", "motion_priors")
        .val("clips", clips.len())
        .val("walking_cycles", w.map(|w| w.cycles.len()).unwrap_or(0))
        .val("walking_rank", w.map(|w| w.rank()).unwrap_or(0))
        .opt_num("period_frames", w.map(|w| w.period_frames as f64), 1)
        .val("svd_iterations", w.map(|w| w.iterations).unwrap_or(0))
        .val("textural_windows", models.textural.levels.last().map(|l| l.next.len()).unwrap_or(0))
        .val("holdout_clips", holdout.len())
        .path("out", &a.out))
}
