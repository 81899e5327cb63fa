//! The error plot: root-aligned error per frame, as a PNG.

use crate::error::{write_atomic, Error, Result};
use std::path::Path;

/// The most grid lines drawn.
const GRID_LINES: usize = 20;

/// A plot of the root-aligned error per frame (640×240 PNG bytes).
pub fn plot(per_frame_mm: &[f32]) -> image::RgbImage {
    let (w, h) = (640u32, 240u32);
    let mut img = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let max = per_frame_mm.iter().copied().filter(|v| v.is_finite()).fold(50.0f32, f32::max).min(1e9) * 1.1;
    let (x0, y0, x1, y1) = (40.0f32, 10.0f32, w as f32 - 10.0, h as f32 - 30.0);
    let to = |k: usize, v: f32| {
        let x = x0 + (x1 - x0) * k as f32 / (per_frame_mm.len().max(2) - 1) as f32;
        let y = y1 - (y1 - y0) * (v / max).clamp(0.0, 1.0);
        (x, y)
    };
    let mut dot = |x: f32, y: f32, c: [u8; 3]| {
        if x >= 0.0 && y >= 0.0 && (x as u32) < w && (y as u32) < h {
            img.put_pixel(x as u32, y as u32, image::Rgb(c));
        }
    };
    for i in 0..=((x1 - x0) as i32) {
        dot(x0 + i as f32, y1, [0, 0, 0]);
    }
    for i in 0..=((y1 - y0) as i32) {
        dot(x0, y0 + i as f32, [0, 0, 0]);
    }
    // Grid lines every 50 mm, at most GRID_LINES of them (the step grows
    // for large errors; a count, not a float sum, so it always ends).
    let step = 50.0 * (max / (50.0 * GRID_LINES as f32)).ceil().max(1.0);
    for i in 1..=GRID_LINES {
        let g = step * i as f32;
        if g >= max {
            break;
        }
        let (_, y) = to(0, g);
        for i in (0..(x1 - x0) as i32).step_by(4) {
            dot(x0 + i as f32, y, [180, 180, 180]);
        }
    }
    for k in 1..per_frame_mm.len() {
        let (xa, ya) = to(k - 1, per_frame_mm[k - 1]);
        let (xb, yb) = to(k, per_frame_mm[k]);
        for t in 0..=20 {
            let f = t as f32 / 20.0;
            dot(xa + (xb - xa) * f, ya + (yb - ya) * f, [200, 30, 30]);
            dot(xa + (xb - xa) * f, ya + (yb - ya) * f + 1.0, [200, 30, 30]);
        }
    }
    img
}

/// Writes the plot as a PNG atomically.
pub fn write_plot(path: &Path, per_frame_mm: &[f32]) -> Result<()> {
    let mut bytes = Vec::new();
    plot(per_frame_mm)
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| Error::file(path, e.to_string()))?;
    write_atomic(path, &bytes)
}
