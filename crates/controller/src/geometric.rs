//! The geometric tracking controller on SE(3) (Lee, Leok, McClamroch,
//! "Geometric tracking control of a quadrotor UAV on SE(3)", IEEE CDC
//! 2010), written for {G} z up: docs/controllers.md.

use nalgebra::{Matrix3, Vector3};
use quadcog_plant::EulerAngles;

use crate::law::ControlLaw;
use crate::output::{Demand, Measurement};
use crate::path::AttitudeReference;
use crate::pid::ControllerConfig;
use crate::reference::Reference;

/// The name a scenario's `[controller] kind` gives it.
pub const GEOMETRIC_NAME: &str = "geometric";

/// The four gains of the geometric law, per axis: position (N/m) and
/// velocity (N s/m) in {G}, attitude (N m/rad) and rate (N m s/rad) in
/// {B}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometricGains {
    /// `k_x`, N/m.
    pub kx: Vector3<f64>,
    /// `k_v`, N s/m.
    pub kv: Vector3<f64>,
    /// `k_R`, N m/rad.
    pub kr: Vector3<f64>,
    /// `k_Omega`, N m s/rad.
    pub kw: Vector3<f64>,
}

impl GeometricGains {
    /// Gains that give each translational axis of a rigid body of `mass`
    /// the natural frequency `position` (rad/s) and each rotational axis
    /// of `inertia` (its diagonal) the natural frequency `attitude`, both
    /// with damping ratio `damping`: `k_x = m w^2`, `k_v = 2 zeta m w`,
    /// `k_R = J_ii w^2`, `k_Omega = 2 zeta J_ii w`.
    pub fn tuned(mass: f64, inertia: &Matrix3<f64>, position: f64, attitude: f64, damping: f64) -> Self {
        let j = inertia.diagonal();
        Self {
            kx: Vector3::repeat(mass * position * position),
            kv: Vector3::repeat(2.0 * damping * mass * position),
            kr: j * (attitude * attitude),
            kw: j * (2.0 * damping * attitude),
        }
    }
}

/// The geometric law: position, velocity, acceleration and yaw in,
/// collective thrust and moments out. With `e_x = p - p_d`,
/// `e_v = v - v_d` in {G} and `e3` up,
///
/// ```text
/// F   = -k_x e_x - k_v e_v + m (g e3 + a_d)      the force wanted, {G}
/// T   = F . (R e3)                              the collective thrust
/// b3d = F / |F|,  b1c = (cos psi_d, sin psi_d, 0)
/// b2d = b3d x b1c / |b3d x b1c|,  b1d = b2d x b3d,  R_d = [b1d b2d b3d]
/// e_R = (R_d^T R - R^T R_d)^v / 2,  e_W = W
/// M   = -k_R e_R - k_W e_W + W x J W             about O, in {B}
/// ```
///
/// with the desired body rate and its derivative taken as zero (the
/// paper's feed-forward of `W_d` left out, as RotorPy's `SE3Control`
/// does), `m` the nominal mass and `J` the nominal inertia about O (the
/// controller's picture of the vehicle: it does not know the payload). It
/// has no state.
#[derive(Debug, Clone)]
pub struct Geometric {
    gains: GeometricGains,
    mass: f64,
    gravity: f64,
    inertia: Matrix3<f64>,
}

impl Geometric {
    /// The law with `gains` for a controller that knows `config` (its
    /// nominal mass, gravity and nominal inertia).
    pub fn new(config: &ControllerConfig, gains: GeometricGains) -> Self {
        Self { gains, mass: config.nominal_mass(), gravity: config.gravity(), inertia: *config.inertia() }
    }

    /// The attitude-controlled flight mode of Lee, Leok and McClamroch
    /// (their section IV-A), for an attitude reference (a flip): the
    /// thrust the reference gives times the nominal weight, and
    ///
    /// ```text
    /// e_R = (R_d^T R - R^T R_d)^v / 2,  e_W = W - R^T R_d W_d
    /// M   = -k_R e_R - k_W e_W + W x J W - J (W x R^T R_d W_d - R^T R_d dW_d/dt)
    /// ```
    fn attitude_demand(&self, a: &AttitudeReference, sensed: &Measurement) -> Demand {
        let g = &self.gains;
        let R = sensed.body.q_GB.to_rotation_matrix().into_inner();
        let Rd = a.q_GBd.to_rotation_matrix().into_inner();
        let e_R = 0.5 * vee(&(Rd.transpose() * R - R.transpose() * Rd));
        let RtRd = R.transpose() * Rd;
        let w = sensed.body.w_GB_B;
        let w_d = RtRd * a.w_d;
        let e_W = w - w_d;
        let moment = -g.kr.component_mul(&e_R) - g.kw.component_mul(&e_W) + w.cross(&(self.inertia * w))
            - self.inertia * (w.cross(&w_d) - RtRd * a.w_d_dot);
        Demand {
            thrust: a.thrust * self.mass * self.gravity,
            tau_x: moment.x,
            tau_y: moment.y,
            tau_z: moment.z,
        }
    }

    /// Its gains.
    pub fn gains(&self) -> &GeometricGains {
        &self.gains
    }
}

/// The vector of a skew-symmetric matrix (the "vee" map).
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}

impl ControlLaw for Geometric {
    fn name(&self) -> &str {
        GEOMETRIC_NAME
    }

    fn demand(&mut self, r: &Reference, sensed: &Measurement, _pilot: Option<&EulerAngles>) -> Demand {
        if let Some(attitude) = &r.attitude {
            return self.attitude_demand(attitude, sensed);
        }
        let s = &sensed.body;
        let g = &self.gains;
        let e_x = s.p_GO_G - Vector3::new(r.x, r.y, r.z);
        let e_v = s.v_GO_G() - r.v_G;
        let wanted = -g.kx.component_mul(&e_x) - g.kv.component_mul(&e_v)
            + self.mass * (Vector3::z() * self.gravity + r.a_G);
        let rotation = s.q_GB.to_rotation_matrix();
        let R = rotation.matrix();
        let thrust = wanted.dot(&(R * Vector3::z()));
        // A wanted force of zero (free fall asked for) leaves the attitude
        // level; a heading along the thrust axis keeps the last one.
        let b3d = wanted.try_normalize(f64::EPSILON).unwrap_or_else(Vector3::z);
        let b1c = Vector3::new(r.psi.cos(), r.psi.sin(), 0.0);
        let b2d = b3d.cross(&b1c).try_normalize(f64::EPSILON).unwrap_or_else(|| R * Vector3::y());
        let b1d = b2d.cross(&b3d);
        let Rd = Matrix3::from_columns(&[b1d, b2d, b3d]);
        let e_R = 0.5 * vee(&(Rd.transpose() * R - R.transpose() * Rd));
        let w = s.w_GB_B;
        let moment = -g.kr.component_mul(&e_R) - g.kw.component_mul(&w) + w.cross(&(self.inertia * w));
        Demand { thrust, tau_x: moment.x, tau_y: moment.y, tau_z: moment.z }
    }

    fn set_nominal_mass(&mut self, mass: f64) {
        if mass.is_finite() && mass > 0.0 {
            self.mass = mass;
        }
    }

    fn boxed_clone(&self) -> Box<dyn ControlLaw> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;
    use quadcog_plant::BodyState;
    use quadcog_vehicle::Vehicle;

    /// Products and sums of a handful of order-one terms: a few ulps.
    const ROUNDING: f64 = 1e-12;

    fn law() -> Geometric {
        let config = ControllerConfig::paper(&Vehicle::paper());
        let gains = GeometricGains::tuned(config.nominal_mass(), config.inertia(), 2.0, 20.0, 0.9);
        Geometric::new(&config, gains)
    }

    fn at(state: BodyState) -> Measurement {
        Measurement::from(&state)
    }

    /// On its reference, level and at rest, it asks for the nominal
    /// weight and no moment.
    #[test]
    fn on_the_reference_it_asks_for_the_weight_alone() {
        let hover = BodyState { p_GO_G: Vector3::new(0.5, -0.2, 1.0), ..BodyState::at_rest_level() };
        let r = Reference { x: 0.5, y: -0.2, z: 1.0, ..Reference::default() };
        let d = law().demand(&r, &at(hover), None);
        assert!((d.thrust - 1.61 * quadcog_plant::STANDARD_GRAVITY).abs() < ROUNDING, "{d:?}");
        assert!(d.tau_x.abs() < ROUNDING && d.tau_y.abs() < ROUNDING && d.tau_z.abs() < ROUNDING, "{d:?}");
    }

    /// On an attitude reference, turning as the reference turns, it asks
    /// for the reference's thrust and for the moment that gives the
    /// reference's angular acceleration, `J dW_d/dt` (no error to push
    /// back; `W x J W` is zero for a turn about a principal axis).
    #[test]
    fn on_an_attitude_reference_it_tracks_the_turn() {
        let (angle, rate, acceleration) = (2.0, 12.0, 40.0);
        let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
        let a = AttitudeReference {
            q_GBd: q,
            w_d: Vector3::new(rate, 0.0, 0.0),
            w_d_dot: Vector3::new(acceleration, 0.0, 0.0),
            thrust: 0.9,
        };
        let r = Reference { attitude: Some(a), ..Reference::default() };
        let turning =
            BodyState { q_GB: q, w_GB_B: Vector3::new(rate, 0.0, 0.0), ..BodyState::at_rest_level() };
        let l = law();
        let d = law().demand(&r, &at(turning), None);
        let j = l.inertia * Vector3::new(acceleration, 0.0, 0.0);
        // Gains of order 1 times errors that cancel to the rounding of
        // angles and rates of order 10: a few ulps of 10.
        const MOMENT_ROUNDING: f64 = 1e-11;
        assert!((d.thrust - 0.9 * l.mass * l.gravity).abs() < ROUNDING, "{d:?}");
        let moment = Vector3::new(d.tau_x, d.tau_y, d.tau_z);
        assert!((moment - j).amax() < MOMENT_ROUNDING, "{moment} against {j}");
        // Behind the turn, it turns harder.
        let behind =
            BodyState { q_GB: UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle - 0.1), ..turning };
        assert!(law().demand(&r, &at(behind), None).tau_x > d.tau_x);
    }

    /// Each error is pushed back: a roll is rolled back, a yaw turned
    /// back, a vehicle ahead of its reference along x pitched to go back
    /// (b3 towards -x: a negative pitch moment), one below it given more
    /// thrust; a rate is damped.
    #[test]
    fn every_error_is_pushed_back() {
        let level = BodyState::at_rest_level();
        let r = Reference::default();
        let turned = |roll: f64, yaw: f64| BodyState {
            q_GB: UnitQuaternion::from_euler_angles(roll, 0.0, yaw),
            ..level
        };
        assert!(law().demand(&r, &at(turned(0.1, 0.0)), None).tau_x < 0.0);
        assert!(law().demand(&r, &at(turned(0.0, 0.1)), None).tau_z < 0.0);
        let ahead = BodyState { p_GO_G: Vector3::new(0.2, 0.0, 0.0), ..level };
        assert!(law().demand(&r, &at(ahead), None).tau_y < 0.0);
        let below = BodyState { p_GO_G: Vector3::new(0.0, 0.0, -0.2), ..level };
        let weight = 1.61 * quadcog_plant::STANDARD_GRAVITY;
        assert!(law().demand(&r, &at(below), None).thrust > weight);
        let spinning = BodyState { w_GB_B: Vector3::new(0.0, 0.0, 1.0), ..level };
        assert!(law().demand(&r, &at(spinning), None).tau_z < 0.0);
    }

    /// Tilted by 0.3 rad in roll at the reference, its thrust is the
    /// wanted force along the tilted body axis: `m g cos 0.3`.
    #[test]
    fn the_thrust_is_the_wanted_force_along_the_body_axis() {
        let tilted = BodyState {
            q_GB: UnitQuaternion::from_euler_angles(0.3, 0.0, 0.0),
            ..BodyState::at_rest_level()
        };
        let d = law().demand(&Reference::default(), &at(tilted), None);
        let expected = 1.61 * quadcog_plant::STANDARD_GRAVITY * 0.3f64.cos();
        assert!((d.thrust - expected).abs() < ROUNDING, "{} against {expected}", d.thrust);
    }
}
