//! The paper's claims (REFERENCE.md section 7) as metrics computed from a
//! trajectory.

use quadcog_harness::{Sample, Scenario, Trajectory};

/// Settling band of the altitude step: 2 % of its height.
pub const SETTLING_BAND: f64 = 0.02;
/// z must stay inside the band for at least this long at the end of a run
/// for the run to count as settled, s.
pub const SETTLING_HOLD: f64 = 5.0;
/// Window at the end of a run over which steady-state errors are averaged, s.
pub const STEADY_WINDOW: f64 = 10.0;

/// The altitude step's overshoot and 2 % settling time, accumulated sample
/// by sample: shared by the claim metrics (from a trajectory) and the sweep
/// (on the fly).
#[derive(Debug, Clone, Copy)]
pub struct AltitudeStep {
    step_tick: u64,
    target: f64,
    height: f64,
    ts: f64,
    peak: f64,
    last_outside: Option<u64>,
    last_tick: u64,
}

impl AltitudeStep {
    /// For `scenario`'s altitude reference: the step is the first `Step`
    /// segment (tick 0 without one), its target the reference at the end.
    pub fn new(scenario: &Scenario) -> Self {
        let z = &scenario.schedule().z;
        let step_tick = z
            .segments
            .iter()
            .filter_map(|seg| match seg {
                quadcog_controller::Segment::Step { start, .. } => Some(*start),
                _ => None,
            })
            .min()
            .unwrap_or(0);
        let target = z.at(scenario.ticks());
        Self {
            step_tick,
            target,
            height: (target - z.at(0)).abs().max(1e-9),
            ts: scenario.ts(),
            peak: f64::MIN,
            last_outside: None,
            last_tick: 0,
        }
    }

    /// Takes the altitude `z` of tick `k` (ticks in increasing order).
    #[inline]
    pub fn observe(&mut self, k: u64, z: f64) {
        self.last_tick = k;
        if k >= self.step_tick {
            self.peak = self.peak.max(z);
            if (z - self.target).abs() > SETTLING_BAND * self.height {
                self.last_outside = Some(k);
            }
        }
    }

    /// Peak above the target as a fraction of the step.
    pub fn overshoot(&self) -> f64 {
        (self.peak - self.target) / self.height
    }

    /// Time after which z stays inside the band, if it then stays there for
    /// at least [`SETTLING_HOLD`] until the last observed tick.
    pub fn settling_time(&self) -> Option<f64> {
        let settled = self.last_outside.map_or(self.step_tick, |k| k + 1);
        let t = settled as f64 * self.ts;
        (self.last_tick as f64 * self.ts - t >= SETTLING_HOLD).then_some(t)
    }
}

/// What the paper's claims are about, measured on one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClaimMetrics {
    /// Peak of z above the 1 m step target, as a fraction of the step.
    pub altitude_overshoot: f64,
    /// Time after which z stays inside the 2 % band around the step target,
    /// s; `None` unless it then stays inside for at least [`SETTLING_HOLD`]
    /// until the end of the run.
    pub altitude_settling_time: Option<f64>,
    /// Largest |theta| before the first doublet (the payload's pitch
    /// transient), rad.
    pub pitch_initial_peak: f64,
    /// RMS of `theta - theta_ref` over the whole run, rad.
    pub pitch_rms_error: f64,
    /// Total variation of theta, `sum |theta_(k+1) - theta_k|`, rad: grows
    /// with every oscillation.
    pub pitch_total_variation: f64,
    /// Mean |z - z_ref| over the last [`STEADY_WINDOW`] seconds, m.
    pub steady_z: f64,
    /// Mean |angle - ref| over the last window, largest of the three, rad.
    pub steady_angle: f64,
    /// Worst doublet tracking: the smallest fraction of the commanded
    /// amplitude reached, with the right sign, in any half of any doublet.
    pub doublet_tracking: f64,
}

impl ClaimMetrics {
    /// Metrics of `run` under `scenario`'s references (the paper's step and
    /// doublets).
    pub fn of(run: &Trajectory, scenario: &Scenario) -> Self {
        let ts = scenario.ts();
        let s = &run.samples;
        let sched = &scenario.schedule();
        let mut step = AltitudeStep::new(scenario);
        for (k, x) in s.iter().enumerate() {
            step.observe(k as u64, x.z);
        }
        let (altitude_overshoot, altitude_settling_time) = (step.overshoot(), step.settling_time());
        let first_doublet = [&sched.phi, &sched.theta, &sched.psi]
            .iter()
            .flat_map(|sig| sig.segments.iter())
            .filter_map(|seg| match seg {
                quadcog_controller::Segment::Doublet { start, .. } => Some(*start as usize),
                _ => None,
            })
            .min()
            .unwrap_or(s.len());
        let pitch_initial_peak =
            s[..first_doublet.min(s.len())].iter().map(|x| x.theta.abs()).fold(0.0, f64::max);
        let pitch_rms_error =
            (s.iter().enumerate().map(|(k, x)| (x.theta - sched.theta.at(k as u64)).powi(2)).sum::<f64>()
                / s.len() as f64)
                .sqrt();
        let pitch_total_variation = s.windows(2).map(|w| (w[1].theta - w[0].theta).abs()).sum();
        let window = ((STEADY_WINDOW / ts) as usize).min(s.len());
        let tail = s.len() - window;
        let mean = |f: &dyn Fn(usize) -> f64| (tail..s.len()).map(f).sum::<f64>() / window.max(1) as f64;
        let steady_z = mean(&|k| (s[k].z - sched.z.at(k as u64)).abs());
        let steady_angle = [
            mean(&|k| (s[k].phi - sched.phi.at(k as u64)).abs()),
            mean(&|k| (s[k].theta - sched.theta.at(k as u64)).abs()),
            mean(&|k| (s[k].psi - sched.psi.at(k as u64)).abs()),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        let mut doublet_tracking = f64::INFINITY;
        for (signal, angle) in [
            (&sched.phi, (|x: &Sample| x.phi) as fn(&Sample) -> f64),
            (&sched.theta, |x: &Sample| x.theta),
            (&sched.psi, |x: &Sample| x.psi),
        ] {
            for seg in &signal.segments {
                if let quadcog_controller::Segment::Doublet { start, width, amplitude } = *seg {
                    for (half, sign) in [(start, 1.0), (start + width, -1.0)] {
                        let (a, b) = (half as usize, ((half + width) as usize).min(s.len()));
                        if a >= b {
                            continue;
                        }
                        let reached = s[a..b].iter().map(|x| sign * angle(x)).fold(f64::MIN, f64::max);
                        doublet_tracking = doublet_tracking.min(reached / amplitude.abs());
                    }
                }
            }
        }
        Self {
            altitude_overshoot,
            altitude_settling_time,
            pitch_initial_peak,
            pitch_rms_error,
            pitch_total_variation,
            steady_z,
            steady_angle,
            doublet_tracking: if doublet_tracking.is_finite() { doublet_tracking } else { 0.0 },
        }
    }
}
