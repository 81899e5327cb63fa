//! Motion capture: readers for BVH, Acclaim ASF/AMC and DeepMimic motion
//! files, retargeting of their skeletons onto [`crate::body`], and a BVH
//! writer for the sillywalk skeleton.
//!
//! Every reader turns a file into a [`Clip`]: the global positions of the
//! source skeleton's joints per frame, in metres, y up. Retargeting works
//! from those positions alone, so it does not care how a rig parametrises
//! its rotations.

pub mod asf;
pub mod bvh;
pub mod deepmimic;
pub mod import;
pub mod retarget;
pub mod trc;

use crate::error::{Error, Result};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// A motion clip: source joint positions per frame (metres, y up).
#[derive(Debug, Clone)]
pub struct Clip {
    /// The motion file it was read from.
    pub path: PathBuf,
    /// `bvh`, `asf/amc` or `deepmimic`.
    pub format: &'static str,
    /// Frames per second.
    pub fps: f32,
    /// Source joint (or end site) names; `frames[f][j]` is the position of `joint_names[j]`.
    pub joint_names: Vec<String>,
    pub frames: Vec<Vec<Vec3>>,
    /// Metres per file length unit that was applied.
    pub unit_m: f32,
    /// The clip is one cycle that repeats (DeepMimic `"Loop": "wrap"`): its
    /// last frame is its first one again, moved on by a cycle's travel.
    pub looped: bool,
}

impl Clip {
    /// Duration in seconds.
    pub fn duration_s(&self) -> f32 {
        self.frames.len() as f32 / self.fps
    }
}

/// How to read a motion file.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Metres per length unit of a BVH file (inferred from the skeleton's size when absent).
    pub unit_m: Option<f32>,
    /// Frame rate of an AMC file (AMC files do not store one; CMU's are 120 fps).
    pub fps: Option<f32>,
    /// The ASF skeleton of an AMC file (by default `NAME.asf` or, CMU-style,
    /// `SUBJECT.asf` for `SUBJECT_TRIAL.amc`, beside it).
    pub asf: Option<PathBuf>,
}

/// The largest number a motion file may hold (a length of 10 km in mm, a
/// frame count of ten million): anything larger is a corrupt file.
pub(crate) const MAX_NUMBER: f32 = 1e7;

/// Reads a motion file, choosing the reader by its extension (`.bvh`, `.amc`)
/// or, for anything else, by its content (a DeepMimic JSON object with `Frames`).
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Clip> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default();
    let clip = match ext.as_str() {
        "bvh" => bvh::read(path, opts.unit_m)?,
        "amc" => {
            let asf = match &opts.asf {
                Some(a) => a.clone(),
                None => asf::find_asf(path)?,
            };
            asf::read(&asf, path, opts.fps.unwrap_or(asf::DEFAULT_AMC_FPS))?
        }
        "asf" => return Err(Error::file(path, "an ASF file holds a skeleton but no motion: give its AMC file")),
        _ => deepmimic::read(path)?,
    };
    if clip.frames.is_empty() {
        return Err(Error::file(path, "the motion has no frames"));
    }
    if let Some((f, j)) = first_non_finite(&clip) {
        return Err(Error::file(path, format!("frame {f}: joint '{}' has a non-finite position", clip.joint_names[j])));
    }
    Ok(clip)
}

fn first_non_finite(clip: &Clip) -> Option<(usize, usize)> {
    for (f, frame) in clip.frames.iter().enumerate() {
        if let Some(j) = frame.iter().position(|p| !p.is_finite()) {
            return Some((f, j));
        }
    }
    None
}

/// A whitespace tokenizer that remembers line numbers, for error messages.
pub(crate) struct Tokens<'a> {
    path: &'a Path,
    items: Vec<(usize, &'a str)>,
    pos: usize,
}

impl<'a> Tokens<'a> {
    pub(crate) fn new(path: &'a Path, text: &'a str) -> Self {
        let items = text.lines().enumerate().flat_map(|(i, l)| l.split_whitespace().map(move |t| (i + 1, t))).collect();
        Tokens { path, items, pos: 0 }
    }

    pub(crate) fn err(&self, msg: impl std::fmt::Display) -> Error {
        match self.items.get(self.pos.min(self.items.len().saturating_sub(1))) {
            Some((line, _)) if self.pos < self.items.len() => Error::file(self.path, format!("line {line}: {msg}")),
            _ => Error::file(self.path, format!("unexpected end of file (truncated?): {msg}")),
        }
    }

    pub(crate) fn next(&mut self) -> Result<&'a str> {
        match self.items.get(self.pos) {
            Some((_, t)) => {
                self.pos += 1;
                Ok(t)
            }
            None => Err(self.err("expected more")),
        }
    }

    pub(crate) fn expect(&mut self, want: &str) -> Result<()> {
        let at = self.pos;
        let t = self.next()?;
        if t.eq_ignore_ascii_case(want) {
            Ok(())
        } else {
            self.pos = at;
            Err(self.err(format!("expected '{want}', found '{t}'")))
        }
    }

    /// The next token as a number within ±[`MAX_NUMBER`].
    pub(crate) fn number(&mut self) -> Result<f32> {
        let at = self.pos;
        let t = self.next()?;
        match t.parse::<f32>() {
            Ok(v) if v.is_finite() && v.abs() <= MAX_NUMBER => Ok(v),
            _ => {
                self.pos = at;
                Err(self.err(format!("expected a number up to {MAX_NUMBER:e}, found '{t}'")))
            }
        }
    }

    pub(crate) fn remaining(&self) -> usize {
        self.items.len() - self.pos
    }
}
