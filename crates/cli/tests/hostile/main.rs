//! Hostile input end to end (docs/robustness.md): files other people wrote
//! must not make quadcog write outside `--out`, panic, or allocate without
//! bound. Each test is a probe that once misbehaved; each asserts exit 2,
//! one line of stderr naming what is wrong, and nothing written where it
//! should not be.

#[cfg(unix)]
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod inputs;
mod limits;
mod paths;
mod shards;
#[allow(unused_imports)]
use inputs::*;
#[allow(unused_imports)]
use limits::*;
#[allow(unused_imports)]
use paths::*;
#[allow(unused_imports)]
use shards::*;

pub(crate) fn quadcog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .expect("runs")
}

pub(crate) fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub(crate) fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

/// `quadcog sweep ARGS --out OUT`.
pub(crate) fn sweep(args: &[&str], out: &Path) -> Output {
    quadcog(&[&["sweep"], args, &["--out", out.to_str().unwrap()]].concat())
}

/// Exit 2 and one line of stderr holding each of `words`.
pub(crate) fn refused(o: &Output, words: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for w in words {
        assert!(err.contains(w), "{w:?} not in {err}");
    }
    err
}

/// Every file under `dir`, recursively.
pub(crate) fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() { out.extend(files(&p)) } else { out.push(p) }
    }
    out
}
