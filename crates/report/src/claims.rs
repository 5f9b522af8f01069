//! `docs/paper-claims.md` as `quadcog claims` writes it: every number in it
//! comes from one [`ClaimsStudy`].

use std::fmt::Write;

use quadcog_control_studies::claims::{
    Axis, BIAS_WINDOW, ClaimMetrics, ClaimsStudy, DOUBLET_RMS_WINDOW, LONG_WINDOW, PAPER_WINDOW,
    REMOVED_FRACTION, SAME_RESPONSE_FRACTION, STEADY_WINDOW, TRACKING_REACHED,
};

/// The command that regenerates the document.
pub const REGENERATE: &str = "cargo run --release -p quadcog -- claims --out docs/paper-claims.md";

fn percent(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn settling(m: &ClaimMetrics) -> String {
    m.altitude.settling_time.map_or("not settled".to_owned(), |t| format!("{t:.2}"))
}

fn altitude_row(out: &mut String, scenario: &str, label: &str, window: f64, m: &ClaimMetrics) {
    let a = &m.altitude;
    let _ = writeln!(
        out,
        "| {scenario} | {label} | {window} | {} | {} | {:+.2e} | {:+.2e} | {:.2e} |",
        percent(a.overshoot),
        settling(m),
        a.sag,
        a.steady_mean,
        a.steady_peak_to_peak
    );
}

/// The whole document.
pub fn claims_document(study: &ClaimsStudy) -> String {
    let mut out = String::new();
    let w = &mut out;
    introduction(w);
    altitude(w, study);
    doublets(w, study);
    static_deflection(w, study);
    agreement(w, study);
    verdicts(w, study);
    out.trim_end().to_owned() + "\n"
}

/// What the page is, how it is made, and the metrics' definitions.
fn introduction(w: &mut String) {
    let _ = writeln!(
        w,
        "# The paper's claims, checked against the models\n\n\
         This page answers: whether the paper's four claims hold, each measured on the shipped \
         scenarios.\n\n\
         docs/model.md section 7 lists four claims of the paper. Every number below is computed by \
         `quadcog claims` from runs of the shipped scenarios whose payload stays aboard (the paper's \
         claims are about a fixed payload); regenerate this file with\n\n    {REGENERATE}\n\n\
         and `tests/claims.rs` asserts each verdict from the same metrics (and that this file is \
         current), so a change that overturns one fails `cargo test`.\n\n\
         Runs: every model over the paper's {PAPER_WINDOW} s; the equation model and the compound \
         assembly over {LONG_WINDOW} s (the steady state); and the equation model over {PAPER_WINDOW} s \
         with the controller knowing the true mass (`[controller] nominal_mass = \"true\"`), the \
         counterfactual of claim 4.\n"
    );
    let _ = writeln!(
        w,
        "## Metrics (`crates/control-studies/src/claims/metrics.rs`)\n\n\
         - **Altitude overshoot**: peak of z above the step target, as a fraction of the step. **2 % \
         settling**: the last time z is outside the 2 % band, provided it then stays inside for 5 s \
         until the end of the run. **Sag**: `z - z_ref` at the tick before the step. **Steady mean** \
         and **peak-to-peak**: of `z - z_ref` over the last {STEADY_WINDOW} s; the mean shows an \
         offset, the peak-to-peak an oscillation.\n\
         - **Doublets**, per axis, as fractions of the amplitude A: the **+ half** overshoot (max over \
         the first half of the angle above the reference before the doublet, over A, minus 1), the \
         **- half** overshoot (the mirror on the second half), the **swing** overshoot `(max on the + \
         half - min on the - half) / (2 A) - 1` (free of any bias), the **error RMS** from the \
         doublet's start to {DOUBLET_RMS_WINDOW} s after it, taken about the **bias** (the mean error \
         over the {BIAS_WINDOW} s before the doublet), so that a static deflection does not count as \
         oscillation.\n\
         - **Static pitch deflection**: the largest |theta| before the first doublet, beside what a \
         proportional-only loop would hold, `m_o g l_x / kp` (in steady flight thrust balances gravity \
         and acceleration together, along -z_B, so the payload's moment about O is `m_o g l_x` at any \
         tilt). **Steady attitude bias**: the signed mean attitude error over the last \
         {STEADY_WINDOW} s.\n"
    );
}

/// The altitude's metrics, per scenario and model.
fn altitude(w: &mut String, study: &ClaimsStudy) {
    let _ = writeln!(w, "## Altitude\n");
    let _ = writeln!(
        w,
        "| scenario | model | run (s) | overshoot | 2 % settling (s) | sag before the step (m) | steady mean (m) | steady peak-to-peak (m) |\n|---|---|---|---|---|---|---|---|"
    );
    for s in &study.scenarios {
        for m in &s.paper {
            altitude_row(w, &s.name, m.model.name(), PAPER_WINDOW, &m.metrics);
        }
        for m in &s.long {
            altitude_row(w, &s.name, m.model.name(), LONG_WINDOW, &m.metrics);
        }
        altitude_row(w, &s.name, "equations, mass known", PAPER_WINDOW, &s.known_mass);
    }
}

/// The doublets' metrics over the paper's window.
fn doublets(w: &mut String, study: &ClaimsStudy) {
    let _ = writeln!(w, "\n## Doublets ({PAPER_WINDOW} s)\n");
    let _ = writeln!(
        w,
        "| scenario | model | axis | + half | - half | swing | error RMS (rad) | bias before (rad) |\n|---|---|---|---|---|---|---|---|"
    );
    for s in &study.scenarios {
        for m in s.paper.iter().take(2) {
            for d in &m.metrics.doublets {
                let _ = writeln!(
                    w,
                    "| {} | {} | {} | {} | {} | {} | {:.2e} | {:+.2e} |",
                    s.name,
                    m.model.name(),
                    d.axis.name(),
                    percent(d.first_half_overshoot),
                    percent(d.second_half_overshoot),
                    percent(d.swing_overshoot),
                    d.error_rms,
                    d.bias
                );
            }
        }
    }
}

/// The equation model's static deflection and steady attitude.
fn static_deflection(w: &mut String, study: &ClaimsStudy) {
    let _ = writeln!(w, "\n## Static deflection and steady attitude (equation model)\n");
    let _ = writeln!(
        w,
        "| scenario | proportional-only pitch `m_o g l_x / kp` (rad) | initial pitch peak (rad) | pitch bias before its doublet (rad) | proportional-only roll `m_o g l_y / kp` (rad) | steady roll, pitch, yaw bias at {LONG_WINDOW} s (rad) |\n|---|---|---|---|---|---|"
    );
    for s in &study.scenarios {
        let m = s.equations();
        let bias = m.doublet(Axis::Pitch).map_or("-".to_owned(), |d| format!("{:+.2e}", d.bias));
        let steady = s.equations_long().steady_attitude;
        let _ = writeln!(
            w,
            "| {} | {:.4} | {:.4} | {bias} | {:.4} | {:+.1e}, {:+.1e}, {:+.1e} |",
            s.name,
            s.proportional_only.pitch,
            m.pitch_initial_peak,
            s.proportional_only.roll,
            steady[0],
            steady[1],
            steady[2]
        );
    }
}

/// How far each engine's run is from the equation model's.
fn agreement(w: &mut String, study: &ClaimsStudy) {
    let _ = writeln!(w, "\n## Agreement of the engines with the equation model\n");
    let _ = writeln!(
        w,
        "Largest differences of each engine run from the equation model's run of the same scenario \
         and length; \"metrics\" says whether every metric above lies within the bound those \
         differences imply.\n\n\
         | scenario | model | run (s) | attitude (rad) | z (m) | x, y (m) | metrics |\n|---|---|---|---|---|---|---|"
    );
    for s in &study.scenarios {
        for (window, models) in [(PAPER_WINDOW, &s.paper), (LONG_WINDOW, &s.long)] {
            for m in models.iter().skip(1) {
                let d = m.differences.expect("engines have differences");
                let metrics = match &m.agreement {
                    Ok(()) => "within".to_owned(),
                    Err(e) => format!("outside: {e}"),
                };
                let _ = writeln!(
                    w,
                    "| {} | {} | {window} | {:.1e} | {:.1e} | {:.1e} | {metrics} |",
                    s.name,
                    m.model.name(),
                    d.max_angle(),
                    d.z,
                    d.xy
                );
            }
        }
    }
}

/// The claims' readings and verdicts.
fn verdicts(w: &mut String, study: &ClaimsStudy) {
    let _ = writeln!(
        w,
        "\n## Verdicts\n\n\
         Readings of the claims' words (named constants in `crates/control-studies/src/claims/study.rs`): \"the same response\" is no \
         difference above {:.0} % of what is commanded; \"tracks the doublets\" is every half reaching \
         {:.0} % of its amplitude with the right sign; \"removes steady-state error\" is a signed mean \
         error below {:.0} % of the offset a proportional-only loop would keep.\n",
        100.0 * SAME_RESPONSE_FRACTION,
        100.0 * TRACKING_REACHED,
        100.0 * REMOVED_FRACTION
    );
    for v in study.verdicts() {
        let _ = writeln!(
            w,
            "{}. **{} {}.** {}\n",
            v.claim,
            v.statement,
            if v.holds { "Holds" } else { "Does not hold" },
            v.evidence
        );
    }
}
