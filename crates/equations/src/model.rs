//! Newton-Euler about O, its RK4 integration and the [`Plant`] implementation.

use std::num::NonZeroU32;

use nalgebra::{
    Matrix3, Matrix4, Matrix6, Quaternion, Rotation3, SymmetricEigen, UnitQuaternion, Vector3, Vector4,
    Vector6,
};
use quadcog_input::{FieldError, Fields};
use quadcog_plant::{BodyState, Input, MOTOR_COUNT, MotorLoads, Plant, STANDARD_GRAVITY};
use quadcog_vehicle::{Actuator, MassProperties, Rotor, Vehicle, VehiclePlant};

use crate::rigid::{RigidState, RigidStateDot};

/// Settings of the equation model: standard gravity and one RK4 step per
/// interval by default, changed only through checked setters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquationOptions {
    gravity: f64,
    rk4_steps: NonZeroU32,
}

impl Default for EquationOptions {
    fn default() -> Self {
        Self { gravity: STANDARD_GRAVITY, rk4_steps: NonZeroU32::MIN }
    }
}

impl EquationOptions {
    /// The same with gravitational acceleration along -z of {G}, m/s^2
    /// (finite; the error is labelled `equations`).
    pub fn with_gravity(self, gravity: f64) -> Result<Self, FieldError> {
        Ok(Self { gravity: Fields::new("equations").finite("gravity", gravity)?, ..self })
    }

    /// The same with `n` RK4 steps per call of [`Plant::advance`].
    pub fn with_rk4_steps(self, n: NonZeroU32) -> Self {
        Self { rk4_steps: n, ..self }
    }

    /// Gravitational acceleration along -z of {G}, m/s^2.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// RK4 steps per call of [`Plant::advance`].
    pub fn rk4_steps(&self) -> NonZeroU32 {
        self.rk4_steps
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

/// The rotors' part of the motion while the loads are held, in {P}.
#[derive(Debug, Clone, Copy)]
struct RotorAcceleration {
    /// Acceleration of the CoG from the rotor forces, in {P}, m/s^2.
    a_C_P: Vector3<f64>,
    /// Angular acceleration from the rotor moments about the CoG, in {P},
    /// rad/s^2.
    alpha_P: Vector3<f64>,
}

/// Products of inertia at most this fraction of the largest moment are
/// rounding residue of the composition (parts centred on the axes leave
/// ~1e-20 relative; a real payload offset leaves ~1e-5): a few ulps.
const PRODUCT_ROUNDING: f64 = 8.0 * f64::EPSILON;

/// The eigenvector columns reordered and signed so that column `i` is the
/// one most nearly along body axis `i` (positive), then made right-handed:
/// {P} as close to {B} as the tensor allows. Keeps the solver's order when
/// the columns do not map one to one onto the axes (a degenerate pair of
/// moments can leave any rotation in their plane).
fn closest_to_body_axes(axes: Matrix3<f64>) -> Matrix3<f64> {
    let along = |c: usize| axes.column(c).iamax();
    let mut out = axes;
    if (0..3).map(along).fold(0u8, |seen, a| seen | (1 << a)) == 0b111 {
        for c in 0..3 {
            out.set_column(along(c), &axes.column(c));
        }
    }
    for c in 0..3 {
        if out[(c, c)] < 0.0 {
            out.column_mut(c).neg_mut();
        }
    }
    if out.determinant() < 0.0 {
        out.column_mut(2).neg_mut();
    }
    out
}

/// The principal axes {P} of the inertia about the CoG, fixed to {B}.
#[derive(Debug, Clone, Copy)]
struct PrincipalAxes {
    /// Orientation of {P} in {B}.
    q_BP: UnitQuaternion<f64>,
    /// Its rotation matrix (columns: the principal axes in {B}).
    R_BP: Matrix3<f64>,
    /// Euler's gyroscopic coefficients `[(I2 - I3) / I1, (I3 - I1) / I2,
    /// (I1 - I2) / I3]` of the principal moments `I1, I2, I3`.
    gyro: Vector3<f64>,
    /// `R_PB / m` applied to the rotors' force in {B}: the CoG's
    /// acceleration per newton of thrust along +z of {B}, in {P}.
    a_per_thrust_P: Vector3<f64>,
    /// `diag(I1, I2, I3)^-1 R_PB`: angular acceleration in {P} per moment
    /// about C in {B}.
    alpha_per_moment: Matrix3<f64>,
}

impl PrincipalAxes {
    /// The principal axes of `I_C_B`, right-handed and ordered and signed to
    /// lie closest to the body axes. A tensor whose products of inertia are
    /// rounding residue keeps {P} = {B} exactly.
    fn new(mass: &MassProperties) -> Self {
        let I_C = &mass.I_C_B;
        let largest_product = I_C[(0, 1)].abs().max(I_C[(0, 2)].abs()).max(I_C[(1, 2)].abs());
        let R_BP = if largest_product <= PRODUCT_ROUNDING * I_C.diagonal().amax() {
            Matrix3::identity()
        } else {
            closest_to_body_axes(SymmetricEigen::new(*I_C).eigenvectors)
        };
        // The model's {P} is the quaternion's (orthonormal to rounding), and
        // its moments are those of I_C in that frame: the off-diagonal
        // remainder is rounding (~1e-16 of the moments).
        let q_BP = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(R_BP));
        let R_BP = q_BP.to_rotation_matrix().into_inner();
        let I_P = R_BP.transpose() * I_C * R_BP;
        let (i1, i2, i3) = (I_P[(0, 0)], I_P[(1, 1)], I_P[(2, 2)]);
        let inv = Matrix3::from_diagonal(&Vector3::new(1.0 / i1, 1.0 / i2, 1.0 / i3));
        Self {
            q_BP,
            R_BP,
            gyro: Vector3::new((i2 - i3) / i1, (i3 - i1) / i2, (i1 - i2) / i3),
            a_per_thrust_P: R_BP.row(2).transpose() / mass.mass,
            alpha_per_moment: inv * R_BP.transpose(),
        }
    }
}

/// The closed-form model. Build it with [`EquationModel::new`]; afterwards
/// nothing can fail.
#[derive(Debug, Clone)]
pub struct EquationModel {
    mass: MassProperties,
    /// Propeller joints `J_i` from O, in {B}.
    p_OJ_B: [Vector3<f64>; MOTOR_COUNT],
    reaction_sign: [f64; MOTOR_COUNT],
    options: EquationOptions,
    /// Inverse of the rigid-body mass matrix about O (constant in {B}).
    M_inv: Matrix6<f64>,
    principal: PrincipalAxes,
    state: RigidState,
    /// The motors' lag, when the vehicle's motors lag.
    lag: Option<Lag>,
    /// The air's loads, when the vehicle has drag.
    air: Option<Air>,
    /// The vehicle it flies: what a payload change swaps the payload of.
    vehicle: Box<Vehicle>,
}

/// First-order motor lag (docs/model.md section 8), in closed form: over an
/// interval of constant command `C` the loads are exactly
/// `L(t) = C + (L0 - C) exp(-t / tau)` (thrust and reaction torque are
/// affine in the voltage, so they lag as it does). `loads` is `None` until
/// the first command, which the motors start at (as at t = 0, or after a
/// `set_state`).
#[derive(Debug, Clone, Copy)]
struct Lag {
    tau: f64,
    loads: Option<MotorLoads>,
}

impl Lag {
    /// The loads `t` seconds into an interval of `command` that started at
    /// `start`.
    #[inline]
    fn at(&self, start: &MotorLoads, command: &MotorLoads, t: f64) -> MotorLoads {
        let k = (-t / self.tau).exp();
        MotorLoads {
            thrust: std::array::from_fn(|i| command.thrust[i] + (start.thrust[i] - command.thrust[i]) * k),
            reaction: std::array::from_fn(|i| {
                command.reaction[i] + (start.reaction[i] - command.reaction[i]) * k
            }),
        }
    }
}

/// Rotor and body drag (docs/model.md section 8) as the model evaluates
/// them at every RK4 stage, in closed form in {B}: the airspeed of a point
/// X fixed to the body is `v_X = R_GB^T (v_GC_G - wind_G) + w x p_CX`, the
/// rotor plane is the x-y plane of {B} (so `v_perp` is `v`'s x and y), and
/// each force's moment about the CoG C is `p_CX x f`.
#[derive(Debug, Clone, Copy)]
struct Air {
    /// Rotor drag `k_r`, s/m (0: none).
    rotor_drag: f64,
    /// Each propeller joint J_i from the CoG C, in {B}.
    p_CJ_B: [Vector3<f64>; MOTOR_COUNT],
    /// `rho Cd A / 2` per axis of {B}, kg/m (zero: no body drag).
    half_rho_drag_area: Vector3<f64>,
    /// The centre of pressure Cp from the CoG C, in {B}.
    p_CCp_B: Vector3<f64>,
}

impl Air {
    fn of(vehicle: &Vehicle, mass: &MassProperties, rotors: &[Rotor; MOTOR_COUNT]) -> Option<Self> {
        vehicle.aero().map(|a| Self {
            rotor_drag: a.rotor_drag,
            p_CJ_B: rotors.map(|r| r.p_OJ_B - mass.p_OC_B),
            half_rho_drag_area: a.half_rho_drag_area(),
            p_CCp_B: a.p_OCp_B - mass.p_OC_B,
        })
    }

    /// The air's force and its moment about the CoG, both in {B}, for the
    /// CoG's airspeed `v_C_B` and the body rates `w_B`, under `thrust`.
    #[inline]
    fn wrench(
        &self,
        v_C_B: &Vector3<f64>,
        w_B: &Vector3<f64>,
        thrust: &[f64; MOTOR_COUNT],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (mut f_B, mut tau_C_B) = (Vector3::zeros(), Vector3::zeros());
        if self.rotor_drag > 0.0 {
            for (r, &F) in self.p_CJ_B.iter().zip(thrust) {
                let v = v_C_B + w_B.cross(r);
                let f = Vector3::new(v.x, v.y, 0.0) * (-self.rotor_drag * F);
                f_B += f;
                tau_C_B += r.cross(&f);
            }
        }
        if self.half_rho_drag_area != Vector3::zeros() {
            let r = &self.p_CCp_B;
            let v = v_C_B + w_B.cross(r);
            let f = -self.half_rho_drag_area.component_mul(&v.abs().component_mul(&v));
            f_B += f;
            tau_C_B += r.cross(&f);
        }
        (f_B, tau_C_B)
    }
}

impl EquationModel {
    /// The model of `vehicle` (its payload included), level at rest at the
    /// origin.
    pub fn new(vehicle: &Vehicle, options: EquationOptions) -> Self {
        Self::from_mass_properties(vehicle, vehicle.mass_properties(), vehicle.rotors(), options)
            .expect("a validated vehicle has a positive-definite mass matrix")
    }

    /// The model of `vehicle` integrated with the given mass properties and
    /// rotors instead of its own. `None` when the mass matrix is not
    /// positive definite. This is how deliberately wrong variants (dropped
    /// inertia terms, moved joints) are built for the mutation tests.
    pub fn from_mass_properties(
        vehicle: &Vehicle,
        mass: MassProperties,
        rotors: &[Rotor; MOTOR_COUNT],
        options: EquationOptions,
    ) -> Option<Self> {
        let M = mass_matrix(&mass);
        let M_inv = M.cholesky()?.inverse();
        // The principal moments must be positive (Euler's equations divide by them).
        mass.I_C_B.cholesky()?;
        let principal = PrincipalAxes::new(&mass);
        Some(Self {
            mass,
            p_OJ_B: rotors.map(|r| r.p_OJ_B),
            reaction_sign: rotors.map(|r| r.reaction_sign),
            options,
            M_inv,
            principal,
            state: rigid_from_body(&mass.p_OC_B, &principal, &BodyState::at_rest_level()),
            lag: vehicle.motor_time_constant().map(|tau| Lag { tau, loads: None }),
            air: Air::of(vehicle, &mass, rotors),
            vehicle: Box::new(vehicle.clone()),
        })
    }

    /// Takes the motors' state from `other` (a model rebuilt at a payload
    /// change keeps its motors where they were).
    pub fn carry_motors_from(&mut self, other: &EquationModel) {
        if self.lag.is_some() {
            self.lag = other.lag;
        }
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
    #[inline]
    pub fn rotor_wrench(&self, loads: &MotorLoads) -> Wrench {
        // Thrust is along +z of {B}: p_OJ x [0, 0, F] = [p_y F, -p_x F, 0],
        // written out (the compiler may not drop the products with zero).
        let (mut f_z, mut tau_x, mut tau_y, mut tau_z) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..MOTOR_COUNT {
            let (p, f) = (&self.p_OJ_B[i], loads.thrust[i]);
            f_z += f;
            tau_x += p.y * f;
            tau_y -= p.x * f;
            tau_z += self.reaction_sign[i] * loads.reaction[i];
        }
        Wrench { f_B: Vector3::new(0.0, 0.0, f_z), tau_O_B: Vector3::new(tau_x, tau_y, tau_z) }
    }

    /// Gravity's force and moment about O, in {B}, at orientation `R_GB`.
    pub fn gravity_wrench(&self, R_GB: &Matrix3<f64>) -> Wrench {
        // R_GB^T [0, 0, -m g]: minus m g times the third row of R_GB.
        let f_B = R_GB.row(2).transpose() * (-self.mass.mass * self.options.gravity);
        Wrench { f_B, tau_O_B: self.mass.p_OC_B.cross(&f_B) }
    }

    /// The body accelerations under `loads`, from the integrated (CoG) form.
    pub fn accelerations(&self, state: &BodyState, loads: &MotorLoads) -> Accelerations {
        let x = self.rigid_from_body(state);
        let d = self.derivative(&x, loads);
        let w = &state.w_GB_B;
        let wdot_GB_B = self.principal.R_BP * d.w_GB_P;
        // d/dt (R_GB^T v_GC_G) = R_GB^T a_C_G - w x v_GC_B, and
        // v_GO_B = v_GC_B - w x r_G with r_G fixed in {B}.
        let v_GC_B = state.q_GB.inverse_transform_vector(&x.v_GC_G);
        let vdot_GC_B = state.q_GB.inverse_transform_vector(&d.v_GC_G) - w.cross(&v_GC_B);
        Accelerations { vdot_GO_B: vdot_GC_B - wdot_GB_B.cross(&self.mass.p_OC_B), wdot_GB_B }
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
    /// constant in {B}, hence in {P}.
    #[inline]
    fn rotor_acceleration(&self, loads: &MotorLoads) -> RotorAcceleration {
        let w = self.rotor_wrench(loads);
        // tau_C = tau_O - r_G x [0, 0, F_z].
        let (r_G, f_z) = (&self.mass.p_OC_B, w.f_B.z);
        let tau_C_B = Vector3::new(w.tau_O_B.x - r_G.y * f_z, w.tau_O_B.y + r_G.x * f_z, w.tau_O_B.z);
        let p = &self.principal;
        RotorAcceleration { a_C_P: p.a_per_thrust_P * f_z, alpha_P: p.alpha_per_moment * tau_C_B }
    }

    /// The right-hand side of the equations of motion, in still air.
    #[inline]
    pub fn derivative(&self, x: &RigidState, loads: &MotorLoads) -> RigidStateDot {
        self.derivative_in(x, loads, &self.rotor_acceleration(loads), &Vector3::zeros())
    }

    /// The air's share of the motion at the stage state `x` in `wind_G`:
    /// the CoG's acceleration and the angular acceleration (in {P}) from the
    /// drag's force and its moment about the CoG.
    #[inline]
    fn air_acceleration(
        &self,
        air: &Air,
        x: &RigidState,
        thrust: &[f64; MOTOR_COUNT],
        wind_G: &Vector3<f64>,
    ) -> RotorAcceleration {
        let p = &self.principal;
        // {B} in {G} at the stage, the quaternion as the stage has it.
        let q_GB = x.q_GP * p.q_BP.conjugate().into_inner();
        let v_C_B = rotate(&q_GB.conjugate(), &(x.v_GC_G - wind_G));
        let w_B = p.R_BP * x.w_GB_P;
        let (f_B, tau_C_B) = air.wrench(&v_C_B, &w_B, thrust);
        RotorAcceleration {
            a_C_P: p.R_BP.transpose() * f_B / self.mass.mass,
            alpha_P: p.alpha_per_moment * tau_C_B,
        }
    }

    /// The right-hand side at `x` under `loads` (whose rotor share is
    /// `rotors`) in `wind_G`: the air's share added when the vehicle has
    /// drag, else exactly [`EquationModel::derivative_with`].
    #[inline]
    fn derivative_in(
        &self,
        x: &RigidState,
        loads: &MotorLoads,
        rotors: &RotorAcceleration,
        wind_G: &Vector3<f64>,
    ) -> RigidStateDot {
        match &self.air {
            None => self.derivative_with(x, rotors),
            Some(air) => {
                let a = self.air_acceleration(air, x, &loads.thrust, wind_G);
                let total =
                    RotorAcceleration { a_C_P: rotors.a_C_P + a.a_C_P, alpha_P: rotors.alpha_P + a.alpha_P };
                self.derivative_with(x, &total)
            }
        }
    }

    /// The right-hand side, in the form integrated: Newton-Euler about the
    /// CoG, whose state is integrated directly (O is derived at the
    /// boundary), translation in {G} and rotation in the principal axes {P}
    /// (Euler's equations). Equivalent to the Fossen form about O (the tests
    /// assert agreement to 1e-12) but without the 6x6 solve, the transfer
    /// terms or a 3x3 inertia product:
    ///
    /// ```text
    /// p_C' = v_C,   v_C' = R_GP a_C_P + [0, 0, -g]          (in {G})
    /// w1' = alpha1 + (I2 - I3) / I1 w2 w3, and cyclically   (in {P})
    /// ```
    #[inline]
    fn derivative_with(&self, x: &RigidState, rotors: &RotorAcceleration) -> RigidStateDot {
        // Inside an RK4 step |q| differs from 1 by O(h^5); the rotation is
        // taken from q as it is, consistently for every stage.
        let w = &x.w_GB_P;
        let k = &self.principal.gyro;
        let mut a_C_G = rotate(&x.q_GP, &rotors.a_C_P);
        a_C_G.z -= self.options.gravity;
        RigidStateDot {
            p_GC_G: x.v_GC_G,
            q_GP: quaternion_rate(&x.q_GP, w),
            v_GC_G: a_C_G,
            w_GB_P: rotors.alpha_P + Vector3::new(k.x * w.y * w.z, k.y * w.z * w.x, k.z * w.x * w.y),
        }
    }

    /// One classical RK4 step of length `h` in `wind_G` under loads that
    /// vary over it: `start`, `mid` and `end` are the loads at its start,
    /// middle and end (the motor lag's exact values there; all three the
    /// command without lag). The air's loads are evaluated at each stage.
    #[inline]
    fn rk4_step_varying(
        &self,
        x: &RigidState,
        [start, mid, end]: [&MotorLoads; 3],
        wind_G: &Vector3<f64>,
        h: f64,
    ) -> RigidState {
        let (a0, a1, a2) =
            (self.rotor_acceleration(start), self.rotor_acceleration(mid), self.rotor_acceleration(end));
        let k1 = self.derivative_in(x, start, &a0, wind_G);
        let k2 = self.derivative_in(&x.add_scaled(&k1, h / 2.0), mid, &a1, wind_G);
        let k3 = self.derivative_in(&x.add_scaled(&k2, h / 2.0), mid, &a1, wind_G);
        let k4 = self.derivative_in(&x.add_scaled(&k3, h), end, &a2, wind_G);
        x.add_scaled(&k1.rk4_combination(&k2, &k3, &k4), h / 6.0).normalized()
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
        rigid_from_body(&self.mass.p_OC_B, &self.principal, state)
    }

    /// The state of O for an integration state (of the CoG). The quaternion
    /// is taken as unit (as it is between steps): normalise first otherwise.
    #[inline]
    pub fn body_from_rigid(&self, x: &RigidState) -> BodyState {
        let r_G = &self.mass.p_OC_B;
        let p = &self.principal;
        let q_GB = UnitQuaternion::new_unchecked(x.q_GP * p.q_BP.conjugate().into_inner());
        let w_GB_B = p.R_BP * x.w_GB_P;
        BodyState {
            p_GO_G: x.p_GC_G - q_GB * r_G,
            q_GB,
            v_GO_B: q_GB.inverse_transform_vector(&x.v_GC_G) - w_GB_B.cross(r_G),
            w_GB_B,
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

/// `R(q) v` for a quaternion of (near) unit norm, without building the
/// matrix: `v + 2 w (u x v) + 2 u x (u x v)` with `u` the vector part.
#[inline]
fn rotate(q: &Quaternion<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let u = Vector3::new(q.i, q.j, q.k);
    let t = u.cross(v) * 2.0;
    v + t * q.w + u.cross(&t)
}

/// The CoG's state for the state of O: `p_GC = p_GO + R r_G`,
/// `v_GC_G = R (v_GO_B + w x r_G)`, attitude and rates in {P}.
fn rigid_from_body(r_G: &Vector3<f64>, principal: &PrincipalAxes, s: &BodyState) -> RigidState {
    RigidState {
        p_GC_G: s.p_GO_G + s.q_GB * r_G,
        q_GP: *(s.q_GB * principal.q_BP).quaternion(),
        v_GC_G: s.q_GB * (s.v_GO_B + s.w_GB_B.cross(r_G)),
        w_GB_P: principal.R_BP.transpose() * s.w_GB_B,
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
        // The motors start again from the next command.
        if let Some(lag) = &mut self.lag {
            lag.loads = None;
        }
    }

    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        self.lag.and_then(|l| l.loads).unwrap_or(*command)
    }

    fn state(&self) -> BodyState {
        self.body_from_rigid(&self.state)
    }

    fn advance(&mut self, input: &Input, dt: f64) {
        let n = self.options.rk4_steps.get();
        let h = dt / f64::from(n);
        let command = &input.command;
        match self.lag {
            None if self.air.is_none() => {
                for _ in 0..n {
                    self.state = self.rk4_step(&self.state, command, h);
                }
            }
            None => {
                for _ in 0..n {
                    self.state = self.rk4_step_varying(&self.state, [command; 3], &input.wind_G, h);
                }
            }
            Some(lag) => {
                let start = lag.loads.unwrap_or(*command);
                for j in 0..n {
                    let t = f64::from(j) * h;
                    let (a, b, c) = (
                        lag.at(&start, command, t),
                        lag.at(&start, command, t + h / 2.0),
                        lag.at(&start, command, t + h),
                    );
                    self.state = self.rk4_step_varying(&self.state, [&a, &b, &c], &input.wind_G, h);
                }
                self.lag = Some(Lag { loads: Some(lag.at(&start, command, dt)), ..lag });
            }
        }
    }
}

/// The model is rebuilt for the vehicle with (or without) the payload: new
/// mass properties and principal axes.
impl VehiclePlant for EquationModel {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    fn carry(&mut self, vehicle: &Vehicle, state: &BodyState) {
        let lag = self.lag;
        *self = Self::new(vehicle, self.options);
        self.state = self.rigid_from_body(state);
        // The motors carry on as they were.
        self.lag = lag;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use quadcog_vehicle::Payload;

    /// Rounding of the eigen-decomposition and of the quaternion round
    /// trip, relative to the largest principal moment: a few ulps.
    const PRINCIPAL_RELATIVE: f64 = 1e-14;

    proptest! {
        /// {P} is a right-handed orthonormal frame in which the inertia
        /// about the CoG is diagonal, for payloads anywhere.
        #[test]
        fn principal_axes_diagonalise_the_inertia(
            mass in 0.01f64..0.8, x in -0.2f64..0.2, y in -0.2f64..0.2, z in -0.25f64..0.1,
        ) {
            let payload = Payload::new(mass, Vector3::new(x, y, z)).unwrap();
            let mp = Vehicle::paper().with_payload(&payload).mass_properties();
            let p = PrincipalAxes::new(&mp);
            let R = &p.R_BP;
            prop_assert!((R.transpose() * R - Matrix3::identity()).amax() < PRINCIPAL_RELATIVE);
            prop_assert!((R.determinant() - 1.0).abs() < PRINCIPAL_RELATIVE);
            let I_P = R.transpose() * mp.I_C_B * R;
            let scale = I_P.amax();
            for (i, j) in [(0, 1), (0, 2), (1, 2)] {
                prop_assert!(I_P[(i, j)].abs() < PRINCIPAL_RELATIVE * scale, "I_P = {I_P}");
            }
            // Euler's coefficients from the moments in that frame.
            let (i1, i2, i3) = (I_P[(0, 0)], I_P[(1, 1)], I_P[(2, 2)]);
            prop_assert!((p.gyro.x - (i2 - i3) / i1).abs() < PRINCIPAL_RELATIVE * (1.0 + p.gyro.x.abs()));
        }
    }

    /// Without products of inertia {P} is {B} exactly (no rounding added).
    #[test]
    fn diagonal_inertia_keeps_the_body_axes() {
        let mp = Vehicle::paper().mass_properties();
        let p = PrincipalAxes::new(&mp);
        assert_eq!(p.R_BP, Matrix3::identity());
        assert_eq!(p.q_BP, UnitQuaternion::identity());
    }
}
