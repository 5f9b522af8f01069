//! [`MultibodyModel`]: the vehicle in a rapier world, in either assembly.
//! What the assemblies share (the world, the rotors, the motors' lag, the
//! drag, an engine step's loads) is here, once; what differs (the bodies,
//! where each load acts, how the state of O is placed and read) is each
//! assembly's [`Layout`] (`layout.rs`; `compound.rs`, `welded.rs`).

use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{MassProperties, Vehicle, VehiclePlant};
use rapier3d_f64::prelude::PhysicsWorld;

use crate::compound::Compound;
use crate::layout::Layout;
use crate::loads::{
    Air, Lag, Rotors, apply_air, apply_loads, engine_step_loads, engine_steps, lagged, restart,
};
use crate::options::{Assembly, MultibodyOptions};
use crate::welded::Welded;
use crate::world::{mass_properties_of, new_world};

/// The vehicle in a rapier world, in the assembly its options name.
pub struct MultibodyModel {
    world: PhysicsWorld,
    options: MultibodyOptions,
    rotors: Rotors,
    /// The motors' lag, if they lag.
    lag: Option<Lag>,
    /// The vehicle's drag, if it has any.
    air: Option<Air>,
    /// The vehicle as built (its payload, if any, aboard).
    vehicle: Vehicle,
    /// Its bodies, in the options' assembly.
    tree: Tree,
}

/// The bodies of one assembly.
enum Tree {
    /// One compound body.
    Compound(Compound),
    /// Welded bodies.
    Welded(Welded),
}

impl Tree {
    fn layout(&self) -> &dyn Layout {
        match self {
            Tree::Compound(c) => c,
            Tree::Welded(w) => w,
        }
    }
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
        let mut world = new_world(&options);
        let air = Air::of(vehicle);
        let tree = match options.assembly() {
            Assembly::Compound => Tree::Compound(Compound::build(&mut world, vehicle, &options)),
            Assembly::Welded => Tree::Welded(Welded::build(&mut world, vehicle, &options, air.as_ref())),
        };
        let mut model = Self {
            world,
            options,
            rotors: Rotors::of(vehicle),
            lag: Lag::of(vehicle),
            air,
            vehicle: vehicle.clone(),
            tree,
        };
        model.set_state(&BodyState::at_rest_level());
        model
    }

    /// The engine settings.
    pub fn options(&self) -> &MultibodyOptions {
        &self.options
    }

    /// Mass, CoG and inertia about O of the assembly as rapier holds them
    /// (the compound body's, or summed over the welded link bodies), in
    /// {B}.
    pub fn engine_mass_properties(&self) -> MassProperties {
        mass_properties_of(&self.world, self.tree.layout().bodies(), &self.state())
    }

    /// The underlying rapier world (read-only), for inspection in tests.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }
}

impl Plant for MultibodyModel {
    fn name(&self) -> &str {
        self.options.assembly().name()
    }

    fn set_state(&mut self, state: &BodyState) {
        self.tree.layout().place(&mut self.world, state, &self.options);
        restart(&mut self.lag);
    }

    fn state(&self) -> BodyState {
        self.tree.layout().read(&self.world, &self.options)
    }

    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        lagged(&self.lag, command)
    }

    fn advance(&mut self, input: &Input, dt: f64) {
        let n = engine_steps(&mut self.world, &self.options, dt);
        let h = self.world.integration_parameters.dt;
        let tree = self.tree.layout();
        for _ in 0..n {
            let s = tree.read(&self.world, &self.options);
            let at = tree.acting(&self.world, &s);
            let on = |_: &PhysicsWorld, i: usize| at.rotor[i];
            let loads = engine_step_loads(&mut self.lag, &input.command, h);
            apply_loads(&mut self.world, tree.loaded(), on, &s, &self.rotors, &loads, &self.options);
            if let Some(air) = &self.air {
                let motion = tree.motion(&self.world, &s);
                let (thrust, wind_G) = (&loads.thrust, &input.wind_G);
                let air_and_rotors = (air, &self.rotors);
                apply_air(
                    &mut self.world,
                    on,
                    at.centre,
                    &s,
                    &motion,
                    air_and_rotors,
                    thrust,
                    wind_G,
                    &self.options,
                );
            }
            self.world.step();
        }
    }
}

/// The compound assembly takes a payload change in place: the payload's
/// colliders removed or added on its one body, its mass properties
/// recomputed at once, then (rapier would keep the velocity of the old
/// centre of mass) its velocities set from `state`. The welded assembly
/// is built again: its root must move to the new composite CoG, and a
/// multibody cannot move its root against its links in place. Either way
/// the motors carry on as they were.
impl VehiclePlant for MultibodyModel {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    fn carry(&mut self, next: &Vehicle, state: &BodyState) {
        match &mut self.tree {
            Tree::Compound(c) => {
                c.carry(&mut self.world, next, state, &self.options);
                self.air = Air::of(next);
                self.vehicle = next.clone();
            }
            Tree::Welded(_) => {
                let lag = self.lag;
                *self = MultibodyModel::new(next, self.options);
                self.tree.layout().place(&mut self.world, state, &self.options);
                self.lag = lag;
            }
        }
    }
}
