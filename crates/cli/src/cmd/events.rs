//! `quadcog events`: what each payload change of a scenario does.

use std::path::PathBuf;

use anyhow::Result;

use crate::common::{Exit, Invocation, load, out_dir};

/// What each payload change of a scenario does: its transient against
/// the run without it, with the controller compensating the
/// payload-free mass and told the mass aboard. Writes
/// DIR/events-SCENARIO.md and a figure.
#[derive(clap::Args)]
pub struct Args {
    /// A shipped scenario name or a TOML file (with `[[event]]`s).
    scenario: String,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// Measures the transients, writes the page and the figure.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let scenario = load(&args.scenario, cx)?;
    anyhow::ensure!(
        !scenario.events().is_empty(),
        "{}: no [[event]] to measure",
        scenario.origin().display()
    );
    // Two controllers, each flying each event with and without it (a run
    // no longer than the scenario).
    let runs = 4 * scenario.events().len();
    cx.within_budget(
        scenario.origin(),
        &format!("{runs} runs of equations"),
        runs as f64 * scenario.flight_steps(quadcog_models::REFERENCE),
    )?;
    let staged = out_dir(&args.out)?;
    let transients = quadcog_control_studies::events::transients(&scenario)?;
    let files = quadcog_report::events::write_events(&args.out, scenario.name(), &transients)?;
    staged.commit()?;
    print!("{}", quadcog_report::events::events_table(scenario.name(), &transients));
    eprintln!("wrote {} files to {}", files.len(), args.out.display());
    Ok(Exit::Success)
}
