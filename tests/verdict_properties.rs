//! No false alarms, and no blindness, shown statistically: scenarios drawn
//! from the envelope a user would fly (none of them shipped) must PASS the
//! verdict with the models as they are, and FAIL it, by the band, in the
//! model that carries it, when one model carries a 1e-4 slip of one number.
//!
//! The envelope: a controller period of 0.5, 1 or 2 ms; 2 to 8 s of
//! flight; a payload of 0.01-0.5 kg anywhere in a box under the frame (x,
//! y within 0.1 m of O, z from 0.05 to 0.25 m below it) in three cases of
//! four, else none; a grasp (when none is aboard) or a release (when one
//! is) in flight in half the cases; every gain 0.5-2x Table V; an altitude
//! step of 0.5-2 m and roll, pitch and yaw doublets of 0.05-0.2 rad of
//! either sign at random times; actuator offsets b within -0.2..0.3 N and d
//! within +-2 mN m, a voltage limit of 8-11.1 V; divergence limits of
//! 0.8-1.5 rad of tilt and 20-60 rad/s. Half the cases fly the effects of
//! REFERENCE.md section 8: motor lag of 10-100 ms in some, always rotor
//! drag of 0-0.05 s/m and drag areas of 0-0.06 m^2 at a centre of pressure
//! within 3 cm of O, in a steady wind of up to 4 m/s per axis with one gust
//! of up to 3 m/s per axis. A run that leaves the divergence limits or
//! outlives its predictability horizon is judged up to there (an honest
//! window still has to PASS).
//!
//! The slip is drawn from every family that acts from the first doublets
//! on: the large parts' masses, the motors' and propellers' masses, the
//! centre's inertias (each axis has its doublet), a motor's position, the
//! rotor joints' in-plane coordinates, the payload's mass and lever arm,
//! and the drag's numbers where the wind makes them act.
//!
//! Cost: two verdicts per case; [`CASES`] cases with the fixed [`SEED`]
//! keep the test near a minute on two cores.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use quadcog_harness::scenario::ParsedScenario;
use quadcog_harness::study::{Depth, run_study};
use quadcog_harness::verdict::{Outcome, Rule};
use quadcog_harness::{ModelKind, Scenario, Slip};
use quadcog_vehicle::{PAPER_VEHICLE_TOML, Vehicle};

/// Cases drawn (each is a correct run and a slipped one).
const CASES: u32 = 7;
/// The seed of the draws: the same cases on every run.
const SEED: u64 = 0x5ca1_ab1e;
/// The slip every case carries in one model: a hundred times the
/// detection threshold of the numbers drawn (docs/cross-validation.md:
/// 1e-6 or smaller on the shipped scenarios).
const SLIP: f64 = 1e-4;

/// One drawn case.
#[derive(Debug, Clone)]
struct Case {
    ts: f64,
    duration: f64,
    payload: Option<(f64, [f64; 3])>,
    /// A payload change at this fraction of the run, if any.
    event: Option<f64>,
    gain_factors: [[f64; 3]; 4],
    step: (f64, f64),
    /// Each doublet's start and width as fractions of the run, and its
    /// amplitude (signed).
    doublets: [(f64, f64, f64); 3],
    b: f64,
    d: f64,
    v_max: f64,
    limits: (f64, f64),
    slip_model: usize,
    slip_number: usize,
    effects: Option<Effects>,
}

/// The effects a case flies (REFERENCE.md section 8).
#[derive(Debug, Clone)]
struct Effects {
    tau: Option<f64>,
    rotor_drag: f64,
    drag_area: [f64; 3],
    centre_of_pressure: [f64; 3],
    wind: [f64; 3],
    gust: (f64, f64, [f64; 3]),
}

fn effects() -> impl Strategy<Value = Effects> {
    let tau = prop::option::of(0.01f64..0.1);
    let areas = prop::array::uniform3(0.0f64..0.06);
    let cp = prop::array::uniform3(-0.03f64..0.03);
    let wind = prop::array::uniform3(-4.0f64..4.0);
    let gust = (0.1f64..0.6, 0.05f64..0.3, prop::array::uniform3(-3.0f64..3.0));
    (tau, 0.0f64..0.05, areas, cp, wind, gust).prop_map(
        |(tau, rotor_drag, drag_area, centre_of_pressure, wind, gust)| Effects {
            tau,
            rotor_drag,
            drag_area,
            centre_of_pressure,
            wind,
            gust,
        },
    )
}

/// A time on the tick grid of period `ts`.
fn on_grid(t: f64, ts: f64) -> f64 {
    (t / ts).round() * ts
}

fn case() -> impl Strategy<Value = Case> {
    let payload = prop::option::weighted(0.75, (0.01f64..0.5, -0.1f64..0.1, -0.1f64..0.1, -0.25f64..-0.05))
        .prop_map(|p| p.map(|(m, x, y, z)| (m, [x, y, z])));
    let factors = prop::array::uniform4(prop::array::uniform3(0.5f64..2.0));
    let step = (0.05f64..0.2, 0.5f64..2.0);
    // Start and width as fractions of the run; the sign of the amplitude.
    let doublet = (0.1f64..0.6, 0.05f64..0.15, 0.05f64..0.2, any::<bool>())
        .prop_map(|(start, width, a, negative)| (start, width, if negative { -a } else { a }));
    (
        (prop::sample::select(vec![5e-4, 1e-3, 2e-3]), 2.0f64..8.0),
        payload,
        prop::option::of(0.2f64..0.8),
        factors,
        step,
        prop::array::uniform3(doublet),
        (-0.2f64..0.3, -0.002f64..0.002, 8.0f64..11.1),
        (0.8f64..1.5, 20.0f64..60.0),
        (0usize..3, 0usize..64),
        prop::option::of(effects()),
    )
        .prop_map(
            |(
                (ts, duration),
                payload,
                event,
                gain_factors,
                step,
                doublets,
                (b, d, v_max),
                limits,
                (slip_model, slip_number),
                effects,
            )| Case {
                ts,
                duration: on_grid(duration, ts),
                payload,
                event,
                gain_factors,
                step,
                doublets,
                b,
                d,
                v_max,
                limits,
                slip_model,
                slip_number,
                effects,
            },
        )
}

fn scenario(c: &Case) -> Scenario {
    let (ts, duration) = (c.ts, c.duration);
    let at = |fraction: f64| on_grid(fraction * duration, ts);
    let table_v = [[3.0, 0.45, 0.6], [0.5, 0.075, 0.1], [0.5, 0.075, 0.1], [5.0, 0.75, 1.0]];
    let gains: Vec<String> = ["altitude", "roll", "pitch", "yaw"]
        .iter()
        .zip(table_v.iter().zip(&c.gain_factors))
        .map(|(name, (g, f))| {
            format!("{name} = {{ kp = {}, ki = {}, kd = {} }}", g[0] * f[0], g[1] * f[1], g[2] * f[2])
        })
        .collect();
    let doublet = |(start, width, amplitude): (f64, f64, f64)| {
        format!(
            "[{{ kind = \"doublet\", start = {}, width = {}, amplitude = {amplitude} }}]",
            at(start),
            at(width).max(ts)
        )
    };
    let vec3 = |v: [f64; 3]| format!("[{}, {}, {}]", v[0], v[1], v[2]);
    let payload =
        c.payload.map_or(String::new(), |(m, p)| format!("[payload]\nmass = {m}\nposition = {}\n", vec3(p)));
    let event = c.event.map_or(String::new(), |f| match c.payload {
        Some(_) => format!("[[event]]\nkind = \"release\"\nat = {}\n", at(f)),
        None => format!(
            "[[event]]\nkind = \"grasp\"\nat = {}\nmass = 0.15\nposition = [0.02, -0.01, -0.12]\n",
            at(f)
        ),
    });
    let wind = c.effects.as_ref().map_or(String::new(), |e| {
        let (start, width, v) = e.gust;
        format!(
            "[wind]\nvelocity = {}\ngusts = [{{ start = {}, width = {}, velocity = {} }}]\n",
            vec3(e.wind),
            at(start),
            at(width).max(ts),
            vec3(v)
        )
    });
    let text = format!(
        "name = \"drawn\"\nvehicle = \"drawn-vehicle.toml\"\nduration = {duration}\nts = {ts}\n{payload}\
         [reference]\nz = [{{ kind = \"step\", start = {}, amplitude = {} }}]\nphi = {}\ntheta = {}\npsi = {}\n\
         [gains]\n{}\n[limits]\nmax_tilt = {}\nmax_rate = {}\n{event}{wind}",
        at(c.step.0),
        c.step.1,
        doublet(c.doublets[0]),
        doublet(c.doublets[1]),
        doublet(c.doublets[2]),
        gains.join("\n"),
        c.limits.0,
        c.limits.1,
    );
    let mut vehicle_text = PAPER_VEHICLE_TOML
        .replace("b = 0.0", &format!("b = {}", c.b))
        .replace("d = 0.0", &format!("d = {}", c.d))
        .replace("v_max = 11.1", &format!("v_max = {}", c.v_max));
    if let Some(e) = &c.effects {
        if let Some(tau) = e.tau {
            vehicle_text += &format!("\n[motor]\ntime_constant = {tau}\n");
        }
        vehicle_text += &format!(
            "\n[aero]\nrotor_drag = {}\ndrag_area = {}\ncentre_of_pressure = {}\n",
            e.rotor_drag,
            vec3(e.drag_area),
            vec3(e.centre_of_pressure)
        );
    }
    let vehicle = Vehicle::from_toml_str(&vehicle_text, "drawn-vehicle.toml").expect("a valid drawn vehicle");
    ParsedScenario::parse(&text, std::path::Path::new("drawn.toml"))
        .and_then(|p| p.with_vehicle(&vehicle))
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// A payload coordinate smaller than this (1 mm) moves the CoG by under
/// 0.1 mm: its relative slip is too small a moment to show in a short case.
const VISIBLE_OFFSET: f64 = 1e-3;

/// A steady wind component (m/s), a drag area (m^2) and a rotor drag (s/m)
/// under these make drags of under ~1e-2 N, whose 1e-4 slip moves the
/// short case by less than its bands can show; over them, the drag's
/// numbers act from t = 0 like the masses.
const VISIBLE_WIND: f64 = 1.0;
const VISIBLE_AREA: f64 = 0.01;
const VISIBLE_ROTOR_DRAG: f64 = 0.005;

/// The numbers a case may slip, from every family, each one that acts once
/// the case's doublets have moved every axis: masses (the controller's
/// nominal mass meets the true weight at once), the motors' and
/// propellers' masses, the centre's inertias (each axis has a doublet), the
/// motors' radial positions and the joints' in-plane coordinates (their
/// moments), the payload's mass and lever arm in x and y while it is
/// aboard from the start, the drag's numbers where the wind makes them act.
/// The joints' z cannot be seen (the thrust acts along it:
/// docs/cross-validation.md).
fn visible_numbers(s: &Scenario) -> Vec<String> {
    let mut out = vec!["part.centre.mass".to_owned()];
    out.extend((1..=4).map(|i| format!("part.motor-{i}.mass")));
    out.extend((1..=4).map(|i| format!("part.propeller-{i}.mass")));
    out.extend((0..3).map(|i| format!("part.centre.inertia.{i}")));
    out.extend(["part.motor-1.position.0", "part.motor-2.position.1"].map(str::to_owned));
    out.extend(
        ["rotor.1.joint.0", "rotor.2.joint.1", "rotor.3.joint.0", "rotor.4.joint.1"].map(str::to_owned),
    );
    if let Some(p) = s.payload() {
        out.push("payload.mass".into());
        let l = p.p_OL_B();
        out.extend((0..2).filter(|&i| l[i].abs() > VISIBLE_OFFSET).map(|i| format!("payload.position.{i}")));
    }
    if let Some(a) = s.vehicle().aero() {
        let w = s.wind().steady_G();
        if a.rotor_drag > VISIBLE_ROTOR_DRAG && w.xy().amax() > VISIBLE_WIND {
            out.push("aero.rotor_drag".into());
        }
        out.extend(
            (0..3)
                .filter(|&i| a.drag_area[i] > VISIBLE_AREA && w[i].abs() > VISIBLE_WIND)
                .map(|i| format!("aero.drag_area.{i}")),
        );
    }
    out
}

#[test]
fn drawn_scenarios_pass_as_they_are_and_fail_with_a_slip_in_one_model() {
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&case(), |c| {
            let s = scenario(&c);
            let depth = Depth::Verdict { max_levels: 4 };
            let study = run_study(&s, depth, &|_, _| {});
            let v = study.verdict.as_ref().expect("a verdict");
            prop_assert_eq!(v.verdict, Outcome::Pass, "{:?}: {:?}", c, study.verdicts());
            let numbers = visible_numbers(&s);
            let model = ModelKind::all()[c.slip_model];
            let slip =
                Slip { model, path: numbers[c.slip_number % numbers.len()].clone(), factor: 1.0 + SLIP };
            println!(
                "case: {} s at {} ms, payload {:?}, events {}, effects {:?}, judged to {} s ({}); slip {slip}",
                c.duration,
                c.ts * 1e3,
                c.payload.map(|p| p.0),
                s.events().len(),
                s.effects(),
                v.judged_until_s,
                v.window.cause()
            );
            let slipped = run_study(&s.with_slip(&slip).expect("a valid slip"), depth, &|_, _| {});
            let v = slipped.verdict.as_ref().expect("a verdict");
            prop_assert_eq!(v.verdict, Outcome::Fail, "{}: {:?}: {:?}", slip, c, slipped.verdicts());
            // The failing engine is the slipped one, or both when the slip
            // sits in the equation model; the band caught it.
            for m in &v.models {
                let slipped_here = model == ModelKind::Equations || m.model == model;
                prop_assert_eq!(
                    m.outcome == Outcome::Fail,
                    slipped_here,
                    "{}: {}: {}",
                    slip,
                    m.model,
                    m.reason
                );
                if slipped_here {
                    prop_assert_eq!(m.rule, Rule::Band, "{}: {}: {}", slip, m.model, m.reason);
                }
            }
            Ok(())
        })
        .unwrap();
}
