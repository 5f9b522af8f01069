//! The paper's PID: its gains, what it knows of the vehicle, and the law.

use nalgebra::Matrix3;
use quadcog_input::{FieldError, Fields};
use quadcog_plant::{EulerAngles, STANDARD_GRAVITY, wrap_angle};
use quadcog_vehicle::{Actuator, Vehicle};

use crate::law::ControlLaw;
use crate::output::{Demand, Measurement};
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
/// only through checked setters, so a [`crate::Controller`] built from it cannot
/// fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    ts: f64,
    gains: Gains,
    nominal_mass: f64,
    gravity: f64,
    arm_length: f64,
    actuator: Actuator,
    inertia: Matrix3<f64>,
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
            inertia: vehicle.nominal_mass_properties().I_O_B,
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
    /// The nominal (payload-free) vehicle's inertia about O in {B}, kg m^2:
    /// what a law that models the rigid body knows of it.
    pub fn inertia(&self) -> &Matrix3<f64> {
        &self.inertia
    }
}

/// The checks of the controller's settings: errors are labelled
/// `controller`; a scenario loader relabels them to its file.
const FIELDS: Fields<'static> = Fields::new("controller");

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

/// The paper's PID law (docs/model.md section 4): the four channels and
/// the tilt-compensated altitude law, on `config`'s gains, period and
/// nominal mass. Its [`ControlLaw::state`] is its integrators
/// `[z, phi, theta, psi]`.
#[derive(Debug, Clone)]
pub struct Pid {
    config: ControllerConfig,
    integrals: Integrators,
}

/// `angle` shifted by the whole turns that bring it nearest `to` (itself,
/// exactly, when they are less than half a turn apart).
#[inline]
fn nearest_turn(angle: f64, to: f64) -> f64 {
    let turns = ((to - angle) / std::f64::consts::TAU).round();
    if turns == 0.0 { angle } else { angle + turns * std::f64::consts::TAU }
}

impl Pid {
    /// The law of `config`, with zero integrators.
    pub fn new(config: ControllerConfig) -> Self {
        Self { config, integrals: Integrators::default() }
    }

    /// Its configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The integrator states.
    pub fn integrals(&self) -> Integrators {
        self.integrals
    }
}

impl ControlLaw for Pid {
    fn name(&self) -> &str {
        PID_NAME
    }

    /// The PID channels and the tilt-compensated altitude law. Roll and
    /// yaw are sensed in (-pi, pi] and the yaw error is wrapped there, so
    /// where a vehicle turns through pi an error jumps by 2 pi at the tick
    /// it crosses; following a pilot, each error is taken on the
    /// whole-turn branch nearest the pilot's error, computed from the
    /// pilot's sensed angles and the same reference. Where the two are on
    /// one branch (every flight that does not turn through pi, and every
    /// tick away from the crossing) the errors are exactly the plain ones.
    #[inline]
    fn demand(&mut self, reference: &Reference, m: &Measurement, pilot: Option<&EulerAngles>) -> Demand {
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

    fn set_nominal_mass(&mut self, mass: f64) {
        if let Ok(config) = self.config.with_nominal_mass(mass) {
            self.config = config;
        }
    }

    fn state(&self) -> Vec<f64> {
        let i = self.integrals;
        vec![i.z, i.phi, i.theta, i.psi]
    }

    fn set_state(&mut self, state: &[f64]) {
        if let [z, phi, theta, psi] = *state {
            self.integrals = Integrators { z, phi, theta, psi };
        }
    }

    fn reset(&mut self) {
        self.integrals = Integrators::default();
    }

    fn boxed_clone(&self) -> Box<dyn ControlLaw> {
        Box::new(self.clone())
    }
}

/// The PID's name as a scenario's `[controller] kind` writes it (the
/// default kind).
pub const PID_NAME: &str = "pid";
