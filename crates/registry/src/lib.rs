//! The model registry: every model a scenario can be run through, as a
//! value built at start-up and carried by each scenario (`quadcog_scenario::Scenario`) resolved
//! in it.
//!
//! A model is a [`Model`]: its name, whether it is an engine (with its
//! order of accuracy, its screen tolerances and its step at a refinement
//! level: one [`EngineDef`]), its typed settings (its defaults, and its
//! section of a scenario file, `[integration.<name>]`, parsed and
//! validated), the fields of that section that plausible bounds apply to,
//! and how it is built from a vehicle. A [`Registry`] holds models in
//! order; the first is the **reference**, which every engine is judged
//! against ([`Registry::new`] takes it).
//!
//! It holds the controller kinds too ([`ControllerKind`]): the paper's
//! PID ([`PaperPid`]) in every registry, others added with
//! [`Registry::register_controller`]; a scenario names one in
//! `[controller] kind`.
//!
//! This crate names no model. Each model's own crate implements [`Model`]
//! (`quadcog_equations::Equations`, `quadcog_multibody::Rapier`), and
//! `quadcog_models::builtin()` is the one list of the built-in ones; a
//! program adds its own with [`Registry::register`] and resolves scenarios
//! in the result (`quadcog_scenario::Scenario::resolve_in`; see
//! `docs/adding-a-model.md` and the workspace's
//! `examples/adding_a_model.rs`). There is no global: two registries in one
//! process do not see each other's models.
#![allow(non_snake_case)]

mod controllers;
mod kind;
mod registry;
mod section;

pub use controllers::{ConfiguredController, ControllerKind, GeometricKind, GeometricSettings, PaperPid};
pub use kind::{MAX_NAME_LEN, ModelKind};
pub use registry::{
    Configured, Engine, EngineAt, EngineDef, EngineStep, Flight, Model, Place, Registry, RegistryError,
    Tolerance,
};
pub use section::{PlausibleCheck, SectionContext};
