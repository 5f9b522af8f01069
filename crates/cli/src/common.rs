//! What the commands share: the build's version, the scenario and vehicle
//! loaders with the command line's limits, progress bars, one-line errors,
//! generated tables written into documents, `--shard`, and the exit
//! statuses.

use quadcog_registry::Registry;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crate::shard::{Shard, ShardSpec};
use anyhow::{Context, Result};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadcog_output::{Staging, write_file};
use quadcog_report::tables;
use quadcog_scenario::Scenario;
use quadcog_vehicle::Vehicle;
use quadcog_verdict::Outcome;

/// The version `--version` prints, with the build's commit.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("QUADCOG_COMMIT"), ")");

/// Default of `--max-duration`, s: ten minutes of simulated time, 600,000
/// ticks at 1 ms, 82 MB a trajectory held in memory (a `compare` holds a
/// dozen), and about a minute of a welded run per minute simulated.
pub const DEFAULT_MAX_DURATION: f64 = 600.0;

/// Default of `--max-steps`: the integration steps a command may ask for.
/// The heaviest shipped study (`compare paper-payload-0.2kg` at its worst:
/// every refinement the verdict may add) asks for 2.112e7 (docs/
/// performance.md, checked by the `hostile` tests); the same at
/// 600 s, 6.3e8; `power` of it, 3.9e8 at least; a sweep of half a million
/// of its cells, 1e10. Measured by `quadcog run` on two busy cores, an
/// equations step costs at most 2 us (20 s in 0.04 s) and a welded step
/// 21 us (200,000 in 4.2 s): 1e10 is hours of the one and days of the
/// other, a bound on a typo (an `engine_dt` of 1e-12, an acknowledged
/// `rk4_steps` of billions), not a schedule.
pub const DEFAULT_MAX_STEPS: f64 = 1e10;

/// What every command is given: the models of the process and the
/// limits of its command line. Passed to each command, never global.
pub struct Invocation {
    /// The models every command runs (built-ins, then the engines found).
    pub registry: Arc<Registry>,
    /// Where the shipped data is read from, ready to read.
    pub data: quadcog_input::DataDir,
    /// `--max-duration`, s.
    pub max_duration: f64,
    /// `--max-steps`.
    pub max_steps: f64,
}

impl Invocation {
    /// Ok if `steps` integration steps, what `what` asks of `origin`, are
    /// within `--max-steps`; else the one line saying the count.
    pub fn within_budget(&self, origin: &Path, what: &str, steps: f64) -> Result<()> {
        let max = self.max_steps;
        let short = quadcog_input::short;
        anyhow::ensure!(
            steps <= max,
            "{}: {what}: {} integration steps, more than --max-steps {} (shorten the duration, take fewer \
             steps a period, or raise --max-steps)",
            origin.display(),
            short(steps),
            short(max)
        );
        Ok(())
    }
}

/// Set by the first Ctrl-C: `run` stops at the next tick and removes its
/// partial file; other commands exit at once (their files are written
/// atomically, so none is left half-written under its name).
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// Whether a command is polling [`INTERRUPTED`] (else Ctrl-C exits).
pub static POLLING: AtomicBool = AtomicBool::new(false);

/// The scenario a study flies and the folder it writes (`compare`,
/// `power`).
#[derive(clap::Args)]
pub struct StudyTarget {
    /// A shipped scenario name or a TOML file.
    pub scenario: String,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// How a command that did not fail with an error ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Exit 0.
    Success,
    /// Exit 1: a check the command made failed (a FAIL, a moved golden).
    Failure,
    /// Exit 3: no answer (an INCONCLUSIVE verdict, a baseline that does
    /// not pass).
    Inconclusive,
}

impl Exit {
    /// The status of a verdict: 0 PASS, 1 FAIL, 3 INCONCLUSIVE.
    pub fn of(outcome: Outcome) -> Exit {
        match outcome {
            Outcome::Pass => Exit::Success,
            Outcome::Fail => Exit::Failure,
            Outcome::Inconclusive => Exit::Inconclusive,
        }
    }

    /// 0 when `ok`, else 1.
    pub fn ok(ok: bool) -> Exit {
        if ok { Exit::Success } else { Exit::Failure }
    }
}

impl From<Exit> for ExitCode {
    fn from(exit: Exit) -> ExitCode {
        match exit {
            Exit::Success => ExitCode::SUCCESS,
            Exit::Failure => ExitCode::FAILURE,
            Exit::Inconclusive => ExitCode::from(3),
        }
    }
}

/// A shipped scenario or a file, refused if it asks for more simulated time
/// than `--max-duration`.
pub fn load(name_or_path: &str, cx: &Invocation) -> Result<Scenario> {
    let scenario = Scenario::resolve_in(name_or_path, &cx.registry)?;
    within_limits(&scenario, cx)?;
    Ok(scenario)
}

/// Ok when every model of `scenario` can fly it and it asks for no more
/// simulated time than `--max-duration` (what [`load`] checks once the
/// scenario is read); else the one line refusing it.
pub fn within_limits(scenario: &Scenario, cx: &Invocation) -> Result<()> {
    for model in scenario.models() {
        can_fly(scenario, model)?;
    }
    let max = cx.max_duration;
    let duration = scenario.ticks() as f64 * scenario.ts();
    anyhow::ensure!(
        duration <= max,
        "{}: duration: {} s exceeds the limit of {} s (raise it with --max-duration)",
        scenario.origin().display(),
        quadcog_input::short(duration),
        quadcog_input::short(max)
    );
    Ok(())
}

/// Ok when `registry` flies built-in models only; else the one line saying
/// that `what` cannot take an outside engine (`power --doc`: the documents'
/// tables are the built-in models').
pub fn builtin_only(registry: &Registry, what: &str) -> Result<()> {
    let builtin = quadcog_models::builtin();
    let builtin = builtin.registered();
    match registry.all().into_iter().find(|m| !builtin.contains(&m.name())) {
        Some(m) => anyhow::bail!(
            "{what} flies the built-in models only; --models names the outside engine {m} (docs/engines.md)"
        ),
        None => Ok(()),
    }
}

/// Ok unless `model` is an outside engine that lacks a feature the
/// scenario needs: then the one line refusing it.
pub fn can_fly(scenario: &Scenario, model: quadcog_registry::ModelKind) -> Result<()> {
    match scenario.refusal(model) {
        Some(refusal) => anyhow::bail!("{}: {refusal}", scenario.origin().display()),
        None => Ok(()),
    }
}

/// A vehicle file (a TOML file with `[[rotor]]`s), or a scenario's vehicle
/// with its payload aboard; with the label the export's header gives.
pub fn load_vehicle(cx: &Invocation, arg: &str) -> Result<(Vehicle, String)> {
    let path = Path::new(arg);
    if path.is_file() {
        let text = quadcog_input::read_text(path, quadcog_input::MAX_TOML_BYTES)
            .with_context(|| format!("{arg}: cannot read"))?;
        // Bounded before the parse (a scenario's load says why not).
        let is_vehicle = quadcog_input::within_values(&text).is_ok()
            && text.parse::<toml::Table>().is_ok_and(|t| t.contains_key("rotor"));
        if is_vehicle {
            return Ok((Vehicle::from_toml_str(&text, path)?, arg.to_owned()));
        }
    }
    let scenario = load(arg, cx)?;
    let label = format!("the scenario {}", scenario.name());
    Ok((scenario.vehicle().clone(), label))
}

/// A progress bar of `total` steps under `multi`, drawn once it has lasted
/// a second.
pub fn bar(multi: &MultiProgress, total: u64, label: &str) -> ProgressBar {
    let bar = multi.add(ProgressBar::new(total));
    bar.set_style(
        ProgressStyle::with_template("{prefix:>18} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(label.to_owned());
    // Only draw once a run has lasted a second.
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

/// The bars' common home, on standard error.
pub fn progress() -> MultiProgress {
    MultiProgress::with_draw_target(ProgressDrawTarget::stderr_with_hz(5))
}

/// The error and its causes on one line, each cause once, in short
/// numbers: the workspace's
/// errors include their cause in their own message (so that `to_string`
/// is complete), and the chain repeats it; a cause already said is skipped.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    // Numbers as long as an input can make them, in a message another
    // crate wrote (serde's of a mistyped number), said short.
    quadcog_input::shorten_numbers(&message.replace('\n', " "))
}

/// Checks, before any measurement, that the document at `path` has the
/// generated table `marker` opens (so a missing marker costs nothing).
pub fn check_doc(path: &Path, marker: &str) -> Result<()> {
    let text = quadcog_input::read_text_to_rewrite(path, quadcog_input::MAX_DOC_BYTES)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    tables::splice_generated(&text, marker, "").map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(())
}

/// Writes `table` into the document at `path` in place of the generated
/// table `marker` opens, reading the document again (it may have changed
/// while the measurement ran); atomic.
pub fn write_into_doc(path: &Path, marker: &str, table: &str) -> Result<()> {
    let text = quadcog_input::read_text_to_rewrite(path, quadcog_input::MAX_DOC_BYTES)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let spliced = tables::splice_generated(&text, marker, table)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    write_file(path, |w| w.write_all(spliced.as_bytes()))?;
    eprintln!("wrote the table into {}", path.display());
    Ok(())
}

/// `--shard`, with `auto`'s K from the environment.
pub fn resolve_shard(shard: Option<ShardSpec>) -> Result<Option<Shard>> {
    shard
        .map(|spec| {
            spec.resolve(|name| std::env::var(name).ok()).map_err(|e| anyhow::anyhow!("--shard: {e}"))
        })
        .transpose()
}

/// The lock file a command holds in its `--out` while it writes there.
pub const LOCK_NAME: &str = ".quadcog-lock";

/// What a signal must undo of the command's `--out` (the one [`OutDir`]
/// of the process): its lock, and the directories [`out_dir`] made.
static HELD: Mutex<Option<Held>> = Mutex::new(None);

struct Held {
    out: PathBuf,
    lock: PathBuf,
    made: Option<PathBuf>,
    /// The outputs are in place.
    committed: bool,
}

impl Held {
    /// Removes the lock, then the directories made that are empty.
    fn release(&self) {
        let _ = std::fs::remove_file(&self.lock);
        let Some(top) = &self.made else { return };
        for dir in self.out.ancestors() {
            // remove_dir refuses a directory that is not empty.
            if std::fs::remove_dir(dir).is_err() || dir == top.as_path() {
                break;
            }
        }
    }
}

/// Makes `--out` ready before anything is computed: a directory (created
/// if missing, with its parents) that this process can write into and
/// that no other quadcog is writing into (its lock, [`LOCK_NAME`], holds
/// the writer's process id; a lock whose process is gone is taken over).
/// A file in its place, a directory that refuses a write, or a held lock
/// is one line now instead of an error after the computation.
///
/// Every file the command then writes, in `--out` or elsewhere, is staged
/// ([`quadcog_output::Staging`]): its temporary sibling until
/// [`OutDir::commit`] renames them all into place. A command that fails,
/// or a signal ([`interrupted`]), removes them, so either all of a
/// command's outputs are replaced or none are; the directories made here
/// go again too.
pub fn out_dir(out: &Path) -> Result<OutDir> {
    if out.exists() && !out.is_dir() {
        anyhow::bail!("--out {}: is a file, not a directory", out.display());
    }
    // The outermost directory this call makes, if any.
    let made =
        out.ancestors().take_while(|a| !a.as_os_str().is_empty() && !a.exists()).last().map(Path::to_owned);
    std::fs::create_dir_all(out)
        .map_err(|e| anyhow::anyhow!("--out {}: cannot create the directory: {e}", out.display()))?;
    let held = Held { out: out.to_owned(), lock: out.join(LOCK_NAME), made, committed: false };
    if let Err(e) = take_lock(&held.lock) {
        // Nothing of ours to remove but the directories made.
        Held { lock: PathBuf::new(), ..held }.release();
        return Err(e.context(format!("--out {}", out.display())));
    }
    *HELD.lock().unwrap_or_else(|e| e.into_inner()) = Some(held);
    // The guard releases the lock if the staging cannot open.
    let mut guard = OutDir { staging: None };
    guard.staging = Some(Staging::open()?);
    Ok(guard)
}

/// Creates `lock` holding this process's id; a lock of a process that is
/// gone (on Linux, no `/proc/PID`) is taken over.
fn take_lock(lock: &Path) -> Result<()> {
    for _ in 0..2 {
        match std::fs::OpenOptions::new().write(true).create_new(true).open(lock) {
            Ok(mut file) => {
                use std::io::Write;
                return file
                    .write_all(std::process::id().to_string().as_bytes())
                    .map_err(|e| anyhow::anyhow!("cannot write into it: {e}"));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                // Only a regular file is a lock (a FIFO would block the
                // read), and only its first bytes are read.
                let meta = std::fs::symlink_metadata(lock)?;
                anyhow::ensure!(
                    meta.is_file(),
                    "{} is not a lock quadcog wrote (a folder, a link or a device): remove it",
                    lock.display()
                );
                let mut head = Vec::new();
                std::fs::File::open(lock)
                    .and_then(|f| std::io::Read::read_to_end(&mut std::io::Read::take(f, 32), &mut head))
                    .ok();
                let pid = String::from_utf8_lossy(&head).trim().parse::<u32>().ok();
                let gone = Path::new("/proc/self").exists()
                    && pid.is_some_and(|p| !Path::new(&format!("/proc/{p}")).exists());
                if !gone {
                    let who = pid.map_or("it holds no process id".to_owned(), |p| format!("process {p}"));
                    anyhow::bail!(
                        "another quadcog ({who}) is writing into it; if none is, remove {}",
                        lock.display()
                    );
                }
                let _ = std::fs::remove_file(lock);
            }
            Err(e) => anyhow::bail!("cannot write into it: {e}"),
        }
    }
    anyhow::bail!("cannot take {}: another process keeps making it", lock.display())
}

/// `--out` as [`out_dir`] made it: the staging of the command's outputs
/// and the lock. Dropped without [`OutDir::commit`], it removes what was
/// written, then the lock and the directories it made that are empty.
pub struct OutDir {
    staging: Option<Staging>,
}

impl OutDir {
    /// Replaces the outputs by what the command wrote, all of them (a
    /// final path that is a directory replaces none); returns how many.
    pub fn commit(mut self) -> Result<usize> {
        let staging = self.staging.take().context("the outputs were committed already")?;
        // Held through the renames, so that a signal sees them done or
        // not begun.
        let mut held = HELD.lock().unwrap_or_else(|e| e.into_inner());
        let n = staging.commit()?;
        if let Some(h) = held.as_mut() {
            h.committed = true;
        }
        Ok(n)
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        // The staged files first: the directories may then be empty.
        drop(self.staging.take());
        if let Some(held) = HELD.lock().unwrap_or_else(|e| e.into_inner()).take() {
            held.release();
        }
    }
}

/// On a signal: removes every staged output and the lock, and says so in
/// one line. What the signal handler calls before the process exits.
pub fn interrupted() {
    // First `--out`'s state: this waits for a commit under way.
    let held = HELD.lock().unwrap_or_else(|e| e.into_inner()).take();
    let removed = quadcog_output::abandon_staged();
    // Not eprintln: a closed standard error must not stop the exit.
    use std::io::Write;
    let mut err = std::io::stderr();
    let _ = match held {
        Some(held) if held.committed => {
            held.release();
            writeln!(err, "interrupted: the outputs in {} were written in full", held.out.display())
        }
        Some(held) => {
            held.release();
            writeln!(
                err,
                "interrupted: nothing written ({removed} unfinished outputs removed); {} holds what it held before",
                held.out.display()
            )
        }
        None => writeln!(err, "interrupted: nothing written"),
    };
}
