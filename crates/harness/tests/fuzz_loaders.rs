//! The loaders fuzzed: every shipped fixture (the four scenarios and the
//! vehicle) mutated the ways files get broken (bytes flipped, deleted or
//! duplicated; numbers replaced by NaN, inf, 1e308, -0, a string or an
//! array, empty or huge; tables dropped or doubled), then loaded, validated
//! and, when accepted, flown for a few ticks through every model. Never a
//! panic, never a multi-line error, never a hang: an accepted file flies
//! 20 ticks, and the plausibility bounds keep each tick's cost bounded.

use quadcog_harness::BuildPlant;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use quadcog_harness::Run;
use quadcog_plant::BodyState;
use quadcog_scenario::Scenario;
use quadcog_scenario::{fixtures_dir, shipped_names};
use quadcog_vehicle::Vehicle;

/// Cases drawn: 2,000 take about 6 s (parsing, and a 20-tick run of each
/// model for the third of the files still accepted).
const CASES: u32 = 2000;
/// The seed: the same cases on every run.
const SEED: u64 = 0x0f00_d5ca;
/// Ticks an accepted file is flown for.
const TICKS: u32 = 20;

/// The values a number is replaced with.
const REPLACEMENTS: [&str; 14] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "-0.0",
    "0",
    "1e-308",
    "\"\"",
    "\"x\"",
    "[]",
    "[1e308, 1e308]",
    "{}",
    "true",
];

#[derive(Debug, Clone)]
enum Mutation {
    FlipByte { at: usize, byte: u8 },
    Delete { at: usize, len: usize },
    DuplicateLine { line: usize },
    ReplaceNumber { which: usize, with: usize },
    HugeArray { which: usize, len: usize },
    DropTable { which: usize },
    DoubleTable { which: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::FlipByte { at, byte }),
        (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        (any::<usize>(), 0..REPLACEMENTS.len())
            .prop_map(|(which, with)| Mutation::ReplaceNumber { which, with }),
        (any::<usize>(), prop_oneof![Just(0usize), Just(3), Just(100_000)])
            .prop_map(|(which, len)| Mutation::HugeArray { which, len }),
        any::<usize>().prop_map(|which| Mutation::DropTable { which }),
        any::<usize>().prop_map(|which| Mutation::DoubleTable { which }),
    ]
}

/// Line ranges of each `[table]` block: its header to the next header.
fn tables(text: &str) -> Vec<(usize, usize)> {
    let mut starts: Vec<usize> = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        if line.starts_with('[') {
            starts.push(offset);
        }
        offset += line.len();
    }
    starts.iter().enumerate().map(|(k, &s)| (s, starts.get(k + 1).copied().unwrap_or(text.len()))).collect()
}

fn apply(text: &str, m: &Mutation) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    let pick = |n: usize, k: usize| if n == 0 { None } else { Some(k % n) };
    match *m {
        Mutation::FlipByte { at, byte } => {
            let at = at % b.len();
            b[at] = byte;
        }
        Mutation::Delete { at, len } => {
            let at = at % b.len();
            b.drain(at..(at + len).min(b.len()));
        }
        Mutation::DuplicateLine { line } => {
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            let k = line % lines.len();
            let mut out = String::new();
            for (i, l) in lines.iter().enumerate() {
                out.push_str(l);
                if i == k {
                    out.push_str(l);
                }
            }
            b = out.into_bytes();
        }
        Mutation::ReplaceNumber { which, with } => {
            let n = quadcog_testkit::number_spans(text);
            if let Some(k) = pick(n.len(), which) {
                let (s, e) = n[k];
                b = format!("{}{}{}", &text[..s], REPLACEMENTS[with], &text[e..]).into_bytes();
            }
        }
        Mutation::HugeArray { which, len } => {
            let n = quadcog_testkit::number_spans(text);
            if let Some(k) = pick(n.len(), which) {
                let (s, e) = n[k];
                let array = format!("[{}]", vec!["0.5"; len].join(", "));
                b = format!("{}{array}{}", &text[..s], &text[e..]).into_bytes();
            }
        }
        Mutation::DropTable { which } => {
            let t = tables(text);
            if let Some(k) = pick(t.len(), which) {
                let (s, e) = t[k];
                b = format!("{}{}", &text[..s], &text[e..]).into_bytes();
            }
        }
        Mutation::DoubleTable { which } => {
            let t = tables(text);
            if let Some(k) = pick(t.len(), which) {
                let (s, e) = t[k];
                b = format!("{}{}{}", &text[..e], &text[s..e], &text[e..]).into_bytes();
            }
        }
    }
    b
}

/// One line, naming something: what every error must be.
fn one_line(e: &dyn std::fmt::Display) -> Result<(), TestCaseError> {
    let message = e.to_string();
    prop_assert!(!message.contains('\n') && !message.is_empty(), "not one line: {message:?}");
    Ok(())
}

/// Flies an accepted scenario for [`TICKS`] ticks through every model.
fn fly(scenario: &Scenario) -> Result<(), TestCaseError> {
    let short = match scenario.with_duration(f64::from(TICKS) * scenario.ts()) {
        Ok(s) => s,
        Err(e) => return one_line(&e),
    };
    for model in short.models() {
        if let Err(e) =
            Run::record(short.build(model).as_mut(), &short, &BodyState::at_rest_level(), &mut |_| {})
                .completed()
        {
            one_line(&e)?;
        }
    }
    Ok(())
}

fn fixtures() -> Vec<(PathBuf, String)> {
    let mut out: Vec<(PathBuf, String)> = shipped_names()
        .iter()
        .map(|n| fixtures_dir().join("scenarios").join(format!("{n}.toml")))
        .chain([fixtures_dir().join("vehicles/paper.toml")])
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn mutated_fixtures_load_to_a_result_or_one_line_error_and_never_panic() {
    let fixtures = fixtures();
    let paper_scenario =
        std::fs::read_to_string(fixtures_dir().join("scenarios/paper-payload-0.2kg.toml")).unwrap();
    let scenario_origin = fixtures_dir().join("scenarios/paper-payload-0.2kg.toml");
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..Config::default()
    });
    let accepted = std::cell::Cell::new(0u32);
    runner
        .run(&(0..fixtures.len(), mutation()), |(which, m)| {
            let (path, text) = &fixtures[which];
            let bytes = apply(text, &m);
            // Bytes that are not UTF-8 are refused by the reader; parse
            // what a lossy reader would see as well.
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let is_vehicle = path.ends_with("vehicles/paper.toml");
            let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<(), TestCaseError> {
                if is_vehicle {
                    match Vehicle::from_toml_str(&text, path) {
                        Ok(vehicle) => {
                            let parsed = quadcog_models::parse(&paper_scenario, &scenario_origin)
                                .expect("the shipped scenario parses");
                            match parsed.with_vehicle(&vehicle) {
                                Ok(s) => {
                                    accepted.set(accepted.get() + 1);
                                    fly(&s)
                                }
                                Err(e) => one_line(&e),
                            }
                        }
                        Err(e) => one_line(&e),
                    }
                } else {
                    match quadcog_models::from_toml_str(&text, path) {
                        Ok(s) => {
                            accepted.set(accepted.get() + 1);
                            fly(&s)
                        }
                        Err(e) => one_line(&e),
                    }
                }
            }));
            match outcome {
                Ok(result) => result,
                Err(_) => Err(TestCaseError::fail(format!("panicked on {m:?} of {}", path.display()))),
            }
        })
        .unwrap();
    // The mutations are not all fatal: some files still load and fly.
    assert!(accepted.get() > CASES / 20, "only {} of {CASES} mutated files were accepted", accepted.get());
}
