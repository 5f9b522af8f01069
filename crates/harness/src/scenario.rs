//! Scenarios as data (`fixtures/scenarios/*.toml`): vehicle, payload,
//! references, duration, gains, integration settings and divergence limits.

use std::path::{Path, PathBuf};

use quadcog_controller::{ControllerConfig, Gains, PidGains, ReferenceSchedule, Segment, Signal};
use quadcog_plant::STANDARD_GRAVITY;
use quadcog_vehicle::{Payload, PayloadSpec, Vehicle, VehicleError, from_toml_str};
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
    /// Integration settings of each model.
    #[serde(default)]
    pub integration: IntegrationSpec,
    /// When a run counts as diverged.
    #[serde(default)]
    pub limits: LimitsSpec,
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

/// Engine settings of one rapier assembly.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineSpec {
    /// Longest engine step, s.
    pub engine_dt: f64,
    /// Substeps per engine step.
    pub substeps: u32,
}

/// Integration settings; anything left out takes the model's default.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct IntegrationSpec {
    /// RK4 steps of the equation model per controller interval.
    #[serde(default)]
    pub rk4_steps: Option<u32>,
    /// Compound rapier assembly.
    #[serde(default)]
    pub compound: Option<EngineSpec>,
    /// Welded rapier assembly.
    #[serde(default)]
    pub welded: Option<EngineSpec>,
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

/// Validated engine settings of one assembly, if the scenario sets them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineSettings {
    /// Longest engine step, s.
    pub engine_dt: f64,
    /// Substeps per engine step.
    pub substeps: std::num::NonZeroUsize,
}

/// Validated integration settings (`None`: the model's default).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Integration {
    /// RK4 steps of the equation model per controller interval.
    pub rk4_steps: Option<std::num::NonZeroU32>,
    /// Compound rapier assembly.
    pub compound: Option<EngineSettings>,
    /// Welded rapier assembly.
    pub welded: Option<EngineSettings>,
}

/// A scenario that is ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The file it was read from.
    pub origin: PathBuf,
    /// The vehicle, its payload (if any) among its parts.
    pub vehicle: Vehicle,
    /// Reference signals on the tick grid.
    pub schedule: ReferenceSchedule,
    /// Number of controller intervals; the trajectory has `ticks + 1` rows.
    pub ticks: u64,
    /// The controller.
    pub controller: ControllerConfig,
    /// Integration settings.
    pub integration: Integration,
    /// Divergence limits.
    pub limits: Limits,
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
    /// Bad TOML or a field that does not match the schema, or a bad value.
    #[error("{origin}: {field}: {problem}")]
    Invalid {
        /// The file.
        origin: PathBuf,
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        problem: String,
    },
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
            ScenarioError::Invalid { field, .. } => Some(field),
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

struct Check<'a> {
    origin: &'a Path,
}

impl Check<'_> {
    fn invalid(&self, field: &str, problem: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_owned(),
            field: field.to_owned(),
            problem: problem.into(),
        }
    }
    fn finite(&self, field: &str, x: f64) -> Result<f64, ScenarioError> {
        if x.is_finite() { Ok(x) } else { Err(self.invalid(field, format!("must be finite, got {x}"))) }
    }
    fn positive(&self, field: &str, x: f64) -> Result<f64, ScenarioError> {
        self.finite(field, x)?;
        if x > 0.0 { Ok(x) } else { Err(self.invalid(field, format!("must be positive, got {x}"))) }
    }
    /// A time as a whole number of ticks.
    fn ticks(&self, field: &str, t: f64, ts: f64) -> Result<u64, ScenarioError> {
        self.finite(field, t)?;
        if t < 0.0 {
            return Err(self.invalid(field, format!("must not be negative, got {t}")));
        }
        let k = (t / ts).round();
        if (k * ts - t).abs() > 1e-9 * ts.max(t) {
            return Err(
                self.invalid(field, format!("{t} s is not a whole number of controller periods ({ts} s)"))
            );
        }
        Ok(k as u64)
    }
    fn signal(&self, field: &str, segments: &[SegmentSpec], ts: f64) -> Result<Signal, ScenarioError> {
        let mut out = Vec::new();
        for (i, s) in segments.iter().enumerate() {
            let f = format!("{field}[{i}]");
            out.push(match *s {
                SegmentSpec::Step { start, amplitude } => Segment::Step {
                    start: self.ticks(&format!("{f}.start"), start, ts)?,
                    amplitude: self.finite(&format!("{f}.amplitude"), amplitude)?,
                },
                SegmentSpec::Doublet { start, width, amplitude } => {
                    self.positive(&format!("{f}.width"), width)?;
                    Segment::Doublet {
                        start: self.ticks(&format!("{f}.start"), start, ts)?,
                        width: self.ticks(&format!("{f}.width"), width, ts)?,
                        amplitude: self.finite(&format!("{f}.amplitude"), amplitude)?,
                    }
                }
            });
        }
        Ok(Signal { segments: out })
    }
    fn pid(&self, field: &str, p: &PidSpec) -> Result<PidGains, ScenarioError> {
        Ok(PidGains {
            kp: self.finite(&format!("{field}.kp"), p.kp)?,
            ki: self.finite(&format!("{field}.ki"), p.ki)?,
            kd: self.finite(&format!("{field}.kd"), p.kd)?,
        })
    }
    fn engine(&self, field: &str, e: &Option<EngineSpec>) -> Result<Option<EngineSettings>, ScenarioError> {
        let Some(e) = e else { return Ok(None) };
        let engine_dt = self.positive(&format!("{field}.engine_dt"), e.engine_dt)?;
        let substeps = std::num::NonZeroUsize::new(e.substeps as usize)
            .ok_or_else(|| self.invalid(&format!("{field}.substeps"), "must be at least 1"))?;
        Ok(Some(EngineSettings { engine_dt, substeps }))
    }
}

impl Scenario {
    /// Reads a shipped scenario by name, or a scenario file by path.
    pub fn resolve(name_or_path: &str) -> Result<Self, ScenarioError> {
        let path = Path::new(name_or_path);
        if path.is_file() {
            return Self::load(path);
        }
        let dir = fixtures_dir().join("scenarios");
        let shipped = dir.join(format!("{name_or_path}.toml"));
        if shipped.is_file() {
            return Self::load(&shipped);
        }
        Err(ScenarioError::Unknown { name: name_or_path.to_owned(), known: shipped_names().join(", "), dir })
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Io { origin: path.to_owned(), source })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates scenario text; `origin` is the file it came
    /// from (the vehicle path is relative to it).
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Self, ScenarioError> {
        let c = Check { origin };
        let spec: ScenarioSpec = from_toml_str(text).map_err(|e| c.invalid(&e.field, e.message))?;
        if spec.name.trim().is_empty() {
            return Err(c.invalid("name", "must not be empty"));
        }
        let ts = c.positive("ts", spec.ts.unwrap_or(DEFAULT_TS))?;
        let duration = c.positive("duration", spec.duration)?;
        let ticks = c.ticks("duration", duration, ts)?;
        let vehicle_path = origin.parent().unwrap_or(Path::new(".")).join(&spec.vehicle);
        let vehicle = Vehicle::load(&vehicle_path)?;
        let vehicle = match &spec.payload {
            Some(p) => vehicle.with_payload(&Payload::from_spec(p, origin, "payload")?),
            None => vehicle,
        };
        let r = &spec.reference;
        let schedule = ReferenceSchedule {
            z: c.signal("reference.z", &r.z, ts)?,
            phi: c.signal("reference.phi", &r.phi, ts)?,
            theta: c.signal("reference.theta", &r.theta, ts)?,
            psi: c.signal("reference.psi", &r.psi, ts)?,
        };
        let gains = match &spec.gains {
            Some(g) => Gains {
                altitude: c.pid("gains.altitude", &g.altitude)?,
                roll: c.pid("gains.roll", &g.roll)?,
                pitch: c.pid("gains.pitch", &g.pitch)?,
                yaw: c.pid("gains.yaw", &g.yaw)?,
            },
            None => Gains::default(),
        };
        let controller =
            ControllerConfig { ts, gains, gravity: STANDARD_GRAVITY, ..ControllerConfig::paper(&vehicle) };
        quadcog_controller::Controller::new(controller).map_err(|e| c.invalid(&e.field, e.problem))?;
        let i = &spec.integration;
        let integration = Integration {
            rk4_steps: match i.rk4_steps {
                Some(n) => Some(
                    std::num::NonZeroU32::new(n)
                        .ok_or_else(|| c.invalid("integration.rk4_steps", "must be at least 1"))?,
                ),
                None => None,
            },
            compound: c.engine("integration.compound", &i.compound)?,
            welded: c.engine("integration.welded", &i.welded)?,
        };
        let d = Limits::default();
        let l = &spec.limits;
        let limits = Limits {
            max_tilt: c.positive("limits.max_tilt", l.max_tilt.unwrap_or(d.max_tilt))?,
            max_speed: c.positive("limits.max_speed", l.max_speed.unwrap_or(d.max_speed))?,
            max_rate: c.positive("limits.max_rate", l.max_rate.unwrap_or(d.max_rate))?,
        };
        Ok(Self {
            name: spec.name,
            description: spec.description,
            origin: origin.to_owned(),
            vehicle,
            schedule,
            ticks,
            controller,
            integration,
            limits,
        })
    }

    /// Controller period, s.
    pub fn ts(&self) -> f64 {
        self.controller.ts
    }

    /// The payload aboard, if any.
    pub fn payload(&self) -> Option<Payload> {
        self.vehicle.payload()
    }

    /// The same scenario with `payload` aboard instead of its own (none
    /// for `None`); references, gains and the controller's nominal mass
    /// stay.
    pub fn with_payload(&self, payload: Option<&Payload>) -> Self {
        let vehicle = match payload {
            Some(p) => self.vehicle.with_payload(p),
            None => self.vehicle.without_payload(),
        };
        Self { vehicle, ..self.clone() }
    }

    /// The same scenario run for `duration` seconds instead.
    pub fn with_duration(&self, duration: f64) -> Self {
        Self { ticks: (duration / self.ts()).round() as u64, ..self.clone() }
    }
}
