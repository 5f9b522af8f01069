pub use quadcog_input::fixtures_dir;

/// Names of the shipped scenarios (`fixtures/scenarios/*.toml`), sorted.
pub fn shipped_names() -> Vec<String> {
    let dir = fixtures_dir().join("scenarios");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    names
}
