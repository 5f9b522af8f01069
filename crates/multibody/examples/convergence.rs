//! Open-loop accuracy and cost of both assemblies against the equation model
//! (2 s under constant unequal thrusts, lateral 0.2 kg payload), as a
//! markdown table for `docs/multibody.md` (whose 1 ms rows
//! `tests/consistency.rs` flies again: `the_pages_open_loop_rows_are_todays`).
//!
//! `cargo run --release -p quadcog-multibody --example convergence`

use std::num::NonZeroUsize;
use std::time::Instant;

use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::{Input, MotorLoads, Plant};
use quadcog_vehicle::Vehicle;

fn main() {
    let vehicle = Vehicle::paper();
    let payload = quadcog_testkit::lateral_payload();
    let loads = MotorLoads { thrust: [4.6, 4.4, 4.5, 4.3], reaction: [0.09, 0.088, 0.09, 0.087] };
    let ticks = 2000;
    let mut reference = EquationModel::new(&vehicle.with_payload(&payload), EquationOptions::default());
    let trajectory: Vec<_> = (0..ticks)
        .map(|_| {
            reference.advance(&Input::still_air(loads), 1e-3);
            reference.state()
        })
        .collect();
    println!(
        "| assembly | engine step (s) | substeps | max attitude diff (rad) | max position diff (m) | us per engine step |"
    );
    println!("|---|---|---|---|---|---|");
    for assembly in [Assembly::Compound, Assembly::Welded] {
        for substeps in [1, 4] {
            for dt in [1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5] {
                let options = MultibodyOptions::new(assembly)
                    .with_engine_dt(dt)
                    .expect("positive step")
                    .with_substeps(NonZeroUsize::new(substeps).expect("nonzero"));
                let mut model = MultibodyModel::new(&vehicle.with_payload(&payload), options);
                let start = Instant::now();
                let (mut rad, mut m) = (0.0f64, 0.0f64);
                for expected in &trajectory {
                    model.advance(&Input::still_air(loads), 1e-3);
                    let s = model.state();
                    rad = rad.max(s.q_GB.angle_to(&expected.q_GB));
                    m = m.max((s.p_GO_G - expected.p_GO_G).amax());
                }
                let us = start.elapsed().as_secs_f64() * 1e6 / (ticks as f64 * (1e-3 / dt).round());
                println!("| {} | {dt:.1e} | {substeps} | {rad:.3e} | {m:.3e} | {us:.1} |", assembly.name());
            }
        }
    }
}
