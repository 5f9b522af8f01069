//! The reported state of the body origin O.

use nalgebra::{UnitQuaternion, Vector3};

use crate::kinematics::{EulerAngles, EulerRates, rotation_from_euler};

/// Attitude quantities the controller senses, computed together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// Z-Y-X Euler angles.
    pub euler: EulerAngles,
    /// Their rates.
    pub rates: EulerRates,
    /// `cos(phi) cos(theta)`, the vertical component of body z.
    pub cos_phi_cos_theta: f64,
    /// Vertical velocity of O in {G}, m/s.
    pub z_dot: f64,
}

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
    /// O at the origin of {G}, level, at rest (docs/model.md section 5).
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
    #[inline]
    pub fn euler(&self) -> EulerAngles {
        let [r11, r21, r31, r32, r33] = self.rotation_entries();
        EulerAngles::from_entries(r11, r21, r31, r32, r33)
    }

    /// `[R11, R21, R31, R32, R33]` of `R_GB`, the entries the Euler angles,
    /// their rates and `z_dot` need, from the unit quaternion `(w, x, y, z)`.
    #[inline]
    fn rotation_entries(&self) -> [f64; 5] {
        let q = self.q_GB.quaternion();
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ]
    }

    /// Euler angle rates (paper eq. 8).
    pub fn euler_rates(&self) -> EulerRates {
        self.attitude().rates
    }

    /// Euler angles, their rates and `cos(phi) cos(theta)` from one rotation
    /// matrix: the rates' sines and cosines come from its entries
    /// (`sin(phi) cos(theta) = R32`, `cos(phi) cos(theta) = R33`,
    /// `sin(theta) = -R31`), so only the angles themselves need inverse
    /// trigonometry. Equal to [`crate::euler_rates_from_body_rates`] to rounding.
    #[inline]
    pub fn attitude(&self) -> Attitude {
        let [r11, r21, r31, r32, r33] = self.rotation_entries();
        let euler = EulerAngles::from_entries(r11, r21, r31, r32, r33);
        let c_theta = (r32 * r32 + r33 * r33).sqrt();
        let inv_c_theta = 1.0 / c_theta;
        let (s_phi, c_phi) = (r32 * inv_c_theta, r33 * inv_c_theta);
        let t_theta = -r31 * inv_c_theta;
        let (p, q, r) = (self.w_GB_B.x, self.w_GB_B.y, self.w_GB_B.z);
        let rates = EulerRates {
            phi_dot: p + (s_phi * q + c_phi * r) * t_theta,
            theta_dot: c_phi * q - s_phi * r,
            psi_dot: (s_phi * q + c_phi * r) * inv_c_theta,
        };
        let v = &self.v_GO_B;
        let z_dot = r31 * v.x + r32 * v.y + r33 * v.z;
        Attitude { euler, rates, cos_phi_cos_theta: r33, z_dot }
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
