//! A map that stays short and true, and docs a newcomer can walk.

use super::*;

/// ARCHITECTURE.md's length at most, in words (issue 44: a map read in
/// ten minutes; the reference pages hold the rest).
pub(crate) const MAX_MAP_WORDS: usize = 1500;

/// The backticked tokens of `text` that name a Rust file or a folder
/// (`band.rs`, `tests/traps.rs`, `claims/`).
pub(crate) fn cited_files(text: &str) -> Vec<String> {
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
/// is a test of this folder, or of the file the invariant names.
#[test]
pub(crate) fn the_map_is_short_and_names_only_what_exists() {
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
        let mut code: String = sources(&root().join("tests/architecture"))
            .iter()
            .map(|f| std::fs::read_to_string(f).expect("readable"))
            .collect();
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

/// The newcomer's path holds: the README sends a newcomer to
/// docs/tour.md, and every page of docs/ opens (the first paragraph after
/// its title) by saying what it answers, so that a reader knows at once
/// whether it is the page they need.
#[test]
pub(crate) fn every_doc_page_opens_with_what_it_answers() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let intro = readme.split("\n## ").next().unwrap_or("");
    assert!(intro.contains("docs/tour.md"), "the README's opening does not point to docs/tour.md");
    let mut pages = 0;
    for entry in std::fs::read_dir(root().join("docs")).expect("docs/").flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "md") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        let opening =
            text.lines().skip_while(|l| !l.starts_with("# ")).skip(1).find(|l| !l.trim().is_empty());
        assert!(
            opening.is_some_and(|l| l.starts_with("This page answers: ")),
            "{} opens with {opening:?}, not \"This page answers: ...\"",
            path.display()
        );
        pages += 1;
    }
    assert!(pages > 15, "{pages} pages in docs/");
}
