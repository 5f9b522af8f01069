//! Studies of the paper's controller, run on the equation model through the
//! harness's one loop: the payload stability envelope ([`sweep`]), the
//! closed loop linearised about hover trim ([`linear`]), the paper's
//! claims as metrics of a trajectory ([`claims`]), and what the effects
//! beyond the paper do to them ([`effects`]).
//!
//! These ask what the controller does with a payload, not whether the
//! models agree (that is `quadcog-verdict`); presentation of their results
//! is `quadcog-report`'s.
//!
//! ```no_run
//! use quadcog_control_studies::sweep::run_cell;
//! use quadcog_registry::ModelKind;
//! use quadcog_scenario::Scenario;
//! use nalgebra::Vector3;
//!
//! let base = quadcog_models::resolve("paper-payload-0.2kg")?;
//! let cell = run_cell(&base, quadcog_models::EQUATIONS, 0.3, Vector3::new(0.05, 0.0, -0.15));
//! println!("{}", cell.class.name());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![allow(non_snake_case)]

pub mod claims;
pub mod effects;
pub mod events;
pub mod linear;
pub mod sweep;
