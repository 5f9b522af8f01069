//! The invariants of `ARCHITECTURE.md`, enforced by reading the tree (as
//! rust-analyzer's `tidy` tests do): the layer rule from the Cargo
//! manifests, no module circle inside a crate, one front door for the
//! crates split by concept, a core that knows no model, a registry that
//! is a value, a verdict that words nothing, which crates may import
//! rapier or draw, which do no I/O, a code-map heading for every crate, no
//! literal tolerance in a test, and no citation of a file outside the
//! repository.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The layers, bottom up: a crate may depend (in `[dependencies]`) only on
/// crates of a lower layer. Input and plant; the vehicle; the controller,
/// the test kit, the vehicle's formats and the registry (which names no
/// model); the two models (each with its `Model`), the outside engines
/// (their `Model`, a process), the scenario and the vehicle's conventions
/// (the pre-flight check); the
/// built-in list; the loop; the verdict; the two families that use it;
/// presentation; the command line.
const LAYERS: [(&str, u8); 19] = [
    ("quadcog-input", 0),
    ("quadcog-plant", 0),
    ("quadcog-vehicle", 1),
    ("quadcog-controller", 2),
    ("quadcog-testkit", 2),
    ("quadcog-interop", 2),
    ("quadcog-registry", 2),
    ("quadcog-equations", 3),
    ("quadcog-multibody", 3),
    ("quadcog-scenario", 3),
    ("quadcog-conventions", 3),
    ("quadcog-engines", 3),
    ("quadcog-models", 4),
    ("quadcog-harness", 5),
    ("quadcog-verdict", 6),
    ("quadcog-mutants", 7),
    ("quadcog-control-studies", 7),
    ("quadcog-report", 8),
    ("quadcog", 9),
];

/// The top layer of the cross-check core (the verdict).
const CORE_TOP: u8 = 6;

/// Every crate's package name and its `[dependencies]` (not dev).
fn manifests() -> BTreeMap<String, (PathBuf, Vec<String>)> {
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

fn layer(name: &str) -> Option<u8> {
    LAYERS.iter().find(|(n, _)| *n == name).map(|(_, l)| *l)
}

#[test]
fn every_crate_depends_only_on_lower_layers() {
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
}

/// The crates at or below the cross-check core.
fn core_and_below() -> Vec<&'static str> {
    LAYERS.iter().filter(|(_, l)| *l <= CORE_TOP).map(|(n, _)| *n).collect()
}

#[test]
fn only_the_multibody_crate_imports_rapier_and_the_core_draws_nothing() {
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
fn sources(dir: &Path) -> Vec<PathBuf> {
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
fn only_the_engines_process_module_starts_processes() {
    let mut starters = Vec::new();
    for file in
        sources(&root().join("crates")).into_iter().filter(|f| f.components().any(|c| c.as_os_str() == "src"))
    {
        let text = code_of(&std::fs::read_to_string(&file).expect("readable"));
        if text.contains("Command::new") || text.contains("process::Command") {
            starters.push(
                file.strip_prefix(root()).expect("under the root").to_string_lossy().replace('\\', "/"),
            );
        }
    }
    assert_eq!(starters, ["crates/engines/src/process.rs"], "the files that start processes");
}

#[test]
fn models_and_the_controller_do_no_io() {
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
fn the_code_map_has_a_heading_for_every_crate() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    for (name, (dir, _)) in manifests() {
        let folder = dir.file_name().expect("a folder").to_string_lossy().into_owned();
        let heading = format!("### `crates/{folder}` (`{name}`");
        assert!(text.contains(&heading), "ARCHITECTURE.md has no code-map heading {heading}");
    }
}

/// A comparison of a value with a float literal in an assertion
/// (`assert!(x.abs() < 1e-12)`) is a tolerance without a name.
fn literal_tolerances(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("//") || !code.contains("assert") {
            continue;
        }
        for op in ["< ", "> ", "<= ", ">= "] {
            for (at, _) in code.match_indices(op) {
                let rest = code[at + op.len()..].trim_start_matches('-');
                let literal: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-' | '_'))
                    .collect();
                if literal.contains('e') && literal.starts_with(|c: char| c.is_ascii_digit()) {
                    out.push(format!("line {}: {}", i + 1, code));
                }
            }
        }
    }
    out
}

#[test]
fn every_tolerance_in_a_test_is_a_named_constant() {
    let mut files: Vec<PathBuf> = sources(&root().join("tests"));
    files.extend(sources(&root().join("examples")));
    for entry in std::fs::read_dir(root().join("crates")).expect("crates/").flatten() {
        files.extend(sources(&entry.path()));
    }
    let mut problems = Vec::new();
    // This file holds the check's own examples.
    for file in files.into_iter().filter(|f| !f.ends_with("tests/architecture.rs")) {
        let text = std::fs::read_to_string(&file).expect("readable");
        // In a library file only its test module is test code.
        let is_src = file.components().any(|c| c.as_os_str() == "src");
        let test_code = if is_src { text.split("#[cfg(test)]").nth(1).unwrap_or("") } else { &text };
        for p in literal_tolerances(test_code) {
            problems.push(format!("{}: {p}", file.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "literal tolerances (name them, and say where the number comes from):\n{}",
        problems.join("\n")
    );
    // The check is not vacuous.
    assert_eq!(literal_tolerances("    assert!((a - b).abs() < 1e-12, \"{a}\");").len(), 1);
    assert!(literal_tolerances("    assert!((a - b).abs() < ROUNDING);").is_empty());
}

/// Every file of the repository that a person reads: sources, manifests,
/// docs, fixtures, scripts, deployment files (not the build's output, not
/// git's).
fn repository_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a directory") {
        let path = entry.expect("an entry").path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if path.is_dir() {
            if !["target", ".git", ".venv", "out"].contains(&name.as_str()) {
                repository_files(&path, out);
            }
        } else if ["rs", "md", "toml", "py", "sh", "yaml", "urdf", "xml", "sbatch"]
            .iter()
            .any(|ext| name.ends_with(&format!(".{ext}")))
            || path
                .parent()
                .and_then(Path::file_name)
                .is_some_and(|p| ["scripts", ".ci", "slurm"].contains(&&*p.to_string_lossy()))
        {
            out.push(path);
        }
    }
}

/// The repository stands alone: a clone has only what is committed, so nothing
/// cites a file outside it (the model the code follows is docs/model.md).
#[test]
fn nothing_cites_a_file_a_clone_does_not_have() {
    let mut files = Vec::new();
    repository_files(&root(), &mut files);
    assert!(files.len() > 100, "the walk found the repository: {}", files.len());
    // Spelled in two pieces, so that this file does not cite them itself.
    let cited = [["REFERENCE", ".md"], ["rapier-notes", ".md"], ["../sha", "red/"]].map(|p| p.concat());
    let mut found = Vec::new();
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else { continue };
        for (n, line) in text.lines().enumerate() {
            if let Some(c) = cited.iter().find(|c| line.contains(c.as_str())) {
                found.push(format!("{}:{}: {c}", f.display(), n + 1));
            }
        }
    }
    assert!(found.is_empty(), "cite docs/model.md (or the doc that holds it) instead:\n{}", found.join("\n"));
}

/// A library file's code: what comes before its test module, without
/// comment lines (a doc link is no dependency).
fn code_of(text: &str) -> String {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    code.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// The module of `file` within `src` (a file's top-level module: `cmd/run.rs`
/// is `cmd`), `None` for the crate root.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let first = file.strip_prefix(src).ok()?.components().next()?.as_os_str().to_string_lossy().into_owned();
    let name = first.trim_end_matches(".rs").to_owned();
    (!["lib", "main"].contains(&name.as_str())).then_some(name)
}

/// The modules `text` names by `crate::<module>`.
fn named_modules(text: &str) -> BTreeMap<String, ()> {
    let mut out = BTreeMap::new();
    for (at, _) in text.match_indices("crate::") {
        let name: String = text[at + 7..]
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.insert(name, ());
        }
    }
    out
}

/// A circle among `edges` (module -> the modules it names), if any.
fn circle(edges: &BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
    fn walk(n: &str, edges: &BTreeMap<String, Vec<String>>, path: &mut Vec<String>) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == n) {
            let mut c = path[at..].to_vec();
            c.push(n.to_owned());
            return Some(c);
        }
        path.push(n.to_owned());
        for d in edges.get(n).into_iter().flatten() {
            if let Some(c) = walk(d, edges, path) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    edges.keys().find_map(|n| walk(n, edges, &mut Vec::new()))
}

/// No module of any crate names, through others, itself: each crate's
/// modules form layers of their own.
#[test]
fn no_module_circle_inside_any_crate() {
    let mut problems = Vec::new();
    for (name, (dir, _)) in manifests() {
        let src = dir.join("src");
        let mut edges: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for file in sources(&src) {
            let Some(module) = module_of(&src, &file) else { continue };
            let text = code_of(&std::fs::read_to_string(&file).expect("readable"));
            let entry = edges.entry(module.clone()).or_default();
            entry.extend(named_modules(&text).into_keys().filter(|m| *m != module));
        }
        // Only the crate's own modules (not `crate::Item` of the root).
        let modules: Vec<String> = edges.keys().cloned().collect();
        for deps in edges.values_mut() {
            deps.retain(|d| modules.contains(d));
        }
        if let Some(c) = circle(&edges) {
            problems.push(format!("{name}: {}", c.join(" -> ")));
        }
    }
    assert!(problems.is_empty(), "module circles:\n{}", problems.join("\n"));
    // The check is not vacuous.
    let two =
        BTreeMap::from([("a".to_owned(), vec!["b".to_owned()]), ("b".to_owned(), vec!["a".to_owned()])]);
    assert!(circle(&two).is_some());
}

/// The crates split by concept.
const CONCEPT_CRATES: [&str; 3] = ["registry", "scenario", "verdict"];

/// The crates split by concept have one front door: their modules are
/// private and their root re-exports each public item once, so every item
/// has one public path.
#[test]
fn the_concept_crates_have_one_front_door() {
    for krate in CONCEPT_CRATES {
        let lib =
            std::fs::read_to_string(root().join("crates").join(krate).join("src/lib.rs")).expect("lib.rs");
        for line in code_of(&lib).lines().map(str::trim) {
            assert!(
                !line.starts_with("pub mod"),
                "crates/{krate}/src/lib.rs: {line}: keep the module private"
            );
        }
        assert!(lib.contains("pub use"), "crates/{krate}/src/lib.rs re-exports its items");
    }
}

/// The scenario, the loop and the verdict know no model: they reach the
/// models through the registry only, so a new model touches none of them.
#[test]
fn the_scenario_the_loop_and_the_verdict_know_no_model() {
    let manifests = manifests();
    for krate in ["quadcog-scenario", "quadcog-harness", "quadcog-verdict"] {
        let deps = &manifests[krate].1;
        for model in ["quadcog-equations", "quadcog-multibody"] {
            assert!(!deps.iter().any(|d| d == model), "{krate} depends on {model}");
        }
    }
}

/// Each built-in model is one file of its own crate, and the list of them
/// is one function: outside its tests, only a model's `registration.rs`
/// implements `Model`, and only `quadcog-models` registers the built-in
/// ones; the registry names none of them.
#[test]
fn a_model_is_one_file_of_its_crate_and_one_line_of_the_list() {
    let mut implementers = Vec::new();
    for file in sources(&root().join("crates")) {
        let text = code_of(&std::fs::read_to_string(&file).expect("readable"));
        let rel = file.strip_prefix(root()).expect("under the root").to_string_lossy().replace('\\', "/");
        if text.contains("impl Model for") {
            implementers.push(rel.clone());
        }
        for built_in in ["Registry::new(Equations)", "Rapier(Assembly::"] {
            if text.contains(built_in) {
                assert!(rel.starts_with("crates/models/"), "{rel} registers a built-in model ({built_in})");
            }
        }
        if rel.starts_with("crates/registry/") {
            for name in
                ["\"equations\"", "\"compound\"", "\"welded\"", "quadcog_equations", "quadcog_multibody"]
            {
                assert!(!text.contains(name), "{rel} names a model: {name}");
            }
        }
    }
    for rel in &implementers {
        assert!(rel.ends_with("/src/registration.rs"), "{rel} implements Model: keep it in registration.rs");
    }
    // Not vacuous: both built-in models' crates were found.
    assert!(implementers.len() >= 2, "the files that implement Model: {implementers:?}");
}

/// The registry is a value: no global holds it, nothing leaks a model to
/// keep it, and no model's settings are downcast on the way to its build.
#[test]
fn the_registry_is_a_value() {
    for file in sources(&root().join("crates/registry/src")) {
        let text = code_of(&std::fs::read_to_string(&file).expect("readable"));
        for banned in ["OnceLock", "RwLock", "Mutex", "Box::leak", "downcast"] {
            assert!(!text.contains(banned), "{} holds {banned:?}", file.display());
        }
        // A `static` item (the lifetime `'static` is no global).
        let global = text.match_indices("static ").any(|(at, _)| !text[..at].ends_with('\''));
        assert!(!global, "{} holds a static", file.display());
    }
}

/// The verdict returns data: its rules and comparisons word nothing
/// (`quadcog-report`'s `words` does).
#[test]
fn the_verdict_words_nothing() {
    for file in ["verdict.rs", "compare.rs"] {
        let text = code_of(
            &std::fs::read_to_string(root().join("crates/verdict/src").join(file)).expect("readable"),
        );
        assert!(!text.contains("format!"), "crates/verdict/src/{file} words a finding");
    }
}
