//! The one place where the core's findings become sentences: the verdict's
//! reasons and window (for the terminal, `report.md` and `verdict.json`
//! alike) and the lines a study prints. The verdict and the study return
//! data ([`Finding`], [`WindowCut`], [`ScreenCheck`]); only this module
//! words them.

use quadcog_controller::Clamp;
use quadcog_flights::{ScreenCheck, Study};
use quadcog_harness::RunError;
use quadcog_harness::pilot::{ClampDeparture, Departures};
use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;
use quadcog_verdict::{
    AMPLIFICATION_AGREEMENT, ExpansionBreak, Finding, MAX_AMPLIFICATION, MIN_BREAK_AMPLIFICATION,
    MIN_JUDGED_TICKS, Outcome, WindowCut,
};
use quadcog_verdict::{Convergence, LADDER, ORDER_BAND, RICHARDSON_GAIN};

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
        Finding::NothingToJudge => "nothing to judge: the window ends at the first tick".to_owned(),
        Finding::BeforeExcitation { window_end, excitation } => format!(
            "nothing to judge: the window ends at t = {window_end:.3} s, before the scenario's first excitation \
             at t = {excitation:.3} s (only the vehicle at rest was judged)"
        ),
        Finding::TooShort { window_end, excitation } => format!(
            "too little to judge: the window ends at t = {window_end:.3} s, fewer than {MIN_JUDGED_TICKS} \
             controller periods after the scenario's first excitation at t = {excitation:.3} s"
        ),
        Finding::Diverged { t } => format!(
            "{model}'s run ended at t = {t:.3} s, inside the judged window, before the equation model's: it went \
             {} times past the scenario's divergence limits or stopped being finite",
            quadcog_harness::FOLLOWER_LIMIT_FACTOR
        ),
        Finding::BreaksEarly(b) => format!(
            "{}; the flow had amplified perturbations only {:.3e} times there (fewer than \
             {MIN_BREAK_AMPLIFICATION}): {model}'s own steps break the expansion, not the flight",
            expansion_break(b),
            b.amplification
        ),
        Finding::FlowsDiffer { t, reference, engine } => format!(
            "the flows differ: at t = {t:.3} s the equation model amplifies a perturbation {reference:.3e} times, \
             {model} {engine:.3e} times (more than {AMPLIFICATION_AGREEMENT}x apart)"
        ),
    }
}

/// Where a model's error expansion breaks, in words.
pub fn expansion_break(b: &ExpansionBreak) -> String {
    format!(
        "not asymptotic after t = {:.3} s: {}'s error estimate shrank {:.3}x from dt/1..dt/4 to dt/2..dt/8 \
         (asymptotic {:.0}x..{:.0}x), judged up to it",
        b.t, b.channel, b.shrink, b.accepted.0, b.accepted.1
    )
}

/// Why the judged window ends before the run (`None` when it does not).
pub fn window(cut: &WindowCut) -> Option<String> {
    match *cut {
        WindowCut::Full => None,
        WindowCut::ReferenceDivergence { t } => Some(format!(
            "the scenario diverges: the equation model (the pilot) left its divergence limits at t = {t:.3} s, \
             where every run stops; judged up to the tick before"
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
            if let Some(reason) = window(&v.window) {
                // The first run to leave the limits, and how many did.
                let first = study.diverged.iter().min_by(|a, b| {
                    let t = |e: &RunError| match e {
                        RunError::Diverged { time, .. }
                        | RunError::Engine { time, .. }
                        | RunError::Controller { time, .. } => *time,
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
            if v.clamped_ticks > 0 {
                out.push((v.verdict, pilot_clamps(v.clamped_ticks)));
            }
            if v.reference_refinement > 1 {
                out.push((v.verdict, reference_refined(v.reference_refinement)));
            }
            if let Some(line) = departures_line(&v.departures) {
                out.push((v.verdict, line));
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
                // A break that decided nothing more is said after the finding.
                let breaks = m
                    .breaks
                    .filter(|_| m.rule != quadcog_verdict::Rule::Expansion)
                    .map_or(String::new(), |b| format!("; {}", expansion_break(&b)));
                out.push((
                    m.outcome,
                    format!(
                        "{} vs equations over dt/1..dt/{}: {} (observed orders {}){breaks}",
                        m.model,
                        1u32 << (m.engine_dt.len() - 1),
                        finding(&m.finding, m.model),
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

/// The controller `scenario` flies, as the tables say it: its kind and
/// its mixer (`pid (paper mixer)`).
pub fn controller(scenario: &Scenario) -> String {
    format!("{} ({} mixer)", scenario.law().name(), scenario.mixer().kind().name())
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

/// The pilot's clamps, for the terminal and `report.md`.
pub fn pilot_clamps(ticks: usize) -> String {
    format!(
        "the equation model (the pilot) held a motor at a voltage limit on {ticks} tick(s); every run applied its \
         clamp decisions"
    )
}

/// The reference flown finer than the pilot, for the terminal and
/// `report.md`.
pub fn reference_refined(refinement: u32) -> String {
    format!(
        "the engines were judged against the equation model at {refinement} times its steps (under the pilot's \
         decisions): at its own its error would have taken more than {} of a band",
        quadcog_verdict::REFERENCE_SHARE
    )
}

/// Where a run's own clamp decision would have differed from the pilot's
/// it applied: "welded dt/2 would not have clamped motor 4 at t = 9.113 s
/// (2.1e-7 V inside its upper limit)".
pub fn clamp_departure(run: &str, d: &ClampDeparture) -> String {
    let side = |c: Clamp| if c == Clamp::Low { "lower" } else { "upper" };
    match (d.applied, d.own) {
        (applied, Clamp::Free) => format!(
            "{run} would not have clamped motor {} at t = {:.3} s ({:.2e} V inside its {} limit)",
            d.motor,
            d.t,
            d.volts,
            side(applied)
        ),
        (Clamp::Free, own) => format!(
            "{run} would have clamped motor {} at t = {:.3} s ({:.2e} V past its {} limit)",
            d.motor,
            d.t,
            d.volts,
            side(own)
        ),
        (applied, own) => format!(
            "{run} would have clamped motor {} at its {} limit at t = {:.3} s, not its {}",
            d.motor,
            side(own),
            d.t,
            side(applied)
        ),
    }
}

/// One run's departures from the pilot, in words.
pub fn departures(d: &Departures) -> String {
    let mut parts = Vec::new();
    if let Some(first) = &d.first {
        let more = if d.clamps > 1 { format!(" and {} more", d.clamps - 1) } else { String::new() };
        parts.push(format!("{}{more}", clamp_departure(&d.run, first)));
        if let Some(far) = d.farthest.filter(|f| d.clamps > 1 && f != first) {
            parts.push(format!("farthest: {}", clamp_departure(&d.run, &far)));
        }
    }
    if let Some(l) = &d.limits {
        parts.push(format!(
            "{} would have left the limits at t = {:.3} s ({} {:.6} against {:.6})",
            d.run, l.t, l.quantity, l.value, l.limit
        ));
    }
    parts.join("; ")
}

/// The line a study prints about the runs whose own decisions would have
/// differed from the pilot's (`None` when none would have).
pub fn departures_line(all: &[Departures]) -> Option<String> {
    let departed: Vec<&Departures> = all.iter().filter(|d| !d.none()).collect();
    let first = departed.first()?;
    let others =
        if departed.len() > 1 { format!("; {} more run(s) too", departed.len() - 1) } else { String::new() };
    Some(format!(
        "information, not a rule: {} of the verdict's runs would have decided otherwise on their own ({}{others})",
        departed.len(),
        departures(first)
    ))
}

/// Everything in `c` that fails the three-step convergence table's
/// criteria (orders in the band, Richardson's gain), in words.
pub fn convergence_failures(c: &Convergence) -> Vec<String> {
    let groups = ["angles", "z", "x, y"];
    let mut out = Vec::new();
    for (pair, orders) in c.orders().iter().enumerate() {
        for (g, o) in groups.iter().zip(orders) {
            if !ORDER_BAND.contains(o) {
                out.push(format!(
                    "{}: observed order {o:.3} of {g} between dt/{} and dt/{} is outside [{}, {}]",
                    c.model.name(),
                    LADDER[pair],
                    LADDER[pair + 1],
                    ORDER_BAND.start(),
                    ORDER_BAND.end()
                ));
            }
        }
    }
    for (g, gain) in groups.iter().zip(c.richardson_gains()) {
        if gain.is_nan() || gain < RICHARDSON_GAIN {
            out.push(format!(
                "{}: Richardson extrapolation of {g} is only {gain:.2}x closer than x(dt/2) (need {RICHARDSON_GAIN}x)",
                c.model.name()
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadcog_harness::Channel;

    /// The findings' words say what the data says: the channel, the time
    /// and the size of a band failure; the orders off; the window's cause.
    #[test]
    fn findings_are_worded_with_their_numbers() {
        let m = quadcog_models::COMPOUND;
        let band = Finding::OutsideBand { channel: Channel::Z, extrapolated: 2e-6, t: 0.001, band: 1e-6 };
        let text = finding(&band, m);
        assert!(
            text.contains("z:") && text.contains("at t = 0.001 s") && text.contains("exceeds its band"),
            "{text}"
        );
        assert!(text.contains("(2.0x)"), "{text}");
        let order =
            Finding::NotAsymptotic { finest: 4, off: vec![(Channel::Phi, 0.5)], accepted: (0.7, 1.3) };
        let text = finding(&order, m);
        assert!(text.contains("order 0.500") && text.contains("dt/4"), "{text}");
        let diverged = finding(&Finding::Diverged { t: 1.5 }, m);
        assert!(diverged.starts_with("compound's run ended at t = 1.500 s"), "{diverged}");
        let flows = finding(&Finding::FlowsDiffer { t: 0.5, reference: 1e4, engine: 1e6 }, m);
        assert!(flows.contains("the flows differ") && flows.contains("compound 1.000e6 times"), "{flows}");
        assert_eq!(window(&WindowCut::Full), None);
        let horizon = window(&WindowCut::Horizon { t: 0.92 }).expect("a cut window");
        assert!(horizon.starts_with("chaotic after t = 0.920 s"), "{horizon}");
    }
}
