//! The command line fuzzed (docs/robustness.md): the shipped scenario,
//! vehicle, URDF, MJCF file and a shard part, each mutated the ways files get broken
//! (truncated, bytes flipped, lines duplicated, reordered or dropped,
//! numbers made huge, tiny, non-finite or of another type, elements nested
//! deep), then handed to the command that reads it: `run` (a scenario
//! shortened to 20 ticks), `inspect` (a vehicle), `import` (a URDF, an MJCF file),
//! `merge` (a shard). For every case: exit 0 or 2, never a panic; on exit
//! 2 one line of standard error; nothing written outside the case's
//! output folder, no temporary file and no lock left anywhere.
//!
//! `QUADCOG_FUZZ_SCALE=100` draws a hundred times the cases (the longer
//! campaign of docs/robustness.md).

use std::path::{Path, PathBuf};
use std::process::Command;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngSeed, TestRunner};

/// Cases per input kind at scale 1: 5,000 cases of a few milliseconds
/// each (a process, a load and at most 20 ticks) on two threads take
/// about 15 s.
const CASES: u32 = 1000;
/// The seed: the same cases on every run.
const SEED: u64 = 0x0bad_f11e;
/// Ticks a fuzzed scenario flies: its duration is set to this many
/// periods before it is mutated.
const TICKS: u32 = 20;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

/// The values a number is replaced with.
const REPLACEMENTS: [&str; 12] = [
    "nan",
    "inf",
    "-1e308",
    "1e308",
    "1e300",
    "-0.0",
    "1e-320",
    "\"x\"",
    "[]",
    "{}",
    "true",
    "18446744073709551615",
];

#[derive(Debug, Clone)]
enum Mutation {
    Truncate { at: usize },
    FlipBit { at: usize, bit: u8 },
    DuplicateLine { line: usize },
    SwapLines { a: usize, b: usize },
    DropLine { line: usize },
    ReplaceNumber { which: usize, with: usize },
    Nest { at: usize, depth: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Mutation::FlipBit { at, bit }),
        any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        any::<usize>().prop_map(|line| Mutation::DropLine { line }),
        (any::<usize>(), 0..REPLACEMENTS.len())
            .prop_map(|(which, with)| Mutation::ReplaceNumber { which, with }),
        (any::<usize>(), prop_oneof![Just(3usize), Just(200), Just(20_000)])
            .prop_map(|(at, depth)| Mutation::Nest { at, depth }),
    ]
}

/// `text` mutated; `open` and `close` are the nesting of its format.
fn apply(text: &str, m: &Mutation, (open, close): (&str, &str)) -> Vec<u8> {
    // An earlier mutation may have left nothing to work on.
    if text.is_empty() {
        return Vec::new();
    }
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let join = |ls: Vec<&str>| ls.concat().into_bytes();
    match *m {
        Mutation::Truncate { at } => text.as_bytes()[..at % text.len()].to_vec(),
        Mutation::FlipBit { at, bit } => {
            let mut b = text.as_bytes().to_vec();
            let at = at % b.len();
            b[at] ^= 1 << bit;
            b
        }
        Mutation::DuplicateLine { line } => {
            let k = line % lines.len();
            let mut ls = lines.clone();
            ls.insert(k, lines[k]);
            join(ls)
        }
        Mutation::SwapLines { a, b } => {
            let mut ls = lines.clone();
            ls.swap(a % lines.len(), b % lines.len());
            join(ls)
        }
        Mutation::DropLine { line } => {
            let mut ls = lines.clone();
            ls.remove(line % lines.len());
            join(ls)
        }
        Mutation::ReplaceNumber { which, with } => {
            let n = quadcog_testkit::number_spans(text);
            if n.is_empty() {
                return text.as_bytes().to_vec();
            }
            let (s, e) = n[which % n.len()];
            format!("{}{}{}", &text[..s], REPLACEMENTS[with], &text[e..]).into_bytes()
        }
        Mutation::Nest { at, depth } => {
            // At a line's start: the nesting stands where an element or a
            // value could.
            let k = at % lines.len();
            let mut ls: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            ls.insert(k, format!("{}{}\n", open.repeat(depth), close.repeat(depth)));
            ls.concat().into_bytes()
        }
    }
}

/// Every path under `dir`.
fn tree(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        out.push(p.clone());
        if p.is_dir() {
            out.extend(tree(&p));
        }
    }
    out.sort();
    out
}

/// One input kind: the file mutated, where it goes in the case's folder,
/// and the command that reads it.
struct Kind {
    name: &'static str,
    text: String,
    nesting: (&'static str, &'static str),
    /// The input's path inside `in/` (for `merge`, a folder's file).
    file: &'static str,
    /// Files beside the input that it needs, copied unmutated.
    beside: Vec<(&'static str, String)>,
    /// The command, given `in/<file>`, `in/` and `out`.
    args: fn(&Path, &Path, &Path) -> Vec<String>,
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_owned()
}

fn kinds(shard: String) -> Vec<Kind> {
    let f = fixtures();
    let read = |p: &str| std::fs::read_to_string(f.join(p)).unwrap();
    let scenario = read("scenarios/paper-payload-0.2kg.toml")
        .replace("vehicle = \"../vehicles/paper.toml\"", "vehicle = \"paper.toml\"");
    let scenario = format!("duration = {}\n{}", f64::from(TICKS) * 1e-3, drop_duration(&scenario));
    vec![
        Kind {
            name: "scenario",
            text: scenario,
            nesting: ("x = [", "]"),
            file: "s.toml",
            beside: vec![("paper.toml", read("vehicles/paper.toml"))],
            args: |file, _, out| {
                ["run", &s(file), "--model", "equations", "--out", &s(out)].map(str::to_owned).to_vec()
            },
        },
        Kind {
            name: "vehicle",
            text: read("vehicles/paper.toml"),
            nesting: ("y = [", "]"),
            file: "v.toml",
            beside: vec![],
            args: |file, _, _| ["inspect", &s(file)].map(str::to_owned).to_vec(),
        },
        Kind {
            name: "urdf",
            text: read("urdf/crazyflie2-plus.urdf"),
            nesting: ("<link name=\"n\">", "</link>"),
            file: "q.urdf",
            beside: vec![("like.toml", read("vehicles/crazyflie2-plus.toml"))],
            args: |file, dir, out| {
                let (like, v) = (dir.join("like.toml"), out.join("v.toml"));
                let rotors = "prop_front,prop_right,prop_rear,prop_left";
                ["import", &s(file), "--like", &s(&like), "--rotors", rotors, "--out", &s(&v)]
                    .map(str::to_owned)
                    .to_vec()
            },
        },
        Kind {
            name: "mjcf",
            text: read("mjcf/x4-published.xml"),
            nesting: ("<body name=\"n\">", "</body>"),
            file: "q.xml",
            beside: vec![],
            args: |file, _, out| {
                ["import", &s(file), "--out", &s(&out.join("v.toml"))].map(str::to_owned).to_vec()
            },
        },
        Kind {
            name: "shard",
            text: shard,
            nesting: ("[", "]"),
            file: "sweep-shard-0-of-1.json",
            beside: vec![],
            args: |_, dir, out| ["merge", &s(dir), "--out", &s(out)].map(str::to_owned).to_vec(),
        },
    ]
}

fn drop_duration(text: &str) -> String {
    text.lines().filter(|l| !l.starts_with("duration")).collect::<Vec<_>>().join("\n") + "\n"
}

/// Runs one case in `case/`: `in/` holds the input, `out/` is the output.
/// `Ok(true)` when the command accepted the input (exit 0).
fn one_case(kind: &Kind, bytes: &[u8], case: &Path) -> Result<bool, String> {
    let _ = std::fs::remove_dir_all(case);
    let (input, out) = (case.join("in"), case.join("out"));
    std::fs::create_dir_all(&input).unwrap();
    std::fs::write(input.join(kind.file), bytes).unwrap();
    for (name, text) in &kind.beside {
        std::fs::write(input.join(name), text).unwrap();
    }
    let inputs_before = tree(&input);
    let o = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args((kind.args)(&input.join(kind.file), &input, &out))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let accepted = match o.status.code() {
        Some(0) => true,
        Some(2) if err.trim_end().lines().count() == 1 => false,
        Some(2) => return Err(format!("exit 2 with {} lines: {err}", err.lines().count())),
        other => return Err(format!("exit {other:?}: {err}")),
    };
    // Nothing but in/ and out/ (if written); the inputs as they were; no
    // temporary file or lock anywhere.
    let all = tree(case);
    for p in &all {
        let name = p.file_name().unwrap().to_string_lossy();
        if name.contains(".tmp-") || name == ".quadcog-lock" {
            return Err(format!("{} left behind", p.display()));
        }
        if !(p.starts_with(&input) || p.starts_with(&out)) {
            return Err(format!("{} written outside out/", p.display()));
        }
    }
    if tree(&input) != inputs_before {
        return Err(format!("the inputs changed: {:?}", tree(&input)));
    }
    Ok(accepted)
}

#[test]
fn the_command_line_takes_any_mutated_input_to_a_result_or_one_line() {
    let scale: u32 = std::env::var("QUADCOG_FUZZ_SCALE").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let root = std::env::temp_dir().join(format!("quadcog-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    // A shard part to mutate: a one-cell sweep's.
    let seed_out = root.join("seed");
    let o = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(["sweep", "--mass", "0.2", "--x", "0", "--z", "-0.15", "--shard", "0/1"])
        .args(["--out", &s(&seed_out)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shard = std::fs::read_to_string(seed_out.join("sweep-shard-0-of-1.json")).unwrap();
    let kinds = kinds(shard);
    let mut findings = Vec::new();
    let mut counts = Vec::new();
    for (k, kind) in kinds.iter().enumerate() {
        let cases = CASES * scale;
        let mut runner = TestRunner::new(Config {
            cases,
            rng_seed: RngSeed::Fixed(SEED + k as u64),
            failure_persistence: None,
            ..Config::default()
        });
        let strategy = proptest::collection::vec(mutation(), 1..3);
        // Two threads: the cases are independent processes.
        let drawn: Vec<Vec<Mutation>> =
            (0..cases).map(|_| strategy.new_tree(&mut runner).unwrap().current()).collect();
        let accepted = std::sync::atomic::AtomicUsize::new(0);
        let found = std::sync::Mutex::new(Vec::new());
        std::thread::scope(|t| {
            for lane in 0..2 {
                let (drawn, kind, root, accepted, found) = (&drawn, kind, &root, &accepted, &found);
                t.spawn(move || {
                    for (i, ms) in drawn.iter().enumerate().filter(|(i, _)| i % 2 == lane) {
                        let mut text = kind.text.as_bytes().to_vec();
                        for m in ms {
                            text = apply(&String::from_utf8_lossy(&text), m, kind.nesting);
                        }
                        let case = root.join(format!("{}-{lane}", kind.name));
                        match one_case(kind, &text, &case) {
                            Ok(true) => {
                                accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            }
                            Ok(false) => {}
                            Err(e) => {
                                found.lock().unwrap().push(format!("{} case {i} {ms:?}: {e}", kind.name))
                            }
                        }
                    }
                });
            }
        });
        findings.extend(found.into_inner().unwrap());
        counts.push(format!("{}: {cases} cases, {} accepted", kind.name, accepted.into_inner()));
    }
    let _ = std::fs::remove_dir_all(&root);
    eprintln!("{}", counts.join("; "));
    assert!(findings.is_empty(), "{} findings:\n{}", findings.len(), findings.join("\n"));
    // Not vacuous: every kind has cases its command accepts and refuses.
    for (kind, line) in kinds.iter().zip(&counts) {
        assert!(!line.ends_with(" 0 accepted"), "{}: nothing accepted ({line})", kind.name);
    }
}

/// A number a generated file may hold: ordinary, edge or absurd.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (-3.0f64..3.0).prop_map(|x| format!("{x:?}")),
        1 => (0.0f64..0.05).prop_map(|x| format!("{x:?}")),
        1 => proptest::sample::select(vec![
            "0.0", "-0.0", "1e-320", "1e300", "-1e300", "nan", "inf", "-inf", "1e12", "0.001", "20", "-1",
        ])
        .prop_map(str::to_owned),
    ]
}

/// A list of `n` numbers (or another length, or a non-number).
fn vector(n: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        6 => proptest::collection::vec(number(), n..=n).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => proptest::collection::vec(number(), 0..6).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("\"x\"".to_owned()),
    ]
}

/// One reference segment: a step or a doublet with its fields, now and
/// then another kind or a field too many.
fn segment() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (number(), number())
            .prop_map(|(start, amplitude)| format!("{{ kind = \"step\", start = {start}, amplitude = {amplitude} }}")),
        4 => (number(), number(), number()).prop_map(|(start, width, amplitude)| {
            format!("{{ kind = \"doublet\", start = {start}, width = {width}, amplitude = {amplitude} }}")
        }),
        1 => (proptest::sample::select(vec!["ramp", "", "step"]), number(), number(), number()).prop_map(
            |(kind, start, width, amplitude)| {
                format!("{{ kind = \"{kind}\", start = {start}, width = {width}, amplitude = {amplitude} }}")
            }
        ),
    ]
}

/// Three numbers near the vehicle most of the time (a payload's place),
/// else any list.
fn small_vector() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => proptest::collection::vec((-0.2f64..0.2).prop_map(|x| format!("{x:?}")), 3..=3)
            .prop_map(|v| format!("[{}]", v.join(", "))),
        1 => vector(3),
    ]
}

/// A time within a 20-tick run most of the time, else any number.
fn within_run() -> impl Strategy<Value = String> {
    prop_oneof![3 => (0.0f64..0.02).prop_map(|x| format!("{x:?}")), 1 => number()]
}

/// `usual` most of the time, else one of `odd`.
fn mostly(usual: &'static str, odd: Vec<&'static str>) -> impl Strategy<Value = &'static str> {
    prop_oneof![6 => Just(usual), 1 => proptest::sample::select(odd)]
}

/// A scenario file drawn from the schema: each section present or not,
/// each value ordinary, at an edge or absurd, names and paths hostile.
fn scenario_text() -> impl Strategy<Value = String> {
    let name = mostly("g", vec!["x/../../escape", ".hidden", "", "a b", "\u{e9}t\u{e9}", "con", "--out"]);
    let vehicle = mostly("paper.toml", vec!["missing.toml", "/dev/zero", "", "."]);
    let duration = prop_oneof![3 => Just("0.02".to_owned()), 1 => number()];
    let ts = proptest::option::weighted(0.3, mostly("0.002", vec!["0.0", "1e-9", "-0.001", "1"]));
    let payload = proptest::option::of((number(), small_vector()));
    // Each channel once (a channel twice is a duplicate key: the
    // mutations cover it), now and then one that does not exist.
    let reference = (
        proptest::sample::subsequence(vec!["z", "phi", "theta", "psi"], 0..=4),
        proptest::option::weighted(0.1, Just("x")),
    )
        .prop_flat_map(|(mut channels, odd)| {
            channels.extend(odd);
            let n = channels.len();
            (Just(channels), proptest::collection::vec(proptest::collection::vec(segment(), 0..3), n..=n))
        })
        .prop_map(|(channels, segments)| channels.into_iter().zip(segments).collect::<Vec<_>>());
    let events = proptest::collection::vec((mostly("release", vec!["grasp", "drop"]), within_run()), 0..2);
    let wind = proptest::option::of((
        vector(3),
        proptest::collection::vec((within_run(), within_run(), vector(3)), 0..3),
    ));
    let integration = proptest::option::weighted(
        0.2,
        (
            proptest::sample::select(vec!["equations", "compound", "welded", "euler"]),
            proptest::sample::select(vec![
                "rk4_steps = 2",
                "rk4_steps = 0",
                "engine_dt = 1e-4\nsubsteps = 1",
                "x = 1",
            ]),
        ),
    );
    let implausible = proptest::option::weighted(
        0.2,
        proptest::sample::select(vec![
            "\"payload.position\" = \"on purpose\"",
            "\"events\" = \"\"",
            "\"nothing\" = \"x\"",
        ]),
    );
    (name, vehicle, duration, ts, payload, reference, events, wind, integration, implausible).prop_map(
        |(name, vehicle, duration, ts, payload, reference, events, wind, integration, implausible)| {
            let mut t = format!("name = \"{name}\"\nvehicle = \"{vehicle}\"\nduration = {duration}\n");
            if let Some(ts) = ts {
                t += &format!("ts = {ts}\n");
            }
            if let Some((mass, position)) = payload {
                t += &format!("\n[payload]\nmass = {mass}\nposition = {position}\n");
            }
            // An empty [reference] holds no references; a channel named
            // twice is a duplicate key.
            t += "\n[reference]\n";
            for (channel, segments) in reference {
                t += &format!("{channel} = [{}]\n", segments.join(", "));
            }
            for (kind, at) in events {
                t += &format!("\n[[event]]\nkind = \"{kind}\"\nat = {at}\n");
            }
            if let Some((velocity, gusts)) = wind {
                let gusts: Vec<String> = gusts
                    .into_iter()
                    .map(|(start, width, v)| {
                        format!("{{ start = {start}, width = {width}, velocity = {v} }}")
                    })
                    .collect();
                t += &format!("\n[wind]\nvelocity = {velocity}\ngusts = [{}]\n", gusts.join(", "));
            }
            if let Some((model, settings)) = integration {
                t += &format!("\n[integration.{model}]\n{settings}\n");
            }
            if let Some(line) = implausible {
                t += &format!("\n[implausible]\n{line}\n");
            }
            t
        },
    )
}

/// Scenario files generated from the schema (not mutations of a shipped
/// one) through `run`, with the same assertions as the mutated inputs.
#[test]
fn generated_scenarios_run_to_a_result_or_one_line() {
    let scale: u32 = std::env::var("QUADCOG_FUZZ_SCALE").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let root = std::env::temp_dir().join(format!("quadcog-fuzz-generated-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let kind = Kind {
        name: "generated",
        text: String::new(),
        nesting: ("", ""),
        file: "s.toml",
        beside: vec![(
            "paper.toml",
            std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap(),
        )],
        args: |file, _, out| {
            ["run", &s(file), "--model", "equations", "--out", &s(out)].map(str::to_owned).to_vec()
        },
    };
    let cases = CASES * scale;
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(SEED ^ 0x5ce0),
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = scenario_text();
    let drawn: Vec<String> = (0..cases).map(|_| strategy.new_tree(&mut runner).unwrap().current()).collect();
    let accepted = std::sync::atomic::AtomicUsize::new(0);
    let found = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|t| {
        for lane in 0..2 {
            let (drawn, kind, root, accepted, found) = (&drawn, &kind, &root, &accepted, &found);
            t.spawn(move || {
                for (i, text) in drawn.iter().enumerate().filter(|(i, _)| i % 2 == lane) {
                    match one_case(kind, text.as_bytes(), &root.join(format!("g-{lane}"))) {
                        Ok(true) => {
                            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        Err(e) => found.lock().unwrap().push(format!("case {i}:\n{text}\n=> {e}")),
                    }
                }
            });
        }
    });
    let _ = std::fs::remove_dir_all(&root);
    let found = found.into_inner().unwrap();
    let accepted = accepted.into_inner();
    eprintln!("generated scenarios: {cases} cases, {accepted} accepted");
    assert!(found.is_empty(), "{} findings:\n{}", found.len(), found.join("\n"));
    assert!(accepted > 0, "no generated scenario was accepted");
}
