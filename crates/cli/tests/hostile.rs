//! Hostile input end to end (docs/robustness.md): files other people wrote
//! must not make quadcog write outside `--out`, panic, or allocate without
//! bound. Each test is a probe that once misbehaved; each asserts exit 2,
//! one line of stderr naming what is wrong, and nothing written where it
//! should not be.

#[cfg(unix)]
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn quadcog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .expect("runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

/// `quadcog sweep ARGS --out OUT`.
fn sweep(args: &[&str], out: &Path) -> Output {
    quadcog(&[&["sweep"], args, &["--out", out.to_str().unwrap()]].concat())
}

/// Exit 2 and one line of stderr holding each of `words`.
fn refused(o: &Output, words: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for w in words {
        assert!(err.contains(w), "{w:?} not in {err}");
    }
    err
}

/// Every file under `dir`, recursively.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() { out.extend(files(&p)) } else { out.push(p) }
    }
    out
}

/// A scenario named to climb out of `--out` is refused before anything
/// runs; before, `run` wrote `pwned.csv` three levels above `--out` and
/// exited 0.
#[test]
fn a_scenario_name_cannot_write_outside_out() {
    let dir = temp_dir("name");
    let text = std::fs::read_to_string(fixtures().join("scenarios/paper-payload-0.2kg.toml")).unwrap();
    let vehicle = format!("{:?}", fixtures().join("vehicles/paper.toml").display().to_string());
    let text = text
        .replace("\"../vehicles/paper.toml\"", &vehicle)
        .replace("name = \"paper-payload-0.2kg\"", "name = \"x/../../../pwned\"");
    let file = dir.join("t.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("work/o/r");
    for command in [&["run"][..], &["compare", "--quick"]] {
        let o = quadcog(&[command, &[file.to_str().unwrap(), "--out", out.to_str().unwrap()]].concat());
        refused(&o, &["t.toml", "name", "holds '/'"]);
    }
    assert_eq!(files(&dir), vec![file], "nothing but the scenario");
}

/// An `--out` that is a file is said before the computation, as itself.
#[test]
fn an_out_that_is_a_file_is_refused_at_once() {
    let dir = temp_dir("out-file");
    let file = dir.join("taken");
    std::fs::write(&file, "mine").unwrap();
    for args in [
        vec!["run", "hover-no-payload"],
        vec!["compare", "hover-no-payload"],
        vec!["sweep", "--mass", "0.2", "--x", "0", "--z", "0"],
    ] {
        let o = quadcog(&[&args[..], &["--out", file.to_str().unwrap()]].concat());
        refused(&o, &["--out", "is a file, not a directory"]);
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

/// Sizes are checked before anything is allocated: a sweep grid of 1e8
/// cells (it took 4 GB), a shard count of 2^32 (its merge took 64 GB).
#[test]
fn sizes_from_the_command_line_are_bounded() {
    let dir = temp_dir("sizes");
    let out = dir.join("o");
    let o = sweep(&["--mass", "0.2", "--x", "0", "--z", "0:0:100000000"], &out);
    refused(&o, &["0:0:100000000", "more than a sweep's 1000000 cells"]);
    let o = sweep(&["--mass", "0:0.2:1000", "--x", "0:1:1000", "--z", "0:1:2"], &out);
    refused(&o, &["1000 x 1000 x 1 x 2 cells", "more than 1000000"]);
    let o = sweep(&["--shard", "0/4294967296"], &out);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("from 1 to 100000"));
    // A campaign's size: `--cases 2^64 - 1` was accepted.
    let o = quadcog(&[
        "campaign",
        "--cases",
        "18446744073709551615",
        "--seed",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    refused(&o, &["--cases: 18446744073709551615 is more than a campaign's 1000000 cases"]);
    assert!(files(&dir).is_empty());
}

/// The hex SHA-256 of a JSON value, as a shard's digests are made: what
/// someone who edits a shard and covers the edit would compute.
fn digest(value: &serde_json::Value) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(serde_json::to_vec(value).unwrap()).iter().map(|b| format!("{b:02x}")).collect()
}

/// `part` with `edit` applied and, when `cover`, its digests made again.
fn tampered(part: &serde_json::Value, cover: bool, edit: impl Fn(&mut serde_json::Value)) -> String {
    let mut part = part.clone();
    edit(&mut part);
    if cover {
        part["run_digest"] = digest(&part["run"]).into();
        for item in part["items"].as_array_mut().unwrap() {
            let pair = serde_json::json!([item["index"], item["item"]]);
            item["digest"] = digest(&pair).into();
        }
    }
    serde_json::to_string_pretty(&part).unwrap()
}

/// A shard whose numbers or counts were edited is refused in one line,
/// naming the shard and the item, before the merge allocates for them:
/// before, `merge` accepted edited numbers and a cell off the grid (exit
/// 0), and a "shards" of 2^64 - 1 made it panic with a capacity overflow.
/// An edit whose digests were made again is caught by what the run's
/// inputs re-derive, or by the counts.
#[test]
fn a_shard_with_edited_numbers_or_counts_is_refused() {
    let dir = temp_dir("shards");
    let part = dir.join("s0");
    let o = sweep(&["--mass", "0.2", "--x", "0", "--z", "-0.15", "--shard", "0/1"], &part);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = part.join("sweep-shard-0-of-1.json");
    let original: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let merged = dir.join("m");
    let name = json.file_name().unwrap().to_str().unwrap().to_owned();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(bool, Edit, &str)> = vec![
        (
            false,
            Box::new(|p| p["run"]["shards"] = 4.into()),
            "shard 0: the run's inputs do not match their digest",
        ),
        (
            false,
            Box::new(|p| p["items"][0]["item"]["overshoot"] = 0.5.into()),
            "shard 0: item 0 does not match its digest",
        ),
        (
            true,
            Box::new(|p| p["items"][0]["item"]["mass"] = 0.3.into()),
            "shard 0: item 0 is off the grid: 0.3 kg",
        ),
        (true, Box::new(|p| p["run"]["shards"] = u64::MAX.into()), "shard 1/18446744073709551615 is missing"),
        (true, Box::new(|p| p["run"]["shards"] = 4294967296u64.into()), "shard 1/4294967296 is missing"),
        // A grid edited to a trillion cells is counted, never listed.
        (true, Box::new(|p| p["run"]["grid"][0][2] = 1_000_000_000_000u64.into()), "is more than 1000000"),
    ];
    for (cover, edit, words) in cases {
        std::fs::write(&json, tampered(&original, cover, edit)).unwrap();
        let o = quadcog(&["merge", part.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
        refused(&o, &[&name, words]);
        assert!(!merged.exists(), "{words}: nothing written");
    }
    // The part as written merges.
    std::fs::write(&json, tampered(&original, false, |_| {})).unwrap();
    let o = quadcog(&["merge", part.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A sweep shard is of what its scenario computes from, not of its name:
/// before, shards of two files that share a name (one flown 20 s, the
/// other 15 s) merged, exit 0, into one table of two scenarios. Two copies
/// of one file in two folders are one run.
#[test]
fn shards_of_two_files_that_share_a_name_do_not_merge() {
    let dir = temp_dir("shard-identity");
    let long = scenario(&dir, "long.toml", |t| t);
    let short = scenario(&dir, "short.toml", |t| t.replacen("duration = 20.0", "duration = 15.0", 1));
    std::fs::create_dir_all(dir.join("copy")).unwrap();
    let copy = dir.join("copy/long.toml");
    std::fs::copy(&long, &copy).unwrap();
    let grid = ["--mass", "0.2", "--x", "0:0.01:2", "--z", "-0.15"];
    let part = |file: &Path, k: usize| {
        let out = dir.join(format!("{}-{k}", file.to_str().unwrap().replace('/', "_")));
        let shard = format!("{k}/2");
        let o =
            sweep(&[&grid[..], &["--scenario", file.to_str().unwrap(), "--shard", &shard]].concat(), &out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (a, b, c) = (part(&long, 0), part(&short, 1), part(&copy, 1));
    let merged = dir.join("m");
    let o = quadcog(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    refused(&o, &["shard 1's scenario 'paper-payload-0.2kg' is not the one", "computes from other inputs"]);
    assert!(!merged.exists());
    let o = quadcog(&["merge", a.to_str().unwrap(), c.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A campaign shard whose drawn numbers were edited, digests and all, is
/// refused: the merge draws the case again from the seed and its id.
#[test]
fn a_campaign_shard_with_an_edited_case_is_refused() {
    let dir = temp_dir("campaign-shard");
    let part = dir.join("s0");
    let o = quadcog(&[
        "campaign",
        "--seed",
        "7",
        "--cases",
        "1",
        "--shard",
        "0/1",
        "--out",
        part.to_str().unwrap(),
    ]);
    assert!(o.status.code().is_some_and(|c| c != 2), "{}", String::from_utf8_lossy(&o.stderr));
    let json = part.join("campaign-shard-0-of-1.json");
    let original: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let case = &original["items"][0]["item"]["case"];
    assert!(case["duration"].is_f64(), "{case}");
    std::fs::write(
        &json,
        tampered(&original, true, |p| p["items"][0]["item"]["case"]["duration"] = 99.0.into()),
    )
    .unwrap();
    let merged = dir.join("m");
    let o = quadcog(&["merge", part.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    refused(&o, &["campaign-shard-0-of-1.json: shard 0: item 0 is not case 0 of seed 7"]);
    assert!(!merged.exists());
}

/// A slip that leaves no rigid body is an error naming the slip: the
/// equation model used to panic on it (exit 101).
#[test]
fn a_slip_to_an_absurd_number_is_an_error_not_a_panic() {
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
fn import_keeps_its_input_and_refuses_a_cycle() {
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
fn an_output_replaces_only_a_regular_file_that_is_not_an_input() {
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
fn an_argument_that_is_not_utf8_is_refused_not_a_panic() {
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
fn a_payload_from_the_command_line_is_checked_as_a_files() {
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
fn scenario(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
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
fn reads_are_bounded_and_refuse_special_files() {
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
fn a_list_longer_than_its_field_is_refused() {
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
fn a_vehicle_too_heavy_to_fly_is_named_in_short_numbers() {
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
fn a_sweep_grid_beyond_the_plausible_reach_is_refused() {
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

/// A reader that closes standard output before quadcog writes (`quadcog
/// inspect ... --json | head -c 1` at its worst): before, `println!`
/// panicked on the broken pipe (exit 101 and a backtrace). Now the
/// process ends quietly with 141, as a Unix tool ended by SIGPIPE does,
/// and a command writing into `--out` leaves no lock or staged file.
#[test]
fn a_closed_standard_output_ends_quietly() {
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
fn a_permuted_rotor_order_is_refused_by_the_conventions_check() {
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
    let o = import("prop_front,prop_right,prop_rear,prop_left", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("pre-flight"));
}

/// Before, one acknowledged setting asked for work without end and flew:
/// `rk4_steps = 4294967295` made a tick that never ended, `engine_dt =
/// 1e-300` a rapier step count past any clock. Now the steps a command
/// asks for are counted before anything flies and refused past
/// `--max-steps`, saying the count; the flag raises the bound.
#[test]
fn work_past_the_budget_is_refused_before_it_flies() {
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
fn a_vehicle_with_absurd_thrust_or_orientation_is_refused() {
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
fn a_lock_that_is_not_a_process_id_is_said_as_such() {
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
fn an_attribute_of_millions_of_numbers_is_refused_in_a_short_line() {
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
fn import_crazyflie(urdf: &Path, out: &Path) -> Output {
    let like = fixtures().join("vehicles/crazyflie2-plus.toml");
    quadcog(&[
        "import",
        urdf.to_str().unwrap(),
        "--like",
        like.to_str().unwrap(),
        "--rotors",
        "prop_front,prop_right,prop_rear,prop_left",
        "--out",
        out.to_str().unwrap(),
    ])
}

/// Before, a URDF whose part sat past the plausible reach was refused
/// naming the `--out` file, which did not exist. Now the file read is
/// named, and nothing is written.
#[test]
fn an_import_names_the_file_it_read() {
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
fn a_document_of_millions_of_values_is_refused_before_it_is_parsed() {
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
fn a_urdf_attribute_of_millions_of_numbers_is_refused_before_the_parse() {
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
