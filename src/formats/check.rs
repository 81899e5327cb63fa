//! The checks every reader shares: counts, finite numbers, ranges — each
//! failure a message naming the field.

use crate::error::{Error, Result};
use std::path::Path;

/// `n` entries, or an error naming `what`.
pub fn count<T>(path: &Path, what: &str, v: &[T], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::file(path, format!("{what}: {} entries, not {n}", v.len())));
    }
    Ok(())
}

/// Every number finite and within ±`max`, or an error naming `what`.
pub fn finite(path: &Path, what: &str, v: impl IntoIterator<Item = f32>, max: f32) -> Result<()> {
    for x in v {
        if !(x.is_finite() && x.abs() <= max) {
            return Err(Error::file(path, format!("{what}: {x} is not a finite number within ±{max}")));
        }
    }
    Ok(())
}

/// A number in `lo..=hi`, or an error naming `what`.
pub fn within(path: &Path, what: &str, x: f32, lo: f32, hi: f32) -> Result<()> {
    if !(x.is_finite() && x >= lo && x <= hi) {
        return Err(Error::file(path, format!("{what}: {x} is not within {lo}..{hi}")));
    }
    Ok(())
}

/// JSON text parsed into `T`, or an error saying what the file is not.
pub fn parse<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = crate::error::read_text(path)?;
    serde_json::from_str(&text).map_err(|e| Error::file(path, format!("not {what}: {e}")))
}

/// What every per-frame file of the 15 joints starts with: a frame rate,
/// the joints' names in order, at least one frame.
pub fn header(path: &Path, fps: f32, joint_names: &[String], frames: usize) -> Result<()> {
    within(path, "fps", fps, 0.1, 1000.0)?;
    if joint_names != crate::body::JOINT_NAMES {
        return Err(Error::file(
            path,
            format!("joint_names: not the {} sillywalk joints in order", crate::body::NUM_JOINTS),
        ));
    }
    if frames == 0 {
        return Err(Error::file(path, "frames: none"));
    }
    Ok(())
}
