//! The models a scenario can be run through, built behind the one
//! plant interface ([`VehiclePlant`]).

use std::num::NonZeroU32;
use std::str::FromStr;

use quadcog_equations::EquationModel;
use quadcog_multibody::{Assembly, MultibodyModel};
use quadcog_vehicle::VehiclePlant;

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
    /// Every model, reference first: the one list of model names.
    pub const ALL: [ModelKind; 3] = [ModelKind::Equations, ModelKind::Compound, ModelKind::Welded];
    /// The two rapier assemblies: the models with engine settings.
    pub const ENGINES: [Assembly; 2] = [Assembly::Compound, Assembly::Welded];

    /// Lower-case name used on the command line and in file names (an
    /// engine model's is its assembly's).
    pub fn name(self) -> &'static str {
        match self.assembly() {
            None => "equations",
            Some(a) => a.name(),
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

    /// Builds the model for `scenario` at its own settings.
    pub fn build(self, scenario: &Scenario) -> Box<dyn VehiclePlant + Send> {
        self.build_refined(scenario, NonZeroU32::MIN)
    }

    /// Builds the model for `scenario`, an engine model's step divided by
    /// `refinement` (the equation model is the reference and keeps its own).
    pub fn build_refined(self, scenario: &Scenario, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        match self.assembly() {
            None => Box::new(EquationModel::new(scenario.vehicle_for(self), scenario.equation_options())),
            Some(a) => Box::new(MultibodyModel::new(
                scenario.vehicle_for(self),
                scenario.engine_options(a).refined(refinement),
            )),
        }
    }
}

impl From<Assembly> for ModelKind {
    fn from(a: Assembly) -> Self {
        match a {
            Assembly::Compound => ModelKind::Compound,
            Assembly::Welded => ModelKind::Welded,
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
        ModelKind::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<&str> = ModelKind::ALL.iter().map(|m| m.name()).collect();
            format!("unknown model {s:?}: expected one of {}", names.join(", "))
        })
    }
}
