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

/// First-order motor lag (docs/model.md section 8), integrated on the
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

/// Starts a lag, if any, again from the next command (a plant's
/// `set_state`).
pub(crate) fn restart(lag: &mut Option<Lag>) {
    if let Some(lag) = lag {
        lag.restart();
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

/// Rotor and body drag (docs/model.md section 8) as the engines apply
/// them: forces at the points where they act, in {G}, from the point
/// velocities of the body as rapier holds its motion.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Air {
    /// Rotor drag `k_r`, s/m (0: none).
    rotor_drag: f64,
    /// `rho Cd A / 2` per axis of {B}, kg/m (zero: no body drag).
    half_rho_drag_area: Vector3<f64>,
    /// The centre of pressure from O, in {B}.
    p_OCp_B: Vector3<f64>,
}

impl Air {
    /// The vehicle's drag, if it has any.
    pub(crate) fn of(vehicle: &Vehicle) -> Option<Self> {
        vehicle.aero().map(|a| Self {
            rotor_drag: a.rotor_drag,
            half_rho_drag_area: a.half_rho_drag_area(),
            p_OCp_B: a.p_OCp_B,
        })
    }

    /// Whether the body drags (its load then acts on the centre's body).
    pub(crate) fn has_body_drag(&self) -> bool {
        self.half_rho_drag_area != Vector3::zeros()
    }
}

/// The body's motion as rapier holds it: the velocity of one point X of
/// the body and the angular velocity, both in {G}, with X's position.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Motion {
    /// The point X, in {G}.
    pub p_GX_G: Vector3<f64>,
    /// Its velocity in {G}.
    pub v_GX_G: Vector3<f64>,
    /// Angular velocity of {B} in {G}, expressed in {G}.
    pub w_GB_G: Vector3<f64>,
}

impl Motion {
    /// The velocity in {G} of the body's point at `p_GP_G`.
    fn velocity_at(&self, p_GP_G: &Vector3<f64>) -> Vector3<f64> {
        self.v_GX_G + self.w_GB_G.cross(&(p_GP_G - self.p_GX_G))
    }
}

/// Adds the air's loads of one engine step to the forces [`apply_loads`]
/// set: at each joint J_i the rotor drag `-k_r F_i v_perp`, on the body
/// `rotor_body(world, i)` returns (with its centre of mass in {G}), and at
/// the centre of pressure the body drag `-rho CdA_j |v_j| v_j / 2` per
/// body axis, on `centre` (its handle and centre of mass). `s` gives the
/// pose, `motion` the point velocities; airspeed is a point's velocity
/// minus `wind_G`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn apply_air(
    world: &mut PhysicsWorld,
    rotor_body: impl Fn(&PhysicsWorld, usize) -> (RigidBodyHandle, Vector3<f64>),
    centre: (RigidBodyHandle, Vector3<f64>),
    s: &BodyState,
    motion: &Motion,
    (air, rotors): (&Air, &Rotors),
    thrust: &[f64; MOTOR_COUNT],
    wind_G: &Vector3<f64>,
    options: &MultibodyOptions,
) {
    let fault = options.fault;
    let R_GB = s.q_GB;
    let z_B_G = R_GB * Vector3::z();
    let wind_G = if fault == Some(EngineFault::WindInBodyFrame) { R_GB * wind_G } else { *wind_G };
    let push = |world: &mut PhysicsWorld,
                (handle, p_GCm_G): (RigidBodyHandle, Vector3<f64>),
                p_GP_G: &Vector3<f64>,
                f_G: Vector3<f64>| {
        let rb = &mut world.bodies[handle];
        rb.add_force(vec_to_glam(&f_G), false);
        rb.add_torque(vec_to_glam(&(p_GP_G - p_GCm_G).cross(&f_G)), false);
    };
    if air.rotor_drag > 0.0 {
        for (i, (p_OJ_B, F)) in rotors.p_OJ_B.iter().zip(thrust).enumerate() {
            let p_GJ_G = s.p_GO_G + R_GB * p_OJ_B;
            let v_J_G = if fault == Some(EngineFault::RotorDragWithoutRotation) {
                motion.v_GX_G
            } else {
                motion.velocity_at(&p_GJ_G)
            };
            let airspeed_G = v_J_G - wind_G;
            let v_perp_G = airspeed_G - z_B_G * airspeed_G.dot(&z_B_G);
            let on = rotor_body(world, i);
            push(world, on, &p_GJ_G, v_perp_G * (-air.rotor_drag * F));
        }
    }
    if air.has_body_drag() {
        let p_OCp_B = if fault == Some(EngineFault::BodyDragAtO) { Vector3::zeros() } else { air.p_OCp_B };
        let p_GCp_G = s.p_GO_G + R_GB * p_OCp_B;
        let v_B = R_GB.inverse_transform_vector(&(motion.velocity_at(&p_GCp_G) - wind_G));
        let f_B = match fault {
            Some(EngineFault::BodyDragSignFlipped) => {
                air.half_rho_drag_area.component_mul(&v_B.abs().component_mul(&v_B))
            }
            Some(EngineFault::BodyDragSquared) => {
                -air.half_rho_drag_area.component_mul(&v_B.component_mul(&v_B))
            }
            _ => -air.half_rho_drag_area.component_mul(&v_B.abs().component_mul(&v_B)),
        };
        push(world, centre, &p_GCp_G, R_GB * f_B);
    }
}

/// The number of equal engine steps no longer than the options' step that
/// make up `dt`; sets the world's step to their length.
pub(crate) fn engine_steps(world: &mut PhysicsWorld, options: &MultibodyOptions, dt: f64) -> usize {
    let n = (dt / options.max_engine_dt).ceil().max(1.0) as usize;
    world.integration_parameters.dt = dt / n as f64;
    n
}
