//! Helpers shared by the multibody tests (each test binary includes this
//! module and uses part of it, hence the allowances).
#![allow(dead_code, unused_imports, non_snake_case)]

use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{Payload, Vehicle};

pub const ASSEMBLIES: [Assembly; 2] = [Assembly::Compound, Assembly::Welded];

pub use quadcog_testkit::{lateral_payload, loads, payload};

/// A state of O turning up to 3 rad/s per axis.
pub fn state() -> impl proptest::strategy::Strategy<Value = BodyState> {
    quadcog_testkit::state(3.0)
}

/// The paper vehicle, carrying `payload` if any.
pub fn vehicle(payload: Option<&Payload>) -> Vehicle {
    let v = Vehicle::paper();
    payload.map_or_else(|| v.clone(), |p| v.with_payload(p))
}

pub fn multibody(assembly: Assembly, payload: Option<&Payload>) -> MultibodyModel {
    MultibodyModel::new(&vehicle(payload), MultibodyOptions::new(assembly))
}

/// The model with one trap's workaround switched off (`None`: all on).
pub fn multibody_without(
    assembly: Assembly,
    payload: Option<&Payload>,
    off: Option<quadcog_multibody::Workaround>,
) -> MultibodyModel {
    let options = MultibodyOptions::new(assembly);
    MultibodyModel::new(&vehicle(payload), off.map_or(options, |w| options.without(w)))
}

pub fn multibody_with(
    assembly: Assembly,
    payload: Option<&Payload>,
    dt: f64,
    substeps: usize,
) -> MultibodyModel {
    let options = MultibodyOptions::new(assembly)
        .with_engine_dt(dt)
        .unwrap()
        .with_substeps(std::num::NonZeroUsize::new(substeps).unwrap());
    MultibodyModel::new(&vehicle(payload), options)
}

pub fn equations(payload: Option<&Payload>) -> EquationModel {
    EquationModel::new(&vehicle(payload), EquationOptions::default())
}

/// Unequal constant thrusts and reaction torques: a moderate tumble
/// (about 0.4 rad in 2 s).
pub fn tumbling_loads() -> MotorLoads {
    MotorLoads { thrust: [4.6, 4.4, 4.5, 4.3], reaction: [0.09, 0.088, 0.09, 0.087] }
}

/// Runs both plants open loop under constant `loads` for `ticks` controller
/// intervals of 1 ms; returns the largest attitude (rad) and position (m)
/// differences.
pub fn open_loop_difference(
    a: &mut dyn Plant,
    b: &mut dyn Plant,
    loads: &MotorLoads,
    ticks: usize,
) -> (f64, f64) {
    let (mut rad, mut m) = (0.0f64, 0.0f64);
    for _ in 0..ticks {
        a.advance(&Input::still_air(*loads), 1e-3);
        b.advance(&Input::still_air(*loads), 1e-3);
        let (sa, sb) = (a.state(), b.state());
        rad = rad.max(sa.q_GB.angle_to(&sb.q_GB));
        m = m.max((sa.p_GO_G - sb.p_GO_G).amax());
    }
    (rad, m)
}

pub fn assert_state_close(a: &BodyState, b: &BodyState, tol: f64, what: &str) {
    let d = [
        (a.p_GO_G - b.p_GO_G).amax(),
        a.q_GB.angle_to(&b.q_GB),
        (a.v_GO_B - b.v_GO_B).amax(),
        (a.w_GB_B - b.w_GB_B).amax(),
    ];
    assert!(d.iter().all(|x| *x <= tol), "{what}: |dp|, |dq|, |dv|, |dw| = {d:?} > {tol}");
}
