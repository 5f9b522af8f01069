//! Per-model cost in the closed loop: one controller interval (controller
//! and plant) and a whole 20 s paper scenario, next to a fixed-work baseline
//! measured in the same run (a 6x6 matrix-vector product), so results can be
//! read as ratios on a shared, noisy machine.
//!
//! `cargo bench -p quadcog-harness --bench models`

use quadcog_harness::BuildPlant;
use std::hint::black_box;
use std::ops::ControlFlow;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix6, Vector6};
use quadcog_plant::BodyState;

use quadcog_harness::{Run, Step, simulate, tick};

fn bench(c: &mut Criterion) {
    let m = Matrix6::from_fn(|i, j| 1.0 / (1.0 + i as f64 + 2.0 * j as f64));
    let v = Vector6::from_fn(|i, _| i as f64 - 2.5);
    c.bench_function("baseline/matvec6", |b| b.iter(|| black_box(&m) * black_box(&v)));
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").expect("shipped scenario");
    for model in scenario.models() {
        let mut plant = scenario.build(model);
        let mut controller = scenario.new_controller();
        let mut k = 0u64;
        c.bench_function(&format!("interval/{model}"), |b| {
            b.iter(|| {
                // Cycle through the scenario's references; the loop keeps
                // the vehicle near its trajectory.
                tick(plant.as_mut(), &mut controller, &scenario.schedule().at(k % 20_000), scenario.ts());
                k += 1;
            })
        });
    }
    let mut group = c.benchmark_group("scenario");
    group.sample_size(10).measurement_time(Duration::from_secs(8));
    for model in scenario.models() {
        group.bench_function(model.name(), |b| {
            b.iter(|| {
                Run::record(
                    scenario.build(model).as_mut(),
                    &scenario,
                    &BodyState::at_rest_level(),
                    &mut |_| {},
                )
                .completed()
                .expect("paper scenario")
            })
        });
    }
    // The loop alone (no trajectory recorded), as the sweep runs it: the
    // 3 ms target of the 20 s scenario applies here.
    group.bench_function("equations_loop_only", |b| {
        b.iter(|| {
            simulate(
                scenario.build(quadcog_models::EQUATIONS).as_mut(),
                &scenario,
                &BodyState::at_rest_level(),
                &mut |_: &Step| ControlFlow::Continue(()),
            )
            .expect("paper scenario")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
