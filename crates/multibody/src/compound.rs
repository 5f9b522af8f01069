//! The compound assembly: one rapier body whose origin is O, carrying every
//! part's mass properties: parry computes each collider's from its shape,
//! they are summed in f64 here and handed to the body as principal values
//! and axes ([`Workaround::OwnInertiaSum`]: rapier's own sum fails on small
//! inertias), so the body carries no collider. A payload
//! change removes or adds the payload's colliders in place.

use nalgebra::Vector3;
use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{MassProperties, PartRole, Vehicle, VehiclePlant};
use rapier3d_f64::prelude::*;

use crate::convert::{rot_to_glam, rot_to_na, vec_to_glam, vec_to_na};
use crate::loads::{
    Air, Lag, Motion, Rotors, apply_air, apply_loads, engine_step_loads, engine_steps, lagged, restart,
};
use crate::options::{EngineFault, MultibodyOptions, Workaround};
use crate::parts::{Share, part_colliders};
use crate::world::{engine_velocities, link_body, mass_properties_of, new_world, no_contacts, state_of_o};

/// The vehicle as one rapier body.
pub struct CompoundModel {
    world: PhysicsWorld,
    body: RigidBodyHandle,
    /// The payload's colliders, if one is aboard.
    payload: Vec<ColliderHandle>,
    /// Each collider's share of the mass properties, in {B}, and whether
    /// it is the payload's, when they are summed outside rapier
    /// ([`Workaround::OwnInertiaSum`]; the colliders are then not
    /// inserted: rapier adds even a massless collider through its
    /// eigen-solver once it sits away from the body's origin).
    shares: Vec<(bool, Share)>,
    options: MultibodyOptions,
    /// The composite CoG C from O, in {B} (from the vehicle description):
    /// the point whose velocity rapier holds.
    p_OC_B: Vector3<f64>,
    rotors: Rotors,
    /// The motors' lag, if they lag.
    lag: Option<Lag>,
    /// The vehicle's drag, if it has any.
    air: Option<Air>,
    /// The vehicle as built (its payload, if any, aboard).
    vehicle: Vehicle,
}

impl CompoundModel {
    /// Builds `vehicle` (its payload included), level at rest with O at the
    /// origin.
    pub fn new(vehicle: &Vehicle, options: MultibodyOptions) -> Self {
        let mut world = new_world(&options);
        let body = world.insert_body(link_body(&Vector3::zeros(), &options));
        let last = vehicle.parts().len() - 1;
        let mut payload = Vec::new();
        let mut shares = Vec::new();
        for (i, part) in vehicle.parts().iter().enumerate() {
            for collider in part_colliders(part, &Vector3::zeros(), &options) {
                let collider = if options.fault == Some(EngineFault::LastColliderMassDropped) && i == last {
                    collider.mass(0.0)
                } else {
                    collider
                };
                let is_payload = part.role == PartRole::Payload;
                if options.uses(Workaround::OwnInertiaSum) {
                    shares.push((is_payload, Share::of(&collider)));
                } else {
                    let handle = world.insert_collider(no_contacts(collider, &options), Some(body));
                    if is_payload {
                        payload.push(handle);
                    }
                }
            }
        }
        if options.uses(Workaround::OwnInertiaSum) {
            let rb = &mut world.bodies[body];
            rb.set_additional_mass_properties(Share::total(shares.iter().map(|(_, s)| s)), true);
            rb.recompute_mass_properties_from_colliders(&world.colliders);
        }
        let mut model = Self {
            world,
            body,
            payload,
            shares,
            options,
            p_OC_B: vehicle.mass_properties().p_OC_B,
            rotors: Rotors::of(vehicle),
            lag: Lag::of(vehicle),
            air: Air::of(vehicle),
            vehicle: vehicle.clone(),
        };
        model.set_state(&BodyState::at_rest_level());
        model
    }

    /// The engine settings.
    pub fn options(&self) -> &MultibodyOptions {
        &self.options
    }

    /// Mass, CoG and inertia about O as rapier holds them for the
    /// colliders, in {B}.
    pub fn engine_mass_properties(&self) -> MassProperties {
        mass_properties_of(&self.world, std::slice::from_ref(&self.body), &self.state())
    }

    /// The underlying rapier world (read-only), for inspection in tests.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The pose and velocities of the body for the state of O.
    fn place(&mut self, state: &BodyState) {
        let (v_GC_G, w_GB_G) = engine_velocities(state, &self.p_OC_B, &self.options);
        let rb = &mut self.world.bodies[self.body];
        rb.set_position(Pose::from_parts(vec_to_glam(&state.p_GO_G), rot_to_glam(&state.q_GB)), true);
        rb.set_linvel(vec_to_glam(&v_GC_G), true);
        rb.set_angvel(vec_to_glam(&w_GB_G), true);
    }
}

impl Plant for CompoundModel {
    fn name(&self) -> &str {
        "compound"
    }

    fn set_state(&mut self, state: &BodyState) {
        self.place(state);
        restart(&mut self.lag);
    }

    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        lagged(&self.lag, command)
    }

    fn state(&self) -> BodyState {
        let rb = &self.world.bodies[self.body];
        let q_GB = rot_to_na(rb.position().rotation);
        // linvel() is the velocity of the centre of mass, not of O.
        let (p_GO_G, v_GC_G, w_GB_G) =
            (vec_to_na(rb.position().translation), vec_to_na(rb.linvel()), vec_to_na(rb.angvel()));
        state_of_o(p_GO_G, q_GB, v_GC_G, w_GB_G, &self.p_OC_B, &self.options)
    }

    fn advance(&mut self, input: &Input, dt: f64) {
        let n = engine_steps(&mut self.world, &self.options, dt);
        let h = self.world.integration_parameters.dt;
        for _ in 0..n {
            let s = self.state();
            let p_GC_G = s.p_GO_G + s.q_GB * self.p_OC_B;
            let body = self.body;
            let on = |_: &PhysicsWorld, _: usize| (body, p_GC_G);
            let loads = engine_step_loads(&mut self.lag, &input.command, h);
            apply_loads(&mut self.world, &[body], on, &s, &self.rotors, &loads, &self.options);
            if let Some(air) = &self.air {
                // The body's point velocities from rapier's velocity of the
                // centre of mass, at the centre of mass of the current pose.
                let rb = &self.world.bodies[body];
                let motion =
                    Motion { p_GX_G: p_GC_G, v_GX_G: vec_to_na(rb.linvel()), w_GB_G: vec_to_na(rb.angvel()) };
                let (thrust, wind_G) = (&loads.thrust, &input.wind_G);
                let centre = (body, p_GC_G);
                apply_air(
                    &mut self.world,
                    on,
                    centre,
                    &s,
                    &motion,
                    (air, &self.rotors),
                    thrust,
                    wind_G,
                    &self.options,
                );
            }
            self.world.step();
        }
    }
}

/// In place: the payload's colliders are removed or added on the one body
/// and its mass properties recomputed at once; then the velocities are set
/// from `state` (rapier would keep the velocity of the old centre of mass).
impl VehiclePlant for CompoundModel {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    fn carry(&mut self, next: &Vehicle, state: &BodyState) {
        for h in self.payload.drain(..) {
            self.world.remove_collider(h);
        }
        self.shares.retain(|(is_payload, _)| !is_payload);
        if let Some(part) = next.parts().iter().find(|p| p.role == PartRole::Payload) {
            for c in part_colliders(part, &Vector3::zeros(), &self.options) {
                if self.options.uses(Workaround::OwnInertiaSum) {
                    self.shares.push((true, Share::of(&c)));
                } else {
                    let handle = self.world.insert_collider(no_contacts(c, &self.options), Some(self.body));
                    self.payload.push(handle);
                }
            }
        }
        if self.options.uses(Workaround::OwnInertiaSum) {
            // Rapier takes them at its next step (RecomputeMassAtChange: at
            // once).
            let total = Share::total(self.shares.iter().map(|(_, s)| s));
            self.world.bodies[self.body].set_additional_mass_properties(total, true);
        }
        if self.options.uses(Workaround::RecomputeMassAtChange) {
            let rb = &mut self.world.bodies[self.body];
            rb.recompute_mass_properties_from_colliders(&self.world.colliders);
        }
        self.p_OC_B = next.mass_properties().p_OC_B;
        self.air = Air::of(next);
        self.vehicle = next.clone();
        // The motors carry on as they were.
        if self.options.uses(Workaround::VelocitiesAtChange) {
            self.place(state);
        }
    }
}
