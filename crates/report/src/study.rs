//! `report.md`, the CSVs and the figures of a [`Study`] (`quadcog compare`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use quadcog_flights::Study;
use quadcog_harness::Channel;
use quadcog_harness::pilot::Departures;
use quadcog_harness::write_trajectory;
use quadcog_output::{OutputError, write_file};
use quadcog_registry::ModelKind;
use quadcog_vehicle::PayloadChange;
use quadcog_verdict::RICHARDSON_GAIN;
use quadcog_verdict::{
    ChannelVerdict, ExpansionBreak, ORDER_BAND, Outcome, Rule, SAFETY_FACTOR, Verdict, WindowCut,
};

use crate::plots::{
    Line, Panel, channel_points, difference_points, judged_difference_points, model_color, tick_points,
    write_figure,
};

fn reference_line(study: &Study, channel: Channel) -> Line {
    let sched = &study.scenario.schedule();
    let signal = match channel {
        Channel::Z => &sched.z,
        Channel::Phi => &sched.phi,
        Channel::Theta => &sched.theta,
        _ => &sched.psi,
    };
    let points = study
        .reference
        .samples
        .iter()
        .enumerate()
        .step_by(10)
        .map(|(k, s)| (s.t, signal.at(k as u64)))
        .collect();
    Line { label: "reference".into(), color: RGBColor(0, 0, 0), dashed: true, points }
}

fn model_lines(study: &Study, channel: Channel) -> Vec<Line> {
    std::iter::once(&study.reference)
        .chain(study.engines.iter().map(|e| &e.run))
        .map(|run| Line {
            label: run.model.clone(),
            color: model_color(study.scenario.registry(), &run.model),
            dashed: false,
            points: channel_points(run, channel),
        })
        .collect()
}

/// Writes every output of `study` into `dir`: the three CSVs, the figures
/// (PNG and SVG) and `report.md`; `preflight` is what the vehicle's
/// conventions check found wrong (`quadcog check`: one line each, empty
/// when every convention holds), written in `report.md` and
/// `verdict.json`. Returns the files written.
pub fn write_study(dir: &Path, study: &Study, preflight: &[String]) -> Result<Vec<PathBuf>, OutputError> {
    let mut files = Vec::new();
    files.push(write_trajectory(dir, &study.reference)?);
    for e in &study.engines {
        files.push(write_trajectory(dir, &e.run)?);
    }
    let events: Vec<f64> =
        study.scenario.events().iter().map(|e| e.tick as f64 * study.scenario.ts()).collect();
    let angle_panels: Vec<Panel> =
        [(Channel::Phi, "roll phi"), (Channel::Theta, "pitch theta"), (Channel::Psi, "yaw psi")]
            .iter()
            .map(|&(c, title)| {
                let mut lines = vec![reference_line(study, c)];
                lines.extend(model_lines(study, c));
                Panel {
                    title: format!("{title}: {}", study.scenario.name()),
                    y_label: "rad".into(),
                    lines,
                    events: events.clone(),
                    events_label: "payload change",
                }
            })
            .collect();
    files.extend(write_figure(dir, "euler", &angle_panels)?);
    let mut lines = vec![reference_line(study, Channel::Z)];
    lines.extend(model_lines(study, Channel::Z));
    let altitude = [Panel {
        title: format!("altitude z: {}", study.scenario.name()),
        y_label: "m".into(),
        lines,
        events: events.clone(),
        events_label: "payload change",
    }];
    files.extend(write_figure(dir, "altitude", &altitude)?);
    let diff_panels: Vec<Panel> =
        [Channel::Phi, Channel::Theta, Channel::Psi, Channel::Z, Channel::X, Channel::Y]
            .iter()
            .map(|&c| Panel {
                title: format!("{c} minus equations"),
                y_label: c.unit().into(),
                events: events.clone(),
                events_label: "payload change",
                lines: study
                    .engines
                    .iter()
                    .map(|e| Line {
                        label: e.model.name().into(),
                        color: model_color(study.scenario.registry(), e.model.name()),
                        dashed: false,
                        points: difference_points(&study.reference, &e.run, c),
                    })
                    .collect(),
            })
            .collect();
    files.extend(write_figure(dir, "differences", &diff_panels)?);
    if let Some(v) = &study.verdict {
        files.extend(write_verdict_figure(dir, study, v)?);
        let json = dir.join("verdict.json");
        let text =
            verdict_json(v, preflight).map_err(|e| OutputError { path: json.clone(), source: e.into() })?;
        write_file(&json, |w| w.write_all(text.as_bytes()))?;
        files.push(json);
    }
    let report = dir.join("report.md");
    let text = markdown(study, preflight);
    write_file(&report, |w| w.write_all(text.as_bytes()))?;
    files.push(report);
    Ok(files)
}

/// `verdict.png`/`.svg`: what was judged. The first panel is every engine
/// model's `|R - y| / band` tick by tick (the largest over its columns),
/// with 1 marked: the margin at a glance. Then, for each model, its
/// three columns nearest to (or beyond) their bands: `R - y` and `+-band`,
/// the band as it was at each tick, each on its own scale.
fn write_verdict_figure(dir: &Path, study: &Study, v: &Verdict) -> Result<Vec<PathBuf>, OutputError> {
    // What the verdict judged R against: the reference flown finer where
    // its own error would have decided a band.
    let judged = study.judged_reference.as_ref().unwrap_or(&study.reference);
    let ts = study.scenario.ts();
    let registry = study.scenario.registry();
    let events: Vec<f64> = study.scenario.events().iter().map(|e| e.tick as f64 * ts).collect();
    let end = v.models.iter().map(|m| m.judged_until_s).fold(0.0, f64::max);
    let mut margin: Vec<Line> = v
        .models
        .iter()
        .map(|m| Line {
            label: format!("{}: largest |R - y| / band", m.model),
            color: model_color(registry, m.model.name()),
            dashed: false,
            points: tick_points(&m.trace.ratio, ts),
        })
        .collect();
    margin.push(Line {
        label: "1: the band".into(),
        color: RGBColor(0, 0, 0),
        dashed: true,
        points: vec![(0.0, 1.0), (end, 1.0)],
    });
    let mut panels = vec![Panel {
        title: "|R - y| / band at each tick, every column (above 1: outside its band)".into(),
        y_label: "ratio".into(),
        lines: margin,
        events: events.clone(),
        events_label: "payload change",
    }];
    let reference_label = match v.reference_refinement {
        1 => "equations".to_owned(),
        n => format!("equations at {n} x steps"),
    };
    for (e, m) in study.engines.iter().zip(&v.models) {
        let Some(r) = &e.extrapolated else { continue };
        let color = model_color(registry, e.model.name());
        let mut worst: Vec<(usize, &ChannelVerdict)> = m.channels.iter().enumerate().collect();
        worst.sort_by(|a, b| b.1.ratio().total_cmp(&a.1.ratio()));
        for &(i, c) in worst.iter().take(3) {
            let until = m.judged_until_s;
            let band: Vec<f64> = m.trace.band.iter().map(|b| b[i]).collect();
            let upper = tick_points(&band, ts);
            let lower = upper.iter().map(|&(t, b)| (t, -b)).collect();
            panels.push(Panel {
                title: format!(
                    "{}, {}: R - {reference_label} and its band (worst ratio {:.3} at {:.3} s)",
                    e.model,
                    c.channel,
                    c.ratio(),
                    c.t_at_max
                ),
                y_label: c.channel.unit().into(),
                lines: vec![
                    Line {
                        label: format!("{} R - {reference_label}", e.model),
                        color,
                        dashed: false,
                        points: judged_difference_points(judged, r, c.channel)
                            .into_iter()
                            .filter(|p| p.0 <= until)
                            .collect(),
                    },
                    Line { label: "band at each tick".into(), color, dashed: true, points: upper },
                    Line { label: String::new(), color, dashed: true, points: lower },
                ],
                events: events.clone(),
                events_label: "payload change",
            });
        }
    }
    write_figure(dir, "verdict", &panels)
}

/// The verdict's table of each engine model (the same numbers as
/// `verdict.json`).
fn verdict_tables(s: &mut String, v: &Verdict) {
    let _ = writeln!(
        s,
        "\nEach engine model runs at dt, dt/2, dt/4 (and finer when its sequence is not yet asymptotic). \
         Per column: the raw difference from the equation model at dt, the estimated discretisation error at \
         dt, the difference left after Richardson extrapolation `R = 2 x(dt_min) - x(2 dt_min)`, and its band \
         ({SAFETY_FACTOR} x |R - R'| + the equation model's own error + the floating-point floor). PASS when \
         every extrapolated difference is inside its band and every observed order in [{}, {}]. Judged \
         over [0, {:.3}] s{}; perturbations amplified up to {:.3e} times.\n",
        ORDER_BAND.start(),
        ORDER_BAND.end(),
        v.judged_until_s,
        v.horizon_s.map_or(String::new(), |h| format!(", predictability horizon {h:.3} s")),
        v.amplification
    );
    for m in &v.models {
        let _ = writeln!(
            s,
            "### {} ({}, engine steps {})\n",
            m.model,
            m.outcome.label(),
            m.engine_dt.iter().map(|d| format!("{d:.3e}")).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(
            s,
            "| channel | unit | raw at dt | discretisation at dt | extrapolated | t at max (s) | estimate |R - R'| | reference error | floor | band | extrapolated / band | observed order | outcome |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        for c in &m.channels {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3} | {} | {} |",
                c.channel,
                c.channel.unit(),
                c.raw,
                c.discretisation,
                c.extrapolated,
                c.t_at_max,
                c.estimate,
                c.reference_error,
                c.floor,
                c.band,
                c.extrapolated / c.band,
                c.order.map_or("at floor".to_owned(), |p| format!("{p:.3}")),
                c.outcome.label()
            );
        }
        let _ = writeln!(s);
    }
}

/// The report as markdown, with the pre-flight's failed conventions (see
/// [`write_study`]).
pub fn markdown(study: &Study, preflight: &[String]) -> String {
    let sc = &study.scenario;
    let mut s = String::new();
    let _ = writeln!(s, "# quadcog compare: {}\n", sc.name());
    let _ = writeln!(s, "{}\n", sc.description());
    scenario(&mut s, sc, preflight);
    let _ = writeln!(s, "## Verdict: {}\n", study.outcome().label());
    for (outcome, line) in crate::words::study_lines(study) {
        let _ = writeln!(s, "- **{}** {line}", outcome.label());
    }
    if let Some(v) = &study.verdict {
        verdict_tables(&mut s, v);
    }
    differences(&mut s, study);
    convergence(&mut s, study);
    let _ = writeln!(s, "## Figures\n");
    for (file, what) in [
        ("euler.png", "Euler angles per model (cf. paper Figs. 12 and 14)"),
        ("altitude.png", "altitude per model (cf. paper Figs. 13 and 15)"),
        ("differences.png", "engine models minus the equation model"),
        ("verdict.png", "extrapolated differences against their bands (when the verdict ran)"),
    ] {
        let _ = writeln!(s, "![{what}]({file})\n");
    }
    let _ = writeln!(s, "## Runs\n");
    for (label, seconds) in &study.timings {
        let _ = writeln!(s, "- {label}: {seconds:.2} s wall clock");
    }
    let _ = writeln!(s, "\nReproduce: `cargo run --release -p quadcog -- compare {} --out <dir>`", sc.name());
    s
}

/// What was flown: vehicle, payload, the pre-flight's notes, the effects,
/// the payload's changes and the slips.
fn scenario(s: &mut String, sc: &quadcog_scenario::Scenario, preflight: &[String]) {
    let payload = match sc.payload() {
        Some(p) => {
            let l = p.p_OL_B();
            format!("{} kg at ({}, {}, {}) m", p.mass(), l.x, l.y, l.z)
        }
        None => "none".into(),
    };
    let payload = if sc.events().is_empty() { payload } else { format!("{payload} at the start") };
    let mp = sc.vehicle().mass_properties();
    let _ = writeln!(
        s,
        "Vehicle `{}` ({}), payload {payload}; mass {:.5} kg, CoG r_G = ({:.4e}, {:.4e}, {:.4e}) m from O. \
         {} s at Ts = {} s ({} ticks).\n",
        sc.vehicle().name(),
        sc.vehicle().origin().display(),
        mp.mass,
        mp.p_OC_B.x,
        mp.p_OC_B.y,
        mp.p_OC_B.z,
        sc.ticks() as f64 * sc.ts(),
        sc.ts(),
        sc.ticks()
    );
    if !preflight.is_empty() {
        let _ = writeln!(
            s,
            "**Pre-flight** (`quadcog check`, docs/interop.md): the vehicle is not what a controller expects; \
             the flights ran anyway, as a study of it may mean to:\n"
        );
        for line in preflight {
            let _ = writeln!(s, "- {line}");
        }
        let _ = writeln!(s);
    }
    if !sc.effects().is_empty() {
        let _ = writeln!(
            s,
            "Dynamics beyond the paper (docs/model.md section 8): {}.\n",
            crate::words::effects(sc).join("; ")
        );
    }
    events(s, sc);
    if !sc.changes().is_empty() {
        let slips: Vec<String> = sc.changes().iter().map(|x| format!("`{x}`")).collect();
        let _ = writeln!(
            s,
            "**Slipped on purpose**: {} (each in that model's copy of the vehicle only).\n",
            slips.join(", ")
        );
    }
}

/// The payload's changes in flight, when it has any.
fn events(s: &mut String, sc: &quadcog_scenario::Scenario) {
    if !sc.events().is_empty() {
        let events: Vec<String> = sc
            .events()
            .iter()
            .map(|e| {
                let t = e.tick as f64 * sc.ts();
                match e.change {
                    PayloadChange::Grasp(p) => {
                        let (mass, l) = (p.mass(), p.p_OL_B());
                        format!("grasp of {mass} kg at ({}, {}, {}) m at t = {t:.3} s", l.x, l.y, l.z)
                    }
                    PayloadChange::Release => format!("release at t = {t:.3} s"),
                }
            })
            .collect();
        let _ = writeln!(
            s,
            "Payload changes in flight (grey dashed lines in the figures; docs/dynamic-cog.md): {}; the \
             controller compensates the {} mass.\n",
            events.join(", "),
            match sc.nominal_mass() {
                quadcog_scenario::NominalMass::True => "aboard",
                _ => "payload-free (it is not told)",
            }
        );
    }
}

/// Each engine's differences from the equation model, per channel.
fn differences(s: &mut String, study: &Study) {
    let _ = writeln!(s, "\n## Differences from the equation model, per channel\n");
    let _ = write!(s, "| channel | unit |");
    for e in &study.engines {
        let _ = write!(s, " {0} max | {0} RMS | {0} t at max (s) |", e.model);
    }
    let _ = writeln!(s, "\n|---|---|{}", "---|---|---|".repeat(study.engines.len()));
    let diffs: Vec<_> = study.engines.iter().map(|e| &e.diffs).collect();
    for (i, channel) in Channel::ALL.iter().enumerate() {
        let _ = write!(s, "| {channel} | {} |", channel.unit());
        for d in &diffs {
            let _ = write!(s, " {:.3e} | {:.3e} | {:.3} |", d[i].max, d[i].rms, d[i].t_at_max);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "\nLargest horizontal excursion of the equation model: {:.3} m.\n",
        study.reference.max_excursion()
    );
}

/// The engines' differences as their step shrinks, and Richardson's.
fn convergence(s: &mut String, study: &Study) {
    if study.engines.iter().any(|e| e.convergence.is_some()) {
        let _ = writeln!(s, "## Convergence as the engine step shrinks\n");
        let _ = writeln!(
            s,
            "Largest difference from the equation model; x, y relative to the largest excursion. A first-order \
             engine halves its difference with the step (observed order in [{:.1}, {:.1}]), and the Richardson \
             extrapolation 2 x(dt/2) - x(dt) must come at least {RICHARDSON_GAIN}x closer than x(dt/2); a real \
             model mismatch would show as a floor that does not shrink.\n",
            ORDER_BAND.start(),
            ORDER_BAND.end()
        );
        let _ =
            writeln!(s, "| model | engine step (s) | substeps | angles (rad) | z (m) | x, y (relative) |");
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for c in study.engines.iter().filter_map(|e| e.convergence.as_ref()) {
            for (dt, sum) in c.engine_dt.iter().zip(&c.summaries) {
                let _ = writeln!(
                    s,
                    "| {} | {dt:.3e} | {} | {:.3e} | {:.3e} | {:.3e} |",
                    c.model, c.substeps, sum.angles, sum.z, sum.xy_relative
                );
            }
            let r = &c.richardson;
            let _ = writeln!(
                s,
                "| {} Richardson | (dt, dt/2) | {} | {:.3e} | {:.3e} | {:.3e} |",
                c.model, c.substeps, r.angles, r.z, r.xy_relative
            );
        }
        let _ = writeln!(s);
    }
}

/// The text of `verdict.json` for `v` (`preflight`: the vehicle's failed
/// conventions, one line each), as [`write_study`] writes it.
pub fn verdict_json(v: &Verdict, preflight: &[String]) -> serde_json::Result<String> {
    serde_json::to_string_pretty(&VerdictJson::of(v, preflight))
}

/// `verdict.json`: the verdict's data with its words beside them (each
/// model's `reason`, the window's `window_reason`), in the verdict's own
/// field order.
#[derive(serde::Serialize)]
struct VerdictJson<'a> {
    verdict: Outcome,
    horizon_s: Option<f64>,
    judged_until_s: f64,
    duration_s: f64,
    window_cause: WindowCut,
    window_reason: Option<String>,
    amplification: f64,
    clamped_ticks: usize,
    /// The reference's refinement the engines were judged against (1: the
    /// pilot; more where its own error would take too much of a band).
    reference_refinement: u32,
    departures: &'a [Departures],
    effects: &'a [String],
    /// The vehicle's failed conventions (`quadcog check`), one line each.
    preflight: &'a [String],
    models: Vec<ModelJson<'a>>,
}

/// One model of `verdict.json`.
#[derive(serde::Serialize)]
struct ModelJson<'a> {
    model: ModelKind,
    engine_dt: &'a [f64],
    channels: &'a [ChannelVerdict],
    outcome: Outcome,
    rule: Rule,
    reason: String,
    /// This model's judged window's end, s (its expansion's break, if
    /// earlier than the verdict's).
    judged_until_s: f64,
    /// Where its error expansion breaks, with its reason.
    not_asymptotic: Option<ExpansionBreak>,
    not_asymptotic_reason: Option<String>,
}

impl<'a> VerdictJson<'a> {
    fn of(v: &'a Verdict, preflight: &'a [String]) -> Self {
        Self {
            verdict: v.verdict,
            horizon_s: v.horizon_s,
            judged_until_s: v.judged_until_s,
            duration_s: v.duration_s,
            window_cause: v.window,
            window_reason: crate::words::window(&v.window),
            amplification: v.amplification,
            clamped_ticks: v.clamped_ticks,
            reference_refinement: v.reference_refinement,
            departures: &v.departures,
            effects: &v.effects,
            preflight,
            models: v
                .models
                .iter()
                .map(|m| ModelJson {
                    model: m.model,
                    engine_dt: &m.engine_dt,
                    channels: &m.channels,
                    outcome: m.outcome,
                    rule: m.rule,
                    reason: crate::words::finding(&m.finding, m.model),
                    judged_until_s: m.judged_until_s,
                    not_asymptotic: m.breaks,
                    not_asymptotic_reason: m.breaks.as_ref().map(crate::words::expansion_break),
                })
                .collect(),
        }
    }
}
