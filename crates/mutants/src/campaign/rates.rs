use quadcog_registry::ModelKind;
use quadcog_verdict::Outcome;

use super::{Found, Judged, Record};

/// The exact (Clopper-Pearson) two-sided confidence interval of a binomial
/// proportion: `k` events in `n` trials, at `confidence` (0.95): the `p`
/// at which `P(X >= k) = alpha / 2` and the one at which
/// `P(X <= k) = alpha / 2`, found by bisection on the binomial tails
/// (summed in logarithms; exact to the bisection's 1e-12). `(0, 1)` for
/// `n = 0`.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let tail = (1.0 - confidence) / 2.0;
    // P(X <= k) for X ~ Binomial(n, p).
    let cdf = |k: u64, p: f64| -> f64 {
        if p <= 0.0 {
            return 1.0;
        }
        if p >= 1.0 {
            return if k >= n { 1.0 } else { 0.0 };
        }
        let (lp, lq) = (p.ln(), (1.0 - p).ln());
        let mut log_choose = 0.0; // ln C(n, 0)
        let mut sum = 0.0;
        for i in 0..=k.min(n) {
            if i > 0 {
                log_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
            }
            sum += (log_choose + i as f64 * lp + (n - i) as f64 * lq).exp();
        }
        sum.min(1.0)
    };
    // The p in (0, 1) where `f`, monotone in p, crosses `target`.
    let bisect = |f: &dyn Fn(f64) -> f64, increasing: bool| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        while hi - lo > 1e-12 {
            let mid = 0.5 * (lo + hi);
            if (f(mid) < tail) == increasing {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    // Lower: P(X >= k) = 1 - P(X <= k - 1) grows with p.
    let lower = if k == 0 { 0.0 } else { bisect(&|p| 1.0 - cdf(k - 1, p), true) };
    // Upper: P(X <= k) falls with p.
    let upper = if k >= n { 1.0 } else { bisect(&|p| cdf(k, p), false) };
    (lower, upper)
}

/// The confidence of a campaign's bounds.
pub const CONFIDENCE: f64 = 0.95;

/// `k` of `n` decided verdicts, with its exact [`CONFIDENCE`] bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    /// The events (FAILs of correct models, PASSes of slipped ones).
    pub k: u64,
    /// The decided verdicts.
    pub n: u64,
    /// The lower bound.
    pub lo: f64,
    /// The upper bound.
    pub hi: f64,
}

impl Rate {
    /// The rate of `k` in `n`, none when nothing was decided.
    pub fn of(k: u64, n: u64) -> Option<Rate> {
        (n > 0).then(|| {
            let (lo, hi) = clopper_pearson(k, n, CONFIDENCE);
            Rate { k, n, lo, hi }
        })
    }

    /// `k / n`.
    pub fn value(&self) -> f64 {
        self.k as f64 / self.n as f64
    }
}

/// Counts of one kind of verdict.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// PASS.
    pub pass: u64,
    /// FAIL.
    pub fail: u64,
    /// INCONCLUSIVE.
    pub inconclusive: u64,
}

impl Counts {
    /// One more verdict of `outcome` (a label).
    pub fn add(&mut self, outcome: &str) {
        if outcome == Outcome::Pass.label() {
            self.pass += 1;
        } else if outcome == Outcome::Fail.label() {
            self.fail += 1;
        } else {
            self.inconclusive += 1;
        }
    }
    /// PASS and FAIL: the verdicts a rate counts.
    pub fn decided(&self) -> u64 {
        self.pass + self.fail
    }
    /// Every verdict counted.
    pub fn all(&self) -> u64 {
        self.decided() + self.inconclusive
    }
}

/// The correct verdicts of engine model `model` (every engine model when
/// `None`), one per case, each by its own outcome.
pub fn correct_counts(records: &[Record], model: Option<ModelKind>) -> Counts {
    let mut c = Counts::default();
    for r in records {
        if let Found::Judged { correct, .. } = &r.found {
            for m in correct.models.iter().filter(|m| model.is_none_or(|k| m.model == k)) {
                c.add(&m.outcome);
            }
        }
    }
    c
}

/// The slipped models' own verdicts ([`Judged::own_outcome`]), over the
/// cases slipped in `model` (every case when `None`).
pub fn slipped_counts(records: &[Record], model: Option<ModelKind>) -> Counts {
    let mut c = Counts::default();
    for r in records {
        if let Found::Judged { slip, slipped, .. } = &r.found
            && model.is_none_or(|m| slip.model == m)
        {
            c.add(slipped.own_outcome(slip.model));
        }
    }
    c
}

/// The worst ratio that decides a slipped case: the slipped engine model's
/// own, or for a slip of the reference the largest of the engine models'
/// (the one that catches it most clearly).
pub fn slipped_ratio(slipped: &Judged, model: ModelKind) -> f64 {
    slipped.own(model).map_or_else(|| slipped.worst_ratio(None), |m| m.worst_ratio)
}
