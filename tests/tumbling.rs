//! Flights through pi (docs/cross-validation.md, "Flights through pi"): a
//! deliberate roll flip and a roll-over after the motors saturate
//! (`fixtures/tumbling/`), judged as `quadcog compare` judges them. The
//! built-in engines PASS them over the whole run or up to the named
//! horizon, and a slip of 1e-5 in an engine's copy of the vehicle FAILs by
//! the band.
//!
//! Before the pilot decided the branch of the controller's angle errors,
//! the roll-over FAILed both engines (compound 84.6x, welded 124.7x its
//! band): runs that sensed roll just short of and just past pi at one tick
//! took roll errors 2 pi apart, an h-independent step in the PID's
//! integrator that no refinement removes.

use std::path::Path;

use quadcog_flights::{Flights, verdict_runs};
use quadcog_mutants::Slip;
use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;
use quadcog_verdict::{DEFAULT_MAX_LEVELS, Outcome, Rule, Verdict, WindowCut};

/// The factor a slip multiplies a number of one engine's copy by: the
/// issue's 1e-5, a hundred times the smallest slip the verdict catches on
/// the shipped scenarios (docs/cross-validation.md).
const SLIP: f64 = 1.0 + 1e-5;

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/tumbling").join(format!("{name}.toml"));
    quadcog_models::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The verdict as `quadcog compare` flies it, and the flights (to fly a
/// slipped copy from).
fn judged(scenario: &Scenario) -> (Verdict, Flights) {
    let mut flights = Flights::fly(scenario, &verdict_runs(scenario.registry()), &|_, _| {});
    let v = flights.refined_verdict(scenario, DEFAULT_MAX_LEVELS, &|_, _| {});
    (v, flights)
}

/// The ticks at which the pilot's sensed roll jumps across the cut at pi.
fn roll_wraps(flights: &Flights, scenario: &Scenario) -> Vec<usize> {
    let pilot = flights.get(&quadcog_flights::RunKey::pilot(scenario.registry())).expect("the pilot flew");
    pilot
        .samples
        .windows(2)
        .enumerate()
        .filter(|(_, w)| (w[1].phi - w[0].phi).abs() > 3.0)
        .map(|(k, _)| k + 1)
        .collect()
}

/// The page writes a ratio of a thousand or more in scientific notation.
const SCIENTIFIC_FROM: f64 = 1e3;

/// The flight's row of docs/cross-validation.md's table: the window, each
/// built-in engine's outcome with its worst `|R - y| / band` and column,
/// and the reference's refinement, as measured here.
fn doc_row(name: &str, v: &Verdict) -> String {
    let number = |x: f64| if x >= SCIENTIFIC_FROM { format!("{x:.2e}") } else { format!("{x:.2}") };
    let window = match v.window {
        WindowCut::Full => format!("whole run ({:.3} s)", v.duration_s),
        WindowCut::Horizon { .. } => {
            format!("to the horizon, {:.3} s of {:.3}", v.judged_until_s, v.duration_s)
        }
        WindowCut::ReferenceDivergence { t } => format!("to the reference's divergence at {t:.3} s"),
    };
    let cell = |model: ModelKind| {
        let m = v.models.iter().find(|m| m.model == model).expect("judged");
        let worst = m.channels.iter().max_by(|a, b| a.ratio().total_cmp(&b.ratio())).expect("16 columns");
        format!("{} {:.3} ({})", m.outcome.label(), worst.ratio(), worst.channel.name())
    };
    format!(
        "| {name} | {window}, amplification {} | {} | {} | {} x its steps |",
        number(v.amplification),
        cell(quadcog_models::COMPOUND),
        cell(quadcog_models::WELDED),
        v.reference_refinement
    )
}

/// docs/cross-validation.md holds the flight's row as measured.
fn the_page_holds(name: &str, v: &Verdict) {
    let page =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cross-validation.md"))
            .expect("the page");
    let row = doc_row(name, v);
    assert!(
        page.contains(&row),
        "docs/cross-validation.md, \"Flights through pi\": put this row in its table:\n{row}"
    );
}

fn every_model_passes(v: &Verdict) {
    for m in &v.models {
        assert_eq!(m.outcome, Outcome::Pass, "{}: {:?}", m.model, m.finding);
    }
}

/// A slip of `path` in `model`'s copy FAILs that model by the band.
fn slip_fails(scenario: &Scenario, flights: &Flights, model: ModelKind, path: &str) {
    let slip = Slip { model, path: path.into(), factor: SLIP };
    let slipped = slip.apply(scenario).expect("a slippable number");
    let v = flights.slipped(&slipped, model).refined_verdict(&slipped, DEFAULT_MAX_LEVELS, &|_, _| {});
    let m = v.models.iter().find(|m| m.model == model).expect("judged");
    assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{model} {path}: {:?}", m.finding);
}

#[test]
fn a_roll_flip_passes_over_the_whole_run_and_its_slip_fails() {
    let s = scenario("roll-flip");
    let (v, flights) = judged(&s);
    let wraps = roll_wraps(&flights, &s);
    assert!(!wraps.is_empty(), "the flip turns through pi");
    assert!(v.clamped_ticks > 0, "the motors saturate during the flip");
    every_model_passes(&v);
    assert_eq!(v.window, WindowCut::Full, "judged over the whole run");
    the_page_holds("roll-flip", &v);
    slip_fails(&s, &flights, quadcog_models::COMPOUND, "payload.mass");
}

#[test]
fn a_roll_over_after_saturation_passes_up_to_its_horizon_and_its_slip_fails() {
    let s = scenario("roll-over-saturated");
    let (v, flights) = judged(&s);
    let wraps = roll_wraps(&flights, &s);
    let first_clamp = flights
        .get(&quadcog_flights::RunKey::pilot(s.registry()))
        .expect("the pilot flew")
        .commands
        .iter()
        .position(|c| c.clamps.iter().any(|&m| m != quadcog_controller::Clamp::Free))
        .expect("the motors saturate");
    assert!(
        wraps.len() >= 3 && first_clamp < wraps[0],
        "clamped from {first_clamp}, through pi at {wraps:?}"
    );
    every_model_passes(&v);
    assert!(matches!(v.window, WindowCut::Horizon { .. }), "{:?}", v.window);
    assert!(
        wraps.iter().filter(|&&k| (k as f64) * s.ts() < v.judged_until_s).count() >= 3,
        "the judged window holds the turns through pi: {wraps:?} before {} s",
        v.judged_until_s
    );
    the_page_holds("roll-over-saturated", &v);
    slip_fails(&s, &flights, quadcog_models::WELDED, "payload.mass");
}
