//! `quadcog agreement`: every shipped scenario through the verdict, one
//! row each.

use std::path::PathBuf;

use anyhow::{Context, Result};
use quadcog_flights::{Depth, run_study};
use quadcog_report::tables;
use quadcog_scenario::shipped_names;

use crate::common::{Exit, Invocation, bar, check_doc, load, progress, write_into_doc};

/// Every shipped scenario through the verdict (three refinements): per
/// scenario the window, the amplification, each engine's outcome and
/// worst column, the observed orders. Prints markdown; --doc FILE also
/// writes it in place of FILE's table under the line naming
/// `quadcog agreement`.
#[derive(clap::Args)]
pub struct Args {
    /// The markdown file to write the table into.
    #[arg(long, value_name = "FILE")]
    doc: Option<PathBuf>,
}

/// Prints the table (and writes it into `--doc`).
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let marker = tables::generated_marker("quadcog agreement");
    if let Some(path) = &args.doc {
        check_doc(path, &marker)?;
    }
    let names = shipped_names();
    let multi = progress();
    let pb = bar(&multi, names.len() as u64, "scenarios");
    let mut rows = Vec::new();
    for name in &names {
        let scenario = load(name, cx)?;
        let study = run_study(&scenario, Depth::Verdict { max_levels: 3 }, &|_, _| {});
        let flown = quadcog_flights::tracking(&scenario, &study.reference);
        let controller = quadcog_report::words::controller(&scenario);
        let verdict = study.verdict.context("a verdict study has a verdict")?;
        rows.push(tables::AgreementRow { name: name.clone(), controller, tracking: flown, verdict });
        pb.inc(1);
    }
    pb.finish_and_clear();
    let table = tables::agreement_markdown(&rows);
    print!("{table}");
    if let Some(path) = &args.doc {
        write_into_doc(path, &marker, &table)?;
    }
    Ok(Exit::Success)
}
