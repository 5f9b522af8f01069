//! RK4 at the 1 ms controller period against an adaptive Dormand-Prince
//! 8(5,3) reference (`ode_solvers::Dop853`), under the motor forces of the
//! paper's reference scenarios.
//!
//! The forces are recorded from a closed-loop run of the equation model
//! under the paper controller, then replayed open loop through both
//! integrators, one zero-order-hold interval at a time (the right-hand side is
//! smooth only inside an interval, so the reference restarts at every tick).
#![allow(non_snake_case)]

use nalgebra::UnitQuaternion;
use ode_solvers::{Dop853, SVector, System};
use quadcog_controller::{Controller, ControllerConfig, Measurement, ReferenceSchedule};
use quadcog_equations::{EquationModel, EquationOptions, RigidState};
use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{Payload, Vehicle};

const TS: f64 = 1e-3;
const TICKS: u64 = 20_000;
/// The bound set on RK4's error over the 20 s scenario: far under any
/// engine's error (1e-6 and more), so the reference's own error never
/// decides a comparison.
const RK4_MAX_RAD: f64 = 1e-9;
/// See [`RK4_MAX_RAD`].
const RK4_MAX_M: f64 = 1e-9;
/// Dop853 tolerances: four orders below the bound being checked, so the
/// reference's own error cannot hide an RK4 error of the bound's size.
const REFERENCE_TOL: f64 = 1e-13;

type Vector13 = SVector<f64, 13>;

struct Interval<'a> {
    model: &'a EquationModel,
    loads: MotorLoads,
}

impl System<f64, Vector13> for Interval<'_> {
    fn system(&self, _t: f64, y: &Vector13, dy: &mut Vector13) {
        let mut a = [0.0; 13];
        a.copy_from_slice(y.as_slice());
        let d = self.model.derivative(&RigidState::from_array(&a), &self.loads);
        dy.copy_from_slice(&d.to_array());
    }
}

fn record_closed_loop_loads(model: &EquationModel, vehicle: &Vehicle) -> Vec<MotorLoads> {
    let mut plant = model.clone();
    plant.set_state(&BodyState::at_rest_level());
    let mut controller = Controller::new(ControllerConfig::paper(vehicle));
    let schedule = ReferenceSchedule::paper();
    (0..TICKS)
        .map(|k| {
            let out = controller.tick(&schedule.at(k), &Measurement::from(&plant.state()));
            plant.advance(&Input::still_air(out.loads), TS);
            out.loads
        })
        .collect()
}

fn max_rk4_error(payload: Payload) -> (f64, f64, f64) {
    let vehicle = Vehicle::paper();
    let mut rk4 = EquationModel::new(&vehicle.with_payload(&payload), EquationOptions::default());
    let loads = record_closed_loop_loads(&rk4, &vehicle);
    rk4.set_state(&BodyState::at_rest_level());
    let reference_model = rk4.clone();
    let mut y = Vector13::from_column_slice(&rk4.rigid_state().to_array());
    let (mut worst_rad, mut worst_m, mut x_max) = (0.0f64, 0.0f64, 0.0f64);
    for l in &loads {
        rk4.advance(&Input::still_air(*l), TS);
        let mut solver = Dop853::new(
            Interval { model: &reference_model, loads: *l },
            0.0,
            TS,
            TS,
            y,
            REFERENCE_TOL,
            REFERENCE_TOL,
        );
        solver.integrate().expect("Dop853 integrates a smooth interval");
        assert_eq!(*solver.x_out().last().unwrap(), TS);
        y = *solver.y_out().last().unwrap();
        let reference: BodyState = {
            let mut a = [0.0; 13];
            a.copy_from_slice(y.as_slice());
            // Dop853 does not renormalise; its |q| stays within 1e-13 of 1.
            reference_model.body_from_rigid(&RigidState::from_array(&a).normalized())
        };
        let s = rk4.state();
        let q_ref: UnitQuaternion<f64> = reference.q_GB;
        worst_rad = worst_rad.max(s.q_GB.angle_to(&q_ref));
        worst_m = worst_m.max((s.p_GO_G - reference.p_GO_G).amax());
        x_max = x_max.max(s.p_GO_G.xy().amax());
    }
    (worst_rad, worst_m, x_max)
}

/// The paper scenario drifts tens of metres (docs/model.md section 6, 74 m
/// by t = 20): the comparison covers large horizontal positions only if it
/// drifts at least this far, m (a precondition, not a tolerance).
const MIN_DRIFT_M: f64 = 10.0;

#[test]
fn rk4_within_1e_9_of_dop853_paper_payload() {
    let (rad, m, x_max) = max_rk4_error(quadcog_testkit::paper_payload(0.2));
    eprintln!("paper 0.2 kg: max |RK4 - Dop853| = {rad:e} rad, {m:e} m (drift up to {x_max:.1} m)");
    assert!(x_max > MIN_DRIFT_M, "the scenario should drift tens of metres, got {x_max}");
    assert!(rad < RK4_MAX_RAD, "attitude error {rad:e} rad");
    assert!(m < RK4_MAX_M, "position error {m:e} m");
}

#[test]
fn rk4_within_1e_9_of_dop853_lateral_payload() {
    let (rad, m, _) = max_rk4_error(quadcog_testkit::lateral_payload());
    eprintln!("lateral 0.2 kg: max |RK4 - Dop853| = {rad:e} rad, {m:e} m");
    assert!(rad < RK4_MAX_RAD, "attitude error {rad:e} rad");
    assert!(m < RK4_MAX_M, "position error {m:e} m");
}
