//! The `quadcog` binary end to end: outputs, exit codes, one-line errors,
//! and no output file after a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn quadcog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadcog")).args(args).output().expect("runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

/// A copy of a shipped scenario with `edit` applied, pointing at the shipped
/// vehicle.
fn scenario_file(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(fixtures().join("scenarios/paper-payload-0.2kg.toml")).unwrap();
    let vehicle = fixtures().join("vehicles/paper.toml");
    let text =
        edit(text.replace("\"../vehicles/paper.toml\"", &format!("{:?}", vehicle.display().to_string())));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn scenarios_lists_the_shipped_ones() {
    let o = quadcog(&["scenarios"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for name in ["hover-no-payload", "paper-payload-0.1kg", "paper-payload-0.2kg", "lateral-payload-0.2kg"] {
        assert!(text.contains(name), "{text}");
    }
}

#[test]
fn run_writes_the_reference_csv() {
    let dir = temp_dir("run");
    let o = quadcog(&["run", "paper-payload-0.1kg", "--model", "equations", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("equations-paper-payload-0.1kg.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,F1,F2,F3,F4");
    assert_eq!(lines.len(), 20_002);
    // Only the CSV: no temporary file left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_scenario_gets_one_line_naming_file_and_field() {
    let dir = temp_dir("bad");
    let file = scenario_file(&dir, "bad", |t| t.replace("start = 7.0", "start = 7.00025"));
    let out = dir.join("out");
    let o = quadcog(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("bad.toml") && err.contains("reference.theta[0].start"), "{err}");
    assert!(!out.exists(), "no output after a failure");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Each cause is said once, and a missing vehicle file is named where it
/// was looked for (relative to the scenario file), not as written.
#[test]
fn an_error_says_each_cause_once_and_where_a_file_was_looked_for() {
    let dir = temp_dir("once");
    let missing = scenario_file(&dir, "missing", |t| {
        let vehicle = fixtures().join("vehicles/paper.toml");
        t.replace(&format!("{:?}", vehicle.display().to_string()), "\"sub/../nothere.toml\"")
    });
    let negative = scenario_file(&dir, "negative", |t| t.replace("mass = 0.2", "mass = -0.1"));
    for (file, cause) in [(&missing, "No such file or directory"), (&negative, "must be positive")] {
        let o = quadcog(&["run", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert_eq!(err.matches(cause).count(), 1, "{err}");
    }
    let err = stderr(&quadcog(&["run", missing.to_str().unwrap()]));
    let looked_for = dir.canonicalize().unwrap().join("nothere.toml");
    assert!(err.contains(&format!("{}: cannot read", looked_for.display())), "{err}");
    assert_eq!(err.matches("nothere.toml").count(), 1, "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_diverging_run_names_the_time_and_writes_nothing() {
    let dir = temp_dir("diverge");
    let file = scenario_file(&dir, "wild", |t| {
        t.replace(
            "[payload]",
            "[gains]\naltitude = { kp = 3, ki = 0.45, kd = 0.6 }\nroll = { kp = 0.5, ki = 0.075, kd = -0.5 }\n\
             pitch = { kp = 0.5, ki = 0.075, kd = -0.5 }\nyaw = { kp = 5, ki = 0.75, kd = 1 }\n\n\
             [implausible]\n\"gains.roll.kd\" = \"unstable on purpose\"\n\
             \"gains.pitch.kd\" = \"unstable on purpose\"\n\n[payload]",
        )
    });
    let out = dir.join("out");
    let o = quadcog(&["run", file.to_str().unwrap(), "--model", "compound", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("compound diverged") && err.contains("at t = ") && err.contains("limits."), "{err}");
    assert!(!out.exists(), "no CSV of a diverged run");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compare_writes_csvs_plots_and_report() {
    let dir = temp_dir("compare");
    // Two seconds keep the test short; the full comparison runs in the
    // harness tests.
    let file = scenario_file(&dir, "short", |t| t.replace("duration = 20.0", "duration = 2.0"));
    let out = dir.join("out");
    let o = quadcog(&["compare", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}\n{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("PASS compound vs equations over dt/1..dt/4"), "{stdout}");
    assert!(stdout.contains("PASS welded vs equations over dt/1..dt/4"), "{stdout}");
    for f in [
        "equations-paper-payload-0.2kg.csv",
        "compound-paper-payload-0.2kg.csv",
        "welded-paper-payload-0.2kg.csv",
        "euler.png",
        "euler.svg",
        "altitude.png",
        "altitude.svg",
        "differences.png",
        "differences.svg",
        "verdict.png",
        "verdict.svg",
        "verdict.json",
        "report.md",
    ] {
        let meta = std::fs::metadata(out.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(meta.len() > 100, "{f} is empty");
    }
    let png = std::fs::read(out.join("euler.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Verdict") && report.contains("| theta | rad |") && report.contains("Richardson")
    );
    assert!(!report.contains("FAIL"), "{report}");
    let json = std::fs::read_to_string(out.join("verdict.json")).unwrap();
    assert!(json.contains("\"verdict\": \"pass\"") && json.contains("\"horizon_s\": null"), "{json}");
    for field in ["\"raw\"", "\"discretisation\"", "\"extrapolated\"", "\"band\"", "\"order\""] {
        assert!(json.contains(field), "verdict.json has no {field}");
    }
    // The quick screen says it is one.
    let quick = quadcog(&[
        "compare",
        file.to_str().unwrap(),
        "--quick",
        "--out",
        dir.join("quick").to_str().unwrap(),
    ]);
    assert!(quick.status.success(), "{}", stderr(&quick));
    assert!(
        String::from_utf8_lossy(&quick.stdout).contains("quick screen"),
        "{}",
        String::from_utf8_lossy(&quick.stdout)
    );
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_takes_negative_ranges_and_writes_csv_and_heat_maps() {
    let dir = temp_dir("sweep");
    let out = dir.join("out");
    let o = quadcog(&[
        "sweep",
        "--mass",
        "0:0.4:3",
        "--x",
        "-0.1:0.1:3",
        "--z",
        "-0.15",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9, "{csv}");
    assert!(csv.starts_with("mass,x,y,z,class,"), "{csv}");
    assert!(out.join("sweep-mass-x.png").is_file() && out.join("sweep-mass-x.svg").is_file());
    // Only x varies: no z heat map.
    assert!(!out.join("sweep-mass-z.png").exists());
    let bad = quadcog(&["sweep", "--mass", "0:0.4", "--out", out.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("START:END:COUNT"), "{}", stderr(&bad));
    // A negative mass is not "no payload": it is refused.
    let negative = quadcog(&["sweep", "--mass", "-0.2:0.2:3", "--out", out.to_str().unwrap()]);
    assert_eq!(negative.status.code(), Some(2));
    assert!(
        stderr(&negative).contains("--mass") && stderr(&negative).contains("negative"),
        "{}",
        stderr(&negative)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_slip_in_one_model_fails_the_verdict_and_a_bad_slip_is_a_one_line_error() {
    let dir = temp_dir("slip");
    let file = scenario_file(&dir, "short", |t| t.replace("duration = 20.0", "duration = 2.0"));
    let out = dir.join("out");
    // 0.1 % on the centre's mass, in the compound assembly only (the first
    // 2 s hold the altitude step, where the mass acts; a roll moment would
    // not show before the roll doublet at 3 s).
    let o = quadcog(&[
        "compare",
        file.to_str().unwrap(),
        "--slip",
        "compound:part.centre.mass=1.001",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(1), "{stdout}\n{}", stderr(&o));
    assert!(stdout.contains("FAIL compound vs equations") && stdout.contains("exceeds its band"), "{stdout}");
    assert!(stdout.contains("PASS welded vs equations"), "{stdout}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("compound:part.centre.mass=1.001"), "the report names the slip");
    let bad = quadcog(&[
        "compare",
        file.to_str().unwrap(),
        "--slip",
        "compound:part.nothere.mass=2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let err = stderr(&bad);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("part.nothere.mass") && err.contains("no part named"), "{err}");
}

/// Ctrl-C in the middle of a run that is streaming its CSV: the run stops,
/// says so, and leaves neither the CSV nor its temporary file.
#[test]
fn an_interrupted_run_leaves_no_partial_file() {
    let dir = temp_dir("sigint");
    let child = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(["run", "paper-payload-0.2kg", "--model", "welded", "--out", dir.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the temporary file is being written.
    let start = std::time::Instant::now();
    let temp = loop {
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        if let Some(name) = names.into_iter().find(|n| n.contains(".tmp-")) {
            break dir.join(name);
        }
        assert!(start.elapsed().as_secs() < 30, "no temporary file appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    // Let some rows reach it, then interrupt.
    while std::fs::metadata(&temp).map_or(0, |m| m.len()) < 100_000 {
        assert!(start.elapsed().as_secs() < 60, "the run wrote nothing");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("interrupted at t = "), "{}", stderr(&out));
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// How long a signalled quadcog may take to exit: the handler's grace for
/// `run` to stop by itself (0.9 s) and the exit, with room for a busy
/// machine (the issue asks for a second; the check is that it does not
/// wait for the tick, which would take minutes).
const SIGNAL_EXIT_SECONDS: f64 = 5.0;

/// Before, a tick that never ends (an acknowledged `rk4_steps` of
/// hundreds of millions) held `run` past SIGTERM: it stopped only at its
/// next tick. Now the signal ends it within the grace, exit 130, nothing
/// left behind.
#[test]
fn a_signal_ends_a_run_inside_a_tick() {
    let dir = temp_dir("longtick");
    let file = scenario_file(&dir, "longtick", |t| {
        t.replace("duration = 20.0", "duration = 0.01")
            + "\n[integration.equations]\nrk4_steps = 400000000\n\n[implausible]\n\
               \"integration.equations.rk4_steps\" = \"a tick of minutes on purpose\"\n"
    });
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(["run", file.to_str().unwrap(), "--model", "equations", "--out", out.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // The run has begun once its folder and temporary file exist.
    let start = std::time::Instant::now();
    while !std::fs::read_dir(&out).is_ok_and(|mut d| d.next().is_some()) {
        assert!(start.elapsed().as_secs() < 30, "the run did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let signalled = std::time::Instant::now();
    let status = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    // Waited for no longer than the tick would take (it would hang).
    while child.try_wait().unwrap().is_none() && signalled.elapsed().as_secs_f64() < 6.0 * SIGNAL_EXIT_SECONDS
    {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let took = signalled.elapsed().as_secs_f64();
    let _ = child.kill();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(took < SIGNAL_EXIT_SECONDS, "exited {took} s after the signal");
    assert!(stderr(&o).contains("interrupted: nothing written"), "{}", stderr(&o));
    assert!(!out.exists(), "the folder the run made goes again");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A duration beyond --max-duration is refused before anything runs, and
/// the flag raises the limit.
#[test]
fn a_run_longer_than_the_limit_is_refused_before_it_starts() {
    let dir = temp_dir("long");
    let file = scenario_file(&dir, "long", |t| t.replace("duration = 20.0", "duration = 1e12"));
    let out = dir.join("out");
    let o = quadcog(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("long.toml") && err.contains("duration") && err.contains("--max-duration"), "{err}");
    assert!(!out.exists());
    let o = quadcog(&["run", "paper-payload-0.2kg", "--max-duration", "10", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "20 s is over a 10 s limit");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The CSV reads back bit for bit, and `--every` keeps every Nth row and
/// the last.
#[test]
fn the_csv_is_exact_and_can_be_thinned() {
    let dir = temp_dir("thin");
    let o = quadcog(&["run", "paper-payload-0.2kg", "--every", "7", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("equations-paper-payload-0.2kg.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 20_000 / 7 + 1 + 1, "header, every 7th tick from 0, and the last");
    assert!(lines[2].starts_with("0.007,"), "{}", lines[2]);
    assert!(lines.last().unwrap().starts_with("20,"), "{}", lines.last().unwrap());
    // Every field is the shortest round-trip form of its value.
    for field in lines[1..].iter().flat_map(|l| l.split(',')) {
        let x: f64 = field.parse().unwrap();
        let mut buffer = ryu::Buffer::new();
        let shortest = buffer.format(x);
        assert_eq!(field, shortest.strip_suffix(".0").unwrap_or(shortest));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `events` measures each payload change of a scenario, both controller
/// settings, and writes the table and the figure; a scenario without
/// events is a one-line error.
#[test]
fn events_measures_each_payload_change() {
    let dir = temp_dir("events");
    let o = quadcog(&["events", "grasp-climb-release", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = std::fs::read_to_string(dir.join("events-grasp-climb-release.md")).unwrap();
    assert_eq!(table.lines().filter(|l| l.contains("| grasp |")).count(), 2, "{table}");
    assert_eq!(table.lines().filter(|l| l.contains("| release |")).count(), 2, "{table}");
    assert!(dir.join("events-grasp-climb-release.png").is_file());
    // The comparison's report says what changes and when.
    let compared = dir.join("compare");
    let o = quadcog(&["compare", "grasp-climb-release", "--quick", "--out", compared.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = std::fs::read_to_string(compared.join("report.md")).unwrap();
    assert!(
        report.contains("grasp of 0.15 kg at (0.02, -0.01, -0.12) m at t = 1.500 s, release at t = 9.000 s"),
        "{report}"
    );
    let none = quadcog(&["events", "paper-payload-0.2kg", "--out", dir.to_str().unwrap()]);
    assert_eq!(none.status.code(), Some(2));
    assert!(stderr(&none).contains("no [[event]]"), "{}", stderr(&none));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every command line of the README and the docs (the usage block, and each `cargo run
/// ... -p quadcog -- ...` and `quadcog ...` line elsewhere) names a
/// subcommand that exists, with flags it accepts: `quadcog SUB --help`
/// succeeds and lists every `--flag` the line uses, and every model name the
/// line offers is one `--model` accepts.
#[test]
fn every_command_in_the_readme_and_the_docs_is_one_the_binary_accepts() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut texts = vec![std::fs::read_to_string(root.join("README.md")).unwrap()];
    for entry in std::fs::read_dir(root.join("docs")).unwrap().flatten() {
        if entry.path().extension().is_some_and(|e| e == "md") {
            texts.push(std::fs::read_to_string(entry.path()).unwrap());
        }
    }
    let readme = texts.join("\n");
    let mut checked = 0;
    for line in readme.lines() {
        let line = line.trim();
        let Some(args) =
            line.strip_prefix("quadcog ").or_else(|| line.split_once("-p quadcog -- ").map(|(_, rest)| rest))
        else {
            continue;
        };
        // The usage block's description column starts after two spaces; a
        // command quoted in prose ends at its backtick.
        let command = args.split("  ").next().unwrap_or(args).split('`').next().unwrap_or(args);
        let words: Vec<&str> = command.split_whitespace().collect();
        let sub = words[0];
        if sub.starts_with("...") {
            continue; // prose: "run any of them with `cargo run ... -- ...`"
        }
        let help = quadcog(&[sub, "--help"]);
        assert!(help.status.success(), "README: `quadcog {sub}` is no subcommand: {}", stderr(&help));
        let text = String::from_utf8_lossy(&help.stdout).into_owned();
        for flag in
            words.iter().map(|w| w.trim_matches(|c| c == '[' || c == ']')).filter(|w| w.starts_with("--"))
        {
            let flag = flag.split('=').next().unwrap();
            assert!(text.contains(flag), "README: `quadcog {sub}` has no {flag}:\n{text}");
        }
        if let Some(models) = words.iter().position(|w| *w == "--model").map(|i| words[i + 1]) {
            for model in models.split('|') {
                assert!(text.contains(model), "README: --model {model} is not offered:\n{text}");
            }
        }
        checked += 1;
    }
    // The usage block's ten commands, the main job's line and the docs'.
    assert!(checked >= 20, "only {checked} command lines found in the README and the docs");
}

/// `linearise` is about hover in still air without motor states: a lagged
/// vehicle and a windy scenario are each refused with one line naming the
/// field, and exit 2.
#[test]
fn linearise_refuses_what_it_cannot_linearise() {
    for (scenario, field) in
        [("motor-lag-doublets", "motor.time_constant"), ("wind-gust-payload-0.2kg", "wind")]
    {
        let out = quadcog(&["linearise", "--scenario", scenario, "--mass", "0.1:0.1:1"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{scenario}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{scenario}: {err}");
        assert!(err.contains(&format!(": {field}:")), "{scenario}: {err}");
    }
}

/// `inspect --json` prints one object with the keys docs/interop.md lists;
/// `export` writes both formats atomically; `import` reads a URDF back
/// (with `--like` the very file it writes) and refuses what it cannot
/// represent with one line, exit 2, and no file.
#[test]
fn inspect_export_and_import_end_to_end() {
    let dir = temp_dir("interop");
    let o = quadcog(&["inspect", "paper-payload-0.2kg", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = String::from_utf8_lossy(&o.stdout);
    for key in [
        "\"mass\"",
        "\"p_OG_B\"",
        "\"I_O_B\"",
        "\"I_G_B\"",
        "\"physical\": false",
        "\"rotors\"",
        "\"p_OJ_B\"",
    ] {
        assert!(json.contains(key), "no {key} in {json}");
    }
    let o = quadcog(&["inspect", fixtures().join("vehicles/crazyflie2-plus.toml").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("every part is a physical rigid body"));
    let (mjcf, urdf) = (dir.join("v.xml"), dir.join("v.urdf"));
    for (format, path) in [("mjcf", &mjcf), ("urdf", &urdf)] {
        let o =
            quadcog(&["export", "paper-payload-0.2kg", "--format", format, "--out", path.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("flagged in the file: centre"));
    }
    // Import the export, with the paper vehicle's actuator: the payload
    // comes back as a part of the vehicle.
    let like = dir.join("like.toml");
    std::fs::copy(fixtures().join("vehicles/paper.toml"), &like).unwrap();
    let rotors = "rotor_1,rotor_2,rotor_3,rotor_4";
    let args =
        ["import", urdf.to_str().unwrap(), "--like", like.to_str().unwrap(), "--rotors", rotors, "--out"];
    let o = quadcog(&[&args[..], &[like.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("12 parts, 1.810000 kg"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // Refusals: three rotor links, a tilted rotor; nothing written.
    let out = dir.join("never.toml");
    let import = |file: &Path, rotors: &str| {
        let (file, like, out) = (file.to_str().unwrap(), like.to_str().unwrap(), out.to_str().unwrap());
        quadcog(&["import", file, "--like", like, "--rotors", rotors, "--out", out])
    };
    let o = import(&urdf, "rotor_1,rotor_2,rotor_3");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--rotors: expected 4 link names"), "{}", stderr(&o));
    let tilted = dir.join("tilted.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(
        &tilted,
        text.replace(
            "<origin xyz=\"0.285 0 0.02\" rpy=\"0 0 0\"/>",
            "<origin xyz=\"0.285 0 0.02\" rpy=\"0 0.3 0\"/>",
        ),
    )
    .unwrap();
    let o = import(&tilted, rotors);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("rotor link 'rotor_1': its z axis is"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `quadcog ARGS --out OUT [--shard SHARD]` with neither task index
/// variable set but `env`.
fn sharded(args: &[&str], out: &Path, shard: Option<&str>, env: Option<(&str, &str)>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_quadcog"));
    c.args(args).args(["--out", out.to_str().unwrap()]);
    c.env_remove("SLURM_ARRAY_TASK_ID").env_remove("JOB_COMPLETION_INDEX");
    if let Some(s) = shard {
        c.args(["--shard", s]);
    }
    if let Some((k, v)) = env {
        c.env(k, v);
    }
    c.output().expect("runs")
}

/// Runs `args` unsharded into `DIR/whole` and in 3 shards (`0/3`, and
/// `auto/3` with `variable` = 1, and `2/3`), merges them into
/// `DIR/merged`, and asserts that every file of the unsharded run is the
/// same bytes in the merge. Returns the shards' directories.
fn merges_into_the_unsharded_run(dir: &Path, args: &[&str], variable: &str) -> Vec<PathBuf> {
    let whole = dir.join("whole");
    let o = sharded(args, &whole, None, None);
    assert!(o.status.success(), "{}", stderr(&o));
    let parts = vec![dir.join("s0"), dir.join("s1"), dir.join("s2")];
    for (k, (shard, env)) in
        [("0/3", None), ("auto/3", Some((variable, "1"))), ("2/3", None)].into_iter().enumerate()
    {
        let o = sharded(args, &parts[k], Some(shard), env);
        assert!(o.status.success(), "shard {k}: {}", stderr(&o));
    }
    let merged = dir.join("merged");
    let paths: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    let o = quadcog(&[&["merge"], &paths[..], &["--out", merged.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<_> = std::fs::read_dir(&whole).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    for name in &names {
        let (a, b) = (std::fs::read(whole.join(name)).unwrap(), std::fs::read(merged.join(name)).unwrap());
        assert!(a == b, "{name:?} differs between the sharded and the unsharded run of {args:?}");
    }
    parts
}

/// A power table sharded 3 ways (by `--shard` and `JOB_COMPLETION_INDEX`)
/// merges into the unsharded table's bytes; `--doc` with `--shard` is
/// refused (the document belongs to the whole table).
#[test]
fn a_sharded_power_table_merges_into_the_unsharded_one() {
    let dir = temp_dir("power-shards");
    // The payload's x and z (its y is 0: no slip of it acts), 1.5 s, the
    // equation model and the compound assembly: two rows in three shards
    // (one empty), the test being about the files. With every model, the
    // payload's mass as well and 2 s, this test was the suite's longest
    // (140 s of `.ci/run`'s 850 s test phase; the welded assembly's runs
    // were 85 % of it).
    let mut args = vec!["power", "paper-payload-0.2kg", "--only", "payload.position", "--duration", "1.5"];
    args.extend(["--models", "equations,compound"]);
    let parts = merges_into_the_unsharded_run(&dir, &args, "JOB_COMPLETION_INDEX");
    let names: Vec<_> =
        std::fs::read_dir(dir.join("whole")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "the table as markdown and CSV: {names:?}");
    // A shard that flew other models is of another run.
    let other = dir.join("other");
    let o = sharded(&args[..args.len() - 2], &other, Some("2/3"), None);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = quadcog(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        other.to_str().unwrap(),
        "--out",
        dir.join("mixed").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is of another run") && stderr(&o).contains("welded"), "{}", stderr(&o));
    let o = quadcog(&[&args[..], &["--shard", "0/3", "--doc", "README.md"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A campaign sharded 3 ways (by `--shard` and `SLURM_ARRAY_TASK_ID`; one
/// shard empty) merges into the unsharded campaign's bytes; each shard's folder holds
/// its own cases; any case emitted as a scenario reproduces its verdict
/// with the slip the command prints; a bad slip size is one line.
#[test]
fn a_sharded_campaign_merges_into_the_unsharded_one_and_a_case_reproduces() {
    let dir = temp_dir("campaign-shards");
    // Two cases in three shards: shard 2 holds none, and merges all the
    // same. Seed 7's two cases are short flights (3.1 and 2.6 s), flown by
    // the equation model and the compound assembly: the test is about the
    // files, not the verdict (the welded assembly cost 90 % of its time).
    let models = ["--models", "equations,compound"];
    let args = [&["campaign", "--cases", "2", "--seed", "7"][..], &models].concat();
    let parts = merges_into_the_unsharded_run(&dir, &args, "SLURM_ARRAY_TASK_ID");
    let csv = std::fs::read_to_string(dir.join("whole/campaign.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(csv.lines().count(), 3, "a header and two cases:\n{csv}");
    let own = std::fs::read_to_string(parts[1].join("campaign.csv")).unwrap();
    assert_eq!(own.lines().nth(1), csv.lines().nth(2), "shard 1 of 3 holds case 1");
    assert!(parts[1].join("campaign-shard-1-of-3.json").exists());
    // Case 1 alone: emitted, flown with its slip, the verdict the campaign found.
    let row: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    let column = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    let file = dir.join("case1.toml");
    let o = quadcog(
        &[&["campaign", "--seed", "7", "--case", "1", "--emit", file.to_str().unwrap()][..], &models]
            .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let printed = String::from_utf8_lossy(&o.stdout).into_owned();
    let slip = printed.split("--slip ").nth(1).unwrap().trim().to_owned();
    assert_eq!(slip, format!("{}:{}={}", column("slip_model"), column("slip_path"), column("slip_factor")));
    let o = quadcog(&[
        "compare",
        file.to_str().unwrap(),
        "--slip",
        &slip,
        "--models",
        "equations,compound",
        "--out",
        dir.join("c").to_str().unwrap(),
    ]);
    let expected = match column("slipped_verdict") {
        "PASS" => 0,
        "FAIL" => 1,
        _ => 3,
    };
    assert_eq!(o.status.code(), Some(expected), "{printed}{}", stderr(&o));
    // Case 1 alone flown again (`--case`, no `--emit`): the campaign's row.
    let alone = dir.join("alone");
    let o = quadcog(
        &[&["campaign", "--seed", "7", "--case", "1", "--out", alone.to_str().unwrap()][..], &models]
            .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let again = std::fs::read_to_string(alone.join("campaign.csv")).unwrap();
    assert_eq!(again.lines().collect::<Vec<_>>(), [csv.lines().next().unwrap(), csv.lines().nth(2).unwrap()]);
    let md = std::fs::read_to_string(alone.join("campaign.md")).unwrap();
    assert!(
        md.starts_with("# Verdict campaign: seed 7, 1 cases, slip 1e-4 (case 1 alone: its 1 cases)"),
        "{md}"
    );
    // Two cases cannot be one file.
    let o = quadcog(&["campaign", "--seed", "7", "--case", "0,1", "--emit", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--emit") && stderr(&o).contains("writes one case"), "{}", stderr(&o));
    let o = quadcog(&[
        "campaign",
        "--cases",
        "2",
        "--seed",
        "1",
        "--slip",
        "2",
        "--out",
        dir.join("never").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).lines().count() == 1 && stderr(&o).contains("--slip"), "{}", stderr(&o));
    assert!(!dir.join("never").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A campaign of the Crazyflie's envelope flies the Crazyflie (its one
/// part slipped, its vehicle file emitted), says its envelope in its title,
/// merges from its shards into the unsharded bytes, and a shard of the
/// paper's envelope is of another run; an unknown envelope is one line
/// naming the envelopes.
#[test]
fn a_campaign_of_the_crazyflie_envelope_flies_the_crazyflie() {
    let dir = temp_dir("campaign-crazyflie");
    let models = ["--models", "equations,compound"];
    let args =
        [&["campaign", "--envelope", "crazyflie", "--cases", "2", "--seed", "7"][..], &models].concat();
    let parts = merges_into_the_unsharded_run(&dir, &args, "SLURM_ARRAY_TASK_ID");
    let md = std::fs::read_to_string(dir.join("whole/campaign.md")).unwrap();
    assert!(md.starts_with("# Verdict campaign: seed 7, 2 cases, slip 1e-4, envelope crazyflie\n"), "{md}");
    let csv = std::fs::read_to_string(dir.join("whole/campaign.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let slip_path = header.iter().position(|h| *h == "slip_path").unwrap();
    for row in csv.lines().skip(1) {
        let path = row.split(',').nth(slip_path).unwrap();
        assert!(
            path.starts_with("part.base_link.") || path.starts_with("rotor.") || path.starts_with("payload."),
            "{row}"
        );
    }
    let file = dir.join("case0.toml");
    let o = quadcog(
        &[
            &[
                "campaign",
                "--envelope",
                "crazyflie",
                "--seed",
                "7",
                "--case",
                "0",
                "--emit",
                file.to_str().unwrap(),
            ][..],
            &models,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let vehicle = std::fs::read_to_string(dir.join("case0-vehicle.toml")).unwrap();
    assert!(
        vehicle.contains("name = \"crazyflie2-plus\"") && vehicle.contains("name = \"base_link\""),
        "{vehicle}"
    );
    // Shard 2 of the paper's envelope, same seed and models: another run.
    let paper = dir.join("paper");
    let o = sharded(
        &[&["campaign", "--cases", "2", "--seed", "7"][..], &models].concat(),
        &paper,
        Some("2/3"),
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = quadcog(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        paper.to_str().unwrap(),
        "--out",
        dir.join("mixed").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is of another run"), "{}", stderr(&o));
    let o = quadcog(&["campaign", "--envelope", "moon", "--cases", "1", "--seed", "7"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no envelope \"moon\": the envelopes are paper, crazyflie"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A sweep sharded 3 ways (two by `--shard K/3`, one by `auto/3` from
/// `SLURM_ARRAY_TASK_ID`, and the same shard again from
/// `JOB_COMPLETION_INDEX`) merges into exactly the unsharded sweep's files,
/// figures included; merge refuses a missing shard, a shard given twice and
/// parts of another run, each in one line naming the shard; `auto` without
/// a task index is one line too.
#[test]
fn a_sharded_sweep_merges_into_the_unsharded_one() {
    let dir = temp_dir("shards");
    let grid = ["--mass", "0:0.6:4", "--x", "-0.1:0.1:3", "--z", "-0.2:0:3"];
    let args = [&["sweep"], &grid[..]].concat();
    let sweep = |out: &Path, shard, env| sharded(&args, out, shard, env);
    let parts = merges_into_the_unsharded_run(&dir, &args, "SLURM_ARRAY_TASK_ID");
    let names: Vec<_> =
        std::fs::read_dir(dir.join("whole")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(names.len() >= 5, "the CSV and two heat maps as PNG and SVG: {names:?}");
    let again = dir.join("s1-k8s");
    assert!(sweep(&again, Some("auto/3"), Some(("JOB_COMPLETION_INDEX", "1"))).status.success());
    let part = |d: &Path| std::fs::read(d.join("sweep-shard-1-of-3.json")).unwrap();
    assert_eq!(part(&parts[1]), part(&again), "the same shard from either variable");
    let paths: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    let refused = |args: &[&str], needle: &str| {
        let o = quadcog(&[&["merge"], args, &["--out", dir.join("never").to_str().unwrap()]].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(err.lines().count() == 1 && err.contains(needle), "{args:?}: {err}");
    };
    refused(&paths[..2], "shard 2/3 is missing");
    refused(&[paths[0], paths[1], paths[1]], "shard 1/3 given twice");
    let other = dir.join("other");
    let mut c = Command::new(env!("CARGO_BIN_EXE_quadcog"));
    let o = c.args(["sweep", "--mass", "0:0.6:5", "--x", "-0.1:0.1:3", "--z", "-0.2:0:3", "--shard", "2/3"]);
    assert!(o.args(["--out", other.to_str().unwrap()]).output().unwrap().status.success());
    refused(&[paths[0], paths[1], other.to_str().unwrap()], "of another run");
    let o = sweep(&dir.join("never"), Some("auto/3"), None);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("never").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `quadcog --version` names the build's commit (what each shard records):
/// the checkout's, as git says it here (with `+changes` only when tracked
/// files differ from it), or `unknown` only where git cannot say (no
/// checkout, or one git refuses to read). Before, the test passed on
/// "(commit unknown)" wherever it came from (issue 44).
#[test]
fn the_version_names_the_commit() {
    let git = |args: &[&str]| {
        let o = Command::new("git").args(args).output().ok()?;
        o.status.success().then(|| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    let o = quadcog(&["--version"]);
    let text = String::from_utf8_lossy(&o.stdout);
    let text = text.trim_end();
    assert!(text.starts_with("quadcog "), "{text}");
    let Some(hash) = git(&["rev-parse", "--short=12", "HEAD"]) else {
        assert!(text.ends_with("(commit unknown)"), "{text}: git names no commit here");
        return;
    };
    assert!(hash.len() == 12 && hash.chars().all(|c| c.is_ascii_hexdigit()), "{hash}");
    // A tree edited since the build may not have rebuilt the binary (the
    // build script reruns on a commit or a staged change): then either.
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    let clean = text.ends_with(&format!("(commit {hash})"));
    let changed = text.ends_with(&format!("(commit {hash}+changes)"));
    assert!(clean || (dirty && changed), "{text}: HEAD is {hash}, dirty {dirty}");
}
