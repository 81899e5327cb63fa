//! The `sillywalk` command line: one module per subcommand, each an `Args`
//! struct and a `run` that returns the summary line; `output` prints.

mod agreement;
mod baseline;
mod bench;
mod demo;
mod detect;
mod eval;
mod import;
mod inputs;
mod learn;
mod lift;
mod lift_eval;
mod mocap;
mod output;
mod probe;
mod synth;
mod track;
mod walk;

use clap::{Parser, Subcommand, ValueEnum};
pub use output::{Printer, Summary};

#[derive(Parser)]
#[command(name = "sillywalk", version, about = "3D human motion from monocular grayscale video")]
pub struct Cli {
    /// Print only the summary line (and errors)
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The embedded default: render a walk, track it from its first frame's 2D joints, measure the track
    Demo(demo::Args),
    /// GPU against CPU on the demo's sequence: the likelihoods on the same particles, and the two tracks against what a perturbation of that size does to a CPU track
    Agreement(agreement::Args),
    /// Render a motion file into frames and truth.json
    Synth(synth::Args),
    /// Sample a (silly) walk from the learned walking model into BVH
    Walk(walk::Args),
    /// Fit the learned models
    Learn {
        #[command(subcommand)]
        cmd: learn::Cmd,
    },
    /// Score poses around the truth: does the likelihood prefer it, and where does it peak?
    Probe(probe::Args),
    /// Track a folder of frames from an initial pose
    Track(track::Args),
    /// Detect the person's 2D (and 3D) landmarks in every frame with the built-in BlazePose models
    Detect(detect::Args),
    /// Compare poses.json with truth.json (or with another track)
    Eval(eval::Args),
    /// 2D joints to a 3D skeleton (Lao, Han & de With)
    Lift(lift::Args),
    /// The lifting experiment: real capture projected, noised, lifted back; a table of errors
    LiftEval(lift_eval::Args),
    /// Particles per second of the likelihood: CPU path against GPU path (or the k-NN search with --knn)
    Bench(bench::Args),
    /// What a track of real footage must beat: a flat skeleton, MediaPipe's 3D
    Baseline(baseline::Args),
    /// Real recordings as a truth.json
    Import {
        #[command(subcommand)]
        cmd: import::Cmd,
    },
    /// Inspect and convert motion files
    Mocap {
        #[command(subcommand)]
        cmd: mocap::Cmd,
    },
}

/// Runs the parsed command; its summary line is printed by `main`.
pub fn dispatch(cli: &Cli) -> anyhow::Result<Summary> {
    let p = Printer::new(cli.quiet);
    let done = match &cli.cmd {
        Cmd::Demo(a) => demo::run(a, &p),
        Cmd::Agreement(a) => agreement::run(a, &p),
        Cmd::Synth(a) => synth::run(a, &p),
        Cmd::Walk(a) => walk::run(a, &p),
        Cmd::Learn { cmd } => learn::run(cmd, &p),
        Cmd::Probe(a) => probe::run(a, &p),
        Cmd::Track(a) => track::run(a, &p).map(|t| t.summary),
        Cmd::Detect(a) => detect::run(a, &p),
        Cmd::Eval(a) => eval::run(a, &p),
        Cmd::Lift(a) => lift::run(a, &p),
        Cmd::LiftEval(a) => lift_eval::run(a, &p),
        Cmd::Bench(a) => bench::run(a, &p),
        Cmd::Baseline(a) => baseline::run(a, &p),
        Cmd::Import { cmd } => import::run(cmd, &p),
        Cmd::Mocap { cmd } => mocap::run(cmd, &p),
    };
    if done.is_ok() {
        p.flush();
    }
    done
}

/// An error and its causes on one line, control characters (a newline in a
/// file name) escaped so that the line stays one line.
pub fn one_line(e: &anyhow::Error) -> String {
    let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
    msg.join(": ").chars().flat_map(|c| if c.is_control() { c.escape_default().collect() } else { vec![c] }).collect()
}

/// The motion prior a tracker predicts with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PriorArg {
    /// Smooth motion (a damped random walk learned from capture)
    Smooth,
    /// The learned cyclic walking model
    Walking,
    /// The "textural" k-NN model of motion capture
    Textural,
}

impl PriorArg {
    /// The prior's name in the motion-prior file.
    pub fn name(self) -> &'static str {
        match self {
            PriorArg::Smooth => "smooth",
            PriorArg::Walking => "walking",
            PriorArg::Textural => "textural",
        }
    }
}

/// Where the likelihood runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// The WGSL kernel (falls back to the CPU when there is no adapter)
    Gpu,
    /// The CPU reference
    Cpu,
}

/// An image cue of the likelihood.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CueArg {
    Edge,
    Ridge,
    Motion,
    /// The frame's 2D keypoints, where given
    Keypoints,
    All,
    /// The keypoints, and the image cues on frames without keypoints enough
    Auto,
}

/// The cue set named by a list of `--cues` values.
pub fn cue_set(cues: &[CueArg]) -> sillywalk::likelihood::CueSet {
    let has = |c: CueArg| cues.contains(&c) || cues.contains(&CueArg::All) || cues.contains(&CueArg::Auto);
    // (`all` is every cue; where there are no keypoints their term is neutral.)
    sillywalk::likelihood::CueSet {
        edge: has(CueArg::Edge),
        ridge: has(CueArg::Ridge),
        motion: has(CueArg::Motion),
        keypoints: has(CueArg::Keypoints),
    }
}

/// The `--cues` value as given, for the summary line (`all`, `edge,ridge`).
pub fn cue_names(cues: &[CueArg]) -> String {
    let names: Vec<String> =
        cues.iter().map(|c| c.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default()).collect();
    names.join(",")
}

/// A number given on the command line that must lie in `range` (and be finite).
pub fn check_range(flag: &str, v: f32, range: std::ops::RangeInclusive<f32>) -> anyhow::Result<()> {
    if !(v.is_finite() && range.contains(&v)) {
        anyhow::bail!("--{flag} must be a number from {} to {}, got {v}", range.start(), range.end());
    }
    Ok(())
}

/// A count given on the command line that must lie in `range`.
pub fn check_count(flag: &str, v: usize, range: std::ops::RangeInclusive<usize>) -> anyhow::Result<()> {
    if !range.contains(&v) {
        anyhow::bail!("--{flag} must be from {} to {}, got {v}", range.start(), range.end());
    }
    Ok(())
}
