//! The paper's claims (docs/model.md section 7) as metrics computed from a
//! trajectory ([`ClaimMetrics`]), the runs that measure them on the shipped
//! scenarios ([`ClaimsStudy`]) and the verdicts drawn from those metrics
//! ([`ClaimsStudy::verdicts`]).
//!
//! Every metric is a maximum, minimum, mean or RMS of one channel (or of its
//! error) over a window, so it moves by no more than the channel's largest
//! difference between two runs, times a known factor
//! ([`ClaimMetrics::agrees_with`]): that is how claim 1 is judged.
//!
//! `metrics.rs` computes the metrics of one trajectory, `study.rs` flies
//! the scenarios and draws the verdicts.

use std::sync::atomic::{AtomicUsize, Ordering};

use quadcog_controller::Segment;
use quadcog_harness::{Channel, RunError, Sample, Trajectory};
use quadcog_plant::{BodyState, wrap_angle};
use quadcog_registry::{ModelKind, Registry};
use quadcog_scenario::{NominalMass, Scenario};
use quadcog_verdict::channel_diffs;
use rayon::prelude::*;

mod metrics;
mod study;

pub use metrics::{
    AltitudeMetrics, AltitudeStep, Axis, BIAS_WINDOW, ChannelDifferences, ClaimMetrics, DOUBLET_RMS_WINDOW,
    DoubletMetrics, ProportionalOnly, SETTLING_BAND, SETTLING_HOLD, STEADY_WINDOW,
};

pub use study::{
    ClaimVerdict, ClaimsStudy, LONG_WINDOW, METRIC_ROUNDING, ModelClaims, PAPER_WINDOW, PAYLOAD_SERIES,
    REMOVED_FRACTION, SAME_RESPONSE_FRACTION, ScenarioClaims, TRACKING_REACHED,
};

#[cfg(test)]
mod tests;
