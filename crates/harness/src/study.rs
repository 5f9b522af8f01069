//! A whole comparison of one scenario: the equation model, both rapier
//! assemblies at a sequence of engine steps, the runs the verdict needs,
//! run in parallel; then the verdict ([`crate::verdict`]), refining the
//! engine step automatically within a budget when a sequence is not yet
//! asymptotic.

use std::num::NonZeroU32;
use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use quadcog_plant::BodyState;
use quadcog_vehicle::VehiclePlant;

use crate::compare::{ChannelDiff, Convergence, REFINEMENTS, Summary, channel_diffs};
use crate::convergence::{LADDER, richardson};
use crate::registry::ModelKind;
use crate::run::{Run, RunError};
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use crate::verdict::{
    self, Inputs, Outcome, Rule, Sequence, TWIN_PERTURBATION, VERDICT_REFINEMENTS, Verdict,
};

/// One run of a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RunKey {
    /// A model at an engine-step refinement (1 for the scenario's own).
    Model {
        /// The model.
        model: ModelKind,
        /// Engine step divisor.
        refinement: NonZeroU32,
    },
    /// The reference at refinement 2 (the equation model with twice its
    /// RK4 steps): its own error.
    ReferenceFine,
    /// The equation model from a perturbed initial state: how the flow
    /// amplifies perturbations.
    Twin,
    /// An engine model at its own step from the same perturbed state: its
    /// flow must amplify the perturbation as the equation model's does.
    EngineTwin(ModelKind),
}

impl RunKey {
    /// `compound`, `compound dt/2`, `equations 2x RK4`, `equations twin`.
    pub fn label(&self) -> String {
        match self {
            RunKey::Model { model, refinement } if *refinement == NonZeroU32::MIN => model.name().to_owned(),
            RunKey::Model { model, refinement } => format!("{model} dt/{refinement}"),
            RunKey::ReferenceFine => format!("{} 2x RK4", ModelKind::reference()),
            RunKey::Twin => format!("{} twin", ModelKind::reference()),
            RunKey::EngineTwin(a) => format!("{a} twin"),
        }
    }

    /// The plant of this run.
    pub fn build(&self, scenario: &Scenario) -> Box<dyn VehiclePlant + Send> {
        match *self {
            RunKey::Model { model, refinement } => model.build_refined(scenario, refinement),
            RunKey::ReferenceFine => ModelKind::reference().build_refined(scenario, LADDER[1]),
            RunKey::Twin => ModelKind::reference().build(scenario),
            RunKey::EngineTwin(model) => model.build(scenario),
        }
    }

    /// The state of O this run starts from.
    pub fn initial(&self) -> BodyState {
        match self {
            RunKey::Twin | RunKey::EngineTwin(_) => twin_start(),
            _ => BodyState::at_rest_level(),
        }
    }
}

/// Rest at the origin, every component of the state of O moved by
/// [`TWIN_PERTURBATION`] (m, rad, m/s, rad/s).
pub fn twin_start() -> BodyState {
    let d = TWIN_PERTURBATION;
    BodyState {
        p_GO_G: Vector3::repeat(d),
        q_GB: UnitQuaternion::from_scaled_axis(Vector3::repeat(d)),
        v_GO_B: Vector3::repeat(d),
        w_GB_B: Vector3::repeat(d),
    }
}

/// How much a comparison does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// One run per model at its own engine step, judged by the fixed
    /// screening tolerances (`quadcog compare --quick`): a screen, not a
    /// verdict.
    Quick,
    /// The verdict on the convergence sequence, with at most `max_levels`
    /// engine steps per model (3 to 5: `h` to `h/16`).
    Verdict {
        /// Engine steps per model at most.
        max_levels: usize,
    },
}

/// The runs a study starts with.
pub fn study_runs(depth: Depth) -> Vec<RunKey> {
    let mut keys = vec![RunKey::Model { model: ModelKind::reference(), refinement: NonZeroU32::MIN }];
    let levels: &[NonZeroU32] = match depth {
        Depth::Quick => &REFINEMENTS[..1],
        Depth::Verdict { .. } => {
            keys.extend([RunKey::ReferenceFine, RunKey::Twin]);
            keys.extend(ModelKind::engines().into_iter().map(RunKey::EngineTwin));
            &VERDICT_REFINEMENTS[..3]
        }
    };
    for model in ModelKind::engines() {
        keys.extend(levels.iter().map(|&refinement| RunKey::Model { model, refinement }));
    }
    keys
}

/// One check of the quick screen: a group of channels of one engine model
/// at its own step against its fixed tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenCheck {
    /// The engine model.
    pub model: ModelKind,
    /// `angles`, `z` or `x, y`.
    pub group: &'static str,
    /// Largest difference from the reference.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// The tolerance.
    pub bound: f64,
}

impl ScreenCheck {
    /// Within the tolerance.
    pub fn passed(&self) -> bool {
        self.value <= self.bound
    }
}

/// An engine model's results in a study.
#[derive(Debug, Clone)]
pub struct EngineResult {
    /// The model.
    pub model: ModelKind,
    /// Its run at the scenario's engine settings.
    pub run: Trajectory,
    /// Difference from the equation model, channel by channel.
    pub diffs: Vec<ChannelDiff>,
    /// Difference from the equation model (the screen's numbers).
    pub summary: Summary,
    /// The classic convergence table over dt, dt/2, dt/4, when the verdict
    /// ran.
    pub convergence: Option<Convergence>,
    /// The Richardson extrapolation `R` the verdict judged (from the finest
    /// two levels), when the verdict ran.
    pub extrapolated: Option<Trajectory>,
}

/// Everything `quadcog compare` reports.
#[derive(Debug, Clone)]
pub struct Study {
    /// The scenario.
    pub scenario: Scenario,
    /// The equation model's run (the reference).
    pub reference: Trajectory,
    /// Compound and welded.
    pub engines: Vec<EngineResult>,
    /// The verdict, unless the study was a quick screen.
    pub verdict: Option<Verdict>,
    /// Runs that left the scenario's limits (every trajectory is then cut
    /// to the shortest).
    pub diverged: Vec<RunError>,
    /// Wall-clock seconds of each run.
    pub timings: Vec<(String, f64)>,
}

type Done = (RunKey, Trajectory, Option<RunError>, f64);

fn run_all(scenario: &Scenario, keys: &[RunKey], progress: &(dyn Fn(&RunKey, u64) + Sync)) -> Vec<Done> {
    std::thread::scope(|s| {
        let handles: Vec<_> = keys
            .iter()
            .map(|key| {
                s.spawn(move || {
                    let start = Instant::now();
                    let mut plant = key.build(scenario);
                    let run =
                        Run::record(plant.as_mut(), scenario, &key.initial(), &mut |k| progress(key, k));
                    (*key, run.trajectory, run.diverged, start.elapsed().as_secs_f64())
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a run thread panicked")).collect()
    })
}

/// Runs `keys` of `scenario` in parallel: each trajectory, as far as it
/// got before leaving the limits (what [`judge_lookup`] judges).
pub fn run_keys(
    scenario: &Scenario,
    keys: &[RunKey],
    progress: &(dyn Fn(&RunKey, u64) + Sync),
) -> Vec<(RunKey, Trajectory)> {
    run_all(scenario, keys, progress).into_iter().map(|d| (d.0, d.1)).collect()
}

/// The runs the verdict needs, at `h`, `h/2`, `h/4`: the equation model's
/// three (reference, fine, twin) and each engine model's three.
pub fn verdict_runs() -> Vec<RunKey> {
    study_runs(Depth::Verdict { max_levels: 3 })
}

/// The runs that refine `verdict`: the next level of each INCONCLUSIVE
/// engine model that has fewer than `max_levels`; none when nothing is
/// left to refine. A model INCONCLUSIVE by the `ties` rule is not refined:
/// a tie's allowance is first order in the step (the levels' departures
/// from the limit) and the convergence band second order, so a finer level
/// leaves more of the band to the ties, not less.
pub fn refinements(verdict: &Verdict, max_levels: usize) -> Vec<RunKey> {
    verdict
        .models
        .iter()
        .filter(|m| {
            m.outcome == Outcome::Inconclusive && m.rule != Rule::Ties && m.engine_dt.len() < max_levels
        })
        .map(|m| RunKey::Model { model: m.model, refinement: VERDICT_REFINEMENTS[m.engine_dt.len()] })
        .collect()
}

/// Runs the study; `progress(run, ticks done)` is called from the worker
/// threads (runs added by refinement appear as they start). A run that
/// leaves the scenario's limits does not stop the study: it is recorded in
/// [`Study::diverged`] and everything is judged up to it.
pub fn run_study(scenario: &Scenario, depth: Depth, progress: &(dyn Fn(&RunKey, u64) + Sync)) -> Study {
    let mut done = run_all(scenario, &study_runs(depth), progress);
    let mut verdict = None;
    if let Depth::Verdict { max_levels } = depth {
        let max_levels = max_levels.clamp(3, VERDICT_REFINEMENTS.len());
        loop {
            let v = judge_runs(scenario, &done);
            let next = refinements(&v, max_levels);
            if next.is_empty() {
                verdict = Some(v);
                break;
            }
            done.extend(run_all(scenario, &next, progress));
        }
    }
    let diverged: Vec<RunError> = done.iter().filter_map(|d| d.2.clone()).collect();
    let shortest = done.iter().map(|d| d.1.samples.len()).min().unwrap_or(0);
    let find = |model: ModelKind, refinement: NonZeroU32| {
        let mut t = done
            .iter()
            .find(|d| d.0 == RunKey::Model { model, refinement })
            .map(|d| d.1.clone())
            .expect("every model ran at its own step");
        t.truncate(shortest);
        t
    };
    let reference = find(ModelKind::reference(), NonZeroU32::MIN);
    let engines = ModelKind::engines()
        .into_iter()
        .map(|model| {
            let run = find(model, NonZeroU32::MIN);
            let convergence = matches!(depth, Depth::Verdict { .. }).then(|| {
                let step = |r| model.step(scenario, r).expect("an engine has a step");
                let runs = REFINEMENTS.map(|r| find(model, r));
                Convergence::new(
                    model,
                    REFINEMENTS.map(|r| step(r).dt),
                    step(NonZeroU32::MIN).substeps,
                    &reference,
                    [&runs[0], &runs[1], &runs[2]],
                )
            });
            let extrapolated = verdict.as_ref().and_then(|v: &Verdict| {
                let levels = v.models.iter().find(|m| m.model == model)?.engine_dt.len();
                let (b, c) = (VERDICT_REFINEMENTS[levels - 2], VERDICT_REFINEMENTS[levels - 1]);
                Some(richardson(&find(model, b), &find(model, c)))
            });
            let diffs = channel_diffs(&reference, &run);
            EngineResult {
                model,
                summary: Summary::from_diffs(&diffs, &reference),
                diffs,
                run,
                convergence,
                extrapolated,
            }
        })
        .collect();
    let timings = done.iter().map(|d| (d.0.label(), d.3)).collect();
    Study { scenario: scenario.clone(), reference, engines, verdict, diverged, timings }
}

/// The verdict on what has run so far.
fn judge_runs(scenario: &Scenario, done: &[Done]) -> Verdict {
    judge_lookup(scenario, &|key| done.iter().find(|d| d.0 == *key).map(|d| &d.1))
}

/// The largest change one volt on one motor, held for one controller
/// period, makes to the state relative to unit scales: the thrust's
/// `a ts / m` on a velocity, its moment `a l ts / I` and the reaction
/// torque's `c ts / I` on a rate, with the smallest principal inertia about
/// the CoG; for the vehicle without its payload (lighter, and with less
/// inertia, than with any).
fn volt_effect(scenario: &Scenario) -> f64 {
    let vehicle = scenario.vehicle().without_payload();
    let (a, mp) = (vehicle.actuator(), vehicle.mass_properties());
    let i_min = mp.I_C_B.symmetric_eigenvalues().min();
    scenario.ts() * (a.a / mp.mass).max(a.a * vehicle.arm_length() / i_min).max(a.c / i_min)
}

/// The verdict from runs looked up by key: the equation model, its fine
/// and twin runs, and each engine model at every refinement available from
/// `h` on (at least `h`, `h/2`, `h/4`). Panics if one of those is missing.
pub fn judge_lookup<'a>(scenario: &Scenario, lookup: &dyn Fn(&RunKey) -> Option<&'a Trajectory>) -> Verdict {
    let get = |key: RunKey| lookup(&key).expect("the verdict's runs ran");
    let reference = get(RunKey::Model { model: ModelKind::reference(), refinement: NonZeroU32::MIN });
    let inputs = Inputs {
        reference,
        reference_fine: get(RunKey::ReferenceFine),
        twin: get(RunKey::Twin),
        ticks: scenario.ticks(),
        ts: scenario.ts(),
        volt_limits: {
            let a = scenario.controller().actuator();
            (a.v_min, a.v_max)
        },
        excitation_tick: scenario.first_excitation_tick(),
        volt_effect: volt_effect(scenario),
        limits: *scenario.limits(),
    };
    let sequences: Vec<Sequence<'_>> = ModelKind::engines()
        .into_iter()
        .map(|model| {
            let levels: Vec<NonZeroU32> = VERDICT_REFINEMENTS
                .iter()
                .copied()
                .take_while(|&r| lookup(&RunKey::Model { model, refinement: r }).is_some())
                .collect();
            let step = |r| model.step(scenario, r).expect("an engine has a step");
            let finest = step(*levels.last().expect("three levels"));
            Sequence {
                model,
                order: model.engine().expect("an engine").order,
                engine_dt: levels.iter().map(|&r| step(r).dt).collect(),
                finest_steps_per_tick: (scenario.ts() / finest.dt).ceil() * finest.substeps as f64,
                runs: levels.iter().map(|&r| get(RunKey::Model { model, refinement: r })).collect(),
                twin: lookup(&RunKey::EngineTwin(model)),
            }
        })
        .collect();
    let verdict = verdict::judge(&inputs, &sequences);
    Verdict { effects: scenario.effects().into_iter().map(str::to_owned).collect(), ..verdict }
}

impl Study {
    /// The outcome: the verdict's, or the screen's (pass or fail) for a
    /// quick study.
    pub fn outcome(&self) -> Outcome {
        match &self.verdict {
            Some(v) => v.verdict,
            None if self.screen().iter().all(ScreenCheck::passed) && self.diverged.is_empty() => {
                Outcome::Pass
            }
            None => Outcome::Fail,
        }
    }

    /// The quick screen: each engine model at its own step against its
    /// fixed screening tolerances, check by check.
    pub fn screen(&self) -> Vec<ScreenCheck> {
        let mut out = Vec::new();
        for e in &self.engines {
            let tol = e.model.engine().expect("an engine").screen;
            let bounds = [tol.angles, tol.z, tol.xy_relative];
            for ((group, value, unit), bound) in e.summary.parts().into_iter().zip(bounds) {
                out.push(ScreenCheck { model: e.model, group, value, unit, bound });
            }
        }
        out
    }

    /// The lines a person reads, as (outcome, line): the verdict of each
    /// engine model, or the screen's lines ([`crate::words::study_lines`]).
    pub fn verdicts(&self) -> Vec<(Outcome, String)> {
        crate::words::study_lines(self)
    }

    /// True when the outcome is a pass.
    pub fn passed(&self) -> bool {
        self.outcome() == Outcome::Pass
    }
}
