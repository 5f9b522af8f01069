//! [`MultibodyModel`]: either assembly behind one type, built from its
//! options. Each assembly is its own [`Plant`] ([`CompoundModel`],
//! [`WeldedModel`]); this type only dispatches.

use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{MassProperties, Vehicle, VehiclePlant};
use rapier3d_f64::prelude::PhysicsWorld;

use crate::compound::CompoundModel;
use crate::options::{Assembly, MultibodyOptions};
use crate::welded::WeldedModel;

/// The vehicle in a rapier world, in the assembly its options name.
pub enum MultibodyModel {
    /// One compound body.
    Compound(CompoundModel),
    /// Welded bodies.
    Welded(WeldedModel),
}

impl std::fmt::Debug for MultibodyModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MultibodyModel").field("options", self.options()).field("name", &self.name()).finish()
    }
}

impl MultibodyModel {
    /// Builds `vehicle` (its payload included), level at rest with O at the
    /// origin.
    pub fn new(vehicle: &Vehicle, options: MultibodyOptions) -> Self {
        match options.assembly() {
            Assembly::Compound => Self::Compound(CompoundModel::new(vehicle, options)),
            Assembly::Welded => Self::Welded(WeldedModel::new(vehicle, options)),
        }
    }

    fn plant(&self) -> &dyn VehiclePlant {
        match self {
            Self::Compound(m) => m,
            Self::Welded(m) => m,
        }
    }

    fn plant_mut(&mut self) -> &mut dyn VehiclePlant {
        match self {
            Self::Compound(m) => m,
            Self::Welded(m) => m,
        }
    }

    /// The engine settings.
    pub fn options(&self) -> &MultibodyOptions {
        match self {
            Self::Compound(m) => m.options(),
            Self::Welded(m) => m.options(),
        }
    }

    /// Mass, CoG and inertia about O of the assembly as rapier holds them
    /// (the compound body's, or summed over the welded link bodies), in
    /// {B}.
    pub fn engine_mass_properties(&self) -> MassProperties {
        match self {
            Self::Compound(m) => m.engine_mass_properties(),
            Self::Welded(m) => m.engine_mass_properties(),
        }
    }

    /// The underlying rapier world (read-only), for inspection in tests.
    pub fn world(&self) -> &PhysicsWorld {
        match self {
            Self::Compound(m) => m.world(),
            Self::Welded(m) => m.world(),
        }
    }
}

impl Plant for MultibodyModel {
    fn name(&self) -> &str {
        self.plant().name()
    }
    fn set_state(&mut self, state: &BodyState) {
        self.plant_mut().set_state(state)
    }
    fn state(&self) -> BodyState {
        self.plant().state()
    }
    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        self.plant().acting(command)
    }
    fn advance(&mut self, input: &Input, dt: f64) {
        self.plant_mut().advance(input, dt)
    }
}

impl VehiclePlant for MultibodyModel {
    fn vehicle(&self) -> &Vehicle {
        self.plant().vehicle()
    }
    fn carry(&mut self, vehicle: &Vehicle, state: &BodyState) {
        self.plant_mut().carry(vehicle, state)
    }
}
