//! Where outputs go, and how much a command line may ask for.

use super::*;

/// A scenario named to climb out of `--out` is refused before anything
/// runs; before, `run` wrote `pwned.csv` three levels above `--out` and
/// exited 0.
#[test]
pub(crate) fn a_scenario_name_cannot_write_outside_out() {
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
pub(crate) fn an_out_that_is_a_file_is_refused_at_once() {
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
pub(crate) fn sizes_from_the_command_line_are_bounded() {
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
