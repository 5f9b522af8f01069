//! The transients of a scenario's payload changes (`quadcog events`): a
//! markdown table and one figure, each event's difference from the run
//! without it, for both controller settings.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quadcog_control_studies::events::{ALTITUDE_BAND, ATTITUDE_BAND, Transient, WINDOW};
use quadcog_output::{OutputError, write_file};
use quadcog_scenario::NominalMass;

use crate::plots::{Line, Panel, write_figure};

fn controller(c: NominalMass) -> &'static str {
    match c {
        NominalMass::True => "told the mass",
        _ => "payload-free mass",
    }
}

fn seconds(t: Option<f64>) -> String {
    t.map_or("not within the window".to_owned(), |t| format!("{t:.2}"))
}

/// The table of `transients`, markdown.
pub fn events_table(scenario: &str, transients: &[Transient]) -> String {
    let mut out = format!(
        "Payload changes of {scenario}, each against the same run without it (equation model, \
         followed for {WINDOW} s); recovery: from when the difference stays within {ALTITUDE_BAND} m \
         and {ATTITUDE_BAND} rad.\n\n\
         | event | t (s) | kind | controller compensates | z peak (m) | z recovery (s) | roll/pitch peak (rad) | attitude recovery (s) |\n\
         |---|---|---|---|---|---|---|---|\n"
    );
    for t in transients {
        let _ = writeln!(
            out,
            "| {} | {:.3} | {} | {} | {:+.4} | {} | {:+.5} | {} |",
            t.event,
            t.time,
            t.kind,
            controller(t.controller),
            t.z_peak,
            seconds(t.z_recovery),
            t.attitude_peak,
            seconds(t.attitude_recovery)
        );
    }
    out
}

/// Writes `DIR/events-SCENARIO.md` and the figure `events-SCENARIO.png`
/// and `.svg`.
pub fn write_events(
    dir: &Path,
    scenario: &str,
    transients: &[Transient],
) -> Result<Vec<PathBuf>, OutputError> {
    let md = dir.join(format!("events-{scenario}.md"));
    let table = events_table(scenario, transients);
    write_file(&md, |w| w.write_all(table.as_bytes()))?;
    let mut panels = Vec::new();
    let mut events: Vec<usize> = transients.iter().map(|t| t.event).collect();
    events.sort_unstable();
    events.dedup();
    for event in events {
        let of: Vec<&Transient> = transients.iter().filter(|t| t.event == event).collect();
        let Some(first) = of.first() else { continue };
        for (what, unit, pick) in [
            ("z", "m", (|d: &(f64, f64, f64, f64)| d.1) as fn(&(f64, f64, f64, f64)) -> f64),
            ("roll phi", "rad", |d| d.2),
            ("pitch theta", "rad", |d| d.3),
        ] {
            let lines = of
                .iter()
                .map(|t| Line {
                    label: controller(t.controller).into(),
                    color: if t.controller == NominalMass::True {
                        crate::plots::colour::RED
                    } else {
                        crate::plots::colour::BLUE
                    },
                    dashed: false,
                    points: t.difference.iter().step_by(20).map(|d| (d.0, pick(d))).collect(),
                })
                .collect();
            panels.push(Panel {
                title: format!(
                    "{what} after the {} at t = {:.3} s, minus the run without it",
                    first.kind, first.time
                ),
                y_label: unit.into(),
                lines,
                events: vec![0.0],
                events_label: "payload change",
            });
        }
    }
    let mut files = vec![md];
    files.extend(write_figure(dir, &format!("events-{scenario}"), &panels)?);
    Ok(files)
}
