//! The lockstep protocol's cost per tick (docs/performance.md): an advance
//! through an engine that does nothing (this very binary, started again as
//! an echo engine: every microsecond is the protocol's, two pipes and two
//! processes), against the equation model's own advance, timed in the same
//! run as the baseline; and the controller role's: a demand of an outside
//! controller that does nothing (this binary again) and of the Python PD of
//! `examples/outside_controller/pd.py`, against the paper's PID in
//! process.
//!
//! `cargo bench -p quadcog-engines --bench protocol`

use std::hint::black_box;
use std::io::{BufRead, Read, Write};
use std::num::NonZeroU32;

use criterion::Criterion;
use quadcog_controller::{ControlLaw, ControllerConfig, Measurement, Pid, Reference};
use quadcog_engines::{
    ADVANCE, DEMAND_LEN, EngineSpec, Outside, ProcessController, ProcessSettings, RESET, STATE_LEN, TICK_LEN,
};
use quadcog_plant::{BodyState, Input, MotorLoads};
use quadcog_registry::ControllerKind;
use quadcog_registry::Model;
use quadcog_vehicle::Vehicle;

/// Set in the echo engine's environment.
const ECHO: &str = "QUADCOG_BENCH_ECHO";

/// The argument that starts this binary as the echo controller.
const ECHO_CONTROLLER: &str = "--echo-controller";

/// The echo controller: the welcome, then every tick answered with a
/// demand of zeros.
fn echo_controller() {
    let mut input = std::io::stdin().lock();
    let mut out = std::io::stdout().lock();
    let mut hello = String::new();
    input.read_line(&mut hello).expect("a hello");
    writeln!(out, r#"{{"protocol": 1, "role": "controller", "name": "echo", "version": "1"}}"#)
        .and_then(|()| out.flush())
        .expect("the welcome");
    let mut frame = [0u8; TICK_LEN * 8];
    while input.read_exact(&mut frame).is_ok() {
        if out.write_all(&[0u8; DEMAND_LEN * 8]).and_then(|()| out.flush()).is_err() {
            return;
        }
    }
}

/// The tick of a law: a demand at hover.
fn controllers(c: &mut Criterion, vehicle: &Vehicle) {
    let config = ControllerConfig::paper(vehicle);
    let (reference, sensed) = (Reference::default(), Measurement::default());
    let mut pid = Pid::new(config);
    c.bench_function("baseline/pid_demand", |b| {
        b.iter(|| pid.demand(black_box(&reference), black_box(&sensed), None))
    });
    let exe = std::env::current_exe().expect("this binary").display().to_string();
    let pd = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/outside_controller/pd.py");
    for (name, command) in [
        ("controller/echo", vec![exe, ECHO_CONTROLLER.into()]),
        ("controller/python_pd", vec!["python3".into(), pd.into()]),
    ] {
        let settings = ProcessSettings {
            command,
            dir: std::env::temp_dir(),
            timeout: 30.0,
            parameters: serde_json::json!({}),
            file: "bench.toml".into(),
        };
        let mut law = ProcessController.build(&config, &settings);
        law.demand(&reference, &sensed, None);
        assert_eq!(law.fault(), None, "{name} answers");
        c.bench_function(name, |b| b.iter(|| law.demand(black_box(&reference), black_box(&sensed), None)));
        assert_eq!(law.fault(), None, "{name} answered every tick");
    }
}

/// The echo engine: the welcome, then every frame answered with the state
/// of the last reset.
fn echo() {
    let mut input = std::io::stdin().lock();
    let mut out = std::io::stdout().lock();
    let mut hello = String::new();
    input.read_line(&mut hello).expect("a hello");
    writeln!(out, r#"{{"protocol": 1, "engine": "echo", "version": "1", "order": 1.0, "features": ["non_physical_inertia"]}}"#)
        .and_then(|()| out.flush())
        .expect("the welcome");
    let mut state = [0u8; STATE_LEN * 8];
    let mut tag = [0u8; 8];
    while input.read_exact(&mut tag).is_ok() {
        let tag = f64::from_le_bytes(tag);
        let mut body = vec![0u8; if tag == RESET { 13 * 8 } else { 8 * 8 }];
        if input.read_exact(&mut body).is_err() {
            return;
        }
        if tag == RESET {
            state[..13 * 8].copy_from_slice(&body);
        } else {
            assert_eq!(tag, ADVANCE, "a frame tag");
        }
        if out.write_all(&state).and_then(|()| out.flush()).is_err() {
            return;
        }
    }
}

fn bench(c: &mut Criterion) {
    let vehicle = Vehicle::paper();
    let loads = MotorLoads { thrust: [4.5, 4.4, 4.5, 4.4], reaction: [0.09, 0.088, 0.09, 0.088] };
    let input = Input::still_air(loads);
    // The baseline: the equation model's advance over one 1 ms period.
    let mut equations = quadcog_equations::Equations.build(
        &vehicle,
        &quadcog_equations::EquationOptions::default(),
        NonZeroU32::MIN,
    );
    equations.set_state(&BodyState::at_rest_level());
    c.bench_function("baseline/equations_advance", |b| b.iter(|| equations.advance(black_box(&input), 1e-3)));
    // The same advance through the protocol to an engine that does nothing.
    let exe = std::env::current_exe().expect("this binary");
    let text = format!(
        "command = [{:?}]\norder = 1\ndt = 1e-3\nfeatures = [\"non_physical_inertia\"]\n",
        exe.display().to_string()
    );
    let dir = std::env::temp_dir().join("quadcog-bench-echo");
    std::fs::create_dir_all(&dir).expect("a folder");
    let spec = EngineSpec::from_toml_str(&text, &dir.join("engine.toml")).expect("valid");
    // SAFETY: single-threaded here, before any engine starts.
    unsafe { std::env::set_var(ECHO, "1") };
    controllers(c, &vehicle);
    let outside = Outside::new(spec);
    let settings = outside.default_settings();
    let mut plant = outside.build(&vehicle, &settings, NonZeroU32::MIN);
    plant.set_state(&BodyState::at_rest_level());
    assert_eq!(plant.fault(), None, "the echo engine answers");
    c.bench_function("protocol/advance", |b| b.iter(|| plant.advance(black_box(&input), 1e-3)));
    assert_eq!(plant.fault(), None, "the echo engine answered every frame");
}

fn main() {
    if std::env::args().any(|a| a == ECHO_CONTROLLER) {
        echo_controller();
        return;
    }
    if std::env::var_os(ECHO).is_some() {
        echo();
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
