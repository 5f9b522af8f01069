//! The `quadcog` binary end to end: outputs, exit codes, one-line errors,
//! and no output file after a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod docs;
mod runs;
mod sharded;
#[allow(unused_imports)]
use docs::*;
#[allow(unused_imports)]
use runs::*;
#[allow(unused_imports)]
use sharded::*;

pub(crate) fn quadcog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadcog")).args(args).output().expect("runs")
}

pub(crate) fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub(crate) fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

/// A copy of a shipped scenario with `edit` applied, pointing at the shipped
/// vehicle.
pub(crate) fn scenario_file(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(fixtures().join("scenarios/paper-payload-0.2kg.toml")).unwrap();
    let vehicle = fixtures().join("vehicles/paper.toml");
    let text =
        edit(text.replace("\"../vehicles/paper.toml\"", &format!("{:?}", vehicle.display().to_string())));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `quadcog --version` names the build's commit (what each shard records):
/// the checkout's, as git says it here (with `+changes` only when tracked
/// files differ from it), or `unknown` only where git cannot say (no
/// checkout, or one git refuses to read). Before, the test passed on
/// "(commit unknown)" wherever it came from (issue 44).
#[test]
pub(crate) fn the_version_names_the_commit() {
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
