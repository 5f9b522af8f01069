//! `quadcog linearise`: the closed loop linearised about hover along a
//! line of payload masses, beside the sweep's classification.

use anyhow::Result;
use nalgebra::Vector3;
use quadcog_control_studies::linear::linearise;
use quadcog_control_studies::sweep::{GridAxis, run_cell};
use quadcog_report::tables;
use quadcog_vehicle::Payload;

use crate::common::{Exit, Invocation, load};

/// Linearise the closed loop about hover trim along a line of payload
/// masses and compare its stability with the sweep's classification.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario giving the vehicle, gains and references.
    #[arg(long, default_value = "paper-payload-0.2kg")]
    scenario: String,
    /// Payload masses, kg: START:END:COUNT.
    #[arg(long, default_value = "0:0.8:17", value_parser = GridAxis::parse, allow_hyphen_values = true)]
    mass: GridAxis,
    /// Payload position in {B}, m.
    #[arg(long, num_args = 3, default_values_t = [0.1, 0.0, -0.15], allow_negative_numbers = true)]
    position: Vec<f64>,
}

/// Prints one row a mass.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let Args { scenario, mass, position } = args;
    let base = load(&scenario, cx)?;
    if let Some(tau) = base.vehicle().motor_time_constant() {
        anyhow::bail!(
            "{}: motor.time_constant: the linearisation has no motor-lag states, so it would linearise the loop \
             without the vehicle's {tau} s lag; use `quadcog sweep`, which flies it",
            base.vehicle().origin().display()
        );
    }
    if let Some(problem) = quadcog_control_studies::linear::linearisable(&base) {
        anyhow::bail!("{}: controller.kind: {problem}", base.origin().display());
    }
    if !base.wind().is_still() {
        anyhow::bail!(
            "{}: wind: the linearisation is about hover in still air, and a wind moves the operating point \
             (the vehicle drifts with it); use `quadcog sweep`, which flies it",
            base.origin().display()
        );
    }
    let p = Vector3::new(position[0], position[1], position[2]);
    // Every payload checked as a scenario file's is, before one is
    // linearised (a 1e300 kg or a 1e300 m one made no rigid body: a panic).
    let payloads: Vec<(f64, Option<Payload>)> = mass
        .values()
        .into_iter()
        .map(|m| {
            let payload = if m > 0.0 {
                let payload = Payload::new(m, p).map_err(|e| anyhow::anyhow!("--mass, --position: {e}"))?;
                base.check_payload(&payload, "--mass, --position")?;
                Some(payload)
            } else {
                None
            };
            anyhow::Ok((m, payload))
        })
        .collect::<Result<_>>()?;
    println!("{}", tables::linearise_header(base.name(), &p));
    for (m, payload) in payloads {
        let lin = linearise(&base.with_payload(payload.as_ref()));
        let cell = run_cell(&base, quadcog_models::EQUATIONS, m, p);
        println!("{}", tables::linearise_row(m, &lin, &cell, base.ts()));
    }
    Ok(Exit::Success)
}
