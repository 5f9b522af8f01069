//! Scenarios as data (`fixtures/scenarios/*.toml`): vehicle, payload,
//! references, duration, gains, integration settings and divergence limits.
//! One front door: the items below; `scenario/` holds a file a stage (its
//! `mod.rs` says which), `wind.rs` the wind.
#![allow(non_snake_case)]

mod scenario;
mod wind;

pub use scenario::{
    ControllerSpec, DEFAULT_TS, Event, EventSpec, GainsSpec, Limits, LimitsSpec, MAX_NAME_LEN, NominalMass,
    ParsedScenario, PathSpec, PidSpec, ReferenceSpec, Scenario, ScenarioError, ScenarioSpec, SegmentSpec,
    WaypointSpec, fixtures_dir, plausible, shipped_names,
};
pub use wind::{Gust, GustSpec, Wind, WindSpec};
