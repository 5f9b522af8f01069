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

/// The rotors' part of the motion while the loads are held.
#[derive(Debug, Clone, Copy)]
struct RotorAcceleration {
    /// Acceleration of the CoG from the rotor forces, in {B}, m/s^2.
    a_C_B: Vector3<f64>,
    /// Angular acceleration from the rotor moments about the CoG, rad/s^2.
    alpha_B: Vector3<f64>,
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
    /// Inverse of the inertia tensor about the CoG, in {B}.
    I_C_inv: Matrix3<f64>,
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
        let I_C_inv = mass.I_C_B.cholesky()?.inverse();
        Some(Self {
            mass,
            p_OJ_B: rotors.map(|r| r.p_OJ_B),
            reaction_sign: rotors.map(|r| r.reaction_sign),
            options,
            M_inv,
            I_C_inv,
            state: rigid_from_body(&mass.p_OC_B, &BodyState::at_rest_level()),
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

    /// The body accelerations under `loads`, from the integrated (CoG) form.
    pub fn accelerations(&self, state: &BodyState, loads: &MotorLoads) -> Accelerations {
        let d = self.derivative(&self.rigid_from_body(state), loads);
        // v_GO_B = v_GC_B - w x r_G with r_G fixed in {B}.
        Accelerations { vdot_GO_B: d.v_GC_B - d.w_GB_B.cross(&self.mass.p_OC_B), wdot_GB_B: d.w_GB_B }
    }

    /// The body accelerations from Fossen's form about O, `M nu' = tau -
    /// C(nu) nu` solved with `M^-1` (the derivation in the crate docs). Slower
    /// than [`EquationModel::accelerations`], which must agree with it to
    /// rounding; kept as the documented reference.
    pub fn accelerations_fossen(&self, state: &BodyState, loads: &MotorLoads) -> Accelerations {
        let R_GB = state.q_GB.to_rotation_matrix().into_inner();
        let (m, r_G, I_O) = (self.mass.mass, &self.mass.p_OC_B, &self.mass.I_O_B);
        let (v, w) = (&state.v_GO_B, &state.w_GB_B);
        let rotors = self.rotor_wrench(loads);
        let gravity = self.gravity_wrench(&R_GB);
        let w_x_v = w.cross(v);
        let c_f = (w_x_v + w.cross(&w.cross(r_G))) * m;
        let c_tau = w.cross(&(I_O * w)) + r_G.cross(&w_x_v) * m;
        let f = rotors.f_B + gravity.f_B - c_f;
        let tau = rotors.tau_O_B + gravity.tau_O_B - c_tau;
        let nu_dot = self.M_inv * Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        Accelerations {
            vdot_GO_B: nu_dot.fixed_rows::<3>(0).into_owned(),
            wdot_GB_B: nu_dot.fixed_rows::<3>(3).into_owned(),
        }
    }

    /// The rotors' share of the motion while the loads are held: the CoG's
    /// acceleration `F / m` and `I_C^-1 tau_C` (moment about the CoG), both
    /// constant in {B}.
    #[inline]
    fn rotor_acceleration(&self, loads: &MotorLoads) -> RotorAcceleration {
        let w = self.rotor_wrench(loads);
        let tau_C_B = w.tau_O_B - self.mass.p_OC_B.cross(&w.f_B);
        RotorAcceleration { a_C_B: w.f_B / self.mass.mass, alpha_B: self.I_C_inv * tau_C_B }
    }

    /// The right-hand side of the equations of motion.
    #[inline]
    pub fn derivative(&self, x: &RigidState, loads: &MotorLoads) -> RigidStateDot {
        self.derivative_with(x, &self.rotor_acceleration(loads))
    }

    /// The right-hand side, in the form integrated: Newton-Euler about the
    /// CoG, whose state is integrated directly (O is derived at the
    /// boundary). Equivalent to the Fossen form about O (the tests assert
    /// agreement to 1e-12) but without the 6x6 solve or the transfer terms:
    ///
    /// ```text
    /// w'   = I_C^-1 (tau_C - w x I_C w)
    /// v_C' = F / m + g_B - w x v_C          (components in {B})
    /// ```
    #[inline]
    fn derivative_with(&self, x: &RigidState, rotors: &RotorAcceleration) -> RigidStateDot {
        // Inside an RK4 step |q| differs from 1 by O(h^5); the rotation is
        // taken from q as it is, consistently for every stage.
        let R_GB = UnitQuaternion::new_unchecked(x.q_GB).to_rotation_matrix().into_inner();
        let I_C = &self.mass.I_C_B;
        let (v, w) = (&x.v_GC_B, &x.w_GB_B);
        // R_GB^T [0, 0, -g]: minus g times the third row of R_GB.
        let g_B = R_GB.row(2).transpose() * (-self.options.gravity);
        RigidStateDot {
            p_GC_G: R_GB * v,
            q_GB: quaternion_rate(&x.q_GB, w),
            v_GC_B: rotors.a_C_B + g_B - w.cross(v),
            w_GB_B: rotors.alpha_B - self.I_C_inv * w.cross(&(I_C * w)),
        }
    }

    /// One classical RK4 step of length `h` under constant `loads`; the
    /// quaternion is renormalised afterwards.
    #[inline]
    pub fn rk4_step(&self, x: &RigidState, loads: &MotorLoads, h: f64) -> RigidState {
        let a = self.rotor_acceleration(loads);
        let k1 = self.derivative_with(x, &a);
        let k2 = self.derivative_with(&x.add_scaled(&k1, h / 2.0), &a);
        let k3 = self.derivative_with(&x.add_scaled(&k2, h / 2.0), &a);
        let k4 = self.derivative_with(&x.add_scaled(&k3, h), &a);
        x.add_scaled(&k1.rk4_combination(&k2, &k3, &k4), h / 6.0).normalized()
    }

    /// The integration state, that of the CoG (quaternion of unit norm).
    pub fn rigid_state(&self) -> &RigidState {
        &self.state
    }

    /// The integration state (of the CoG) for a state of O.
    pub fn rigid_from_body(&self, state: &BodyState) -> RigidState {
        rigid_from_body(&self.mass.p_OC_B, state)
    }

    /// The state of O for an integration state (of the CoG). The quaternion
    /// is taken as unit (as it is between steps): normalise first otherwise.
    pub fn body_from_rigid(&self, x: &RigidState) -> BodyState {
        let r_G = &self.mass.p_OC_B;
        let q_GB = UnitQuaternion::new_unchecked(x.q_GB);
        BodyState {
            p_GO_G: x.p_GC_G - q_GB * r_G,
            q_GB,
            v_GO_B: x.v_GC_B - x.w_GB_B.cross(r_G),
            w_GB_B: x.w_GB_B,
        }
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

/// `q (0, w) / 2`, written out: the pure quaternion's zero real part saves
/// a quarter of a general product.
#[inline]
fn quaternion_rate(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    let (p, r, s) = (0.5 * w.x, 0.5 * w.y, 0.5 * w.z);
    Quaternion::new(
        -(q.i * p + q.j * r + q.k * s),
        q.w * p + q.j * s - q.k * r,
        q.w * r + q.k * p - q.i * s,
        q.w * s + q.i * r - q.j * p,
    )
}

/// The CoG's state for the state of O: `p_GC = p_GO + R r_G`,
/// `v_GC_B = v_GO_B + w x r_G`.
fn rigid_from_body(r_G: &Vector3<f64>, s: &BodyState) -> RigidState {
    RigidState {
        p_GC_G: s.p_GO_G + s.q_GB * r_G,
        q_GB: *s.q_GB.quaternion(),
        v_GC_B: s.v_GO_B + s.w_GB_B.cross(r_G),
        w_GB_B: s.w_GB_B,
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
        self.state = self.rigid_from_body(state);
    }

    fn state(&self) -> BodyState {
        self.body_from_rigid(&self.state)
    }

    fn advance(&mut self, loads: &MotorLoads, dt: f64) {
        let n = self.options.rk4_steps.get();
        let h = dt / f64::from(n);
        for _ in 0..n {
            self.state = self.rk4_step(&self.state, loads, h);
        }
    }
}
