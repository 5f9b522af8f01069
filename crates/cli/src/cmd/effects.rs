//! `quadcog effects`: what each effect beyond the paper does to a
//! scenario.

use std::path::PathBuf;

use anyhow::Result;

use crate::common::{Exit, Invocation, load, out_dir};

/// What each effect beyond the paper (docs/model.md section 8) does to a
/// scenario, with and without its payload: the equation model on the
/// paper's plant, with motor lag, with drag in still air and in wind,
/// and with every effect. Prints the claims' metrics as markdown and
/// writes DIR/effects-SCENARIO.md and two figures.
#[derive(clap::Args)]
pub struct Args {
    /// A shipped scenario name or a TOML file (its own effects are
    /// replaced by each variant's).
    #[arg(long, default_value = "paper-payload-0.2kg")]
    scenario: String,
    /// The vehicle file whose `[motor]` and `[aero]` give the effects'
    /// numbers.
    #[arg(long, default_value = "fixtures/vehicles/paper-all-effects.toml")]
    effects: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// Measures the variants, writes the page and the figures.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let Args { scenario, effects: vehicle, out } = args;
    let scenario = load(&scenario, cx)?;
    // The default names the shipped file: resolve it in the fixtures
    // folder when it is not found from here.
    let path = if vehicle.is_file() {
        vehicle
    } else {
        quadcog_scenario::fixtures_dir().join("vehicles").join(vehicle.file_name().unwrap_or_default())
    };
    let effects = quadcog_vehicle::Vehicle::load(&path)?;
    anyhow::ensure!(
        effects.motor_time_constant().is_some() && effects.aero().is_some(),
        "{}: the effects' vehicle needs both [motor] and [aero]",
        path.display()
    );
    let runs = 2 * quadcog_control_studies::effects::VARIANTS.len();
    cx.within_budget(
        scenario.origin(),
        &format!("{runs} runs of equations"),
        runs as f64 * scenario.flight_steps(quadcog_models::EQUATIONS),
    )?;
    let study = quadcog_control_studies::effects::measure(&scenario, &effects)?;
    let staged = out_dir(&out)?;
    let files = quadcog_report::effects::write_effects(&out, &study)?;
    staged.commit()?;
    print!("{}", quadcog_report::effects::effects_table(&study));
    eprintln!("wrote {} files to {}", files.len(), out.display());
    Ok(Exit::Success)
}
