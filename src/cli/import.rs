//! `sillywalk import pose2sim`: a triangulated real recording as a truth.json.

use super::inputs::{CameraArgs, KeypointArgs};
use super::{check_range, Printer, Summary};
use sillywalk::formats::truth;
use sillywalk::mocap::{import, trc};
use std::path::PathBuf;

#[derive(clap::Subcommand)]
pub enum Cmd {
    /// Pose2Sim's TRC (the BODY_25B keypoints of all cameras, triangulated) seen by one calibrated camera
    Pose2sim(Args),
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    camera: CameraArgs,
    /// The triangulated markers (Pose2Sim's .trc)
    #[arg(long)]
    trc: PathBuf,
    /// The camera's video: the truth takes its frame size (else the calibration's)
    #[arg(long)]
    video: Option<PathBuf>,
    /// The frames' size as read, relative to the video's (as `track --scale`)
    #[arg(long, default_value_t = 1.0)]
    scale: f32,
    /// Also measure how far the truth's 2D joints land from these keypoints
    #[command(flatten)]
    keypoints: KeypointArgs,
    /// The truth.json to write
    #[arg(long)]
    out: PathBuf,
}

pub fn run(cmd: &Cmd, p: &Printer) -> anyhow::Result<Summary> {
    let Cmd::Pose2sim(a) = cmd;
    check_range("scale", a.scale, 0.01..=4.0)?;
    let calib = a.camera.calibration()?.ok_or_else(|| anyhow::anyhow!("give --calib FILE (and --cam NAME)"))?;
    let (w, h) = match &a.video {
        Some(v) => {
            let info = sillywalk::video::probe(v)?;
            if let Some(note) = calib.check_frames(v, info.width, info.height, 1.0)? {
                p.note(note);
            }
            (info.width, info.height)
        }
        None => (calib.width, calib.height),
    };
    let size = |d: u32| ((d as f32 * a.scale).round() as u32).max(1);
    let markers = trc::read(&a.trc)?;
    let imported = import::pose2sim_truth(&markers, &calib, size(w), size(h), a.scale)?;
    let mut s = Summary::new("import")
        .val("camera", &calib.name)
        .val("frames", imported.truth.frames.len())
        .num("fps", imported.truth.fps, 2)
        .val("size", format!("{}x{}", imported.truth.width, imported.truth.height))
        .num("stature_m", imported.truth.shape.stature(), 3)
        .num("fit_mean_mm", imported.fit_mean_m * 1000.0, 1)
        .num("fit_max_mm", imported.fit_max_m * 1000.0, 1);
    if let Some(kp) = a.keypoints.read(Some(&calib), a.scale, Some(((size(w), size(h)), "the video's frames")), p)? {
        let r = sillywalk::eval::reprojection(&imported.truth, &kp, 0.5);
        s = s
            .num("reproj_median_px", r.median_px / a.scale, 1)
            .num("reproj_p90_px", r.p90_px / a.scale, 1)
            .val("reproj_points", r.points);
    }
    truth::write(&a.out, &imported.truth)?;
    Ok(s.path("out", &a.out))
}
