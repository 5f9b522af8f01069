//! The stability envelope: which payloads (mass and position) the paper's
//! controller can carry. Each cell of a grid is a closed-loop run of a
//! scenario with that payload, classified and measured on the fly; cells run
//! in parallel (rayon).

use quadcog_harness::BuildPlant;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Vector3;
use quadcog_vehicle::Payload;
use rayon::prelude::*;

use quadcog_harness::{RunError, Step, simulate};
use quadcog_plant::BodyState;
use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;

use crate::claims::AltitudeStep;

/// Evenly spaced values `start..=end`, `count` of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridAxis {
    /// First value.
    pub start: f64,
    /// Last value.
    pub end: f64,
    /// Number of values (1: just `start`).
    pub count: usize,
}

impl GridAxis {
    /// A single value.
    pub fn fixed(value: f64) -> Self {
        Self { start: value, end: value, count: 1 }
    }

    /// The values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count).map(|k| self.value(k)).collect()
    }

    /// Value `k` of [`GridAxis::values`] (`k < count`).
    pub fn value(&self, k: usize) -> f64 {
        match self.count {
            1 => self.start,
            n => self.start + (self.end - self.start) * k as f64 / (n - 1) as f64,
        }
    }

    /// Parses `start:end:count` or a single value.
    pub fn parse(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(':').collect();
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| format!("{s:?} is not a number"));
        let axis = match parts.as_slice() {
            [v] => Self::fixed(num(v)?),
            [a, b, n] => Self {
                start: num(a)?,
                end: num(b)?,
                count: n.trim().parse().map_err(|_| format!("{n:?} is not a count"))?,
            },
            _ => return Err(format!("{text:?}: expected START:END:COUNT or a single value")),
        };
        if !(axis.start.is_finite() && axis.end.is_finite()) || axis.count == 0 {
            return Err(format!("{text:?}: values must be finite and the count at least 1"));
        }
        if axis.count > MAX_CELLS {
            return Err(format!("{text:?}: {} values is more than a sweep's {MAX_CELLS} cells", axis.count));
        }
        Ok(axis)
    }
}

/// The most cells a sweep flies: about a quarter of an hour on two cores at
/// a millisecond a cell (docs/performance.md), and 40 MB of cells; a grid
/// beyond it is refused before anything is allocated.
pub const MAX_CELLS: usize = 1_000_000;

/// The payload grid: masses (kg) by positions (m, in {B}).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepGrid {
    /// Payload mass, kg (0: no payload).
    pub mass: GridAxis,
    /// Payload x, m.
    pub x: GridAxis,
    /// Payload y, m.
    pub y: GridAxis,
    /// Payload z, m.
    pub z: GridAxis,
}

impl Default for SweepGrid {
    /// 0 to 0.8 kg by x from -0.1 to 0.1 m and z from -0.3 to 0 m at y = 0:
    /// 25 x 20 x 1 x 20 = 10,000 cells.
    fn default() -> Self {
        Self {
            mass: GridAxis { start: 0.0, end: 0.8, count: 25 },
            x: GridAxis { start: -0.1, end: 0.1, count: 20 },
            y: GridAxis::fixed(0.0),
            z: GridAxis { start: -0.3, end: 0.0, count: 20 },
        }
    }
}

impl SweepGrid {
    /// The number of cells, refused (naming the axes' counts) beyond
    /// [`MAX_CELLS`].
    pub fn size(&self) -> Result<usize, String> {
        let counts = [self.mass.count, self.x.count, self.y.count, self.z.count];
        counts.iter().try_fold(1usize, |n, &c| n.checked_mul(c)).filter(|&n| n <= MAX_CELLS).ok_or_else(
            || {
                format!(
                    "a grid of {} x {} x {} x {} cells (mass, x, y, z) is more than {MAX_CELLS}",
                    counts[0], counts[1], counts[2], counts[3]
                )
            },
        )
    }

    /// Cell `i` of [`SweepGrid::cells`], computed without listing them;
    /// `None` beyond the grid.
    pub fn cell(&self, i: usize) -> Option<(f64, Vector3<f64>)> {
        let mut rest = i;
        let mut k = [0usize; 4];
        for (slot, axis) in [&self.z, &self.y, &self.x, &self.mass].into_iter().enumerate() {
            if axis.count == 0 {
                return None;
            }
            k[slot] = rest % axis.count;
            rest /= axis.count;
        }
        (rest == 0).then(|| {
            (self.mass.value(k[3]), Vector3::new(self.x.value(k[2]), self.y.value(k[1]), self.z.value(k[0])))
        })
    }

    /// Every cell as (mass, position).
    pub fn cells(&self) -> Vec<(f64, Vector3<f64>)> {
        let mut out = Vec::new();
        for &m in &self.mass.values() {
            for &x in &self.x.values() {
                for &y in &self.y.values() {
                    for &z in &self.z.values() {
                        out.push((m, Vector3::new(x, y, z)));
                    }
                }
            }
        }
        out
    }
}

/// A cell counts as saturating when some motor sits at a voltage limit for
/// more than this fraction of its ticks. The paper's yaw doublet alone
/// clamps the motors for 140 ticks (0.7 % of a 20 s run) at any payload:
/// each yaw step asks for 0.5 N m, a 6 N swing per motor, more than a
/// hovering motor's 4 N. Brief clamps at reference steps are a property of
/// the references; sustained ones are the payload's.
pub const SATURATION_FRACTION: f64 = 0.01;

/// How a cell behaved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// Within the limits, motors at a voltage limit for at most
    /// [`SATURATION_FRACTION`] of the run.
    Stable,
    /// Within the limits, but motors at a voltage limit for longer.
    Saturating,
    /// Left the scenario's limits.
    Diverged,
}

impl Class {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Class::Stable => "stable",
            Class::Saturating => "saturating",
            Class::Diverged => "diverged",
        }
    }
}

/// One cell's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Payload mass, kg.
    pub mass: f64,
    /// Payload position in {B}, m.
    pub position: Vector3<f64>,
    /// Classification.
    pub class: Class,
    /// Time after which z stays within 2 % of the step (None if it never
    /// does within the run), s.
    pub settling_time: Option<f64>,
    /// Peak of z above the step target, as a fraction of the step.
    pub overshoot: f64,
    /// Largest |roll| or |pitch| during the run, rad.
    pub max_tilt: f64,
    /// Ticks with a motor voltage at a limit.
    pub saturated_ticks: u64,
    /// When the run diverged, s.
    pub diverged_at: Option<f64>,
}

/// Runs `base` with the payload of one cell through `model`.
pub fn run_cell(base: &Scenario, model: ModelKind, mass: f64, position: Vector3<f64>) -> Cell {
    let payload = (mass > 0.0).then(|| Payload::new(mass, position).expect("finite grid values"));
    let scenario = base.with_payload(payload.as_ref());
    let mut step = AltitudeStep::new(&scenario);
    let (mut max_tilt, mut saturated_ticks) = (0.0f64, 0u64);
    let mut plant = scenario.build(model);
    let result = simulate(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |s: &Step| {
        let e = &s.measurement.euler;
        max_tilt = max_tilt.max(e.phi.abs()).max(e.theta.abs());
        saturated_ticks += u64::from(s.output.saturated);
        step.observe(s.k, s.state.p_GO_G.z);
        ControlFlow::Continue(())
    });
    let diverged_at = match result {
        Ok(_) => None,
        Err(
            RunError::Diverged { time, .. }
            | RunError::Engine { time, .. }
            | RunError::Controller { time, .. },
        ) => Some(time),
    };
    let settling_time = step.settling_time().filter(|_| diverged_at.is_none());
    let saturating = saturated_ticks as f64 > SATURATION_FRACTION * (scenario.ticks() + 1) as f64;
    let class = match (diverged_at, saturating) {
        (Some(_), _) => Class::Diverged,
        (None, false) => Class::Stable,
        (None, true) => Class::Saturating,
    };
    Cell {
        mass,
        position,
        class,
        settling_time,
        overshoot: step.overshoot(),
        max_tilt,
        saturated_ticks,
        diverged_at,
    }
}

/// Runs every cell of `grid` in parallel; `progress(done, total)` after
/// each cell.
pub fn run_sweep(
    base: &Scenario,
    grid: &SweepGrid,
    model: ModelKind,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<Cell> {
    run_cells(base, &grid.cells(), model, progress)
}

/// Runs the payloads `cells` (mass, position) in parallel, in their order
/// (a shard's share of a grid); `progress(done, total)` after each.
pub fn run_cells(
    base: &Scenario,
    cells: &[(f64, Vector3<f64>)],
    model: ModelKind,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<Cell> {
    let total = cells.len();
    let done = AtomicUsize::new(0);
    cells
        .par_iter()
        .map(|&(mass, position)| {
            let cell = run_cell(base, model, mass, position);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            cell
        })
        .collect()
}

/// The sweep's CSV: one row per cell.
pub fn write_cells_csv<W: std::io::Write>(cells: &[Cell], out: W) -> csv::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record([
        "mass",
        "x",
        "y",
        "z",
        "class",
        "settling_time",
        "overshoot",
        "max_tilt",
        "saturated_ticks",
        "diverged_at",
    ])?;
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    for c in cells {
        w.write_record([
            c.mass.to_string(),
            c.position.x.to_string(),
            c.position.y.to_string(),
            c.position.z.to_string(),
            c.class.name().to_owned(),
            opt(c.settling_time),
            c.overshoot.to_string(),
            c.max_tilt.to_string(),
            c.saturated_ticks.to_string(),
            opt(c.diverged_at),
        ])?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cell computed from its index is the listed one, bit for bit.
    #[test]
    fn a_cell_from_its_index_is_the_listed_cell() {
        let a = |start, end, count| GridAxis { start, end, count };
        let grid =
            SweepGrid { mass: a(0.0, 0.4, 3), x: a(-0.1, 0.1, 2), y: a(0.02, 0.02, 1), z: a(-0.3, 0.0, 4) };
        let cells = grid.cells();
        assert_eq!(cells.len(), 24);
        for (i, cell) in cells.iter().enumerate() {
            assert_eq!(grid.cell(i), Some(*cell), "cell {i}");
        }
        assert_eq!(grid.cell(cells.len()), None);
        assert_eq!(SweepGrid { z: a(0.0, 1.0, 0), ..grid }.cell(0), None);
    }
}
