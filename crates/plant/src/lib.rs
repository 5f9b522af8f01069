//! The interface between the controller, the harness and every plant model.
//!
//! Every quadcog model (the closed-form equation model and both rapier
//! assemblies) reports the state of the **body origin O**, the geometric centre
//! of the centre cylinder, never that of the centre of gravity: see
//! docs/model.md section 1. Names follow Drake's monogram notation:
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

/// Standard gravity of docs/model.md section 1, m/s^2, acting along -z of {G}.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// What the loop hands a plant for one controller interval, held over it
/// (zero-order hold).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Input {
    /// The controller's command: the thrusts and reaction torques its
    /// clamped voltages ask for (docs/model.md section 4). A plant with
    /// instantaneous motors applies exactly these; one with motor dynamics
    /// follows them.
    pub command: MotorLoads,
    /// The wind at the start of the interval, in {G}, m/s (zero: still
    /// air). Held over the interval like the command.
    pub wind_G: nalgebra::Vector3<f64>,
}

impl Input {
    /// The command `command` in still air.
    pub fn still_air(command: MotorLoads) -> Self {
        Self { command, wind_G: nalgebra::Vector3::zeros() }
    }
}

/// What the harness needs from a model: set its state, read the state of the
/// body origin O, say which loads act now, and advance one controller
/// interval under an [`Input`] held constant over it (zero-order hold).
///
/// Implementations are deterministic: the same calls give bit-identical
/// states. A model validates its configuration when it is built, so
/// [`Plant::advance`] cannot fail (an outside engine's process can: it
/// says so in [`Plant::fault`]); a diverging trajectory shows up as a
/// non-finite or out-of-bounds state that the harness checks.
pub trait Plant {
    /// Short, stable name of the model (used in file names and reports).
    fn name(&self) -> &str;
    /// Replaces the model's state with `state` (the state of O). States of
    /// the model's own beyond O's (motor dynamics, once a model has them)
    /// start again from the next command, as at t = 0.
    fn set_state(&mut self, state: &BodyState);
    /// The current state of the body origin O.
    fn state(&self) -> BodyState;
    /// The loads acting on the vehicle now, when `command` is the command
    /// of the interval that starts now: what a trajectory records at this
    /// tick. Instantaneous motors (the default) apply the command itself;
    /// a model with motor dynamics reports its motors' state.
    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        *command
    }
    /// Advances the model by `dt` seconds under `input`, held constant.
    fn advance(&mut self, input: &Input, dt: f64);
    /// Why the model cannot go on, if it cannot: a model in this workspace
    /// never fails (none), an outside engine's process can (it crashed,
    /// closed its pipe, sent a malformed frame, timed out). The loop checks
    /// this at every tick and ends the run with the reason.
    fn fault(&self) -> Option<String> {
        None
    }
}
