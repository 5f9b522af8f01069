//! Reference signals as functions of the integer controller tick.

use nalgebra::Vector3;

use crate::path::{AttitudeReference, FlightPath};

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

/// What each channel should track at a given tick. The paper's PID reads
/// the altitude and the three angles; a law that tracks a position (the
/// geometric controller) reads `x`, `y`, `z`, the velocity and
/// acceleration, and the yaw.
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
    /// Position of O along x of {G}, m.
    pub x: f64,
    /// Position of O along y of {G}, m.
    pub y: f64,
    /// Velocity of O in {G} a path asks for, m/s (zero without one).
    pub v_G: Vector3<f64>,
    /// Acceleration of O in {G} a path asks for, m/s^2 (zero without one).
    pub a_G: Vector3<f64>,
    /// An attitude a path asks for instead of its position (a flip's
    /// turn), if any: a law that tracks attitudes flies it, one that does
    /// not (the PID) holds the position.
    pub attitude: Option<AttitudeReference>,
}

/// The reference signals, and a path if any.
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
    /// Position along x of {G}, m.
    pub x: Signal,
    /// Position along y of {G}, m.
    pub y: Signal,
    /// A path through space, added to the position signals, with its
    /// velocity and acceleration.
    pub path: Option<FlightPath>,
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
            ..Self::default()
        }
    }

    /// The references at tick `k`.
    #[inline]
    pub fn at(&self, k: u64) -> Reference {
        let plain = Reference {
            z: self.z.at(k),
            phi: self.phi.at(k),
            theta: self.theta.at(k),
            psi: self.psi.at(k),
            x: self.x.at(k),
            y: self.y.at(k),
            v_G: Vector3::zeros(),
            a_G: Vector3::zeros(),
            attitude: None,
        };
        // Without a path the signals are the reference as they sum (no
        // zero added: a signal's -0.0 stays -0.0, as the goldens hold it).
        match &self.path {
            None => plain,
            Some(path) => {
                let on = path.at(k);
                Reference {
                    x: plain.x + on.p.x,
                    y: plain.y + on.p.y,
                    z: plain.z + on.p.z,
                    v_G: on.v,
                    a_G: on.a,
                    attitude: on.attitude,
                    ..plain
                }
            }
        }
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
