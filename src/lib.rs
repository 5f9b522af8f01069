//! Support for the workspace-level tests in `tests/`: the twin-test helper
//! that runs a check on every shipped scenario, and a cache so that each
//! (scenario, model, engine refinement) is simulated once per test binary.
//!
//! ```no_run
//! use quadcog_registry::ModelKind;
//! quadcog_tests::for_each_scenario(|scenario| {
//!     let run = quadcog_tests::run(scenario, quadcog_models::EQUATIONS);
//!     if run.samples.is_empty() { vec!["no samples".into()] } else { vec![] }
//! });
//! ```

use std::collections::HashMap;
use std::num::NonZeroU32;
use std::sync::{Arc, Mutex, OnceLock};

use quadcog_flights::{RunKey, judge_lookup, reference_refinements, verdict_runs};
use quadcog_harness::pilot::Decisions;
use quadcog_harness::{Run, Trajectory};
use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;
use quadcog_verdict::Verdict;

/// A scenario, a run, and whether it flies its own decisions (a plain
/// flight) rather than the pilot's.
type Key = (String, RunKey, bool);
type Slot = Arc<OnceLock<Arc<Trajectory>>>;

/// The run of `model` in `scenario` at its own settings, simulated once per
/// process. Panics with the run error if the run diverges.
pub fn run(scenario: &Scenario, model: ModelKind) -> Arc<Trajectory> {
    run_refined(scenario, model, NonZeroU32::MIN)
}

/// The run of `model` in `scenario` with the engine step divided by
/// `refinement`, simulated once per process. Panics with the run error if
/// the run diverges.
pub fn run_refined(scenario: &Scenario, model: ModelKind, refinement: NonZeroU32) -> Arc<Trajectory> {
    run_key(scenario, RunKey::Model { model, refinement })
}

/// Any run of a study (the equation model's fine and twin runs included),
/// simulated once per process, as a verdict flies it: the pilot
/// ([`RunKey::pilot`]) with its own decisions, every other run following
/// them. Panics with the run error if it diverges.
pub fn run_key(scenario: &Scenario, key: RunKey) -> Arc<Trajectory> {
    cached(scenario, key, false)
}

/// The plain flight of `model` in `scenario` at its own settings, with its
/// own clamp decisions (as `quadcog run` flies it), simulated once per
/// process. Panics with the run error if it diverges.
pub fn plain_run(scenario: &Scenario, model: ModelKind) -> Arc<Trajectory> {
    cached(scenario, RunKey::Model { model, refinement: NonZeroU32::MIN }, true)
}

fn cached(scenario: &Scenario, key: RunKey, own: bool) -> Arc<Trajectory> {
    static CACHE: OnceLock<Mutex<HashMap<Key, Slot>>> = OnceLock::new();
    let own = own || key == RunKey::pilot(scenario.registry());
    let slot = {
        let mut cache = CACHE.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        cache.entry((scenario.name().to_owned(), key, own)).or_default().clone()
    };
    slot.get_or_init(|| {
        let pilot = (!own).then(|| Decisions::of(&run_key(scenario, RunKey::pilot(scenario.registry()))));
        let mut plant = key.build(scenario);
        let run =
            Run::record_following(plant.as_mut(), scenario, &key.initial(), pilot.as_ref(), &mut |_| {});
        if let Some(e) = run.diverged {
            panic!("{e}");
        }
        Arc::new(run.trajectory)
    })
    .clone()
}

/// Every registered model of `vehicle` at its default settings, with its
/// handle (it displays as its name) and its engine step (0 for a model
/// without one): what a physics test checks in every model alike.
pub fn every_model(
    vehicle: &quadcog_vehicle::Vehicle,
) -> Vec<(quadcog_registry::ModelKind, Box<dyn quadcog_vehicle::VehiclePlant + Send>, f64)> {
    let registry = quadcog_models::builtin();
    registry
        .all()
        .into_iter()
        .filter_map(|m| {
            let (plant, step) = registry.build_default(m, vehicle)?;
            Some((m, plant, step.map_or(0.0, |s| s.dt)))
        })
        .collect()
}

/// The verdict on `scenario` from the cached runs: the equation model, its
/// fine and twin runs, each engine model at `h`, `h/2`, `h/4`, and the
/// reference flown finer where its own error would take too much of a band
/// (`quadcog_flights::reference_refinements`, as `quadcog compare` flies
/// it; the shipped scenarios need no engine refinement; if one did, the
/// verdict would say inconclusive).
pub fn verdict(scenario: &Scenario) -> Verdict {
    let mut keys = verdict_runs(scenario.registry());
    loop {
        let runs: Vec<(RunKey, Arc<Trajectory>)> = keys.iter().map(|&k| (k, run_key(scenario, k))).collect();
        let v = judge_lookup(scenario, &|key| runs.iter().find(|(k, _)| k == key).map(|(_, t)| t.as_ref()));
        let finer: Vec<RunKey> = reference_refinements(&v, scenario.registry().reference())
            .into_iter()
            .filter(|k| !keys.contains(k))
            .collect();
        if finer.is_empty() {
            return v;
        }
        keys.extend(finer);
    }
}

/// The twin-test helper: runs `check` on every shipped scenario
/// (`fixtures/scenarios/*.toml`, in parallel) and panics with every problem
/// the checks report, each prefixed with its scenario. A new scenario file
/// is a new cross-check for free.
pub fn for_each_scenario(check: impl Fn(&Scenario) -> Vec<String> + Sync) {
    let names = shipped_names();
    assert!(names.len() >= 4, "expected the shipped scenarios, found {names:?}");
    let problems: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = names
            .iter()
            .map(|name| {
                let check = &check;
                s.spawn(move || {
                    let scenario = quadcog_models::resolve(name).unwrap_or_else(|e| panic!("{e}"));
                    check(&scenario).into_iter().map(|p| format!("{name}: {p}")).collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().expect("check thread")).collect()
    });
    assert!(problems.is_empty(), "{} problem(s):\n{}", problems.len(), problems.join("\n"));
}

/// The README's Rust code blocks, compiled and run as doctests: an API
/// change cannot leave them stale.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
