//! Outside engines under the verdict (docs/engines.md): the shipped
//! example engine PASSes, and FAILs with each of its faults and a slip; an
//! engine that breaks the protocol (`tests/engines/rogue`) is one line
//! naming the engine, the tick and what happened, and leaves nothing
//! written; a scenario that needs a feature the engine lacks is refused;
//! no engine process outlives its run, Ctrl-C included.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn quadcog() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_quadcog"));
    c.env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("QUADCOG_ENGINE_FAULT")
        .env_remove("QUADCOG_ENGINES");
    c
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The folder of the test's own engines.
fn test_engines() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/engines")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-engines-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scenario written for this test and not shipped: 4 s of the paper
/// vehicle with a 0.2 kg payload off both axes, an altitude step, a roll
/// and a yaw doublet.
fn scenario(dir: &Path) -> PathBuf {
    let path = dir.join("engine-check.toml");
    let vehicle = root().join("fixtures/vehicles/paper.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"engine-check\"\nvehicle = {vehicle:?}\nduration = 4.0\n\
             [payload]\nmass = 0.2\nposition = [0.02, 0.03, -0.15]\n\
             [reference]\nz = [{{ kind = \"step\", start = 0.5, amplitude = 1.0 }}]\n\
             phi = [{{ kind = \"doublet\", start = 1.5, width = 0.5, amplitude = 0.1 }}]\n\
             psi = [{{ kind = \"doublet\", start = 2.5, width = 0.5, amplitude = 0.1 }}]\n"
        ),
    )
    .unwrap();
    path
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// The example engine flies the verdict like a built-in model: PASS as
/// it is; FAIL with each fault its adapter makes on purpose, by the rule
/// expected; FAIL with a 1e-5 slip of a part's mass in the vehicle it is
/// handed, by the band.
#[test]
fn the_example_engine_passes_and_its_faults_and_a_slip_fail() {
    let dir = temp_dir("example");
    let scenario = scenario(&dir);
    let compare = |fault: Option<&str>, slip: Option<&str>, out: &str| {
        let mut c = quadcog();
        c.args(["compare", scenario.to_str().unwrap(), "--models", "equations,example", "--out"])
            .arg(dir.join(out));
        if let Some(f) = fault {
            c.env("QUADCOG_ENGINE_FAULT", f);
        }
        if let Some(s) = slip {
            c.args(["--slip", s]);
        }
        c.output().expect("runs")
    };
    let o = compare(None, None, "pass");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("PASS example vs equations"), "{}", text(&o));
    let verdict = std::fs::read_to_string(dir.join("pass/verdict.json")).expect("written");
    assert!(verdict.contains("\"example\""), "the engine is in verdict.json");
    // A fault for another engine leaves this one alone.
    let o = compare(Some("mujoco:reaction-sign"), None, "other");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for (fault, rule) in [("reaction-sign", "the flows differ"), ("thrust-at-o", "the flows differ")] {
        let o = compare(Some(fault), None, fault);
        assert_eq!(o.status.code(), Some(1), "{fault}: {}", text(&o));
        let line = text(&o).lines().find(|l| l.starts_with("FAIL example vs equations")).map(str::to_owned);
        let line = line.unwrap_or_else(|| panic!("{fault}: no verdict line in {}", text(&o)));
        assert!(line.contains(rule), "{fault}: {line}");
    }
    let o = compare(None, Some("example:part.centre.mass=1.00001"), "slip");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("FAIL example vs equations") && text(&o).contains("exceeds its band"),
        "{}",
        text(&o)
    );
}

/// The example engine flies a payload grasped and released in flight (the
/// carry frame: the new mass properties and the state of O after the
/// change): PASS as it is, FAIL by the band with a 1e-5 slip of its
/// centre's mass, and FAIL by the band with the adapter's fault `no-carry`
/// (the change's state taken, its mass properties not). Written for the
/// test: the paper
/// vehicle, 0.1 kg grasped at 0.3 s off both axes, released at 0.7 s,
/// an altitude step.
#[test]
fn the_example_engine_flies_a_grasp_and_a_release() {
    let dir = temp_dir("carry");
    let path = dir.join("carry.toml");
    let vehicle = root().join("fixtures/vehicles/paper.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"carry\"\nvehicle = {vehicle:?}\nduration = 1.0\n\
             [[event]]\nkind = \"grasp\"\nat = 0.3\nmass = 0.1\nposition = [0.03, -0.02, -0.1]\n\
             [[event]]\nkind = \"release\"\nat = 0.7\n\
             [reference]\nz = [{{ kind = \"step\", start = 0.1, amplitude = 1.0 }}]\n"
        ),
    )
    .unwrap();
    let compare = |slip: Option<&str>, fault: Option<&str>, out: &str| {
        let mut c = quadcog();
        c.args(["compare", path.to_str().unwrap(), "--models", "equations,example", "--out"])
            .arg(dir.join(out));
        if let Some(s) = slip {
            c.args(["--slip", s]);
        }
        if let Some(f) = fault {
            c.env("QUADCOG_ENGINE_FAULT", f);
        }
        c.output().expect("runs")
    };
    let o = compare(None, None, "pass");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("PASS example vs equations"), "{}", text(&o));
    for (slip, fault, out) in
        [(Some("example:part.centre.mass=1.00001"), None, "slip"), (None, Some("no-carry"), "fault")]
    {
        let o = compare(slip, fault, out);
        assert_eq!(o.status.code(), Some(1), "{out}: {}", text(&o));
        let line = text(&o).lines().find(|l| l.starts_with("FAIL example vs equations")).map(str::to_owned);
        assert!(line.as_deref().is_some_and(|l| l.contains("exceeds its band")), "{out}: {}", text(&o));
    }
}

/// Each way the rogue engine breaks the protocol, and the words that say so.
const ROGUE_FAULTS: [(&str, &str); 8] = [
    (
        "crash",
        "at tick 100 (t = 0.100 s): closed its output: it crashed (exit status: 3); its last word: rogue: a crash on purpose",
    ),
    ("eof", "at tick 100 (t = 0.100 s): closed its output"),
    ("nan", "at tick 100 (t = 0.100 s): sent a non-finite state: p_GO_G.x = NaN"),
    ("quaternion", "at tick 100 (t = 0.100 s): sent a quaternion of norm 1.9, not of norm 1 within 1e-6"),
    ("hang", "at tick 10 (t = 0.010 s): did not answer within 2 s (timeout in engine.toml); killed"),
    ("silent", "at tick 0 (t = 0.000 s): did not answer within 2 s"),
    ("welcome", "at tick 0 (t = 0.000 s): sent a malformed welcome"),
    ("order", "at tick 0 (t = 0.000 s): rogue 1 says its order is 2, its engine.toml 1"),
];

#[test]
fn an_engine_that_breaks_the_protocol_is_one_line_and_nothing_written() {
    let dir = temp_dir("rogue");
    for (fault, words) in ROGUE_FAULTS {
        let out = dir.join(fault);
        let o = quadcog()
            .arg("--engines")
            .arg(test_engines())
            .args(["compare", "hover-no-payload", "--quick", "--models", "rogue", "--out"])
            .arg(&out)
            .env("QUADCOG_ENGINE_FAULT", fault)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{fault}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("holding")).collect();
        assert_eq!(lines.len(), 1, "{fault}: {err}");
        assert!(lines[0].starts_with("error: rogue failed in hover-no-payload"), "{fault}: {err}");
        assert!(lines[0].contains(words), "{fault}: {words:?} not in {err}");
        assert!(!out.exists(), "{fault}: {} was written", out.display());
    }
    // `run` says the same in one line, and writes no CSV.
    let out = dir.join("run");
    let o = quadcog()
        .arg("--engines")
        .arg(test_engines())
        .args(["run", "hover-no-payload", "--model", "rogue", "--out"])
        .arg(&out)
        .env("QUADCOG_ENGINE_FAULT", "crash")
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.trim_end().lines().count() == 1 && err.contains("rogue failed in hover-no-payload at tick 100"),
        "{err}"
    );
    assert!(!out.join("rogue-hover-no-payload.csv").exists(), "{err}");
    // The same engine, well behaved, is flown and screened.
    let o = quadcog()
        .arg("--engines")
        .arg(test_engines())
        .args(["compare", "hover-no-payload", "--quick", "--models", "rogue", "--out"])
        .arg(dir.join("none"))
        .output()
        .expect("runs");
    assert!(text(&o).contains("rogue"), "{}", text(&o));
    assert!(dir.join("none/report.md").is_file(), "{}", text(&o));
}

#[test]
fn a_scenario_needing_what_an_engine_lacks_is_refused_before_any_run() {
    let dir = temp_dir("refused");
    // The example lacks motor lag and wind, the rogue payload events.
    for (scenario, engine, feature) in [
        ("motor-lag-doublets", "example", "motor lag (motor_lag)"),
        ("wind-gust-payload-0.2kg", "example", "wind (wind)"),
        ("grasp-climb-release", "rogue", "payload events (payload_events)"),
    ] {
        let o = quadcog()
            .arg("--engines")
            .arg(test_engines())
            .args(["compare", scenario, "--models", engine, "--out"])
            .arg(dir.join(scenario))
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{scenario}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{scenario}: {err}");
        assert!(
            err.contains(&format!("the engine {engine} cannot fly this scenario")) && err.contains(feature),
            "{err}"
        );
    }
    // The documents' power tables are the built-in models': `--doc`
    // refuses an engine rather than leave it out in silence.
    let o = quadcog()
        .args(["power", "hover-no-payload", "--doc", "README.md", "--models", "equations,example", "--out"])
        .arg(dir.join("power"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("power --doc flies the built-in models only; --models names the outside engine example"),
        "{err}"
    );
    // A campaign needs an engine model to judge.
    let o = quadcog()
        .args(["campaign", "--cases", "1", "--seed", "1", "--models", "equations"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--models: a campaign judges engine models"), "{err}");
    // `run` of one engine is refused alike, naming the engine's file.
    let o = quadcog()
        .args(["run", "motor-lag-doublets", "--model", "example", "--out"])
        .arg(dir.join("run"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot fly this scenario") && err.contains("engines/example/engine.toml"), "{err}");
    assert!(!err.contains(".."), "the shipped folder's path is canonical: {err}");
    // From the repository's folder the file is named relative to it, as a
    // campaign's record names it wherever its clone is.
    let o = quadcog()
        .current_dir(root())
        .args(["run", "motor-lag-doublets", "--model", "example", "--out"])
        .arg(dir.join("run"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("(engines/example/engine.toml)"), "{err}");
    let o = quadcog().args(["compare", "hover-no-payload", "--models", "equations,nope"]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--models: unknown model \"nope\": expected one of equations, compound, welded"),
        "{err}"
    );
}

/// A controller period the engine file's step does not divide (the
/// rogue's 1 ms against 0.5 ms): the step is fitted to it and the scenario
/// flies; a section that sets a step that does not divide it is refused
/// before any run; one that sets a divisor flies.
#[test]
fn an_engine_s_step_is_fitted_to_the_controller_period_or_refused() {
    let dir = temp_dir("period");
    let half = dir.join("half-ms.toml");
    let half_text = std::fs::read_to_string(scenario(&dir))
        .unwrap()
        .replace("duration = 4.0", "duration = 0.2\nts = 0.0005");
    std::fs::write(&half, &half_text).unwrap();
    let quick = || {
        let _ = std::fs::remove_dir_all(dir.join("half"));
        quadcog()
            .arg("--engines")
            .arg(test_engines())
            .args(["compare", half.to_str().unwrap(), "--quick", "--models", "rogue", "--out"])
            .arg(dir.join("half"))
            .output()
            .unwrap()
    };
    let o = quick();
    assert!(dir.join("half/report.md").is_file(), "the step fitted to the period: {}", text(&o));
    std::fs::write(&half, format!("{half_text}\n[integration.rogue]\ndt = 1e-3\n")).unwrap();
    let o = quick();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("the engine rogue cannot fly this scenario: its step 0.001 s (set in [integration.rogue]) does not divide the controller period 0.0005 s"),
        "{err}"
    );
    std::fs::write(&half, format!("{half_text}\n[integration.rogue]\ndt = 2.5e-4\n")).unwrap();
    let o = quick();
    assert!(dir.join("half/report.md").is_file(), "{}", text(&o));
}

/// An engine that fails (the rogue's crash at tick 100) is no finding: a
/// campaign records the case as `engine-failed` with the engine's line
/// and counts it in no rate (it was a FAIL by divergence); a power table
/// stops with the line (it would have read as a slip caught).
#[test]
fn an_engine_that_fails_in_a_campaign_or_a_power_table_is_no_finding() {
    let dir = temp_dir("failing");
    let crash = "at tick 100 (t = 0.100 s): closed its output: it crashed (exit status: 3)";
    // Seed 25's case 0: 2.1 s at 1 ms, no effect, no event (the rogue flies it).
    let o = quadcog()
        .arg("--engines")
        .arg(test_engines())
        .args(["campaign", "--cases", "1", "--seed", "25", "--models", "equations,rogue", "--out"])
        .arg(dir.join("campaign"))
        .env("QUADCOG_ENGINE_FAULT", "crash")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(dir.join("campaign/campaign.csv")).unwrap();
    assert!(csv.contains(&format!("\"engine-failed: rogue failed in campaign-25-case-0 {crash}")), "{csv}");
    assert_eq!(column(&csv, "correct_verdict"), [""], "no verdict: {csv}");
    let md = std::fs::read_to_string(dir.join("campaign/campaign.md")).unwrap();
    assert!(md.contains("| correct rogue: false alarms | 0 | 0 | 0 | 0 | no decided case |"), "{md}");
    let o = quadcog()
        .arg("--engines")
        .arg(test_engines())
        .args(["power", "hover-no-payload", "--duration", "0.5", "--models", "equations,rogue", "--out"])
        .arg(dir.join("power"))
        .env("QUADCOG_ENGINE_FAULT", "crash")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(crash) && err.contains("no power is measured on runs an engine cut short"), "{err}");
    assert!(!dir.join("power").exists(), "nothing written");
}

/// One CSV column's cells, a row a case.
fn column(csv: &str, name: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    csv.lines().skip(1).map(|l| l.split(',').nth(i).unwrap_or_default().to_owned()).collect()
}

/// A campaign flies a user's engine (given by `--engines`) like a built-in
/// model: a case it cannot fly (seed 2's case 0 grasps a payload in
/// flight, which the example cannot) is judged without it, its column
/// says so and the page says why; the case it can fly (case 1, 2.3 s,
/// no effect) it PASSes; the slip is drawn among the models that fly the
/// case. Its shards merge into the unsharded bytes, and a merge where the
/// engine is not registered is one line naming it.
#[test]
fn a_campaign_judges_an_outside_engine_and_leaves_it_out_where_it_cannot_fly() {
    let dir = temp_dir("campaign");
    let mine = dir.join("engines/mine");
    std::fs::create_dir_all(&mine).unwrap();
    let example = root().join("engines/example");
    // The example without its payload events (a file may claim less than
    // its engine can do): case 0 is one it cannot fly.
    let toml = std::fs::read_to_string(example.join("engine.toml"))
        .unwrap()
        .replace(
            "command = [\"python3\", \"engine.py\"]",
            &format!("command = [\"python3\", {:?}]", example.join("engine.py")),
        )
        .replace(", \"payload_events\"]", "]");
    assert!(toml.contains("example/engine.py") && !toml.contains("payload_events"), "{toml}");
    std::fs::write(mine.join("engine.toml"), toml).unwrap();
    let campaign = |out: &str, shard: Option<&str>| {
        let mut c = quadcog();
        c.arg("--engines").arg(dir.join("engines"));
        c.args(["campaign", "--cases", "2", "--seed", "2", "--models", "equations,compound,mine", "--out"]);
        c.arg(dir.join(out));
        if let Some(k) = shard {
            c.args(["--shard", k]);
        }
        let o = c.output().expect("runs");
        assert!(o.status.success(), "{}", text(&o));
    };
    campaign("whole", None);
    let csv = std::fs::read_to_string(dir.join("whole/campaign.csv")).unwrap();
    assert_eq!(column(&csv, "correct_mine_verdict"), ["left-out", "PASS"], "{csv}");
    assert_eq!(column(&csv, "correct_compound_verdict"), ["PASS", "PASS"], "{csv}");
    assert_eq!(column(&csv, "slipped_own_verdict"), ["FAIL", "FAIL"], "{csv}");
    assert_ne!(column(&csv, "slip_model")[0], "mine", "the slip is among the models that fly the case");
    let md = std::fs::read_to_string(dir.join("whole/campaign.md")).unwrap();
    assert!(
        md.contains("mine was left out of 1 judged cases it cannot fly")
            && md.contains("does not support payload events (payload_events)")
            && md.contains("| correct mine: false alarms | 1 | 1 | 0 | 0 |"),
        "{md}"
    );
    campaign("s0", Some("0/2"));
    campaign("s1", Some("1/2"));
    let merge = |engines: bool, out: &str| {
        let mut c = quadcog();
        if engines {
            c.arg("--engines").arg(dir.join("engines"));
        }
        c.arg("merge").arg(dir.join("s0")).arg(dir.join("s1")).arg("--out").arg(dir.join(out));
        c.output().expect("runs")
    };
    let o = merge(true, "merged");
    assert!(o.status.success(), "{}", text(&o));
    for name in ["campaign.csv", "campaign.md"] {
        let (a, b) =
            (std::fs::read(dir.join("whole").join(name)), std::fs::read(dir.join("merged").join(name)));
        assert!(a.unwrap() == b.unwrap(), "{name} differs between the sharded and the unsharded campaign");
    }
    let o = merge(false, "unmerged");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("the run flew the model mine, which is not registered here"), "{err}");
    assert!(!dir.join("unmerged").exists(), "nothing written");
}

/// Whether the process `pid` is alive (a zombie is not).
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map(|s| s.rsplit(')').next().is_some_and(|rest| !rest.trim_start().starts_with('Z')))
        .unwrap_or(false)
}

/// The engines' processes, each hanging deaf to its input, end when
/// quadcog is interrupted (SIGINT, as Ctrl-C sends, to quadcog alone);
/// and every engine of a completed study has ended when quadcog exits.
#[test]
fn no_engine_process_outlives_quadcog() {
    let dir = temp_dir("pids");
    let pids = dir.join("pids");
    std::fs::create_dir_all(&pids).unwrap();
    // The rogue engine with a long timeout: it hangs until killed.
    let engines = dir.join("engines/deaf");
    std::fs::create_dir_all(&engines).unwrap();
    let rogue = test_engines().join("rogue");
    std::fs::write(engines.join("engine.py"), std::fs::read(rogue.join("engine.py")).unwrap()).unwrap();
    let toml =
        std::fs::read_to_string(rogue.join("engine.toml")).unwrap().replace("timeout = 2", "timeout = 600");
    std::fs::write(engines.join("engine.toml"), toml).unwrap();
    let mut child = quadcog()
        .arg("--engines")
        .arg(dir.join("engines"))
        .args(["compare", "hover-no-payload", "--models", "deaf", "--out"])
        .arg(dir.join("out"))
        .env("QUADCOG_ENGINE_FAULT", "hang")
        .env("ROGUE_PIDS", &pids)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("starts");
    // Wait for the verdict's engine runs (h, h/2, h/4 at least) to hang.
    let start = Instant::now();
    let started = || std::fs::read_dir(&pids).map(|d| d.count()).unwrap_or(0);
    while started() < 3 && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(started() >= 3, "the engine runs started");
    std::thread::sleep(Duration::from_millis(300));
    let running: Vec<u32> = std::fs::read_dir(&pids)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().parse().unwrap())
        .collect();
    assert!(running.iter().all(|&p| alive(p)), "the engines hang");
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    for pid in &running {
        assert!(!alive(*pid), "engine process {pid} outlived quadcog");
    }
    // Nor do the runs' files (the vehicle as each engine was handed it).
    let prefix = format!("quadcog-deaf-{}-", child.id());
    let left: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    // A study that completes: its engines have ended when it exits.
    let before = started();
    let o = quadcog()
        .arg("--engines")
        .arg(test_engines())
        .args(["compare", "hover-no-payload", "--quick", "--models", "rogue", "--out"])
        .arg(dir.join("quick"))
        .env("ROGUE_PIDS", &pids)
        .output()
        .unwrap();
    assert!(dir.join("quick/report.md").is_file(), "{}", text(&o));
    let all: Vec<u32> = std::fs::read_dir(&pids)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().parse().unwrap())
        .collect();
    assert!(all.len() > before, "the quick study flew the engine");
    for pid in all {
        assert!(!alive(pid), "engine process {pid} outlived quadcog");
    }
}

/// The example engine, counted: each run it is made for leaves a file
/// `PID-N` in `$COUNTED_RUNS`; with `COUNTED_ONCE` set, a process asked
/// for a second run exits instead (an engine whose state outlives a run).
fn counted_engine(dir: &Path) -> PathBuf {
    let engines = dir.join("engines");
    let counted = engines.join("counted");
    std::fs::create_dir_all(&counted).unwrap();
    let example = root().join("engines/example");
    let toml = std::fs::read_to_string(example.join("engine.toml")).unwrap();
    std::fs::write(counted.join("engine.toml"), toml).unwrap();
    std::fs::write(
        counted.join("engine.py"),
        format!(
            "import os, sys, uuid\nsys.path.insert(0, {:?})\nimport quadcog_engine as qe\n\
             made, runs = qe.Engine.__init__, []\n\
             def counted(self, hello):\n\
             \x20   if runs and os.environ.get('COUNTED_ONCE'):\n\
             \x20       sys.exit('counted: one run a process')\n\
             \x20   runs.append(1)\n\
             \x20   open(os.path.join(os.environ['COUNTED_RUNS'], f'{{os.getpid()}}-{{uuid.uuid4().hex}}'), 'w').close()\n\
             \x20   made(self, hello)\n\
             qe.Engine.__init__ = counted\nimport engine\n",
            example.display().to_string()
        ),
    )
    .unwrap();
    engines
}

/// An engine of protocol 2 (the shipped Python helper) flies run after run
/// in one process: a campaign case's runs in fewer processes than runs,
/// with the very rows one process per run writes (the helper speaking
/// protocol 1); a kept process that fails its next run is replaced, the
/// rows the same, with one warning; no process outlives quadcog.
#[test]
fn one_engine_process_serves_many_runs() {
    let dir = temp_dir("many");
    let engines = counted_engine(&dir);
    let fly = |name: &str, env: &[(&str, &str)]| {
        let runs = dir.join(format!("runs-{name}"));
        std::fs::create_dir_all(&runs).unwrap();
        let mut c = quadcog();
        c.arg("--engines").arg(&engines);
        c.args(["campaign", "--seed", "2", "--case", "1", "--models", "equations,counted", "--out"]);
        c.arg(dir.join(name)).env("COUNTED_RUNS", &runs);
        for (k, v) in env {
            c.env(k, v);
        }
        let o = c.output().expect("runs");
        assert!(o.status.success(), "{}", text(&o));
        let made: Vec<u32> = std::fs::read_dir(&runs)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().split('-').next().unwrap().parse().unwrap())
            .collect();
        let mut processes = made.clone();
        processes.sort_unstable();
        processes.dedup();
        for pid in &processes {
            assert!(!alive(*pid), "engine process {pid} outlived quadcog");
        }
        let csv = std::fs::read_to_string(dir.join(name).join("campaign.csv")).unwrap();
        (csv, made.len(), processes.len(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (one_csv, one_runs, one_processes, _) = fly("one", &[("QUADCOG_ENGINE_PROTOCOL", "1")]);
    assert_eq!(one_processes, one_runs, "protocol 1: a process per run");
    let (many_csv, many_runs, many_processes, err) = fly("many", &[]);
    assert_eq!(many_csv, one_csv, "the same rows");
    assert_eq!(many_runs, one_runs, "the same runs");
    assert!(many_processes < many_runs, "{many_runs} runs in {many_processes} processes");
    assert!(!err.contains("warning"), "{err}");
    let (once_csv, _, _, err) = fly("once", &[("COUNTED_ONCE", "1")]);
    assert_eq!(once_csv, one_csv, "a kept process that fails its next run changes no row");
    assert_eq!(
        err.matches("warning: the engine counted did not take a next run in its process").count(),
        1,
        "{err}"
    );
    assert!(err.contains("counted: one run a process"), "the engine's last word: {err}");
}

/// An engine's children: one forked in its process group ends with it
/// after a good run; one that left the group (`setsid`) and holds the
/// engine's output open does not hold the read past the engine's timeout
/// (before, the read waited for it: 40 s for a 2 s timeout). Each is one
/// line, and nothing is written.
#[test]
fn an_engine_child_ends_with_its_group_and_holds_no_read() {
    let dir = temp_dir("children");
    let pids = dir.join("pids");
    let fly = |fault: &str, out: &str| {
        std::fs::create_dir_all(&pids).unwrap();
        let start = Instant::now();
        let o = quadcog()
            .arg("--engines")
            .arg(test_engines())
            .args(["compare", "hover-no-payload", "--quick", "--models", "rogue", "--out"])
            .arg(dir.join(out))
            .env("QUADCOG_ENGINE_FAULT", fault)
            .env("ROGUE_PIDS", &pids)
            .output()
            .expect("runs");
        let seen: Vec<u32> = std::fs::read_dir(&pids)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().parse().unwrap())
            .collect();
        std::fs::remove_dir_all(&pids).unwrap();
        (o, start.elapsed(), seen)
    };
    let (o, _, seen) = fly("fork", "fork");
    assert!(dir.join("fork/report.md").is_file(), "{}", text(&o));
    assert!(seen.len() >= 2, "an engine and its child at least: {seen:?}");
    for pid in &seen {
        assert!(!alive(*pid), "process {pid} of the engine's group outlived quadcog");
    }
    let (o, took, seen) = fly("setsid-hang", "setsid");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("did not answer within 2 s"), "{err}");
    assert!(!dir.join("setsid").exists());
    // The engine's 2 s, its exit's grace and the study's other runs: far
    // under the child's 1000 s sleep, which held the read before.
    assert!(took < Duration::from_secs(HELD_READ_BOUND), "{took:?}: {err}");
    // The child left the group: it is the engine's to end (here, the test's).
    for pid in seen.iter().filter(|p| alive(**p)) {
        let _ = Command::new("kill").args(["-KILL", &pid.to_string()]).status();
    }
}

/// Seconds a command may take when an engine hangs with a 2 s timeout and
/// a child holds its output: its timeout, two seconds' grace at its end,
/// and the quick study's other runs; the child sleeps 1000 s.
const HELD_READ_BOUND: u64 = 60;

/// An engine's folder is resolved once: a relative `--engines DIR` whose
/// engine's command is `./run.sh` starts `DIR/NAME/run.sh` (before, the
/// folder was joined twice: `cannot start eng/mine/./run.sh`). And the
/// runs' files go under an existing `TMPDIR` only: a missing one is one
/// line naming it, and quadcog makes no folder there.
#[test]
fn engine_paths_are_resolved_once_and_tmpdir_must_exist() {
    let dir = temp_dir("paths");
    let mine = dir.join("eng/mine");
    std::fs::create_dir_all(&mine).unwrap();
    let example = root().join("engines/example");
    let toml = std::fs::read_to_string(example.join("engine.toml"))
        .unwrap()
        .replace("command = [\"python3\", \"engine.py\"]", "command = [\"./run.sh\"]");
    std::fs::write(mine.join("engine.toml"), toml).unwrap();
    let script = mine.join("run.sh");
    std::fs::write(&script, format!("#!/bin/sh\nexec python3 {:?}\n", example.join("engine.py"))).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let compare = |tmp: Option<&Path>, out: &str| {
        let mut c = quadcog();
        c.current_dir(&dir).args([
            "--engines",
            "eng",
            "compare",
            "hover-no-payload",
            "--quick",
            "--models",
            "mine",
        ]);
        c.args(["--duration", "1", "--out", out]);
        if let Some(t) = tmp {
            c.env("TMPDIR", t);
        }
        c.output().expect("runs")
    };
    let o = compare(None, "relative");
    assert!(o.status.success(), "{}", text(&o));
    let missing = dir.join("no-such-tmp");
    let o = compare(Some(&missing), "never");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("(TMPDIR, which must exist)") && err.contains("no-such-tmp"), "{err}");
    assert!(!missing.exists(), "quadcog made {}", missing.display());
    assert!(!dir.join("never").exists());
}

/// docs/engines.md's table of what each shipped engine flies is what the
/// engines' files say: each engine's row lists its `engine.toml`'s
/// features (the welcome must confirm them), in the files' order.
#[test]
fn the_page_lists_what_each_shipped_engine_flies() {
    let page = std::fs::read_to_string(root().join("docs/engines.md")).unwrap();
    let specs = quadcog_engines::discover(&[root().join("engines")]).expect("the shipped engines");
    assert!(specs.len() >= 3, "example, mujoco, drake: {specs:?}");
    for spec in specs {
        let features: Vec<String> = spec
            .features
            .iter()
            .map(|f| format!("`{}`", serde_json::to_value(f).unwrap().as_str().unwrap()))
            .collect();
        let row = format!("| {} | {} |", spec.name, features.join(", "));
        assert!(page.contains(&row), "docs/engines.md has no row {row:?}");
    }
}
