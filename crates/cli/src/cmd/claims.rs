//! `quadcog claims`: the paper's claims measured on the shipped scenarios.

use std::path::PathBuf;

use anyhow::Result;
use quadcog_control_studies::claims::ClaimsStudy;
use quadcog_output::write_file;
use quadcog_report::claims::claims_document;
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;

use crate::common::{Exit, Invocation, bar, progress};

/// Measure the paper's claims (docs/model.md section 7) on the shipped
/// scenarios (20 s and 60 s runs, and the controller knowing the mass)
/// and print docs/paper-claims.md as markdown
#[derive(clap::Args)]
pub struct Args {
    /// Write the document to this file (atomically) instead of standard
    /// output.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Measures the claims and prints (or writes) the document.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    // The paper's claims are about its own plant with a payload fixed for
    // the run: the scenarios with payload events or further dynamics are
    // not among them.
    let scenarios: Vec<Scenario> = shipped_names()
        .iter()
        .map(|n| Scenario::resolve_in(n, registry))
        .filter(|s| s.as_ref().map_or(true, |s| s.is_papers()))
        .collect::<Result<_, _>>()?;
    let multi = progress();
    let pb = bar(&multi, 0, "claim runs");
    let study = ClaimsStudy::measure(&scenarios, &|done, total| {
        pb.set_length(total as u64);
        pb.set_position(done as u64);
    })?;
    pb.finish_and_clear();
    let document = claims_document(&study);
    match &args.out {
        Some(path) => {
            write_file(path, |w| w.write_all(document.as_bytes()))?;
            eprintln!("wrote {}", path.display());
        }
        None => print!("{document}"),
    }
    Ok(Exit::Success)
}
