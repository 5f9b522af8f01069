//! No false alarms, and no blindness, shown statistically: scenarios drawn
//! from the envelope a user would fly (none of them shipped; the envelope
//! is `quadcog campaign`'s, crates/mutants/src/campaign.rs) must PASS the
//! verdict with the models as they are, and FAIL it, by the band, in the
//! model that carries it, when one model carries a 1e-4 slip of one number
//! the case can show ([`visible_numbers`]). The verdict must be decisive:
//! at most [`MAX_INCONCLUSIVE`] correct engine verdict of the cases may be
//! INCONCLUSIVE (an engine not asymptotic within the refinement budget),
//! and none where the pilot never holds a motor at a limit. `quadcog
//! campaign` states the rates with bounds on hundreds of cases
//! (docs/scale-out.md).
//!
//! A run that leaves the divergence limits or outlives its predictability
//! horizon is judged up to there (an honest window still has to PASS).
//!
//! Cost: two verdicts per case (the second re-runs only the slipped
//! model's runs); [`CASES`] cases of the fixed [`SEED`] keep the test near
//! half a minute on two cores. `quadcog campaign` runs the same check on
//! hundreds of cases with confidence bounds (docs/scale-out.md).

use quadcog_mutants::campaign::{Found, draw, run_case, visible_numbers};
use quadcog_vehicle::Number;

/// Cases drawn (each is a correct run and a slipped one).
const CASES: u64 = 7;
/// The seed of the draws: the same cases on every run.
const SEED: u64 = 0x5ca1_ab1e;
/// The slip every case carries in one model: a hundred times the
/// detection threshold of the numbers drawn (docs/cross-validation.md:
/// 1e-6 or smaller on the shipped scenarios).
const SLIP: f64 = quadcog_mutants::campaign::DEFAULT_SLIP;
/// The most correct engine verdicts of the [`CASES`] cases (two each) that
/// may be INCONCLUSIVE: the 1,000-case campaign's target is under 2 % of
/// the correct verdicts (docs/scale-out.md), and at that rate 14 verdicts
/// hold none with probability 0.75 and at most one with 0.97.
const MAX_INCONCLUSIVE: usize = 1;

#[test]
fn drawn_scenarios_pass_as_they_are_and_fail_with_a_slip_in_one_model() {
    let mut decided = 0;
    let mut inconclusive = Vec::new();
    let registry = std::sync::Arc::new(quadcog_models::builtin());
    for id in 0..CASES {
        let case = draw(SEED, id, &registry);
        let scenario =
            case.scenario(SEED, &registry).unwrap_or_else(|e| panic!("case {id} is no scenario: {e}"));
        // The numbers a case may slip are distinct, each moves the vehicle
        // it names (a path that names nothing, or a number the slip leaves
        // as it was, is refused or caught here), and the payload's are
        // among them exactly when a payload is aboard.
        let visible = visible_numbers(&scenario);
        let distinct: std::collections::BTreeSet<&String> = visible.iter().collect();
        assert_eq!(distinct.len(), visible.len(), "case {id}: {visible:?}");
        for path in &visible {
            let slipped = scenario.vehicle().with_slip(path, 1.0 + SLIP);
            let slipped = slipped.unwrap_or_else(|e| panic!("case {id}: {path}: {e}"));
            assert_ne!(slipped.identity(), scenario.vehicle().identity(), "case {id}: {path} moved nothing");
        }
        let payload = Number::PayloadMass.to_string();
        assert_eq!(visible.contains(&payload), scenario.payload().is_some(), "case {id}: {visible:?}");
        let record = run_case(SEED, &case, SLIP, &registry);
        let Found::Judged { slip, correct, slipped, left_out } = &record.found else {
            panic!("case {id}: {:?}", record.found)
        };
        assert!(left_out.is_empty(), "the built-in models fly every case: {left_out:?}");
        println!(
            "case {id}: {} s at {} ms, payload {:?}, event {:?}, effects {:?}, judged to {} s ({}); slip {}",
            case.duration,
            case.ts * 1e3,
            case.payload.map(|p| p.0),
            case.event,
            scenario.effects(),
            correct.judged_until_s,
            correct.window,
            slip.slip()
        );
        // No false alarm: no model FAILs with the models as they are. An
        // engine whose sequence is not asymptotic within the budget is
        // INCONCLUSIVE, by the order or the window: rarely, and never where
        // the pilot holds no motor at a limit.
        for m in &correct.models {
            assert_ne!(m.outcome, "FAIL", "case {id}: a false alarm: {case:?}: {m:?}");
            if m.outcome == "INCONCLUSIVE" {
                assert!(["order", "window", "expansion"].contains(&m.rule.as_str()), "case {id}: {m:?}");
                assert!(correct.clamped_ticks > 0, "case {id}: INCONCLUSIVE without a clamp: {m:?}");
                inconclusive.push((id, m.model, m.rule.clone()));
            }
        }
        // No miss: the slipped engine, or both when the slip sits in the
        // equation model, FAILs by the band wherever it PASSed unslipped,
        // and PASSes nowhere; the other engine keeps its outcome.
        for (m, before) in slipped.models.iter().zip(&correct.models) {
            let slipped_here = slip.model == quadcog_models::EQUATIONS || m.model == slip.model;
            if !slipped_here {
                assert_eq!(m.outcome, before.outcome, "case {id}: {}: {m:?}", slip.slip());
            } else if before.outcome == "PASS" {
                assert_eq!(
                    (m.outcome.as_str(), m.rule.as_str()),
                    ("FAIL", "band"),
                    "case {id}: {}: {m:?}",
                    slip.slip()
                );
            } else {
                assert_ne!(m.outcome, "PASS", "case {id}: a miss: {}: {m:?}", slip.slip());
            }
        }
        decided += usize::from(correct.outcome == "PASS");
    }
    println!("{decided} of {CASES} cases PASSed unslipped; INCONCLUSIVE: {inconclusive:?}");
    assert!(inconclusive.len() <= MAX_INCONCLUSIVE, "not decisive: {inconclusive:?}");
}
