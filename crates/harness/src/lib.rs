//! The one closed loop of quadcog, and what it records.
//!
//! A scenario (`quadcog_scenario::Scenario`) runs through any
//! [`quadcog_plant::Plant`] in the one zero-order-hold loop of
//! [`simulate`]: payload events, then read O, control, check the limits,
//! observe, advance. A [`Run`] records the [`Trajectory`]; the pilot's
//! clamp decisions ([`pilot::Decisions`]) let every other run of a
//! comparison apply the same inputs; goldens ([`golden`]) and atomic
//! output files (`quadcog-output`: [`write_trajectory`]) keep what was recorded. Comparing and judging
//! trajectories is `quadcog-verdict`'s; presentation is `quadcog-report`'s.
//!
//! ```no_run
//! use quadcog_harness::{BuildPlant, Run};
//! use quadcog_plant::BodyState;
//! use quadcog_registry::ModelKind;
//! use quadcog_scenario::Scenario;
//!
//! let scenario = quadcog_models::resolve("paper-payload-0.2kg")?;
//! let mut plant = scenario.build(quadcog_models::EQUATIONS);
//! let run = Run::record(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |_| {});
//! let trajectory = run.completed()?;
//! assert_eq!(trajectory.samples.len(), 20_001);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![allow(non_snake_case)]

mod build;
pub mod golden;
pub mod pilot;
mod run;
mod trajectory;

pub use build::BuildPlant;
pub use run::{
    FOLLOWER_LIMIT_FACTOR, Observer, Recorder, Run, RunError, Step, Tick, control, input_of, simulate,
    simulate_following, tick,
};
pub use trajectory::{
    CSV_HEADER, Channel, Command, CsvError, CsvRows, Sample, Trajectory, csv_name, rotation_between,
    write_trajectory,
};
