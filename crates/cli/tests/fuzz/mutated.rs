//! The shipped inputs mutated the ways files get broken, each handed to the command that reads it.

use super::*;

/// The values a number is replaced with.
pub(crate) const REPLACEMENTS: [&str; 12] = [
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
pub(crate) enum Mutation {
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

pub(crate) fn mutation() -> impl Strategy<Value = Mutation> {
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
pub(crate) fn apply(text: &str, m: &Mutation, (open, close): (&str, &str)) -> Vec<u8> {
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
pub(crate) fn tree(dir: &Path) -> Vec<PathBuf> {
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
pub(crate) struct Kind {
    pub(crate) name: &'static str,
    pub(crate) text: String,
    pub(crate) nesting: (&'static str, &'static str),
    /// The input's path inside `in/` (for `merge`, a folder's file).
    pub(crate) file: &'static str,
    /// Files beside the input that it needs, copied unmutated.
    pub(crate) beside: Vec<(&'static str, String)>,
    /// The command, given `in/<file>`, `in/` and `out`.
    pub(crate) args: fn(&Path, &Path, &Path) -> Vec<String>,
    /// Whether exit 1 is a result too (`check`: a convention fails).
    pub(crate) exit_one: bool,
}

pub(crate) fn s(p: &Path) -> String {
    p.to_str().unwrap().to_owned()
}

pub(crate) fn kinds(shard: String) -> Vec<Kind> {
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
                let rotors = quadcog_testkit::CRAZYFLIE_URDF_ROTORS;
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

pub(crate) fn drop_duration(text: &str) -> String {
    text.lines().filter(|l| !l.starts_with("duration")).collect::<Vec<_>>().join("\n") + "\n"
}

/// Runs one case in `case/`: `in/` holds the input, `out/` is the output.
/// `Ok(true)` when the command accepted the input (exit 0).
pub(crate) fn one_case(kind: &Kind, bytes: &[u8], case: &Path) -> Result<bool, String> {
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
pub(crate) fn the_command_line_takes_any_mutated_input_to_a_result_or_one_line() {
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
