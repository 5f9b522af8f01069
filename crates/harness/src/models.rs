//! The three built-in registrations of the [registry](crate::registry):
//! the equation model (the reference), the compound and the welded rapier
//! assemblies. With the handles' constants (`ModelKind::Equations`, ...),
//! this file is the only place in the harness that names a built-in model.

use std::num::{NonZeroU32, NonZeroUsize};

use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_input::FieldError;
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_vehicle::{Vehicle, VehiclePlant};
use serde::Deserialize;

use crate::compare::{COMPOUND_TOLERANCE, WELDED_TOLERANCE};
use crate::registry::{Engine, EngineStep, ModelDef, ModelKind, SectionContext, Settings};
use crate::scenario::{Scenario, plausible};

impl From<Assembly> for ModelKind {
    fn from(a: Assembly) -> Self {
        match a {
            Assembly::Compound => ModelKind::Compound,
            Assembly::Welded => ModelKind::Welded,
        }
    }
}

/// The built-in registrations, in order: the reference first.
pub(crate) fn builtin() -> Vec<&'static dyn ModelDef> {
    vec![&Equations, &Rapier(Assembly::Compound), &Rapier(Assembly::Welded)]
}

/// The equation model: `[integration.equations] rk4_steps = N` (RK4 steps
/// per controller period, default 1). Its refinement multiplies the steps.
struct Equations;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EquationsSection {
    rk4_steps: Option<u32>,
}

impl ModelDef for Equations {
    fn name(&self) -> &'static str {
        "equations"
    }
    fn default_settings(&self) -> Settings {
        Settings::new(EquationOptions::default())
    }
    fn parse_settings(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<Settings, FieldError> {
        let spec: EquationsSection = cx.deserialize(section)?;
        let mut options = EquationOptions::default();
        if let Some(n) = spec.rk4_steps {
            let n = NonZeroU32::new(n).ok_or_else(|| cx.invalid("rk4_steps", "must be at least 1"))?;
            cx.plausible("rk4_steps", n.get() <= plausible::MAX_RK4_STEPS, &|| {
                format!("{n} steps per period is more than {}", plausible::MAX_RK4_STEPS)
            })?;
            options = options.with_rk4_steps(n);
        }
        Ok(Settings::new(options))
    }
    fn bounded_fields(&self) -> &'static [&'static str] {
        &["rk4_steps"]
    }
    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &Settings,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send> {
        let o = equation_options(settings);
        let o = o.with_rk4_steps(o.rk4_steps().saturating_mul(refinement));
        Box::new(EquationModel::new(vehicle, o))
    }
}

fn equation_options(settings: &Settings) -> EquationOptions {
    *settings.get::<EquationOptions>().expect("the equation model's settings are EquationOptions")
}

/// A rapier assembly: `[integration.<assembly>] engine_dt = s, substeps =
/// n` (both required when the section is given).
struct Rapier(Assembly);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EngineSection {
    engine_dt: f64,
    substeps: u32,
}

impl ModelDef for Rapier {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn engine(&self) -> Option<Engine> {
        let screen = match self.0 {
            Assembly::Compound => COMPOUND_TOLERANCE,
            Assembly::Welded => WELDED_TOLERANCE,
        };
        // Semi-implicit Euler with forces frozen over a step.
        Some(Engine { order: 1.0, screen })
    }
    fn default_settings(&self) -> Settings {
        Settings::new(MultibodyOptions::new(self.0))
    }
    fn parse_settings(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<Settings, FieldError> {
        let e: EngineSection = cx.deserialize(section)?;
        let substeps = NonZeroUsize::new(e.substeps as usize)
            .ok_or_else(|| cx.invalid("substeps", "must be at least 1"))?;
        let options = MultibodyOptions::new(self.0)
            .with_engine_dt(e.engine_dt)
            .map_err(|err| cx.relabel(err))?
            .with_substeps(substeps);
        cx.plausible("engine_dt", e.engine_dt >= plausible::MIN_ENGINE_DT, &|| {
            format!("{} s is shorter than {} s", e.engine_dt, plausible::MIN_ENGINE_DT)
        })?;
        cx.plausible("substeps", e.substeps <= plausible::MAX_SUBSTEPS, &|| {
            format!("{} is more than {}", e.substeps, plausible::MAX_SUBSTEPS)
        })?;
        Ok(Settings::new(options))
    }
    fn bounded_fields(&self) -> &'static [&'static str] {
        &["engine_dt", "substeps"]
    }
    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &Settings,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send> {
        Box::new(MultibodyModel::new(vehicle, engine_options(settings).refined(refinement)))
    }
    fn step(&self, settings: &Settings, refinement: NonZeroU32) -> Option<EngineStep> {
        let o = engine_options(settings).refined(refinement);
        Some(EngineStep { dt: o.max_engine_dt(), substeps: o.substeps().get() })
    }
}

fn engine_options(settings: &Settings) -> MultibodyOptions {
    *settings.get::<MultibodyOptions>().expect("a rapier assembly's settings are MultibodyOptions")
}

/// The built-in models' settings, typed.
impl Scenario {
    /// The equation model's settings.
    pub fn equation_options(&self) -> EquationOptions {
        equation_options(&self.settings(ModelKind::Equations))
    }
    /// The settings of a rapier assembly: the file's, else the defaults.
    pub fn engine_options(&self, assembly: Assembly) -> MultibodyOptions {
        engine_options(&self.settings(assembly.into()))
    }
}
