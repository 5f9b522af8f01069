//! The reported state of the body origin O.

use nalgebra::{UnitQuaternion, Vector3};

use crate::kinematics::{EulerAngles, EulerRates, euler_rates_from_body_rates, rotation_from_euler};

/// State of the vehicle, always that of the body origin O (not the CoG).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Position of O in {G}, expressed in {G}, m.
    pub p_GO_G: Vector3<f64>,
    /// Orientation of {B} in {G}: maps vectors expressed in {B} to {G}.
    pub q_GB: UnitQuaternion<f64>,
    /// Velocity of O in {G}, expressed in {B} (`u, v, w`), m/s.
    pub v_GO_B: Vector3<f64>,
    /// Angular velocity of {B} in {G}, expressed in {B} (`p, q, r`), rad/s.
    pub w_GB_B: Vector3<f64>,
}

impl BodyState {
    /// O at the origin of {G}, level, at rest (`REFERENCE.md` section 5).
    pub fn at_rest_level() -> Self {
        Self {
            p_GO_G: Vector3::zeros(),
            q_GB: UnitQuaternion::identity(),
            v_GO_B: Vector3::zeros(),
            w_GB_B: Vector3::zeros(),
        }
    }

    /// A state from position, Z-Y-X Euler angles and body-frame velocities.
    pub fn from_euler(
        p_GO_G: Vector3<f64>,
        euler: EulerAngles,
        v_GO_B: Vector3<f64>,
        w_GB_B: Vector3<f64>,
    ) -> Self {
        Self { p_GO_G, q_GB: rotation_from_euler(&euler), v_GO_B, w_GB_B }
    }

    /// Z-Y-X Euler angles of {B} in {G}.
    pub fn euler(&self) -> EulerAngles {
        EulerAngles::from_rotation(self.q_GB.to_rotation_matrix().matrix())
    }

    /// Euler angle rates (paper eq. 8).
    pub fn euler_rates(&self) -> EulerRates {
        euler_rates_from_body_rates(&self.euler(), &self.w_GB_B)
    }

    /// Velocity of O in {G}, expressed in {G}, m/s.
    pub fn v_GO_G(&self) -> Vector3<f64> {
        self.q_GB * self.v_GO_B
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.p_GO_G.iter().all(|x| x.is_finite())
            && self.q_GB.coords.iter().all(|x| x.is_finite())
            && self.v_GO_B.iter().all(|x| x.is_finite())
            && self.w_GB_B.iter().all(|x| x.is_finite())
    }
}
