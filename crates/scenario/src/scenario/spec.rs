use super::*;

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Short name; the stem of the shipped file.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Vehicle file, relative to the scenario file.
    pub vehicle: PathBuf,
    /// Simulated time, s.
    pub duration: f64,
    /// Controller period, s (default 1 ms).
    #[serde(default)]
    pub ts: Option<f64>,
    /// Payload, if any.
    #[serde(default)]
    pub payload: Option<PayloadSpec>,
    /// Reference signals.
    pub reference: ReferenceSpec,
    /// PID gains (default: paper Table V).
    #[serde(default)]
    pub gains: Option<GainsSpec>,
    /// What the controller knows of the vehicle.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// Each model's settings section, `[integration.<model>]`, parsed by
    /// the model itself ([`quadcog_registry::Model::parse_settings`]).
    #[serde(default)]
    pub integration: std::collections::BTreeMap<String, toml::Value>,
    /// When a run counts as diverged.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// Values outside the plausible bounds ([`plausible`]) that the file
    /// means: field path to the reason.
    #[serde(default)]
    pub implausible: std::collections::BTreeMap<String, String>,
    /// Payload grasps and releases in flight (`[[event]]`), in time order.
    #[serde(default, rename = "event")]
    pub events: Vec<EventSpec>,
    /// The wind (`[wind]`, optional: absent, still air).
    #[serde(default)]
    pub wind: Option<WindSpec>,
}

/// A payload change in flight, as written.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum EventSpec {
    /// A point mass at rest in {G} attaches rigidly where O + R p puts it.
    Grasp {
        /// Time, s (a whole number of controller periods).
        at: f64,
        /// Mass, kg.
        mass: f64,
        /// Where it attaches: from O, in {B}, m.
        #[serde(deserialize_with = "quadcog_input::exact::array")]
        position: [f64; 3],
    },
    /// The payload aboard leaves.
    Release {
        /// Time, s (a whole number of controller periods).
        at: f64,
    },
}

/// The four reference signals, each a list of segments.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Altitude of O, m.
    #[serde(default)]
    pub z: Vec<SegmentSpec>,
    /// Roll, rad.
    #[serde(default)]
    pub phi: Vec<SegmentSpec>,
    /// Pitch, rad.
    #[serde(default)]
    pub theta: Vec<SegmentSpec>,
    /// Yaw, rad.
    #[serde(default)]
    pub psi: Vec<SegmentSpec>,
    /// Position of O along x of {G}, m.
    #[serde(default)]
    pub x: Vec<SegmentSpec>,
    /// Position of O along y of {G}, m.
    #[serde(default)]
    pub y: Vec<SegmentSpec>,
    /// A path through space (added to x, y and z), with its velocity and
    /// acceleration: what a position-tracking controller follows.
    #[serde(default)]
    pub path: Option<PathSpec>,
}

/// A path as written (docs/controllers.md); times in s, positions of O in
/// {G}, m.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PathSpec {
    /// Around a circle, counter-clockwise from above, from its point
    /// `centre + (radius, 0, 0)`.
    Circle {
        /// Centre.
        #[serde(deserialize_with = "quadcog_input::exact::array")]
        centre: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Time of one turn, s.
        period: f64,
        /// When it leaves its first point, s.
        start: f64,
    },
    /// A figure eight (the lemniscate of Gerono), from its centre.
    FigureEight {
        /// Centre.
        #[serde(deserialize_with = "quadcog_input::exact::array")]
        centre: [f64; 3],
        /// Half its length along x, m.
        radius: f64,
        /// Time of once round, s.
        period: f64,
        /// When it leaves the centre, s.
        start: f64,
    },
    /// Minimum-jerk legs from rest to rest between waypoints.
    MinimumJerk {
        /// The waypoints, in time order.
        waypoints: Vec<WaypointSpec>,
    },
    /// A flip: held at `position`, one whole roll from `start` in
    /// `duration` s under `thrust` times the nominal weight, held again.
    Flip {
        /// Where O is held.
        #[serde(deserialize_with = "quadcog_input::exact::array")]
        position: [f64; 3],
        /// When the turn starts, s.
        start: f64,
        /// How long it lasts, s.
        duration: f64,
        /// The collective thrust during the turn, a fraction of the
        /// nominal weight.
        thrust: f64,
    },
}

/// One waypoint as written.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// When, s.
    pub at: f64,
    /// Where, m.
    #[serde(deserialize_with = "quadcog_input::exact::array")]
    pub position: [f64; 3],
}

/// One reference segment; times in s, on the controller's tick grid.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SegmentSpec {
    /// `amplitude` from `start` on.
    Step {
        /// Switch time, s.
        start: f64,
        /// Value, rad or m.
        amplitude: f64,
    },
    /// `+amplitude` on `[start, start + width)`, `-amplitude` on the next
    /// `width`.
    Doublet {
        /// Start of the positive half, s.
        start: f64,
        /// Length of each half, s.
        width: f64,
        /// Height, rad or m.
        amplitude: f64,
    },
}

/// Gains of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
    /// Derivative gain (on the measured rate).
    pub kd: f64,
}

/// Gains of the four channels.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Altitude channel.
    pub altitude: PidSpec,
    /// Roll channel.
    pub roll: PidSpec,
    /// Pitch channel.
    pub pitch: PidSpec,
    /// Yaw channel.
    pub yaw: PidSpec,
}

/// What the controller knows of the vehicle.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// The controller kind (default `"pid"`, the paper's), one of the
    /// registry's ([`quadcog_registry::Registry::controllers`]).
    #[serde(default)]
    pub kind: Option<String>,
    /// The mixer, `"paper"` or `"vehicle"` (default: the kind's own; the
    /// PID's is the paper's).
    #[serde(default)]
    pub mixer: Option<String>,
    /// The mass the altitude law compensates (default `"nominal"`).
    #[serde(default)]
    pub nominal_mass: Option<NominalMass>,
    /// The kind's own settings (`[controller.settings]`), parsed by the
    /// kind ([`quadcog_registry::ControllerKind::parse_settings`]).
    #[serde(default)]
    pub settings: Option<toml::Value>,
}

/// The mass the altitude law `T = (m_nom g + out) / (cos phi cos theta)`
/// compensates. Written `"nominal"`, `"true"` or a number of kg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum NominalMass {
    /// The vehicle without its payload (docs/model.md section 4: the
    /// controller does not know the payload).
    #[default]
    Nominal,
    /// The vehicle with its payload: the counterfactual of a controller that
    /// knows the payload's mass.
    True,
    /// A given mass, kg.
    Kilograms(f64),
}

impl NominalMass {
    /// The mass, kg, for `vehicle` (its payload aboard).
    pub fn of(self, vehicle: &Vehicle) -> f64 {
        match self {
            NominalMass::Nominal => vehicle.nominal_mass_properties().mass,
            NominalMass::True => vehicle.mass_properties().mass,
            NominalMass::Kilograms(m) => m,
        }
    }
}

impl std::fmt::Display for NominalMass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NominalMass::Nominal => f.write_str("nominal"),
            NominalMass::True => f.write_str("true"),
            NominalMass::Kilograms(m) => write!(f, "{m} kg"),
        }
    }
}

impl<'de> Deserialize<'de> for NominalMass {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = NominalMass;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(r#""nominal", "true" (the mass with the payload) or a mass in kg"#)
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "nominal" => Ok(NominalMass::Nominal),
                    "true" => Ok(NominalMass::True),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(NominalMass::Kilograms(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(NominalMass::Kilograms(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(NominalMass::Kilograms(v as f64))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// Divergence limits; a run beyond any of them stops with an error.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest |roll| or |pitch|, rad.
    #[serde(default)]
    pub max_tilt: Option<f64>,
    /// Largest speed of O, m/s.
    #[serde(default)]
    pub max_speed: Option<f64>,
    /// Largest angular speed, rad/s.
    #[serde(default)]
    pub max_rate: Option<f64>,
}
