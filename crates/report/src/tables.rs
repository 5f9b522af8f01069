//! Markdown tables printed by `quadcog mutants` and `quadcog linearise`, a header and one row at a time (the command prints
//! each row as soon as its runs are done).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use quadcog_control_studies::linear::Linearisation;
use quadcog_control_studies::sweep::Cell;
use quadcog_mutants::power::{Found, PowerRow};
use quadcog_mutants::{Mutant, Outcome};
use quadcog_output::{OutputError, write_file};
use quadcog_registry::ModelKind;

/// Header of the mutation guard's table, one column per scenario.
pub fn mutants_header(scenarios: &[String]) -> String {
    format!("| mutant | {} |\n|---|{}", scenarios.join(" | "), "---|".repeat(scenarios.len()))
}

/// One row of the mutation guard's table; `None` where the mutant does
/// not fit the scenario ([`Mutant::fits`]) and is not judged.
pub fn mutants_row(mutant: Mutant, outcomes: &[Option<Outcome>]) -> String {
    let cells: Vec<String> = outcomes
        .iter()
        .map(|o| match o {
            None => "not judged: its form lacks this scenario's effects".to_owned(),
            Some(Outcome::Diverged(e)) => format!("caught: {e}"),
            Some(Outcome::Compared { summary: sum, caught }) => {
                let verdict = if *caught { "caught" } else { "passes" };
                format!("{verdict}: {:.1e} rad, {:.1e} m, {:.1e} rel", sum.angles, sum.z, sum.xy_relative)
            }
        })
        .collect();
    format!("| {} | {} |", mutant.name(), cells.join(" | "))
}

/// The whole mutants table: the header, then each mutant's row.
pub fn mutants_table(scenarios: &[String], rows: &[(Mutant, Vec<Option<Outcome>>)]) -> String {
    let mut table = format!("{}\n", mutants_header(scenarios));
    for (mutant, outcomes) in rows {
        table += &format!("{}\n", mutants_row(*mutant, outcomes));
    }
    table
}

/// Header of the linearisation table along a line of payload masses at
/// `position` in {B}.
pub fn linearise_header(scenario: &str, position: &Vector3<f64>) -> String {
    let p = position;
    format!(
        "payload at ({}, {}, {}) m in {{B}}, scenario {scenario}\n\n\
         | mass (kg) | spectral radius (1 tick) | slowest time constant (s) | linear prediction | sweep | diverged at (s) | largest tilt (rad) |\n\
         |---|---|---|---|---|---|---|",
        p.x, p.y, p.z
    )
}

/// One row of the linearisation table: the linear prediction and the
/// sweep's cell of the same payload; `ts` is the controller period, s.
pub fn linearise_row(mass: f64, lin: &Linearisation, cell: &Cell, ts: f64) -> String {
    let tau = -ts / lin.spectral_radius.ln();
    format!(
        "| {mass:.3} | {:.9} | {tau:.2} | {} | {} | {} | {:.3} |",
        lin.spectral_radius,
        if lin.spectral_radius < 1.0 { "stable" } else { "unstable" },
        cell.class.name(),
        cell.diverged_at.map_or("-".to_owned(), |t| format!("{t:.3}")),
        cell.max_tilt
    )
}

/// The detection-power table of `scenario` as markdown: per probe, the
/// smallest relative slip the verdict catches with the slip in each model.
pub fn power_markdown(scenario: &str, rows: &[PowerRow]) -> String {
    let models: Vec<ModelKind> = rows
        .first()
        .map_or_else(|| quadcog_models::builtin().all(), |r| r.found.iter().map(|f| f.0).collect());
    let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
    let mut s = format!(
        "Detection power on `{scenario}`: the smallest relative slip (by decades, 1e-1 to 1e-9) at which the \
         verdict FAILs, with the slip in one model at a time, the model of each column (reaction signs: \
         flipped), and in brackets the verdict's rule that caught it (`band`: the extrapolated difference \
         outside its band; `flows`: the slipped flow's amplification apart from the reference's; \
         `divergence`: a run of the slipped model that went far past the divergence limits before the pilot's \
         stop).\n\n\
         | slipped number | {} |\n|---|{}\n",
        names.join(" | "),
        "---|".repeat(names.len())
    );
    let inert = |r: &&PowerRow| r.found.iter().any(|(_, f, _)| matches!(f, Found::Inert(_)));
    for r in rows.iter().filter(|r| !inert(r)) {
        let cells: Vec<String> = r
            .found
            .iter()
            .map(|(_, f, rule)| match rule {
                Some(rule) => format!("{} ({})", f.label(), rule.name()),
                None => f.label(),
            })
            .collect();
        s.push_str(&format!("| `{}` | {} |\n", r.probe.path, cells.join(" | ")));
    }
    // The numbers no load of this scenario depends on, by reason.
    let mut apart: Vec<(String, Vec<&str>)> = Vec::new();
    for r in rows.iter().filter(inert) {
        let why = r.probe.inert.clone().unwrap_or_default();
        match apart.iter_mut().find(|(w, _)| *w == why) {
            Some((_, paths)) => paths.push(&r.probe.path),
            None => apart.push((why, vec![&r.probe.path])),
        }
    }
    for (why, paths) in apart {
        let paths: Vec<String> = paths.iter().map(|p| format!("`{p}`")).collect();
        s.push_str(&format!("\nNot judged, as no model can tell them here: {} ({why}).\n", paths.join(", ")));
    }
    s
}

/// The command that writes a power table, as its document's marker names
/// it.
pub fn power_command(scenario: &str, duration: Option<f64>, only: Option<&str>) -> String {
    let mut c = format!("quadcog power {scenario}");
    if let Some(d) = duration {
        c += &format!(" --duration {d}");
    }
    if let Some(o) = only {
        c += &format!(" --only {o}");
    }
    c
}

/// The line that opens a generated table in a markdown document: it names
/// the command that writes the table (`quadcog power SCENARIO [--duration
/// S] [--only TEXT]`), so that the command finds its own table.
pub fn generated_marker(command: &str) -> String {
    format!("<!-- generated by `{command}`: do not edit by hand -->")
}

/// The line that closes a generated table.
pub const GENERATED_END: &str = "<!-- end of generated table -->";

/// `doc` with the text between `marker` and the next [`GENERATED_END`]
/// replaced by `table`; an error naming the marker when the document has
/// none (put the two lines where the table goes).
pub fn splice_generated(doc: &str, marker: &str, table: &str) -> Result<String, String> {
    let start = doc.find(marker).ok_or_else(|| {
        format!("has no line {marker:?}: put it, and {GENERATED_END:?} after it, where the table goes")
    })?;
    let body = start + marker.len();
    let end = doc[body..]
        .find(GENERATED_END)
        .map(|i| body + i)
        .ok_or_else(|| format!("has {marker:?} but no {GENERATED_END:?} after it"))?;
    Ok(format!("{}\n{}\n{}", &doc[..body], table.trim_end(), &doc[end..]))
}

/// Whether `doc` holds `table` as the generated table under `marker`.
pub fn holds_generated(doc: &str, marker: &str, table: &str) -> bool {
    doc.contains(&format!("{marker}\n{}\n{GENERATED_END}", table.trim_end()))
}

/// The same table as CSV (`path`, then each model's column and its rule's:
/// `path,equations,compound,welded,equations_rule,...`; decades as
/// exponents, `caught`, `missed` or `invalid`; rules `band`, `flows`, or
/// empty when nothing was caught).
pub fn power_csv(rows: &[PowerRow]) -> String {
    let cell = |f: &Found| match f {
        Found::CaughtAt(d) => d.to_string(),
        Found::Caught => "caught".into(),
        Found::Missed => "missed".into(),
        Found::Invalid(_) => "invalid".into(),
        Found::Inert(_) => "inert".into(),
    };
    let models: Vec<ModelKind> = rows
        .first()
        .map_or_else(|| quadcog_models::builtin().all(), |r| r.found.iter().map(|f| f.0).collect());
    let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
    let rules: Vec<String> = names.iter().map(|n| format!("{n}_rule")).collect();
    let mut s = format!("path,{},{}\n", names.join(","), rules.join(","));
    for r in rows {
        let cells: Vec<String> = r.found.iter().map(|(_, f, _)| cell(f)).collect();
        let rules: Vec<&str> = r.found.iter().map(|(_, _, rule)| rule.map_or("", |r| r.name())).collect();
        s.push_str(&format!("{},{},{}\n", r.probe.path, cells.join(","), rules.join(",")));
    }
    s
}

/// One scenario of the agreement table: its verdict, the controller it
/// flew and how well its reference run tracked.
pub struct AgreementRow {
    /// The scenario.
    pub name: String,
    /// The controller kind and its mixer, as the table says them.
    pub controller: String,
    /// The reference run's tracking.
    pub tracking: quadcog_flights::Tracking,
    /// The verdict.
    pub verdict: quadcog_verdict::Verdict,
}

/// The agreement table of the shipped scenarios (`quadcog agreement`): per
/// scenario the effects on, the judged window, the flow's amplification,
/// each engine model's outcome and its worst column (`|R - y| / band`), and
/// the observed orders.
pub fn agreement_markdown(rows: &[AgreementRow]) -> String {
    let engines: Vec<ModelKind> = rows.first().map_or_else(
        || quadcog_models::builtin().engines(),
        |r| r.verdict.models.iter().map(|m| m.model).collect(),
    );
    let mut s = format!(
        "Every shipped scenario through the verdict at three refinements (`h`, `h/2`, `h/4`): the judged \
         window, the flow's amplification, and per engine model its outcome and its worst column, the largest \
         `|R - y| / band` of the 16 (at or under `1 / (3 x {SAFETY}) = {:.3}` when the engine's own \
         second-order remainder is all that separates it from the equation model).\n\n\
         The controller's tracking of the reference run (RMS over the flight: altitude, horizontal position \
         where the reference sets one, yaw) is the flight's quality, not the verdict's \
         (docs/controllers.md).\n\n\
         | scenario | effects | controller | tracking z, xy (m), psi (rad) | judged (s) | amplification | {} | observed orders |\n|---|---|---|---|---|---|{}---|\n",
        1.0 / (3.0 * quadcog_verdict::SAFETY_FACTOR),
        engines.iter().map(|m| format!("{m} worst")).collect::<Vec<_>>().join(" | "),
        "---|".repeat(engines.len()),
        SAFETY = quadcog_verdict::SAFETY_FACTOR,
    );
    for AgreementRow { name, controller, tracking, verdict: v } in rows {
        let cells: Vec<String> = v
            .models
            .iter()
            .map(|m| {
                let worst = m.channels.iter().max_by(|a, b| a.ratio().total_cmp(&b.ratio()));
                match worst {
                    Some(c) => format!("{} {:.3} ({})", m.outcome.label(), c.ratio(), c.channel),
                    None => m.outcome.label().to_owned(),
                }
            })
            .collect();
        let orders: Vec<f64> =
            v.models.iter().flat_map(|m| m.channels.iter().filter_map(|c| c.order)).collect();
        let (lo, hi) =
            orders.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let effects = if v.effects.is_empty() { "-".to_owned() } else { v.effects.join(", ") };
        let xy = tracking.horizontal_rms.map_or_else(|| "-".to_owned(), |m| format!("{m:.3}"));
        s.push_str(&format!(
            "| {name} | {effects} | {controller} | {:.3}, {xy}, {:.3} | {:.3} of {:.3} | {:.1} | {} | {} |\n",
            tracking.altitude_rms,
            tracking.yaw_rms,
            v.judged_until_s,
            v.duration_s,
            v.amplification,
            cells.join(" | "),
            if orders.is_empty() { "-".to_owned() } else { format!("{lo:.4}-{hi:.4}") }
        ));
    }
    s
}

/// Writes a power table's `power-SCENARIO.md` and `.csv` into `out`: the
/// files, and the markdown (what the command prints).
pub fn write_power(
    out: &Path,
    scenario: &str,
    rows: &[PowerRow],
) -> Result<(Vec<PathBuf>, String), OutputError> {
    let md = power_markdown(scenario, rows);
    // Scenario names contain dots (`0.2kg`): no with_extension.
    let (md_path, csv_path) =
        (out.join(format!("power-{scenario}.md")), out.join(format!("power-{scenario}.csv")));
    write_file(&md_path, |w| w.write_all(md.as_bytes()))?;
    write_file(&csv_path, |w| w.write_all(power_csv(rows).as_bytes()))?;
    Ok((vec![md_path, csv_path], md))
}

#[cfg(test)]
mod generated_tests {
    use super::*;

    /// A generated table replaces only what lies between its own marker and
    /// the end line; a document without the marker is an error naming it.
    #[test]
    fn a_generated_table_is_spliced_under_its_own_marker() {
        let (a, b) = (generated_marker("quadcog power a"), generated_marker("quadcog power b"));
        let doc = format!("intro\n{a}\nold a\n{GENERATED_END}\nmiddle\n{b}\nold b\n{GENERATED_END}\nend\n");
        let out = splice_generated(&doc, &b, "new b\n").unwrap();
        assert_eq!(
            out,
            format!("intro\n{a}\nold a\n{GENERATED_END}\nmiddle\n{b}\nnew b\n{GENERATED_END}\nend\n")
        );
        assert!(holds_generated(&out, &b, "new b") && holds_generated(&out, &a, "old a"));
        assert!(!holds_generated(&out, &a, "new b"));
        let err = splice_generated("no marker here", &a, "x").unwrap_err();
        assert!(err.contains("quadcog power a"), "{err}");
        assert!(splice_generated(&format!("{a}\nno end"), &a, "x").is_err());
    }
}
