//! Detection power: the smallest slip of each vehicle number that the
//! verdict catches, by decades, in whichever model the slip sits.
//!
//! A slip in the equation model leaves the engine runs untouched, so they
//! are run once and each decade costs the equation model's runs
//! (milliseconds). A slip in an engine model needs that engine's runs
//! again at each decade tried (seconds). Every model's column is searched
//! on its own from the largest decade down, every decade judged until one
//! passes: a 20 s scenario's table costs about an hour of two cores, most
//! of it the welded assembly's finest runs (docs/cross-validation.md).

use crate::Slip;
use quadcog_flights::{Flights, verdict_runs};
use quadcog_registry::{ModelKind, Place, Registry};
use quadcog_scenario::Scenario;
use quadcog_vehicle::{Number, PartNumber};
use quadcog_verdict::{Outcome, Rule};

/// The decades searched, largest first: relative slips `1e-1` to `1e-9`.
pub const DECADES: [i32; 9] = [-1, -2, -3, -4, -5, -6, -7, -8, -9];

/// One number of the standard list, and how it is slipped.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Probe {
    /// The vehicle path.
    pub path: String,
    /// A sign flip (factor -1) rather than a relative slip by decades.
    pub flip: bool,
    /// Why no load of this scenario depends on the number, when none does:
    /// such a probe is not judged, and its table lists it apart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inert: Option<String>,
}

/// Why a rotor joint's coordinate along the thrust axis cannot act where
/// no rotor drag acts at the joint: the thrust acts along body z through
/// the joint, and moving its point along its own line changes neither the
/// force nor its moment (`(p + s z) x F z = p x F z`); the reaction torque
/// is a pure moment.
pub const JOINT_ALONG_THRUST: &str = "moves the thrust's point of action along its own line: neither the \
     force nor its moment changes, and no rotor drag acts at the joint here";

/// The standard list of `scenario`: every part's mass, the centre's inertia
/// entries, the payload's mass and each coordinate, every non-zero rotor
/// joint coordinate, each reaction sign flipped; where the effects are on,
/// the motor time constant, the rotor drag, each non-zero drag area and
/// centre-of-pressure coordinate, and the air density.
pub fn standard_probes(scenario: &Scenario) -> Vec<Probe> {
    let v = scenario.vehicle();
    let slip = |number: Number| Probe { path: number.to_string(), flip: false, inert: None };
    let part = |name: &str, n: PartNumber| Number::Part(name.to_owned(), n);
    let mut out: Vec<Probe> = v
        .spec()
        .parts
        .iter()
        .chain(v.spec().rotors.iter().flat_map(|r| [&r.motor, &r.propeller]).flatten())
        .map(|p| slip(part(&p.name, PartNumber::Mass)))
        .collect();
    if let Some(centre) = v.spec().parts.first() {
        match centre.inertia_tensor {
            Some(_) => out.extend(
                ["ixx", "iyy", "izz"].map(|key| slip(part(&centre.name, PartNumber::InertiaTensor(key)))),
            ),
            None => out.extend((0..3).map(|i| slip(part(&centre.name, PartNumber::Inertia(i))))),
        }
    }
    if let Some(p) = scenario.payload() {
        out.push(slip(Number::PayloadMass));
        let l = p.p_OL_B();
        out.extend((0..3).filter(|&i| l[i] != 0.0).map(|i| slip(Number::PayloadPosition(i))));
    }
    let rotor_drag = v.aero().is_some_and(|a| a.has_rotor_drag());
    for r in &v.spec().rotors {
        out.extend((0..3).filter(|&i| r.joint[i] != 0.0).map(|i| Probe {
            inert: (i == 2 && !rotor_drag).then(|| JOINT_ALONG_THRUST.to_owned()),
            ..slip(Number::RotorJoint(r.index, i))
        }));
    }
    out.extend(v.spec().rotors.iter().map(|r| Probe { flip: true, ..slip(Number::ReactionSign(r.index)) }));
    // The effects' numbers, where they are on (docs/model.md section 8).
    if v.motor_time_constant().is_some() {
        out.push(slip(Number::MotorTimeConstant));
    }
    if let Some(a) = v.aero() {
        if a.has_rotor_drag() {
            out.push(slip(Number::RotorDrag));
        }
        out.extend((0..3).filter(|&i| a.drag_area[i] != 0.0).map(|i| slip(Number::DragArea(i))));
        if a.has_body_drag() {
            out.extend((0..3).filter(|&i| a.p_OCp_B[i] != 0.0).map(|i| slip(Number::CentreOfPressure(i))));
        }
        out.push(slip(Number::AirDensity));
    }
    out
}

/// What one placement of one probe found.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Found {
    /// The smallest decade (exponent) at which the verdict failed.
    CaughtAt(i32),
    /// A sign flip the verdict caught.
    Caught,
    /// Not caught even at the largest decade (or, for a flip, at all).
    Missed,
    /// The slip makes the vehicle invalid at every decade tried.
    Invalid(String),
    /// Not judged: no load of the scenario depends on the number (why).
    Inert(String),
}

impl Found {
    /// `1e-7`, `caught`, `not caught`, `invalid: ...`.
    pub fn label(&self) -> String {
        match self {
            Found::CaughtAt(d) => format!("1e{d}"),
            Found::Caught => "caught".into(),
            Found::Missed => "not caught".into(),
            Found::Invalid(e) => format!("invalid ({e})"),
            Found::Inert(_) => "cannot act".into(),
        }
    }
}

/// One row of the power table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PowerRow {
    /// The probe.
    pub probe: Probe,
    /// Found with the slip in each model, in registry order (the
    /// reference first), and the verdict's rule that caught it there (at
    /// the smallest decade caught, or the flip).
    pub found: Vec<ModelFound>,
}

/// What one model's slip found, and the rule that caught it.
pub type ModelFound = (ModelKind, Found, Option<Rule>);

/// A row read back names its models; the registry that reads it places
/// them.
impl Place for PowerRow {
    fn place(&mut self, registry: &Registry) -> Result<(), String> {
        self.found.iter_mut().try_for_each(|(model, _, _)| model.place(registry))
    }
}

fn factor(probe: &Probe, decade: i32) -> f64 {
    if probe.flip { -1.0 } else { 1.0 + 10f64.powi(decade) }
}

/// Why a power table cannot be measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PowerError {
    /// Without any slip the verdict does not PASS: every probe would read as
    /// caught at the smallest decade.
    #[error(
        "the unslipped verdict on {scenario} is {outcome} ({reason}): the power table would measure nothing"
    )]
    Baseline {
        /// The scenario.
        scenario: String,
        /// The unslipped verdict.
        outcome: &'static str,
        /// Why.
        reason: String,
    },
    /// An outside engine failed (crash, timeout, malformed frame): a run
    /// cut short so is no finding, caught or missed.
    #[error("{0}: no power is measured on runs an engine cut short")]
    Engine(String),
}

/// Measures the power of the verdict on `scenario` for `probes`;
/// `progress(done, total)` after each probe. The unslipped verdict must
/// PASS first. A slipped engine flies its own twin (from the slipped
/// vehicle), so that the flow rule compares the slipped flow with the
/// reference's, not the correct engine's.
pub fn measure(
    scenario: &Scenario,
    probes: &[Probe],
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<PowerRow>, PowerError> {
    let mut base = Flights::fly(scenario, &verdict_runs(scenario.registry()), &|_, _| {});
    if let Some(e) = base.engine_fault() {
        return Err(PowerError::Engine(e.to_string()));
    }
    // Three levels (no engine refinement), the reference flown finer where
    // its own error would take too much of a band; every slipped verdict
    // flies the same runs again.
    let baseline = base.refined_verdict(scenario, 3, &|_, _| {});
    if baseline.verdict != Outcome::Pass {
        let reasons: Vec<String> = baseline
            .models
            .iter()
            .filter(|m| m.outcome != Outcome::Pass)
            .map(|m| format!("{}: {} by {:?}", m.model, m.outcome.label(), m.finding))
            .collect();
        return Err(PowerError::Baseline {
            scenario: scenario.name().to_owned(),
            outcome: baseline.verdict.label(),
            reason: reasons.join("; "),
        });
    }
    // The rule that FAILed the verdict of `scenario` (slipped in `model`)
    // with the runs that fly `model` flown again, judged in `model` (an
    // engine) or in any model (a slip of the reference); `None` when it
    // did not fail.
    // The first engine failure of a slipped flight: the measurement stops.
    let engine_fault: std::cell::RefCell<Option<String>> = Default::default();
    let failed_by = |s: &Scenario, model: ModelKind| {
        if engine_fault.borrow().is_some() {
            return None; // nothing more is flown once an engine failed
        }
        let flights = base.slipped(s, model);
        if let Some(e) = flights.engine_fault() {
            engine_fault.borrow_mut().get_or_insert_with(|| e.to_string());
            return None;
        }
        let v = flights.verdict(s);
        v.models
            .iter()
            .filter(|m| s.registry().engine(model).is_none() || m.model == model)
            .find(|m| m.outcome == Outcome::Fail)
            .map(|m| m.rule)
    };
    // The rule that caught the slip at `decade` in `model`, memoised.
    let judged: std::cell::RefCell<std::collections::HashMap<(String, ModelKind, i32), Option<Rule>>> =
        Default::default();
    let caught_by = |probe: &Probe, model: ModelKind, decade: i32| -> Result<Option<Rule>, String> {
        let key = (probe.path.clone(), model, decade);
        if let Some(r) = judged.borrow().get(&key) {
            return Ok(*r);
        }
        let slip = Slip { model, path: probe.path.clone(), factor: factor(probe, decade) };
        let s = slip.apply(scenario).map_err(|e| e.problem)?;
        let rule = failed_by(&s, model);
        judged.borrow_mut().insert(key, rule);
        Ok(rule)
    };
    let fails =
        |probe: &Probe, model: ModelKind, decade: i32| caught_by(probe, model, decade).map(|r| r.is_some());
    let rule_of = |probe: &Probe, model: ModelKind, found: &Found| match found {
        Found::CaughtAt(d) => caught_by(probe, model, *d).ok().flatten(),
        Found::Caught => caught_by(probe, model, 0).ok().flatten(),
        Found::Missed | Found::Invalid(_) | Found::Inert(_) => None,
    };
    let mut rows = Vec::new();
    for (n, probe) in probes.iter().enumerate() {
        // Every model on its own, from the largest decade down: an entry
        // is a decade that FAILs with every larger one judged and failing.
        let found = scenario
            .models()
            .into_iter()
            .map(|m| match &probe.inert {
                Some(why) => (m, Found::Inert(why.clone()), None),
                None => {
                    let f = search(probe, &|d| fails(probe, m, d));
                    (m, f.clone(), rule_of(probe, m, &f))
                }
            })
            .collect();
        if let Some(e) = engine_fault.borrow_mut().take() {
            return Err(PowerError::Engine(e));
        }
        rows.push(PowerRow { probe: probe.clone(), found });
        progress(n + 1, probes.len());
    }
    Ok(rows)
}

/// The smallest failing decade below which nothing larger passes: down
/// from the largest decade while it fails (invalid decades skipped before
/// the first verdict); a decade that passes before any fails ends the
/// search (missed), as smaller slips move the models less. Every decade
/// from the largest to the entry is judged.
fn search(probe: &Probe, fails: &dyn Fn(i32) -> Result<bool, String>) -> Found {
    if probe.flip {
        return match fails(0) {
            Ok(true) => Found::Caught,
            Ok(false) => Found::Missed,
            Err(e) => Found::Invalid(e),
        };
    }
    // Each decade is judged at most once (an engine verdict costs seconds).
    let memo = std::cell::RefCell::new(std::collections::HashMap::new());
    let eval = |i: usize| memo.borrow_mut().entry(i).or_insert_with(|| fails(DECADES[i])).clone();
    let (mut invalid, mut valid_seen) = (None, false);
    let mut first = None;
    for i in 0..DECADES.len() {
        match eval(i) {
            Ok(true) => {
                first = Some(i);
                break;
            }
            Ok(false) => {
                valid_seen = true;
                break;
            }
            Err(e) => invalid = Some(e),
        }
    }
    match first {
        Some(mut i) => {
            while i + 1 < DECADES.len() && eval(i + 1) == Ok(true) {
                i += 1;
            }
            Found::CaughtAt(DECADES[i])
        }
        None => match invalid {
            Some(e) if !valid_seen => Found::Invalid(e),
            _ => Found::Missed,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every decade from the largest to the entry is judged, for every
    /// model alike: a slip that FAILs from 1e-1 down to 1e-6 and PASSes
    /// below is entered at 1e-6 after judging 1e-1 to 1e-7; one that PASSes
    /// at the largest decade is missed there, whatever smaller decades
    /// would say (before, an engine's search started at the equation
    /// model's entry and judged only downwards from it).
    #[test]
    fn every_larger_decade_is_judged_and_fails() {
        let probe = Probe { path: "part.centre.mass".into(), flip: false, inert: None };
        let judged = std::cell::RefCell::new(Vec::new());
        let found = search(&probe, &|d| {
            judged.borrow_mut().push(d);
            Ok(d >= -6)
        });
        assert_eq!(found, Found::CaughtAt(-6));
        assert_eq!(*judged.borrow(), vec![-1, -2, -3, -4, -5, -6, -7]);
        let missed = search(&probe, &|d| Ok(d <= -3));
        assert_eq!(missed, Found::Missed);
    }
}

#[cfg(test)]
mod probe_tests {
    use super::*;

    /// The joints' z coordinates are listed as unable to act on a plant
    /// without rotor drag, and as ordinary probes where rotor drag acts at
    /// the joints (its horizontal force there has a moment that grows with
    /// z).
    #[test]
    fn a_joint_along_the_thrust_is_inert_without_rotor_drag() {
        let inert = |name: &str| -> Vec<String> {
            let s = quadcog_models::resolve(name).unwrap();
            standard_probes(&s).into_iter().filter(|p| p.inert.is_some()).map(|p| p.path).collect()
        };
        assert_eq!(
            inert("paper-payload-0.2kg"),
            (1..=4).map(|i| format!("rotor.{i}.joint.2")).collect::<Vec<_>>()
        );
        assert!(inert("wind-gust-payload-0.2kg").is_empty());
    }
}
