//! Golden trajectories: small decimated CSVs in `fixtures/golden/`, written
//! only on an explicit refresh, compared in `cargo test`.

use std::path::PathBuf;

use crate::trajectory::{Channel, CsvError, Trajectory};
use quadcog_output::{OutputError, write_file};
use quadcog_registry::ModelKind;
use quadcog_scenario::fixtures_dir;

/// Every `GOLDEN_DECIMATION`-th tick is kept (0.2 s at 1 ms): 101 rows for a
/// 20 s run.
pub const GOLDEN_DECIMATION: usize = 200;
/// The command that refreshes every golden.
pub const REFRESH_COMMAND: &str = "cargo run --release -p quadcog -- golden --update";
/// Allowed deviation, relative to the channel's largest magnitude in the
/// golden (absolute below 1). Runs are deterministic: on one machine the
/// same inputs give bit-identical trajectories. The bound leaves room for
/// another libm's last-bit differences in sin/cos/atan2, which the closed
/// loop carries along without growing much (an ulp-sized perturbation of
/// the initial state moves the 20 s paper run by < 1e-12), while a change of
/// the dynamics moves some channel by 1e-4 or more (the smallest mutant).
pub const GOLDEN_RELATIVE: f64 = 1e-9;

/// Where the golden of `model` in `scenario` lives.
pub fn golden_path(scenario: &str, model: ModelKind) -> PathBuf {
    fixtures_dir().join("golden").join(format!("{scenario}-{}.csv", model.name()))
}

/// A run that moved away from its golden, or a golden that is missing.
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    /// The golden file is absent.
    #[error("{path}: no golden yet; create it with `{REFRESH_COMMAND}`")]
    Missing {
        /// The expected file.
        path: PathBuf,
    },
    /// The golden file is unreadable.
    #[error("{0}")]
    Csv(#[from] CsvError),
    /// The run and the golden differ in length.
    #[error(
        "{path}: {got} rows, golden has {expected}; if the change is intended, refresh with `{REFRESH_COMMAND}`"
    )]
    Length {
        /// The golden.
        path: PathBuf,
        /// Rows in the golden.
        expected: usize,
        /// Rows in the run.
        got: usize,
    },
    /// A channel moved.
    #[error(
        "{path}: {channel} at t = {time:.3} s is {got} instead of {expected} (off by {deviation:.3e} {unit}, \
         bound {bound:.1e}; first beyond it at t = {first:.3} s); if the change is intended, refresh with \
         `{REFRESH_COMMAND}`; `quadcog golden --diff DIR` shows every channel"
    )]
    Moved {
        /// The golden.
        path: PathBuf,
        /// The channel with the largest relative deviation.
        channel: Channel,
        /// When it departs most.
        time: f64,
        /// When it first departed beyond the bound.
        first: f64,
        /// Golden value.
        expected: f64,
        /// Run value.
        got: f64,
        /// |got - expected|.
        deviation: f64,
        /// Unit of the channel.
        unit: &'static str,
        /// The bound that was exceeded.
        bound: f64,
    },
}

/// How one channel of a run departs from its golden.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    /// The channel.
    pub channel: Channel,
    /// The first golden row where the run is beyond the bound, s: where the
    /// changed physics first acts.
    pub first_t: f64,
    /// Where it departs most, s.
    pub worst_t: f64,
    /// By how much there, in the channel's unit.
    pub worst: f64,
    /// The bound, in the channel's unit.
    pub bound: f64,
}

/// The golden of `model` in `scenario`, read.
pub fn read_golden(scenario: &str, model: ModelKind) -> Result<Trajectory, GoldenError> {
    let path = golden_path(scenario, model);
    if !path.is_file() {
        return Err(GoldenError::Missing { path });
    }
    let file = std::fs::File::open(&path)
        .map_err(|e| CsvError { origin: path.display().to_string(), problem: e.to_string() })?;
    Ok(Trajectory::read_csv(file, &path.display().to_string(), model.name(), scenario)?)
}

/// Every channel of a full-rate `run` that departs from its golden, in
/// channel order: when first, where most, by how much.
pub fn departures(run: &Trajectory, model: ModelKind) -> Result<Vec<Departure>, GoldenError> {
    let golden = read_golden(&run.scenario, model)?;
    let run = run.decimated(GOLDEN_DECIMATION);
    if golden.samples.len() != run.samples.len() {
        let path = golden_path(&run.scenario, model);
        return Err(GoldenError::Length { path, expected: golden.samples.len(), got: run.samples.len() });
    }
    Ok(departures_between(&golden, &run))
}

/// Every channel of `run` that departs from `golden` (both at the golden's
/// rate, row by row), in channel order: when first, where most, by how
/// much (roll and yaw wrapped: [`Channel::difference`]), against
/// [`GOLDEN_RELATIVE`] of the golden channel's scale.
pub fn departures_between(golden: &Trajectory, run: &Trajectory) -> Vec<Departure> {
    let mut out = Vec::new();
    for channel in Channel::ALL {
        let scale = golden.samples.iter().map(|s| s.get(channel).abs()).fold(1.0, f64::max);
        let bound = GOLDEN_RELATIVE * scale;
        let mut found: Option<Departure> = None;
        for (g, r) in golden.samples.iter().zip(&run.samples) {
            let d = channel.difference(r, g).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d > bound {
                let dep =
                    found.get_or_insert(Departure { channel, first_t: g.t, worst_t: g.t, worst: d, bound });
                if d > dep.worst {
                    dep.worst = d;
                    dep.worst_t = g.t;
                }
            }
        }
        out.extend(found);
    }
    out
}

/// Compares a full-rate `run` with its golden: the error names the channel
/// that departs most (relative to its bound), where, by how much, and when
/// it first departed.
pub fn check_golden(run: &Trajectory, model: ModelKind) -> Result<(), GoldenError> {
    let deps = departures(run, model)?;
    let Some(d) = deps.iter().max_by(|a, b| (a.worst / a.bound).total_cmp(&(b.worst / b.bound))) else {
        return Ok(());
    };
    let golden = read_golden(&run.scenario, model)?;
    let run = run.decimated(GOLDEN_DECIMATION);
    let i = golden.samples.iter().position(|s| s.t == d.worst_t).unwrap_or(0);
    Err(GoldenError::Moved {
        path: golden_path(&run.scenario, model),
        channel: d.channel,
        time: d.worst_t,
        first: d.first_t,
        expected: golden.samples[i].get(d.channel),
        got: run.samples[i].get(d.channel),
        deviation: d.worst,
        unit: d.channel.unit(),
        bound: d.bound,
    })
}

/// Writes the golden of a full-rate `run` (atomically).
pub fn write_golden(run: &Trajectory, model: ModelKind) -> Result<PathBuf, OutputError> {
    let path = golden_path(&run.scenario, model);
    let decimated = run.decimated(GOLDEN_DECIMATION);
    write_file(&path, |w| decimated.write_csv(w))?;
    Ok(path)
}
