//! A command's outputs are replaced all together or not at all
//! (docs/robustness.md): a final path that cannot take a file, a second
//! command into the same `--out`, and a signal mid-run each leave `--out`
//! as it was, with no temporary file, and say so in one line.

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn quadcog() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_quadcog"));
    c.env_remove("SLURM_ARRAY_TASK_ID").env_remove("JOB_COMPLETION_INDEX");
    c
}

fn run(args: &[&str]) -> Output {
    quadcog().args(args).output().expect("runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-outputs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every file under `dir` (hidden ones too).
fn names(dir: &Path) -> Vec<PathBuf> {
    contents(dir).into_iter().map(|(p, _)| p).collect()
}

/// Every file under `dir` (hidden ones too) with its content.
fn contents(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(contents(&p));
        } else {
            out.push((p.clone(), std::fs::read(&p).unwrap()));
        }
    }
    out.sort();
    out
}

/// Exit 2 and one line of stderr holding `words`.
fn refused(o: &Output, words: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().filter(|l| !l.starts_with("holding")).count(), 1, "{err}");
    assert!(err.contains(words), "{words:?} not in {err}");
}

/// A quick compare into `out`, which then holds its eleven outputs.
fn first_compare(out: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let o = run(&["compare", "hover-no-payload", "--quick", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let before = contents(out);
    assert!(before.len() > 5, "{before:?}");
    assert!(before.iter().all(|(p, _)| !p.file_name().unwrap().to_string_lossy().starts_with('.')));
    before
}

/// Before, `compare` whose report path was a directory exited 2 with 9 of
/// its 10 outputs replaced and a temporary file left.
#[test]
fn a_report_path_that_is_a_directory_replaces_no_output() {
    let dir = temp_dir("report-dir");
    let out = dir.join("o");
    let before = first_compare(&out);
    let report = out.join("report.md");
    std::fs::remove_file(&report).unwrap();
    std::fs::create_dir(&report).unwrap();
    let before: Vec<_> = before.into_iter().filter(|(p, _)| *p != report).collect();
    // Another payload: every output would differ.
    let o = run(&["compare", "paper-payload-0.2kg", "--quick", "--out", out.to_str().unwrap()]);
    refused(&o, "report.md: cannot write: is a directory: no output was replaced");
    assert_eq!(contents(&out), before, "every file as it was, no temporary file, no lock");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, `campaign --case 3 --emit DIR` wrote `DIR-vehicle.toml`, then
/// failed on `DIR` with "Is a directory".
#[test]
fn an_emit_path_that_is_a_directory_writes_neither_file() {
    let dir = temp_dir("emit-dir");
    let target = dir.join("case");
    std::fs::create_dir(&target).unwrap();
    let o = run(&["campaign", "--seed", "2026", "--case", "3", "--emit", target.to_str().unwrap()]);
    refused(&o, "is a directory");
    assert_eq!(contents(&dir), [], "no vehicle file, no temporary file");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, two `compare`s into one `--out` both exited 0 and the report
/// was whichever finished last. A lock whose process is gone is taken
/// over.
#[test]
fn a_second_command_into_the_same_out_is_refused() {
    let dir = temp_dir("lock");
    let out = dir.join("o");
    let before = first_compare(&out);
    let lock = out.join(".quadcog-lock");
    // This test's own process: alive, so the lock is held.
    std::fs::write(&lock, std::process::id().to_string()).unwrap();
    let o = run(&["compare", "paper-payload-0.2kg", "--quick", "--out", out.to_str().unwrap()]);
    refused(&o, &format!("another quadcog (process {}) is writing into it", std::process::id()));
    assert!(lock.exists(), "another's lock stays");
    // A process that has ended.
    let mut gone = Command::new("true").spawn().unwrap();
    let pid = gone.id();
    gone.wait().unwrap();
    std::fs::write(&lock, pid.to_string()).unwrap();
    let o = run(&["compare", "hover-no-payload", "--quick", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let before: Vec<PathBuf> = before.into_iter().map(|(p, _)| p).collect();
    assert_eq!(names(&out), before, "the same outputs again, and the stale lock gone");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Before, a signal mid-run said nothing, and a SIGINT while `run` wrote
/// left its temporary file. Now SIGINT and SIGTERM each remove what was
/// staged and the lock, say so in one line, and exit 130.
#[test]
fn a_signal_mid_run_leaves_out_as_it_was() {
    let dir = temp_dir("signal");
    let out = dir.join("o");
    let before = first_compare(&out);
    for signal in ["-INT", "-TERM"] {
        let mut child = quadcog()
            .args(["compare", "paper-payload-0.2kg", "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
        // The study has begun once it says how much it holds.
        let mut first = String::new();
        err.read_line(&mut first).unwrap();
        assert!(first.starts_with("holding"), "{first}");
        let killed = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut err, &mut rest).unwrap();
        let said: Vec<&str> = rest.split(['\n', '\r']).filter(|l| l.starts_with("interrupted")).collect();
        assert_eq!(status.code(), Some(130), "{signal}: {rest}");
        assert_eq!(said.len(), 1, "{signal}: {rest}");
        assert!(said[0].contains("holds what it held before"), "{}", said[0]);
        assert_eq!(contents(&out), before, "{signal}: every file as it was, no temporary file, no lock");
    }
    // Into a new --out: nothing left at all, not even the folder.
    let fresh = dir.join("fresh");
    let mut child = quadcog()
        .args(["compare", "paper-payload-0.2kg", "--out", fresh.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Its standard error closed: the handler must still clean up and exit.
    let mut first = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap()).read_line(&mut first).unwrap();
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert_eq!(child.wait().unwrap().code(), Some(130), "{first}");
    assert!(!fresh.exists(), "the folder the command made goes again");
    std::fs::remove_dir_all(&dir).unwrap();
}
