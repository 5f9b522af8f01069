//! The validated vehicle: built once from a [`VehicleSpec`], after which every
//! number is finite and physical.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::description::{
    ActuatorSpec, AeroSpec, InertiaTensorSpec, PartSpec, PayloadSpec, RotorSpec, ShapeSpec, VehicleSpec,
};
use crate::error::VehicleError;
use crate::mass::{MassAccumulator, MassProperties, satisfies_triangle_inequality, shape_principal_inertia};
use crate::number::{BOUNDED_SECTION_FIELDS, Number};
use quadcog_input::{FieldError, Fields, from_toml_str};

/// Number of rotors a vehicle has.
pub const ROTOR_COUNT: usize = 4;

/// What a part is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartRole {
    /// Centre body, frames and other structure.
    Structure,
    /// The motor of rotor `n` (1..=4).
    Motor(usize),
    /// The propeller of rotor `n` (1..=4).
    Propeller(usize),
    /// The payload: a point mass added by [`Vehicle::with_payload`], always
    /// the last part.
    Payload,
}

/// A validated rigid part.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Name as written in the description.
    pub name: String,
    /// What the part is for.
    pub role: PartRole,
    /// Mass, kg (positive).
    pub mass: f64,
    /// Centre of mass `Acm` of the part A, from O, in {B}, m.
    pub p_OAcm_B: Vector3<f64>,
    /// Geometry, in the part's frame A (none: a part known only by its
    /// mass properties, as a URDF `<inertial>` gives them).
    pub shape: Option<ShapeSpec>,
    /// Orientation of the part's frame A in {B} (identity unless the file
    /// turns the part).
    pub R_BA: Matrix3<f64>,
    /// Inertia about the part's centre of mass `Acm`, in {B}, kg m^2
    /// (`R_BA I_Acm_A R_BA^T`; diagonal for a part along {B} with a shape
    /// or principal moments).
    pub I_Acm_B: Matrix3<f64>,
    /// Whether `I_Acm_B` came from an explicit value instead of the shape.
    pub explicit_inertia: bool,
}

/// Where a rotor's motor and propeller are in [`Vehicle::parts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RotorParts {
    /// The motor's index, if the rotor has a motor body.
    pub motor: Option<usize>,
    /// The propeller's index, if the rotor has a propeller body.
    pub propeller: Option<usize>,
}

/// A validated rotor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor {
    /// Motor number 1..=4.
    pub index: usize,
    /// Propeller joint `J_i` from O, in {B}, m.
    pub p_OJ_B: Vector3<f64>,
    /// Sign of the reaction torque about +z of {B} (-1 or +1).
    pub reaction_sign: f64,
}

/// Linear motor model with voltage limits (paper eq. 19, docs/model.md
/// section 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// Thrust coefficient `a`, N/V (positive).
    pub a: f64,
    /// Thrust constant `b`, N.
    pub b: f64,
    /// Reaction torque coefficient `c`, N m/V.
    pub c: f64,
    /// Reaction torque constant `d`, N m.
    pub d: f64,
    /// Lowest voltage, V.
    pub v_min: f64,
    /// Highest voltage, V.
    pub v_max: f64,
}

impl Actuator {
    /// Thrust `F = a v + b`, N.
    #[inline]
    pub fn thrust(&self, volts: f64) -> f64 {
        self.a * volts + self.b
    }
    /// Reaction torque magnitude `M = c v + d`, N m.
    #[inline]
    pub fn reaction(&self, volts: f64) -> f64 {
        self.c * volts + self.d
    }
}

/// A payload: a point mass rigidly attached to the body. Built only
/// through [`Payload::new`] or [`Payload::from_spec`], so its numbers are
/// checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    mass: f64,
    p_OL_B: Vector3<f64>,
}

/// Name of the part a payload becomes.
pub const PAYLOAD_PART_NAME: &str = "payload";

impl Payload {
    /// Mass `m_o`, kg (positive).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Position `l_o` of the payload from O, in {B}, m.
    pub fn p_OL_B(&self) -> Vector3<f64> {
        self.p_OL_B
    }

    /// The payload as a part of the vehicle: a point mass at `l_o`.
    fn part(&self) -> Part {
        Part {
            name: PAYLOAD_PART_NAME.to_owned(),
            role: PartRole::Payload,
            mass: self.mass,
            p_OAcm_B: self.p_OL_B,
            shape: Some(ShapeSpec::Point),
            R_BA: Matrix3::identity(),
            I_Acm_B: Matrix3::zeros(),
            explicit_inertia: false,
        }
    }

    /// Validates a payload; `origin` and `field` name where it came from in
    /// error messages (e.g. the scenario file and `payload`).
    pub fn from_spec(spec: &PayloadSpec, origin: &Path, field: &str) -> Result<Self, FieldError> {
        let v = Validator(Fields::file(origin));
        v.0.positive(&format!("{field}.mass"), spec.mass)?;
        v.finite3(&format!("{field}.position"), &spec.position)?;
        Ok(Self { mass: spec.mass, p_OL_B: Vector3::from(spec.position) })
    }

    /// A payload from numbers, validated (the error names `payload`).
    pub fn new(mass: f64, p_OL_B: Vector3<f64>) -> Result<Self, FieldError> {
        let spec = PayloadSpec { mass, position: p_OL_B.into() };
        Self::from_spec(&spec, Path::new("<payload>"), "payload")
    }
}

/// Plausible motor time constants, s, `[lo, hi)`: an electric motor with its
/// propeller answers in a millisecond (a tiny rotor) to a few hundred
/// milliseconds (a large, heavy one); outside, a file must say why.
pub const PLAUSIBLE_MOTOR_TIME_CONSTANT: (f64, f64) = (1e-3, 1.0);

/// Plausible air densities, kg/m^3, `[lo, hi]`: from the air at 9 km
/// (0.47 at Everest's summit) to cold air at sea level (1.45 at -30 C);
/// outside, a file must say why.
pub const PLAUSIBLE_AIR_DENSITY: (f64, f64) = (0.4, 1.6);

/// The air's loads on a vehicle, validated (docs/model.md section 8): at
/// least one of rotor drag and body drag is on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aero {
    /// Rotor drag `k_r`, s/m (0: none): at each propeller joint J_i a
    /// force `-k_r F_i v_perp,i` in the rotor plane.
    pub rotor_drag: f64,
    /// Drag areas `Cd A` along the axes of {B}, m^2 (all 0: no body drag).
    pub drag_area: Vector3<f64>,
    /// Centre of pressure Cp, where the body drag acts, from O, in {B}, m.
    pub p_OCp_B: Vector3<f64>,
    /// Air density, kg/m^3.
    pub air_density: f64,
}

impl Aero {
    /// Whether the rotors drag.
    pub fn has_rotor_drag(&self) -> bool {
        self.rotor_drag > 0.0
    }

    /// Whether the body drags.
    pub fn has_body_drag(&self) -> bool {
        self.drag_area != Vector3::zeros()
    }

    /// `rho Cd A / 2` per axis of {B}, kg/m: the body drag along axis j is
    /// minus this times `|v_j| v_j`.
    pub fn half_rho_drag_area(&self) -> Vector3<f64> {
        self.drag_area * (0.5 * self.air_density)
    }
}

/// Plausible arm lengths (the mean distance of the propeller joints from
/// the z axis of {B}), m, `[lo, hi]`: from a nano quadrotor's 1 cm (the
/// Crazyflie's is 4 cm) to 5 m, past the largest heavy-lift multirotors
/// (about 2 m); outside, a file must say why.
pub const PLAUSIBLE_ARM_LENGTH: (f64, f64) = (0.01, 5.0);

/// Most plausible thrust-to-weight ratio at full voltage (the four rotors'
/// `a v_max + b` against the vehicle's weight without payload): racing
/// quadrotors reach about 15, the paper's vehicle and the Crazyflie about
/// 2. Past 100 a file must say why (a `v_max` of 1e308 V flew).
pub const PLAUSIBLE_THRUST_TO_WEIGHT: f64 = 100.0;

/// The `[implausible]` key that acknowledges a thrust-to-weight ratio past
/// [`PLAUSIBLE_THRUST_TO_WEIGHT`]: the actuator's numbers make it.
pub const THRUST_TO_WEIGHT_FIELD: &str = "actuator";

/// The `[implausible]` key that acknowledges an arm length outside
/// [`PLAUSIBLE_ARM_LENGTH`]: the rotors' joints make it.
pub const ARM_LENGTH_FIELD: &str = "rotor.joint";

/// Every part (and a scenario's payload) sits within this many arm lengths
/// of O on a vehicle of this kind; farther is refused unless the file says
/// why.
pub const PLAUSIBLE_REACH_ARM_LENGTHS: f64 = 3.0;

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
        let text = quadcog_input::read_text(path, quadcog_input::MAX_TOML_BYTES)
            .map_err(|source| VehicleError::Io { origin: path.to_owned(), source })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates TOML text; `origin` labels it in error messages.
    pub fn from_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<Self, VehicleError> {
        let origin = origin.as_ref();
        let spec: VehicleSpec = from_toml_str(text, &Fields::file(origin))?;
        Self::from_spec(&spec, origin)
    }

    /// The paper vehicle (`fixtures/vehicles/paper.toml`, compiled in).
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_VEHICLE_TOML, "fixtures/vehicles/paper.toml")
            .expect("the shipped paper vehicle is valid (checked by a test)")
    }

    /// Validates a parsed description.
    pub fn from_spec(spec: &VehicleSpec, origin: &Path) -> Result<Self, VehicleError> {
        Ok(Self::validate(spec, origin)?)
    }

    fn validate(spec: &VehicleSpec, origin: &Path) -> Result<Self, FieldError> {
        let v = Validator(Fields::file(origin));
        v.0.not_blank("name", &spec.name)?;
        // Each part with the field path it was read from.
        let mut parts: Vec<(Part, String)> = Vec::new();
        if spec.parts.is_empty() {
            return Err(v.0.invalid(
                "part",
                "a vehicle needs at least one structural part: the first is the centre the others hang from",
            ));
        }
        for (i, part) in spec.parts.iter().enumerate() {
            let field = format!("part[{i}]");
            parts.push((v.part(&field, part, PartRole::Structure)?, field));
        }
        if spec.rotors.len() != ROTOR_COUNT {
            return Err(v.0.invalid(
                "rotor",
                format!("expected {ROTOR_COUNT} rotors (indices 1..=4), found {}", spec.rotors.len()),
            ));
        }
        let mut rotors: [Option<Rotor>; ROTOR_COUNT] = [None; ROTOR_COUNT];
        let mut rotor_parts = [RotorParts::default(); ROTOR_COUNT];
        for (i, rotor) in spec.rotors.iter().enumerate() {
            let field = format!("rotor[{i}]");
            let r = v.rotor(&field, rotor)?;
            let slot = &mut rotors[r.index - 1];
            if slot.is_some() {
                return Err(v
                    .0
                    .invalid(&format!("{field}.index"), format!("duplicate motor index {}", r.index)));
            }
            *slot = Some(r);
            let own = &mut rotor_parts[r.index - 1];
            for (which, part, role, index) in [
                ("motor", &rotor.motor, PartRole::Motor(r.index), &mut own.motor),
                ("propeller", &rotor.propeller, PartRole::Propeller(r.index), &mut own.propeller),
            ] {
                if let Some(part) = part {
                    let field = format!("{field}.{which}");
                    *index = Some(parts.len());
                    parts.push((v.part(&field, part, role)?, field));
                }
            }
        }
        // Four rotors with no duplicate among indices 1..=4 cover every index.
        let rotors = rotors.map(|r| r.expect("every index 1..=4 present"));
        for (i, (part, field)) in parts.iter().enumerate() {
            if parts[..i].iter().any(|(p, _)| p.name == part.name) {
                return Err(v
                    .0
                    .invalid(&format!("{field}.name"), format!("duplicate part name {:?}", part.name)));
            }
        }
        let fields: Vec<String> = parts.iter().map(|(_, field)| format!("{field}.position")).collect();
        let parts = parts.into_iter().map(|(part, _)| part).collect();
        let actuator = v.actuator("actuator", &spec.actuator)?;
        let motor_time_constant = match &spec.motor {
            None => None,
            Some(m) => {
                let field = Number::MotorTimeConstant.field();
                let tau = v.0.non_negative(field, m.time_constant)?;
                let (lo, hi) = PLAUSIBLE_MOTOR_TIME_CONSTANT;
                if tau != 0.0 && !(lo..hi).contains(&tau) && !spec.implausible.contains_key(field) {
                    return Err(v.0.invalid(
                        field,
                        format!(
                            "{} s is outside {lo} to {hi} s; if that is meant, say why in the file: \
                             [implausible] \"{field}\" = \"...\"",
                            quadcog_input::short(tau)
                        ),
                    ));
                }
                (tau > 0.0).then_some(tau)
            }
        };
        let aero = match &spec.aero {
            None => None,
            Some(a) => v.aero(a, &spec.implausible)?,
        };
        let vehicle = Self {
            name: spec.name.clone(),
            origin: origin.to_owned(),
            spec: spec.clone(),
            parts,
            rotors,
            rotor_parts,
            actuator,
            motor_time_constant,
            aero,
        };
        // Joints are finite, so the mean distance is a number.
        if vehicle.arm_length() <= 0.0 {
            return Err(v.0.invalid(
                "rotor",
                "every propeller joint is on the z axis: the mixer's arm length would be zero",
            ));
        }
        let arm = vehicle.arm_length();
        let (lo, hi) = PLAUSIBLE_ARM_LENGTH;
        if !(lo..=hi).contains(&arm) && !spec.implausible.contains_key(ARM_LENGTH_FIELD) {
            return Err(v.0.invalid(
                ARM_LENGTH_FIELD,
                format!(
                    "the arm length (the joints' mean distance from the z axis) is {} m, outside {lo} to {hi} m; \
                     if that is meant, say why in the file: [implausible] \"{ARM_LENGTH_FIELD}\" = \"...\"",
                    quadcog_input::short(arm)
                ),
            ));
        }
        for (field, reason) in &spec.implausible {
            if !fields.contains(field)
                && !BOUNDED_SECTION_FIELDS.contains(&field.as_str())
                && field != ARM_LENGTH_FIELD
                && field != THRUST_TO_WEIGHT_FIELD
            {
                return Err(v.0.invalid(
                    &format!("implausible.{field}"),
                    format!(
                        "names no bounded field (a part position, {ARM_LENGTH_FIELD}, {THRUST_TO_WEIGHT_FIELD}, {})",
                        BOUNDED_SECTION_FIELDS.join(", ")
                    ),
                ));
            }
            v.0.not_blank(&format!("implausible.{field}"), reason)?;
        }
        let reach = vehicle.plausible_reach();
        let centre_of_pressure =
            vehicle.aero.map(|a| (a.p_OCp_B, Number::CentreOfPressure(0).field().to_owned()));
        for (position, field) in
            vehicle.parts.iter().map(|p| p.p_OAcm_B).zip(fields.iter().cloned()).chain(centre_of_pressure)
        {
            let field = &field;
            let distance = position.norm();
            if distance > reach && !spec.implausible.contains_key(field) {
                return Err(v.0.invalid(
                    field,
                    format!(
                        "{} m from O is more than {PLAUSIBLE_REACH_ARM_LENGTHS} arm lengths ({} m); \
                         if that is meant, say why in the file: [implausible] \"{field}\" = \"...\"",
                        quadcog_input::short(distance),
                        quadcog_input::short(reach)
                    ),
                ));
            }
        }
        let eigen = SymmetricEigen::new(vehicle.mass_properties().I_C_B).eigenvalues;
        if eigen.iter().any(|&e| e.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)) {
            return Err(v.0.invalid(
                "part",
                format!(
                    "composite inertia about the CoG is not positive definite (eigenvalues {})",
                    eigen.iter().map(|e| quadcog_input::short(*e)).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        // Each rotor's full thrust and the weight, compared as a ratio of
        // finite numbers (a v_max of 1e308 V makes an infinite thrust,
        // which is past the bound as any number is).
        let a = &vehicle.actuator;
        let weight = vehicle.mass_properties().mass * quadcog_plant::STANDARD_GRAVITY;
        let ratio = crate::ROTOR_COUNT as f64 * (a.a * a.v_max + a.b) / weight;
        if ratio > PLAUSIBLE_THRUST_TO_WEIGHT && !spec.implausible.contains_key(THRUST_TO_WEIGHT_FIELD) {
            return Err(v.0.invalid(
                THRUST_TO_WEIGHT_FIELD,
                format!(
                    "the rotors' full thrust (4 (a v_max + b)) is {} times the vehicle's weight, more than \
                     {PLAUSIBLE_THRUST_TO_WEIGHT}; if that is meant, say why in the file: [implausible] \
                     \"{THRUST_TO_WEIGHT_FIELD}\" = \"...\"",
                    quadcog_input::short(ratio)
                ),
            ));
        }
        Ok(vehicle)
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
pub const PAPER_VEHICLE_TOML: &str = include_str!("../../../fixtures/vehicles/paper.toml");

/// The vehicle's own checks (shapes, parts, rotors, actuator), on top of
/// the shared field checks.
struct Validator<'a>(Fields<'a>);

impl Validator<'_> {
    fn finite3(&self, field: &str, x: &[f64; 3]) -> Result<Vector3<f64>, FieldError> {
        self.0.finite3(field, x).map(Vector3::from)
    }

    fn shape(&self, field: &str, shape: &ShapeSpec) -> Result<(), FieldError> {
        match *shape {
            ShapeSpec::Cylinder { radius, height, .. } => {
                self.0.positive(&format!("{field}.radius"), radius)?;
                self.0.positive(&format!("{field}.height"), height)?;
            }
            ShapeSpec::SquareTube { length, side, wall, .. } => {
                self.0.positive(&format!("{field}.length"), length)?;
                self.0.positive(&format!("{field}.side"), side)?;
                self.0.positive(&format!("{field}.wall"), wall)?;
                if wall > side / 2.0 {
                    return Err(self.0.invalid(
                        &format!("{field}.wall"),
                        format!(
                            "wall {} m is thicker than half the side {} m",
                            quadcog_input::short(wall),
                            quadcog_input::short(side)
                        ),
                    ));
                }
            }
            ShapeSpec::Brick { size } => {
                for (i, &s) in size.iter().enumerate() {
                    self.0.positive(&format!("{field}.size[{i}]"), s)?;
                }
            }
            ShapeSpec::Point => {}
        }
        Ok(())
    }

    fn part(&self, field: &str, spec: &PartSpec, role: PartRole) -> Result<Part, FieldError> {
        self.0.not_blank(&format!("{field}.name"), &spec.name)?;
        let mass = self.0.positive(&format!("{field}.mass"), spec.mass)?;
        let p_OAcm_B = self.finite3(&format!("{field}.position"), &spec.position)?;
        if let Some(shape) = &spec.shape {
            self.shape(&format!("{field}.shape"), shape)?;
        }
        let R_BA = match spec.orientation {
            Some(rpy) => {
                let rpy = self.finite3(&format!("{field}.orientation"), &rpy)?;
                // Any rotation has angles within a turn; past it, 1e300
                // rad is a rotation no one chose (its sine is noise).
                if let Some(i) = rpy.iter().position(|a| a.abs() > std::f64::consts::TAU) {
                    return Err(self.0.invalid(
                        &format!("{field}.orientation[{i}]"),
                        format!(
                            "{} rad is more than a turn (roll, pitch, yaw in radians, within 2 pi)",
                            quadcog_input::short(rpy[i])
                        ),
                    ));
                }
                rotation_rpy(&rpy)
            }
            None => Matrix3::identity(),
        };
        let (I_Acm_A, inertia_field) = match (spec.inertia, spec.inertia_tensor, &spec.shape) {
            (Some(_), Some(_), _) => {
                return Err(self.0.invalid(
                    &format!("{field}.inertia_tensor"),
                    "give either inertia (principal moments) or inertia_tensor, not both",
                ));
            }
            (Some(inertia), None, _) => {
                for (i, &x) in inertia.iter().enumerate() {
                    let f = format!("{field}.inertia[{i}]");
                    self.0.finite(&f, x)?;
                    if x < 0.0 {
                        return Err(self
                            .0
                            .invalid(&f, format!("must not be negative, got {}", quadcog_input::short(x))));
                    }
                }
                (Matrix3::from_diagonal(&Vector3::from(inertia)), "inertia")
            }
            (None, Some(tensor), _) => {
                for (key, x) in InertiaTensorSpec::KEYS.iter().zip(tensor.entries()) {
                    self.0.finite(&format!("{field}.inertia_tensor.{key}"), x)?;
                }
                (tensor.matrix(), "inertia_tensor")
            }
            (None, None, Some(shape)) => {
                (Matrix3::from_diagonal(&Vector3::from(shape_principal_inertia(shape, mass))), "inertia")
            }
            (None, None, None) => {
                return Err(self.0.invalid(
                    &format!("{field}.shape"),
                    "a part needs a shape, or an explicit inertia or inertia_tensor",
                ));
            }
        };
        let principal = principal_moments(&I_Acm_A);
        // Rounding slack of an eigen-solver: a few ulps of the trace.
        let slack = 8.0 * f64::EPSILON * I_Acm_A.trace().abs();
        if let Some(&lowest) = principal.iter().find(|&&e| e < -slack) {
            return Err(self.0.invalid(
                &format!("{field}.{inertia_field}"),
                format!(
                    "is not positive semi-definite (principal moments {}, lowest {}): no mass distribution has a \
                     negative moment",
                    principal.iter().map(|m| quadcog_input::short(*m)).collect::<Vec<_>>().join(", "),
                    quadcog_input::short(lowest)
                ),
            ));
        }
        let physical = satisfies_triangle_inequality(&principal);
        match (&spec.non_physical_inertia, physical) {
            (None, false) => {
                return Err(self.0.invalid(
                    &format!("{field}.{inertia_field}"),
                    format!(
                        "principal inertia {principal:?} breaks the triangle inequality (no mass distribution has it); \
                         set non_physical_inertia = \"<reason>\" to keep it anyway"
                    ),
                ));
            }
            (Some(reason), _) if reason.trim().is_empty() => {
                return Err(self
                    .0
                    .invalid(&format!("{field}.non_physical_inertia"), "the reason must not be empty"));
            }
            (Some(_), true) => {
                return Err(self.0.invalid(
                    &format!("{field}.non_physical_inertia"),
                    "acknowledged, but the inertia satisfies the triangle inequality: remove the acknowledgement",
                ));
            }
            _ => {}
        }
        // R I R^T rounds its two halves differently; an inertia tensor is
        // symmetric, so the lower triangle mirrors the upper (what every
        // export writes, so that a file reads back bit for bit).
        let I_Acm_B = if spec.orientation.is_some() {
            let turned = R_BA * I_Acm_A * R_BA.transpose();
            Matrix3::from_fn(|i, j| turned[(i.min(j), i.max(j))])
        } else {
            I_Acm_A
        };
        Ok(Part {
            name: spec.name.clone(),
            role,
            mass,
            p_OAcm_B,
            shape: spec.shape.clone(),
            R_BA,
            I_Acm_B,
            explicit_inertia: spec.inertia.is_some() || spec.inertia_tensor.is_some(),
        })
    }

    fn rotor(&self, field: &str, spec: &RotorSpec) -> Result<Rotor, FieldError> {
        let index = spec.index as usize;
        if !(1..=ROTOR_COUNT).contains(&index) {
            return Err(self
                .0
                .invalid(&format!("{field}.index"), format!("must be 1..=4, got {}", spec.index)));
        }
        let p_OJ_B = self.finite3(&format!("{field}.joint"), &spec.joint)?;
        if spec.reaction_sign != 1.0 && spec.reaction_sign != -1.0 {
            return Err(self.0.invalid(
                &format!("{field}.reaction_sign"),
                format!("must be -1 or +1, got {}", quadcog_input::short(spec.reaction_sign)),
            ));
        }
        Ok(Rotor { index, p_OJ_B, reaction_sign: spec.reaction_sign })
    }

    /// The `[aero]` section: `None` when every drag is zero (the effect
    /// skipped entirely). The centre of pressure's reach is checked with
    /// the part positions.
    fn aero(
        &self,
        spec: &AeroSpec,
        implausible: &std::collections::BTreeMap<String, String>,
    ) -> Result<Option<Aero>, FieldError> {
        let rotor_drag = self.0.non_negative(Number::RotorDrag.field(), spec.rotor_drag)?;
        for (i, &x) in spec.drag_area.iter().enumerate() {
            self.0.non_negative(&format!("{}[{i}]", Number::DragArea(i).field()), x)?;
        }
        let p_OCp_B = self.finite3(Number::CentreOfPressure(0).field(), &spec.centre_of_pressure)?;
        let field = Number::AirDensity.field();
        let rho = self.0.positive(field, spec.air_density)?;
        let (lo, hi) = PLAUSIBLE_AIR_DENSITY;
        if !(lo..=hi).contains(&rho) && !implausible.contains_key(field) {
            return Err(self.0.invalid(
                field,
                format!(
                    "{rho} kg/m^3 is outside {lo} to {hi} kg/m^3; if that is meant, say why in the file: \
                     [implausible] \"{field}\" = \"...\""
                ),
            ));
        }
        let aero = Aero { rotor_drag, drag_area: Vector3::from(spec.drag_area), p_OCp_B, air_density: rho };
        Ok((aero.has_rotor_drag() || aero.has_body_drag()).then_some(aero))
    }

    fn actuator(&self, field: &str, spec: &ActuatorSpec) -> Result<Actuator, FieldError> {
        let a = self.0.positive(&format!("{field}.a"), spec.a)?;
        let b = self.0.finite(&format!("{field}.b"), spec.b)?;
        // The reaction torque grows with the voltage (the propellers'
        // aerodynamic torque about their axes, not the in-plane rotor drag
        // of `[aero]`); the yaw mixer divides by c.
        let c = self.0.positive(&format!("{field}.c"), spec.c)?;
        let d = self.0.finite(&format!("{field}.d"), spec.d)?;
        let v_min = self.0.finite(&format!("{field}.v_min"), spec.v_min)?;
        let v_max = self.0.finite(&format!("{field}.v_max"), spec.v_max)?;
        if v_max <= v_min {
            return Err(self.0.invalid(
                &format!("{field}.v_max"),
                format!(
                    "must exceed v_min = {}, got {}",
                    quadcog_input::short(v_min),
                    quadcog_input::short(v_max)
                ),
            ));
        }
        Ok(Actuator { a, b, c, d, v_min, v_max })
    }
}
