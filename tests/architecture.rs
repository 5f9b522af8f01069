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

/// Whether `text` holds a float literal in scientific notation (`1e-12`,
/// `2.5E3`) that is not part of a name.
fn has_scientific_literal(text: &str) -> bool {
    let bytes = text.as_bytes();
    (0..bytes.len()).any(|i| {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || matches!(bytes[i - 1], b'_' | b'.')));
        if !starts {
            return false;
        }
        let literal: String = text[i..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+' | '_'))
            .collect();
        let Some(at) = literal.find(['e', 'E']) else { return false };
        literal[at + 1..].trim_start_matches(['-', '+']).starts_with(|c: char| c.is_ascii_digit())
    })
}

/// Each assertion macro's whole invocation in `text` (`assert!(...)`,
/// `assert_relative_eq!(...)`, over as many lines as it takes), with the
/// line it starts on, comments dropped.
fn assertions(text: &str) -> Vec<(usize, String)> {
    let code: String = text
        .lines()
        .map(|l| match l.find("//") {
            Some(at) if !l[..at].contains('"') => &l[..at],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = Vec::new();
    for (at, _) in code.match_indices("assert") {
        let Some(open) = code[at..].find('(').map(|o| at + o) else { continue };
        let head = &code[at..open];
        if !head.ends_with('!') || head.contains(char::is_whitespace) {
            continue;
        }
        let mut depth = 0usize;
        let mut in_string = false;
        let mut end = code.len();
        let mut prev = ' ';
        for (i, c) in code[open..].char_indices() {
            match c {
                '"' if prev != '\\' => in_string = !in_string,
                '(' | '[' | '{' if !in_string => depth += 1,
                ')' | ']' | '}' if !in_string => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i + 1;
                        break;
                    }
                }
                _ => {}
            }
            prev = c;
        }
        let line = code[..at].matches('\n').count() + 1;
        out.push((line, code[at..end].to_owned()));
    }
    out
}

/// `text` with every string literal's contents blanked (a number in a
/// message is no tolerance).
fn without_strings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let (mut in_string, mut prev) = (false, ' ');
    for c in text.chars() {
        if c == '"' && prev != '\\' {
            in_string = !in_string;
            out.push(c);
        } else if !in_string {
            out.push(c);
        }
        prev = if prev == '\\' && c == '\\' { ' ' } else { c };
    }
    out
}

/// `text` cut at each top-level occurrence of any of `seps` (outside
/// parentheses, brackets and braces).
fn top_level_split<'a>(text: &'a str, seps: &[&str]) -> Vec<&'a str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0i32, 0usize);
    let mut i = 0;
    while i < text.len() {
        let c = text.as_bytes()[i];
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            _ => {}
        }
        if depth == 0
            && let Some(sep) = seps.iter().find(|s| text[i..].starts_with(**s))
        {
            out.push(&text[start..i]);
            i += sep.len();
            start = i;
            continue;
        }
        i += 1;
    }
    out.push(&text[start..]);
    out
}

/// `text` with everything inside parentheses, brackets and braces
/// dropped: a literal there is a call's input, not the bound.
fn outside_groups(text: &str) -> String {
    let mut depth = 0i32;
    text.chars()
        .filter(|&c| {
            match c {
                '(' | '[' | '{' => depth += 1,
                ')' | ']' | '}' => {
                    depth -= 1;
                    return false;
                }
                _ => {}
            }
            depth == 0
        })
        .collect()
}

/// A side of a comparison that is a bare bound: a scientific literal at
/// its top level and no named constant (an upper-case name) beside it
/// (`1e-12`, `0.3 - 1e-9`; not `ROUNDING * 2e-4`, not `f(1e-3)`).
fn bare_bound(side: &str) -> bool {
    let top = outside_groups(side);
    let named = top.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).any(|w| {
        w.len() > 1
            && w.starts_with(|c: char| c.is_ascii_uppercase())
            && !w.contains(|c: char| c.is_ascii_lowercase())
    });
    has_scientific_literal(&top) && !named
}

/// Whether `condition` compares anything with a bare bound
/// ([`bare_bound`]): in its clauses, and in every group within it (a
/// `matches!` guard, a closure's body).
fn compares_to_a_bare_bound(condition: &str) -> bool {
    let clauses = top_level_split(condition, &["&&", "||", ",", " if ", "=>"]);
    let here = clauses.iter().any(|clause| {
        let sides = top_level_split(clause, &["<=", ">=", "< ", "> "]);
        sides.len() == 2 && sides.iter().any(|s| bare_bound(s))
    });
    let (mut depth, mut start) = (0i32, 0usize);
    let mut inner = false;
    for (i, c) in condition.char_indices() {
        match c {
            '(' | '[' | '{' => {
                if depth == 0 {
                    start = i + 1;
                }
                depth += 1;
            }
            ')' | ']' | '}' => {
                depth -= 1;
                if depth == 0 {
                    inner |= compares_to_a_bare_bound(&condition[start..i]);
                }
            }
            _ => {}
        }
    }
    here || inner
}

/// The tolerances in `text` written as literals: a comparison in an
/// `assert!` condition (over any number of lines) with a bare bound on
/// either side ([`bare_bound`]), an approx macro's `epsilon =` or
/// `max_relative =` a literal, and a `let` of a tolerance's name (`tol`,
/// `eps`, `slack` among its words) to a literal.
fn literal_tolerances(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_assertion = vec![false; text.lines().count() + 1];
    for (line, call) in assertions(text) {
        for l in line..=line + call.matches('\n').count() {
            in_assertion[l - 1] = true;
        }
        let call = without_strings(&call);
        let args = &call[call.find('(').map_or(0, |o| o + 1)..call.len().saturating_sub(1)];
        let arguments = top_level_split(args, &[","]);
        let mut found = false;
        if call.starts_with("assert!") || call.starts_with("debug_assert!") {
            found |= compares_to_a_bare_bound(arguments[0]);
        }
        for argument in &arguments {
            if let Some((key, value)) = argument.split_once('=') {
                let key = key.trim();
                found |= ["epsilon", "max_relative", "ulps"].contains(&key) && bare_bound(value);
            }
        }
        if found {
            out.push(format!("line {line}: {}", call.split_whitespace().collect::<Vec<_>>().join(" ")));
        }
    }
    for (i, l) in text.lines().enumerate() {
        let code = l.trim_start();
        if code.starts_with("//") || in_assertion[i] {
            continue;
        }
        // A test's expectation decided by a literal bound (`if m >= 0.3 - 1e-9 {`).
        if let Some(at) = code.find("if ") {
            let condition = code[at + 3..].split(" {").next().unwrap_or("");
            if compares_to_a_bare_bound(&without_strings(condition)) {
                out.push(format!("line {}: {code}", i + 1));
                continue;
            }
        }
        let Some(rest) = code.strip_prefix("let ") else { continue };
        let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let words: Vec<String> = name.to_lowercase().split('_').map(str::to_owned).collect();
        let is_tolerance =
            words.iter().any(|w| ["tol", "tolerance", "eps", "epsilon", "slack"].contains(&w.as_str()));
        let value = rest.split_once('=').map_or("", |(_, v)| v);
        if is_tolerance && bare_bound(value.trim_end_matches(';')) {
            out.push(format!("line {}: {code}", i + 1));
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
        // (its lines blanked before it, so that a line number is the file's).
        let test_code = match text.find("#[cfg(test)]") {
            _ if is_test_module(&file) => text.clone(),
            Some(at) if is_src => "\n".repeat(text[..at].matches('\n').count()) + &text[at..],
            None if is_src => String::new(),
            _ => text.clone(),
        };
        for p in literal_tolerances(&test_code) {
            problems.push(format!("{}: {p}", file.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "literal tolerances (name them, and say where the number comes from):\n{}",
        problems.join("\n")
    );
    // The check is not vacuous: one line, many lines, an expression, an
    // approx macro's epsilon, a local tolerance; a named one is none, nor
    // a literal in the message or a test's input.
    for literal in [
        "    assert!((a - b).abs() < 1e-12, \"{a}\");",
        "    assert!(\n        (a - b).abs()\n            < 1e-12,\n        \"{a}\"\n    );",
        "    assert!(ratio <= 0.3 - 1e-9);",
        "    assert_relative_eq!(a, b, epsilon = 1e-9);",
        "    let tol = 1e-7;",
        "    let expected = if m >= 0.3 - 1e-9 { Class::Diverged } else { Class::Stable };",
        "    assert!(matches!(f, Finding::Diverged { t } if (t - 1.5).abs() < 5e-4), \"{f:?}\");",
    ] {
        assert_eq!(literal_tolerances(literal).len(), 1, "{literal}");
    }
    for named in [
        "    assert!((a - b).abs() < ROUNDING);",
        "    assert!((a - b).abs() < ROUNDING, \"off by more than 1e-12: {a}\");",
        "    let dt = 1e-3;\n    assert!(run(dt).is_ok());",
        "    assert_relative_eq!(a, b, epsilon = ROUNDING);",
    ] {
        assert!(literal_tolerances(named).is_empty(), "{named}");
    }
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
    code_before_tests(text)
}

/// Whether `file` is a test module of its own (`tests.rs`, the file of a
/// `#[cfg(test)] mod tests;`): all of it is test code.
fn is_test_module(file: &Path) -> bool {
    file.file_name().is_some_and(|n| n == "tests.rs") && file.components().any(|c| c.as_os_str() == "src")
}

/// The library code of `file`: none for a test module of its own, else
/// [`code_of`] its text.
fn code_of_file(file: &Path) -> String {
    if is_test_module(file) {
        return String::new();
    }
    code_of(&std::fs::read_to_string(file).expect("readable"))
}

/// What comes before a file's test module, without comment lines.
fn code_before_tests(text: &str) -> String {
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

/// The first path segments after each `crate::` in `text`: `crate::a::X`
/// gives `a`, `crate::X` gives `X`, and a group `crate::{a::X, Y}` gives
/// `a` and `Y` (nested groups within it as their first segments).
fn crate_paths(text: &str) -> Vec<String> {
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
fn reexports(root: &str) -> BTreeMap<String, String> {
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
fn named_modules(text: &str, reexported: &BTreeMap<String, String>) -> BTreeMap<String, ()> {
    crate_paths(text)
        .into_iter()
        .map(|first| reexported.get(&first).cloned().unwrap_or(first))
        .map(|m| (m, ()))
        .collect()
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
fn module_edges(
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

/// Every library and binary source of the workspace's crates, with its
/// path relative to the root and its code ([`code_of`]).
fn crate_code() -> Vec<(String, String)> {
    sources(&root().join("crates"))
        .into_iter()
        .filter(|f| f.components().any(|c| c.as_os_str() == "src"))
        .map(|f| {
            let rel = f.strip_prefix(root()).expect("under the root").to_string_lossy().replace('\\', "/");
            (rel, code_of_file(&f))
        })
        .collect()
}

/// What in `code` keeps a registry, a model or its settings out of sight
/// of the values that hold them: a thread-local, a leak, `dyn Any` (but a
/// panic's payload, `dyn Any + Send`), a downcast (but of a panic's
/// payload to its `String` or `&str`).
fn hidden_state(code: &str) -> Vec<&'static str> {
    let code = code.replace("dyn std::any::Any + Send", "").replace("dyn Any + Send", "");
    let code = code.as_str();
    let mut found: Vec<&'static str> =
        ["thread_local!", "Box::leak", ".leak()", "dyn Any", "dyn std::any::Any"]
            .into_iter()
            .filter(|b| code.contains(b))
            .collect();
    let panic_payload = |at: usize| {
        let rest = &code[at..];
        rest.starts_with("downcast_ref::<String>") || rest.starts_with("downcast_ref::<&str>")
    };
    if code.match_indices("downcast").any(|(at, _)| !panic_payload(at)) {
        found.push("downcast");
    }
    found
}

/// The registry is a value: no crate hides a model, its name or its
/// settings in a thread-local, a leak or an `Any`.
#[test]
fn the_registry_is_a_value() {
    let problems: Vec<String> = crate_code()
        .iter()
        .flat_map(|(rel, code)| hidden_state(code).into_iter().map(move |b| format!("{rel}: {b}")))
        .collect();
    assert!(problems.is_empty(), "hidden state:\n{}", problems.join("\n"));
    // Not vacuous.
    assert_eq!(hidden_state("thread_local! { static R: RefCell<u8> }"), ["thread_local!"]);
    assert_eq!(hidden_state("let n: &'static str = Box::leak(s.into_boxed_str());"), ["Box::leak"]);
    assert_eq!(
        hidden_state("fn settings(&self) -> &dyn Any; x.downcast_ref::<Opts>()"),
        ["dyn Any", "downcast"]
    );
    let panic_payload =
        "fn f(p: &(dyn std::any::Any + Send)) { p.downcast_ref::<String>().or(p.downcast_ref::<&str>()) }";
    assert!(hidden_state(panic_payload).is_empty());
}

/// The `static` items of `code` (not the lifetime `'static`).
fn statics(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (at, _) in code.match_indices("static ") {
        let before = &code[..at];
        if before.ends_with('\'') || before.ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let rest = code[at + 7..].trim_start().trim_start_matches("mut ").trim_start();
        let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let typed = rest[name.len()..].trim_start().starts_with(':');
        if !name.is_empty() && typed {
            out.push(name);
        }
    }
    out
}

/// The globals ARCHITECTURE.md's "Process-wide state" names, each with
/// the file it is in: in each list item, every `NAME` before a
/// `` (`path`) `` is of that path.
fn named_globals(map: &str) -> BTreeMap<(String, String), ()> {
    let section =
        map.split("## Process-wide state").nth(1).and_then(|s| s.split("\n## ").next()).unwrap_or("");
    let mut out = BTreeMap::new();
    for item in section.split("\n- ").skip(1) {
        let item = item.split("):").next().unwrap_or("").replace('\n', " ");
        let mut pending: Vec<String> = Vec::new();
        for token in item.split('`').skip(1).step_by(2) {
            if token.starts_with("crates/") {
                out.extend(pending.drain(..).map(|name| ((token.to_owned(), name), ())));
            } else {
                pending.push(token.to_owned());
            }
        }
    }
    out
}

/// Every `static` of every crate is one ARCHITECTURE.md names, in its
/// file, and the map names no other: process-wide state is a choice said
/// where the map is, never a convenience.
#[test]
fn every_global_is_one_this_map_names() {
    let found: BTreeMap<(String, String), ()> = crate_code()
        .iter()
        .flat_map(|(rel, code)| statics(code).into_iter().map(move |name| ((rel.clone(), name), ())))
        .collect();
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let named = named_globals(&map);
    let unnamed: Vec<_> = found.keys().filter(|k| !named.contains_key(*k)).collect();
    let stale: Vec<_> = named.keys().filter(|k| !found.contains_key(*k)).collect();
    assert!(unnamed.is_empty(), "globals ARCHITECTURE.md does not name: {unnamed:?}");
    assert!(stale.is_empty(), "globals ARCHITECTURE.md names that are not there: {stale:?}");
    // Not vacuous.
    assert_eq!(statics("pub static MAX: OnceLock<f64> = OnceLock::new(); fn f(s: &'static str) {}"), ["MAX"]);
    assert!(statics("const A: &'static str = \"x\"; T: 'static + Send").is_empty());
    let item = "## Process-wide state\n\n- `A`, `B` (`crates/x/src/a.rs`), `C`\n  (`crates/y/src/c.rs`): why.\n\n## Next";
    assert_eq!(
        named_globals(item).into_keys().collect::<Vec<_>>(),
        [("crates/x/src/a.rs", "A"), ("crates/x/src/a.rs", "B"), ("crates/y/src/c.rs", "C")]
            .map(|(f, n)| (f.to_owned(), n.to_owned()))
    );
}

/// The verdict returns data: its rules and comparisons word nothing
/// (`quadcog-report`'s `words` does).
#[test]
fn the_verdict_words_nothing() {
    let src = root().join("crates/verdict/src");
    let mut files = sources(&src.join("verdict"));
    files.retain(|f| !f.ends_with("tests.rs"));
    files.push(src.join("compare.rs"));
    // Not vacuous: the rules' folder holds its files.
    assert!(files.len() > 5, "{files:?}");
    for file in files {
        let text = code_of_file(&file);
        assert!(!text.contains("format!"), "{} words a finding", file.display());
    }
}

/// ARCHITECTURE.md's length at most, in words (issue 44: a map read in
/// ten minutes; the reference pages hold the rest).
const MAX_MAP_WORDS: usize = 1500;

/// The backticked tokens of `text` that name a Rust file or a folder
/// (`band.rs`, `tests/traps.rs`, `claims/`).
fn cited_files(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|t| !t.contains(' ') && !t.contains("::") && (t.ends_with(".rs") || t.ends_with('/')))
        .map(str::to_owned)
        .collect()
}

/// The map stays short and true where it can be read against the tree:
/// at most [`MAX_MAP_WORDS`] words; every file a crate's section names is
/// one of that crate (or of the repository); every test an invariant names
/// is a test of this file, or of the file the invariant names.
#[test]
fn the_map_is_short_and_names_only_what_exists() {
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let words = map.split_whitespace().count();
    assert!(words <= MAX_MAP_WORDS, "ARCHITECTURE.md has {words} words, more than {MAX_MAP_WORDS}");
    let mut missing = Vec::new();
    let mut files = 0;
    for section in map.split("\n### `").skip(1) {
        let folder = section.split('`').next().unwrap_or("");
        let body = section.split_once('\n').map_or("", |(_, b)| b);
        let body = body.split("\n## ").next().unwrap_or(body);
        for file in cited_files(body) {
            let found = [root().join(folder).join("src"), root().join(folder), root()].iter().any(|base| {
                base.join(&file).exists() || sources(&base.join("src")).iter().any(|f| f.ends_with(&file))
            });
            if found {
                files += 1;
            } else {
                missing.push(format!("{folder}: {file}"));
            }
        }
    }
    let invariants = map.split("## Invariants").nth(1).expect("an Invariants section");
    let mut tests = 0;
    for item in invariants.split("\n- ").skip(1) {
        let mut code = std::fs::read_to_string(root().join("tests/architecture.rs")).expect("this file");
        for other in item.split('`').skip(1).step_by(2).filter(|t| t.ends_with(".rs")) {
            code.push_str(&std::fs::read_to_string(root().join(other)).unwrap_or_default());
        }
        let names = item.split('`').skip(1).step_by(2).map(|t| t.rsplit("::").next().unwrap_or(t));
        for name in names.filter(|t| t.matches('_').count() >= 3 && !t.contains('.')) {
            if code.contains(&format!("fn {name}(")) {
                tests += 1;
            } else {
                missing.push(format!("invariant test {name}"));
            }
        }
    }
    assert!(missing.is_empty(), "ARCHITECTURE.md names what is not there: {missing:?}");
    // Not vacuous: the map cites files and tests.
    assert!(files > 30 && tests > 10, "{files} files, {tests} tests");
    assert_eq!(cited_files("a `band.rs`, `claims/`, `a::b.rs` and `x y.rs`"), ["band.rs", "claims/"]);
}
