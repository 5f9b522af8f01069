//! Z-Y-X Euler angles and Euler rates (docs/model.md section 1, paper eqs. 6
//! and 8).
//!
//! `R_GB = Rz(psi) Ry(theta) Rx(phi)`; the Euler rates follow from the body
//! rates by `[phi', theta', psi'] = Q(phi, theta) [p, q, r]`.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Wraps an angle to (-pi, pi]: the yaw error of the controller and the yaw
/// difference of two trajectories.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let w = a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor();
    if w <= -PI { w + 2.0 * PI } else { w }
}

/// Z-Y-X Euler angles of {B} in {G}, rad.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerAngles {
    /// Roll about x of {B}, rad, in (-pi, pi].
    pub phi: f64,
    /// Pitch, rad, in [-pi/2, pi/2].
    pub theta: f64,
    /// Yaw about z of {G}, rad, in (-pi, pi].
    pub psi: f64,
}

/// Time derivatives of the Z-Y-X Euler angles, rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerRates {
    /// Roll rate, rad/s.
    pub phi_dot: f64,
    /// Pitch rate, rad/s.
    pub theta_dot: f64,
    /// Yaw rate, rad/s.
    pub psi_dot: f64,
}

impl EulerAngles {
    /// Extracts the angles from `R_GB` (paper eq. 6): `theta = -asin(R31)`,
    /// `phi = atan2(R32, R33)`, `psi = atan2(R21, R11)`.
    ///
    /// Uses the `libm` crate's functions: deterministic across platforms
    /// (no dependence on the system's libm), and about three times cheaper
    /// than glibc's `atan2` wrapper, which dominated the controller's cost.
    pub fn from_rotation(R_GB: &Matrix3<f64>) -> Self {
        Self::from_entries(R_GB[(0, 0)], R_GB[(1, 0)], R_GB[(2, 0)], R_GB[(2, 1)], R_GB[(2, 2)])
    }

    /// [`EulerAngles::from_rotation`] from the five entries of `R_GB` it
    /// reads: `R11, R21, R31, R32, R33`.
    #[inline]
    pub(crate) fn from_entries(r11: f64, r21: f64, r31: f64, r32: f64, r33: f64) -> Self {
        Self {
            phi: libm::atan2(r32, r33),
            theta: libm::asin((-r31).clamp(-1.0, 1.0)),
            psi: libm::atan2(r21, r11),
        }
    }
}

/// `R_GB = Rz(psi) Ry(theta) Rx(phi)` as a unit quaternion.
pub fn rotation_from_euler(e: &EulerAngles) -> UnitQuaternion<f64> {
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), e.psi);
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), e.theta);
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), e.phi);
    UnitQuaternion::from_rotation_matrix(&(rz * ry * rx))
}

/// Euler rates from the body rates `w_GB_B = [p, q, r]` (paper eq. 8).
/// Singular at `theta = +-pi/2`, where the Z-Y-X angles are undefined.
pub fn euler_rates_from_body_rates(e: &EulerAngles, w_GB_B: &Vector3<f64>) -> EulerRates {
    let (s_phi, c_phi) = e.phi.sin_cos();
    let (s_theta, c_theta) = e.theta.sin_cos();
    let (p, q, r) = (w_GB_B.x, w_GB_B.y, w_GB_B.z);
    let t_theta = s_theta / c_theta;
    EulerRates {
        phi_dot: p + s_phi * t_theta * q + c_phi * t_theta * r,
        theta_dot: c_phi * q - s_phi * r,
        psi_dot: (s_phi * q + c_phi * r) / c_theta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Rounding of `a - 2 pi k` for |a| <= 100: a few ulps of 100.
    const WRAP_RESIDUAL: f64 = 1e-12;

    proptest! {
        /// The wrapped angle lies in (-pi, pi] and differs from the input by
        /// a whole number of turns (the residual's absolute value: a wrong
        /// implementation can err in either direction).
        #[test]
        fn wrap_angle_lands_in_half_open_interval(a in -100.0f64..100.0) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI && w <= PI);
            let turns = (a - w) / (2.0 * PI);
            prop_assert!((turns.round() - turns).abs() * 2.0 * PI < WRAP_RESIDUAL, "{a} -> {w}");
        }
    }

    #[test]
    fn pi_wraps_to_plus_pi() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < WRAP_RESIDUAL);
    }

    proptest! {
        /// The explicit Z-Y-X composition agrees with nalgebra's roll-pitch-yaw
        /// convention, and extraction inverts it away from the singularity.
        #[test]
        fn euler_round_trip(phi in -3.1f64..3.1, theta in -1.5f64..1.5, psi in -3.1f64..3.1) {
            /// Two compositions of three rotations: a few ulps, rad.
            const COMPOSITION_RAD: f64 = 1e-12;
            /// Extraction by asin/atan2 up to |theta| = 1.5, where asin's slope
            /// 1/cos(theta) ~ 14 amplifies the rounding of the matrix entries: well
            /// below 1e-12 in practice; 1e-9 leaves room near the edge, rad.
            const EXTRACTION_RAD: f64 = 1e-9;
            let e = EulerAngles { phi, theta, psi };
            let q = rotation_from_euler(&e);
            let q_na = UnitQuaternion::from_euler_angles(phi, theta, psi);
            prop_assert!(q.angle_to(&q_na) < COMPOSITION_RAD);
            let back = EulerAngles::from_rotation(q.to_rotation_matrix().matrix());
            prop_assert!((back.phi - phi).abs() < EXTRACTION_RAD);
            prop_assert!((back.theta - theta).abs() < EXTRACTION_RAD);
            prop_assert!((back.psi - psi).abs() < EXTRACTION_RAD);
        }

        /// Q(phi, theta) agrees with a finite difference of the Euler angles
        /// along a short rotation at constant body rate.
        #[test]
        fn euler_rates_match_finite_difference(
            phi in -1.0f64..1.0, theta in -1.0f64..1.0, psi in -3.0f64..3.0,
            p in -2.0f64..2.0, q in -2.0f64..2.0, r in -2.0f64..2.0,
        ) {
            /// A central difference's error: truncation ~h^2 |third derivative|
            /// plus rounding ~1e-16/h; both far below this here.
            const CENTRAL_DIFFERENCE: f64 = 1e-7;
            let e = EulerAngles { phi, theta, psi };
            let w = Vector3::new(p, q, r);
            let h = 1e-6;
            let R0 = rotation_from_euler(&e);
            let plus = R0 * UnitQuaternion::from_scaled_axis(w * h);
            let minus = R0 * UnitQuaternion::from_scaled_axis(-w * h);
            let ep = EulerAngles::from_rotation(plus.to_rotation_matrix().matrix());
            let em = EulerAngles::from_rotation(minus.to_rotation_matrix().matrix());
            let rates = euler_rates_from_body_rates(&e, &w);
            prop_assert!(((ep.phi - em.phi) / (2.0 * h) - rates.phi_dot).abs() < CENTRAL_DIFFERENCE);
            prop_assert!(((ep.theta - em.theta) / (2.0 * h) - rates.theta_dot).abs() < CENTRAL_DIFFERENCE);
            prop_assert!(((ep.psi - em.psi) / (2.0 * h) - rates.psi_dot).abs() < CENTRAL_DIFFERENCE);
        }
    }

    proptest! {
        /// The algebraic rates of `BodyState::attitude` equal eq. 8.
        #[test]
        fn attitude_matches_trigonometric_rates(
            phi in -1.4f64..1.4, theta in -1.4f64..1.4, psi in -3.0f64..3.0,
            w in prop::array::uniform3(-5.0f64..5.0), v in prop::array::uniform3(-5.0f64..5.0),
        ) {
            /// Rounding of the Euler-rate map, amplified by 1/cos(theta) <= 6 near
            /// the edges of the drawn range, rad/s.
            const RATE_ROUNDING: f64 = 1e-12;
            /// A product of two cosines, and a rotated velocity of order 10 m/s: a
            /// few ulps.
            const PRODUCT_ROUNDING: f64 = 1e-14;
            /// See [`PRODUCT_ROUNDING`], m/s (values of order 10).
            const VELOCITY_ROUNDING: f64 = 1e-13;
            let e = EulerAngles { phi, theta, psi };
            let s = crate::BodyState::from_euler(nalgebra::Vector3::zeros(), e, v.into(), w.into());
            let a = s.attitude();
            let expected = euler_rates_from_body_rates(&a.euler, &s.w_GB_B);
            let tol = RATE_ROUNDING;
            prop_assert!((a.rates.phi_dot - expected.phi_dot).abs() < tol);
            prop_assert!((a.rates.theta_dot - expected.theta_dot).abs() < tol);
            prop_assert!((a.rates.psi_dot - expected.psi_dot).abs() < tol);
            prop_assert!((a.cos_phi_cos_theta - phi.cos() * theta.cos()).abs() < PRODUCT_ROUNDING);
            prop_assert!((a.z_dot - s.v_GO_G().z).abs() < VELOCITY_ROUNDING);
        }
    }

    #[test]
    fn level_rotation_is_identity() {
        let q = rotation_from_euler(&EulerAngles::default());
        assert_relative_eq!(q.to_rotation_matrix().matrix(), &Matrix3::identity());
    }
}
