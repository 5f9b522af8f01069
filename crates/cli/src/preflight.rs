//! The vehicle's conventions before a flight (`quadcog check`, and the
//! pre-flight of `compare`, `run` and `import`): each configuration a
//! scenario flies, judged by `quadcog_conventions`.

use nalgebra::Vector3;
use quadcog_controller::{ControllerConfig, MixerKind};
use quadcog_conventions::{Conventions, Layout, MixerFit, RotorLayout, check, check_with};
use quadcog_interop::Mjcf;
use quadcog_scenario::Scenario;
use quadcog_vehicle::{PayloadChange, Vehicle};
use serde::Serialize;

/// One vehicle configuration and its conventions.
#[derive(Debug, Serialize)]
pub struct Configuration {
    /// Which: `as written`, `at the start`, `after event 1 at t = 3 s
    /// (release)`.
    pub label: String,
    /// The checks.
    pub conventions: Conventions,
}

/// A vehicle as written, under the paper's controller for it.
pub fn vehicle(vehicle: &Vehicle) -> Configuration {
    let config = ControllerConfig::paper(vehicle);
    Configuration {
        label: "as written".into(),
        conventions: check(&Layout::of(vehicle, config.gravity()), Some(&config)),
    }
}

/// Every configuration `scenario` flies: its vehicle at the start (the
/// payload aboard), then after each payload change, each under the
/// scenario's controller.
pub fn scenario(scenario: &Scenario) -> Vec<Configuration> {
    let config = scenario.controller();
    let fit = match scenario.mixer().kind() {
        MixerKind::Paper => MixerFit::Paper(config),
        MixerKind::Vehicle => MixerFit::Vehicle(scenario.mixer(), config.actuator()),
    };
    let judge = |v: &Vehicle| check_with(&Layout::of(v, config.gravity()), Some(fit));
    let mut at = scenario.vehicle().clone();
    let mut out = vec![Configuration { label: "at the start".into(), conventions: judge(&at) }];
    for (i, event) in scenario.events().iter().enumerate() {
        at = at.after(&event.change);
        let what = match event.change {
            PayloadChange::Grasp(p) => format!("grasp of {} kg", quadcog_input::short(p.mass())),
            PayloadChange::Release => "release".into(),
        };
        out.push(Configuration {
            label: format!(
                "after event {} at t = {} s ({what})",
                i + 1,
                quadcog_input::short(event.tick as f64 * config.ts())
            ),
            conventions: judge(&at),
        });
    }
    out
}

/// An MJCF file as it stands: each rotor with its own axis, gains and
/// range; the mixer's fit when the file is a vehicle the schema holds.
pub fn mjcf(mjcf: &Mjcf, origin: &str, gravity: f64) -> Configuration {
    let mass: f64 = mjcf.parts.iter().map(|p| p.mass).sum();
    let first: Vector3<f64> = mjcf.parts.iter().map(|p| Vector3::from(p.position) * p.mass).sum();
    let rotors = mjcf
        .rotors
        .iter()
        .enumerate()
        .map(|(i, r)| RotorLayout {
            label: format!("rotor {} (site '{}')", i + 1, r.site),
            number: i + 1,
            action: r.action,
            spin: None,
        })
        .collect();
    let layout =
        Layout { name: mjcf.model.clone(), mass, p_OC_B: first / mass, gravity, unit: "u".into(), rotors };
    let controller = mjcf
        .to_spec(origin, None)
        .ok()
        .and_then(|spec| Vehicle::from_spec(&spec, origin.as_ref()).ok())
        .map(|v| ControllerConfig::paper(&v));
    Configuration { label: "as the file states it".into(), conventions: check(&layout, controller.as_ref()) }
}

/// What a flight says before its verdict: every failed check and a mixer
/// that does not fit, one line each (`FAIL spin: ...`, `note mixer:
/// ...`), with its configuration when there is more than one; the
/// commands print each after `pre-flight: ` and write them in report.md
/// and verdict.json.
pub fn lines(configurations: &[Configuration]) -> Vec<String> {
    let many = configurations.len() > 1;
    configurations
        .iter()
        .flat_map(|c| {
            c.conventions
                .preflight_lines()
                .into_iter()
                .map(move |line| if many { format!("({}) {line}", c.label) } else { line })
        })
        .collect()
}

/// Prints `lines` (see [`lines`]) on standard output, each after
/// `pre-flight: `.
pub fn print(lines: &[String]) {
    for line in lines {
        println!("pre-flight: {line}");
    }
}
