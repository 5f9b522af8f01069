//! The equation model as the registry sees it: its name, its settings
//! section (`[integration.equations]`) and their bound, how it is built at
//! a refinement. It is the reference, so it has no engine step of its own
//! that the verdict refines.

use std::num::NonZeroU32;

use quadcog_input::FieldError;
use quadcog_registry::{Model, SectionContext};
use quadcog_vehicle::{Vehicle, VehiclePlant};
use serde::Deserialize;

use crate::{EquationModel, EquationOptions};

/// Most plausible RK4 steps of the equation model per controller period.
pub const MAX_RK4_STEPS: u32 = 1000;

/// The equation model: `[integration.equations] rk4_steps = N` (RK4 steps
/// per controller period, default 1). Its refinement multiplies the steps.
pub struct Equations;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EquationsSection {
    rk4_steps: Option<u32>,
}

impl Model for Equations {
    type Settings = EquationOptions;
    fn name(&self) -> &'static str {
        "equations"
    }
    fn default_settings(&self) -> EquationOptions {
        EquationOptions::default()
    }
    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<EquationOptions, FieldError> {
        let spec: EquationsSection = cx.deserialize(section)?;
        let mut options = EquationOptions::default();
        if let Some(n) = spec.rk4_steps {
            let n = NonZeroU32::new(n).ok_or_else(|| cx.invalid("rk4_steps", "must be at least 1"))?;
            cx.plausible("rk4_steps", n.get() <= MAX_RK4_STEPS, &|| {
                format!("{n} steps per period is more than {MAX_RK4_STEPS}")
            })?;
            options = options.with_rk4_steps(n);
        }
        Ok(options)
    }
    fn bounded_fields(&self) -> &'static [&'static str] {
        &["rk4_steps"]
    }
    fn steps_per_period(&self, o: &EquationOptions, _ts: f64) -> f64 {
        f64::from(o.rk4_steps().get())
    }
    fn build(
        &self,
        vehicle: &Vehicle,
        o: &EquationOptions,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send> {
        let o = o.with_rk4_steps(o.rk4_steps().saturating_mul(refinement));
        Box::new(EquationModel::new(vehicle, o))
    }
}
