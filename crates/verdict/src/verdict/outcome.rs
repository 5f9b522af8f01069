use super::*;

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
    /// knows the runs (`quadcog_flights::judge_lookup`).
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
