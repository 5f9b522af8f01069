//! Prints the composite mass properties of the paper vehicle with the 0.2 kg
//! payload and one simulated second of the closed loop.
//!
//! `cargo run --release -p quadcog-equations --example paper`

use quadcog_controller::{Controller, ControllerConfig, Measurement, ReferenceSchedule};
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_plant::{Input, Plant};
use quadcog_vehicle::Vehicle;

fn main() {
    let vehicle = Vehicle::paper();
    let payload = quadcog_testkit::paper_payload(0.2);
    let mp = vehicle.with_payload(&payload).mass_properties();
    println!("vehicle {} with a 0.2 kg payload at (0.02, 0, -0.15) m", vehicle.name());
    println!("  mass        {:.6} kg", mp.mass);
    println!("  r_G (p_OC_B) [{:+.6e}, {:+.6e}, {:+.6e}] m", mp.p_OC_B.x, mp.p_OC_B.y, mp.p_OC_B.z);
    for (label, inertia) in [("I_O_B (about O)", &mp.I_O_B), ("I_C_B (about the CoG)", &mp.I_C_B)] {
        println!("  {label}, kg m^2:");
        for row in inertia.row_iter() {
            println!("    [{:+.6e}, {:+.6e}, {:+.6e}]", row[0], row[1], row[2]);
        }
    }

    let mut model = EquationModel::new(&vehicle.with_payload(&payload), EquationOptions::default());
    let mut controller = Controller::new(ControllerConfig::paper(&vehicle));
    let schedule = ReferenceSchedule::paper();
    println!("{:>6} {:>12} {:>12} {:>12} {:>12}", "t (s)", "z (m)", "phi (rad)", "theta (rad)", "psi (rad)");
    for k in 0..=1000u64 {
        let state = model.state();
        let out = controller.tick(&schedule.at(k), &Measurement::from(&state));
        if k % 100 == 0 {
            let e = state.euler();
            println!(
                "{:6.3} {:12.4e} {:12.4e} {:12.4e} {:12.4e}",
                k as f64 * 1e-3,
                state.p_GO_G.z,
                e.phi,
                e.theta,
                e.psi
            );
        }
        model.advance(&Input::still_air(out.loads), 1e-3);
    }
}
