//! The mutation guard on the engine side: each deliberate fault of the
//! rapier model ([`EngineFault`]) must fail the verdict, in the faulted
//! assembly only (the other engine flies the model as built), by the rule
//! the fault should trip. The faulted engine flies its own twin (from the
//! same faulted options), so that the flow rule compares the faulted flow,
//! not the correct one, with the reference's.

use std::num::NonZeroU32;

use quadcog_flights::{Flights, RunKey, judge_lookup, twin_start, verdict_runs};
use quadcog_harness::{Run, Trajectory};
use quadcog_multibody::{EngineFault, MultibodyModel, MultibodyOptions};
use quadcog_plant::BodyState;
use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;
use quadcog_verdict::{LADDER, Outcome, Rule};

/// Long enough for the roll doublet (3-5 s): every fault acts by then (the
/// lateral payload's moments act from t = 0).
const DURATION: f64 = 5.0;

/// Long enough in the gusty scenario for every air fault to act: the
/// breeze blows from t = 0 and the payload tilts the vehicle at once, so
/// the centre of pressure, the rotation's share of the joints' airspeed and
/// the frame of the wind all matter from the start; the lateral gust
/// starts at 4 s.
const AIR_DURATION: f64 = 5.0;

/// Flies `faults` in the compound assembly of `s` and returns, for each
/// fault not FAILed by its expected rule with the welded assembly
/// PASSing, what happened.
fn faults_caught(
    s: &Scenario,
    faults: &[EngineFault],
    expected: impl Fn(EngineFault) -> Rule,
) -> Vec<String> {
    let base = Flights::fly(s, &verdict_runs(s.registry()), &|_, _| {});
    faults
        .iter()
        .filter_map(|&fault| {
            let fly = |r: NonZeroU32, start: &BodyState| {
                let options: MultibodyOptions = s
                    .settings_as(&quadcog_multibody::Rapier(quadcog_multibody::Assembly::Compound))
                    .expect("the built-in registry holds the rapier assemblies")
                    .refined(r)
                    .with_fault(fault);
                let mut plant = MultibodyModel::new(s.vehicle(), options);
                Run::record_following(&mut plant, s, start, Some(&base.decisions), &mut |_| {}).trajectory
            };
            let mut faulted: Vec<(RunKey, Trajectory)> = LADDER[..3]
                .iter()
                .map(|&r: &NonZeroU32| {
                    (
                        RunKey::Model { model: quadcog_models::COMPOUND, refinement: r },
                        fly(r, &BodyState::at_rest_level()),
                    )
                })
                .collect();
            faulted.push((RunKey::EngineTwin(quadcog_models::COMPOUND), fly(NonZeroU32::MIN, &twin_start())));
            let v = judge_lookup(s, &|key| {
                faulted.iter().find(|(k, _)| k == key).map(|(_, t)| t).or_else(|| base.get(key))
            });
            let outcome = |a: ModelKind| {
                v.models
                    .iter()
                    .find(|m| m.model == a)
                    .map(|m| (m.outcome, m.rule, quadcog_report::words::finding(&m.finding, m.model)))
            };
            println!("{fault:?}: compound {:?}", outcome(quadcog_models::COMPOUND));
            let expected = expected(fault);
            match (outcome(quadcog_models::COMPOUND), outcome(quadcog_models::WELDED)) {
                (Some((Outcome::Fail, rule, _)), Some((Outcome::Pass, ..))) if rule == expected => None,
                other => Some(format!(
                    "{fault:?}: compound and welded gave {other:?}, expected FAIL by {expected:?}"
                )),
            }
        })
        .collect()
}

#[test]
fn every_engine_fault_fails_the_verdict_in_its_assembly_only() {
    let s = quadcog_models::resolve("lateral-payload-0.2kg").unwrap().with_duration(DURATION).unwrap();
    // Each fault moves the trajectory by an amount that does not shrink
    // with the step, and the band catches it; except a flipped reaction
    // sign, which turns the yaw loop's feedback positive: that flow
    // genuinely differs (its own twin's perturbation grows 1e4 times by
    // 0.28 s, the reference's 15 times), and the flow rule catches it
    // first.
    let problems = faults_caught(&s, &EngineFault::ALL, |fault| {
        if fault == EngineFault::ReactionSignFlipped { Rule::Flows } else { Rule::Band }
    });
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The wrong implementations of the air's loads a developer could
/// plausibly write (docs/model.md section 8): each FAILs by the band in the
/// assembly it was put in, where the vehicle drags in wind.
#[test]
fn every_air_fault_fails_the_verdict_where_the_air_acts() {
    let s = quadcog_models::resolve("wind-gust-payload-0.2kg").unwrap().with_duration(AIR_DURATION).unwrap();
    let problems = faults_caught(&s, &EngineFault::AIR, |_| Rule::Band);
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
