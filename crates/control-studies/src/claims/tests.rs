use super::*;

/// Ulps of sums of order-one values.
const ROUNDING: f64 = 1e-12;

/// A run that follows its references exactly, plus `bias` on pitch.
fn tracking(scenario: &Scenario, bias: f64) -> Trajectory {
    let samples = (0..=scenario.ticks())
        .map(|k| {
            let r = scenario.schedule().at(k);
            let (z, phi, theta, psi) = (r.z, r.phi, r.theta + bias, r.psi);
            let zero = 0.0;
            Sample {
                t: k as f64 * scenario.ts(),
                x: zero,
                y: zero,
                z,
                phi,
                theta,
                psi,
                u: zero,
                v: zero,
                w: zero,
                p: zero,
                q: zero,
                r: zero,
                thrust: [zero; 4],
            }
        })
        .collect();
    Trajectory::new("equations", scenario.name(), samples)
}

/// A bias over the doublet's 0.1 rad amplitude: rounding of a ratio of
/// order one, amplified by the few thousand samples the overshoot is the
/// extreme of.
const HALF_OVERSHOOT_ROUNDING: f64 = 1e-9;
/// A 0.01 m sine sampled at 1 kHz over whole periods: its mean is zero and
/// its peak-to-peak 0.02 m to the sampling of its peaks (1 ms of a 1 s
/// period: `0.01 (1 - cos(2 pi 1e-3 / 2))`, 5e-7 m).
const SAMPLED_SINE: f64 = 1e-6;

/// The doublet metrics measure tracking, not a static deflection: a
/// vehicle that follows its references exactly, with or without a
/// constant pitch offset, shows no overshoot and no error RMS, and the
/// offset appears as the bias alone. (Claim 3's old metric, the RMS
/// of the whole pitch error, grew with such an offset.)
#[test]
fn a_static_deflection_is_not_oscillation() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    for bias in [0.0, 0.05] {
        let m = ClaimMetrics::of(&tracking(&scenario, bias), &scenario);
        let pitch = m.doublet(Axis::Pitch).unwrap();
        assert!(pitch.swing_overshoot.abs() < ROUNDING, "{pitch:?}");
        assert!(pitch.error_rms < ROUNDING, "{pitch:?}");
        assert!((pitch.bias - bias).abs() < ROUNDING, "{pitch:?}");
        // The halves see the bias with opposite signs.
        assert!((pitch.first_half_overshoot - bias / 0.1).abs() < HALF_OVERSHOOT_ROUNDING, "{pitch:?}");
        assert!((pitch.second_half_overshoot + bias / 0.1).abs() < HALF_OVERSHOOT_ROUNDING, "{pitch:?}");
        assert!(m.altitude.overshoot.abs() < ROUNDING && m.altitude.sag == 0.0, "{:?}", m.altitude);
        assert_eq!(m.doublets.len(), 3);
    }
}

/// An oscillation about the reference shows in the peak-to-peak, not in
/// the signed mean; an offset in the mean, not in the peak-to-peak.
#[test]
fn steady_state_tells_an_offset_from_an_oscillation() {
    let scenario = quadcog_models::resolve("hover-no-payload").unwrap();
    let mut run = tracking(&scenario, 0.0);
    let n = run.samples.len();
    for (k, s) in run.samples.iter_mut().enumerate() {
        // Whole periods of 1 s over the 10 s window.
        s.z += 0.01 * (2.0 * std::f64::consts::PI * k as f64 * 1e-3).sin();
    }
    let m = ClaimMetrics::of(&run, &scenario);
    assert!(m.altitude.steady_mean.abs() < SAMPLED_SINE, "{:?}", m.altitude);
    assert!((m.altitude.steady_peak_to_peak - 0.02).abs() < SAMPLED_SINE, "{:?}", m.altitude);
    for s in &mut run.samples[n - 20_000..] {
        s.z = 1.0 + 0.003;
    }
    let m = ClaimMetrics::of(&run, &scenario);
    assert!((m.altitude.steady_mean - 0.003).abs() < ROUNDING && m.altitude.steady_peak_to_peak < ROUNDING);
}

/// The agreement bound is tight: moving one channel by d moves its
/// metrics by up to d, and a metric moved further is reported.
#[test]
fn agreement_bounds_follow_the_channel_differences() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    let a = tracking(&scenario, 0.0);
    let b = tracking(&scenario, 1e-4);
    let (ma, mb) = (ClaimMetrics::of(&a, &scenario), ClaimMetrics::of(&b, &scenario));
    let d = ChannelDifferences::between(&a, &b, &scenario);
    assert!((d.angle[1] - 1e-4).abs() < ROUNDING && d.z == 0.0);
    ma.agrees_with(&mb, &d, METRIC_ROUNDING).unwrap();
    let tighter = ChannelDifferences { angle: [0.0, 0.5e-4, 0.0], ..d };
    let e = ma.agrees_with(&mb, &tighter, METRIC_ROUNDING).unwrap_err();
    assert!(e.contains("pitch"), "{e}");
}
