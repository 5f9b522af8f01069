//! The 20 s paper scenario (0.2 kg payload) through the equation model and
//! the controller, repeated: a profiling target for callgrind/perf.
//!
//! `cargo build --release -p quadcog-equations --example scenario_loop &&
//!  valgrind --tool=callgrind target/release/examples/scenario_loop 5`

use nalgebra::Vector3;
use quadcog_controller::{Controller, ControllerConfig, Measurement, ReferenceSchedule};
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_plant::{BodyState, Plant};
use quadcog_vehicle::{Payload, Vehicle};

fn main() {
    let repeats: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(20);
    let vehicle = Vehicle::paper();
    let payload = Payload::new(0.2, Vector3::new(0.02, 0.0, -0.15)).expect("valid payload");
    let schedule = ReferenceSchedule::paper();
    let start = std::time::Instant::now();
    let mut z = 0.0;
    for _ in 0..repeats {
        let mut model = EquationModel::new(&vehicle, Some(&payload), EquationOptions::default());
        let mut controller = Controller::new(ControllerConfig::paper(&vehicle)).expect("paper controller");
        model.set_state(&BodyState::at_rest_level());
        for k in 0..20_000u64 {
            let out = controller.tick(&schedule.at(k), &Measurement::from(&model.state()));
            model.advance(&out.loads, 1e-3);
        }
        z += model.state().p_GO_G.z;
    }
    let per_run = start.elapsed().as_secs_f64() / repeats as f64;
    println!("{:.3} ms per 20 s scenario (final z {:.6} m)", per_run * 1e3, z / repeats as f64);
}
