//! `quadcog check`: a vehicle's conventions before any flight.

use std::path::Path;

use anyhow::{Context, Result};

use crate::common::{Exit, Invocation, load};
use crate::preflight::{self, Configuration};

/// A vehicle's conventions before any flight: its allocation matrix
/// (rank, conditioning, the axes each command moves alone), the spin
/// directions, the thrust axes, hover inside the voltage range with the
/// margin left on each axis, the CoG inside the rotors' polygon, and
/// whether the controller's mixer fits (reported; it does not change the
/// exit code). Exit 0 when the vehicle's checks hold, 1 when one fails, 2
/// for bad input (docs/interop.md).
#[derive(clap::Args)]
pub struct Args {
    /// A vehicle file, a shipped scenario name or scenario file (every
    /// configuration it flies: at the start, after each payload change),
    /// or an MJCF file (as it stands, each rotor with its own axis).
    vehicle: String,
    /// An MJCF file's rotor sites in motor order, comma separated
    /// (default: the order of their actuators).
    #[arg(long, value_delimiter = ',', num_args = 1)]
    rotors: Vec<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    source: &'a str,
    holds: bool,
    configurations: &'a [Configuration],
}

/// The configurations `arg` names (a vehicle file, a scenario, an MJCF
/// file with its rotor sites `rotors`), checked, and the source's words.
fn configurations(arg: &str, rotors: &[String], cx: &Invocation) -> Result<(String, Vec<Configuration>)> {
    let path = Path::new(arg);
    let mut source = arg.to_owned();
    let configurations: Vec<Configuration> = if path.is_file()
        && path.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml"))
    {
        let text = quadcog_input::read_text(path, quadcog_input::MAX_XML_BYTES)
            .with_context(|| format!("{arg}: cannot read"))?;
        let order = (!rotors.is_empty()).then_some(rotors);
        let mjcf = quadcog_interop::read_mjcf(&text, arg, order)?;
        source = format!("{arg} (MJCF model '{}')", mjcf.model);
        vec![preflight::mjcf(&mjcf, arg, quadcog_plant::STANDARD_GRAVITY)]
    } else {
        anyhow::ensure!(
            !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf")),
            "{arg}: a URDF has no actuators to check: import it (quadcog import {arg} --like VEHICLE.toml \
                 --rotors ... --out V.toml) and check the vehicle file"
        );
        anyhow::ensure!(rotors.is_empty(), "--rotors: only for an MJCF file");
        let is_vehicle = path.is_file()
            && quadcog_input::read_text(path, quadcog_input::MAX_TOML_BYTES)
                .ok()
                // Bounded before the parse (a scenario's load says why not).
                .filter(|t| quadcog_input::within_values(t).is_ok())
                .and_then(|t| t.parse::<toml::Table>().ok())
                .is_some_and(|t| t.contains_key("rotor"));
        if is_vehicle {
            vec![preflight::vehicle(&quadcog_vehicle::Vehicle::load(path)?)]
        } else {
            let scenario = load(arg, cx)?;
            source = format!(
                "the scenario {} (vehicle {})",
                scenario.name(),
                scenario.vehicle().origin().display()
            );
            preflight::scenario(&scenario)
        }
    };
    Ok((source, configurations))
}

/// What `quadcog check --json` prints of `arg` (see [`Args`]), and
/// whether every convention holds.
pub fn json(arg: &str, rotors: &[String], cx: &Invocation) -> Result<(String, bool)> {
    let (source, configurations) = configurations(arg, rotors, cx)?;
    let holds = configurations.iter().all(|c| c.conventions.holds());
    let report = Report { source: &source, holds, configurations: &configurations };
    Ok((serde_json::to_string_pretty(&report)?, holds))
}

/// Checks, prints, and exits 0 or 1.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let Args { vehicle: arg, rotors, json: as_json } = args;
    if as_json {
        let (text, holds) = json(&arg, &rotors, cx)?;
        println!("{text}");
        return Ok(Exit::ok(holds));
    }
    let (source, configurations) = configurations(&arg, &rotors, cx)?;
    let holds = configurations.iter().all(|c| c.conventions.holds());
    {
        for c in &configurations {
            let v = &c.conventions;
            println!(
                "check {source}, {}: vehicle '{}', {} kg, CoG ({}, {}, {}) m from O",
                c.label,
                v.vehicle,
                quadcog_input::short(v.mass),
                quadcog_input::short(v.p_OC_B[0]),
                quadcog_input::short(v.p_OC_B[1]),
                quadcog_input::short(v.p_OC_B[2])
            );
            print!("{}", v.text());
        }
        println!(
            "{}",
            if holds {
                "every convention holds"
            } else {
                "a convention fails: the vehicle is not what a controller expects (see above)"
            }
        );
    }
    Ok(Exit::ok(holds))
}
