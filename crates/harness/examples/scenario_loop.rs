//! The 20 s paper scenario (0.2 kg payload) through the equation model, the
//! controller and the harness's loop (limits checked, nothing recorded),
//! repeated: the loop the 3 ms target applies to, as a profiling target.
//!
//! `cargo build --release -p quadcog-harness --example scenario_loop &&
//!  valgrind --tool=callgrind target/release/examples/scenario_loop 5`

use quadcog_harness::BuildPlant;
use std::ops::ControlFlow;

use quadcog_harness::{Step, simulate};
use quadcog_plant::BodyState;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeats: u32 = std::env::args().nth(1).map(|a| a.parse()).transpose()?.unwrap_or(20);
    let scenario = quadcog_models::resolve("paper-payload-0.2kg")?;
    let start = std::time::Instant::now();
    let mut z = 0.0;
    for _ in 0..repeats {
        let mut plant = scenario.build(quadcog_models::EQUATIONS);
        let ended = simulate(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |s: &Step| {
            if s.k == scenario.ticks() {
                z += s.state.p_GO_G.z;
            }
            ControlFlow::Continue(())
        })?;
        assert!(ended.is_continue());
    }
    let per_run = start.elapsed().as_secs_f64() / f64::from(repeats);
    println!("{:.3} ms per 20 s scenario (final z {:.6} m)", per_run * 1e3, z / f64::from(repeats));
    Ok(())
}
