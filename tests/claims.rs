//! The paper's claims (docs/model.md section 7), measured on the shipped
//! scenarios by the same study `quadcog claims` runs, and asserted as the
//! models show them: each verdict, the metrics behind it, and that
//! `docs/paper-claims.md` is what the study writes today.

use std::sync::OnceLock;

use quadcog_control_studies::claims::{
    Axis, ClaimsStudy, LONG_WINDOW, PAPER_WINDOW, PAYLOAD_SERIES, REMOVED_FRACTION, TRACKING_REACHED,
};
use quadcog_report::claims::{REGENERATE, claims_document};
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;

/// Over the paper's 20 s the altitude is not steady yet: the peak-to-peak
/// of z over the last 10 s of 20 s is at least this many times the one of
/// 60 s (measured 33x to 66x with `quadcog claims`; a loop that had
/// settled by 20 s would give about 1x).
const NOT_YET_STEADY_FACTOR: f64 = 10.0;
/// With the mass known the vehicle holds its reference before the step:
/// its sag is below 1 % of the sag with the mass unknown (measured: below
/// 1e-3 m against 0.22 and 0.42 m).
const KNOWN_MASS_SAG_FRACTION: f64 = 1e-2;
/// Without payload the vehicle holds z = 0 before the step up to the
/// rounding of a thousand RK4 steps (measured 2.8e-16 m).
const HOVER_ROUNDING_M: f64 = 1e-12;

fn study() -> &'static ClaimsStudy {
    static STUDY: OnceLock<ClaimsStudy> = OnceLock::new();
    STUDY.get_or_init(|| {
        let scenarios: Vec<Scenario> = shipped_names()
            .iter()
            .map(|n| quadcog_models::resolve(n).unwrap())
            .filter(|s| s.is_papers())
            .collect();
        ClaimsStudy::measure(&scenarios, &|_, _| {}).unwrap()
    })
}

fn holds(claim: usize) -> bool {
    study().verdicts()[claim - 1].holds
}

#[test]
fn claim_1_both_models_give_the_same_response() {
    assert!(holds(1), "{}", study().verdicts()[0].evidence);
    // Every metric of every engine run lies within the bound its channel
    // differences from the equation model imply: the metric bounds are
    // derived from the measured trajectory agreement, not chosen.
    for s in &study().scenarios {
        for m in s.paper.iter().chain(&s.long) {
            assert!(m.agreement.is_ok(), "{} {}: {:?}", s.name, m.model, m.agreement);
        }
        assert_eq!(s.paper.len(), 3, "every model over the paper's window");
    }
}

#[test]
fn claim_2_pid_stabilises_tracks_and_integral_removes_steady_error() {
    assert!(holds(2), "{}", study().verdicts()[1].evidence);
    for s in study().scenarios.iter().filter(|s| s.payload_mass > 0.0) {
        let (short, long) = (s.equations(), s.equations_long());
        for d in &short.doublets {
            assert!(d.reached() >= TRACKING_REACHED, "{}: {d:?}", s.name);
        }
        // Integral action removes what a proportional-only loop would keep.
        let p = &s.proportional_only;
        assert!(
            long.altitude.steady_mean.abs() < REMOVED_FRACTION * p.altitude,
            "{}: {:?}",
            s.name,
            long.altitude
        );
        for (i, offset) in [(0, p.roll), (1, p.pitch)] {
            if offset > 0.0 {
                assert!(long.steady_attitude[i].abs() < REMOVED_FRACTION * offset, "{}: {:?}", s.name, long);
            }
        }
        // 2 % settling takes longer than the paper's window.
        let settling = long.altitude.settling_time.expect("settles within the long run");
        assert!(settling > PAPER_WINDOW && settling < LONG_WINDOW, "{}: settling {settling} s", s.name);
        assert!(
            short.altitude.steady_peak_to_peak > NOT_YET_STEADY_FACTOR * long.altitude.steady_peak_to_peak,
            "{}: {:?} vs {:?}",
            s.name,
            short.altitude,
            long.altitude
        );
    }
}

#[test]
fn claim_3_heavier_payload_more_pitch_oscillation() {
    assert!(holds(3), "{}", study().verdicts()[2].evidence);
    let pitch: Vec<_> = PAYLOAD_SERIES
        .iter()
        .map(|n| *study().scenario(n).unwrap().equations().doublet(Axis::Pitch).unwrap())
        .collect();
    for w in pitch.windows(2) {
        assert!(w[1].swing_overshoot > w[0].swing_overshoot, "{pitch:?}");
        assert!(w[1].error_rms > w[0].error_rms, "{pitch:?}");
    }
}

#[test]
fn claim_4_smaller_overshoot_comes_from_the_unknown_mass() {
    assert!(holds(4), "{}", study().verdicts()[3].evidence);
    let series: Vec<_> = PAYLOAD_SERIES.iter().map(|n| study().scenario(n).unwrap()).collect();
    let unknown: Vec<f64> = series.iter().map(|s| s.equations().altitude.overshoot).collect();
    let known: Vec<f64> = series.iter().map(|s| s.known_mass.altitude.overshoot).collect();
    // The claim: the overshoot falls with the payload ...
    assert!(unknown[0] > unknown[1] && unknown[1] > unknown[2], "{unknown:?}");
    // ... only because the controller does not know the mass: known, the
    // same loop overshoots more with a heavier vehicle.
    assert!(known[0] < known[1] && known[1] < known[2], "{known:?}");
    // The loaded vehicle sags before the step, more with more payload; with
    // the mass known it does not.
    let sag: Vec<f64> = series.iter().map(|s| s.equations().altitude.sag).collect();
    assert!(sag[0].abs() < HOVER_ROUNDING_M && sag[1] < 0.0 && sag[2] < sag[1], "{sag:?}");
    for s in &series[1..] {
        let known_sag = s.known_mass.altitude.sag.abs();
        assert!(
            known_sag < KNOWN_MASS_SAG_FRACTION * s.equations().altitude.sag.abs(),
            "{}: {known_sag}",
            s.name
        );
    }
}

#[test]
fn paper_claims_doc_is_what_the_study_writes() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/paper-claims.md");
    let written = std::fs::read_to_string(&path).unwrap();
    let now = claims_document(study());
    if written != now {
        let line = written.lines().zip(now.lines()).position(|(a, b)| a != b).map_or(0, |i| i + 1);
        panic!(
            "docs/paper-claims.md is stale (first difference at line {line}); regenerate with `{REGENERATE}`"
        );
    }
}
