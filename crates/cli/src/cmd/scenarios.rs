//! `quadcog scenarios`: the shipped scenarios, one line each.

use crate::common::Invocation;
use anyhow::{Context, Result};
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;

use crate::common::Exit;

/// List the shipped scenarios.
#[derive(clap::Args)]
pub struct Args {}

/// Prints each shipped scenario's name and description.
pub fn run(_: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    for name in shipped_names() {
        let s = Scenario::resolve_in(&name, registry).with_context(|| format!("shipped scenario {name}"))?;
        println!("{name:24} {}", s.description());
    }
    Ok(Exit::Success)
}
