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
//!   V&V 20). The **band** is [`SAFETY_FACTOR`] times that estimate, plus
//!   the equation model's own error, plus a floating-point floor;
//! - **PASS** when `|R - y|` stays inside the band on every one of the 16
//!   columns, each on its own scale; **FAIL** when a column leaves it (the
//!   report names the channel, the time of the largest mismatch and its
//!   size); **INCONCLUSIVE** when a column's observed order is outside the
//!   band at the finest refinement the budget allows.
//!
//! A slip in either model moves `x_h` and `y` apart by an amount that does
//! not shrink with `h`: `R` keeps it while `|R - R'|` does not, so the
//! smallest slip the verdict catches is set by the band, which is the
//! engine's second-order remainder (about 1e-9 relative here), not by a
//! tolerance chosen for the shipped scenarios.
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
//! Only the scenario may cut the window: the horizon, or the reference
//! leaving the divergence limits. A motor's clamp decision that differs
//! between the runs while the reference's unclamped command lies within
//! [`CLAMP_TIE_SAFETY`] times the engine's level-to-level spread of it of
//! the limit is a **clamp tie**: a discrete event that refining could move,
//! across which the error expansion holds only up to what the tie injects.
//! It is judged across: the thrust columns are not judged at its tick, and
//! from it on every band is widened by [`clamp_tie_allowance`] (each
//! level's departure from its smooth expansion, `|u_l - limit|` volts, as
//! the extrapolation carries it, times what a volt does in a period),
//! amplified by the flow. A clamp decision or a divergence that only one
//! engine model makes, beyond those margins, is a FAIL of that model (the
//! `clamp` and `divergence` rules). The allowance may not make a PASS: a
//! column inside its widened band but more than [`MAX_TIE_LEAN`] times
//! outside the band convergence measured is INCONCLUSIVE (the `ties`
//! rule).
//!
//! Two guards keep a short window honest: a window that ends at the first
//! tick, before the first excitation or within [`MIN_JUDGED_TICKS`] of it
//! is INCONCLUSIVE, not PASS; and each engine model flies a twin of its
//! own (from the same, possibly slipped or faulted, model), so at the first
//! tick where either flow's amplification passes [`MAX_AMPLIFICATION`] the
//! two must agree within [`AMPLIFICATION_AGREEMENT`], or the verdict FAILs
//! by the `flows` rule: a wrong model whose flow explodes cannot hide behind
//! its own horizon. A column clearly outside its band ([`CLEARLY_OUTSIDE`])
//! FAILs even when its observed order is off.

use std::num::NonZeroU32;

use serde::Serialize;

pub use crate::convergence::{LADDER, ORDER_BAND};
use crate::convergence::{
    extrapolation_change, observed_order, order_band, richardson_gain, richardson_minus_of_order,
};
use crate::registry::ModelKind;
use crate::scenario::Limits;
use crate::trajectory::{Channel, Command, Sample, Trajectory};

/// Safety factor on the extrapolation's error estimate `|R - R'|`, which
/// already estimates three times the remaining second-order error when the
/// sequence is asymptotic; Roache recommends 1.25 on a grid-convergence
/// index computed from three grids with a verified order (ASME V&V 20
/// uses the same), and 3 when the order is not verified. The order is
/// verified here (it must lie in [`ORDER_BAND`]), so 1.25.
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

/// The refinements of a verdict: the one ladder ([`LADDER`]).
pub const VERDICT_REFINEMENTS: [NonZeroU32; 5] = LADDER;

/// How many refinements the verdict may use per engine model: `h` to
/// `h/8`. The default budget keeps a 20 s `compare` near 20-30 s on two
/// cores; the welded assembly at `h/16` alone would cost about 50 s.
pub const DEFAULT_MAX_LEVELS: usize = 4;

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

/// One column of one engine model's verdict (all maxima over the judged
/// window, in the channel's unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChannelVerdict {
    /// The column.
    #[serde(serialize_with = "channel_name")]
    pub channel: Channel,
    /// Largest |x_h - y|: the engine at its own step against the equation
    /// model.
    pub raw: f64,
    /// Largest |x_h - R|: the estimated discretisation error of the engine
    /// at its own step.
    pub discretisation: f64,
    /// Largest |R - y|: what is left of the difference once the
    /// discretisation error is extrapolated away. For a FAILing column,
    /// `|R - y|` where it is farthest outside its band, which after clamp
    /// ties need not be the largest.
    pub extrapolated: f64,
    /// Time of `extrapolated`, s.
    pub t_at_max: f64,
    /// Largest |R - R'|: the estimate of the extrapolation's own remaining
    /// error (three times it, when the sequence is asymptotic).
    pub estimate: f64,
    /// The floating-point floor.
    pub floor: f64,
    /// The equation model's own error (RK4 at its step against twice the
    /// steps).
    pub reference_error: f64,
    /// The band `|R - y|` must stay inside (at `t_at_max`, the clamp ties'
    /// allowance up to then included).
    pub band: f64,
    /// The part of `band` that the clamp ties crossed before that time
    /// allow ([`clamp_tie_allowance`], propagated by the flow's
    /// amplification), in the channel's unit.
    pub tie_allowance: f64,
    /// Observed order over the finest three levels; `None` when the
    /// differences are at the floating-point floor (nothing to converge).
    pub order: Option<f64>,
    /// This column's outcome.
    pub outcome: Outcome,
}

impl ChannelVerdict {
    /// `extrapolated / band`: above 1 the column is outside its band.
    pub fn ratio(&self) -> f64 {
        self.extrapolated / self.band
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
    /// What decided it, as data.
    #[serde(skip)]
    pub finding: Finding,
    /// Why, in words ([`crate::words::finding`]): the failing column, or
    /// why the sequence is not asymptotic.
    pub reason: String,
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
    /// The model's clamp decision differs from the reference's beyond the
    /// tie margin (FAIL).
    Clamp,
    /// The model's run left the divergence limits inside the window, where
    /// the reference did not (FAIL).
    Divergence,
    /// Too little to judge: the window ends at the first tick, before the
    /// first excitation, or too soon after it (INCONCLUSIVE).
    Window,
    /// A column inside its band only by the clamp ties' allowance, which
    /// there is more than [`MAX_TIE_LEAN`] times its convergence band
    /// (INCONCLUSIVE): the ties, not convergence, would make the PASS.
    Ties,
}

impl Rule {
    /// `band`, `order`, `flows`, `clamp`, `divergence`, `window`, `ties`:
    /// as in `verdict.json`.
    pub fn name(self) -> &'static str {
        match self {
            Rule::Band => "band",
            Rule::Order => "order",
            Rule::Flows => "flows",
            Rule::Clamp => "clamp",
            Rule::Divergence => "divergence",
            Rule::Window => "window",
            Rule::Ties => "ties",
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
            Finding::ClampDiffers { .. } => Rule::Clamp,
            Finding::Diverged { .. } => Rule::Divergence,
            Finding::LeansOnTies { .. } => Rule::Ties,
        }
    }
}

/// How far outside every level-to-level difference of its sequence a
/// column's extrapolated difference must be to FAIL although its observed
/// order is off: a discretisation error is of the size of the differences
/// between levels (the extrapolation removes at most about that much), so
/// an extrapolated difference ten times the largest of them is a
/// difference of the models, not of the steps, whatever the order says.
pub const CLEARLY_OUTSIDE: f64 = 10.0;

/// How much of its band beyond what convergence measured a column may owe
/// to the clamp ties' allowance and still PASS, relative to that
/// convergence band (`base`: the extrapolation's error estimate, the
/// equation model's error, the floor). The allowance is a bound on what
/// the ties *may* have injected, taken from the tie margins, not a
/// measurement of what they did: a slip of that size looks the same. So a
/// PASS across ties still bounds `|R - y|` by `(1 + MAX_TIE_LEAN)` times the
/// convergence band, the detectable slip at most doubled; a column that
/// needs more of the allowance than that is INCONCLUSIVE (the `ties` rule),
/// and one outside even the widened band FAILs. Found by the campaign
/// (docs/scale-out.md): with 601 ties the allowance had made a band of
/// 101 m in x, and two slipped models PASSed inside it only by the
/// allowance.
pub const MAX_TIE_LEAN: f64 = 1.0;

/// What decided one engine model's verdict.
#[derive(Debug, Clone, PartialEq)]
pub enum Finding {
    /// Every column inside its band, every order accepted.
    Inside,
    /// A column outside its band: the worst one (by extrapolated / band).
    OutsideBand {
        /// The column.
        channel: Channel,
        /// Its largest |R - y|.
        extrapolated: f64,
        /// When, s.
        t: f64,
        /// Its band.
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
    /// A column is inside its band only by the clamp ties' allowance, and
    /// by more than [`MAX_TIE_LEAN`] times its convergence band: the worst
    /// such column (by extrapolated / convergence band).
    LeansOnTies {
        /// The column.
        channel: Channel,
        /// Its largest |R - y|.
        extrapolated: f64,
        /// When, s.
        t: f64,
        /// Its band without the ties' allowance: what convergence measured.
        base: f64,
        /// The ties' allowance there.
        allowance: f64,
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
    /// The model's clamp decision at a tick differs from the reference's,
    /// and the reference's unclamped command there is farther from the
    /// limit than refining the model could move it.
    ClampDiffers {
        /// The motor (1-based).
        motor: usize,
        /// When, s.
        t: f64,
        /// The reference's unclamped command's distance from the limit, V.
        distance: f64,
        /// The tie margin, V.
        margin: f64,
    },
    /// The model's run left the scenario's divergence limits at `t`,
    /// inside the window, where the reference did not (or not within the
    /// tie margin of when it did).
    Diverged {
        /// When, s.
        t: f64,
    },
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
/// (`verdict.json`'s `window_cause`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "cause")]
pub enum WindowCut {
    /// It does not.
    Full,
    /// The reference (the equation model) left the scenario's divergence
    /// limits at `t` (s): the scenario itself diverges.
    ReferenceDivergence {
        /// When, s.
        t: f64,
    },
    /// Perturbations are amplified past [`MAX_AMPLIFICATION`] after `t`.
    Horizon {
        /// When, s.
        t: f64,
    },
    /// An engine model's runs left the divergence limits at `t` (s) where
    /// the reference, still inside, was within their levels' spread of a
    /// limit: a tie, which refining could move.
    LimitTie {
        /// When, s.
        t: f64,
    },
}

impl WindowCut {
    /// `full`, `reference-divergence`, `horizon`, `limit-tie`: as in
    /// `verdict.json`.
    pub fn cause(&self) -> &'static str {
        match self {
            WindowCut::Full => "full",
            WindowCut::ReferenceDivergence { .. } => "reference-divergence",
            WindowCut::Horizon { .. } => "horizon",
            WindowCut::LimitTie { .. } => "limit-tie",
        }
    }
}

/// How many times the engine's level-to-level spread of a command (plus
/// the reference's own error in it) the reference's unclamped command may
/// lie from a limit for a clamp decision that differs to be a tie: the
/// engine's command converges at first order, so the finest level is about
/// one last level-to-level difference from its limit `h -> 0`; the sum of
/// the two differences is three of those, and twice that leaves room for
/// the order being off by its band. Farther, refining cannot move the
/// decision across the limit, and the model that makes it is wrong. The
/// same factor, on the levels' spread of when they stop, judges a run that
/// leaves its limits near when the reference does.
pub const CLAMP_TIE_SAFETY: f64 = 2.0;

/// The fewest controller periods the window must reach past the first
/// excitation for a PASS: the PID's derivative and integral terms act over
/// several periods, and a window of a few ticks judges only the engines'
/// first steps (a two-sample window judged one step of motion).
pub const MIN_JUDGED_TICKS: u64 = 10;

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
    /// Why the window ends before the run, if it does, in words
    /// ([`crate::words::window`]).
    pub window_reason: Option<String>,
    /// Largest amplification of perturbations within the judged window.
    pub amplification: f64,
    /// Ticks at which some engine model's runs decided a clamp unlike the
    /// reference within the tie margin, and were judged across (the most
    /// of any model).
    pub clamp_ties: usize,
    /// The first of them.
    pub first_clamp_tie: Option<WindowTie>,
    /// The dynamics beyond the paper that were on (REFERENCE.md section
    /// 8), by name ([`crate::Scenario::effects`]): empty for the paper's
    /// plant. Set by whoever knows the scenario.
    pub effects: Vec<String>,
    /// Each engine model.
    pub models: Vec<ModelVerdict>,
}

/// What the verdict is computed from: trajectories of one scenario.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// The equation model at its own settings.
    pub reference: &'a Trajectory,
    /// The equation model with twice the RK4 steps (its own error).
    pub reference_fine: &'a Trajectory,
    /// The equation model from a perturbed initial state.
    pub twin: &'a Trajectory,
    /// Simulated ticks of the scenario (a run that diverged has fewer
    /// samples than `ticks + 1`).
    pub ticks: u64,
    /// Controller period, s.
    pub ts: f64,
    /// A motor's lowest and highest voltage, V: a command equal to one of
    /// them exactly has that motor at a clamp.
    pub volt_limits: (f64, f64),
    /// The first tick at which anything excites the vehicle (a payload
    /// aboard from the start: 0; else the first reference change or payload
    /// event): a window that ends before it judged nothing but rest.
    pub excitation_tick: u64,
    /// The largest change one volt on one motor held for one controller
    /// period makes to the state, relative to unit scales (1 m/s, 1 rad/s):
    /// what a clamp tie can inject ([`clamp_tie_allowance`]).
    pub volt_effect: f64,
    /// The scenario's divergence limits: where an engine model's runs
    /// leave them and the reference does not, the reference's distance
    /// from them decides whether that is a tie.
    pub limits: Limits,
}

/// What one clamp tie can inject into the extrapolation of a model, as a
/// relative state perturbation: at a tie, level `l`'s load departs from
/// its smooth expansion by `|u_l - limit|` volts on that motor (it decided
/// the clamp unlike the reference); the extrapolation `R = 2 x_c - x_b`
/// carries `2 d_c + d_b` of it, each volt worth `volt_effect`.
pub fn clamp_tie_allowance(d_b: f64, d_c: f64, volt_effect: f64) -> f64 {
    (2.0 * d_c + d_b) * volt_effect
}

/// One engine model's sequence: its runs at successive refinements.
#[derive(Debug, Clone)]
pub struct Sequence<'a> {
    /// The engine model.
    pub model: ModelKind,
    /// Its order of accuracy in the step ([`crate::registry::Engine`]).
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

/// The flow's amplification of perturbations at each tick: the largest
/// twin difference over the channels, each relative to its scale and to the
/// perturbation, running maximum.
fn amplification(reference: &Trajectory, twin: &Trajectory, scales: &[f64; 16], n: usize) -> Vec<f64> {
    let mut running = 0.0f64;
    reference.samples[..n]
        .iter()
        .zip(&twin.samples)
        .map(|(a, b)| {
            let worst = Channel::ALL
                .iter()
                .zip(scales)
                .map(|(&c, s)| c.difference(b, a).abs() / s)
                .fold(0.0, f64::max);
            running = running.max(worst / TWIN_PERTURBATION);
            running
        })
        .collect()
}

/// The channel's scale: its largest magnitude in the reference, at least
/// one unit (m, rad, m/s, rad/s, N) so that a channel that stays near zero
/// is not judged against its own rounding.
fn scale(reference: &Trajectory, channel: Channel, n: usize) -> f64 {
    reference.samples[..n].iter().map(|s| s.get(channel).abs()).fold(1.0, f64::max)
}

/// Which motors the command puts at a voltage clamp: bit i for motor
/// i + 1 at its lower limit, bit i + 4 at its upper one.
fn clamp_pattern(c: &Command, limits: (f64, f64)) -> u8 {
    c.volts.iter().enumerate().fold(0u8, |bits, (i, &v)| {
        bits | (u8::from(v == limits.0) << i) | (u8::from(v == limits.1) << (i + 4))
    })
}

/// The judged window and what each engine model did inside it.
struct Window {
    /// Samples judged.
    n: usize,
    /// The predictability horizon, s.
    horizon_s: Option<f64>,
    /// Why the window ends, if before the run.
    cut: WindowCut,
    /// Per engine model: the tick and the finding of a clamp decision or
    /// a divergence of its own inside the window, beyond the tie margins.
    own: Vec<Option<(usize, Finding)>>,
    /// Per engine model: the clamp ties judged across, as (tick, relative
    /// injection).
    ties: Vec<Vec<(usize, f64)>>,
    /// The first clamp tie, if any.
    first_tie: Option<WindowTie>,
}

/// The first clamp tie the verdict judged across (`verdict.json`'s
/// `first_clamp_tie`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowTie {
    /// The motor (1-based).
    pub motor: usize,
    /// When, s.
    pub t: f64,
    /// The reference's unclamped command's distance from the limit, V.
    pub distance: f64,
    /// The tie margin, V.
    pub margin: f64,
}

/// What the divergence limits bound, as the loop checks them: |roll|,
/// |pitch|, the speed of O and the angular speed, each with its limit.
fn limited(s: &Sample, l: &Limits) -> [(f64, f64); 4] {
    let speed = (s.u * s.u + s.v * s.v + s.w * s.w).sqrt();
    let rate = (s.p * s.p + s.q * s.q + s.r * s.r).sqrt();
    [(s.phi.abs(), l.max_tilt), (s.theta.abs(), l.max_tilt), (speed, l.max_speed), (rate, l.max_rate)]
}

/// Whether runs that stopped at tick `k` (each has samples `..k`) left
/// the limits at a tie: the reference, still inside at `k`, lies within
/// [`CLAMP_TIE_SAFETY`] times the levels' spread (at their last tick) of
/// some limit, plus its own error there, as for a clamp tie.
fn limit_tie(inputs: &Inputs<'_>, runs: &[&Trajectory], k: usize) -> bool {
    let (Some(last), Some(reference)) = (k.checked_sub(1), inputs.reference.samples.get(k)) else {
        return false;
    };
    let l = &inputs.limits;
    let levels: Vec<[(f64, f64); 4]> = runs.iter().map(|r| limited(&r.samples[last], l)).collect();
    let fine = inputs.reference_fine.samples.get(k).map(|s| limited(s, l));
    limited(reference, l).iter().enumerate().any(|(i, &(q, limit))| {
        let spread = (levels[0][i].0 - levels[1][i].0).abs() + (levels[1][i].0 - levels[2][i].0).abs();
        let own_error = fine.map_or(0.0, |f| (f[i].0 - q).abs());
        limit - q <= CLAMP_TIE_SAFETY * spread + own_error
    })
}

/// The judged window: only causes that belong to the scenario cut it (the
/// reference's divergence, its predictability horizon, a clamp tie); a
/// clamp decision or a divergence that only an engine model makes, beyond
/// the tie margin, is that model's own finding.
fn window(inputs: &Inputs<'_>, sequences: &[Sequence<'_>], amp: &[f64]) -> Window {
    let ts = inputs.ts;
    let full = inputs.ticks as usize + 1;
    let reference_len = [inputs.reference, inputs.reference_fine, inputs.twin]
        .iter()
        .map(|t| t.samples.len())
        .min()
        .unwrap_or(0)
        .min(full);
    let mut n = reference_len;
    let mut cut = if reference_len < full {
        WindowCut::ReferenceDivergence { t: reference_len as f64 * ts }
    } else {
        WindowCut::Full
    };
    let horizon = amp[..n.min(amp.len())].iter().position(|&a| a > MAX_AMPLIFICATION);
    let horizon_s = horizon.map(|k| k as f64 * ts);
    if let Some(k) = horizon
        && k < n
    {
        n = k;
        cut = WindowCut::Horizon { t: k as f64 * ts };
    }
    let limits = inputs.volt_limits;
    let mut own: Vec<Option<(usize, Finding)>> = vec![None; sequences.len()];
    let mut ties: Vec<Vec<(usize, f64)>> = vec![Vec::new(); sequences.len()];
    let mut tie: Option<(usize, WindowCut)> = None;
    let mut first_tie: Option<WindowTie> = None;
    for ((slot, tie_ticks), s) in own.iter_mut().zip(&mut ties).zip(sequences) {
        let runs = &s.runs[s.runs.len() - 3..];
        let lens: Vec<usize> = runs.iter().map(|r| r.samples.len()).collect();
        let len = lens.iter().copied().min().unwrap_or(0);
        // Every tick at which the model's runs and the reference decide a
        // clamp differently: a tie is judged across (with its allowance),
        // the first decision beyond the margin is the model's own.
        let recorded = runs.iter().chain([&inputs.reference]).map(|r| r.commands.len()).min().unwrap_or(0);
        for k in 0..n.min(len).min(recorded) {
            let reference = clamp_pattern(&inputs.reference.commands[k], limits);
            let differing =
                runs.iter().fold(0u8, |d, r| d | (clamp_pattern(&r.commands[k], limits) ^ reference));
            if differing == 0 {
                continue;
            }
            let bit = differing.trailing_zeros() as usize;
            let (motor, limit) = (bit % 4, if bit < 4 { limits.0 } else { limits.1 });
            let u = |r: &Trajectory| r.commands[k].unclamped[motor];
            let spread = (u(runs[0]) - u(runs[1])).abs() + (u(runs[1]) - u(runs[2])).abs();
            let own_error = inputs
                .reference_fine
                .commands
                .get(k)
                .map_or(0.0, |c| (c.unclamped[motor] - u(inputs.reference)).abs());
            let margin = CLAMP_TIE_SAFETY * spread + own_error;
            let distance = (u(inputs.reference) - limit).abs();
            let t = k as f64 * ts;
            if distance <= margin {
                // Each motor the levels decide unlike the reference departs
                // from its smooth expansion by its distance from the limit.
                let departure = |r: &Trajectory| -> f64 {
                    let bits = clamp_pattern(&r.commands[k], limits) ^ reference;
                    (0..8)
                        .filter(|b| bits & (1 << b) != 0)
                        .map(|b| {
                            let l = if b < 4 { limits.0 } else { limits.1 };
                            (r.commands[k].unclamped[b % 4] - l).abs()
                        })
                        .sum()
                };
                tie_ticks.push((
                    k,
                    clamp_tie_allowance(departure(runs[1]), departure(runs[2]), inputs.volt_effect),
                ));
                if first_tie.is_none_or(|f| t < f.t) {
                    first_tie = Some(WindowTie { motor: motor + 1, t, distance, margin });
                }
            } else {
                *slot = Some((k, Finding::ClampDiffers { motor: motor + 1, t, distance, margin }));
                break;
            }
        }
        // The model's runs stop inside the window: a divergence of its own,
        // unless the reference stops too, within the levels' spread of when
        // they stop.
        if len < n && slot.as_ref().is_none_or(|(k, _)| len < *k) {
            let spread = lens.windows(2).map(|w| w[0].abs_diff(w[1])).sum::<usize>() as f64;
            let near_reference = reference_len < full
                && (reference_len.abs_diff(len) as f64) <= CLAMP_TIE_SAFETY * spread + 1.0;
            let t = len as f64 * ts;
            let cut = if near_reference {
                Some(WindowCut::ReferenceDivergence { t })
            } else if limit_tie(inputs, runs, len) {
                Some(WindowCut::LimitTie { t })
            } else {
                None
            };
            if let Some(cut) = cut {
                if tie.as_ref().is_none_or(|(first, _)| len < *first) {
                    tie = Some((len, cut));
                }
            } else {
                *slot = Some((len, Finding::Diverged { t: len as f64 * ts }));
            }
        }
    }
    if let Some((k, c)) = tie
        && k < n
    {
        n = k;
        cut = c;
    }
    // What a model does after the window's end is not judged.
    for slot in &mut own {
        if slot.as_ref().is_some_and(|(k, _)| *k >= n) {
            *slot = None;
        }
    }
    for t in &mut ties {
        t.retain(|(k, _)| *k < n);
    }
    Window { n, horizon_s, cut, own, ties, first_tie }
}

/// Judges one engine model on the first `n` ticks.
fn judge_model(
    inputs: &Inputs<'_>,
    seq: &Sequence<'_>,
    (n, ties): (usize, &[(usize, f64)]),
    amp: f64,
    scales: &[f64; 16],
) -> ModelVerdict {
    // The clamp ties' allowance at each tick, relative to unit scales: what
    // the ties crossed so far can have injected, amplified by the flow
    // (its amplification over the window bounds every perturbation's).
    let mut allowance = vec![0.0f64; n];
    let mut tie_tick = vec![false; n];
    for &(k, inj) in ties.iter().filter(|(k, _)| *k < n) {
        allowance[k] += inj * amp.max(1.0);
        tie_tick[k] = true;
    }
    for k in 1..n {
        allowance[k] += allowance[k - 1];
    }
    let levels = seq.runs.len();
    let (gain, accepted) = (richardson_gain(seq.order), order_band(seq.order));
    let (a, b, c) = (seq.runs[levels - 3], seq.runs[levels - 2], seq.runs[levels - 1]);
    let coarse = seq.runs[0];
    let y = inputs.reference;
    let y_fine = inputs.reference_fine;
    // Rounding of the finest run, accumulated over its steps as a random
    // walk, combined and amplified.
    let steps = seq.finest_steps_per_tick * n as f64;
    let rounding = ROUNDING_COMBINATION * ROUNDING_PER_STEP * steps.sqrt() * amp.max(1.0);
    let channels: Vec<ChannelVerdict> = Channel::ALL
        .iter()
        .zip(scales)
        .map(|(&ch, &s)| {
            let floor = rounding * s;
            let (mut d1, mut d2, mut estimate, mut extrapolated, mut t_at_max) =
                (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0);
            let (mut raw, mut discretisation, mut eq_error) = (0.0f64, 0.0f64, 0.0f64);
            // The allowance where |R - y| is largest, and the tick where
            // |R - y| is farthest beyond the ties' allowance: (that excess,
            // |R - y|, t, the allowance).
            let mut tie_allowance = 0.0f64;
            let mut decisive = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            // A thrust column at a tie tick is the clamp decision itself,
            // which differs there by construction: not judged.
            let force = matches!(ch, Channel::Thrust(_));
            for k in (0..n).filter(|&k| !(force && tie_tick[k])) {
                let (sa, sb, sc, sy) = (&a.samples[k], &b.samples[k], &c.samples[k], &y.samples[k]);
                let ab = ch.difference(sa, sb);
                let bc = ch.difference(sb, sc);
                d1 = d1.max(ab.abs());
                d2 = d2.max(bc.abs());
                // R = c + g (c - b); R' = b + g (b - a) (g = 1: 2c - b, 2b - a).
                let r_minus_y = richardson_minus_of_order(ch.difference(sc, sy), bc, gain);
                let r_prime_minus_r = extrapolation_change(ab, bc, gain);
                estimate = estimate.max(r_prime_minus_r.abs());
                let allowed = allowance[k] * s;
                if r_minus_y.abs() - allowed > decisive.0 {
                    decisive = (r_minus_y.abs() - allowed, r_minus_y.abs(), sy.t, allowed);
                }
                if r_minus_y.abs() > extrapolated {
                    extrapolated = r_minus_y.abs();
                    t_at_max = sy.t;
                    tie_allowance = allowed;
                }
                // The engine at its own step, where it ran: with four levels
                // or more it is not among the three judged, and it may have
                // stopped before them (near the reference's own divergence).
                if let Some(cs) = coarse.samples.get(k) {
                    let coarse_minus_y = ch.difference(cs, sy);
                    raw = raw.max(coarse_minus_y.abs());
                    discretisation = discretisation.max((coarse_minus_y - r_minus_y).abs());
                }
                // RK4 is fourth order: y - exact ~ (y - y_fine) 16/15.
                eq_error = eq_error.max(ch.difference(sy, &y_fine.samples[k]).abs() * 16.0 / 15.0);
            }
            let order = (d1 > floor && d2 > floor).then(|| observed_order(d1, d2));
            let base = SAFETY_FACTOR * estimate + eq_error + floor;
            let excess = decisive.0;
            let outside = excess > base;
            let clearly_outside = outside && excess > CLEARLY_OUTSIDE * d1.max(d2);
            // Inside the widened band, but beyond the convergence band by
            // more than the ties may buy (only possible after a tie: with
            // no allowance, `excess` is `extrapolated`).
            let leans_on_ties = extrapolated > (1.0 + MAX_TIE_LEAN) * base;
            let outcome = match order {
                Some(p) if !accepted.contains(&p) && !clearly_outside => Outcome::Inconclusive,
                _ if outside => Outcome::Fail,
                _ if leans_on_ties => Outcome::Inconclusive,
                _ => Outcome::Pass,
            };
            // A failing column is reported where it is farthest outside its
            // band: after clamp ties that need not be where |R - y| is
            // largest (the allowance grows with time).
            if outcome == Outcome::Fail {
                (_, extrapolated, t_at_max, tie_allowance) = decisive;
            }
            let band = base + tie_allowance;
            ChannelVerdict {
                channel: ch,
                raw,
                discretisation,
                extrapolated,
                t_at_max,
                estimate,
                floor,
                reference_error: eq_error,
                band,
                tie_allowance,
                order,
                outcome,
            }
        })
        .collect();
    let outcome = channels.iter().fold(Outcome::Pass, |o, c| o.worst(c.outcome));
    let finding = match outcome {
        Outcome::Pass => Finding::Inside,
        Outcome::Fail => {
            let worst = channels
                .iter()
                .filter(|c| c.outcome == Outcome::Fail)
                .max_by(|x, y| x.ratio().total_cmp(&y.ratio()))
                .expect("a failing column");
            Finding::OutsideBand {
                channel: worst.channel,
                extrapolated: worst.extrapolated,
                t: worst.t_at_max,
                band: worst.band,
            }
        }
        Outcome::Inconclusive => {
            let off: Vec<(Channel, f64)> = channels
                .iter()
                .filter(|c| c.outcome == Outcome::Inconclusive)
                .filter_map(|c| c.order.filter(|p| !accepted.contains(p)).map(|p| (c.channel, p)))
                .collect();
            if off.is_empty() {
                // Every inconclusive column's order is accepted: each leans on
                // the ties.
                let base = |c: &ChannelVerdict| c.band - c.tie_allowance;
                let worst = channels
                    .iter()
                    .filter(|c| c.outcome == Outcome::Inconclusive)
                    .max_by(|x, y| (x.extrapolated / base(x)).total_cmp(&(y.extrapolated / base(y))))
                    .expect("an inconclusive column");
                Finding::LeansOnTies {
                    channel: worst.channel,
                    extrapolated: worst.extrapolated,
                    t: worst.t_at_max,
                    base: base(worst),
                    allowance: worst.tie_allowance,
                }
            } else {
                Finding::NotAsymptotic {
                    finest: 1u32 << (levels - 1),
                    off,
                    accepted: (*accepted.start(), *accepted.end()),
                }
            }
        }
    };
    let reason = crate::words::finding(&finding, seq.model);
    let rule = finding.rule();
    ModelVerdict {
        model: seq.model,
        engine_dt: seq.engine_dt.clone(),
        channels,
        outcome,
        rule,
        finding,
        reason,
    }
}

/// The verdict on `sequences` (each with at least three levels).
pub fn judge(inputs: &Inputs<'_>, sequences: &[Sequence<'_>]) -> Verdict {
    let full = (inputs.ticks as usize + 1).min(inputs.reference.samples.len());
    let scales: [f64; 16] = std::array::from_fn(|i| scale(inputs.reference, Channel::ALL[i], full.max(1)));
    // The amplification is a running maximum: one pass serves the horizon,
    // the floor (its value at the end of the window) and the flow check.
    let len = inputs.reference.samples.len().min(inputs.twin.samples.len());
    let amp_eq = amplification(inputs.reference, inputs.twin, &scales, len);
    let Window { n, horizon_s, cut: window, own, ties, first_tie } = window(inputs, sequences, &amp_eq);
    let amp_at = |n: usize| n.checked_sub(1).and_then(|k| amp_eq.get(k)).copied().unwrap_or(0.0);
    let amp = amp_at(n);
    let set = |m: &mut ModelVerdict, outcome: Outcome, finding: Finding| {
        m.outcome = outcome;
        m.finding = finding;
        m.rule = m.finding.rule();
        m.reason = crate::words::finding(&m.finding, m.model);
    };
    let mut models: Vec<ModelVerdict> = sequences
        .iter()
        .zip(&own)
        .zip(&ties)
        .map(|((s, own), ties)| match own {
            None => judge_model(inputs, s, (n, ties), amp, &scales),
            // A model's own clamp decision or divergence: judged by the band
            // up to it (a band failure there is the first sign), else a
            // FAIL by that rule.
            Some((k, finding)) => {
                let mut m = judge_model(inputs, s, (*k, ties), amp_at(*k), &scales);
                if m.outcome != Outcome::Fail {
                    set(&mut m, Outcome::Fail, finding.clone());
                }
                m
            }
        })
        .collect();
    // Too little judged cannot pass: a window that ends at the first tick
    // (a horizon or an event at once) leaves only the initial state, which
    // every model shares; one that ends before anything happened judged a
    // vehicle at rest; one that ends within a few ticks of it judged the
    // engines' first steps only. A model's own FAIL stands.
    let last = n.saturating_sub(1) as u64;
    let too_little = if n <= 1 {
        Some(Finding::NothingToJudge)
    } else if last < inputs.excitation_tick {
        Some(Finding::BeforeExcitation {
            window_end: last as f64 * inputs.ts,
            excitation: inputs.excitation_tick as f64 * inputs.ts,
        })
    } else if last < inputs.excitation_tick + MIN_JUDGED_TICKS {
        Some(Finding::TooShort {
            window_end: last as f64 * inputs.ts,
            excitation: inputs.excitation_tick as f64 * inputs.ts,
        })
    } else {
        None
    };
    if let Some(finding) = too_little {
        for (m, own) in models.iter_mut().zip(&own) {
            if own.is_none() {
                set(m, Outcome::Inconclusive, finding.clone());
            }
        }
    }
    // Wherever either flow's amplification first passes the limit (whether
    // or not that cuts the window), the two flows must agree there: a wrong
    // model whose own flow explodes would otherwise hide behind its horizon.
    for (m, s) in models.iter_mut().zip(sequences) {
        let Some(twin) = s.twin else { continue };
        let own = s.runs[0];
        let len = len.min(own.samples.len()).min(twin.samples.len());
        let amp_engine = amplification(own, twin, &scales, len);
        // The first tick at which either flow passes the limit.
        let Some(k) = (0..len).find(|&k| amp_eq[k].max(amp_engine[k]) > MAX_AMPLIFICATION) else { continue };
        let (a, b) = (amp_eq[k], amp_engine[k]);
        if a.max(b) > AMPLIFICATION_AGREEMENT * a.min(b).max(1.0) {
            m.outcome = Outcome::Fail;
            m.finding = Finding::FlowsDiffer { t: k as f64 * inputs.ts, reference: a, engine: b };
            m.rule = m.finding.rule();
            m.reason = crate::words::finding(&m.finding, m.model);
        }
    }
    let verdict = models.iter().fold(Outcome::Pass, |o, m| o.worst(m.outcome));
    Verdict {
        verdict,
        horizon_s,
        judged_until_s: n.saturating_sub(1) as f64 * inputs.ts,
        duration_s: inputs.ticks as f64 * inputs.ts,
        window,
        window_reason: crate::words::window(&window),
        amplification: amp,
        clamp_ties: ties.iter().map(Vec::len).max().unwrap_or(0),
        first_clamp_tie: first_tie,
        effects: Vec::new(),
        models,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Sample;
    use crate::words;

    const TS: f64 = 1e-3;
    const TICKS: u64 = 2000;
    /// Rounding of the departures `10.0004 - 10` and `10.0002 - 10` (an
    /// ulp of 10 V on 2e-4 V) in the allowance: ~1e-11 relative.
    const TIE_ROUNDING: f64 = 1e-10;
    /// The paper vehicle's `volt_effect` at 1 ms: a rate of ~1e-2 rad/s
    /// per volt and period (`a l ts / I`).
    const VOLT_EFFECT: f64 = 1e-2;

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
        volt_limits: (f64, f64),
        excitation_tick: u64,
    ) -> Inputs<'a> {
        Inputs {
            reference,
            reference_fine: reference,
            twin,
            ticks: TICKS,
            ts: TS,
            volt_limits,
            excitation_tick,
            volt_effect: VOLT_EFFECT,
            limits: Limits::default(),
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
        let inputs = synthetic_inputs(&reference, &twin, (-1e9, 1e9), excitation_tick);
        let seq = sequence(ModelKind::Compound, h, &runs, None);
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
        let inputs = synthetic_inputs(&reference, &twin, (-1e9, 1e9), 0);
        let seq = Sequence {
            engine_dt: (0..4).map(|i| h / f64::from(1u32 << i)).collect(),
            ..sequence(ModelKind::Compound, h, &runs, None)
        };
        let v = judge(&inputs, &[seq]);
        assert_eq!(v.verdict, Outcome::Pass, "{}", v.models[0].reason);
        assert_eq!(v.judged_until_s, TICKS as f64 * TS, "the judged levels ran to the end");
    }

    #[test]
    fn a_first_order_sequence_onto_the_reference_passes() {
        let v = verdict_of(1.0, 0.0, 0.0);
        assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].reason);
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
        let v = verdict_of(1.0, 1e-5, 0.0);
        assert_eq!(v.verdict, Outcome::Fail);
        let m = &v.models[0];
        assert!(m.reason.contains("at t = 2.000 s") && m.reason.contains("exceeds its band"), "{}", m.reason);
        assert!(m.channels.iter().all(|c| c.outcome == Outcome::Fail));
    }

    #[test]
    fn a_sequence_of_the_wrong_order_is_inconclusive() {
        let v = verdict_of(0.5, 0.0, 0.0);
        assert_eq!(v.verdict, Outcome::Inconclusive);
        assert_eq!(v.models[0].rule, Rule::Order);
        assert!(v.models[0].reason.contains("order 0.5"), "{}", v.models[0].reason);
    }

    /// A window that ends before the scenario's first excitation judged a
    /// vehicle at rest: INCONCLUSIVE by the window rule, not PASS.
    #[test]
    fn a_window_that_ends_before_the_first_excitation_is_inconclusive() {
        // The horizon at about 0.92 s, the first excitation at 1.5 s.
        let v = verdict_excited_at(1.0, 0.0, 10.0, 1500);
        assert_eq!(v.verdict, Outcome::Inconclusive, "{}", v.models[0].reason);
        assert_eq!(v.models[0].rule, Rule::Window);
        assert!(
            v.models[0].reason.contains("before the scenario's first excitation"),
            "{}",
            v.models[0].reason
        );
        // Excited at 0.5 s, the same window is judged (and passes).
        let v = verdict_excited_at(1.0, 0.0, 10.0, 500);
        assert_eq!(v.verdict, Outcome::Pass, "{}", v.models[0].reason);
    }

    /// Regression (issue 18): a column far outside its band whose order is
    /// off was reported INCONCLUSIVE ("not asymptotic"). Beyond ten times
    /// every level-to-level difference it FAILs by the band.
    #[test]
    fn a_column_clearly_outside_its_band_fails_even_when_its_order_is_off() {
        // Order 0.5: the level differences 3 sqrt(h) t ~ 0.06 at the end;
        // a slip of 1 t is 20 times the largest of them.
        let v = verdict_of(0.5, 1.0, 0.0);
        assert_eq!(v.verdict, Outcome::Fail, "{}", v.models[0].reason);
        assert_eq!(v.models[0].rule, Rule::Band);
        assert!(v.models[0].reason.contains("exceeds its band"), "{}", v.models[0].reason);
        // A slip of the differences' own size stays INCONCLUSIVE: the
        // evidence is not enough.
        let v = verdict_of(0.5, 1e-2, 0.0);
        assert_eq!(v.verdict, Outcome::Inconclusive, "{}", v.models[0].reason);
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
        let inputs = synthetic_inputs(&reference, &twin, (-1e9, 1e9), 0);
        let judged = |engine_twin: &Trajectory| {
            let seq = sequence(ModelKind::Compound, h, &runs, Some(engine_twin));
            judge(&inputs, &[seq])
        };
        let same = traj(move |t| {
            engine(h, 1.0, 0.0).samples[(t / TS).round() as usize].x + TWIN_PERTURBATION * (10.0 * t).exp()
        });
        let v = judged(&same);
        assert_eq!(v.models[0].outcome, Outcome::Pass, "{}", v.models[0].reason);
        let exploding = traj(move |t| {
            engine(h, 1.0, 0.0).samples[(t / TS).round() as usize].x + TWIN_PERTURBATION * (30.0 * t).exp()
        });
        let v = judged(&exploding);
        assert_eq!(v.models[0].outcome, Outcome::Fail, "{}", v.models[0].reason);
        assert_eq!(v.models[0].rule, Rule::Flows);
        assert!(v.models[0].reason.contains("the flows differ"), "{}", v.models[0].reason);
    }

    #[test]
    fn an_empty_window_is_inconclusive_not_a_pass() {
        // Perturbations amplified 1e4 times within the first tick.
        let v = verdict_of(1.0, 0.0, 1e5);
        assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.window_reason);
        assert!(v.models[0].reason.contains("nothing to judge"), "{}", v.models[0].reason);
    }

    #[test]
    fn perturbations_that_grow_past_the_limit_set_the_horizon() {
        // e-folding in 0.1 s: amplified 1e4 times after ln(1e4) / 10 = 0.92 s.
        let v = verdict_of(1.0, 0.0, 10.0);
        let h = v.horizon_s.expect("a horizon");
        assert!((h - MAX_AMPLIFICATION.ln() / 10.0).abs() < 2.0 * TS, "horizon {h}");
        assert!(
            v.judged_until_s < h && v.window_reason.as_deref().is_some_and(|r| r.contains("chaotic after"))
        );
    }

    /// Limits of the clamp tests, V.
    const LIMITS: (f64, f64) = (0.0, 10.0);
    /// Where the clamp tests put their clamp decision.
    const CLAMP_TICK: usize = 1200;

    /// `t` with motor 1's commands: 5 V throughout except at
    /// [`CLAMP_TICK`], where the mixer asks for `unclamped`.
    fn with_command(mut t: Trajectory, unclamped: f64) -> Trajectory {
        for c in &mut t.commands {
            *c = Command { volts: [5.0; 4], unclamped: [5.0; 4] };
        }
        let c = &mut t.commands[CLAMP_TICK];
        c.unclamped[0] = unclamped;
        c.volts[0] = unclamped.clamp(LIMITS.0, LIMITS.1);
        t
    }

    /// The verdict of two engine models, the second always correct, the
    /// first's levels asking motor 1 for `levels` at [`CLAMP_TICK`] and
    /// stopping after `stop` samples (`None`: they run to the end), the
    /// reference for `reference`.
    fn verdict_with_clamps(reference_u: f64, levels: [f64; 3], stop: Option<usize>) -> Verdict {
        verdict_of_pair(reference_u, levels, &|_| 0.0, stop, Limits::default())
    }

    /// [`verdict_with_clamps`], the first model's levels also moved off
    /// the reference by an h-independent `offset(t)`, under the
    /// divergence `limits`.
    fn verdict_of_pair(
        reference_u: f64,
        levels: [f64; 3],
        offset: &dyn Fn(f64) -> f64,
        stop: Option<usize>,
        limits: Limits,
    ) -> Verdict {
        let reference = with_command(traj(exact), reference_u);
        let twin = with_command(traj(move |t| exact(t) + TWIN_PERTURBATION * t), reference_u);
        let h = 1e-4;
        let runs = |us: [f64; 3], offset: &dyn Fn(f64) -> f64, stop: Option<usize>| -> Vec<Trajectory> {
            (0..3)
                .map(|i| {
                    let mut r = with_command(engine_with(h / f64::from(1u32 << i), 1.0, offset), us[i]);
                    if let Some(n) = stop {
                        r.samples.truncate(n);
                        r.commands.truncate(n);
                    }
                    r
                })
                .collect()
        };
        let (first, second) = (runs(levels, offset, stop), runs([reference_u; 3], &|_| 0.0, None));
        let inputs = Inputs { limits, ..synthetic_inputs(&reference, &twin, LIMITS, 0) };
        judge(
            &inputs,
            &[sequence(ModelKind::Compound, h, &first, None), sequence(ModelKind::Welded, h, &second, None)],
        )
    }

    /// A clamp decision that differs between the levels, with the
    /// reference's unclamped command within the levels' spread of the
    /// limit: a tie, judged across (the window stays whole, the thrust
    /// column is not judged at the tie's tick, each band is widened by what
    /// the tie can inject); both models PASS over the whole run, and the
    /// verdict names the tie.
    #[test]
    fn a_clamp_tie_is_judged_across() {
        // The reference asks for 9.9999 V (1e-4 V under the limit); the
        // engine's levels for 10.0008, 10.0004, 10.0002: spread 6e-4 V,
        // margin 1.2e-3 V.
        let v = verdict_with_clamps(9.9999, [10.0008, 10.0004, 10.0002], None);
        assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models);
        assert_eq!(v.window, WindowCut::Full);
        assert_eq!(v.judged_until_s, TICKS as f64 * TS);
        let tie = v.first_clamp_tie.expect("a tie");
        assert_eq!((tie.motor, v.clamp_ties), (1, 1));
        assert!(tie.t == CLAMP_TICK as f64 * TS && tie.distance < tie.margin, "{tie:?}");
        // The allowance: (2 x 2e-4 + 4e-4) V x VOLT_EFFECT, amplified, from
        // the tie on; none before it.
        let first = &v.models[0];
        let w = first.channels.iter().find(|c| c.channel == Channel::W).unwrap();
        // |R - y| is largest at the end, after the tie; w's scale is 1.
        let expected = clamp_tie_allowance(4e-4, 2e-4, VOLT_EFFECT) * v.amplification.max(1.0);
        assert!((w.tie_allowance - expected).abs() <= TIE_ROUNDING * expected, "{w:?}: {expected}");
        assert!(words::clamp_ties(v.clamp_ties, &tie).contains("judged across 1 clamp tie"));
    }

    /// [`verdict_with_clamps`]'s tie, with the first model's levels
    /// moved off the reference by an h-independent `slip * (t - t_tie)`
    /// from the tie on: what a slip the tie's allowance may cover looks
    /// like.
    fn verdict_across_a_tie_with_slip(slip: f64) -> Verdict {
        let t_tie = CLAMP_TICK as f64 * TS;
        verdict_across_a_tie(move |t| slip * (t - t_tie).max(0.0))
    }

    /// [`verdict_with_clamps`]'s tie, with the first model's levels moved
    /// off the reference by an h-independent `offset(t)`.
    fn verdict_across_a_tie(offset: impl Fn(f64) -> f64) -> Verdict {
        verdict_of_pair(9.9999, [10.0008, 10.0004, 10.0002], &offset, None, Limits::default())
    }

    /// The campaign's misses (docs/scale-out.md): a slip after a tie that
    /// leaves the convergence band but stays inside the tie's allowance is
    /// not a PASS the allowance can buy but INCONCLUSIVE by the `ties`
    /// rule, naming the column, its convergence band and the allowance; a
    /// slip beyond the widened band still FAILs by the band, and one
    /// within the convergence band still PASSes. The other model, correct,
    /// PASSes throughout.
    #[test]
    fn a_pass_the_ties_allowance_would_buy_is_inconclusive() {
        // The allowance in w: (2 x 2e-4 + 4e-4) V x 1e-2 = 8e-6 (amplified
        // ~2x); its convergence band is under 1e-6 (40 h^2 t^2 terms).
        let small = verdict_across_a_tie_with_slip(1e-9);
        assert_eq!(small.models[0].outcome, Outcome::Pass, "{}", small.models[0].reason);
        let covered = verdict_across_a_tie_with_slip(1e-5);
        let m = &covered.models[0];
        assert_eq!((m.outcome, m.rule), (Outcome::Inconclusive, Rule::Ties), "{}", m.reason);
        let Finding::LeansOnTies { extrapolated, base, allowance, t, .. } = m.finding else {
            panic!("{:?}", m.finding)
        };
        assert!(
            extrapolated > (1.0 + MAX_TIE_LEAN) * base && extrapolated <= base + allowance,
            "{:?}",
            m.finding
        );
        assert!(t > CLAMP_TICK as f64 * TS, "after the tie: {t}");
        assert!(m.reason.contains("the ties, not convergence"), "{}", m.reason);
        assert_eq!(covered.models[1].outcome, Outcome::Pass, "{}", covered.models[1].reason);
        let beyond = verdict_across_a_tie_with_slip(1e-3);
        assert_eq!((beyond.models[0].outcome, beyond.models[0].rule), (Outcome::Fail, Rule::Band));
    }

    /// A slip that leaves the convergence band before a tie and comes
    /// back, then a larger difference after the tie that the allowance
    /// covers: the FAIL is reported where the column is farthest outside
    /// its band (before the tie, above 1x), not where |R - y| is largest
    /// (after it, inside the widened band). Before, the report named the
    /// later tick and a band larger than the difference: "exceeds its band
    /// (0.0x)" (campaign case 224, seed 2026, welded p).
    #[test]
    fn a_fail_is_reported_where_the_column_is_outside_its_band() {
        let t_tie = CLAMP_TICK as f64 * TS;
        let v = verdict_across_a_tie(move |t| {
            let bump = if (0.5..0.6).contains(&t) { 5e-6 } else { 0.0 };
            bump + 1e-5 * (t - t_tie).max(0.0)
        });
        let m = &v.models[0];
        assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{}", m.reason);
        let Finding::OutsideBand { extrapolated, t, band, .. } = m.finding else { panic!("{:?}", m.finding) };
        assert!((0.5..0.6).contains(&t) && extrapolated > band, "{:?}", m.finding);
        let worst = m.channels.iter().find(|c| c.outcome == Outcome::Fail).unwrap();
        assert!(worst.ratio() > 1.0 && worst.tie_allowance == 0.0, "{worst:?}");
    }

    /// A clamp decision only one model makes, with the reference's
    /// command far from the limit: a FAIL of that model by the clamp rule,
    /// naming the motor, the time and the margin; the window is not cut,
    /// and the other model PASSes over the whole run.
    #[test]
    fn a_clamp_decision_only_one_model_makes_fails_that_model() {
        let v = verdict_with_clamps(9.0, [10.3, 10.3, 10.3], None);
        assert_eq!(v.window, WindowCut::Full);
        let (first, second) = (&v.models[0], &v.models[1]);
        assert_eq!((first.outcome, first.rule), (Outcome::Fail, Rule::Clamp), "{}", first.reason);
        assert!(first.reason.contains("motor 1") && first.reason.contains("t = 1.200 s"), "{}", first.reason);
        assert!(first.reason.contains("tie margin"), "{}", first.reason);
        assert_eq!(second.outcome, Outcome::Pass, "{}", second.reason);
    }

    /// One model's runs stop (leave the divergence limits) where the
    /// reference's do not: a FAIL of that model by the divergence rule; the
    /// window is the whole run for the other.
    #[test]
    fn a_run_that_diverges_alone_fails_its_model() {
        let v = verdict_with_clamps(5.0, [5.0; 3], Some(1500));
        assert_eq!(v.window, WindowCut::Full);
        let (first, second) = (&v.models[0], &v.models[1]);
        assert_eq!((first.outcome, first.rule), (Outcome::Fail, Rule::Divergence), "{}", first.reason);
        assert!(first.reason.contains("t = 1.500 s"), "{}", first.reason);
        assert_eq!(second.outcome, Outcome::Pass, "{}", second.reason);
        assert_eq!(v.judged_until_s, TICKS as f64 * TS);
    }

    /// Campaign case 290 (seed 2026): an engine model's runs leave the
    /// divergence limits at a tick where the reference, still inside, is
    /// within the levels' spread of a limit: a limit tie, which cuts the
    /// window for every model (judged up to the tick before), not a FAIL
    /// by the divergence rule; with the limit farther than the spread
    /// ([`a_run_that_diverges_alone_fails_its_model`]) it stays a FAIL.
    #[test]
    fn runs_that_leave_the_limits_where_the_reference_nearly_does_are_a_tie() {
        let stop = 1500;
        let h = 1e-4;
        // The tilt limit `margin` above the reference's |roll| at the tick
        // the first model's runs stop (every channel of `traj` is `exact`).
        let verdict = |margin: f64| {
            let max_tilt = exact(stop as f64 * TS).abs() + margin;
            verdict_of_pair(5.0, [5.0; 3], &|_| 0.0, Some(stop), Limits { max_tilt, ..Limits::default() })
        };
        // The levels' spread in roll there: 3 (h - h/4) t = 3.4e-4 rad.
        let spread = 3.0 * (h - h / 4.0) * stop as f64 * TS;
        let tie = verdict(spread);
        assert_eq!(tie.window, WindowCut::LimitTie { t: stop as f64 * TS });
        assert_eq!(tie.judged_until_s, (stop - 1) as f64 * TS);
        assert_eq!(
            tie.verdict,
            Outcome::Pass,
            "{:?}",
            tie.models.iter().map(|m| &m.reason).collect::<Vec<_>>()
        );
        assert!(words::window(&tie.window).is_some_and(|w| w.contains("limit tie")));
        let apart = verdict(10.0 * CLAMP_TIE_SAFETY * spread);
        assert_eq!(apart.window, WindowCut::Full);
        assert_eq!((apart.models[0].outcome, apart.models[0].rule), (Outcome::Fail, Rule::Divergence));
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
        let inputs = synthetic_inputs(&reference, &twin, (-1e9, 1e9), 0);
        let seq = sequence(ModelKind::Compound, h, &runs, None);
        let v = judge(&inputs, &[seq]);
        assert_eq!(v.window.cause(), "reference-divergence");
        assert_eq!(
            (v.verdict, v.models[0].rule),
            (Outcome::Inconclusive, Rule::Window),
            "{}",
            v.models[0].reason
        );
        assert!(v.models[0].reason.contains("too little to judge"), "{}", v.models[0].reason);
    }
}
