//! `sillywalk synth`: render a motion file into frames and truth.json.

use super::{check_range, Printer, Summary};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Motion file (BVH, AMC or DeepMimic)
    #[arg(long)]
    motion: PathBuf,
    /// Output folder: DIR/frames/000000.png …, DIR/truth.json and DIR/keypoints.json (the true 2D joints with a detector's errors)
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
    /// A bundled background chosen by the seed (any of the eight)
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
    /// The detector keypoints written to DIR/keypoints.json: σ of their jitter, pixels
    #[arg(long, default_value_t = 3.0)]
    keypoint_noise_px: f32,
    /// … the fraction of joints missed
    #[arg(long, default_value_t = 0.05)]
    keypoint_drop: f32,
    /// … the fraction of left–right pairs swapped
    #[arg(long, default_value_t = 0.02)]
    keypoint_swap: f32,
    /// … and frames FROM:COUNT in which the detector finds nobody (e.g. 300:30)
    #[arg(long, value_parser = parse_gap)]
    keypoint_gap: Option<(usize, usize)>,
}

fn parse_gap(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("'{s}' is not FROM:COUNT (two whole numbers of frames, e.g. 300:30)");
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    Ok((a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?))
}

/// Frames `synth` renders at most (a long clip at 120 fps is 10 minutes).
const MAX_FRAMES: usize = 100_000;

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    check_range("view-deg", a.view_deg, -360.0..=360.0)?;
    check_range("distance", a.distance, 0.5..=100.0)?;
    check_range("camera-height", a.camera_height, -10.0..=50.0)?;
    check_range("noise", a.noise, 0.0..=255.0)?;
    check_range("keypoint-noise-px", a.keypoint_noise_px, 0.0..=1000.0)?;
    check_range("keypoint-drop", a.keypoint_drop, 0.0..=1.0)?;
    check_range("keypoint-swap", a.keypoint_swap, 0.0..=1.0)?;
    if let Some(t) = a.tilt_deg {
        check_range("tilt-deg", t, -60.0..=60.0)?;
    }
    if let Some(f) = a.fps {
        check_range("fps", f, 1.0..=1000.0)?;
    }
    if let Some(n) = a.frames {
        super::check_count("frames", n, 1..=MAX_FRAMES)?;
    }
    if !(16..=8192).contains(&a.width) || !(16..=8192).contains(&a.height) {
        anyhow::bail!("--width and --height must be from 16 to 8192 pixels");
    }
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
    let pb = p.progress(0, "synth");
    let t = Instant::now();
    let truth = sillywalk::synth::synthesize(&a.motion, &a.out, &params, &mut |k, n| {
        pb.set_length(n as u64);
        pb.set_position(k as u64);
    })?;
    pb.finish_and_clear();
    let noise = sillywalk::synth::KeypointNoise {
        sigma_px: a.keypoint_noise_px,
        drop: a.keypoint_drop,
        swap: a.keypoint_swap,
        gap: a.keypoint_gap,
    };
    let (kp, face_feet) = sillywalk::synth::noisy_detections(&truth, &noise, a.seed);
    let indexed: Vec<_> = truth.frames.iter().map(|f| f.index).zip(kp).collect();
    let kp_path = a.out.join("keypoints.json");
    sillywalk::error::write_atomic(
        &kp_path,
        sillywalk::formats::joints2d::to_json_with_confidence(&indexed, &face_feet).as_bytes(),
    )?;
    Ok(Summary::new("synth")
        .val("frames", truth.frames.len())
        .val("width", truth.width)
        .val("height", truth.height)
        .val("fps", super::mocap::fps_rounded(truth.fps))
        .num("seconds", t.elapsed().as_secs_f64(), 2)
        .path("out", &a.out)
        .path("keypoints", &kp_path))
}
