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
/// (`quadcog_flights::Flights::refined_verdict`). The reference's error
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
