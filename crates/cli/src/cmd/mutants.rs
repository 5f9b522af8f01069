//! `quadcog mutants`: the mutation guard's table, each deliberately wrong
//! equation model against the compound assembly on every shipped scenario.

use quadcog_harness::BuildPlant;
use std::path::PathBuf;

use anyhow::Result;
use quadcog_harness::Run;
use quadcog_mutants::Mutant;
use quadcog_plant::BodyState;
use quadcog_report::tables;
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;

use crate::common::{Exit, Invocation, check_doc, write_into_doc};

/// Run the deliberately wrong equation models of the mutation guard
/// against the compound assembly on every shipped scenario.
#[derive(clap::Args)]
pub struct Args {
    /// Also write the table into this markdown file, in place of the
    /// table under the line naming `quadcog mutants`.
    #[arg(long, value_name = "FILE")]
    doc: Option<PathBuf>,
}

/// Prints the table (and writes it into `--doc`).
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    let marker = tables::generated_marker("quadcog mutants");
    if let Some(path) = &args.doc {
        check_doc(path, &marker)?;
    }
    let names = shipped_names();
    let scenarios: Vec<Scenario> =
        names.iter().map(|n| Scenario::resolve_in(n, registry)).collect::<Result<_, _>>()?;
    let references: Vec<_> = scenarios
        .iter()
        .map(|s| {
            Run::record(
                s.build(quadcog_mutants::REFERENCE).as_mut(),
                s,
                &BodyState::at_rest_level(),
                &mut |_| {},
            )
            .completed()
        })
        .collect::<Result<_, _>>()?;
    let rows: Vec<_> = Mutant::ALL
        .iter()
        .map(|&m| {
            let outcomes = scenarios
                .iter()
                .zip(&references)
                .map(|(s, reference)| m.fits(s).then(|| m.judge(s, reference)));
            (m, outcomes.collect())
        })
        .collect();
    let table = tables::mutants_table(&names, &rows);
    print!("{table}");
    if let Some(path) = &args.doc {
        write_into_doc(path, &marker, &table)?;
    }
    Ok(Exit::Success)
}
