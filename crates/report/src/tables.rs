//! Markdown tables printed by `quadcog mutants` and `quadcog linearise`, a header and one row at a time (the command prints
//! each row as soon as its runs are done).

use nalgebra::Vector3;
use quadcog_control_studies::linear::Linearisation;
use quadcog_control_studies::sweep::Cell;
use quadcog_harness::ModelKind;
use quadcog_mutants::power::{Found, PowerRow};
use quadcog_mutants::{Mutant, Outcome};

/// Header of the mutation guard's table, one column per scenario.
pub fn mutants_header(scenarios: &[String]) -> String {
    format!("| mutant | {} |\n|---|{}", scenarios.join(" | "), "---|".repeat(scenarios.len()))
}

/// One row of the mutation guard's table.
pub fn mutants_row(mutant: Mutant, outcomes: &[Outcome]) -> String {
    let cells: Vec<String> = outcomes
        .iter()
        .map(|o| match o {
            Outcome::Diverged(e) => format!("caught: {e}"),
            Outcome::Compared { summary: sum, caught } => {
                let verdict = if *caught { "caught" } else { "passes" };
                format!("{verdict}: {:.1e} rad, {:.1e} m, {:.1e} rel", sum.angles, sum.z, sum.xy_relative)
            }
        })
        .collect();
    format!("| {} | {} |", mutant.name(), cells.join(" | "))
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
    let models: Vec<ModelKind> =
        rows.first().map_or_else(ModelKind::all, |r| r.found.iter().map(|f| f.0).collect());
    let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
    let mut s = format!(
        "Detection power on `{scenario}`: the smallest relative slip (by decades, 1e-1 to 1e-9) at which the \
         verdict FAILs, with the slip in one model at a time, the model of each column (reaction signs: \
         flipped), and in brackets the verdict's rule that caught it (`band`: the extrapolated difference \
         outside its band; `flows`: the slipped flow's amplification apart from the reference's).\n\n\
         | slipped number | {} |\n|---|{}\n",
        names.join(" | "),
        "---|".repeat(names.len())
    );
    for r in rows {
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
    s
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
    };
    let models: Vec<ModelKind> =
        rows.first().map_or_else(ModelKind::all, |r| r.found.iter().map(|f| f.0).collect());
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
