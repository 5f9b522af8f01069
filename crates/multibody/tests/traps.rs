//! One regression test per rapier trap of docs/multibody.md's trap table that
//! applies to this crate. Each test exercises the situation the trap
//! corrupts and runs its check twice: with every workaround on (it must
//! hold) and with its own workaround switched off through
//! [`MultibodyOptions::without`] (it must fail), so the suite itself shows
//! that each workaround is needed. `docs/multibody.md` lists what each
//! removal does.
#![allow(non_snake_case)]

mod common;

use common::*;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use quadcog_multibody::{Assembly, EngineFault, MultibodyModel, MultibodyOptions, Workaround};
use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{PayloadChange, Vehicle, change_payload};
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

/// Asserts that `check` holds on every assembly with every workaround on,
/// and fails with `workaround` off on each assembly of `bites` (those the
/// trap can corrupt): the test shows its workaround is needed.
fn needs(
    workaround: Workaround,
    bites: &[Assembly],
    check: impl Fn(Assembly, Option<Workaround>) -> Result<(), String>,
) {
    for assembly in ASSEMBLIES {
        if let Err(e) = check(assembly, None) {
            panic!("{assembly:?} with every workaround: {e}");
        }
    }
    for &assembly in bites {
        match check(assembly, Some(workaround)) {
            // What the removal does (shown with --nocapture).
            Err(e) => eprintln!("{assembly:?} without {workaround:?}: {e}"),
            Ok(()) => {
                panic!("{assembly:?}: the test passes with {workaround:?} off, so it does not show the trap")
            }
        }
    }
}

/// Whether the open-loop differences are within the short-run bounds.
fn short_run(rad: f64, m: f64) -> Result<(), String> {
    (rad < SHORT_RUN_RAD && m < SHORT_RUN_M).then_some(()).ok_or(format!("{rad:e} rad, {m:e} m"))
}

/// A state far from the origin, tilted, moving and spinning.
fn far_tumbling_state() -> BodyState {
    BodyState {
        p_GO_G: Vector3::new(100.0, -50.0, 20.0),
        q_GB: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
        v_GO_B: Vector3::new(1.0, 0.5, -0.2),
        w_GB_B: Vector3::new(0.2, -0.1, 0.4),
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
        short_run(rad, m)
    });
}

#[test]
fn trap_forces_and_torques_are_reset_every_step() {
    // User forces and torques accumulate until reset, and reset_forces()
    // does not clear torques: after the loads stop, nothing may linger.
    for workaround in [Workaround::ResetForces, Workaround::ResetTorques] {
        needs(workaround, &ASSEMBLIES, |assembly, off| {
            let payload = lateral_payload();
            let mut mb = multibody_without(assembly, Some(&payload), off);
            let mut eq = equations(Some(&payload));
            let (rad1, m1) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 300);
            let (rad2, m2) = open_loop_difference(&mut mb, &mut eq, &MotorLoads::default(), 300);
            short_run(rad1.max(rad2), m1.max(m2))
        });
    }
}

#[test]
fn trap_lever_arm_is_about_the_centre_of_mass() {
    // Loads must be taken about the CoM of the body they act on (rapier's
    // add_force_at_point uses the world CoM as it was at the call), not about
    // O, and from the pose just set: far from the origin a stale CoM would
    // mean a lever arm of ~100 m. In rapier 0.36.1 set_position refreshes
    // the world CoM, so add_force_at_point gives the same moments to 1e-16
    // (docs/multibody.md): no workaround to switch. The switch here is the
    // engine mutant that takes the lever about O.
    for assembly in ASSEMBLIES {
        let check = |options: MultibodyOptions| {
            let payload = lateral_payload();
            let mut mb = MultibodyModel::new(&vehicle(Some(&payload)), options);
            let mut eq = equations(Some(&payload));
            mb.set_state(&far_tumbling_state());
            eq.set_state(&far_tumbling_state());
            let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 200);
            short_run(rad, m)
        };
        let options = MultibodyOptions::new(assembly);
        check(options).unwrap_or_else(|e| panic!("{assembly:?}: {e}"));
        assert!(
            check(options.with_fault(EngineFault::LeverArmAboutO)).is_err(),
            "{assembly:?}: passes with the lever about O"
        );
    }
}

#[test]
fn trap_velocities_are_converted_to_the_centre_of_mass_and_world_axes() {
    // linvel() is the CoM velocity and angvel() is in world axes. Copying
    // the state's velocities in unconverted, and back out the same way,
    // round-trips exactly (the proptest below cannot see it), but flies the
    // wrong motion: only a comparison with the equations shows the trap.
    needs(Workaround::ConvertVelocities, &ASSEMBLIES, |assembly, off| {
        let payload = lateral_payload();
        let mut mb = multibody_without(assembly, Some(&payload), off);
        let mut eq = equations(Some(&payload));
        mb.set_state(&far_tumbling_state());
        eq.set_state(&far_tumbling_state());
        let (rad, m) = open_loop_difference(&mut mb, &mut eq, &MotorLoads::default(), 200);
        short_run(rad, m)
    });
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
            mb.advance(&Input::still_air(MotorLoads::default()), 1e-3);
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
    needs(Workaround::ColliderMassSet, &ASSEMBLIES, |assembly, off| {
        let engine = multibody_without(assembly, Some(&lateral_payload()), off).engine_mass_properties();
        ((engine.mass - ours.mass).abs() < MASS_PROPERTIES_RELATIVE * ours.mass)
            .then_some(())
            .ok_or(format!("{} kg vs {} kg", engine.mass, ours.mass))
    });
}

#[test]
fn trap_explicit_inertia_is_read_in_collider_axes() {
    // The centre cylinder is rotated (parry's cylinder axis is local y); its
    // explicit inertia must be given in the collider's axes.
    let ours = Vehicle::paper().mass_properties();
    needs(Workaround::InertiaInColliderAxes, &ASSEMBLIES, |assembly, off| {
        let engine = multibody_without(assembly, None, off).engine_mass_properties();
        let d = (engine.I_O_B - ours.I_O_B).amax() / ours.I_O_B.amax();
        (d < MASS_PROPERTIES_RELATIVE).then_some(()).ok_or(format!("inertia off by {d:e} relative"))
    });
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
            mb.advance(&Input::still_air(MotorLoads::default()), 1e-3);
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
    // is in no collision group, and the multibody's self-contacts are off
    // (shown with the colliders inserted, `OwnInertiaSum` off: by default
    // the bodies carry none).
    for assembly in ASSEMBLIES {
        assert_eq!(multibody(assembly, Some(&lateral_payload())).world().colliders.len(), 0);
        let options = MultibodyOptions::new(assembly).without(Workaround::OwnInertiaSum);
        let mb = MultibodyModel::new(&vehicle(Some(&lateral_payload())), options);
        assert!(!mb.world().colliders.is_empty(), "{assembly:?}: the colliders are inserted");
        for (_, c) in mb.world().colliders.iter() {
            assert_eq!(c.collision_groups(), InteractionGroups::none(), "{assembly:?}");
        }
        for multibody in mb.world().multibody_joints.multibodies() {
            assert!(!multibody.self_contacts_enabled(), "{assembly:?}");
        }
    }
    // And the vehicle tumbles as the equations say, which it does not with
    // both guards off: 44 active contact pairs, 3.1 rad off in 2 s (a still
    // hover does not show it). Welded only: colliders of one compound body
    // never touch. The bodies carry their colliders here: with
    // `OwnInertiaSum` (on by default) they carry only their mass
    // properties, and nothing could touch.
    needs(Workaround::NoContacts, &[Assembly::Welded], |assembly, off| {
        let payload = lateral_payload();
        let options = MultibodyOptions::new(assembly).without(Workaround::OwnInertiaSum);
        let options = off.map_or(options, |w| options.without(w));
        let mut mb = MultibodyModel::new(&vehicle(Some(&payload)), options);
        let mut eq = equations(Some(&payload));
        let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 500);
        let touching = mb.world().narrow_phase.contact_pairs().filter(|p| p.has_any_active_contact()).count();
        short_run(rad, m).map_err(|e| format!("{e} ({touching} contact pairs touching)"))
    });
}

#[test]
fn trap_free_root_keeps_the_cog_on_a_straight_line() {
    // The free root integrates its origin with the velocity the dynamics
    // treat as its CoM velocity; unless the root sits at the composite CoG,
    // the CoG of a spinning free assembly drifts at first order (welded: the
    // compound body has no root).
    needs(Workaround::RootAtCompositeCog, &[Assembly::Welded], |assembly, off| {
        let payload = lateral_payload();
        let mut mb = multibody_without(assembly, Some(&payload), off);
        let r_G = Vehicle::paper().with_payload(&payload).mass_properties().p_OC_B;
        mb.set_state(&BodyState { w_GB_B: Vector3::new(1.0, 0.1, 5.0), ..BodyState::at_rest_level() });
        let cog = |s: &BodyState| s.p_GO_G + s.q_GB * r_G;
        let s0 = mb.state();
        let (c0, v0) = (cog(&s0), s0.v_GO_G() + (s0.q_GB * s0.w_GB_B).cross(&(s0.q_GB * r_G)));
        let mut worst = 0.0f64;
        for k in 1..=2000 {
            mb.advance(&Input::still_air(MotorLoads::default()), 1e-3);
            let t = k as f64 * 1e-3;
            // Horizontally gravity does nothing: a straight line, exact in
            // semi-implicit Euler.
            worst = worst.max((cog(&mb.state()) - (c0 + v0 * t)).xy().amax());
        }
        (worst < EXACT_IN_EULER).then_some(()).ok_or(format!("CoG left its line by {worst:e} m"))
    });
}

#[test]
fn trap_velocities_are_read_from_the_generalized_velocity() {
    // Link velocities are one substep stale after step(). A constant yaw
    // moment on the unloaded vehicle (principal axis through the CoG) gives
    // w_z = tau t / I_zz, which semi-implicit Euler reproduces exactly
    // (welded: the compound body's velocities are current).
    let ours = Vehicle::paper().mass_properties();
    let reaction = [0.0, 0.1, 0.0, 0.1];
    let loads = MotorLoads { thrust: [0.0; 4], reaction };
    needs(Workaround::GeneralizedVelocity, &[Assembly::Welded], |assembly, off| {
        let mut mb = multibody_without(assembly, None, off);
        for k in 1..=10 {
            mb.advance(&Input::still_air(loads), 1e-3);
            let expected = 0.2 * (k as f64 * 1e-3) / ours.I_C_B[(2, 2)];
            let w = mb.state().w_GB_B.z;
            if (w - expected).abs() >= EXACT_IN_EULER * expected {
                return Err(format!("tick {k}: {w} vs {expected}"));
            }
        }
        Ok(())
    });
}

#[test]
fn trap_welded_uses_one_substep() {
    // With several substeps, forces applied to multibody links make the
    // error grow about tenfold (Jacobians re-evaluated, forces frozen).
    assert_eq!(MultibodyOptions::new(Assembly::Welded).substeps().get(), 1);
    let payload = lateral_payload();
    let check = |off| {
        let mut mb = multibody_without(Assembly::Welded, Some(&payload), off);
        let mut eq = equations(Some(&payload));
        let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 2000);
        (rad < WELDED_TUMBLE_RAD && m < WELDED_TUMBLE_M).then_some(()).ok_or(format!("{rad:e} rad, {m:e} m"))
    };
    check(None).unwrap();
    assert!(check(Some(Workaround::OneWeldedSubstep)).is_err(), "passes with four substeps");
}

#[test]
fn trap_velocity_of_the_centre_of_mass_is_kept_at_a_payload_change() {
    // rapier keeps a body's linvel, the velocity of its centre of mass,
    // when a collider leaves; the centre of mass moves with the payload, so
    // unless the velocities are set again from the state of O, O's
    // velocity jumps at a release (by w x the CoG shift: 4.2e-3 m/s here).
    // Welded: the tree is rebuilt, and its state set, at every change.
    needs(Workaround::VelocitiesAtChange, &[Assembly::Compound], |assembly, off| {
        let payload = lateral_payload();
        let mut mb = multibody_without(assembly, Some(&payload), off);
        mb.set_state(&far_tumbling_state());
        let before = mb.state();
        change_payload(&mut mb, &PayloadChange::Release);
        let after = mb.state();
        let jump = (after.v_GO_B - before.v_GO_B).amax().max((after.w_GB_B - before.w_GB_B).amax());
        (jump < ROUND_TRIP).then_some(()).ok_or(format!("the state of O jumped by {jump:e} at a release"))
    });
}

#[test]
fn trap_mass_properties_are_recomputed_at_a_payload_change() {
    // Removing or adding a collider leaves the body's mass properties as
    // they were until rapier's next step recomputes them; the loads of
    // that step would act on the old CoG. Recompute at once: right after a
    // release (and a grasp) the engine holds the vehicle crate's mass
    // properties.
    needs(Workaround::RecomputeMassAtChange, &[Assembly::Compound], |assembly, off| {
        let payload = lateral_payload();
        let mut mb = multibody_without(assembly, Some(&payload), off);
        mb.set_state(&far_tumbling_state());
        change_payload(&mut mb, &PayloadChange::Release);
        let (engine, ours) = (mb.engine_mass_properties(), Vehicle::paper().mass_properties());
        if (engine.mass - ours.mass).abs() >= MASS_PROPERTIES_RELATIVE * ours.mass {
            return Err(format!("after a release: {} kg vs {} kg", engine.mass, ours.mass));
        }
        change_payload(&mut mb, &PayloadChange::Grasp(payload));
        let (engine, ours) = (mb.engine_mass_properties(), vehicle(Some(&payload)).mass_properties());
        let d = (engine.p_OC_B - ours.p_OC_B).amax();
        (d < MASS_PROPERTIES_RELATIVE).then_some(()).ok_or(format!("after a grasp the CoG is {d:e} m off"))
    });
}

#[test]
fn trap_small_inertias_are_summed_outside_rapier() {
    // Rapier sums a body's colliders and diagonalises the sum with glamx's
    // closed-form 3x3 solver, whose absolute threshold returns the x axis as
    // an eigenvector for small inertias: the Crazyflie (2.4e-5 kg m^2) with
    // a 5 g payload off its axes came out 1 % wrong. The paper vehicle's
    // (2e-2) does not show it: the trap depends on the scale.
    let vehicle =
        Vehicle::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/vehicles/crazyflie2-plus.toml"))
            .expect("the shipped Crazyflie")
            .with_payload(
                &quadcog_vehicle::Payload::new(0.005, Vector3::new(0.004, 0.003, -0.02))
                    .expect("a valid payload"),
            );
    let ours = vehicle.mass_properties();
    needs(Workaround::OwnInertiaSum, &[Assembly::Compound], |assembly, off| {
        let options = match off {
            Some(w) => MultibodyOptions::new(assembly).without(w),
            None => MultibodyOptions::new(assembly),
        };
        let engine = MultibodyModel::new(&vehicle, options).engine_mass_properties();
        let d = (engine.I_C_B - ours.I_C_B).amax() / ours.I_C_B.amax();
        (d < MASS_PROPERTIES_RELATIVE)
            .then_some(())
            .ok_or(format!("inertia about the CoG off by {d:e} relative"))
    });
}
