use super::*;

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

/// A payload: a point mass rigidly attached to the body. Built only
/// through [`Payload::new`] or [`Payload::from_spec`], so its numbers are
/// checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    pub(super) mass: f64,
    pub(super) p_OL_B: Vector3<f64>,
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
    pub(super) fn part(&self) -> Part {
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
