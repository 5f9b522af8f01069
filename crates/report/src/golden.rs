//! `quadcog golden --diff DIR`: what moved from the goldens, as a table and
//! one figure per model and scenario that moved.

use std::path::{Path, PathBuf};

use quadcog_harness::golden::{Departure, GOLDEN_DECIMATION};
use quadcog_harness::{Channel, Trajectory};
use quadcog_output::{OutputError, write_file};
use quadcog_registry::Registry;

use crate::plots::{Line, Panel, model_color, write_figure};

/// One model in one scenario, and how its channels departed.
#[derive(Debug, Clone)]
pub struct Moved {
    /// The scenario.
    pub scenario: String,
    /// The model.
    pub model: String,
    /// The departing channels (empty: matches its golden).
    pub departures: Vec<Departure>,
}

/// The table, markdown: per departing channel, when it first leaves its
/// bound (where the changed physics first acts), where it departs most and
/// by how much.
pub fn markdown(moved: &[Moved]) -> String {
    let mut s = String::from(
        "# What moved from the goldens\n\nEvery channel of a fresh run that leaves its golden's bound \
         (relative 1e-9 of the channel's scale), sorted by when it first does: the earliest departure \
         is where the changed physics acts.\n\n\
         | scenario | model | channel | first departure (s) | largest at (s) | largest deviation | bound |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let mut rows: Vec<(&Moved, &Departure)> =
        moved.iter().flat_map(|m| m.departures.iter().map(move |d| (m, d))).collect();
    rows.sort_by(|a, b| a.1.first_t.total_cmp(&b.1.first_t));
    for (m, d) in &rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3e} {} | {:.1e} |\n",
            m.scenario,
            m.model,
            d.channel,
            d.first_t,
            d.worst_t,
            d.worst,
            d.channel.unit(),
            d.bound
        ));
    }
    if rows.is_empty() {
        s.push_str("\nNothing moved: every run matches its golden.\n");
    }
    s
}

/// The figure of one model in one scenario: run minus golden for each
/// departing channel, with `+-bound` dashed.
pub fn write_figure_of(
    dir: &Path,
    registry: &Registry,
    moved: &Moved,
    run: &Trajectory,
    golden: &Trajectory,
) -> Result<Vec<PathBuf>, OutputError> {
    let run = run.decimated(GOLDEN_DECIMATION);
    let color = model_color(registry, &moved.model);
    let panels: Vec<Panel> = moved
        .departures
        .iter()
        .map(|d| {
            let c: Channel = d.channel;
            let points =
                golden.samples.iter().zip(&run.samples).map(|(g, r)| (g.t, r.get(c) - g.get(c))).collect();
            let end = golden.samples.last().map_or(0.0, |s| s.t);
            let band = |sign: f64, label: &str| Line {
                label: label.into(),
                color,
                dashed: true,
                points: vec![(0.0, sign * d.bound), (end, sign * d.bound)],
            };
            Panel {
                title: format!("{c}: run minus golden (first beyond the bound at {:.3} s)", d.first_t),
                y_label: c.unit().into(),
                lines: vec![
                    Line { label: "run - golden".into(), color, dashed: false, points },
                    band(1.0, "bound"),
                    band(-1.0, ""),
                ],
                events: Vec::new(),
                events_label: "payload change",
            }
        })
        .collect();
    write_figure(dir, &format!("golden-{}-{}", moved.model, moved.scenario), &panels)
}

/// Writes `DIR/golden-diff.md` and the figures (each model coloured by
/// its place in `registry`); returns the files.
pub fn write_diff(
    dir: &Path,
    registry: &Registry,
    moved: &[(Moved, Trajectory, Trajectory)],
) -> Result<Vec<PathBuf>, OutputError> {
    let mut files = Vec::new();
    for (m, run, golden) in moved.iter().filter(|(m, ..)| !m.departures.is_empty()) {
        files.extend(write_figure_of(dir, registry, m, run, golden)?);
    }
    let table: Vec<Moved> = moved.iter().map(|(m, ..)| m.clone()).collect();
    let path = dir.join("golden-diff.md");
    let text = markdown(&table);
    write_file(&path, |w| w.write_all(text.as_bytes()))?;
    files.push(path);
    Ok(files)
}
