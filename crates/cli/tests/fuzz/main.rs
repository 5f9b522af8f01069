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

mod arguments;
mod generated;
mod mutated;
mod scenarios;
#[allow(unused_imports)]
use arguments::*;
#[allow(unused_imports)]
use generated::*;
#[allow(unused_imports)]
use mutated::*;
#[allow(unused_imports)]
use scenarios::*;

/// Cases per input kind at scale 1: 5,000 cases of a few milliseconds
/// each (a process, a load and at most 20 ticks) on two threads take
/// about 15 s.
pub(crate) const CASES: u32 = 1000;
/// The longest a case may take: each is a process, a load and at most 20
/// ticks, a few milliseconds; half a minute is a hang even on a loaded
/// machine.
pub(crate) const CASE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);
/// The longest refusal, in characters (issue 43: a line a person reads;
/// an MJCF `pos` of two million numbers was echoed, 4 MB).
pub(crate) const MAX_MESSAGE_CHARS: usize = 300;
/// The seed: the same cases on every run.
pub(crate) const SEED: u64 = 0x0bad_f11e;
/// Ticks a fuzzed scenario flies: its duration is set to this many
/// periods before it is mutated.
pub(crate) const TICKS: u32 = 20;

pub(crate) fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().unwrap()
}

/// The cases and the accepted of a count line (`NAME: N cases, M accepted`).
pub(crate) fn counted(line: &str) -> (usize, usize) {
    let number =
        |w: &str| line.split(w).next().and_then(|l| l.split_whitespace().last()).unwrap().parse().unwrap();
    (number(" cases"), number(" accepted"))
}
