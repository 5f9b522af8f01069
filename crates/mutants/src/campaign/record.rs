use super::*;

/// One engine model's part of a verdict, as a campaign keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelJudged {
    /// The engine model.
    pub model: ModelKind,
    /// `PASS`, `FAIL`, `INCONCLUSIVE`.
    pub outcome: String,
    /// The rule that decided it.
    pub rule: String,
    /// The largest `extrapolated / band` of its columns.
    pub worst_ratio: f64,
    /// The engine steps judged (3, or 4 after a refinement).
    pub levels: usize,
}

/// A verdict, as a campaign keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    /// `PASS`, `FAIL`, `INCONCLUSIVE`.
    pub outcome: String,
    /// The rule of the first model whose outcome is the verdict's.
    pub rule: String,
    /// The end of the judged window, s.
    pub judged_until_s: f64,
    /// Why it ends there (`full`, `horizon`, `reference-divergence`).
    pub window: String,
    /// Ticks of the window at which the pilot held a motor at a voltage
    /// limit.
    pub clamped_ticks: usize,
    /// Each engine model.
    pub models: Vec<ModelJudged>,
}

fn worst_ratio(m: &ModelVerdict) -> f64 {
    m.channels.iter().map(|c| c.ratio()).filter(|r| r.is_finite()).fold(0.0, f64::max)
}

impl Judged {
    pub(super) fn of(v: &Verdict) -> Self {
        let deciding = v.models.iter().find(|m| m.outcome == v.verdict);
        Self {
            outcome: v.verdict.label().into(),
            rule: deciding.map_or("", |m| m.rule.name()).into(),
            judged_until_s: v.judged_until_s,
            window: v.window.cause().into(),
            clamped_ticks: v.clamped_ticks,
            models: v
                .models
                .iter()
                .map(|m| ModelJudged {
                    model: m.model,
                    outcome: m.outcome.label().into(),
                    rule: m.rule.name().into(),
                    worst_ratio: worst_ratio(m),
                    levels: m.engine_dt.len(),
                })
                .collect(),
        }
    }

    /// The engine model `model`'s own part of the verdict, if it was judged.
    pub fn own(&self, model: ModelKind) -> Option<&ModelJudged> {
        self.models.iter().find(|m| m.model == model)
    }

    /// The outcome that counts for a slip in `model`: an engine model's own
    /// outcome, whatever the other models do; for the reference, which
    /// every engine model is judged against, the verdict's (its slip is
    /// caught when any engine model FAILs it).
    pub fn own_outcome(&self, model: ModelKind) -> &str {
        self.own(model).map_or(self.outcome.as_str(), |m| m.outcome.as_str())
    }

    /// The largest ratio over `models` (all when `None`).
    pub fn worst_ratio(&self, model: Option<ModelKind>) -> f64 {
        self.models
            .iter()
            .filter(|m| model.is_none_or(|k| m.model == k))
            .map(|m| m.worst_ratio)
            .fold(0.0, f64::max)
    }
}

/// An outside engine a case was judged without: it cannot fly the case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeftOut {
    /// The engine.
    pub model: ModelKind,
    /// Its refusal: the features it lacks.
    pub why: String,
}

/// What a case found: both verdicts, or why the case is not a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Found {
    /// The correct models' verdict and the slipped one's.
    Judged {
        /// The slip.
        slip: SlipRecord,
        /// With the models as they are.
        correct: Box<Judged>,
        /// With the slip.
        slipped: Box<Judged>,
        /// The engines that cannot fly the case, left out of both verdicts.
        left_out: Vec<LeftOut>,
    },
    /// The drawn numbers make no valid scenario (the message).
    Invalid(String),
    /// No engine model flown can fly the case (their refusals).
    Refused(String),
    /// An outside engine failed on the case (its one line: crash, timeout,
    /// malformed frame); no verdict is given on runs cut short so.
    EngineFailed(String),
    /// quadcog panicked on the case (a defect: the message); the campaign
    /// goes on with the next case.
    Crashed(String),
}

/// A slip, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlipRecord {
    /// The model.
    pub model: ModelKind,
    /// The vehicle path.
    pub path: String,
    /// The factor.
    pub factor: f64,
}

impl SlipRecord {
    /// As `--slip` takes it.
    pub fn slip(&self) -> Slip {
        Slip { model: self.model, path: self.path.clone(), factor: self.factor }
    }
}

/// One case of a campaign and what it found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The case.
    pub case: Case,
    /// What it found.
    pub found: Found,
}

/// A record read back names its models; the registry that reads it places
/// them: the case's slipped model, and every model of what it found.
impl Place for Record {
    fn place(&mut self, registry: &Registry) -> Result<(), String> {
        self.case.slip_model.place(registry)?;
        if let Found::Judged { slip, correct, slipped, left_out } = &mut self.found {
            slip.model.place(registry)?;
            for judged in [correct, slipped] {
                judged.models.iter_mut().try_for_each(|m| m.model.place(registry))?;
            }
            left_out.iter_mut().try_for_each(|l| l.model.place(registry))?;
        }
        Ok(())
    }
}
