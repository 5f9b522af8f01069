//! `quadcog inspect`: a vehicle's composite mass properties.

use anyhow::Result;

use crate::common::{Exit, Invocation, load_vehicle};

/// The composite mass properties of a vehicle (with a scenario's
/// payload): mass, the CoG from O, the inertia about O and about the
/// CoG, the principal axes, whether the composite and each part is a
/// physical rigid body, the rotor points and a table of the parts.
#[derive(clap::Args)]
pub struct Args {
    /// A vehicle file, or a shipped scenario name or scenario file.
    vehicle: String,
    /// Print one JSON object instead of text (keys in docs/interop.md).
    #[arg(long)]
    json: bool,
}

/// Prints the report, as text or JSON.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let (vehicle, _) = load_vehicle(cx, &args.vehicle)?;
    let report = quadcog_interop::inspect(&vehicle);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{report}");
    }
    Ok(Exit::Success)
}
