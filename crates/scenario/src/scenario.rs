use std::path::{Path, PathBuf};

use std::num::NonZeroU32;

use quadcog_controller::{ControllerConfig, Gains, PidGains, ReferenceSchedule, Segment, Signal};
use quadcog_input::{FieldError, Fields, from_toml_str, short};
use quadcog_plant::STANDARD_GRAVITY;
use quadcog_vehicle::{Number, Payload, PayloadChange, PayloadSpec, Vehicle, VehicleError, VehiclePlant};

use std::sync::Arc;

use crate::wind::{Wind, WindSpec};
use nalgebra::Vector3;
use quadcog_registry::{Configured, EngineAt, Model, ModelKind, Registry, SectionContext};
use serde::Deserialize;

/// The controller period of the paper, s.
pub const DEFAULT_TS: f64 = 1e-3;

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

/// A validated payload change: at tick `tick`, before the controller reads
/// the state (the row of that tick shows the state after it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// The tick.
    pub tick: u64,
    /// What changes.
    pub change: PayloadChange,
}

/// Bounds a real vehicle of this kind, and a sensible run of it, stay
/// inside. A scenario outside one is refused with a one-line error naming
/// the field, unless its `[implausible]` table names that field with a
/// reason (`"gains.roll.kd" = "a loop made unstable on purpose"`), as a
/// vehicle file's `non_physical_inertia` does for an inertia. Besides the
/// numeric bounds here, every payload event and every gust must come
/// before the run's last tick (else it acts on nothing flown); the file
/// acknowledges those as `"events"` and `"wind"`.
pub mod plausible {
    /// The payload sits within this many arm lengths of O.
    pub const REACH_ARM_LENGTHS: f64 = quadcog_vehicle::PLAUSIBLE_REACH_ARM_LENGTHS;
    /// Shortest controller period, s (10 kHz: faster than any autopilot
    /// loop, and the run's cost grows with it).
    pub const MIN_TS: f64 = 1e-4;
    /// Longest controller period, s (10 Hz: slower cannot hold attitude).
    pub const MAX_TS: f64 = 0.1;
    /// Strongest wind, m/s, steady and gusts summed: a strong gale
    /// (Beaufort 10 is 24.5 to 28.4 m/s); no vehicle of this kind flies
    /// in more.
    pub const MAX_WIND: f64 = 30.0;
    /// Largest altitude step, m: far above any flight of this kind (120 m
    /// is the usual legal ceiling for small drones); the shipped and drawn
    /// steps are at most 2 m.
    pub const MAX_ALTITUDE_STEP: f64 = 1000.0;
    /// Largest attitude step or doublet, rad: one full turn (the flips of
    /// fixtures/tumbling command 3.5 rad, through pi); an angle beyond is
    /// the same attitude commanded as a spin.
    pub const MAX_ATTITUDE_STEP: f64 = std::f64::consts::TAU;
    /// The controller's nominal mass (`[controller] nominal_mass` in kg)
    /// within this factor of the vehicle's true mass with its payload, both
    /// ways: a mass the controller is told wrongly on purpose is a study
    /// (`nominal_mass = "nominal"` leaves the payload out); 5000 kg for a
    /// 1.8 kg vehicle is a typo.
    pub const NOMINAL_MASS_FACTOR: f64 = 10.0;
    /// The fields of the scenario itself these bounds apply to; each
    /// model's own bounded fields (and their bounds) are the model's
    /// ([`fields`]).
    pub const SCENARIO_FIELDS: [&str; 19] = [
        "ts",
        "wind",
        "events",
        "reference",
        "controller.nominal_mass",
        "payload.mass",
        "payload.position",
        "gains.altitude.kp",
        "gains.altitude.ki",
        "gains.altitude.kd",
        "gains.roll.kp",
        "gains.roll.ki",
        "gains.roll.kd",
        "gains.pitch.kp",
        "gains.pitch.ki",
        "gains.pitch.kd",
        "gains.yaw.kp",
        "gains.yaw.ki",
        "gains.yaw.kd",
    ];

    /// Every field the bounds apply to (what `[implausible]` may name):
    /// the scenario's, then `integration.<model>.<field>` for each model of
    /// `registry` ([`quadcog_registry::Model::bounded_fields`]).
    pub fn fields(registry: &quadcog_registry::Registry) -> Vec<String> {
        SCENARIO_FIELDS.iter().map(|f| (*f).to_owned()).chain(registry.bounded_fields()).collect()
    }
}

/// The `[implausible]` acknowledgements of a file, checked.
#[derive(Debug, Clone, Default, PartialEq)]
struct Acknowledged(std::collections::BTreeMap<String, String>);

impl Acknowledged {
    fn new(
        f: &Fields<'_>,
        table: &std::collections::BTreeMap<String, String>,
        registry: &Registry,
    ) -> Result<Self, FieldError> {
        let fields = plausible::fields(registry);
        for (field, reason) in table {
            let key = format!("implausible.{field}");
            if !fields.contains(field) {
                // The list is two dozen names long: the nearest is said.
                let nearest = fields
                    .iter()
                    .min_by_key(|known| strsim::levenshtein(known, field))
                    .map_or(String::new(), |n| format!("; the nearest is {n:?}"));
                return Err(
                    f.invalid(&key, format!("names no bounded field (of the {}{nearest})", fields.len()))
                );
            }
            f.not_blank(&key, reason)?;
        }
        Ok(Self(table.clone()))
    }

    /// Ok if `ok`, or if the file acknowledges `field`; else the error
    /// says what is implausible and how to acknowledge it.
    fn check(
        &self,
        f: &Fields<'_>,
        field: &str,
        ok: bool,
        problem: impl FnOnce() -> String,
    ) -> Result<(), FieldError> {
        self.check_as(f, field, field, ok, problem)
    }

    /// [`Acknowledged::check`] of `field` acknowledged as `key` (one key
    /// for a list's elements: `events`, `wind`).
    fn check_as(
        &self,
        f: &Fields<'_>,
        field: &str,
        key: &str,
        ok: bool,
        problem: impl FnOnce() -> String,
    ) -> Result<(), FieldError> {
        if ok || self.0.contains_key(key) {
            return Ok(());
        }
        Err(f.invalid(
            field,
            format!(
                "{}; if that is meant, say why in the file: [implausible] \"{key}\" = \"...\"",
                problem()
            ),
        ))
    }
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// The mass the altitude law compensates (default `"nominal"`).
    #[serde(default)]
    pub nominal_mass: Option<NominalMass>,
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

/// Validated divergence limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest |roll| or |pitch|, rad (default 1.2: Z-Y-X angles and the
    /// tilt compensation break down towards pi/2).
    pub max_tilt: f64,
    /// Largest speed of O, m/s (default 100).
    pub max_speed: f64,
    /// Largest angular speed, rad/s (default 50).
    pub max_rate: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { max_tilt: 1.2, max_speed: 100.0, max_rate: 50.0 }
    }
}

/// A scenario file, parsed and validated on its own: everything but the
/// vehicle it names, which [`ParsedScenario::resolve`] loads. Parsing does
/// no I/O.
#[derive(Debug, Clone)]
pub struct ParsedScenario {
    name: String,
    description: String,
    origin: PathBuf,
    vehicle_path: PathBuf,
    payload: Option<Payload>,
    schedule: ReferenceSchedule,
    ticks: u64,
    ts: f64,
    gains: Gains,
    nominal_mass: NominalMass,
    registry: Arc<Registry>,
    configured: Vec<Configured>,
    limits: Limits,
    acknowledged: Acknowledged,
    events: Vec<Event>,
    wind: Wind,
}

/// A payload `p` aboard `vehicle` (without its own payload) as a scenario
/// file's payload is checked: within the vehicle's plausible reach of O and
/// no heavier than its rotors can lift with it (each unless `acknowledged`).
/// What a file's `[payload]`, `sweep`'s heaviest and `linearise`'s masses
/// all pass, the composite then checked a rigid body
/// ([`Vehicle::composite_problem`]); `f` names where it came from.
fn payload_plausible(
    vehicle: &Vehicle,
    p: &Payload,
    acknowledged: &Acknowledged,
    f: &Fields<'_>,
) -> Result<(), ScenarioError> {
    let reach = vehicle.plausible_reach();
    // Scaled by its largest component first: 1e300 m squared is inf.
    let p_OL_B = p.p_OL_B();
    let scale = p_OL_B.amax();
    let distance = if scale > 0.0 { scale * (p_OL_B / scale).norm() } else { 0.0 };
    acknowledged.check(f, Number::PayloadPosition(0).field(), distance <= reach, || {
        format!(
            "{} m from O is more than {} arm lengths ({} m)",
            short(distance),
            plausible::REACH_ARM_LENGTHS,
            short(reach)
        )
    })?;
    let a = vehicle.actuator();
    let full = quadcog_vehicle::ROTOR_COUNT as f64 * (a.a * a.v_max + a.b) / STANDARD_GRAVITY;
    let own = vehicle.nominal_mass_properties().mass;
    // A vehicle its rotors cannot lift is the vehicle's fault, not
    // the payload's.
    if own >= full {
        return Err(f
            .invalid(
                "vehicle",
                format!(
                    "{}: its mass {} kg is more than its rotors can lift ({} kg at full voltage)",
                    vehicle.origin().display(),
                    short(own),
                    short(full)
                ),
            )
            .into());
    }
    let lift = full - own;
    acknowledged.check(f, Number::PayloadMass.field(), p.mass() <= lift, || {
        format!(
            "{} kg is more than the rotors can lift with the vehicle ({} kg at full voltage)",
            short(p.mass()),
            short(lift)
        )
    })?;
    Ok(())
}

/// A scenario that is ready to run: every value validated, the vehicle
/// (with its payload) loaded.
#[derive(Debug, Clone)]
pub struct Scenario {
    name: String,
    description: String,
    origin: PathBuf,
    vehicle: Vehicle,
    /// Models that fly a changed copy of the vehicle, and the changes.
    slipped: Vec<(ModelKind, Vehicle)>,
    changes: Vec<String>,
    schedule: ReferenceSchedule,
    ticks: u64,
    controller: ControllerConfig,
    nominal_mass: NominalMass,
    events: Vec<Event>,
    wind: Wind,
    /// The models it can be run through.
    registry: Arc<Registry>,
    /// Each model of the registry with its settings: its section's, else
    /// its defaults.
    configured: Vec<Configured>,
    limits: Limits,
    /// The file's `[implausible]` acknowledgements.
    acknowledged: Acknowledged,
}

/// A scenario file that cannot be used: names the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{origin}: cannot read: {source}")]
    Io {
        /// The file.
        origin: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Bad TOML, a field that does not match the schema, or a bad value.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// The vehicle file the scenario names is bad.
    #[error("{0}")]
    Vehicle(#[from] VehicleError),
    /// No shipped scenario of that name, and no such file.
    #[error("no scenario {name:?}: not a file, and not one of the shipped scenarios ({known}) in {dir}")]
    Unknown {
        /// What was asked for.
        name: String,
        /// The shipped names.
        known: String,
        /// Where shipped scenarios are looked up.
        dir: PathBuf,
    },
}

impl ScenarioError {
    /// The field the error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Field(e) => Some(&e.field),
            ScenarioError::Vehicle(v) => v.field(),
            _ => None,
        }
    }
}

/// The workspace's `fixtures/` folder (override with `QUADCOG_FIXTURES`).
pub fn fixtures_dir() -> PathBuf {
    std::env::var_os("QUADCOG_FIXTURES").map(PathBuf::from).unwrap_or_else(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
        dir.canonicalize().unwrap_or(dir)
    })
}

/// Names of the shipped scenarios (`fixtures/scenarios/*.toml`), sorted.
pub fn shipped_names() -> Vec<String> {
    let dir = fixtures_dir().join("scenarios");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    names
}

/// `path` as named in the file `origin`: relative to the file's directory,
/// made absolute and lexically normalised (`.` and `..` folded), so that an
/// error shows where the file was looked for.
fn resolved(origin: &Path, path: &Path) -> PathBuf {
    let joined = origin.parent().unwrap_or(Path::new("")).join(path);
    let absolute = std::path::absolute(&joined).unwrap_or(joined);
    let mut out = PathBuf::new();
    for part in absolute.components() {
        match part {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// How far a time may sit from the tick grid and still be read as on it,
/// relative to the larger of the time and the period: decimal times such as
/// 3.0 s at 1 ms are off the binary grid by a few ulps; a time one
/// microsecond off at 1 ms (1e-3 relative) is refused.
const TICK_GRID_RELATIVE: f64 = 1e-9;

/// A time as a whole number of controller periods `ts`.
/// Most controller periods a time in a scenario may count: 2^53, the
/// largest range of integers an f64 holds exactly.
const MAX_TICKS: f64 = 9_007_199_254_740_992.0;

fn grid_ticks(f: &Fields<'_>, field: &str, t: f64, ts: f64) -> Result<u64, FieldError> {
    f.non_negative(field, t)?;
    let k = (t / ts).round();
    // Past 2^53 periods a tick count is no longer exact in f64, and past
    // 2^64 it saturated (1e300 s read as 18446744073709550 s).
    if k > MAX_TICKS {
        return Err(f.invalid(
            field,
            format!("{} s is more than 2^53 controller periods ({} s)", short(t), short(ts)),
        ));
    }
    if (k * ts - t).abs() > TICK_GRID_RELATIVE * ts.max(t) {
        return Err(f.invalid(
            field,
            format!("{} s is not a whole number of controller periods ({} s)", short(t), short(ts)),
        ));
    }
    Ok(k as u64)
}

/// A run's duration as its ticks: positive, on the grid, and at least one
/// controller period (1e-300 s was on the grid as 0 ticks: nothing flown,
/// and the verdict said PASS).
fn duration_ticks(f: &Fields<'_>, duration: f64, ts: f64) -> Result<u64, FieldError> {
    f.positive("duration", duration)?;
    let ticks = grid_ticks(f, "duration", duration, ts)?;
    if ticks == 0 {
        return Err(f.invalid(
            "duration",
            format!(
                "{} s is less than one controller period ({} s): nothing would be flown",
                short(duration),
                short(ts)
            ),
        ));
    }
    Ok(ticks)
}

fn signal(f: &Fields<'_>, field: &str, segments: &[SegmentSpec], ts: f64) -> Result<Signal, FieldError> {
    let mut out = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        let g = format!("{field}[{i}]");
        out.push(match *s {
            SegmentSpec::Step { start, amplitude } => Segment::Step {
                start: grid_ticks(f, &format!("{g}.start"), start, ts)?,
                amplitude: f.finite(&format!("{g}.amplitude"), amplitude)?,
            },
            SegmentSpec::Doublet { start, width, amplitude } => {
                f.positive(&format!("{g}.width"), width)?;
                Segment::Doublet {
                    start: grid_ticks(f, &format!("{g}.start"), start, ts)?,
                    width: grid_ticks(f, &format!("{g}.width"), width, ts)?,
                    amplitude: f.finite(&format!("{g}.amplitude"), amplitude)?,
                }
            }
        });
    }
    Ok(Signal { segments: out })
}

/// The events, checked: on the tick grid, within the run, in time order
/// (two at one tick are out of order too), a grasp only with no payload
/// aboard and a release only with one.
fn events(
    f: &Fields<'_>,
    origin: &Path,
    specs: &[EventSpec],
    mut aboard: bool,
    ts: f64,
    last_tick: u64,
) -> Result<Vec<Event>, FieldError> {
    let mut out: Vec<Event> = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        let field = format!("event[{i}]");
        let at = match *spec {
            EventSpec::Grasp { at, .. } | EventSpec::Release { at } => at,
        };
        let tick = grid_ticks(f, &format!("{field}.at"), at, ts)?;
        if tick > last_tick {
            return Err(
                f.invalid(&format!("{field}.at"), format!("{} s is after the end of the run", short(at)))
            );
        }
        if let Some(previous) = out.last().filter(|e| e.tick >= tick) {
            return Err(f.invalid(
                &format!("{field}.at"),
                format!(
                    "{} s is not after the previous event ({} s): events must be in time order",
                    short(at),
                    short(previous.tick as f64 * ts)
                ),
            ));
        }
        let change = match *spec {
            EventSpec::Grasp { mass, position, .. } => {
                if aboard {
                    return Err(f.invalid(&field, "a grasp with a payload already aboard (release it first)"));
                }
                let p = Payload::from_spec(&PayloadSpec { mass, position }, origin, &field)?;
                aboard = true;
                PayloadChange::Grasp(p)
            }
            EventSpec::Release { .. } => {
                if !aboard {
                    return Err(f.invalid(&field, "a release with no payload aboard"));
                }
                aboard = false;
                PayloadChange::Release
            }
        };
        out.push(Event { tick, change });
    }
    Ok(out)
}

fn pid(p: &PidSpec) -> PidGains {
    PidGains { kp: p.kp, ki: p.ki, kd: p.kd }
}

/// Longest scenario name, in characters: it becomes part of the output
/// files' names (`MODEL-NAME.csv`, `power-NAME.md`), which file systems
/// cap at 255 bytes.
pub const MAX_NAME_LEN: usize = 100;

/// A scenario's name names files under `--out`: ASCII letters, digits,
/// `.`, `-` and `_`, not beginning with `.` (no separator, no `..`, no
/// hidden file), at most [`MAX_NAME_LEN`] characters.
fn check_name(f: &Fields<'_>, name: &str) -> Result<(), FieldError> {
    let len = name.chars().count();
    if len > MAX_NAME_LEN {
        return Err(f.invalid(
            "name",
            format!("is {len} characters long, more than {MAX_NAME_LEN}: it names the output files"),
        ));
    }
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_');
    if let Some(c) = name.chars().find(|&c| !allowed(c)) {
        return Err(f.invalid(
            "name",
            format!("holds {c:?}: a name may hold only ASCII letters, digits, '.', '-' and '_' (it names the output files)"),
        ));
    }
    if name.starts_with('.') {
        return Err(f.invalid(
            "name",
            "begins with '.': it names the output files, which would be hidden or outside --out",
        ));
    }
    Ok(())
}

impl ParsedScenario {
    /// Parses and validates scenario text (no I/O) for the models of
    /// `registry`: their sections of `[integration]` are theirs to read.
    pub fn parse_in(text: &str, origin: &Path, registry: &Arc<Registry>) -> Result<Self, ScenarioError> {
        let f = Fields::file(origin);
        let spec: ScenarioSpec = from_toml_str(text, &f)?;
        f.not_blank("name", &spec.name)?;
        check_name(&f, &spec.name)?;
        let ack = Acknowledged::new(&f, &spec.implausible, registry)?;
        let ts = f.positive("ts", spec.ts.unwrap_or(DEFAULT_TS))?;
        ack.check(&f, "ts", (plausible::MIN_TS..=plausible::MAX_TS).contains(&ts), || {
            format!("{} s is outside {} to {} s", short(ts), plausible::MIN_TS, plausible::MAX_TS)
        })?;
        let ticks = duration_ticks(&f, spec.duration, ts)?;
        let vehicle_path = resolved(origin, &spec.vehicle);
        let payload = match &spec.payload {
            Some(p) => Some(Payload::from_spec(p, origin, "payload")?),
            None => None,
        };
        let r = &spec.reference;
        let schedule = ReferenceSchedule {
            z: signal(&f, "reference.z", &r.z, ts)?,
            phi: signal(&f, "reference.phi", &r.phi, ts)?,
            theta: signal(&f, "reference.theta", &r.theta, ts)?,
            psi: signal(&f, "reference.psi", &r.psi, ts)?,
        };
        // Each segment's amplitude plausible (one key for them all, as for
        // events). A segment that starts after the run's end is flown as
        // nothing, and is allowed: a scenario shortened by its duration
        // alone keeps its later references.
        for (field, signal, most, unit) in [
            ("reference.z", &schedule.z, plausible::MAX_ALTITUDE_STEP, "m"),
            ("reference.phi", &schedule.phi, plausible::MAX_ATTITUDE_STEP, "rad"),
            ("reference.theta", &schedule.theta, plausible::MAX_ATTITUDE_STEP, "rad"),
            ("reference.psi", &schedule.psi, plausible::MAX_ATTITUDE_STEP, "rad"),
        ] {
            for (i, segment) in signal.segments.iter().enumerate() {
                let (Segment::Step { amplitude, .. } | Segment::Doublet { amplitude, .. }) = *segment;
                ack.check_as(
                    &f,
                    &format!("{field}[{i}].amplitude"),
                    "reference",
                    amplitude.abs() <= most,
                    || format!("{} {unit} is more than {} {unit}", short(amplitude), short(most)),
                )?;
            }
        }
        let gains = match &spec.gains {
            Some(g) => Gains {
                altitude: pid(&g.altitude),
                roll: pid(&g.roll),
                pitch: pid(&g.pitch),
                yaw: pid(&g.yaw),
            }
            .checked()
            .map_err(|e| e.in_file(origin, ""))?,
            None => Gains::default(),
        };
        for (name, g) in
            [("altitude", gains.altitude), ("roll", gains.roll), ("pitch", gains.pitch), ("yaw", gains.yaw)]
        {
            for (k, x) in [("kp", g.kp), ("ki", g.ki), ("kd", g.kd)] {
                ack.check(&f, &format!("gains.{name}.{k}"), x >= 0.0, || {
                    format!("{x} is negative: every loop needs kp, ki, kd >= 0 to hold its axis")
                })?;
            }
        }
        let nominal_mass = spec.controller.nominal_mass.unwrap_or_default();
        if let NominalMass::Kilograms(m) = nominal_mass {
            f.positive("controller.nominal_mass", m)?;
        }
        let plausible =
            |field: &str, ok: bool, problem: &dyn Fn() -> String| ack.check(&f, field, ok, problem);
        let configured = registry.configure(origin, &spec.integration, &plausible, ts)?;
        let events = events(&f, origin, &spec.events, payload.is_some(), ts, ticks)?;
        let wind = match &spec.wind {
            None => Wind::default(),
            Some(w) => Wind::from_spec(&f, w, ts, |field, t| grid_ticks(&f, field, t, ts))?,
        };
        // A payload change at the run's last tick, or a gust that starts
        // at it or later, acts on nothing that is flown.
        for (i, e) in events.iter().enumerate() {
            ack.check_as(&f, &format!("event[{i}].at"), "events", e.tick < ticks, || {
                format!(
                    "{} s is the end of the run: the change acts on nothing flown",
                    short(e.tick as f64 * ts)
                )
            })?;
        }
        for (i, g) in spec.wind.iter().flat_map(|w| w.gusts.iter()).enumerate() {
            let field = format!("wind.gusts[{i}].start");
            let start = grid_ticks(&f, &field, g.start, ts)?;
            ack.check_as(&f, &field, "wind", start < ticks, || {
                format!(
                    "{} s is not before the end of the run ({} s): the gust blows on nothing flown",
                    short(g.start),
                    short(ticks as f64 * ts)
                )
            })?;
        }
        let strongest = wind.strongest(ticks);
        ack.check(&f, "wind", strongest <= plausible::MAX_WIND, || {
            format!(
                "{} m/s (steady and gusts summed) is more than {} m/s",
                short(strongest),
                plausible::MAX_WIND
            )
        })?;
        let d = Limits::default();
        let l = &spec.limits;
        let limits = Limits {
            max_tilt: f.positive("limits.max_tilt", l.max_tilt.unwrap_or(d.max_tilt))?,
            max_speed: f.positive("limits.max_speed", l.max_speed.unwrap_or(d.max_speed))?,
            max_rate: f.positive("limits.max_rate", l.max_rate.unwrap_or(d.max_rate))?,
        };
        let parsed = Self {
            name: spec.name,
            description: spec.description,
            origin: origin.to_owned(),
            vehicle_path,
            payload,
            schedule,
            ticks,
            ts,
            gains,
            nominal_mass,
            registry: Arc::clone(registry),
            configured,
            limits,
            acknowledged: ack,
            events,
            wind,
        };
        Ok(parsed)
    }

    /// The vehicle file the scenario names, resolved relative to the
    /// scenario file (absolute, `.` and `..` folded).
    pub fn vehicle_path(&self) -> &Path {
        &self.vehicle_path
    }

    /// Loads the vehicle the scenario names and completes the scenario.
    pub fn resolve(self) -> Result<Scenario, ScenarioError> {
        let vehicle = Vehicle::load(&self.vehicle_path)?;
        self.with_vehicle(&vehicle)
    }

    /// Completes the scenario with `vehicle` (no I/O): the payload goes
    /// aboard, the controller is the paper's for the vehicle with the
    /// file's period, gains and nominal mass.
    pub fn with_vehicle(self, vehicle: &Vehicle) -> Result<Scenario, ScenarioError> {
        let relabel = |e: FieldError| e.in_file(&self.origin, "");
        if let Some(p) = &self.payload {
            payload_plausible(vehicle, p, &self.acknowledged, &Fields::file(&self.origin))?;
        }
        if !self.wind.is_still() && vehicle.aero().is_none() {
            return Err(Fields::file(&self.origin)
                .invalid(
                    "wind",
                    format!(
                        "the vehicle ({}) has no [aero] drag, so the wind would act on nothing: \
                         give the vehicle [aero] rotor_drag or drag_area, or remove [wind]",
                        vehicle.origin().display()
                    ),
                )
                .into());
        }
        let vehicle = match &self.payload {
            Some(p) => vehicle.with_payload(p),
            None => vehicle.without_payload(),
        };
        if let NominalMass::Kilograms(m) = self.nominal_mass {
            let true_mass = vehicle.mass_properties().mass;
            let k = plausible::NOMINAL_MASS_FACTOR;
            let ratio = m / true_mass;
            self.acknowledged
                .check(
                    &Fields::file(&self.origin),
                    "controller.nominal_mass",
                    (1.0 / k..=k).contains(&ratio),
                    || {
                        format!(
                            "{} kg is not within {k} times the vehicle's {} kg (with its payload, if any)",
                            short(m),
                            short(true_mass)
                        )
                    },
                )
                .map_err(ScenarioError::from)?;
        }
        // Every model integrates the composite: it must be a rigid body
        // (an acknowledged 1e300 kg payload is not one).
        if let Some(problem) = vehicle.composite_problem() {
            let field = if self.payload.is_some() { "payload" } else { "vehicle" };
            return Err(Fields::file(&self.origin)
                .invalid(field, format!("with it aboard, {problem}"))
                .into());
        }
        let controller = ControllerConfig::paper(&vehicle)
            .with_ts(self.ts)
            .and_then(|c| c.with_gains(self.gains))
            .and_then(|c| c.with_gravity(STANDARD_GRAVITY))
            .and_then(|c| c.with_nominal_mass(self.nominal_mass.of(&vehicle)))
            .map_err(relabel)?;
        Ok(Scenario {
            name: self.name,
            description: self.description,
            origin: self.origin,
            vehicle,
            slipped: Vec::new(),
            changes: Vec::new(),
            schedule: self.schedule,
            ticks: self.ticks,
            controller,
            nominal_mass: self.nominal_mass,
            events: self.events,
            wind: self.wind,
            registry: self.registry,
            configured: self.configured,
            limits: self.limits,
            acknowledged: self.acknowledged,
        })
    }
}

impl Scenario {
    /// Reads a shipped scenario by name, or a scenario file by path, for
    /// the models of `registry`.
    pub fn resolve_in(name_or_path: &str, registry: &Arc<Registry>) -> Result<Self, ScenarioError> {
        let path = Path::new(name_or_path);
        if path.is_file() {
            return Self::load_in(path, registry);
        }
        let dir = fixtures_dir().join("scenarios");
        let shipped = dir.join(format!("{name_or_path}.toml"));
        if shipped.is_file() {
            return Self::load_in(&shipped, registry);
        }
        Err(ScenarioError::Unknown { name: name_or_path.to_owned(), known: shipped_names().join(", "), dir })
    }

    /// Reads and validates a scenario file, and loads its vehicle, for the
    /// models of `registry`.
    pub fn load_in(path: &Path, registry: &Arc<Registry>) -> Result<Self, ScenarioError> {
        let text = quadcog_input::read_text(path, quadcog_input::MAX_TOML_BYTES)
            .map_err(|source| ScenarioError::Io { origin: path.to_owned(), source })?;
        ParsedScenario::parse_in(&text, path, registry)?.resolve()
    }

    /// The models it can be run through.
    pub fn registry(&self) -> &Registry {
        &self.registry
    }
    /// Every model, the reference first ([`Registry::all`]).
    pub fn models(&self) -> Vec<ModelKind> {
        self.registry.all()
    }
    /// The engines ([`Registry::engines`]).
    pub fn engines(&self) -> Vec<ModelKind> {
        self.registry.engines()
    }

    /// Why `model` cannot fly this scenario with its settings here (a
    /// feature it lacks, a step that does not divide the controller
    /// period: [`quadcog_registry::Model::refusal`]), if it cannot.
    pub fn refusal(&self, model: ModelKind) -> Option<String> {
        let flight = quadcog_registry::Flight {
            vehicle: self.vehicle_for(model),
            ts: self.ts(),
            wind: !self.wind().is_still(),
            events: !self.events().is_empty(),
        };
        self.configured(model).refusal(&flight)
    }

    /// The integration steps one flight of `model` at refinement 1 costs:
    /// the ticks times its steps a controller period
    /// ([`quadcog_registry::Model::steps_per_period`]). What a budget
    /// counts, before anything flies.
    pub fn flight_steps(&self, model: ModelKind) -> f64 {
        self.ticks() as f64 * self.configured(model).steps_per_period(self.ts())
    }

    /// Every model flown that cannot fly this scenario, with its refusal.
    pub fn refusals(&self) -> Vec<(ModelKind, String)> {
        self.models().into_iter().filter_map(|m| self.refusal(m).map(|why| (m, why))).collect()
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Free text.
    pub fn description(&self) -> &str {
        &self.description
    }
    /// What the scenario computes from, as text: the vehicle (and each
    /// slipped copy) by [`Vehicle::identity`], the reference, the ticks,
    /// the controller, the events, the wind, each model's settings and the
    /// limits, exactly; not its name, its words, its file or its
    /// acknowledgements. Two files that fly the same are one identity; a
    /// sharded sweep or power table records its digest, so that `merge`
    /// refuses parts of two different files that share a name.
    pub fn identity(&self) -> String {
        let Self {
            name: _,
            description: _,
            origin: _,
            vehicle,
            slipped,
            changes,
            schedule,
            ticks,
            controller,
            nominal_mass,
            events,
            wind,
            registry: _,
            configured,
            limits,
            acknowledged: _,
        } = self;
        let slipped: Vec<(ModelKind, String)> = slipped.iter().map(|(m, v)| (*m, v.identity())).collect();
        format!(
            "{:?}",
            (
                vehicle.identity(),
                slipped,
                changes,
                schedule,
                ticks,
                controller,
                nominal_mass,
                events,
                wind,
                configured,
                limits
            )
        )
    }
    /// The file it was read from.
    pub fn origin(&self) -> &Path {
        &self.origin
    }
    /// The vehicle, its payload (if any) among its parts.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The vehicle `model` flies: its changed copy if it has one.
    pub fn vehicle_for(&self, model: ModelKind) -> &Vehicle {
        self.slipped.iter().find(|(m, _)| *m == model).map_or(&self.vehicle, |(_, v)| v)
    }
    /// Whether the file's `[implausible]` table acknowledges `field` (one
    /// of [`plausible::fields`]): what a study that replaces the
    /// scenario's values checks its own against.
    pub fn acknowledges(&self, field: &str) -> bool {
        self.acknowledged.0.contains_key(field)
    }

    /// Whether `payload` may fly this scenario in place of its own,
    /// checked as the file's payload is (reach, lift, a rigid composite;
    /// the file's `[implausible]` acknowledgements hold): what a command
    /// that puts payloads of its own aboard (`sweep`, `linearise`) checks
    /// before it flies them. `origin` labels the error (the arguments the
    /// payload came from).
    pub fn check_payload(&self, payload: &Payload, origin: &str) -> Result<(), ScenarioError> {
        let (vehicle, f) = (self.vehicle.without_payload(), Fields::new(origin));
        payload_plausible(&vehicle, payload, &self.acknowledged, &f)?;
        match vehicle.with_payload(payload).composite_problem() {
            Some(problem) => Err(f.invalid("payload", format!("with it aboard, {problem}")).into()),
            None => Ok(()),
        }
    }

    /// The changes of some model's copy of the vehicle, in order, as
    /// their makers wrote them (`quadcog_mutants::Slip`).
    pub fn changes(&self) -> &[String] {
        &self.changes
    }

    /// The same scenario with `model` flying `vehicle` (its copy made
    /// wrong on purpose, on top of earlier changes of that model), `what`
    /// recorded among the changes; the other models and the controller
    /// keep the vehicle as written.
    pub fn with_vehicle_of(&self, model: ModelKind, vehicle: Vehicle, what: String) -> Self {
        let mut out = self.clone();
        out.slipped.retain(|(m, _)| *m != model);
        out.slipped.push((model, vehicle));
        out.changes.push(what);
        out
    }
    /// Reference signals on the tick grid.
    pub fn schedule(&self) -> &ReferenceSchedule {
        &self.schedule
    }
    /// Number of controller intervals; the trajectory has `ticks + 1` rows.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }
    /// The controller.
    pub fn controller(&self) -> &ControllerConfig {
        &self.controller
    }
    /// The settings `model` reads from this scenario (its section of
    /// `[integration]`, else its defaults for the period), typed by the
    /// model's own parse ([`Configured::settings_as`]); `None` if the
    /// scenario's registry holds no model of that name, or one whose
    /// section `model` does not read.
    pub fn settings_as<M: Model>(&self, model: &M) -> Option<M::Settings> {
        let held = self.registry.named(model.name())?;
        let f = Fields::file(&self.origin);
        let plausible = |field: &str, ok: bool, problem: &dyn Fn() -> String| {
            self.acknowledged.check(&f, field, ok, problem)
        };
        let cx = SectionContext {
            origin: &self.origin,
            section: format!("integration.{}", model.name()),
            plausible: &plausible,
            ts: self.ts(),
        };
        self.configured[held.index()].settings_as(model, &cx)
    }

    /// `model` with its settings: a handle of another registry is a
    /// programming error.
    fn configured(&self, model: ModelKind) -> &Configured {
        match self.registry.named(model.name()) {
            Some(m) if m == model => &self.configured[m.index()],
            _ => panic!("model {model} is not of this scenario's registry ({:?})", self.registry),
        }
    }

    /// `Some` for an engine: its order, screen and step at each
    /// refinement with this scenario's settings.
    pub fn engine(&self, model: ModelKind) -> Option<EngineAt<'_>> {
        self.configured(model).engine()
    }

    /// Builds `model` for this scenario at its own settings.
    pub fn build(&self, model: ModelKind) -> Box<dyn VehiclePlant + Send> {
        self.build_refined(model, NonZeroU32::MIN)
    }

    /// Builds `model` for this scenario (its copy of the vehicle, which may
    /// be slipped), its step divided by `refinement`.
    pub fn build_refined(&self, model: ModelKind, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        self.configured(model).build(self.vehicle_for(model), refinement)
    }
    /// Divergence limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Controller period, s.
    pub fn ts(&self) -> f64 {
        self.controller.ts()
    }

    /// The payload aboard, if any.
    pub fn payload(&self) -> Option<Payload> {
        self.vehicle.payload()
    }

    /// The same scenario with `payload` aboard instead of its own (none
    /// for `None`); references and gains stay, and so does the
    /// controller's nominal mass unless it is the `"true"` mass, which
    /// follows the payload.
    /// Slipped copies get the same payload (a slip of the payload itself is
    /// replaced).
    pub fn with_payload(&self, payload: Option<&Payload>) -> Self {
        let carry = |v: &Vehicle| match payload {
            Some(p) => v.with_payload(p),
            None => v.without_payload(),
        };
        let slipped = self.slipped.iter().map(|(m, v)| (*m, carry(v))).collect();
        let vehicle = carry(&self.vehicle);
        // A mass in kg stays as validated; the others are a vehicle's mass.
        let controller = match self.nominal_mass {
            NominalMass::Kilograms(_) => self.controller,
            NominalMass::Nominal => self.controller.with_mass_of(&vehicle.nominal_mass_properties()),
            NominalMass::True => self.controller.with_mass_of(&vehicle.mass_properties()),
        };
        Self { vehicle, slipped, controller, ..self.clone() }
    }

    /// The same scenario flown by `vehicle` instead (its payload replaced by
    /// the scenario's, slips dropped), in `wind`: how a study compares a
    /// vehicle with and without an effect. The controller's nominal mass
    /// follows the vehicle as the file's setting says; the wind is checked
    /// as [`Scenario::with_wind`] checks it.
    pub fn with_vehicle_in(&self, vehicle: &Vehicle, wind: Wind) -> Result<Self, FieldError> {
        let vehicle = match self.payload() {
            Some(p) => vehicle.with_payload(&p),
            None => vehicle.without_payload(),
        };
        // The paper's controller for this vehicle (its arm length and
        // actuator), with the scenario's period, gains and gravity.
        let c = &self.controller;
        let controller = ControllerConfig::paper(&vehicle)
            .with_ts(c.ts())
            .and_then(|n| n.with_gains(*c.gains()))
            .and_then(|n| n.with_gravity(c.gravity()))
            .and_then(|n| match self.nominal_mass {
                NominalMass::Kilograms(_) => n.with_nominal_mass(c.nominal_mass()),
                other => n.with_nominal_mass(other.of(&vehicle)),
            })?;
        let out = Self { vehicle, slipped: Vec::new(), changes: Vec::new(), controller, ..self.clone() };
        out.with_wind(wind)
    }

    /// The same scenario with the controller compensating `nominal_mass`
    /// (the counterfactual of claim 4: a controller that knows the
    /// payload).
    pub fn with_nominal_mass(&self, nominal_mass: NominalMass) -> Result<Self, FieldError> {
        let f = Fields::file(&self.origin);
        let mass = f.positive("controller.nominal_mass", nominal_mass.of(&self.vehicle))?;
        let controller = self.controller.with_nominal_mass(mass).map_err(|e| e.in_file(&self.origin, ""))?;
        Ok(Self { controller, nominal_mass, ..self.clone() })
    }

    /// What the controller's nominal mass was set to.
    pub fn nominal_mass(&self) -> NominalMass {
        self.nominal_mass
    }

    /// The first tick at which anything excites the vehicle: 0 with a
    /// payload aboard from the start (its weight and moment act at once)
    /// or a steady wind, else the first change of a reference, the first
    /// payload event or the first gust; past the end when nothing does.
    pub fn first_excitation_tick(&self) -> u64 {
        if self.payload().is_some() || self.wind.steady_G() != Vector3::zeros() {
            return 0;
        }
        let s = &self.schedule;
        let reference = [&s.z, &s.phi, &s.theta, &s.psi]
            .into_iter()
            .flat_map(|signal| &signal.segments)
            .filter_map(|segment| match *segment {
                quadcog_controller::Segment::Step { start, amplitude }
                | quadcog_controller::Segment::Doublet { start, amplitude, .. } => {
                    (amplitude != 0.0).then_some(start)
                }
            });
        let events = self.events.iter().map(|e| e.tick);
        let gusts = self.wind.gusts().iter().map(|g| g.start);
        reference.chain(events).chain(gusts).min().unwrap_or(self.ticks + 1)
    }

    /// The dynamics beyond the paper that are on (docs/model.md section 8),
    /// by name: empty for the paper's plant.
    pub fn effects(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.vehicle.motor_time_constant().is_some() {
            out.push("motor lag");
        }
        if let Some(aero) = self.vehicle.aero() {
            if aero.has_rotor_drag() {
                out.push("rotor drag");
            }
            if aero.has_body_drag() {
                out.push("body drag");
            }
        }
        if !self.wind.is_still() {
            out.push("wind");
        }
        out
    }

    /// True for the paper's own plant and problem: the paper's vehicle (its
    /// parts and actuator), a payload fixed for the run and none of the
    /// dynamics beyond the paper (what the paper's claims are about).
    pub fn is_papers(&self) -> bool {
        let paper = Vehicle::paper();
        self.events.is_empty()
            && self.effects().is_empty()
            && self.vehicle.without_payload().parts() == paper.parts()
            && self.vehicle.actuator() == paper.actuator()
    }

    /// The payload changes in flight, in time order.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// The wind.
    pub fn wind(&self) -> &Wind {
        &self.wind
    }

    /// The same scenario in `wind` (checked as the file's: at most
    /// [`plausible::MAX_WIND`], and only on a vehicle with drag).
    pub fn with_wind(&self, wind: Wind) -> Result<Self, FieldError> {
        let f = Fields::file(&self.origin);
        if !wind.is_still() && self.vehicle.aero().is_none() {
            return Err(f.invalid("wind", "the vehicle has no [aero] drag, so the wind would act on nothing"));
        }
        let strongest = wind.strongest(self.ticks);
        if strongest > plausible::MAX_WIND {
            return Err(f.invalid(
                "wind",
                format!("{} m/s is more than {} m/s", short(strongest), plausible::MAX_WIND),
            ));
        }
        Ok(Self { wind, ..self.clone() })
    }

    /// The same scenario with only its first `n` events (a valid list cut
    /// short stays valid): what a study compares against to isolate the
    /// effect of event `n`.
    pub fn with_first_events(&self, n: usize) -> Self {
        Self { events: self.events[..n.min(self.events.len())].to_vec(), ..self.clone() }
    }

    /// Every payload aboard at some time: the one at the start, then each
    /// grasped one.
    pub fn payloads_aboard(&self) -> Vec<Payload> {
        let grasped = self.events.iter().filter_map(|e| match e.change {
            PayloadChange::Grasp(p) => Some(p),
            PayloadChange::Release => None,
        });
        self.payload().into_iter().chain(grasped).collect()
    }

    /// The mass the controller compensates after event `index` (with
    /// `"true"`, the vehicle's mass with the payload then aboard; else
    /// unchanged).
    pub fn controller_mass_after(&self, index: usize) -> f64 {
        if self.nominal_mass != NominalMass::True {
            return self.controller.nominal_mass();
        }
        let payload = match self.events[index].change {
            PayloadChange::Grasp(p) => p.mass(),
            PayloadChange::Release => 0.0,
        };
        self.vehicle.nominal_mass_properties().mass + payload
    }

    /// The same scenario flown with `gains` (each finite).
    pub fn with_gains(&self, gains: Gains) -> Result<Self, FieldError> {
        Ok(Self { controller: self.controller.with_gains(gains)?, ..self.clone() })
    }

    /// The same scenario run for `duration` seconds instead (a positive
    /// whole number of controller periods).
    pub fn with_duration(&self, duration: f64) -> Result<Self, FieldError> {
        let f = Fields::file(&self.origin);
        Ok(Self { ticks: duration_ticks(&f, duration, self.ts())?, ..self.clone() })
    }
}
