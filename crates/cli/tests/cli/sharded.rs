//! Sharded sweeps, power tables and campaigns merged into the unsharded runs.

use super::*;

/// Runs `quadcog ARGS --out OUT [--shard SHARD]` with neither task index
/// variable set but `env`.
pub(crate) fn sharded(args: &[&str], out: &Path, shard: Option<&str>, env: Option<(&str, &str)>) -> Output {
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
pub(crate) fn merges_into_the_unsharded_run(dir: &Path, args: &[&str], variable: &str) -> Vec<PathBuf> {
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
pub(crate) fn a_sharded_power_table_merges_into_the_unsharded_one() {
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
pub(crate) fn a_sharded_campaign_merges_into_the_unsharded_one_and_a_case_reproduces() {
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
pub(crate) fn a_campaign_of_the_crazyflie_envelope_flies_the_crazyflie() {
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
pub(crate) fn a_sharded_sweep_merges_into_the_unsharded_one() {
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
