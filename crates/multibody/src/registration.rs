//! The two rapier assemblies as the registry sees them: their names, their
//! settings sections (`[integration.compound]`, `[integration.welded]`)
//! and their bounds, their order and the quick screen's tolerances, their
//! step at a refinement, how they are built.

use std::num::{NonZeroU32, NonZeroUsize};

use quadcog_input::FieldError;
use quadcog_registry::{EngineDef, EngineStep, Model, SectionContext, Tolerance};
use quadcog_vehicle::{Vehicle, VehiclePlant};
use serde::Deserialize;

use crate::{Assembly, MultibodyModel, MultibodyOptions};

/// Compound assembly, 20 s scenarios, default engine step: the screen's
/// targets. Measured over the shipped scenarios (docs/cross-validation.md):
/// up to 8.4e-6 rad, 4.8e-5 m in z, and 5.6e-5 of the excursion in x/y (the
/// hover, whose excursion is only 1.6 m; 6e-6 for the payload scenarios).
pub const COMPOUND_TOLERANCE: Tolerance = Tolerance { angles: 1e-4, z: 1e-4, xy_relative: 1e-4 };
/// Welded assembly, 20 s scenarios, default engine step (1e-4 s with one
/// substep, so a four times longer integrator step than the compound's and
/// about four times its error). Measured up to 3.4e-5 rad, 1.9e-4 m in z
/// and 2.5e-4 of the excursion in x/y (the hover; 1.1e-5 with a payload).
/// The tolerances keep a margin of 2 or more.
pub const WELDED_TOLERANCE: Tolerance = Tolerance { angles: 1e-4, z: 5e-4, xy_relative: 5e-4 };

/// Shortest plausible engine step, s: 10,000 steps per 1 ms period.
pub const MIN_ENGINE_DT: f64 = 1e-7;
/// Most plausible substeps per engine step.
pub const MAX_SUBSTEPS: u32 = 64;
/// A rapier assembly: `[integration.<assembly>] engine_dt = s, substeps =
/// n` (both required when the section is given).
pub struct Rapier(pub Assembly);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EngineSection {
    engine_dt: f64,
    substeps: u32,
}

impl Model for Rapier {
    type Settings = MultibodyOptions;
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn engine(&self) -> Option<EngineDef<MultibodyOptions>> {
        let screen = match self.0 {
            Assembly::Compound => COMPOUND_TOLERANCE,
            Assembly::Welded => WELDED_TOLERANCE,
        };
        // Semi-implicit Euler with forces frozen over a step.
        Some(EngineDef {
            order: 1.0,
            screen,
            step: |o, refinement| {
                let o = o.refined(refinement);
                EngineStep { dt: o.max_engine_dt(), substeps: o.substeps().get() }
            },
        })
    }
    fn default_settings(&self) -> MultibodyOptions {
        MultibodyOptions::new(self.0)
    }
    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<MultibodyOptions, FieldError> {
        let e: EngineSection = cx.deserialize(section)?;
        let substeps = NonZeroUsize::new(e.substeps as usize)
            .ok_or_else(|| cx.invalid("substeps", "must be at least 1"))?;
        let options = MultibodyOptions::new(self.0)
            .with_engine_dt(e.engine_dt)
            .map_err(|err| cx.relabel(err))?
            .with_substeps(substeps);
        cx.plausible("engine_dt", e.engine_dt >= MIN_ENGINE_DT, &|| {
            format!("{} s is shorter than {MIN_ENGINE_DT} s", quadcog_input::short(e.engine_dt))
        })?;
        cx.plausible("substeps", e.substeps <= MAX_SUBSTEPS, &|| {
            format!("{} is more than {MAX_SUBSTEPS}", e.substeps)
        })?;
        Ok(options)
    }
    fn bounded_fields(&self) -> &'static [&'static str] {
        &["engine_dt", "substeps"]
    }
    fn build(
        &self,
        vehicle: &Vehicle,
        o: &MultibodyOptions,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send> {
        Box::new(MultibodyModel::new(vehicle, o.refined(refinement)))
    }
}
