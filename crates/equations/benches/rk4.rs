//! Cost of the equation model: one RK4 step, one controller interval
//! (controller included), and the RK4 step's baseline, one evaluation of the
//! right-hand side.
//!
//! `cargo bench -p quadcog-equations --bench rk4`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use quadcog_controller::{Controller, ControllerConfig, Measurement, ReferenceSchedule};
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_plant::{Input, MotorLoads, Plant};
use quadcog_vehicle::Vehicle;

fn bench(c: &mut Criterion) {
    // Fixed-work baseline, timed in the same run (docs/performance.md).
    let m = nalgebra::Matrix6::<f64>::from_fn(|i, j| 1.0 / (1.0 + i as f64 + 2.0 * j as f64));
    let v = nalgebra::Vector6::<f64>::from_fn(|i, _| i as f64 - 2.5);
    c.bench_function("baseline/matvec6", |b| b.iter(|| black_box(&m) * black_box(&v)));
    let vehicle = Vehicle::paper();
    let payload = quadcog_testkit::lateral_payload();
    let model = EquationModel::new(&vehicle.with_payload(&payload), EquationOptions::default());
    let loads = MotorLoads { thrust: [4.5, 4.4, 4.5, 4.4], reaction: [0.09, 0.088, 0.09, 0.088] };
    let x = *model.rigid_state();
    c.bench_function("equations/derivative", |b| {
        b.iter(|| model.derivative(black_box(&x), black_box(&loads)))
    });
    c.bench_function("equations/rk4_step", |b| {
        b.iter(|| model.rk4_step(black_box(&x), black_box(&loads), 1e-3))
    });
    // One controller interval (one RK4 step) of the plant alone, without
    // and with every effect of docs/model.md section 8 (motor lag, rotor
    // and body drag, in wind): the ratio is what the effects cost.
    let mut plain = model.clone();
    c.bench_function("equations/interval", |b| {
        b.iter(|| plain.advance(&Input::still_air(*black_box(&loads)), 1e-3))
    });
    let effects =
        Vehicle::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/vehicles/paper-all-effects.toml"))
            .expect("the shipped vehicle with every effect");
    let mut windy_plant = EquationModel::new(&effects.with_payload(&payload), EquationOptions::default());
    let windy = Input { command: loads, wind_G: nalgebra::Vector3::new(2.0, -1.0, 0.5) };
    c.bench_function("equations/interval_all_effects", |b| {
        b.iter(|| windy_plant.advance(black_box(&windy), 1e-3))
    });
    let mut plant = model.clone();
    let mut controller = Controller::new(ControllerConfig::paper(&vehicle));
    let schedule = ReferenceSchedule::paper();
    let mut k = 0u64;
    c.bench_function("equations/controller_interval", |b| {
        b.iter(|| {
            let out = controller.tick(&schedule.at(k % 20_000), &Measurement::from(&plant.state()));
            plant.advance(&Input::still_air(out.loads), 1e-3);
            k += 1;
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
