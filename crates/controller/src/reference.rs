//! Reference signals as functions of the integer controller tick.

/// One piece of a reference signal, in controller ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// `amplitude` from tick `start` on.
    Step {
        /// First tick at the new value.
        start: u64,
        /// Value added from `start` on (rad or m).
        amplitude: f64,
    },
    /// `+amplitude` on `[start, start + width)`, `-amplitude` on
    /// `[start + width, start + 2 width)`, zero elsewhere.
    Doublet {
        /// First tick of the positive half.
        start: u64,
        /// Ticks in each half.
        width: u64,
        /// Height of each half (rad or m).
        amplitude: f64,
    },
}

impl Segment {
    /// Value of the segment at tick `k`.
    #[inline]
    pub fn at(&self, k: u64) -> f64 {
        match *self {
            Segment::Step { start, amplitude } => {
                if k >= start {
                    amplitude
                } else {
                    0.0
                }
            }
            Segment::Doublet { start, width, amplitude } => {
                if k < start {
                    0.0
                } else if k - start < width {
                    amplitude
                } else if k - start < 2 * width {
                    -amplitude
                } else {
                    0.0
                }
            }
        }
    }
}

/// A reference signal: the sum of its segments (zero when empty).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signal {
    /// The pieces, summed.
    pub segments: Vec<Segment>,
}

impl Signal {
    /// Value at tick `k`.
    #[inline]
    pub fn at(&self, k: u64) -> f64 {
        self.segments.iter().map(|s| s.at(k)).sum()
    }
}

/// What each channel should track at a given tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Altitude of O, m.
    pub z: f64,
    /// Roll, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Yaw, rad.
    pub psi: f64,
}

/// The four reference signals.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReferenceSchedule {
    /// Altitude, m.
    pub z: Signal,
    /// Roll, rad.
    pub phi: Signal,
    /// Pitch, rad.
    pub theta: Signal,
    /// Yaw, rad.
    pub psi: Signal,
}

impl ReferenceSchedule {
    /// docs/model.md section 5 at `Ts = 1 ms`: altitude step to 1 m at 1 s;
    /// 0.1 rad doublets of 1 s halves in roll at 3 s, pitch at 7 s, yaw at
    /// 11 s.
    pub fn paper() -> Self {
        let doublet =
            |start| Signal { segments: vec![Segment::Doublet { start, width: 1000, amplitude: 0.1 }] };
        Self {
            z: Signal { segments: vec![Segment::Step { start: 1000, amplitude: 1.0 }] },
            phi: doublet(3000),
            theta: doublet(7000),
            psi: doublet(11000),
        }
    }

    /// The references at tick `k`.
    #[inline]
    pub fn at(&self, k: u64) -> Reference {
        Reference { z: self.z.at(k), phi: self.phi.at(k), theta: self.theta.at(k), psi: self.psi.at(k) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_schedule_switches_on_exact_ticks() {
        let s = ReferenceSchedule::paper();
        assert_eq!(s.at(999).z, 0.0);
        assert_eq!(s.at(1000).z, 1.0);
        assert_eq!(s.at(2999).phi, 0.0);
        assert_eq!(s.at(3000).phi, 0.1);
        assert_eq!(s.at(3999).phi, 0.1);
        assert_eq!(s.at(4000).phi, -0.1);
        assert_eq!(s.at(4999).phi, -0.1);
        assert_eq!(s.at(5000).phi, 0.0);
        assert_eq!(s.at(7500).theta, 0.1);
        assert_eq!(s.at(12500).psi, -0.1);
        assert_eq!(s.at(20000), Reference { z: 1.0, ..Reference::default() });
    }
}
