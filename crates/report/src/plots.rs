//! Figures in pure Rust (plotters with an embedded font), as PNG and SVG:
//! a fresh machine needs no system libraries.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use image::ColorType;
use image::ImageEncoder;
use image::codecs::png::PngEncoder;
use quadcog_harness::{Channel, Trajectory, rotation_between};
use quadcog_output::{OutputError, write_file};
use quadcog_registry::Registry;

const WIDTH: u32 = 1200;
const PANEL_HEIGHT: u32 = 300;
/// Plot every `PLOT_DECIMATION`-th sample (10 ms): plenty for the eye, and
/// keeps the SVGs small.
const PLOT_DECIMATION: usize = 10;
/// Height of one legend entry and the legend box's margins, and of a
/// panel's plotting area, px (18 px captions and 13 px labels in a 300 px
/// panel): the legend gets that much room above the data.
const LEGEND_ENTRY_PX: f64 = 17.0;
const LEGEND_MARGIN_PX: f64 = 14.0;
const PLOT_PX: f64 = 230.0;
/// At most this share of a panel's height goes to the legend (a panel of
/// many lines keeps some room for its data).
const MAX_LEGEND_SHARE: f64 = 0.6;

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
    /// Times of events (payload changes, gusts), s: drawn as grey dashed
    /// verticals.
    pub events: Vec<f64>,
    /// What the verticals mark, for the legend ("payload change").
    pub events_label: &'static str,
}

/// The colours of the figures' lines (matplotlib's first six, and black).
pub(crate) mod colour {
    use plotters::style::RGBColor;
    pub(crate) const BLACK: RGBColor = RGBColor(0, 0, 0);
    pub(crate) const BLUE: RGBColor = RGBColor(31, 119, 180);
    pub(crate) const ORANGE: RGBColor = RGBColor(255, 127, 14);
    pub(crate) const GREEN: RGBColor = RGBColor(44, 160, 44);
    pub(crate) const RED: RGBColor = RGBColor(214, 39, 40);
    pub(crate) const BROWN: RGBColor = RGBColor(140, 86, 75);
    pub(crate) const PINK: RGBColor = RGBColor(227, 119, 194);
    pub(crate) const PURPLE: RGBColor = RGBColor(148, 103, 189);
}

/// The line colours of the registered models, by registry index (the
/// reference first; a seventh model starts again).
const MODEL_PALETTE: [RGBColor; 6] =
    [colour::BLUE, colour::ORANGE, colour::GREEN, colour::RED, colour::BROWN, colour::PINK];

/// Colour of each model's line (by its place in `registry`; anything
/// else, such as a mutant, in purple).
pub fn model_color(registry: &Registry, model: &str) -> RGBColor {
    match registry.named(model) {
        Some(m) => MODEL_PALETTE[m.index() % MODEL_PALETTE.len()],
        None => colour::PURPLE,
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
        // Room above the data for the legend, so that it covers none of it.
        let entries = panel.lines.iter().filter(|l| !l.label.is_empty()).count()
            + usize::from(!panel.events.is_empty());
        let share = (LEGEND_ENTRY_PX * entries as f64 + LEGEND_MARGIN_PX) / PLOT_PX;
        let room = (y1 - y0 + 2.0 * pad) * share.min(MAX_LEGEND_SHARE) / (1.0 - share.min(MAX_LEGEND_SHARE));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, (y0 - pad)..(y1 + pad + room))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(&panel.y_label)
            .y_label_formatter(&|y| tick_label(*y, y1 - y0))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        let grey = RGBColor(120, 120, 120);
        for (i, &t) in panel.events.iter().filter(|t| (t0..=t1).contains(*t)).enumerate() {
            let vertical = [(t, y0 - pad), (t, y1 + pad)];
            let series = chart
                .draw_series(DashedLineSeries::new(vertical, 4, 4, ShapeStyle::from(&grey).stroke_width(1)))
                .map_err(|e| e.to_string())?;
            if i == 0 {
                series
                    .label(panel.events_label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(1)));
            }
        }
        for line in &panel.lines {
            let style = ShapeStyle::from(&line.color).stroke_width(2);
            let series = if line.dashed {
                chart.draw_series(DashedLineSeries::new(line.points.iter().copied(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(line.points.iter().copied(), style))
            };
            let color = line.color;
            let series = series.map_err(|e| e.to_string())?;
            // A line without a label (the second half of a band) has no legend entry.
            if !line.label.is_empty() {
                series
                    .label(&line.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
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
    let size = (WIDTH, PANEL_HEIGHT * panels.len() as u32);
    write_svg_and_png(dir, stem, size, |root| draw(root, panels), |root| draw(root, panels))
}

/// Renders one figure twice, as `stem.svg` and `stem.png` in `dir`, each
/// written atomically. The two closures draw the same thing on the two
/// backends (plotters' backends are different types).
fn write_svg_and_png(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    draw_svg: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
    draw_png: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<Vec<PathBuf>, OutputError> {
    ensure_font();
    let plot_error =
        |path: &Path, e: String| OutputError { path: path.to_owned(), source: std::io::Error::other(e) };
    let svg_path = dir.join(format!("{stem}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_svg(&root).map_err(|e| plot_error(&svg_path, e))?;
    }
    write_file(&svg_path, |w| w.write_all(svg.as_bytes()))?;
    // The bitmap is drawn into memory and encoded as PNG straight into the
    // atomic writer (the encoder plotters itself uses for files).
    let png_path = dir.join(format!("{stem}.png"));
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_png(&root).map_err(|e| plot_error(&png_path, e))?;
    }
    write_file(&png_path, |w| {
        PngEncoder::new(w).write_image(&rgb, size.0, size.1, ColorType::Rgb8).map_err(std::io::Error::other)
    })?;
    Ok(vec![png_path, svg_path])
}

/// Points of `channel` in `run` (decimated for plotting).
pub fn channel_points(run: &Trajectory, channel: Channel) -> Vec<(f64, f64)> {
    run.samples.iter().step_by(PLOT_DECIMATION).map(|s| (s.t, s.get(channel))).collect()
}

/// Points of `run - reference` in `channel` (the one wrapped difference:
/// a yaw difference across +-pi is small).
pub fn difference_points(reference: &Trajectory, run: &Trajectory, channel: Channel) -> Vec<(f64, f64)> {
    reference
        .samples
        .iter()
        .zip(&run.samples)
        .step_by(PLOT_DECIMATION)
        .map(|(a, b)| (a.t, channel.difference(b, a)))
        .collect()
}

/// Points of `run - reference` in a judged column ([`Channel::JUDGED`]):
/// the attitude as `run`'s rotation from `reference`'s, as the verdict
/// takes it; every other column as [`difference_points`] gives it.
pub fn judged_difference_points(
    reference: &Trajectory,
    run: &Trajectory,
    channel: Channel,
) -> Vec<(f64, f64)> {
    let Channel::Attitude(i) = channel else {
        return difference_points(reference, run, channel);
    };
    let n = reference.samples.len().min(run.samples.len());
    (0..n)
        .step_by(PLOT_DECIMATION)
        .map(|k| (reference.samples[k].t, rotation_between(&reference.attitude(k), &run.attitude(k))[i]))
        .collect()
}

/// `values` at ticks `k Ts` from 0, decimated for plotting: the largest of
/// each ten ticks (the decimation of every figure), so that no peak is lost.
pub fn tick_points(values: &[f64], ts: f64) -> Vec<(f64, f64)> {
    values
        .chunks(PLOT_DECIMATION)
        .enumerate()
        .map(|(j, chunk)| ((j * PLOT_DECIMATION) as f64 * ts, chunk.iter().copied().fold(f64::MIN, f64::max)))
        .collect()
}

/// One filled cell of a heat map.
#[derive(Debug, Clone, Copy)]
pub struct HeatCell {
    /// Centre on the x axis.
    pub x: f64,
    /// Centre on the y axis.
    pub y: f64,
    /// Fill.
    pub color: RGBColor,
}

/// Writes a categorical heat map as `stem.png` and `stem.svg` in `dir`.
/// `legend` names each colour.
pub fn write_heatmap(
    dir: &Path,
    stem: &str,
    title: &str,
    axis_labels: (&str, &str),
    cells: &[HeatCell],
    legend: &[(&str, RGBColor)],
) -> Result<Vec<PathBuf>, OutputError> {
    write_svg_and_png(
        dir,
        stem,
        (900, 700),
        |root| heatmap(root, title, axis_labels, cells, legend),
        |root| heatmap(root, title, axis_labels, cells, legend),
    )
}

/// Half the spacing of the sorted distinct values (1 for a single value).
fn half_step(values: &mut Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.dedup();
    values.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min).min(2.0) / 2.0
}

fn heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    cells: &[HeatCell],
    legend: &[(&str, RGBColor)],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (mut xs, mut ys): (Vec<f64>, Vec<f64>) = cells.iter().map(|c| (c.x, c.y)).unzip();
    let (hx, hy) = (half_step(&mut xs), half_step(&mut ys));
    let (hx, hy) = (if hx.is_finite() { hx } else { 0.5 }, if hy.is_finite() { hy } else { 0.5 });
    let (x0, x1) = (xs.first().copied().unwrap_or(0.0) - hx, xs.last().copied().unwrap_or(1.0) + hx);
    let (y0, y1) = (ys.first().copied().unwrap_or(0.0) - hy, ys.last().copied().unwrap_or(1.0) + hy);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            cells
                .iter()
                .map(|c| Rectangle::new([(c.x - hx, c.y - hy), (c.x + hx, c.y + hy)], c.color.filled())),
        )
        .map_err(|e| e.to_string())?;
    for &(name, color) in legend {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(|e| e.to_string())?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadcog_harness::Sample;

    /// A yaw difference is at most a few ulps of pi off the true one.
    const YAW_ROUNDING: f64 = 8.0 * f64::EPSILON * std::f64::consts::PI;

    /// Regression: the differences figure subtracted yaw unwrapped, so two
    /// runs 2e-3 rad apart across the +-pi cut plotted as 2 pi apart.
    #[test]
    fn a_yaw_difference_across_the_cut_plots_as_a_small_number() {
        let run = |psi: f64| {
            let samples = (0..=20)
                .map(|k| {
                    let mut s = Sample::from_values(k as f64 * 1e-3, &[0.0; 16]);
                    s.psi = psi;
                    s
                })
                .collect();
            Trajectory::new("m", "s", samples)
        };
        let (a, b) = (std::f64::consts::PI - 1e-3, -std::f64::consts::PI + 1e-3);
        let points = difference_points(&run(a), &run(b), Channel::Psi);
        assert!(!points.is_empty());
        for (_, d) in points {
            assert!((d - 2e-3).abs() < YAW_ROUNDING, "plotted yaw difference {d}");
        }
    }
}
