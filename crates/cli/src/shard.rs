//! Splitting a campaign's work between the tasks of a cluster job
//! (docs/scale-out.md): `--shard K/N` takes every item whose index `i` has
//! `i % N == K` (round robin: neighbouring grid cells, which cost alike,
//! land in different shards), the same items on every machine whatever its
//! thread count. `auto/N` takes K from the task index a scheduler gives:
//! Slurm job arrays set `SLURM_ARRAY_TASK_ID`, Kubernetes Indexed Jobs
//! `JOB_COMPLETION_INDEX`.

use std::fmt;
use std::str::FromStr;

/// The environment variables `auto/N` reads, in order.
pub const TASK_INDEX_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

/// A `--shard` argument as written: `K/N`, or `auto/N` (K from the
/// environment, resolved by [`ShardSpec::resolve`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSpec {
    /// `K/N`.
    Fixed(Shard),
    /// `auto/N`.
    Auto {
        /// N.
        count: usize,
    },
}

impl Shard {
    /// Shard `index` of `count`; `None` unless `index < count`.
    pub fn new(index: usize, count: usize) -> Option<Self> {
        (index < count).then_some(Self { index, count })
    }
    /// K.
    pub fn index(&self) -> usize {
        self.index
    }
    /// N.
    pub fn count(&self) -> usize {
        self.count
    }
    /// Whether item `i` of the whole run is this shard's.
    pub fn takes(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The most shards a run may be split into: a Kubernetes Indexed Job's
/// largest completion count (Slurm's default array limit is 1,001); a
/// merge keeps one entry a shard.
pub const MAX_SHARDS: usize = 100_000;

fn count_of(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=MAX_SHARDS).contains(&n) => Ok(n),
        _ => Err(format!("N must be a whole number of shards from 1 to {MAX_SHARDS}, got {text:?}")),
    }
}

impl FromStr for ShardSpec {
    type Err = String;

    /// `K/N` (0-based K) or `auto/N`.
    fn from_str(text: &str) -> Result<Self, String> {
        let (k, n) = text.split_once('/').ok_or_else(|| format!("expected K/N or auto/N, got {text:?}"))?;
        let count = count_of(n)?;
        if k == "auto" {
            return Ok(ShardSpec::Auto { count });
        }
        let index = k.parse::<usize>().map_err(|_| format!("K must be a whole number or auto, got {k:?}"))?;
        Shard::new(index, count)
            .map(ShardSpec::Fixed)
            .ok_or_else(|| format!("K = {index} is not below N = {count} (shards are 0..{count})"))
    }
}

impl ShardSpec {
    /// The shard, with `auto`'s K read through `var` (the environment, or
    /// a stand-in in tests) from [`TASK_INDEX_VARIABLES`], the first that
    /// is set; a one-line error when none is, or K is not below N.
    pub fn resolve(&self, var: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let count = match *self {
            ShardSpec::Fixed(shard) => return Ok(shard),
            ShardSpec::Auto { count } => count,
        };
        let (name, value) = TASK_INDEX_VARIABLES
            .iter()
            .find_map(|name| var(name).map(|v| (*name, v)))
            .ok_or_else(|| format!("auto/{count}: neither {} is set", TASK_INDEX_VARIABLES.join(" nor ")))?;
        let index = value
            .trim()
            .parse::<usize>()
            .map_err(|_| format!("auto/{count}: {name} = {value:?} is not an index"))?;
        Shard::new(index, count).ok_or_else(|| {
            format!("auto/{count}: {name} = {index} is not below N = {count} (an array of {count} tasks is 0..{count})")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_resolve() {
        assert_eq!("2/3".parse::<ShardSpec>(), Ok(ShardSpec::Fixed(Shard::new(2, 3).unwrap())));
        assert!("3/3".parse::<ShardSpec>().unwrap_err().contains("not below N = 3"));
        assert!("1/0".parse::<ShardSpec>().is_err());
        assert!("x/2".parse::<ShardSpec>().is_err());
        assert!("12".parse::<ShardSpec>().is_err());
        let auto: ShardSpec = "auto/4".parse().unwrap();
        let none = |_: &str| None;
        assert!(
            auto.resolve(none).unwrap_err().contains("neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX")
        );
        let slurm = |v: &str| (v == "SLURM_ARRAY_TASK_ID").then(|| "3".to_owned());
        assert_eq!(auto.resolve(slurm).unwrap(), Shard::new(3, 4).unwrap());
        // Slurm first, then Kubernetes.
        let both = |v: &str| Some(if v == "SLURM_ARRAY_TASK_ID" { "1" } else { "2" }.to_owned());
        assert_eq!(auto.resolve(both).unwrap().index(), 1);
        let k8s = |v: &str| (v == "JOB_COMPLETION_INDEX").then(|| "2".to_owned());
        assert_eq!(auto.resolve(k8s).unwrap().index(), 2);
        let high = |_: &str| Some("4".to_owned());
        assert!(auto.resolve(high).unwrap_err().contains("is not below N = 4"));
        // Round robin covers every item exactly once.
        let shards: Vec<Shard> = (0..3).map(|k| Shard::new(k, 3).unwrap()).collect();
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.takes(i)).count(), 1);
        }
    }
}
