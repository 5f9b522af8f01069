//! The vehicle description exactly as it is written in TOML
//! (`fixtures/vehicles/*.toml`). These types carry no guarantees: a
//! [`crate::Vehicle`] is built from them only after validation.

use serde::{Deserialize, Serialize};

/// A whole vehicle file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Short name of the vehicle.
    pub name: String,
    /// Free text: where the numbers come from.
    #[serde(default)]
    pub description: String,
    /// Structural parts that are neither motors nor propellers (`[[part]]`).
    #[serde(rename = "part")]
    pub parts: Vec<PartSpec>,
    /// The four rotors (`[[rotor]]`), each a motor, a propeller and a joint.
    #[serde(rename = "rotor")]
    pub rotors: Vec<RotorSpec>,
    /// Motor model shared by all rotors.
    pub actuator: Actuator,
    /// Motor dynamics (`[motor]`, optional: absent, the motors follow their
    /// command at once, as in the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<MotorSpec>,
    /// Rotor and body drag (`[aero]`, optional: absent, no air acts on the
    /// vehicle, as in the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aero: Option<AeroSpec>,
    /// Part positions outside the plausible reach
    /// ([`crate::PLAUSIBLE_REACH_ARM_LENGTHS`]) that the file means: field
    /// path (`part[0].position`, `rotor[2].motor.position`) to the reason.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub implausible: std::collections::BTreeMap<String, String>,
}

/// The motors' dynamics (docs/model.md section 8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// First-order time constant of each motor's effective voltage, s:
    /// `dV/dt = (V_cmd - V) / tau`; 0 is no lag.
    pub time_constant: f64,
}

/// The air's loads on the vehicle (docs/model.md section 8). Every field
/// is optional; a zero one is that effect off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// Rotor drag `k_r`, s/m: at each propeller joint a force
    /// `-k_r F_i v_perp`, with `v_perp` the joint's airspeed in the rotor
    /// plane (default 0: none).
    #[serde(default)]
    pub rotor_drag: f64,
    /// Drag areas `Cd A` along x, y, z of {B}, m^2 (default 0: no body drag).
    #[serde(default, deserialize_with = "quadcog_input::exact::array")]
    pub drag_area: [f64; 3],
    /// Centre of pressure, where the body drag acts, from O in {B}, m
    /// (default O).
    #[serde(default, deserialize_with = "quadcog_input::exact::array")]
    pub centre_of_pressure: [f64; 3],
    /// Air density, kg/m^3 (default 1.225, sea level at 15 C).
    #[serde(default = "sea_level_air_density")]
    pub air_density: f64,
}

/// The ISA sea-level air density, kg/m^3.
pub const SEA_LEVEL_AIR_DENSITY: f64 = 1.225;

fn sea_level_air_density() -> f64 {
    SEA_LEVEL_AIR_DENSITY
}

/// One rigid part: a mass at a position in {B}, with a shape or an
/// explicit inertia. A part's own frame A is {B} unless `orientation`
/// turns it; a shape's `axis` says which axis of A its long or symmetry
/// axis lies along, and an explicit inertia is written in A.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// Name, unique in the vehicle.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of the part (its own centre of mass) in {B}, m.
    #[serde(deserialize_with = "quadcog_input::exact::array")]
    pub position: [f64; 3],
    /// Geometry; the inertia follows from it unless `inertia` or
    /// `inertia_tensor` is given. Optional when one of them is (a part
    /// read from a URDF `<inertial>` has no shape).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeSpec>,
    /// Explicit principal inertia about the part's centre along the axes
    /// of A `[Ixx, Iyy, Izz]`, kg m^2. Overrides the inertia of the shape.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "quadcog_input::exact::option_array"
    )]
    pub inertia: Option<[f64; 3]>,
    /// Explicit full inertia tensor about the part's centre in A, kg m^2
    /// (products of inertia included, as URDF writes it). Overrides the
    /// inertia of the shape; not together with `inertia`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_tensor: Option<InertiaTensorSpec>,
    /// Orientation of the part's frame A in {B}, rad: roll, pitch, yaw
    /// about the fixed x, y, z axes, `R_BA = Rz(yaw) Ry(pitch) Rx(roll)`
    /// (URDF's `rpy`). Absent: A is {B}.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "quadcog_input::exact::option_array"
    )]
    pub orientation: Option<[f64; 3]>,
    /// Acknowledgement that the inertia breaks the triangle inequality (no
    /// mass distribution can have it), with the reason it is kept anyway.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub non_physical_inertia: Option<String>,
}

/// A symmetric inertia tensor by its six entries, kg m^2 (URDF's
/// `<inertia>` attributes; `ixy` is the tensor's entry, i.e. minus the
/// product of inertia `sum m x y`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaTensorSpec {
    /// `Ixx`.
    pub ixx: f64,
    /// `Iyy`.
    pub iyy: f64,
    /// `Izz`.
    pub izz: f64,
    /// `Ixy` (default 0).
    #[serde(default)]
    pub ixy: f64,
    /// `Ixz` (default 0).
    #[serde(default)]
    pub ixz: f64,
    /// `Iyz` (default 0).
    #[serde(default)]
    pub iyz: f64,
}

impl InertiaTensorSpec {
    /// The entries by name, in the order of the fields.
    pub const KEYS: [&str; 6] = ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"];

    /// The entry named `key` (one of [`Self::KEYS`]).
    pub fn entry_mut(&mut self, key: &str) -> Option<&mut f64> {
        match key {
            "ixx" => Some(&mut self.ixx),
            "iyy" => Some(&mut self.iyy),
            "izz" => Some(&mut self.izz),
            "ixy" => Some(&mut self.ixy),
            "ixz" => Some(&mut self.ixz),
            "iyz" => Some(&mut self.iyz),
            _ => None,
        }
    }

    /// The entries in [`Self::KEYS`] order.
    pub fn entries(&self) -> [f64; 6] {
        [self.ixx, self.iyy, self.izz, self.ixy, self.ixz, self.iyz]
    }

    /// The tensor as a matrix.
    pub fn matrix(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::new(
            self.ixx, self.ixy, self.ixz, self.ixy, self.iyy, self.iyz, self.ixz, self.iyz, self.izz,
        )
    }
}

/// The {B} axis a shape's axis lies along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Along x of {B}.
    X,
    /// Along y of {B}.
    Y,
    /// Along z of {B}.
    Z,
}

impl Axis {
    /// Index of the axis (x = 0).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// Geometry of a part, all lengths in m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Solid cylinder of uniform density.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Height along `axis`, m.
        height: f64,
        /// Symmetry axis.
        axis: Axis,
    },
    /// Hollow tube of square section and uniform density.
    SquareTube {
        /// Length along `axis`, m.
        length: f64,
        /// Outer side of the square section, m.
        side: f64,
        /// Wall thickness, m (at most half the side).
        wall: f64,
        /// Long axis.
        axis: Axis,
    },
    /// Solid box of uniform density.
    Brick {
        /// Edge lengths along x, y, z of {B}, m.
        #[serde(deserialize_with = "quadcog_input::exact::array")]
        size: [f64; 3],
    },
    /// A point mass: no inertia about its own centre.
    Point,
}

/// One rotor: the propeller joint where its loads act and, optionally, its
/// motor and propeller bodies. A vehicle read from a URDF has neither: its
/// motor and propeller masses live in ordinary `[[part]]`s, and the loads
/// act on the centre at the joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorSpec {
    /// Motor number, 1..=4 (front, right, rear, left).
    pub index: u32,
    /// Position of the propeller joint `J_i` in {B}, m: thrust and reaction
    /// torque act here.
    #[serde(deserialize_with = "quadcog_input::exact::array")]
    pub joint: [f64; 3],
    /// Sign of the reaction torque about +z of {B}: -1 or +1.
    pub reaction_sign: f64,
    /// Which way the propeller spins, seen from above (optional): where a
    /// file states it, `quadcog check` holds the reaction sign to it (a
    /// propeller spun counter-clockwise turns the body clockwise: -1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin: Option<Spin>,
    /// The motor body.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<PartSpec>,
    /// The propeller body (rigid, not spinning), on the motor when there
    /// is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propeller: Option<PartSpec>,
}

/// Which way a propeller spins, seen from above (from +z of {B}).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spin {
    /// Counter-clockwise (angular velocity along +z): its reaction turns
    /// the body about -z, reaction sign -1.
    Ccw,
    /// Clockwise (angular velocity along -z): reaction sign +1.
    Cw,
}

impl Spin {
    /// Its name in a message.
    pub fn name(self) -> &'static str {
        match self {
            Spin::Ccw => "counter-clockwise",
            Spin::Cw => "clockwise",
        }
    }
}

/// Linear motor model `F = a v + b`, `M = c v + d` with voltage limits
/// (paper eq. 19, docs/model.md section 3): as a file writes it, and, in a
/// [`crate::Vehicle`], as validation checked it (`a` and `c` positive,
/// `v_max > v_min`, all finite).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Thrust coefficient `a`, N/V.
    pub a: f64,
    /// Thrust constant `b`, N.
    pub b: f64,
    /// Reaction torque coefficient `c`, N m/V.
    pub c: f64,
    /// Reaction torque constant `d`, N m.
    pub d: f64,
    /// Lowest motor voltage, V.
    pub v_min: f64,
    /// Highest motor voltage, V.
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

/// A payload: a point mass rigidly attached to the body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Position `l_o` of the payload in {B}, m.
    #[serde(deserialize_with = "quadcog_input::exact::array")]
    pub position: [f64; 3],
}

/// How one rotor acts, as a file states it before it is a quadcog
/// vehicle's: where it pushes, along what, and how its thrust and moment
/// follow its command, in {B} (what `quadcog check` judges of a layout,
/// and what MJCF in reads from a file's actuators).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorAction {
    /// The propeller joint `J_i` from O, m.
    pub p_OJ_B: nalgebra::Vector3<f64>,
    /// The thrust's direction (a unit vector).
    pub n_B: nalgebra::Vector3<f64>,
    /// Thrust per unit of command along `n_B`, N/u.
    pub a: f64,
    /// Thrust at zero command, N.
    pub b: f64,
    /// Moment about `n_B` per unit of command, N m/u; its sign is the
    /// reaction sign.
    pub c: f64,
    /// Moment about `n_B` at zero command, N m.
    pub d: f64,
    /// The command's range, u.
    pub range: [f64; 2],
}
