//! `quadcog golden`: every shipped scenario against its goldens, or the
//! goldens rewritten.

use quadcog_harness::BuildPlant;
use std::path::PathBuf;

use anyhow::Result;
use quadcog_harness::Run;
use quadcog_harness::golden::{check_golden, departures, read_golden, write_golden};
use quadcog_plant::BodyState;
use quadcog_report::golden::Moved;
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;

use crate::common::{Exit, Invocation, out_dir};
use quadcog_output::Staging;

/// Check every shipped scenario against its goldens, or rewrite them.
#[derive(clap::Args)]
pub struct Args {
    /// Rewrite the goldens from fresh runs.
    #[arg(long)]
    update: bool,
    /// Write DIR/golden-diff.md (per channel: first departure, largest
    /// and when) and a figure per model and scenario that moved.
    #[arg(long, value_name = "DIR", conflicts_with = "update")]
    diff: Option<PathBuf>,
    /// Only this shipped scenario (e.g. to write the goldens of a new
    /// one without rewriting the others).
    #[arg(long)]
    scenario: Option<String>,
}

/// Exit 1 when a golden moved.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    let Args { update, diff, scenario: only } = args;
    let mut ok = true;
    let mut moved = Vec::new();
    let names: Vec<String> =
        shipped_names().into_iter().filter(|n| only.as_deref().is_none_or(|o| o == n)).collect();
    anyhow::ensure!(
        !names.is_empty(),
        "--scenario {}: no shipped scenario of that name (see `quadcog scenarios`)",
        only.unwrap_or_default()
    );
    // --diff's folder is made ready, and an update staged, before anything
    // runs: an update that fails on one scenario replaces no golden.
    let diff_out = diff.as_deref().map(out_dir).transpose()?;
    let staging = update.then(Staging::open).transpose()?;
    let mut written = Vec::new();
    for name in names {
        let scenario = Scenario::resolve_in(&name, registry)?;
        for model in scenario.models() {
            let mut plant = scenario.build(model);
            let run = Run::record(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |_| {})
                .completed()?;
            if update {
                written.push(write_golden(&run, model)?);
                continue;
            }
            if let Err(e) = check_golden(&run, model) {
                println!("FAIL {e}");
                ok = false;
            } else {
                println!("PASS {name} {model}");
            }
            if diff.is_some() {
                let departures = departures(&run, model)?;
                let golden = read_golden(&name, model)?;
                let m = Moved { scenario: name.clone(), model: model.name().to_owned(), departures };
                moved.push((m, run, golden));
            }
        }
    }
    if let Some(staging) = staging {
        staging.commit()?;
        written.iter().for_each(|path| println!("wrote {}", path.display()));
    }
    if let (Some(dir), Some(staged)) = (&diff, diff_out) {
        let files = quadcog_report::golden::write_diff(dir, registry, &moved)?;
        staged.commit()?;
        println!(
            "wrote {} files to {} ({})",
            files.len(),
            dir.display(),
            dir.join("golden-diff.md").display()
        );
    }
    Ok(Exit::ok(ok))
}
