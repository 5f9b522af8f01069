//! The integration state: named fields, and the few vector-space operations
//! RK4 needs.

use nalgebra::{Quaternion, Vector3};

/// State integrated by the equation model: that of the CoG C (the
/// equations are simplest there); the model converts to and from the state
/// of O at its boundary. The quaternion is not forced to unit norm inside an
/// RK4 step; [`RigidState::normalized`] restores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    /// Position of the CoG C in {G}, m.
    pub p_GC_G: Vector3<f64>,
    /// Orientation of {B} in {G} (unit norm between steps).
    pub q_GB: Quaternion<f64>,
    /// Velocity of C in {G}, expressed in {B}, m/s.
    pub v_GC_B: Vector3<f64>,
    /// Angular velocity of {B} in {G}, expressed in {B}, rad/s.
    pub w_GB_B: Vector3<f64>,
}

/// Time derivative of a [`RigidState`]; `v` and `w` rates are derivatives of
/// the {B} components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidStateDot {
    /// `d/dt p_GC_G`, m/s.
    pub p_GC_G: Vector3<f64>,
    /// `d/dt q_GB`, 1/s.
    pub q_GB: Quaternion<f64>,
    /// `d/dt v_GC_B` (components in {B}), m/s^2.
    pub v_GC_B: Vector3<f64>,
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
            p_GC_G: self.p_GC_G + d.p_GC_G * h,
            q_GB: self.q_GB + d.q_GB * h,
            v_GC_B: self.v_GC_B + d.v_GC_B * h,
            w_GB_B: self.w_GB_B + d.w_GB_B * h,
        }
    }

    /// The same state with a unit quaternion.
    #[inline]
    pub fn normalized(&self) -> Self {
        // One division instead of four.
        Self { q_GB: self.q_GB * (1.0 / self.q_GB.norm()), ..*self }
    }

    /// Flattens to `[p_GC_G, q_GB (w, i, j, k), v_GC_B, w_GB_B]`, for
    /// generic ODE solvers.
    pub fn to_array(&self) -> [f64; RIGID_STATE_LEN] {
        let q = &self.q_GB;
        let (p, v, w) = (&self.p_GC_G, &self.v_GC_B, &self.w_GB_B);
        [p.x, p.y, p.z, q.w, q.i, q.j, q.k, v.x, v.y, v.z, w.x, w.y, w.z]
    }

    /// Inverse of [`RigidState::to_array`].
    pub fn from_array(a: &[f64; RIGID_STATE_LEN]) -> Self {
        Self {
            p_GC_G: Vector3::new(a[0], a[1], a[2]),
            q_GB: Quaternion::new(a[3], a[4], a[5], a[6]),
            v_GC_B: Vector3::new(a[7], a[8], a[9]),
            w_GB_B: Vector3::new(a[10], a[11], a[12]),
        }
    }
}

impl RigidStateDot {
    /// `self + 2 k2 + 2 k3 + k4`, the RK4 weights times six: one pass over
    /// the state instead of four updates.
    #[inline]
    pub fn rk4_combination(&self, k2: &Self, k3: &Self, k4: &Self) -> Self {
        Self {
            p_GC_G: self.p_GC_G + (k2.p_GC_G + k3.p_GC_G) * 2.0 + k4.p_GC_G,
            q_GB: self.q_GB + (k2.q_GB + k3.q_GB) * 2.0 + k4.q_GB,
            v_GC_B: self.v_GC_B + (k2.v_GC_B + k3.v_GC_B) * 2.0 + k4.v_GC_B,
            w_GB_B: self.w_GB_B + (k2.w_GB_B + k3.w_GB_B) * 2.0 + k4.w_GB_B,
        }
    }

    /// Flattens in the order of [`RigidState::to_array`].
    pub fn to_array(&self) -> [f64; RIGID_STATE_LEN] {
        RigidState { p_GC_G: self.p_GC_G, q_GB: self.q_GB, v_GC_B: self.v_GC_B, w_GB_B: self.w_GB_B }
            .to_array()
    }
}
