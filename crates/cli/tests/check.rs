//! `quadcog check` end to end, and its pre-flight in `compare`, `run` and
//! `import`: exit 0 on every shipped vehicle and scenario, 1 with the
//! failing line on a vehicle built to break a convention, 2 for bad
//! input; a flight of a bad vehicle says so before its verdict, in
//! report.md and in verdict.json, and still flies.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn quadcog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadcog")).args(args).output().expect("runs")
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-check-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Whether the vehicle file at `path` is a "+": every rotor joint on the x
/// or the y axis of {B} (to a micrometre: joints are written to the
/// micrometre or finer).
fn is_plus(path: &Path) -> bool {
    const ON_AXIS_M: f64 = 1e-6;
    let vehicle = quadcog_vehicle::Vehicle::load(path).expect("a shipped vehicle");
    vehicle.rotors().iter().all(|r| r.p_OJ_B.x.abs() < ON_AXIS_M || r.p_OJ_B.y.abs() < ON_AXIS_M)
}

#[test]
fn every_shipped_vehicle_and_scenario_holds_its_conventions() {
    let mut args: Vec<PathBuf> = Vec::new();
    for dir in ["vehicles", "scenarios"] {
        let mut files: Vec<PathBuf> =
            std::fs::read_dir(fixtures().join(dir)).unwrap().flatten().map(|e| e.path()).collect();
        files.sort();
        args.extend(files.into_iter().filter(|p| p.extension().is_some_and(|e| e == "toml")));
    }
    assert!(args.len() >= 15, "{args:?}");
    for arg in &args {
        let o = quadcog(&["check", s(arg)]);
        assert_eq!(o.status.code(), Some(0), "{}: {}", arg.display(), stdout(&o));
        let text = stdout(&o);
        assert!(text.contains("every convention holds") && !text.contains("FAIL"), "{text}");
        // A vehicle file is checked against the paper's "+" mixer, which
        // does not fit an "x" (a note); every scenario flies a mixer that
        // fits (the "x" its vehicle's own allocation).
        let x = arg.parent().is_some_and(|d| d.ends_with("vehicles")) && !is_plus(arg);
        let mixer = if x { "note mixer" } else { "fits mixer" };
        assert!(text.contains(mixer), "{}: {text}", arg.display());
    }
    // A scenario with payload changes is judged in each configuration.
    let o = quadcog(&["check", "grasp-climb-release"]);
    let text = stdout(&o);
    assert!(text.contains("at the start") && text.contains("after event 2"), "{text}");
    // The published-style MJCF holds its own conventions; the paper's "+"
    // mixer does not fit an X, which is a note, not a failure.
    let o = quadcog(&["check", s(&fixtures().join("mjcf/x4-published.xml"))]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    assert!(stdout(&o).contains("note mixer"), "{}", stdout(&o));
}

#[test]
fn the_x2_yaw_gear_error_fails_with_its_line() {
    let file = fixtures().join("mjcf/x4-yaw-gear-error.xml");
    let o = quadcog(&["check", s(&file)]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let text = stdout(&o);
    assert!(
        text.contains("yaw cannot be commanded without roll: rotors 2 and 3 spin the same way on the same side (left, +y); rotors 1 and 4 spin the same way on the same side (right, -y)"),
        "{text}"
    );
    let o = quadcog(&["check", s(&file), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(json["holds"], false);
    let c = &json["configurations"][0]["conventions"];
    assert_eq!(c["allocation"]["rank"], 3);
    assert_eq!(c["findings"][0]["check"], "allocation");
    assert_eq!(c["findings"][0]["holds"], false);
    // Import refuses it in one line and writes nothing; with
    // --despite-check it is written and the pre-flight says why it is bad.
    let dir = temp_dir("x2");
    let v = dir.join("x2.toml");
    let o = quadcog(&["import", s(&file), "--out", s(&v)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("fails 3 of its conventions (allocation: yaw cannot be commanded without roll")
            && err.contains("--despite-check"),
        "{err}"
    );
    assert!(!v.exists());
    let o = quadcog(&["import", s(&file), "--out", s(&v), "--despite-check"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout(&o).contains("pre-flight: FAIL allocation: yaw cannot be commanded without roll"),
        "{}",
        stdout(&o)
    );
    assert_eq!(quadcog(&["check", s(&v)]).status.code(), Some(1));
}

#[test]
fn a_turned_rotor_fails_the_check_and_is_refused_by_import() {
    let text = std::fs::read_to_string(fixtures().join("mjcf/x4-published.xml")).unwrap();
    let tilted = text.replacen(
        "<site name=\"thrust2\" pos=\"-.14 .18 .05\"/>",
        "<site name=\"thrust2\" pos=\"-.14 .18 .05\" euler=\"0 8 0\"/>",
        1,
    );
    assert_ne!(tilted, text);
    let dir = temp_dir("tilt");
    let file = dir.join("tilted.xml");
    std::fs::write(&file, tilted).unwrap();
    let o = quadcog(&["check", s(&file)]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(
        stdout(&o)
            .contains("rotor 2 (site 'thrust2')'s thrust axis is 8 degrees from rotor 1 (site 'thrust1')'s"),
        "{}",
        stdout(&o)
    );
    let o = quadcog(&["import", s(&file), "--out", s(&dir.join("v.toml"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("quadcog check` judges the file as it is"));
}

#[test]
fn bad_input_is_exit_2_in_one_line() {
    let dir = temp_dir("bad");
    let not_mjcf = dir.join("page.xml");
    std::fs::write(&not_mjcf, "<html/>").unwrap();
    let urdf = fixtures().join("urdf/crazyflie2-plus.urdf");
    for args in [
        vec!["check", "no-such-scenario"],
        vec!["check", s(&not_mjcf)],
        vec!["check", "paper-payload-0.2kg", "--rotors", "a,b,c,d"],
        vec!["check", urdf.to_str().unwrap()],
    ] {
        let o = quadcog(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

/// The paper vehicle with rotor 3's reaction sign flipped, flown 0.3 s.
fn flipped_scenario(dir: &Path) -> PathBuf {
    let paper = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    let rear = "joint = [-0.285, 0.0, 0.02]\nreaction_sign = -1.0";
    assert!(paper.contains(rear));
    std::fs::write(
        dir.join("flipped.toml"),
        paper.replace(rear, "joint = [-0.285, 0.0, 0.02]\nreaction_sign = 1.0"),
    )
    .unwrap();
    let scenario = dir.join("flipped-hover.toml");
    std::fs::write(
        &scenario,
        "name = \"flipped-hover\"\ndescription = \"rotor 3 turns the wrong way\"\nvehicle = \"flipped.toml\"\nduration = 0.3\n[reference]\n",
    )
    .unwrap();
    scenario
}

#[test]
fn a_flight_of_a_bad_vehicle_says_so_before_its_verdict_and_still_flies() {
    let dir = temp_dir("preflight");
    let scenario = flipped_scenario(&dir);
    let out = dir.join("out");
    let o = quadcog(&["compare", s(&scenario), "--out", s(&out)]);
    let text = stdout(&o);
    let first_verdict = text.find("vs equations").expect("the verdict's lines");
    let preflight = text.find("pre-flight: FAIL spin: rotors 3 and 4 are neighbours").expect(&text);
    assert!(preflight < first_verdict, "{text}");
    assert!(
        text.contains("pre-flight: note mixer: a yaw command gets 0.5 of the yaw moment it asks for"),
        "{text}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("**Pre-flight**") && report.contains("- FAIL spin: rotors 3 and 4"), "{report}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verdict.json")).unwrap()).unwrap();
    let lines = json["preflight"].as_array().expect("a list");
    assert!(lines.iter().any(|l| l.as_str().unwrap().starts_with("FAIL spin: ")), "{lines:?}");
    // `run` says it too, and flies.
    let o = quadcog(&["run", s(&scenario), "--model", "equations", "--out", s(&dir.join("run"))]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).starts_with("pre-flight: FAIL spin:"), "{}", stdout(&o));
    // A sound vehicle's verdict.json has an empty list.
    let sound = dir.join("sound");
    let hover = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("flipped.toml", s(&fixtures().join("vehicles/paper.toml")));
    std::fs::write(dir.join("sound.toml"), hover).unwrap();
    let o = quadcog(&["compare", s(&dir.join("sound.toml")), "--out", s(&sound)]);
    assert!(!stdout(&o).contains("pre-flight"), "{}", stdout(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sound.join("verdict.json")).unwrap()).unwrap();
    assert_eq!(json["preflight"], serde_json::json!([]));
}
