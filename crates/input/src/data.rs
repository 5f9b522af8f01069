//! Where quadcog's shipped data lives: the scenarios, vehicles and goldens
//! of `fixtures/` and the outside engines of `engines/`, side by side in
//! one data directory laid out as the repository is.
//!
//! The data directory is, in this order:
//!
//! 1. `QUADCOG_DATA`, when set (the image of `deploy/k8s` sets it);
//! 2. the checkout the program was built in, when the program runs from
//!    inside it or cargo runs it there (`cargo run`, `cargo test`,
//!    `target/release/quadcog`): an
//!    edit to a fixture counts at once, and `quadcog golden --update`
//!    writes the repository's goldens;
//! 3. otherwise (`cargo install`, a copied binary) the program's own copy,
//!    `$XDG_DATA_HOME/quadcog/VERSION` (`~/.local/share/quadcog/VERSION`
//!    without it), which the `quadcog` binary unpacks from the copy
//!    compiled into it.
//!
//! `QUADCOG_FIXTURES` names a `fixtures/` folder of its own over all three
//! (the tests' and docs/changing-the-dynamics.md's scratch goldens). This
//! module only says where; it reads and writes nothing.

use std::path::{Path, PathBuf};

/// The variable that names the data directory.
pub const DATA_ENV: &str = "QUADCOG_DATA";

/// The variable that names a `fixtures/` folder over the data directory's.
pub const FIXTURES_ENV: &str = "QUADCOG_FIXTURES";

/// The file an unpacked data directory holds: the digest of what was
/// unpacked (a folder without it, such as a checkout, is never written).
pub const MARKER: &str = ".quadcog-data";

/// The checkout this crate was built in (the workspace root).
const CHECKOUT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Where the data directory came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataFrom {
    /// `QUADCOG_DATA`.
    Env,
    /// The checkout the program was built in and runs from.
    Checkout,
    /// The program's own unpacked copy.
    Unpacked,
}

impl std::fmt::Display for DataFrom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DataFrom::Env => "QUADCOG_DATA",
            DataFrom::Checkout => "the checkout it was built in",
            DataFrom::Unpacked => "its own copy",
        })
    }
}

/// The data directory and where it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DataDir {
    /// The folder holding `fixtures/` and `engines/`.
    pub root: PathBuf,
    /// How it was found.
    pub from: DataFrom,
}

impl DataDir {
    /// Whether the folder holds the shipped data as a checkout does, not
    /// as an unpacked copy (a folder a program must never overwrite).
    pub fn is_a_checkout(&self) -> bool {
        self.root.join("fixtures").join("scenarios").is_dir() && !self.root.join(MARKER).exists()
    }
}

/// The data directory of this process (see the module's documentation).
pub fn data_dir() -> DataDir {
    if let Some(dir) = std::env::var_os(DATA_ENV).filter(|d| !d.is_empty()) {
        return DataDir { root: PathBuf::from(dir), from: DataFrom::Env };
    }
    if let Some(root) = running_checkout() {
        return DataDir { root, from: DataFrom::Checkout };
    }
    DataDir { root: unpacked_home(), from: DataFrom::Unpacked }
}

/// The `fixtures/` folder: `QUADCOG_FIXTURES`, or the data directory's.
pub fn fixtures_dir() -> PathBuf {
    match std::env::var_os(FIXTURES_ENV).filter(|d| !d.is_empty()) {
        Some(dir) => PathBuf::from(dir),
        None => data_dir().root.join("fixtures"),
    }
}

/// The shipped outside engines' folder (`engines/` of the data directory).
pub fn engines_dir() -> PathBuf {
    data_dir().root.join("engines")
}

/// The checkout this crate was built in, when it still holds its fixtures
/// and the running program is a file inside it, or cargo started it from
/// there (a doctest runs from a temporary folder; cargo says the package
/// in `CARGO_MANIFEST_DIR`).
fn running_checkout() -> Option<PathBuf> {
    let root = Path::new(CHECKOUT).canonicalize().ok()?;
    let inside = |p: PathBuf| p.canonicalize().is_ok_and(|p| p.starts_with(&root));
    let exe = std::env::current_exe().ok().is_some_and(inside);
    let cargo = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from).is_some_and(inside);
    ((exe || cargo) && root.join("fixtures").join("scenarios").is_dir()).then_some(root)
}

/// `$XDG_DATA_HOME/quadcog/VERSION`, `$HOME/.local/share/quadcog/VERSION`,
/// or the temporary folder's `quadcog-VERSION` with neither.
fn unpacked_home() -> PathBuf {
    let version = env!("CARGO_PKG_VERSION");
    let absolute = |v: std::ffi::OsString| Some(PathBuf::from(v)).filter(|p| p.is_absolute());
    if let Some(home) = std::env::var_os("XDG_DATA_HOME").and_then(absolute) {
        return home.join("quadcog").join(version);
    }
    if let Some(home) = std::env::var_os("HOME").and_then(absolute) {
        return home.join(".local").join("share").join("quadcog").join(version);
    }
    std::env::temp_dir().join(format!("quadcog-{version}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_test_runs_from_its_checkout() {
        // Tests run from target/ inside the checkout: its fixtures are read.
        let root = running_checkout().expect("the test binary runs inside its checkout");
        assert!(root.join("fixtures/vehicles/paper.toml").is_file());
        assert!(root.join("engines/quadcog_engine.py").is_file());
    }
}
