//! An installed binary: a `quadcog` outside its checkout (what `cargo
//! install --path crates/cli` leaves) reads the data compiled into it,
//! unpacked once into its data directory (docs/install.md).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn checkout() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadcog-install-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The built binary put where no checkout is: `dir/bin/quadcog`.
fn installed(dir: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let exe = bin.join("quadcog");
    if std::fs::hard_link(env!("CARGO_BIN_EXE_quadcog"), &exe).is_err() {
        std::fs::copy(env!("CARGO_BIN_EXE_quadcog"), &exe).unwrap();
    }
    exe
}

/// `exe args` from `dir/work`, with `dir/share` as XDG_DATA_HOME and
/// `data` (if any) as QUADCOG_DATA.
fn quadcog(exe: &Path, dir: &Path, data: Option<&Path>, args: &[&str]) -> Output {
    let work = dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    let mut command = Command::new(exe);
    command
        .args(args)
        .current_dir(&work)
        .env("XDG_DATA_HOME", dir.join("share"))
        .env_remove("QUADCOG_DATA")
        // cargo's mark of a program it runs in the checkout.
        .env_remove("CARGO_MANIFEST_DIR")
        .env_remove("QUADCOG_FIXTURES")
        .env_remove("QUADCOG_ENGINES");
    if let Some(data) = data {
        command.env("QUADCOG_DATA", data);
    }
    command.output().expect("runs")
}

/// Every file under `dir` (its path below `dir`), hidden entries and
/// Python's caches left out.
fn files(dir: &Path, below: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || name == "__pycache__" || name.ends_with(".pyc") {
            continue;
        }
        if path.is_dir() {
            files(&path, below, out);
        } else {
            out.push(path.strip_prefix(below).unwrap().to_path_buf());
        }
    }
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn an_installed_binary_unpacks_the_checkout_s_data_and_flies_from_it() {
    let dir = temp_dir("unpack");
    let exe = installed(&dir);
    let o = quadcog(&exe, &dir, None, &["data"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let unpacked = dir.join("share/quadcog").join(env!("CARGO_PKG_VERSION"));
    let said = stdout(&o);
    assert!(said.contains(&format!("data directory: {} (its own copy)", unpacked.display())), "{said}");
    // What it unpacked is the checkout's, byte for byte ...
    let mut copy = Vec::new();
    files(&unpacked, &unpacked, &mut copy);
    assert!(!copy.is_empty());
    for file in &copy {
        let theirs =
            std::fs::read(checkout().join(file)).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(std::fs::read(unpacked.join(file)).unwrap() == theirs, "{} differs", file.display());
    }
    // ... and holds every shipped scenario, vehicle, golden and engine.
    for folder in ["fixtures/scenarios", "fixtures/vehicles", "fixtures/golden", "engines"] {
        let mut shipped = Vec::new();
        files(&checkout().join(folder), &checkout(), &mut shipped);
        assert!(!shipped.is_empty(), "{folder}");
        for file in shipped {
            assert!(copy.contains(&file), "{} is not carried", file.display());
        }
    }
    // The scenarios resolve from it (each with its vehicle) ...
    let o = quadcog(&exe, &dir, None, &["scenarios"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("paper-payload-0.2kg"), "{}", stdout(&o));
    // ... the shipped engines are found in it ...
    let o = quadcog(&exe, &dir, None, &["run", "--help"]);
    assert!(stdout(&o).contains("example"), "{}", stdout(&o));
    // ... and a run flies.
    let o = quadcog(&exe, &dir, None, &["run", "hover-no-payload", "--model", "equations", "--out", "out"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("work/out/equations-hover-no-payload.csv").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn another_build_s_copy_is_replaced_and_a_folder_of_other_files_refused() {
    let dir = temp_dir("stale");
    let exe = installed(&dir);
    let unpacked = dir.join("share/quadcog").join(env!("CARGO_PKG_VERSION"));
    std::fs::create_dir_all(unpacked.join("fixtures/scenarios")).unwrap();
    std::fs::write(unpacked.join(".quadcog-data"), "another build\n").unwrap();
    std::fs::write(unpacked.join("fixtures/scenarios/stale.toml"), "not a scenario").unwrap();
    let o = quadcog(&exe, &dir, None, &["scenarios"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!unpacked.join("fixtures/scenarios/stale.toml").exists(), "the stale copy is gone");
    assert!(unpacked.join("fixtures/scenarios/paper-payload-0.2kg.toml").is_file());
    // A QUADCOG_DATA holding something else is not overwritten.
    let other = dir.join("mine");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let o = quadcog(&exe, &dir, Some(&other), &["scenarios"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let said = stderr(&o);
    assert_eq!(said.lines().count(), 1, "{said}");
    assert!(said.contains(&other.display().to_string()) && said.contains("QUADCOG_DATA"), "{said}");
    assert_eq!(std::fs::read_to_string(other.join("notes.txt")).unwrap(), "mine");
    // A new one is filled, and a checkout is read as it stands.
    let new = dir.join("new");
    let o = quadcog(&exe, &dir, Some(&new), &["data"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(new.join("engines/quadcog_engine.py").is_file());
    let o = quadcog(&exe, &dir, Some(&checkout()), &["data"]);
    assert!(stdout(&o).contains("(QUADCOG_DATA)"), "{}", stdout(&o));
    assert!(!checkout().join(".quadcog-data").exists(), "a checkout is never written");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_image_unpacks_the_same_data_into_its_data_directory() {
    // deploy/k8s/Dockerfile's last stage, run here: its ENV, its RUN lines
    // and its ENTRYPOINT with the image's folders under a temporary root.
    let path = checkout().join("deploy/k8s/Dockerfile");
    let text = std::fs::read_to_string(&path).unwrap();
    let stage = text.rsplit("\nFROM ").next().expect("a last stage");
    assert!(!stage.contains("fixtures"), "the image copies no fixtures of its own: {stage}");
    let env: Vec<(&str, &str)> =
        stage.lines().filter_map(|l| l.strip_prefix("ENV ")).filter_map(|l| l.split_once('=')).collect();
    let data = env.iter().find(|(k, _)| *k == "QUADCOG_DATA").map(|(_, v)| *v).expect("ENV QUADCOG_DATA");
    let runs: Vec<&str> = stage.lines().filter_map(|l| l.strip_prefix("RUN ")).collect();
    assert!(runs.contains(&"quadcog data"), "the image unpacks at build time: {runs:?}");
    let dir = temp_dir("image");
    let exe = installed(&dir);
    let root = dir.join(data.trim_start_matches('/'));
    for run in runs {
        let args: Vec<&str> = run.split_whitespace().skip(1).collect();
        let o = quadcog(&exe, &dir, Some(&root), &args);
        assert!(o.status.success(), "RUN {run}: {}", stderr(&o));
    }
    assert!(root.join("fixtures/scenarios/paper-payload-0.2kg.toml").is_file());
    assert!(root.join("engines/quadcog_engine.py").is_file());
    let o = quadcog(&exe, &dir, Some(&root), &["scenarios"]);
    assert!(o.status.success() && stdout(&o).contains("paper-payload-0.2kg"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}
