//! One set of discrete decisions for every run of a verdict.
//!
//! A closed-loop run makes three kinds of discrete decision: per tick and
//! per motor whether the voltage clamp holds it at a limit; per tick the
//! branch of the controller's roll and yaw errors (the angles are sensed
//! in (-pi, pi] and the yaw error is wrapped there, so a vehicle that
//! turns through pi has an error jump by 2 pi at the tick it crosses);
//! and the tick at which the
//! state leaves the scenario's divergence limits and the run stops. Near a limit, runs of one convergence sequence would decide
//! differently, and their trajectories would stop being smooth functions
//! of the engine step. So the verdict flies one **pilot**, the reference
//! (the equation model at its own settings) with its own decisions, and
//! every other run of the verdict applies the pilot's [`Decisions`]
//! instead of its own ([`crate::run::simulate_following`]): clamped where
//! the pilot clamped, its unclamped command where the pilot did not, its
//! roll and yaw errors on the pilot's branch
//! ([`quadcog_controller::Controller::tick_following`]), and stopped where
//! the pilot stopped. Each run is then the same control law,
//! a known input sequence, applied to its own plant (docs/cross-validation.md,
//! "One pilot").
//!
//! Where a run's own decision would have differed is recorded as
//! information ([`departures`]), never as a rule.

use quadcog_controller::Clamp;
use quadcog_plant::{EulerAngles, MOTOR_COUNT};

use crate::trajectory::{Sample, Trajectory};
use quadcog_scenario::Limits;

/// The pilot's decisions: its clamp decision at every tick it recorded,
/// per motor, and the Euler angles it sensed there (their branch). It
/// stopped (left the divergence limits) at the first tick it has none
/// for, unless that is past the run's end.
#[derive(Debug, Clone, PartialEq)]
pub struct Decisions {
    clamps: Vec<[Clamp; MOTOR_COUNT]>,
    euler: Vec<EulerAngles>,
}

impl Decisions {
    /// The decisions the pilot's run `pilot` made: its clamps and its
    /// sensed Euler angles at every tick it recorded (a pilot that left
    /// the limits has fewer than the scenario's ticks).
    pub fn of(pilot: &Trajectory) -> Self {
        let recorded = pilot.samples.len().min(pilot.commands.len());
        Self {
            clamps: pilot.commands[..recorded].iter().map(|c| c.clamps).collect(),
            euler: pilot.samples[..recorded]
                .iter()
                .map(|s| EulerAngles { phi: s.phi, theta: s.theta, psi: s.psi })
                .collect(),
        }
    }

    /// The clamp decisions at tick `k`; `None` at and after the pilot's
    /// stop.
    #[inline]
    pub fn at(&self, k: u64) -> Option<&[Clamp; MOTOR_COUNT]> {
        usize::try_from(k).ok().and_then(|k| self.clamps.get(k))
    }

    /// The Euler angles the pilot sensed at tick `k`, on whose errors'
    /// branch a follower takes its own; `None` at and after the pilot's
    /// stop.
    #[inline]
    pub fn euler_at(&self, k: u64) -> Option<&EulerAngles> {
        usize::try_from(k).ok().and_then(|k| self.euler.get(k))
    }

    /// Whether `run` applied these decisions at every tick both recorded
    /// (a pilot that went far past the limits as a follower itself, a
    /// mutant in the reference's place, may have fewer).
    pub fn followed_by(&self, run: &Trajectory) -> bool {
        run.commands.iter().zip(&self.clamps).all(|(c, clamps)| c.clamps == *clamps)
    }
}

/// One tick and motor where a run's own clamp decision would have differed
/// from the pilot's it applied.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ClampDeparture {
    /// The motor (1-based).
    pub motor: usize,
    /// When, s.
    pub t: f64,
    /// The decision the run applied (the pilot's).
    #[serde(serialize_with = "clamp_name")]
    pub applied: Clamp,
    /// The decision its own command would have made.
    #[serde(serialize_with = "clamp_name")]
    pub own: Clamp,
    /// Its unclamped command's distance from the limit between the two
    /// decisions, V.
    pub volts: f64,
}

fn clamp_name<S: serde::Serializer>(c: &Clamp, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(c.name())
}

/// Where a run that followed the pilot would have left the divergence
/// limits on its own, before the pilot did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LimitDeparture {
    /// When, s.
    pub t: f64,
    /// Which quantity (`phi`, `theta`, `speed`, `rate`).
    pub quantity: &'static str,
    /// Its value there.
    pub value: f64,
    /// Its limit.
    pub limit: f64,
}

/// Where one run's own decisions would have differed from the pilot's.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Departures {
    /// The run (`welded dt/2`).
    pub run: String,
    /// How many (tick, motor) clamp decisions its own commands would have
    /// made otherwise.
    pub clamps: usize,
    /// The first of them.
    pub first: Option<ClampDeparture>,
    /// The one farthest from its limit.
    pub farthest: Option<ClampDeparture>,
    /// Where it would have left the limits on its own, before the pilot.
    pub limits: Option<LimitDeparture>,
}

impl Departures {
    /// Whether the run's own decisions were the pilot's everywhere.
    pub fn none(&self) -> bool {
        self.clamps == 0 && self.limits.is_none()
    }
}

/// What the divergence limits bound, as the loop checks them, with the
/// limit of each.
pub(crate) fn limited(s: &Sample, l: &Limits) -> [(&'static str, f64, f64); 4] {
    let speed = (s.u * s.u + s.v * s.v + s.w * s.w).sqrt();
    let rate = (s.p * s.p + s.q * s.q + s.r * s.r).sqrt();
    [
        ("phi", s.phi.abs(), l.max_tilt),
        ("theta", s.theta.abs(), l.max_tilt),
        ("speed", speed, l.max_speed),
        ("rate", rate, l.max_rate),
    ]
}

/// Where `run` (labelled `label`), which applied the pilot's decisions,
/// would have decided otherwise on its own: each tick and motor whose
/// unclamped command makes another decision than the one applied, and the
/// first sample beyond the scenario's `limits`. `actuator` gives the
/// voltage limits.
pub fn departures(
    label: &str,
    run: &Trajectory,
    actuator: &quadcog_vehicle::Actuator,
    limits: &Limits,
) -> Departures {
    let (mut clamps, mut first, mut farthest) = (0usize, None::<ClampDeparture>, None::<ClampDeparture>);
    for (c, s) in run.commands.iter().zip(&run.samples) {
        for motor in 0..MOTOR_COUNT {
            let (u, applied) = (c.unclamped[motor], c.clamps[motor]);
            let own = Clamp::of(u, actuator);
            if own == applied {
                continue;
            }
            let limit = if matches!(own, Clamp::High) || matches!(applied, Clamp::High) {
                actuator.v_max
            } else {
                actuator.v_min
            };
            let d = ClampDeparture { motor: motor + 1, t: s.t, applied, own, volts: (u - limit).abs() };
            clamps += 1;
            first.get_or_insert(d);
            if farthest.is_none_or(|f| d.volts > f.volts || d.volts.is_nan()) {
                farthest = Some(d);
            }
        }
    }
    let limits = run.samples.iter().find_map(|s| {
        limited(s, limits)
            .into_iter()
            .find(|&(_, x, limit)| x > limit)
            .map(|(quantity, value, limit)| LimitDeparture { t: s.t, quantity, value, limit })
    });
    Departures { run: label.to_owned(), clamps, first, farthest, limits }
}
