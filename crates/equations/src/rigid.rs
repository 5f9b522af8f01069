//! The integration state: named fields, and the few vector-space operations
//! RK4 needs. Both types are `repr(C)` plain data (`bytemuck::Pod`), so the
//! operations run over the 13 scalars as one array, which the compiler
//! vectorises; the fields keep the physics readable.

use nalgebra::{Quaternion, Vector3};

/// State integrated by the equation model: that of the CoG C, with the
/// attitude and the body rates taken in the principal axes {P} of the
/// inertia about C (the equations are simplest there; {P} is fixed to {B}
/// with its origin at C). The model converts to and from the state of O in
/// {B} at its boundary. The quaternion is not forced to unit norm inside an
/// RK4 step; [`RigidState::normalized`] restores it.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct RigidState {
    /// Position of the CoG C in {G}, m.
    pub p_GC_G: Vector3<f64>,
    /// Orientation of {P} in {G} (unit norm between steps).
    pub q_GP: Quaternion<f64>,
    /// Velocity of C in {G}, expressed in {G}, m/s.
    pub v_GC_G: Vector3<f64>,
    /// Angular velocity of {B} (and of {P}, fixed to it) in {G}, expressed
    /// in {P}, rad/s.
    pub w_GB_P: Vector3<f64>,
}

/// Time derivative of a [`RigidState`]: `p' = v`, the inertial
/// acceleration of C in {G}, the quaternion rate and the derivative of the
/// {P} components of the angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct RigidStateDot {
    /// `d/dt p_GC_G`, m/s.
    pub p_GC_G: Vector3<f64>,
    /// `d/dt q_GP`, 1/s.
    pub q_GP: Quaternion<f64>,
    /// `d/dt v_GC_G`, m/s^2.
    pub v_GC_G: Vector3<f64>,
    /// `d/dt w_GB_P` (components in {P}), rad/s^2.
    pub w_GB_P: Vector3<f64>,
}

/// Largest `| |q|^2 - 1 |` renormalised by one Newton step. The step's
/// error is `3 d^2 / 8`: below 4e-17, under the rounding of the division,
/// for `d <= 1e-8`. An RK4 step at 1 ms leaves `d ~ 1e-15`.
const NEWTON_NORMALISATION_MAX: f64 = 1e-8;

/// Number of scalars in [`RigidState::to_array`].
pub const RIGID_STATE_LEN: usize = 13;

impl RigidState {
    /// `self + h * d`.
    #[inline]
    pub fn add_scaled(&self, d: &RigidStateDot, h: f64) -> Self {
        let (x, d) = (self.as_array(), d.as_array());
        bytemuck::cast(std::array::from_fn::<f64, RIGID_STATE_LEN, _>(|i| x[i] + d[i] * h))
    }

    /// The 13 scalars in the order of [`RigidState::to_array`].
    #[inline]
    fn as_array(&self) -> &[f64; RIGID_STATE_LEN] {
        bytemuck::cast_ref(self)
    }

    /// The same state with a unit quaternion.
    ///
    /// After an RK4 step `|q|^2 = 1 + d` with `d` of the order of the local
    /// error (1e-15 at 1 ms): one Newton step for `1 / sqrt(|q|^2)`,
    /// `(3 - |q|^2) / 2`, is then exact to `d^2` and needs neither the square
    /// root nor the division, which sat on the step's critical path. Far
    /// from unit norm (`|d| > 1e-8`) the exact division is used.
    #[inline]
    pub fn normalized(&self) -> Self {
        let n2 = self.q_GP.norm_squared();
        let scale =
            if (n2 - 1.0).abs() <= NEWTON_NORMALISATION_MAX { 1.5 - 0.5 * n2 } else { 1.0 / n2.sqrt() };
        Self { q_GP: self.q_GP * scale, ..*self }
    }

    /// Flattens to `[p_GC_G, q_GP (i, j, k, w), v_GC_G, w_GB_P]` (the
    /// quaternion in nalgebra's storage order, scalar part last), for
    /// generic ODE solvers.
    pub fn to_array(&self) -> [f64; RIGID_STATE_LEN] {
        *self.as_array()
    }

    /// Inverse of [`RigidState::to_array`].
    pub fn from_array(a: &[f64; RIGID_STATE_LEN]) -> Self {
        bytemuck::cast(*a)
    }
}

impl RigidStateDot {
    /// `self + 2 k2 + 2 k3 + k4`, the RK4 weights times six: one pass over
    /// the state instead of four updates.
    #[inline]
    pub fn rk4_combination(&self, k2: &Self, k3: &Self, k4: &Self) -> Self {
        let (k1, k2, k3, k4) = (self.as_array(), k2.as_array(), k3.as_array(), k4.as_array());
        bytemuck::cast(std::array::from_fn::<f64, RIGID_STATE_LEN, _>(|i| {
            k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]
        }))
    }

    /// The 13 scalars in the order of [`RigidState::to_array`].
    #[inline]
    fn as_array(&self) -> &[f64; RIGID_STATE_LEN] {
        bytemuck::cast_ref(self)
    }

    /// Flattens in the order of [`RigidState::to_array`].
    pub fn to_array(&self) -> [f64; RIGID_STATE_LEN] {
        *self.as_array()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state_with(q: Quaternion<f64>) -> RigidState {
        RigidState {
            p_GC_G: Vector3::new(1.0, 2.0, 3.0),
            q_GP: q,
            v_GC_G: Vector3::zeros(),
            w_GB_P: Vector3::x(),
        }
    }

    /// Near unit norm (what an RK4 step leaves) the Newton step restores it
    /// to rounding; far from it the exact division does.
    #[test]
    fn normalisation_is_exact_near_and_far_from_unit_norm() {
        let q = Quaternion::new(0.5, -0.5, 0.5, 0.5);
        for scale in [1.0 + 1e-15, 1.0 - 3e-12, 1.0 + 4.9e-9, 1.0 - 4.9e-9, 1.0 + 1e-8, 3.0, 1e-3] {
            let n = state_with(q * scale).normalized();
            assert!(
                (n.q_GP.norm() - 1.0).abs() < 4.0 * f64::EPSILON,
                "scale {scale}: |q| = {}",
                n.q_GP.norm()
            );
            assert!((n.q_GP - q).norm() < 4.0 * f64::EPSILON, "scale {scale}: direction changed");
            assert_eq!(n.p_GC_G, Vector3::new(1.0, 2.0, 3.0));
        }
    }

    #[test]
    fn array_round_trip_keeps_the_documented_order() {
        let x = RigidState {
            p_GC_G: Vector3::new(1.0, 2.0, 3.0),
            q_GP: Quaternion::new(4.0, 5.0, 6.0, 7.0),
            v_GC_G: Vector3::new(8.0, 9.0, 10.0),
            w_GB_P: Vector3::new(11.0, 12.0, 13.0),
        };
        let a = x.to_array();
        assert_eq!(a, [1.0, 2.0, 3.0, 5.0, 6.0, 7.0, 4.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0]);
        assert_eq!(RigidState::from_array(&a), x);
    }
}
