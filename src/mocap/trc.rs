//! TRC marker files (OpenSim's text format, as Pose2Sim writes them): a
//! header of keys and values, a row of marker names, a row of X1 Y1 Z1 …,
//! then one row per frame `Frame# Time x y z …`. An empty cell is a
//! marker missing in that frame.

use crate::error::{read_text, Error, Result};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The most markers and frames read (a full-body marker set has ~100 markers).
const MAX_MARKERS: usize = 1000;
const MAX_FRAMES: usize = 1_000_000;

/// A TRC file's markers, in the file's own axes and units converted to metres.
#[derive(Debug, Clone)]
pub struct Trc {
    pub path: PathBuf,
    pub fps: f32,
    pub markers: Vec<String>,
    /// Per frame: its `Frame#` and each marker's position (metres), `None` where missing.
    pub frames: Vec<(usize, Vec<Option<Vec3>>)>,
}

impl Trc {
    /// The index of a marker by name.
    pub fn marker(&self, name: &str) -> Option<usize> {
        self.markers.iter().position(|m| m == name)
    }
}

/// Reads a TRC file.
pub fn read(path: &Path) -> Result<Trc> {
    let text = read_text(path)?;
    let lines: Vec<&str> = text.lines().collect();
    let bad = |line: usize, msg: String| Error::file(path, format!("line {}: {msg}", line + 1));
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        return Err(Error::file(path, "not a TRC file (no PathFileType header and five header lines)"));
    }
    let keys: Vec<&str> = lines[1].split('\t').map(str::trim).collect();
    let vals: Vec<&str> = lines[2].split('\t').map(str::trim).collect();
    let value = |k: &str| keys.iter().position(|x| *x == k).and_then(|i| vals.get(i).copied());
    let fps = value("DataRate")
        .and_then(|v| v.parse::<f32>().ok())
        .filter(|f| f.is_finite() && *f > 0.0 && *f <= 10_000.0)
        .ok_or_else(|| bad(2, "DataRate is not a frame rate".into()))?;
    let unit = match value("Units") {
        Some("m") => 1.0,
        Some("cm") => 0.01,
        Some("mm") => 0.001,
        other => return Err(bad(2, format!("Units {other:?} is not m, cm or mm"))),
    };
    let names: Vec<&str> = lines[3].split('\t').map(str::trim).collect();
    if names.len() < 2 || names[0] != "Frame#" {
        return Err(bad(3, "the marker row does not start with Frame# and Time".into()));
    }
    let markers: Vec<String> = names[2..].iter().filter(|n| !n.is_empty()).map(|n| n.to_string()).collect();
    if markers.is_empty() || markers.len() > MAX_MARKERS {
        return Err(bad(3, format!("{} markers (1 to {MAX_MARKERS} read)", markers.len())));
    }
    let mut frames = Vec::new();
    for (ln, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        if frames.len() >= MAX_FRAMES {
            return Err(bad(ln, format!("more than {MAX_FRAMES} frames")));
        }
        let cells: Vec<&str> = line.split('\t').map(str::trim).collect();
        let frame_no =
            cells[0].parse::<usize>().map_err(|_| bad(ln, format!("Frame# '{}' is not a number", cells[0])))?;
        let mut pts = Vec::with_capacity(markers.len());
        for m in 0..markers.len() {
            let c = |k: usize| cells.get(2 + 3 * m + k).copied().unwrap_or("");
            let (x, y, z) = (c(0), c(1), c(2));
            if x.is_empty() && y.is_empty() && z.is_empty() {
                pts.push(None);
                continue;
            }
            let p = [x, y, z].map(|s| s.parse::<f32>().ok().filter(|v| v.is_finite() && v.abs() <= 1e6));
            match p {
                [Some(x), Some(y), Some(z)] => pts.push(Some(Vec3::new(x, y, z) * unit)),
                _ => return Err(bad(ln, format!("marker {} is not three finite numbers", markers[m]))),
            }
        }
        frames.push((frame_no, pts));
    }
    if frames.is_empty() {
        return Err(Error::file(path, "no frames"));
    }
    Ok(Trc { path: path.to_path_buf(), fps, markers, frames })
}
