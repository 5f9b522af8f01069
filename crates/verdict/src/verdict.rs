//! The verdict: does an engine model agree with the equation model, judged
//! on the engine's own convergence sequence instead of a fixed tolerance.
//!
//! # The idea
//!
//! rapier's integrator is first order, so an engine run at step `h` is
//! `x_h = y + C h + D h^2 + ...`, where `y` is what the engine would give at
//! `h -> 0`. If the two models describe the same physics, `y` is the
//! equation model's trajectory (whose own RK4 error is measured and added
//! to the band). From runs at `h, h/2, h/4` (the finest three of a
//! sequence that may be refined further):
//!
//! - the **observed order** `p = log2(|x_h - x_h/2| / |x_h/2 - x_h/4|)`
//!   (maximum norms over the judged window) must lie in [`ORDER_BAND`],
//!   or the sequence is not in its asymptotic range;
//! - the **Richardson extrapolation** `R = 2 x_h/4 - x_h/2` cancels the
//!   first-order term; the previous one, `R' = 2 x_h/2 - x_h`, carries four
//!   times the remaining second-order error, so `|R - R'|` estimates three
//!   times the error of `R` (Roache's grid-convergence reasoning, as in ASME
//!   V&V 20). The **band** at tick `k` is [`SAFETY_FACTOR`] times the
//!   largest such estimate up to `k`, plus the equation model's own error
//!   up to `k`, plus the floating-point floor at `k`: what happens later
//!   cannot widen the band an earlier tick is judged by;
//! - **PASS** when `|R - y|` stays inside its band at every tick on every
//!   one of the 16 columns, each on its own scale; **FAIL** when a column
//!   leaves it (the report names the channel, the tick where it is
//!   farthest outside, and the size); **INCONCLUSIVE** when a column's
//!   observed order is outside the band at the finest refinement the
//!   budget allows.
//!
//! # One pilot
//!
//! Every run of a verdict applies the discrete decisions of one pilot, the
//! equation model at its own settings ([`crate::pilot`]): its clamp
//! decision per tick and motor, and where it leaves the divergence limits.
//! Each run is then the same control law applied to its own plant, a
//! smooth function of its step, and the expansion above holds with no
//! allowance for decisions that refining could move. Where a run's own
//! decision would have differed is reported as information
//! ([`Verdict::departures`]), never as a rule.
//!
//! # Floors and the predictability horizon
//!
//! A **twin** of the equation model, started from a state perturbed by
//! [`TWIN_PERTURBATION`], measures how much the flow amplifies
//! perturbations (`A(t)`, the twin difference relative to the
//! perturbation). The floating-point floor of a channel is the rounding of
//! the finest engine run ([`ROUNDING_PER_STEP`] per engine step) amplified
//! by the flow. Where `A(t)` exceeds [`MAX_AMPLIFICATION`], the engine's
//! first-order error (about 1e-6 of the channel's scale at the finest
//! level) is amplified beyond a per cent of the scale, the error expansion
//! above stops holding, and no integrator can be expected to agree within
//! the band: the run is judged only up to that time, the
//! **predictability horizon**, and the report says "chaotic after t".
//!
//! # The rules
//!
//! `band` and `order` above; `flows`: each engine model flies a twin of its
//! own, and where either flow's amplification first passes
//! [`MAX_AMPLIFICATION`] the two must agree within
//! [`AMPLIFICATION_AGREEMENT`] (a wrong model whose flow explodes cannot
//! hide behind its own horizon); `divergence`: a judged run that ends
//! before the pilot's stop went [`quadcog_harness::FOLLOWER_LIMIT_FACTOR`] times past
//! the divergence limits or stopped being finite; `window`: a window that
//! ends at the first tick, before the first excitation or within
//! [`MIN_JUDGED_TICKS`] of it is INCONCLUSIVE, not PASS. A column clearly
//! outside its band ([`CLEARLY_OUTSIDE`]) FAILs even when its observed
//! order is off.

use serde::Serialize;

use crate::convergence::{
    extrapolation_change, observed_order, order_band, richardson_gain, richardson_minus_of_order,
};
use quadcog_harness::pilot::Departures;
use quadcog_harness::{Channel, Trajectory, rotation_between};
use quadcog_registry::ModelKind;

/// Safety factor on the extrapolation's error estimate `|R - R'|`, which
/// already estimates three times the remaining second-order error when the
/// sequence is asymptotic; Roache recommends 1.25 on a grid-convergence
/// index computed from three grids with a verified order (ASME V&V 20
/// uses the same), and 3 when the order is not verified. The order is
/// verified here (it must lie in [`crate::ORDER_BAND`]), so 1.25.
pub const SAFETY_FACTOR: f64 = 1.25;

/// Relative rounding an engine step adds to a quantity: a few ulps of f64
/// (`4 * f64::EPSILON`). Rounding errors of successive steps are
/// uncorrelated and accumulate as a random walk (Henrici's classical model
/// of round-off in step-by-step integration), `sqrt(N)` times one step's
/// over N steps; the extrapolation `2 c - b - y` combines three such noises
/// ([`ROUNDING_COMBINATION`]), and the flow amplifies them. That is the
/// floating-point floor of a channel.
pub const ROUNDING_PER_STEP: f64 = 4.0 * f64::EPSILON;

/// The extrapolated difference `2 c - b - y` adds three independent
/// rounding noises with weights 2, 1, 1: `sqrt(4 + 1 + 1) < 3`.
pub const ROUNDING_COMBINATION: f64 = 3.0;

/// The twin's initial perturbation, relative to unit scales (m, rad, m/s,
/// rad/s): far above rounding (so the twin difference measures the flow,
/// not fresh rounding), far below any engine error (so it stays linear).
pub const TWIN_PERTURBATION: f64 = 1e-10;

/// Amplification of perturbations beyond which the run is no longer
/// predictable at the engine's accuracy: the finest engine level's error is
/// about 1e-6 of a channel's scale (docs/cross-validation.md), and once the
/// flow amplifies it 1e4 times it reaches a per cent of the scale, where
/// the error's first-order expansion no longer holds.
pub const MAX_AMPLIFICATION: f64 = 1e4;

/// How far apart the two models' amplifications of the same perturbation
/// may be at the predictability horizon. Models that agree share one
/// linearised flow, so their amplifications agree to the engine's relative
/// error (1e-5 or better); a factor of 10 means one flow grows where the
/// other does not: their dynamics differ, whatever the window shows.
pub const AMPLIFICATION_AGREEMENT: f64 = 10.0;

/// The largest share of the rest of a band (the engine's estimate and the
/// floor) that the reference's own error estimate may take at the tick
/// that decides a column; beyond it the reference flies finer
/// (`quadcog_verdict::Flights::refined_verdict`). The reference's error
/// enters the band as an estimate, `|y - y_fine| 2^p / (2^p - 1)`, exact
/// only while its own sequence is asymptotic; an estimate wrong by its
/// whole size then moves the band by at most a tenth, well inside the 25 %
/// that [`SAFETY_FACTOR`] grants the engine's own estimate. Without it an
/// engine more accurate than the reference is judged on the reference's
/// error against an estimate of it, with no margin (MuJoCo at 0.92 of its
/// band on all-effects-lateral-0.2kg, where its own estimate was 1 % of
/// the reference's).
pub const REFERENCE_SHARE: f64 = 0.1;

/// The reference's order of accuracy in its step (the equation model's
/// RK4): its error estimate is `|y - y_fine| 2^p / (2^p - 1)`, and each
/// doubling of its steps divides its error by `2^p`.
pub const REFERENCE_ORDER: f64 = 4.0;

/// How many refinements the verdict may use per engine model: `h` to
/// `h/8`. The default budget keeps a 20 s `compare` near 20-30 s on two
/// cores; the welded assembly at `h/16` alone would cost about 50 s.
pub const DEFAULT_MAX_LEVELS: usize = 4;

/// How far outside every level-to-level difference of its sequence a
/// column's extrapolated difference must be to FAIL although its observed
/// order is off: a discretisation error is of the size of the differences
/// between levels (the extrapolation removes at most about that much), so
/// an extrapolated difference ten times the largest of them is a
/// difference of the models, not of the steps, whatever the order says.
pub const CLEARLY_OUTSIDE: f64 = 10.0;

/// The fewest controller periods the window must reach past the first
/// excitation for a PASS: the PID's derivative and integral terms act over
/// several periods, and a window of a few ticks judges only the engines'
/// first steps (a two-sample window judged one step of motion).
pub const MIN_JUDGED_TICKS: u64 = 10;

/// How far, in orders, the extrapolation's error estimate may shrink from
/// the coarser three levels to the finer three away from the expansion's
/// next order (`p + 1` for an engine of order `p`): accepted shrink factors
/// `2^(p + 1 - 1)` to `2^(p + 1 + 1)`, 2 to 8 for a first-order engine.
/// Derived for a first-order engine with a third-order term `x` times the
/// second-order one at the finest step: the band `1.25 |R - R'|` misses
/// `R`'s true error only for `x` in (-0.487, -0.355), where the finer
/// estimate shrinks 15 times or more (docs/cross-validation.md, "Where the
/// expansion breaks"), outside 8; a shrink under 2 means the next term
/// does not fall with the step at all.
pub const EXPANSION_SLACK: f64 = 1.0;

/// The least share of the band's estimate (the finer three levels'
/// `|R - R'|`, running maximum) a tick's own estimates must reach for the
/// expansion to be tested there ([`EXPANSION_SLACK`]): below half of it,
/// even an estimate three times short of the tick's true error (a shrink
/// four times off) leaves that error inside the band `1.25 |R - R'|`
/// holds; and the ratio of two estimates near their zero crossings is
/// noise, not a test.
pub const BREAK_SHARE: f64 = 0.5;

/// The least amplification of perturbations at which the flow, not the
/// engine's own step, may be blamed for a break of the expansion
/// ([`EXPANSION_SLACK`]): the factor the flows rule already takes as no
/// growth to speak of ([`AMPLIFICATION_AGREEMENT`]). Where the flow has
/// amplified less, a smooth engine's error is within an order of magnitude
/// of its local errors (about 1e-6 of the scale at the finest level), far
/// in the expansion's range: a break there is the engine's (a kink in its
/// step), and its model cannot PASS.
pub const MIN_BREAK_AMPLIFICATION: f64 = AMPLIFICATION_AGREEMENT;

/// The outcome of a verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Every column inside its band.
    Pass,
    /// Some column outside its band.
    Fail,
    /// The sequence is not in its asymptotic range within the budget.
    Inconclusive,
}

impl Outcome {
    /// `PASS`, `FAIL`, `INCONCLUSIVE`.
    pub fn label(self) -> &'static str {
        match self {
            Outcome::Pass => "PASS",
            Outcome::Fail => "FAIL",
            Outcome::Inconclusive => "INCONCLUSIVE",
        }
    }

    /// The worse of two outcomes (fail over inconclusive over pass).
    pub fn worst(self, other: Outcome) -> Outcome {
        let rank = |o: Outcome| match o {
            Outcome::Pass => 0,
            Outcome::Inconclusive => 1,
            Outcome::Fail => 2,
        };
        if rank(other) > rank(self) { other } else { self }
    }
}

/// One column of one engine model's verdict, in the channel's unit. The
/// band and its parts are those of the tick where `|R - y| / band` is
/// largest over the judged window (`t_at_max`): each tick is judged by the
/// band of its own time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChannelVerdict {
    /// The column.
    #[serde(serialize_with = "channel_name")]
    pub channel: Channel,
    /// Largest |x_h - y| over the window: the engine at its own step
    /// against the equation model.
    pub raw: f64,
    /// Largest |x_h - R| over the window: the estimated discretisation
    /// error of the engine at its own step.
    pub discretisation: f64,
    /// |R - y| at `t_at_max`: what is left of the difference once the
    /// discretisation error is extrapolated away.
    pub extrapolated: f64,
    /// The tick where `|R - y| / band` is largest, s.
    pub t_at_max: f64,
    /// Largest |R - R'| up to `t_at_max`: the estimate of the
    /// extrapolation's own remaining error (three times it, when the
    /// sequence is asymptotic).
    pub estimate: f64,
    /// The floating-point floor at `t_at_max`.
    pub floor: f64,
    /// The flow's amplification of perturbations at `t_at_max` (running
    /// maximum).
    pub amplification: f64,
    /// The reference's own error up to `t_at_max` (the reference judged
    /// against twice its steps, [`Verdict::reference_refinement`]).
    pub reference_error: f64,
    /// The band `|R - y|` must stay inside at `t_at_max`:
    /// [`SAFETY_FACTOR`] `estimate + reference_error + floor`.
    pub band: f64,
    /// Observed order over the finest three levels; `None` when the
    /// differences are at the floating-point floor (nothing to converge).
    pub order: Option<f64>,
    /// Outside its band by more than [`CLEARLY_OUTSIDE`] times every
    /// level-to-level difference: a difference of the models, whatever the
    /// expansion does (no fourth level can make it a discretisation error).
    pub clearly_outside: bool,
    /// The flow's amplification at the first tick outside the band, if
    /// any: below [`MIN_BREAK_AMPLIFICATION`] no break of the expansion
    /// could come before it and leave the model a PASS.
    pub first_outside_amplification: Option<f64>,
    /// This column's outcome.
    pub outcome: Outcome,
}

impl ChannelVerdict {
    /// `extrapolated / band`: above 1 the column is outside its band.
    pub fn ratio(&self) -> f64 {
        if self.extrapolated == 0.0 { 0.0 } else { self.extrapolated / self.band }
    }

    /// The reference's own error against the rest of the band at
    /// `t_at_max` (the engine's estimate and the floor): above
    /// [`REFERENCE_SHARE`] the reference's error, not the engine's, would
    /// decide the column.
    pub fn reference_share(&self) -> f64 {
        let rest = SAFETY_FACTOR * self.estimate + self.floor;
        if self.reference_error == 0.0 { 0.0 } else { self.reference_error / rest }
    }
}

fn channel_name<S: serde::Serializer>(c: &Channel, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(c.name())
}

/// One engine model's verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelVerdict {
    /// The engine model.
    pub model: ModelKind,
    /// Engine step of each level used, s (coarsest first).
    pub engine_dt: Vec<f64>,
    /// Every column.
    pub channels: Vec<ChannelVerdict>,
    /// The worst column's outcome.
    pub outcome: Outcome,
    /// The rule that decided it.
    pub rule: Rule,
    /// The end of this model's judged window, s: the verdict's, or where
    /// its own expansion breaks ([`ModelVerdict::breaks`]) or its run
    /// stopped.
    pub judged_until_s: f64,
    /// Where this model's error expansion stops being asymptotic, if it
    /// does inside the verdict's window: the model is judged only up to
    /// there ([`EXPANSION_SLACK`]; needs four levels).
    #[serde(rename = "not_asymptotic")]
    pub breaks: Option<ExpansionBreak>,
    /// Tick by tick over the model's window, what was judged: the figure
    /// draws it (`verdict.png`).
    #[serde(skip)]
    pub trace: Trace,
    /// What decided it, as data (`quadcog_report::words::finding` words
    /// it).
    #[serde(skip)]
    pub finding: Finding,
}

/// One model's verdict tick by tick over its judged window: each tick is
/// judged by the band of its own time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// The band of every judged column ([`Channel::JUDGED`]) at each tick.
    pub band: Vec<[f64; 16]>,
    /// The largest `|R - y| / band` over the columns at each tick.
    pub ratio: Vec<f64>,
}

/// Where a model's error expansion breaks: the first tick at which the
/// extrapolation's error estimate from its finer three levels does not
/// shrink against the one from its coarser three by the expansion's next
/// order ([`EXPANSION_SLACK`]), on the first column to show it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExpansionBreak {
    /// The tick, s: the model is judged on the ticks before it.
    pub t: f64,
    /// The column.
    #[serde(serialize_with = "channel_name")]
    pub channel: Channel,
    /// Its estimate's shrink, coarser over finer (running maxima up to
    /// `t`).
    pub shrink: f64,
    /// The accepted shrinks.
    pub accepted: (f64, f64),
    /// The flow's amplification of perturbations at `t`.
    pub amplification: f64,
}

/// The rule that decided a model's verdict (`verdict.json`'s `rule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// The band: every column inside it (PASS), or a column outside it
    /// (FAIL, also when its order is off but it is clearly outside:
    /// [`CLEARLY_OUTSIDE`]).
    Band,
    /// The observed order: a column outside the accepted orders and not
    /// clearly outside its band (INCONCLUSIVE).
    Order,
    /// The flows' amplifications differ at the horizon (FAIL).
    Flows,
    /// A judged run of the model ended before the pilot's stop: it went
    /// far past the divergence limits or stopped being finite (FAIL).
    Divergence,
    /// Too little to judge: the window ends at the first tick, before the
    /// first excitation, or too soon after it (INCONCLUSIVE).
    Window,
    /// The model's error expansion breaks where the flow has hardly
    /// amplified anything ([`MIN_BREAK_AMPLIFICATION`]): its own step is
    /// not smooth (INCONCLUSIVE).
    Expansion,
}

impl Rule {
    /// `band`, `order`, `flows`, `divergence`, `window`: as in
    /// `verdict.json`.
    pub fn name(self) -> &'static str {
        match self {
            Rule::Band => "band",
            Rule::Order => "order",
            Rule::Flows => "flows",
            Rule::Divergence => "divergence",
            Rule::Window => "window",
            Rule::Expansion => "expansion",
        }
    }
}

impl Finding {
    /// The rule behind the finding.
    pub fn rule(&self) -> Rule {
        match self {
            Finding::Inside | Finding::OutsideBand { .. } => Rule::Band,
            Finding::NotAsymptotic { .. } => Rule::Order,
            Finding::NothingToJudge | Finding::BeforeExcitation { .. } | Finding::TooShort { .. } => {
                Rule::Window
            }
            Finding::FlowsDiffer { .. } => Rule::Flows,
            Finding::Diverged { .. } => Rule::Divergence,
            Finding::BreaksEarly(_) => Rule::Expansion,
        }
    }
}

/// What decided one engine model's verdict.
#[derive(Debug, Clone, PartialEq)]
pub enum Finding {
    /// Every column inside its band, every order accepted.
    Inside,
    /// A column outside its band: the worst one (by extrapolated / band),
    /// where it is farthest outside.
    OutsideBand {
        /// The column.
        channel: Channel,
        /// Its |R - y| there.
        extrapolated: f64,
        /// When, s.
        t: f64,
        /// Its band there.
        band: f64,
    },
    /// Columns whose observed order lies outside the accepted band, at the
    /// finest refinement used.
    NotAsymptotic {
        /// The finest refinement's divisor.
        finest: u32,
        /// Each such column and its order.
        off: Vec<(Channel, f64)>,
        /// The accepted orders.
        accepted: (f64, f64),
    },
    /// The judged window ends at the first tick.
    NothingToJudge,
    /// The judged window ends before the scenario's first excitation: only
    /// a vehicle at rest was judged.
    BeforeExcitation {
        /// The end of the window, s.
        window_end: f64,
        /// The first excitation, s.
        excitation: f64,
    },
    /// The window ends fewer than [`MIN_JUDGED_TICKS`] ticks after the
    /// scenario's first excitation: too little was judged.
    TooShort {
        /// The end of the window, s.
        window_end: f64,
        /// The first excitation, s.
        excitation: f64,
    },
    /// A judged run of the model ended at `t`, inside the window, before
    /// the pilot's stop: it went [`quadcog_harness::FOLLOWER_LIMIT_FACTOR`] times
    /// past the divergence limits, or stopped being finite.
    Diverged {
        /// When, s.
        t: f64,
    },
    /// The model's error expansion breaks where the flow has amplified
    /// perturbations less than [`MIN_BREAK_AMPLIFICATION`] times, and no
    /// column left its band before.
    BreaksEarly(ExpansionBreak),
    /// Where a horizon cuts the window, the two flows amplify a
    /// perturbation more than [`AMPLIFICATION_AGREEMENT`] times apart.
    FlowsDiffer {
        /// When, s.
        t: f64,
        /// The reference's amplification.
        reference: f64,
        /// The engine's.
        engine: f64,
    },
}

/// Why the judged window ends before the run, if it does
/// (`verdict.json`'s `window_cause`). Only the scenario cuts it: the pilot
/// decides where every run stops, and the flow where none is predictable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "cause")]
pub enum WindowCut {
    /// It does not.
    Full,
    /// The reference (the equation model, the pilot) left the scenario's
    /// divergence limits at `t` (s): the scenario itself diverges, and
    /// every run stops there.
    ReferenceDivergence {
        /// When, s.
        t: f64,
    },
    /// Perturbations are amplified past [`MAX_AMPLIFICATION`] after `t`.
    Horizon {
        /// When, s.
        t: f64,
    },
}

impl WindowCut {
    /// `full`, `reference-divergence`, `horizon`: as in `verdict.json`.
    pub fn cause(&self) -> &'static str {
        match self {
            WindowCut::Full => "full",
            WindowCut::ReferenceDivergence { .. } => "reference-divergence",
            WindowCut::Horizon { .. } => "horizon",
        }
    }
}

/// The whole verdict of a comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// The worst model's outcome.
    pub verdict: Outcome,
    /// The predictability horizon, s; `None` when perturbations never grow
    /// past [`MAX_AMPLIFICATION`] within the run.
    pub horizon_s: Option<f64>,
    /// The end of the judged window, s.
    pub judged_until_s: f64,
    /// The end of the run, s.
    pub duration_s: f64,
    /// Why the window ends before the run, as data.
    #[serde(rename = "window_cause")]
    pub window: WindowCut,
    /// Largest amplification of perturbations within the judged window.
    pub amplification: f64,
    /// Ticks of the judged window at which the pilot held some motor at a
    /// voltage limit (every run of the verdict applied those decisions).
    pub clamped_ticks: usize,
    /// Each run of the verdict whose own decisions would have differed
    /// from the pilot's somewhere (information, not a rule). Set by whoever
    /// knows the runs ([`crate::study::judge_lookup`]).
    pub departures: Vec<Departures>,
    /// The dynamics beyond the paper that were on (docs/model.md, "Effects
    /// beyond the paper"), by name ([`quadcog_scenario::Scenario::effects`]): empty
    /// for the paper's plant. Set by whoever knows the scenario.
    pub effects: Vec<String>,
    /// The reference's refinement the engines were judged against (1: the
    /// pilot itself; `n`: `n` times its steps, under the pilot's
    /// decisions, [`REFERENCE_SHARE`]). Set by whoever knows the runs.
    pub reference_refinement: u32,
    /// Each engine model.
    pub models: Vec<ModelVerdict>,
}

impl Verdict {
    /// The largest share the reference's own error takes of the rest of a
    /// band, over every model's columns ([`ChannelVerdict::reference_share`]).
    pub fn reference_share(&self) -> f64 {
        self.models.iter().flat_map(|m| &m.channels).map(ChannelVerdict::reference_share).fold(0.0, f64::max)
    }
}

/// What the verdict is computed from: trajectories of one scenario, every
/// one of which applied the pilot's decisions ([`quadcog_harness::pilot`]).
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// The equation model at its own settings: the pilot (its scales, its
    /// twin's amplification, its clamps).
    pub pilot: &'a Trajectory,
    /// The reference `y` the engines are judged against: the pilot, or the
    /// reference model flown finer under the pilot's decisions when the
    /// pilot's own error would take too much of the band
    /// ([`REFERENCE_SHARE`]).
    pub reference: &'a Trajectory,
    /// The reference model with twice the steps of `reference`: its error.
    pub reference_fine: &'a Trajectory,
    /// The equation model from a perturbed initial state.
    pub twin: &'a Trajectory,
    /// Simulated ticks of the scenario (a run that diverged has fewer
    /// samples than `ticks + 1`).
    pub ticks: u64,
    /// Controller period, s.
    pub ts: f64,
    /// The first tick at which anything excites the vehicle (a payload
    /// aboard from the start: 0; else the first reference change or payload
    /// event): a window that ends before it judged nothing but rest.
    pub excitation_tick: u64,
}

/// One engine model's sequence: its runs at successive refinements.
#[derive(Debug, Clone)]
pub struct Sequence<'a> {
    /// The engine model.
    pub model: ModelKind,
    /// Its order of accuracy in the step ([`quadcog_registry::Engine`]).
    pub order: f64,
    /// Engine step of each run, s (coarsest first).
    pub engine_dt: Vec<f64>,
    /// Engine steps per controller interval of the finest run.
    pub finest_steps_per_tick: f64,
    /// The runs, coarsest first (at least three).
    pub runs: Vec<&'a Trajectory>,
    /// The engine model at its own step from the twin's perturbed start,
    /// if it ran: its flow's amplification must match the equation
    /// model's.
    pub twin: Option<&'a Trajectory>,
}

/// The differences `x - y` of every judged column ([`Channel::JUDGED`])
/// at tick `k`: the attitude as the rotation from `y`'s to `x`'s in `y`'s
/// body frame, from the runs' own attitudes ([`Trajectory::attitude`]),
/// taken once; every other column as [`Channel::difference`] gives it.
fn differences(x: &Trajectory, y: &Trajectory, k: usize) -> [f64; 16] {
    let turn = rotation_between(&y.attitude(k), &x.attitude(k));
    std::array::from_fn(|i| match Channel::JUDGED[i] {
        Channel::Attitude(j) => turn[j],
        ch => ch.difference(&x.samples[k], &y.samples[k]),
    })
}

/// The flow's amplification of perturbations at each tick: the largest
/// twin difference over the judged columns, each relative to its scale and
/// to the perturbation, running maximum.
fn amplification(reference: &Trajectory, twin: &Trajectory, scales: &[f64; 16], n: usize) -> Vec<f64> {
    let mut running = 0.0f64;
    let n = n.min(reference.samples.len()).min(twin.samples.len());
    (0..n)
        .map(|k| {
            let worst = differences(twin, reference, k)
                .iter()
                .zip(scales)
                .map(|(d, s)| d.abs() / s)
                .fold(0.0, f64::max);
            running = running.max(worst / TWIN_PERTURBATION);
            running
        })
        .collect()
}

/// The column's scale: its largest magnitude in the reference (for the
/// attitude, the largest angle of its rotation from level), at least one
/// unit (m, rad, m/s, rad/s, N) so that a column that stays near zero is
/// not judged against its own rounding.
fn scale(reference: &Trajectory, channel: Channel, n: usize) -> f64 {
    let magnitude = |k: usize| match channel {
        Channel::Attitude(_) => reference.attitude(k).angle(),
        _ => reference.samples[k].get(channel).abs(),
    };
    (0..n.min(reference.samples.len())).map(magnitude).fold(1.0, f64::max)
}

/// The judged window: the reference's runs (the pilot's stop) or the
/// predictability horizon end it.
struct Window {
    /// Samples judged.
    n: usize,
    /// The predictability horizon, s.
    horizon_s: Option<f64>,
    /// Why the window ends, if before the run.
    cut: WindowCut,
}

fn window(inputs: &Inputs<'_>, amp: &[f64]) -> Window {
    let full = inputs.ticks as usize + 1;
    let reference_len = [inputs.pilot, inputs.reference, inputs.reference_fine, inputs.twin]
        .iter()
        .map(|t| t.samples.len())
        .min()
        .unwrap_or(0)
        .min(full);
    let mut n = reference_len;
    let mut cut = if reference_len < full {
        WindowCut::ReferenceDivergence { t: reference_len as f64 * inputs.ts }
    } else {
        WindowCut::Full
    };
    let horizon = amp[..n.min(amp.len())].iter().position(|&a| a > MAX_AMPLIFICATION);
    let horizon_s = horizon.map(|k| k as f64 * inputs.ts);
    if let Some(k) = horizon
        && k < n
    {
        n = k;
        cut = WindowCut::Horizon { t: k as f64 * inputs.ts };
    }
    Window { n, horizon_s, cut }
}

/// Where `|R - y|` is farthest outside (or nearest to) its band, with the
/// band's parts there.
#[derive(Debug, Clone, Copy, Default)]
struct Worst {
    ratio: f64,
    extrapolated: f64,
    t: f64,
    band: f64,
    estimate: f64,
    reference_error: f64,
    floor: f64,
    amplification: f64,
}

/// One column's account over the window, tick by tick.
#[derive(Debug, Clone, Copy, Default)]
struct Column {
    /// Largest |x_h - x_h/2| and |x_h/2 - x_h/4| of the judged levels.
    d1: f64,
    d2: f64,
    /// Running maxima: the estimate |R - R'| and the equation model's
    /// error.
    estimate: f64,
    reference_error: f64,
    /// Largest |R - y|.
    extrapolated: f64,
    /// Largest |x_h - y| and |x_h - R| of the run at the model's own step.
    raw: f64,
    discretisation: f64,
    worst: Worst,
    /// The amplification at the first tick outside the band.
    first_outside: Option<f64>,
}

/// What one tick gives a column, in the reference's chart at that tick
/// ([`differences`]): the differences of the judged levels `a, b, c`
/// (coarsest first), of the finest level and of the reference's fine run
/// from the reference `y`, and of the run at the model's own step where it
/// ran.
struct Row {
    t: f64,
    ab: f64,
    bc: f64,
    c_minus_y: f64,
    y_minus_fine: f64,
    coarse_minus_y: Option<f64>,
}

/// The runs of one tick: the judged levels, the run at the model's own
/// step (where it ran), the reference and its fine run.
struct Runs<'a> {
    a: &'a Trajectory,
    b: &'a Trajectory,
    c: &'a Trajectory,
    coarse: &'a Trajectory,
    y: &'a Trajectory,
    y_fine: &'a Trajectory,
}

impl Runs<'_> {
    /// Every judged column's row at tick `k`. The attitude's differences
    /// are taken in the one chart of `y`'s attitude (each run's rotation
    /// from it, one per run), so that they add and subtract as vectors and
    /// Richardson's expansion holds in them; every other column's as
    /// [`Channel::difference`].
    fn rows(&self, k: usize) -> [Row; 16] {
        fn at(r: &Trajectory, k: usize) -> &quadcog_harness::Sample {
            &r.samples[k]
        }
        let turn = |r: &Trajectory| rotation_between(&self.y.attitude(k), &r.attitude(k));
        let (a, b, c, fine) = (turn(self.a), turn(self.b), turn(self.c), turn(self.y_fine));
        let coarse = (k < self.coarse.samples.len()).then(|| (at(self.coarse, k), turn(self.coarse)));
        let (t, y) = (at(self.y, k).t, at(self.y, k));
        std::array::from_fn(|i| match Channel::JUDGED[i] {
            Channel::Attitude(j) => Row {
                t,
                ab: a[j] - b[j],
                bc: b[j] - c[j],
                c_minus_y: c[j],
                y_minus_fine: -fine[j],
                coarse_minus_y: coarse.map(|(_, v)| v[j]),
            },
            ch => Row {
                t,
                ab: ch.difference(at(self.a, k), at(self.b, k)),
                bc: ch.difference(at(self.b, k), at(self.c, k)),
                c_minus_y: ch.difference(at(self.c, k), y),
                y_minus_fine: ch.difference(y, at(self.y_fine, k)),
                coarse_minus_y: coarse.map(|(s, _)| ch.difference(s, y)),
            },
        })
    }
}

impl Column {
    /// Adds tick `t` with floor `floor` (channel units) and the flow's
    /// amplification `amplification` to the account; `gain` is the
    /// extrapolation's weight. Returns the band of this tick and the
    /// tick's `|R - y| / band`.
    fn add(&mut self, t: &Row, gain: f64, floor: f64, amplification: f64) -> (f64, f64) {
        let (ab, bc) = (t.ab, t.bc);
        self.d1 = self.d1.max(ab.abs());
        self.d2 = self.d2.max(bc.abs());
        // R = c + g (c - b); R' = b + g (b - a) (g = 1: 2c - b, 2b - a).
        let signed = richardson_minus_of_order(t.c_minus_y, bc, gain);
        let r_minus_y = signed.abs();
        self.estimate = self.estimate.max(extrapolation_change(ab, bc, gain).abs());
        // Of order p (RK4: 4): y - exact ~ (y - y_fine) 2^p / (2^p - 1).
        let weight = REFERENCE_ORDER.exp2() / (REFERENCE_ORDER.exp2() - 1.0);
        self.reference_error = self.reference_error.max(t.y_minus_fine.abs() * weight);
        self.extrapolated = self.extrapolated.max(r_minus_y);
        // The engine at its own step, where it ran: with four levels or
        // more it is not among the three judged.
        if let Some(coarse_minus_y) = t.coarse_minus_y {
            self.raw = self.raw.max(coarse_minus_y.abs());
            self.discretisation = self.discretisation.max((coarse_minus_y - signed).abs());
        }
        let band = SAFETY_FACTOR * self.estimate + self.reference_error + floor;
        // A NaN difference is as far outside as can be.
        let ratio = if r_minus_y == 0.0 {
            0.0
        } else if r_minus_y.is_nan() {
            f64::INFINITY
        } else {
            r_minus_y / band
        };
        if ratio > 1.0 && self.first_outside.is_none() {
            self.first_outside = Some(amplification);
        }
        // Ties go to the later tick: a column at zero everywhere reports
        // the band at the window's end.
        if ratio >= self.worst.ratio {
            self.worst = Worst {
                ratio,
                extrapolated: r_minus_y,
                t: t.t,
                band,
                estimate: self.estimate,
                reference_error: self.reference_error,
                floor,
                amplification,
            };
        }
        (band, ratio)
    }

    /// The column's verdict: `accepted` orders, `floor` the floor at the
    /// window's end (below it a level difference is rounding).
    fn verdict(&self, ch: Channel, accepted: &std::ops::RangeInclusive<f64>, floor: f64) -> ChannelVerdict {
        let order = (self.d1 > floor && self.d2 > floor).then(|| observed_order(self.d1, self.d2));
        let w = &self.worst;
        let outside = w.ratio > 1.0;
        let clearly_outside = outside && self.extrapolated > CLEARLY_OUTSIDE * self.d1.max(self.d2);
        let outcome = match order {
            Some(p) if !accepted.contains(&p) && !clearly_outside => Outcome::Inconclusive,
            _ if outside => Outcome::Fail,
            _ => Outcome::Pass,
        };
        ChannelVerdict {
            channel: ch,
            raw: self.raw,
            discretisation: self.discretisation,
            extrapolated: w.extrapolated,
            t_at_max: w.t,
            estimate: w.estimate,
            floor: w.floor,
            amplification: w.amplification,
            reference_error: w.reference_error,
            band: w.band,
            order,
            clearly_outside,
            first_outside_amplification: self.first_outside,
            outcome,
        }
    }
}

/// The finding of a model whose columns are `channels`.
fn finding_of(
    channels: &[ChannelVerdict],
    accepted: &std::ops::RangeInclusive<f64>,
    levels: usize,
) -> Finding {
    let worst_of = |outcome: Outcome| {
        channels.iter().filter(|c| c.outcome == outcome).max_by(|x, y| x.ratio().total_cmp(&y.ratio()))
    };
    if let Some(worst) = worst_of(Outcome::Fail) {
        return Finding::OutsideBand {
            channel: worst.channel,
            extrapolated: worst.extrapolated,
            t: worst.t_at_max,
            band: worst.band,
        };
    }
    let off: Vec<(Channel, f64)> = channels
        .iter()
        .filter(|c| c.outcome == Outcome::Inconclusive)
        .filter_map(|c| c.order.filter(|p| !accepted.contains(p)).map(|p| (c.channel, p)))
        .collect();
    if off.is_empty() {
        Finding::Inside
    } else {
        Finding::NotAsymptotic {
            finest: 1u32 << (levels - 1),
            off,
            accepted: (*accepted.start(), *accepted.end()),
        }
    }
}

/// Rounding of the finest run of `seq` up to tick `k`, accumulated over its
/// steps as a random walk, combined and amplified by the flow (`amp`),
/// relative to unit scales.
fn rounding(seq: &Sequence<'_>, amp: &[f64], k: usize) -> f64 {
    let steps = seq.finest_steps_per_tick * k.max(1) as f64;
    ROUNDING_COMBINATION * ROUNDING_PER_STEP * steps.sqrt() * amp.get(k).copied().unwrap_or(0.0).max(1.0)
}

/// Where the error expansion of `seq` breaks within the first `n` ticks:
/// with four levels or more, the first tick at which a column's estimate
/// `|R - R'|` from the finer three levels has not shrunk against the one
/// from the coarser three at the same tick by the expansion's next order
/// within [`EXPANSION_SLACK`]. A tick is tested where the coarser three
/// are themselves asymptotic by their observed order (where they are not,
/// the finer three are the first asymptotic levels and nothing finer tests
/// them), where one of its two estimates (the coarser's divided by the
/// factor expected) is above the floor, and where it is at least
/// [`BREAK_SHARE`] of the finer estimate's running maximum, the estimate
/// the band holds (a tick whose estimates are far below it is not where
/// the band is decided, and near their zero crossings their ratio means
/// nothing). `None` with three levels: nothing to test with.
fn expansion_break(
    inputs: &Inputs<'_>,
    seq: &Sequence<'_>,
    n: usize,
    amp: &[f64],
    scales: &[f64; 16],
) -> Option<ExpansionBreak> {
    let levels = seq.runs.len();
    if levels < 4 {
        return None;
    }
    let (gain, accepted_order) = (richardson_gain(seq.order), order_band(seq.order));
    let next = seq.order + 1.0;
    let (expected, accepted) =
        (next.exp2(), ((next - EXPANSION_SLACK).exp2(), (next + EXPANSION_SLACK).exp2()));
    let [w, a, b, c] = [levels - 4, levels - 3, levels - 2, levels - 1].map(|i| seq.runs[i]);
    let n = [w, a, b, c].iter().map(|r| r.samples.len()).fold(n, usize::min);
    let (y, y_fine) = (inputs.reference, inputs.reference_fine);
    let coarser = Runs { a: w, b: a, c: b, coarse: w, y, y_fine };
    let finer = Runs { a, b, c, coarse: w, y, y_fine };
    // Per column, running maxima: the coarser three's level differences,
    // the finer three's estimate.
    let mut m = [[0.0f64; 3]; 16];
    for k in 0..n {
        let unit = rounding(seq, amp, k);
        for (i, (rc, rf)) in coarser.rows(k).iter().zip(finer.rows(k)).enumerate() {
            let acc = &mut m[i];
            acc[0] = acc[0].max(rc.ab.abs());
            acc[1] = acc[1].max(rc.bc.abs());
            let coarse = extrapolation_change(rc.ab, rc.bc, gain).abs();
            let fine = extrapolation_change(rf.ab, rf.bc, gain).abs();
            acc[2] = acc[2].max(fine);
            let floor = unit * scales[i];
            let asymptotic = acc[1] > floor && accepted_order.contains(&observed_order(acc[0], acc[1]));
            let size = fine.max(coarse / expected);
            let shrink = coarse / fine;
            if asymptotic
                && size > floor
                && size >= BREAK_SHARE * acc[2]
                && !(accepted.0..=accepted.1).contains(&shrink)
            {
                return Some(ExpansionBreak {
                    t: k as f64 * inputs.ts,
                    channel: Channel::JUDGED[i],
                    shrink,
                    accepted,
                    amplification: amp.get(k).copied().unwrap_or(0.0),
                });
            }
        }
    }
    None
}

/// Judges one engine model on the first `n` ticks; `amp` is the flow's
/// amplification at each tick (running maximum).
fn judge_model(
    inputs: &Inputs<'_>,
    seq: &Sequence<'_>,
    n: usize,
    amp: &[f64],
    scales: &[f64; 16],
) -> ModelVerdict {
    let levels = seq.runs.len();
    let (gain, accepted) = (richardson_gain(seq.order), order_band(seq.order));
    let (a, b, c) = (seq.runs[levels - 3], seq.runs[levels - 2], seq.runs[levels - 1]);
    let mut columns = [Column::default(); 16];
    let runs = Runs { a, b, c, coarse: seq.runs[0], y: inputs.reference, y_fine: inputs.reference_fine };
    let mut trace = Trace { band: Vec::with_capacity(n), ratio: Vec::with_capacity(n) };
    for k in 0..n {
        let unit = rounding(seq, amp, k);
        let amplification = amp.get(k).copied().unwrap_or(0.0);
        let mut bands = [0.0; 16];
        let mut worst = 0.0f64;
        for (((column, row), s), band) in columns.iter_mut().zip(runs.rows(k)).zip(scales).zip(&mut bands) {
            let (b, ratio) = column.add(&row, gain, unit * s, amplification);
            *band = b;
            worst = worst.max(ratio);
        }
        trace.band.push(bands);
        trace.ratio.push(worst);
    }
    let end = rounding(seq, amp, n.saturating_sub(1));
    let channels: Vec<ChannelVerdict> = columns
        .iter()
        .zip(&Channel::JUDGED)
        .zip(scales)
        .map(|((column, &ch), s)| column.verdict(ch, &accepted, end * s))
        .collect();
    let outcome = channels.iter().fold(Outcome::Pass, |o, c| o.worst(c.outcome));
    let finding = finding_of(&channels, &accepted, levels);
    ModelVerdict {
        model: seq.model,
        engine_dt: seq.engine_dt.clone(),
        rule: finding.rule(),
        judged_until_s: n.saturating_sub(1) as f64 * inputs.ts,
        breaks: None,
        trace,
        channels,
        outcome,
        finding,
    }
}

impl ModelVerdict {
    /// Sets the outcome and the finding (the rule follows).
    fn set(&mut self, outcome: Outcome, finding: Finding) {
        self.outcome = outcome;
        self.rule = finding.rule();
        self.finding = finding;
    }
}

/// The band and order rules on the judged window of `n` ticks, the
/// expansion's, and the divergence rule. Where the model's own expansion
/// breaks ([`expansion_break`]) the model is judged up to there: a column
/// outside its band before still FAILs, and so does one clearly outside
/// ([`CLEARLY_OUTSIDE`]) anywhere in the window; a break where the flow has
/// amplified less than [`MIN_BREAK_AMPLIFICATION`] is the engine's own and
/// cannot PASS. A judged run that ended inside the window went far past
/// the limits, so it is judged by the band up to there (a band failure
/// there is the first sign), else it FAILs by divergence.
fn band_and_divergence(
    inputs: &Inputs<'_>,
    s: &Sequence<'_>,
    n: usize,
    amp: &[f64],
    scales: &[f64; 16],
) -> ModelVerdict {
    let breaks = expansion_break(inputs, s, n, amp, scales);
    let stopped = s.runs[s.runs.len() - 3..].iter().map(|r| r.samples.len()).min().unwrap_or(0);
    // A column clearly outside its band anywhere in the window is a
    // difference of the models, not of the steps: no break rescues it.
    if breaks.is_some() {
        let mut whole = judge_model(inputs, s, n.min(stopped), amp, scales);
        if whole.channels.iter().any(|c| c.outcome == Outcome::Fail && c.clearly_outside) {
            whole.breaks = breaks;
            return whole;
        }
    }
    let n = breaks.map_or(n, |b| n.min((b.t / inputs.ts).round() as usize));
    let mut m = judge_model(inputs, s, n.min(stopped), amp, scales);
    m.breaks = breaks;
    if stopped < n && m.outcome != Outcome::Fail {
        m.set(Outcome::Fail, Finding::Diverged { t: stopped as f64 * inputs.ts });
    }
    if let Some(b) = breaks
        && b.amplification < MIN_BREAK_AMPLIFICATION
        && m.outcome != Outcome::Fail
    {
        m.set(Outcome::Inconclusive, Finding::BreaksEarly(b));
    }
    m
}

/// The window rule: too little judged cannot pass. A window that ends at
/// the first tick (a horizon or an event at once) leaves only the initial
/// state, which every model shares; one that ends before anything happened
/// judged a vehicle at rest; one that ends within a few ticks of it judged
/// the engines' first steps only.
fn too_little(inputs: &Inputs<'_>, n: usize) -> Option<Finding> {
    let last = n.saturating_sub(1) as u64;
    let excitation = inputs.excitation_tick as f64 * inputs.ts;
    let window_end = last as f64 * inputs.ts;
    if n <= 1 {
        Some(Finding::NothingToJudge)
    } else if last < inputs.excitation_tick {
        Some(Finding::BeforeExcitation { window_end, excitation })
    } else if last < inputs.excitation_tick + MIN_JUDGED_TICKS {
        Some(Finding::TooShort { window_end, excitation })
    } else {
        None
    }
}

/// The flows rule: wherever either flow's amplification first passes the
/// limit (whether or not that cuts the window), the reference's (`amp_eq`)
/// and the engine's own (from its twin) must agree there; a wrong model
/// whose own flow explodes would otherwise hide behind its horizon.
fn flows_differ(
    inputs: &Inputs<'_>,
    s: &Sequence<'_>,
    amp_eq: &[f64],
    scales: &[f64; 16],
) -> Option<Finding> {
    let twin = s.twin?;
    let own = s.runs[0];
    let len = amp_eq.len().min(own.samples.len()).min(twin.samples.len());
    let amp_engine = amplification(own, twin, scales, len);
    // The first tick at which either flow passes the limit.
    let k = (0..len).find(|&k| amp_eq[k].max(amp_engine[k]) > MAX_AMPLIFICATION)?;
    let (a, b) = (amp_eq[k], amp_engine[k]);
    (a.max(b) > AMPLIFICATION_AGREEMENT * a.min(b).max(1.0)).then_some(Finding::FlowsDiffer {
        t: k as f64 * inputs.ts,
        reference: a,
        engine: b,
    })
}

/// The verdict on `sequences` (each with at least three levels).
pub fn judge(inputs: &Inputs<'_>, sequences: &[Sequence<'_>]) -> Verdict {
    let full = (inputs.ticks as usize + 1).min(inputs.pilot.samples.len());
    let scales: [f64; 16] = std::array::from_fn(|i| scale(inputs.pilot, Channel::JUDGED[i], full.max(1)));
    // The amplification is a running maximum: one pass serves the horizon,
    // the floor and the flow check.
    let len = inputs.pilot.samples.len().min(inputs.twin.samples.len());
    let amp_eq = amplification(inputs.pilot, inputs.twin, &scales, len);
    let Window { n, horizon_s, cut } = window(inputs, &amp_eq);
    let amp_at = |n: usize| n.checked_sub(1).and_then(|k| amp_eq.get(k)).copied().unwrap_or(0.0);
    let mut models: Vec<ModelVerdict> =
        sequences.iter().map(|s| band_and_divergence(inputs, s, n, &amp_eq, &scales)).collect();
    for m in models.iter_mut().filter(|m| !matches!(m.rule, Rule::Divergence | Rule::Expansion)) {
        // Each model's own window: the verdict's, or up to its expansion's
        // break.
        let own = m.breaks.map_or(n, |b| n.min((b.t / inputs.ts).round() as usize));
        if let Some(finding) = too_little(inputs, own) {
            m.set(Outcome::Inconclusive, finding);
        }
    }
    for (m, s) in models.iter_mut().zip(sequences) {
        if let Some(finding) = flows_differ(inputs, s, &amp_eq[..len], &scales) {
            m.set(Outcome::Fail, finding);
        }
    }
    let clamped_ticks = inputs.pilot.commands[..n.min(inputs.pilot.commands.len())]
        .iter()
        .filter(|c| c.clamps.iter().any(|&m| m != quadcog_controller::Clamp::Free))
        .count();
    Verdict {
        verdict: models.iter().fold(Outcome::Pass, |o, m| o.worst(m.outcome)),
        horizon_s,
        judged_until_s: n.saturating_sub(1) as f64 * inputs.ts,
        duration_s: inputs.ticks as f64 * inputs.ts,
        window: cut,
        amplification: amp_at(n),
        clamped_ticks,
        departures: Vec::new(),
        effects: Vec::new(),
        reference_refinement: 1,
        models,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convergence::ORDER_BAND;
    use quadcog_harness::{Command, Sample};

    const TS: f64 = 1e-3;
    const TICKS: u64 = 2000;
    /// A time read off the tick grid: within half a period of it.
    const HALF_TICK: f64 = TS / 2.0;
    /// The order observed from three levels of a sequence planted at an
    /// exact order: its logarithm of ratios of rounded differences, well
    /// within a thousandth of it.
    const PLANTED_ORDER: f64 = 5e-4;

    /// A trajectory whose every channel is `f(t)`.
    fn traj(f: impl Fn(f64) -> f64) -> Trajectory {
        let samples: Vec<Sample> = (0..=TICKS)
            .map(|k| {
                let t = k as f64 * TS;
                let mut s = Sample::from_values(t, &[f(t); 16]);
                s.psi = quadcog_plant::wrap_angle(s.psi);
                s
            })
            .collect();
        let commands = vec![Command::default(); samples.len()];
        Trajectory { commands, ..Trajectory::new("synthetic", "synthetic", samples) }
    }

    /// The inputs of a synthetic verdict: `reference` is its own fine run.
    fn synthetic_inputs<'a>(
        reference: &'a Trajectory,
        twin: &'a Trajectory,
        excitation_tick: u64,
    ) -> Inputs<'a> {
        Inputs {
            pilot: reference,
            reference,
            reference_fine: reference,
            twin,
            ticks: TICKS,
            ts: TS,
            excitation_tick,
        }
    }

    /// A first-order sequence of `runs` at `h`, `h/2`, `h/4`.
    fn sequence<'a>(
        model: ModelKind,
        h: f64,
        runs: &'a [Trajectory],
        twin: Option<&'a Trajectory>,
    ) -> Sequence<'a> {
        Sequence {
            model,
            order: 1.0,
            engine_dt: vec![h, h / 2.0, h / 4.0],
            finest_steps_per_tick: 40.0,
            runs: runs.iter().collect(),
            twin,
        }
    }

    fn exact(t: f64) -> f64 {
        (2.0 * t).sin()
    }

    /// An engine at step `h`: the exact solution plus first- and
    /// second-order errors and an h-independent `slip`, with the error
    /// scaling as `h^order`.
    fn engine(h: f64, order: f64, slip: f64) -> Trajectory {
        engine_with(h, order, &|t| slip * t)
    }

    /// [`engine`] with an h-independent `offset(t)` in place of the slip.
    fn engine_with(h: f64, order: f64, offset: &dyn Fn(f64) -> f64) -> Trajectory {
        traj(|t| exact(t) + 3.0 * h.powf(order) * t + 40.0 * h * h * t * t + offset(t))
    }

    fn verdict_of(order: f64, slip: f64, twin_growth: f64) -> Verdict {
        verdict_excited_at(order, slip, twin_growth, 0)
    }

    fn verdict_excited_at(order: f64, slip: f64, twin_growth: f64, excitation_tick: u64) -> Verdict {
        let reference = traj(exact);
        let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * (twin_growth * t).exp());
        let h = 1e-4;
        let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), order, slip)).collect();
        let inputs = synthetic_inputs(&reference, &twin, excitation_tick);
        let seq = sequence(quadcog_models::COMPOUND, h, &runs, None);
        judge(&inputs, &[seq])
    }

    /// Found by a campaign (seed 2026): a model refined to four levels whose
    /// run at its own step `h` stopped before the three judged ones (the
    /// reference diverges near there) is judged on those three, its `h` run
    /// compared where it ran; before, indexing past its end panicked.
    #[test]
    fn a_coarse_run_that_stopped_early_is_not_read_past_its_end() {
        let reference = traj(exact);
        let twin = reference.clone();
        let h = 1e-4;
        let mut runs: Vec<Trajectory> = (0..4).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
        let stop = TICKS as usize / 2;
        runs[0].samples.truncate(stop);
        runs[0].commands.truncate(stop);
        let inputs = synthetic_inputs(&reference, &twin, 0);
        let seq = Sequence {
            engine_dt: (0..4).map(|i| h / f64::from(1u32 << i)).collect(),
            ..sequence(quadcog_models::COMPOUND, h, &runs, None)
        };
        let v = judge(&inputs, &[seq]);
        assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].finding);
        assert_eq!(v.judged_until_s, TICKS as f64 * TS, "the judged levels ran to the end");
    }

    #[test]
    fn a_first_order_sequence_onto_the_reference_passes() {
        let v = verdict_of(1.0, 0.0, 0.0);
        assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].finding);
        for c in &v.models[0].channels {
            let p = c.order.expect("above the floor");
            assert!((p - 1.0).abs() < 0.01, "{}: order {p}", c.channel);
            // Asymptotic: R's error is a third of |R - R'|.
            assert!(c.extrapolated < c.estimate / 2.0, "{}: {} vs {}", c.channel, c.extrapolated, c.estimate);
        }
        assert_eq!(v.horizon_s, None);
        assert_eq!(v.judged_until_s, TICKS as f64 * TS);
    }

    #[test]
    fn an_h_independent_slip_fails_and_names_channel_time_and_size() {
        // The second-order remainder here is 40 h^2 t^2 ~ 1e-6 at the end:
        // a slip of 1e-6 t is of its size, 1e-5 t clearly beyond the band.
        // Judged by the band of its own time, the slip is outside it from
        // the first tick on (1e-8 against a band of rounding there), which
        // is where the report names it.
        let v = verdict_of(1.0, 1e-5, 0.0);
        assert_eq!(v.verdict, Outcome::Fail);
        let m = &v.models[0];
        assert!(
            matches!(m.finding, Finding::OutsideBand { t, .. } if (t - TS).abs() < TS / 2.0),
            "{:?}",
            m.finding
        );
        assert!(m.channels.iter().all(|c| c.outcome == Outcome::Fail));
    }

    #[test]
    fn a_sequence_of_the_wrong_order_is_inconclusive() {
        let v = verdict_of(0.5, 0.0, 0.0);
        assert_eq!(v.verdict, Outcome::Inconclusive);
        assert_eq!(v.models[0].rule, Rule::Order);
        assert!(
            matches!(&v.models[0].finding, Finding::NotAsymptotic { off, .. }
                if off.iter().any(|(_, p)| (p - 0.5).abs() < PLANTED_ORDER)),
            "{:?}",
            v.models[0].finding
        );
    }

    /// A window that ends before the scenario's first excitation judged a
    /// vehicle at rest: INCONCLUSIVE by the window rule, not PASS.
    #[test]
    fn a_window_that_ends_before_the_first_excitation_is_inconclusive() {
        // The horizon at about 0.92 s, the first excitation at 1.5 s.
        let v = verdict_excited_at(1.0, 0.0, 10.0, 1500);
        assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.models[0].finding);
        assert_eq!(v.models[0].rule, Rule::Window);
        assert!(matches!(v.models[0].finding, Finding::BeforeExcitation { .. }), "{:?}", v.models[0].finding);
        // Excited at 0.5 s, the same window is judged (and passes).
        let v = verdict_excited_at(1.0, 0.0, 10.0, 500);
        assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].finding);
    }

    /// Regression: a column far outside its band whose order is
    /// off was reported INCONCLUSIVE ("not asymptotic"). Beyond ten times
    /// every level-to-level difference it FAILs by the band.
    #[test]
    fn a_column_clearly_outside_its_band_fails_even_when_its_order_is_off() {
        // Order 0.5: the level differences 3 sqrt(h) t ~ 0.06 at the end;
        // a slip of 1 t is 20 times the largest of them.
        let v = verdict_of(0.5, 1.0, 0.0);
        assert_eq!(v.verdict, Outcome::Fail, "{:?}", v.models[0].finding);
        assert_eq!(v.models[0].rule, Rule::Band);
        assert!(matches!(v.models[0].finding, Finding::OutsideBand { .. }), "{:?}", v.models[0].finding);
        // A slip of the differences' own size stays INCONCLUSIVE: the
        // evidence is not enough.
        let v = verdict_of(0.5, 1e-2, 0.0);
        assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.models[0].finding);
    }

    /// The flow rule with the engine's own twin: where the horizon cuts
    /// the window, an engine whose twin diverges while the reference's
    /// stays bounded FAILs by the flows, and one whose twin grows as the
    /// reference's does passes.
    #[test]
    fn an_engine_whose_own_flow_explodes_fails_by_the_flows() {
        let reference = traj(exact);
        // The reference amplifies perturbations e-fold in 0.1 s: the
        // horizon is at about 0.92 s.
        let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * (10.0 * t).exp());
        let h = 1e-4;
        let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
        let inputs = synthetic_inputs(&reference, &twin, 0);
        let judged = |engine_twin: &Trajectory| {
            let seq = sequence(quadcog_models::COMPOUND, h, &runs, Some(engine_twin));
            judge(&inputs, &[seq])
        };
        let same = traj(move |t| {
            engine(h, 1.0, 0.0).samples[(t / TS).round() as usize].x + TWIN_PERTURBATION * (10.0 * t).exp()
        });
        let v = judged(&same);
        assert_eq!(v.models[0].outcome, Outcome::Pass, "{:?}", v.models[0].finding);
        let exploding = traj(move |t| {
            engine(h, 1.0, 0.0).samples[(t / TS).round() as usize].x + TWIN_PERTURBATION * (30.0 * t).exp()
        });
        let v = judged(&exploding);
        assert_eq!(v.models[0].outcome, Outcome::Fail, "{:?}", v.models[0].finding);
        assert_eq!(v.models[0].rule, Rule::Flows);
        assert!(matches!(v.models[0].finding, Finding::FlowsDiffer { .. }), "{:?}", v.models[0].finding);
    }

    #[test]
    fn an_empty_window_is_inconclusive_not_a_pass() {
        // Perturbations amplified 1e4 times within the first tick.
        let v = verdict_of(1.0, 0.0, 1e5);
        assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.window);
        assert!(
            matches!(v.models[0].finding, Finding::NothingToJudge | Finding::BeforeExcitation { .. }),
            "{:?}",
            v.models[0].finding
        );
    }

    #[test]
    fn perturbations_that_grow_past_the_limit_set_the_horizon() {
        // e-folding in 0.1 s: amplified 1e4 times after ln(1e4) / 10 = 0.92 s.
        let v = verdict_of(1.0, 0.0, 10.0);
        let h = v.horizon_s.expect("a horizon");
        assert!((h - MAX_AMPLIFICATION.ln() / 10.0).abs() < 2.0 * TS, "horizon {h}");
        assert!(v.judged_until_s < h && matches!(v.window, WindowCut::Horizon { .. }), "{:?}", v.window);
    }

    /// The verdict of two engine models, the second always correct, the
    /// first's levels moved off the reference by an h-independent
    /// `offset(t)` and stopping after `stop` samples (`None`: they run to
    /// the end, the pilot's stop).
    fn verdict_of_pair(offset: &dyn Fn(f64) -> f64, stop: Option<usize>) -> Verdict {
        let reference = traj(exact);
        let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * t);
        let h = 1e-4;
        let runs = |offset: &dyn Fn(f64) -> f64, stop: Option<usize>| -> Vec<Trajectory> {
            (0..3)
                .map(|i| {
                    let mut r = engine_with(h / f64::from(1u32 << i), 1.0, offset);
                    if let Some(n) = stop {
                        r.samples.truncate(n);
                        r.commands.truncate(n);
                    }
                    r
                })
                .collect()
        };
        let (first, second) = (runs(offset, stop), runs(&|_| 0.0, None));
        let inputs = synthetic_inputs(&reference, &twin, 0);
        judge(
            &inputs,
            &[
                sequence(quadcog_models::COMPOUND, h, &first, None),
                sequence(quadcog_models::WELDED, h, &second, None),
            ],
        )
    }

    /// A slip visible early and scatter after it: the band at each tick
    /// uses the estimate up to that tick, so the early slip is judged by
    /// the band of its own time and FAILs, reported there. Before, the
    /// band was the whole window's largest estimate, which the later
    /// scatter inflated (campaign case 298, seed 2026: the slipped welded
    /// assembly's `|R - y|` before the first clamp was 7-395 times the band
    /// of those ticks, and 0.03-0.22 of the band used: a PASS). The
    /// correct model, with the same scatter, PASSes.
    #[test]
    fn a_slip_visible_early_is_judged_by_the_band_of_its_time() {
        // The levels carry 3 h t + 40 h^2 t^2 and, from 1.5 s on, a second-
        // order scatter 1e3 (t - 1.5) h^2: |R - R'| reaches 3/8 x 5e2 x
        // 1e-8 ~ 1.9e-6 at the end, while before 1.5 s it is 3/8 x 40 t^2
        // x 1e-8 (6e-9 at 0.4 s). The order stays first: the scatter is 1e-2
        // of the first-order term.
        let h = 1e-4;
        let scatter = |t: f64| 1e3 * (t - 1.5).max(0.0) * h * h;
        let levels = |offset: &dyn Fn(f64) -> f64| -> Vec<Trajectory> {
            (0..3)
                .map(|i| {
                    let hi = h / f64::from(1u32 << i);
                    traj(|t| {
                        exact(t)
                            + 3.0 * hi * t
                            + 40.0 * hi * hi * t * t
                            + scatter(t) * (hi / h).powi(2)
                            + offset(t)
                    })
                })
                .collect()
        };
        let reference = traj(exact);
        let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * t);
        // The slip: 1e-6 between 0.3 and 0.4 s, gone after.
        let slipped = levels(&|t| if (0.3..0.4).contains(&t) { 1e-6 } else { 0.0 });
        let correct = levels(&|_| 0.0);
        let inputs = synthetic_inputs(&reference, &twin, 0);
        let v = judge(
            &inputs,
            &[
                sequence(quadcog_models::COMPOUND, h, &slipped, None),
                sequence(quadcog_models::WELDED, h, &correct, None),
            ],
        );
        let (first, second) = (&v.models[0], &v.models[1]);
        assert_eq!((first.outcome, first.rule), (Outcome::Fail, Rule::Band), "{:?}", first.finding);
        let Finding::OutsideBand { t, extrapolated, band, .. } = first.finding else {
            panic!("{:?}", first.finding)
        };
        assert!((0.3..0.4).contains(&t) && extrapolated > band, "{:?}", first.finding);
        assert_eq!(second.outcome, Outcome::Pass, "{:?}", second.finding);
        for c in &second.channels {
            let p = c.order.expect("above the floor");
            assert!(ORDER_BAND.contains(&p), "{}: order {p}", c.channel);
        }
    }

    /// One model's judged runs end before the pilot's stop (they went far
    /// past the divergence limits): a FAIL of that model by the divergence
    /// rule; the window is the whole run for the other.
    #[test]
    fn a_run_that_diverges_alone_fails_its_model() {
        let v = verdict_of_pair(&|_| 0.0, Some(1500));
        assert_eq!(v.window, WindowCut::Full);
        let (first, second) = (&v.models[0], &v.models[1]);
        assert_eq!((first.outcome, first.rule), (Outcome::Fail, Rule::Divergence), "{:?}", first.finding);
        assert!(
            matches!(first.finding, Finding::Diverged { t } if (t - 1.5).abs() < HALF_TICK),
            "{:?}",
            first.finding
        );
        assert_eq!(second.outcome, Outcome::Pass, "{:?}", second.finding);
        assert_eq!(v.judged_until_s, TICKS as f64 * TS);
    }

    /// The pilot's clamps are counted over the judged window.
    #[test]
    fn the_pilots_clamped_ticks_are_counted() {
        let mut reference = traj(exact);
        for c in &mut reference.commands[100..130] {
            c.clamps[2] = quadcog_controller::Clamp::High;
        }
        let twin = traj(exact);
        let h = 1e-4;
        let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
        let v = judge(
            &synthetic_inputs(&reference, &twin, 0),
            &[sequence(quadcog_models::COMPOUND, h, &runs, None)],
        );
        assert_eq!(v.clamped_ticks, 30);
    }

    /// A window of two samples (the reference stops after the first
    /// interval) judged one step of motion: INCONCLUSIVE by the window
    /// rule, not PASS.
    #[test]
    fn a_two_sample_window_is_inconclusive() {
        let mut reference = traj(exact);
        reference.samples.truncate(2);
        reference.commands.truncate(2);
        let twin = traj(exact);
        let h = 1e-4;
        let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
        let inputs = synthetic_inputs(&reference, &twin, 0);
        let seq = sequence(quadcog_models::COMPOUND, h, &runs, None);
        let v = judge(&inputs, &[seq]);
        assert_eq!(v.window.cause(), "reference-divergence");
        assert_eq!(
            (v.verdict, v.models[0].rule),
            (Outcome::Inconclusive, Rule::Window),
            "{:?}",
            v.models[0].finding
        );
        assert!(matches!(v.models[0].finding, Finding::TooShort { .. }), "{:?}", v.models[0].finding);
    }

    /// A trajectory turning about body `axis` at 4 rad/s, through +-pi
    /// about x and through gimbal lock (pitch pi/2) about y, its attitude
    /// `4 t + err(t)` recorded as the plant's quaternion and its Euler
    /// angles those of it; every other channel `exact(t)`.
    fn turning(axis: nalgebra::Unit<nalgebra::Vector3<f64>>, err: impl Fn(f64) -> f64) -> Trajectory {
        let mut tr = traj(exact);
        tr.attitudes = tr
            .samples
            .iter_mut()
            .map(|s| {
                let q = nalgebra::UnitQuaternion::from_axis_angle(&axis, 4.0 * s.t + err(s.t));
                let e = quadcog_plant::EulerAngles::from_rotation(q.to_rotation_matrix().matrix());
                (s.phi, s.theta, s.psi) = (e.phi, e.theta, e.psi);
                q
            })
            .collect();
        tr
    }

    /// A flip about x (the attitude through pi, roll wrapping) and one
    /// about y (through gimbal lock, where roll and yaw jump by pi): the
    /// attitude is judged as a rotation, so a first-order sequence onto
    /// the reference PASSes with order 1 and an h-independent slip of
    /// 1e-5 rad/s FAILs on the attitude. (Judged as Euler angles, the
    /// correct flip about y was INCONCLUSIVE, roll and yaw of order 0 where
    /// they jump by pi at the lock: tried.)
    #[test]
    fn a_flip_is_judged_on_the_attitude_as_a_rotation() {
        // A first-order error large enough (0.3 t rad at h) that the
        // levels cross the cut and the lock tens of ticks apart.
        const FAR: f64 = 3e3;
        let h = 1e-4;
        for axis in [nalgebra::Vector3::x_axis(), nalgebra::Vector3::y_axis()] {
            let reference = turning(axis, |_| 0.0);
            let twin = reference.clone();
            let levels = |slip: f64| -> Vec<Trajectory> {
                (0..3)
                    .map(|i| {
                        let hi = h / f64::from(1u32 << i);
                        turning(axis, move |t| FAR * hi * t + 40.0 * hi * hi * t * t + slip * t)
                    })
                    .collect()
            };
            let inputs = synthetic_inputs(&reference, &twin, 0);
            let correct = levels(0.0);
            let v = judge(&inputs, &[sequence(quadcog_models::COMPOUND, h, &correct, None)]);
            let m = &v.models[0];
            assert_eq!(m.outcome, Outcome::Pass, "{axis:?}: {:?}", m.finding);
            let turned =
                m.channels.iter().find(|c| c.channel == Channel::Attitude(if axis.x == 1.0 { 0 } else { 1 }));
            let p = turned.and_then(|c| c.order).expect("the turned axis converges");
            assert!((p - 1.0).abs() < 0.01, "{axis:?}: order {p}");
            let slipped = levels(1e-5);
            let v = judge(&inputs, &[sequence(quadcog_models::COMPOUND, h, &slipped, None)]);
            let m = &v.models[0];
            assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{axis:?}: {:?}", m.finding);
            assert!(
                matches!(m.finding, Finding::OutsideBand { channel: Channel::Attitude(_), .. }),
                "{axis:?}: {:?}",
                m.finding
            );
        }
    }
    /// Four levels at `h .. h/8` of an engine whose error is
    /// `3 h t + 40 h^2 t^2 + term(h, t)`, judged against the exact solution
    /// with a twin that amplifies perturbations `e^(growth t)` times.
    fn verdict_of_four(term: &dyn Fn(f64, f64) -> f64, growth: f64) -> Verdict {
        verdict_of_levels(term, growth, 0)
    }

    /// [`verdict_of_four`] on the levels from `first` on (1: the finest
    /// three, `h/2 .. h/8`, without the fourth that tests the expansion).
    fn verdict_of_levels(term: &dyn Fn(f64, f64) -> f64, growth: f64, first: u32) -> Verdict {
        let reference = traj(exact);
        let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * (growth * t).exp());
        let h = 1e-4;
        let steps: Vec<f64> = (first..4).map(|i| h / f64::from(1u32 << i)).collect();
        let runs: Vec<Trajectory> = steps
            .iter()
            .map(|&h| traj(|t| exact(t) + 3.0 * h * t + 40.0 * h * h * t * t + term(h, t)))
            .collect();
        let inputs = synthetic_inputs(&reference, &twin, 0);
        let seq = Sequence { engine_dt: steps, ..sequence(quadcog_models::COMPOUND, h, &runs, None) };
        judge(&inputs, &[seq])
    }

    /// When the kink begins, s, and how large it is: a term `sqrt(h)`
    /// times the time since, of order one half (its estimate shrinks by
    /// `sqrt(2)` a halving, not by the second order's 4).
    const KINK_AT: f64 = 1.0;
    const KINK: f64 = 1e-3;

    fn kink(h: f64, t: f64) -> f64 {
        KINK * h.sqrt() * (t - KINK_AT).max(0.0)
    }

    /// The amplification `e^(3 t)` passes `MIN_BREAK_AMPLIFICATION` (10)
    /// at 0.77 s, before the kink; `e^(0.5 t)` stays under 3 to the end.
    const GROWING: f64 = 3.0;
    const CALM: f64 = 0.5;

    /// An expansion that breaks where the flow amplifies ends the model's
    /// window there, named; the same sequence judged on its finest three
    /// levels alone FAILs (the band rests on an estimate the broken
    /// expansion makes too small): the test is what keeps it from a false
    /// alarm.
    #[test]
    fn where_the_expansion_breaks_the_window_ends_instead_of_failing() {
        let v = verdict_of_four(&kink, GROWING);
        let m = &v.models[0];
        assert_eq!(m.outcome, Outcome::Pass, "{:?}", m.finding);
        let b = m.breaks.expect("the kink breaks the expansion");
        assert!(b.t > KINK_AT && b.t < KINK_AT + 0.1, "the break at {} s, the kink at {KINK_AT} s", b.t);
        assert!(!(b.accepted.0..=b.accepted.1).contains(&b.shrink), "{b:?}");
        assert!(b.amplification >= MIN_BREAK_AMPLIFICATION, "{b:?}");
        assert!(m.judged_until_s < b.t, "judged until {} s", m.judged_until_s);
        // Judged on the same finest three levels without the fourth (the
        // break cannot be seen), the kink FAILs the band.
        let three = verdict_of_levels(&kink, GROWING, 1);
        assert_eq!(three.models[0].outcome, Outcome::Fail, "{:?}", three.models[0].finding);
        assert!(
            matches!(three.models[0].finding, Finding::OutsideBand { t, .. } if t > KINK_AT),
            "{:?}",
            three.models[0].finding
        );
    }

    /// A wrong model cannot buy a PASS with a break: a slip that shows
    /// before the break still FAILs.
    #[test]
    fn a_slip_before_the_break_still_fails() {
        let slipped = |h: f64, t: f64| kink(h, t) + 1e-5 * t;
        let v = verdict_of_four(&slipped, GROWING);
        let m = &v.models[0];
        assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{:?}", m.finding);
        assert!(matches!(m.finding, Finding::OutsideBand { t, .. } if t < KINK_AT), "{:?}", m.finding);
    }

    /// Nor can a break hide a difference of the models: a slip that starts
    /// after the break but leaves every level difference ten times behind
    /// ([`CLEARLY_OUTSIDE`]) FAILs the model over the whole window.
    #[test]
    fn a_slip_clearly_outside_after_the_break_still_fails() {
        // The level differences are 3 h t, at most 6e-4 here; the slip
        // reaches 8e-3 by the end.
        let slipped = |h: f64, t: f64| kink(h, t) + 1e-2 * (t - KINK_AT - 0.2).max(0.0);
        let v = verdict_of_four(&slipped, GROWING);
        let m = &v.models[0];
        assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{:?}", m.finding);
        assert!(m.breaks.is_some_and(|b| b.t < KINK_AT + 0.2), "{:?}", m.breaks);
        assert!(matches!(m.finding, Finding::OutsideBand { t, .. } if t > KINK_AT + 0.2), "{:?}", m.finding);
    }

    /// A break where the flow has hardly amplified anything is the
    /// engine's own (a kink in its step): INCONCLUSIVE by the expansion,
    /// not a PASS up to it.
    #[test]
    fn a_break_where_the_flow_is_calm_cannot_pass() {
        let v = verdict_of_four(&kink, CALM);
        let m = &v.models[0];
        assert_eq!((m.outcome, m.rule), (Outcome::Inconclusive, Rule::Expansion), "{:?}", m.finding);
        assert!(matches!(m.finding, Finding::BreaksEarly(b) if b.amplification < MIN_BREAK_AMPLIFICATION));
    }

    /// An asymptotic sequence is not cut: four levels of the first-order
    /// engine with its second-order remainder pass over the whole run.
    #[test]
    fn an_asymptotic_sequence_is_judged_to_the_end() {
        let v = verdict_of_four(&|_, _| 0.0, GROWING.min(CALM));
        let m = &v.models[0];
        assert_eq!(m.outcome, Outcome::Pass, "{:?}", m.finding);
        assert_eq!(m.breaks, None);
        assert_eq!(m.judged_until_s, TICKS as f64 * TS);
    }

    /// A third-order term `E h^3` with `E = x D / (3 h_f)`, `D = 40 t^2`
    /// the second-order coefficient and `h_f` the finest step: in the
    /// extrapolation from the finest pair (`h_f`, `2 h_f`) the error of `R`
    /// is `D' s^2 + E' s^3` with `s = 2 h_f`, `D' = -D / 2` and
    /// `E' = -3 E / 4`, so that `x = E' s / D'`, the ratio of the
    /// derivation (docs/cross-validation.md).
    fn third_order(x: f64) -> impl Fn(f64, f64) -> f64 {
        let h_finest = 1e-4 / 8.0;
        move |h: f64, t: f64| x * 40.0 / (3.0 * h_finest) * h * h * h * t * t
    }

    /// The third-order term the derivation says the band of three levels
    /// misses (x = -0.42 inside (-0.487, -0.355)) FAILs a correct model on
    /// those three; on four the expansion is cut and it does not. Without
    /// this the property below could hold because no third-order term
    /// ever mattered.
    #[test]
    fn the_third_order_term_the_band_misses_fails_three_levels_not_four() {
        let third = third_order(-0.42);
        let three = verdict_of_levels(&third, GROWING, 1);
        assert_eq!(three.models[0].outcome, Outcome::Fail, "{:?}", three.models[0].finding);
        let four = verdict_of_four(&third, GROWING);
        assert_ne!(four.models[0].outcome, Outcome::Fail, "{:?}", four.models[0].finding);
        assert!(four.models[0].breaks.is_some());
    }

    proptest::proptest! {
        /// A correct model with a third-order term of any size and sign
        /// against its second-order one (`x` at the finest step) never
        /// FAILs on four levels: where the band would miss `R`'s error
        /// (derived: `x` in (-0.487, -0.355), docs/cross-validation.md),
        /// the finer estimate has shrunk 15 times or more and the
        /// expansion is cut.
        #[test]
        fn a_third_order_term_never_fails_a_correct_model(x in -2.0f64..2.0) {
            let v = verdict_of_four(&third_order(x), GROWING);
            proptest::prop_assert_ne!(v.models[0].outcome, Outcome::Fail, "x = {}: {:?}", x, v.models[0].finding);
        }
    }
}
