use super::*;

/// Settling band of the altitude step: 2 % of its height.
pub const SETTLING_BAND: f64 = 0.02;

/// z must stay inside the band for at least this long at the end of a run
/// for the run to count as settled, s.
pub const SETTLING_HOLD: f64 = 5.0;

/// Window at the end of a run over which the steady state is measured, s:
/// two periods of the lightly damped altitude loop (about 4.9 s).
pub const STEADY_WINDOW: f64 = 10.0;

/// Window from a doublet's start over which its error RMS is taken, s (the
/// doublet's two halves and the recovery after it).
pub const DOUBLET_RMS_WINDOW: f64 = 4.0;

/// Window just before a doublet over which its bias is averaged, s.
pub const BIAS_WINDOW: f64 = 0.1;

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

/// One of the three attitude axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Roll, phi.
    Roll,
    /// Pitch, theta.
    Pitch,
    /// Yaw, psi (errors wrapped to (-pi, pi]).
    Yaw,
}

impl Axis {
    /// Every axis.
    pub const ALL: [Axis; 3] = [Axis::Roll, Axis::Pitch, Axis::Yaw];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
            Axis::Yaw => "yaw",
        }
    }

    /// The trajectory channel of the axis's angle.
    pub(super) fn channel(self) -> Channel {
        match self {
            Axis::Roll => Channel::Phi,
            Axis::Pitch => Channel::Theta,
            Axis::Yaw => Channel::Psi,
        }
    }

    pub(super) fn angle(self, s: &Sample) -> f64 {
        match self {
            Axis::Roll => s.phi,
            Axis::Pitch => s.theta,
            Axis::Yaw => s.psi,
        }
    }

    pub(super) fn signal(self, scenario: &Scenario) -> &quadcog_controller::Signal {
        let sched = scenario.schedule();
        match self {
            Axis::Roll => &sched.phi,
            Axis::Pitch => &sched.theta,
            Axis::Yaw => &sched.psi,
        }
    }
}

/// How one doublet was tracked. Overshoots are fractions of the doublet's
/// amplitude `A`; the first half is the one commanded to `+A` (for a
/// negative amplitude, the signs swap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubletMetrics {
    /// The axis.
    pub axis: Axis,
    /// Start of the doublet, s.
    pub start: f64,
    /// Commanded amplitude `A`, rad.
    pub amplitude: f64,
    /// `max over the first half of (angle - base) / A - 1`, `base` the
    /// reference just before the doublet.
    pub first_half_overshoot: f64,
    /// The mirror on the second half: `max of -(angle - base) / A - 1`.
    pub second_half_overshoot: f64,
    /// `(max on the first half - min on the second) / (2 A) - 1`: free of
    /// any bias the doublet rides on.
    pub swing_overshoot: f64,
    /// RMS of the error about [`Self::bias`] from the start to
    /// [`DOUBLET_RMS_WINDOW`] after it, rad: the doublet response without
    /// the static deflection it rides on.
    pub error_rms: f64,
    /// Mean error `angle - reference` over [`BIAS_WINDOW`] before the start,
    /// rad.
    pub bias: f64,
}

impl DoubletMetrics {
    /// The smallest fraction of the amplitude reached, with the right sign,
    /// in either half.
    pub fn reached(&self) -> f64 {
        1.0 + self.first_half_overshoot.min(self.second_half_overshoot)
    }
}

/// The altitude step and the steady state of the altitude error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeMetrics {
    /// Peak of z above the step target, as a fraction of the step.
    pub overshoot: f64,
    /// Time after which z stays inside the 2 % band around the target, s;
    /// `None` unless it then stays inside for at least [`SETTLING_HOLD`]
    /// until the end of the run.
    pub settling_time: Option<f64>,
    /// `z - z_ref` at the tick before the step, m: negative when the
    /// vehicle has sagged below its reference (a payload the controller
    /// does not know).
    pub sag: f64,
    /// Signed mean of `z - z_ref` over the last [`STEADY_WINDOW`], m: an
    /// offset.
    pub steady_mean: f64,
    /// Peak-to-peak of `z - z_ref` over the same window, m: an oscillation.
    pub steady_peak_to_peak: f64,
}

/// What the paper's claims are about, measured on one run.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimMetrics {
    /// The altitude step and steady state.
    pub altitude: AltitudeMetrics,
    /// Every doublet of the references, roll, pitch and yaw in turn, each
    /// axis's in start order.
    pub doublets: Vec<DoubletMetrics>,
    /// Largest |theta| before the first doublet, rad: the pitch transient
    /// of the payload's static moment.
    pub pitch_initial_peak: f64,
    /// Signed mean attitude error over the last [`STEADY_WINDOW`], roll,
    /// pitch, yaw, rad.
    pub steady_attitude: [f64; 3],
}

/// Mean of `f(k)` for `k` in `range` (0 for an empty range).
fn mean(range: std::ops::Range<usize>, f: impl Fn(usize) -> f64) -> f64 {
    let n = range.len();
    if n == 0 { 0.0 } else { range.map(f).sum::<f64>() / n as f64 }
}

impl ClaimMetrics {
    /// Metrics of `run` under `scenario`'s references.
    pub fn of(run: &Trajectory, scenario: &Scenario) -> Self {
        let ts = scenario.ts();
        let s = &run.samples;
        let n = s.len();
        let sched = scenario.schedule();
        let mut step = AltitudeStep::new(scenario);
        for (k, x) in s.iter().enumerate() {
            step.observe(k as u64, x.z);
        }
        let z_error = |k: usize| s[k].z - sched.z.at(k as u64);
        let sag =
            step.step_tick.checked_sub(1).filter(|&k| (k as usize) < n).map_or(0.0, |k| z_error(k as usize));
        let window = ((STEADY_WINDOW / ts).round() as usize).min(n);
        let tail = n - window;
        let (lo, hi) = (tail..n)
            .map(z_error)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| (lo.min(e), hi.max(e)));
        let altitude = AltitudeMetrics {
            overshoot: step.overshoot(),
            settling_time: step.settling_time(),
            sag,
            steady_mean: mean(tail..n, z_error),
            steady_peak_to_peak: if window > 0 { hi - lo } else { 0.0 },
        };
        let error = |axis: Axis, k: usize| wrap_angle(axis.angle(&s[k]) - axis.signal(scenario).at(k as u64));
        let mut doublets = Vec::new();
        for axis in Axis::ALL {
            let mut starts: Vec<(u64, u64, f64)> = axis
                .signal(scenario)
                .segments
                .iter()
                .filter_map(|seg| match *seg {
                    Segment::Doublet { start, width, amplitude } => Some((start, width, amplitude)),
                    _ => None,
                })
                .collect();
            starts.sort_by_key(|d| d.0);
            for (start, width, amplitude) in starts {
                let (a, w) = (start as usize, width as usize);
                if a == 0 || a + 2 * w > n || amplitude == 0.0 {
                    continue;
                }
                let sign = amplitude.signum();
                let size = amplitude.abs();
                let base = axis.signal(scenario).at(start - 1);
                // The response about the base, wrapped like the error.
                let response =
                    |k: usize| sign * (error(axis, k) + axis.signal(scenario).at(k as u64) - base) / size;
                let first = (a..a + w).map(response).fold(f64::NEG_INFINITY, f64::max);
                let second = (a + w..a + 2 * w).map(|k| -response(k)).fold(f64::NEG_INFINITY, f64::max);
                let bias_ticks = ((BIAS_WINDOW / ts).round() as usize).clamp(1, a);
                let bias = mean(a - bias_ticks..a, |k| error(axis, k));
                let end = (a + (DOUBLET_RMS_WINDOW / ts).round() as usize).min(n);
                let error_rms = mean(a..end, |k| (error(axis, k) - bias).powi(2)).sqrt();
                doublets.push(DoubletMetrics {
                    axis,
                    start: start as f64 * ts,
                    amplitude,
                    first_half_overshoot: first - 1.0,
                    second_half_overshoot: second - 1.0,
                    swing_overshoot: (first + second) / 2.0 - 1.0,
                    error_rms,
                    bias,
                });
            }
        }
        let first_doublet =
            doublets.iter().map(|d| (d.start / ts).round() as usize).min().unwrap_or(n).min(n);
        let pitch_initial_peak = s[..first_doublet].iter().map(|x| x.theta.abs()).fold(0.0, f64::max);
        let steady_attitude = Axis::ALL.map(|axis| mean(tail..n, |k| error(axis, k)));
        Self { altitude, doublets, pitch_initial_peak, steady_attitude }
    }

    /// The doublet metrics of `axis`'s first doublet, if it has one.
    pub fn doublet(&self, axis: Axis) -> Option<&DoubletMetrics> {
        self.doublets.iter().find(|d| d.axis == axis)
    }

    /// Whether every metric of `other` (another model's run of the same
    /// scenario) lies within what the runs' channel differences allow:
    /// `d` holds the largest |difference| of z, phi, theta and psi between
    /// the two runs. Maxima, minima and means of a channel move by at most
    /// its difference; an error about a mean by twice that; fractions of a
    /// step or an amplitude by the difference over it. `slack` covers the
    /// rounding of the sums (relative). Returns the first metric outside
    /// its bound.
    pub fn agrees_with(&self, other: &Self, d: &ChannelDifferences, slack: f64) -> Result<(), String> {
        let check = |what: String, x: f64, y: f64, bound: f64| {
            let allowed = bound * (1.0 + slack) + slack * x.abs().max(y.abs());
            if (x - y).abs() <= allowed {
                Ok(())
            } else {
                Err(format!("{what}: {x} vs {y}, more than the {bound:.3e} the trajectories allow"))
            }
        };
        let (a, b) = (&self.altitude, &other.altitude);
        check("altitude overshoot".into(), a.overshoot, b.overshoot, d.z / d.step_height)?;
        check("sag".into(), a.sag, b.sag, d.z)?;
        check("steady z mean".into(), a.steady_mean, b.steady_mean, d.z)?;
        check("steady z peak-to-peak".into(), a.steady_peak_to_peak, b.steady_peak_to_peak, 2.0 * d.z)?;
        check("initial pitch peak".into(), self.pitch_initial_peak, other.pitch_initial_peak, d.angle[1])?;
        for (i, axis) in Axis::ALL.iter().enumerate() {
            let what = format!("steady {} bias", axis.name());
            check(what, self.steady_attitude[i], other.steady_attitude[i], d.angle[i])?;
        }
        if self.doublets.len() != other.doublets.len() {
            return Err("different doublets".into());
        }
        for (x, y) in self.doublets.iter().zip(&other.doublets) {
            let dd = d.angle[x.axis as usize];
            let size = x.amplitude.abs();
            let name = |m: &str| format!("{} doublet at {} s: {m}", x.axis.name(), x.start);
            check(name("first half"), x.first_half_overshoot, y.first_half_overshoot, dd / size)?;
            check(name("second half"), x.second_half_overshoot, y.second_half_overshoot, dd / size)?;
            check(name("swing"), x.swing_overshoot, y.swing_overshoot, dd / size)?;
            check(name("error RMS"), x.error_rms, y.error_rms, 2.0 * dd)?;
            check(name("bias"), x.bias, y.bias, dd)?;
        }
        Ok(())
    }
}

/// The largest differences between two runs of one scenario, per channel
/// the claim metrics read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelDifferences {
    /// Largest |difference| of z, m.
    pub z: f64,
    /// Largest |difference| of the horizontal position, m.
    pub xy: f64,
    /// Largest |difference| of phi, theta, psi (wrapped), rad.
    pub angle: [f64; 3],
    /// Height of the scenario's altitude step, m (what the overshoot is a
    /// fraction of).
    pub step_height: f64,
}

impl ChannelDifferences {
    /// Between `a` and `b`, runs of `scenario` (the one per-channel
    /// difference, [`channel_diffs`]).
    pub fn between(a: &Trajectory, b: &Trajectory, scenario: &Scenario) -> Self {
        let diffs = channel_diffs(b, a);
        let max = |c: Channel| diffs.iter().find(|d| d.channel == c).map_or(0.0, |d| d.max);
        Self {
            z: max(Channel::Z),
            xy: max(Channel::X).max(max(Channel::Y)),
            angle: Axis::ALL.map(|axis| max(axis.channel())),
            step_height: AltitudeStep::new(scenario).height,
        }
    }

    /// Largest attitude difference, rad.
    pub fn max_angle(&self) -> f64 {
        self.angle.into_iter().fold(0.0, f64::max)
    }
}

/// Static deflections a proportional-only loop would settle at under the
/// payload's moment about O (roll, pitch, rad) and weight (altitude, m).
/// In steady flight the vehicle's acceleration and gravity together act
/// along `-z_B` (the thrust balances them), so the payload's moment about
/// O is `m_o g (-l_y, l_x)` whatever the tilt, and the roll and pitch loops
/// hold it with `kp phi` and `kp theta`: `m_o g l_x / kp` in pitch. The
/// altitude loop holds the weight the controller does not compensate with
/// `kp dz`. The integrators remove all three; these say how much they had
/// to remove.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionalOnly {
    /// `m_o g |l_y| / kp_roll`, rad.
    pub roll: f64,
    /// `m_o g |l_x| / kp_pitch`, rad.
    pub pitch: f64,
    /// `(m - m_nom) g / kp_z`, m.
    pub altitude: f64,
}

impl ProportionalOnly {
    /// For `scenario`'s payload, gains and nominal mass.
    pub fn of(scenario: &Scenario) -> Self {
        let c = scenario.controller();
        let g = c.gravity();
        let (m, l) = scenario.payload().map_or((0.0, Default::default()), |p| (p.mass(), p.p_OL_B()));
        let unknown = scenario.vehicle().mass_properties().mass - c.nominal_mass();
        Self {
            roll: m * g * l.y.abs() / c.gains().roll.kp,
            pitch: m * g * l.x.abs() / c.gains().pitch.kp,
            altitude: unknown * g / c.gains().altitude.kp,
        }
    }
}
