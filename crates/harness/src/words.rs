//! The one place where the core's findings become sentences: the verdict's
//! reasons and window (for the terminal, `report.md` and `verdict.json`
//! alike) and the lines a study prints. The verdict and the study return
//! data ([`Finding`], [`WindowCut`], [`ScreenCheck`]); only this module
//! words them.

use crate::Scenario;
use crate::registry::ModelKind;
use crate::run::RunError;
use crate::study::{ScreenCheck, Study};
use crate::verdict::{
    AMPLIFICATION_AGREEMENT, Finding, MAX_AMPLIFICATION, MAX_TIE_LEAN, MIN_JUDGED_TICKS, Outcome, WindowCut,
};

/// Why one engine model's verdict is what it is.
pub fn finding(f: &Finding, model: ModelKind) -> String {
    match f {
        Finding::Inside => "every column inside its band".to_owned(),
        Finding::OutsideBand { channel, extrapolated, t, band } => format!(
            "{channel}: extrapolated difference {extrapolated:.3e} {} at t = {t:.3} s exceeds its band {band:.3e} \
             ({:.1}x)",
            channel.unit(),
            extrapolated / band
        ),
        Finding::NotAsymptotic { finest, off, accepted } => {
            let off: Vec<String> = off.iter().map(|(c, p)| format!("{c} order {p:.3}")).collect();
            format!(
                "not in the asymptotic range at dt/{finest}: {} (accepted {}..{})",
                off.join(", "),
                accepted.0,
                accepted.1
            )
        }
        Finding::LeansOnTies { channel, extrapolated, t, base, allowance } => format!(
            "{channel}: extrapolated difference {extrapolated:.3e} {unit} at t = {t:.3} s is {:.1}x its convergence \
             band {base:.3e}, inside only by the clamp ties' allowance {allowance:.3e} {unit} (more than \
             {MAX_TIE_LEAN} convergence band of it: the ties, not convergence, would make the PASS)",
            extrapolated / base,
            unit = channel.unit(),
        ),
        Finding::NothingToJudge => "nothing to judge: the window ends at the first tick".to_owned(),
        Finding::BeforeExcitation { window_end, excitation } => format!(
            "nothing to judge: the window ends at t = {window_end:.3} s, before the scenario's first excitation \
             at t = {excitation:.3} s (only the vehicle at rest was judged)"
        ),
        Finding::TooShort { window_end, excitation } => format!(
            "too little to judge: the window ends at t = {window_end:.3} s, fewer than {MIN_JUDGED_TICKS} \
             controller periods after the scenario's first excitation at t = {excitation:.3} s"
        ),
        Finding::ClampDiffers { motor, t, distance, margin } => format!(
            "motor {motor}'s clamp decision at t = {t:.3} s differs from the equation model's, whose unclamped \
             command there is {distance:.3e} V from the limit, beyond the tie margin {margin:.3e} V (refining \
             {model} could not move it across)"
        ),
        Finding::Diverged { t } => format!(
            "{model} left the scenario's divergence limits at t = {t:.3} s, inside the judged window, where the \
             equation model did not"
        ),
        Finding::FlowsDiffer { t, reference, engine } => format!(
            "the flows differ: at t = {t:.3} s the equation model amplifies a perturbation {reference:.3e} times, \
             {model} {engine:.3e} times (more than {AMPLIFICATION_AGREEMENT}x apart)"
        ),
    }
}

/// Why the judged window ends before the run (`None` when it does not).
pub fn window(cut: &WindowCut) -> Option<String> {
    match *cut {
        WindowCut::Full => None,
        WindowCut::ReferenceDivergence { t } => Some(format!(
            "the scenario diverges: the equation model left its divergence limits at t = {t:.3} s; judged up to \
             the tick before"
        )),
        WindowCut::LimitTie { t } => Some(format!(
            "a limit tie: an engine model left the scenario's divergence limits at t = {t:.3} s where the equation \
             model, still inside, was within the engine's level-to-level spread of a limit; judged up to the tick \
             before"
        )),
        WindowCut::Horizon { t } => Some(format!(
            "chaotic after t = {t:.3} s (perturbations amplified more than {MAX_AMPLIFICATION:e} times): judged up to it"
        )),
    }
}

/// One check of the quick screen.
pub fn screen_check(c: &ScreenCheck) -> String {
    format!(
        "screen: {} vs equations, {}: {:.3e} {} (screening tolerance {:.1e})",
        c.model, c.group, c.value, c.unit, c.bound
    )
}

/// The lines a person reads of a study, as (outcome, line): the verdict of
/// each engine model, or the screen's lines.
pub fn study_lines(study: &Study) -> Vec<(Outcome, String)> {
    let mut out: Vec<(Outcome, String)> = Vec::new();
    match &study.verdict {
        None => {
            out.extend(study.diverged.iter().map(|e| (Outcome::Fail, format!("run stopped early: {e}"))));
            out.extend(
                study
                    .screen()
                    .iter()
                    .map(|c| (if c.passed() { Outcome::Pass } else { Outcome::Fail }, screen_check(c))),
            );
            out.push((
                Outcome::Pass,
                "this was the quick screen (fixed tolerances at one engine step), not the verdict".to_owned(),
            ));
        }
        Some(v) => {
            if let Some(reason) = &v.window_reason {
                // The first run to leave the limits, and how many did.
                let first = study.diverged.iter().min_by(|a, b| {
                    let t = |e: &RunError| match e {
                        RunError::Diverged { time, .. } => *time,
                    };
                    t(a).total_cmp(&t(b))
                });
                let which = first.map_or(String::new(), |e| {
                    format!(
                        " (first: {e}; {} of {} runs stopped early)",
                        study.diverged.len(),
                        study.timings.len()
                    )
                });
                out.push((
                    v.verdict,
                    format!(
                        "up to t = {:.3} of {:.3} s ({}): {reason}{which}",
                        v.judged_until_s,
                        v.duration_s,
                        v.window.cause()
                    ),
                ));
            }
            if let Some(tie) = &v.first_clamp_tie {
                out.push((v.verdict, clamp_ties(v.clamp_ties, tie)));
            }
            for m in &v.models {
                let orders: Vec<String> = m
                    .channels
                    .iter()
                    .filter_map(|c| c.order)
                    .map(|p| format!("{p:.3}"))
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect();
                out.push((
                    m.outcome,
                    format!(
                        "{} vs equations over dt/1..dt/{}: {} (observed orders {})",
                        m.model,
                        1u32 << (m.engine_dt.len() - 1),
                        m.reason,
                        if orders.is_empty() {
                            "none above the floor".to_owned()
                        } else {
                            format!("{}..{}", orders[0], orders[orders.len() - 1])
                        }
                    ),
                ));
            }
        }
    }
    out
}

/// Each effect of `scenario` beyond the paper with its numbers, for
/// `report.md`: empty for the paper's plant.
pub fn effects(scenario: &Scenario) -> Vec<String> {
    let mut out = Vec::new();
    let vehicle = scenario.vehicle();
    if let Some(tau) = vehicle.motor_time_constant() {
        out.push(format!(
            "motor lag, time constant {tau} s (the F columns are the thrust acting, the verdict's clamp record \
             the command)"
        ));
    }
    if let Some(a) = vehicle.aero() {
        if a.has_rotor_drag() {
            out.push(format!("rotor drag k_r = {} s/m at each propeller joint", a.rotor_drag));
        }
        if a.has_body_drag() {
            let (d, c) = (a.drag_area, a.p_OCp_B);
            out.push(format!(
                "body drag Cd A = ({}, {}, {}) m^2 at the centre of pressure ({}, {}, {}) m from O, air {} kg/m^3",
                d.x, d.y, d.z, c.x, c.y, c.z, a.air_density
            ));
        }
    }
    let wind = scenario.wind();
    if !wind.is_still() {
        let w = wind.steady_G();
        let ts = scenario.ts();
        let gusts: Vec<String> = wind
            .gusts()
            .iter()
            .map(|g| {
                let (t, width) = (g.start as f64 * ts, g.width as f64 * ts);
                format!("({}, {}, {}) m/s from {t} s for {width} s", g.v_G.x, g.v_G.y, g.v_G.z)
            })
            .collect();
        let gusts = if gusts.is_empty() { String::new() } else { format!(", gusts {}", gusts.join(", ")) };
        out.push(format!("wind ({}, {}, {}) m/s in {{G}}{gusts}", w.x, w.y, w.z));
    }
    out
}

/// The clamp ties a verdict judged across.
pub fn clamp_ties(count: usize, first: &crate::verdict::WindowTie) -> String {
    format!(
        "judged across {count} clamp tie(s) (first: motor {} at t = {:.3} s, the equation model's unclamped command \
         {:.3e} V from its limit, within the tie margin {:.3e} V), each band widened by what its tie can inject",
        first.motor, first.t, first.distance, first.margin
    )
}
