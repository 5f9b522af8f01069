//! `quadcog export`: a vehicle as MJCF or URDF.

use std::path::PathBuf;

use anyhow::Result;
use quadcog_output::write_file;

use crate::common::{Exit, Invocation, load_vehicle};

/// Write a vehicle (with a scenario's payload) as MJCF for MuJoCo or as
/// URDF for ROS tools, with the exact numbers of every part
/// (docs/interop.md).
#[derive(clap::Args)]
pub struct Args {
    /// A vehicle file, or a shipped scenario name or scenario file.
    vehicle: String,
    /// The format.
    #[arg(long, value_enum)]
    format: Format,
    /// The file to write (atomically).
    #[arg(long)]
    out: PathBuf,
}

/// The formats `quadcog export` writes.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Format {
    /// MuJoCo's MJCF.
    Mjcf,
    /// The ROS Unified Robot Description Format.
    Urdf,
}

/// Writes the file and flags the parts that are not physical rigid bodies.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let Args { vehicle, format, out } = args;
    let (vehicle, label) = load_vehicle(cx, &vehicle)?;
    let text = match format {
        Format::Mjcf => quadcog_interop::to_mjcf(&vehicle, &label),
        Format::Urdf => quadcog_interop::to_urdf(&vehicle, &label)?,
    };
    write_file(&out, |w| w.write_all(text.as_bytes()))?;
    let flagged = quadcog_interop::inspect(&vehicle).parts.into_iter().filter(|p| !p.physical);
    let flagged: Vec<String> = flagged.map(|p| p.name).collect();
    println!("wrote {} ({} bytes)", out.display(), text.len());
    if !flagged.is_empty() {
        println!(
            "note: not a physical rigid body, written exactly and flagged in the file: {} \
             (docs/interop.md: loading it in MuJoCo)",
            flagged.join(", ")
        );
    }
    Ok(Exit::Success)
}
