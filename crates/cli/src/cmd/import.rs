//! `quadcog import`: a vehicle read from a URDF.

use std::path::PathBuf;

use anyhow::{Context, Result};
use quadcog_harness::output::write_file;
use quadcog_vehicle::Vehicle;

use crate::common::Exit;

/// Read a vehicle from a URDF: its parts from the links' `<inertial>`
/// (through the fixed joints, at the root link's frame O), the rotor
/// points from the named links, the actuator, reaction signs, `[motor]`
/// and `[aero]` from the vehicle file it is like.
#[derive(clap::Args)]
pub struct Args {
    /// The URDF file.
    urdf: PathBuf,
    /// The vehicle file whose actuator, reaction signs, `[motor]` and
    /// `[aero]` the new vehicle takes (read before --out is written; it
    /// may be the same file).
    #[arg(long)]
    like: PathBuf,
    /// The links at the propeller joints, in motor order (front, right,
    /// rear, left), comma separated.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    rotors: Vec<String>,
    /// The vehicle file to write (atomically).
    #[arg(long)]
    out: PathBuf,
}

/// Reads both inputs, writes the vehicle file, prints its mass and CoG.
pub fn run(args: Args) -> Result<Exit> {
    let Args { urdf, like, rotors, out } = args;
    let rotors: [String; 4] = rotors.try_into().map_err(|r: Vec<String>| {
        anyhow::anyhow!("--rotors: expected 4 link names (motors 1..4), got {}", r.len())
    })?;
    // The URDF is an input only: a vehicle file written over it would lose
    // it. (--like may be --out: both inputs are read before the output is
    // written, which is how a vehicle file is refreshed.)
    let same = |a: &std::path::Path, b: &std::path::Path| {
        a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    };
    anyhow::ensure!(
        !same(&urdf, &out),
        "--out {}: is the URDF being imported; write the vehicle file elsewhere",
        out.display()
    );
    // Both inputs are read before the output is written: --like may be --out.
    let like = Vehicle::load(&like)?;
    let text = quadcog_input::read_text(&urdf, quadcog_input::MAX_XML_BYTES)
        .with_context(|| format!("{}: cannot read", urdf.display()))?;
    let origin = urdf.display().to_string();
    let spec = quadcog_interop::from_urdf(&text, &origin, like.spec(), &rotors)?;
    let vehicle = Vehicle::from_spec(&spec, &out)?;
    let body = toml::to_string(&spec)?;
    let header = format!(
        "# Written by quadcog import from {origin} (rotors {}) with the actuator of {}.\n\
         # Parts are the URDF's links at O (its root link's frame); re-run the import to refresh.\n\n",
        rotors.join(","),
        like.origin().display()
    );
    write_file(&out, |w| w.write_all(header.as_bytes()).and_then(|()| w.write_all(body.as_bytes())))?;
    let mp = vehicle.mass_properties();
    println!(
        "wrote {} ({} parts, {:.6} kg, CoG ({:.6}, {:.6}, {:.6}) m from O)",
        out.display(),
        vehicle.parts().len(),
        mp.mass,
        mp.p_OC_B.x,
        mp.p_OC_B.y,
        mp.p_OC_B.z
    );
    Ok(Exit::Success)
}
