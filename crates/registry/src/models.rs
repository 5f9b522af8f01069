//! The three built-in models of [`Registry::builtin`]: the equation model
//! (the reference), the compound and the welded rapier assemblies. Each
//! holds, here, everything about itself: its name, its settings section
//! and their plausible bounds, its order and screen tolerances, how it is
//! built. With the handles' constants ([`ModelKind::EQUATIONS`], ...),
//! this file is the only place above the models' own crates that names a
//! built-in model.

use std::num::{NonZeroU32, NonZeroUsize};

use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_input::FieldError;
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_vehicle::{Vehicle, VehiclePlant};
use serde::Deserialize;

use crate::registry::{EngineDef, EngineStep, Model, ModelKind, Registry, SectionContext, Tolerance};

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
/// Most plausible RK4 steps of the equation model per controller period.
pub const MAX_RK4_STEPS: u32 = 1000;

/// The built-in models' handles, the same in every registry (each begins
/// with them, in this order).
impl ModelKind {
    /// The closed-form Newton-Euler model (RK4): the reference.
    pub const EQUATIONS: ModelKind = ModelKind::new(0, "equations");
    /// The reference of every registry, which every engine is judged
    /// against: its first model, the equation model.
    pub const REFERENCE: ModelKind = ModelKind::EQUATIONS;
    /// rapier, one compound body.
    pub const COMPOUND: ModelKind = ModelKind::new(1, "compound");
    /// rapier, one body per part, welded.
    pub const WELDED: ModelKind = ModelKind::new(2, "welded");
}

impl From<Assembly> for ModelKind {
    fn from(a: Assembly) -> Self {
        match a {
            Assembly::Compound => ModelKind::COMPOUND,
            Assembly::Welded => ModelKind::WELDED,
        }
    }
}

impl Registry {
    /// The built-in models: the equation model (the reference), the
    /// compound and the welded rapier assemblies.
    pub fn builtin() -> Self {
        let mut r = Self::empty();
        register_builtin(&mut r);
        r
    }
}

impl<'de> serde::Deserialize<'de> for ModelKind {
    /// By name, among the built-in models: the records that are read back
    /// (campaign and power shards) are of built-in models only.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Registry::builtin().parse(&name).map_err(serde::de::Error::custom)
    }
}

/// Registers the built-in models in `registry`, the reference first.
pub(crate) fn register_builtin(registry: &mut Registry) {
    let kinds = [
        registry.register(Equations),
        registry.register(Rapier(Assembly::Compound)),
        registry.register(Rapier(Assembly::Welded)),
    ];
    let expected = [ModelKind::EQUATIONS, ModelKind::COMPOUND, ModelKind::WELDED];
    for (kind, expected) in kinds.into_iter().zip(expected) {
        assert_eq!(kind, Ok(expected), "a built-in model registers at its constant's place");
    }
}

/// The equation model: `[integration.equations] rk4_steps = N` (RK4 steps
/// per controller period, default 1). Its refinement multiplies the steps.
struct Equations;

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

/// A rapier assembly: `[integration.<assembly>] engine_dt = s, substeps =
/// n` (both required when the section is given).
struct Rapier(Assembly);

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
            format!("{} s is shorter than {MIN_ENGINE_DT} s", e.engine_dt)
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
