//! No module circle, one front door, a core that knows no model, a model one file.

use super::*;

/// A library file's code: what comes before its test module, without
/// comment lines (a doc link is no dependency).
pub(crate) fn code_of(text: &str) -> String {
    code_before_tests(text)
}

/// Whether `file` is a test module of its own (`tests.rs`, the file of a
/// `#[cfg(test)] mod tests;`): all of it is test code.
pub(crate) fn is_test_module(file: &Path) -> bool {
    file.file_name().is_some_and(|n| n == "tests.rs") && file.components().any(|c| c.as_os_str() == "src")
}

/// The library code of `file`: none for a test module of its own, else
/// [`code_of`] its text.
pub(crate) fn code_of_file(file: &Path) -> String {
    if is_test_module(file) {
        return String::new();
    }
    code_of(&std::fs::read_to_string(file).expect("readable"))
}

/// What comes before a file's test module, without comment lines.
pub(crate) fn code_before_tests(text: &str) -> String {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    code.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// The module of `file` within `src` (a file's top-level module: `cmd/run.rs`
/// is `cmd`), `None` for the crate root.
pub(crate) fn module_of(src: &Path, file: &Path) -> Option<String> {
    let first = file.strip_prefix(src).ok()?.components().next()?.as_os_str().to_string_lossy().into_owned();
    let name = first.trim_end_matches(".rs").to_owned();
    (!["lib", "main"].contains(&name.as_str())).then_some(name)
}

/// The first path segments after each `crate::` in `text`: `crate::a::X`
/// gives `a`, `crate::X` gives `X`, and a group `crate::{a::X, Y}` gives
/// `a` and `Y` (nested groups within it as their first segments).
pub(crate) fn crate_paths(text: &str) -> Vec<String> {
    let ident =
        |s: &str| -> String { s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect() };
    let mut out = Vec::new();
    for (at, _) in text.match_indices("crate::") {
        let rest = &text[at + 7..];
        if let Some(group) = rest.strip_prefix('{') {
            // The group's top-level entries, up to its closing brace.
            let (mut depth, mut start) = (0usize, 0usize);
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        out.push(ident(group[start..i].trim()));
                        break;
                    }
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(ident(group[start..i].trim()));
                        start = i + 1;
                    }
                    _ => {}
                }
            }
        } else {
            out.push(ident(rest));
        }
    }
    out.retain(|n| !n.is_empty());
    out
}

/// The items the crate root `root` re-exports, each with the module it
/// comes from: `pub use change::{PayloadChange, ...};` maps `PayloadChange`
/// to `change`, so that `crate::PayloadChange` is a use of `change`.
pub(crate) fn reexports(root: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for statement in root.split(';') {
        let Some(at) = statement.find("pub use ") else { continue };
        let path = statement[at + 8..].trim();
        let Some((module, items)) = path.split_once("::") else { continue };
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            // `a::B as C` re-exports C; `b::C` re-exports C.
            let item = item.trim();
            let name = item.rsplit(" as ").next().unwrap_or(item).rsplit("::").next().unwrap_or(item).trim();
            if !name.is_empty() && name != "*" {
                out.insert(name.to_owned(), module.trim().to_owned());
            }
        }
    }
    out
}

/// The crate's modules that `text` names by `crate::`: directly
/// (`crate::mass::X`) or through an item the root re-exports from one
/// (`crate::PayloadChange`).
pub(crate) fn named_modules(text: &str, reexported: &BTreeMap<String, String>) -> BTreeMap<String, ()> {
    crate_paths(text)
        .into_iter()
        .map(|first| reexported.get(&first).cloned().unwrap_or(first))
        .map(|m| (m, ()))
        .collect()
}

/// A circle among `edges` (module -> the modules it names), if any.
pub(crate) fn circle(edges: &BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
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
pub(crate) fn no_module_circle_inside_any_crate() {
    let mut problems = Vec::new();
    for (name, (dir, _)) in manifests() {
        let src = dir.join("src");
        let files: Vec<(PathBuf, String)> = sources(&src)
            .into_iter()
            .map(|f| {
                let text = std::fs::read_to_string(&f).expect("readable");
                (f, text)
            })
            .collect();
        let root_text = files
            .iter()
            .filter(|(f, _)| module_of(&src, f).is_none())
            .map(|(_, t)| code_of(t))
            .collect::<Vec<_>>()
            .join("\n");
        let edges = module_edges(&src, &files, &reexports(&root_text));
        if let Some(c) = circle(&edges) {
            problems.push(format!("{name}: {}", c.join(" -> ")));
        }
    }
    assert!(problems.is_empty(), "module circles:\n{}", problems.join("\n"));
    // The check is not vacuous: a circle through a root re-export, and one
    // through a group import, are seen.
    let files = |a: &str, b: &str| {
        vec![(PathBuf::from("src/a.rs"), a.to_owned()), (PathBuf::from("src/b.rs"), b.to_owned())]
    };
    let through_root = reexports("pub use b::{Thing, Other};");
    let edges =
        module_edges(Path::new("src"), &files("use crate::Thing;", "use crate::a::X;"), &through_root);
    assert!(circle(&edges).is_some(), "{edges:?}");
    let grouped = module_edges(
        Path::new("src"),
        &files("use crate::{b::Y, c};", "fn f() -> crate::a::X { todo!() }"),
        &BTreeMap::new(),
    );
    assert!(circle(&grouped).is_some(), "{grouped:?}");
    let layered =
        module_edges(Path::new("src"), &files("use crate::b::Y;", "use crate::Thing;"), &BTreeMap::new());
    assert!(circle(&layered).is_none(), "{layered:?}");
}

/// Each module of the crate whose sources are `files` (under `src`) with
/// the crate's modules it names, itself and the root left out.
pub(crate) fn module_edges(
    src: &Path,
    files: &[(PathBuf, String)],
    reexported: &BTreeMap<String, String>,
) -> BTreeMap<String, Vec<String>> {
    let mut edges: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (file, text) in files.iter().filter(|(f, _)| !is_test_module(f)) {
        let Some(module) = module_of(src, file) else { continue };
        let named = named_modules(&code_of(text), reexported);
        edges.entry(module.clone()).or_default().extend(named.into_keys().filter(|m| *m != module));
    }
    // Only the crate's own modules (an item of the root itself is none).
    let modules: Vec<String> = edges.keys().cloned().collect();
    for deps in edges.values_mut() {
        deps.retain(|d| modules.contains(d));
    }
    edges
}

/// The crates split by concept.
pub(crate) const CONCEPT_CRATES: [&str; 3] = ["registry", "scenario", "verdict"];

/// The crates split by concept have one front door: their modules are
/// private and their root re-exports each public item once, so every item
/// has one public path.
#[test]
pub(crate) fn the_concept_crates_have_one_front_door() {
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
pub(crate) fn the_scenario_the_loop_and_the_verdict_know_no_model() {
    let manifests = manifests();
    for krate in ["quadcog-scenario", "quadcog-harness", "quadcog-verdict", "quadcog-flights"] {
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
pub(crate) fn a_model_is_one_file_of_its_crate_and_one_line_of_the_list() {
    let mut implementers = Vec::new();
    for file in sources(&root().join("crates")) {
        let text = code_of_file(&file);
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

/// The longest a source file may be, in lines (issue 44: a file a person
/// holds in mind; a concept larger is a folder of files).
const MAX_FILE_LINES: usize = 800;

/// The longest a function may be, in lines from its `fn` to its closing
/// brace (issue 44: a function that does one job).
const MAX_FN_LINES: usize = 100;

/// Each function of `text` that is longer than `most` lines: its name and
/// length. A function runs from its `fn` line to the first line after it
/// that is its indentation and `}`.
pub(crate) fn long_functions(text: &str, most: usize) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let body = line.trim_start();
        let indent = &line[..line.len() - body.len()];
        let signature = ["pub(crate) ", "pub(super) ", "pub ", "const ", "async ", "unsafe "]
            .iter()
            .fold(body, |b, p| b.strip_prefix(p).unwrap_or(b));
        let Some(name) = signature.strip_prefix("fn ") else { continue };
        let name: String = name.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let close = format!("{indent}}}");
        if let Some(end) = lines[i..].iter().position(|l| *l == close)
            && end + 1 > most
        {
            out.push((name, end + 1));
        }
    }
    out
}

/// No source file (library, binary, test, bench) over [`MAX_FILE_LINES`]
/// lines and no function over [`MAX_FN_LINES`].
#[test]
fn no_file_over_800_lines_and_no_function_over_100() {
    let mut files: Vec<PathBuf> = sources(&root().join("tests"));
    files.extend(sources(&root().join("src")));
    for entry in std::fs::read_dir(root().join("crates")).expect("crates/").flatten() {
        files.extend(sources(&entry.path()));
    }
    assert!(files.len() > 150, "{} files", files.len());
    let mut problems = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("readable");
        let lines = text.lines().count();
        if lines > MAX_FILE_LINES {
            problems.push(format!("{}: {lines} lines", file.display()));
        }
        for (name, length) in long_functions(&text, MAX_FN_LINES) {
            problems.push(format!("{}: fn {name}: {length} lines", file.display()));
        }
    }
    assert!(problems.is_empty(), "over the limits:\n{}", problems.join("\n"));
    // Not vacuous: a long function is seen, a short one is not.
    let long = format!("    pub fn f() {{\n{}    }}\n", "        x();\n".repeat(MAX_FN_LINES));
    assert_eq!(long_functions(&long, MAX_FN_LINES), [("f".to_owned(), MAX_FN_LINES + 2)]);
    assert!(long_functions("fn g() {\n}\n", MAX_FN_LINES).is_empty());
}
