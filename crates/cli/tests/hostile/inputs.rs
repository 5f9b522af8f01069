//! Hostile numbers, files and arguments on the way in.

use super::*;

/// A slip that leaves no rigid body is an error naming the slip: the
/// equation model used to panic on it (exit 101).
#[test]
pub(crate) fn a_slip_to_an_absurd_number_is_an_error_not_a_panic() {
    let dir = temp_dir("slip");
    let o = quadcog(&[
        "compare",
        "paper-payload-0.2kg",
        "--quick",
        "--slip",
        "equations:payload.mass=1e300",
        "--out",
        dir.to_str().unwrap(),
    ]);
    refused(&o, &["slip: payload.mass: makes the vehicle invalid"]);
    assert!(files(&dir).is_empty());
}

/// `import --out` naming the URDF would overwrite it; a URDF whose joints
/// form a cycle used to panic ("no entry found for key").
#[test]
pub(crate) fn import_keeps_its_input_and_refuses_a_cycle() {
    let dir = temp_dir("import");
    let urdf = dir.join("v.urdf");
    let o = quadcog(&["export", "paper-payload-0.2kg", "--format", "urdf", "--out", urdf.to_str().unwrap()]);
    assert!(o.status.success());
    let text = std::fs::read_to_string(&urdf).unwrap();
    let like = fixtures().join("vehicles/paper.toml");
    let rotors = "rotor_1,rotor_2,rotor_3,rotor_4";
    let o = quadcog(&[
        "import",
        urdf.to_str().unwrap(),
        "--like",
        like.to_str().unwrap(),
        "--rotors",
        rotors,
        "--out",
        urdf.to_str().unwrap(),
    ]);
    refused(&o, &["is the file being imported"]);
    assert_eq!(std::fs::read_to_string(&urdf).unwrap(), text);
    let massless =
        r#"<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let cycle = text.replacen(
        "</robot>",
        &format!(
            r#"<link name="p">{massless}</link><link name="q">{massless}</link>
            <joint name="pq" type="fixed"><parent link="p"/><child link="q"/></joint>
            <joint name="qp" type="fixed"><parent link="q"/><child link="p"/></joint></robot>"#
        ),
        1,
    );
    let bad = dir.join("cycle.urdf");
    std::fs::write(&bad, cycle).unwrap();
    let out = dir.join("v.toml");
    let o = quadcog(&[
        "import",
        bad.to_str().unwrap(),
        "--like",
        like.to_str().unwrap(),
        "--rotors",
        rotors,
        "--out",
        out.to_str().unwrap(),
    ]);
    refused(&o, &["cycle.urdf", "link 'p'", "form a cycle"]);
    assert!(!out.exists());
}

/// An output takes the place of nothing but a regular file that is not
/// the command's input: before, the atomic rename put a file where a FIFO,
/// a link (dangling, or to `/proc/self/fd/1`) or a device was (`--out
/// /dev/null` run as root replaced the system's), and `export v.toml
/// --out v.toml` wrote MJCF over its own vehicle, each with exit 0. What
/// was there stays; a vehicle file refreshed by `import --like F --out F`
/// is still written.
#[cfg(unix)]
#[test]
pub(crate) fn an_output_replaces_only_a_regular_file_that_is_not_an_input() {
    let dir = temp_dir("replace");
    let vehicle = dir.join("v.toml");
    std::fs::copy(fixtures().join("vehicles/paper.toml"), &vehicle).unwrap();
    let text = std::fs::read_to_string(&vehicle).unwrap();
    let v = vehicle.to_str().unwrap();
    let export = |out: &Path| quadcog(&["export", v, "--format", "mjcf", "--out", out.to_str().unwrap()]);
    refused(&export(&vehicle), &["v.toml", "is an input of this command"]);
    assert_eq!(std::fs::read_to_string(&vehicle).unwrap(), text);
    let fifo = dir.join("fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    refused(&export(&fifo), &["fifo", "device, FIFO or socket"]);
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    refused(&export(Path::new("/dev/null")), &["/dev/null", "device, FIFO or socket"]);
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    for (name, target) in [("dangling", dir.join("nowhere")), ("stdout", PathBuf::from("/proc/self/fd/1"))] {
        let link = dir.join(name);
        std::os::unix::fs::symlink(&target, &link).unwrap();
        refused(&export(&link), &[name, "is a symbolic link"]);
        assert_eq!(std::fs::read_link(&link).unwrap(), target);
    }
    assert!(!dir.join("nowhere").exists());
    // The one input an output may replace: the vehicle file refreshed.
    let mjcf = dir.join("v.xml");
    assert!(export(&mjcf).status.success());
    let o = quadcog(&["import", mjcf.to_str().unwrap(), "--like", v, "--out", v]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Arguments are the operating system's bytes: one that is not UTF-8
/// made the hand-written scan for `--engines` and `--models` panic (exit
/// 101). Now a value clap reads as text is refused in one line, and a
/// folder whose name is not UTF-8 is a folder.
#[cfg(unix)]
#[test]
pub(crate) fn an_argument_that_is_not_utf8_is_refused_not_a_panic() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let bad = OsStr::from_bytes(b"\xff");
    let run =
        |args: &[&OsStr]| Command::new(env!("CARGO_BIN_EXE_quadcog")).args(args).output().expect("runs");
    for args in [
        vec![OsStr::new("scenarios"), bad],
        vec![OsStr::new("--models"), bad, OsStr::new("scenarios")],
        vec![OsStr::new("compare"), bad, OsStr::new("--quick")],
    ] {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
    let folder = temp_dir("not-utf8").join(OsStr::from_bytes(b"engines-\xff"));
    std::fs::create_dir_all(&folder).unwrap();
    let o = run(&[OsStr::new("--engines"), folder.as_os_str(), OsStr::new("scenarios")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `linearise` checks its payloads as a scenario file's: a payload of
/// 1e300 kg, or one 1e300 m from O, left no rigid body and the
/// linearisation panicked ("a validated vehicle has a positive-definite
/// mass matrix"). `sweep` checks its heaviest payload the same way.
#[test]
pub(crate) fn a_payload_from_the_command_line_is_checked_as_a_files() {
    let o = quadcog(&["linearise", "--position", "1e300", "0", "0"]);
    refused(&o, &["--mass, --position", "payload.position", "m from O is more than 3 arm lengths"]);
    let o = quadcog(&["linearise", "--mass", "0:1e300:3"]);
    refused(&o, &["--mass, --position", "payload.mass", "kg is more than the rotors can lift"]);
    let dir = temp_dir("heaviest");
    let o = sweep(&["--mass", "0:1e300:3", "--x", "0", "--z", "-0.15"], &dir.join("o"));
    refused(&o, &["--mass, --x, --y, --z", "payload.mass", "kg is more than the rotors can lift"]);
    assert!(!dir.join("o").exists());
}

/// A copy of the 0.2 kg scenario in `dir` with `edit` applied, flying the
/// shipped vehicle.
pub(crate) fn scenario(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(fixtures().join("scenarios/paper-payload-0.2kg.toml")).unwrap();
    let vehicle = format!("{:?}", fixtures().join("vehicles/paper.toml").display().to_string());
    let path = dir.join(name);
    std::fs::write(&path, edit(text.replace("\"../vehicles/paper.toml\"", &vehicle))).unwrap();
    path
}

/// Reads are bounded: a device (it used to read `/dev/zero` until memory
/// ran out), a file past its kind's limit, bytes that are not UTF-8 (now
/// with their line), each refused naming the file before it is parsed.
#[test]
pub(crate) fn reads_are_bounded_and_refuse_special_files() {
    let dir = temp_dir("reads");
    let out = dir.join("o");
    let zero =
        scenario(&dir, "zero.toml", |t| t.replacen("vehicle = ", "vehicle = \"/dev/zero\"\n# was ", 1));
    let o = quadcog(&["run", zero.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    refused(&o, &["/dev/zero: cannot read: is a device, FIFO or socket, not a regular file"]);
    let like = fixtures().join("vehicles/paper.toml");
    let o = quadcog(&[
        "import",
        "/dev/zero",
        "--like",
        like.to_str().unwrap(),
        "--rotors",
        "a,b,c,d",
        "--out",
        out.join("v.toml").to_str().unwrap(),
    ]);
    refused(&o, &["/dev/zero: cannot read: is a device"]);
    let urdf = dir.join("v.urdf");
    assert!(
        quadcog(&["export", "hover-no-payload", "--format", "urdf", "--out", urdf.to_str().unwrap()])
            .status
            .success()
    );
    let o = quadcog(&[
        "import",
        urdf.to_str().unwrap(),
        "--like",
        "/dev/urandom",
        "--rotors",
        "rotor_1,rotor_2,rotor_3,rotor_4",
        "--out",
        out.join("v.toml").to_str().unwrap(),
    ]);
    refused(&o, &["/dev/urandom: cannot read: is a device"]);
    // A document whose table a command rewrites: it was read whole
    // (`mutants --doc /dev/zero` grew past 1 GB).
    let o = quadcog(&["mutants", "--doc", "/dev/zero"]);
    refused(&o, &["/dev/zero: cannot read: is a device"]);
    let limit = quadcog_input::MAX_TOML_BYTES as usize;
    let big = scenario(&dir, "big.toml", |t| format!("{t}\n#{}\n", "x".repeat(limit)));
    let o = quadcog(&["run", big.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    refused(&o, &["big.toml: cannot read: is", "more than the 16 MiB"]);
    let latin =
        scenario(&dir, "latin.toml", |t| t.replacen("description = \"", "description = \"caf\u{e9} ", 1));
    let bytes = std::fs::read(&latin).unwrap();
    // The same text in Latin-1: 0xe9 where UTF-8 has 0xc3 0xa9.
    let at = bytes.windows(2).position(|w| w == [0xc3, 0xa9]).expect("an e-acute");
    let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
    std::fs::write(&latin, [&bytes[..at], &[0xe9], &bytes[at + 2..]].concat()).unwrap();
    let o = quadcog(&["run", latin.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    refused(&o, &["latin.toml: cannot read: is not UTF-8 text", &format!("line {line}, "), "(0xe9)"]);
    assert!(!out.exists());
}

/// A fixed-length list must have its length: a fourth element, or junk
/// after the third, was dropped without a word.
#[test]
pub(crate) fn a_list_longer_than_its_field_is_refused() {
    let dir = temp_dir("lists");
    let out = dir.join("o");
    for (edit, words) in [
        (
            "position = [0.02, 0.0, -0.15, 4.0]",
            &["payload.position", "invalid length 4, expected 3 numbers"][..],
        ),
        ("position = [0.02, 0.0, -0.15, \"junk\", {a = 1}]", &["payload.position[3]", "expected f64"]),
        ("position = [0.02, 0.0]", &["payload.position", "invalid length 2, expected 3 numbers"]),
    ] {
        let file = scenario(&dir, "list.toml", |t| t.replacen("position = [0.02, 0.0, -0.15]", edit, 1));
        let o = quadcog(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        refused(&o, words);
    }
    let vehicle = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    let joint = vehicle.find("joint = [").expect("a rotor joint");
    let end = joint + vehicle[joint..].find(']').unwrap();
    let longer = format!("{}, 0.0{}", &vehicle[..end], &vehicle[end..]);
    let file = dir.join("v.toml");
    std::fs::write(&file, longer).unwrap();
    let o = quadcog(&["inspect", file.to_str().unwrap()]);
    refused(&o, &["v.toml", "joint", "invalid length 4, expected 3 numbers"]);
}

/// A vehicle its rotors cannot lift is said to be the vehicle's fault,
/// naming its file, in short numbers: a part mass of 1e300 was reported as
/// the payload being too heavy, with a lift of three hundred digits.
#[test]
pub(crate) fn a_vehicle_too_heavy_to_fly_is_named_in_short_numbers() {
    let dir = temp_dir("heavy");
    let vehicle = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    let heavy = dir.join("heavy.toml");
    std::fs::write(&heavy, vehicle.replacen("mass = 1.09832", "mass = 1e300", 1)).unwrap();
    let file = scenario(&dir, "s.toml", |t| {
        t.replace(
            &format!("{:?}", fixtures().join("vehicles/paper.toml").display().to_string()),
            &format!("{:?}", heavy.display().to_string()),
        )
    });
    let o = quadcog(&["run", file.to_str().unwrap(), "--out", dir.join("o").to_str().unwrap()]);
    let err =
        refused(&o, &["s.toml: vehicle: ", "heavy.toml: its mass 1e300 kg is more than its rotors can lift"]);
    assert!(err.len() < 300, "{err}");
}

/// A sweep grid that puts a payload farther from O than a scenario file
/// may (three arm lengths, `quadcog_scenario::plausible`) is refused in one
/// line naming the distance and the acknowledgement, before anything runs;
/// before, `--y 1e9` flew every cell. A scenario that acknowledges
/// `payload.position` may, and a grid within the reach runs.
#[test]
pub(crate) fn a_sweep_grid_beyond_the_plausible_reach_is_refused() {
    let dir = temp_dir("reach");
    let out = dir.join("o");
    let o = sweep(&["--mass", "0.2", "--x", "0", "--y", "1e9", "--z", "0"], &out);
    refused(&o, &["--x, --y, --z", "reaches 1e9 m from O", "[implausible] \"payload.position\""]);
    assert!(!out.exists(), "nothing was made");
    let text = std::fs::read_to_string(fixtures().join("scenarios/hover-no-payload.toml")).unwrap();
    let meant = dir.join("far.toml");
    let vehicle = fixtures().join("vehicles/paper.toml");
    let text = text.replace("../vehicles/paper.toml", vehicle.to_str().unwrap());
    std::fs::write(&meant, format!("{text}\n[implausible]\n\"payload.position\" = \"far on purpose\"\n"))
        .unwrap();
    let args = ["--scenario", meant.to_str().unwrap(), "--mass", "0.01", "--x", "0", "--y", "2", "--z", "0"];
    let o = sweep(&args, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let near = sweep(&["--mass", "0.2", "--x", "0", "--y", "0.1", "--z", "0"], &dir.join("near"));
    assert!(near.status.success(), "{}", String::from_utf8_lossy(&near.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}
