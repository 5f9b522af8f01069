//! Composite mass properties against the paper's tables and first principles.

use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use quadcog_input::{Fields, from_toml_str};
use quadcog_vehicle::mass::point_inertia;
use quadcog_vehicle::{PAYLOAD_PART_NAME, PartRole, Payload, ShapeSpec, Vehicle, VehicleSpec};

/// Summation of eleven terms in another order: a few ulps of the largest
/// term, relative.
const REORDER_RELATIVE: f64 = 1e-13;
/// Quantities of order 1e-4 (the unloaded CoG) or differences of sums of
/// order 0.05 (which lose about 1e-17): one ulp of a unit-sized value.
const ABSOLUTE_ROUNDING: f64 = 1e-15;

#[test]
fn unloaded_vehicle_matches_table_iv() {
    /// Paper Table IV totals: Ixx = Iyy = 0.0222, Izz = 0.0510 kg m^2. The paper
    /// leaves out the propellers and the motors' own inertia; docs/model.md
    /// section 2 says the parts reproduce the table to about 1 %.
    const TABLE_IV_RELATIVE: f64 = 0.01;
    /// A sum of eleven masses against its decimal value: a few ulps, relative.
    const SUM_RELATIVE: f64 = 1e-12;
    let mp = Vehicle::paper().mass_properties();
    assert_relative_eq!(mp.mass, 1.61, max_relative = SUM_RELATIVE);
    for (i, paper) in [0.0222, 0.0222, 0.0510].into_iter().enumerate() {
        let ours = mp.I_O_B[(i, i)];
        assert!((ours - paper).abs() / paper < TABLE_IV_RELATIVE, "axis {i}: {ours} vs Table IV {paper}");
    }
    // Unloaded CoG: 4 propellers x 3 g at z = +0.02 m over 1.61 kg.
    assert_relative_eq!(
        mp.p_OC_B,
        Vector3::new(0.0, 0.0, 4.0 * 0.003 * 0.02 / 1.61),
        epsilon = ABSOLUTE_ROUNDING
    );
    // Ixx and Iyy differ (all propellers lie along x) on purpose.
    assert!(mp.I_O_B[(1, 1)] > mp.I_O_B[(0, 0)]);
}

#[test]
fn paper_payloads_match_eq_12() {
    /// Paper eq. 12 ignores that the unloaded CoG is 0.15 mm above O
    /// (propellers at z = +0.02); 0.2 mm is that offset with a margin.
    const EQ12_ABS_M: f64 = 2e-4;
    let vehicle = Vehicle::paper();
    for (m_o, l_o) in [
        (0.1, Vector3::new(0.02, 0.0, -0.15)),
        (0.2, Vector3::new(0.02, 0.0, -0.15)),
        (0.2, Vector3::new(0.02, 0.03, -0.15)),
    ] {
        let payload = Payload::new(m_o, l_o).unwrap();
        let mp = vehicle.with_payload(&payload).mass_properties();
        let eq12 = l_o * m_o / (1.61 + m_o);
        assert!(
            (mp.p_OC_B - eq12).amax() < EQ12_ABS_M,
            "m_o = {m_o}: r_G {mp_r:?} vs eq. 12 {eq12:?}",
            mp_r = mp.p_OC_B
        );
    }
}

#[test]
fn inertia_about_cog_and_origin_are_consistent() {
    /// Moving an inertia to the CoG and back: a few ulps, relative.
    const PARALLEL_AXIS_RELATIVE: f64 = 1e-14;
    /// The lateral payload's products of inertia about O are real: m x y
    /// = 0.2 * 0.02 * 0.03 = 1.2e-4 and m y z = 9e-4 kg m^2, far above these
    /// thresholds (a precondition, not a tolerance).
    const REAL_PRODUCT_XY: f64 = 1e-5;
    /// See [`REAL_PRODUCT_XY`].
    const REAL_PRODUCT_YZ: f64 = 1e-4;
    let payload = Payload::new(0.2, Vector3::new(0.02, 0.03, -0.15)).unwrap();
    let mp = Vehicle::paper().with_payload(&payload).mass_properties();
    let back = mp.I_C_B + point_inertia(&mp.p_OC_B) * mp.mass;
    assert_relative_eq!(back, mp.I_O_B, max_relative = PARALLEL_AXIS_RELATIVE);
    // A lateral payload gives real products of inertia about O.
    assert!(mp.I_O_B[(0, 1)].abs() > REAL_PRODUCT_XY && mp.I_O_B[(1, 2)].abs() > REAL_PRODUCT_YZ);
    assert_eq!(mp.I_O_B, mp.I_O_B.transpose());
}

fn reversed(spec: &VehicleSpec) -> VehicleSpec {
    let mut s = spec.clone();
    s.parts.reverse();
    s.rotors.reverse();
    s
}

proptest! {
    /// A payload adds exactly m_o (|l|^2 E - l l^T) to the inertia about O.
    #[test]
    fn payload_adds_point_inertia(m_o in 0.001f64..1.0, x in -0.3f64..0.3, y in -0.3f64..0.3, z in -0.3f64..0.3) {
        let vehicle = Vehicle::paper();
        let l = Vector3::new(x, y, z);
        let bare = vehicle.mass_properties();
        let loaded = vehicle.with_payload(&Payload::new(m_o, l).unwrap()).mass_properties();
        let added: Matrix3<f64> = loaded.I_O_B - bare.I_O_B;
        let expected = (Matrix3::identity() * l.norm_squared() - l * l.transpose()) * m_o;
        prop_assert!((added - expected).amax() < ABSOLUTE_ROUNDING, "{added} vs {expected}");
        prop_assert!((loaded.mass - bare.mass - m_o).abs() < ABSOLUTE_ROUNDING);
    }

    /// The composite does not depend on the order in which parts are listed.
    #[test]
    fn order_independent(m_o in 0.001f64..1.0, x in -0.3f64..0.3, y in -0.3f64..0.3, z in -0.3f64..0.3) {
        let spec: VehicleSpec = from_toml_str(quadcog_vehicle::PAPER_VEHICLE_TOML, &Fields::new("paper.toml")).unwrap();
        let a = Vehicle::from_spec(&spec, "a".as_ref()).unwrap();
        let b = Vehicle::from_spec(&reversed(&spec), "b".as_ref()).unwrap();
        let p = Payload::new(m_o, Vector3::new(x, y, z)).unwrap();
        let (ma, mb) = (a.with_payload(&p).mass_properties(), b.with_payload(&p).mass_properties());
        prop_assert!((ma.mass - mb.mass).abs() <= REORDER_RELATIVE * ma.mass);
        prop_assert!((ma.p_OC_B - mb.p_OC_B).amax() <= REORDER_RELATIVE);
        prop_assert!((ma.I_O_B - mb.I_O_B).amax() <= REORDER_RELATIVE * ma.I_O_B.amax());
    }
}

/// A payload is a part: `with_payload` appends one point-mass part (and
/// replaces any payload already aboard), `without_payload` removes it, and
/// the nominal mass properties are those of the vehicle without it.
#[test]
fn payload_is_the_last_part_and_nominal_mass_properties_leave_it_out() {
    let bare = Vehicle::paper();
    assert_eq!(bare.payload(), None);
    let first = Payload::new(0.1, Vector3::new(0.02, 0.0, -0.15)).unwrap();
    let second = Payload::new(0.2, Vector3::new(0.02, 0.03, -0.15)).unwrap();
    let loaded = bare.with_payload(&first).with_payload(&second);
    assert_eq!(loaded.parts().len(), bare.parts().len() + 1, "one payload at a time");
    let last = loaded.parts().last().unwrap();
    assert_eq!(
        (last.name.as_str(), last.role, &last.shape),
        (PAYLOAD_PART_NAME, PartRole::Payload, &Some(ShapeSpec::Point))
    );
    assert_eq!(last.I_Acm_B, Matrix3::zeros());
    assert_eq!(loaded.payload(), Some(second));
    assert_eq!(loaded.nominal_mass_properties(), bare.mass_properties());
    assert_eq!(loaded.without_payload(), bare);
    let mp = loaded.mass_properties();
    assert_eq!(mp.mass, bare.mass_properties().mass + 0.2);
}
