//! Helpers shared by the multibody tests.
#![allow(dead_code, non_snake_case)]

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::{BodyState, MotorLoads, Plant};
use quadcog_vehicle::{Payload, Vehicle};

pub const ASSEMBLIES: [Assembly; 2] = [Assembly::Compound, Assembly::Welded];

pub fn lateral_payload() -> Payload {
    Payload::new(0.2, Vector3::new(0.02, 0.03, -0.15)).unwrap()
}

/// The paper vehicle, carrying `payload` if any.
pub fn vehicle(payload: Option<&Payload>) -> Vehicle {
    let v = Vehicle::paper();
    payload.map_or_else(|| v.clone(), |p| v.with_payload(p))
}

pub fn multibody(assembly: Assembly, payload: Option<&Payload>) -> MultibodyModel {
    MultibodyModel::new(&vehicle(payload), MultibodyOptions::new(assembly))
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
        a.advance(loads, 1e-3);
        b.advance(loads, 1e-3);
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

prop_compose! {
    pub fn payload()(mass in 0.01f64..0.8, x in -0.2f64..0.2, y in -0.2f64..0.2, z in -0.25f64..0.1) -> Payload {
        Payload::new(mass, Vector3::new(x, y, z)).unwrap()
    }
}

prop_compose! {
    pub fn state()(
        p in prop::array::uniform3(-5.0f64..5.0),
        rpy in prop::array::uniform3(-1.2f64..1.2),
        v in prop::array::uniform3(-3.0f64..3.0),
        w in prop::array::uniform3(-3.0f64..3.0),
    ) -> BodyState {
        BodyState {
            p_GO_G: Vector3::from(p),
            q_GB: UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            v_GO_B: Vector3::from(v),
            w_GB_B: Vector3::from(w),
        }
    }
}

prop_compose! {
    pub fn loads()(thrust in prop::array::uniform4(0.0f64..8.88), volts in prop::array::uniform4(0.0f64..11.1)) -> MotorLoads {
        MotorLoads { thrust, reaction: volts.map(|v| 0.016 * v) }
    }
}
