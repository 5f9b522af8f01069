use super::*;

/// Where the error expansion of `seq` breaks within the first `n` ticks:
/// with four levels or more, the first tick at which a column's estimate
/// `|R - R'|` from the finer three levels has not shrunk against the one
/// from the coarser three at the same tick by the expansion's next order
/// within [`EXPANSION_SLACK`]. A tick is tested where the coarser three
/// are themselves asymptotic by their observed order (where they are not,
/// the finer three are the first asymptotic levels and nothing finer tests
/// them), where one of its two estimates (the coarser's divided by the
/// factor expected) is above the floor, and where it is at least
/// [`BREAK_SHARE`] of the finer estimate's running maximum, the estimate
/// the band holds (a tick whose estimates are far below it is not where
/// the band is decided, and near their zero crossings their ratio means
/// nothing). `None` with three levels: nothing to test with.
pub(super) fn expansion_break(
    inputs: &Inputs<'_>,
    seq: &Sequence<'_>,
    n: usize,
    amp: &[f64],
    scales: &[f64; 16],
) -> Option<ExpansionBreak> {
    let levels = seq.runs.len();
    if levels < 4 {
        return None;
    }
    let (gain, accepted_order) = (richardson_gain(seq.order), order_band(seq.order));
    let next = seq.order + 1.0;
    let (expected, accepted) =
        (next.exp2(), ((next - EXPANSION_SLACK).exp2(), (next + EXPANSION_SLACK).exp2()));
    let [w, a, b, c] = [levels - 4, levels - 3, levels - 2, levels - 1].map(|i| seq.runs[i]);
    let n = [w, a, b, c].iter().map(|r| r.samples.len()).fold(n, usize::min);
    let (y, y_fine) = (inputs.reference, inputs.reference_fine);
    let coarser = Runs { a: w, b: a, c: b, coarse: w, y, y_fine };
    let finer = Runs { a, b, c, coarse: w, y, y_fine };
    // Per column, running maxima: the coarser three's level differences,
    // the finer three's estimate.
    let mut m = [[0.0f64; 3]; 16];
    for k in 0..n {
        let unit = rounding(seq, amp, k);
        for (i, (rc, rf)) in coarser.rows(k).iter().zip(finer.rows(k)).enumerate() {
            let acc = &mut m[i];
            acc[0] = acc[0].max(rc.ab.abs());
            acc[1] = acc[1].max(rc.bc.abs());
            let coarse = extrapolation_change(rc.ab, rc.bc, gain).abs();
            let fine = extrapolation_change(rf.ab, rf.bc, gain).abs();
            acc[2] = acc[2].max(fine);
            let floor = unit * scales[i];
            let asymptotic = acc[1] > floor && accepted_order.contains(&observed_order(acc[0], acc[1]));
            let size = fine.max(coarse / expected);
            let shrink = coarse / fine;
            if asymptotic
                && size > floor
                && size >= BREAK_SHARE * acc[2]
                && !(accepted.0..=accepted.1).contains(&shrink)
            {
                return Some(ExpansionBreak {
                    t: k as f64 * inputs.ts,
                    channel: Channel::JUDGED[i],
                    shrink,
                    accepted,
                    amplification: amp.get(k).copied().unwrap_or(0.0),
                });
            }
        }
    }
    None
}
