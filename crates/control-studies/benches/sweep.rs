//! The 10,000-cell default sweep of `quadcog sweep`, timed once, next to a
//! single cell timed in the same run (the baseline), so the result reads as
//! a parallel speed-up and a per-cell cost. Target: at most 20 s on the
//! 2-core machine.
//!
//! `cargo bench -p quadcog-control-studies --bench sweep`

use std::time::Instant;

use nalgebra::Vector3;
use quadcog_control_studies::sweep::{SweepGrid, run_cell, run_sweep};

fn main() {
    // `cargo test --benches` runs bench targets with `--bench` absent: do
    // the quick part only then.
    let full = std::env::args().any(|a| a == "--bench");
    let base = quadcog_models::resolve("paper-payload-0.2kg").expect("shipped scenario");
    let start = Instant::now();
    let repeats = 20;
    for _ in 0..repeats {
        std::hint::black_box(run_cell(&base, quadcog_models::EQUATIONS, 0.2, Vector3::new(0.02, 0.0, -0.15)));
    }
    let one = start.elapsed().as_secs_f64() / repeats as f64;
    println!("baseline: one stable cell (20 s paper scenario, 0.2 kg): {:.3} ms", one * 1e3);
    if !full {
        return;
    }
    let grid = SweepGrid::default();
    let n = grid.cells().len();
    let start = Instant::now();
    let cells = run_sweep(&base, &grid, quadcog_models::EQUATIONS, &|_, _| {});
    let total = start.elapsed().as_secs_f64();
    assert_eq!(cells.len(), n);
    println!(
        "sweep: {n} cells in {total:.2} s ({:.3} ms a cell; {:.2} single-cell baselines a cell, {} threads)",
        total / n as f64 * 1e3,
        total / n as f64 / one,
        rayon::current_num_threads()
    );
    println!("target: at most 20 s -> {}", if total <= 20.0 { "met" } else { "NOT met" });
}
