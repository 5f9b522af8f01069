//! The cross-check core of quadcog.
//!
//! A [`Scenario`] (vehicle, payload, references, gains, integration
//! settings) runs through any [`quadcog_plant::Plant`] in the one
//! zero-order-hold loop of [`simulate`]; the resulting [`Trajectory`]s are
//! compared channel by channel, studied for convergence as the engine step
//! shrinks, and checked against goldens. Presentation (figures, report.md)
//! lives in `quadcog-report`; this crate knows nothing of plotting.
//!
//! ```no_run
//! use quadcog_harness::{ModelKind, Run, Scenario};
//! use quadcog_plant::BodyState;
//!
//! let scenario = Scenario::resolve("paper-payload-0.2kg")?;
//! let mut plant = scenario.build(ModelKind::EQUATIONS);
//! let run = Run::record(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |_| {});
//! let trajectory = run.completed()?;
//! assert_eq!(trajectory.samples.len(), 20_001);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![allow(non_snake_case)]

pub mod compare;
pub mod convergence;
pub mod golden;
pub mod models;
pub mod output;
pub mod pilot;
pub mod registry;
mod run;
pub mod scenario;
pub mod study;
mod trajectory;
pub mod verdict;
mod wind;

/// Re-exported for callers that build payloads.
pub use nalgebra::Vector3;
/// Re-exported for callers that build payloads.
pub use quadcog_vehicle::Payload;
pub use quadcog_vehicle::{PayloadChange, VehiclePlant};
pub use registry::{ModelKind, Registry};
pub use run::{
    FOLLOWER_LIMIT_FACTOR, Observer, Recorder, Run, RunError, Step, Tick, control, input_of, simulate,
    simulate_following, tick,
};
pub use scenario::{Gust, NominalMass, Scenario, ScenarioError, Slip, Wind};
pub use trajectory::{CSV_HEADER, Channel, Command, CsvError, CsvRows, Sample, Trajectory};
