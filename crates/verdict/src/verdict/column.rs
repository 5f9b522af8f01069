use super::*;

/// Where `|R - y|` is farthest outside (or nearest to) its band, with the
/// band's parts there.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Worst {
    pub(super) ratio: f64,
    pub(super) extrapolated: f64,
    pub(super) t: f64,
    pub(super) band: f64,
    pub(super) estimate: f64,
    pub(super) reference_error: f64,
    pub(super) floor: f64,
    pub(super) amplification: f64,
}

/// One column's account over the window, tick by tick.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Column {
    /// Largest |x_h - x_h/2| and |x_h/2 - x_h/4| of the judged levels.
    pub(super) d1: f64,
    pub(super) d2: f64,
    /// Running maxima: the estimate |R - R'| and the equation model's
    /// error.
    pub(super) estimate: f64,
    pub(super) reference_error: f64,
    /// Largest |R - y|.
    pub(super) extrapolated: f64,
    /// Largest |x_h - y| and |x_h - R| of the run at the model's own step.
    pub(super) raw: f64,
    pub(super) discretisation: f64,
    pub(super) worst: Worst,
    /// The amplification at the first tick outside the band.
    pub(super) first_outside: Option<f64>,
}

/// What one tick gives a column, in the reference's chart at that tick
/// ([`differences`]): the differences of the judged levels `a, b, c`
/// (coarsest first), of the finest level and of the reference's fine run
/// from the reference `y`, and of the run at the model's own step where it
/// ran.
pub(super) struct Row {
    pub(super) t: f64,
    pub(super) ab: f64,
    pub(super) bc: f64,
    pub(super) c_minus_y: f64,
    pub(super) y_minus_fine: f64,
    pub(super) coarse_minus_y: Option<f64>,
}

/// The runs of one tick: the judged levels, the run at the model's own
/// step (where it ran), the reference and its fine run.
pub(super) struct Runs<'a> {
    pub(super) a: &'a Trajectory,
    pub(super) b: &'a Trajectory,
    pub(super) c: &'a Trajectory,
    pub(super) coarse: &'a Trajectory,
    pub(super) y: &'a Trajectory,
    pub(super) y_fine: &'a Trajectory,
}

impl Runs<'_> {
    /// Every judged column's row at tick `k`. The attitude's differences
    /// are taken in the one chart of `y`'s attitude (each run's rotation
    /// from it, one per run), so that they add and subtract as vectors and
    /// Richardson's expansion holds in them; every other column's as
    /// [`Channel::difference`].
    pub(super) fn rows(&self, k: usize) -> [Row; 16] {
        fn at(r: &Trajectory, k: usize) -> &quadcog_harness::Sample {
            &r.samples[k]
        }
        let turn = |r: &Trajectory| rotation_between(&self.y.attitude(k), &r.attitude(k));
        let (a, b, c, fine) = (turn(self.a), turn(self.b), turn(self.c), turn(self.y_fine));
        let coarse = (k < self.coarse.samples.len()).then(|| (at(self.coarse, k), turn(self.coarse)));
        let (t, y) = (at(self.y, k).t, at(self.y, k));
        std::array::from_fn(|i| match Channel::JUDGED[i] {
            Channel::Attitude(j) => Row {
                t,
                ab: a[j] - b[j],
                bc: b[j] - c[j],
                c_minus_y: c[j],
                y_minus_fine: -fine[j],
                coarse_minus_y: coarse.map(|(_, v)| v[j]),
            },
            ch => Row {
                t,
                ab: ch.difference(at(self.a, k), at(self.b, k)),
                bc: ch.difference(at(self.b, k), at(self.c, k)),
                c_minus_y: ch.difference(at(self.c, k), y),
                y_minus_fine: ch.difference(y, at(self.y_fine, k)),
                coarse_minus_y: coarse.map(|(s, _)| ch.difference(s, y)),
            },
        })
    }
}

impl Column {
    /// Adds tick `t` with floor `floor` (channel units) and the flow's
    /// amplification `amplification` to the account; `gain` is the
    /// extrapolation's weight. Returns the band of this tick and the
    /// tick's `|R - y| / band`.
    pub(super) fn add(&mut self, t: &Row, gain: f64, floor: f64, amplification: f64) -> (f64, f64) {
        let (ab, bc) = (t.ab, t.bc);
        self.d1 = self.d1.max(ab.abs());
        self.d2 = self.d2.max(bc.abs());
        // R = c + g (c - b); R' = b + g (b - a) (g = 1: 2c - b, 2b - a).
        let signed = richardson_minus_of_order(t.c_minus_y, bc, gain);
        let r_minus_y = signed.abs();
        self.estimate = self.estimate.max(extrapolation_change(ab, bc, gain).abs());
        // Of order p (RK4: 4): y - exact ~ (y - y_fine) 2^p / (2^p - 1).
        let weight = REFERENCE_ORDER.exp2() / (REFERENCE_ORDER.exp2() - 1.0);
        self.reference_error = self.reference_error.max(t.y_minus_fine.abs() * weight);
        self.extrapolated = self.extrapolated.max(r_minus_y);
        // The engine at its own step, where it ran: with four levels or
        // more it is not among the three judged.
        if let Some(coarse_minus_y) = t.coarse_minus_y {
            self.raw = self.raw.max(coarse_minus_y.abs());
            self.discretisation = self.discretisation.max((coarse_minus_y - signed).abs());
        }
        let band = SAFETY_FACTOR * self.estimate + self.reference_error + floor;
        // A NaN difference is as far outside as can be.
        let ratio = if r_minus_y == 0.0 {
            0.0
        } else if r_minus_y.is_nan() {
            f64::INFINITY
        } else {
            r_minus_y / band
        };
        if ratio > 1.0 && self.first_outside.is_none() {
            self.first_outside = Some(amplification);
        }
        // Ties go to the later tick: a column at zero everywhere reports
        // the band at the window's end.
        if ratio >= self.worst.ratio {
            self.worst = Worst {
                ratio,
                extrapolated: r_minus_y,
                t: t.t,
                band,
                estimate: self.estimate,
                reference_error: self.reference_error,
                floor,
                amplification,
            };
        }
        (band, ratio)
    }

    /// The column's verdict: `accepted` orders, `floor` the floor at the
    /// window's end (below it a level difference is rounding).
    pub(super) fn verdict(
        &self,
        ch: Channel,
        accepted: &std::ops::RangeInclusive<f64>,
        floor: f64,
    ) -> ChannelVerdict {
        let order = (self.d1 > floor && self.d2 > floor).then(|| observed_order(self.d1, self.d2));
        let w = &self.worst;
        let outside = w.ratio > 1.0;
        let clearly_outside = outside && self.extrapolated > CLEARLY_OUTSIDE * self.d1.max(self.d2);
        let outcome = match order {
            Some(p) if !accepted.contains(&p) && !clearly_outside => Outcome::Inconclusive,
            _ if outside => Outcome::Fail,
            _ => Outcome::Pass,
        };
        ChannelVerdict {
            channel: ch,
            raw: self.raw,
            discretisation: self.discretisation,
            extrapolated: w.extrapolated,
            t_at_max: w.t,
            estimate: w.estimate,
            floor: w.floor,
            amplification: w.amplification,
            reference_error: w.reference_error,
            band: w.band,
            order,
            clearly_outside,
            first_outside_amplification: self.first_outside,
            outcome,
        }
    }
}

/// The finding of a model whose columns are `channels`.
pub(super) fn finding_of(
    channels: &[ChannelVerdict],
    accepted: &std::ops::RangeInclusive<f64>,
    levels: usize,
) -> Finding {
    let worst_of = |outcome: Outcome| {
        channels.iter().filter(|c| c.outcome == outcome).max_by(|x, y| x.ratio().total_cmp(&y.ratio()))
    };
    if let Some(worst) = worst_of(Outcome::Fail) {
        return Finding::OutsideBand {
            channel: worst.channel,
            extrapolated: worst.extrapolated,
            t: worst.t_at_max,
            band: worst.band,
        };
    }
    let off: Vec<(Channel, f64)> = channels
        .iter()
        .filter(|c| c.outcome == Outcome::Inconclusive)
        .filter_map(|c| c.order.filter(|p| !accepted.contains(p)).map(|p| (c.channel, p)))
        .collect();
    if off.is_empty() {
        Finding::Inside
    } else {
        Finding::NotAsymptotic {
            finest: 1u32 << (levels - 1),
            off,
            accepted: (*accepted.start(), *accepted.end()),
        }
    }
}

/// Rounding of the finest run of `seq` up to tick `k`, accumulated over its
/// steps as a random walk, combined and amplified by the flow (`amp`),
/// relative to unit scales.
pub(super) fn rounding(seq: &Sequence<'_>, amp: &[f64], k: usize) -> f64 {
    let steps = seq.finest_steps_per_tick * k.max(1) as f64;
    ROUNDING_COMBINATION * ROUNDING_PER_STEP * steps.sqrt() * amp.get(k).copied().unwrap_or(0.0).max(1.0)
}
