//! `quadcog sweep`: the stability envelope over a grid of payloads, whole
//! or one shard of its cells.

use std::path::PathBuf;

use crate::shard::ShardSpec;
use anyhow::Result;
use quadcog_control_studies::sweep::{Class, GridAxis, SweepGrid, run_cells};
use quadcog_input::short;
use quadcog_report::sweep::write_sweep;
use quadcog_scenario::{Scenario, plausible};
use quadcog_vehicle::Number;

use crate::common::{Exit, Invocation, VERSION, bar, load, out_dir, progress, resolve_shard};
use crate::shards;

/// The stability envelope: run the paper's controller and references
/// with a grid of payloads (mass by position) through the equation model,
/// in parallel; writes DIR/sweep.csv and heat maps.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario giving the references, gains and limits (its payload is
    /// replaced by each cell's).
    #[arg(long, default_value = "paper-payload-0.2kg")]
    scenario: String,
    /// Payload masses, kg: START:END:COUNT or one value.
    #[arg(long, default_value = "0:0.8:25", value_parser = GridAxis::parse, allow_hyphen_values = true)]
    mass: GridAxis,
    /// Payload x in {B}, m.
    #[arg(long, default_value = "-0.1:0.1:20", value_parser = GridAxis::parse, allow_hyphen_values = true)]
    x: GridAxis,
    /// Payload y in {B}, m.
    #[arg(long, default_value = "0", value_parser = GridAxis::parse, allow_hyphen_values = true)]
    y: GridAxis,
    /// Payload z in {B}, m.
    #[arg(long, default_value = "-0.3:0:20", value_parser = GridAxis::parse, allow_hyphen_values = true)]
    z: GridAxis,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Run only shard K of N (0-based; `auto/N` takes K from
    /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX) and write
    /// DIR/sweep-shard-K-of-N.json; `quadcog merge` joins the shards.
    #[arg(long, value_name = "K/N")]
    shard: Option<ShardSpec>,
}

/// A payload farther from O than the scenario's plausible reach is refused,
/// as in a scenario file, unless the scenario's `[implausible]`
/// acknowledges `payload.position` (a grid of massless payloads reaches
/// nothing).
fn check_reach(grid: &SweepGrid, base: &Scenario) -> Result<()> {
    let reach = base.vehicle().plausible_reach();
    let ends = |a: &GridAxis| [a.start, a.end];
    let farthest = ends(&grid.x)
        .into_iter()
        .flat_map(|x| ends(&grid.y).map(move |y| (x, y)))
        .flat_map(|(x, y)| ends(&grid.z).map(move |z| (x * x + y * y + z * z).sqrt()))
        .fold(0.0, f64::max);
    let field = Number::PayloadPosition(0).field();
    let massless = grid.mass.start == 0.0 && grid.mass.end == 0.0;
    anyhow::ensure!(
        farthest <= reach || massless || base.acknowledges(field),
        "--x, --y, --z: the grid reaches {} m from O, more than {} arm lengths of the vehicle ({} m); if that is \
         meant, say why in the scenario file: [implausible] \"{field}\" = \"...\"",
        short(farthest),
        plausible::REACH_ARM_LENGTHS,
        short(reach)
    );
    Ok(())
}

/// The heaviest payload of the grid at each of its corners, checked as a
/// scenario file's payload is (no heavier than the rotors can lift, a
/// rigid composite): `--mass 0:1e300:3` was flown.
fn check_heaviest(grid: &SweepGrid, base: &Scenario) -> Result<()> {
    let heaviest = grid.mass.start.max(grid.mass.end);
    if heaviest <= 0.0 {
        return Ok(());
    }
    let ends = |a: &GridAxis| [a.start, a.end];
    for x in ends(&grid.x) {
        for y in ends(&grid.y) {
            for z in ends(&grid.z) {
                let payload = quadcog_vehicle::Payload::new(heaviest, nalgebra::Vector3::new(x, y, z))
                    .map_err(|e| anyhow::anyhow!("--mass, --x, --y, --z: {e}"))?;
                base.check_payload(&payload, "--mass, --x, --y, --z")?;
            }
        }
    }
    Ok(())
}

/// Flies the cells and writes the sweep (or the shard's part).
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let _registry = &cx.registry;
    let Args { scenario, mass, x, y, z, out, shard } = args;
    let grid = SweepGrid { mass, x, y, z };
    anyhow::ensure!(
        grid.mass.start >= 0.0 && grid.mass.end >= 0.0,
        "--mass: a payload mass cannot be negative ({}:{}); 0 means no payload",
        grid.mass.start,
        grid.mass.end
    );
    grid.size().map_err(|e| anyhow::anyhow!("--mass, --x, --y, --z: {e}"))?;
    let shard = resolve_shard(shard)?;
    let base = load(&scenario, cx)?;
    check_reach(&grid, &base)?;
    check_heaviest(&grid, &base)?;
    let all = grid.cells();
    let indices: Vec<usize> = (0..all.len()).filter(|&i| shard.is_none_or(|s| s.takes(i))).collect();
    cx.within_budget(
        base.origin(),
        &format!("{} cells of a run of equations", indices.len()),
        indices.len() as f64 * base.flight_steps(quadcog_models::EQUATIONS),
    )?;
    let staged = out_dir(&out)?;
    let mine: Vec<_> = indices.iter().map(|&i| all[i]).collect();
    let multi = progress();
    let pb = bar(&multi, mine.len() as u64, "sweep cells");
    let start = std::time::Instant::now();
    let cells = run_cells(&base, &mine, quadcog_models::EQUATIONS, &|done, _| pb.set_position(done as u64));
    pb.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    for class in [Class::Stable, Class::Saturating, Class::Diverged] {
        println!("{:>10}: {} cells", class.name(), cells.iter().filter(|c| c.class == class).count());
    }
    let files = match shard {
        None => write_sweep(&out, &cells, &grid)?,
        Some(shard) => {
            let run = shards::SweepRun::new(&base, &grid, shard.count(), VERSION)?;
            let rows: Vec<shards::CellRow> = cells.iter().map(shards::CellRow::from).collect();
            vec![shards::SweepPart::new(run, shard, &indices, &rows)?.write(&out)?]
        }
    };
    staged.commit()?;
    let whole = shard.map_or(String::new(), |s| format!(" (shard {s} of {} cells)", all.len()));
    println!(
        "{} cells{whole} in {seconds:.1} s; wrote {} files to {}",
        cells.len(),
        files.len(),
        out.display()
    );
    Ok(Exit::Success)
}
