//! The welded assembly: every part its own rapier body, welded by
//! reduced-coordinate multibody fixed joints to a massless root at the
//! composite CoG (the analogue of the paper's SimMechanics model). A payload
//! change builds the tree again: its root must move to the new composite
//! CoG, and a multibody cannot move its root against its links in place.

use nalgebra::Vector3;
use quadcog_plant::{BodyState, MOTOR_COUNT};
use quadcog_vehicle::{PartRole, Vehicle};
use rapier3d_f64::prelude::*;

use crate::convert::{rot_to_glam, rot_to_na, vec_to_glam, vec_to_na};
use crate::layout::{Acting, Layout};
use crate::loads::{Air, Motion};
use crate::options::{MultibodyOptions, Workaround};
use crate::parts::{Share, part_colliders};
use crate::world::{engine_velocities, link_body, no_contacts, state_of_o};

/// The vehicle as a tree of welded rapier bodies.
pub(crate) struct Welded {
    /// Massless root (see the crate docs).
    root: RigidBodyHandle,
    /// Where the root's origin (and so its centre of mass) sits: from O, in
    /// {B}. The composite CoG.
    p_OR_B: Vector3<f64>,
    /// Every body: the root first, then each part's (payload included).
    all: Vec<RigidBodyHandle>,
    /// The body each rotor's loads act on: its propeller (its motor, or
    /// the centre, when the file gives no propeller body).
    propellers: [RigidBodyHandle; MOTOR_COUNT],
    /// The bodies whose forces an engine step sets: the propellers, and
    /// the centre's body when the body drags.
    loaded: Vec<RigidBodyHandle>,
}

impl Welded {
    /// Builds `vehicle` (its payload included) into `world`, O at the
    /// origin; `air` is the vehicle's drag.
    pub(crate) fn build(
        world: &mut PhysicsWorld,
        vehicle: &Vehicle,
        options: &MultibodyOptions,
        air: Option<&Air>,
    ) -> Self {
        // The free root integrates its origin with the velocity the
        // dynamics treat as its centre-of-mass velocity: a massless root at
        // the composite CoG keeps both the same point.
        let p_OR_B = if options.uses(Workaround::RootAtCompositeCog) {
            vehicle.mass_properties().p_OC_B
        } else {
            Vector3::zeros()
        };
        let (root, all, propellers) = build(world, vehicle, &p_OR_B, options);
        // The centre is the first body after the root; rotors without a
        // propeller body may share one, listed once.
        let body_drag = air.is_some_and(|a| a.has_body_drag()).then_some(all[1]);
        let mut loaded: Vec<RigidBodyHandle> = Vec::new();
        for h in propellers.into_iter().chain(body_drag) {
            if !loaded.contains(&h) {
                loaded.push(h);
            }
        }
        Self { root, p_OR_B, all, propellers, loaded }
    }
}

/// Builds the tree: the root, the centre welded to it, frames, motors and
/// the payload to the centre, each propeller to its motor.
fn build(
    world: &mut PhysicsWorld,
    vehicle: &Vehicle,
    p_OR_B: &Vector3<f64>,
    options: &MultibodyOptions,
) -> (RigidBodyHandle, Vec<RigidBodyHandle>, [RigidBodyHandle; MOTOR_COUNT]) {
    let root = world.insert_body(link_body(p_OR_B, options));
    let weld = |world: &mut PhysicsWorld,
                parent: RigidBodyHandle,
                p_parent: &Vector3<f64>,
                child: RigidBodyHandle,
                p_child: &Vector3<f64>| {
        let joint = FixedJointBuilder::new()
            .local_anchor1(vec_to_glam(&(p_child - p_parent)))
            .contacts_enabled(false);
        world.insert_multibody_joint(parent, child, joint).expect("a tree of fixed joints is valid");
    };
    let mut all = vec![root];
    let mut body_of = |world: &mut PhysicsWorld, colliders: Vec<ColliderBuilder>, p_OF_B: &Vector3<f64>| {
        let h = world.insert_body(link_body(p_OF_B, options));
        if options.uses(Workaround::OwnInertiaSum) {
            // The link carries its colliders' mass properties, not the
            // colliders (nothing touches; each collider would cost an AABB
            // update and a broad-phase entry every step).
            let shares: Vec<Share> = colliders.iter().map(Share::of).collect();
            let rb = &mut world.bodies[h];
            rb.set_additional_mass_properties(Share::total(shares.iter()), true);
            rb.recompute_mass_properties_from_colliders(&world.colliders);
        } else {
            for c in colliders {
                world.insert_collider(no_contacts(c, options), Some(h));
            }
        }
        all.push(h);
        h
    };
    let parts = vehicle.parts();
    let centre_part = vehicle.centre();
    let centre =
        body_of(world, part_colliders(centre_part, &centre_part.p_OAcm_B, options), &centre_part.p_OAcm_B);
    weld(world, root, p_OR_B, centre, &centre_part.p_OAcm_B);
    // Every other part but the payload, in the vehicle's order; the
    // structure and the motors hang from the centre.
    let mut handle_of = vec![centre; parts.len()];
    for (i, part) in parts.iter().enumerate().skip(1).filter(|(_, p)| p.role != PartRole::Payload) {
        let h = body_of(world, part_colliders(part, &part.p_OAcm_B, options), &part.p_OAcm_B);
        handle_of[i] = h;
        if !matches!(part.role, PartRole::Propeller(_)) {
            weld(world, centre, &centre_part.p_OAcm_B, h, &part.p_OAcm_B);
        }
    }
    // Each propeller sits on its motor (on the centre without one).
    let rotors = vehicle.rotor_part_indices();
    for r in &rotors {
        if let Some(p) = r.propeller {
            let (parent, p_parent) = match r.motor {
                Some(m) => (handle_of[m], parts[m].p_OAcm_B),
                None => (centre, centre_part.p_OAcm_B),
            };
            weld(world, parent, &p_parent, handle_of[p], &parts[p].p_OAcm_B);
        }
    }
    // The payload is welded last, after the propellers.
    for part in parts.iter().filter(|p| p.role == PartRole::Payload) {
        let h = body_of(world, part_colliders(part, &part.p_OAcm_B, options), &part.p_OAcm_B);
        weld(world, centre, &centre_part.p_OAcm_B, h, &part.p_OAcm_B);
    }
    let link = *world.multibody_joints.rigid_body_link(root).expect("root is in the multibody");
    let mb = world.multibody_joints.get_multibody_mut(link.multibody).expect("multibody exists");
    // Every free DOF gets a default damping of 0.1; self-contacts default on.
    if options.uses(Workaround::ZeroJointDamping) {
        mb.damping_mut().fill(0.0);
    }
    mb.set_self_contacts_enabled(!options.uses(Workaround::NoContacts));
    // A rotor's loads act on its propeller; without one, on the body that
    // carries its joint (the motor, else the centre).
    (root, all, rotors.map(|r| r.propeller.or(r.motor).map_or(centre, |i| handle_of[i])))
}

/// The centre of mass of `body` in {G}, from its current pose.
fn centre_of_mass(world: &PhysicsWorld, body: RigidBodyHandle) -> Vector3<f64> {
    let rb = &world.bodies[body];
    vec_to_na(rb.position().transform_point(rb.mass_properties().local_mprops.local_com))
}

impl Layout for Welded {
    fn place(&self, world: &mut PhysicsWorld, state: &BodyState, options: &MultibodyOptions) {
        let (v_GR_G, w_GB_G) = engine_velocities(state, &self.p_OR_B, options);
        let p_GR_G = state.p_GO_G + state.q_GB * self.p_OR_B;
        let root = self.root;
        world.bodies[root]
            .set_position(Pose::from_parts(vec_to_glam(&p_GR_G), rot_to_glam(&state.q_GB)), true);
        let link = *world.multibody_joints.rigid_body_link(root).expect("root in multibody");
        let mb = world.multibody_joints.get_multibody_mut(link.multibody).expect("multibody");
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        // Builder velocities of multibody links are ignored: set the
        // generalized velocity (root: CoM velocity, then angular).
        let mut gv = mb.generalized_velocity_mut();
        gv.fill(0.0);
        for k in 0..3 {
            gv[k] = v_GR_G[k];
            gv[3 + k] = w_GB_G[k];
        }
    }

    /// The state of O from the root's pose and generalized velocity.
    fn read(&self, world: &PhysicsWorld, options: &MultibodyOptions) -> BodyState {
        let link = world.multibody_joints.rigid_body_link(self.root).expect("root is in a multibody");
        let mb = world.multibody_joints.get_multibody(link.multibody).expect("multibody exists");
        let pose = mb.root().local_to_world();
        let q_GB = rot_to_na(pose.rotation);
        // Link velocities are a substep stale after a step: read the
        // generalized velocity (root: linear velocity of its centre of
        // mass, then angular velocity, both in {G}).
        let (v_GR_G, w_GB_G) = if options.uses(Workaround::GeneralizedVelocity) {
            let gv = mb.generalized_velocity();
            (Vector3::new(gv[0], gv[1], gv[2]), Vector3::new(gv[3], gv[4], gv[5]))
        } else {
            let rb = &world.bodies[self.root];
            (vec_to_na(rb.linvel()), vec_to_na(rb.angvel()))
        };
        let p_GR_G = vec_to_na(pose.translation);
        state_of_o(p_GR_G - q_GB * self.p_OR_B, q_GB, v_GR_G, w_GB_G, &self.p_OR_B, options)
    }

    /// Each rotor's load on its propeller body, the body drag on the
    /// centre's, about that body's centre of mass from its current pose.
    fn acting(&self, world: &PhysicsWorld, _: &BodyState) -> Acting {
        let at = |body: RigidBodyHandle| (body, centre_of_mass(world, body));
        Acting { rotor: self.propellers.map(at), centre: at(self.all[1]) }
    }

    /// The root's motion from the generalized velocity (the link bodies'
    /// own velocities are a substep stale): the velocity of the root's
    /// origin R (the composite CoG) and the angular velocity, in {G}.
    fn motion(&self, world: &PhysicsWorld, _: &BodyState) -> Motion {
        let link = world.multibody_joints.rigid_body_link(self.root).expect("root is in a multibody");
        let mb = world.multibody_joints.get_multibody(link.multibody).expect("multibody exists");
        let gv = mb.generalized_velocity();
        Motion {
            p_GX_G: vec_to_na(mb.root().local_to_world().translation),
            v_GX_G: Vector3::new(gv[0], gv[1], gv[2]),
            w_GB_G: Vector3::new(gv[3], gv[4], gv[5]),
        }
    }

    fn loaded(&self) -> &[RigidBodyHandle] {
        &self.loaded
    }

    fn bodies(&self) -> &[RigidBodyHandle] {
        &self.all
    }
}
