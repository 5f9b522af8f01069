//! The loads of one engine step, as both assemblies apply them: each thrust
//! along body +z at its propeller joint J_i, as a force plus its moment
//! about the centre of mass of the body it acts on, and the reaction torque
//! about body +z; the engine faults of the mutation guard act here.

use nalgebra::Vector3;
use quadcog_plant::{BodyState, MOTOR_COUNT, MotorLoads};
use quadcog_vehicle::Vehicle;
use rapier3d_f64::prelude::*;

use crate::convert::vec_to_glam;
use crate::options::{EngineFault, MultibodyOptions, Workaround};

/// The rotors as the loads need them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rotors {
    /// Propeller joints from O, in {B}.
    pub p_OJ_B: [Vector3<f64>; MOTOR_COUNT],
    /// Sign of each reaction torque about +z of {B}.
    pub reaction_sign: [f64; MOTOR_COUNT],
}

impl Rotors {
    pub(crate) fn of(vehicle: &Vehicle) -> Self {
        Self {
            p_OJ_B: vehicle.rotors().map(|r| r.p_OJ_B),
            reaction_sign: vehicle.rotors().map(|r| r.reaction_sign),
        }
    }
}

/// First-order motor lag (REFERENCE.md section 8), integrated on the
/// engine's own steps by the trapezoidal rule (Crank-Nicolson),
/// `L' = (L (1 - c/2) + c C) / (1 + c/2)` with `c = h / tau`: second order,
/// stable for any step, an implementation of its own, not the equation
/// model's closed form. An engine step applies the mean of the loads at its
/// two ends (the trapezoid's own quadrature), so the lag adds no first-order
/// error to the engine's. `loads` is `None` until the first command, which
/// the motors start at.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lag {
    tau: f64,
    loads: Option<MotorLoads>,
}

impl Lag {
    /// The vehicle's lag, if its motors lag.
    pub(crate) fn of(vehicle: &Vehicle) -> Option<Self> {
        vehicle.motor_time_constant().map(|tau| Self { tau, loads: None })
    }

    /// The loads acting now under `command`.
    pub(crate) fn current(&self, command: &MotorLoads) -> MotorLoads {
        self.loads.unwrap_or(*command)
    }

    /// One engine step of `h` seconds towards `command`: returns the loads
    /// the step applies (the mean of its two ends) and moves the lag on.
    pub(crate) fn step(&mut self, command: &MotorLoads, h: f64) -> MotorLoads {
        let (l, c) = (self.current(command), h / self.tau);
        let toward = |x: f64, target: f64| (x * (1.0 - c / 2.0) + c * target) / (1.0 + c / 2.0);
        let next = MotorLoads {
            thrust: std::array::from_fn(|i| toward(l.thrust[i], command.thrust[i])),
            reaction: std::array::from_fn(|i| toward(l.reaction[i], command.reaction[i])),
        };
        self.loads = Some(next);
        MotorLoads {
            thrust: std::array::from_fn(|i| 0.5 * (l.thrust[i] + next.thrust[i])),
            reaction: std::array::from_fn(|i| 0.5 * (l.reaction[i] + next.reaction[i])),
        }
    }

    /// Starts again from the next command (after a `set_state`).
    pub(crate) fn restart(&mut self) {
        self.loads = None;
    }
}

/// The loads acting now under `command`.
pub(crate) fn lagged(lag: &Option<Lag>, command: &MotorLoads) -> MotorLoads {
    lag.as_ref().map_or(*command, |l| l.current(command))
}

/// The loads an engine step of `h` applies under `command`: the command
/// itself, or the lag's (which moves on).
pub(crate) fn engine_step_loads(lag: &mut Option<Lag>, command: &MotorLoads, h: f64) -> MotorLoads {
    match lag {
        Some(l) => l.step(command, h),
        None => *command,
    }
}

/// Applies one engine step's `loads` at the state `s`: clears the force and
/// the torque of every body in `loaded` (they accumulate until reset, and
/// `reset_forces` leaves the torques; no other body is touched, as every
/// mutable access makes rapier track the body as modified), then puts each
/// rotor's load on the body `on(world, i)` returns with that body's centre
/// of mass in {G}, computed from the current pose (rapier's own `world_com`
/// can be stale right after `set_state`).
pub(crate) fn apply_loads(
    world: &mut PhysicsWorld,
    loaded: &[RigidBodyHandle],
    on: impl Fn(&PhysicsWorld, usize) -> (RigidBodyHandle, Vector3<f64>),
    s: &BodyState,
    rotors: &Rotors,
    loads: &MotorLoads,
    options: &MultibodyOptions,
) {
    let R_GB = s.q_GB;
    let z_B_G = R_GB * Vector3::z();
    for &h in loaded {
        let rb = &mut world.bodies[h];
        if options.uses(Workaround::ResetForces) {
            rb.reset_forces(false);
        }
        if options.uses(Workaround::ResetTorques) {
            rb.reset_torques(false);
        }
    }
    let fault = options.fault;
    let thrust_axis_G = if fault == Some(EngineFault::ThrustInWorldFrame) { Vector3::z() } else { z_B_G };
    let reaction_sign = if fault == Some(EngineFault::ReactionSignFlipped) { -1.0 } else { 1.0 };
    for i in 0..MOTOR_COUNT {
        let f_G = thrust_axis_G * loads.thrust[i];
        let p_GJ_G = s.p_GO_G + R_GB * rotors.p_OJ_B[i];
        let tau_reaction_G = z_B_G * (reaction_sign * rotors.reaction_sign[i] * loads.reaction[i]);
        let (handle, p_GCm_G) = on(world, i);
        let p_GCm_G = if fault == Some(EngineFault::LeverArmAboutO) { s.p_GO_G } else { p_GCm_G };
        let torque_G = (p_GJ_G - p_GCm_G).cross(&f_G) + tau_reaction_G;
        let rb = &mut world.bodies[handle];
        rb.add_force(vec_to_glam(&f_G), false);
        rb.add_torque(vec_to_glam(&torque_G), false);
    }
}

/// The number of equal engine steps no longer than the options' step that
/// make up `dt`; sets the world's step to their length.
pub(crate) fn engine_steps(world: &mut PhysicsWorld, options: &MultibodyOptions, dt: f64) -> usize {
    let n = (dt / options.max_engine_dt).ceil().max(1.0) as usize;
    world.integration_parameters.dt = dt / n as f64;
    n
}
