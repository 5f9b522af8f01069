//! The interface between the controller, the harness and every plant model.
//!
//! Every quadcog model (the closed-form equation model and both rapier
//! assemblies) reports the state of the **body origin O**, the geometric centre
//! of the centre cylinder, never that of the centre of gravity: see
//! `REFERENCE.md` section 1. Names follow Drake's monogram notation:
//! `p_GO_G` is the position of point O measured from the origin of {G},
//! expressed in {G}; `v_GO_B` is the velocity of O in {G}, expressed in {B};
//! `w_GB_B` is the angular velocity of {B} in {G}, expressed in {B};
//! `R_GB` maps vectors expressed in {B} to {G}.
//!
//! ```
//! use quadcog_plant::{BodyState, EulerAngles};
//! let s = BodyState::at_rest_level();
//! let e: EulerAngles = s.euler();
//! assert_eq!((e.phi, e.theta, e.psi), (0.0, 0.0, 0.0));
//! ```
#![allow(non_snake_case)]

mod kinematics;
mod loads;
mod state;

pub use kinematics::{EulerAngles, EulerRates, euler_rates_from_body_rates, rotation_from_euler, wrap_angle};
pub use loads::{MOTOR_COUNT, MotorLoads};
pub use state::{Attitude, BodyState};

/// A payload picked up or dropped in flight (at a tick boundary).
///
/// - **Release**: the payload leaves with the velocity it had; the
///   vehicle's velocity field does not change, so the state of O is
///   continuous and only the mass properties switch.
/// - **Grasp**: a point mass at rest in {G} at the point `O + R p_OL_B`
///   becomes rigidly attached (a perfectly inelastic impulsive attach):
///   linear momentum and angular momentum about the point of {G} that
///   coincides with O are conserved, so the state of O jumps
///   (`quadcog_vehicle::mass::grasp_velocities`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PayloadChange {
    /// A point mass attaches at `p_OL_B`.
    Grasp {
        /// Mass, kg.
        mass: f64,
        /// Where it attaches: from O, in {B}, m.
        p_OL_B: nalgebra::Vector3<f64>,
    },
    /// The payload aboard leaves.
    Release,
}

/// Standard gravity of `REFERENCE.md` section 1, m/s^2, acting along -z of {G}.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// What the harness needs from a model: set its state, read the state of the
/// body origin O, and advance one controller interval under per-motor loads
/// held constant over the interval (zero-order hold).
///
/// Implementations are deterministic: the same calls give bit-identical
/// states. A model validates its configuration when it is built, so
/// [`Plant::advance`] cannot fail; a diverging trajectory shows up as a
/// non-finite or out-of-bounds state that the harness checks.
pub trait Plant {
    /// Short, stable name of the model (used in file names and reports).
    fn name(&self) -> &str;
    /// Replaces the model's state with `state` (the state of O).
    fn set_state(&mut self, state: &BodyState);
    /// The current state of the body origin O.
    fn state(&self) -> BodyState;
    /// Advances the model by `dt` seconds under `loads`, held constant.
    fn advance(&mut self, loads: &MotorLoads, dt: f64);
    /// Picks up or drops the payload now ([`PayloadChange`]): the mass
    /// properties switch and the state maps as the change's physics says.
    /// The caller (the scenario's validated events) guarantees that a grasp
    /// finds no payload aboard and a release finds one.
    fn change_payload(&mut self, change: &PayloadChange);
}
