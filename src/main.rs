//! The `sillywalk` command: argument handling, progress and printing only.

use anyhow::Context as _;
use clap::{Args, Parser, Subcommand};
use rand::SeedableRng;
use sillywalk::body::{self, BodyShape};
use sillywalk::gpu::GpuContext;
use sillywalk::mocap::{self, bvh, retarget};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser)]
#[command(name = "sillywalk", version, about = "3D human motion from monocular grayscale video")]
struct Cli {
    /// Print only the summary line (and errors)
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The embedded default: render a walk, track it from its first frame's 2D joints, measure the track
    Demo {
        /// Output folder
        #[arg(long, default_value = "demo-out")]
        out: PathBuf,
        /// Particles of the tracker
        #[arg(long, default_value_t = 2000)]
        particles: usize,
        /// Use the CPU path only
        #[arg(long)]
        cpu: bool,
        /// Motion prior: walking (the learned cyclic model), textural or smooth
        #[arg(long, default_value = "walking")]
        prior: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// GPU against CPU on the demo's sequence: the likelihoods on the same particles, and the two tracks against what a perturbation of that size does to a CPU track
    Agreement {
        /// Output folder (each seed's sequence and tracks)
        #[arg(long, default_value = "agreement-out")]
        out: PathBuf,
        #[arg(long, default_value_t = 2000)]
        particles: usize,
        /// Filter seeds 1..=N, on the one rendering of the demo (its seed 1)
        #[arg(long, default_value_t = 3)]
        seeds: u64,
        /// Frames of each sequence
        #[arg(long, default_value_t = 60)]
        frames: usize,
        #[arg(long, default_value = "walking")]
        prior: String,
        /// The filter's tempering floor (as track's)
        #[arg(long, default_value_t = 0.2)]
        min_ess_fraction: f32,
    },
    /// Render a motion file into frames and truth.json
    Synth(SynthArgs),
    /// Sample a (silly) walk from the learned walking model into BVH
    Walk {
        /// Scale of the walk's basis coefficients: 0 the mean walker, 1 a typical one, large values sillier
        #[arg(long, default_value_t = 1.0)]
        epsilon: f32,
        #[arg(long, default_value_t = 120)]
        frames: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Motion-prior file (default: assets/models/motion_priors.json)
        #[arg(long)]
        model: Option<PathBuf>,
        /// Output BVH file
        #[arg(long)]
        out: PathBuf,
    },
    /// Fit the learned models
    Learn {
        #[command(subcommand)]
        cmd: LearnCmd,
    },
    /// Score poses around the truth: does the likelihood prefer it, and where does it peak?
    Probe {
        /// Folder of frames (a synth output's frames/)
        #[arg(long)]
        frames: PathBuf,
        /// The sequence's truth.json
        #[arg(long)]
        truth: PathBuf,
        /// Likelihood model (default: assets/models/likelihood.json)
        #[arg(long)]
        model: Option<PathBuf>,
        /// Cues to use: edge,ridge,motion (any subset) or all
        #[arg(long, default_value = "all")]
        cues: String,
        /// Frames to probe, spread over the sequence
        #[arg(long, default_value_t = 6)]
        probe_frames: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Track a folder of frames from an initial pose
    Track(TrackArgs),
    /// Compare poses.json with truth.json
    Eval {
        #[arg(long, required_unless_present = "against")]
        truth: Option<PathBuf>,
        #[arg(long)]
        poses: PathBuf,
        /// Instead of the truth: another track of the same frames to compare with (e.g. the other backend's)
        #[arg(long, conflicts_with = "truth")]
        against: Option<PathBuf>,
        /// Plot the root-aligned error per frame into this PNG
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// 2D joints to a 3D skeleton (Lao, Han & de With)
    Lift {
        /// joints2d.json, COCO-17 or OpenPose BODY_25 keypoints
        #[arg(long)]
        joints2d: PathBuf,
        /// poses.json to write
        #[arg(long)]
        out: PathBuf,
        /// Also write the poses as BVH
        #[arg(long)]
        bvh: Option<PathBuf>,
        /// Key frames every K frames, eq. 5 between them
        #[arg(long, default_value_t = 1)]
        keyframe_step: usize,
        /// Stature of the generic body whose segment lengths are used, metres
        #[arg(long, default_value_t = 1.75)]
        stature: f32,
        /// Frame rate written to poses.json and the BVH
        #[arg(long, default_value_t = 30.0)]
        fps: f32,
        /// Trajectory smoothing half-width in frames (0: none)
        #[arg(long, default_value_t = 0)]
        smooth: usize,
        /// Pose distribution to choose depth signs by (default: assets/models/pose_prior.json)
        #[arg(long)]
        pose_prior: Option<PathBuf>,
        /// Rounds of adapting the pose prior to the sequence's own clear frames (0: the learned prior as it is)
        #[arg(long, default_value_t = 5)]
        adapt_rounds: usize,
    },
    /// The lifting experiment: real capture projected, noised, lifted back; a table of errors
    LiftEval {
        /// Motion files (default: the bundled CMU 01_01 and DeepMimic walk)
        #[arg(long, num_args = 1..)]
        motion: Vec<PathBuf>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Particles per second of the likelihood: CPU path against GPU path
    Bench {
        /// Particle counts, comma-separated
        #[arg(long, default_value = "256,1024,4096,16384,65536", value_delimiter = ',')]
        particles: Vec<usize>,
        /// Also write the figures as JSON
        #[arg(long)]
        json: Option<PathBuf>,
        /// The CPU path only
        #[arg(long)]
        cpu: bool,
        /// Also time the GPU kernel split one invocation per (particle, limb)
        #[arg(long)]
        both_decompositions: bool,
        /// Instead: time the textural prior's k-NN search (k-d tree against every window) over these database sizes
        #[arg(long, value_delimiter = ',')]
        knn: Vec<usize>,
    },
    /// Inspect and convert motion files
    Mocap {
        #[command(subcommand)]
        cmd: MocapCmd,
    },
}

#[derive(Args)]
struct TrackArgs {
    /// Folder of frames (*.png)
    #[arg(long)]
    frames: PathBuf,
    /// The first frame's 2D joints (joints2d.json, COCO-17 or OpenPose), lifted to 3D
    #[arg(long, conflicts_with = "truth")]
    init: Option<PathBuf>,
    /// Start from the truth's first pose (for measuring); its cameras and body are used
    #[arg(long)]
    truth: Option<PathBuf>,
    /// A truth.json whose cameras and body to use with --init (default: a camera at the origin, focal 1.25 × width)
    #[arg(long)]
    camera: Option<PathBuf>,
    #[arg(long, default_value_t = 2000)]
    particles: usize,
    /// Motion prior: smooth, walking or textural
    #[arg(long, default_value = "smooth")]
    prior: String,
    /// Motion-prior file (default: assets/models/motion_priors.json)
    #[arg(long)]
    prior_model: Option<PathBuf>,
    /// Annealing layers per frame
    #[arg(long, default_value_t = 1)]
    layers: usize,
    /// Annealing layers of the first frame (a search from the initial cloud)
    #[arg(long, default_value_t = 1)]
    first_layers: usize,
    /// gpu (falls back to cpu when there is no adapter) or cpu
    #[arg(long, default_value = "gpu")]
    backend: String,
    /// Track with the prior alone (the control: how much does the image matter?)
    #[arg(long)]
    no_likelihood: bool,
    /// Likelihood model (default: the bundled one)
    #[arg(long)]
    model: Option<PathBuf>,
    /// Stature of the generic body with --init and no --camera truth, metres
    #[arg(long, default_value_t = 1.75)]
    stature: f32,
    /// The prior's noise × this
    #[arg(long, default_value_t = 1.0)]
    prior_spread: f32,
    /// Extra diffusion at the start: the spread × (1 + B·e^(−t/T)) at frame t (T: --start-frames)
    #[arg(long, default_value_t = 0.0)]
    start_boost: f32,
    #[arg(long, default_value_t = 10.0)]
    start_frames: f32,
    /// Temper the likelihood so that at least this fraction of the particles stays effective (0: plain Condensation)
    #[arg(long, default_value_t = 0.2)]
    min_ess_fraction: f32,
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
struct SynthArgs {
    /// Motion file (BVH, AMC or DeepMimic)
    #[arg(long)]
    motion: PathBuf,
    /// Output folder: DIR/frames/000000.png … and DIR/truth.json
    #[arg(long)]
    out: PathBuf,
    /// First source frame
    #[arg(long, default_value_t = 0)]
    start: usize,
    /// Frames to render (default: to the clip's end, one cycle of a looped clip)
    #[arg(long)]
    frames: Option<usize>,
    /// Output frame rate (default: the clip's)
    #[arg(long)]
    fps: Option<f32>,
    /// Camera angle around the person: 0 front, 90 their left side, 180 back
    #[arg(long, default_value_t = 45.0)]
    view_deg: f32,
    /// Camera distance from the person, metres
    #[arg(long, default_value_t = 4.0)]
    distance: f32,
    /// Camera height above the ground, metres
    #[arg(long, default_value_t = 1.3)]
    camera_height: f32,
    /// Downward camera tilt in degrees (default: look at the person)
    #[arg(long)]
    tilt_deg: Option<f32>,
    /// Background: a bundled photo (motorcycle_left, coffee, rocket, chelsea, astronaut, brick, grass, gravel) or an image file
    #[arg(long, default_value = "motorcycle_left")]
    background: String,
    /// A bundled background chosen by the seed
    #[arg(long)]
    random_background: bool,
    /// Sensor noise σ in grey levels
    #[arg(long, default_value_t = 4.0)]
    noise: f32,
    /// Motion blur (4 sub-frame renders averaged)
    #[arg(long)]
    blur: bool,
    /// Pan to follow the person and dolly in and out
    #[arg(long)]
    moving_camera: bool,
    /// Frame width, pixels
    #[arg(long, default_value_t = 640)]
    width: u32,
    /// Frame height, pixels
    #[arg(long, default_value_t = 480)]
    height: u32,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
struct SourceArgs {
    /// Motion file: BVH, Acclaim AMC (its ASF beside it) or DeepMimic JSON
    file: PathBuf,
    /// JSON object mapping sillywalk joint names to the file's joint names
    #[arg(long)]
    joint_map: Option<PathBuf>,
    /// ASF skeleton of an AMC file (default: found beside it)
    #[arg(long)]
    asf: Option<PathBuf>,
    /// Metres per length unit of a BVH file (default: inferred from its size)
    #[arg(long)]
    unit_m: Option<f32>,
    /// Frame rate of an AMC file (default 120, CMU's)
    #[arg(long)]
    fps: Option<f32>,
}

#[derive(Subcommand)]
enum LearnCmd {
    /// Learn the pose distribution the lifting scores depth signs by
    PosePrior {
        /// Motion files to learn from
        #[arg(long, num_args = 1.., required = true)]
        motion: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Learn the motion priors (smooth, walking, textural) from motion capture
    Prior {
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
        #[arg(long, default_value_t = 1.5)]
        inflate: f32,
        /// Clips not trained on: report each prior's one-step-ahead prediction error on each
        #[arg(long, num_args = 1..)]
        holdout: Vec<PathBuf>,
    },
    /// Learn p_on/p_off tables of the filter responses from rendered sequences
    Likelihood {
        /// synth output folders to learn from (not those you evaluate on)
        #[arg(long, num_args = 1.., required = true)]
        train: Vec<PathBuf>,
        /// Model file to write
        #[arg(long)]
        out: PathBuf,
        /// Frames used per sequence
        #[arg(long, default_value_t = 10)]
        frames_per_seq: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

#[derive(Subcommand)]
enum MocapCmd {
    /// Frames, fps, joints, duration and how well the clip retargets onto sillywalk's body
    Info {
        #[command(flatten)]
        src: SourceArgs,
    },
    /// Find the walking cycles of a clip: the cycle length and every cycle with its frames
    Cycles {
        #[command(flatten)]
        src: SourceArgs,
        /// Frame rate to look at the clip at
        #[arg(long, default_value_t = 30.0)]
        sample_fps: f32,
    },
    /// Retarget a clip onto sillywalk's skeleton and write it as BVH
    Convert {
        #[command(flatten)]
        src: SourceArgs,
        /// Output BVH file
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        // One line: the error and its causes.
        let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
        eprintln!("error: {}", msg.join(": "));
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.cmd {
        Cmd::Mocap { cmd: MocapCmd::Info { src } } => mocap_info(&src, cli.quiet),
        Cmd::Mocap { cmd: MocapCmd::Convert { src, out } } => mocap_convert(&src, &out),
        Cmd::Mocap { cmd: MocapCmd::Cycles { src, sample_fps } } => mocap_cycles(&src, sample_fps),
        Cmd::Walk { epsilon, frames, seed, model, out } => walk(epsilon, frames, seed, model.as_deref(), &out),
        Cmd::Synth(a) => synth(&a, cli.quiet),
        Cmd::Track(a) => track(&a, cli.quiet).map(|s| println!("{}", s.line)),
        Cmd::Eval { against: Some(other), poses, .. } => {
            let r = sillywalk::eval::sequence::compare(&poses, &other)?;
            println!(
                "compare: frames={} mean_mm={:.1} max_mm={:.1} agree_frames={}",
                r.frames, r.mean_mm, r.max_mm, r.agree_frames
            );
            Ok(())
        }
        Cmd::Eval { truth, poses, plot, .. } => {
            let truth = truth.expect("clap requires --truth without --against");
            let t = sillywalk::synth::Truth::read(&truth)?;
            let r = sillywalk::eval::sequence::evaluate(&t, &poses)?;
            if let Some(p) = plot {
                let img = sillywalk::eval::sequence::plot(&r.per_frame_rel_mm);
                img.save(&p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            }
            println!(
                "eval: frames={} mpjpe_mm={:.1} rel_mpjpe_mm={:.1} pa_mpjpe_mm={:.1} err2d_px={:.1} pck150={:.3}",
                r.frames, r.mpjpe_mm, r.rel_mpjpe_mm, r.pa_mpjpe_mm, r.err2d_px, r.pck150
            );
            Ok(())
        }
        Cmd::Lift { joints2d, out, bvh: bvh_out, keyframe_step, stature, fps, smooth, pose_prior, adapt_rounds } => {
            if !(stature > 0.5 && stature < 3.0) || !(fps > 0.0) {
                anyhow::bail!("--stature must be 0.5..3 m and --fps positive");
            }
            let frames = sillywalk::lift::keypoints::read(&joints2d)?;
            let pp_path = pose_prior.unwrap_or_else(|| assets_dir().join("models/pose_prior.json"));
            let pp: sillywalk::prior::PosePrior = serde_json::from_str(&sillywalk::error::read_text(&pp_path)?)
                .map_err(|e| anyhow::anyhow!("{}: not a pose prior: {e}", pp_path.display()))?;
            if pp.mean.len() != body::POSE_DIM || pp.sigma.len() != body::POSE_DIM {
                anyhow::bail!("{}: a pose prior needs {} means and σ", pp_path.display(), body::POSE_DIM);
            }
            let opts = sillywalk::lift::LiftOptions {
                shape: BodyShape::from_stature(stature),
                keyframe_step,
                smooth,
                pose_prior: Some(pp),
                adapt_rounds,
                ..Default::default()
            };
            let lifted = sillywalk::lift::lift(&frames, &opts);
            let json = serde_json::json!({
                "fps": fps,
                "joint_names": body::JOINT_NAMES,
                "backend": "lift",
                "particles": 0,
                "frames": lifted.joints.iter().enumerate().map(|(k, j)| serde_json::json!({
                    "index": k,
                    "joints3d_mm": j.iter().map(|p| (*p * 1000.0).to_array()).collect::<Vec<_>>(),
                    "joints2d_px": frames[k].joints.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
                    "pose": lifted.poses[k].to_vec(),
                    "scale_px_per_m": lifted.scale[k],
                    "depth_signs": lifted.signs[k].to_vec(),
                    "ambiguous": lifted.ambiguous[k],
                })).collect::<Vec<_>>(),
            });
            sillywalk::error::write_atomic(&out, json.to_string().as_bytes())?;
            if let Some(b) = &bvh_out {
                bvh::write(b, &opts.shape, &lifted.poses, fps)?;
            }
            println!(
                "lift: frames={} ambiguous_signs={} clamped_segments={} prior_adapt_rounds={} out={}",
                lifted.joints.len(),
                lifted.ambiguous.iter().filter(|a| **a).count(),
                lifted.clamped,
                lifted.adapt_rounds,
                out.display()
            );
            Ok(())
        }
        Cmd::LiftEval { motion, seed } => lift_eval(&motion, seed),
        Cmd::Bench { knn, json, .. } if !knn.is_empty() => {
            if knn.contains(&0) {
                anyhow::bail!("--knn needs positive database sizes");
            }
            let models = sillywalk::prior::MotionModels::read(&sillywalk::prior::MotionModels::bundled_path())?;
            let quiet = cli.quiet;
            let rows = sillywalk::prior::bench::run(&models.textural, &knn, 500, &mut |r| {
                if !quiet {
                    eprintln!(
                        "bench: windows={} tree_us={:.2} brute_us={:.1} recall={:.3} build_s={:.2}",
                        r.windows, r.tree_us_per_query, r.brute_us_per_query, r.recall, r.build_s
                    )
                }
            });
            if let Some(path) = &json {
                sillywalk::error::write_atomic(path, serde_json::to_string_pretty(&rows)?.as_bytes())?;
            }
            let (a, b) = (rows.first().unwrap(), rows.last().unwrap());
            println!(
                "bench: knn windows={}..{} tree_us={:.2}..{:.2} brute_us={:.1}..{:.1} k={} leaves={}",
                a.windows,
                b.windows,
                a.tree_us_per_query,
                b.tree_us_per_query,
                a.brute_us_per_query,
                b.brute_us_per_query,
                models.textural.k,
                sillywalk::prior::textural::SEARCH_LEAVES
            );
            Ok(())
        }
        Cmd::Bench { particles, json, cpu, both_decompositions, .. } => {
            if particles.is_empty() || particles.contains(&0) {
                anyhow::bail!("--particles needs positive counts");
            }
            let quiet = cli.quiet;
            let r = sillywalk::gpu::bench::run(&particles, !cpu, both_decompositions, &mut |l| {
                if !quiet {
                    eprintln!("bench: {l}")
                }
            })?;
            if let Some(e) = &r.gpu_error {
                eprintln!("bench: no GPU path ({e}); the CPU path only");
            }
            println!("| particles | CPU ({} threads) particles/s | GPU particles/s | GPU/CPU |", r.cpu_threads);
            println!("| ---: | ---: | ---: | ---: |");
            for row in &r.rows {
                match row.gpu_per_s {
                    Some(g) => match row.gpu_per_limb_per_s {
                        Some(gl) => println!(
                            "| {} | {:.0} | {:.0} (per limb: {:.0}) | {:.2} |",
                            row.particles,
                            row.cpu_per_s,
                            g,
                            gl,
                            g / row.cpu_per_s
                        ),
                        None => println!(
                            "| {} | {:.0} | {:.0} | {:.2} |",
                            row.particles,
                            row.cpu_per_s,
                            g,
                            g / row.cpu_per_s
                        ),
                    },
                    None => println!("| {} | {:.0} | - | - |", row.particles, row.cpu_per_s),
                }
            }
            println!(
                "reads per particle {:.0}; memory bandwidth {:.1} GB/s; bound if every read missed cache: {:.0} particles/s; cue upload {} ms a frame",
                r.reads_per_particle,
                r.bandwidth_gb_s,
                r.bandwidth_bound_per_s,
                r.cue_upload_ms.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into())
            );
            if let Some(path) = &json {
                let s = serde_json::to_string_pretty(&r)?;
                sillywalk::error::write_atomic(path, s.as_bytes())?;
            }
            let last = r.rows.last().expect("at least one count");
            println!(
                "bench: particles={} cpu_per_s={:.0} gpu_per_s={} ratio={} adapter=\"{}\"",
                last.particles,
                last.cpu_per_s,
                last.gpu_per_s.map(|v| format!("{v:.0}")).unwrap_or_else(|| "NaN".into()),
                last.gpu_per_s.map(|v| format!("{:.2}", v / last.cpu_per_s)).unwrap_or_else(|| "NaN".into()),
                r.adapter.as_deref().unwrap_or("none")
            );
            Ok(())
        }
        Cmd::Learn { cmd: LearnCmd::PosePrior { motion, out } } => {
            let clips = motion.iter().map(|m| mocap::load(m, &Default::default())).collect::<Result<Vec<_>, _>>()?;
            let p = sillywalk::prior::PosePrior::learn(&clips)?;
            let s = serde_json::to_string_pretty(&p)?;
            sillywalk::error::write_atomic(&out, s.as_bytes())?;
            println!("learn: model=pose_prior clips={} out={}", clips.len(), out.display());
            Ok(())
        }
        Cmd::Learn { cmd: LearnCmd::Prior { motion, walking, out, fps, inflate, holdout } } => {
            learn_prior(&motion, &walking, &out, fps, inflate, &holdout)
        }
        Cmd::Learn { cmd: LearnCmd::Likelihood { train, out, frames_per_seq, seed } } => {
            let opts = sillywalk::likelihood::train::TrainOptions { frames_per_seq, seed, ..Default::default() };
            let quiet = cli.quiet;
            let t = Instant::now();
            let model = sillywalk::likelihood::train::train(&train, &opts, &mut |l| {
                if !quiet {
                    eprintln!("learn: {l}")
                }
            })?;
            model.write(&out)?;
            println!(
                "learn: model=likelihood sequences={} seconds={:.1} out={}",
                train.len(),
                t.elapsed().as_secs_f64(),
                out.display()
            );
            Ok(())
        }
        Cmd::Probe { frames, truth, model, cues, probe_frames, seed } => {
            let model = match model {
                Some(m) => sillywalk::likelihood::LikelihoodModel::read(&m)?,
                None => sillywalk::likelihood::LikelihoodModel::bundled()?,
            };
            let truth = sillywalk::synth::Truth::read(&truth)?;
            let cueset = sillywalk::likelihood::CueSet::parse(&cues)?;
            let r = sillywalk::likelihood::probe::probe(&model, &frames, &truth, cueset, probe_frames, seed)?;
            if !cli.quiet {
                for (name, m) in &r.per_dof {
                    println!("peak |offset| {name}: {m:.0} deg");
                }
            }
            println!(
                "probe: cues={} pairs={} true_wins={:.3} true_wins_all_at_once={:.3} true_wins_per_joint={:.3} peak_offset_deg_median={:.1} evals_per_s={:.0}",
                cues, r.pairs, r.true_wins, r.true_wins_all_at_once, r.true_wins_per_joint, r.peak_offset_deg_median, r.evals_per_s
            );
            Ok(())
        }
        Cmd::Demo { out, particles, cpu, prior, seed } => demo(&out, particles, cpu, &prior, seed, cli.quiet),
        Cmd::Agreement { out, particles, seeds, frames, prior, min_ess_fraction } => {
            agreement(&out, particles, seeds, frames, &prior, min_ess_fraction, cli.quiet)
        }
    }
}

fn load(src: &SourceArgs) -> anyhow::Result<(mocap::Clip, retarget::Retargeted)> {
    let opts = mocap::LoadOptions { unit_m: src.unit_m, fps: src.fps, asf: src.asf.clone() };
    let clip = mocap::load(&src.file, &opts)?;
    let map = src.joint_map.as_deref().map(retarget::read_joint_map).transpose()?;
    let rt = retarget::retarget(&clip, map.as_ref())?;
    Ok((clip, rt))
}

fn mocap_info(src: &SourceArgs, quiet: bool) -> anyhow::Result<()> {
    let (clip, rt) = load(src)?;
    let outside = rt.poses.iter().filter(|p| !body::is_valid(p)).count();
    if !quiet {
        println!("file: {} ({})", clip.path.display(), clip.format);
        println!("rig: {}  unit: {} m", rt.rig, clip.unit_m);
        println!("fitted stature: {:.3} m; frames outside the joint limits: {outside}", rt.shape.stature());
    }
    println!(
        "mocap: frames={} fps={} joints={} duration_s={:.3} retarget_mean_mm={:.2} retarget_max_mm={:.2}",
        clip.frames.len(),
        fps_rounded(clip.fps),
        clip.joint_names.len(),
        clip.duration_s(),
        rt.mean_error * 1000.0,
        rt.max_error * 1000.0
    );
    Ok(())
}

/// Frame rates as people write them: 1/0.033332 s is "30", 1/0.0416667 s is "24".
fn fps_rounded(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

fn mocap_convert(src: &SourceArgs, out: &Path) -> anyhow::Result<()> {
    let (clip, rt) = load(src)?;
    bvh::write(out, &rt.shape, &rt.poses, clip.fps)?;
    println!(
        "convert: frames={} fps={} out={} retarget_mean_mm={:.2}",
        rt.poses.len(),
        fps_rounded(clip.fps),
        out.display(),
        rt.mean_error * 1000.0
    );
    Ok(())
}

fn progress_bar(n: u64, quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    // Draws only when stderr is a terminal.
    let pb = indicatif::ProgressBar::new(n);
    pb.set_style(
        indicatif::ProgressStyle::with_template(&format!("{what} {{bar:40}} {{pos}}/{{len}} {{per_sec}} eta {{eta}}"))
            .expect("valid template"),
    );
    pb
}

fn synth(a: &SynthArgs, quiet: bool) -> anyhow::Result<()> {
    let params = sillywalk::synth::SynthParams {
        width: a.width,
        height: a.height,
        start: a.start,
        frames: a.frames,
        fps: a.fps,
        view_deg: a.view_deg,
        distance: a.distance,
        camera_height: a.camera_height,
        tilt_deg: a.tilt_deg,
        focal_px: None,
        background: a.background.clone(),
        random_background: a.random_background,
        noise: a.noise,
        blur_samples: if a.blur { 4 } else { 1 },
        moving_camera: a.moving_camera,
        seed: a.seed,
    };
    let pb = progress_bar(0, quiet, "synth");
    let t = Instant::now();
    let truth = sillywalk::synth::synthesize(&a.motion, &a.out, &params, &mut |k, n| {
        pb.set_length(n as u64);
        pb.set_position(k as u64);
    })?;
    pb.finish_and_clear();
    println!(
        "synth: frames={} width={} height={} fps={} seconds={:.2} out={}",
        truth.frames.len(),
        truth.width,
        truth.height,
        fps_rounded(truth.fps),
        t.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}

fn lift_eval(motion: &[PathBuf], seed: u64) -> anyhow::Result<()> {
    use sillywalk::eval::lift_experiment::{run, Setting, View};
    use sillywalk::lift::ScaleRule;
    let files: Vec<PathBuf> = if motion.is_empty() {
        vec![assets_dir().join("mocap/cmu/01_01.amc"), assets_dir().join("mocap/deepmimic/humanoid3d_walk.txt")]
    } else {
        motion.to_vec()
    };
    println!(
        "| clip | camera | lengths | signs | noise px | rel. MPJPE mm | PA-MPJPE mm | signs right | ambiguous frames |"
    );
    println!("| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: |");
    let mut worst_true = 0.0f32;
    let mut worst_sign = 1.0f32;
    let mut worst_unadapted = 1.0f32;
    let mut sign_notes = Vec::new();
    // The pose prior for each clip is learned from the other bundled clips (never the one lifted).
    let bundled: Vec<PathBuf> = [
        "mocap/deepmimic/walker/0walk_forward.txt",
        "mocap/deepmimic/walker/turn_left0.txt",
        "mocap/deepmimic/walker/turn_left1.txt",
        "mocap/deepmimic/walker/turn_right0.txt",
        "mocap/deepmimic/walker/turn_right1.txt",
        "mocap/deepmimic/humanoid3d_walk.txt",
        "mocap/cmu/01_01.amc",
    ]
    .iter()
    .map(|p| assets_dir().join(p))
    .collect();
    for f in &files {
        let clip = mocap::load(f, &Default::default())?;
        let name = f.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let others = bundled
            .iter()
            .filter(|b| b.file_name() != f.file_name())
            .map(|b| mocap::load(b, &Default::default()))
            .collect::<Result<Vec<_>, _>>()?;
        let pp = sillywalk::prior::PosePrior::learn(&others)?;
        let pp = Some(&pp);
        let ortho = View::Orthographic { s: 200.0, yaw_deg: 30.0 };
        let persp = View::Perspective { distance: 4.0, yaw_deg: 30.0, figure_px: 400.0 };
        let rounds = sillywalk::lift::LiftOptions::default().adapt_rounds;
        let row =
            |camera: &str, lengths: &str, signs: &str, noise: f32, r: &sillywalk::eval::lift_experiment::LiftResult| {
                println!(
                    "| {name} | {camera} | {lengths} | {signs} | {noise} | {:.1} | {:.1} | {:.3} | {} |",
                    r.rel_mpjpe_mm, r.pa_mpjpe_mm, r.sign_accuracy, r.ambiguous_frames
                );
            };
        let set =
            |view: View,
             noise_px: f32,
             shape: Option<BodyShape>,
             true_signs: bool,
             scale_rule: ScaleRule,
             adapt_rounds: usize| Setting { view, noise_px, shape, true_signs, scale_rule, adapt_rounds };
        let r = run(&clip, &set(ortho, 0.0, None, true, ScaleRule::Max, rounds), pp, seed)?;
        worst_true = worst_true.max(r.rel_mpjpe_mm);
        row("orthographic", "fitted", "true", 0.0, &r);
        for (signs, adapt) in [("auto", rounds), ("auto, prior as learned", 0)] {
            let r = run(&clip, &set(ortho, 0.0, None, false, ScaleRule::Max, adapt), pp, seed)?;
            if adapt > 0 {
                worst_sign = worst_sign.min(r.sign_accuracy);
            } else {
                worst_unadapted = worst_unadapted.min(r.sign_accuracy);
            }
            // Where the automatic signs go wrong: the segments wrong in over 10% of their frames.
            let worst: Vec<String> = (1..body::NUM_JOINTS)
                .filter(|&q| r.sign_counted[q] > 0 && r.sign_wrong[q] * 10 > r.sign_counted[q])
                .map(|q| format!("{}={}/{}", body::JOINT_NAMES[q], r.sign_wrong[q], r.sign_counted[q]))
                .collect();
            sign_notes.push(format!(
                "lift_eval_signs: clip={name} adapt_rounds={adapt} accuracy={:.3} wrong_over_10pct: {}",
                r.sign_accuracy,
                if worst.is_empty() { "none".to_string() } else { worst.join(" ") }
            ));
            row("orthographic", "fitted", signs, 0.0, &r);
        }
        let r = run(&clip, &set(ortho, 0.0, None, true, ScaleRule::Median, rounds), pp, seed)?;
        row("orthographic, eq. 4 median scale", "fitted", "true", 0.0, &r);
        for noise in [0.0f32, 1.0, 2.0, 4.0] {
            for (signs, adapt) in [("auto", rounds), ("auto, prior as learned", 0)] {
                let r =
                    run(&clip, &set(persp, noise, Some(BodyShape::default()), false, ScaleRule::Max, adapt), pp, seed)?;
                row("perspective 4 m", "generic 1.75 m", signs, noise, &r);
            }
        }
    }
    for l in &sign_notes {
        println!("{l}");
    }
    println!(
        "lift_eval: clips={} ortho_true_sign_rel_mpjpe_mm_max={worst_true:.2} ortho_auto_sign_accuracy_min={worst_sign:.3} ortho_auto_unadapted_sign_accuracy_min={worst_unadapted:.3}",
        files.len()
    );
    Ok(())
}

/// The result of `track` for callers (the demo).
struct TrackSummary {
    frames: usize,
    backend: String,
    frames_per_s: f64,
    mean_ess: f32,
    /// The summary line `track` prints.
    line: String,
}

/// What `track` runs on, read from its arguments: the frames, cameras,
/// body and starting hypotheses, the filter's options, the prior and the
/// likelihood model.
type TrackInputs = (
    sillywalk::filter::track::TrackSetup,
    sillywalk::filter::FilterOptions,
    Box<dyn sillywalk::prior::MotionPrior>,
    sillywalk::likelihood::LikelihoodModel,
);

fn track_inputs(a: &TrackArgs) -> anyhow::Result<TrackInputs> {
    use sillywalk::filter::{track, FilterOptions};
    use sillywalk::likelihood::LikelihoodModel;
    if a.particles == 0 {
        anyhow::bail!("--particles must be at least 1");
    }
    if !(0.0..1.0).contains(&a.min_ess_fraction) {
        anyhow::bail!("--min-ess-fraction must be at least 0 and below 1");
    }
    let frames = sillywalk::cues::read_frame_dir(&a.frames)?;
    let model = match &a.model {
        Some(m) => LikelihoodModel::read(m)?,
        None => LikelihoodModel::bundled()?,
    };
    let prior_path = a.prior_model.clone().unwrap_or_else(sillywalk::prior::MotionModels::bundled_path);
    let prior = sillywalk::prior::MotionModels::read(&prior_path)?.prior(&a.prior)?;
    let (w, h) = image::image_dimensions(&frames[0]).map_err(|e| anyhow::anyhow!("{}: {e}", frames[0].display()))?;
    let (cameras, shape, init) = match (&a.truth, &a.init) {
        (Some(t), _) => {
            let truth = sillywalk::synth::Truth::read(t)?;
            let mut p = [0.0f32; body::POSE_DIM];
            p.copy_from_slice(&truth.frames.first().ok_or_else(|| anyhow::anyhow!("{}: no frames", t.display()))?.pose);
            (truth.frames.iter().map(|f| f.camera).collect::<Vec<_>>(), truth.shape.clone(), vec![p])
        }
        (None, Some(init)) => {
            let (cams, shape) = match &a.camera {
                Some(c) => {
                    let truth = sillywalk::synth::Truth::read(c)?;
                    (truth.frames.iter().map(|f| f.camera).collect::<Vec<_>>(), BodyShape::from_stature(a.stature))
                }
                None => {
                    let cam = sillywalk::camera::PinholeCamera::look_at(
                        glam::Vec3::ZERO,
                        glam::Vec3::Z,
                        1.25 * w as f32,
                        w,
                        h,
                    );
                    (vec![cam], BodyShape::from_stature(a.stature))
                }
            };
            let k2d = sillywalk::lift::keypoints::read(init)?;
            let hyps: Vec<body::Pose> = sillywalk::lift::initial_hypotheses(&k2d[0], &shape, &cams[0])
                .iter()
                .map(|h| sillywalk::lift::refine_in_camera(h, &k2d[0], &shape, &cams[0], 30, 20.0))
                .collect();
            (cams, shape, hyps)
        }
        (None, None) => anyhow::bail!("give --init FILE (2D joints of the first frame) or --truth FILE"),
    };
    if (cameras[0].width, cameras[0].height) != (w, h) {
        anyhow::bail!(
            "{}: frames are {w}×{h} but the camera's image is {}×{}",
            frames[0].display(),
            cameras[0].width,
            cameras[0].height
        );
    }
    let setup = track::TrackSetup { frames, cameras, shape, init, cue_params: model.cues.clone(), fps: 30.0 };
    let opts = FilterOptions {
        particles: a.particles,
        layers: a.layers.max(1),
        first_layers: a.first_layers.max(1),
        seed: a.seed,
        prior_spread: a.prior_spread,
        start_boost: a.start_boost,
        start_frames: a.start_frames,
        min_ess_fraction: a.min_ess_fraction,
        ..Default::default()
    };
    Ok((setup, opts, prior, model))
}

fn track(a: &TrackArgs, quiet: bool) -> anyhow::Result<TrackSummary> {
    use sillywalk::filter::track;
    use sillywalk::likelihood::{CpuLikelihood, CueSet, Likelihood};
    let (setup, opts, prior, model) = track_inputs(a)?;
    let mut cpu = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
    let mut gpu = None;
    if !a.no_likelihood && a.backend == "gpu" {
        match GpuContext::new()
            .and_then(|ctx| sillywalk::gpu::likelihood::GpuLikelihood::new(ctx, model.clone(), CueSet::ALL))
        {
            Ok(g) => gpu = Some(g),
            Err(e) => eprintln!("track: no GPU ({e}); using the CPU path"),
        }
    } else if a.backend != "gpu" && a.backend != "cpu" {
        anyhow::bail!("--backend must be gpu or cpu");
    }
    let (backend, adapter) = match (&gpu, a.no_likelihood) {
        (_, true) => ("none".to_string(), "none".to_string()),
        (Some(g), _) => ("gpu".to_string(), g.backend()),
        (None, _) => ("cpu".to_string(), "none".to_string()),
    };
    let lk: Option<&mut dyn Likelihood> = if a.no_likelihood {
        None
    } else if let Some(g) = gpu.as_mut() {
        Some(g)
    } else {
        Some(&mut cpu)
    };
    let pb = progress_bar(setup.frames.len() as u64, quiet, "track");
    let r = track::run(&setup, &opts, prior.as_ref(), lk, &mut |k, _| pb.set_position(k as u64))?;
    pb.finish_and_clear();
    let lost = r.estimates.iter().filter(|e| e.lost).count();
    if lost > 0 {
        eprintln!("track: every particle was impossible in {lost} frames (kept the prior's prediction there)");
    }
    track::write_outputs(&a.out, &setup, &r, &backend, a.particles)?;
    let mean_ess = r.estimates.iter().map(|e| e.ess).sum::<f32>() / r.estimates.len() as f32;
    let fps = r.estimates.len() as f64 / r.seconds;
    let line = format!(
        "track: frames={} particles={} layers={} prior={} backend={} adapter=\"{}\" frames_per_s={:.2} mean_ess={:.1} lost_frames={} out={}",
        r.estimates.len(),
        a.particles,
        opts.layers,
        prior.name(),
        backend,
        adapter,
        fps,
        mean_ess,
        lost,
        a.out.display()
    );
    Ok(TrackSummary { frames: r.estimates.len(), backend, frames_per_s: fps, mean_ess, line })
}

/// Where the bundled data lives: `SILLYWALK_ASSETS`, or the crate's `assets/`.
fn assets_dir() -> PathBuf {
    std::env::var_os("SILLYWALK_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"))
}

/// The demo's sequence: `frames` frames of the bundled DeepMimic walk
/// rendered into `out` (three-quarter view, cluttered background, noise),
/// the first frame's 2D joints written as a 2D pose detector would give
/// them, and the `track` arguments that follow it from there.
fn demo_sequence(
    out: &Path,
    frames: usize,
    particles: usize,
    cpu: bool,
    prior: &str,
    seed: u64,
    quiet: bool,
) -> anyhow::Result<(sillywalk::synth::Truth, TrackArgs)> {
    let walk = assets_dir().join("mocap/deepmimic/humanoid3d_walk.txt");
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let params = sillywalk::synth::SynthParams { frames: Some(frames), view_deg: 45.0, seed, ..Default::default() };
    let pb = progress_bar(frames as u64, quiet, "synth");
    let truth = sillywalk::synth::synthesize(&walk, out, &params, &mut |k, _| pb.set_position(k as u64))?;
    pb.finish_and_clear();
    // The first frame's 2D joints, as a 2D pose detector would give them.
    let j2d: Vec<[glam::Vec2; body::NUM_JOINTS]> = vec![std::array::from_fn(|j| {
        glam::Vec2::new(truth.frames[0].joints2d_px[j][0], truth.frames[0].joints2d_px[j][1])
    })];
    let init = out.join("joints2d.json");
    sillywalk::error::write_atomic(&init, sillywalk::lift::keypoints::joints2d_json(&j2d).as_bytes())?;
    let args = TrackArgs {
        frames: out.join("frames"),
        init: Some(init),
        truth: None,
        camera: Some(out.join("truth.json")),
        particles,
        prior: prior.into(),
        prior_model: None,
        layers: 1,
        first_layers: 1,
        backend: if cpu { "cpu".into() } else { "gpu".into() },
        no_likelihood: false,
        model: None,
        stature: 1.75,
        prior_spread: 1.0,
        start_boost: 0.0,
        start_frames: 10.0,
        min_ess_fraction: 0.2,
        out: out.join("track"),
        seed,
    };
    Ok((truth, args))
}

/// `sillywalk agreement`: per filter seed, the demo's sequence tracked on the GPU
/// (every frame's likelihoods also computed on the CPU, on the same
/// particles), on the CPU, on the CPU with its likelihood perturbed by the
/// GPU–CPU difference just measured (and by a hundredth of it), and on the
/// CPU with other filter draws; the tracks compared pairwise.
fn agreement(
    out: &Path,
    particles: usize,
    seeds: u64,
    frames: usize,
    prior: &str,
    min_ess_fraction: f32,
    quiet: bool,
) -> anyhow::Result<()> {
    use sillywalk::eval::agreement::{Paired, Perturbed};
    use sillywalk::eval::sequence::{compare, evaluate};
    use sillywalk::filter::{track, FilterOptions};
    use sillywalk::likelihood::{CpuLikelihood, CueSet, Likelihood};
    if seeds == 0 || frames < 2 || particles == 0 {
        anyhow::bail!("agreement needs --seeds ≥ 1, --frames ≥ 2 and --particles ≥ 1");
    }
    let mut rows = Vec::new();
    let mut totals = [0.0f32; 4];
    let mut rel_totals = [0.0f32; 4];
    let mut errs = [0.0f32; 4];
    let mut cpu_errs = 0.0f32;
    let (mut rel_rms_all, mut rel_max_all, mut est_max_all) = (0.0f64, 0.0f32, 0.0f32);
    let mut counted = 0usize;
    let mut adapter = String::new();
    // The demo's sequence (its rendering of seed 1), tracked with each seed's filter draws.
    let (truth, mut args) = demo_sequence(out, frames, particles, false, prior, 1, quiet)?;
    args.min_ess_fraction = min_ess_fraction;
    for seed in 1..=seeds {
        let dir = out.join(format!("seed{seed}"));
        std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
        args.seed = seed;
        let (setup, opts, motion, model) = track_inputs(&args)?;
        let ctx =
            GpuContext::new().map_err(|e| anyhow::anyhow!("agreement: needs a GPU adapter to compare with ({e})"))?;
        let mut gpu = sillywalk::gpu::likelihood::GpuLikelihood::new(ctx, model.clone(), CueSet::ALL)?;
        adapter = gpu.backend();
        let mut cpu = CpuLikelihood { model: model.clone(), cues: CueSet::ALL };
        let pb = progress_bar(5 * setup.frames.len() as u64, quiet, &format!("seed {seed}"));
        let mut done = 0u64;
        // Each track is written as a poses.json, which eval reads.
        let mut run = |lk: &mut dyn Likelihood, opts: &FilterOptions, name: &str| -> anyhow::Result<PathBuf> {
            let r = track::run(&setup, opts, motion.as_ref(), Some(lk), &mut |k, _| pb.set_position(done + k as u64))?;
            done += setup.frames.len() as u64;
            let json = track::poses_json(&setup, &r, name, opts.particles);
            let path = dir.join(format!("poses-{name}.json"));
            sillywalk::error::write_atomic(&path, json.to_string().as_bytes())?;
            Ok(path)
        };
        let mut paired =
            Paired { primary: &mut gpu, other: &mut cpu, min_ess_fraction: opts.min_ess_fraction, frames: vec![] };
        let g = run(&mut paired, &opts, "gpu")?;
        let checked = std::mem::take(&mut paired.frames);
        let rel_rms = (checked.iter().map(|f| (f.rel_rms as f64).powi(2)).sum::<f64>() / checked.len().max(1) as f64)
            .sqrt() as f32;
        let rel_max = checked.iter().map(|f| f.rel_max).fold(0.0, f32::max);
        let est_max = checked.iter().map(|f| f.estimate_mm).fold(0.0, f32::max);
        rel_rms_all += (rel_rms as f64).powi(2);
        rel_max_all = rel_max_all.max(rel_max);
        est_max_all = est_max_all.max(est_max);
        counted += 1;
        let c = run(&mut cpu, &opts, "cpu")?;
        let p1 = run(&mut Perturbed::new(&mut cpu, rel_rms, 1000 + seed), &opts, "cpu-perturbed")?;
        let p2 = run(&mut Perturbed::new(&mut cpu, rel_rms / 100.0, 2000 + seed), &opts, "cpu-perturbed-small")?;
        let other = FilterOptions { seed: opts.seed + 1000, ..opts.clone() };
        let o = run(&mut cpu, &other, "cpu-other-seed")?;
        pb.finish_and_clear();
        let cpu_err = evaluate(&truth, &c)?.rel_mpjpe_mm;
        cpu_errs += cpu_err;
        let pairs = [
            ("GPU vs CPU", &g, format!("{rel_rms:.1e}")),
            ("CPU vs CPU, likelihood × (1 + ε·z)", &p1, format!("{rel_rms:.1e}")),
            ("CPU vs CPU, likelihood × (1 + ε/100·z)", &p2, format!("{:.1e}", rel_rms / 100.0)),
            ("CPU vs CPU, other filter seed", &o, "–".to_string()),
        ];
        for (i, (name, r, eps)) in pairs.iter().enumerate() {
            let d = compare(r, &c)?;
            let first_err = evaluate(&truth, r)?.rel_mpjpe_mm;
            totals[i] += d.mean_mm;
            rel_totals[i] += d.rel_mean_mm;
            errs[i] += first_err;
            rows.push(format!(
                "| {seed} | {name} | {eps} | {:.1} | {:.1} | {:.1} | {} | {:.1} | {cpu_err:.1} |",
                d.mean_mm, d.rel_mean_mm, d.max_mm, d.agree_frames, first_err
            ));
        }
        if !quiet {
            eprintln!(
                "agreement: seed {seed}: GPU vs CPU likelihood on the same particles: relative difference rms {rel_rms:.2e}, max {rel_max:.2e}; the frame's estimate from the same cloud differs by at most {est_max:.3} mm"
            );
        }
    }
    println!("| seed | tracks | ε | distance mm | root-aligned mm | max mm | frames within 10 mm | rel. MPJPE mm (first) | rel. MPJPE mm (CPU) |");
    println!("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for r in &rows {
        println!("{r}");
    }
    let n = counted.max(1) as f32;
    println!(
        "agreement: seeds={seeds} frames={frames} particles={particles} prior={prior} adapter=\"{adapter}\" likelihood_rel_rms={:.2e} likelihood_rel_max={rel_max_all:.2e} same_cloud_estimate_mm_max={est_max_all:.3} gpu_cpu_mm={:.1} cpu_perturbed_mm={:.1} cpu_perturbed_small_mm={:.1} cpu_other_seed_mm={:.1} gpu_cpu_rel_mm={:.1} cpu_perturbed_rel_mm={:.1} cpu_perturbed_small_rel_mm={:.1} cpu_other_seed_rel_mm={:.1} gpu_rel_mpjpe_mm={:.1} cpu_rel_mpjpe_mm={:.1}",
        (rel_rms_all / counted.max(1) as f64).sqrt(),
        totals[0] / n,
        totals[1] / n,
        totals[2] / n,
        totals[3] / n,
        rel_totals[0] / n,
        rel_totals[1] / n,
        rel_totals[2] / n,
        rel_totals[3] / n,
        errs[0] / n,
        cpu_errs / n
    );
    Ok(())
}

fn demo(out: &Path, particles: usize, cpu: bool, prior: &str, seed: u64, quiet: bool) -> anyhow::Result<()> {
    let say = |s: String| {
        if !quiet {
            eprintln!("{s}")
        }
    };
    say("demo: renders 60 frames of the bundled DeepMimic walk (three-quarter view, a cluttered real".into());
    say("      background, sensor noise), tracks it from the first frame's 2D joints with the particle".into());
    say("      filter (learned motion prior, learned likelihood), and measures the track against the truth.".into());
    let t = Instant::now();
    let (truth, args) = demo_sequence(out, 60, particles, cpu, prior, seed, quiet)?;
    let synth_s = t.elapsed().as_secs_f64();
    say(format!("      rendered {} frames with truth into {} in {synth_s:.2} s", truth.frames.len(), out.display()));
    let track_dir = args.out.clone();
    let summary = track(&args, quiet)?;
    say(format!("      {}", summary.line));
    let r = sillywalk::eval::sequence::evaluate(&truth, &track_dir.join("poses.json"))?;
    let plot = track_dir.join("error.png");
    sillywalk::eval::sequence::plot(&r.per_frame_rel_mm)
        .save(&plot)
        .map_err(|e| anyhow::anyhow!("{}: {e}", plot.display()))?;
    say(format!("      overlays in {}, error plot {}", track_dir.join("overlay").display(), plot.display()));
    println!(
        "demo: frames={} particles={} prior={} backend={} rel_mpjpe_mm={:.1} pa_mpjpe_mm={:.1} mpjpe_mm={:.1} err2d_px={:.1} pck150={:.3} frames_per_s={:.2} mean_ess={:.1} out={}",
        summary.frames,
        particles,
        prior,
        summary.backend,
        r.rel_mpjpe_mm,
        r.pa_mpjpe_mm,
        r.mpjpe_mm,
        r.err2d_px,
        r.pck150,
        summary.frames_per_s,
        summary.mean_ess,
        out.display()
    );
    Ok(())
}

fn learn_prior(
    motion: &[PathBuf],
    walking: &[PathBuf],
    out: &Path,
    fps: f32,
    inflate: f32,
    holdout: &[PathBuf],
) -> anyhow::Result<()> {
    use sillywalk::prior::{one_step_error, poses_at, walking::find_cycles, LearnInput, MotionModels};
    if !(fps > 0.0) || !(inflate > 0.0) {
        anyhow::bail!("--fps and --inflate must be positive");
    }
    let clips = motion.iter().map(|m| mocap::load(m, &Default::default())).collect::<Result<Vec<_>, _>>()?;
    let mut widx = Vec::new();
    for w in walking {
        let i = motion
            .iter()
            .position(|m| m == w)
            .ok_or_else(|| anyhow::anyhow!("{}: a --walking clip must also be given to --motion", w.display()))?;
        widx.push(i);
    }
    if walking.is_empty() {
        widx = (0..clips.len()).collect();
    }
    for &i in &widx {
        let (_, poses) = poses_at(&clips[i], fps)?;
        let cc =
            find_cycles(&poses, clips[i].looped, fps, sillywalk::prior::walking::WalkingOptions::default().period_s);
        let lengths: Vec<String> = cc.cycles.iter().map(|c| c.frames.to_string()).collect();
        println!(
            "cycles: clip={} looped={} period_frames={} cycles={} lengths=[{}]",
            clips[i].path.display(),
            clips[i].looped,
            cc.period.map(|p| format!("{:.2}", p.frames)).unwrap_or_else(|| "none".into()),
            cc.cycles.len(),
            lengths.join(",")
        );
    }
    let models = MotionModels::learn(
        &LearnInput { clips: &clips, walking: &widx, walking_optional: walking.is_empty() },
        fps,
        inflate,
    )?;
    if models.walking.is_none() {
        eprintln!("learn: no walking model (the clips hold fewer than two walking cycles); give the walking clips with --walking");
    }
    models.write(out)?;
    let w = models.walking.as_ref();
    println!(
        "learn: model=motion_priors clips={} walking_cycles={} walking_rank={} period_frames={} svd_iterations={} textural_windows={} out={}",
        clips.len(),
        w.map(|w| w.cycles.len()).unwrap_or(0),
        w.map(|w| w.rank()).unwrap_or(0),
        w.map(|w| format!("{:.1}", w.period_frames)).unwrap_or_else(|| "NaN".into()),
        w.map(|w| w.iterations).unwrap_or(0),
        models.textural.levels.last().map(|l| l.next.len()).unwrap_or(0),
        out.display()
    );
    for h in holdout {
        let clip = mocap::load(h, &Default::default())?;
        let (rt, mut poses) = poses_at(&clip, fps)?;
        if clip.looped {
            // Two cycles: the prediction runs across the loop's seam too.
            poses = sillywalk::prior::cycles::unroll_loop(&poses, 2);
        }
        let mut errs = Vec::new();
        for name in ["smooth", "walking", "textural"] {
            let e = match models.prior(name) {
                Ok(p) => one_step_error(p.as_ref(), &rt.shape, &poses).map(|e| e * 1000.0),
                Err(_) => None,
            };
            errs.push(e.map(|e| format!("{e:.1}")).unwrap_or_else(|| "NaN".into()));
        }
        println!(
            "prior_eval: holdout={} frames={} smooth_mpjpe_mm={} walking_mpjpe_mm={} textural_mpjpe_mm={}",
            h.display(),
            poses.len(),
            errs[0],
            errs[1],
            errs[2]
        );
    }
    Ok(())
}

fn mocap_cycles(src: &SourceArgs, fps: f32) -> anyhow::Result<()> {
    use sillywalk::prior::{
        poses_at,
        walking::{find_cycles, WalkingOptions},
    };
    let (clip, _) = load(src)?;
    let (_, poses) = poses_at(&clip, fps)?;
    let cc = find_cycles(&poses, clip.looped, fps, WalkingOptions::default().period_s);
    let Some(p) = cc.period else {
        println!(
            "cycles: clip={} frames={} period_frames=none cycles=0 (nothing repeats at a walking cadence)",
            clip.path.display(),
            poses.len()
        );
        return Ok(());
    };
    for (i, c) in cc.cycles.iter().enumerate() {
        println!(
            "cycle {i}: start={} frames={} seconds={:.2} mismatch={:.3}",
            c.start,
            c.frames,
            c.frames as f32 / fps,
            c.mismatch
        );
    }
    println!(
        "cycles: clip={} frames={} looped={} searched_frames={} period_frames={:.2} score={:.3} cycles={}",
        clip.path.display(),
        poses.len(),
        clip.looped,
        cc.features.len() + 1,
        p.frames,
        p.score,
        cc.cycles.len()
    );
    Ok(())
}

fn walk(epsilon: f32, frames: usize, seed: u64, model: Option<&Path>, out: &Path) -> anyhow::Result<()> {
    if !epsilon.is_finite() || epsilon < 0.0 {
        anyhow::bail!("--epsilon must be a non-negative number, got {epsilon}");
    }
    if frames == 0 {
        anyhow::bail!("--frames must be at least 1");
    }
    let path = model.map(Path::to_path_buf).unwrap_or_else(sillywalk::prior::MotionModels::bundled_path);
    let models = sillywalk::prior::MotionModels::read(&path)?;
    let w =
        models.walking.as_ref().ok_or_else(|| anyhow::anyhow!("{}: the file has no walking model", path.display()))?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let poses = w.generate(epsilon, frames, &mut rng);
    bvh::write(out, &w.shape, &poses, w.fps)?;
    let travel =
        glam::Vec2::new(poses.last().unwrap()[0] - poses[0][0], poses.last().unwrap()[2] - poses[0][2]).length();
    println!(
        "walk: epsilon={epsilon} frames={frames} seed={seed} fps={} travel_m={travel:.2} out={}",
        w.fps,
        out.display()
    );
    Ok(())
}
