//! The physics at a payload change, measured on every model from its states
//! just before and after, with momenta summed part by part from the vehicle
//! description (independent of the models' spatial mass matrices): at a
//! grasp of a point mass at rest, linear momentum and angular momentum about
//! the point of {G} at O are conserved and the pose does not jump; at a
//! release the state of O is continuous; after each change the model holds
//! the vehicle crate's composite mass properties. Each change goes through
//! the loop's one mapping, `quadcog_vehicle::change_payload`.
#![allow(non_snake_case)]

use nalgebra::{UnitQuaternion, Vector3};
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::{BodyState, Plant};
use quadcog_vehicle::{MassProperties, Payload, PayloadChange, Vehicle, VehiclePlant, change_payload};

/// Momenta of order 1 (kg m/s, kg m^2/s) from sums of a dozen products and
/// a 6x6 solve: a few ulps, amplified by the mass matrix's condition
/// (about 1e3 here).
const MOMENTUM_ROUNDING: f64 = 1e-12;
/// Sums of a dozen products, relative.
const MASS_PROPERTIES_RELATIVE: f64 = 1e-12;
/// Smallest velocity jump of O that shows the grasp was felt, m/s: a 0.15 kg
/// payload caught by the 1.6 kg vehicle moving at about 1.5 m/s changes its
/// velocity by about m_o / m v ~ 0.13 m/s; a tenth of that.
const EXCHANGE_FLOOR: f64 = 1e-2;

/// A state in flight: tilted, moving, spinning.
fn in_flight() -> BodyState {
    BodyState {
        p_GO_G: Vector3::new(3.0, -2.0, 1.0),
        q_GB: UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7),
        v_GO_B: Vector3::new(1.5, -0.4, 0.8),
        w_GB_B: Vector3::new(0.6, -0.3, 1.2),
    }
}

/// Linear momentum and angular momentum about the point at O, in {B},
/// summed over the vehicle's parts (each a rigid body moving with the
/// vehicle's velocity field).
fn momentum(vehicle: &Vehicle, s: &BodyState) -> (Vector3<f64>, Vector3<f64>) {
    let (mut P, mut H) = (Vector3::zeros(), Vector3::zeros());
    for part in vehicle.parts() {
        let v = s.v_GO_B + s.w_GB_B.cross(&part.p_OAcm_B);
        P += part.mass * v;
        H += part.I_Acm_B * s.w_GB_B + part.p_OAcm_B.cross(&(part.mass * v));
    }
    (P, H)
}

fn models(vehicle: &Vehicle) -> Vec<(String, Box<dyn VehiclePlant>)> {
    vec![
        (
            "equations".into(),
            Box::new(EquationModel::new(vehicle, EquationOptions::default())) as Box<dyn VehiclePlant>,
        ),
        (
            "compound".into(),
            Box::new(MultibodyModel::new(vehicle, MultibodyOptions::new(Assembly::Compound))),
        ),
        ("welded".into(), Box::new(MultibodyModel::new(vehicle, MultibodyOptions::new(Assembly::Welded)))),
    ]
}

fn payload() -> Payload {
    Payload::new(0.15, Vector3::new(0.02, -0.01, -0.12)).unwrap()
}

#[test]
fn a_grasp_conserves_momentum_and_keeps_the_pose() {
    let empty = Vehicle::paper();
    let loaded = empty.with_payload(&payload());
    let grasp = PayloadChange::Grasp(payload());
    for (name, mut plant) in models(&empty) {
        plant.set_state(&in_flight());
        let before = plant.state();
        change_payload(plant.as_mut(), &grasp);
        let after = plant.state();
        let (P0, H0) = momentum(&empty, &before);
        let (P1, H1) = momentum(&loaded, &after);
        assert!((P1 - P0).amax() < MOMENTUM_ROUNDING, "{name}: linear momentum {P0} -> {P1}");
        assert!((H1 - H0).amax() < MOMENTUM_ROUNDING, "{name}: angular momentum {H0} -> {H1}");
        assert!((after.p_GO_G - before.p_GO_G).amax() < MOMENTUM_ROUNDING, "{name}: O moved");
        assert!(after.q_GB.angle_to(&before.q_GB) < MOMENTUM_ROUNDING, "{name}: the attitude jumped");
        // And the velocities do jump: the attach is felt.
        assert!((after.v_GO_B - before.v_GO_B).amax() > EXCHANGE_FLOOR, "{name}: no momentum exchange");
    }
}

#[test]
fn a_release_keeps_the_state_of_o() {
    let loaded = Vehicle::paper().with_payload(&payload());
    for (name, mut plant) in models(&loaded) {
        plant.set_state(&in_flight());
        let before = plant.state();
        change_payload(plant.as_mut(), &PayloadChange::Release);
        let after = plant.state();
        for (what, d) in [
            ("position", (after.p_GO_G - before.p_GO_G).amax()),
            ("attitude", after.q_GB.angle_to(&before.q_GB)),
            ("velocity", (after.v_GO_B - before.v_GO_B).amax()),
            ("angular velocity", (after.w_GB_B - before.w_GB_B).amax()),
        ] {
            assert!(d < MOMENTUM_ROUNDING, "{name}: {what} jumped by {d:e} at a release");
        }
    }
}

fn assert_same(name: &str, a: &MassProperties, b: &MassProperties) {
    assert!(
        (a.mass - b.mass).abs() < MASS_PROPERTIES_RELATIVE * b.mass,
        "{name}: mass {} vs {}",
        a.mass,
        b.mass
    );
    assert!(
        (a.p_OC_B - b.p_OC_B).amax() < MASS_PROPERTIES_RELATIVE,
        "{name}: CoG {} vs {}",
        a.p_OC_B,
        b.p_OC_B
    );
    let scale = b.I_O_B.amax();
    assert!(
        (a.I_O_B - b.I_O_B).amax() < MASS_PROPERTIES_RELATIVE * scale,
        "{name}: inertia {} vs {}",
        a.I_O_B,
        b.I_O_B
    );
}

#[test]
fn after_each_change_the_models_hold_the_vehicle_crates_mass_properties() {
    let empty = Vehicle::paper();
    let loaded = empty.with_payload(&payload());
    let grasp = PayloadChange::Grasp(payload());
    let mut eq = EquationModel::new(&empty, EquationOptions::default());
    change_payload(&mut eq, &grasp);
    assert_same("equations after a grasp", eq.mass_properties(), &loaded.mass_properties());
    change_payload(&mut eq, &PayloadChange::Release);
    assert_same("equations after a release", eq.mass_properties(), &empty.mass_properties());
    for assembly in [Assembly::Compound, Assembly::Welded] {
        let mut mb = MultibodyModel::new(&empty, MultibodyOptions::new(assembly));
        mb.set_state(&in_flight());
        change_payload(&mut mb, &grasp);
        assert_same(
            &format!("{assembly} after a grasp"),
            &mb.engine_mass_properties(),
            &loaded.mass_properties(),
        );
        change_payload(&mut mb, &PayloadChange::Release);
        assert_same(
            &format!("{assembly} after a release"),
            &mb.engine_mass_properties(),
            &empty.mass_properties(),
        );
    }
}
