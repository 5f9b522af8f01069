//! What the effects beyond the paper do (`quadcog effects`): the claims'
//! metrics of every variant as a markdown table, and one figure per
//! payload case of the attitude and the drift.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::style::RGBColor;
use quadcog_control_studies::claims::Axis;
use quadcog_control_studies::effects::{
    EffectRun, EffectsStudy, GUST_START, GUST_WIDTH, VARIANTS, gust, steady_wind,
};
use quadcog_output::{OutputError, write_file};

use crate::plots::{Line, Panel, colour, write_figure};

/// One colour per variant, in [`VARIANTS`] order.
const COLOURS: [RGBColor; 5] = [colour::BLACK, colour::BLUE, colour::GREEN, colour::ORANGE, colour::RED];

fn percent(x: Option<f64>) -> String {
    x.map_or("-".to_owned(), |x| format!("{:.1}", 100.0 * x))
}

/// The table of `study`, markdown: one row per variant and payload case.
pub fn effects_table(study: &EffectsStudy) -> String {
    let (w, g) = (steady_wind(), gust());
    let mut out = format!(
        "What each effect does to {} (equation model, 20 s, the paper's references; the effects' numbers \
         of fixtures/vehicles/paper-all-effects.toml; the wind ({}, {}, {}) m/s in {{G}} with a ({}, {}, {}) \
         m/s gust from {GUST_START} s for {GUST_WIDTH} s). Overshoots in % (the altitude step's of its \
         1 m, a doublet's swing overshoot of its amplitude); the pitch transient is the payload's, before \
         the first doublet; the tilt in the gust is the largest roll or pitch from its start to 1 s after \
         its end.\n\n\
         | payload | effects | z overshoot (%) | z settling (s) | pitch transient (rad) | roll swing (%) | \
         pitch swing (%) | yaw swing (%) | tilt in the gust (rad) | drift at the end x, y (m) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        study.scenario, w.x, w.y, w.z, g.x, g.y, g.z
    );
    for r in &study.runs {
        let m = &r.metrics;
        let (x, y) = r.drift();
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.4} | {} | {} | {} | {:.4} | {:.2}, {:.2} |",
            if r.payload { "aboard" } else { "none" },
            r.variant.name,
            percent(Some(m.altitude.overshoot)),
            m.altitude.settling_time.map_or("not settled".to_owned(), |t| format!("{t:.2}")),
            m.pitch_initial_peak,
            percent(r.swing(Axis::Roll)),
            percent(r.swing(Axis::Pitch)),
            percent(r.swing(Axis::Yaw)),
            r.gust_tilt,
            x,
            y
        );
    }
    out
}

/// Writes `DIR/effects-SCENARIO.md` and, for each payload case, the figure
/// `effects-SCENARIO-payload` / `-no-payload` (`.png`, `.svg`): roll,
/// pitch, x and y of every variant.
pub fn write_effects(dir: &Path, study: &EffectsStudy) -> Result<Vec<PathBuf>, OutputError> {
    let md = dir.join(format!("effects-{}.md", study.scenario));
    let table = effects_table(study);
    write_file(&md, |w| w.write_all(table.as_bytes()))?;
    let mut files = vec![md];
    for (payload, suffix) in [(true, "payload"), (false, "no-payload")] {
        let runs: Vec<&EffectRun> = study.runs.iter().filter(|r| r.payload == payload).collect();
        let panel = |title: &str, unit: &str, pick: fn(&quadcog_harness::Sample) -> f64| Panel {
            title: format!(
                "{title}, {} ({})",
                study.scenario,
                if payload { "payload aboard" } else { "no payload" }
            ),
            y_label: unit.into(),
            lines: runs
                .iter()
                .map(|r| Line {
                    label: r.variant.name.into(),
                    color: COLOURS[VARIANTS.iter().position(|v| *v == r.variant).unwrap_or(0)],
                    dashed: false,
                    points: r.run.samples.iter().step_by(20).map(|s| (s.t, pick(s))).collect(),
                })
                .collect(),
            events: vec![GUST_START, GUST_START + GUST_WIDTH],
            events_label: "gust (windy variants)",
        };
        let panels = [
            panel("roll phi", "rad", |s| s.phi),
            panel("pitch theta", "rad", |s| s.theta),
            panel("drift x", "m", |s| s.x),
            panel("drift y", "m", |s| s.y),
        ];
        files.extend(write_figure(dir, &format!("effects-{}-{suffix}", study.scenario), &panels)?);
    }
    Ok(files)
}
