use super::*;

/// Bisection's resolution and the tails' rounding.
const BOUND_TOLERANCE: f64 = 1e-9;
/// Half the last printed digit of a seven-digit reference value.
const PRINTED: f64 = 1e-6;

#[test]
fn clopper_pearson_meets_its_closed_forms_and_a_published_value() {
    // k = 0: upper = 1 - (alpha/2)^(1/n); k = n: lower = (alpha/2)^(1/n).
    for n in [1u64, 10, 300, 1000] {
        let (lo, hi) = clopper_pearson(0, n, 0.95);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - 0.025f64.powf(1.0 / n as f64))).abs() < BOUND_TOLERANCE, "{n}: {hi}");
        let (lo, hi) = clopper_pearson(n, n, 0.95);
        assert_eq!(hi, 1.0);
        assert!((lo - 0.025f64.powf(1.0 / n as f64)).abs() < BOUND_TOLERANCE, "{n}: {lo}");
    }
    // 5 of 20 at 95 %, as R's binom.test prints it (seven digits).
    let (lo, hi) = clopper_pearson(5, 20, 0.95);
    assert!((lo - 0.086_571_5).abs() < PRINTED && (hi - 0.491_045_9).abs() < PRINTED, "{lo} {hi}");
}

use quadcog_multibody::{Assembly, MultibodyOptions, Rapier};
use quadcog_registry::{EngineDef, Flight, Model, SectionContext};

/// The compound assembly, refusing payload events: what an outside
/// engine without them is to a campaign.
struct Eventless;

impl Model for Eventless {
    type Settings = MultibodyOptions;
    fn name(&self) -> &'static str {
        "eventless"
    }
    fn engine(&self) -> Option<EngineDef<MultibodyOptions>> {
        Rapier(Assembly::Compound).engine()
    }
    fn default_settings(&self) -> MultibodyOptions {
        Rapier(Assembly::Compound).default_settings()
    }
    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<MultibodyOptions, quadcog_input::FieldError> {
        Rapier(Assembly::Compound).parse_settings(section, cx)
    }
    fn refusal(&self, _: &MultibodyOptions, flight: &Flight<'_>) -> Option<String> {
        flight.events.then(|| "eventless cannot fly payload events".to_owned())
    }
    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &MultibodyOptions,
        refinement: std::num::NonZeroU32,
    ) -> Box<dyn quadcog_vehicle::VehiclePlant + Send> {
        Rapier(Assembly::Compound).build(vehicle, settings, refinement)
    }
}

/// A model that cannot fly a case is never its slip's model, and is
/// where it can; the drawn numbers are the same whatever the models.
#[test]
fn the_slip_is_drawn_among_the_models_that_fly_the_case() {
    let builtin = Arc::new(quadcog_models::builtin());
    let mut r = quadcog_models::builtin();
    let eventless = r.register(Eventless).unwrap();
    let r = Arc::new(r);
    let mut slipped_where_it_flies = 0;
    for id in 0..60 {
        let case = draw(3, id, &r);
        let refusals = case.refusals(3, &r);
        if case.event.is_some() {
            assert_eq!(refusals.len(), 1, "case {id}: {refusals:?}");
            assert_ne!(case.slip_model, eventless, "case {id} has an event");
        } else {
            assert!(refusals.is_empty(), "case {id}: {refusals:?}");
            slipped_where_it_flies += usize::from(case.slip_model == eventless);
        }
        let b = draw(3, id, &builtin);
        assert_eq!(Case { slip_model: b.slip_model, slip_number: b.slip_number, ..case }, b, "case {id}");
    }
    assert!(slipped_where_it_flies > 0, "the model is drawn where it can fly");
}

#[test]
fn a_case_is_drawn_alone_the_same_and_unlike_its_neighbours() {
    let r = Arc::new(quadcog_models::builtin());
    assert_eq!(draw(7, 12, &r), draw(7, 12, &r));
    assert_ne!(draw(7, 12, &r), Case { id: 12, ..draw(7, 13, &r) });
    assert_ne!(draw(7, 12, &r), Case { id: 12, ..draw(8, 12, &r) });
    // Every drawn case of each envelope is a valid scenario whose file
    // form parses back to the same numbers, and each of its visible
    // numbers names a number of its vehicle.
    for envelope in Envelope::ALL {
        for id in 0..40 {
            let case = draw_in(envelope, 3, id, &r);
            let s = case.scenario(3, &r).unwrap_or_else(|e| panic!("{envelope:?} case {id}: {e}"));
            assert_eq!(s.ts(), case.ts);
            let numbers = visible_numbers_in(envelope, &s);
            assert!(!numbers.is_empty());
            for n in 0..numbers.len() {
                let slip = Case { slip_number: n, ..case.clone() }.slip(&s, DEFAULT_SLIP);
                slip.apply(&s).unwrap_or_else(|e| panic!("{envelope:?} case {id}: {}: {e}", slip.path));
            }
        }
    }
    // The paper's envelope is the default: its cases are `draw`'s.
    assert_eq!(draw_in(Envelope::Paper, 7, 12, &r), draw(7, 12, &r));
    assert_ne!(draw_in(Envelope::Crazyflie, 7, 12, &r), draw(7, 12, &r));
}
