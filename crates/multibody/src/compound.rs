//! The compound assembly: one rapier body whose origin is O, carrying every
//! part's mass properties: parry computes each collider's from its shape,
//! they are summed in f64 here and handed to the body as principal values
//! and axes ([`Workaround::OwnInertiaSum`]: rapier's own sum fails on small
//! inertias), so the body carries no collider. A payload
//! change removes or adds the payload's colliders in place.

use nalgebra::Vector3;
use quadcog_plant::{BodyState, MOTOR_COUNT};
use quadcog_vehicle::{PartRole, Vehicle};
use rapier3d_f64::prelude::*;

use crate::convert::{rot_to_glam, rot_to_na, vec_to_glam, vec_to_na};
use crate::layout::{Acting, Layout};
use crate::loads::Motion;
use crate::options::{EngineFault, MultibodyOptions, Workaround};
use crate::parts::{Share, part_colliders};
use crate::world::{engine_velocities, link_body, no_contacts, state_of_o};

/// The vehicle as one rapier body.
pub(crate) struct Compound {
    body: RigidBodyHandle,
    /// The payload's colliders, if one is aboard.
    payload: Vec<ColliderHandle>,
    /// Each collider's share of the mass properties, in {B}, and whether
    /// it is the payload's, when they are summed outside rapier
    /// ([`Workaround::OwnInertiaSum`]; the colliders are then not
    /// inserted: rapier adds even a massless collider through its
    /// eigen-solver once it sits away from the body's origin).
    shares: Vec<(bool, Share)>,
    /// The composite CoG C from O, in {B} (from the vehicle description):
    /// the point whose velocity rapier holds.
    p_OC_B: Vector3<f64>,
}

impl Compound {
    /// Builds `vehicle` (its payload included) into `world` as one body
    /// with O at the origin.
    pub(crate) fn build(world: &mut PhysicsWorld, vehicle: &Vehicle, options: &MultibodyOptions) -> Self {
        let body = world.insert_body(link_body(&Vector3::zeros(), options));
        let last = vehicle.parts().len() - 1;
        let mut payload = Vec::new();
        let mut shares = Vec::new();
        for (i, part) in vehicle.parts().iter().enumerate() {
            for collider in part_colliders(part, &Vector3::zeros(), options) {
                let collider = if options.fault == Some(EngineFault::LastColliderMassDropped) && i == last {
                    collider.mass(0.0)
                } else {
                    collider
                };
                let is_payload = part.role == PartRole::Payload;
                if options.uses(Workaround::OwnInertiaSum) {
                    shares.push((is_payload, Share::of(&collider)));
                } else {
                    let handle = world.insert_collider(no_contacts(collider, options), Some(body));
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
        Self { body, payload, shares, p_OC_B: vehicle.mass_properties().p_OC_B }
    }

    /// In place: the payload's colliders are removed or added on the one
    /// body and its mass properties recomputed at once; then the
    /// velocities are set from `state` (rapier would keep the velocity of
    /// the old centre of mass).
    pub(crate) fn carry(
        &mut self,
        world: &mut PhysicsWorld,
        next: &Vehicle,
        state: &BodyState,
        options: &MultibodyOptions,
    ) {
        for h in self.payload.drain(..) {
            world.remove_collider(h);
        }
        self.shares.retain(|(is_payload, _)| !is_payload);
        if let Some(part) = next.parts().iter().find(|p| p.role == PartRole::Payload) {
            for c in part_colliders(part, &Vector3::zeros(), options) {
                if options.uses(Workaround::OwnInertiaSum) {
                    self.shares.push((true, Share::of(&c)));
                } else {
                    let handle = world.insert_collider(no_contacts(c, options), Some(self.body));
                    self.payload.push(handle);
                }
            }
        }
        if options.uses(Workaround::OwnInertiaSum) {
            // Rapier takes them at its next step (RecomputeMassAtChange: at
            // once).
            let total = Share::total(self.shares.iter().map(|(_, s)| s));
            world.bodies[self.body].set_additional_mass_properties(total, true);
        }
        if options.uses(Workaround::RecomputeMassAtChange) {
            let rb = &mut world.bodies[self.body];
            rb.recompute_mass_properties_from_colliders(&world.colliders);
        }
        self.p_OC_B = next.mass_properties().p_OC_B;
        if options.uses(Workaround::VelocitiesAtChange) {
            self.place(world, state, options);
        }
    }

    /// The centre of mass C in {G} at the state `s`.
    fn p_GC_G(&self, s: &BodyState) -> Vector3<f64> {
        s.p_GO_G + s.q_GB * self.p_OC_B
    }
}

impl Layout for Compound {
    fn place(&self, world: &mut PhysicsWorld, state: &BodyState, options: &MultibodyOptions) {
        let (v_GC_G, w_GB_G) = engine_velocities(state, &self.p_OC_B, options);
        let rb = &mut world.bodies[self.body];
        rb.set_position(Pose::from_parts(vec_to_glam(&state.p_GO_G), rot_to_glam(&state.q_GB)), true);
        rb.set_linvel(vec_to_glam(&v_GC_G), true);
        rb.set_angvel(vec_to_glam(&w_GB_G), true);
    }

    fn read(&self, world: &PhysicsWorld, options: &MultibodyOptions) -> BodyState {
        let rb = &world.bodies[self.body];
        let q_GB = rot_to_na(rb.position().rotation);
        // linvel() is the velocity of the centre of mass, not of O.
        let (p_GO_G, v_GC_G, w_GB_G) =
            (vec_to_na(rb.position().translation), vec_to_na(rb.linvel()), vec_to_na(rb.angvel()));
        state_of_o(p_GO_G, q_GB, v_GC_G, w_GB_G, &self.p_OC_B, options)
    }

    /// Every load on the one body, about C from the pose of O.
    fn acting(&self, _: &PhysicsWorld, s: &BodyState) -> Acting {
        let centre = (self.body, self.p_GC_G(s));
        Acting { rotor: [centre; MOTOR_COUNT], centre }
    }

    /// The point velocities from rapier's velocity of the centre of mass,
    /// at the centre of mass of the current pose.
    fn motion(&self, world: &PhysicsWorld, s: &BodyState) -> Motion {
        let rb = &world.bodies[self.body];
        Motion { p_GX_G: self.p_GC_G(s), v_GX_G: vec_to_na(rb.linvel()), w_GB_G: vec_to_na(rb.angvel()) }
    }

    fn loaded(&self) -> &[RigidBodyHandle] {
        std::slice::from_ref(&self.body)
    }

    fn bodies(&self) -> &[RigidBodyHandle] {
        std::slice::from_ref(&self.body)
    }
}
