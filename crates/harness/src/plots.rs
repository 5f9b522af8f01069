//! Figures in pure Rust (plotters with an embedded font), as PNG and SVG:
//! a fresh machine needs no system libraries.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::output::{OutputError, write_file};
use crate::trajectory::{Channel, Trajectory};

const WIDTH: u32 = 1200;
const PANEL_HEIGHT: u32 = 300;
/// Plot every `PLOT_DECIMATION`-th sample (10 ms): plenty for the eye, and
/// keeps the SVGs small.
const PLOT_DECIMATION: usize = 10;

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (used for references).
    pub dashed: bool,
    /// (t, value) points.
    pub points: Vec<(f64, f64)>,
}

/// One panel: a y axis over time.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// y-axis label.
    pub y_label: String,
    /// The lines.
    pub lines: Vec<Line>,
}

/// Colour of each model's line.
pub fn model_color(model: &str) -> RGBColor {
    match model {
        "equations" => RGBColor(31, 119, 180),
        "compound" => RGBColor(255, 127, 14),
        "welded" => RGBColor(44, 160, 44),
        _ => RGBColor(148, 103, 189),
    }
}

fn ensure_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // The font ships inside the binary (epaint_default_fonts).
        let _ = register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, panels: &[Panel]) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let points = panel.lines.iter().flat_map(|l| l.points.iter());
        let (mut t0, mut t1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(t, y) in points {
            if y.is_finite() {
                t0 = t0.min(t);
                t1 = t1.max(t);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if t0 > t1 {
            (t0, t1, y0, y1) = (0.0, 1.0, -1.0, 1.0);
        }
        let pad = ((y1 - y0) * 0.08).max(1e-12 + 1e-9 * y1.abs().max(y0.abs()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, (y0 - pad)..(y1 + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(&panel.y_label)
            .y_label_formatter(&|y| tick_label(*y, y1 - y0))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        for line in &panel.lines {
            let style = ShapeStyle::from(&line.color).stroke_width(2);
            let series = if line.dashed {
                chart.draw_series(DashedLineSeries::new(line.points.iter().copied(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(line.points.iter().copied(), style))
            };
            let color = line.color;
            series
                .map_err(|e| e.to_string())?
                .label(&line.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// A tick label: plain decimals for ordinary ranges, scientific for tiny or
/// huge ones, and a clean 0 instead of rounding noise.
fn tick_label(y: f64, range: f64) -> String {
    if y.abs() <= 1e-9 * range.abs() {
        "0".to_owned()
    } else if (1e-2..1e4).contains(&range) {
        format!("{y:.3}")
    } else {
        format!("{y:.2e}")
    }
}

/// Writes `panels` as `stem.png` and `stem.svg` in `dir`, atomically.
pub fn write_figure(dir: &Path, stem: &str, panels: &[Panel]) -> Result<Vec<PathBuf>, OutputError> {
    ensure_font();
    let size = (WIDTH, PANEL_HEIGHT * panels.len() as u32);
    let plot_error =
        |path: &Path, e: String| OutputError { path: path.to_owned(), source: std::io::Error::other(e) };
    let svg_path = dir.join(format!("{stem}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root, panels).map_err(|e| plot_error(&svg_path, e))?;
    }
    write_file(&svg_path, |w| w.write_all(svg.as_bytes()))?;
    // The bitmap backend encodes by file extension: draw into a hidden
    // temporary `.png` beside the target and rename it into place.
    let png_path = dir.join(format!("{stem}.png"));
    let tmp = dir.join(format!(".{stem}.tmp-{}.png", std::process::id()));
    let drawn = {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        draw(&root, panels)
    };
    if let Err(e) = drawn.and_then(|()| std::fs::rename(&tmp, &png_path).map_err(|e| e.to_string())) {
        let _ = std::fs::remove_file(&tmp);
        return Err(plot_error(&png_path, e));
    }
    Ok(vec![png_path, svg_path])
}

/// Points of `channel` in `run` (decimated for plotting).
pub fn channel_points(run: &Trajectory, channel: Channel) -> Vec<(f64, f64)> {
    run.samples.iter().step_by(PLOT_DECIMATION).map(|s| (s.t, s.get(channel))).collect()
}

/// Points of `run - reference` in `channel`.
pub fn difference_points(reference: &Trajectory, run: &Trajectory, channel: Channel) -> Vec<(f64, f64)> {
    reference
        .samples
        .iter()
        .zip(&run.samples)
        .step_by(PLOT_DECIMATION)
        .map(|(a, b)| (a.t, b.get(channel) - a.get(channel)))
        .collect()
}
