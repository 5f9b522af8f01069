//! The paper's claims (REFERENCE.md section 7), computed from the models and
//! asserted as the models show them. `docs/paper-claims.md` has the numbers
//! (`cargo run --release -p quadcog -- claims`).

use quadcog_control_studies::claims::ClaimMetrics;
use quadcog_harness::{ModelKind, Scenario, simulate};

/// The steady state needs a longer run than the paper's 20 s: the altitude
/// loop is lightly damped (damping ratio about 0.08).
const STEADY_DURATION: f64 = 60.0;
/// The claim metrics of the compound assembly must agree with the equation
/// model's to this fraction: its trajectories agree to 1e-4 (the
/// cross-check), so metrics of order 1e-2 or more agree to about 1e-2.
const METRIC_AGREEMENT: f64 = 1e-2;
/// The paper's run length, s.
const PAPER_WINDOW_S: f64 = 20.0;
/// Claim 2's reading of "integral action removes the steady-state error"
/// (issue 11 replaces the metric): mean |attitude error| over the last 10 s
/// of a 60 s run. Measured with `quadcog claims`: 1.0e-6 rad (no payload) to
/// 1.33e-4 rad (lateral payload); the bound keeps a margin of 1.5.
const STEADY_ANGLE_RAD: f64 = 2e-4;
/// Mean |z - ref| over the same window: measured 2.5e-3 to 5.9e-3 m (the
/// lightly damped altitude loop still rings); no offset would leave 0.2 m
/// (the 20 s value), an offset of the unknown payload's weight more.
const STEADY_Z_M: f64 = 1e-2;
/// Doublets followed with the right sign, to most of their amplitude:
/// measured 75.7 % (roll, lateral payload) to 102.8 %.
const DOUBLET_TRACKING_MIN: f64 = 0.7;
/// Over the paper's 20 s the steady state is not reached: the 20 s steady z
/// error is this many times the 60 s one at least (measured 37x to 75x).
const NOT_YET_STEADY_FACTOR: f64 = 10.0;
/// Claim 4's overshoots are large (lightly damped loop): measured 48 % at
/// 0.2 kg, the smallest.
const LARGE_OVERSHOOT: f64 = 0.3;

fn metrics(name: &str, model: ModelKind, duration: f64) -> ClaimMetrics {
    let scenario = Scenario::resolve(name).unwrap().with_duration(duration).unwrap();
    let run = simulate(model.build(&scenario).as_mut(), &scenario, &mut |_| {}).unwrap();
    ClaimMetrics::of(&run, &scenario)
}

const BY_PAYLOAD: [&str; 3] = ["hover-no-payload", "paper-payload-0.1kg", "paper-payload-0.2kg"];

#[test]
fn claim_1_both_models_give_the_same_response() {
    for name in BY_PAYLOAD {
        let (a, b) = (
            metrics(name, ModelKind::Equations, PAPER_WINDOW_S),
            metrics(name, ModelKind::Compound, PAPER_WINDOW_S),
        );
        for (what, x, y) in [
            ("overshoot", a.altitude_overshoot, b.altitude_overshoot),
            ("pitch RMS", a.pitch_rms_error, b.pitch_rms_error),
            ("pitch variation", a.pitch_total_variation, b.pitch_total_variation),
            ("doublet tracking", a.doublet_tracking, b.doublet_tracking),
        ] {
            assert!((x - y).abs() <= METRIC_AGREEMENT * x.abs().max(y.abs()), "{name} {what}: {x} vs {y}");
        }
    }
}

#[test]
fn claim_2_pid_stabilises_tracks_and_integral_removes_steady_error() {
    for name in ["paper-payload-0.1kg", "paper-payload-0.2kg", "lateral-payload-0.2kg"] {
        let m = metrics(name, ModelKind::Equations, STEADY_DURATION);
        // Stable: the 60 s run completes inside the limits (simulate would
        // have failed) and the errors at the end are small.
        assert!(m.steady_angle < STEADY_ANGLE_RAD, "{name}: steady attitude error {} rad", m.steady_angle);
        // The altitude still oscillates a little (mean |error| of millimetres),
        // with no offset left by the unknown payload.
        assert!(m.steady_z < STEADY_Z_M, "{name}: steady |z - ref| {} m", m.steady_z);
        // The doublets are followed with the right sign, to most of their
        // amplitude (roll reaches only 76 % with the lateral payload).
        assert!(m.doublet_tracking > DOUBLET_TRACKING_MIN, "{name}: doublet tracking {}", m.doublet_tracking);
        // 2 % settling takes 40 s or more, not the paper's 20 s window.
        let settling = m.altitude_settling_time.expect("settles within 60 s");
        assert!(settling > PAPER_WINDOW_S && settling < STEADY_DURATION, "{name}: settling {settling} s");
        // And over the paper's 20 s the steady state is not reached yet.
        let short = metrics(name, ModelKind::Equations, PAPER_WINDOW_S);
        assert!(
            short.steady_z > NOT_YET_STEADY_FACTOR * m.steady_z,
            "{name}: {} vs {}",
            short.steady_z,
            m.steady_z
        );
    }
}

#[test]
fn claim_3_heavier_payload_more_pitch_oscillation() {
    let m: Vec<ClaimMetrics> =
        BY_PAYLOAD.iter().map(|n| metrics(n, ModelKind::Equations, PAPER_WINDOW_S)).collect();
    for w in m.windows(2) {
        assert!(w[1].pitch_initial_peak > w[0].pitch_initial_peak, "initial pitch peak {:?}", m);
        assert!(w[1].pitch_rms_error > w[0].pitch_rms_error, "pitch RMS error {:?}", m);
        assert!(w[1].pitch_total_variation > w[0].pitch_total_variation, "pitch variation {:?}", m);
    }
}

#[test]
fn claim_4_heavier_payload_smaller_altitude_overshoot() {
    let m: Vec<f64> = BY_PAYLOAD
        .iter()
        .map(|n| metrics(n, ModelKind::Equations, PAPER_WINDOW_S).altitude_overshoot)
        .collect();
    assert!(m[0] > m[1] && m[1] > m[2], "overshoots {m:?}");
    // And the overshoot is large: the gains of Table V in these units give a
    // lightly damped altitude loop.
    assert!(m[2] > LARGE_OVERSHOOT, "overshoots {m:?}");
}
