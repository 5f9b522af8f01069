//! The verdict of quadcog: is each engine model the reference's dynamics,
//! and how sure is that? It judges data and flies nothing: one scenario's
//! runs, flown by `quadcog-flights`, are compared channel by channel
//! ([`channel_diffs`], [`Summary`]) and judged on each engine's
//! convergence sequence by Richardson extrapolation inside an
//! error-controlled band ([`judge`]). Everything returns data
//! ([`Verdict`], [`Finding`], [`WindowCut`]); `quadcog-report` words and
//! draws it.
//!
//! One concept a file: `convergence.rs` the comparison vocabulary (the
//! ladder, observed orders, Richardson), `compare.rs` the channel
//! differences and the three-step convergence table, `verdict/` the rules
//! (one a file: `band.rs`, `expansion.rs`, `flows.rs`, the window's in
//! `window.rs`; `column.rs` the per-column accumulator, `model.rs` one
//! model's verdict, `outcome.rs` what a verdict says, `policy.rs` the
//! numbers the rules use, `mod.rs` the front door `judge`).
#![allow(non_snake_case)]

mod compare;
mod convergence;
mod verdict;

pub use compare::{ChannelDiff, Convergence, RICHARDSON_GAIN, Summary, channel_diffs};
pub use convergence::{
    LADDER, ORDER_BAND, ORDER_SLACK, extrapolation_change, ladder, observed_order, order_band, richardson,
    richardson_attitude, richardson_gain, richardson_minus, richardson_minus_of_order, richardson_of_order,
    richardson_sample,
};
pub use verdict::{
    AMPLIFICATION_AGREEMENT, BREAK_SHARE, CLEARLY_OUTSIDE, ChannelVerdict, DEFAULT_MAX_LEVELS,
    EXPANSION_SLACK, ExpansionBreak, Finding, Inputs, MAX_AMPLIFICATION, MIN_BREAK_AMPLIFICATION,
    MIN_JUDGED_TICKS, ModelVerdict, Outcome, REFERENCE_ORDER, REFERENCE_SHARE, ROUNDING_COMBINATION,
    ROUNDING_PER_STEP, Rule, SAFETY_FACTOR, Sequence, TWIN_PERTURBATION, Trace, Verdict, WindowCut, judge,
};
