//! A registry that is a value, every global one the map names, a verdict that words nothing.

use super::*;

/// Every library and binary source of the workspace's crates, with its
/// path relative to the root and its code ([`code_of`]).
pub(crate) fn crate_code() -> Vec<(String, String)> {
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
pub(crate) fn hidden_state(code: &str) -> Vec<&'static str> {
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
pub(crate) fn the_registry_is_a_value() {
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
pub(crate) fn statics(code: &str) -> Vec<String> {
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
pub(crate) fn named_globals(map: &str) -> BTreeMap<(String, String), ()> {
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
pub(crate) fn every_global_is_one_this_map_names() {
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
pub(crate) fn the_verdict_words_nothing() {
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

/// What the verdict and the campaigns compute, by the functions that
/// compute it: the report calls none of them (it words and draws results
/// it is given).
const COMPUTING: [&str; 9] = [
    "channel_diffs(",
    "judge(",
    "judge_lookup(",
    "run_study(",
    "run_plan(",
    "simulate(",
    "clopper_pearson(",
    "richardson_of_order(",
    "Convergence::new(",
];

/// The report computes no result: no function of [`COMPUTING`] is called
/// in `quadcog-report`'s library code.
#[test]
pub(crate) fn the_report_computes_nothing() {
    let code = crate_code();
    let report: Vec<&(String, String)> =
        code.iter().filter(|(rel, _)| rel.starts_with("crates/report/src")).collect();
    assert!(report.len() > 5, "{} report files", report.len());
    let mut found = Vec::new();
    for (rel, text) in report {
        for call in COMPUTING {
            if text.contains(call) {
                found.push(format!("{rel} calls {call}"));
            }
        }
    }
    assert!(found.is_empty(), "the report computes: {found:?}");
    // Not vacuous: each is a function the lower crates define.
    for call in COMPUTING {
        let name = call.trim_end_matches('(').rsplit("::").next().unwrap_or(call);
        assert!(code.iter().any(|(_, t)| t.contains(&format!("fn {name}"))), "no fn {name}");
    }
}
