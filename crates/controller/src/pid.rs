//! The PID channels, the tilt-compensated altitude law and the mixer.

use quadcog_input::{FieldError, Fields};
use quadcog_plant::{BodyState, EulerAngles, MOTOR_COUNT, MotorLoads, STANDARD_GRAVITY, wrap_angle};
use quadcog_vehicle::{Actuator, Vehicle};

use crate::reference::Reference;

/// Gains of one PID channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional gain (output unit per error unit).
    pub kp: f64,
    /// Integral gain (output unit per error unit and second).
    pub ki: f64,
    /// Derivative gain on the measured rate (output unit per rate unit).
    pub kd: f64,
}

/// Gains of the four channels; the default is the paper's Table V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Altitude: N per m.
    pub altitude: PidGains,
    /// Roll: N m per rad.
    pub roll: PidGains,
    /// Pitch: N m per rad.
    pub pitch: PidGains,
    /// Yaw: N m per rad.
    pub yaw: PidGains,
}

impl Gains {
    /// The gains, if every one is finite (the error names
    /// `gains.<channel>.<k>`, labelled `controller`).
    pub fn checked(self) -> Result<Self, FieldError> {
        for (name, pid) in
            [("altitude", self.altitude), ("roll", self.roll), ("pitch", self.pitch), ("yaw", self.yaw)]
        {
            for (k, x) in [("kp", pid.kp), ("ki", pid.ki), ("kd", pid.kd)] {
                FIELDS.finite(&format!("gains.{name}.{k}"), x)?;
            }
        }
        Ok(self)
    }
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            altitude: PidGains { kp: 3.0, kd: 0.6, ki: 0.45 },
            roll: PidGains { kp: 0.5, kd: 0.1, ki: 0.075 },
            pitch: PidGains { kp: 0.5, kd: 0.1, ki: 0.075 },
            yaw: PidGains { kp: 5.0, kd: 1.0, ki: 0.75 },
        }
    }
}

/// Everything the controller knows about the vehicle and its environment.
/// Built from a validated vehicle ([`ControllerConfig::paper`]) and changed
/// only through checked setters, so a [`Controller`] built from it cannot
/// fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    ts: f64,
    gains: Gains,
    nominal_mass: f64,
    gravity: f64,
    arm_length: f64,
    actuator: Actuator,
}

impl ControllerConfig {
    /// The paper's controller for `vehicle`: Table V gains, `Ts = 1 ms`,
    /// `m_nom` the vehicle's nominal (payload-free) mass (1.61 kg for the
    /// paper vehicle), standard gravity. Valid by construction: a
    /// validated vehicle has a positive mass and arm length and a positive
    /// reaction-torque coefficient `c` (the yaw mixer divides by it).
    pub fn paper(vehicle: &Vehicle) -> Self {
        Self {
            ts: 1e-3,
            gains: Gains::default(),
            nominal_mass: vehicle.nominal_mass_properties().mass,
            gravity: STANDARD_GRAVITY,
            arm_length: vehicle.arm_length(),
            actuator: *vehicle.actuator(),
        }
    }

    /// The same compensating `mass`'s total mass (a validated vehicle's,
    /// positive by validation, so this cannot fail).
    pub fn with_mass_of(self, mass: &quadcog_vehicle::MassProperties) -> Self {
        Self { nominal_mass: mass.mass, ..self }
    }

    /// The same with controller period `ts`, s (positive).
    pub fn with_ts(self, ts: f64) -> Result<Self, FieldError> {
        Ok(Self { ts: FIELDS.positive("ts", ts)?, ..self })
    }

    /// The same with `gains` (see [`Gains::checked`]).
    pub fn with_gains(self, gains: Gains) -> Result<Self, FieldError> {
        Ok(Self { gains: gains.checked()?, ..self })
    }

    /// The same with the gravity the altitude law compensates, m/s^2
    /// (finite).
    pub fn with_gravity(self, gravity: f64) -> Result<Self, FieldError> {
        Ok(Self { gravity: FIELDS.finite("gravity", gravity)?, ..self })
    }

    /// The same with the mass the altitude law compensates, kg (positive):
    /// the counterfactual of a controller that knows the payload.
    pub fn with_nominal_mass(self, mass: f64) -> Result<Self, FieldError> {
        Ok(Self { nominal_mass: FIELDS.positive("nominal_mass", mass)?, ..self })
    }

    /// Controller period `Ts`, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// PID gains.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }
    /// Mass the altitude law compensates, kg (by default the vehicle
    /// without payload).
    pub fn nominal_mass(&self) -> f64 {
        self.nominal_mass
    }
    /// Gravity the altitude law compensates, m/s^2.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
    /// Arm length `l` of the mixer, m.
    pub fn arm_length(&self) -> f64 {
        self.arm_length
    }
    /// Motor model: the mixer's `k = c / a` and the voltage clamps.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }
}

/// The checks of the controller's settings: errors are labelled
/// `controller`; a scenario loader relabels them to its file.
const FIELDS: Fields<'static> = Fields::new("controller");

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
        }
    }
}

/// Collective thrust and moments the PID channels ask for, before mixing.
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
/// one pilot run ([`Controller::tick_following`]), so that each is the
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

/// The four integrator states `I_k` (error integrated over time).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Integrators {
    /// Altitude error integral, m s.
    pub z: f64,
    /// Roll error integral, rad s.
    pub phi: f64,
    /// Pitch error integral, rad s.
    pub theta: f64,
    /// Yaw error integral, rad s.
    pub psi: f64,
}

/// The discrete controller. Build with [`Controller::new`].
#[derive(Debug, Clone)]
pub struct Controller {
    config: ControllerConfig,
    integrals: Integrators,
    mixer: MixerScale,
}

/// `angle` shifted by the whole turns that bring it nearest `to` (itself,
/// exactly, when they are less than half a turn apart).
#[inline]
fn nearest_turn(angle: f64, to: f64) -> f64 {
    let turns = ((to - angle) / std::f64::consts::TAU).round();
    if turns == 0.0 { angle } else { angle + turns * std::f64::consts::TAU }
}

/// The mixer's divisors, inverted once (the tick then has one division, by
/// the tilt `cos(phi) cos(theta)`).
#[derive(Debug, Clone, Copy)]
struct MixerScale {
    /// `1 / (2 l)`, 1/m.
    inv_two_l: f64,
    /// `1 / (4 k)` with `k = c / a`, 1/m.
    inv_four_k: f64,
    /// `1 / a`, V/N.
    inv_a: f64,
}

impl Controller {
    /// The controller of `config`, with zero integrators.
    pub fn new(config: ControllerConfig) -> Self {
        let a = &config.actuator;
        let mixer =
            MixerScale { inv_two_l: 0.5 / config.arm_length, inv_four_k: 0.25 * a.a / a.c, inv_a: 1.0 / a.a };
        Self { config, integrals: Integrators::default(), mixer }
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Compensates `mass` from now on (a payload-aware controller told of a
    /// grasp or a release); the integrators keep their state. A mass that
    /// is not positive and finite is ignored (the scenario validates it).
    pub fn set_nominal_mass(&mut self, mass: f64) {
        if let Ok(config) = self.config.with_nominal_mass(mass) {
            self.config = config;
        }
    }

    /// Clears the integrators.
    pub fn reset(&mut self) {
        self.integrals = Integrators::default();
    }

    /// The integrator states.
    pub fn integrals(&self) -> Integrators {
        self.integrals
    }

    /// Replaces the integrator states (for linearisation about a trim).
    pub fn set_integrals(&mut self, integrals: Integrators) {
        self.integrals = integrals;
    }

    /// One controller tick: the PID channels, then the mixer with the
    /// clamp's own decisions.
    #[inline]
    pub fn tick(&mut self, reference: &Reference, m: &Measurement) -> ControlOutput {
        let demand = self.demand(reference, m);
        self.mix(&demand)
    }

    /// One controller tick that applies a pilot's decisions instead of its
    /// own: its clamp decisions ([`Controller::mix_following`]) and the
    /// branch of its angle errors. Roll and yaw are sensed in (-pi, pi]
    /// and the yaw error is wrapped there, so where a vehicle turns
    /// through pi an error jumps by 2 pi at the tick it crosses; a follower
    /// takes each error on the whole-turn branch nearest the pilot's error,
    /// which it computes from the pilot's sensed angles `pilot` and the
    /// same reference. Where the two are on one branch (every flight that
    /// does not turn through pi, and every tick away from the crossing)
    /// the errors are exactly [`Controller::tick`]'s.
    #[inline]
    pub fn tick_following(
        &mut self,
        reference: &Reference,
        m: &Measurement,
        clamps: &[Clamp; MOTOR_COUNT],
        pilot: &EulerAngles,
    ) -> ControlOutput {
        let demand = self.demand_on(reference, m, Some(pilot));
        self.mix_following(&demand, clamps)
    }

    /// The PID channels and the tilt-compensated altitude law: what the
    /// channels ask for (the integrators advance).
    #[inline]
    fn demand(&mut self, reference: &Reference, m: &Measurement) -> Demand {
        self.demand_on(reference, m, None)
    }

    /// [`Controller::demand`] with the angle errors on the branch of the
    /// errors of a pilot that sensed `pilot`, when given.
    #[inline]
    fn demand_on(&mut self, reference: &Reference, m: &Measurement, pilot: Option<&EulerAngles>) -> Demand {
        let c = &self.config;
        let ts = c.ts;
        let pid = |gains: &PidGains, integral: &mut f64, error: f64, rate: f64| {
            *integral += error * ts;
            gains.kp * error + gains.ki * *integral - gains.kd * rate
        };
        let e = &m.euler;
        let (roll, yaw) = match pilot {
            None => (reference.phi - e.phi, wrap_angle(reference.psi - e.psi)),
            Some(p) => (
                nearest_turn(reference.phi - e.phi, reference.phi - p.phi),
                nearest_turn(reference.psi - e.psi, wrap_angle(reference.psi - p.psi)),
            ),
        };
        let i = &mut self.integrals;
        let r = &m.euler_rates;
        let out_z = pid(&c.gains.altitude, &mut i.z, reference.z - m.z, m.z_dot);
        Demand {
            thrust: (c.nominal_mass * c.gravity + out_z) / m.cos_phi_cos_theta,
            tau_x: pid(&c.gains.roll, &mut i.phi, roll, r.phi_dot),
            tau_y: pid(&c.gains.pitch, &mut i.theta, reference.theta - e.theta, r.theta_dot),
            tau_z: pid(&c.gains.yaw, &mut i.psi, yaw, r.psi_dot),
        }
    }

    /// The voltages the mixer asks for, before any clamp, V.
    #[inline]
    fn unclamped(&self, d: &Demand) -> [f64; MOTOR_COUNT] {
        let a = &self.config.actuator;
        let s = &self.mixer;
        let (quarter, roll, pitch, yaw) =
            (0.25 * d.thrust, d.tau_x * s.inv_two_l, d.tau_y * s.inv_two_l, d.tau_z * s.inv_four_k);
        let wanted =
            [quarter - pitch - yaw, quarter - roll + yaw, quarter + pitch - yaw, quarter + roll + yaw];
        wanted.map(|f| (f - a.b) * s.inv_a)
    }

    /// The mixer, the voltage clamp and the actuator model.
    #[inline]
    pub fn mix(&self, d: &Demand) -> ControlOutput {
        let a = &self.config.actuator;
        let unclamped = self.unclamped(d);
        self.output(d, unclamped, unclamped.map(|v| Clamp::of(v, a)))
    }

    /// The mixer and the actuator model with the clamp decisions `clamps`
    /// instead of the clamp's own: a clamped motor gets its limit, a free
    /// one its unclamped command, even where that lies past a limit.
    #[inline]
    pub fn mix_following(&self, d: &Demand, clamps: &[Clamp; MOTOR_COUNT]) -> ControlOutput {
        self.output(d, self.unclamped(d), *clamps)
    }

    #[inline]
    fn output(
        &self,
        d: &Demand,
        unclamped: [f64; MOTOR_COUNT],
        clamps: [Clamp; MOTOR_COUNT],
    ) -> ControlOutput {
        let a = &self.config.actuator;
        let volts: [f64; MOTOR_COUNT] = std::array::from_fn(|i| clamps[i].apply(unclamped[i], a));
        ControlOutput {
            demand: *d,
            volts,
            unclamped,
            clamps,
            loads: MotorLoads { thrust: volts.map(|v| a.thrust(v)), reaction: volts.map(|v| a.reaction(v)) },
            saturated: clamps.iter().any(|&c| c != Clamp::Free),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Sums and differences of four thrusts of order 10 N (and torques of
    /// order 0.1 N m): a few ulps, N or N m.
    const MIXER_ROUNDING: f64 = 1e-12;

    fn controller() -> Controller {
        Controller::new(ControllerConfig::paper(&Vehicle::paper()))
    }

    proptest! {
        /// Away from the clamps the mixer is the exact inverse of the rotor
        /// moment equations of docs/model.md section 3.
        #[test]
        fn mixer_inverts_the_moment_equations(t in 8.0f64..24.0, tx in -0.3f64..0.3, ty in -0.3f64..0.3, tz in -0.05f64..0.05) {
            let c = controller();
            let out = c.mix(&Demand { thrust: t, tau_x: tx, tau_y: ty, tau_z: tz });
            prop_assert!(!out.saturated);
            let (f, m) = (out.loads.thrust, out.loads.reaction);
            let l = 0.285;
            prop_assert!((f.iter().sum::<f64>() - t).abs() < MIXER_ROUNDING);
            prop_assert!((l * (f[3] - f[1]) - tx).abs() < MIXER_ROUNDING);
            prop_assert!((l * (f[2] - f[0]) - ty).abs() < MIXER_ROUNDING);
            prop_assert!((m[1] + m[3] - m[0] - m[2] - tz).abs() < MIXER_ROUNDING);
        }
    }

    #[test]
    fn clamps_and_recomputes() {
        let c = controller();
        let out = c.mix(&Demand { thrust: 100.0, tau_x: 0.0, tau_y: 0.0, tau_z: 0.0 });
        assert!(out.saturated);
        assert_eq!(out.volts, [11.1; 4]);
        assert_eq!(out.loads.thrust, [0.8 * 11.1; 4]);
        let out = c.mix(&Demand { thrust: -5.0, ..Demand::default() });
        assert_eq!(out.volts, [0.0; 4]);
        let out = c.mix(&Demand { thrust: f64::NAN, ..Demand::default() });
        assert_eq!(out.volts, [0.0; 4]);
        assert_eq!(out.clamps, [Clamp::Low; 4]);
    }

    /// Following decisions: a clamped motor gets its limit whatever it
    /// asks, a free one its command even past a limit; following the
    /// clamp's own decisions is the plain mixer, bit for bit.
    #[test]
    fn following_applies_the_given_decisions() {
        let c = controller();
        let over = Demand { thrust: 40.0, tau_x: 0.1, ..Demand::default() };
        let own = c.mix(&over);
        assert_eq!(c.mix_following(&over, &own.clamps), own);
        let free = c.mix_following(&over, &[Clamp::Free; 4]);
        assert_eq!(free.volts, free.unclamped);
        assert!(free.volts.iter().all(|&v| v > 11.1), "{:?}", free.volts);
        assert!(!free.saturated);
        let calm = Demand { thrust: 16.0, ..Demand::default() };
        let held = c.mix_following(&calm, &[Clamp::High, Clamp::Free, Clamp::Low, Clamp::Free]);
        assert_eq!([held.volts[0], held.volts[2]], [11.1, 0.0]);
        assert_eq!(held.volts[1], held.unclamped[1]);
        assert!(held.saturated);
    }

    #[test]
    fn integral_uses_current_error_and_derivative_the_measured_rate() {
        let mut c = controller();
        let m = Measurement { z_dot: 0.5, ..Default::default() };
        let out = c.tick(&Reference { z: 1.0, ..Reference::default() }, &m);
        // e = 1: kp 3 + ki 0.45 * (1 * 0.001) - kd 0.6 * 0.5
        let expected = 1.61 * 9.81 + 3.0 + 0.45e-3 - 0.3;
        assert!((out.demand.thrust - expected).abs() < MIXER_ROUNDING);
    }

    #[test]
    fn rejects_bad_config() {
        let config = ControllerConfig::paper(&Vehicle::paper());
        let mut gains = Gains::default();
        gains.roll.kd = f64::NAN;
        let err = config.with_gains(gains).unwrap_err();
        assert_eq!(err.to_string(), "controller: gains.roll.kd: must be finite, got NaN");
        assert_eq!(config.with_ts(0.0).unwrap_err().field, "ts");
        assert_eq!(config.with_gravity(f64::INFINITY).unwrap_err().field, "gravity");
        assert_eq!(config.with_ts(2e-3).unwrap().ts(), 2e-3);
    }
    /// Roll and yaw sensed across the cut at pi: the pilot a hair short of
    /// it, a follower a hair past it (sensed near -pi). On its own the follower's
    /// roll error is 2 pi from the pilot's and its moments far apart; on
    /// the pilot's branch they differ by the hair times the gains. A
    /// follower on the pilot's side is exactly the plain tick.
    #[test]
    fn a_follower_takes_its_angle_errors_on_the_pilots_branch() {
        use std::f64::consts::PI;
        let at = |phi: f64, psi: f64| Measurement {
            euler: EulerAngles { phi, theta: 0.1, psi },
            cos_phi_cos_theta: 0.5,
            ..Measurement::default()
        };
        let reference = Reference { z: 0.0, phi: 0.0, theta: 0.0, psi: 0.0 };
        let hair = 1e-6;
        let pilot = at(PI - hair, PI - hair).euler;
        // In truth at pi + hair: sensed in (-pi, pi].
        let follower = at(-PI + hair, -PI + hair);
        let free = [Clamp::Free; MOTOR_COUNT];
        let pilots = controller().tick_following(&reference, &at(PI - hair, PI - hair), &free, &pilot);
        let own = controller().tick(&reference, &follower);
        let following = controller().tick_following(&reference, &follower, &free, &pilot);
        let torque = |o: &ControlOutput| {
            let (f, m) = (o.loads.thrust, o.loads.reaction);
            (0.285 * (f[3] - f[1]), m[1] + m[3] - m[0] - m[2])
        };
        let (p, o, f) = (torque(&pilots), torque(&own), torque(&following));
        // Two hairs apart: the moments move by the gains (kp 5) times 2e-6,
        // 1e-5 N m; 2 pi moves them by the gains times 6.3, over 1 N m.
        const HAIRS_APART: f64 = 1e-4;
        const TURN_APART: f64 = 1.0;
        assert!(
            (f.0 - p.0).abs() < HAIRS_APART && (f.1 - p.1).abs() < HAIRS_APART,
            "following {f:?}, pilot {p:?}"
        );
        assert!((o.0 - p.0).abs() > TURN_APART && (o.1 - p.1).abs() > TURN_APART, "own {o:?}, pilot {p:?}");
        // On the pilot's side of the cut: the plain tick, bit for bit.
        let same_side = at(PI - 2.0 * hair, PI - 2.0 * hair);
        let plain = controller().tick(&reference, &same_side);
        assert_eq!(controller().tick_following(&reference, &same_side, &plain.clamps, &pilot), plain);
    }
}
