//! One assembly stepping under constant loads: a profiling target.
//!
//! `cargo build --release -p quadcog-multibody --example step_loop &&
//!  valgrind --tool=callgrind target/release/examples/step_loop compound 200`

use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::{Input, MotorLoads, Plant};
use quadcog_vehicle::Vehicle;

fn main() {
    let mut args = std::env::args().skip(1);
    let assembly = match args.next().as_deref() {
        Some("welded") => Assembly::Welded,
        _ => Assembly::Compound,
    };
    let intervals: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(2000);
    let vehicle = Vehicle::paper();
    let payload = quadcog_testkit::paper_payload(0.2);
    let loads = MotorLoads { thrust: [4.5, 4.4, 4.5, 4.4], reaction: [0.09, 0.088, 0.09, 0.088] };
    let options = MultibodyOptions::new(assembly);
    let mut model = MultibodyModel::new(&vehicle.with_payload(&payload), options);
    let start = std::time::Instant::now();
    for _ in 0..intervals {
        model.advance(&Input::still_air(loads), 1e-3);
    }
    let steps = intervals as f64 * (1e-3 / options.max_engine_dt()).round();
    println!("{:?}: {:.2} us per engine step", assembly, start.elapsed().as_secs_f64() / steps * 1e6);
}
