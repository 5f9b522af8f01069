//! One regression test per rapier trap of `shared/rapier-notes.md` that
//! applies to this crate. Each test exercises the situation the trap
//! corrupts, so removing the workaround makes it fail (each was checked by
//! removing the workaround by hand; `docs/multibody.md` lists what each
//! removal did).
#![allow(non_snake_case)]

mod common;

use common::*;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use quadcog_multibody::{Assembly, MultibodyOptions, Workaround};
use quadcog_plant::{BodyState, MotorLoads, Plant};
use quadcog_vehicle::Vehicle;
use rapier3d_f64::prelude::InteractionGroups;

/// First-order engine error over these short runs (<= 0.6 s) at the default
/// engine step: the 2 s tumble of `tumbling_loads` differs from the equation
/// model by 3.3e-4 rad / 7.2e-4 m at 1e-4 s (docs/multibody.md); a third of
/// the time gives about a ninth of that. A broken workaround shows errors of
/// 1e-2 or more.
const SHORT_RUN_RAD: f64 = 1e-4;
/// Position keeps integrating the first-order velocity error after the
/// loads change, so it gets the 2 s figure (7.2e-4 m) rounded down: 5e-4 m.
const SHORT_RUN_M: f64 = 5e-4;
/// Rounding of the conversions between CoM and origin velocities, world and
/// body axes, glam and nalgebra: a few ulps of values of order 10.
const ROUND_TRIP: f64 = 1e-12;
/// Quantities that semi-implicit Euler reproduces exactly (free fall, a
/// spin about a principal axis, a straight CoG line, `w = tau t / I`): only
/// the rounding of a few thousand steps of order-one values remains, a few
/// thousand ulps (~1e-12). 1e-9 leaves room; each trap left unguarded moves
/// them by 1e-3 or more (docs/multibody.md).
const EXACT_IN_EULER: f64 = 1e-9;
/// Mass properties rapier aggregates from the colliders against the vehicle
/// crate's: sums of a dozen products, a few ulps relative.
const MASS_PROPERTIES_RELATIVE: f64 = 1e-12;
/// The lever-arm test is meaningful only if the vehicle turns at least this
/// much, rad (a precondition, not a tolerance).
const MIN_TURN_RAD: f64 = 1e-2;
/// The welded assembly at one substep over the 2 s forced tumble, against
/// the equation model: measured 3.3e-4 rad and 7.2e-4 m (four substeps:
/// 4.0e-3 rad, docs/multibody.md). The bounds sit 1.5x above the one-substep
/// figures and well below the four-substep one.
const WELDED_TUMBLE_RAD: f64 = 5e-4;
/// See [`WELDED_TUMBLE_RAD`], m.
const WELDED_TUMBLE_M: f64 = 1e-3;

/// Whether `check` holds with every workaround on and fails with
/// `workaround` off, for `assemblies`: the test shows its workaround is
/// needed.
fn needs(
    workaround: Workaround,
    assemblies: &[Assembly],
    check: impl Fn(Assembly, Option<Workaround>) -> Result<(), String>,
) {
    for &assembly in assemblies {
        if let Err(e) = check(assembly, None) {
            panic!("{assembly:?} with every workaround: {e}");
        }
        assert!(
            check(assembly, Some(workaround)).is_err(),
            "{assembly:?}: the test passes with {workaround:?} off, so it does not show the trap"
        );
    }
}

#[test]
fn trap_sleeping_bodies_keep_responding_after_a_long_hover() {
    // A still hover makes rapier put a sleep-enabled body to sleep within
    // 2 s; forces added with wake_up = false are then ignored.
    needs(Workaround::KeepAwake, &ASSEMBLIES, |assembly, off| {
        let payload = lateral_payload();
        let mut mb = multibody_without(assembly, Some(&payload), off);
        let mut eq = equations(Some(&payload));
        let hover = eq.hover_trim(Vehicle::paper().actuator()).unwrap();
        open_loop_difference(&mut mb, &mut eq, &hover, 3000);
        let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 500);
        assert!(eq.state().q_GB.angle() > MIN_TURN_RAD, "the test needs the vehicle to turn");
        (rad < SHORT_RUN_RAD && m < SHORT_RUN_M).then_some(()).ok_or(format!("{rad:e} rad, {m:e} m"))
    });
}

#[test]
fn trap_forces_and_torques_are_reset_every_step() {
    // User forces and torques accumulate until reset, and reset_forces()
    // does not clear torques: after the loads stop, nothing may linger.
    needs(Workaround::ResetTorques, &ASSEMBLIES, |assembly, off| {
        let payload = lateral_payload();
        let mut mb = multibody_without(assembly, Some(&payload), off);
        let mut eq = equations(Some(&payload));
        let (rad1, m1) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 300);
        let (rad2, m2) = open_loop_difference(&mut mb, &mut eq, &MotorLoads::default(), 300);
        let (rad, m) = (rad1.max(rad2), m1.max(m2));
        (rad < SHORT_RUN_RAD && m < SHORT_RUN_M).then_some(()).ok_or(format!("{rad:e} rad, {m:e} m"))
    });
}

#[test]
fn trap_lever_arm_is_about_the_centre_of_mass() {
    // Loads must be taken about the CoM of the body they act on (rapier's
    // add_force_at_point uses the world CoM as it was at the call), not about
    // O, and from the pose just set: far from the origin a stale CoM would
    // mean a lever arm of ~100 m. Taking the lever about O instead costs
    // 5e-2 rad here.
    for assembly in ASSEMBLIES {
        let payload = lateral_payload();
        let mut mb = multibody(assembly, Some(&payload));
        let mut eq = equations(Some(&payload));
        let s0 = BodyState {
            p_GO_G: Vector3::new(100.0, -50.0, 20.0),
            q_GB: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
            v_GO_B: Vector3::new(1.0, 0.5, -0.2),
            w_GB_B: Vector3::new(0.2, -0.1, 0.4),
        };
        mb.set_state(&s0);
        eq.set_state(&s0);
        let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 200);
        assert!(rad < SHORT_RUN_RAD && m < SHORT_RUN_M, "{assembly:?}: {rad:e} rad, {m:e} m");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// linvel() is the CoM velocity and angvel() is in world axes: sensing
    /// must convert both, and setting the state must invert the conversion.
    #[test]
    fn trap_com_velocity_and_world_angular_velocity_round_trip(payload in payload(), s in state()) {
        for assembly in ASSEMBLIES {
            let mut mb = multibody(assembly, Some(&payload));
            mb.set_state(&s);
            let back = mb.state();
            prop_assert!((back.p_GO_G - s.p_GO_G).amax() < ROUND_TRIP, "{assembly:?} position");
            prop_assert!(back.q_GB.angle_to(&s.q_GB) < ROUND_TRIP, "{assembly:?} attitude");
            prop_assert!((back.v_GO_B - s.v_GO_B).amax() < ROUND_TRIP, "{assembly:?} v_GO_B {} vs {}", back.v_GO_B, s.v_GO_B);
            prop_assert!((back.w_GB_B - s.w_GB_B).amax() < ROUND_TRIP, "{assembly:?} w_GB_B {} vs {}", back.w_GB_B, s.w_GB_B);
        }
    }
}

#[test]
fn trap_gravity_points_down_z() {
    // rapier's default gravity is (0, -9.81, 0).
    needs(Workaround::GravityAlongZ, &ASSEMBLIES, |assembly, off| {
        let mut mb = multibody_without(assembly, None, off);
        for _ in 0..1000 {
            mb.advance(&MotorLoads::default(), 1e-3);
        }
        let p = mb.state().p_GO_G;
        // Semi-implicit Euler falls g t h / 2 too far, h the substep length.
        let options = MultibodyOptions::new(assembly);
        let h = options.max_engine_dt() / options.substeps().get() as f64;
        let expected_z = -0.5 * 9.81 - 9.81 * h / 2.0;
        if (p.z - expected_z).abs() >= EXACT_IN_EULER {
            return Err(format!("z = {} vs {expected_z}", p.z));
        }
        (p.xy().amax() < ROUND_TRIP).then_some(()).ok_or(format!("fell sideways to {p}"))
    });
}

#[test]
fn trap_default_density_adds_no_mass() {
    // A collider whose mass is not set gets density 1 and adds mass.
    let ours = Vehicle::paper().with_payload(&lateral_payload()).mass_properties();
    for assembly in ASSEMBLIES {
        let engine = multibody(assembly, Some(&lateral_payload())).engine_mass_properties();
        assert!(
            (engine.mass - ours.mass).abs() < MASS_PROPERTIES_RELATIVE * ours.mass,
            "{assembly:?}: {} kg vs {} kg",
            engine.mass,
            ours.mass
        );
    }
}

#[test]
fn trap_explicit_inertia_is_read_in_collider_axes() {
    // The centre cylinder is rotated (parry's cylinder axis is local y); its
    // explicit inertia must be given in the collider's axes.
    let ours = Vehicle::paper().mass_properties();
    for assembly in ASSEMBLIES {
        let engine = multibody(assembly, None).engine_mass_properties();
        let d = (engine.I_O_B - ours.I_O_B).amax() / ours.I_O_B.amax();
        assert!(d < MASS_PROPERTIES_RELATIVE, "{assembly:?}: inertia off by {d:e} relative");
    }
}

#[test]
fn trap_multibody_joint_damping_is_zero() {
    // Every free DOF of a multibody gets a damping of 0.1 by default: a 5
    // rad/s spin would decay to 1.9 rad/s in 0.5 s (welded: the compound
    // body is no multibody).
    needs(Workaround::ZeroJointDamping, &[Assembly::Welded], |assembly, off| {
        let mut mb = multibody_without(assembly, None, off);
        mb.set_state(&BodyState { w_GB_B: Vector3::new(0.0, 0.0, 5.0), ..BodyState::at_rest_level() });
        for _ in 0..500 {
            mb.advance(&MotorLoads::default(), 1e-3);
        }
        let w = mb.state().w_GB_B;
        // A spin about a principal axis through the CoG stays exact.
        ((w.z - 5.0).abs() < EXACT_IN_EULER && w.xy().amax() < EXACT_IN_EULER)
            .then_some(())
            .ok_or(format!("w = {w}"))
    });
}

#[test]
fn trap_no_contacts_between_overlapping_parts() {
    // Welded links overlap (motors and propellers, frames and centre):
    // contacts between them corrupt the motion. Two guards: every collider
    // is in no collision group, and the multibody's self-contacts are off.
    for assembly in ASSEMBLIES {
        let mb = multibody(assembly, Some(&lateral_payload()));
        for (_, c) in mb.world().colliders.iter() {
            assert_eq!(c.collision_groups(), InteractionGroups::none(), "{assembly:?}");
        }
        for multibody in mb.world().multibody_joints.multibodies() {
            assert!(!multibody.self_contacts_enabled(), "{assembly:?}");
        }
    }
    // And the welded vehicle holds a still hover.
    let payload = lateral_payload();
    let mut mb = multibody(Assembly::Welded, Some(&payload));
    let hover = equations(Some(&payload)).hover_trim(Vehicle::paper().actuator()).unwrap();
    for _ in 0..2000 {
        mb.advance(&hover, 1e-3);
    }
    assert!(mb.state().p_GO_G.amax() < EXACT_IN_EULER, "hover drifted to {}", mb.state().p_GO_G);
}

#[test]
fn trap_free_root_keeps_the_cog_on_a_straight_line() {
    // The free root integrates its origin with the velocity the dynamics
    // treat as its CoM velocity; unless the root sits at the composite CoG,
    // the CoG of a spinning free assembly drifts at first order.
    for assembly in ASSEMBLIES {
        let payload = lateral_payload();
        let mut mb = multibody(assembly, Some(&payload));
        let r_G = Vehicle::paper().with_payload(&payload).mass_properties().p_OC_B;
        mb.set_state(&BodyState { w_GB_B: Vector3::new(1.0, 0.1, 5.0), ..BodyState::at_rest_level() });
        let cog = |s: &BodyState| s.p_GO_G + s.q_GB * r_G;
        let s0 = mb.state();
        let (c0, v0) = (cog(&s0), s0.v_GO_G() + (s0.q_GB * s0.w_GB_B).cross(&(s0.q_GB * r_G)));
        let mut worst = 0.0f64;
        for k in 1..=2000 {
            mb.advance(&MotorLoads::default(), 1e-3);
            let t = k as f64 * 1e-3;
            // Horizontally gravity does nothing: a straight line, exact in
            // semi-implicit Euler.
            worst = worst.max((cog(&mb.state()) - (c0 + v0 * t)).xy().amax());
        }
        assert!(worst < EXACT_IN_EULER, "{assembly:?}: CoG left its line by {worst:e} m");
    }
}

#[test]
fn trap_velocities_are_read_from_the_generalized_velocity() {
    // Link velocities are one substep stale after step(). A constant yaw
    // moment on the unloaded vehicle (principal axis through the CoG) gives
    // w_z = tau t / I_zz, which semi-implicit Euler reproduces exactly.
    let ours = Vehicle::paper().mass_properties();
    let reaction = [0.0, 0.1, 0.0, 0.1];
    let loads = MotorLoads { thrust: [0.0; 4], reaction };
    for assembly in ASSEMBLIES {
        let mut mb = multibody(assembly, None);
        for k in 1..=10 {
            mb.advance(&loads, 1e-3);
            let expected = 0.2 * (k as f64 * 1e-3) / ours.I_C_B[(2, 2)];
            let w = mb.state().w_GB_B.z;
            assert!(
                (w - expected).abs() < EXACT_IN_EULER * expected,
                "{assembly:?} tick {k}: {w} vs {expected}"
            );
        }
    }
}

#[test]
fn trap_welded_uses_one_substep() {
    // With several substeps, forces applied to multibody links make the
    // error grow about tenfold (Jacobians re-evaluated, forces frozen).
    assert_eq!(MultibodyOptions::new(Assembly::Welded).substeps().get(), 1);
    let payload = lateral_payload();
    let mut mb = multibody(Assembly::Welded, Some(&payload));
    let mut eq = equations(Some(&payload));
    let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 2000);
    assert!(rad < WELDED_TUMBLE_RAD && m < WELDED_TUMBLE_M, "{rad:e} rad, {m:e} m");
}
