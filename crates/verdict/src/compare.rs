//! Channel-wise comparison of trajectories, the cross-check tolerances, and
//! the convergence study of an engine model against the equation model.

use crate::convergence::{observed_order, richardson};
use quadcog_harness::{Channel, Trajectory};
use quadcog_registry::{ModelKind, Tolerance};

/// Largest and RMS difference of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelDiff {
    /// The channel.
    pub channel: Channel,
    /// Largest |difference| (yaw wrapped to (-pi, pi]).
    pub max: f64,
    /// Root mean square of the difference.
    pub rms: f64,
    /// Time of the largest difference, s.
    pub t_at_max: f64,
}

/// Per-channel differences `other - reference`. Both must have the same
/// sample times.
pub fn channel_diffs(reference: &Trajectory, other: &Trajectory) -> Vec<ChannelDiff> {
    assert_eq!(reference.samples.len(), other.samples.len(), "trajectories of different length");
    Channel::ALL
        .iter()
        .map(|&channel| {
            let (mut max, mut sum2, mut t_at_max) = (0.0f64, 0.0f64, 0.0);
            for (a, b) in reference.samples.iter().zip(&other.samples) {
                let d = channel.difference(b, a).abs();
                sum2 += d * d;
                if d > max {
                    max = d;
                    t_at_max = a.t;
                }
            }
            ChannelDiff { channel, max, rms: (sum2 / reference.samples.len() as f64).sqrt(), t_at_max }
        })
        .collect()
}

/// The three numbers the cross-check tolerances are about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Largest difference of any Euler angle, rad.
    pub angles: f64,
    /// Largest difference of z, m.
    pub z: f64,
    /// Largest difference of x or y, relative to the reference's largest
    /// horizontal excursion (x and y are not controlled and drift tens of
    /// metres).
    pub xy_relative: f64,
}

impl Summary {
    /// Summary of `other` against `reference`.
    pub fn of(reference: &Trajectory, other: &Trajectory) -> Self {
        Self::from_diffs(&channel_diffs(reference, other), reference)
    }

    /// The summary of the channel differences `diffs` of a run against
    /// `reference`.
    pub fn from_diffs(diffs: &[ChannelDiff], reference: &Trajectory) -> Self {
        let max_of = |cs: &[Channel]| {
            diffs.iter().filter(|d| cs.contains(&d.channel)).map(|d| d.max).fold(0.0, f64::max)
        };
        Self {
            angles: max_of(&Channel::ANGLES),
            z: max_of(&[Channel::Z]),
            xy_relative: max_of(&[Channel::X, Channel::Y]) / reference.max_excursion().max(1e-9),
        }
    }

    /// The failures of this summary against `tolerance` (an engine's quick
    /// screen), as (group, value, bound) triples.
    pub fn failures(&self, tolerance: &Tolerance) -> Vec<(&'static str, f64, f64)> {
        let bounds = [tolerance.angles, tolerance.z, tolerance.xy_relative];
        self.parts()
            .iter()
            .zip(bounds)
            .filter(|((_, v, _), bound)| v.is_nan() || *v > *bound)
            .map(|((name, v, _), bound)| (*name, *v, bound))
            .collect()
    }

    /// The values as (name, value, unit) triples, in a fixed order.
    pub fn parts(&self) -> [(&'static str, f64, &'static str); 3] {
        [("angles", self.angles, "rad"), ("z", self.z, "m"), ("x, y", self.xy_relative, "of max excursion")]
    }
}

/// The Richardson-extrapolated trajectory `2 x(dt/2) - x(dt)` must agree with
/// the equation model at least this many times better than `x(dt/2)`: it
/// cancels the first-order error, and what is left is second order (a real
/// model mismatch would instead leave a floor that no refinement removes).
pub const RICHARDSON_GAIN: f64 = 10.0;

/// An engine model against the equation model at dt, dt/2 and dt/4.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// The engine model.
    pub model: ModelKind,
    /// Engine step of each run, s.
    pub engine_dt: [f64; 3],
    /// Substeps of each run.
    pub substeps: usize,
    /// Difference from the equation model at each step.
    pub summaries: [Summary; 3],
    /// Difference of `2 x(dt/2) - x(dt)` from the equation model.
    pub richardson: Summary,
}

impl Convergence {
    /// The study from the equation model's trajectory and the engine's at
    /// the three refinements.
    pub fn new(
        model: ModelKind,
        engine_dt: [f64; 3],
        substeps: usize,
        reference: &Trajectory,
        runs: [&Trajectory; 3],
    ) -> Self {
        let summaries = runs.map(|r| Summary::of(reference, r));
        let richardson = Summary::of(reference, &richardson(runs[0], runs[1]));
        Self { model, engine_dt, substeps, summaries, richardson }
    }

    /// Observed orders `log2(e(dt) / e(dt/2))` and `log2(e(dt/2) / e(dt/4))`
    /// for angles, z and x/y.
    pub fn orders(&self) -> [[f64; 3]; 2] {
        let order = |a: &Summary, b: &Summary| {
            [
                observed_order(a.angles, b.angles),
                observed_order(a.z, b.z),
                observed_order(a.xy_relative, b.xy_relative),
            ]
        };
        [order(&self.summaries[0], &self.summaries[1]), order(&self.summaries[1], &self.summaries[2])]
    }

    /// How many times closer to the equation model the Richardson
    /// extrapolation is than `x(dt/2)`, for angles, z and x/y.
    pub fn richardson_gains(&self) -> [f64; 3] {
        let (f, r) = (&self.summaries[1], &self.richardson);
        [f.angles / r.angles, f.z / r.z, f.xy_relative / r.xy_relative]
    }
}
