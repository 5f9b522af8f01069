//! A sharded run's parts on disk, and joining them (docs/scale-out.md).
//!
//! A shard writes `DIR/<kind>-shard-K-of-N.json`: the inputs that define
//! the whole run (what it is, its scenario, its grid, N, the build), its K,
//! and its items by their index in the whole run, every number exact
//! (serde_json writes the shortest round-trip form). `merge` refuses parts
//! of different runs, a missing shard and a shard given twice, naming the
//! shard, then hands the items to the same writer the unsharded command
//! uses, so the files are the same bytes.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail, ensure};
use nalgebra::Vector3;
use quadcog_control_studies::sweep::{Cell, Class, GridAxis, SweepGrid};
use quadcog_harness::output::write_file;
use quadcog_harness::shard::Shard;
use serde::{Deserialize, Serialize};

/// What defines a sharded sweep: equal in every shard of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRun {
    /// `sweep`.
    pub kind: String,
    /// The scenario's name.
    pub scenario: String,
    /// The grid: `[start, end, count]` of mass, x, y, z.
    pub grid: [(f64, f64, usize); 4],
    /// N.
    pub shards: usize,
    /// `quadcog --version` of the build that ran it.
    pub build: String,
}

/// One cell of a shard, with its index in the whole grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CellRow {
    index: usize,
    mass: f64,
    position: [f64; 3],
    class: String,
    settling_time: Option<f64>,
    overshoot: f64,
    max_tilt: f64,
    saturated_ticks: u64,
    diverged_at: Option<f64>,
}

/// A shard's part of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPart {
    run: SweepRun,
    shard: usize,
    cells: Vec<CellRow>,
}

fn axis(a: &GridAxis) -> (f64, f64, usize) {
    (a.start, a.end, a.count)
}

fn grid_of(g: &[(f64, f64, usize); 4]) -> SweepGrid {
    let a = |(start, end, count): (f64, f64, usize)| GridAxis { start, end, count };
    SweepGrid { mass: a(g[0]), x: a(g[1]), y: a(g[2]), z: a(g[3]) }
}

impl SweepPart {
    /// The part of `shard`: `cells[j]` is the whole grid's cell `indices[j]`.
    pub fn new(
        scenario: &str,
        grid: &SweepGrid,
        shard: Shard,
        build: &str,
        indices: &[usize],
        cells: &[Cell],
    ) -> Self {
        let run = SweepRun {
            kind: "sweep".into(),
            scenario: scenario.into(),
            grid: [axis(&grid.mass), axis(&grid.x), axis(&grid.y), axis(&grid.z)],
            shards: shard.count(),
            build: build.into(),
        };
        let cells = indices
            .iter()
            .zip(cells)
            .map(|(&index, c)| CellRow {
                index,
                mass: c.mass,
                position: c.position.into(),
                class: c.class.name().into(),
                settling_time: c.settling_time,
                overshoot: c.overshoot,
                max_tilt: c.max_tilt,
                saturated_ticks: c.saturated_ticks,
                diverged_at: c.diverged_at,
            })
            .collect();
        Self { run, shard: shard.index(), cells }
    }

    fn file_name(shard: usize, count: usize) -> String {
        format!("sweep-shard-{shard}-of-{count}.json")
    }

    /// Writes the part into `dir` (atomically); returns its path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let path = dir.join(Self::file_name(self.shard, self.run.shards));
        let text = serde_json::to_string_pretty(self)?;
        write_file(&path, |w| w.write_all(text.as_bytes()))?;
        Ok(path)
    }

    /// The one sweep part in `dir`.
    fn read(dir: &Path) -> Result<(PathBuf, Self)> {
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("{}: cannot read the shard's directory", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("sweep-shard-") && n.ends_with(".json"))
            })
            .collect();
        found.sort();
        let path = match found.as_slice() {
            [one] => one.clone(),
            [] => bail!("{}: no sweep-shard-K-of-N.json (not a shard's output)", dir.display()),
            _ => bail!("{}: {} shard files; give each shard's directory", dir.display(), found.len()),
        };
        let text =
            std::fs::read_to_string(&path).with_context(|| format!("{}: cannot read", path.display()))?;
        let part: Self =
            serde_json::from_str(&text).with_context(|| format!("{}: not a shard part", path.display()))?;
        Ok((path, part))
    }

    /// Joins the parts in `dirs`: one run, every shard once, every cell of
    /// its grid once. The build that merges must be the one that ran
    /// (`build`), so that the files are what it would have written.
    pub fn merge(dirs: &[PathBuf], build: &str) -> Result<(SweepGrid, Vec<Cell>)> {
        let parts: Vec<(PathBuf, Self)> = dirs.iter().map(|d| Self::read(d)).collect::<Result<_>>()?;
        let (first_path, first) = &parts[0];
        for (path, part) in &parts {
            ensure!(
                part.run == first.run,
                "{}: shard {} is of another run than {} ({:?} against {:?})",
                path.display(),
                part.shard,
                first_path.display(),
                part.run,
                first.run
            );
        }
        ensure!(
            first.run.build == build,
            "{}: ran with quadcog {}, merging with {build}: merge with the build that ran",
            first_path.display(),
            first.run.build
        );
        let count = first.run.shards;
        let mut seen: Vec<Option<&Path>> = vec![None; count];
        for (path, part) in &parts {
            ensure!(part.shard < count, "{}: shard {} of {count} does not exist", path.display(), part.shard);
            if let Some(earlier) = seen[part.shard] {
                bail!(
                    "{}: shard {}/{count} given twice (also {})",
                    path.display(),
                    part.shard,
                    earlier.display()
                );
            }
            seen[part.shard] = Some(path);
        }
        if let Some(missing) = seen.iter().position(Option::is_none) {
            bail!("shard {missing}/{count} is missing (given: {} of {count})", parts.len());
        }
        let grid = grid_of(&first.run.grid);
        let all = grid.cells();
        let mut cells: Vec<Option<Cell>> = vec![None; all.len()];
        for (path, part) in &parts {
            let shard = Shard::new(part.shard, count).expect("checked above");
            for row in &part.cells {
                ensure!(
                    row.index < all.len() && shard.takes(row.index) && cells[row.index].is_none(),
                    "{}: cell {} is not shard {}'s, or is given twice",
                    path.display(),
                    row.index,
                    part.shard
                );
                let class = [Class::Stable, Class::Saturating, Class::Diverged]
                    .into_iter()
                    .find(|c| c.name() == row.class)
                    .with_context(|| {
                        format!("{}: cell {}: class {:?}", path.display(), row.index, row.class)
                    })?;
                cells[row.index] = Some(Cell {
                    mass: row.mass,
                    position: Vector3::from(row.position),
                    class,
                    settling_time: row.settling_time,
                    overshoot: row.overshoot,
                    max_tilt: row.max_tilt,
                    saturated_ticks: row.saturated_ticks,
                    diverged_at: row.diverged_at,
                });
            }
        }
        if let Some(gap) = cells.iter().position(Option::is_none) {
            bail!("cell {gap} of {} is in no shard (shard {}/{count} incomplete)", all.len(), gap % count);
        }
        Ok((grid, cells.into_iter().map(|c| c.expect("checked above")).collect()))
    }
}
