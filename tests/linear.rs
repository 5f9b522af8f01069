//! The closed loop linearised about hover trim: checked against the
//! analytic PID loops, shown able to detect instability, and compared with
//! the sweep's classification along a line of payload masses
//! (`cargo run --release -p quadcog -- linearise`, `docs/stability.md`).

use nalgebra::{Complex, Matrix3, Vector3};
use quadcog_control_studies::linear::linearise;
use quadcog_control_studies::sweep::{Class, run_cell};
use quadcog_controller::PidGains;
use quadcog_scenario::Scenario;
use quadcog_vehicle::Payload;

/// Continuous-time poles `ln(lambda) / Ts` of the linearised one-tick map.
fn poles(scenario: &Scenario, payload: Option<&Payload>) -> Vec<Complex<f64>> {
    let ts = scenario.ts();
    linearise(&scenario.with_payload(payload))
        .eigenvalues
        .iter()
        .map(|&(re, im)| Complex::new(re, im).ln() / ts)
        .collect()
}

/// Roots of `J s^3 + kd s^2 + kp s + ki` (one PID channel on an inertia J,
/// derivative on the measured rate), from the companion matrix.
fn pid_roots(inertia: f64, g: &PidGains) -> Vec<Complex<f64>> {
    let (a2, a1, a0) = (g.kd / inertia, g.kp / inertia, g.ki / inertia);
    Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -a0, -a1, -a2).complex_eigenvalues().iter().copied().collect()
}

/// The 1 ms zero-order hold and the one-tick delay of the integrator shift
/// the poles by about `|s|^2 Ts / 2`, 0.5 % of |s| at the fastest pole
/// (-9.8). The yaw loop's fast pair is nearly a double root, whose position
/// is ill-conditioned (it moves by 4 % for that shift), so the check
/// compares each channel's characteristic polynomial, rebuilt from the
/// matched poles: its coefficients move like the poles, 1 % bounds them.
const COEFFICIENT_RELATIVE: f64 = 1e-2;

/// docs/model.md section 7: the altitude loop's damping ratio is "about
/// 0.08" with the Table V gains; "about" read as the next digit.
const ALTITUDE_DAMPING: std::ops::Range<f64> = 0.07..0.09;

#[test]
fn linearisation_reproduces_the_four_pid_loops_at_hover() {
    let scenario = quadcog_models::resolve("hover-no-payload").unwrap();
    let mp = scenario.vehicle().nominal_mass_properties();
    let g = &scenario.controller().gains();
    let found = poles(&scenario, None);
    assert_eq!(found.len(), 12);
    let mut unused = found.clone();
    for (name, inertia, gains) in [
        ("altitude", mp.mass, &g.altitude),
        ("roll", mp.I_C_B[(0, 0)], &g.roll),
        ("pitch", mp.I_C_B[(1, 1)], &g.pitch),
        ("yaw", mp.I_C_B[(2, 2)], &g.yaw),
    ] {
        // Take the linearisation's poles nearest to this channel's roots.
        let matched: Vec<Complex<f64>> = pid_roots(inertia, gains)
            .iter()
            .map(|r| {
                let i = (0..unused.len())
                    .min_by(|&a, &b| (unused[a] - r).norm().total_cmp(&(unused[b] - r).norm()))
                    .unwrap();
                unused.swap_remove(i)
            })
            .collect();
        // (s - a)(s - b)(s - c) = s^3 - (a+b+c) s^2 + (ab+bc+ca) s - abc.
        let (a, b, c) = (matched[0], matched[1], matched[2]);
        let coefficients = [-(a + b + c).re, (a * b + b * c + c * a).re, -(a * b * c).re];
        let expected = [gains.kd / inertia, gains.kp / inertia, gains.ki / inertia];
        for (got, want) in coefficients.iter().zip(expected) {
            assert!(
                (got - want).abs() <= COEFFICIENT_RELATIVE * want.abs(),
                "{name}: {coefficients:?} vs {expected:?}"
            );
        }
    }
    // docs/model.md section 7: the altitude loop's damping ratio is about 0.08.
    let altitude = found.iter().find(|s| s.im.abs() > 1.0 && s.im.abs() < 2.0).expect("altitude pair");
    let zeta = -altitude.re / altitude.norm();
    assert!(ALTITUDE_DAMPING.contains(&zeta), "altitude damping ratio {zeta}");
}

/// Roll derivative gain, N m s/rad, that destabilises the sampled loop
/// while the continuous one stays stable: with derivative on the measured
/// rate and a zero-order hold, the roll rate obeys, tick to tick,
/// `p_(k+1) = (1 - kd Ts / I_xx) p_k`, which diverges once
/// `kd Ts / I_xx > 2`, i.e. kd > 2 I_xx / Ts = 53 for the loaded vehicle
/// (I_xx = 0.027 kg m^2 about O, Ts = 1 ms); 80 is 1.5x past that. Every
/// gain positive: the continuous PID loop `J s^3 + kd s^2 + kp s + ki` is
/// stable for any positive gains with kd kp > J ki.
const SAMPLING_UNSTABLE_KD: f64 = 80.0;

/// A mass of the sweep's grid, `0:0.4:N`, within rounding of the grid
/// value it stands for (0.3 may be 0.30000000000000004).
const GRID_ROUNDING: f64 = 1e-9;

/// A loop unstable for a reason a continuous-time analysis cannot see: a
/// large, positive roll derivative gain. The linearisation of the sampled
/// loop finds it, the nonlinear run saturates, and the same gains at a ten
/// times shorter controller period (kd Ts / I_xx = 0.3) are stable, linear
/// and nonlinear: the sampling is the cause.
#[test]
fn linearisation_detects_an_unstable_loop() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    let mut gains = *scenario.controller().gains();
    gains.roll.kd = SAMPLING_UNSTABLE_KD;
    assert!(gains.roll.kd > 0.0 && gains.roll.kp > 0.0 && gains.roll.ki > 0.0);
    let unstable = scenario.with_gains(gains).unwrap();
    let lin = linearise(&unstable);
    assert!(lin.spectral_radius > 1.0, "spectral radius {}", lin.spectral_radius);
    // The continuous-time PID loop on the roll inertia is stable.
    let inertia = scenario.vehicle().mass_properties().I_O_B[(0, 0)];
    assert!(pid_roots(inertia, &gains.roll).iter().all(|s| s.re < 0.0), "continuous loop stable");
    let cell = run_cell(&unstable, quadcog_models::EQUATIONS, 0.2, Vector3::new(0.02, 0.0, -0.15));
    // The nonlinear run cannot grow without bound: the voltage clamps
    // turn the divergence into a limit cycle of motors chattering between
    // their limits (measured: 19,938 of 20,000 ticks at a limit, 0.15 rad
    // of tilt) where the nominal gains spend almost none there.
    eprintln!("kd = {SAMPLING_UNSTABLE_KD} at 1 ms: {cell:?}");
    assert_eq!(cell.class, Class::Saturating, "{cell:?}");
    assert!(cell.saturated_ticks > unstable.ticks() * 9 / 10, "{cell:?}");
    // Sampled ten times faster, the same gains are stable.
    let text = std::fs::read_to_string(scenario.origin())
        .unwrap()
        .replace("duration = 20.0", "duration = 20.0\nts = 1e-4");
    let fast = quadcog_models::from_toml_str(&text, scenario.origin()).unwrap().with_gains(gains).unwrap();
    assert_eq!(fast.ts(), 1e-4);
    let lin = linearise(&fast);
    assert!(lin.spectral_radius < 1.0, "at 0.1 ms: spectral radius {}", lin.spectral_radius);
    let cell = run_cell(&fast, quadcog_models::EQUATIONS, 0.2, Vector3::new(0.02, 0.0, -0.15));
    assert_eq!(cell.class, Class::Stable, "at 0.1 ms: {cell:?}");
}

#[test]
fn linear_prediction_and_sweep_differ_for_heavy_far_forward_payloads() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    let p = Vector3::new(0.1, 0.0, -0.15);
    for i in 0..=16 {
        let m = 0.05 * f64::from(i);
        let payload = (m > 0.0).then(|| Payload::new(m, p).unwrap());
        let lin = linearise(&scenario.with_payload(payload.as_ref()));
        // Small-signal: stable for every mass on the line.
        assert!(lin.spectral_radius < 1.0 && lin.trim_within_limits, "m = {m}: {}", lin.spectral_radius);
        // Large-signal: from a level start with empty integrators, the
        // payload's pitch moment m g x tilts the vehicle past the limit
        // before the integrator takes over, from 0.3 kg on.
        let cell = run_cell(&scenario, quadcog_models::EQUATIONS, m, p);
        let expected = if m >= 0.3 - GRID_ROUNDING { Class::Diverged } else { Class::Stable };
        assert_eq!(cell.class, expected, "m = {m}: largest tilt {} rad", cell.max_tilt);
    }
}
