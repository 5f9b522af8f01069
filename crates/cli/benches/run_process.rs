//! What a `quadcog run` costs as a process against the simulation loop
//! alone, measured in the same run (the machine is shared: the ratio is the
//! result, not the milliseconds): a 20 s equations run of the paper's 0.2
//! kg scenario, full CSV, and the bytes it writes; and, when MuJoCo is
//! installed (`scripts/mujoco-check` puts it in `.venv`), MuJoCo stepping
//! the same vehicle 20,000 times at the loop's 1 ms (RK4,
//! `scripts/mujoco_flight.py`, the best of five).
//!
//! `cargo bench -p quadcog --bench run_process`

use quadcog_harness::BuildPlant;
use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use quadcog_harness::{Step, simulate};
use quadcog_plant::BodyState;

/// Repetitions of each measurement; the median is reported.
const REPEATS: usize = 31;

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

fn main() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").expect("shipped scenario");
    let dir = std::env::temp_dir().join(format!("quadcog-bench-run-{}", std::process::id()));
    let time = |f: &mut dyn FnMut()| {
        f(); // warm-up
        median(
            (0..REPEATS)
                .map(|_| {
                    let start = Instant::now();
                    f();
                    start.elapsed()
                })
                .collect(),
        )
    };
    let simulation = time(&mut || {
        let mut plant = scenario.build(quadcog_models::EQUATIONS);
        let ended = simulate(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |_: &Step| {
            ControlFlow::Continue(())
        });
        assert!(ended.expect("runs").is_continue());
    });
    let process = |extra: &[&str]| {
        time(&mut || {
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_quadcog"))
                .args(["run", "paper-payload-0.2kg", "--out", dir.to_str().unwrap()])
                .args(extra)
                .stdout(std::process::Stdio::null())
                .status()
                .expect("runs");
            assert!(status.success());
        })
    };
    let full = process(&[]);
    let bytes = std::fs::metadata(dir.join("equations-paper-payload-0.2kg.csv")).expect("written").len();
    let no_rows = process(&["--every", "100000"]);
    let _ = std::fs::remove_dir_all(&dir);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let python = root.join(".venv/bin/python");
    let mujoco = python.exists().then(|| {
        let out = std::process::Command::new(&python)
            .arg(root.join("scripts/mujoco_flight.py"))
            .args(["--quadcog", env!("CARGO_BIN_EXE_quadcog"), "--dt", "1e-3", "--repeat", "5"])
            .output()
            .expect("python runs");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let seconds: f64 = text.lines().last().and_then(|l| l.trim().parse().ok()).expect("seconds");
        Duration::from_secs_f64(seconds)
    });
    println!("simulation loop alone          {:>8.2} ms (baseline)", simulation.as_secs_f64() * 1e3);
    println!(
        "quadcog run, full CSV          {:>8.2} ms  {:.1}x the loop  ({:.2} MB)",
        full.as_secs_f64() * 1e3,
        full.as_secs_f64() / simulation.as_secs_f64(),
        bytes as f64 / 1e6
    );
    println!(
        "quadcog run, first/last rows   {:>8.2} ms  {:.1}x the loop  (process start and loop)",
        no_rows.as_secs_f64() * 1e3,
        no_rows.as_secs_f64() / simulation.as_secs_f64()
    );
    match mujoco {
        Some(m) => println!(
            "MuJoCo, 20,000 steps of 1 ms   {:>8.2} ms  {:.1}x the loop  (quadcog run: {:.2}x MuJoCo)",
            m.as_secs_f64() * 1e3,
            m.as_secs_f64() / simulation.as_secs_f64(),
            full.as_secs_f64() / m.as_secs_f64()
        ),
        None => println!("MuJoCo: not in .venv (scripts/mujoco-check installs it); not measured"),
    }
}
