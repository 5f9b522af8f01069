//! The flights of a study, one step of the pipeline: a whole comparison
//! of one scenario flies the reference and every engine model at a
//! sequence of engine steps, the runs the verdict needs; then the verdict
//! (`quadcog-verdict`, which judges data and flies nothing), refining the
//! engine step automatically within a budget when a sequence is not yet
//! asymptotic. The pilot (the reference at its own settings) flies first,
//! with its own decisions; every other run follows them, in parallel
//! ([`Flights`], `quadcog_harness::pilot`).
#![allow(non_snake_case)]

use quadcog_harness::BuildPlant;
use std::num::NonZeroU32;

mod stop;
mod tracking;
use std::time::Instant;
pub use stop::{STOPPED, Stop};
pub use tracking::{Tracking, tracking};

use nalgebra::{UnitQuaternion, Vector3};
use quadcog_plant::BodyState;
use quadcog_vehicle::VehiclePlant;

use quadcog_harness::Trajectory;
use quadcog_harness::pilot::{Decisions, departures};
use quadcog_harness::{Run, RunError};
use quadcog_registry::{ModelKind, Registry};
use quadcog_scenario::Scenario;
use quadcog_verdict::{
    self as verdict, Inputs, MIN_BREAK_AMPLIFICATION, ModelVerdict, Outcome, REFERENCE_ORDER,
    REFERENCE_SHARE, Rule, Sequence, TWIN_PERTURBATION, Verdict,
};
use quadcog_verdict::{ChannelDiff, Convergence, Summary, channel_diffs};
use quadcog_verdict::{LADDER, ladder, richardson_of_order};

/// One run of a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RunKey {
    /// A model at an engine-step refinement (1 for the scenario's own; for
    /// the reference, its steps multiplied: `Model { reference, 2 }` is its
    /// error estimate's fine run, finer ones keep its error out of the
    /// band, [`reference_refinements`]).
    Model {
        /// The model.
        model: ModelKind,
        /// Engine step divisor.
        refinement: NonZeroU32,
    },
    /// The equation model from a perturbed initial state: how the flow
    /// amplifies perturbations.
    Twin(ModelKind),
    /// An engine model at its own step from the same perturbed state: its
    /// flow must amplify the perturbation as the equation model's does.
    EngineTwin(ModelKind),
}

impl RunKey {
    /// `compound`, `compound dt/2`, `equations dt/2`, `equations twin`.
    pub fn label(&self) -> String {
        match self {
            RunKey::Model { model, refinement } if *refinement == NonZeroU32::MIN => model.name().to_owned(),
            RunKey::Model { model, refinement } => format!("{model} dt/{refinement}"),
            RunKey::Twin(r) => format!("{r} twin"),
            RunKey::EngineTwin(a) => format!("{a} twin"),
        }
    }

    /// The plant of this run.
    pub fn build(&self, scenario: &Scenario) -> Box<dyn VehiclePlant + Send> {
        match *self {
            RunKey::Model { model, refinement } => scenario.build_refined(model, refinement),
            RunKey::Twin(r) => scenario.build(r),
            RunKey::EngineTwin(model) => scenario.build(model),
        }
    }

    /// The state of O this run starts from.
    pub fn initial(&self) -> BodyState {
        match self {
            RunKey::Twin(_) | RunKey::EngineTwin(_) => twin_start(),
            _ => BodyState::at_rest_level(),
        }
    }

    /// The pilot: the reference at its own settings.
    pub fn pilot(registry: &Registry) -> Self {
        RunKey::Model { model: registry.reference(), refinement: NonZeroU32::MIN }
    }

    /// Whether this run flies `model`'s copy of the vehicle (the reference's
    /// twin flies the reference's).
    pub fn flies(&self, model: ModelKind) -> bool {
        match *self {
            RunKey::Model { model: m, .. } | RunKey::EngineTwin(m) => m == model,
            RunKey::Twin(r) => model == r,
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

/// What a study will fly before it flies: its depth and the runs it
/// starts with ([`study_runs`]), computed once, so that a caller that
/// shows them (a bar per run, the memory they hold) and the study that
/// flies them ([`run_plan`]) read the same list.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    depth: Depth,
    runs: Vec<RunKey>,
    stop: Option<Stop>,
}

impl Plan {
    /// The plan of a study of the models of `registry` at `depth`.
    pub fn new(registry: &Registry, depth: Depth) -> Self {
        Plan { depth, runs: study_runs(registry, depth), stop: None }
    }

    /// The same plan, whose runs all end at their next tick once `stop`
    /// is requested (no verdict is then given: [`Stop`]).
    pub fn stopped_by(self, stop: Stop) -> Self {
        Plan { stop: Some(stop), ..self }
    }

    /// The depth.
    pub fn depth(&self) -> Depth {
        self.depth
    }

    /// The runs the study starts with (refinement may add more).
    pub fn runs(&self) -> &[RunKey] {
        &self.runs
    }
}

/// The runs a study of the models of `registry` starts with.
pub fn study_runs(registry: &Registry, depth: Depth) -> Vec<RunKey> {
    let mut keys = vec![RunKey::pilot(registry)];
    let levels: &[NonZeroU32] = match depth {
        Depth::Quick => &LADDER[..1],
        Depth::Verdict { .. } => {
            let fine = RunKey::Model { model: registry.reference(), refinement: LADDER[1] };
            keys.extend([fine, RunKey::Twin(registry.reference())]);
            keys.extend(registry.engines().into_iter().map(RunKey::EngineTwin));
            &LADDER[..3]
        }
    };
    for model in registry.engines() {
        keys.extend(levels.iter().map(|&refinement| RunKey::Model { model, refinement }));
    }
    keys
}

/// The most integration steps a study of `scenario` at `depth` may ask
/// for, before it flies: every run [`study_runs`] starts with and every
/// refinement [`Flights::refined_verdict`] may add. The reference: its
/// pilot and twin, and every refinement up to twice
/// [`MAX_REFERENCE_REFINEMENT`] (1 + 2 + ... + 128 + 1 = 256 flights of its
/// own steps); an engine: its twin and the ladder's first `max_levels`
/// rungs (at five, 1 + 2 + 4 + 8 + 16 + 1 = 32). A quick screen: one run
/// of each model.
pub fn worst_steps(scenario: &Scenario, depth: Depth) -> f64 {
    let reference = scenario.registry().reference();
    let (reference_runs, engine_runs) = match depth {
        Depth::Quick => (1.0, 1.0),
        Depth::Verdict { max_levels } => {
            let refinements = std::iter::successors(Some(1u32), |r| Some(2 * r))
                .take_while(|&r| r <= 2 * MAX_REFERENCE_REFINEMENT)
                .sum::<u32>();
            let rungs = LADDER[..max_levels.clamp(3, LADDER.len())].iter().map(|r| r.get()).sum::<u32>();
            (f64::from(refinements + 1), f64::from(rungs + 1))
        }
    };
    scenario.flight_steps(reference) * reference_runs
        + scenario.engines().into_iter().map(|m| scenario.flight_steps(m) * engine_runs).sum::<f64>()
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
    /// two levels, weighted for the engine's order), when the verdict ran.
    pub extrapolated: Option<Trajectory>,
}

/// Everything `quadcog compare` reports.
#[derive(Debug, Clone)]
pub struct Study {
    /// The scenario.
    pub scenario: Scenario,
    /// The equation model's run (the reference).
    pub reference: Trajectory,
    /// The reference the verdict judged the extrapolations against, when
    /// it ran: `reference` itself, or the reference flown finer where its
    /// own error would have decided a band ([`Verdict::reference_refinement`]).
    pub judged_reference: Option<Trajectory>,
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

/// One run of a study: its key, what it recorded, why it stopped early if
/// it did, and its wall-clock seconds.
#[derive(Debug, Clone)]
pub struct Flown {
    /// The run.
    pub key: RunKey,
    /// Its trajectory (shared: a slipped study keeps the runs the slip
    /// does not touch).
    pub trajectory: std::sync::Arc<Trajectory>,
    /// Why it stopped before the pilot's stop, if it did.
    pub diverged: Option<RunError>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Runs `keys` of `scenario` in parallel, each following `pilot` when given.
fn run_all(
    scenario: &Scenario,
    keys: &[RunKey],
    pilot: Option<&Decisions>,
    progress: &(dyn Fn(&RunKey, u64) + Sync),
    stop: Option<&Stop>,
) -> Vec<Flown> {
    std::thread::scope(|s| {
        let handles: Vec<_> = keys
            .iter()
            .map(|key| {
                s.spawn(move || {
                    let start = Instant::now();
                    let mut plant = key.build(scenario);
                    if let Some(stop) = stop {
                        plant = Box::new(stop::Stoppable { plant, stop: stop.clone() });
                    }
                    let run =
                        Run::record_following(plant.as_mut(), scenario, &key.initial(), pilot, &mut |k| {
                            progress(key, k)
                        });
                    Flown {
                        key: *key,
                        trajectory: std::sync::Arc::new(run.trajectory),
                        diverged: run.diverged,
                        seconds: start.elapsed().as_secs_f64(),
                    }
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a run thread panicked")).collect()
    })
}

/// The runs of one scenario under one pilot: the pilot's decisions and
/// every run that applied them (the pilot's own among them).
#[derive(Debug, Clone)]
pub struct Flights {
    /// The pilot's decisions.
    pub decisions: Decisions,
    /// Every run so far, the pilot first.
    pub runs: Vec<Flown>,
    /// Ends every run at its next tick once requested.
    stop: Option<Stop>,
}

impl Flights {
    /// Flies the pilot of `scenario` with its own decisions, then every
    /// other run of `keys` in parallel, following it.
    pub fn fly(scenario: &Scenario, keys: &[RunKey], progress: &(dyn Fn(&RunKey, u64) + Sync)) -> Self {
        Self::fly_until(scenario, keys, progress, None)
    }

    /// [`Flights::fly`], every run (those added later too) ending at its
    /// next tick once `stop` is requested.
    pub fn fly_until(
        scenario: &Scenario,
        keys: &[RunKey],
        progress: &(dyn Fn(&RunKey, u64) + Sync),
        stop: Option<Stop>,
    ) -> Self {
        let pilot = run_all(scenario, &[RunKey::pilot(scenario.registry())], None, progress, stop.as_ref());
        let decisions = Decisions::of(&pilot[0].trajectory);
        let mut flights = Self { decisions, runs: pilot, stop };
        flights.add(scenario, keys, progress);
        flights
    }

    /// Flies those of `keys` not flown yet, following the pilot.
    pub fn add(&mut self, scenario: &Scenario, keys: &[RunKey], progress: &(dyn Fn(&RunKey, u64) + Sync)) {
        let mut new: Vec<RunKey> = Vec::new();
        for k in keys {
            if self.get(k).is_none() && !new.contains(k) {
                new.push(*k);
            }
        }
        let flown = run_all(scenario, &new, Some(&self.decisions), progress, self.stop.as_ref());
        self.runs.extend(flown);
    }

    /// The flights of `slipped` (this scenario with a slip in `model`):
    /// the runs that fly `model` again, the others kept. A slip of the
    /// reference flies the pilot again; where its decisions moved, every
    /// run flies again under them.
    pub fn slipped(&self, slipped: &Scenario, model: ModelKind) -> Self {
        let keys: Vec<RunKey> = self.runs.iter().map(|f| f.key).collect();
        let (decisions, mut runs) = if model == slipped.registry().reference() {
            let pilot =
                run_all(slipped, &[RunKey::pilot(slipped.registry())], None, &|_, _| {}, self.stop.as_ref());
            (Decisions::of(&pilot[0].trajectory), pilot)
        } else {
            (self.decisions.clone(), Vec::new())
        };
        if decisions == self.decisions {
            runs.extend(self.runs.iter().filter(|f| !f.key.flies(model)).cloned());
        }
        let mut flights = Self { decisions, runs, stop: self.stop.clone() };
        flights.add(slipped, &keys, &|_, _| {});
        flights
    }

    /// The first run cut short by an outside engine's failure (a crash, a
    /// timeout, a malformed frame: [`RunError::Engine`]) or the
    /// controller's ([`RunError::Controller`]), if one was: no verdict is
    /// given on such runs (a caller reports the failure).
    pub fn engine_fault(&self) -> Option<&RunError> {
        self.runs.iter().filter_map(|f| f.diverged.as_ref()).find(|e| e.is_fault())
    }

    /// The trajectory of run `key`, if it flew.
    pub fn get(&self, key: &RunKey) -> Option<&Trajectory> {
        self.runs.iter().find(|f| f.key == *key).map(|f| f.trajectory.as_ref())
    }

    /// The verdict on what has flown ([`judge_lookup`]).
    pub fn verdict(&self, scenario: &Scenario) -> Verdict {
        judge_lookup(scenario, &|key| self.get(key))
    }

    /// The verdict, refining each INCONCLUSIVE engine model up to
    /// `max_levels` levels ([`refinements`]) and the reference wherever its
    /// own error would take more than [`REFERENCE_SHARE`] of a band
    /// ([`reference_refinements`]); the runs added stay.
    pub fn refined_verdict(
        &mut self,
        scenario: &Scenario,
        max_levels: usize,
        progress: &(dyn Fn(&RunKey, u64) + Sync),
    ) -> Verdict {
        let max_levels = max_levels.clamp(3, LADDER.len());
        let reference = scenario.registry().reference();
        loop {
            let v = self.verdict(scenario);
            let mut next = refinements(&v, max_levels);
            next.extend(reference_refinements(&v, reference));
            next.retain(|k| self.get(k).is_none());
            if next.is_empty() {
                return v;
            }
            self.add(scenario, &next, progress);
        }
    }
}

/// The most the reference's steps are multiplied by to keep its own error
/// out of the bands ([`REFERENCE_SHARE`]), each doubling 16 times less
/// error: RK4 at 64 and 128 times its steps (the judged run and its fine
/// run) flew paper-payload-0.2kg's 20 s in 0.12 s and 0.19 s against
/// 0.02 s at its own (`quadcog run` with `[integration.equations]
/// rk4_steps`, two cores), a few per cent of a verdict.
pub const MAX_REFERENCE_REFINEMENT: u32 = 64;

/// The reference's runs that keep its own error out of `verdict`'s bands:
/// where it takes more than [`REFERENCE_SHARE`] of the rest of one, the
/// reference at `2^d` times the refinement judged and its fine run, `d`
/// the doublings its order needs (`share / REFERENCE_SHARE` divided by
/// `2^p` each), up to [`MAX_REFERENCE_REFINEMENT`]; none otherwise.
pub fn reference_refinements(verdict: &Verdict, reference: ModelKind) -> Vec<RunKey> {
    let (share, now) = (verdict.reference_share(), verdict.reference_refinement);
    if share <= REFERENCE_SHARE || now >= MAX_REFERENCE_REFINEMENT || share.is_nan() {
        return Vec::new();
    }
    let doublings = ((share / REFERENCE_SHARE).log2() / REFERENCE_ORDER).ceil().clamp(1.0, 6.0) as u32;
    let rho = now.saturating_mul(1 << doublings).min(MAX_REFERENCE_REFINEMENT);
    [rho, 2 * rho]
        .into_iter()
        .filter_map(NonZeroU32::new)
        .map(|refinement| RunKey::Model { model: reference, refinement })
        .collect()
}

/// The reference's refinement judged in what `lookup` holds: the largest
/// power of two `rho` up to [`MAX_REFERENCE_REFINEMENT`] whose run and
/// `2 rho`'s are both there (1, the pilot and its fine run, at least).
fn reference_refinement<'a>(
    reference: ModelKind,
    lookup: &dyn Fn(&RunKey) -> Option<&'a Trajectory>,
) -> NonZeroU32 {
    let has = |rho: u32| {
        NonZeroU32::new(rho)
            .is_some_and(|refinement| lookup(&RunKey::Model { model: reference, refinement }).is_some())
    };
    let mut best = NonZeroU32::MIN;
    let mut rho = 1u32;
    while rho <= MAX_REFERENCE_REFINEMENT {
        if has(rho) && has(2 * rho) {
            best = NonZeroU32::new(rho).unwrap_or(NonZeroU32::MIN);
        }
        rho *= 2;
    }
    best
}

/// The runs the verdict needs, at `h`, `h/2`, `h/4`: the equation model's
/// three (reference, fine, twin) and each engine model's three.
pub fn verdict_runs(registry: &Registry) -> Vec<RunKey> {
    study_runs(registry, Depth::Verdict { max_levels: 3 })
}

/// The runs that refine `verdict`: the next level of each engine model
/// that has fewer than `max_levels` and is INCONCLUSIVE, or FAILs by its
/// band, on no column clearly outside it
/// ([`quadcog_verdict::ChannelVerdict::clearly_outside`]), with a column that first
/// left its band where the flow had amplified perturbations at least
/// [`MIN_BREAK_AMPLIFICATION`] times (there its expansion may have broken
/// before, which only a fourth level can test, [`quadcog_verdict::EXPANSION_SLACK`];
/// a column that left it earlier could only be preceded by a break of the
/// engine's own, and one clearly outside is a difference of the models:
/// neither can be rescued); none when nothing is left to refine.
pub fn refinements(verdict: &Verdict, max_levels: usize) -> Vec<RunKey> {
    let may_break = |m: &ModelVerdict| {
        let failing = || m.channels.iter().filter(|c| c.outcome == Outcome::Fail);
        m.rule == Rule::Band
            && !failing().any(|c| c.clearly_outside)
            && failing().any(|c| c.first_outside_amplification.is_some_and(|a| a >= MIN_BREAK_AMPLIFICATION))
    };
    verdict
        .models
        .iter()
        .filter(|m| m.engine_dt.len() < max_levels)
        .filter(|m| m.outcome == Outcome::Inconclusive || (m.outcome == Outcome::Fail && may_break(m)))
        .map(|m| RunKey::Model { model: m.model, refinement: LADDER[m.engine_dt.len()] })
        .collect()
}

/// Runs the study; `progress(run, ticks done)` is called from the worker
/// threads (runs added by refinement appear as they start). A run that
/// leaves the scenario's limits does not stop the study: it is recorded in
/// [`Study::diverged`] and everything is judged up to it.
pub fn run_study(scenario: &Scenario, depth: Depth, progress: &(dyn Fn(&RunKey, u64) + Sync)) -> Study {
    run_plan(scenario, &Plan::new(scenario.registry(), depth), progress)
}

/// [`run_study`] of a plan made for `scenario`'s registry.
pub fn run_plan(scenario: &Scenario, plan: &Plan, progress: &(dyn Fn(&RunKey, u64) + Sync)) -> Study {
    let depth = plan.depth;
    let mut flights = Flights::fly_until(scenario, &plan.runs, progress, plan.stop.clone());
    let verdict = match depth {
        Depth::Verdict { max_levels } => Some(flights.refined_verdict(scenario, max_levels, progress)),
        Depth::Quick => None,
    };
    let done = &flights.runs;
    let diverged: Vec<RunError> = done.iter().filter_map(|d| d.diverged.clone()).collect();
    let shortest = done.iter().map(|d| d.trajectory.samples.len()).min().unwrap_or(0);
    let find = |model: ModelKind, refinement: NonZeroU32| {
        let mut t = flights
            .get(&RunKey::Model { model, refinement })
            .cloned()
            .expect("every model ran at its own step");
        t.truncate(shortest);
        t
    };
    let reference = find(scenario.registry().reference(), NonZeroU32::MIN);
    let engines = scenario
        .models()
        .into_iter()
        .filter_map(|model| scenario.engine(model).map(|engine| (model, engine)))
        .map(|(model, engine)| {
            let run = find(model, NonZeroU32::MIN);
            let convergence = matches!(depth, Depth::Verdict { .. }).then(|| {
                let step = |r| engine.step(r);
                let runs = ladder::<3>().map(|r| find(model, r));
                Convergence::new(
                    model,
                    ladder::<3>().map(|r| step(r).dt),
                    step(NonZeroU32::MIN).substeps,
                    &reference,
                    [&runs[0], &runs[1], &runs[2]],
                )
            });
            let extrapolated = verdict.as_ref().and_then(|v: &Verdict| {
                let levels = v.models.iter().find(|m| m.model == model)?.engine_dt.len();
                let (b, c) = (LADDER[levels - 2], LADDER[levels - 1]);
                Some(richardson_of_order(&find(model, b), &find(model, c), engine.order))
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
    let judged_reference = verdict.as_ref().map(|v| {
        let refinement = NonZeroU32::new(v.reference_refinement).unwrap_or(NonZeroU32::MIN);
        find(scenario.registry().reference(), refinement)
    });
    let timings = done.iter().map(|d| (d.key.label(), d.seconds)).collect();
    Study { scenario: scenario.clone(), reference, judged_reference, engines, verdict, diverged, timings }
}

/// The verdict from runs looked up by key: the equation model, its fine
/// and twin runs, and each engine model at every refinement available from
/// `h` on (at least `h`, `h/2`, `h/4`). Panics if one of those is missing.
pub fn judge_lookup<'a>(scenario: &Scenario, lookup: &dyn Fn(&RunKey) -> Option<&'a Trajectory>) -> Verdict {
    let get = |key: RunKey| lookup(&key).expect("the verdict's runs ran");
    let r = scenario.registry().reference();
    let pilot = get(RunKey::pilot(scenario.registry()));
    let rho = reference_refinement(r, lookup);
    let judged = RunKey::Model { model: r, refinement: rho };
    let fine = RunKey::Model { model: r, refinement: rho.saturating_mul(LADDER[1]) };
    let inputs = Inputs {
        pilot,
        reference: get(judged),
        reference_fine: get(fine),
        twin: get(RunKey::Twin(r)),
        ticks: scenario.ticks(),
        ts: scenario.ts(),
        excitation_tick: scenario.first_excitation_tick(),
    };
    // Every run of one verdict applies the pilot's decisions: a run that
    // followed another pilot (a slipped reference's) would be judged on
    // another input sequence.
    let decisions = Decisions::of(pilot);
    let mut keys: Vec<RunKey> =
        [judged, fine].into_iter().filter(|k| *k != RunKey::pilot(scenario.registry())).collect();
    keys.push(RunKey::Twin(r));
    let sequences: Vec<Sequence<'_>> = scenario
        .models()
        .into_iter()
        .filter_map(|model| scenario.engine(model).map(|engine| (model, engine)))
        .map(|(model, engine)| {
            let levels: Vec<NonZeroU32> = LADDER
                .iter()
                .copied()
                .take_while(|&r| lookup(&RunKey::Model { model, refinement: r }).is_some())
                .collect();
            let step = |r| engine.step(r);
            let finest = step(*levels.last().expect("three levels"));
            Sequence {
                model,
                order: engine.order,
                engine_dt: levels.iter().map(|&r| step(r).dt).collect(),
                finest_steps_per_tick: (scenario.ts() / finest.dt).ceil() * finest.substeps as f64,
                runs: levels.iter().map(|&r| get(RunKey::Model { model, refinement: r })).collect(),
                twin: lookup(&RunKey::EngineTwin(model)),
            }
        })
        .collect();
    keys.extend(sequences.iter().flat_map(|s| {
        let model = s.model;
        let levels = s.runs.len();
        LADDER[..levels]
            .iter()
            .map(move |&refinement| RunKey::Model { model, refinement })
            .chain([RunKey::EngineTwin(model)])
    }));
    let actuator = *scenario.controller().actuator();
    let mut departed = Vec::new();
    for key in keys {
        let Some(run) = lookup(&key) else { continue };
        assert!(decisions.followed_by(run), "{} did not follow the pilot of this verdict", key.label());
        let d = departures(&key.label(), run, &actuator, scenario.limits());
        if !d.none() {
            departed.push(d);
        }
    }
    let verdict = verdict::judge(&inputs, &sequences);
    Verdict {
        effects: scenario.effects().into_iter().map(str::to_owned).collect(),
        departures: departed,
        reference_refinement: rho.get(),
        ..verdict
    }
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
            let Some(tol) = self.scenario.registry().engine(e.model).map(|e| e.screen) else {
                continue;
            };
            let bounds = [tol.angles, tol.z, tol.xy_relative];
            for ((group, value, unit), bound) in e.summary.parts().into_iter().zip(bounds) {
                out.push(ScreenCheck { model: e.model, group, value, unit, bound });
            }
        }
        out
    }

    /// True when the outcome is a pass.
    pub fn passed(&self) -> bool {
        self.outcome() == Outcome::Pass
    }
}
