use super::*;

/// Judges one engine model on the first `n` ticks; `amp` is the flow's
/// amplification at each tick (running maximum).
pub(super) fn judge_model(
    inputs: &Inputs<'_>,
    seq: &Sequence<'_>,
    n: usize,
    amp: &[f64],
    scales: &[f64; 16],
) -> ModelVerdict {
    let levels = seq.runs.len();
    let (gain, accepted) = (richardson_gain(seq.order), order_band(seq.order));
    let (a, b, c) = (seq.runs[levels - 3], seq.runs[levels - 2], seq.runs[levels - 1]);
    let mut columns = [Column::default(); 16];
    let runs = Runs { a, b, c, coarse: seq.runs[0], y: inputs.reference, y_fine: inputs.reference_fine };
    let mut trace = Trace { band: Vec::with_capacity(n), ratio: Vec::with_capacity(n) };
    for k in 0..n {
        let unit = rounding(seq, amp, k);
        let amplification = amp.get(k).copied().unwrap_or(0.0);
        let mut bands = [0.0; 16];
        let mut worst = 0.0f64;
        for (((column, row), s), band) in columns.iter_mut().zip(runs.rows(k)).zip(scales).zip(&mut bands) {
            let (b, ratio) = column.add(&row, gain, unit * s, amplification);
            *band = b;
            worst = worst.max(ratio);
        }
        trace.band.push(bands);
        trace.ratio.push(worst);
    }
    let end = rounding(seq, amp, n.saturating_sub(1));
    let channels: Vec<ChannelVerdict> = columns
        .iter()
        .zip(&Channel::JUDGED)
        .zip(scales)
        .map(|((column, &ch), s)| column.verdict(ch, &accepted, end * s))
        .collect();
    let outcome = channels.iter().fold(Outcome::Pass, |o, c| o.worst(c.outcome));
    let finding = finding_of(&channels, &accepted, levels);
    ModelVerdict {
        model: seq.model,
        engine_dt: seq.engine_dt.clone(),
        rule: finding.rule(),
        judged_until_s: n.saturating_sub(1) as f64 * inputs.ts,
        breaks: None,
        trace,
        channels,
        outcome,
        finding,
    }
}

impl ModelVerdict {
    /// Sets the outcome and the finding (the rule follows).
    pub(super) fn set(&mut self, outcome: Outcome, finding: Finding) {
        self.outcome = outcome;
        self.rule = finding.rule();
        self.finding = finding;
    }
}
