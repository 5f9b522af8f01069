//! `quadcog`: run the paper's scenarios through the equation model and the
//! rapier assemblies, compare them, and report.
//!
//! ```text
//! quadcog compare paper-payload-0.2kg --out out/
//! quadcog run paper-payload-0.2kg --model welded --out out/
//! quadcog scenarios
//! quadcog golden [--update]
//! quadcog claims
//! quadcog mutants
//! quadcog sweep --out out/
//! quadcog inspect paper-payload-0.2kg --json
//! quadcog export paper-payload-0.2kg --format mjcf --out out/paper.xml
//! quadcog import vehicle.urdf --like fixtures/vehicles/paper.toml --rotors a,b,c,d --out vehicle.toml
//! ```

use std::collections::HashMap;
use std::num::NonZeroU64;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::Duration;

use anyhow::{Context, Result};
use clap::builder::TypedValueParser;
use clap::{Parser, Subcommand};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadcog_control_studies::claims::ClaimsStudy;
use quadcog_control_studies::linear::linearise;
use quadcog_control_studies::sweep::{Class, GridAxis, SweepGrid, run_cell, run_cells};
use quadcog_harness::golden::{check_golden, departures, read_golden, write_golden};
use quadcog_harness::output::csv_name;
use quadcog_harness::output::write_file;
use quadcog_harness::scenario::shipped_names;
use quadcog_harness::shard::ShardSpec;
use quadcog_harness::study::{Depth, run_study, study_runs};
use quadcog_harness::verdict::{DEFAULT_MAX_LEVELS, Outcome};
use quadcog_harness::{CsvRows, ModelKind, Run, Sample, Scenario, Slip, Step, simulate};
use quadcog_harness::{Payload, Vector3};
use quadcog_mutants::Mutant;
use quadcog_mutants::power::{measure, standard_probes};
use quadcog_plant::BodyState;
use quadcog_report::claims::claims_document;
use quadcog_report::golden::Moved;
use quadcog_report::study::write_study;
use quadcog_report::sweep::write_sweep;
use quadcog_report::tables;
use quadcog_vehicle::Vehicle;

mod campaign;
mod shards;

/// The version `--version` prints, with the build's commit.
const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("QUADCOG_COMMIT"), ")");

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
}

/// Default of `--max-duration`, s: ten minutes of simulated time, 600,000
/// ticks at 1 ms, 82 MB a trajectory held in memory (a `compare` holds a
/// dozen), and about a minute of a welded run per minute simulated.
const DEFAULT_MAX_DURATION: f64 = 600.0;

/// `--max-duration`, set once in `main`.
static MAX_DURATION: OnceLock<f64> = OnceLock::new();

/// Set by the first Ctrl-C: `run` stops at the next tick and removes its
/// partial file; other commands exit at once (their files are written
/// atomically, so none is left half-written under its name).
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// Whether a command is polling [`INTERRUPTED`] (else Ctrl-C exits).
static POLLING: AtomicBool = AtomicBool::new(false);

/// A shipped scenario or a file, refused if it asks for more simulated time
/// than `--max-duration`.
fn load(name_or_path: &str) -> Result<Scenario> {
    let scenario = Scenario::resolve(name_or_path)?;
    let max = *MAX_DURATION.get().unwrap_or(&DEFAULT_MAX_DURATION);
    let duration = scenario.ticks() as f64 * scenario.ts();
    anyhow::ensure!(
        duration <= max,
        "{}: duration: {duration} s exceeds the limit of {max} s (raise it with --max-duration)",
        scenario.origin().display()
    );
    Ok(scenario)
}

/// The model names clap offers: `ModelKind`'s one list.
fn model_parser() -> impl TypedValueParser<Value = ModelKind> {
    let names: Vec<&'static str> = ModelKind::all().iter().map(|m| m.name()).collect();
    clap::builder::PossibleValuesParser::new(names).try_map(|s| s.parse::<ModelKind>())
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario through one model; writes `DIR/MODEL-SCENARIO.csv`.
    Run {
        /// A shipped scenario name (see `quadcog scenarios`) or a TOML file.
        scenario: String,
        /// The model.
        #[arg(long, value_parser = model_parser(), default_value = "equations")]
        model: ModelKind,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Keep every Nth row (the first and the last always).
        #[arg(long, default_value_t = NonZeroU64::MIN)]
        every: NonZeroU64,
    },
    /// Run every model, judge the engines on their convergence sequence, write
    /// CSVs, plots, report.md and verdict.json; exit 0 pass, 1 fail, 3
    /// inconclusive.
    Compare {
        /// A shipped scenario name or a TOML file.
        scenario: String,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Only the quick screen: one run per model at its own engine step
        /// against fixed screening tolerances (no verdict).
        #[arg(long)]
        quick: bool,
        /// Make one model wrong on purpose: MODEL:PATH=FACTOR multiplies one
        /// number of that model's copy of the vehicle or payload (PATH as in
        /// the vehicle file, arrays 0-based: `part.NAME.mass`,
        /// `part.NAME.inertia.I`, `part.NAME.position.I`,
        /// `rotor.INDEX.joint.I`, `rotor.INDEX.motor.mass`,
        /// `rotor.INDEX.propeller.mass`, `rotor.INDEX.reaction_sign`,
        /// `payload.mass`, `payload.position.I`). Repeatable.
        #[arg(long, value_parser = parse_slip)]
        slip: Vec<Slip>,
    },
    /// Measure the verdict's detection power: for each number of a standard
    /// list, the smallest slip (by decades) the verdict catches, with the
    /// slip in each model in turn. Writes DIR/power-SCENARIO.md and .csv.
    Power {
        /// A shipped scenario name or a TOML file.
        scenario: String,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Only the probes whose path contains this text.
        #[arg(long)]
        only: Option<String>,
        /// Fly the scenario for this many seconds instead of its own
        /// duration (a whole number of controller periods).
        #[arg(long)]
        duration: Option<f64>,
        /// Also write the table into this markdown file, in place of the
        /// table under the line that names this very command (`<!--
        /// generated by ... -->`, up to `<!-- end of generated table -->`).
        #[arg(long, value_name = "FILE", conflicts_with = "shard")]
        doc: Option<PathBuf>,
        /// Measure only shard K of N of the probes (0-based; `auto/N` takes
        /// K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX) and write
        /// DIR/power-shard-K-of-N.json; `quadcog merge` joins the shards.
        #[arg(long, value_name = "K/N")]
        shard: Option<ShardSpec>,
    },
    /// The verdict's false-alarm and miss rates on N scenarios drawn from
    /// a stated envelope (docs/scale-out.md), each judged with the models
    /// as they are and with one slip; writes DIR/campaign.csv and
    /// DIR/campaign.md. With --case ID --emit FILE.toml: writes case ID as
    /// a scenario file instead.
    Campaign {
        /// Cases to draw (ids 0 to N-1).
        #[arg(long, required_unless_present = "case")]
        cases: Option<u64>,
        /// The seed: case ID of seed S is the same case everywhere.
        #[arg(long)]
        seed: u64,
        /// The relative size of the slip each case carries in its second
        /// verdict.
        #[arg(long, default_value_t = quadcog_mutants::campaign::DEFAULT_SLIP)]
        slip: f64,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Run only shard K of N of the cases (0-based; `auto/N` from
        /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX); writes
        /// DIR/campaign-shard-K-of-N.json beside the shard's own files.
        #[arg(long, value_name = "K/N", conflicts_with = "case")]
        shard: Option<ShardSpec>,
        /// With --emit: the case to write.
        #[arg(long, requires = "emit", conflicts_with = "cases")]
        case: Option<u64>,
        /// Write case --case as this scenario file (and its vehicle beside
        /// it, FILE-vehicle.toml); prints the --slip to add.
        #[arg(long, value_name = "FILE.toml", requires = "case")]
        emit: Option<PathBuf>,
    },
    /// Every shipped scenario through the verdict (three refinements): per
    /// scenario the window, the amplification, each engine's outcome and
    /// worst column, the observed orders. Prints markdown; --doc FILE also
    /// writes it in place of FILE's table under the line naming
    /// `quadcog agreement`.
    Agreement {
        /// The markdown file to write the table into.
        #[arg(long, value_name = "FILE")]
        doc: Option<PathBuf>,
    },
    /// What each effect beyond the paper (docs/model.md section 8) does to a
    /// scenario, with and without its payload: the equation model on the
    /// paper's plant, with motor lag, with drag in still air and in wind,
    /// and with every effect. Prints the claims' metrics as markdown and
    /// writes DIR/effects-SCENARIO.md and two figures.
    Effects {
        /// A shipped scenario name or a TOML file (its own effects are
        /// replaced by each variant's).
        #[arg(long, default_value = "paper-payload-0.2kg")]
        scenario: String,
        /// The vehicle file whose `[motor]` and `[aero]` give the effects'
        /// numbers.
        #[arg(long, default_value = "fixtures/vehicles/paper-all-effects.toml")]
        effects: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// What each payload change of a scenario does: its transient against
    /// the run without it, with the controller compensating the
    /// payload-free mass and told the mass aboard. Writes
    /// DIR/events-SCENARIO.md and a figure.
    Events {
        /// A shipped scenario name or a TOML file (with `[[event]]`s).
        scenario: String,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// List the shipped scenarios.
    Scenarios,
    /// Check every shipped scenario against its goldens, or rewrite them.
    Golden {
        /// Rewrite the goldens from fresh runs.
        #[arg(long)]
        update: bool,
        /// Write DIR/golden-diff.md (per channel: first departure, largest
        /// and when) and a figure per model and scenario that moved.
        #[arg(long, value_name = "DIR", conflicts_with = "update")]
        diff: Option<PathBuf>,
        /// Only this shipped scenario (e.g. to write the goldens of a new
        /// one without rewriting the others).
        #[arg(long)]
        scenario: Option<String>,
    },
    /// Run the deliberately wrong equation models of the mutation guard
    /// against the compound assembly on every shipped scenario.
    Mutants {
        /// Also write the table into this markdown file, in place of the
        /// table under the line naming `quadcog mutants`.
        #[arg(long, value_name = "FILE")]
        doc: Option<PathBuf>,
    },
    /// The stability envelope: run the paper's controller and references
    /// with a grid of payloads (mass by position) through the equation model,
    /// in parallel; writes DIR/sweep.csv and heat maps.
    Sweep {
        /// Scenario giving the references, gains and limits (its payload is
        /// replaced by each cell's).
        #[arg(long, default_value = "paper-payload-0.2kg")]
        scenario: String,
        /// Payload masses, kg: START:END:COUNT or one value.
        #[arg(long, default_value = "0:0.8:25", value_parser = parse_axis, allow_hyphen_values = true)]
        mass: GridAxis,
        /// Payload x in {B}, m.
        #[arg(long, default_value = "-0.1:0.1:20", value_parser = parse_axis, allow_hyphen_values = true)]
        x: GridAxis,
        /// Payload y in {B}, m.
        #[arg(long, default_value = "0", value_parser = parse_axis, allow_hyphen_values = true)]
        y: GridAxis,
        /// Payload z in {B}, m.
        #[arg(long, default_value = "-0.3:0:20", value_parser = parse_axis, allow_hyphen_values = true)]
        z: GridAxis,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Run only shard K of N (0-based; `auto/N` takes K from
        /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX) and write
        /// DIR/sweep-shard-K-of-N.json; `quadcog merge` joins the shards.
        #[arg(long, value_name = "K/N")]
        shard: Option<ShardSpec>,
    },
    /// Join the shards of a sharded run (`--shard K/N`) into exactly the
    /// files the unsharded command writes.
    Merge {
        /// The shards' output directories (each holds `*-shard-K-of-N.json`).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Linearise the closed loop about hover trim along a line of payload
    /// masses and compare its stability with the sweep's classification.
    Linearise {
        /// Scenario giving the vehicle, gains and references.
        #[arg(long, default_value = "paper-payload-0.2kg")]
        scenario: String,
        /// Payload masses, kg: START:END:COUNT.
        #[arg(long, default_value = "0:0.8:17", value_parser = parse_axis, allow_hyphen_values = true)]
        mass: GridAxis,
        /// Payload position in {B}, m.
        #[arg(long, num_args = 3, default_values_t = [0.1, 0.0, -0.15], allow_negative_numbers = true)]
        position: Vec<f64>,
    },
    /// The composite mass properties of a vehicle (with a scenario's
    /// payload): mass, the CoG from O, the inertia about O and about the
    /// CoG, the principal axes, whether the composite and each part is a
    /// physical rigid body, the rotor points and a table of the parts.
    Inspect {
        /// A vehicle file, or a shipped scenario name or scenario file.
        vehicle: String,
        /// Print one JSON object instead of text (keys in docs/interop.md).
        #[arg(long)]
        json: bool,
    },
    /// Write a vehicle (with a scenario's payload) as MJCF for MuJoCo or as
    /// URDF for ROS tools, with the exact numbers of every part
    /// (docs/interop.md).
    Export {
        /// A vehicle file, or a shipped scenario name or scenario file.
        vehicle: String,
        /// The format.
        #[arg(long, value_enum)]
        format: ExportFormat,
        /// The file to write (atomically).
        #[arg(long)]
        out: PathBuf,
    },
    /// Read a vehicle from a URDF: its parts from the links' `<inertial>`
    /// (through the fixed joints, at the root link's frame O), the rotor
    /// points from the named links, the actuator, reaction signs, `[motor]`
    /// and `[aero]` from the vehicle file it is like.
    Import {
        /// The URDF file.
        urdf: PathBuf,
        /// The vehicle file whose actuator, reaction signs, `[motor]` and
        /// `[aero]` the new vehicle takes (read before --out is written; it
        /// may be the same file).
        #[arg(long)]
        like: PathBuf,
        /// The links at the propeller joints, in motor order (front, right,
        /// rear, left), comma separated.
        #[arg(long, value_delimiter = ',', num_args = 1)]
        rotors: Vec<String>,
        /// The vehicle file to write (atomically).
        #[arg(long)]
        out: PathBuf,
    },
    /// Measure the paper's claims (docs/model.md section 7) on the shipped
    /// scenarios (20 s and 60 s runs, and the controller knowing the mass)
    /// and print docs/paper-claims.md as markdown
    Claims {
        /// Write the document to this file (atomically) instead of standard
        /// output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The formats `quadcog export` writes.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    /// MuJoCo's MJCF.
    Mjcf,
    /// The ROS Unified Robot Description Format.
    Urdf,
}

/// A vehicle file (a TOML file with `[[rotor]]`s), or a scenario's vehicle
/// with its payload aboard; with the label the export's header gives.
fn load_vehicle(arg: &str) -> Result<(Vehicle, String)> {
    let path = Path::new(arg);
    if path.is_file() {
        let text = std::fs::read_to_string(path).with_context(|| format!("{arg}: cannot read"))?;
        let is_vehicle = text.parse::<toml::Table>().is_ok_and(|t| t.contains_key("rotor"));
        if is_vehicle {
            return Ok((Vehicle::from_toml_str(&text, path)?, arg.to_owned()));
        }
    }
    let scenario = load(arg)?;
    let label = format!("the scenario {}", scenario.name());
    Ok((scenario.vehicle().clone(), label))
}

fn inspect(arg: &str, json: bool) -> Result<()> {
    let (vehicle, _) = load_vehicle(arg)?;
    let report = quadcog_interop::inspect(&vehicle);
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{report}");
    }
    Ok(())
}

fn export(arg: &str, format: ExportFormat, out: &Path) -> Result<()> {
    let (vehicle, label) = load_vehicle(arg)?;
    let text = match format {
        ExportFormat::Mjcf => quadcog_interop::to_mjcf(&vehicle, &label),
        ExportFormat::Urdf => quadcog_interop::to_urdf(&vehicle, &label)?,
    };
    write_file(out, |w| w.write_all(text.as_bytes()))?;
    let flagged = quadcog_interop::inspect(&vehicle).parts.into_iter().filter(|p| !p.physical);
    let flagged: Vec<String> = flagged.map(|p| p.name).collect();
    println!("wrote {} ({} bytes)", out.display(), text.len());
    if !flagged.is_empty() {
        println!(
            "note: not a physical rigid body, written exactly and flagged in the file: {} \
             (docs/interop.md: loading it in MuJoCo)",
            flagged.join(", ")
        );
    }
    Ok(())
}

fn import(urdf: &Path, like: &Path, rotors: &[String], out: &Path) -> Result<()> {
    let rotors: [String; 4] = rotors.to_vec().try_into().map_err(|r: Vec<String>| {
        anyhow::anyhow!("--rotors: expected 4 link names (motors 1..4), got {}", r.len())
    })?;
    // Both inputs are read before the output is written: --like may be --out.
    let like = Vehicle::load(like)?;
    let text = std::fs::read_to_string(urdf).with_context(|| format!("{}: cannot read", urdf.display()))?;
    let origin = urdf.display().to_string();
    let spec = quadcog_interop::from_urdf(&text, &origin, like.spec(), &rotors)?;
    let vehicle = Vehicle::from_spec(&spec, out)?;
    let body = toml::to_string(&spec)?;
    let header = format!(
        "# Written by quadcog import from {origin} (rotors {}) with the actuator of {}.\n\
         # Parts are the URDF's links at O (its root link's frame); re-run the import to refresh.\n\n",
        rotors.join(","),
        like.origin().display()
    );
    write_file(out, |w| w.write_all(header.as_bytes()).and_then(|()| w.write_all(body.as_bytes())))?;
    let mp = vehicle.mass_properties();
    println!(
        "wrote {} ({} parts, {:.6} kg, CoG ({:.6}, {:.6}, {:.6}) m from O)",
        out.display(),
        vehicle.parts().len(),
        mp.mass,
        mp.p_OC_B.x,
        mp.p_OC_B.y,
        mp.p_OC_B.z
    );
    Ok(())
}

fn bar(multi: &MultiProgress, total: u64, label: &str) -> ProgressBar {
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

/// The error and its causes on one line, each cause once: the workspace's
/// errors include their cause in their own message (so that `to_string`
/// is complete), and the chain repeats it; a cause already said is skipped.
fn one_line(e: &anyhow::Error) -> String {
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
    message.replace('\n', " ")
}

fn progress() -> MultiProgress {
    MultiProgress::with_draw_target(ProgressDrawTarget::stderr_with_hz(5))
}

/// Rows a batch carries from the simulating thread to the writing one.
const ROW_BATCH: usize = 2048;
/// Batches in flight between the two threads: the memory a run holds
/// (8 x 2048 rows x 136 bytes, 2.2 MB) whatever its duration.
const BATCHES_IN_FLIGHT: usize = 8;

/// Streams the run's rows to the file: one thread simulates and hands the
/// rows it keeps over in batches, the calling thread formats and writes
/// them (the exact shortest round-trip text of every number costs more
/// than the simulation). Memory does not grow with the duration; a
/// divergence, an I/O error or Ctrl-C leaves no file.
fn run(scenario: &str, model: ModelKind, out: &Path, every: NonZeroU64) -> Result<()> {
    let scenario = load(scenario)?;
    let multi = progress();
    let pb = bar(&multi, scenario.ticks(), model.name());
    let path = out.join(csv_name(model.name(), scenario.name()));
    let (ts, ticks, every) = (scenario.ts(), scenario.ticks(), every.get());
    let mut failure: Option<anyhow::Error> = None;
    POLLING.store(true, Ordering::SeqCst);
    let written = write_file(&path, |w| {
        let mut rows = CsvRows::new(w)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Sample>>(BATCHES_IN_FLIGHT);
        let (scenario, pb) = (&scenario, &pb);
        std::thread::scope(|threads| {
            let simulating = threads.spawn(move || {
                let mut plant = model.build(scenario);
                let mut batch = Vec::with_capacity(ROW_BATCH);
                let ended =
                    simulate(plant.as_mut(), scenario, &BodyState::at_rest_level(), &mut |s: &Step| {
                        if s.k.is_multiple_of(every) || s.k == ticks {
                            batch.push(s.sample());
                            // The writer has stopped (an I/O error): so do we.
                            if batch.len() == ROW_BATCH
                                && tx
                                    .send(std::mem::replace(&mut batch, Vec::with_capacity(ROW_BATCH)))
                                    .is_err()
                            {
                                return ControlFlow::Break(());
                            }
                        }
                        if s.k.is_multiple_of(1000) {
                            pb.set_position(s.k);
                            if INTERRUPTED.load(Ordering::SeqCst) {
                                return ControlFlow::Break(());
                            }
                        }
                        ControlFlow::Continue(())
                    });
                if ended.as_ref().is_ok_and(|e| e.is_continue()) && !batch.is_empty() {
                    // A failed send means the writer stopped: its error wins.
                    let _ = tx.send(batch);
                }
                ended
            });
            let mut io_error = None;
            for batch in rx {
                if let Some(e) = batch.iter().map(|s| rows.write(s)).find_map(|r| r.err()) {
                    io_error = Some(e);
                    break; // dropping the receiver stops the simulation
                }
            }
            let ended = simulating.join().expect("the simulating thread does not panic");
            if let Some(e) = io_error {
                return Err(e);
            }
            match ended {
                Ok(ControlFlow::Continue(())) => Ok(()),
                Ok(ControlFlow::Break(k)) => {
                    failure =
                        Some(anyhow::anyhow!("interrupted at t = {:.3} s; nothing written", k as f64 * ts));
                    Err(std::io::Error::other("interrupted"))
                }
                Err(e) => {
                    failure = Some(e.into());
                    Err(std::io::Error::other("diverged"))
                }
            }
        })?;
        rows.finish().map(|_| ())
    });
    pb.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    written?;
    println!("wrote {}", path.display());
    Ok(())
}

fn parse_slip(text: &str) -> Result<Slip, String> {
    text.parse()
}

fn compare(scenario: &str, slips: &[Slip], out: &Path, depth: Depth) -> Result<Outcome> {
    let mut scenario = load(scenario)?;
    for slip in slips {
        scenario = scenario.with_slip(slip)?;
    }
    // A study holds every run's trajectory: say how much.
    let runs = study_runs(depth).len();
    let per_tick = std::mem::size_of::<Sample>() + std::mem::size_of::<quadcog_harness::Command>();
    let bytes = runs as f64 * (scenario.ticks() + 1) as f64 * per_tick as f64;
    eprintln!(
        "holding {runs} trajectories of {} samples in memory: {:.0} MB (each refinement level adds two more)",
        scenario.ticks() + 1,
        bytes / 1e6
    );
    let multi = progress();
    // One bar per run, created when the run first reports (refinement adds
    // runs while the study goes on).
    let bars: Mutex<HashMap<String, ProgressBar>> = Mutex::new(HashMap::new());
    for key in study_runs(depth) {
        bars.lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key.label(), bar(&multi, scenario.ticks(), &key.label()));
    }
    let study = run_study(&scenario, depth, &|key, k| {
        let mut bars = bars.lock().unwrap_or_else(|e| e.into_inner());
        bars.entry(key.label())
            .or_insert_with(|| bar(&multi, scenario.ticks(), &key.label()))
            .set_position(k);
    });
    bars.into_inner().unwrap_or_else(|e| e.into_inner()).values().for_each(ProgressBar::finish_and_clear);
    let files = write_study(out, &study)?;
    for (outcome, line) in study.verdicts() {
        println!("{} {line}", outcome.label());
    }
    println!(
        "{}; wrote {} files to {} (report: {})",
        study.outcome().label(),
        files.len(),
        out.display(),
        out.join("report.md").display()
    );
    Ok(study.outcome())
}

/// What `power` did.
enum PowerOutcome {
    /// The table was written.
    Written,
    /// The unslipped verdict does not PASS: nothing to measure (exit 3).
    BaselineNotPassing,
}

fn power(
    name: &str,
    out: &Path,
    only: Option<&str>,
    duration: Option<f64>,
    doc: Option<&Path>,
    shard: Option<ShardSpec>,
) -> Result<PowerOutcome> {
    let shard = resolve_shard(shard)?;
    let mut scenario = load(name)?;
    if let Some(d) = duration {
        scenario = scenario.with_duration(d)?;
    }
    // The document's table must be the one this command writes: read and
    // check it first, so a missing marker costs no measurement.
    let command = tables::power_command(name, duration, only);
    let marker = tables::generated_marker(&command);
    if let Some(path) = doc {
        check_doc(path, &marker)?;
    }
    let probes: Vec<_> =
        standard_probes(&scenario).into_iter().filter(|p| only.is_none_or(|o| p.path.contains(o))).collect();
    anyhow::ensure!(
        !probes.is_empty(),
        "--only {}: selects none of the probes of {} (a payload probe needs a payload aboard at the start)",
        only.unwrap_or_default(),
        scenario.name()
    );
    let total = probes.len();
    let indices: Vec<usize> = (0..total).filter(|&i| shard.is_none_or(|s| s.takes(i))).collect();
    let probes: Vec<_> = indices.iter().map(|&i| probes[i].clone()).collect();
    let multi = progress();
    let pb = bar(&multi, probes.len() as u64, "probes");
    let rows = measure(&scenario, &probes, &|done, _| pb.set_position(done as u64));
    pb.finish_and_clear();
    let rows = match rows {
        Ok(rows) => rows,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(PowerOutcome::BaselineNotPassing);
        }
    };
    if let Some(shard) = shard {
        let run = shards::PowerRun {
            scenario: scenario.name().to_owned(),
            duration,
            only: only.map(str::to_owned),
            probes: total,
            shards: shard.count(),
            build: VERSION.to_owned(),
        };
        let path = shards::PowerPart::new(run, shard, &indices, &rows).write(out)?;
        println!("{} of {total} probes (shard {shard}); wrote {}", rows.len(), path.display());
        return Ok(PowerOutcome::Written);
    }
    write_power(out, scenario.name(), &rows)?;
    if let Some(path) = doc {
        let md = tables::power_markdown(scenario.name(), &rows);
        write_into_doc(path, &marker, &md)?;
    }
    Ok(PowerOutcome::Written)
}

/// `--shard`, with `auto`'s K from the environment.
fn resolve_shard(shard: Option<ShardSpec>) -> Result<Option<quadcog_harness::shard::Shard>> {
    shard
        .map(|spec| {
            spec.resolve(|name| std::env::var(name).ok()).map_err(|e| anyhow::anyhow!("--shard: {e}"))
        })
        .transpose()
}

/// The power table of the scenario named `scenario`: DIR/power-SCENARIO.md
/// and .csv; returns their paths.
fn write_power(
    out: &Path,
    scenario: &str,
    rows: &[quadcog_mutants::power::PowerRow],
) -> Result<Vec<PathBuf>> {
    let md = tables::power_markdown(scenario, rows);
    // Scenario names contain dots (`0.2kg`): no with_extension.
    let (md_path, csv_path) =
        (out.join(format!("power-{scenario}.md")), out.join(format!("power-{scenario}.csv")));
    write_file(&md_path, |w| w.write_all(md.as_bytes()))?;
    write_file(&csv_path, |w| w.write_all(tables::power_csv(rows).as_bytes()))?;
    print!("{md}");
    println!("\nwrote {} and {}", md_path.display(), csv_path.display());
    Ok(vec![md_path, csv_path])
}

/// Checks, before any measurement, that the document at `path` has the
/// generated table `marker` opens (so a missing marker costs nothing).
fn check_doc(path: &Path, marker: &str) -> Result<()> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    tables::splice_generated(&text, marker, "").map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(())
}

/// Writes `table` into the document at `path` in place of the generated
/// table `marker` opens, reading the document again (it may have changed
/// while the measurement ran); atomic.
fn write_into_doc(path: &Path, marker: &str, table: &str) -> Result<()> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let spliced = tables::splice_generated(&text, marker, table)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    write_file(path, |w| w.write_all(spliced.as_bytes()))?;
    eprintln!("wrote the table into {}", path.display());
    Ok(())
}

fn golden(update: bool, diff: Option<&Path>, only: Option<&str>) -> Result<bool> {
    let mut ok = true;
    let mut moved = Vec::new();
    let names: Vec<String> = shipped_names().into_iter().filter(|n| only.is_none_or(|o| o == n)).collect();
    anyhow::ensure!(
        !names.is_empty(),
        "--scenario {}: no shipped scenario of that name (see `quadcog scenarios`)",
        only.unwrap_or_default()
    );
    for name in names {
        let scenario = Scenario::resolve(&name)?;
        for model in ModelKind::all() {
            let mut plant = model.build(&scenario);
            let run = Run::record(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut |_| {})
                .completed()?;
            if update {
                let path = write_golden(&run, model)?;
                println!("wrote {}", path.display());
                continue;
            }
            if let Err(e) = check_golden(&run, model) {
                println!("FAIL {e}");
                ok = false;
            } else {
                println!("PASS {name} {model}");
            }
            if diff.is_some() {
                let departures = departures(&run, model)?;
                let golden = read_golden(&name, model)?;
                let m = Moved { scenario: name.clone(), model: model.name().to_owned(), departures };
                moved.push((m, run, golden));
            }
        }
    }
    if let Some(dir) = diff {
        let files = quadcog_report::golden::write_diff(dir, &moved)?;
        println!(
            "wrote {} files to {} ({})",
            files.len(),
            dir.display(),
            dir.join("golden-diff.md").display()
        );
    }
    Ok(ok)
}

fn parse_axis(text: &str) -> Result<GridAxis, String> {
    GridAxis::parse(text)
}

fn sweep(scenario: &str, grid: SweepGrid, out: &Path, shard: Option<ShardSpec>) -> Result<()> {
    anyhow::ensure!(
        grid.mass.start >= 0.0 && grid.mass.end >= 0.0,
        "--mass: a payload mass cannot be negative ({}:{}); 0 means no payload",
        grid.mass.start,
        grid.mass.end
    );
    let shard = resolve_shard(shard)?;
    let base = load(scenario)?;
    let all = grid.cells();
    let indices: Vec<usize> = (0..all.len()).filter(|&i| shard.is_none_or(|s| s.takes(i))).collect();
    let mine: Vec<_> = indices.iter().map(|&i| all[i]).collect();
    let multi = progress();
    let pb = bar(&multi, mine.len() as u64, "sweep cells");
    let start = std::time::Instant::now();
    let cells = run_cells(&base, &mine, ModelKind::Equations, &|done, _| pb.set_position(done as u64));
    pb.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    for class in [Class::Stable, Class::Saturating, Class::Diverged] {
        println!("{:>10}: {} cells", class.name(), cells.iter().filter(|c| c.class == class).count());
    }
    let files = match shard {
        None => write_sweep(out, &cells, &grid)?,
        Some(shard) => {
            let run = shards::SweepRun::new(base.name(), &grid, shard.count(), VERSION);
            let rows: Vec<shards::CellRow> = cells.iter().map(shards::CellRow::from).collect();
            vec![shards::SweepPart::new(run, shard, &indices, &rows).write(out)?]
        }
    };
    let whole = shard.map_or(String::new(), |s| format!(" (shard {s} of {} cells)", all.len()));
    println!(
        "{} cells{whole} in {seconds:.1} s; wrote {} files to {}",
        cells.len(),
        files.len(),
        out.display()
    );
    Ok(())
}

/// Joins the shards in `dirs` into what the unsharded command writes.
fn merge(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let kind = shards::kind_in(&dirs[0])?;
    let (items, files) = match kind {
        "sweep" => {
            let (run, rows) = shards::SweepPart::merge(dirs, VERSION)?;
            let cells = rows.iter().map(shards::CellRow::cell).collect::<Result<Vec<_>>>()?;
            (cells.len(), write_sweep(out, &cells, &run.grid())?.len())
        }
        "power" => {
            let (run, rows) = shards::PowerPart::merge(dirs, VERSION)?;
            (rows.len(), write_power(out, &run.scenario, &rows)?.len())
        }
        _ => {
            let (run, records) = shards::CampaignPart::merge(dirs, VERSION)?;
            (records.len(), campaign::write(out, &run, &records, None)?.len())
        }
    };
    println!("merged {} {kind} shards' {items} items; wrote {files} files to {}", dirs.len(), out.display());
    Ok(())
}

fn linearise_line(scenario: &str, mass: GridAxis, position: &[f64]) -> Result<()> {
    let base = load(scenario)?;
    if let Some(tau) = base.vehicle().motor_time_constant() {
        anyhow::bail!(
            "{}: motor.time_constant: the linearisation has no motor-lag states, so it would linearise the loop \
             without the vehicle's {tau} s lag; use `quadcog sweep`, which flies it",
            base.vehicle().origin().display()
        );
    }
    if !base.wind().is_still() {
        anyhow::bail!(
            "{}: wind: the linearisation is about hover in still air, and a wind moves the operating point \
             (the vehicle drifts with it); use `quadcog sweep`, which flies it",
            base.origin().display()
        );
    }
    let p = Vector3::new(position[0], position[1], position[2]);
    println!("{}", tables::linearise_header(base.name(), &p));
    for m in mass.values() {
        let payload = if m > 0.0 { Some(Payload::new(m, p)?) } else { None };
        let lin = linearise(&base.with_payload(payload.as_ref()));
        let cell = run_cell(&base, ModelKind::Equations, m, p);
        println!("{}", tables::linearise_row(m, &lin, &cell, base.ts()));
    }
    Ok(())
}

fn mutants(doc: Option<&Path>) -> Result<()> {
    let marker = tables::generated_marker("quadcog mutants");
    if let Some(path) = doc {
        check_doc(path, &marker)?;
    }
    let names = shipped_names();
    let scenarios: Vec<Scenario> = names.iter().map(|n| Scenario::resolve(n)).collect::<Result<_, _>>()?;
    let references: Vec<_> = scenarios
        .iter()
        .map(|s| {
            Run::record(
                quadcog_mutants::REFERENCE.build(s).as_mut(),
                s,
                &BodyState::at_rest_level(),
                &mut |_| {},
            )
            .completed()
        })
        .collect::<Result<_, _>>()?;
    let rows: Vec<_> = Mutant::ALL
        .iter()
        .map(|&m| {
            let outcomes = scenarios
                .iter()
                .zip(&references)
                .map(|(s, reference)| m.fits(s).then(|| m.judge(s, reference)));
            (m, outcomes.collect())
        })
        .collect();
    let table = tables::mutants_table(&names, &rows);
    print!("{table}");
    if let Some(path) = doc {
        write_into_doc(path, &marker, &table)?;
    }
    Ok(())
}

fn events(scenario: &str, out: &Path) -> Result<()> {
    let scenario = load(scenario)?;
    anyhow::ensure!(
        !scenario.events().is_empty(),
        "{}: no [[event]] to measure",
        scenario.origin().display()
    );
    let transients = quadcog_control_studies::events::transients(&scenario)?;
    let files = quadcog_report::events::write_events(out, scenario.name(), &transients)?;
    print!("{}", quadcog_report::events::events_table(scenario.name(), &transients));
    eprintln!("wrote {} files to {}", files.len(), out.display());
    Ok(())
}

fn agreement(doc: Option<&Path>) -> Result<()> {
    let marker = tables::generated_marker("quadcog agreement");
    if let Some(path) = doc {
        check_doc(path, &marker)?;
    }
    let names = shipped_names();
    let multi = progress();
    let pb = bar(&multi, names.len() as u64, "scenarios");
    let mut rows = Vec::new();
    for name in &names {
        let scenario = load(name)?;
        let study = run_study(&scenario, Depth::Verdict { max_levels: 3 }, &|_, _| {});
        let verdict = study.verdict.context("a verdict study has a verdict")?;
        rows.push((name.clone(), verdict));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let table = tables::agreement_markdown(&rows);
    print!("{table}");
    if let Some(path) = doc {
        write_into_doc(path, &marker, &table)?;
    }
    Ok(())
}

fn effects(scenario: &str, vehicle: &Path, out: &Path) -> Result<()> {
    let scenario = load(scenario)?;
    // The default names the shipped file: resolve it in the fixtures
    // folder when it is not found from here.
    let path = if vehicle.is_file() {
        vehicle.to_owned()
    } else {
        quadcog_harness::scenario::fixtures_dir()
            .join("vehicles")
            .join(vehicle.file_name().unwrap_or_default())
    };
    let effects = quadcog_vehicle::Vehicle::load(&path)?;
    anyhow::ensure!(
        effects.motor_time_constant().is_some() && effects.aero().is_some(),
        "{}: the effects' vehicle needs both [motor] and [aero]",
        path.display()
    );
    let study = quadcog_control_studies::effects::measure(&scenario, &effects)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let files = quadcog_report::effects::write_effects(out, &study)?;
    print!("{}", quadcog_report::effects::effects_table(&study));
    eprintln!("wrote {} files to {}", files.len(), out.display());
    Ok(())
}

fn claims(out: Option<&Path>) -> Result<()> {
    // The paper's claims are about its own plant with a payload fixed for
    // the run: the scenarios with payload events or further dynamics are
    // not among them.
    let scenarios: Vec<Scenario> = shipped_names()
        .iter()
        .map(|n| Scenario::resolve(n))
        .filter(|s| s.as_ref().map_or(true, |s| s.is_papers()))
        .collect::<Result<_, _>>()?;
    let multi = progress();
    let pb = bar(&multi, 0, "claim runs");
    let study = ClaimsStudy::measure(&scenarios, &|done, total| {
        pb.set_length(total as u64);
        pb.set_position(done as u64);
    })?;
    pb.finish_and_clear();
    let document = claims_document(&study);
    match out {
        Some(path) => {
            write_file(path, |w| w.write_all(document.as_bytes()))?;
            eprintln!("wrote {}", path.display());
        }
        None => print!("{document}"),
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if !(cli.max_duration.is_finite() && cli.max_duration > 0.0) {
        eprintln!("error: --max-duration must be a positive number of seconds, got {}", cli.max_duration);
        return ExitCode::from(2);
    }
    let _ = MAX_DURATION.set(cli.max_duration);
    // Without a handler a Ctrl-C simply ends the process; with one, `run`
    // can remove its partial file. A failure to install it changes nothing.
    let _ = ctrlc::set_handler(|| {
        if !POLLING.load(Ordering::SeqCst) || INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    let result = match cli.command {
        Command::Run { scenario, model, out, every } => run(&scenario, model, &out, every).map(|()| true),
        Command::Compare { scenario, out, quick, slip } => {
            let depth = if quick { Depth::Quick } else { Depth::Verdict { max_levels: DEFAULT_MAX_LEVELS } };
            return match compare(&scenario, &slip, &out, depth) {
                Ok(Outcome::Pass) => ExitCode::SUCCESS,
                Ok(Outcome::Fail) => ExitCode::FAILURE,
                Ok(Outcome::Inconclusive) => ExitCode::from(3),
                Err(e) => {
                    eprintln!("error: {}", one_line(&e));
                    ExitCode::from(2)
                }
            };
        }
        Command::Scenarios => shipped_names()
            .iter()
            .map(|name| {
                let s = Scenario::resolve(name).with_context(|| format!("shipped scenario {name}"))?;
                println!("{name:24} {}", s.description());
                Ok(())
            })
            .collect::<Result<Vec<()>>>()
            .map(|_| true),
        Command::Golden { update, diff, scenario } => golden(update, diff.as_deref(), scenario.as_deref()),
        Command::Power { scenario, out, only, duration, doc, shard } => {
            match power(&scenario, &out, only.as_deref(), duration, doc.as_deref(), shard) {
                Ok(PowerOutcome::BaselineNotPassing) => return ExitCode::from(3),
                other => other.map(|_| true),
            }
        }
        Command::Claims { out } => claims(out.as_deref()).map(|()| true),
        Command::Inspect { vehicle, json } => inspect(&vehicle, json).map(|()| true),
        Command::Export { vehicle, format, out } => export(&vehicle, format, &out).map(|()| true),
        Command::Import { urdf, like, rotors, out } => import(&urdf, &like, &rotors, &out).map(|()| true),
        Command::Events { scenario, out } => events(&scenario, &out).map(|()| true),
        Command::Agreement { doc } => agreement(doc.as_deref()).map(|()| true),
        Command::Effects { scenario, effects: vehicle, out } => {
            effects(&scenario, &vehicle, &out).map(|()| true)
        }
        Command::Mutants { doc } => mutants(doc.as_deref()).map(|()| true),
        Command::Linearise { scenario, mass, position } => {
            linearise_line(&scenario, mass, &position).map(|()| true)
        }
        Command::Sweep { scenario, mass, x, y, z, out, shard } => {
            sweep(&scenario, SweepGrid { mass, x, y, z }, &out, shard).map(|()| true)
        }
        Command::Merge { dirs, out } => merge(&dirs, &out).map(|()| true),
        Command::Campaign { cases, seed, slip, out, shard, case, emit } => match (case, emit) {
            (Some(id), Some(file)) => campaign::emit(seed, id, slip, &file).map(|()| true),
            _ => campaign::run(cases.expect("clap requires --cases"), seed, slip, &out, shard).map(|()| true),
        },
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}
