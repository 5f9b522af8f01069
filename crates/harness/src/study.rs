//! A whole comparison of one scenario: the equation model, both rapier
//! assemblies, optionally their convergence study, run in parallel.

use std::num::NonZeroU32;
use std::time::Instant;

use quadcog_multibody::Assembly;

use crate::compare::{Convergence, ORDER_RANGE, REFINEMENTS, RICHARDSON_GAIN, Summary, Tolerance};
use crate::models::ModelKind;
use crate::run::{RunError, simulate};
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;

/// One run of a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunKey {
    /// The model.
    pub model: ModelKind,
    /// Engine step divisor (1 for the scenario's own settings).
    pub refinement: NonZeroU32,
}

impl RunKey {
    /// `compound`, `compound dt/2`, ...
    pub fn label(&self) -> String {
        if self.refinement == NonZeroU32::MIN {
            self.model.name().to_owned()
        } else {
            format!("{} dt/{}", self.model, self.refinement)
        }
    }
}

/// The runs a study needs.
pub fn study_runs(with_convergence: bool) -> Vec<RunKey> {
    let mut keys = vec![RunKey { model: ModelKind::Equations, refinement: NonZeroU32::MIN }];
    for assembly in ModelKind::ENGINES {
        let refinements: &[NonZeroU32] = if with_convergence { &REFINEMENTS } else { &REFINEMENTS[..1] };
        keys.extend(refinements.iter().map(|&refinement| RunKey { model: assembly.into(), refinement }));
    }
    keys
}

/// An engine model's results in a study.
#[derive(Debug, Clone)]
pub struct EngineResult {
    /// The model.
    pub model: Assembly,
    /// Its run at the scenario's engine settings.
    pub run: Trajectory,
    /// Difference from the equation model.
    pub summary: Summary,
    /// The convergence study, if it was run.
    pub convergence: Option<Convergence>,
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
    /// Wall-clock seconds of each run.
    pub timings: Vec<(String, f64)>,
}

/// Runs the study; `progress(run index, ticks done)` is called from the
/// worker threads.
pub fn run_study(
    scenario: &Scenario,
    with_convergence: bool,
    progress: &(dyn Fn(usize, u64) + Sync),
) -> Result<Study, RunError> {
    let keys = study_runs(with_convergence);
    let results: Vec<Result<(Trajectory, f64), RunError>> = std::thread::scope(|s| {
        let handles: Vec<_> = keys
            .iter()
            .enumerate()
            .map(|(i, key)| {
                s.spawn(move || {
                    let start = Instant::now();
                    let mut plant = key.model.build_refined(scenario, key.refinement);
                    let run = simulate(plant.as_mut(), scenario, &mut |k| progress(i, k))?;
                    Ok((run, start.elapsed().as_secs_f64()))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a run thread panicked")).collect()
    });
    let mut runs = Vec::new();
    let mut timings = Vec::new();
    for (key, result) in keys.iter().zip(results) {
        let (run, seconds) = result?;
        timings.push((key.label(), seconds));
        runs.push((*key, run));
    }
    let find = |model: ModelKind, refinement: NonZeroU32| {
        runs.iter().find(|(k, _)| k.model == model && k.refinement == refinement).map(|(_, r)| r)
    };
    // Every key of study_runs ran: a missing one is a bug here, not bad input.
    let reference = find(ModelKind::Equations, NonZeroU32::MIN).expect("the reference run").clone();
    let engines = ModelKind::ENGINES
        .iter()
        .map(|&assembly| {
            let model = ModelKind::from(assembly);
            let run = find(model, NonZeroU32::MIN).expect("every engine ran").clone();
            let convergence = with_convergence.then(|| {
                let options = |r| scenario.engine_options(assembly).refined(r);
                Convergence::new(
                    assembly,
                    REFINEMENTS.map(|r| options(r).max_engine_dt()),
                    options(NonZeroU32::MIN).substeps().get(),
                    &reference,
                    REFINEMENTS.map(|r| find(model, r).expect("refined run")),
                )
            });
            EngineResult { model: assembly, summary: Summary::of(&reference, &run), run, convergence }
        })
        .collect();
    Ok(Study { scenario: scenario.clone(), reference, engines, timings })
}

impl Study {
    /// Every tolerance check as (passed, line).
    pub fn verdicts(&self) -> Vec<(bool, String)> {
        let mut out = Vec::new();
        for e in &self.engines {
            let tol = Tolerance::of(e.model);
            let bounds = [tol.angles, tol.z, tol.xy_relative];
            for ((name, value, unit), bound) in e.summary.parts().iter().zip(bounds) {
                let pass = *value <= bound;
                out.push((
                    pass,
                    format!(
                        "{} vs equations, {name}: {value:.3e} {unit} (tolerance {bound:.1e})",
                        e.model.name()
                    ),
                ));
            }
            if let Some(c) = &e.convergence {
                let failures = c.failures();
                let orders = c.orders();
                let gains = c.richardson_gains();
                out.push((
                    failures.is_empty(),
                    format!(
                        "{} convergence: observed orders {:.3}/{:.3}/{:.3} and {:.3}/{:.3}/{:.3} (angles/z/xy, in [{}, {}]), \
                         Richardson {:.0}x/{:.0}x/{:.0}x closer (>= {RICHARDSON_GAIN}x){}",
                        e.model.name(),
                        orders[0][0],
                        orders[0][1],
                        orders[0][2],
                        orders[1][0],
                        orders[1][1],
                        orders[1][2],
                        ORDER_RANGE.start(),
                        ORDER_RANGE.end(),
                        gains[0],
                        gains[1],
                        gains[2],
                        if failures.is_empty() { String::new() } else { format!(": {}", failures.join("; ")) }
                    ),
                ));
            }
        }
        out
    }

    /// True when every check passed.
    pub fn passed(&self) -> bool {
        self.verdicts().iter().all(|(p, _)| *p)
    }
}
