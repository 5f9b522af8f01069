//! The quadrotor assembled from its parts as rigid bodies in rapier
//! (`rapier3d-f64` 0.36.1), the referee that checks the equation model.
//!
//! This is the only crate of the workspace that imports rapier. It reads the
//! validated [`quadcog_vehicle::Vehicle`] and nothing of the equation model.
//!
//! # Assemblies
//!
//! - [`Assembly::Welded`]: each part (centre, two frames, four motors, four
//!   propellers, the payload point mass) is its own rapier body, welded by
//!   reduced-coordinate multibody fixed joints: centre to the root, frames,
//!   motors and payload to the centre, each propeller to its motor. The free
//!   root is an extra **massless body placed at the composite CoG**: rapier
//!   integrates a free root's origin with the velocity it treats as the
//!   root's centre-of-mass velocity, and with the root anywhere else the CoG
//!   of a spinning assembly drifts at first order (1e-5 m in 2 s with the
//!   root at O; `trap_free_root_keeps_the_cog_on_a_straight_line`).
//! - [`Assembly::Compound`]: one rapier body whose origin is O carrying
//!   every part's mass properties: parry's, from each part's colliders,
//!   summed in f64 and handed to the body as principal values and axes
//!   (rapier's own sum goes through an eigen-solver that fails on small
//!   inertias, `trap_small_inertias_are_summed_outside_rapier`); the
//!   colliders themselves are not inserted.
//!
//! Shapes are parry's: cylinders (rotated onto their {B} axis), cuboids for
//! the bricks, the hollow tube as four wall cuboids (exact), a small ball for
//! the payload. Shape-derived parts hand rapier only their mass, so parry
//! computes their inertia independently of the vehicle crate; the centre's
//! explicit (non-physical) inertia and the point payload are handed over as
//! principal values and frame in the collider's axes. Each body then
//! carries the sum of its colliders' parry mass properties, summed in f64,
//! and not the colliders (`Workaround::OwnInertiaSum`: rapier's own sum
//! fails on small inertias, and unused colliders cost every step); with
//! the colliders inserted, none is in any collision group. The multibody's
//! self-contacts are off, nothing sleeps, nothing is damped.
//!
//! # Loads and sensing
//!
//! Each engine step clears every body's force *and* torque, then applies
//! each thrust `F_i` along the current body +z at the world position of the
//! propeller joint `J_i` (on the propeller body in the welded assembly), as a
//! force plus its moment about that body's centre of mass computed from the
//! current pose, and the reaction torque about body +z. Forces are frozen in
//! world axes over the engine step (rapier's integrator), one source of the
//! first-order error.
//!
//! The reported state is that of O: rapier's `linvel` (compound) and the
//! root's generalized velocity (welded, never the stale link velocities) are
//! centre-of-mass velocities in world axes, and are converted with
//! `v_O = v_C - w x (R r_G)` and `w_B = R^T w_G`.
//!
//! # Defaults
//!
//! Semi-implicit Euler is first order. `docs/multibody.md` has the measured
//! table; in short, against the equation model over the 20 s paper scenarios
//! in closed loop, the compound assembly at 1e-4 s with 4 substeps stays
//! within 1e-5 rad, 5e-5 m in z and 6e-6 of the horizontal drift (5.6e-5
//! without payload, whose drift is only 1.6 m), for ~1.3 s of computing; the
//! welded one at 1e-4 s with 1 substep within 4e-5 rad, 2e-4 m in z, for ~3 s
//! (`docs/cross-validation.md`). More substeps would make the welded assembly ~12x
//! *less* accurate (forces frozen while the multibody Jacobians move).
//!
//! ```
//! use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
//! use quadcog_plant::{Input, MotorLoads, Plant};
//! use quadcog_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! let mut model = MultibodyModel::new(&vehicle, MultibodyOptions::new(Assembly::Compound));
//! let quarter = 1.61 * 9.81 / 4.0;
//! let hover = MotorLoads { thrust: [quarter; 4], reaction: [0.02 * quarter; 4] };
//! model.advance(&Input::still_air(hover), 1e-3);
//! // The unloaded CoG sits 0.15 mm above O on the z axis: a level hover.
//! assert!(model.state().p_GO_G.norm() < 1e-12);
//! ```
#![allow(non_snake_case)]

mod compound;
mod convert;
mod layout;
mod loads;
mod model;
mod options;
mod parts;
mod registration;
mod welded;
mod world;

pub use model::MultibodyModel;
pub use options::{
    Assembly, DEFAULT_COMPOUND_DT, DEFAULT_COMPOUND_SUBSTEPS, DEFAULT_WELDED_DT, EngineFault,
    MultibodyOptions, Workaround,
};
pub use registration::{COMPOUND_TOLERANCE, MAX_SUBSTEPS, MIN_ENGINE_DT, Rapier, WELDED_TOLERANCE};
