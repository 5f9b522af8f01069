//! The one closed loop: zero-order hold at the controller period, any plant.
//!
//! A tick is defined once, in [`control`] (read the state of O, sense,
//! control) and [`tick`] (that, then hold the loads over one period).
//! [`simulate_with`] runs ticks over a scenario with the divergence checks
//! between sensing and holding; the linearisation, the benches and the
//! allocation test call [`tick`] itself.

use std::ops::ControlFlow;

use quadcog_controller::{ControlOutput, Controller, Measurement, Reference};
use quadcog_plant::{BodyState, EulerAngles, Plant};

use crate::scenario::Scenario;
use crate::trajectory::{Channel, Sample, Trajectory};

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
}

/// Checks one state against the scenario's limits; `e` are its Euler angles
/// (computed once per tick, for the controller).
fn check(state: &BodyState, e: &EulerAngles, scenario: &Scenario) -> Result<(), (&'static str, f64, String)> {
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
    for (name, x) in [(Channel::Phi.name(), e.phi), (Channel::Theta.name(), e.theta)] {
        if x.abs() > l.max_tilt {
            return Err((name, x, format!("rad exceeds limits.max_tilt = {} rad", l.max_tilt)));
        }
    }
    // Squared norms against squared limits: the square roots only for the
    // message.
    if state.v_GO_B.norm_squared() > l.max_speed * l.max_speed {
        let speed = state.v_GO_B.norm();
        return Err(("norm(v_GO)", speed, format!("m/s exceeds limits.max_speed = {} m/s", l.max_speed)));
    }
    if state.w_GB_B.norm_squared() > l.max_rate * l.max_rate {
        let rate = state.w_GB_B.norm();
        return Err(("norm(w_GB)", rate, format!("rad/s exceeds limits.max_rate = {} rad/s", l.max_rate)));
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
    /// Its output: the loads held over the next period.
    pub output: ControlOutput,
}

/// The first half of a tick: read the state of O from `plant`, sense it,
/// and run the controller on `reference`.
#[inline]
pub fn control<P: Plant + ?Sized>(plant: &P, controller: &mut Controller, reference: &Reference) -> Tick {
    let state = plant.state();
    let measurement = Measurement::from(&state);
    let output = controller.tick(reference, &measurement);
    Tick { state, measurement, output }
}

/// One whole tick: [`control`], then the plant advances `ts` under the
/// controller's loads (zero-order hold).
#[inline]
pub fn tick<P: Plant + ?Sized>(
    plant: &mut P,
    controller: &mut Controller,
    reference: &Reference,
    ts: f64,
) -> Tick {
    let t = control(plant, controller, reference);
    plant.advance(&t.output.loads, ts);
    t
}

/// Runs `scenario` through `plant` from rest at the origin: at each tick
/// `k = 0..=ticks` the controller reads the state of O, the sample is
/// recorded, and (except after the last tick) the plant advances one period
/// under the applied loads. `progress` is called with the number of ticks
/// done. A state outside the limits stops the run with the time and the
/// channel.
pub fn simulate(
    plant: &mut dyn Plant,
    scenario: &Scenario,
    progress: &mut dyn FnMut(u64),
) -> Result<Trajectory, RunError> {
    let run = simulate_from(plant, scenario, &BodyState::at_rest_level(), progress);
    match run.diverged {
        Some(e) => Err(e),
        None => Ok(run.trajectory),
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

/// Like [`simulate`], but from `initial` (the state of O at tick 0), and a
/// divergence keeps the trajectory up to the tick before it: what a
/// comparison judges up to that time.
pub fn simulate_from(
    plant: &mut dyn Plant,
    scenario: &Scenario,
    initial: &BodyState,
    progress: &mut dyn FnMut(u64),
) -> Run {
    let ts = scenario.ts();
    // Reserved up to a million samples (136 MB); a longer run grows the
    // vector as it goes rather than asking for all of it at once.
    let mut samples = Vec::with_capacity((scenario.ticks() as usize).saturating_add(1).min(1 << 20));
    let result = simulate_from_with(plant, scenario, initial, &mut |k, state, measurement, out| {
        samples.push(Sample::new(k as f64 * ts, state, &measurement.euler, out.loads.thrust));
        if k % 1000 == 0 || k == scenario.ticks() {
            progress(k);
        }
    });
    let trajectory =
        Trajectory { model: plant.name().to_owned(), scenario: scenario.name().to_owned(), samples };
    Run { trajectory, diverged: result.err() }
}

/// The loop itself: like [`simulate`], but hands each tick's state, what
/// the controller sensed of it, and the controller's output to `observe`
/// instead of recording a trajectory (the sweep computes its metrics on the
/// fly this way).
pub fn simulate_with(
    plant: &mut dyn Plant,
    scenario: &Scenario,
    observe: &mut dyn FnMut(u64, &BodyState, &Measurement, &ControlOutput),
) -> Result<(), RunError> {
    simulate_from_with(plant, scenario, &BodyState::at_rest_level(), observe)
}

/// [`simulate_with`] from `initial` instead of rest at the origin.
pub fn simulate_from_with(
    plant: &mut dyn Plant,
    scenario: &Scenario,
    initial: &BodyState,
    observe: &mut dyn FnMut(u64, &BodyState, &Measurement, &ControlOutput),
) -> Result<(), RunError> {
    simulate_from_until(plant, scenario, initial, &mut |k, state, measurement, output| {
        observe(k, state, measurement, output);
        ControlFlow::Continue(())
    })
    .map(|_| ())
}

/// [`simulate_from_with`] whose `observe` may stop the run (an output that
/// cannot be written, an interrupt): `Ok(Break(k))` when it stopped at tick
/// `k`, `Ok(Continue(()))` when the run completed.
pub fn simulate_from_until(
    plant: &mut dyn Plant,
    scenario: &Scenario,
    initial: &BodyState,
    observe: &mut dyn FnMut(u64, &BodyState, &Measurement, &ControlOutput) -> ControlFlow<()>,
) -> Result<ControlFlow<u64>, RunError> {
    let mut controller = Controller::new(*scenario.controller());
    plant.set_state(initial);
    let ts = scenario.ts();
    let events = scenario.events();
    let mut next_event = 0;
    for k in 0..=scenario.ticks() {
        // A payload change at tick k acts before the controller reads the
        // state: the row of tick k shows the state after it.
        while let Some(event) = events.get(next_event).filter(|e| e.tick == k) {
            plant.change_payload(&event.change);
            controller.set_nominal_mass(scenario.controller_mass_after(next_event));
            next_event += 1;
        }
        let Tick { state, measurement, output } = control(plant, &mut controller, &scenario.schedule().at(k));
        if let Err((channel, value, problem)) = check(&state, &measurement.euler, scenario) {
            return Err(RunError::Diverged {
                model: plant.name().to_owned(),
                scenario: scenario.name().to_owned(),
                time: k as f64 * ts,
                channel,
                value,
                problem,
            });
        }
        if observe(k, &state, &measurement, &output).is_break() {
            return Ok(ControlFlow::Break(k));
        }
        if k < scenario.ticks() {
            plant.advance(&output.loads, ts);
        }
    }
    Ok(ControlFlow::Continue(()))
}
