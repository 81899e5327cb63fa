//! Where a command's frames come from: a folder of images or a video, and
//! which of its frames are taken.

use super::ffmpeg::{probe, Decoder, VideoInfo};
use super::frames::{self as cues, GrayImage};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Which frames of a folder or video are taken, and at what size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSelection {
    /// The first frame taken (0-based).
    pub start: usize,
    /// How many are taken (default: to the end).
    pub count: Option<usize>,
    /// Every K-th frame from `start`.
    pub every: usize,
    /// Resize factor applied on decode (a video only; 1 = as recorded).
    pub scale: f32,
}

impl Default for FrameSelection {
    fn default() -> Self {
        FrameSelection { start: 0, count: None, every: 1, scale: 1.0 }
    }
}

/// A sequence of grayscale frames to read in order.
#[derive(Debug, Clone)]
pub struct FrameSource {
    kind: Kind,
    /// The frame number in the folder or video of each frame taken.
    indices: Vec<usize>,
    width: u32,
    height: u32,
    /// Frames per second of the frames taken (the video's rate ÷ every), if known.
    fps: Option<f32>,
    scale: f32,
}

#[derive(Debug, Clone)]
enum Kind {
    Folder(Vec<PathBuf>),
    Video { path: PathBuf, info: VideoInfo },
}

fn select(total: usize, sel: &FrameSelection, what: &Path) -> Result<Vec<usize>> {
    if sel.every == 0 {
        return Err(Error::Invalid("every K-th frame needs K of at least 1".into()));
    }
    if sel.start >= total {
        return Err(Error::file(what, format!("starts at frame {} but has {total} frames", sel.start)));
    }
    let available = (total - 1 - sel.start) / sel.every + 1;
    let n = sel.count.unwrap_or(available);
    if n == 0 {
        return Err(Error::Invalid("no frames asked for (a count of 0)".into()));
    }
    if n > available {
        return Err(Error::file(
            what,
            format!(
                "{n} frames from frame {} every {} run past its {total} frames (at most {available})",
                sel.start, sel.every
            ),
        ));
    }
    Ok((0..n).map(|k| sel.start + k * sel.every).collect())
}

impl FrameSource {
    /// The `*.png` frames of a folder, sorted by name.
    pub fn folder(dir: &Path, sel: &FrameSelection) -> Result<FrameSource> {
        if sel.scale != 1.0 {
            return Err(Error::Invalid(
                "resizing on read is for videos; scale the frames of a folder beforehand".into(),
            ));
        }
        let all = cues::read_frame_dir(dir)?;
        let indices = select(all.len(), sel, dir)?;
        let (width, height) =
            image::image_dimensions(&all[0]).map_err(|e| Error::file(&all[0], format!("not a readable image: {e}")))?;
        Ok(FrameSource { kind: Kind::Folder(all), indices, width, height, fps: None, scale: 1.0 })
    }

    /// A video file, decoded by ffmpeg as its frames are read.
    pub fn video(path: &Path, sel: &FrameSelection) -> Result<FrameSource> {
        if !(sel.scale > 0.0 && sel.scale <= 4.0) {
            return Err(Error::Invalid(format!("a resize factor must be in (0, 4], got {}", sel.scale)));
        }
        let info = probe(path)?;
        let indices = select(info.frames, sel, path)?;
        let size = |d: u32| ((d as f32 * sel.scale).round() as u32).max(1);
        let (width, height) = (size(info.width), size(info.height));
        let fps = Some(info.fps / sel.every as f32);
        Ok(FrameSource {
            kind: Kind::Video { path: path.to_path_buf(), info },
            indices,
            width,
            height,
            fps,
            scale: sel.scale,
        })
    }

    /// How many frames are taken.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// Whether none are (never, once made).
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// Width and height of the frames as read (after any resize).
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Frames per second of the frames taken, where the source says (a video).
    pub fn fps(&self) -> Option<f32> {
        self.fps
    }

    /// The resize factor from the recorded frames to the frames as read.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// Each frame's number in the folder or video.
    pub fn indices(&self) -> &[usize] {
        &self.indices
    }

    /// The folder's file or the video the `k`-th frame taken comes from (for messages).
    pub fn origin(&self, k: usize) -> PathBuf {
        match &self.kind {
            Kind::Folder(all) => all[self.indices[k]].clone(),
            Kind::Video { path, .. } => path.clone(),
        }
    }

    /// The frames in order, read (or decoded) one at a time.
    pub fn frames(&self) -> Result<Frames<'_>> {
        Ok(Frames { source: self, next: 0, decoder: self.decoder(false)? })
    }

    /// A video's decoder of the frames taken (grey, or RGB where `rgb`); `None` for a folder.
    fn decoder(&self, rgb: bool) -> Result<Option<Decoder>> {
        Ok(match &self.kind {
            Kind::Folder(_) => None,
            Kind::Video { path, info } => Some(Decoder::start_as(
                path,
                info,
                (self.indices[0], self.indices.get(1).map_or(1, |i| i - self.indices[0]), self.indices.len()),
                (self.width, self.height),
                rgb,
            )?),
        })
    }
}

impl FrameSource {
    /// The frames in order as 8-bit RGB (width, height, R G B per pixel), for
    /// a colour detector: a video decoded so, a folder's images converted.
    pub fn rgb_frames(&self) -> Result<RgbFrames<'_>> {
        Ok(RgbFrames { source: self, next: 0, decoder: self.decoder(true)? })
    }
}

/// The frames of a [`FrameSource`] as RGB bytes, in order.
pub struct RgbFrames<'a> {
    source: &'a FrameSource,
    next: usize,
    decoder: Option<Decoder>,
}

impl Iterator for RgbFrames<'_> {
    type Item = Result<Vec<u8>>;

    fn next(&mut self) -> Option<Result<Vec<u8>>> {
        let k = self.next;
        if k >= self.source.len() {
            return None;
        }
        self.next += 1;
        match (&self.source.kind, self.decoder.as_mut()) {
            (_, Some(d)) => d.next_bytes(),
            (Kind::Folder(all), None) => {
                let path = &all[self.source.indices[k]];
                Some(image::open(path).map_err(|e| Error::file(path, format!("not a readable image: {e}"))).and_then(
                    |img| {
                        let img = img.to_rgb8();
                        if img.dimensions() != self.source.size() {
                            return Err(Error::file(
                                path,
                                format!(
                                    "frame is {}×{} but the first is {}×{}",
                                    img.width(),
                                    img.height(),
                                    self.source.width,
                                    self.source.height
                                ),
                            ));
                        }
                        Ok(img.into_raw())
                    },
                ))
            }
            (Kind::Video { .. }, None) => unreachable!("a video source always has a decoder"),
        }
    }
}

/// The frames of a [`FrameSource`], in order.
pub struct Frames<'a> {
    source: &'a FrameSource,
    next: usize,
    decoder: Option<Decoder>,
}

impl Iterator for Frames<'_> {
    type Item = Result<GrayImage>;

    fn next(&mut self) -> Option<Result<GrayImage>> {
        let k = self.next;
        if k >= self.source.len() {
            return None;
        }
        self.next += 1;
        let img = match (&self.source.kind, self.decoder.as_mut()) {
            (_, Some(d)) => d.next_frame()?,
            (Kind::Folder(all), None) => cues::load_gray(&all[self.source.indices[k]]),
            (Kind::Video { .. }, None) => unreachable!("a video source always has a decoder"),
        };
        Some(img.and_then(|img| {
            if (img.width, img.height) != self.source.size() {
                return Err(Error::file(
                    self.source.origin(k),
                    format!(
                        "frame is {}×{} but the first is {}×{}",
                        img.width, img.height, self.source.width, self.source.height
                    ),
                ));
            }
            Ok(img)
        }))
    }
}
