use super::*;

/// The flows rule: wherever either flow's amplification first passes the
/// limit (whether or not that cuts the window), the reference's (`amp_eq`)
/// and the engine's own (from its twin) must agree there; a wrong model
/// whose own flow explodes would otherwise hide behind its horizon.
pub(super) fn flows_differ(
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
