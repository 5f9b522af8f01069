//! Presentation of quadcog's results, for people: figures in pure Rust
//! (plotters with an embedded font, PNG and SVG), `report.md` of a
//! comparison, the stability sweep's heat maps, and the markdown tables of
//! the claims, the mutation guard and the linearisation.
//!
//! Nothing here computes a result: every number comes from
//! `quadcog-harness`, `quadcog-verdict`, `quadcog-control-studies` or
//! `quadcog-mutants`; `words` is the one place a finding becomes a sentence.
//!
//! ```no_run
//! use quadcog_scenario::Scenario;
//! use quadcog_flights::{Depth, run_study};
//!
//! let scenario = quadcog_models::resolve("paper-payload-0.2kg")?;
//! let study = run_study(&scenario, Depth::Quick, &|_, _| {});
//! quadcog_report::study::write_study(std::path::Path::new("out"), &study, &[])?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod campaign;
pub mod claims;
pub mod effects;
pub mod events;
pub mod golden;
pub mod plots;
pub mod study;
pub mod sweep;
pub mod tables;
pub mod words;
