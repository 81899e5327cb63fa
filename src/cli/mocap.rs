//! `sillywalk mocap`: inspect and convert motion files.

use super::{check_range, Printer, Summary};
use sillywalk::body;
use sillywalk::mocap::{self, bvh, retarget};
use sillywalk::prior::{poses_at, walking::find_cycles, walking::WalkingOptions};
use std::path::PathBuf;

#[derive(clap::Subcommand)]
pub enum Cmd {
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

#[derive(clap::Args)]
pub struct SourceArgs {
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

impl SourceArgs {
    fn load(&self) -> anyhow::Result<(mocap::Clip, retarget::Retargeted)> {
        if let Some(u) = self.unit_m {
            check_range("unit-m", u, 1e-4..=100.0)?;
        }
        if let Some(f) = self.fps {
            check_range("fps", f, 1.0..=1000.0)?;
        }
        let opts = mocap::LoadOptions { unit_m: self.unit_m, fps: self.fps, asf: self.asf.clone() };
        let clip = mocap::load(&self.file, &opts)?;
        let map = self.joint_map.as_deref().map(retarget::read_joint_map).transpose()?;
        let rt = retarget::retarget(&clip, map.as_ref())?;
        Ok((clip, rt))
    }
}

/// Frame rates as people write them: 1/0.033332 s is "30", 1/0.0416667 s is "24".
pub fn fps_rounded(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

pub fn run(cmd: &Cmd, p: &Printer) -> anyhow::Result<Summary> {
    match cmd {
        Cmd::Info { src } => info(src, p),
        Cmd::Convert { src, out } => convert(src, out),
        Cmd::Cycles { src, sample_fps } => cycles(src, *sample_fps, p),
    }
}

fn info(src: &SourceArgs, p: &Printer) -> anyhow::Result<Summary> {
    let (clip, rt) = src.load()?;
    let outside = rt.poses.iter().filter(|q| !body::is_valid(q)).count();
    p.line(format!("file: {} ({})", clip.path.display(), clip.format));
    p.line(format!("rig: {}  unit: {} m", rt.rig, clip.unit_m));
    p.line(format!("fitted stature: {:.3} m; frames outside the joint limits: {outside}", rt.shape.stature()));
    Ok(Summary::new("mocap")
        .val("frames", clip.frames.len())
        .val("fps", fps_rounded(clip.fps))
        .val("joints", clip.joint_names.len())
        .num("duration_s", clip.duration_s(), 3)
        .num("retarget_mean_mm", rt.mean_error * 1000.0, 2)
        .num("retarget_max_mm", rt.max_error * 1000.0, 2))
}

fn convert(src: &SourceArgs, out: &std::path::Path) -> anyhow::Result<Summary> {
    let (clip, rt) = src.load()?;
    bvh::write(out, &rt.shape, &rt.poses, clip.fps)?;
    Ok(Summary::new("mocap").val("frames", rt.poses.len()).val("fps", fps_rounded(clip.fps)).path("out", out).num(
        "retarget_mean_mm",
        rt.mean_error * 1000.0,
        2,
    ))
}

fn cycles(src: &SourceArgs, fps: f32, p: &Printer) -> anyhow::Result<Summary> {
    check_range("sample-fps", fps, 1.0..=1000.0)?;
    let (clip, _) = src.load()?;
    let (_, poses) = poses_at(&clip, fps)?;
    let cc = find_cycles(&poses, clip.looped, fps, WalkingOptions::default().period_s);
    let s = Summary::new("mocap").path("clip", &clip.path).val("frames", poses.len()).val("looped", clip.looped);
    let Some(period) = cc.period else {
        p.note("mocap: nothing repeats at a walking cadence");
        return Ok(s.val("period_frames", "none").val("cycles", 0));
    };
    p.line("| cycle | start | frames | seconds | mismatch |");
    p.line("| ---: | ---: | ---: | ---: | ---: |");
    for (i, c) in cc.cycles.iter().enumerate() {
        p.line(format!("| {i} | {} | {} | {:.2} | {:.3} |", c.start, c.frames, c.frames as f32 / fps, c.mismatch));
    }
    Ok(s.val("searched_frames", cc.features.len() + 1)
        .num("period_frames", period.frames, 2)
        .num("score", period.score, 3)
        .val("cycles", cc.cycles.len()))
}
