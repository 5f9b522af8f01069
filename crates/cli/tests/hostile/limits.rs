//! Closed pipes, conventions, budgets, locks and oversized documents.

use super::*;

/// A reader that closes standard output before quadcog writes (`quadcog
/// inspect ... --json | head -c 1` at its worst): before, `println!`
/// panicked on the broken pipe (exit 101 and a backtrace). Now the
/// process ends quietly with 141, as a Unix tool ended by SIGPIPE does,
/// and a command writing into `--out` leaves no lock or staged file.
#[test]
pub(crate) fn a_closed_standard_output_ends_quietly() {
    let dir = temp_dir("pipe");
    for args in [
        vec!["inspect", "paper-payload-0.2kg", "--json"],
        vec!["scenarios"],
        vec!["run", "hover-no-payload", "--model", "equations", "--out", dir.to_str().unwrap()],
    ] {
        let (reader, writer) = std::io::pipe().expect("a pipe");
        drop(reader);
        let o = Command::new(env!("CARGO_BIN_EXE_quadcog"))
            .args(&args)
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(141), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let left: Vec<PathBuf> =
        files(&dir).into_iter().filter(|p| p.extension().is_none_or(|e| e != "csv")).collect();
    assert!(left.is_empty(), "{left:?}");
}

/// `import --rotors` naming a URDF's rotor links in another order: before,
/// imported without a word (the trouble surfaced in flight). Now refused
/// by the conventions check in one line, nothing written; kept, with the
/// pre-flight's lines, when --despite-check says it is meant.
#[test]
pub(crate) fn a_permuted_rotor_order_is_refused_by_the_conventions_check() {
    let dir = temp_dir("permuted");
    let f = fixtures();
    let (urdf, like) = (f.join("urdf/crazyflie2-plus.urdf"), f.join("vehicles/crazyflie2-plus.toml"));
    let out = dir.join("v.toml");
    let import = |order: &str, extra: &[&str]| {
        let base = ["import", urdf.to_str().unwrap(), "--like", like.to_str().unwrap(), "--rotors", order];
        quadcog(&[&base[..], &["--out", out.to_str().unwrap()], extra].concat())
    };
    let permuted = "prop_right,prop_front,prop_rear,prop_left";
    refused(
        &import(permuted, &[]),
        &["fails 3 of its conventions", "the rows are dependent", "--despite-check"],
    );
    assert!(!out.exists());
    let o = import(permuted, &["--despite-check"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("pre-flight: FAIL spin: rotors 1 and 3 are neighbours"), "{said}");
    let o = import(quadcog_testkit::CRAZYFLIE_URDF_ROTORS, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("pre-flight"));
}

/// Before, one acknowledged setting asked for work without end and flew:
/// `rk4_steps = 4294967295` made a tick that never ended, `engine_dt =
/// 1e-300` a rapier step count past any clock. Now the steps a command
/// asks for are counted before anything flies and refused past
/// `--max-steps`, saying the count; the flag raises the bound.
#[test]
pub(crate) fn work_past_the_budget_is_refused_before_it_flies() {
    let dir = temp_dir("budget");
    let out = dir.join("o");
    let acknowledged = |section: &str, field: &str| {
        format!(
            "\n[integration.{section}]\n{field}\n\n[implausible]\n\"integration.{section}.{}\" = \"on purpose\"\n",
            field.split(' ').next().unwrap()
        )
    };
    let rk4 = scenario(&dir, "rk4.toml", |t| t + &acknowledged("equations", "rk4_steps = 4294967295"));
    let o = quadcog(&["run", rk4.to_str().unwrap(), "--model", "equations", "--out", out.to_str().unwrap()]);
    refused(&o, &["rk4.toml", "a run of equations", "8.58993e13 integration steps", "--max-steps 1e10"]);
    let tiny = scenario(&dir, "tiny.toml", |t| {
        t + &acknowledged("welded", "engine_dt = 1e-300\nsubsteps = 1").replace(
            "\"integration.welded.engine_dt\" = \"on purpose\"",
            "\"integration.welded.engine_dt\" = \"on purpose\"\n\"integration.welded.substeps\" = \"on purpose\"",
        )
    });
    for quick in [&["--quick"][..], &[]] {
        let o = quadcog(
            &[&["compare", tiny.to_str().unwrap()], quick, &["--out", out.to_str().unwrap()]].concat(),
        );
        refused(&o, &["tiny.toml", "integration steps, more than --max-steps"]);
    }
    // A bound below what a plain run asks is refused too, and raising it
    // lets the same run fly.
    let plain = ["run", "hover-no-payload", "--model", "equations", "--out", out.to_str().unwrap()];
    let o = quadcog(&[&plain[..], &["--max-steps", "1000"]].concat());
    refused(&o, &["a run of equations: 20000 integration steps, more than --max-steps 1000"]);
    assert!(!out.exists(), "nothing was made");
    let o = quadcog(&[&plain[..], &["--max-steps", "20000"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for bad in ["0", "nan", "inf", "-5"] {
        let o = quadcog(&[&plain[..], &[&format!("--max-steps={bad}")]].concat());
        refused(&o, &["--max-steps must be a number of steps"]);
    }
    // docs/performance.md says what the heaviest shipped study asks for:
    // the count this refusal says.
    let o = quadcog(&["compare", "paper-payload-0.2kg", "--max-steps", "1", "--out", out.to_str().unwrap()]);
    let err = refused(&o, &["the study at its worst"]);
    let count = err.split("may add): ").nth(1).and_then(|rest| rest.split(' ').next());
    let count = count.unwrap_or_else(|| panic!("no count in {err}"));
    assert!(count.parse::<f64>().is_ok_and(|c| c > 1.0), "{count}");
    let page = std::fs::read_to_string(fixtures().join("../docs/performance.md")).unwrap();
    let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        page.contains(&format!("asks for {count} integration steps")),
        "docs/performance.md does not say {count}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, a vehicle whose `v_max` was 1e308 V (a thrust past any motor,
/// infinite in f64) and a part turned by 1e300 rad flew, exit 0. Now the
/// rotors' full thrust past 100 times the weight must be acknowledged, and
/// an orientation angle is within a turn.
#[test]
pub(crate) fn a_vehicle_with_absurd_thrust_or_orientation_is_refused() {
    let dir = temp_dir("vehicle");
    let text = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let thrust = write("thrust.toml", text.replace("v_max = 11.1", "v_max = 1e308"));
    let o = quadcog(&["check", thrust.to_str().unwrap()]);
    refused(&o, &["thrust.toml", "actuator", "inf times the vehicle's weight", "[implausible] \"actuator\""]);
    // 2000 V: 405 times the weight, refused unless the file says why.
    let strong = write("strong.toml", text.replace("v_max = 11.1", "v_max = 2000"));
    refused(&quadcog(&["check", strong.to_str().unwrap()]), &["405.215 times the vehicle's weight"]);
    let meant = write(
        "meant.toml",
        text.replace("v_max = 11.1", "v_max = 2000") + "\n[implausible]\nactuator = \"a test stand\"\n",
    );
    let o = quadcog(&["check", meant.to_str().unwrap()]);
    assert_ne!(o.status.code(), Some(2), "acknowledged: {}", String::from_utf8_lossy(&o.stderr));
    let turned = write(
        "turned.toml",
        text.replacen(
            "position = [0.0, 0.0, 0.0]\n",
            "position = [0.0, 0.0, 0.0]\norientation = [1e300, 0.0, 0.0]\n",
            1,
        ),
    );
    let o = quadcog(&["check", turned.to_str().unwrap()]);
    refused(&o, &["turned.toml", "part[0].orientation[0]", "1e300 rad is more than a turn"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, an empty lock file or a folder in its place read "another
/// quadcog (process ) is writing", and a FIFO there blocked the command
/// for ever. Now each is said for what it is, at once.
#[cfg(unix)]
#[test]
pub(crate) fn a_lock_that_is_not_a_process_id_is_said_as_such() {
    let dir = temp_dir("lock");
    let out = dir.join("o");
    let lock = out.join(".quadcog-lock");
    let compare = || quadcog(&["compare", "hover-no-payload", "--quick", "--out", out.to_str().unwrap()]);
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(&lock, "").unwrap();
    refused(&compare(), &["another quadcog (it holds no process id) is writing into it", ".quadcog-lock"]);
    std::fs::remove_file(&lock).unwrap();
    std::fs::create_dir(&lock).unwrap();
    refused(&compare(), &["is not a lock quadcog wrote"]);
    std::fs::remove_dir(&lock).unwrap();
    assert!(Command::new("mkfifo").arg(&lock).status().unwrap().success());
    refused(&compare(), &["is not a lock quadcog wrote"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, an MJCF `pos` of two million numbers was echoed whole in the
/// "one line" (4 MB) after all were parsed. Now the reader stops at the
/// fourth, and the line repeats the attribute's first characters only.
#[test]
pub(crate) fn an_attribute_of_millions_of_numbers_is_refused_in_a_short_line() {
    let dir = temp_dir("attribute");
    let text = std::fs::read_to_string(fixtures().join("mjcf/turned-parts.xml")).unwrap();
    assert!(text.contains("pos=\"0 .01 -.02\""), "the fixture's pod");
    let numbers = vec!["0.1"; 2_000_000].join(" ");
    let file = dir.join("big.xml");
    std::fs::write(&file, text.replacen("pos=\"0 .01 -.02\"", &format!("pos=\"{numbers}\""), 1)).unwrap();
    let o = quadcog(&["check", file.to_str().unwrap()]);
    let err = refused(&o, &["big.xml", "geom 'pod'", "has more than 3 numbers"]);
    assert!(err.len() < 300, "{} characters", err.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `quadcog import URDF --out OUT` with the shipped Crazyflie's actuators
/// and rotor links: what a URDF edited from the shipped one needs.
pub(crate) fn import_crazyflie(urdf: &Path, out: &Path) -> Output {
    let like = fixtures().join("vehicles/crazyflie2-plus.toml");
    quadcog(&quadcog_testkit::crazyflie_import_args(
        urdf.to_str().unwrap(),
        like.to_str().unwrap(),
        out.to_str().unwrap(),
    ))
}

/// Before, a URDF whose part sat past the plausible reach was refused
/// naming the `--out` file, which did not exist. Now the file read is
/// named, and nothing is written.
#[test]
pub(crate) fn an_import_names_the_file_it_read() {
    let dir = temp_dir("urdf-named");
    let text = std::fs::read_to_string(fixtures().join("urdf/crazyflie2-plus.urdf")).unwrap();
    let far = "<inertial>\n      <origin xyz=\"0.5 0 0\" rpy=\"0 0 0\"/>";
    let urdf = dir.join("far.urdf");
    std::fs::write(&urdf, text.replacen("<inertial>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>", far, 1))
        .unwrap();
    let out = dir.join("written.toml");
    let o = import_crazyflie(&urdf, &out);
    let err = refused(&o, &["far.urdf", "more than 3 arm lengths"]);
    assert!(!err.contains("written.toml"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, a vehicle whose `joint` held 3.9 million numbers (7.8 MB)
/// took 600 MB to be refused, and a scenario of 390,000 reference steps
/// 710 MB, and flew. Now a TOML document's values are counted before it
/// is parsed (`MAX_TOML_VALUES`); peak memory of each kind's worst input
/// is measured by `cargo bench -p quadcog --bench hostile_memory`.
#[test]
pub(crate) fn a_document_of_millions_of_values_is_refused_before_it_is_parsed() {
    let dir = temp_dir("values");
    let text = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    let joint = format!("joint = [{}]", vec!["0"; 3_900_000].join(","));
    let file = dir.join("joint.toml");
    std::fs::write(&file, text.replacen("joint = [0.285, 0.0, 0.02]", &joint, 1)).unwrap();
    for command in ["check", "inspect"] {
        let o = quadcog(&[command, file.to_str().unwrap()]);
        refused(&o, &["joint.toml", "holds more than 100000 values", "by line 33"]);
    }
    let steps = vec!["{kind=\"step\",start=1,amplitude=0}"; 390_000].join(",");
    let many = scenario(&dir, "steps.toml", |t| {
        t.replacen("z = [{ kind = \"step\", start = 1.0, amplitude = 1.0 }]", &format!("z = [{steps}]"), 1)
    });
    let out = dir.join("o");
    let o = quadcog(&["run", many.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    refused(&o, &["steps.toml", "holds more than 100000 values", "by line 14"]);
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, a URDF `xyz` of 33 million numbers (63 MiB) took its parser
/// 586 MB to refuse, and the refusal quoted them. Now an attribute past
/// 4096 bytes is refused before the parse, naming it.
#[test]
pub(crate) fn a_urdf_attribute_of_millions_of_numbers_is_refused_before_the_parse() {
    let dir = temp_dir("urdf-attribute");
    let text = std::fs::read_to_string(fixtures().join("urdf/crazyflie2-plus.urdf")).unwrap();
    let xyz = vec!["0"; 1_000_000].join(" ");
    let urdf = dir.join("big.urdf");
    let origin = "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>";
    assert!(text.contains(origin));
    std::fs::write(&urdf, text.replacen(origin, &format!("<origin xyz=\"{xyz}\" rpy=\"0 0 0\"/>"), 1))
        .unwrap();
    let out = dir.join("v.toml");
    let o = import_crazyflie(&urdf, &out);
    let err = refused(&o, &["big.urdf", "<origin xyz> is 1999999 bytes, more than 4096"]);
    assert!(err.len() < 300, "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
