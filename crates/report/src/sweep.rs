//! The stability sweep's outputs: its CSV and heat maps of the
//! classification over payload mass and position.

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;
use quadcog_control_studies::sweep::{Cell, Class, GridAxis, SweepGrid, write_cells_csv};
use quadcog_output::{OutputError, write_file};

use crate::plots::{HeatCell, write_heatmap};

/// Colour of each class in the heat maps.
pub fn class_color(class: Class) -> RGBColor {
    match class {
        Class::Stable => RGBColor(44, 160, 44),
        Class::Saturating => RGBColor(255, 170, 40),
        Class::Diverged => RGBColor(214, 39, 40),
    }
}

/// Where the heat maps slice the grid: the axes not plotted are held at
/// the grid value nearest to the paper's payload position
/// `(0.02, 0, -0.15)` m.
pub const SLICE_AT: [f64; 3] = [0.02, 0.0, -0.15];

/// Writes `sweep.csv` and, for each position axis that varies, a heat map of
/// the classification over mass and that axis, the other axes held at the
/// grid values nearest [`SLICE_AT`]. Returns the files written.
pub fn write_sweep(dir: &Path, cells: &[Cell], grid: &SweepGrid) -> Result<Vec<PathBuf>, OutputError> {
    let mut files = Vec::new();
    let csv_path = dir.join("sweep.csv");
    write_file(&csv_path, |w| write_cells_csv(cells, w).map_err(std::io::Error::other))?;
    files.push(csv_path);
    let legend: Vec<(&str, RGBColor)> = [Class::Stable, Class::Saturating, Class::Diverged]
        .iter()
        .map(|&c| (c.name(), class_color(c)))
        .collect();
    let axes = [grid.x, grid.y, grid.z];
    let nearest = |axis: &GridAxis, target: f64| {
        axis.values()
            .into_iter()
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
            .unwrap_or(target)
    };
    let slice: Vec<f64> = axes.iter().zip(SLICE_AT).map(|(a, t)| nearest(a, t)).collect();
    for (i, name) in ["x", "y", "z"].iter().enumerate().filter(|(i, _)| axes[*i].count > 1) {
        let heat: Vec<HeatCell> = cells
            .iter()
            .filter(|c| (0..3).all(|j| j == i || c.position[j] == slice[j]))
            .map(|c| HeatCell { x: c.mass, y: c.position[i], color: class_color(c.class) })
            .collect();
        let held: Vec<String> = (0..3)
            .filter(|&j| j != i)
            .map(|j| format!("{} = {:.3} m", ["x", "y", "z"][j], slice[j]))
            .collect();
        files.extend(write_heatmap(
            dir,
            &format!("sweep-mass-{name}"),
            &format!("stability envelope: payload mass by {name} ({})", held.join(", ")),
            ("payload mass (kg)", &format!("payload {name} in {{B}} (m)")),
            &heat,
            &legend,
        )?);
    }
    Ok(files)
}
