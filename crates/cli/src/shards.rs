//! A sharded run's parts on disk, and joining them (docs/scale-out.md).
//!
//! A shard writes `DIR/<kind>-shard-K-of-N.json`: the inputs that define
//! the whole run (what it is, its scenario or seed, its grid or cases, N,
//! the build), its K, and its items by their index in the whole run, every
//! number exact (serde_json writes the shortest round-trip form and, with
//! `float_roundtrip`, reads it back exactly). `merge` refuses parts of
//! different runs, a missing shard and a shard given twice, naming the
//! shard, then hands the items to the same writer the unsharded command
//! uses, so the files are the same bytes.
//!
//! A part shows tampering: it carries the SHA-256 of its run's inputs and
//! of each item (with its index), and `merge` refuses, naming the shard
//! and the item, a part whose digests do not match, or whose items are
//! not what the run's inputs make them (a sweep cell's mass and position
//! from the grid, a campaign case's drawn numbers from the seed and its
//! id, a power probe from the scenario when it resolves here). A digest
//! shows an edit by hand or a damaged transfer; it is no signature, as
//! whoever edits a file can compute it again.

use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::shard::Shard;
use anyhow::{Context, Result, bail, ensure};
use nalgebra::Vector3;
use quadcog_control_studies::sweep::{Cell, Class, GridAxis, SweepGrid};
use quadcog_mutants::campaign::{Envelope, Record, draw_in};
use quadcog_mutants::power::{PowerRow, Probe, standard_probes};
use quadcog_output::write_file;
use quadcog_registry::{Place, Registry};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// The inputs that define a sharded run: equal in every shard of one run.
pub trait RunInputs<T>: PartialEq + Debug + Serialize + DeserializeOwned {
    /// `sweep`, `power`, `campaign`: the parts' file names begin with it.
    const KIND: &'static str;
    /// N.
    fn shards(&self) -> usize;
    /// The items of the whole run.
    fn items(&self) -> usize;
    /// `quadcog --version` of the build that ran it.
    fn build(&self) -> &str;
    /// The models it flew, by name (none for a run of the reference alone).
    fn models(&self) -> &[String] {
        &[]
    }
    /// The digest of what the run computes from, where a name alone does
    /// not say it (a sweep's or power table's scenario:
    /// [`inputs_digest`]); none where the inputs are all in the run (a
    /// campaign's seed and cases).
    fn inputs(&self) -> Option<(&str, &str)> {
        None
    }
    /// What item `index` of the run must be, as far as the inputs say (with
    /// the models of `registry`): `Err` says how `item` differs.
    fn derives(&self, registry: &Arc<Registry>) -> Result<Derives<'_, T>>;
}

/// What item `index` of a run must be ([`RunInputs::derives`]).
pub type Derives<'a, T> = Box<dyn Fn(usize, &T) -> Result<(), String> + 'a>;

/// The digest a sweep or power shard records of its scenario: the hex
/// SHA-256 of [`quadcog_scenario::Scenario::identity`] (the vehicle, the
/// reference, the controller, the events, the wind, each model's
/// settings, exactly), so that two files that share a name but fly
/// differently are two runs, and two copies of one file, wherever they
/// are, one.
pub fn inputs_digest(scenario: &quadcog_scenario::Scenario) -> Result<String> {
    digest(&scenario.identity())
}

/// The hex SHA-256 of `value`'s JSON, its keys sorted (a `serde_json`
/// value's order), so that any reader can compute it again from the file.
fn digest(value: &impl Serialize) -> Result<String> {
    use sha2::Digest;
    let json = serde_json::to_vec(&serde_json::to_value(value)?)?;
    Ok(sha2::Sha256::digest(&json).iter().map(|b| format!("{b:02x}")).collect())
}

/// One item of a part: its index in the whole run, its digest, itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Item<T> {
    index: usize,
    digest: String,
    item: T,
}

/// A shard's part of a run: `items` are `(index in the whole run, item)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part<R, T> {
    run: R,
    run_digest: String,
    shard: usize,
    items: Vec<Item<T>>,
}

impl<R: RunInputs<T>, T: Serialize + DeserializeOwned + Clone + Place> Part<R, T> {
    /// The part of `shard`: `items[j]` is the whole run's item `indices[j]`.
    pub fn new(run: R, shard: Shard, indices: &[usize], items: &[T]) -> Result<Self> {
        debug_assert_eq!(run.shards(), shard.count());
        let items = indices
            .iter()
            .zip(items)
            .map(|(&index, item)| Ok(Item { index, digest: digest(&(index, item))?, item: item.clone() }))
            .collect::<Result<_>>()?;
        Ok(Self { run_digest: digest(&run)?, run, shard: shard.index(), items })
    }

    /// Ok when the digests match what the part holds and each item is what
    /// the run's inputs make it; else one line naming the shard and the
    /// item.
    fn check(&self, path: &Path, registry: &Arc<Registry>) -> Result<()> {
        let shard = format!("{}: shard {}", path.display(), self.shard);
        ensure!(
            digest(&self.run)? == self.run_digest,
            "{shard}: the run's inputs do not match their digest (edited or damaged)"
        );
        let derives = self.run.derives(registry).map_err(|e| anyhow::anyhow!("{shard}: {e}"))?;
        for Item { index, digest: d, item } in &self.items {
            ensure!(
                digest(&(index, item))? == *d,
                "{shard}: item {index} does not match its digest (edited or damaged)"
            );
            derives(*index, item).map_err(|e| anyhow::anyhow!("{shard}: item {index} {e}"))?;
        }
        Ok(())
    }

    fn file_name(shard: usize, count: usize) -> String {
        format!("{}-shard-{shard}-of-{count}.json", R::KIND)
    }

    /// Writes the part into `dir` (atomically); returns its path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let path = dir.join(Self::file_name(self.shard, self.run.shards()));
        let text = serde_json::to_string_pretty(self)?;
        write_file(&path, |w| w.write_all(text.as_bytes()))?;
        Ok(path)
    }

    /// The one part of this kind in `dir`, its models found in `registry`.
    fn read(dir: &Path, registry: &Arc<Registry>) -> Result<(PathBuf, Self)> {
        let found = part_files(dir, R::KIND)?;
        let path = match found.as_slice() {
            [one] => one.clone(),
            [] => bail!(
                "{}: no {}-shard-K-of-N.json (not a {} shard's output)",
                dir.display(),
                R::KIND,
                R::KIND
            ),
            _ => bail!("{}: {} shard files; give each shard's directory", dir.display(), found.len()),
        };
        // Parsed as it is read, twice: the part's text is never held whole
        // beside its rows.
        let open = || {
            quadcog_input::open_bounded(&path, quadcog_input::MAX_SHARD_BYTES)
                .with_context(|| format!("{}: cannot read", path.display()))
        };
        // The run's models first: a model not registered here is named as
        // such, not as a malformed part.
        #[derive(Deserialize)]
        struct RunOnly<R> {
            run: R,
        }
        let not_a_part = || format!("{}: not a {} shard part", path.display(), R::KIND);
        let RunOnly { run } = serde_json::from_reader::<_, RunOnly<R>>(open()?).with_context(not_a_part)?;
        if let Some(name) = run.models().iter().find(|m| registry.named(m).is_none()) {
            bail!(
                "{}: the run flew the model {name}, which is not registered here (the models are: {}): \
                 give an outside engine's folder with --engines or QUADCOG_ENGINES (docs/engines.md)",
                path.display(),
                registry.names()
            );
        }
        let mut part: Self = serde_json::from_reader(open()?).with_context(not_a_part)?;
        for Item { index, item, .. } in &mut part.items {
            item.place(registry).map_err(|e| {
                anyhow::anyhow!("{}: shard {}: item {index}: {e}", path.display(), part.shard)
            })?;
        }
        part.check(&path, registry)?;
        Ok((path, part))
    }

    /// Joins the parts in `dirs`: one run, every shard once, every item of
    /// the run once, in its order. The build that merges must be the one
    /// that ran (`build`), so that the files are what it would have
    /// written.
    pub fn merge(dirs: &[PathBuf], build: &str, registry: &Arc<Registry>) -> Result<(R, Vec<T>)> {
        let parts: Vec<(PathBuf, Self)> =
            dirs.iter().map(|d| Self::read(d, registry)).collect::<Result<_>>()?;
        let (first_path, first) = &parts[0];
        for (path, part) in &parts {
            if let (Some((name, theirs)), Some((_, ours))) = (part.run.inputs(), first.run.inputs()) {
                ensure!(
                    theirs == ours,
                    "{}: shard {}'s scenario '{name}' is not the one {} flew: it computes from other \
                     inputs (digest {} against {}): shards of two different files that share a name",
                    path.display(),
                    part.shard,
                    first_path.display(),
                    theirs.chars().take(12).collect::<String>(),
                    ours.chars().take(12).collect::<String>()
                );
            }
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
            first.run.build() == build,
            "{}: ran with quadcog {}, merging with {build}: merge with the build that ran",
            first_path.display(),
            first.run.build()
        );
        // Sizes come from the files: a count or a total larger than what
        // the parts hold is refused before anything is allocated for it.
        let count = first.run.shards();
        if count > parts.len() {
            let given: std::collections::BTreeSet<usize> = parts.iter().map(|(_, p)| p.shard).collect();
            let missing = (0..=parts.len()).find(|k| !given.contains(k)).unwrap_or(parts.len());
            bail!(
                "{}: shard {missing}/{count} is missing (given: {} of {count})",
                first_path.display(),
                parts.len()
            );
        }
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
        let total = first.run.items();
        let given: usize = parts.iter().map(|(_, p)| p.items.len()).sum();
        ensure!(
            total <= given,
            "{}: names {total} items, the shards hold {given}: items are missing",
            first_path.display()
        );
        let mut items: Vec<Option<T>> = vec![None; total];
        for (path, part) in &parts {
            let shard = Shard::new(part.shard, count).expect("checked above");
            for Item { index, item, .. } in &part.items {
                ensure!(
                    *index < total && shard.takes(*index) && items[*index].is_none(),
                    "{}: item {index} is not shard {}'s, or is given twice",
                    path.display(),
                    part.shard
                );
                items[*index] = Some(item.clone());
            }
        }
        if let Some(gap) = items.iter().position(Option::is_none) {
            bail!("item {gap} of {total} is in no shard (shard {}/{count} incomplete)", gap % count);
        }
        let run = parts.into_iter().next().expect("one part at least").1.run;
        Ok((run, items.into_iter().map(|c| c.expect("checked above")).collect()))
    }
}

/// The part files of `kind` in `dir`, sorted.
fn part_files(dir: &Path, kind: &str) -> Result<Vec<PathBuf>> {
    let prefix = format!("{kind}-shard-");
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the shard's directory", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".json"))
        })
        .collect();
    found.sort();
    Ok(found)
}

/// Which kind of run the parts in `dir` are of: the first kind with a part
/// there.
pub fn kind_in(dir: &Path) -> Result<&'static str> {
    for kind in [SweepRun::KIND, PowerRun::KIND, CampaignRun::KIND] {
        if !part_files(dir, kind)?.is_empty() {
            return Ok(kind);
        }
    }
    bail!("{}: no sweep-, power- or campaign-shard-K-of-N.json (not a shard's output)", dir.display())
}

/// What defines a sharded sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRun {
    /// The scenario's name.
    pub scenario: String,
    /// The digest of what the scenario computes from ([`inputs_digest`]).
    pub inputs: String,
    /// The grid: `[start, end, count]` of mass, x, y, z.
    pub grid: [(f64, f64, usize); 4],
    /// N.
    pub shards: usize,
    /// `quadcog --version` of the build that ran it.
    pub build: String,
}

impl RunInputs<CellRow> for SweepRun {
    const KIND: &'static str = "sweep";
    fn inputs(&self) -> Option<(&str, &str)> {
        Some((&self.scenario, &self.inputs))
    }
    fn shards(&self) -> usize {
        self.shards
    }
    fn items(&self) -> usize {
        // Counted, not listed: a grid beyond the sweep's limit counts as
        // more items than any shard holds.
        self.grid().size().unwrap_or(usize::MAX)
    }
    fn build(&self) -> &str {
        &self.build
    }
    fn derives(&self, _: &Arc<Registry>) -> Result<Derives<'_, CellRow>> {
        let grid = self.grid();
        grid.size().map_err(|e| anyhow::anyhow!("its grid: {e}"))?;
        // Each cell from its index: a part's check costs its own items,
        // not the whole grid's.
        Ok(Box::new(move |i, row| {
            let (mass, position) = grid.cell(i).ok_or("is beyond the grid")?;
            if row.mass == mass && row.position == <[f64; 3]>::from(position) {
                return Ok(());
            }
            Err(format!(
                "is off the grid: {} kg at {:?} m, where the grid's cell {i} is {mass} kg at {:?} m",
                row.mass,
                row.position,
                <[f64; 3]>::from(position)
            ))
        }))
    }
}

fn axis(a: &GridAxis) -> (f64, f64, usize) {
    (a.start, a.end, a.count)
}

impl SweepRun {
    /// The run of `grid` on `scenario` in `shards` shards.
    pub fn new(
        scenario: &quadcog_scenario::Scenario,
        grid: &SweepGrid,
        shards: usize,
        build: &str,
    ) -> Result<Self> {
        Ok(Self {
            scenario: scenario.name().into(),
            inputs: inputs_digest(scenario)?,
            grid: [axis(&grid.mass), axis(&grid.x), axis(&grid.y), axis(&grid.z)],
            shards,
            build: build.into(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> SweepGrid {
        let a = |(start, end, count): (f64, f64, usize)| GridAxis { start, end, count };
        let g = &self.grid;
        SweepGrid { mass: a(g[0]), x: a(g[1]), y: a(g[2]), z: a(g[3]) }
    }
}

/// One cell of a sweep, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellRow {
    mass: f64,
    position: [f64; 3],
    class: String,
    settling_time: Option<f64>,
    overshoot: f64,
    max_tilt: f64,
    saturated_ticks: u64,
    diverged_at: Option<f64>,
}

/// A sweep's row names no model (it flies the reference alone).
impl Place for CellRow {
    fn place(&mut self, _: &Registry) -> Result<(), String> {
        Ok(())
    }
}

impl From<&Cell> for CellRow {
    fn from(c: &Cell) -> Self {
        Self {
            mass: c.mass,
            position: c.position.into(),
            class: c.class.name().into(),
            settling_time: c.settling_time,
            overshoot: c.overshoot,
            max_tilt: c.max_tilt,
            saturated_ticks: c.saturated_ticks,
            diverged_at: c.diverged_at,
        }
    }
}

impl CellRow {
    /// The cell back.
    pub fn cell(&self) -> Result<Cell> {
        let class = [Class::Stable, Class::Saturating, Class::Diverged]
            .into_iter()
            .find(|c| c.name() == self.class)
            .with_context(|| format!("class {:?} is none of stable, saturating, diverged", self.class))?;
        Ok(Cell {
            mass: self.mass,
            position: Vector3::from(self.position),
            class,
            settling_time: self.settling_time,
            overshoot: self.overshoot,
            max_tilt: self.max_tilt,
            saturated_ticks: self.saturated_ticks,
            diverged_at: self.diverged_at,
        })
    }
}

/// A sweep's part.
pub type SweepPart = Part<SweepRun, CellRow>;

/// What defines a sharded power table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerRun {
    /// The scenario's name.
    pub scenario: String,
    /// The digest of what the scenario computes from ([`inputs_digest`]).
    pub inputs: String,
    /// `--duration`.
    pub duration: Option<f64>,
    /// `--only`.
    pub only: Option<String>,
    /// The models flown (`--models`), the reference first.
    pub models: Vec<String>,
    /// The probes of the whole table.
    pub probes: usize,
    /// N.
    pub shards: usize,
    /// `quadcog --version` of the build that ran it.
    pub build: String,
}

impl RunInputs<PowerRow> for PowerRun {
    const KIND: &'static str = "power";
    fn inputs(&self) -> Option<(&str, &str)> {
        Some((&self.scenario, &self.inputs))
    }
    fn models(&self) -> &[String] {
        &self.models
    }
    fn shards(&self) -> usize {
        self.shards
    }
    fn items(&self) -> usize {
        self.probes
    }
    fn build(&self) -> &str {
        &self.build
    }
    fn derives(&self, registry: &Arc<Registry>) -> Result<Derives<'_, PowerRow>> {
        // The probes follow from the scenario: where it resolves here (a
        // shipped name, or a file that is here), each row's probe must be
        // the run's; elsewhere the digests are the check.
        let resolved = quadcog_scenario::Scenario::resolve_in(&self.scenario, registry);
        let probes: Option<Vec<Probe>> = resolved.ok().map(|s| {
            standard_probes(&s)
                .into_iter()
                .filter(|p| self.only.as_deref().is_none_or(|o| p.path.contains(o)))
                .collect()
        });
        Ok(Box::new(move |i, row| match probes.as_ref().map(|p| p.get(i)) {
            None => Ok(()),
            Some(Some(probe)) if *probe == row.probe => Ok(()),
            Some(Some(probe)) => {
                Err(format!("probes {}, where the run's probe {i} is {}", row.probe.path, probe.path))
            }
            Some(None) => Err(format!("is beyond the {} probes of {}", probes_len(&probes), self.scenario)),
        }))
    }
}

fn probes_len(probes: &Option<Vec<Probe>>) -> usize {
    probes.as_ref().map_or(0, Vec::len)
}

/// A power table's part: its probes' rows.
pub type PowerPart = Part<PowerRun, PowerRow>;

/// What defines a sharded campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignRun {
    /// The envelope the cases are drawn from (the paper's unless said).
    #[serde(default, skip_serializing_if = "Envelope::is_paper")]
    pub envelope: Envelope,
    /// The seed.
    pub seed: u64,
    /// The cases of the whole campaign.
    pub cases: u64,
    /// The slip's size.
    pub slip: f64,
    /// The models flown (`--models`), the reference first.
    pub models: Vec<String>,
    /// N.
    pub shards: usize,
    /// `quadcog --version` of the build that ran it.
    pub build: String,
}

impl CampaignRun {
    /// The campaign's inputs as its files state them, its models placed
    /// in `registry` in the run's order (a merging process may register
    /// its engines in another).
    pub fn inputs(&self, registry: &Registry) -> anyhow::Result<quadcog_report::campaign::CampaignInputs> {
        let models = self
            .models
            .iter()
            .map(|name| registry.parse(name).map_err(|e| anyhow::anyhow!("the campaign's models: {e}")))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let engines = models.iter().copied().filter(|&m| registry.engine(m).is_some()).collect();
        Ok(quadcog_report::campaign::CampaignInputs {
            seed: self.seed,
            cases: self.cases,
            slip: self.slip,
            models,
            engines,
        })
    }
}

impl RunInputs<Record> for CampaignRun {
    const KIND: &'static str = "campaign";
    fn models(&self) -> &[String] {
        &self.models
    }
    fn shards(&self) -> usize {
        self.shards
    }
    fn items(&self) -> usize {
        self.cases as usize
    }
    fn build(&self) -> &str {
        &self.build
    }
    fn derives(&self, registry: &Arc<Registry>) -> Result<Derives<'_, Record>> {
        let names: Vec<&str> = self.models.iter().map(String::as_str).collect();
        let flown =
            Arc::new(registry.flying(&names).map_err(|e| anyhow::anyhow!("the campaign's models: {e}"))?);
        Ok(Box::new(move |i, record| {
            if record.case == draw_in(self.envelope, self.seed, i as u64, &flown) {
                Ok(())
            } else {
                Err(format!(
                    "is not case {i} of seed {} ({} envelope): its drawn numbers differ",
                    self.seed,
                    self.envelope.name()
                ))
            }
        }))
    }
}

/// A campaign's part: its cases' records.
pub type CampaignPart = Part<CampaignRun, Record>;

#[cfg(test)]
mod tests {
    use super::*;

    /// A power row's probe must be the run's probe of its index when the
    /// scenario resolves here; a scenario that does not resolve leaves the
    /// digests as the check.
    #[test]
    fn a_power_row_must_probe_what_its_index_names() {
        let run = |scenario: &str| PowerRun {
            scenario: scenario.into(),
            inputs: String::new(),
            duration: None,
            only: None,
            models: vec!["equations".into()],
            probes: 1,
            shards: 1,
            build: "test".into(),
        };
        let probes = standard_probes(&quadcog_models::resolve("hover-no-payload").unwrap());
        let row = |probe: &Probe| PowerRow { probe: probe.clone(), found: Vec::new() };
        let shipped = run("hover-no-payload");
        let builtin = Arc::new(quadcog_models::builtin());
        let derives = shipped.derives(&builtin).unwrap();
        derives(0, &row(&probes[0])).unwrap();
        let err = derives(0, &row(&probes[1])).unwrap_err();
        assert!(
            err.contains(&format!(
                "probes {}, where the run's probe 0 is {}",
                probes[1].path, probes[0].path
            )),
            "{err}"
        );
        assert!(derives(probes.len(), &row(&probes[0])).unwrap_err().contains("is beyond the"));
        let elsewhere = run("a-scenario-not-here");
        elsewhere.derives(&builtin).unwrap()(0, &row(&probes[1])).unwrap();
    }
}
