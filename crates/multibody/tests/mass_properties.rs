//! rapier's aggregated mass properties equal the vehicle crate's.

mod common;

use common::{ASSEMBLIES, multibody, payload};
use proptest::prelude::*;
use quadcog_vehicle::{MassProperties, Vehicle};

/// Far above rounding, far below any physics. Measured: 1e-16 relative (rounding), once the explicit
/// centre inertia is handed to rapier as principal values and frame.
const MASS_PROPERTIES_RELATIVE: f64 = 1e-9;

fn assert_same(engine: &MassProperties, ours: &MassProperties, what: &str) -> Result<(), TestCaseError> {
    let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
    prop_assert!(rel(engine.mass, ours.mass, ours.mass) < MASS_PROPERTIES_RELATIVE, "{what}: mass");
    let r_scale = ours.p_OC_B.norm().max(1e-3);
    prop_assert!((engine.p_OC_B - ours.p_OC_B).amax() / r_scale < MASS_PROPERTIES_RELATIVE, "{what}: CoG");
    let i_scale = ours.I_O_B.amax();
    prop_assert!(
        (engine.I_O_B - ours.I_O_B).amax() / i_scale < MASS_PROPERTIES_RELATIVE,
        "{what}: inertia about O {} vs {}",
        engine.I_O_B,
        ours.I_O_B
    );
    prop_assert!(
        (engine.I_C_B - ours.I_C_B).amax() / i_scale < MASS_PROPERTIES_RELATIVE,
        "{what}: about CoG"
    );
    Ok(())
}

#[test]
fn unloaded_vehicle() {
    let ours = Vehicle::paper().mass_properties();
    for assembly in ASSEMBLIES {
        assert_same(&multibody(assembly, None).engine_mass_properties(), &ours, assembly.name()).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn random_payloads(payload in payload()) {
        let ours = Vehicle::paper().with_payload(&payload).mass_properties();
        for assembly in ASSEMBLIES {
            assert_same(&multibody(assembly, Some(&payload)).engine_mass_properties(), &ours, assembly.name())?;
        }
    }
}

/// Parts turned in {B}, a full inertia tensor with products of inertia, a
/// part without a shape and rotors whose masses are ordinary parts: rapier
/// holds the same mass properties (each assembly from the same parts).
#[test]
fn turned_parts_and_full_tensors() {
    let vehicle = quadcog_testkit::turned_vehicle();
    let ours = vehicle.mass_properties();
    assert!(ours.I_O_B[(0, 1)] != 0.0, "the battery's products reach the composite");
    for assembly in ASSEMBLIES {
        let engine = quadcog_multibody::MultibodyModel::new(
            &vehicle,
            quadcog_multibody::MultibodyOptions::new(assembly),
        )
        .engine_mass_properties();
        assert_same(&engine, &ours, assembly.name()).unwrap();
    }
}
