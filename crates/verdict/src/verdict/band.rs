use super::*;

/// The band and order rules on the judged window of `n` ticks, the
/// expansion's, and the divergence rule. Where the model's own expansion
/// breaks ([`expansion_break`]) the model is judged up to there: a column
/// outside its band before still FAILs, and so does one clearly outside
/// ([`CLEARLY_OUTSIDE`]) anywhere in the window; a break where the flow has
/// amplified less than [`MIN_BREAK_AMPLIFICATION`] is the engine's own and
/// cannot PASS. A judged run that ended inside the window went far past
/// the limits, so it is judged by the band up to there (a band failure
/// there is the first sign), else it FAILs by divergence.
pub(super) fn band_and_divergence(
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
