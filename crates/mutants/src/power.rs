//! Detection power: the smallest slip of each vehicle number that the
//! verdict catches, by decades, in whichever model the slip sits.
//!
//! A slip in the equation model leaves the engine runs untouched, so they
//! are run once and each decade costs three equation runs (milliseconds).
//! A slip in an engine model needs that engine's three runs at each decade
//! tried (seconds): the search there starts at the decade the equation
//! model's placement found and moves one decade at a time (down while it
//! fails, up while it passes), so each engine costs two or three verdicts
//! per slip.

use quadcog_harness::study::{Flights, verdict_runs};
use quadcog_harness::verdict::{Outcome, Rule};
use quadcog_harness::{ModelKind, Scenario, Slip};

/// The decades searched, largest first: relative slips `1e-1` to `1e-9`.
pub const DECADES: [i32; 9] = [-1, -2, -3, -4, -5, -6, -7, -8, -9];

/// One number of the standard list, and how it is slipped.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Probe {
    /// The vehicle path.
    pub path: String,
    /// A sign flip (factor -1) rather than a relative slip by decades.
    pub flip: bool,
}

/// The standard list of `scenario`: every part's mass, the centre's inertia
/// entries, the payload's mass and each coordinate, every non-zero rotor
/// joint coordinate, each reaction sign flipped; where the effects are on,
/// the motor time constant, the rotor drag, each non-zero drag area and
/// centre-of-pressure coordinate, and the air density.
pub fn standard_probes(scenario: &Scenario) -> Vec<Probe> {
    let v = scenario.vehicle();
    let slip = |path: String| Probe { path, flip: false };
    let mut out: Vec<Probe> = v
        .spec()
        .parts
        .iter()
        .map(|p| slip(format!("part.{}.mass", p.name)))
        .chain(
            v.spec()
                .rotors
                .iter()
                .flat_map(|r| [&r.motor, &r.propeller])
                .flatten()
                .map(|p| slip(format!("part.{}.mass", p.name))),
        )
        .collect();
    if let Some(centre) = v.spec().parts.first() {
        match centre.inertia_tensor {
            Some(_) => out.extend(
                ["ixx", "iyy", "izz"].map(|key| slip(format!("part.{}.inertia_tensor.{key}", centre.name))),
            ),
            None => out.extend((0..3).map(|i| slip(format!("part.{}.inertia.{i}", centre.name)))),
        }
    }
    if let Some(p) = scenario.payload() {
        out.push(slip("payload.mass".into()));
        let l = p.p_OL_B();
        out.extend((0..3).filter(|&i| l[i] != 0.0).map(|i| slip(format!("payload.position.{i}"))));
    }
    for r in &v.spec().rotors {
        out.extend(
            (0..3).filter(|&i| r.joint[i] != 0.0).map(|i| slip(format!("rotor.{}.joint.{i}", r.index))),
        );
    }
    out.extend(
        v.spec()
            .rotors
            .iter()
            .map(|r| Probe { path: format!("rotor.{}.reaction_sign", r.index), flip: true }),
    );
    // The effects' numbers, where they are on (REFERENCE.md section 8).
    if v.motor_time_constant().is_some() {
        out.push(slip("motor.time_constant".into()));
    }
    if let Some(a) = v.aero() {
        if a.has_rotor_drag() {
            out.push(slip("aero.rotor_drag".into()));
        }
        out.extend((0..3).filter(|&i| a.drag_area[i] != 0.0).map(|i| slip(format!("aero.drag_area.{i}"))));
        if a.has_body_drag() {
            out.extend(
                (0..3).filter(|&i| a.p_OCp_B[i] != 0.0).map(|i| slip(format!("aero.centre_of_pressure.{i}"))),
            );
        }
        out.push(slip("aero.air_density".into()));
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
}

impl Found {
    /// `1e-7`, `caught`, `not caught`, `invalid: ...`.
    pub fn label(&self) -> String {
        match self {
            Found::CaughtAt(d) => format!("1e{d}"),
            Found::Caught => "caught".into(),
            Found::Missed => "not caught".into(),
            Found::Invalid(e) => format!("invalid ({e})"),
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
    pub found: Vec<(ModelKind, Found, Option<Rule>)>,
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
    let base = Flights::fly(scenario, &verdict_runs(), &|_, _| {});
    let baseline = base.verdict(scenario);
    if baseline.verdict != Outcome::Pass {
        let reasons: Vec<String> = baseline
            .models
            .iter()
            .filter(|m| m.outcome != Outcome::Pass)
            .map(|m| format!("{}: {}", m.model, m.reason))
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
    let failed_by = |s: &Scenario, model: ModelKind| {
        let v = base.slipped(s, model).verdict(s);
        v.models
            .iter()
            .filter(|m| !model.is_engine() || m.model == model)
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
        let s = scenario.with_slip(&slip).map_err(|e| e.problem)?;
        let rule = failed_by(&s, model);
        judged.borrow_mut().insert(key, rule);
        Ok(rule)
    };
    let fails =
        |probe: &Probe, model: ModelKind, decade: i32| caught_by(probe, model, decade).map(|r| r.is_some());
    let rule_of = |probe: &Probe, model: ModelKind, found: &Found| match found {
        Found::CaughtAt(d) => caught_by(probe, model, *d).ok().flatten(),
        Found::Caught => caught_by(probe, model, 0).ok().flatten(),
        Found::Missed | Found::Invalid(_) => None,
    };
    let mut rows = Vec::new();
    for (n, probe) in probes.iter().enumerate() {
        let reference = ModelKind::reference();
        let eq = search(probe, &|d| fails(probe, reference, d), None);
        let start = match eq {
            Found::CaughtAt(d) => Some(d),
            _ => None,
        };
        let mut found = vec![(reference, eq)];
        found.extend(
            ModelKind::engines().into_iter().map(|m| (m, search(probe, &|d| fails(probe, m, d), start))),
        );
        let found = found.into_iter().map(|(m, f)| (m, f.clone(), rule_of(probe, m, &f))).collect();
        rows.push(PowerRow { probe: probe.clone(), found });
        progress(n + 1, probes.len());
    }
    Ok(rows)
}

/// The smallest failing decade. Without `start`: down from the largest
/// decade to the first that fails (invalid decades skipped; one that passes
/// ends the search, as smaller slips move the models less). With `start`:
/// from there, up while it passes. Then down while it fails.
fn search(probe: &Probe, fails: &dyn Fn(i32) -> Result<bool, String>, start: Option<i32>) -> Found {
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
    let first = match start.and_then(|d| DECADES.iter().position(|&x| x == d)) {
        None => {
            let mut found = None;
            for i in 0..DECADES.len() {
                match eval(i) {
                    Ok(true) => {
                        found = Some(i);
                        break;
                    }
                    Ok(false) => {
                        valid_seen = true;
                        break;
                    }
                    Err(e) => invalid = Some(e),
                }
            }
            found
        }
        Some(mut i) => loop {
            match eval(i) {
                Ok(true) => break Some(i),
                Ok(false) if i == 0 => {
                    valid_seen = true;
                    break None;
                }
                Ok(false) => {
                    valid_seen = true;
                    i -= 1;
                }
                Err(e) if i == 0 => {
                    invalid = Some(e);
                    break None;
                }
                Err(e) => {
                    invalid = Some(e);
                    i -= 1;
                }
            }
        },
    };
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
