//! The models a scenario can be run through, built behind the one
//! [`Plant`] interface.

use std::str::FromStr;

use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::Plant;

use crate::scenario::Scenario;

/// Which model to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ModelKind {
    /// The closed-form Newton-Euler model (RK4).
    Equations,
    /// rapier, one compound body.
    Compound,
    /// rapier, one body per part, welded.
    Welded,
}

impl ModelKind {
    /// Every model, reference first.
    pub const ALL: [ModelKind; 3] = [ModelKind::Equations, ModelKind::Compound, ModelKind::Welded];
    /// The two rapier assemblies.
    pub const ENGINES: [ModelKind; 2] = [ModelKind::Compound, ModelKind::Welded];

    /// Lower-case name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Equations => "equations",
            ModelKind::Compound => "compound",
            ModelKind::Welded => "welded",
        }
    }

    /// The rapier assembly, for the engine models.
    pub fn assembly(self) -> Option<Assembly> {
        match self {
            ModelKind::Equations => None,
            ModelKind::Compound => Some(Assembly::Compound),
            ModelKind::Welded => Some(Assembly::Welded),
        }
    }

    /// The engine options the scenario asks for (or the defaults), with the
    /// engine step divided by `refinement` (1 for the scenario's own step).
    pub fn engine_options(self, scenario: &Scenario, refinement: u32) -> Option<MultibodyOptions> {
        let assembly = self.assembly()?;
        let mut options = MultibodyOptions::new(assembly);
        let custom = match assembly {
            Assembly::Compound => scenario.integration.compound,
            Assembly::Welded => scenario.integration.welded,
        };
        if let Some(c) = custom {
            options.max_engine_dt = c.engine_dt;
            options.substeps = c.substeps;
        }
        options.max_engine_dt /= f64::from(refinement);
        options.gravity = scenario.controller.gravity;
        Some(options)
    }

    /// Builds the model for `scenario`, its engine step divided by
    /// `refinement`.
    pub fn build(self, scenario: &Scenario, refinement: u32) -> Box<dyn Plant + Send> {
        match self.engine_options(scenario, refinement) {
            None => {
                let mut options =
                    EquationOptions { gravity: scenario.controller.gravity, ..Default::default() };
                if let Some(n) = scenario.integration.rk4_steps {
                    options.rk4_steps = n;
                }
                Box::new(EquationModel::new(&scenario.vehicle, options))
            }
            Some(options) => Box::new(
                MultibodyModel::new(&scenario.vehicle, options)
                    .expect("engine options validated with the scenario"),
            ),
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ModelKind::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown model {s:?}: expected equations, compound or welded"))
    }
}
