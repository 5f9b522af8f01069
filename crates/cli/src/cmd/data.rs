//! `quadcog data`: where the shipped data is read from.

use anyhow::Result;
use quadcog_input::data::DataDir;

use crate::common::Exit;

/// Say where the shipped scenarios, vehicles, goldens and outside engines
/// are read from: QUADCOG_DATA, the checkout the binary was built in, or
/// the binary's own copy, unpacked into $XDG_DATA_HOME/quadcog/VERSION
/// (docs/install.md).
#[derive(clap::Args)]
pub struct Args {}

/// Prints the data directory, where it came from, and its two folders.
pub fn run(_: Args, data: &DataDir) -> Result<Exit> {
    println!("data directory: {} ({})", data.root.display(), data.from);
    println!("fixtures: {}", quadcog_input::fixtures_dir().display());
    println!("engines: {}", data.root.join("engines").display());
    println!("carried: {} files, digest {}", quadcog_shipped::carried(), quadcog_shipped::DIGEST);
    Ok(Exit::Success)
}
