//! Physics invariants of the equation model, with random payloads, states and
//! motor forces drawn by proptest.
//!
//! - Without rotor loads the only force is gravity, acting at the CoG: the
//!   angular momentum about the CoG is conserved, so is the total energy, and
//!   the CoG falls on the parabola of a point mass whatever the spin.
//! - The hover trim (level, thrust centroid under the CoG) is an equilibrium.
//! - Adding a constant velocity to the initial state translates the
//!   trajectory and changes nothing else (Galilean invariance).
//! - The accelerations equal those of Newton-Euler written about the CoG and
//!   transformed to O, an independent formulation.
#![allow(non_snake_case)]

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_testkit::{loads, payload, state};
use quadcog_vehicle::Vehicle;

const DT: f64 = 1e-3;
const G: f64 = 9.81;

/// Safety factor on RK4's leading error term. For a vector turning at rate
/// `w` (the body-frame components of every inertial vector do), one RK4 step
/// of length h has relative error `(w h)^5 / 120`, so after time T the
/// relative error is about `T w^5 h^4 / 120` ([`rk4_relative_error`]). The
/// factor covers the nonlinear coupling the linear estimate leaves out;
/// measured errors over 300 random cases stayed below the estimate itself.
const RK4_SAFETY: f64 = 4.0;
/// An energy is quadratic in the velocities: its relative error is twice
/// theirs, so its bound is this multiple of the momentum's.
const QUADRATIC_IN_VELOCITY: f64 = 2.0;
/// Relative rounding floor of quantities summed over 5000 steps.
const ROUNDING_RELATIVE: f64 = 1e-12;
/// The trim is exact to rounding (~1e-15 relative), but the open-loop
/// attitude is a double integrator: a residual angular acceleration of
/// ~5e-15 rad/s^2 tilts the body ~2.5e-13 rad in 10 s, and gravity turns the
/// tilt into ~1e-10 m of drift. Measured up to 2.5e-10 m and 3e-12 rad over
/// 300 payloads.
const HOVER_DRIFT_M: f64 = 2e-9;
/// See [`HOVER_DRIFT_M`].
const HOVER_TILT_RAD: f64 = 2e-11;
/// The rotational dynamics do not contain V, but in the about-O form the terms
/// `-m w x v` and `-m r_G x (w x v)` cancel only in exact arithmetic: the
/// rounding they leave (~1e-15 relative a step) is amplified by a tumbling
/// body (intermediate-axis instability). Measured up to 2e-11 (rad, rad/s).
const GALILEAN_ROTATION: f64 = 1e-9;
/// Two formulations of the same accelerations, each a handful of products of
/// terms of order 10: rounding only.
const FORMULATION_ABS: f64 = 1e-12;

/// Leading relative error of RK4 at step `DT` after `t` seconds for a state
/// whose body-frame components turn at up to `w_max` rad/s.
fn rk4_relative_error(w_max: f64, t: f64) -> f64 {
    t * w_max.powi(5) * DT.powi(4) / 120.0
}

fn vehicle() -> Vehicle {
    Vehicle::paper()
}

/// Kinetic energy of the rotation about the CoG, `w . I_C w / 2`: constant
/// when no moment acts about the CoG.
fn rotational_energy(model: &EquationModel, s: &BodyState) -> f64 {
    0.5 * s.w_GB_B.dot(&(model.mass_properties().I_C_B * s.w_GB_B))
}

/// Position and velocity of the CoG in {G}, angular momentum about it in {G},
/// and the total energy.
fn invariants(model: &EquationModel, s: &BodyState) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64) {
    let mp = model.mass_properties();
    let R = s.q_GB.to_rotation_matrix();
    let p_GC_G = s.p_GO_G + R * mp.p_OC_B;
    let v_GC_G = R * (s.v_GO_B + s.w_GB_B.cross(&mp.p_OC_B));
    let H_C_G = R * (mp.I_C_B * s.w_GB_B);
    let energy = 0.5 * mp.mass * v_GC_G.norm_squared()
        + 0.5 * s.w_GB_B.dot(&(mp.I_C_B * s.w_GB_B))
        + mp.mass * G * p_GC_G.z;
    (p_GC_G, v_GC_G, H_C_G, energy)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn torque_free_motion_conserves_momentum_and_energy(payload in payload(), s0 in state(3.5)) {
        let mut model = EquationModel::new(&vehicle().with_payload(&payload), EquationOptions::default());
        model.set_state(&s0);
        let (_, _, H0, E0) = invariants(&model, &s0);
        let idle = MotorLoads::default();
        let (mut worst_H, mut worst_E, mut w_max) = (0.0f64, 0.0f64, s0.w_GB_B.norm());
        let (K0, mut worst_K) = (rotational_energy(&model, &s0), 0.0f64);
        // Energy is measured relative to its largest term (the kinetic energy
        // of the fall reaches m (g T)^2 / 2).
        let m = model.mass_properties().mass;
        let energy_scale = E0.abs() + m * (G * 5.0).powi(2);
        for _ in 0..5000 {
            model.advance(&Input::still_air(idle), DT);
            let s = model.state();
            let (_, _, H, E) = invariants(&model, &s);
            w_max = w_max.max(s.w_GB_B.norm());
            worst_H = worst_H.max((H - H0).norm() / H0.norm().max(1e-3));
            worst_E = worst_E.max((E - E0).abs() / energy_scale);
            worst_K = worst_K.max((rotational_energy(&model, &s) - K0).abs() / K0.max(1e-6));
        }
        let bound = RK4_SAFETY * rk4_relative_error(w_max, 5.0) + ROUNDING_RELATIVE;
        prop_assert!(worst_H < bound, "angular momentum drift {worst_H:e} > {bound:e}");
        let energy_bound = QUADRATIC_IN_VELOCITY * bound;
        prop_assert!(worst_E < energy_bound, "energy drift {worst_E:e} > {energy_bound:e}");
        prop_assert!(worst_K < energy_bound, "rotational energy drift {worst_K:e} > {energy_bound:e}");
    }

    #[test]
    fn cog_follows_the_gravity_parabola_whatever_the_spin(payload in payload(), s0 in state(3.5)) {
        let mut model = EquationModel::new(&vehicle().with_payload(&payload), EquationOptions::default());
        model.set_state(&s0);
        let (c0, vc0, _, _) = invariants(&model, &s0);
        let idle = MotorLoads::default();
        let (mut worst, mut w_max, mut v_max, mut p_max) = (0.0f64, s0.w_GB_B.norm(), 0.0f64, 0.0f64);
        let t_end = 5.0;
        for k in 1..=5000 {
            model.advance(&Input::still_air(idle), DT);
            let t = k as f64 * DT;
            let expected = c0 + vc0 * t - Vector3::z() * (0.5 * G * t * t);
            let s = model.state();
            let (c, vc, _, _) = invariants(&model, &s);
            w_max = w_max.max(s.w_GB_B.norm());
            v_max = v_max.max(vc.norm());
            p_max = p_max.max(c.norm());
            worst = worst.max((c - expected).amax());
        }
        // The body-frame velocity (up to v_max) turns with the body: its RK4
        // error integrates over T into the position.
        let bound = RK4_SAFETY * rk4_relative_error(w_max, t_end) * v_max * t_end + ROUNDING_RELATIVE * p_max;
        prop_assert!(worst < bound, "CoG left the parabola by {worst:e} m > {bound:e} m");
    }

    #[test]
    fn hover_trim_holds_still_for_10_s(payload in payload(), yaw in -3.0f64..3.0) {
        let v = vehicle();
        let mut model = EquationModel::new(&v.with_payload(&payload), EquationOptions::default());
        let trim = model.hover_trim(v.actuator()).expect("four rotors balance any CoG");
        let s0 = BodyState { q_GB: UnitQuaternion::from_euler_angles(0.0, 0.0, yaw), ..BodyState::at_rest_level() };
        model.set_state(&s0);
        for _ in 0..10_000 {
            model.advance(&Input::still_air(trim), DT);
        }
        let s = model.state();
        prop_assert!(s.p_GO_G.amax() < HOVER_DRIFT_M, "drifted {:e} m", s.p_GO_G.amax());
        prop_assert!(s.q_GB.angle_to(&s0.q_GB) < HOVER_TILT_RAD, "tilted {:e} rad", s.q_GB.angle_to(&s0.q_GB));
    }

    #[test]
    fn galilean_invariance(payload in payload(), s0 in state(2.0), loads in loads(), V in prop::array::uniform3(-10.0f64..10.0)) {
        let V_G = Vector3::from(V);
        let mut a = EquationModel::new(&vehicle().with_payload(&payload), EquationOptions::default());
        let mut b = a.clone();
        a.set_state(&s0);
        b.set_state(&BodyState { v_GO_B: s0.v_GO_B + s0.q_GB.inverse() * V_G, ..s0 });
        // The continuous model is exactly invariant. The integrated one
        // carries the extra velocity in body-frame components that turn with
        // the body, so the runs differ by RK4's error on |V|, integrated
        // into position; angles and rates do not depend on V at all.
        let (mut w_max, mut dv, mut dp, mut dq, mut dw) = (s0.w_GB_B.norm(), 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for k in 1..=2000 {
            a.advance(&Input::still_air(loads), DT);
            b.advance(&Input::still_air(loads), DT);
            let (sa, sb) = (a.state(), b.state());
            let t = k as f64 * DT;
            w_max = w_max.max(sa.w_GB_B.norm());
            dp = dp.max((sb.p_GO_G - V_G * t - sa.p_GO_G).amax());
            dv = dv.max((sb.v_GO_G() - V_G - sa.v_GO_G()).amax());
            dq = dq.max(sa.q_GB.angle_to(&sb.q_GB));
            dw = dw.max((sb.w_GB_B - sa.w_GB_B).amax());
        }
        let v_bound = RK4_SAFETY * rk4_relative_error(w_max, 2.0) * V_G.norm() + ROUNDING_RELATIVE * (1.0 + V_G.norm());
        prop_assert!(dv < v_bound, "velocity {dv:e} > {v_bound:e}");
        prop_assert!(dp < v_bound * 2.0, "position {dp:e} > {:e}", v_bound * 2.0);
        prop_assert!(dq < GALILEAN_ROTATION && dw < GALILEAN_ROTATION, "attitude {dq:e} rad, rate {dw:e} rad/s");
    }

    /// The integrated form (about the CoG, transferred to O) and Fossen's
    /// form about O solved with the 6x6 mass matrix agree to rounding.
    #[test]
    fn integrated_form_matches_fossen_form(payload in payload(), s in state(6.0), loads in loads()) {
        let model = EquationModel::new(&vehicle().with_payload(&payload), EquationOptions::default());
        let (a, b) = (model.accelerations(&s, &loads), model.accelerations_fossen(&s, &loads));
        prop_assert!((a.wdot_GB_B - b.wdot_GB_B).amax() < FORMULATION_ABS, "{} vs {}", a.wdot_GB_B, b.wdot_GB_B);
        prop_assert!((a.vdot_GO_B - b.vdot_GO_B).amax() < FORMULATION_ABS, "{} vs {}", a.vdot_GO_B, b.vdot_GO_B);
    }

    /// Newton-Euler about the CoG (m a_C = F, I_C w' + w x I_C w = tau_C) and
    /// the kinematic transfer a_C = v' + w x v + w' x r_G + w x (w x r_G)
    /// give the same v' and w' as the model's about-O form.
    #[test]
    fn accelerations_match_cog_formulation(payload in payload(), s in state(6.0), loads in loads()) {
        let v = vehicle();
        let model = EquationModel::new(&v.with_payload(&payload), EquationOptions::default());
        let mp = v.with_payload(&payload).mass_properties();
        let (m, r_G) = (mp.mass, mp.p_OC_B);
        let R = s.q_GB.to_rotation_matrix();
        // Loads summed independently of the model's rotor_wrench.
        let mut F_B = R.inverse() * Vector3::new(0.0, 0.0, -m * G);
        let mut tau_C_B = Vector3::zeros();
        for (i, rotor) in v.rotors().iter().enumerate() {
            let f = Vector3::new(0.0, 0.0, loads.thrust[i]);
            F_B += f;
            tau_C_B += (rotor.p_OJ_B - r_G).cross(&f) + Vector3::z() * (rotor.reaction_sign * loads.reaction[i]);
        }
        let w = s.w_GB_B;
        let wdot = mp.I_C_B.try_inverse().unwrap() * (tau_C_B - w.cross(&(mp.I_C_B * w)));
        let a_C_B = F_B / m;
        let vdot = a_C_B - w.cross(&s.v_GO_B) - wdot.cross(&r_G) - w.cross(&w.cross(&r_G));
        // Against the documented Fossen form (the integrated form is checked
        // against it above).
        let acc = model.accelerations_fossen(&s, &loads);
        prop_assert!((acc.wdot_GB_B - wdot).amax() < FORMULATION_ABS, "{} vs {}", acc.wdot_GB_B, wdot);
        prop_assert!((acc.vdot_GO_B - vdot).amax() < FORMULATION_ABS, "{} vs {}", acc.vdot_GO_B, vdot);
    }
}
