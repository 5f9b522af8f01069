//! Newton-Euler about O, its RK4 integration and the [`Plant`] implementation.

use std::num::NonZeroU32;

use nalgebra::{Matrix3, Matrix4, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector4, Vector6};
use quadcog_plant::{BodyState, MOTOR_COUNT, MotorLoads, Plant, STANDARD_GRAVITY};
use quadcog_vehicle::{Actuator, MassProperties, Payload, Rotor, Vehicle};

use crate::rigid::{RigidState, RigidStateDot};

/// Settings of the equation model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquationOptions {
    /// Gravitational acceleration along -z of {G}, m/s^2.
    pub gravity: f64,
    /// RK4 steps per call of [`Plant::advance`].
    pub rk4_steps: NonZeroU32,
}

impl Default for EquationOptions {
    fn default() -> Self {
        Self { gravity: STANDARD_GRAVITY, rk4_steps: NonZeroU32::MIN }
    }
}

/// A force and a moment, both expressed in {B}, the moment taken about O.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force, N.
    pub f_B: Vector3<f64>,
    /// Moment about O, N m.
    pub tau_O_B: Vector3<f64>,
}

/// Accelerations of the body as derivatives of the {B} components of the
/// velocities of O (what `M nu' = ...` solves for).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerations {
    /// `d/dt v_GO_B` (components in {B}), m/s^2. The inertial acceleration of
    /// O expressed in {B} is this plus `w_GB_B x v_GO_B`.
    pub vdot_GO_B: Vector3<f64>,
    /// `d/dt w_GB_B`, rad/s^2 (the same in {B} and in {G}).
    pub wdot_GB_B: Vector3<f64>,
}

/// The closed-form model. Build it with [`EquationModel::new`]; afterwards
/// nothing can fail.
#[derive(Debug, Clone)]
pub struct EquationModel {
    mass: MassProperties,
    /// Propeller joints `P_i` from O, in {B}.
    p_OJ_B: [Vector3<f64>; MOTOR_COUNT],
    reaction_sign: [f64; MOTOR_COUNT],
    options: EquationOptions,
    /// Inverse of the rigid-body mass matrix about O (constant in {B}).
    M_inv: Matrix6<f64>,
    state: RigidState,
}

impl EquationModel {
    /// The model of `vehicle` carrying `payload`, level at rest at the origin.
    pub fn new(vehicle: &Vehicle, payload: Option<&Payload>, options: EquationOptions) -> Self {
        Self::from_mass_properties(vehicle.mass_properties(payload), vehicle.rotors(), options)
            .expect("a validated vehicle has a positive-definite mass matrix")
    }

    /// The model of a rigid body with the given mass properties and rotors.
    /// `None` when the mass matrix is not positive definite. This is how
    /// deliberately wrong variants (dropped inertia terms, moved joints) are
    /// built for the mutation tests.
    pub fn from_mass_properties(
        mass: MassProperties,
        rotors: &[Rotor; MOTOR_COUNT],
        options: EquationOptions,
    ) -> Option<Self> {
        let M = mass_matrix(&mass);
        let M_inv = M.cholesky()?.inverse();
        Some(Self {
            mass,
            p_OJ_B: rotors.map(|r| r.p_OJ_B),
            reaction_sign: rotors.map(|r| r.reaction_sign),
            options,
            M_inv,
            state: RigidState::from(&BodyState::at_rest_level()),
        })
    }

    /// The mass properties the model integrates.
    pub fn mass_properties(&self) -> &MassProperties {
        &self.mass
    }

    /// The model's options.
    pub fn options(&self) -> &EquationOptions {
        &self.options
    }

    /// The rotors' force and moment about O, in {B}.
    pub fn rotor_wrench(&self, loads: &MotorLoads) -> Wrench {
        let mut f_B = Vector3::zeros();
        let mut tau_O_B = Vector3::zeros();
        for i in 0..MOTOR_COUNT {
            let f_i = Vector3::new(0.0, 0.0, loads.thrust[i]);
            f_B += f_i;
            tau_O_B += self.p_OJ_B[i].cross(&f_i);
            tau_O_B.z += self.reaction_sign[i] * loads.reaction[i];
        }
        Wrench { f_B, tau_O_B }
    }

    /// Gravity's force and moment about O, in {B}, at orientation `R_GB`.
    pub fn gravity_wrench(&self, R_GB: &Matrix3<f64>) -> Wrench {
        // R_GB^T [0, 0, -m g]: minus m g times the third row of R_GB.
        let f_B = R_GB.row(2).transpose() * (-self.mass.mass * self.options.gravity);
        Wrench { f_B, tau_O_B: self.mass.p_OC_B.cross(&f_B) }
    }

    /// Solves `M nu' = wrench - C(nu) nu` for the body accelerations.
    pub fn accelerations(&self, state: &BodyState, loads: &MotorLoads) -> Accelerations {
        self.accelerations_at(state.q_GB.to_rotation_matrix().matrix(), &state.v_GO_B, &state.w_GB_B, loads)
    }

    #[inline]
    fn accelerations_at(
        &self,
        R_GB: &Matrix3<f64>,
        v_GO_B: &Vector3<f64>,
        w_GB_B: &Vector3<f64>,
        loads: &MotorLoads,
    ) -> Accelerations {
        let (m, r_G, I_O) = (self.mass.mass, &self.mass.p_OC_B, &self.mass.I_O_B);
        let rotors = self.rotor_wrench(loads);
        let gravity = self.gravity_wrench(R_GB);
        let w_x_v = w_GB_B.cross(v_GO_B);
        // C(nu) nu, the Coriolis-centripetal terms about O.
        let c_f = (w_x_v + w_GB_B.cross(&w_GB_B.cross(r_G))) * m;
        let c_tau = w_GB_B.cross(&(I_O * w_GB_B)) + r_G.cross(&w_x_v) * m;
        let f = rotors.f_B + gravity.f_B - c_f;
        let tau = rotors.tau_O_B + gravity.tau_O_B - c_tau;
        let rhs = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        let nu_dot = self.M_inv * rhs;
        Accelerations {
            vdot_GO_B: nu_dot.fixed_rows::<3>(0).into_owned(),
            wdot_GB_B: nu_dot.fixed_rows::<3>(3).into_owned(),
        }
    }

    /// The right-hand side of the equations of motion.
    #[inline]
    pub fn derivative(&self, x: &RigidState, loads: &MotorLoads) -> RigidStateDot {
        // Inside an RK4 step |q| differs from 1 by O(h^5); the rotation is
        // taken from q as it is, consistently for every stage.
        let R_GB = UnitQuaternion::new_unchecked(x.q_GB).to_rotation_matrix().into_inner();
        let acc = self.accelerations_at(&R_GB, &x.v_GO_B, &x.w_GB_B, loads);
        RigidStateDot {
            p_GO_G: R_GB * x.v_GO_B,
            q_GB: x.q_GB * Quaternion::from_imag(x.w_GB_B) * 0.5,
            v_GO_B: acc.vdot_GO_B,
            w_GB_B: acc.wdot_GB_B,
        }
    }

    /// One classical RK4 step of length `h` under constant `loads`; the
    /// quaternion is renormalised afterwards.
    #[inline]
    pub fn rk4_step(&self, x: &RigidState, loads: &MotorLoads, h: f64) -> RigidState {
        let k1 = self.derivative(x, loads);
        let k2 = self.derivative(&x.add_scaled(&k1, h / 2.0), loads);
        let k3 = self.derivative(&x.add_scaled(&k2, h / 2.0), loads);
        let k4 = self.derivative(&x.add_scaled(&k3, h), loads);
        x.add_scaled(&k1, h / 6.0)
            .add_scaled(&k2, h / 3.0)
            .add_scaled(&k3, h / 3.0)
            .add_scaled(&k4, h / 6.0)
            .normalized()
    }

    /// The integration state (quaternion of unit norm).
    pub fn rigid_state(&self) -> &RigidState {
        &self.state
    }

    /// Thrusts and reaction torques that hold the vehicle still, level, at any
    /// yaw: total thrust `m g`, thrust centroid under the CoG, zero yaw
    /// moment, with `M_i` tied to `F_i` by the motor model. `None` when the
    /// rotor layout cannot balance this CoG (singular system). Voltage limits
    /// are not applied.
    pub fn hover_trim(&self, actuator: &Actuator) -> Option<MotorLoads> {
        let mg = self.mass.mass * self.options.gravity;
        let r_G = &self.mass.p_OC_B;
        let k = actuator.c / actuator.a;
        // M_i = c v_i + d with v_i = (F_i - b) / a, so M_i = k F_i + (d - k b).
        let offset = actuator.d - k * actuator.b;
        let mut A = Matrix4::zeros();
        for i in 0..MOTOR_COUNT {
            A[(0, i)] = 1.0;
            A[(1, i)] = self.p_OJ_B[i].y; // roll moment of F_i about O
            A[(2, i)] = self.p_OJ_B[i].x; // minus its pitch moment
            A[(3, i)] = self.reaction_sign[i] * k;
        }
        let s_sum: f64 = self.reaction_sign.iter().sum();
        let rhs = Vector4::new(mg, mg * r_G.y, mg * r_G.x, -s_sum * offset);
        let thrust = A.lu().solve(&rhs)?;
        let thrust: [f64; MOTOR_COUNT] = thrust.into();
        Some(MotorLoads { thrust, reaction: thrust.map(|f| k * f + offset) })
    }
}

/// `M = [[m E, -m S(r_G)], [m S(r_G), I_O]]`.
fn mass_matrix(mass: &MassProperties) -> Matrix6<f64> {
    let S = mass.p_OC_B.cross_matrix() * mass.mass;
    let mut M = Matrix6::zeros();
    M.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * mass.mass));
    M.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-S));
    M.fixed_view_mut::<3, 3>(3, 0).copy_from(&S);
    M.fixed_view_mut::<3, 3>(3, 3).copy_from(&mass.I_O_B);
    M
}

impl Plant for EquationModel {
    fn name(&self) -> &str {
        "equations"
    }

    fn set_state(&mut self, state: &BodyState) {
        self.state = RigidState::from(state);
    }

    fn state(&self) -> BodyState {
        BodyState::from(&self.state)
    }

    fn advance(&mut self, loads: &MotorLoads, dt: f64) {
        let n = self.options.rk4_steps.get();
        let h = dt / f64::from(n);
        for _ in 0..n {
            self.state = self.rk4_step(&self.state, loads, h);
        }
    }
}
