//! What a controller reads (a [`Measurement`]) and what it gives the
//! plant: a [`Demand`] mixed into clamped voltages, the [`ControlOutput`].

use quadcog_plant::{BodyState, MOTOR_COUNT, MotorLoads};
use quadcog_vehicle::Actuator;

/// What the controller senses of the body origin O.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Altitude of O, m.
    pub z: f64,
    /// Rate of the altitude in {G}, m/s.
    pub z_dot: f64,
    /// Roll, pitch, yaw, rad.
    pub euler: quadcog_plant::EulerAngles,
    /// Euler angle rates, rad/s.
    pub euler_rates: quadcog_plant::EulerRates,
    /// `cos(phi) cos(theta)`, for the altitude law's tilt compensation.
    pub cos_phi_cos_theta: f64,
    /// The whole state of O it was sensed from (position, attitude,
    /// velocities), for a law that reads more than the PID's channels.
    pub body: BodyState,
}

impl Default for Measurement {
    /// Level at rest at z = 0.
    fn default() -> Self {
        Measurement::from(&BodyState::at_rest_level())
    }
}

impl From<&BodyState> for Measurement {
    #[inline]
    fn from(s: &BodyState) -> Self {
        let a = s.attitude();
        Self {
            z: s.p_GO_G.z,
            z_dot: a.z_dot,
            euler: a.euler,
            euler_rates: a.rates,
            cos_phi_cos_theta: a.cos_phi_cos_theta,
            body: *s,
        }
    }
}

/// Collective thrust along +z of {B} and moments about O in {B} that a
/// law asks for, before mixing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Demand {
    /// Collective thrust, N.
    pub thrust: f64,
    /// Roll moment, N m.
    pub tau_x: f64,
    /// Pitch moment, N m.
    pub tau_y: f64,
    /// Yaw moment, N m.
    pub tau_z: f64,
}

/// A motor's clamp decision at one tick: the one discrete choice the
/// controller makes. A plain flight makes its own ([`Clamp::of`] its
/// unclamped command); the runs of one verdict all apply the decisions of
/// one pilot run ([`crate::Controller::tick_following`]), so that each is the
/// same control law applied to its own plant, a smooth function of its
/// step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Clamp {
    /// The motor gets its unclamped command.
    #[default]
    Free,
    /// The motor is held at its lowest voltage.
    Low,
    /// The motor is held at its highest voltage.
    High,
}

impl Clamp {
    /// The decision the clamp makes on the unclamped command `v`: below
    /// the actuator's range low, above it high, inside free; a NaN command
    /// (a NaN demand) low.
    #[inline]
    pub fn of(v: f64, a: &Actuator) -> Clamp {
        if v.is_nan() || v < a.v_min {
            Clamp::Low
        } else if v > a.v_max {
            Clamp::High
        } else {
            Clamp::Free
        }
    }

    /// The voltage this decision applies to the unclamped command `v`.
    #[inline]
    pub fn apply(self, v: f64, a: &Actuator) -> f64 {
        match self {
            Clamp::Free => v,
            Clamp::Low => a.v_min,
            Clamp::High => a.v_max,
        }
    }

    /// `free`, `low`, `high`.
    pub fn name(self) -> &'static str {
        match self {
            Clamp::Free => "free",
            Clamp::Low => "low",
            Clamp::High => "high",
        }
    }
}

/// One tick's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// What the channels asked for.
    pub demand: Demand,
    /// Clamped motor voltages, V.
    pub volts: [f64; MOTOR_COUNT],
    /// The voltages the mixer asked for before the clamp, V (NaN where the
    /// demand was NaN): how far a clamped motor is from its limit.
    pub unclamped: [f64; MOTOR_COUNT],
    /// The clamp decision applied to each motor (its own, or the pilot's
    /// it followed).
    pub clamps: [Clamp; MOTOR_COUNT],
    /// Applied thrusts and reaction torques, recomputed from `volts`.
    pub loads: MotorLoads,
    /// True when any motor was clamped this tick.
    pub saturated: bool,
}
