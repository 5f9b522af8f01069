//! Puts the build's commit into `quadcog --version` (and into every shard a
//! sharded command writes): `git rev-parse --short=12 HEAD`, `+changes` when
//! the work tree differs from it, `unknown` outside a git checkout. (The
//! shipped data is compiled in by `quadcog-shipped`.)

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

fn main() {
    let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(hash) => {
            let changed =
                git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
            if changed { format!("{hash}+changes") } else { hash }
        }
        None => "unknown".to_owned(),
    };
    println!("cargo:rustc-env=QUADCOG_COMMIT={commit}");
    // A new commit moves the reflog of HEAD; an edit moves the index.
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        println!("cargo:rerun-if-changed={dir}/logs/HEAD");
        println!("cargo:rerun-if-changed={dir}/index");
    }
}
