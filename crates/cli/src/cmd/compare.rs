//! `quadcog compare`: every model through the verdict (or the quick
//! screen), with the report, figures and verdict.json.

use std::collections::HashMap;
use std::sync::Mutex;

use anyhow::Result;
use indicatif::ProgressBar;
use quadcog_flights::{Depth, Plan, run_plan};
use quadcog_harness::Sample;
use quadcog_mutants::Slip;
use quadcog_report::study::write_study;
use quadcog_verdict::DEFAULT_MAX_LEVELS;

use crate::common::{Exit, Invocation, StudyTarget, bar, load, out_dir, progress};

/// Run every model, judge the engines on their convergence sequence, write
/// CSVs, plots, report.md and verdict.json; exit 0 pass, 1 fail, 3
/// inconclusive.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: StudyTarget,
    /// Only the quick screen: one run per model at its own engine step
    /// against fixed screening tolerances (no verdict).
    #[arg(long)]
    quick: bool,
    /// Make one model wrong on purpose: MODEL:PATH=FACTOR multiplies one
    /// number of that model's copy of the vehicle or payload (PATH as in
    /// the vehicle file, arrays 0-based: `part.NAME.mass`,
    /// `part.NAME.inertia.I`, `part.NAME.position.I`,
    /// `rotor.INDEX.joint.I`, `rotor.INDEX.motor.mass`,
    /// `rotor.INDEX.propeller.mass`, `rotor.INDEX.reaction_sign`,
    /// `payload.mass`, `payload.position.I`). Repeatable.
    #[arg(long)]
    slip: Vec<String>,
    /// Fly only the first S seconds of the scenario (a whole number of
    /// controller periods; its events and wind within them).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
}

/// Flies the study, writes its files, prints each verdict's line.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    let Args { target: StudyTarget { scenario, out }, quick, slip, duration } = args;
    let depth = if quick { Depth::Quick } else { Depth::Verdict { max_levels: DEFAULT_MAX_LEVELS } };
    let mut scenario = load(&scenario, cx)?;
    if let Some(d) = duration {
        scenario = scenario.with_duration(d)?;
    }
    for slip in &slip {
        let slip = Slip::parse_in(slip, registry).map_err(|e| anyhow::anyhow!("--slip {e}"))?;
        scenario = slip.apply(&scenario)?;
    }
    let what = match depth {
        Depth::Quick => "the screen, a run of each model",
        Depth::Verdict { .. } => "the study at its worst (every refinement the verdict may add)",
    };
    cx.within_budget(scenario.origin(), what, quadcog_flights::worst_steps(&scenario, depth))?;
    let staged = out_dir(&out)?;
    // The vehicle's conventions, before the verdict: a failure is said,
    // and the flights still run (a bad vehicle may be studied on purpose).
    let preflight = crate::preflight::lines(&crate::preflight::scenario(&scenario));
    crate::preflight::print(&preflight);
    // A study holds every run's trajectory: say how much.
    let plan = Plan::new(scenario.registry(), depth);
    let runs = plan.runs().len();
    let per_tick = std::mem::size_of::<Sample>() + std::mem::size_of::<quadcog_harness::Command>();
    let bytes = runs as f64 * (scenario.ticks() + 1) as f64 * per_tick as f64;
    eprintln!(
        "holding {runs} trajectories of {} samples in memory: {:.0} MB (each refinement level adds two more)",
        scenario.ticks() + 1,
        bytes / 1e6
    );
    let multi = progress();
    // One bar per run, created when the run first reports (refinement adds
    // runs while the study goes on).
    let bars: Mutex<HashMap<String, ProgressBar>> = Mutex::new(HashMap::new());
    for key in plan.runs() {
        bars.lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key.label(), bar(&multi, scenario.ticks(), &key.label()));
    }
    let study = run_plan(&scenario, &plan, &|key, k| {
        let mut bars = bars.lock().unwrap_or_else(|e| e.into_inner());
        bars.entry(key.label())
            .or_insert_with(|| bar(&multi, scenario.ticks(), &key.label()))
            .set_position(k);
    });
    bars.into_inner().unwrap_or_else(|e| e.into_inner()).values().for_each(ProgressBar::finish_and_clear);
    // An outside engine that failed leaves no verdict: its line, nothing
    // written.
    if let Some(fault) = study.diverged.iter().find(|e| e.is_fault()) {
        anyhow::bail!("{fault}");
    }
    let files = write_study(&out, &study, &preflight)?;
    staged.commit()?;
    for (outcome, line) in quadcog_report::words::study_lines(&study) {
        println!("{} {line}", outcome.label());
    }
    println!(
        "{}; wrote {} files to {} (report: {})",
        study.outcome().label(),
        files.len(),
        out.display(),
        out.join("report.md").display()
    );
    Ok(Exit::of(study.outcome()))
}
