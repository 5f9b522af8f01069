//! The plants a scenario is flown through, built where they are flown:
//! the scenario is data (its models with their settings), the loop's
//! crate makes plants of it.

use std::num::NonZeroU32;

use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;
use quadcog_vehicle::VehiclePlant;

/// Builds the plant of one of a scenario's models.
pub trait BuildPlant {
    /// `model` for this scenario at its own settings.
    fn build(&self, model: ModelKind) -> Box<dyn VehiclePlant + Send>;

    /// `model` for this scenario (its copy of the vehicle, which may be
    /// slipped), its step divided by `refinement`.
    fn build_refined(&self, model: ModelKind, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send>;
}

impl BuildPlant for Scenario {
    fn build(&self, model: ModelKind) -> Box<dyn VehiclePlant + Send> {
        self.build_refined(model, NonZeroU32::MIN)
    }

    fn build_refined(&self, model: ModelKind, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        self.configured(model).build(self.vehicle_for(model), refinement)
    }
}
