//! The validated vehicle: built once from a [`VehicleSpec`], after which every
//! number is finite and physical. `parts.rs` holds what it is made of
//! (parts, rotors, actuator, payload, air loads), `plausible.rs` the
//! bounds a real vehicle keeps, `validate.rs` the checks from a
//! description; the vehicle and what it is asked are here.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::description::{
    Actuator, AeroSpec, InertiaTensorSpec, PartSpec, PayloadSpec, RotorSpec, ShapeSpec, VehicleSpec,
};
use crate::error::VehicleError;
use crate::mass::{MassAccumulator, MassProperties, satisfies_triangle_inequality, shape_principal_inertia};
use crate::number::{BOUNDED_SECTION_FIELDS, Number};
use quadcog_input::{FieldError, Fields, from_toml_str};

mod parts;
mod plausible;
mod validate;

pub use parts::{Aero, PAYLOAD_PART_NAME, Part, PartRole, Payload, Rotor, RotorParts};
pub use plausible::{
    ARM_LENGTH_FIELD, PLAUSIBLE_AIR_DENSITY, PLAUSIBLE_ARM_LENGTH, PLAUSIBLE_MOTOR_TIME_CONSTANT,
    PLAUSIBLE_REACH_ARM_LENGTHS, PLAUSIBLE_THRUST_TO_WEIGHT, THRUST_TO_WEIGHT_FIELD,
};
use validate::Validator;

/// Number of rotors a vehicle has.
pub const ROTOR_COUNT: usize = 4;

/// A validated vehicle description.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    name: String,
    origin: PathBuf,
    /// The description it was validated from (without the payload).
    spec: VehicleSpec,
    parts: Vec<Part>,
    rotors: [Rotor; ROTOR_COUNT],
    /// The indices in `parts` of each rotor's motor and propeller, in motor
    /// order (none for a rotor whose masses live in ordinary parts).
    rotor_parts: [RotorParts; ROTOR_COUNT],
    actuator: Actuator,
    /// The motors' first-order time constant, s, when they lag.
    motor_time_constant: Option<f64>,
    /// The air's loads, when any is on.
    aero: Option<Aero>,
}

impl Vehicle {
    /// Reads and validates a vehicle file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, VehicleError> {
        let path = path.as_ref();
        let text = quadcog_input::read_file(path, quadcog_input::MAX_TOML_BYTES)?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates TOML text; `origin` labels it in error messages.
    pub fn from_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<Self, VehicleError> {
        let origin = origin.as_ref();
        let spec: VehicleSpec = from_toml_str(text, &Fields::file(origin))?;
        Self::from_spec(&spec, origin)
    }

    /// Name of the vehicle.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// File (or label) the vehicle was read from.
    pub fn origin(&self) -> &Path {
        &self.origin
    }

    /// What the vehicle is to a computation, as text: every number and
    /// choice it flies with, exactly (Rust's `Debug` of an `f64` is its
    /// shortest round-trip form; its description too, which the MJCF an
    /// outside engine flies is written from), without its name, its words,
    /// its `[implausible]` reasons or the file it came from. Equal for two copies of one vehicle file wherever they are; a
    /// shard's identity is a digest of it (docs/scale-out.md).
    pub fn identity(&self) -> String {
        let Self {
            name: _,
            origin: _,
            spec,
            parts,
            rotors,
            rotor_parts,
            actuator,
            motor_time_constant,
            aero,
        } = self;
        let spec = VehicleSpec {
            name: String::new(),
            description: String::new(),
            implausible: spec.implausible.keys().map(|k| (k.clone(), String::new())).collect(),
            ..spec.clone()
        };
        format!("{:?}", (spec, parts, rotors, rotor_parts, actuator, motor_time_constant, aero))
    }

    /// Every part: structure, then motor and propeller of each rotor in file
    /// order, then the payload if there is one.
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// The same vehicle carrying `payload` (replacing any payload it had):
    /// the payload becomes its last part.
    pub fn with_payload(&self, payload: &Payload) -> Self {
        let mut vehicle = self.without_payload();
        vehicle.parts.push(payload.part());
        vehicle
    }

    /// Why the vehicle as a whole is no rigid body a model can integrate,
    /// if it is none: a composite mass that is not a positive finite
    /// number, or an inertia about the CoG that is not finite and positive
    /// definite. Each part is validated on its own; the composite can
    /// still fail when its numbers span so many decades that the sums
    /// round away (a payload of 1e300 kg beside a 1 kg frame).
    pub fn composite_problem(&self) -> Option<String> {
        let mp = self.mass_properties();
        if !(mp.mass.is_finite() && mp.mass > 0.0) {
            return Some(format!("its mass {:.6e} kg is not a positive finite number", mp.mass));
        }
        let finite = mp.I_C_B.iter().chain(mp.p_OC_B.iter()).all(|x| x.is_finite());
        if !finite || mp.I_C_B.cholesky().is_none() {
            return Some(format!(
                "its inertia about the CoG is not {} (mass {:.6e} kg): its parts' numbers span too many decades",
                if finite { "positive definite" } else { "finite" },
                mp.mass
            ));
        }
        None
    }

    /// The same vehicle without its payload.
    pub fn without_payload(&self) -> Self {
        let parts = self.parts.iter().filter(|p| p.role != PartRole::Payload).cloned().collect();
        Self { parts, ..self.clone() }
    }

    /// The centre: the first structural part, which the others hang from
    /// (validation guarantees one).
    pub fn centre(&self) -> &Part {
        &self.parts[0]
    }

    /// Each rotor's motor and propeller parts, in motor order (`None`
    /// where the rotor's file gives none: its masses are ordinary parts).
    pub fn rotor_parts(&self) -> [(Option<&Part>, Option<&Part>); ROTOR_COUNT] {
        self.rotor_parts.map(|r| (r.motor.map(|m| &self.parts[m]), r.propeller.map(|p| &self.parts[p])))
    }

    /// The indices in [`Vehicle::parts`] of each rotor's motor and
    /// propeller, in motor order.
    pub fn rotor_part_indices(&self) -> [RotorParts; ROTOR_COUNT] {
        self.rotor_parts
    }

    /// The description the vehicle was validated from (its payload, a part
    /// added afterwards, is not in it).
    pub fn spec(&self) -> &VehicleSpec {
        &self.spec
    }

    /// The payload aboard, if any.
    pub fn payload(&self) -> Option<Payload> {
        self.parts
            .iter()
            .find(|p| p.role == PartRole::Payload)
            .map(|p| Payload { mass: p.mass, p_OL_B: p.p_OAcm_B })
    }

    /// The rotors, indexed by motor number minus one.
    pub fn rotors(&self) -> &[Rotor; ROTOR_COUNT] {
        &self.rotors
    }

    /// The motor model.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The same vehicle with motors that follow their command at once (the
    /// mutation guard's model that skips the lag).
    pub fn without_motor_lag(&self) -> Self {
        Self { motor_time_constant: None, ..self.clone() }
    }

    /// The air's loads on the vehicle (`[aero]` with a positive rotor drag
    /// or drag area); `None`: no air acts on it.
    pub fn aero(&self) -> Option<&Aero> {
        self.aero.as_ref()
    }

    /// The motors' first-order time constant, s, when they lag (`[motor]`
    /// with a positive `time_constant`); `None`: they follow their command
    /// at once.
    pub fn motor_time_constant(&self) -> Option<f64> {
        self.motor_time_constant
    }

    /// Mean horizontal distance of the propeller joints from O, m: the `l` of
    /// the mixer (docs/model.md section 4).
    pub fn arm_length(&self) -> f64 {
        self.rotors.iter().map(|r| r.p_OJ_B.xy().norm()).sum::<f64>() / ROTOR_COUNT as f64
    }

    /// How far from O a payload or a centre of pressure plausibly lies, m:
    /// [`PLAUSIBLE_REACH_ARM_LENGTHS`] arm lengths.
    pub fn plausible_reach(&self) -> f64 {
        PLAUSIBLE_REACH_ARM_LENGTHS * self.arm_length()
    }

    /// Composite mass properties about O of every part, the payload
    /// included.
    pub fn mass_properties(&self) -> MassProperties {
        Self::composite(self.parts.iter())
    }

    /// The nominal mass properties: those of the vehicle without its
    /// payload (what the controller's `m_nom` assumes).
    pub fn nominal_mass_properties(&self) -> MassProperties {
        Self::composite(self.parts.iter().filter(|p| p.role != PartRole::Payload))
    }

    fn composite<'p>(parts: impl Iterator<Item = &'p Part>) -> MassProperties {
        let mut acc = MassAccumulator::default();
        for part in parts {
            acc.add(part.mass, &part.p_OAcm_B, &part.I_Acm_B);
        }
        acc.finish()
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` for `rpy = [roll, pitch, yaw]` (URDF's
/// convention: rotations about the fixed x, y, z axes in that order).
pub fn rotation_rpy(rpy: &Vector3<f64>) -> Matrix3<f64> {
    nalgebra::Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z).into_inner()
}

/// The principal moments of a symmetric inertia tensor, ascending; a
/// diagonal tensor's own diagonal (exactly, in axis order) without an
/// eigen-solver.
pub fn principal_moments(I: &Matrix3<f64>) -> [f64; 3] {
    let off = [I[(0, 1)], I[(0, 2)], I[(1, 2)], I[(1, 0)], I[(2, 0)], I[(2, 1)]];
    if off.iter().all(|&x| x == 0.0) {
        return [I[(0, 0)], I[(1, 1)], I[(2, 2)]];
    }
    let mut e: [f64; 3] = SymmetricEigen::new(*I).eigenvalues.into();
    e.sort_by(f64::total_cmp);
    e
}

/// The shipped paper vehicle, compiled in so library users and tests need no
/// working directory.
pub const PAPER_VEHICLE_TOML: &str = include_str!("../../../../fixtures/vehicles/paper.toml");
