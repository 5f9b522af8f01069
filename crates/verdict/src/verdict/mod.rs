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

mod band;
mod column;
mod expansion;
mod flows;
mod inputs;
mod model;
mod outcome;
mod policy;
mod window;

use band::band_and_divergence;
use column::{Column, Runs, finding_of, rounding};
use expansion::expansion_break;
use flows::flows_differ;
pub use inputs::{Inputs, Sequence};
use model::judge_model;
pub use outcome::{
    ChannelVerdict, ExpansionBreak, Finding, ModelVerdict, Outcome, Rule, Trace, Verdict, WindowCut,
};
pub use policy::{
    AMPLIFICATION_AGREEMENT, BREAK_SHARE, CLEARLY_OUTSIDE, DEFAULT_MAX_LEVELS, EXPANSION_SLACK,
    MAX_AMPLIFICATION, MIN_BREAK_AMPLIFICATION, MIN_JUDGED_TICKS, REFERENCE_ORDER, REFERENCE_SHARE,
    ROUNDING_COMBINATION, ROUNDING_PER_STEP, SAFETY_FACTOR, TWIN_PERTURBATION,
};
use window::{Window, amplification, scale, too_little, window};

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
mod tests;
