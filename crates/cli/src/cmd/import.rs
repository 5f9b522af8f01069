//! `quadcog import`: a vehicle read from an MJCF or a URDF file.

use std::path::PathBuf;

use anyhow::{Context, Result};
use quadcog_output::write_file;
use quadcog_vehicle::{Vehicle, VehicleSpec};

use crate::common::Exit;

/// Read a vehicle from an MJCF file (root `<mujoco>`: the body with the
/// free joint and its subtree, the rotors from the thrust actuators on
/// sites) or a URDF (root `<robot>`: the parts from the links'
/// `<inertial>` through the fixed joints, at the root link's frame O, the
/// rotor points from the named links, the actuator, reaction signs,
/// `[motor]` and `[aero]` from the vehicle file it is like).
#[derive(clap::Args)]
pub struct Args {
    /// The MJCF or URDF file.
    file: PathBuf,
    /// The vehicle file whose actuator, reaction signs, `[motor]` and
    /// `[aero]` the new vehicle takes (needed for a URDF; for an MJCF file,
    /// which carries its actuators, only its `[aero]` is taken). Read
    /// before --out is written; it may be the same file.
    #[arg(long)]
    like: Option<PathBuf>,
    /// The rotors in motor order (front, right, rear, left), comma
    /// separated: a URDF's links at the propeller joints (default: those a
    /// file written by `quadcog export` names), or an MJCF file's actuated
    /// sites (default: the order of their actuators).
    #[arg(long, value_delimiter = ',', num_args = 1)]
    rotors: Vec<String>,
    /// The vehicle file to write (atomically).
    #[arg(long)]
    out: PathBuf,
    /// Import a vehicle that fails its conventions check (`quadcog check`:
    /// a rotor order, a spin or a yaw gear a controller cannot fly) as it
    /// is, to study it; without it such a vehicle is refused.
    #[arg(long)]
    despite_check: bool,
}

/// Reads the inputs, checks the vehicle's conventions, writes the vehicle
/// file, prints its mass and CoG, what the file had that the vehicle does
/// not carry, and any failed convention kept with --despite-check or
/// mixer note (`quadcog check`).
pub fn run(args: Args) -> Result<Exit> {
    let Args { file, like, rotors, out, despite_check } = args;
    // The input file is an input only: a vehicle file written over it would
    // lose it. (--like may be --out: both inputs are read before the output
    // is written, which is how a vehicle file is refreshed.)
    let same = |a: &std::path::Path, b: &std::path::Path| {
        a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    };
    anyhow::ensure!(
        !same(&file, &out),
        "--out {}: is the file being imported; write the vehicle file elsewhere",
        out.display()
    );
    let like = like
        .map(|path| {
            let vehicle = Vehicle::load(&path)?;
            // The vehicle file refreshed: the one input --out may replace.
            quadcog_input::refreshes(&path);
            anyhow::Ok(vehicle)
        })
        .transpose()?;
    let text = quadcog_input::read_text(&file, quadcog_input::MAX_XML_BYTES)
        .with_context(|| format!("{}: cannot read", file.display()))?;
    let origin = file.display().to_string();
    let (spec, not_carried, source, stated): Imported = match quadcog_interop::root_element(&text).as_deref()
    {
        Some("mujoco") => from_mjcf(&text, &origin, &rotors, like.as_ref())?,
        Some("robot") => from_urdf(&text, &origin, rotors, like)?,
        Some(other) => anyhow::bail!(
            "{origin}: its root element is <{other}>: neither MJCF (<mujoco>) nor URDF (<robot>)"
        ),
        None => anyhow::bail!("{origin}: not an XML file with a root element (MJCF or URDF)"),
    };
    // Checked as the file read: a problem names it, not the file written.
    let vehicle = Vehicle::from_spec(&spec, &file)?;
    // The vehicle's conventions (an MJCF file's as it stands): a failed
    // one is refused before anything is written, unless --despite-check
    // says the vehicle is meant as it is; a mixer that does not fit is a
    // note only.
    let judged = stated.unwrap_or_else(|| crate::preflight::vehicle(&vehicle));
    if !despite_check {
        holds(&judged, &origin)?;
    }
    let body = toml::to_string(&spec)?;
    let header = format!(
        "# Written by quadcog import from {origin} {source}.\n\
         # Parts are at O (the file's root frame); re-run the import to refresh.\n\n"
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
    for line in not_carried {
        println!("not carried: {line}");
    }
    crate::preflight::print(&crate::preflight::lines(std::slice::from_ref(&judged)));
    Ok(Exit::Success)
}

/// What an import read: the vehicle description, what it does not carry,
/// the words for its source, and the conventions of an MJCF file as it
/// stands.
type Imported = (VehicleSpec, Vec<String>, String, Option<crate::preflight::Configuration>);

/// An MJCF file's vehicle, its rotors in `rotors`' order when given.
fn from_mjcf(text: &str, origin: &str, rotors: &[String], like: Option<&Vehicle>) -> Result<Imported> {
    let order = (!rotors.is_empty()).then_some(rotors);
    let mjcf = quadcog_interop::read_mjcf(text, origin, order)?;
    let aero = like.as_ref().and_then(|l| l.spec().aero);
    let spec = mjcf.to_spec(origin, aero)?;
    let sites: Vec<&str> = mjcf.rotors.iter().map(|r| r.site.as_str()).collect();
    let source = match &like {
        Some(l) => format!(
            "(MJCF, rotors at {}; [aero] of {} if the file has none)",
            sites.join(","),
            l.origin().display()
        ),
        None => format!("(MJCF, rotors at {})", sites.join(",")),
    };
    let stated = crate::preflight::mjcf(&mjcf, origin, quadcog_plant::STANDARD_GRAVITY);
    Ok((spec, mjcf.not_carried.clone(), source, Some(stated)))
}

/// A URDF's vehicle, with `like`'s actuator (a URDF has none).
fn from_urdf(text: &str, origin: &str, rotors: Vec<String>, like: Option<Vehicle>) -> Result<Imported> {
    let like = like.ok_or_else(|| {
                anyhow::anyhow!(
                    "{origin}: a URDF has no actuators: give --like VEHICLE.toml for the actuator, reaction signs, [motor] and [aero]"
                )
            })?;
    let rotors: [String; 4] = match quadcog_interop::exported_rotor_links(text) {
        Some(written) if rotors.is_empty() => written,
        _ => rotors.try_into().map_err(|r: Vec<String>| {
            anyhow::anyhow!("--rotors: expected 4 link names (motors 1..4), got {}", r.len())
        })?,
    };
    let spec = quadcog_interop::from_urdf(text, origin, like.spec(), &rotors)?;
    let source =
        format!("(URDF, rotors {}) with the actuator of {}", rotors.join(","), like.origin().display());
    Ok((spec, Vec::new(), source, None))
}

/// Ok if the vehicle's conventions hold; else the first problem in one
/// line (`check` says every one).
fn holds(judged: &crate::preflight::Configuration, origin: &str) -> Result<()> {
    if !judged.conventions.holds() {
        let failed: Vec<&quadcog_conventions::Finding> =
            judged.conventions.findings.iter().filter(|f| f.counts && !f.holds).collect();
        // The first problem only: the line stays short, and `check` says
        // every one.
        let problems: usize = failed.iter().map(|f| f.problems.len()).sum();
        let first = failed
            .first()
            .and_then(|f| f.problems.first().map(|p| format!("{}: {p}", f.check.name())))
            .unwrap_or_default();
        let more = if problems > 1 { format!("; {} more", problems - 1) } else { String::new() };
        anyhow::bail!(
            "{origin}: the vehicle fails {} of its conventions ({first}{more}); `quadcog check` says each, \
             --despite-check imports it anyway",
            failed.len(),
        );
    }
    Ok(())
}
