//! `quadcog`: run the paper's scenarios through the equation model and the
//! rapier assemblies, compare them, and report.
//!
//! ```text
//! quadcog compare paper-payload-0.2kg --out out/
//! quadcog run paper-payload-0.2kg --model welded --out out/
//! quadcog scenarios
//! quadcog data
//! quadcog golden [--update]
//! quadcog claims
//! quadcog mutants
//! quadcog sweep --out out/
//! quadcog inspect paper-payload-0.2kg --json
//! quadcog export paper-payload-0.2kg --format mjcf --out out/paper.xml
//! quadcog import vehicle.urdf --like fixtures/vehicles/paper.toml --rotors a,b,c,d --out vehicle.toml
//! ```

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::Ordering;

use clap::{Parser, Subcommand};
use quadcog_registry::Registry;

use common::{DEFAULT_MAX_DURATION, DEFAULT_MAX_STEPS, INTERRUPTED, POLLING, VERSION, one_line};
use quadcog::{cmd, common};

#[derive(Parser)]
#[command(
    name = "quadcog",
    version = VERSION,
    about = "Cross-validate a quadrotor's equation model against a rapier multibody model"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Longest simulated time a scenario may ask for, s: a longer one is
    /// refused before anything runs (a study holds its runs' trajectories,
    /// 136 bytes a tick each).
    #[arg(long, global = true, default_value_t = DEFAULT_MAX_DURATION)]
    max_duration: f64,
    /// Most integration steps a command may ask for (ticks x steps a tick
    /// x refinements x models x cells), counted before anything flies:
    /// more is refused saying the count (docs/robustness.md).
    #[arg(long, global = true, default_value_t = DEFAULT_MAX_STEPS)]
    max_steps: f64,
    /// A folder of outside engines (each `NAME/engine.toml`), or one
    /// engine's folder; repeatable. QUADCOG_ENGINES adds more
    /// (':'-separated); the shipped `engines/` of the data directory
    /// (`quadcog data`) are always read (docs/engines.md).
    #[arg(long, global = true, value_name = "DIR")]
    engines: Vec<std::path::PathBuf>,
    /// The models to fly, comma-separated: the built-ins (equations,
    /// compound, welded) by default; outside engines by their names. The
    /// reference (equations) is always flown.
    #[arg(long, global = true, value_delimiter = ',', value_name = "LIST")]
    models: Vec<String>,
}

/// The values of `--engines` and `--models` on the command line, as clap
/// reads them before the registry exists (the registry they make is what
/// clap then offers `run --model`): the same command line parsed by the
/// same `Cli`, its errors left for the full parse to say. Arguments are
/// the operating system's: a folder may be named by bytes that are not
/// UTF-8; a `--models` list that is not UTF-8 is read as none here, and
/// refused by the full parse in one line.
fn prescan(args: &[std::ffi::OsString]) -> (Vec<std::path::PathBuf>, Vec<String>) {
    use clap::CommandFactory;
    let command = Cli::command().ignore_errors(true).disable_help_flag(true).disable_version_flag(true);
    let Ok(matches) = command.try_get_matches_from(args) else { return (Vec::new(), Vec::new()) };
    let engines = matches.get_many::<std::path::PathBuf>("engines").into_iter().flatten().cloned().collect();
    let models = matches
        .get_many::<String>("models")
        .into_iter()
        .flatten()
        .map(|m| m.trim().to_owned())
        .filter(|m| !m.is_empty())
        .collect();
    (engines, models)
}

/// The registry of this process: the built-ins, then every outside engine
/// of the shipped folder, QUADCOG_ENGINES and `--engines`, flying the
/// built-ins or `--models` ([`quadcog_models::with_engines`]).
fn registry(engines: &[std::path::PathBuf], models: &[String]) -> anyhow::Result<Registry> {
    for dir in engines {
        anyhow::ensure!(dir.is_dir(), "--engines {}: no such folder", dir.display());
    }
    let registry = quadcog_models::with_engines(engines).map_err(anyhow::Error::msg)?;
    quadcog_models::flying(&registry, models).map_err(|e| anyhow::anyhow!("--models: {e}"))
}

/// The commands, in the order `quadcog --help` lists them.
#[derive(Subcommand)]
enum Command {
    Run(cmd::run::Args),
    Compare(cmd::compare::Args),
    Power(cmd::power::Args),
    Campaign(cmd::campaign::Args),
    Agreement(cmd::agreement::Args),
    Effects(cmd::effects::Args),
    Events(cmd::events::Args),
    Scenarios(cmd::scenarios::Args),
    Golden(cmd::golden::Args),
    Mutants(cmd::mutants::Args),
    Sweep(cmd::sweep::Args),
    Merge(cmd::merge::Args),
    Linearise(cmd::linearise::Args),
    Inspect(cmd::inspect::Args),
    Check(cmd::check::Args),
    Export(cmd::export::Args),
    Import(cmd::import::Args),
    Claims(cmd::claims::Args),
    Data(cmd::data::Args),
}

/// The command line, its model arguments offering the models of
/// `registry`; one a command line clap refuses, as one line: its message
/// without the usage block clap appends (help and version print as clap
/// prints them).
fn parse(registry: &Registry) -> Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    use clap::{CommandFactory, FromArgMatches};
    let names: Vec<String> = registry.registered().into_iter().map(str::to_owned).collect();
    let command = Cli::command().mut_subcommand("run", |c| {
        c.mut_arg("model", |a| a.value_parser(clap::builder::PossibleValuesParser::new(names)))
    });
    command.try_get_matches().and_then(|m| Cli::from_arg_matches(&m)).map_err(|e| {
        if matches!(
            e.kind(),
            ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        ) {
            e.exit();
        }
        let text = e.to_string();
        let said: Vec<&str> = text
            .lines()
            .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        eprintln!("{} (quadcog help lists the arguments)", said.join(" "));
        ExitCode::from(2)
    })
}

fn main() -> ExitCode {
    // The shipped data: a checkout's, QUADCOG_DATA's, or this binary's own
    // copy, unpacked on first use.
    let data = match quadcog_shipped::ready() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            return ExitCode::from(2);
        }
    };
    // The models every command runs: the one registry of the process.
    let (engines, models) = prescan(&std::env::args_os().collect::<Vec<_>>());
    let registry = match registry(&engines, &models) {
        Ok(r) => Arc::new(r),
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            return ExitCode::from(2);
        }
    };
    let cli = match parse(&registry) {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    if !(cli.max_duration.is_finite() && cli.max_duration > 0.0) {
        eprintln!(
            "error: --max-duration must be a positive number of seconds, got {}",
            quadcog_input::short(cli.max_duration)
        );
        return ExitCode::from(2);
    }
    if !(cli.max_steps.is_finite() && cli.max_steps >= 1.0) {
        eprintln!(
            "error: --max-steps must be a number of steps, 1 or more, got {}",
            quadcog_input::short(cli.max_steps)
        );
        return ExitCode::from(2);
    }
    let cx = common::Invocation { registry, data, max_duration: cli.max_duration, max_steps: cli.max_steps };
    // On SIGINT, SIGTERM or SIGHUP: `run` stops at its next check and
    // ends with its error, exit 130; any other command, or a `run` that
    // has not stopped within STOP_GRACE (a tick that never ends: a second
    // signal does not wait), removes its staged outputs and its lock,
    // says so in one line, and exits 130. A failure to install the
    // handler changes nothing.
    let _ = ctrlc::set_handler(|| {
        if POLLING.load(Ordering::SeqCst) && !INTERRUPTED.swap(true, Ordering::SeqCst) {
            // The process ends while this thread sleeps if `run` stops.
            std::thread::sleep(STOP_GRACE);
        }
        // The command's own thread must not end first (an engine killed
        // here fails its read: that error is not the exit).
        ENDING.store(true, Ordering::SeqCst);
        common::interrupted();
        quadcog_engines::end_all();
        std::process::exit(130);
    });
    // A reader that closes standard output early (`quadcog inspect ... |
    // head`) makes `println!` panic on the broken pipe. That is no bug: the
    // panic unwinds (the staged outputs and the lock go, as on a signal),
    // says nothing, and the process exits 141 as a Unix tool ended by
    // SIGPIPE does. Any other panic is reported as usual. Which it is, the
    // pipe says (`stdout_reader_gone`), not the panic's words.
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !stdout_reader_gone() {
            report(info);
        }
    }));
    let dispatched = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli.command, &cx)));
    // Interrupted: the handler is ending the process with 130.
    while ENDING.load(Ordering::SeqCst) {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    // Engine processes kept for runs that did not come end with the command.
    // After a signal they are killed at once: the grace is the handler's.
    if INTERRUPTED.load(Ordering::SeqCst) {
        quadcog_engines::end_all();
    } else {
        quadcog_engines::end_idle();
    }
    let result = match dispatched {
        Ok(result) => result,
        Err(_) if stdout_reader_gone() => return ExitCode::from(141),
        Err(payload) => std::panic::resume_unwind(payload),
    };
    match result {
        Ok(exit) => exit.into(),
        // `run` stopped by a signal: its error says when.
        Err(e) if INTERRUPTED.load(Ordering::SeqCst) => {
            eprintln!("{}", one_line(&e));
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// How long `run` has, after a signal, to stop by itself at its next
/// check (every tick) before the signal handler ends the process: a tick
/// may never end (an acknowledged `rk4_steps` of billions).
const STOP_GRACE: std::time::Duration = std::time::Duration::from_millis(900);

/// Set by the signal handler as it ends the process: the command's thread
/// then waits for that exit instead of returning its own.
static ENDING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether standard output's reader has gone: poll(2) says `POLLERR` for
/// the write end of a pipe whose read end is closed (a file, a terminal or
/// a pipe still read says no such thing), so that a panic there is
/// `println!`'s on the broken pipe.
fn stdout_reader_gone() -> bool {
    let mut out = libc::pollfd { fd: libc::STDOUT_FILENO, events: libc::POLLOUT, revents: 0 };
    // SAFETY: one valid pollfd for the length of the call; a zero timeout.
    let ready = unsafe { libc::poll(&mut out, 1, 0) };
    ready > 0 && out.revents & libc::POLLERR != 0
}

/// Runs one command.
fn dispatch(command: Command, cx: &common::Invocation) -> anyhow::Result<common::Exit> {
    match command {
        Command::Run(args) => cmd::run::run(args, cx),
        Command::Compare(args) => cmd::compare::run(args, cx),
        Command::Power(args) => cmd::power::run(args, cx),
        Command::Campaign(args) => cmd::campaign::run(args, cx),
        Command::Agreement(args) => cmd::agreement::run(args, cx),
        Command::Effects(args) => cmd::effects::run(args, cx),
        Command::Events(args) => cmd::events::run(args, cx),
        Command::Scenarios(args) => cmd::scenarios::run(args, cx),
        Command::Golden(args) => cmd::golden::run(args, cx),
        Command::Mutants(args) => cmd::mutants::run(args, cx),
        Command::Sweep(args) => cmd::sweep::run(args, cx),
        Command::Merge(args) => cmd::merge::run(args, cx),
        Command::Linearise(args) => cmd::linearise::run(args, cx),
        Command::Inspect(args) => cmd::inspect::run(args, cx),
        Command::Check(args) => cmd::check::run(args, cx),
        Command::Export(args) => cmd::export::run(args, cx),
        Command::Import(args) => cmd::import::run(args),
        Command::Claims(args) => cmd::claims::run(args, cx),
        Command::Data(args) => cmd::data::run(args, &cx.data),
    }
}
