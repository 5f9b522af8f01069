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
/// The longest a case may take: each is a process, a load and at most 20
/// ticks, a few milliseconds; half a minute is a hang even on a loaded
/// machine.
const CASE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);
/// The longest refusal, in characters (issue 43: a line a person reads;
/// an MJCF `pos` of two million numbers was echoed, 4 MB).
const MAX_MESSAGE_CHARS: usize = 300;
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
    Truncate {
        at: usize,
    },
    FlipBit {
        at: usize,
        bit: u8,
    },
    DuplicateLine {
        line: usize,
    },
    SwapLines {
        a: usize,
        b: usize,
    },
    DropLine {
        line: usize,
    },
    ReplaceNumber {
        which: usize,
        with: usize,
    },
    Nest {
        at: usize,
        depth: usize,
    },
    /// An array of more values than a document may hold, at a line's
    /// start (`MAX_TOML_VALUES`: the parse of millions took 600 MB).
    Grow {
        at: usize,
    },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    // A grown line is 200 KB to write and read: one case in thirty.
    prop_oneof![
        5 => any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        5 => (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Mutation::FlipBit { at, bit }),
        5 => any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        5 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        5 => any::<usize>().prop_map(|line| Mutation::DropLine { line }),
        5 => (any::<usize>(), 0..REPLACEMENTS.len())
            .prop_map(|(which, with)| Mutation::ReplaceNumber { which, with }),
        5 => (any::<usize>(), prop_oneof![Just(3usize), Just(200), Just(20_000)])
            .prop_map(|(at, depth)| Mutation::Nest { at, depth }),
        1 => any::<usize>().prop_map(|at| Mutation::Grow { at }),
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
        Mutation::Grow { at } => {
            let k = at % lines.len();
            let mut ls: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            ls.insert(k, format!("grown = [{}]\n", vec!["0"; quadcog_input::MAX_TOML_VALUES + 1].join(",")));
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
    /// Whether exit 1 is a result too (`check`: a convention fails).
    exit_one: bool,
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
            exit_one: false,
        },
        Kind {
            name: "vehicle",
            text: read("vehicles/paper.toml"),
            nesting: ("y = [", "]"),
            file: "v.toml",
            beside: vec![],
            args: |file, _, _| ["inspect", &s(file)].map(str::to_owned).to_vec(),
            exit_one: false,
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
            exit_one: false,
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
            exit_one: false,
        },
        Kind {
            name: "shard",
            text: shard,
            nesting: ("[", "]"),
            file: "sweep-shard-0-of-1.json",
            beside: vec![],
            args: |_, dir, out| ["merge", &s(dir), "--out", &s(out)].map(str::to_owned).to_vec(),
            exit_one: false,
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
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args((kind.args)(&input.join(kind.file), &input, &out))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // A case that does not end is a finding, not a hung suite (the long
    // campaign once met one: an SVD iterating without end).
    // Standard error is drained beside the wait, so that a long message
    // cannot fill the pipe and stall the child.
    let mut stderr = child.stderr.take().unwrap();
    let drained = std::thread::spawn(move || {
        let mut text = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stderr, &mut text);
        text
    });
    let started = std::time::Instant::now();
    let mut pause = std::time::Duration::from_micros(100);
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > CASE_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("no result in {} s (killed)", CASE_TIMEOUT.as_secs()));
        }
        std::thread::sleep(pause);
        pause = (pause * 2).min(std::time::Duration::from_millis(5));
    }
    let status = child.wait().unwrap();
    let stderr = drained.join().unwrap();
    let err = String::from_utf8_lossy(&stderr);
    let accepted = match status.code() {
        Some(0) => true,
        Some(1) if kind.exit_one => true,
        Some(2) if err.trim_end().lines().count() == 1 => {
            // Short, in short numbers: what quadcog says, the case's own
            // folder (a temporary path of the test's) named as `in/`.
            let said = err.trim_end().replace(&format!("{}/", case.display()), "");
            let chars = said.chars().count();
            if chars > MAX_MESSAGE_CHARS {
                return Err(format!(
                    "a message of {chars} characters: {}",
                    said.chars().take(400).collect::<String>()
                ));
            }
            let digits = said.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
            if digits > quadcog_input::MAX_MESSAGE_DIGITS {
                return Err(format!("a number of {digits} digits: {said}"));
            }
            false
        }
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
        let (cases, accepted) = counted(line);
        assert!(accepted < cases, "{}: nothing refused ({line})", kind.name);
    }
}

/// The cases and the accepted of a count line (`NAME: N cases, M accepted`).
fn counted(line: &str) -> (usize, usize) {
    let number =
        |w: &str| line.split(w).next().and_then(|l| l.split_whitespace().last()).unwrap().parse().unwrap();
    (number(" cases"), number(" accepted"))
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
    // An acknowledged step count past the budget (4.3e9 and 1e9 steps a
    // period, 20 periods: past --max-steps), or one that flies.
    let heavy =
        proptest::option::weighted(0.1, proptest::sample::select(vec!["4294967295", "1000000000", "7"]));
    (name, vehicle, duration, ts, payload, reference, events, wind, (integration, heavy), implausible)
        .prop_map(
            |(
                name,
                vehicle,
                duration,
                ts,
                payload,
                reference,
                events,
                wind,
                (integration, heavy),
                implausible,
            )| {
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
                } else if let (Some(steps), None) = (heavy, integration) {
                    t += &format!(
                        "\n[integration.equations]\nrk4_steps = {steps}\n\n[implausible]\n\
                     \"integration.equations.rk4_steps\" = \"heavy on purpose\"\n"
                    );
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
        exit_one: false,
    };
    let cases = CASES * scale;
    let (accepted, found) = run_generated(&kind, scenario_text().boxed(), SEED ^ 0x5ce0, cases);
    eprintln!("generated scenarios: {cases} cases, {accepted} accepted");
    assert!(found.is_empty(), "{} findings:\n{}", found.len(), found.join("\n"));
    assert!(accepted > 0, "no generated scenario was accepted");
    assert!(accepted + found.len() < cases as usize, "no generated scenario was refused");
}

/// `usual` nearly always (twenty to one), else one of `odd`: the
/// generators of whole vehicles draw dozens of fields, and a file is
/// accepted only when every one is sound.
fn usually(usual: &'static str, odd: Vec<&'static str>) -> impl Strategy<Value = &'static str> {
    prop_oneof![20 => Just(usual), 1 => proptest::sample::select(odd)]
}

/// Three small positive numbers (a size, a principal inertia) nearly
/// always, else any list.
fn positive3() -> impl Strategy<Value = String> {
    prop_oneof![
        20 => proptest::collection::vec((1e-3f64..0.2).prop_map(|x| format!("{x:?}")), 3..=3).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => vector(3),
    ]
}

/// `n` small positive numbers of an XML attribute nearly always, else any.
fn xml_positive(n: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        20 => proptest::collection::vec((1e-3f64..0.2).prop_map(|x| format!("{x:?}")), n..=n).prop_map(|v| v.join(" ")),
        1 => xml_numbers(n),
    ]
}

/// A mass or a length near a vehicle's nearly always, else any number.
fn plausible(lo: f64, hi: f64) -> impl Strategy<Value = String> {
    prop_oneof![20 => (lo..hi).prop_map(|x| format!("{x:?}")), 1 => number()]
}

/// One part of a vehicle file: a shape, a principal inertia, a full
/// tensor, or nothing, now and then turned or acknowledged non-physical.
fn part_text() -> impl Strategy<Value = String> {
    let name = usually("p", vec!["", "centre", "a/b", "q"]);
    let inertia = prop_oneof![
        2 => (plausible(0.01, 0.1), plausible(0.05, 0.3), usually("z", vec!["x", "w"]))
            .prop_map(|(r, h, axis)| format!("shape = {{ kind = \"cylinder\", radius = {r}, height = {h}, axis = \"{axis}\" }}\n")),
        1 => positive3().prop_map(|size| format!("shape = {{ kind = \"brick\", size = {size} }}\n")),
        1 => Just("shape = { kind = \"point\" }\n".to_owned()),
        1 => positive3().prop_map(|i| format!("inertia = {i}\n")),
        1 => (plausible(1e-4, 1e-3), plausible(1e-4, 1e-3), plausible(1e-4, 1e-3), number())
            .prop_map(|(x, y, z, p)| format!("inertia_tensor = {{ ixx = {x}, iyy = {y}, izz = {z}, ixy = {p} }}\n")),
        1 => Just(String::new()),
    ];
    let extra = proptest::option::weighted(
        0.2,
        prop_oneof![
            vector(3).prop_map(|o| format!("orientation = {o}\n")),
            Just("non_physical_inertia = \"on purpose\"\n".to_owned())
        ],
    );
    (name, plausible(0.01, 1.0), small_vector(), inertia, extra).prop_map(
        |(name, mass, position, inertia, extra)| {
            format!(
                "\n[[part]]\nname = \"{name}\"\nmass = {mass}\nposition = {position}\n{inertia}{}",
                extra.unwrap_or_default()
            )
        },
    )
}

/// One `[[rotor]]` of [`vehicle_text`]: its index (or an odd one), its
/// joint on its arm of a "+" (arm length, height; else any list), its sign
/// and a spin.
type RotorDraw = (&'static str, Result<(f64, f64), String>, &'static str, Option<&'static str>);

fn rotor() -> impl Strategy<Value = RotorDraw> {
    let joint = prop_oneof![20 => (0.1f64..0.4, -0.05f64..0.05).prop_map(|(l, h)| Ok((l, h))), 1 => vector(3).prop_map(Err)];
    (
        usually("i", vec!["1", "0", "9"]),
        joint,
        usually("s", vec!["0.0", "2.0", "nan"]),
        proptest::option::weighted(0.2, usually("ccw", vec!["cw", "up"])),
    )
}

/// The `[[rotor]]` tables of [`vehicle_text`].
fn rotors_text(rotors: Vec<RotorDraw>) -> String {
    // Rotor i of a "+": front, right, rear, left (docs/model.md).
    let arms = [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0)];
    let mut t = String::new();
    for (i, (index, joint, sign, spin)) in rotors.into_iter().enumerate() {
        let index = if index == "i" { (i + 1).to_string() } else { index.to_owned() };
        let sign = if sign == "s" { ["-1.0", "1.0"][i % 2] } else { sign };
        let joint = match joint {
            Ok((l, h)) => {
                let (cx, cy) = arms[i % 4];
                format!("[{:?}, {:?}, {h:?}]", cx * l, cy * l)
            }
            Err(raw) => raw,
        };
        t += &format!("\n[[rotor]]\nindex = {index}\njoint = {joint}\nreaction_sign = {sign}\n");
        if let Some(spin) = spin {
            t += &format!("spin = \"{spin}\"\n");
        }
    }
    t
}

/// A vehicle file drawn from the schema: parts, four rotors (now and then
/// three or five, an index out of range, a sign that is not one, a spin),
/// the actuator, `[motor]` and `[aero]`.
fn vehicle_text() -> impl Strategy<Value = String> {
    let actuator = (
        plausible(0.5, 1.0),
        plausible(-0.1, 0.1),
        plausible(0.01, 0.02),
        plausible(-0.01, 0.01),
        plausible(0.0, 1.0),
        plausible(10.0, 12.0),
    );
    let motor = proptest::option::weighted(0.2, plausible(0.01, 0.1));
    let aero = proptest::option::weighted(0.2, (plausible(0.0, 0.05), vector(3), vector(3)));
    let count = prop_oneof![12 => Just(4usize), 1 => 3usize..6];
    let rotors = count.prop_flat_map(|n| proptest::collection::vec(rotor(), n..=n)).prop_map(rotors_text);
    let parts = prop_oneof![12 => 1usize..4, 1 => 0usize..1]
        .prop_flat_map(|n| proptest::collection::vec(part_text(), n..=n));
    (parts, rotors, actuator, motor, aero).prop_map(
        |(parts, rotors, (a, b, c, d, lo, hi), motor, aero)| {
            let mut t = format!(
                "name = \"g\"\n{}{rotors}\n[actuator]\na = {a}\nb = {b}\nc = {c}\nd = {d}\nv_min = {lo}\nv_max = {hi}\n",
                parts.iter().enumerate().map(|(i, p)| p.replacen("name = \"p\"", &format!("name = \"p{i}\""), 1)).collect::<String>()
            );
            if let Some(tau) = motor {
                t += &format!("\n[motor]\ntime_constant = {tau}\n");
            }
            if let Some((kr, area, cop)) = aero {
                t += &format!("\n[aero]\nrotor_drag = {kr}\ndrag_area = {area}\ncentre_of_pressure = {cop}\n");
            }
            t
        },
    )
}

/// `n` numbers separated by spaces, as XML attributes hold them (now and
/// then another count, or a word).
fn xml_numbers(n: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        20 => proptest::collection::vec(number(), n..=n).prop_map(|v| v.join(" ")),
        1 => proptest::collection::vec(number(), 0..8).prop_map(|v| v.join(" ")),
        1 => Just("x".to_owned()),
    ]
}

/// A rotor's place on a "+" (the numbers of an XML attribute) most of the
/// time, else any three numbers.
fn xml_arm(i: usize) -> impl Strategy<Value = String> {
    let (cx, cy) = [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0)][i % 4];
    prop_oneof![
        20 => (0.1f64..0.4).prop_map(move |l| format!("{:?} {:?} 0.02", cx * l, cy * l)),
        1 => xml_numbers(3),
    ]
}

/// A URDF drawn from its schema: a root `base`, a few links with or
/// without an `<inertial>`, four rotor links, joints mostly fixed and from
/// the root (now and then from another link, a cycle, or moving).
fn urdf_text() -> impl Strategy<Value = String> {
    let inertial = (plausible(0.01, 1.0), xml_numbers(3), xml_numbers(3), plausible(1e-4, 1e-3), number());
    let link = proptest::option::weighted(0.8, inertial);
    let parent = || usually("base", vec!["l0", "l1", "r1", "nowhere"]);
    let kind = usually("fixed", vec!["continuous", "revolute"]);
    let extra = proptest::collection::vec((link, parent(), kind, xml_numbers(3), xml_numbers(3)), 0..4);
    let rotors = (xml_arm(0), xml_arm(1), xml_arm(2), xml_arm(3), parent());
    (proptest::option::weighted(0.9, (plausible(0.5, 1.5), plausible(1e-3, 1e-2))), extra, rotors).prop_map(
        |(root, extra, (r1, r2, r3, r4, rotor_parent))| {
            let inertial = |mass: &String, xyz: &str, rpy: &str, i: &String, product: &str| {
                format!(
                    "<inertial><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><mass value=\"{mass}\"/><inertia ixx=\"{i}\" ixy=\"{product}\" ixz=\"0\" iyy=\"{i}\" iyz=\"0\" izz=\"{i}\"/></inertial>"
                )
            };
            let mut t = String::from("<?xml version=\"1.0\"?>\n<robot name=\"g\">\n");
            t += &match root {
                Some((m, i)) => format!("<link name=\"base\">{}</link>\n", inertial(&m, "0 0 0", "0 0 0", &i, "0")),
                None => "<link name=\"base\"/>\n".into(),
            };
            for (k, (link, parent, kind, xyz, rpy)) in extra.iter().enumerate() {
                let body = link.as_ref().map(|(m, x, r, i, p)| inertial(m, x, r, i, p)).unwrap_or_default();
                t += &format!("<link name=\"l{k}\">{body}</link>\n");
                t += &format!(
                    "<joint name=\"j{k}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"l{k}\"/><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/></joint>\n"
                );
            }
            for (i, at) in [r1, r2, r3, r4].iter().enumerate() {
                let parent = if i == 0 { rotor_parent } else { "base" };
                t += &format!(
                    "<link name=\"r{}\"/>\n<joint name=\"rj{}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"r{}\"/><origin xyz=\"{at}\"/></joint>\n",
                    i + 1,
                    i + 1,
                    i + 1
                );
            }
            t + "</robot>\n"
        },
    )
}

/// An MJCF file drawn from its schema: a compiler, defaults, one free body
/// (now and then none) with geoms of every type, an `<inertial>` or none,
/// four rotor sites and their actuators (gears mostly a thrust and a yaw
/// moment, now and then anything).
fn mjcf_text() -> impl Strategy<Value = String> {
    let kind = prop_oneof![
        4 => Just("box"),
        2 => Just("sphere"),
        2 => Just("capsule"),
        2 => Just("cylinder"),
        2 => Just("ellipsoid"),
        1 => proptest::sample::select(vec!["mesh", "plane", "sdf", "torus"]),
    ];
    let turn = prop_oneof![
        (Just("euler"), xml_numbers(3)),
        (Just("quat"), xml_numbers(4)),
        (Just("axisangle"), xml_numbers(4)),
        (Just("xyaxes"), xml_numbers(6)),
        (Just("zaxis"), xml_numbers(3)),
        (Just("fromto"), xml_numbers(6)),
    ];
    let geom = (
        kind,
        xml_positive(3),
        proptest::option::weighted(0.5, plausible(0.01, 1.0)),
        proptest::option::weighted(0.3, xml_numbers(3)),
        proptest::option::weighted(0.3, turn),
    );
    let gear = |i: usize| {
        let yaw = [-0.02, 0.02][i % 2];
        prop_oneof![6 => Just(format!("0 0 1 0 0 {yaw}")), 1 => xml_numbers(6)]
    };
    let rotor = |i: usize| (xml_arm(i), gear(i), usually("motor", vec!["general", "position"]));
    (
        usually("degree", vec!["radian", "grad"]),
        proptest::option::weighted(0.3, plausible(100.0, 2000.0)),
        usually("0 12", vec!["12 0", "", "nan 1"]),
        usually("<freejoint/>", vec!["", "<joint type=\"hinge\"/>"]),
        proptest::collection::vec(geom, 0..4),
        proptest::option::weighted(0.3, (plausible(0.1, 2.0), xml_positive(3))),
        (rotor(0), rotor(1), rotor(2), rotor(3)),
    )
        .prop_map(|(angle, density, range, joint, geoms, inertial, rotors)| {
            let mut t = format!("<mujoco model=\"g\">\n<compiler angle=\"{angle}\"/>\n<default>");
            if let Some(d) = density {
                t += &format!("<geom density=\"{d}\"/>");
            }
            t += &format!("<motor ctrlrange=\"{range}\"/><general ctrlrange=\"{range}\"/></default>\n");
            t += &format!("<worldbody><body name=\"v\" pos=\"0 0 1\">{joint}\n");
            if let Some((mass, diag)) = inertial {
                t += &format!("<inertial pos=\"0 0 0\" mass=\"{mass}\" diaginertia=\"{diag}\"/>\n");
            }
            for (kind, size, mass, pos, turn) in geoms {
                let mut g = format!("<geom type=\"{kind}\" size=\"{size}\"");
                if let Some(m) = mass {
                    g += &format!(" mass=\"{m}\"");
                }
                if let Some(p) = pos {
                    g += &format!(" pos=\"{p}\"");
                }
                if let Some((key, v)) = turn {
                    g += &format!(" {key}=\"{v}\"");
                }
                t += &(g + "/>\n");
            }
            let (a, b, c, d) = rotors;
            for (i, (at, _, _)) in [&a, &b, &c, &d].iter().enumerate() {
                t += &format!("<site name=\"s{}\" pos=\"{at}\"/>\n", i + 1);
            }
            t += "</body></worldbody>\n<actuator>\n";
            for (i, (_, gear, element)) in [a, b, c, d].iter().enumerate() {
                t += &format!("<{element} site=\"s{}\" gear=\"{gear}\"/>\n", i + 1);
            }
            t + "</actuator>\n</mujoco>\n"
        })
}

/// A JSON number, ordinary or at an edge (JSON has no NaN).
fn json_number() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (-3.0f64..3.0).prop_map(|x| format!("{x:?}")),
        1 => proptest::sample::select(vec!["0", "-0.0", "1e308", "-1e308", "18446744073709551615", "1e-320", "\"x\"", "null"])
            .prop_map(str::to_owned),
    ]
}

/// A sweep shard part as `quadcog sweep --shard 0/1` writes it (two
/// cells of the paper's scenario): what the generated parts change.
fn base_shard() -> serde_json::Value {
    let out = std::env::temp_dir().join(format!("quadcog-fuzz-base-shard-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(["sweep", "--mass", "0:0.2:2", "--x", "0", "--z", "0", "--shard", "0/1", "--out", &s(&out)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let part = std::fs::read_to_string(out.join("sweep-shard-0-of-1.json")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    serde_json::from_str(&part).unwrap()
}

/// The hex SHA-256 of `value`'s JSON: a shard's digest as quadcog computes
/// it, so that a generated part can carry digests that hold.
fn shard_digest(value: &serde_json::Value) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(serde_json::to_vec(value).unwrap()).iter().map(|b| format!("{b:02x}")).collect()
}

/// A sweep shard part: `base` changed in one place drawn from its schema
/// (the run's scenario, grid, shards, build or inputs; an item dropped,
/// repeated, moved or changed; the shard's index), or not at all, and
/// then its digests computed again (usually, so that most parts get past
/// the digests to the checks behind them), left as they were, or garbage.
fn shard_text(base: serde_json::Value) -> impl Strategy<Value = String> {
    let value = |text: String| serde_json::from_str::<serde_json::Value>(&text).unwrap();
    (
        0usize..12,
        json_number(),
        0usize..4,
        0usize..3,
        prop_oneof![6 => Just(0u8), 1 => Just(1u8), 1 => Just(2u8)],
    )
        .prop_map(move |(change, number, axis, item, digests)| {
            let mut part = base.clone();
            let items = part["items"].as_array().map_or(0, Vec::len);
            let k = item % items.max(1);
            match change {
                0..=3 => {}
                4 => part["run"]["grid"][axis][axis % 3] = value(number),
                5 => part["run"]["shards"] = value(["0", "2", "18446744073709551615"][axis % 3].into()),
                6 => part["run"]["scenario"] = ["missing", "../x", ""][axis % 3].into(),
                7 => part["run"]["build"] = "x".into(),
                8 => {
                    let items = part["items"].as_array_mut().unwrap();
                    if axis % 2 == 0 {
                        items.remove(k);
                    } else {
                        items.push(items[k].clone());
                    }
                }
                9 => part["items"][k]["index"] = value(["-1", "99", "1"][axis % 3].into()),
                10 => part["items"][k]["item"][["mass", "overshoot", "class"][axis % 3]] = value(number),
                _ => part["shard"] = 7.into(),
            }
            match digests {
                0 => {
                    part["run_digest"] = shard_digest(&part["run"]).into();
                    for item in part["items"].as_array_mut().unwrap() {
                        let pair = serde_json::json!([item["index"], item["item"]]);
                        item["digest"] = shard_digest(&pair).into();
                    }
                }
                1 => {}
                _ => part["run_digest"] = "zz".into(),
            }
            serde_json::to_string_pretty(&part).unwrap()
        })
}

/// Runs `cases` files drawn from `strategy` (seeded) through `kind`'s
/// command on two threads: the number accepted, and the findings.
fn run_generated(
    kind: &Kind,
    strategy: BoxedStrategy<String>,
    seed: u64,
    cases: u32,
) -> (usize, Vec<String>) {
    let root = std::env::temp_dir().join(format!("quadcog-fuzz-{}-{}", kind.name, std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    });
    let drawn: Vec<String> = (0..cases).map(|_| strategy.new_tree(&mut runner).unwrap().current()).collect();
    let accepted = std::sync::atomic::AtomicUsize::new(0);
    let found = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|t| {
        for lane in 0..2 {
            let (drawn, root, accepted, found) = (&drawn, &root, &accepted, &found);
            t.spawn(move || {
                for (i, text) in drawn.iter().enumerate().filter(|(i, _)| i % 2 == lane) {
                    match one_case(kind, text.as_bytes(), &root.join(format!("g-{lane}"))) {
                        Ok(true) => {
                            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        Err(e) => {
                            found.lock().unwrap().push(format!("{} case {i}:\n{text}\n=> {e}", kind.name))
                        }
                    }
                }
            });
        }
    });
    let _ = std::fs::remove_dir_all(&root);
    (accepted.into_inner(), found.into_inner().unwrap())
}

/// Vehicles, URDFs, MJCF files and shard parts generated from their
/// schemas (not mutations of a shipped file), through `check`, `import`,
/// `check` and `merge`, with the same assertions as the mutated inputs
/// (exit 1 is a result of `check`: a convention fails).
#[test]
fn generated_vehicles_urdfs_mjcf_files_and_shards_reach_a_result_or_one_line() {
    let scale: u32 = std::env::var("QUADCOG_FUZZ_SCALE").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let paper = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    // A kind whose files are drawn, not mutated: no text, no nesting.
    let drawn = |name, file, beside, args, exit_one| Kind {
        name,
        text: String::new(),
        nesting: ("", ""),
        file,
        beside,
        args,
        exit_one,
    };
    let check: fn(&Path, &Path, &Path) -> Vec<String> =
        |file, _, _| ["check", &s(file)].map(str::to_owned).to_vec();
    // Each kind with its strategy and whether some of its drawn files
    // are accepted (every kind now: a shard's digests are computed).
    let kinds: Vec<(Kind, BoxedStrategy<String>, bool)> = vec![
        (drawn("generated-vehicle", "v.toml", vec![], check, true), vehicle_text().boxed(), true),
        (
            drawn(
                "generated-urdf",
                "g.urdf",
                vec![("like.toml", paper)],
                |file, dir, out| {
                    let (like, v) = (dir.join("like.toml"), out.join("v.toml"));
                    ["import", &s(file), "--like", &s(&like), "--rotors", "r1,r2,r3,r4", "--out", &s(&v)]
                        .map(str::to_owned)
                        .to_vec()
                },
                false,
            ),
            urdf_text().boxed(),
            true,
        ),
        (drawn("generated-mjcf", "g.xml", vec![], check, true), mjcf_text().boxed(), true),
        (
            drawn(
                "generated-shard",
                "sweep-shard-0-of-1.json",
                vec![],
                |_, dir, out| ["merge", &s(dir), "--out", &s(out)].map(str::to_owned).to_vec(),
                false,
            ),
            shard_text(base_shard()).boxed(),
            true,
        ),
    ];
    let mut findings = Vec::new();
    let mut counts = Vec::new();
    let mut accepted_of = Vec::new();
    for (k, (kind, strategy, some_accepted)) in kinds.iter().enumerate() {
        let cases = CASES * scale;
        let (accepted, found) = run_generated(kind, strategy.clone(), SEED ^ (0x9e00 + k as u64), cases);
        let found_here = found.len();
        findings.extend(found);
        accepted_of.push(accepted);
        counts.push(format!("{}: {cases} cases, {accepted} accepted", kind.name));
        if *some_accepted {
            assert!(accepted > 0, "{}: nothing accepted", kind.name);
        }
        assert!(accepted + found_here < cases as usize, "{}: nothing refused", kind.name);
    }
    eprintln!("{}", counts.join("; "));
    assert!(findings.is_empty(), "{} findings:\n{}", findings.len(), findings.join("\n"));
    // docs/robustness.md says how many were accepted (the cases are the
    // seed's), at the suite's own scale.
    if scale == 1 {
        let page = std::fs::read_to_string(fixtures().join("../docs/robustness.md")).unwrap();
        let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
        let [vehicles, urdfs, mjcf, shards] = accepted_of[..] else { panic!("four kinds") };
        let said =
            format!("{vehicles} vehicles, {urdfs} URDFs, {mjcf} MJCF files and {shards} shards accepted");
        assert!(page.contains(&said), "docs/robustness.md does not say: {said}");
    }
}

/// Cases a template of the arguments fuzz draws: each a process that
/// refuses in microseconds or flies at most `--max-steps 1e5` steps.
const ARGUMENT_CASES: u32 = 60;

/// A count on the command line: ordinary, edge or absurd.
fn count() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (0u32..6).prop_map(|n| n.to_string()),
        1 => proptest::sample::select(vec!["-1", "1e300", "18446744073709551615", "4294967296", "nan", "x", ""])
            .prop_map(str::to_owned),
    ]
}

/// The arguments of one command with its numbers drawn (`--flag=value`,
/// so that a negative number reaches the command, not clap's flag
/// parser), one per line; `OUT` stands for the case's output folder.
fn arguments() -> impl Strategy<Value = String> {
    // Mostly what a flight takes (a mass, a short time, a budget), else
    // any number: a case that flies reaches what follows the checks.
    let usual = |lo: f64, hi: f64| prop_oneof![3 => (lo..hi).prop_map(|x| format!("{x:?}")), 1 => number()];
    let grid =
        move || (usual(0.0, 0.5), usual(0.0, 0.5), count()).prop_map(|(a, b, n)| format!("{a}:{b}:{n}"));
    prop_oneof![
        (grid(), usual(-0.2, 0.2), usual(-0.2, 0.2), usual(-0.2, 0.2)).prop_map(|(mass, x, y, z)| {
            format!(
                "sweep\n--scenario=hover-no-payload\n--mass={mass}\n--x={x}\n--y={y}\n--z={z}\n--max-steps=1e5\n--out=OUT"
            )
        }),
        (grid(), usual(-0.2, 0.2), usual(-0.2, 0.2), usual(-0.2, 0.2)).prop_map(|(mass, x, y, z)| {
            format!("linearise\n--scenario=hover-no-payload\n--mass={mass}\n--position\n{x}\n{y}\n{z}\n--max-steps=1e5")
        }),
        (usual(0.001, 0.02), usual(0.5, 2.0)).prop_map(|(duration, factor)| {
            format!(
                "compare\nhover-no-payload\n--quick\n--duration={duration}\n--slip=compound:part.centre.mass={factor}\n--max-steps=1e5\n--out=OUT"
            )
        }),
        (count(), usual(10.0, 1000.0), usual(1e3, 1e6)).prop_map(|(every, max_duration, max_steps)| {
            format!(
                "run\nhover-no-payload\n--model=equations\n--every={every}\n--max-duration={max_duration}\n--max-steps={max_steps}\n--out=OUT"
            )
        }),
    ]
}

/// Issue 43, item 3: the next panic reachable from a number on the
/// command line (`linearise --position 1e300 0 0` and `--mass 0:1e300:3`
/// were two). Every drawn command line ends in a result (exit 0, or 1 for
/// a slipped screen's FAIL) or one short line, exit 2; nothing outside
/// `out/`, no temporary file, no lock.
#[test]
fn numbers_on_the_command_line_reach_a_result_or_one_line() {
    let root = std::env::temp_dir().join(format!("quadcog-fuzz-args-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let kind = Kind {
        name: "arguments",
        text: String::new(),
        nesting: ("", ""),
        file: "args.txt",
        beside: vec![],
        args: |file, _, out| {
            let text = std::fs::read_to_string(file).unwrap();
            text.lines().map(|l| l.replace("OUT", &s(out))).collect()
        },
        exit_one: true,
    };
    let mut runner = TestRunner::new(Config {
        cases: ARGUMENT_CASES * 4,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..Config::default()
    });
    let drawn: Vec<String> =
        (0..ARGUMENT_CASES * 4).map(|_| arguments().new_tree(&mut runner).unwrap().current()).collect();
    let (accepted, found) = (std::sync::atomic::AtomicUsize::new(0), std::sync::Mutex::new(Vec::new()));
    std::thread::scope(|t| {
        for lane in 0..2 {
            let (drawn, kind, root, accepted, found) = (&drawn, &kind, &root, &accepted, &found);
            t.spawn(move || {
                for (i, args) in drawn.iter().enumerate().filter(|(i, _)| i % 2 == lane) {
                    match one_case(kind, args.as_bytes(), &root.join(format!("args-{lane}"))) {
                        Ok(true) => {
                            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        Err(e) => found.lock().unwrap().push(format!("case {i} {args:?}: {e}")),
                    }
                }
            });
        }
    });
    let _ = std::fs::remove_dir_all(&root);
    let found = found.into_inner().unwrap();
    assert!(found.is_empty(), "{} findings:\n{}", found.len(), found.join("\n"));
    let accepted = accepted.into_inner();
    eprintln!("arguments: {} cases, {accepted} accepted", drawn.len());
    assert!(accepted > 0, "not vacuous: some command lines fly");
    assert!(accepted < drawn.len(), "not vacuous: some command lines are refused");
    // docs/robustness.md says how many fly (the cases are the seed's).
    let page = std::fs::read_to_string(fixtures().join("../docs/robustness.md")).unwrap();
    let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
    let said = format!("{accepted} of the {} fly", drawn.len());
    assert!(page.contains(&said), "docs/robustness.md does not say: {said}");
}
