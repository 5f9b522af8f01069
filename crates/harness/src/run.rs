//! The one closed loop: zero-order hold at the controller period, any plant.
//!
//! A tick is defined once, in [`control`] (read the state of O, sense,
//! control) and [`tick`] (that, then hold the command over one period).
//! [`simulate`] runs ticks over a scenario, applies its payload changes and
//! checks for divergence between sensing and holding, showing each tick to
//! an [`Observer`] that may stop it; [`Run::record`] records a trajectory
//! through it. [`simulate_following`] is the same loop with the clamp
//! decisions and the stop of a pilot run ([`Decisions`]) instead of its
//! own: how every run of a verdict flies. The linearisation, the benches
//! and the allocation test call [`tick`] itself.

use std::ops::ControlFlow;

use nalgebra::Vector3;
use quadcog_controller::{Clamp, ControlOutput, Controller, Measurement, Reference};
use quadcog_plant::{BodyState, EulerAngles, Input, MOTOR_COUNT, MotorLoads, Plant};
use quadcog_vehicle::{VehiclePlant, change_payload};

use crate::pilot::Decisions;
use crate::trajectory::{Channel, Command, Sample, Trajectory};
use quadcog_scenario::Scenario;

/// How far past the scenario's divergence limits a run that follows a
/// pilot may go before it ends: its limits are the pilot's decision (it
/// stops where the pilot stopped), but a state ten times beyond them (or a
/// non-finite one) is a run that has left every regime the comparison is
/// about, and its model FAILs by the divergence rule.
pub const FOLLOWER_LIMIT_FACTOR: f64 = 10.0;

/// A run that had to stop.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The state left the scenario's limits or stopped being finite.
    #[error("{model} diverged in {scenario} at t = {time:.3} s: {channel} = {value:.6e} {problem}")]
    Diverged {
        /// The model.
        model: String,
        /// The scenario.
        scenario: String,
        /// Simulated time of the offending sample, s.
        time: f64,
        /// Which quantity (`theta`, `norm(v_GO)`, ...).
        channel: &'static str,
        /// Its value.
        value: f64,
        /// What limit it broke.
        problem: String,
    },
    /// An outside engine could not go on ([`Plant::fault`]): its process
    /// crashed, closed its pipe, timed out or sent a malformed frame. No
    /// verdict is given on a run cut short so.
    #[error("{model} failed in {scenario} at tick {tick} (t = {time:.3} s): {what}")]
    Engine {
        /// The model.
        model: String,
        /// The scenario.
        scenario: String,
        /// The tick at which the loop found the fault.
        tick: u64,
        /// Simulated time of the tick, s.
        time: f64,
        /// What happened.
        what: String,
    },
    /// The controller asked for what no motor can be given: a thrust or a
    /// moment that is not finite. No verdict is given on a run cut short
    /// so: it is the controller's failure, not a model's.
    #[error(
        "the controller {controller} failed in {scenario} at tick {tick} (t = {time:.3} s), flying {model}: {what}"
    )]
    Controller {
        /// The controller kind.
        controller: String,
        /// The model it flew.
        model: String,
        /// The scenario.
        scenario: String,
        /// The tick of the demand.
        tick: u64,
        /// Simulated time of the tick, s.
        time: f64,
        /// What it asked for.
        what: String,
    },
}

impl RunError {
    /// Whether the run failed for a fault outside the models (an outside
    /// engine's link, or the controller), not a model's divergence: no
    /// verdict is given.
    pub fn is_fault(&self) -> bool {
        matches!(self, RunError::Engine { .. } | RunError::Controller { .. })
    }
}

/// What is wrong with `demand`, if anything: a part of it that is not
/// finite, by name.
fn demand_problem(demand: &quadcog_controller::Demand) -> Option<String> {
    let parts = [
        ("thrust", demand.thrust),
        ("tau_x", demand.tau_x),
        ("tau_y", demand.tau_y),
        ("tau_z", demand.tau_z),
    ];
    let bad: Vec<String> =
        parts.iter().filter(|(_, x)| !x.is_finite()).map(|(n, x)| format!("{n} = {x}")).collect();
    (!bad.is_empty()).then(|| format!("a demand that is not finite ({})", bad.join(", ")))
}

/// Checks one state against the scenario's limits times `factor` (1 for a
/// run's own limits, [`FOLLOWER_LIMIT_FACTOR`] for a follower's); `e` are
/// its Euler angles (computed once per tick, for the controller).
fn check(
    state: &BodyState,
    e: &EulerAngles,
    scenario: &Scenario,
    factor: f64,
) -> Result<(), (&'static str, f64, String)> {
    // The state's scalars, named as the trajectory's channels (the
    // quaternion, which is no channel, by its components).
    let values = [
        (Channel::X.name(), state.p_GO_G.x),
        (Channel::Y.name(), state.p_GO_G.y),
        (Channel::Z.name(), state.p_GO_G.z),
        ("q_GB.w", state.q_GB.w),
        ("q_GB.i", state.q_GB.i),
        ("q_GB.j", state.q_GB.j),
        ("q_GB.k", state.q_GB.k),
        (Channel::U.name(), state.v_GO_B.x),
        (Channel::V.name(), state.v_GO_B.y),
        (Channel::W.name(), state.v_GO_B.z),
        (Channel::P.name(), state.w_GB_B.x),
        (Channel::Q.name(), state.w_GB_B.y),
        (Channel::R.name(), state.w_GB_B.z),
    ];
    // The sum of finite values is finite unless it overflows: one test a
    // tick, and the search for the culprit only when it fails.
    if !values.iter().map(|(_, x)| x).sum::<f64>().is_finite()
        && let Some((name, x)) = values.iter().find(|(_, x)| !x.is_finite())
    {
        return Err((name, *x, "is not finite".to_owned()));
    }
    let l = &scenario.limits();
    // Only an error formats its message (this runs every tick).
    let times = || if factor == 1.0 { String::new() } else { format!("{factor} x ") };
    let (max_tilt, max_speed, max_rate) = (factor * l.max_tilt, factor * l.max_speed, factor * l.max_rate);
    for (name, x) in [(Channel::Phi.name(), e.phi), (Channel::Theta.name(), e.theta)] {
        if x.abs() > max_tilt {
            return Err((name, x, format!("rad exceeds {}limits.max_tilt = {} rad", times(), l.max_tilt)));
        }
    }
    // Squared norms against squared limits: the square roots only for the
    // message.
    if state.v_GO_B.norm_squared() > max_speed * max_speed {
        let speed = state.v_GO_B.norm();
        return Err((
            "norm(v_GO)",
            speed,
            format!("m/s exceeds {}limits.max_speed = {} m/s", times(), l.max_speed),
        ));
    }
    if state.w_GB_B.norm_squared() > max_rate * max_rate {
        let rate = state.w_GB_B.norm();
        return Err((
            "norm(w_GB)",
            rate,
            format!("rad/s exceeds {}limits.max_rate = {} rad/s", times(), l.max_rate),
        ));
    }
    Ok(())
}

/// What one tick read and did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// The state of O the controller read.
    pub state: BodyState,
    /// What it sensed of it.
    pub measurement: Measurement,
    /// Its output: the command held over the next period.
    pub output: ControlOutput,
}

/// The first half of a tick: read the state of O from `plant`, sense it,
/// and run the controller on `reference`.
#[inline]
pub fn control<P: Plant + ?Sized>(plant: &P, controller: &mut Controller, reference: &Reference) -> Tick {
    control_following(plant, controller, reference, None)
}

/// [`control`] with a pilot's decisions at this tick instead of the
/// controller's own, when given: its clamps and the branch of its angle
/// errors, from the Euler angles it sensed ([`Controller::tick_following`]).
#[inline]
pub fn control_following<P: Plant + ?Sized>(
    plant: &P,
    controller: &mut Controller,
    reference: &Reference,
    pilot: Option<(&[Clamp; MOTOR_COUNT], &EulerAngles)>,
) -> Tick {
    let state = plant.state();
    let measurement = Measurement::from(&state);
    let output = match pilot {
        None => controller.tick(reference, &measurement),
        Some((clamps, euler)) => controller.tick_following(reference, &measurement, clamps, euler),
    };
    Tick { state, measurement, output }
}

/// The plant's input for the interval that starts at a tick: the
/// controller's command and the wind at that tick, in {G}.
#[inline]
pub fn input_of(output: &ControlOutput, wind_G: Vector3<f64>) -> Input {
    Input { command: output.loads, wind_G }
}

/// One whole tick in still air: [`control`], then the plant advances `ts`
/// under the controller's command (zero-order hold).
#[inline]
pub fn tick<P: Plant + ?Sized>(
    plant: &mut P,
    controller: &mut Controller,
    reference: &Reference,
    ts: f64,
) -> Tick {
    let t = control(plant, controller, reference);
    plant.advance(&input_of(&t.output, Vector3::zeros()), ts);
    t
}

/// What the loop shows an [`Observer`] at tick `k`: the state of O the
/// controller read (after any payload change at that tick), what it sensed,
/// its command, and the loads acting on the vehicle at `t_k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The tick.
    pub k: u64,
    /// Its time `k Ts`, s.
    pub t: f64,
    /// The state of O.
    pub state: BodyState,
    /// What the controller sensed of it.
    pub measurement: Measurement,
    /// The controller's output: its command for the interval from `t_k`.
    pub output: ControlOutput,
    /// The loads acting at `t_k` ([`Plant::acting`]): what a trajectory's
    /// F columns record.
    pub acting: MotorLoads,
}

impl Step {
    /// The trajectory row of this tick.
    pub fn sample(&self) -> Sample {
        Sample::new(self.t, &self.state, &self.measurement.euler, self.acting.thrust)
    }
}

/// What sees each tick of a run: it may stop the run (an output that
/// cannot be written, an interrupt). Any `FnMut(&Step) -> ControlFlow<()>`
/// is one; [`Recorder`] records a trajectory.
pub trait Observer {
    /// Sees tick `step.k`; `Break` stops the run there.
    fn observe(&mut self, step: &Step) -> ControlFlow<()>;
}

impl<F: FnMut(&Step) -> ControlFlow<()>> Observer for F {
    fn observe(&mut self, step: &Step) -> ControlFlow<()> {
        self(step)
    }
}

/// Records every tick's sample, and the controller's command beside it
/// (kept in memory, not in the CSV: the verdict's clamp record).
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    samples: Vec<Sample>,
    commands: Vec<Command>,
    attitudes: Vec<nalgebra::UnitQuaternion<f64>>,
}

impl Recorder {
    /// A recorder for a run of `scenario`: reserves up to a million samples
    /// (about 240 MB with their commands and attitudes); a longer run grows the vectors as it goes rather than
    /// asking for all of it at once.
    pub fn new(scenario: &Scenario) -> Self {
        let n = (scenario.ticks() as usize).saturating_add(1).min(1 << 20);
        Self {
            samples: Vec::with_capacity(n),
            commands: Vec::with_capacity(n),
            attitudes: Vec::with_capacity(n),
        }
    }

    /// The trajectory recorded, of `model` in `scenario`.
    pub fn into_trajectory(self, model: &str, scenario: &str) -> Trajectory {
        Trajectory {
            model: model.to_owned(),
            scenario: scenario.to_owned(),
            samples: self.samples,
            commands: self.commands,
            attitudes: self.attitudes,
        }
    }
}

impl Observer for Recorder {
    fn observe(&mut self, step: &Step) -> ControlFlow<()> {
        self.samples.push(step.sample());
        self.commands.push(Command::of(&step.output));
        self.attitudes.push(step.state.q_GB);
        ControlFlow::Continue(())
    }
}

/// A run that may have stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Every sample recorded: all `ticks + 1` of them, or those before the
    /// tick that left the limits.
    pub trajectory: Trajectory,
    /// Why the run stopped early, if it did.
    pub diverged: Option<RunError>,
}

impl Run {
    /// Runs `scenario` through `plant` from `start`, recording every tick
    /// ([`simulate`] with a [`Recorder`]); `progress` is called with the
    /// number of ticks done every thousand ticks and at the end. A
    /// divergence keeps the trajectory up to the tick before it.
    pub fn record(
        plant: &mut dyn VehiclePlant,
        scenario: &Scenario,
        start: &BodyState,
        progress: &mut dyn FnMut(u64),
    ) -> Run {
        Self::record_following(plant, scenario, start, None, progress)
    }

    /// [`Run::record`] with the clamp decisions and the stop of `pilot`,
    /// when given ([`simulate_following`]): a run that reaches the pilot's
    /// stop ends there without an error.
    pub fn record_following(
        plant: &mut dyn VehiclePlant,
        scenario: &Scenario,
        start: &BodyState,
        pilot: Option<&Decisions>,
        progress: &mut dyn FnMut(u64),
    ) -> Run {
        let mut recorder = Recorder::new(scenario);
        let last = scenario.ticks();
        let ended = simulate_following(plant, scenario, start, pilot, &mut |step: &Step| {
            let flow = recorder.observe(step);
            if step.k.is_multiple_of(1000) || step.k == last {
                progress(step.k);
            }
            flow
        });
        Run { trajectory: recorder.into_trajectory(plant.name(), scenario.name()), diverged: ended.err() }
    }

    /// The trajectory, or the divergence that stopped it.
    pub fn completed(self) -> Result<Trajectory, RunError> {
        match self.diverged {
            Some(e) => Err(e),
            None => Ok(self.trajectory),
        }
    }
}

/// **The loop.** Runs `scenario` through `plant` from `start` (the state of
/// O at tick 0): at each tick `k = 0..=ticks` a payload change due at `k`
/// is applied ([`change_payload`]: the one state mapping, for every plant),
/// the controller reads the state of O, the state is checked against the
/// scenario's limits, `observer` sees the tick, and (except after the last
/// tick) the plant advances one period under the command. Returns
/// `Ok(Break(k))` when the observer stopped the run at tick `k`,
/// `Ok(Continue(()))` when it completed, and the time and the channel when
/// the state left the limits.
pub fn simulate(
    plant: &mut dyn VehiclePlant,
    scenario: &Scenario,
    start: &BodyState,
    observer: &mut dyn Observer,
) -> Result<ControlFlow<u64>, RunError> {
    simulate_following(plant, scenario, start, None, observer)
}

/// [`simulate`], following `pilot` when given: at every tick the controller
/// applies the pilot's clamp decisions instead of its own
/// ([`Controller::tick_following`]), the run ends without an error at the
/// tick where the pilot left the limits (`Ok(Break(k))`), and the run's own
/// limits are [`FOLLOWER_LIMIT_FACTOR`] times the scenario's (a state past
/// them, or a non-finite one, is the error). Without a pilot, the plain
/// flight with its own decisions.
pub fn simulate_following(
    plant: &mut dyn VehiclePlant,
    scenario: &Scenario,
    start: &BodyState,
    pilot: Option<&Decisions>,
    observer: &mut dyn Observer,
) -> Result<ControlFlow<u64>, RunError> {
    let factor = if pilot.is_some() { FOLLOWER_LIMIT_FACTOR } else { 1.0 };
    let mut controller = scenario.new_controller();
    plant.set_state(start);
    let ts = scenario.ts();
    let events = scenario.events();
    let mut next_event = 0;
    for k in 0..=scenario.ticks() {
        // A payload change at tick k acts before the controller reads the
        // state: the row of tick k shows the state after it.
        while let Some(event) = events.get(next_event).filter(|e| e.tick == k) {
            change_payload(plant, &event.change);
            controller.set_nominal_mass(scenario.controller_mass_after(next_event));
            next_event += 1;
        }
        let reference = scenario.schedule().at(k);
        let decided = match pilot.map(|p| p.at(k).zip(p.euler_at(k))) {
            None => None,
            Some(Some(decided)) => Some(decided),
            // The pilot stopped here: so does its follower.
            Some(None) => return Ok(ControlFlow::Break(k)),
        };
        if let Some(what) = plant.fault() {
            return Err(RunError::Engine {
                model: plant.name().to_owned(),
                scenario: scenario.name().to_owned(),
                tick: k,
                time: k as f64 * ts,
                what,
            });
        }
        let Tick { state, measurement, output } =
            control_following(plant, &mut controller, &reference, decided);
        if let Some(problem) = demand_problem(&output.demand) {
            let what = controller.fault().unwrap_or(problem);
            return Err(RunError::Controller {
                controller: controller.name().to_owned(),
                model: plant.name().to_owned(),
                scenario: scenario.name().to_owned(),
                tick: k,
                time: k as f64 * ts,
                what,
            });
        }
        if let Err((channel, value, problem)) = check(&state, &measurement.euler, scenario, factor) {
            return Err(RunError::Diverged {
                model: plant.name().to_owned(),
                scenario: scenario.name().to_owned(),
                time: k as f64 * ts,
                channel,
                value,
                problem,
            });
        }
        let acting = plant.acting(&output.loads);
        let step = Step { k, t: k as f64 * ts, state, measurement, output, acting };
        if observer.observe(&step).is_break() {
            return Ok(ControlFlow::Break(k));
        }
        if k < scenario.ticks() {
            plant.advance(&input_of(&output, scenario.wind().at(k)), ts);
        }
    }
    Ok(ControlFlow::Continue(()))
}
