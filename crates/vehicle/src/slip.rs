//! Slips: one number of a vehicle (or its payload), named by its
//! [`Number`], multiplied by a factor, so that a deliberately wrong copy of
//! a model can be built from data.

use nalgebra::Vector3;
use quadcog_input::{FieldError, Fields};

use crate::description::{InertiaTensorSpec, PartSpec, VehicleSpec};
use crate::mass::shape_principal_inertia;
use crate::number::{Number, PartNumber, RotorBody};
use crate::vehicle::{Payload, Vehicle};

const FIELDS: Fields<'static> = Fields::new("slip");

fn scale(field: &str, x: &mut f64, factor: f64) -> Result<(), FieldError> {
    if *x == 0.0 {
        return Err(FIELDS.invalid(field, "is zero: a relative slip cannot change it"));
    }
    *x *= factor;
    Ok(())
}

/// Slips `number` of one part description.
fn slip_part(field: &str, part: &mut PartSpec, number: PartNumber, factor: f64) -> Result<(), FieldError> {
    match number {
        // A shape-derived inertia follows the mass; an explicit one stays.
        PartNumber::Mass => scale(field, &mut part.mass, factor),
        PartNumber::Inertia(i) => {
            if part.inertia_tensor.is_some() {
                return Err(FIELDS.invalid(
                    field,
                    "names nothing: the part has a full inertia_tensor (slip inertia_tensor.<ixx|iyy|izz|ixy|ixz|iyz>)",
                ));
            }
            let mut inertia = match (part.inertia, &part.shape) {
                (Some(inertia), _) => inertia,
                (None, Some(shape)) => shape_principal_inertia(shape, part.mass),
                (None, None) => {
                    return Err(
                        FIELDS.invalid(field, "names nothing: the part has neither a shape nor an inertia")
                    );
                }
            };
            scale(field, &mut inertia[i], factor)?;
            part.inertia = Some(inertia);
            Ok(())
        }
        PartNumber::InertiaTensor(key) => {
            let tensor = part.inertia_tensor.as_mut().ok_or_else(|| {
                FIELDS.invalid(field, "names nothing: the part has no inertia_tensor (slip inertia.<i>)")
            })?;
            let entry = tensor.entry_mut(key).ok_or_else(|| {
                FIELDS.invalid(field, format!("{key:?} is not one of {:?}", InertiaTensorSpec::KEYS))
            })?;
            scale(field, entry, factor)
        }
        PartNumber::Position(i) => scale(field, &mut part.position[i], factor),
    }
}

fn part_by_name<'a>(spec: &'a mut VehicleSpec, name: &str) -> Option<&'a mut PartSpec> {
    let rotors = spec.rotors.iter_mut().flat_map(|r| [r.motor.as_mut(), r.propeller.as_mut()]).flatten();
    spec.parts.iter_mut().chain(rotors).find(|p| p.name == name)
}

fn apply(vehicle: &Vehicle, path: &str, factor: f64) -> Result<Vehicle, FieldError> {
    FIELDS.finite(path, factor)?;
    let number = Number::parse(path)?;
    let mut spec = vehicle.spec().clone();
    let mut payload = vehicle.payload();
    let no_aero = || FIELDS.invalid(path, "names nothing: no [aero] section");
    match &number {
        Number::PayloadMass | Number::PayloadPosition(_) => {
            let p = payload.ok_or_else(|| FIELDS.invalid(path, "names nothing: no payload aboard"))?;
            let (mut mass, mut l) = (p.mass(), p.p_OL_B());
            match number {
                Number::PayloadPosition(i) => scale(path, &mut l[i], factor)?,
                _ => scale(path, &mut mass, factor)?,
            }
            payload =
                Some(Payload::new(mass, Vector3::from(l)).map_err(|e| FIELDS.invalid(path, e.problem))?);
        }
        Number::Part(name, what) => {
            let part = part_by_name(&mut spec, name)
                .ok_or_else(|| FIELDS.invalid(path, format!("no part named {name:?}")))?;
            slip_part(path, part, *what, factor)?;
        }
        &Number::RotorJoint(n, _) | &Number::RotorBody(n, ..) | &Number::ReactionSign(n) => {
            let rotor = spec
                .rotors
                .iter_mut()
                .find(|r| r.index == n)
                .ok_or_else(|| FIELDS.invalid(path, format!("no rotor with index {n}")))?;
            match number {
                Number::RotorJoint(_, i) => scale(path, &mut rotor.joint[i], factor)?,
                Number::RotorBody(_, which, what) => {
                    let part = match which {
                        RotorBody::Motor => &mut rotor.motor,
                        RotorBody::Propeller => &mut rotor.propeller,
                    };
                    let part = part.as_mut().ok_or_else(|| {
                        FIELDS.invalid(path, format!("names nothing: rotor {n} has no {} body", which.name()))
                    })?;
                    slip_part(path, part, what, factor)?
                }
                _ => scale(path, &mut rotor.reaction_sign, factor)?,
            }
        }
        Number::MotorTimeConstant => {
            let motor = spec
                .motor
                .as_mut()
                .ok_or_else(|| FIELDS.invalid(path, "names nothing: no [motor] section"))?;
            scale(path, &mut motor.time_constant, factor)?;
        }
        &Number::RotorDrag => scale(path, &mut spec.aero.as_mut().ok_or_else(no_aero)?.rotor_drag, factor)?,
        &Number::DragArea(i) => {
            scale(path, &mut spec.aero.as_mut().ok_or_else(no_aero)?.drag_area[i], factor)?
        }
        &Number::CentreOfPressure(i) => {
            scale(path, &mut spec.aero.as_mut().ok_or_else(no_aero)?.centre_of_pressure[i], factor)?
        }
        Number::AirDensity => scale(path, &mut spec.aero.as_mut().ok_or_else(no_aero)?.air_density, factor)?,
    }
    let slipped = Vehicle::from_spec(&spec, vehicle.origin())
        .map_err(|e| FIELDS.invalid(path, format!("makes the vehicle invalid: {e}")))?;
    let slipped = match payload {
        Some(p) => slipped.with_payload(&p),
        None => slipped,
    };
    // What the scenario checks of the vehicle it flies, the slipped copy
    // passes too.
    match slipped.composite_problem() {
        Some(problem) => Err(FIELDS.invalid(path, format!("makes the vehicle invalid: {problem}"))),
        None => Ok(slipped),
    }
}

impl Vehicle {
    /// The same vehicle with one number multiplied by `factor`: a slip,
    /// for showing that the cross-check catches a wrong model. `path` uses
    /// the vehicle file's names, arrays 0-based (`part.<name>.mass`,
    /// `part.<name>.inertia.<i>`, `part.<name>.position.<i>` for any part
    /// by name, motors and propellers included; `rotor.<index>.joint.<i>`,
    /// `rotor.<index>.motor.mass`, `rotor.<index>.propeller.mass`,
    /// `rotor.<index>.reaction_sign`; `payload.mass`,
    /// `payload.position.<i>`; `motor.time_constant`; `aero.rotor_drag`,
    /// `aero.drag_area.<i>`, `aero.centre_of_pressure.<i>`,
    /// `aero.air_density`). A shape-derived inertia becomes explicit
    /// with the one entry slipped. A path that names nothing, a value of
    /// zero (no relative change), or a slip that makes the vehicle invalid
    /// is an error naming the path (origin `slip`).
    pub fn with_slip(&self, path: &str, factor: f64) -> Result<Self, FieldError> {
        apply(self, path, factor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sums and products of a few numbers of order one: a few ulps.
    const ARITHMETIC: f64 = 1e-12;

    #[test]
    fn a_slip_changes_one_number_of_one_copy() {
        let v = Vehicle::paper();
        let s = v.with_slip("part.centre.mass", 1.01).unwrap();
        assert!((s.mass_properties().mass - v.mass_properties().mass - 0.0109832).abs() < ARITHMETIC);
        let s = v.with_slip("rotor.2.reaction_sign", -1.0).unwrap();
        assert_eq!(s.rotors()[1].reaction_sign, -1.0);
        let s = v.with_slip("part.motor-3.position.0", 1.1).unwrap();
        assert!(s.parts().iter().any(|p| p.name == "motor-3" && (p.p_OAcm_B.x + 0.3135).abs() < ARITHMETIC));
        let loaded = v.with_payload(&Payload::new(0.2, Vector3::new(0.02, 0.0, -0.15)).unwrap());
        let s = loaded.with_slip("payload.position.2", 2.0).unwrap();
        assert_eq!(s.payload().unwrap().p_OL_B().z, -0.3);
        // A shape inertia becomes explicit with one entry changed.
        let s = v.with_slip("part.motor-1.inertia.1", 1.5).unwrap();
        let (a, b) = (
            v.parts().iter().find(|p| p.name == "motor-1").unwrap(),
            s.parts().iter().find(|p| p.name == "motor-1").unwrap(),
        );
        assert!((b.I_Acm_B[(1, 1)] / a.I_Acm_B[(1, 1)] - 1.5).abs() < ARITHMETIC);
        assert_eq!(b.I_Acm_B[(0, 0)], a.I_Acm_B[(0, 0)]);
    }

    /// The aero numbers slip like the others; without `[aero]` the paths
    /// name nothing.
    #[test]
    fn aero_numbers_slip() {
        let text = format!(
            "{}\n[aero]\nrotor_drag = 0.02\ndrag_area = [0.01, 0.02, 0.05]\ncentre_of_pressure = [0.0, 0.0, 0.01]\n",
            crate::PAPER_VEHICLE_TOML
        );
        let v = Vehicle::from_toml_str(&text, "aero.toml").unwrap();
        let a = |v: &Vehicle| *v.aero().unwrap();
        assert_eq!(a(&v.with_slip("aero.rotor_drag", 2.0).unwrap()).rotor_drag, 0.04);
        assert_eq!(a(&v.with_slip("aero.drag_area.1", 2.0).unwrap()).drag_area.y, 0.04);
        assert_eq!(a(&v.with_slip("aero.centre_of_pressure.2", 3.0).unwrap()).p_OCp_B.z, 0.03);
        assert_eq!(a(&v.with_slip("aero.air_density", 0.5).unwrap()).air_density, 0.6125);
        for path in ["aero.centre_of_pressure.0", "aero.colour", "aero.drag_area.3"] {
            assert!(v.with_slip(path, 1.1).is_err(), "{path}");
        }
        let e = Vehicle::paper().with_slip("aero.rotor_drag", 1.1).unwrap_err();
        assert!(e.to_string().contains("no [aero] section"), "{e}");
    }

    /// A payload slipped to 1e300 kg leaves no rigid body (its inertia
    /// about the CoG rounds away): refused here, where the equation model
    /// used to panic on it.
    #[test]
    fn a_slip_that_leaves_no_rigid_body_is_refused() {
        let loaded =
            Vehicle::paper().with_payload(&Payload::new(0.2, Vector3::new(0.02, 0.0, -0.15)).unwrap());
        let e = loaded.with_slip("payload.mass", 1e300).unwrap_err().to_string();
        assert!(
            e.starts_with("slip: payload.mass: makes the vehicle invalid: its inertia about the CoG"),
            "{e}"
        );
        assert!(!e.contains("000000000000"), "numbers in short form: {e}");
        assert!(loaded.composite_problem().is_none());
    }

    #[test]
    fn bad_slips_are_one_line_errors_naming_the_path() {
        let v = Vehicle::paper();
        for (path, factor, words) in [
            ("part.nothere.mass", 1.1, "no part named"),
            ("part.centre.colour", 1.1, "names nothing"),
            ("rotor.9.joint.0", 1.1, "no rotor"),
            ("rotor.1.joint.1", 1.1, "is zero"),
            ("rotor.1.joint.3", 1.1, "not an index"),
            ("payload.mass", 1.1, "no payload aboard"),
            ("part.centre.mass", -1.0, "makes the vehicle invalid"),
            // A thin tube sits on the triangle inequality: one moment moved
            // alone leaves every mass distribution.
            ("part.frame-x.inertia.1", 1.5, "triangle inequality"),
            ("part.centre.mass", f64::NAN, "must be finite"),
            ("wings.0", 1.1, "names nothing"),
        ] {
            let e = v.with_slip(path, factor).unwrap_err();
            let msg = e.to_string();
            assert!(msg.starts_with(&format!("slip: {path}: ")), "{msg}");
            assert!(msg.contains(words) && !msg.contains('\n'), "{path}: {msg}");
        }
    }
}
