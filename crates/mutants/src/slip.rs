//! Slips: one model made wrong on purpose by one number of its copy of the
//! vehicle, so that the verdict can be shown to catch it.

use quadcog_input::FieldError;
use quadcog_registry::{ModelKind, Registry};
use quadcog_scenario::Scenario;

/// One model made wrong on purpose: one number of its copy of the vehicle
/// (or payload) multiplied by `factor`
/// ([`quadcog_vehicle::Vehicle::with_slip`]). Written `MODEL:PATH=FACTOR`
/// on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Slip {
    /// The model whose copy is slipped.
    pub model: ModelKind,
    /// The number, in the vehicle file's names (`part.centre.mass`, ...).
    pub path: String,
    /// What it is multiplied by.
    pub factor: f64,
}

impl Slip {
    /// A slip written `MODEL:PATH=FACTOR`, its model one of `registry`'s.
    pub fn parse_in(text: &str, registry: &Registry) -> Result<Self, String> {
        let form = || format!("{text:?}: expected MODEL:PATH=FACTOR, e.g. compound:part.centre.mass=1.00001");
        let (model, rest) = text.split_once(':').ok_or_else(form)?;
        let (path, factor) = rest.split_once('=').ok_or_else(form)?;
        let factor: f64 =
            factor.trim().parse().map_err(|_| format!("{text:?}: {factor:?} is not a number"))?;
        Ok(Self { model: registry.parse(model.trim())?, path: path.trim().to_owned(), factor })
    }
}

impl std::fmt::Display for Slip {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Debug is the shortest text that reads back the same factor, with
        // an exponent past 1e16 (Display writes 1e300 as 301 digits).
        write!(f, "{}:{}={:?}", self.model, self.path, self.factor)
    }
}

impl Slip {
    /// `scenario` with the slip applied to its model's copy of the vehicle
    /// (on top of earlier changes of that model); the other models and the
    /// controller keep the vehicle as written.
    pub fn apply(&self, scenario: &Scenario) -> Result<Scenario, FieldError> {
        let vehicle = scenario.vehicle_for(self.model).with_slip(&self.path, self.factor)?;
        Ok(scenario.with_vehicle_of(self.model, vehicle, self.to_string()))
    }
}
