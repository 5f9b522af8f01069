//! A scenario, one stage a file: `spec.rs` the file's schema, `parse.rs`
//! its parse into a [`ParsedScenario`] (no I/O), `plausible.rs` and
//! `acknowledged.rs` the bounds a file may acknowledge, `ready.rs` the
//! [`Scenario`] resolved with its vehicle and what it is asked, `variants.rs`
//! its changed copies (`with_*`), `shipped.rs` the shipped files. The types
//! that every stage fills are here.

use std::path::{Path, PathBuf};

use quadcog_controller::{
    Controller, ControllerConfig, FlightPath, Gains, Mixer, MixerKind, PathKind, PidGains, ReferenceSchedule,
    Segment, Signal, Waypoint,
};
use quadcog_input::{FieldError, Fields, from_toml_str, short};
use quadcog_plant::STANDARD_GRAVITY;
use quadcog_vehicle::{Number, Payload, PayloadChange, PayloadSpec, Vehicle, VehicleError};

use std::sync::Arc;

use crate::wind::{Wind, WindSpec};
use nalgebra::Vector3;
use quadcog_registry::{
    Configured, ConfiguredController, EngineAt, Model, ModelKind, Registry, SectionContext,
};
use serde::Deserialize;

mod acknowledged;
mod parse;
mod paths;
/// Bounds a real vehicle of this kind, and a sensible run of it, stay
/// inside. A scenario outside one is refused with a one-line error naming
/// the field, unless its `[implausible]` table names that field with a
/// reason (`"gains.roll.kd" = "a loop made unstable on purpose"`), as a
/// vehicle file's `non_physical_inertia` does for an inertia. Besides the
/// numeric bounds here, every payload event and every gust must come
/// before the run's last tick (else it acts on nothing flown); the file
/// acknowledges those as `"events"` and `"wind"`.
pub mod plausible;
mod ready;
mod shipped;
mod spec;
mod variants;

use acknowledged::{Acknowledged, payload_plausible};
use parse::duration_ticks;
pub use shipped::{fixtures_dir, shipped_names};
pub use spec::{
    ControllerSpec, EventSpec, GainsSpec, LimitsSpec, NominalMass, PathSpec, PidSpec, ReferenceSpec,
    ScenarioSpec, SegmentSpec, WaypointSpec,
};

/// The controller period of the paper, s.
pub const DEFAULT_TS: f64 = 1e-3;

/// A validated payload change: at tick `tick`, before the controller reads
/// the state (the row of that tick shows the state after it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// The tick.
    pub tick: u64,
    /// What changes.
    pub change: PayloadChange,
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
    law: ConfiguredController,
    mixer: Option<MixerKind>,
    registry: Arc<Registry>,
    configured: Vec<Configured>,
    limits: Limits,
    acknowledged: Acknowledged,
    events: Vec<Event>,
    wind: Wind,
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
    /// The controller kind with its settings.
    law: ConfiguredController,
    /// The mixer it flies with, from the vehicle as the controller knows it.
    mixer: Mixer,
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
    #[error(transparent)]
    Io(#[from] quadcog_input::ReadError),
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

/// Longest scenario name, in characters: it becomes part of the output
/// files' names (`MODEL-NAME.csv`, `power-NAME.md`), which file systems
/// cap at 255 bytes.
pub const MAX_NAME_LEN: usize = 100;
