//! The paper's claims (docs/model.md section 7) as metrics computed from a
//! trajectory ([`ClaimMetrics`]), the runs that measure them on the shipped
//! scenarios ([`ClaimsStudy`]) and the verdicts drawn from those metrics
//! ([`ClaimsStudy::verdicts`]).
//!
//! Every metric is a maximum, minimum, mean or RMS of one channel (or of its
//! error) over a window, so it moves by no more than the channel's largest
//! difference between two runs, times a known factor
//! ([`ClaimMetrics::agrees_with`]): that is how claim 1 is judged.

use std::sync::atomic::{AtomicUsize, Ordering};

use quadcog_controller::Segment;
use quadcog_harness::{Channel, RunError, Sample, Trajectory};
use quadcog_plant::{BodyState, wrap_angle};
use quadcog_registry::{ModelKind, Registry};
use quadcog_scenario::{NominalMass, Scenario};
use quadcog_verdict::channel_diffs;
use rayon::prelude::*;

/// Settling band of the altitude step: 2 % of its height.
pub const SETTLING_BAND: f64 = 0.02;
/// z must stay inside the band for at least this long at the end of a run
/// for the run to count as settled, s.
pub const SETTLING_HOLD: f64 = 5.0;
/// Window at the end of a run over which the steady state is measured, s:
/// two periods of the lightly damped altitude loop (about 4.9 s).
pub const STEADY_WINDOW: f64 = 10.0;
/// Window from a doublet's start over which its error RMS is taken, s (the
/// doublet's two halves and the recovery after it).
pub const DOUBLET_RMS_WINDOW: f64 = 4.0;
/// Window just before a doublet over which its bias is averaged, s.
pub const BIAS_WINDOW: f64 = 0.1;

/// The altitude step's overshoot and 2 % settling time, accumulated sample
/// by sample: shared by the claim metrics (from a trajectory) and the sweep
/// (on the fly).
#[derive(Debug, Clone, Copy)]
pub struct AltitudeStep {
    step_tick: u64,
    target: f64,
    height: f64,
    ts: f64,
    peak: f64,
    last_outside: Option<u64>,
    last_tick: u64,
}

impl AltitudeStep {
    /// For `scenario`'s altitude reference: the step is the first `Step`
    /// segment (tick 0 without one), its target the reference at the end.
    pub fn new(scenario: &Scenario) -> Self {
        let z = &scenario.schedule().z;
        let step_tick = z
            .segments
            .iter()
            .filter_map(|seg| match seg {
                quadcog_controller::Segment::Step { start, .. } => Some(*start),
                _ => None,
            })
            .min()
            .unwrap_or(0);
        let target = z.at(scenario.ticks());
        Self {
            step_tick,
            target,
            height: (target - z.at(0)).abs().max(1e-9),
            ts: scenario.ts(),
            peak: f64::MIN,
            last_outside: None,
            last_tick: 0,
        }
    }

    /// Takes the altitude `z` of tick `k` (ticks in increasing order).
    #[inline]
    pub fn observe(&mut self, k: u64, z: f64) {
        self.last_tick = k;
        if k >= self.step_tick {
            self.peak = self.peak.max(z);
            if (z - self.target).abs() > SETTLING_BAND * self.height {
                self.last_outside = Some(k);
            }
        }
    }

    /// Peak above the target as a fraction of the step.
    pub fn overshoot(&self) -> f64 {
        (self.peak - self.target) / self.height
    }

    /// Time after which z stays inside the band, if it then stays there for
    /// at least [`SETTLING_HOLD`] until the last observed tick.
    pub fn settling_time(&self) -> Option<f64> {
        let settled = self.last_outside.map_or(self.step_tick, |k| k + 1);
        let t = settled as f64 * self.ts;
        (self.last_tick as f64 * self.ts - t >= SETTLING_HOLD).then_some(t)
    }
}

/// One of the three attitude axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Roll, phi.
    Roll,
    /// Pitch, theta.
    Pitch,
    /// Yaw, psi (errors wrapped to (-pi, pi]).
    Yaw,
}

impl Axis {
    /// Every axis.
    pub const ALL: [Axis; 3] = [Axis::Roll, Axis::Pitch, Axis::Yaw];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
            Axis::Yaw => "yaw",
        }
    }

    /// The trajectory channel of the axis's angle.
    fn channel(self) -> Channel {
        match self {
            Axis::Roll => Channel::Phi,
            Axis::Pitch => Channel::Theta,
            Axis::Yaw => Channel::Psi,
        }
    }

    fn angle(self, s: &Sample) -> f64 {
        match self {
            Axis::Roll => s.phi,
            Axis::Pitch => s.theta,
            Axis::Yaw => s.psi,
        }
    }

    fn signal(self, scenario: &Scenario) -> &quadcog_controller::Signal {
        let sched = scenario.schedule();
        match self {
            Axis::Roll => &sched.phi,
            Axis::Pitch => &sched.theta,
            Axis::Yaw => &sched.psi,
        }
    }
}

/// How one doublet was tracked. Overshoots are fractions of the doublet's
/// amplitude `A`; the first half is the one commanded to `+A` (for a
/// negative amplitude, the signs swap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubletMetrics {
    /// The axis.
    pub axis: Axis,
    /// Start of the doublet, s.
    pub start: f64,
    /// Commanded amplitude `A`, rad.
    pub amplitude: f64,
    /// `max over the first half of (angle - base) / A - 1`, `base` the
    /// reference just before the doublet.
    pub first_half_overshoot: f64,
    /// The mirror on the second half: `max of -(angle - base) / A - 1`.
    pub second_half_overshoot: f64,
    /// `(max on the first half - min on the second) / (2 A) - 1`: free of
    /// any bias the doublet rides on.
    pub swing_overshoot: f64,
    /// RMS of the error about [`Self::bias`] from the start to
    /// [`DOUBLET_RMS_WINDOW`] after it, rad: the doublet response without
    /// the static deflection it rides on.
    pub error_rms: f64,
    /// Mean error `angle - reference` over [`BIAS_WINDOW`] before the start,
    /// rad.
    pub bias: f64,
}

impl DoubletMetrics {
    /// The smallest fraction of the amplitude reached, with the right sign,
    /// in either half.
    pub fn reached(&self) -> f64 {
        1.0 + self.first_half_overshoot.min(self.second_half_overshoot)
    }
}

/// The altitude step and the steady state of the altitude error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeMetrics {
    /// Peak of z above the step target, as a fraction of the step.
    pub overshoot: f64,
    /// Time after which z stays inside the 2 % band around the target, s;
    /// `None` unless it then stays inside for at least [`SETTLING_HOLD`]
    /// until the end of the run.
    pub settling_time: Option<f64>,
    /// `z - z_ref` at the tick before the step, m: negative when the
    /// vehicle has sagged below its reference (a payload the controller
    /// does not know).
    pub sag: f64,
    /// Signed mean of `z - z_ref` over the last [`STEADY_WINDOW`], m: an
    /// offset.
    pub steady_mean: f64,
    /// Peak-to-peak of `z - z_ref` over the same window, m: an oscillation.
    pub steady_peak_to_peak: f64,
}

/// What the paper's claims are about, measured on one run.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimMetrics {
    /// The altitude step and steady state.
    pub altitude: AltitudeMetrics,
    /// Every doublet of the references, roll, pitch and yaw in turn, each
    /// axis's in start order.
    pub doublets: Vec<DoubletMetrics>,
    /// Largest |theta| before the first doublet, rad: the pitch transient
    /// of the payload's static moment.
    pub pitch_initial_peak: f64,
    /// Signed mean attitude error over the last [`STEADY_WINDOW`], roll,
    /// pitch, yaw, rad.
    pub steady_attitude: [f64; 3],
}

/// Mean of `f(k)` for `k` in `range` (0 for an empty range).
fn mean(range: std::ops::Range<usize>, f: impl Fn(usize) -> f64) -> f64 {
    let n = range.len();
    if n == 0 { 0.0 } else { range.map(f).sum::<f64>() / n as f64 }
}

impl ClaimMetrics {
    /// Metrics of `run` under `scenario`'s references.
    pub fn of(run: &Trajectory, scenario: &Scenario) -> Self {
        let ts = scenario.ts();
        let s = &run.samples;
        let n = s.len();
        let sched = scenario.schedule();
        let mut step = AltitudeStep::new(scenario);
        for (k, x) in s.iter().enumerate() {
            step.observe(k as u64, x.z);
        }
        let z_error = |k: usize| s[k].z - sched.z.at(k as u64);
        let sag =
            step.step_tick.checked_sub(1).filter(|&k| (k as usize) < n).map_or(0.0, |k| z_error(k as usize));
        let window = ((STEADY_WINDOW / ts).round() as usize).min(n);
        let tail = n - window;
        let (lo, hi) = (tail..n)
            .map(z_error)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| (lo.min(e), hi.max(e)));
        let altitude = AltitudeMetrics {
            overshoot: step.overshoot(),
            settling_time: step.settling_time(),
            sag,
            steady_mean: mean(tail..n, z_error),
            steady_peak_to_peak: if window > 0 { hi - lo } else { 0.0 },
        };
        let error = |axis: Axis, k: usize| wrap_angle(axis.angle(&s[k]) - axis.signal(scenario).at(k as u64));
        let mut doublets = Vec::new();
        for axis in Axis::ALL {
            let mut starts: Vec<(u64, u64, f64)> = axis
                .signal(scenario)
                .segments
                .iter()
                .filter_map(|seg| match *seg {
                    Segment::Doublet { start, width, amplitude } => Some((start, width, amplitude)),
                    _ => None,
                })
                .collect();
            starts.sort_by_key(|d| d.0);
            for (start, width, amplitude) in starts {
                let (a, w) = (start as usize, width as usize);
                if a == 0 || a + 2 * w > n || amplitude == 0.0 {
                    continue;
                }
                let sign = amplitude.signum();
                let size = amplitude.abs();
                let base = axis.signal(scenario).at(start - 1);
                // The response about the base, wrapped like the error.
                let response =
                    |k: usize| sign * (error(axis, k) + axis.signal(scenario).at(k as u64) - base) / size;
                let first = (a..a + w).map(response).fold(f64::NEG_INFINITY, f64::max);
                let second = (a + w..a + 2 * w).map(|k| -response(k)).fold(f64::NEG_INFINITY, f64::max);
                let bias_ticks = ((BIAS_WINDOW / ts).round() as usize).clamp(1, a);
                let bias = mean(a - bias_ticks..a, |k| error(axis, k));
                let end = (a + (DOUBLET_RMS_WINDOW / ts).round() as usize).min(n);
                let error_rms = mean(a..end, |k| (error(axis, k) - bias).powi(2)).sqrt();
                doublets.push(DoubletMetrics {
                    axis,
                    start: start as f64 * ts,
                    amplitude,
                    first_half_overshoot: first - 1.0,
                    second_half_overshoot: second - 1.0,
                    swing_overshoot: (first + second) / 2.0 - 1.0,
                    error_rms,
                    bias,
                });
            }
        }
        let first_doublet =
            doublets.iter().map(|d| (d.start / ts).round() as usize).min().unwrap_or(n).min(n);
        let pitch_initial_peak = s[..first_doublet].iter().map(|x| x.theta.abs()).fold(0.0, f64::max);
        let steady_attitude = Axis::ALL.map(|axis| mean(tail..n, |k| error(axis, k)));
        Self { altitude, doublets, pitch_initial_peak, steady_attitude }
    }

    /// The doublet metrics of `axis`'s first doublet, if it has one.
    pub fn doublet(&self, axis: Axis) -> Option<&DoubletMetrics> {
        self.doublets.iter().find(|d| d.axis == axis)
    }

    /// Whether every metric of `other` (another model's run of the same
    /// scenario) lies within what the runs' channel differences allow:
    /// `d` holds the largest |difference| of z, phi, theta and psi between
    /// the two runs. Maxima, minima and means of a channel move by at most
    /// its difference; an error about a mean by twice that; fractions of a
    /// step or an amplitude by the difference over it. `slack` covers the
    /// rounding of the sums (relative). Returns the first metric outside
    /// its bound.
    pub fn agrees_with(&self, other: &Self, d: &ChannelDifferences, slack: f64) -> Result<(), String> {
        let check = |what: String, x: f64, y: f64, bound: f64| {
            let allowed = bound * (1.0 + slack) + slack * x.abs().max(y.abs());
            if (x - y).abs() <= allowed {
                Ok(())
            } else {
                Err(format!("{what}: {x} vs {y}, more than the {bound:.3e} the trajectories allow"))
            }
        };
        let (a, b) = (&self.altitude, &other.altitude);
        check("altitude overshoot".into(), a.overshoot, b.overshoot, d.z / d.step_height)?;
        check("sag".into(), a.sag, b.sag, d.z)?;
        check("steady z mean".into(), a.steady_mean, b.steady_mean, d.z)?;
        check("steady z peak-to-peak".into(), a.steady_peak_to_peak, b.steady_peak_to_peak, 2.0 * d.z)?;
        check("initial pitch peak".into(), self.pitch_initial_peak, other.pitch_initial_peak, d.angle[1])?;
        for (i, axis) in Axis::ALL.iter().enumerate() {
            let what = format!("steady {} bias", axis.name());
            check(what, self.steady_attitude[i], other.steady_attitude[i], d.angle[i])?;
        }
        if self.doublets.len() != other.doublets.len() {
            return Err("different doublets".into());
        }
        for (x, y) in self.doublets.iter().zip(&other.doublets) {
            let dd = d.angle[x.axis as usize];
            let size = x.amplitude.abs();
            let name = |m: &str| format!("{} doublet at {} s: {m}", x.axis.name(), x.start);
            check(name("first half"), x.first_half_overshoot, y.first_half_overshoot, dd / size)?;
            check(name("second half"), x.second_half_overshoot, y.second_half_overshoot, dd / size)?;
            check(name("swing"), x.swing_overshoot, y.swing_overshoot, dd / size)?;
            check(name("error RMS"), x.error_rms, y.error_rms, 2.0 * dd)?;
            check(name("bias"), x.bias, y.bias, dd)?;
        }
        Ok(())
    }
}

/// The largest differences between two runs of one scenario, per channel
/// the claim metrics read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelDifferences {
    /// Largest |difference| of z, m.
    pub z: f64,
    /// Largest |difference| of the horizontal position, m.
    pub xy: f64,
    /// Largest |difference| of phi, theta, psi (wrapped), rad.
    pub angle: [f64; 3],
    /// Height of the scenario's altitude step, m (what the overshoot is a
    /// fraction of).
    pub step_height: f64,
}

impl ChannelDifferences {
    /// Between `a` and `b`, runs of `scenario` (the one per-channel
    /// difference, [`channel_diffs`]).
    pub fn between(a: &Trajectory, b: &Trajectory, scenario: &Scenario) -> Self {
        let diffs = channel_diffs(b, a);
        let max = |c: Channel| diffs.iter().find(|d| d.channel == c).map_or(0.0, |d| d.max);
        Self {
            z: max(Channel::Z),
            xy: max(Channel::X).max(max(Channel::Y)),
            angle: Axis::ALL.map(|axis| max(axis.channel())),
            step_height: AltitudeStep::new(scenario).height,
        }
    }

    /// Largest attitude difference, rad.
    pub fn max_angle(&self) -> f64 {
        self.angle.into_iter().fold(0.0, f64::max)
    }
}

/// Static deflections a proportional-only loop would settle at under the
/// payload's moment about O (roll, pitch, rad) and weight (altitude, m).
/// In steady flight the vehicle's acceleration and gravity together act
/// along `-z_B` (the thrust balances them), so the payload's moment about
/// O is `m_o g (-l_y, l_x)` whatever the tilt, and the roll and pitch loops
/// hold it with `kp phi` and `kp theta`: `m_o g l_x / kp` in pitch. The
/// altitude loop holds the weight the controller does not compensate with
/// `kp dz`. The integrators remove all three; these say how much they had
/// to remove.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionalOnly {
    /// `m_o g |l_y| / kp_roll`, rad.
    pub roll: f64,
    /// `m_o g |l_x| / kp_pitch`, rad.
    pub pitch: f64,
    /// `(m - m_nom) g / kp_z`, m.
    pub altitude: f64,
}

impl ProportionalOnly {
    /// For `scenario`'s payload, gains and nominal mass.
    pub fn of(scenario: &Scenario) -> Self {
        let c = scenario.controller();
        let g = c.gravity();
        let (m, l) = scenario.payload().map_or((0.0, Default::default()), |p| (p.mass(), p.p_OL_B()));
        let unknown = scenario.vehicle().mass_properties().mass - c.nominal_mass();
        Self {
            roll: m * g * l.y.abs() / c.gains().roll.kp,
            pitch: m * g * l.x.abs() / c.gains().pitch.kp,
            altitude: unknown * g / c.gains().altitude.kp,
        }
    }
}

/// The paper's run length, s.
pub const PAPER_WINDOW: f64 = 20.0;
/// The run length at which the steady state is judged, s: the altitude
/// loop (damping ratio about 0.08) settles to 2 % after about 40 s
/// (docs/model.md section 7).
pub const LONG_WINDOW: f64 = 60.0;
/// The scenarios of claims 3 and 4, by payload: none, 0.1 kg, 0.2 kg at the
/// same place.
pub const PAYLOAD_SERIES: [&str; 3] = ["hover-no-payload", "paper-payload-0.1kg", "paper-payload-0.2kg"];
/// Claim 1's reading of "the same response": no channel differs by more
/// than 1 % of what is commanded (the 0.1 rad doublets, the 1 m step),
/// less than a line width on the paper's figures.
pub const SAME_RESPONSE_FRACTION: f64 = 1e-2;
/// Claim 2's reading of "tracks the doublets": each half reaches at least
/// half of the commanded amplitude, with the right sign.
pub const TRACKING_REACHED: f64 = 0.5;
/// Claim 2's reading of "integral action removes the steady-state error":
/// after the long run, the signed mean error is below 1 % of the static
/// offset a proportional-only loop would keep ([`ProportionalOnly`]).
pub const REMOVED_FRACTION: f64 = 1e-2;
/// Relative rounding slack of the metric bounds of claim 1: sums of up to
/// 60,000 terms of order one lose a few times 1e-12 relative.
pub const METRIC_ROUNDING: f64 = 1e-9;

/// A model's metrics and, for an engine, its largest differences from the
/// equation model's run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelClaims {
    /// The model.
    pub model: ModelKind,
    /// Its metrics.
    pub metrics: ClaimMetrics,
    /// Against the equation model (`None` for the equation model).
    pub differences: Option<ChannelDifferences>,
    /// For an engine: the first metric outside the bound its differences
    /// allow (`Ok` when every one is inside).
    pub agreement: Result<(), String>,
}

/// One scenario's claim runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioClaims {
    /// Scenario name.
    pub name: String,
    /// Payload mass, kg (0 without payload).
    pub payload_mass: f64,
    /// What a proportional-only loop would keep.
    pub proportional_only: ProportionalOnly,
    /// Over [`PAPER_WINDOW`]: equations, compound, welded.
    pub paper: Vec<ModelClaims>,
    /// Over [`LONG_WINDOW`]: equations, compound.
    pub long: Vec<ModelClaims>,
    /// The equation model over [`PAPER_WINDOW`] with the controller
    /// compensating the true mass ([`NominalMass::True`]): claim 4's
    /// counterfactual.
    pub known_mass: ClaimMetrics,
}

impl ScenarioClaims {
    /// The equation model's metrics over the paper's window.
    pub fn equations(&self) -> &ClaimMetrics {
        &self.paper[0].metrics
    }
    /// The equation model's metrics over the long window.
    pub fn equations_long(&self) -> &ClaimMetrics {
        &self.long[0].metrics
    }
}

/// The claims measured on a set of scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimsStudy {
    /// In the order given.
    pub scenarios: Vec<ScenarioClaims>,
}

/// A claim and what the models say of it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimVerdict {
    /// 1 to 4, as in docs/model.md section 7.
    pub claim: usize,
    /// The claim.
    pub statement: &'static str,
    /// Whether the models support it, on the metric named in `evidence`.
    pub holds: bool,
    /// The numbers behind the verdict, in a sentence or two.
    pub evidence: String,
}

/// What one job of the study runs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Job {
    Paper(ModelKind),
    Long(ModelKind),
    KnownMass,
}

/// The jobs of one scenario, from the registry: every model over the
/// paper's window, the reference and the first engine over the long one
/// (the long window asks what the controller does; one engine confirms the
/// reference's answer at a third of the cost of all), and the reference
/// with the controller knowing the mass.
fn jobs(registry: &Registry) -> Vec<Job> {
    let mut jobs: Vec<Job> = registry.all().into_iter().map(Job::Paper).collect();
    jobs.push(Job::Long(quadcog_models::REFERENCE));
    jobs.extend(registry.engines().first().map(|&m| Job::Long(m)));
    jobs.push(Job::KnownMass);
    jobs
}

impl ClaimsStudy {
    /// Runs every scenario through the jobs of the study (in parallel):
    /// each model over the paper's window, the equation model and the
    /// compound assembly over the long one, and the equation model with the
    /// controller knowing the mass. `progress(done, total)` is called after
    /// each run.
    pub fn measure(
        scenarios: &[Scenario],
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Self, RunError> {
        let per_scenario: Vec<Vec<Job>> = scenarios.iter().map(|s| jobs(s.registry())).collect();
        let jobs: Vec<(usize, Job)> =
            per_scenario.iter().enumerate().flat_map(|(i, jobs)| jobs.iter().map(move |&j| (i, j))).collect();
        let done = AtomicUsize::new(0);
        let runs: Vec<(Scenario, ModelKind, Trajectory)> = jobs
            .par_iter()
            .map(|&(i, job)| {
                let base = &scenarios[i];
                let (scenario, model) = match job {
                    Job::Paper(m) => (base.with_duration(PAPER_WINDOW), m),
                    Job::Long(m) => (base.with_duration(LONG_WINDOW), m),
                    Job::KnownMass => (
                        base.with_duration(PAPER_WINDOW).and_then(|s| s.with_nominal_mass(NominalMass::True)),
                        quadcog_models::REFERENCE,
                    ),
                };
                let scenario = scenario.expect("the claim windows are whole numbers of ticks");
                let run = quadcog_harness::Run::record(
                    scenario.build(model).as_mut(),
                    &scenario,
                    &BodyState::at_rest_level(),
                    &mut |_| {},
                )
                .completed()?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, jobs.len());
                Ok((scenario, model, run))
            })
            .collect::<Result<_, RunError>>()?;
        let mut runs = runs.as_slice();
        let scenarios = scenarios
            .iter()
            .zip(&per_scenario)
            .map(|(base, jobs)| {
                let paper = jobs.iter().filter(|j| matches!(j, Job::Paper(_))).count();
                let long = jobs.iter().filter(|j| matches!(j, Job::Long(_))).count();
                let (these, rest) = runs.split_at(jobs.len());
                runs = rest;
                let runs = these;
                // Each window's first run is the equation model's: the
                // reference of the engines after it.
                let models = |range: std::ops::Range<usize>| -> Vec<ModelClaims> {
                    let (reference_scenario, _, reference) = &runs[range.start];
                    let reference_metrics = ClaimMetrics::of(reference, reference_scenario);
                    runs[range]
                        .iter()
                        .map(|&(ref scenario, model, ref run)| {
                            if model == quadcog_models::REFERENCE {
                                let metrics = reference_metrics.clone();
                                return ModelClaims { model, metrics, differences: None, agreement: Ok(()) };
                            }
                            let metrics = ClaimMetrics::of(run, scenario);
                            let d = ChannelDifferences::between(run, reference, reference_scenario);
                            let agreement = reference_metrics.agrees_with(&metrics, &d, METRIC_ROUNDING);
                            ModelClaims { model, metrics, differences: Some(d), agreement }
                        })
                        .collect()
                };
                // jobs(): the paper window's models, the long window's,
                // then the known-mass run.
                let (known_scenario, _, known_run) = &runs[paper + long];
                ScenarioClaims {
                    name: base.name().to_owned(),
                    payload_mass: base.payload().map_or(0.0, |p| p.mass()),
                    proportional_only: ProportionalOnly::of(base),
                    paper: models(0..paper),
                    long: models(paper..paper + long),
                    known_mass: ClaimMetrics::of(known_run, known_scenario),
                }
            })
            .collect();
        Ok(Self { scenarios })
    }

    /// The scenario named `name`.
    pub fn scenario(&self, name: &str) -> Option<&ScenarioClaims> {
        self.scenarios.iter().find(|s| s.name == name)
    }

    /// [`PAYLOAD_SERIES`], if the study has all three.
    fn series(&self) -> Option<[&ScenarioClaims; 3]> {
        let [a, b, c] = PAYLOAD_SERIES.map(|n| self.scenario(n));
        Some([a?, b?, c?])
    }

    /// The four verdicts, drawn from the metrics.
    pub fn verdicts(&self) -> Vec<ClaimVerdict> {
        vec![self.claim_1(), self.claim_2(), self.claim_3(), self.claim_4()]
    }

    fn claim_1(&self) -> ClaimVerdict {
        let mut worst_angle = 0.0f64;
        let mut worst_z = 0.0f64;
        let mut per_engine = Vec::new();
        let mut outside = Vec::new();
        // The engines, as the study ran them.
        let engines: Vec<ModelKind> = self.scenarios.first().map_or_else(Vec::new, |s| {
            s.paper.iter().map(|m| m.model).filter(|&m| m != quadcog_models::REFERENCE).collect()
        });
        for engine in engines {
            let (mut a, mut z) = (0.0f64, 0.0f64);
            for s in &self.scenarios {
                for m in s.paper.iter().chain(&s.long).filter(|m| m.model == engine) {
                    let d = m.differences.expect("engines have differences");
                    a = a.max(d.max_angle());
                    z = z.max(d.z);
                    if let Err(e) = &m.agreement {
                        outside.push(format!("{} {}: {e}", s.name, engine));
                    }
                }
            }
            worst_angle = worst_angle.max(a);
            worst_z = worst_z.max(z);
            per_engine.push(format!("{engine} {a:.1e} rad and {z:.1e} m"));
        }
        // The commanded sizes: the doublets' amplitude and the step.
        let amplitude = self
            .scenarios
            .iter()
            .flat_map(|s| s.equations().doublets.iter().map(|d| d.amplitude.abs()))
            .fold(f64::INFINITY, f64::min);
        let same = worst_angle <= SAME_RESPONSE_FRACTION * amplitude && worst_z <= SAME_RESPONSE_FRACTION;
        let holds = same && outside.is_empty();
        let mut evidence = format!(
            "Largest differences from the equation model over every scenario and window: {}; \
             {} of the {} rad doublet amplitude and the 1 m step. Every claim metric of every engine \
             run lies within the bound its trajectory differences imply (a metric that is a maximum, \
             mean or RMS of a channel moves by at most that channel's difference).",
            per_engine.join(", "),
            if same { "well under 1 %" } else { "more than 1 %" },
            amplitude
        );
        if !outside.is_empty() {
            evidence = format!("{evidence} Outside: {}.", outside.join("; "));
        }
        ClaimVerdict {
            claim: 1,
            statement: "Both models give the same response, transient and steady state.",
            holds,
            evidence,
        }
    }

    fn claim_2(&self) -> ClaimVerdict {
        let loaded: Vec<&ScenarioClaims> = self.scenarios.iter().filter(|s| s.payload_mass > 0.0).collect();
        let mut problems = Vec::new();
        let mut reached = f64::INFINITY;
        let mut reached_at = String::new();
        let mut worst_removed = 0.0f64;
        let mut worst_z_mean = 0.0f64;
        let mut z_p2p = (f64::INFINITY, 0.0f64);
        let mut z_p2p_20 = (f64::INFINITY, 0.0f64);
        for s in &loaded {
            for d in &s.equations().doublets {
                if d.reached() < reached {
                    reached = d.reached();
                    reached_at = format!("{} in {}", d.axis.name(), s.name);
                }
            }
            let long = s.equations_long();
            let p = &s.proportional_only;
            for (i, offset) in [(0, p.roll), (1, p.pitch)] {
                if offset > 0.0 {
                    let fraction = long.steady_attitude[i].abs() / offset;
                    worst_removed = worst_removed.max(fraction);
                }
            }
            let fraction = long.altitude.steady_mean.abs() / p.altitude;
            worst_z_mean = worst_z_mean.max(fraction);
            let (lo, hi) = z_p2p;
            z_p2p = (lo.min(long.altitude.steady_peak_to_peak), hi.max(long.altitude.steady_peak_to_peak));
            let short = s.equations().altitude.steady_peak_to_peak;
            z_p2p_20 = (z_p2p_20.0.min(short), z_p2p_20.1.max(short));
        }
        if reached < TRACKING_REACHED {
            problems.push(format!("a doublet half reaches only {:.0} % ({reached_at})", 100.0 * reached));
        }
        if worst_removed > REMOVED_FRACTION || worst_z_mean > REMOVED_FRACTION {
            problems.push("an offset remains".to_owned());
        }
        let holds = !loaded.is_empty() && problems.is_empty();
        let evidence = format!(
            "Every run stays inside its limits. Doublets: every half of every doublet reaches at least \
             {:.0} % of its amplitude with the right sign (least: {reached_at}). Integral action: after \
             {LONG_WINDOW} s the signed mean attitude error is at most {:.2} % of the static deflection a \
             proportional-only loop would keep, and the signed mean altitude error at most {:.2} % of the \
             {:.2}-{:.2} m offset it would keep. Qualification: in the paper's {PAPER_WINDOW} s window the \
             altitude is not steady (peak-to-peak {:.2}-{:.2} m over its last {STEADY_WINDOW} s, against \
             {:.1e}-{:.1e} m over the last {STEADY_WINDOW} s of {LONG_WINDOW} s): the loop is lightly damped.{}",
            100.0 * reached,
            100.0 * worst_removed,
            100.0 * worst_z_mean,
            loaded.iter().map(|s| s.proportional_only.altitude).fold(f64::INFINITY, f64::min),
            loaded.iter().map(|s| s.proportional_only.altitude).fold(0.0, f64::max),
            z_p2p_20.0,
            z_p2p_20.1,
            z_p2p.0,
            z_p2p.1,
            if problems.is_empty() { String::new() } else { format!(" Fails: {}.", problems.join("; ")) }
        );
        ClaimVerdict {
            claim: 2,
            statement: "The PID stabilises attitude and altitude with 0.1 and 0.2 kg payloads and tracks \
                        the doublets; integral action removes steady-state error.",
            holds,
            evidence,
        }
    }

    fn claim_3(&self) -> ClaimVerdict {
        let statement = "The heavier the payload, the more oscillation in the pitch transient.";
        let Some(series) = self.series() else {
            return ClaimVerdict {
                claim: 3,
                statement,
                holds: false,
                evidence: "the payload series is not in the study".into(),
            };
        };
        let pitch = series
            .map(|s| *s.equations().doublet(Axis::Pitch).expect("the paper scenarios have a pitch doublet"));
        let swing = pitch.map(|d| d.swing_overshoot);
        let rms = pitch.map(|d| d.error_rms);
        let rising = |v: [f64; 3]| v[0] < v[1] && v[1] < v[2];
        let holds = rising(swing) && rising(rms);
        let peak = series.map(|s| s.equations().pitch_initial_peak);
        let predicted = series.map(|s| s.proportional_only.pitch);
        let evidence = format!(
            "On the pitch doublet (0, 0.1, 0.2 kg, {PAPER_WINDOW} s): swing overshoot {:.1} %, {:.1} %, {:.1} %; \
             error RMS about the pre-doublet bias {:.2e}, {:.2e}, {:.2e} rad: {}. Reported apart, not as \
             oscillation: the static pitch deflection the payload's moment causes, initial peak {:.4}, {:.4}, \
             {:.4} rad against {:.4}, {:.4}, {:.4} rad for a proportional-only loop (m_o g l_x / kp).",
            100.0 * swing[0],
            100.0 * swing[1],
            100.0 * swing[2],
            rms[0],
            rms[1],
            rms[2],
            match (rising(swing), rising(rms)) {
                (true, true) => "both grow with the payload",
                (true, false) => "the swing grows, the RMS does not",
                (false, true) => "the RMS grows, the swing does not",
                (false, false) => "neither grows with the payload",
            },
            peak[0],
            peak[1],
            peak[2],
            predicted[0],
            predicted[1],
            predicted[2],
        );
        ClaimVerdict { claim: 3, statement, holds, evidence }
    }

    fn claim_4(&self) -> ClaimVerdict {
        let statement = "The heavier the payload, the smaller the altitude overshoot.";
        let Some(series) = self.series() else {
            return ClaimVerdict {
                claim: 4,
                statement,
                holds: false,
                evidence: "the payload series is not in the study".into(),
            };
        };
        let unknown = series.map(|s| s.equations().altitude.overshoot);
        let known = series.map(|s| s.known_mass.altitude.overshoot);
        let sag = series.map(|s| s.equations().altitude.sag);
        let falling = unknown[0] > unknown[1] && unknown[1] > unknown[2];
        let evidence = format!(
            "Overshoot {:.1} %, {:.1} %, {:.1} % for 0, 0.1, 0.2 kg. Mechanism: the controller compensates \
             the payload-free mass, so the loaded vehicle sags before the step ({:.3}, {:.3}, {:.3} m at \
             t = 1 s) and the step starts from below with the integrator already wound up. With the mass \
             known to the controller (`[controller] nominal_mass = \"true\"`) the same loop overshoots \
             {:.1} %, {:.1} %, {:.1} %: {}.",
            100.0 * unknown[0],
            100.0 * unknown[1],
            100.0 * unknown[2],
            sag[0],
            sag[1],
            sag[2],
            100.0 * known[0],
            100.0 * known[1],
            100.0 * known[2],
            if known[0] < known[1] && known[1] < known[2] {
                "the overshoot grows with the payload, so the claim's trend comes from the unknown mass, \
                 not from the heavier vehicle"
            } else {
                "the trend does not reverse"
            }
        );
        ClaimVerdict { claim: 4, statement, holds: falling, evidence }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ulps of sums of order-one values.
    const ROUNDING: f64 = 1e-12;

    /// A run that follows its references exactly, plus `bias` on pitch.
    fn tracking(scenario: &Scenario, bias: f64) -> Trajectory {
        let samples = (0..=scenario.ticks())
            .map(|k| {
                let r = scenario.schedule().at(k);
                let (z, phi, theta, psi) = (r.z, r.phi, r.theta + bias, r.psi);
                let zero = 0.0;
                Sample {
                    t: k as f64 * scenario.ts(),
                    x: zero,
                    y: zero,
                    z,
                    phi,
                    theta,
                    psi,
                    u: zero,
                    v: zero,
                    w: zero,
                    p: zero,
                    q: zero,
                    r: zero,
                    thrust: [zero; 4],
                }
            })
            .collect();
        Trajectory::new("equations", scenario.name(), samples)
    }

    /// A bias over the doublet's 0.1 rad amplitude: rounding of a ratio of
    /// order one, amplified by the few thousand samples the overshoot is the
    /// extreme of.
    const HALF_OVERSHOOT_ROUNDING: f64 = 1e-9;
    /// A 0.01 m sine sampled at 1 kHz over whole periods: its mean is zero and
    /// its peak-to-peak 0.02 m to the sampling of its peaks (1 ms of a 1 s
    /// period: `0.01 (1 - cos(2 pi 1e-3 / 2))`, 5e-7 m).
    const SAMPLED_SINE: f64 = 1e-6;

    /// The doublet metrics measure tracking, not a static deflection: a
    /// vehicle that follows its references exactly, with or without a
    /// constant pitch offset, shows no overshoot and no error RMS, and the
    /// offset appears as the bias alone. (Claim 3's old metric, the RMS
    /// of the whole pitch error, grew with such an offset.)
    #[test]
    fn a_static_deflection_is_not_oscillation() {
        let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
        for bias in [0.0, 0.05] {
            let m = ClaimMetrics::of(&tracking(&scenario, bias), &scenario);
            let pitch = m.doublet(Axis::Pitch).unwrap();
            assert!(pitch.swing_overshoot.abs() < ROUNDING, "{pitch:?}");
            assert!(pitch.error_rms < ROUNDING, "{pitch:?}");
            assert!((pitch.bias - bias).abs() < ROUNDING, "{pitch:?}");
            // The halves see the bias with opposite signs.
            assert!((pitch.first_half_overshoot - bias / 0.1).abs() < HALF_OVERSHOOT_ROUNDING, "{pitch:?}");
            assert!((pitch.second_half_overshoot + bias / 0.1).abs() < HALF_OVERSHOOT_ROUNDING, "{pitch:?}");
            assert!(m.altitude.overshoot.abs() < ROUNDING && m.altitude.sag == 0.0, "{:?}", m.altitude);
            assert_eq!(m.doublets.len(), 3);
        }
    }

    /// An oscillation about the reference shows in the peak-to-peak, not in
    /// the signed mean; an offset in the mean, not in the peak-to-peak.
    #[test]
    fn steady_state_tells_an_offset_from_an_oscillation() {
        let scenario = quadcog_models::resolve("hover-no-payload").unwrap();
        let mut run = tracking(&scenario, 0.0);
        let n = run.samples.len();
        for (k, s) in run.samples.iter_mut().enumerate() {
            // Whole periods of 1 s over the 10 s window.
            s.z += 0.01 * (2.0 * std::f64::consts::PI * k as f64 * 1e-3).sin();
        }
        let m = ClaimMetrics::of(&run, &scenario);
        assert!(m.altitude.steady_mean.abs() < SAMPLED_SINE, "{:?}", m.altitude);
        assert!((m.altitude.steady_peak_to_peak - 0.02).abs() < SAMPLED_SINE, "{:?}", m.altitude);
        for s in &mut run.samples[n - 20_000..] {
            s.z = 1.0 + 0.003;
        }
        let m = ClaimMetrics::of(&run, &scenario);
        assert!(
            (m.altitude.steady_mean - 0.003).abs() < ROUNDING && m.altitude.steady_peak_to_peak < ROUNDING
        );
    }

    /// The agreement bound is tight: moving one channel by d moves its
    /// metrics by up to d, and a metric moved further is reported.
    #[test]
    fn agreement_bounds_follow_the_channel_differences() {
        let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
        let a = tracking(&scenario, 0.0);
        let b = tracking(&scenario, 1e-4);
        let (ma, mb) = (ClaimMetrics::of(&a, &scenario), ClaimMetrics::of(&b, &scenario));
        let d = ChannelDifferences::between(&a, &b, &scenario);
        assert!((d.angle[1] - 1e-4).abs() < ROUNDING && d.z == 0.0);
        ma.agrees_with(&mb, &d, METRIC_ROUNDING).unwrap();
        let tighter = ChannelDifferences { angle: [0.0, 0.5e-4, 0.0], ..d };
        let e = ma.agrees_with(&mb, &tighter, METRIC_ROUNDING).unwrap_err();
        assert!(e.contains("pitch"), "{e}");
    }
}
