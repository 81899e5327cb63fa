//! The demo's sequence: the bundled DeepMimic walk rendered (three-quarter
//! view, cluttered background, noise), and its first frame's 2D joints
//! written as a 2D pose detector would give them.

use crate::body::NUM_JOINTS;
use crate::error::{write_atomic, Error, Result};
use crate::formats::Truth;
use glam::Vec2;
use std::path::{Path, PathBuf};

/// Frames of `sillywalk demo`.
pub const DEMO_FRAMES: usize = 60;
/// The demo's camera angle around the walker, degrees.
pub(crate) const DEMO_VIEW_DEG: f32 = 45.0;

/// A rendered sequence and the files a track of it reads.
pub struct DemoSequence {
    pub truth: Truth,
    pub truth_path: PathBuf,
    pub frames: PathBuf,
    /// The first frame's 2D joints (`joints2d.json`).
    pub keypoints: PathBuf,
}

/// Renders `frames` frames of the demo's walk into `out`.
pub fn render_demo_sequence(
    out: &Path,
    frames: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<DemoSequence> {
    let walk = crate::assets::mocap("deepmimic/humanoid3d_walk.txt");
    std::fs::create_dir_all(out).map_err(|e| Error::file(out, format!("cannot create the output folder: {e}")))?;
    let params =
        crate::synth::SynthParams { frames: Some(frames), view_deg: DEMO_VIEW_DEG, seed, ..Default::default() };
    let truth = crate::synth::synthesize(&walk, out, &params, progress)?;
    let first = &truth.frames[0].joints2d_px;
    let j2d: Vec<[Vec2; NUM_JOINTS]> = vec![std::array::from_fn(|j| Vec2::new(first[j][0], first[j][1]))];
    let keypoints = out.join("joints2d.json");
    write_atomic(&keypoints, crate::formats::joints2d::to_json(&j2d).as_bytes())?;
    Ok(DemoSequence { truth, truth_path: out.join("truth.json"), frames: out.join("frames"), keypoints })
}
