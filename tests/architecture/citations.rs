//! No citation of a file a clone does not have.

use super::*;

/// Every file of the repository that a person reads: sources, manifests,
/// docs, fixtures, scripts, deployment files (not the build's output, not
/// git's).
pub(crate) fn repository_files(dir: &Path, out: &mut Vec<PathBuf>) {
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
pub(crate) fn nothing_cites_a_file_a_clone_does_not_have() {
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

/// The folders a repository path starts with.
const REPOSITORY_FOLDERS: [&str; 8] =
    ["crates/", "tests/", "docs/", "scripts/", "fixtures/", "deploy/", "engines/", "src/"];

/// The repository paths `text` cites: words that start with one of
/// [`REPOSITORY_FOLDERS`] and end in a file's extension, patterns and
/// placeholders (`*`, `<name>`, `NAME`, `ID`, `...`) left out.
pub(crate) fn cited_paths(text: &str) -> Vec<String> {
    text.split(|c: char| c.is_whitespace() || "`()[],;:'\"".contains(c))
        .map(|w| w.trim_end_matches(['.', '!', '?']))
        .filter(|w| REPOSITORY_FOLDERS.iter().any(|f| w.starts_with(f)))
        .filter(|w| {
            [".rs", ".md", ".toml", ".py", ".sh", ".yaml", ".xml", ".urdf", ".csv"]
                .iter()
                .any(|e| w.ends_with(e))
        })
        .filter(|w| !w.contains(['*', '<', '{', '$']) && !w.contains("..."))
        // A placeholder in capitals (`NAME`, `ID`): no file is named so.
        .filter(|w| !w.as_bytes().windows(2).any(|p| p.iter().all(u8::is_ascii_uppercase)))
        .map(str::to_owned)
        .collect()
}

/// The map stays true when files move: every repository path that the
/// README, ARCHITECTURE.md or a page of docs/ cites is a file of the
/// repository (from its root, or a crate's own `src/` or `tests/`).
#[test]
pub(crate) fn every_path_the_docs_cite_exists() {
    let mut pages = vec![root().join("README.md"), root().join("ARCHITECTURE.md")];
    pages.extend(
        std::fs::read_dir(root().join("docs"))
            .expect("docs/")
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    let mut missing = Vec::new();
    let mut cited = 0;
    for page in &pages {
        let text = std::fs::read_to_string(page).expect("readable");
        for (n, line) in text.lines().enumerate() {
            for path in cited_paths(line) {
                cited += 1;
                // `src/...` and `tests/...` may be a crate's own (the page
                // says which crate).
                let in_a_crate = (path.starts_with("src/") || path.starts_with("tests/"))
                    && std::fs::read_dir(root().join("crates"))
                        .expect("crates/")
                        .flatten()
                        .any(|c| c.path().join(&path).exists());
                if !root().join(&path).exists() && !in_a_crate {
                    missing.push(format!("{}:{}: {path}", page.display(), n + 1));
                }
            }
        }
    }
    assert!(missing.is_empty(), "the docs cite files that are not there:\n{}", missing.join("\n"));
    assert!(cited > 100, "only {cited} citations found");
    assert_eq!(
        cited_paths(
            "see `crates/cli/tests/fuzz.rs`, docs/model.md. and fixtures/scenarios/*.toml, engines/<name>/engine.toml or docs/NAME.md"
        ),
        ["crates/cli/tests/fuzz.rs", "docs/model.md"]
    );
}
