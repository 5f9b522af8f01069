//! The air's loads (docs/model.md section 8: rotor drag, body drag, wind),
//! checked against closed-form answers in every model: the thrust that
//! balances a vertical wind, the decay of the airspeed of a vehicle that
//! drifts with a horizontal one, and the moment about the CoG of the
//! rotor drag at hubs above it.

#![allow(non_snake_case)]

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_plant::{BodyState, Input, MotorLoads, STANDARD_GRAVITY};
use quadcog_vehicle::{AeroSpec, Payload, SEA_LEVEL_AIR_DENSITY, Vehicle};

/// Controller period, s.
const TS: f64 = 1e-3;

/// Pitch left by a drift in which nothing tilts the vehicle: rounding of
/// the rates (~1e-16 rad/s) integrated over 3 s, with margin.
const LEVEL_ROUNDING: f64 = 1e-9;

/// The smallest moment, N m, about each of x and y that the case must
/// produce for the check to mean something: well above the rounding of
/// moments of ~0.05 N m, and a tenth of what the case gives.
const MEANINGFUL_MOMENT: f64 = 1e-3;

/// Rotor drag of the shipped drag vehicle, s/m (fixtures/vehicles/paper-drag.toml).
const K_R: f64 = 0.025;

/// Drag areas of the shipped drag vehicle, m^2.
const DRAG_AREA: [f64; 3] = [0.012, 0.012, 0.05];

/// The paper vehicle (with `payload`, if any) with `aero`; `level_joints`
/// moves every propeller joint to the height of the CoG (so that no
/// in-plane force has a lever arm about it).
fn vehicle(aero: AeroSpec, payload: Option<Payload>, level_joints: bool) -> Vehicle {
    let paper = Vehicle::paper();
    let with = |v: &Vehicle| match &payload {
        Some(p) => v.with_payload(p),
        None => v.clone(),
    };
    let z_C = with(&paper).mass_properties().p_OC_B.z;
    let mut spec = paper.spec().clone();
    if level_joints {
        spec.rotors.iter_mut().for_each(|r| r.joint[2] = z_C);
    }
    spec.aero = Some(aero);
    with(&Vehicle::from_spec(&spec, Path::new("air-test.toml")).expect("a valid test vehicle"))
}

fn aero(rotor_drag: f64, drag_area: [f64; 3], centre_of_pressure: [f64; 3]) -> AeroSpec {
    AeroSpec { rotor_drag, drag_area, centre_of_pressure, air_density: SEA_LEVEL_AIR_DENSITY }
}

/// Equal thrust `thrust` on every rotor; the reaction torques equal too,
/// so that the two pairs' yaw moments cancel.
fn equal(thrust: f64) -> MotorLoads {
    MotorLoads { thrust: [thrust; 4], reaction: [0.02 * thrust; 4] }
}

/// A balance of forces of ~20 N held for 10^4 engine steps: each step's
/// velocity update rounds at ~1e-15 m/s (2 ulps of the ~10 m/s^2 terms
/// times the 1e-4 s step); 10^4 of them, with margin.
const BALANCE_ROUNDING: f64 = 1e-10;

/// A vertical wind `w` down onto a vehicle at rest: the airspeed is `w`
/// upward and the body drag `0.5 rho CdA_z w^2` downward, so the vehicle
/// stays still exactly when the rotors give `m g` plus that; with `m g`
/// alone it sinks.
#[test]
fn a_vertical_wind_is_balanced_by_the_thrust_the_drag_area_predicts() {
    // Centre of pressure on the z axis: the vertical drag has no lever arm.
    let v = vehicle(aero(K_R, DRAG_AREA, [0.0, 0.0, 0.01]), None, false);
    let m = v.mass_properties().mass;
    let w = 4.0;
    let drag = 0.5 * SEA_LEVEL_AIR_DENSITY * DRAG_AREA[2] * w * w;
    let wind_G = Vector3::new(0.0, 0.0, -w);
    for (name, mut plant, _) in quadcog_tests::every_model(&v) {
        let mut fly = |total: f64| {
            plant.set_state(&BodyState::at_rest_level());
            for _ in 0..1000 {
                plant.advance(&Input { command: equal(total / 4.0), wind_G }, TS);
            }
            plant.state()
        };
        let balanced = fly(m * STANDARD_GRAVITY + drag);
        println!("{name}: balanced, after 1 s: v = {:.3e} m/s", balanced.v_GO_B.norm());
        assert!(balanced.v_GO_B.norm() < BALANCE_ROUNDING, "{name}: {:?}", balanced.v_GO_B);
        assert!(balanced.w_GB_B.norm() < BALANCE_ROUNDING, "{name}: {:?}", balanced.w_GB_B);
        // Without the drag's share it sinks: at first at drag / m, slower
        // as the airspeed (and the drag) falls.
        let short = fly(m * STANDARD_GRAVITY);
        let v_z = (short.q_GB * short.v_GO_B).z;
        println!("{name}: with m g only, after 1 s: v_z = {v_z:.4} m/s");
        assert!(v_z < -0.5 * drag / m && v_z > -drag / m, "{name}: v_z = {v_z}");
    }
}

/// The closed form of the drift: level, with `m g` of thrust, the airspeed
/// `s = W - v_x` of a vehicle in a wind `W` along x obeys
/// `s' = -(a s + b s^2)` with `a = k_r g` (the rotors' drag, `k_r` times
/// the thrust `m g`) and `b = rho CdA_x / (2 m)`; from rest `s(0) = W`,
/// `s(t) = a W e^{-a t} / (a + b W (1 - e^{-a t}))`.
fn drift_airspeed(a: f64, b: f64, wind: f64, t: f64) -> f64 {
    let e = (-a * t).exp();
    a * wind * e / (a + b * wind * (1.0 - e))
}

/// RK4 at 1 ms on a decay of rate ~0.3 1/s: (a h)^5 per step, far below
/// the rounding of velocities of a few m/s.
const RK4_DRIFT: f64 = 1e-12;

/// x and y are not controlled: a level vehicle in a horizontal wind drifts
/// until it moves with the air, and its airspeed decays as the closed form
/// says. The joints sit at the CoG's height and the centre of pressure at
/// the CoG, so that the drag tilts nothing and the vehicle stays level.
#[test]
fn a_drifting_vehicle_loses_its_airspeed_as_the_closed_form_says() {
    let paper = Vehicle::paper();
    let p_OC_B = paper.mass_properties().p_OC_B;
    let v = vehicle(aero(K_R, DRAG_AREA, p_OC_B.into()), None, true);
    let m = v.mass_properties().mass;
    let wind = 5.0;
    let (a, b) = (K_R * STANDARD_GRAVITY, 0.5 * SEA_LEVEL_AIR_DENSITY * DRAG_AREA[0] / m);
    let wind_G = Vector3::new(wind, 0.0, 0.0);
    for (name, mut plant, h) in quadcog_tests::every_model(&v) {
        plant.set_state(&BodyState::at_rest_level());
        // First-order engines: the global error of a decay of rate
        // `a + 2 b W` integrated by (semi-implicit) Euler at step h is
        // `t (a + 2 b W)^2 h W / 2` at most; doubled.
        let rate = a + 2.0 * b * wind;
        let mut worst = 0.0f64;
        for k in 1..=3000 {
            plant.advance(&Input { command: equal(m * STANDARD_GRAVITY / 4.0), wind_G }, TS);
            if k % 500 == 0 {
                let t = k as f64 * TS;
                let s = plant.state();
                let v_x = (s.q_GB * s.v_GO_B).x;
                let expected = wind - drift_airspeed(a, b, wind, t);
                let bound = if h == 0.0 { RK4_DRIFT } else { t * rate * rate * h * wind };
                worst = worst.max((v_x - expected).abs() / bound);
                assert!(
                    (v_x - expected).abs() < bound,
                    "{name} at t = {t} s: v_x = {v_x}, closed form {expected} (bound {bound:.1e})"
                );
                assert!(s.euler().theta.abs() < LEVEL_ROUNDING, "{name}: tilted by {}", s.euler().theta);
            }
        }
        println!("{name}: largest departure from the closed form, as a fraction of its bound: {worst:.3}");
    }
}

/// One controller interval from rest: the airspeed changes by
/// `k_r g dt` of itself (1.2e-4 relative at dt = 1 ms) and the rates the
/// moment builds turn the joints' velocities by a like amount, so the mean
/// moment over the interval departs from the moment at its start by a few
/// 1e-4 of it.
const ONE_INTERVAL_MOMENT: f64 = 1e-3;

/// With the payload below the rotors the hubs sit above the CoG: a steady
/// in-plane airspeed makes each rotor drag `f_i = -k_r F_i v_perp` act at
/// a height above it, and the moment about the CoG is
/// `sum (p_OJi - p_OC) x f_i`, read from the angular acceleration as
/// `I_C dw/dt` in every model.
#[test]
fn rotor_drag_above_the_cog_gives_the_moment_the_lever_arms_predict() {
    let payload = Payload::new(0.2, Vector3::new(0.02, 0.01, -0.15)).unwrap();
    let v = vehicle(aero(K_R, [0.0; 3], [0.0; 3]), Some(payload), false);
    let mp = v.mass_properties();
    let trim = EquationModel::new(&v, EquationOptions::default())
        .hover_trim(v.actuator())
        .expect("the layout balances this CoG");
    let wind_G = Vector3::new(4.0, -2.0, 0.0);
    // At rest and level the airspeed of every joint is minus the wind, all
    // in the rotor plane.
    let expected: Vector3<f64> = v
        .rotors()
        .iter()
        .zip(trim.thrust)
        .map(|(r, F)| (r.p_OJ_B - mp.p_OC_B).cross(&(wind_G * (K_R * F))))
        .sum();
    assert!(
        expected.x.abs() > MEANINGFUL_MOMENT && expected.y.abs() > MEANINGFUL_MOMENT,
        "a moment about both axes: {expected}"
    );
    let I_C: Matrix3<f64> = mp.I_C_B;
    for (name, mut plant, _) in quadcog_tests::every_model(&v) {
        plant.set_state(&BodyState::at_rest_level());
        plant.advance(&Input { command: trim, wind_G }, TS);
        let measured = I_C * plant.state().w_GB_B / TS;
        let error = (measured - expected).norm() / expected.norm();
        println!("{name}: moment about the CoG {measured:?} N m, formula {expected:?}: {error:.2e} relative");
        assert!(error < ONE_INTERVAL_MOMENT, "{name}: {measured} against {expected}: {error:e}");
    }
}
