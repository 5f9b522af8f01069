//! What each assembly does its own way, behind one trait: its bodies,
//! where an engine step's loads act, how the state of O is placed and
//! read ([`crate::MultibodyModel`] does the rest, once).

use nalgebra::Vector3;
use quadcog_plant::{BodyState, MOTOR_COUNT};
use rapier3d_f64::prelude::{PhysicsWorld, RigidBodyHandle};

use crate::loads::Motion;
use crate::options::MultibodyOptions;

/// Where one engine step's loads act: each a body and that body's centre
/// of mass in {G}, read from the pose before any load is applied (adding a
/// force moves no body).
pub(crate) struct Acting {
    /// Each rotor's loads.
    pub rotor: [(RigidBodyHandle, Vector3<f64>); MOTOR_COUNT],
    /// The body drag's.
    pub centre: (RigidBodyHandle, Vector3<f64>),
}

/// What an assembly does its own way.
pub(crate) trait Layout {
    /// Sets the pose and velocities of its bodies for the state of O.
    fn place(&self, world: &mut PhysicsWorld, state: &BodyState, options: &MultibodyOptions);
    /// The state of O as its bodies hold it.
    fn read(&self, world: &PhysicsWorld, options: &MultibodyOptions) -> BodyState;
    /// Where the loads act at the state `s`.
    fn acting(&self, world: &PhysicsWorld, s: &BodyState) -> Acting;
    /// The body's motion as rapier holds it, at the state `s`.
    fn motion(&self, world: &PhysicsWorld, s: &BodyState) -> Motion;
    /// The bodies whose forces an engine step sets.
    fn loaded(&self) -> &[RigidBodyHandle];
    /// Every body that carries mass.
    fn bodies(&self) -> &[RigidBodyHandle];
}
