//! The integration state: named fields, and the few vector-space operations
//! RK4 needs.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quadcog_plant::BodyState;

/// State integrated by the equation model. The quaternion is not forced to
/// unit norm inside an RK4 step; [`RigidState::normalized`] restores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    /// Position of O in {G}, m.
    pub p_GO_G: Vector3<f64>,
    /// Orientation of {B} in {G} (unit norm between steps).
    pub q_GB: Quaternion<f64>,
    /// Velocity of O in {G}, expressed in {B}, m/s.
    pub v_GO_B: Vector3<f64>,
    /// Angular velocity of {B} in {G}, expressed in {B}, rad/s.
    pub w_GB_B: Vector3<f64>,
}

/// Time derivative of a [`RigidState`]; `v` and `w` rates are derivatives of
/// the {B} components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidStateDot {
    /// `d/dt p_GO_G`, m/s.
    pub p_GO_G: Vector3<f64>,
    /// `d/dt q_GB`, 1/s.
    pub q_GB: Quaternion<f64>,
    /// `d/dt v_GO_B` (components in {B}), m/s^2.
    pub v_GO_B: Vector3<f64>,
    /// `d/dt w_GB_B` (components in {B}), rad/s^2.
    pub w_GB_B: Vector3<f64>,
}

/// Number of scalars in [`RigidState::to_array`].
pub const RIGID_STATE_LEN: usize = 13;

impl RigidState {
    /// `self + h * d`.
    #[inline]
    pub fn add_scaled(&self, d: &RigidStateDot, h: f64) -> Self {
        Self {
            p_GO_G: self.p_GO_G + d.p_GO_G * h,
            q_GB: self.q_GB + d.q_GB * h,
            v_GO_B: self.v_GO_B + d.v_GO_B * h,
            w_GB_B: self.w_GB_B + d.w_GB_B * h,
        }
    }

    /// The same state with a unit quaternion.
    #[inline]
    pub fn normalized(&self) -> Self {
        Self { q_GB: self.q_GB.normalize(), ..*self }
    }

    /// Flattens to `[p_GO_G, q_GB (w, i, j, k), v_GO_B, w_GB_B]`, for
    /// generic ODE solvers.
    pub fn to_array(&self) -> [f64; RIGID_STATE_LEN] {
        let q = &self.q_GB;
        let (p, v, w) = (&self.p_GO_G, &self.v_GO_B, &self.w_GB_B);
        [p.x, p.y, p.z, q.w, q.i, q.j, q.k, v.x, v.y, v.z, w.x, w.y, w.z]
    }

    /// Inverse of [`RigidState::to_array`].
    pub fn from_array(a: &[f64; RIGID_STATE_LEN]) -> Self {
        Self {
            p_GO_G: Vector3::new(a[0], a[1], a[2]),
            q_GB: Quaternion::new(a[3], a[4], a[5], a[6]),
            v_GO_B: Vector3::new(a[7], a[8], a[9]),
            w_GB_B: Vector3::new(a[10], a[11], a[12]),
        }
    }
}

impl RigidStateDot {
    /// Flattens in the order of [`RigidState::to_array`].
    pub fn to_array(&self) -> [f64; RIGID_STATE_LEN] {
        RigidState { p_GO_G: self.p_GO_G, q_GB: self.q_GB, v_GO_B: self.v_GO_B, w_GB_B: self.w_GB_B }
            .to_array()
    }
}

impl From<&BodyState> for RigidState {
    fn from(s: &BodyState) -> Self {
        Self { p_GO_G: s.p_GO_G, q_GB: *s.q_GB.quaternion(), v_GO_B: s.v_GO_B, w_GB_B: s.w_GB_B }
    }
}

impl From<&RigidState> for BodyState {
    fn from(s: &RigidState) -> Self {
        Self {
            p_GO_G: s.p_GO_G,
            // Unit between steps (RK4 renormalises, states are set from unit
            // quaternions): no second normalisation.
            q_GB: UnitQuaternion::new_unchecked(s.q_GB),
            v_GO_B: s.v_GO_B,
            w_GB_B: s.w_GB_B,
        }
    }
}
