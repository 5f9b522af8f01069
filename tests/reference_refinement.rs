//! The reference's own error never decides (docs/cross-validation.md, "The
//! reference flown finer"): an engine more accurate than the reference is
//! judged on its own error, not on the reference's.
//!
//! The engine here is the equation model's own RK4 at four times its
//! steps, registered as an engine of order 4 (its refinement doubles the
//! steps again): a fourth-order engine that agrees with the reference's
//! physics exactly, as MuJoCo at RK4 does, and whose error is 256 times
//! smaller than the reference's at its own steps. Judged against the pilot
//! itself, its band is the reference's error estimate and `|R - y|` is the
//! reference's actual error: a ratio near 1 with no margin. With the
//! reference flown finer, the ratio is the engine's own, and a slip of
//! 1e-6 in it still FAILs.

use std::num::NonZeroU32;
use std::sync::Arc;

use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_flights::{Depth, Flights, RunKey, judge_lookup, verdict_runs, worst_steps};
use quadcog_input::FieldError;
use quadcog_mutants::Slip;
use quadcog_registry::{EngineDef, EngineStep, Model, ModelKind, Registry, SectionContext, Tolerance};
use quadcog_scenario::Scenario;
use quadcog_vehicle::{Vehicle, VehiclePlant};
use quadcog_verdict::{Outcome, REFERENCE_SHARE, Rule};

/// The reference's RK4 steps a controller period are multiplied by in the
/// engine at its own step.
const FINER: u32 = 4;

/// The scenario judged: every effect on, where the reference's RK4 error
/// is largest of the shipped scenarios (MuJoCo's band there was 99 % the
/// reference's error estimate).
const SCENARIO: &str = "all-effects-lateral-0.2kg";

/// Seconds of it judged: the altitude step at 1 s, the roll doublet from
/// 3 s and the gusts from 4 s are inside.
const SECONDS: f64 = 6.0;

/// The ratio `|R - y| / band` below which the engine's own error, not the
/// reference's, is what was judged: the asymptotic ratio of a fourth-order
/// engine is `1 / (31 x 1.25) = 0.026` (its extrapolation's error is a
/// 31st of `|R - R'|` for a fifth-order remainder); half the band leaves
/// room for the floor and an imperfect remainder, and sits far under the
/// ratio against the pilot itself (about 1).
const OWN_ERROR_RATIO: f64 = 0.5;

/// The equation model at `FINER` times its RK4 steps, as an engine.
struct Rk4Finer;

impl Model for Rk4Finer {
    type Settings = ();
    fn name(&self) -> &'static str {
        "rk4-finer"
    }
    fn engine(&self) -> Option<EngineDef<()>> {
        let screen = Tolerance { angles: 1e-6, z: 1e-6, xy_relative: 1e-6 };
        Some(EngineDef {
            order: 4.0,
            screen,
            step: |_, r| EngineStep { dt: 1e-3 / f64::from(FINER * r.get()), substeps: 1 },
        })
    }
    fn default_settings(&self) {}
    fn parse_settings(&self, _: &toml::Value, _: &SectionContext<'_>) -> Result<(), FieldError> {
        Ok(())
    }
    fn build(&self, vehicle: &Vehicle, _: &(), refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        let steps = NonZeroU32::new(FINER * refinement.get()).expect("positive");
        Box::new(EquationModel::new(vehicle, EquationOptions::default().with_rk4_steps(steps)))
    }
}

fn scenario() -> (Scenario, ModelKind) {
    let mut registry = quadcog_models::builtin();
    let engine = registry.register(Rk4Finer).expect("a new name");
    let registry: Registry = registry.flying(&["rk4-finer"]).expect("registered");
    let scenario = Scenario::resolve_in(SCENARIO, &Arc::new(registry))
        .expect("shipped")
        .with_duration(SECONDS)
        .expect("shorter");
    (scenario, engine)
}

#[test]
fn an_engine_more_accurate_than_the_reference_is_judged_on_its_own_error() {
    let (scenario, engine) = scenario();
    let mut flights = Flights::fly(&scenario, &verdict_runs(scenario.registry()), &|_, _| {});
    // Against the pilot itself: the reference's error is all the band.
    let against_pilot = judge_lookup(&scenario, &|k| flights.get(k));
    assert_eq!(against_pilot.reference_refinement, 1);
    let share = against_pilot.reference_share();
    let worst = |v: &quadcog_verdict::Verdict| {
        v.models
            .iter()
            .find(|m| m.model == engine)
            .expect("judged")
            .channels
            .iter()
            .map(|c| c.ratio())
            .fold(0.0, f64::max)
    };
    println!("against the pilot: share {share:.3e}, worst {:.3}", worst(&against_pilot));
    assert!(share > 1.0, "the reference's error is most of the band: {share}");
    assert!(
        worst(&against_pilot) > OWN_ERROR_RATIO,
        "the reference's error decides: {}",
        worst(&against_pilot)
    );
    // Refined: the reference flies finer until its share is small.
    let v = flights.refined_verdict(&scenario, 3, &|_, _| {});
    println!(
        "refined: x{}, share {:.3e}, worst {:.3}",
        v.reference_refinement,
        v.reference_share(),
        worst(&v)
    );
    assert!(v.reference_refinement > 1);
    assert!(v.reference_share() <= REFERENCE_SHARE, "share {}", v.reference_share());
    assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models.iter().map(|m| &m.finding).collect::<Vec<_>>());
    assert!(worst(&v) < OWN_ERROR_RATIO, "the engine's own error: {}", worst(&v));
    // Every run flown, the reference's refinements included, within the
    // budget counted before the study (what `--max-steps` refuses past).
    let flown: f64 = flights
        .runs
        .iter()
        .map(|f| match f.key {
            RunKey::Model { model, refinement } => scenario.flight_steps(model) * f64::from(refinement.get()),
            RunKey::Twin(model) | RunKey::EngineTwin(model) => scenario.flight_steps(model),
        })
        .sum();
    let budget = worst_steps(&scenario, Depth::Verdict { max_levels: 3 });
    assert!(flown <= budget, "flew {flown} steps, counted {budget}");
    // docs/cross-validation.md says these numbers: the page holds what
    // this test measures.
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cross-validation.md"))
        .expect("docs/cross-validation.md");
    let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
    for said in [
        format!(
            "the reference's share is {share:.2} and the engine's worst ratio {:.3};",
            worst(&against_pilot)
        ),
        format!(
            "refined ({} times) the share is {:.3} and the worst ratio {:.3},",
            v.reference_refinement,
            v.reference_share(),
            worst(&v)
        ),
    ] {
        assert!(page.contains(&said), "docs/cross-validation.md does not say: {said}");
    }
    // A slip of 1e-6 in the engine FAILs by the band against the refined
    // reference.
    let slip = Slip { model: engine, path: "part.centre.inertia.0".into(), factor: 1.0 + 1e-6 };
    let slipped = slip.apply(&scenario).expect("a slippable number");
    let v = flights.slipped(&slipped, engine).refined_verdict(&slipped, 3, &|_, _| {});
    let m = v.models.iter().find(|m| m.model == engine).expect("judged");
    assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{:?}", m.finding);
}
