//! The multibody assemblies against the equation model: instantaneous
//! accelerations, and open-loop convergence as the engine step shrinks.
#![allow(non_snake_case)]

mod common;

use common::*;
use proptest::prelude::*;
use quadcog_multibody::MultibodyOptions;
use quadcog_plant::{Input, Plant};

/// Length of the single engine step whose velocity change implies the
/// accelerations, s; a second probe uses half of it.
const PROBE_STEP: f64 = 1e-5;
/// A one-step forward difference is off by `|jerk| h / 2`, up to ~7e-4 rad/s^2
/// per microsecond of step for the drawn states (angular velocity in {G}
/// turning at |w| <= 5.2 rad/s while |w'| reaches ~120 rad/s^2). The
/// Richardson combination `2 a(h/2) - a(h)` cancels that first-order term;
/// what is left is second order, `~|snap| h^2 / 4`, with |snap| ~ |w|^2 |w'|
/// ~ 3e3: ~1e-7 at h = 1e-5. Measured up to 5e-8 (200 cases) for both
/// assemblies. A real model defect (a dropped product of inertia, a flipped
/// reaction torque) is of order 1 rad/s^2 here.
const PROBE_TOLERANCE: f64 = 1e-6;
/// Observed order of the engine-vs-equations difference as the step halves:
/// semi-implicit Euler with forces frozen over a step is first order.
const ORDER_RANGE: std::ops::RangeInclusive<f64> = 0.8..=1.2;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn one_short_step_implies_the_equation_model_accelerations(payload in payload(), s0 in state(), loads in loads()) {
        let eq = equations(Some(&payload));
        let acc = eq.accelerations(&s0, &loads);
        let R = s0.q_GB;
        let a_GO_G = R * (acc.vdot_GO_B + s0.w_GB_B.cross(&s0.v_GO_B));
        let wdot_G = R * acc.wdot_GB_B;
        for assembly in ASSEMBLIES {
            let implied = |h: f64| {
                let mut mb = multibody_with(assembly, Some(&payload), h, 1);
                mb.set_state(&s0);
                mb.advance(&Input::still_air(loads), h);
                let s1 = mb.state();
                let a = (s1.v_GO_G() - s0.v_GO_G()) / h;
                let wdot = (s1.q_GB * s1.w_GB_B - s0.q_GB * s0.w_GB_B) / h;
                (a, wdot)
            };
            let ((a1, w1), (a2, w2)) = (implied(PROBE_STEP), implied(PROBE_STEP / 2.0));
            let (a_implied, wdot_implied) = (a2 * 2.0 - a1, w2 * 2.0 - w1);
            let (da, dw) = ((a_implied - a_GO_G).amax(), (wdot_implied - wdot_G).amax());
            prop_assert!(da < PROBE_TOLERANCE, "{assembly:?}: a_GO_G {a_implied} vs {a_GO_G} ({da:e})");
            prop_assert!(dw < PROBE_TOLERANCE, "{assembly:?}: wdot {wdot_implied} vs {wdot_G} ({dw:e})");
        }
    }
}

#[test]
fn open_loop_difference_shrinks_at_first_order() {
    let payload = lateral_payload();
    for assembly in ASSEMBLIES {
        let defaults = MultibodyOptions::new(assembly);
        let errors: Vec<(f64, f64)> = [1.0, 2.0, 4.0]
            .iter()
            .map(|k| {
                let mut mb = multibody_with(
                    assembly,
                    Some(&payload),
                    defaults.max_engine_dt() / k,
                    defaults.substeps().get(),
                );
                let mut eq = equations(Some(&payload));
                open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 2000)
            })
            .collect();
        for w in errors.windows(2) {
            let order_rad = (w[0].0 / w[1].0).log2();
            let order_m = (w[0].1 / w[1].1).log2();
            assert!(
                ORDER_RANGE.contains(&order_rad) && ORDER_RANGE.contains(&order_m),
                "{assembly:?}: errors {errors:?}, observed orders {order_rad:.3} (rad), {order_m:.3} (m)"
            );
        }
    }
}

/// docs/multibody.md's open-loop table is what
/// `cargo run --release -p quadcog-multibody --example convergence` prints:
/// its rows at the 1 ms engine step (the cheap ones: 2,000 to 8,000
/// engine steps each) are flown again here and must be the page's, to the
/// four digits it prints. The time column is wall-clock and is not read.
#[test]
fn the_pages_open_loop_rows_are_todays() {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/multibody.md"))
        .expect("docs/multibody.md");
    let payload = lateral_payload();
    for assembly in ASSEMBLIES {
        for substeps in [1, 4] {
            let dt = 1e-3;
            let mut mb = multibody_with(assembly, Some(&payload), dt, substeps);
            let mut eq = equations(Some(&payload));
            let (rad, m) = open_loop_difference(&mut mb, &mut eq, &tumbling_loads(), 2000);
            let row = format!("| {} | {dt:.1e} | {substeps} | {rad:.3e} | {m:.3e} |", assembly.name());
            assert!(page.contains(&row), "docs/multibody.md lacks the row {row} (rerun the example)");
        }
    }
}
