//! The mutation guard on the engine side: each deliberate fault of the
//! rapier model ([`EngineFault`]) must fail the verdict, in the faulted
//! assembly only (the other engine flies the model as built).

use std::num::NonZeroU32;

use quadcog_harness::study::{RunKey, judge_lookup, run_keys, verdict_runs};
use quadcog_harness::verdict::{Outcome, VERDICT_REFINEMENTS};
use quadcog_harness::{ModelKind, Run, Scenario, Trajectory};
use quadcog_multibody::{Assembly, EngineFault, MultibodyModel};
use quadcog_plant::BodyState;

/// Long enough for the roll doublet (3-5 s): every fault acts by then (the
/// lateral payload's moments act from t = 0).
const DURATION: f64 = 5.0;

#[test]
fn every_engine_fault_fails_the_verdict_in_its_assembly_only() {
    let s = Scenario::resolve("lateral-payload-0.2kg").unwrap().with_duration(DURATION).unwrap();
    let base: Vec<(RunKey, Trajectory)> = run_keys(&s, &verdict_runs(), &|_, _| {});
    let problems: Vec<String> = EngineFault::ALL
        .iter()
        .filter_map(|&fault| {
            let faulted: Vec<(RunKey, Trajectory)> = VERDICT_REFINEMENTS[..3]
                .iter()
                .map(|&r: &NonZeroU32| {
                    let options = s.engine_options(Assembly::Compound).refined(r).with_fault(fault);
                    let mut plant = MultibodyModel::new(s.vehicle(), options);
                    let run = Run::record(&mut plant, &s, &BodyState::at_rest_level(), &mut |_| {})
                        .completed()
                        .unwrap_or_else(|e| panic!("{fault:?}: {e}"));
                    (RunKey::Model { model: ModelKind::Compound, refinement: r }, run)
                })
                .collect();
            let v =
                judge_lookup(&s, &|key| faulted.iter().chain(&base).find(|(k, _)| k == key).map(|(_, t)| t));
            let outcome =
                |a: ModelKind| v.models.iter().find(|m| m.model == a).map(|m| (m.outcome, m.reason.clone()));
            match (outcome(ModelKind::Compound), outcome(ModelKind::Welded)) {
                (Some((Outcome::Fail, _)), Some((Outcome::Pass, _))) => None,
                other => Some(format!("{fault:?}: compound and welded gave {other:?}")),
            }
        })
        .collect();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
