//! `quadcog merge`: the shards of a sharded sweep, power table or campaign
//! joined into exactly what the unsharded command writes.

use std::path::PathBuf;

use anyhow::Result;
use quadcog_report::sweep::write_sweep;

use crate::common::{Exit, Invocation, VERSION, out_dir};
use crate::shards;

/// Join the shards of a sharded run (`--shard K/N`) into exactly the
/// files the unsharded command writes.
#[derive(clap::Args)]
pub struct Args {
    /// The shards' output directories (each holds `*-shard-K-of-N.json`).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
}

/// Joins the shards in `dirs` into what the unsharded command writes.
pub fn run(args: Args, cx: &Invocation) -> Result<Exit> {
    let registry = &cx.registry;
    let Args { dirs, out } = args;
    let kind = shards::kind_in(&dirs[0])?;
    // The shards are read and checked before --out is made.
    let (items, files, staged) = match kind {
        "sweep" => {
            let (run, rows) = shards::SweepPart::merge(&dirs, VERSION, registry)?;
            let cells = rows.iter().map(shards::CellRow::cell).collect::<Result<Vec<_>>>()?;
            let staged = out_dir(&out)?;
            let files = write_sweep(&out, &cells, &run.grid())?;
            (cells.len(), files.len(), staged)
        }
        "power" => {
            let (run, rows) = shards::PowerPart::merge(&dirs, VERSION, registry)?;
            let staged = out_dir(&out)?;
            let (files, md) = quadcog_report::tables::write_power(&out, &run.scenario, &rows)?;
            print!("{md}");
            (rows.len(), files.len(), staged)
        }
        _ => {
            let (run, records) = shards::CampaignPart::merge(&dirs, VERSION, registry)?;
            let staged = out_dir(&out)?;
            let (files, md) =
                quadcog_report::campaign::write_campaign(&out, &run.inputs(registry)?, &records, None)?;
            print!("{md}");
            (records.len(), files.len(), staged)
        }
    };
    staged.commit()?;
    println!("merged {} {kind} shards' {items} items; wrote {files} files to {}", dirs.len(), out.display());
    Ok(Exit::Success)
}
