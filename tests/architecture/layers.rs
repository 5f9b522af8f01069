//! The layer rule, who may import rapier, start processes or do I/O, and a heading for every crate.

use super::*;

/// The layers, bottom up: a crate may depend (in `[dependencies]`) only on
/// crates of a lower layer. Input and plant; the vehicle and output (atomic
/// writes, the staging); the controller,
/// the test kit and the vehicle's formats; the registry (which names no
/// model, and holds the controller kinds) and the vehicle's conventions
/// (the pre-flight check); the two models (each with its `Model`), the
/// outside engines (their `Model`, a process) and the scenario; the
/// built-in list; the loop; the verdict (which judges data); the flights
/// (which fly a study's runs and ask the verdict); the two families that
/// use them; presentation; the command line; the Python package over it.
pub(crate) const LAYERS: [(&str, u8); 23] = [
    ("quadcog-input", 0),
    ("quadcog-plant", 0),
    ("quadcog-vehicle", 1),
    ("quadcog-output", 1),
    ("quadcog-shipped", 1),
    ("quadcog-controller", 2),
    ("quadcog-testkit", 2),
    ("quadcog-interop", 2),
    ("quadcog-registry", 3),
    ("quadcog-conventions", 3),
    ("quadcog-equations", 4),
    ("quadcog-multibody", 4),
    ("quadcog-scenario", 4),
    ("quadcog-engines", 4),
    ("quadcog-models", 5),
    ("quadcog-harness", 6),
    ("quadcog-verdict", 7),
    ("quadcog-flights", 8),
    ("quadcog-mutants", 9),
    ("quadcog-control-studies", 9),
    ("quadcog-report", 10),
    ("quadcog", 11),
    ("quadcog-python", 12),
];

/// The top layer of the cross-check core (the flights).
pub(crate) const CORE_TOP: u8 = 8;

/// Every crate's package name and its `[dependencies]` (not dev).
pub(crate) fn manifests() -> BTreeMap<String, (PathBuf, Vec<String>)> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(root().join("crates")).expect("crates/") {
        let dir = entry.expect("an entry").path();
        let text = std::fs::read_to_string(dir.join("Cargo.toml")).expect("a manifest");
        let manifest: toml::Table = text.parse().expect("a valid manifest");
        let name = manifest["package"]["name"].as_str().expect("a package name").to_owned();
        let deps = manifest
            .get("dependencies")
            .and_then(|d| d.as_table())
            .map(|t| t.keys().cloned().collect())
            .unwrap_or_default();
        out.insert(name, (dir, deps));
    }
    out
}

pub(crate) fn layer(name: &str) -> Option<u8> {
    LAYERS.iter().find(|(n, _)| *n == name).map(|(_, l)| *l)
}

#[test]
pub(crate) fn every_crate_depends_only_on_lower_layers() {
    let manifests = manifests();
    let mut problems = Vec::new();
    for (name, (_, deps)) in &manifests {
        let Some(own) = layer(name) else {
            problems.push(format!("{name} has no layer in LAYERS (and ARCHITECTURE.md)"));
            continue;
        };
        for dep in deps.iter().filter(|d| d.starts_with("quadcog")) {
            match layer(dep) {
                Some(l) if l < own => {}
                other => problems.push(format!("{name} (layer {own}) depends on {dep} (layer {other:?})")),
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The rule is not vacuous: the built-in list sits above both models.
    assert!(manifests["quadcog-models"].1.iter().any(|d| d == "quadcog-multibody"));
    let mut written = map_layers();
    let mut expected: Vec<(String, u8)> = LAYERS.iter().map(|(n, l)| ((*n).to_owned(), *l)).collect();
    written.sort();
    expected.sort();
    assert_eq!(written, expected, "ARCHITECTURE.md's layers and LAYERS differ");
}

/// The layers as ARCHITECTURE.md writes them, in the invariant "A crate
/// may import only crates of lower layers": `N` then the layer's crates,
/// backticked (`input` is `quadcog-input`, `quadcog` itself), layers
/// apart by a middle dot.
fn map_layers() -> Vec<(String, u8)> {
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let rule = "**A crate may import only crates of lower layers**:";
    let from = map.find(rule).expect("the layer rule in ARCHITECTURE.md") + rule.len();
    let list = map[from..].split(" (`tests/architecture/`").next().unwrap_or("");
    let mut out = Vec::new();
    for layer in list.split('·') {
        let layer = layer.trim();
        let (number, crates) = layer.split_once(' ').unwrap_or((layer, ""));
        let number: u8 = number.parse().unwrap_or_else(|_| panic!("a layer without its number: {layer:?}"));
        for name in crates.split('`').skip(1).step_by(2) {
            let package = if name == "quadcog" { name.to_owned() } else { format!("quadcog-{name}") };
            out.push((package, number));
        }
    }
    out
}

/// The crates at or below the cross-check core.
pub(crate) fn core_and_below() -> Vec<&'static str> {
    LAYERS.iter().filter(|(_, l)| *l <= CORE_TOP).map(|(n, _)| *n).collect()
}

#[test]
pub(crate) fn only_the_multibody_crate_imports_rapier_and_the_core_draws_nothing() {
    let manifests = manifests();
    for (name, (_, deps)) in &manifests {
        let rapier = deps.iter().any(|d| d.starts_with("rapier"));
        assert_eq!(rapier, name == "quadcog-multibody", "{name} and rapier");
        if core_and_below().contains(&name.as_str()) {
            for banned in ["plotters", "rayon", "image"] {
                assert!(!deps.iter().any(|d| d == banned), "{name} (the core or below) depends on {banned}");
            }
        }
    }
}

/// Every `.rs` file under `dir`.
pub(crate) fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return out };
    for entry in entries.flatten() {
        let p = entry.path();
        if p.is_dir() {
            out.extend(sources(&p));
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
    out
}

/// Only the outside engines' process module starts a process: an engine's
/// process is ended on every path there (docs/engines.md), and nothing
/// else spawns one to leave behind.
#[test]
pub(crate) fn only_the_engines_process_module_starts_processes() {
    let mut starters = Vec::new();
    for file in
        sources(&root().join("crates")).into_iter().filter(|f| f.components().any(|c| c.as_os_str() == "src"))
    {
        let text = code_of_file(&file);
        if text.contains("Command::new") || text.contains("process::Command") {
            starters.push(
                file.strip_prefix(root()).expect("under the root").to_string_lossy().replace('\\', "/"),
            );
        }
    }
    assert_eq!(starters, ["crates/engines/src/process.rs"], "the files that start processes");
}

#[test]
pub(crate) fn models_and_the_controller_do_no_io() {
    for krate in ["plant", "equations", "multibody", "controller"] {
        for file in sources(&root().join("crates").join(krate).join("src")) {
            let text = std::fs::read_to_string(&file).expect("readable");
            for banned in ["std::fs", "File::", "std::io::Write", "println!"] {
                assert!(!text.contains(banned), "{} uses {banned}: models do no I/O", file.display());
            }
        }
    }
}

#[test]
pub(crate) fn the_code_map_has_a_heading_for_every_crate() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    for (name, (dir, _)) in manifests() {
        let folder = dir.file_name().expect("a folder").to_string_lossy().into_owned();
        let heading = format!("### `crates/{folder}` (`{name}`");
        assert!(text.contains(&heading), "ARCHITECTURE.md has no code-map heading {heading}");
    }
}
