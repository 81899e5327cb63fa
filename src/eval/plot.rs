//! The error plot: root-aligned and Procrustes-aligned error per video
//! frame, with labelled axes and a legend, as SVG (plotters' SVG backend:
//! the text needs no font rasteriser, where its PNG backend would need the
//! system's fontconfig and FreeType).

use crate::error::{write_atomic, Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// One curve: its legend, its colour and its points (video frame, mm).
pub struct Series<'a> {
    pub label: &'a str,
    pub colour: (u8, u8, u8),
    pub frames: &'a [usize],
    pub mm: &'a [f32],
}

/// The plot's SVG text: error (mm) against video frame, a curve per series.
pub fn plot(title: &str, series: &[Series]) -> Result<String> {
    let mut svg = String::new();
    let finite = |v: &&f32| v.is_finite();
    let top = series.iter().flat_map(|s| s.mm.iter().filter(finite)).fold(50.0f32, |a, b| a.max(*b)).min(1e7) * 1.1;
    let last = series.iter().flat_map(|s| s.frames.iter()).copied().max().unwrap_or(1).max(1);
    let first = series.iter().flat_map(|s| s.frames.iter()).copied().min().unwrap_or(0).min(last - 1);
    let fail = |e: String| Error::Invalid(format!("drawing the plot: {e}"));
    {
        let root = SVGBackend::with_string(&mut svg, (800, 360)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(first as f32..last as f32, 0f32..top)
            .map_err(|e| fail(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("video frame")
            .y_desc("error (mm)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        for s in series {
            let c = RGBColor(s.colour.0, s.colour.1, s.colour.2);
            let pts: Vec<(f32, f32)> = s
                .frames
                .iter()
                .zip(s.mm)
                .filter(|(_, v)| v.is_finite())
                .map(|(f, v)| (*f as f32, v.min(top)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| fail(e.to_string()))?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(svg)
}

/// Writes an evaluation's plot (root-aligned and PA error per frame) atomically.
pub fn write_plot(path: &Path, r: &super::EvalReport) -> Result<()> {
    let series = [
        Series {
            label: "root-aligned MPJPE",
            colour: (200, 30, 30),
            frames: &r.per_frame_index,
            mm: &r.per_frame_rel_mm,
        },
        Series { label: "PA-MPJPE", colour: (30, 90, 200), frames: &r.per_frame_index, mm: &r.per_frame_pa_mm },
    ];
    let svg = plot("error per frame against the truth", &series).map_err(|e| Error::file(path, e.to_string()))?;
    write_atomic(path, svg.as_bytes())
}
