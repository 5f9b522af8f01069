//! The closed-form Newton-Euler model of the quadrotor, written about the
//! body origin O with the centre of gravity C offset by `r_G = p_OC_B`.
//!
//! # Derivation
//!
//! Let `v = v_GO_B` be the velocity of O and `w = w_GB_B` the angular velocity,
//! both expressed in {B}, and `v'`, `w'` their derivatives taken in {B}. The
//! velocity of C is `v + w x r_G`, so the inertial acceleration of C,
//! expressed in {B}, is
//!
//! ```text
//! a_C = v' + w x v + w' x r_G + w x (w x r_G).
//! ```
//!
//! Newton's law for the whole body, `m a_C = F`, gives the translational rows.
//! The angular momentum about the moving point O is
//! `H_O = I_O w + m r_G x v`; its rate in {G} is `tau_O - v_O x m v_C`
//! (moment about a moving point), which expands to the rotational rows. With
//! `S(a) b = a x b`, the rigid-body equations take Fossen's marine-craft form
//! that the paper follows (its eq. 14, here with products of inertia):
//!
//! ```text
//! M nu' + C(nu) nu = tau_gravity + tau_rotors,   nu = [v; w]
//!
//! M = [ m E        -m S(r_G) ]       C(nu) nu = [ m (w x v) + m w x (w x r_G)   ]
//!     [ m S(r_G)    I_O      ]                  [ w x (I_O w) + m r_G x (w x v) ]
//! ```
//!
//! `I_O` is the **full** inertia tensor about O (a payload off the axes makes
//! products of inertia), `M` is symmetric positive definite and constant in
//! {B}, so its inverse is computed once when the model is built.
//!
//! Loads, expressed in {B} and taken about O:
//! - gravity acts at C: `f_g = R_GB^T [0, 0, -m g]`, moment `r_G x f_g`;
//! - thrust `F_i` acts along +z of {B} at the propeller joint `J_i`:
//!   force `[0, 0, F_i]`, moment `p_OJ_i x [0, 0, F_i]`;
//! - the reaction torque `M_i` acts about +z of {B} with the rotor's sign.
//!
//! Kinematics: `p_GO' = R_GB v` and `q_GB' = q_GB (0, w) / 2` (unit quaternion,
//! singularity-free); Z-Y-X Euler angles are only computed for reporting.
//! `docs/paper-errata.md` lists where the paper's printed equations differ
//! from these.
//!
//! # The integrated form
//!
//! The same equations, written about the CoG C, are what is integrated: the
//! state is that of C (position and velocity in {G}), the attitude of the
//! principal axes {P} of `I_C` (fixed to {B}, `R_GP = R_GB R_BP`) and the
//! body rates in {P}:
//!
//! ```text
//! p_C' = v_C,   v_C' = R_GP (F_P / m) + [0, 0, -g]          (in {G})
//! I1 w1' = tau_C1 + (I2 - I3) w2 w3, and cyclically         (in {P})
//! ```
//!
//! with `tau_C` the rotor moments about C (gravity has none there). The rotor
//! terms are constant in {B} (hence in {P}) while the loads are held, so
//! they are computed once per step; no 6x6 solve, no transfer terms and no
//! 3x3 inertia products are needed, and the velocity needs no `w x v` term.
//! The state of O in {B} is converted at the boundary (`q_GB = q_GP q_BP^-1`,
//! `w_B = R_BP w_P`, `p_GO = p_GC - R_GB r_G`,
//! `v_GO_B = R_GB^T v_GC_G - w x r_G`). {P} is ordered and signed to lie
//! closest to {B}; an `I_C` whose products of inertia are rounding residue
//! (parts centred on the axes) keeps {P} = {B} exactly. `EquationModel::accelerations_fossen` keeps the Fossen form
//! above; the tests assert both agree to 1e-12, and agree with a third,
//! independently written CoG formulation.
//!
//! # Integration
//!
//! `Plant::advance` of [`EquationModel`] takes `rk4_steps` classical fourth-order
//! Runge-Kutta steps over one controller interval (loads held constant), and
//! renormalises the quaternion after each step. The tests bound its error
//! against an adaptive Dormand-Prince 8(5,3) reference.
//!
//! ```
//! use quadcog_equations::{EquationModel, EquationOptions};
//! use quadcog_plant::{Input, MotorLoads, Plant};
//! use quadcog_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! let mut model = EquationModel::new(&vehicle, EquationOptions::default());
//! let hover = model.hover_trim(vehicle.actuator()).unwrap();
//! for _ in 0..1000 {
//!     model.advance(&Input::still_air(hover), 1e-3);
//! }
//! assert!(model.state().p_GO_G.norm() < 1e-9); // one second of still hover
//! ```
#![allow(non_snake_case)]

mod model;
mod registration;
mod rigid;

pub use model::{Accelerations, EquationModel, EquationOptions, Wrench};
pub use registration::{Equations, MAX_RK4_STEPS};
pub use rigid::{RigidState, RigidStateDot};
