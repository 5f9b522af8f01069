use super::*;

/// The differences `x - y` of every judged column ([`Channel::JUDGED`])
/// at tick `k`: the attitude as the rotation from `y`'s to `x`'s in `y`'s
/// body frame, from the runs' own attitudes ([`Trajectory::attitude`]),
/// taken once; every other column as [`Channel::difference`] gives it.
fn differences(x: &Trajectory, y: &Trajectory, k: usize) -> [f64; 16] {
    let turn = rotation_between(&y.attitude(k), &x.attitude(k));
    std::array::from_fn(|i| match Channel::JUDGED[i] {
        Channel::Attitude(j) => turn[j],
        ch => ch.difference(&x.samples[k], &y.samples[k]),
    })
}

/// The flow's amplification of perturbations at each tick: the largest
/// twin difference over the judged columns, each relative to its scale and
/// to the perturbation, running maximum.
pub(super) fn amplification(
    reference: &Trajectory,
    twin: &Trajectory,
    scales: &[f64; 16],
    n: usize,
) -> Vec<f64> {
    let mut running = 0.0f64;
    let n = n.min(reference.samples.len()).min(twin.samples.len());
    (0..n)
        .map(|k| {
            let worst = differences(twin, reference, k)
                .iter()
                .zip(scales)
                .map(|(d, s)| d.abs() / s)
                .fold(0.0, f64::max);
            running = running.max(worst / TWIN_PERTURBATION);
            running
        })
        .collect()
}

/// The column's scale: its largest magnitude in the reference (for the
/// attitude, the largest angle of its rotation from level), at least one
/// unit (m, rad, m/s, rad/s, N) so that a column that stays near zero is
/// not judged against its own rounding.
pub(super) fn scale(reference: &Trajectory, channel: Channel, n: usize) -> f64 {
    let magnitude = |k: usize| match channel {
        Channel::Attitude(_) => reference.attitude(k).angle(),
        _ => reference.samples[k].get(channel).abs(),
    };
    (0..n.min(reference.samples.len())).map(magnitude).fold(1.0, f64::max)
}

/// The judged window: the reference's runs (the pilot's stop) or the
/// predictability horizon end it.
pub(super) struct Window {
    /// Samples judged.
    pub(super) n: usize,
    /// The predictability horizon, s.
    pub(super) horizon_s: Option<f64>,
    /// Why the window ends, if before the run.
    pub(super) cut: WindowCut,
}

pub(super) fn window(inputs: &Inputs<'_>, amp: &[f64]) -> Window {
    let full = inputs.ticks as usize + 1;
    let reference_len = [inputs.pilot, inputs.reference, inputs.reference_fine, inputs.twin]
        .iter()
        .map(|t| t.samples.len())
        .min()
        .unwrap_or(0)
        .min(full);
    let mut n = reference_len;
    let mut cut = if reference_len < full {
        WindowCut::ReferenceDivergence { t: reference_len as f64 * inputs.ts }
    } else {
        WindowCut::Full
    };
    let horizon = amp[..n.min(amp.len())].iter().position(|&a| a > MAX_AMPLIFICATION);
    let horizon_s = horizon.map(|k| k as f64 * inputs.ts);
    if let Some(k) = horizon
        && k < n
    {
        n = k;
        cut = WindowCut::Horizon { t: k as f64 * inputs.ts };
    }
    Window { n, horizon_s, cut }
}

/// The window rule: too little judged cannot pass. A window that ends at
/// the first tick (a horizon or an event at once) leaves only the initial
/// state, which every model shares; one that ends before anything happened
/// judged a vehicle at rest; one that ends within a few ticks of it judged
/// the engines' first steps only.
pub(super) fn too_little(inputs: &Inputs<'_>, n: usize) -> Option<Finding> {
    let last = n.saturating_sub(1) as u64;
    let excitation = inputs.excitation_tick as f64 * inputs.ts;
    let window_end = last as f64 * inputs.ts;
    if n <= 1 {
        Some(Finding::NothingToJudge)
    } else if last < inputs.excitation_tick {
        Some(Finding::BeforeExcitation { window_end, excitation })
    } else if last < inputs.excitation_tick + MIN_JUDGED_TICKS {
        Some(Finding::TooShort { window_end, excitation })
    } else {
        None
    }
}
