//! Runs, comparisons, sweeps, slips and signals end to end.

use super::*;

#[test]
pub(crate) fn scenarios_lists_the_shipped_ones() {
    let o = quadcog(&["scenarios"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for name in ["hover-no-payload", "paper-payload-0.1kg", "paper-payload-0.2kg", "lateral-payload-0.2kg"] {
        assert!(text.contains(name), "{text}");
    }
}

#[test]
pub(crate) fn run_writes_the_reference_csv() {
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
pub(crate) fn a_bad_scenario_gets_one_line_naming_file_and_field() {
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
pub(crate) fn an_error_says_each_cause_once_and_where_a_file_was_looked_for() {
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
pub(crate) fn a_diverging_run_names_the_time_and_writes_nothing() {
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
pub(crate) fn compare_writes_csvs_plots_and_report() {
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
pub(crate) fn sweep_takes_negative_ranges_and_writes_csv_and_heat_maps() {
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
pub(crate) fn a_slip_in_one_model_fails_the_verdict_and_a_bad_slip_is_a_one_line_error() {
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
pub(crate) fn an_interrupted_run_leaves_no_partial_file() {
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
pub(crate) const SIGNAL_EXIT_SECONDS: f64 = 5.0;

/// Before, a tick that never ends (an acknowledged `rk4_steps` of
/// hundreds of millions) held `run` past SIGTERM: it stopped only at its
/// next tick. Now the signal ends it within the grace, exit 130, nothing
/// left behind.
#[test]
pub(crate) fn a_signal_ends_a_run_inside_a_tick() {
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
pub(crate) fn a_run_longer_than_the_limit_is_refused_before_it_starts() {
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
pub(crate) fn the_csv_is_exact_and_can_be_thinned() {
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
pub(crate) fn events_measures_each_payload_change() {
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
