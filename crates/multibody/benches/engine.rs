//! Cost of the rapier assemblies: one engine step, and one 1 ms controller
//! interval at the default engine settings.
//!
//! `cargo bench -p quadcog-multibody --bench engine`

use criterion::{Criterion, criterion_group, criterion_main};
use quadcog_multibody::{Assembly, MultibodyModel, MultibodyOptions};
use quadcog_plant::{Input, MotorLoads, Plant};
use quadcog_vehicle::Vehicle;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    // Fixed-work baseline, timed in the same run (docs/performance.md).
    let m = nalgebra::Matrix6::<f64>::from_fn(|i, j| 1.0 / (1.0 + i as f64 + 2.0 * j as f64));
    let v = nalgebra::Vector6::<f64>::from_fn(|i, _| i as f64 - 2.5);
    c.bench_function("baseline/matvec6", |b| b.iter(|| black_box(&m) * black_box(&v)));
    let vehicle = Vehicle::paper();
    let effects =
        Vehicle::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/vehicles/paper-all-effects.toml"))
            .expect("the shipped vehicle with every effect");
    let payload = quadcog_testkit::paper_payload(0.2);
    let loads = MotorLoads { thrust: [4.5, 4.4, 4.5, 4.4], reaction: [0.09, 0.088, 0.09, 0.088] };
    for assembly in [Assembly::Compound, Assembly::Welded] {
        let options = MultibodyOptions::new(assembly);
        let mut model = MultibodyModel::new(&vehicle.with_payload(&payload), options);
        c.bench_function(&format!("engine_step/{}", assembly.name()), |b| {
            b.iter(|| model.advance(&Input::still_air(*black_box(&loads)), options.max_engine_dt()))
        });
        let mut model = MultibodyModel::new(&vehicle.with_payload(&payload), options);
        c.bench_function(&format!("controller_interval/{}", assembly.name()), |b| {
            b.iter(|| model.advance(&Input::still_air(*black_box(&loads)), 1e-3))
        });
        // The same step with every effect of docs/model.md section 8 on
        // (motor lag, rotor and body drag, in wind): its cost over the
        // step's above is what the effects add (docs/performance.md).
        let mut model = MultibodyModel::new(&effects.with_payload(&payload), options);
        let windy = Input { command: loads, wind_G: nalgebra::Vector3::new(2.0, -1.0, 0.5) };
        c.bench_function(&format!("engine_step_all_effects/{}", assembly.name()), |b| {
            b.iter(|| model.advance(black_box(&windy), options.max_engine_dt()))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
