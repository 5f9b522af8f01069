//! `quadcog campaign`: the verdict's false-alarm and miss rates on drawn
//! cases (crates/mutants/src/campaign.rs), sharded like a sweep, and any
//! case written as a scenario file (docs/scale-out.md).

use quadcog_registry::{ModelKind, Registry};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use crate::shard::ShardSpec;
use anyhow::{Context, Result, ensure};
use quadcog_mutants::campaign::{Envelope, Found, draw_in, run_case};
use quadcog_output::{Staging, write_file};
use quadcog_report::campaign::write_campaign;

use crate::common::{Exit, Invocation, VERSION, bar, out_dir, progress, resolve_shard};
use crate::shards::{CampaignPart, CampaignRun};

/// The verdict's false-alarm and miss rates on N scenarios drawn from
/// a stated envelope (docs/scale-out.md), each judged with the models
/// as they are and with one slip; writes DIR/campaign.csv and
/// DIR/campaign.md. With --case ID,...: those cases only (each row as
/// the whole campaign writes it). With --case ID --emit FILE.toml: writes
/// case ID as a scenario file instead.
#[derive(clap::Args)]
pub struct Args {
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
    /// Only these cases (comma-separated ids), each flown and written as
    /// the whole campaign flies and writes it (to fly a recorded case
    /// again); with --emit, the one case to write.
    #[arg(long, value_delimiter = ',', num_args = 1.., conflicts_with = "cases")]
    case: Vec<u64>,
    /// Write case --case as this scenario file (and its vehicle beside
    /// it, FILE-vehicle.toml); prints the --slip to add.
    #[arg(long, value_name = "FILE.toml", requires = "case")]
    emit: Option<PathBuf>,
    /// The envelope the cases are drawn from: `paper` (the paper's
    /// vehicle) or `crazyflie` (the Crazyflie 2.x, a physical vehicle that
    /// every engine flies; docs/scale-out.md).
    #[arg(long, default_value = "paper", value_parser = Envelope::parse)]
    envelope: Envelope,
}

/// The campaign, or with `--case` and `--emit` one case written out.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    let Args { cases, seed, slip, out, shard, case, emit, envelope } = args;
    let drawn = Drawn { envelope, seed, slip };
    ensure!(
        !registry.engines().is_empty(),
        "--models: a campaign judges engine models against the reference; name one at least"
    );
    match (case.as_slice(), emit, cases) {
        ([id], Some(file), _) => emit_case(registry, drawn, *id, &file),
        (_, Some(file), _) => {
            anyhow::bail!("--emit {}: writes one case, and --case names {}", file.display(), case.len())
        }
        ([], None, Some(cases)) => campaign(registry, Cases::First(cases), drawn, &out, shard),
        (_, None, _) if !case.is_empty() => campaign(registry, Cases::Only(case), drawn, &out, shard),
        _ => anyhow::bail!("--cases: how many cases to draw (or --case ID --emit FILE.toml)"),
    }?;
    Ok(Exit::Success)
}

/// A slip size a campaign takes: a relative change that leaves every
/// number's sign (`0 < SIZE < 1`).
fn check_slip(slip: f64) -> Result<()> {
    ensure!(
        slip.is_finite() && slip > 0.0 && slip < 1.0,
        "--slip: the relative slip must lie in (0, 1), got {slip}"
    );
    Ok(())
}

/// The most cases a campaign may ask for: 1000 times the largest record
/// (seed 2027's 1,000), and at 6.1 core-seconds a case with the built-in
/// engines (`CORE_SECONDS_A_CASE`) 71 core-days, half a day of a
/// 100-node, 2-core cluster; `--cases 18446744073709551615` was accepted
/// and listed its ids.
pub const MAX_CASES: u64 = 1_000_000;

/// What a case cost with the built-in engines in the 1,000-case campaign
/// (docs/scale-out.md, "Cost"): what `--cases` past [`MAX_CASES`] is said
/// to ask for.
const CORE_SECONDS_A_CASE: f64 = 6.1;

/// Where a campaign's cases come from: the envelope, the seed, the slip's
/// size.
#[derive(Clone, Copy)]
struct Drawn {
    envelope: Envelope,
    seed: u64,
    slip: f64,
}

/// The cases a campaign flies.
enum Cases {
    /// Ids `0..N`.
    First(u64),
    /// These ids alone (`--case`), in the order given.
    Only(Vec<u64>),
}

/// Draws and judges `cases` of `seed` (the shard's, with `--shard`) with
/// the models `registry` flies, and writes their files into `out`.
fn campaign(
    registry: &Arc<Registry>,
    cases: Cases,
    Drawn { envelope, seed, slip }: Drawn,
    out: &Path,
    shard: Option<ShardSpec>,
) -> Result<()> {
    check_slip(slip)?;
    let shard = resolve_shard(shard)?;
    // The ids, what part of a campaign they are, and the campaign's size.
    let (ids, part, cases) = match cases {
        Cases::First(cases) => {
            ensure!(cases > 0, "--cases: a campaign needs at least one case");
            ensure!(
                cases <= MAX_CASES,
                "--cases: {cases} is more than a campaign's {MAX_CASES} cases (at {CORE_SECONDS_A_CASE} \
                 core-seconds a case with the built-in engines, {:.0} core-days)",
                MAX_CASES as f64 * CORE_SECONDS_A_CASE / 86_400.0
            );
            let ids: Vec<u64> = (0..cases).filter(|&i| shard.is_none_or(|s| s.takes(i as usize))).collect();
            (ids, shard.map(|s| format!("shard {s}")), cases)
        }
        Cases::Only(ids) => {
            let list = ids.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
            let n = ids.len() as u64;
            (ids, Some(format!("case {list} alone")), n)
        }
    };
    let staged = out_dir(out)?;
    let multi = progress();
    let pb = bar(&multi, ids.len() as u64, "campaign cases");
    let start = Instant::now();
    let mut records = Vec::with_capacity(ids.len());
    for &id in &ids {
        records.push(run_case(seed, &draw_in(envelope, seed, id, registry), slip, registry));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let run = CampaignRun {
        envelope,
        seed,
        cases,
        slip,
        models: registry.all().iter().map(|m| m.name().to_owned()).collect(),
        shards: shard.map_or(1, |s| s.count()),
        build: VERSION.into(),
    };
    let (mut files, md) = write_campaign(out, &run.inputs(registry)?, &records, part.as_deref())?;
    print!("{md}");
    if let Some(shard) = shard {
        let indices: Vec<usize> = ids.iter().map(|&i| i as usize).collect();
        files.push(CampaignPart::new(run, shard, &indices, &records)?.write(out)?);
    }
    staged.commit()?;
    let invalid = records.iter().filter(|r| !matches!(r.found, Found::Judged { .. })).count();
    let left_out = records
        .iter()
        .filter(|r| matches!(&r.found, Found::Judged { left_out, .. } if !left_out.is_empty()))
        .count();
    let whole = match (shard, &part) {
        (Some(s), _) => format!(" (shard {s} of {cases})"),
        (None, Some(part)) => format!(" ({part})"),
        (None, None) => String::new(),
    };
    println!(
        "{} cases{whole} in {seconds:.1} s ({:.2} s a case{}{}); wrote {}",
        records.len(),
        seconds / records.len().max(1) as f64,
        if invalid > 0 {
            format!(", {invalid} not judged: invalid, refused, an engine failed or crashed")
        } else {
            String::new()
        },
        if left_out > 0 {
            format!(", {left_out} judged without an engine that cannot fly them")
        } else {
            String::new()
        },
        files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

/// Writes case `id` of `seed` as the scenario file `file` and its vehicle
/// beside it (`STEM-vehicle.toml`), checks that they load, and prints the
/// `--slip` its second verdict carries.
fn emit_case(
    registry: &Arc<Registry>,
    Drawn { envelope, seed, slip }: Drawn,
    id: u64,
    file: &Path,
) -> Result<()> {
    check_slip(slip)?;
    let stem = file
        .file_stem()
        .and_then(|s| s.to_str())
        .with_context(|| format!("--emit {}: not a file name", file.display()))?;
    let vehicle_name = format!("{stem}-vehicle.toml");
    let vehicle_path = file.with_file_name(&vehicle_name);
    let case = draw_in(envelope, seed, id, registry);
    let scenario =
        case.scenario(seed, registry).map_err(|e| anyhow::anyhow!("case {id} of seed {seed}: {e}"))?;
    let (text, vehicle) = case.files(seed, &vehicle_name);
    // Both files or neither: a path that cannot take a file (a directory)
    // replaces nothing.
    let staging = Staging::open()?;
    write_file(&vehicle_path, |w| w.write_all(vehicle.as_bytes()))?;
    write_file(file, |w| w.write_all(text.as_bytes()))?;
    staging.commit().map_err(|e| anyhow::anyhow!("--emit {}: {e}", file.display()))?;
    // What was written must fly the very case; if it does not, it goes.
    let loaded = quadcog_scenario::Scenario::resolve_in(&file.display().to_string(), registry)
        .with_context(|| format!("{}: the emitted scenario does not load", file.display()))
        .and_then(|loaded| {
            ensure!(
                loaded.ticks() == scenario.ticks() && loaded.ts() == scenario.ts(),
                "{}: the emitted scenario is not case {id}",
                file.display()
            );
            Ok(loaded)
        });
    if loaded.is_err() {
        let _ = std::fs::remove_file(file);
        let _ = std::fs::remove_file(&vehicle_path);
    }
    loaded?;
    let slip = case.slip(&scenario, slip);
    // The case's slip is drawn among the models that fly it: its compare
    // flies them.
    let left_out: Vec<_> = case.refusals(seed, registry).into_iter().map(|(m, _)| m).collect();
    let flown: Vec<ModelKind> = registry.all().into_iter().filter(|m| !left_out.contains(m)).collect();
    let flown: Vec<&str> = flown.iter().map(ModelKind::name).collect();
    let models = if flown == quadcog_models::builtin().registered() {
        String::new()
    } else {
        format!(" --models {}", flown.join(","))
    };
    println!(
        "wrote {} and {}\ncase {id} of seed {seed}: quadcog compare {}{models} (correct models), then add --slip {slip}",
        file.display(),
        vehicle_path.display(),
        file.display()
    );
    Ok(())
}
