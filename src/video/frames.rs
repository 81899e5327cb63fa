//! Grayscale frames: loading image files and folders of frames.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A grayscale image, grey levels 0..1, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct GrayImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<f32>,
}

impl GrayImage {
    /// A constant image.
    pub fn filled(width: u32, height: u32, v: f32) -> Self {
        GrayImage { width, height, data: vec![v; (width * height) as usize] }
    }

    /// Grey level at pixel (x, y).
    pub fn at(&self, x: u32, y: u32) -> f32 {
        self.data[(y * self.width + x) as usize]
    }

    /// From an 8-bit luma image.
    pub fn from_luma8(img: &image::GrayImage) -> Self {
        GrayImage {
            width: img.width(),
            height: img.height(),
            data: img.as_raw().iter().map(|&v| v as f32 / 255.0).collect(),
        }
    }

    /// To an 8-bit luma image (clamped, rounded).
    pub fn to_luma8(&self) -> image::GrayImage {
        let raw = self.data.iter().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
        image::GrayImage::from_raw(self.width, self.height, raw).expect("sizes agree")
    }
}

/// The most pixels a frame may have (4096 × 4096; a 4K video frame has half).
pub const MAX_FRAME_PIXELS: u64 = 4096 * 4096;

/// Refuses a frame larger than [`MAX_FRAME_PIXELS`].
pub fn check_frame_size(path: &Path, w: u32, h: u32) -> Result<()> {
    if u64::from(w) * u64::from(h) > MAX_FRAME_PIXELS {
        return Err(Error::file(
            path,
            format!("the image is {w}×{h}, more than the {MAX_FRAME_PIXELS} pixels a frame may have (scale it down)"),
        ));
    }
    Ok(())
}

/// Reads an image file as grayscale (colour images by their luma).
pub fn load_gray(path: &Path) -> Result<GrayImage> {
    if !path.exists() {
        return Err(Error::file(path, "no such file"));
    }
    let reader = || {
        image::ImageReader::open(path)
            .map_err(|e| Error::file(path, e.to_string()))?
            .with_guessed_format()
            .map_err(|e| Error::file(path, e.to_string()))
    };
    // The size from the header first, so that a small file declaring a huge
    // image is refused before anything is allocated for it.
    let (w, h) = reader()?.into_dimensions().map_err(|e| Error::file(path, format!("not a readable image: {e}")))?;
    check_frame_size(path, w, h)?;
    let img = reader()?.decode().map_err(|e| Error::file(path, format!("not a readable image: {e}")))?;
    if img.width() == 0 || img.height() == 0 {
        return Err(Error::file(path, "the image is empty"));
    }
    Ok(GrayImage::from_luma8(&img.to_luma8()))
}

/// The frames of a folder (`*.png`, sorted by name), checked to be
/// readable and all of one size; the error names the frame at fault.
pub fn read_frame_dir(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::file(dir, format!("cannot read the frame folder: {e}")))?;
    let mut frames: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("png")))
        .collect();
    frames.sort();
    if frames.is_empty() {
        return Err(Error::file(dir, "no frames (*.png) in the folder"));
    }
    let mut size = None;
    for f in &frames {
        let (w, h) = image::image_dimensions(f).map_err(|e| Error::file(f, format!("not a readable image: {e}")))?;
        check_frame_size(f, w, h)?;
        match size {
            None => size = Some((w, h, f.clone())),
            Some((w0, h0, ref first)) if (w0, h0) != (w, h) => {
                return Err(Error::file(
                    f,
                    format!("frame is {w}×{h} but {} is {w0}×{h0}: all frames must be one size", first.display()),
                ))
            }
            _ => {}
        }
    }
    Ok(frames)
}
