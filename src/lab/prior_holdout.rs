//! Each motion prior's one-step-ahead error on clips it was not trained on
//! (`sillywalk learn prior --holdout`).

use crate::error::Result;
use crate::prior::{one_step_error, poses_at, MotionModels};
use std::path::{Path, PathBuf};

/// The table's header rows (Markdown).
pub const HOLDOUT_HEADER: [&str; 2] =
    ["| holdout | frames | smooth mm | walking mm | textural mm |", "| --- | ---: | ---: | ---: | ---: |"];

/// One held-out clip's errors (mm, mean over the 15 joints); `None` where
/// the prior is absent or the clip too short.
#[derive(Debug, Clone)]
pub struct HoldoutRow {
    pub clip: PathBuf,
    pub frames: usize,
    pub smooth_mm: Option<f32>,
    pub walking_mm: Option<f32>,
    pub textural_mm: Option<f32>,
}

impl HoldoutRow {
    /// The Markdown row (`-` where there is no figure).
    pub fn row(&self) -> String {
        let f = |v: Option<f32>| v.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into());
        format!(
            "| {} | {} | {} | {} | {} |",
            self.clip.display(),
            self.frames,
            f(self.smooth_mm),
            f(self.walking_mm),
            f(self.textural_mm)
        )
    }
}

/// Every prior of `models` on every clip of `clips`, at `fps`.
pub fn holdout_errors(models: &MotionModels, clips: &[PathBuf], fps: f32) -> Result<Vec<HoldoutRow>> {
    clips.iter().map(|c| holdout_row(models, c, fps)).collect()
}

fn holdout_row(models: &MotionModels, path: &Path, fps: f32) -> Result<HoldoutRow> {
    let clip = crate::mocap::load(path, &Default::default())?;
    let (rt, mut poses) = poses_at(&clip, fps)?;
    if clip.looped {
        // Two cycles: the prediction runs across the loop's seam too.
        poses = crate::prior::cycles::unroll_loop(&poses, 2);
    }
    let err = |name: &str| {
        models.prior(name).ok().and_then(|p| one_step_error(p.as_ref(), &rt.shape, &poses)).map(|e| e * 1000.0)
    };
    Ok(HoldoutRow {
        clip: path.to_path_buf(),
        frames: poses.len(),
        smooth_mm: err("smooth"),
        walking_mm: err("walking"),
        textural_mm: err("textural"),
    })
}
