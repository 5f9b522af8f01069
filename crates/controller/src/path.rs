//! Paths through space a reference may follow: a circle, a figure eight,
//! and minimum-jerk legs between waypoints, each with its velocity and
//! acceleration, as functions of the tick.

use nalgebra::{UnitQuaternion, Vector3};

/// One waypoint of a [`PathKind::MinimumJerk`] path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// When the vehicle should be there, at rest, s.
    pub at: f64,
    /// Where, O in {G}, m.
    pub position: Vector3<f64>,
}

/// The shape of a path.
#[derive(Debug, Clone, PartialEq)]
pub enum PathKind {
    /// Counter-clockwise seen from above around `centre` at `radius`, one
    /// turn every `period` s from `start` s on:
    /// `p = c + r (cos w t, sin w t, 0)`, `w = 2 pi / period`,
    /// `t` counted from `start`; before `start`, at rest at its first
    /// point `c + (r, 0, 0)`.
    Circle {
        /// Centre, m, in {G}.
        centre: Vector3<f64>,
        /// Radius, m.
        radius: f64,
        /// Time of one turn, s.
        period: f64,
        /// When the vehicle leaves the first point, s.
        start: f64,
    },
    /// A figure eight (the lemniscate of Gerono) about `centre`, its lobes
    /// `radius` along x: `p = c + (r sin w t, (r / 2) sin 2 w t, 0)`, once
    /// round every `period` s from `start` s on; before `start`, at rest at
    /// the centre (where it crosses itself).
    FigureEight {
        /// Centre, m, in {G}.
        centre: Vector3<f64>,
        /// Half its length along x, m.
        radius: f64,
        /// Time of once round, s.
        period: f64,
        /// When the vehicle leaves the centre, s.
        start: f64,
    },
    /// At rest at each waypoint at its time, each leg between two the
    /// minimum-jerk (quintic) motion from rest to rest:
    /// `p = p0 + (p1 - p0) (10 s^3 - 15 s^4 + 6 s^5)`, `s` the leg's time
    /// from 0 to 1; at the first waypoint before it, at the last after.
    MinimumJerk {
        /// The waypoints, in time order (at least one).
        waypoints: Vec<Waypoint>,
    },
    /// A flip: held at `position`, then from `start` one whole turn about
    /// the body's x axis in `duration` s, its angle the minimum-jerk
    /// `2 pi (10 s^3 - 15 s^4 + 6 s^5)`, `s` the flip's time from 0 to 1,
    /// under a collective thrust of `thrust` times the nominal weight;
    /// then held at `position` again. During the turn the reference is an
    /// attitude ([`AttitudeReference`]), not a position.
    Flip {
        /// Where O is held before and after, m, in {G}.
        position: Vector3<f64>,
        /// When the turn starts, s.
        start: f64,
        /// How long it lasts, s.
        duration: f64,
        /// The collective thrust during it, a fraction of the nominal
        /// weight.
        thrust: f64,
    },
}

/// An attitude to track instead of a position (a flip): the attitude
/// `R_d`, its body rate `W_d` and that rate's derivative, in {B_d}, and
/// the collective thrust, a fraction of the nominal weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeReference {
    /// `R_d`: {B_d} in {G}.
    pub q_GBd: UnitQuaternion<f64>,
    /// `W_d`, rad/s.
    pub w_d: Vector3<f64>,
    /// `dW_d / dt`, rad/s^2.
    pub w_d_dot: Vector3<f64>,
    /// The collective thrust, a fraction of the nominal weight.
    pub thrust: f64,
}

impl AttitudeReference {
    /// Level, at rest, no thrust: what a protocol frame carries where the
    /// reference is no attitude.
    pub fn none() -> Self {
        Self {
            q_GBd: UnitQuaternion::identity(),
            w_d: Vector3::zeros(),
            w_d_dot: Vector3::zeros(),
            thrust: 0.0,
        }
    }
}

/// A path sampled on the controller's ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightPath {
    /// Its shape.
    pub kind: PathKind,
    /// The controller period, s: tick `k` is `t = k ts`.
    pub ts: f64,
}

/// Position, velocity and acceleration of a path at one time, in {G}.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathPoint {
    /// Position, m.
    pub p: Vector3<f64>,
    /// Velocity, m/s.
    pub v: Vector3<f64>,
    /// Acceleration, m/s^2.
    pub a: Vector3<f64>,
    /// An attitude to track instead, during a flip.
    pub attitude: Option<AttitudeReference>,
}

impl FlightPath {
    /// The path at tick `k`.
    pub fn at(&self, k: u64) -> PathPoint {
        let t = k as f64 * self.ts;
        match &self.kind {
            PathKind::Circle { centre, radius, period, start } => {
                let w = std::f64::consts::TAU / period;
                let moving = t >= *start;
                let angle = if moving { w * (t - start) } else { 0.0 };
                let (s, c) = angle.sin_cos();
                let (v, a) = if moving { (radius * w, -radius * w * w) } else { (0.0, 0.0) };
                PathPoint {
                    p: centre + Vector3::new(radius * c, radius * s, 0.0),
                    v: Vector3::new(-v * s, v * c, 0.0),
                    a: Vector3::new(a * c, a * s, 0.0),
                    attitude: None,
                }
            }
            PathKind::FigureEight { centre, radius, period, start } => {
                if t < *start {
                    return PathPoint { p: *centre, ..PathPoint::default() };
                }
                let w = std::f64::consts::TAU / period;
                let tau = t - start;
                let (s1, c1) = (w * tau).sin_cos();
                let (s2, c2) = (2.0 * w * tau).sin_cos();
                let r = *radius;
                PathPoint {
                    p: centre + Vector3::new(r * s1, 0.5 * r * s2, 0.0),
                    v: Vector3::new(r * w * c1, r * w * c2, 0.0),
                    a: Vector3::new(-r * w * w * s1, -2.0 * r * w * w * s2, 0.0),
                    attitude: None,
                }
            }
            PathKind::MinimumJerk { waypoints } => minimum_jerk(waypoints, t),
            PathKind::Flip { position, start, duration, thrust } => {
                let held = PathPoint { p: *position, ..PathPoint::default() };
                if t < *start || t >= start + duration {
                    return held;
                }
                let s = (t - start) / duration;
                let turn = std::f64::consts::TAU;
                let angle = turn * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
                let rate = turn * 30.0 * s * s * (1.0 - 2.0 * s + s * s) / duration;
                let acceleration = turn * 60.0 * s * (1.0 - 3.0 * s + 2.0 * s * s) / (duration * duration);
                PathPoint {
                    attitude: Some(AttitudeReference {
                        q_GBd: UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle),
                        w_d: Vector3::new(rate, 0.0, 0.0),
                        w_d_dot: Vector3::new(acceleration, 0.0, 0.0),
                        thrust: *thrust,
                    }),
                    ..held
                }
            }
        }
    }
}

impl FlightPath {
    /// The first tick at which the path asks O to be elsewhere than at
    /// rest where the run starts (the origin of {G}): 0 when its first
    /// point is elsewhere, else the first tick after it starts moving;
    /// `None` when it never moves.
    pub fn first_moving_tick(&self) -> Option<u64> {
        if self.at(0).p != Vector3::zeros() {
            return Some(0);
        }
        match &self.kind {
            // Their velocity is not zero from the tick at `start` on.
            PathKind::Circle { start, .. } | PathKind::FigureEight { start, .. } => {
                Some(self.first_tick_where(*start, |t| t >= *start))
            }
            // A leg is at rest at its first waypoint's time, moving after.
            PathKind::MinimumJerk { waypoints } => waypoints
                .windows(2)
                .find(|leg| leg[0].position != leg[1].position)
                .map(|leg| self.first_tick_where(leg[0].at, |t| t > leg[0].at)),
            // Held where it starts, it turns from the tick at `start` on.
            PathKind::Flip { start, .. } => Some(self.first_tick_where(*start, |t| t >= *start)),
        }
    }

    /// The first tick `k` whose time `k ts`, computed as [`FlightPath::at`]
    /// computes it, satisfies `holds` (false before `from`, true after it):
    /// the quotient's guess mended a step at a time, so that a time on the
    /// grid is decided by the same rounding as the path itself.
    /// A time at a tick past 2^53 (where a tick's number is no longer
    /// exact in an f64, and no run reaches: the command's step limit is far
    /// below) is `u64::MAX`: never.
    fn first_tick_where(&self, from: f64, holds: impl Fn(f64) -> bool) -> u64 {
        /// 2^53: below it every tick's number is an exact f64, so that `k
        /// ts` grows with `k` and the mending steps below stop.
        const EXACT_TICKS: f64 = 9_007_199_254_740_992.0;
        let time = |k: u64| k as f64 * self.ts;
        let guess = (from / self.ts).ceil().max(0.0);
        if guess >= EXACT_TICKS {
            return u64::MAX;
        }
        let mut k = guess as u64;
        while k > 0 && holds(time(k - 1)) {
            k -= 1;
        }
        while !holds(time(k)) {
            k += 1;
        }
        k
    }
}

/// The minimum-jerk path through `waypoints` at `t`.
fn minimum_jerk(waypoints: &[Waypoint], t: f64) -> PathPoint {
    let Some(first) = waypoints.first() else { return PathPoint::default() };
    let at_rest = |w: &Waypoint| PathPoint { p: w.position, ..PathPoint::default() };
    if t <= first.at {
        return at_rest(first);
    }
    for leg in waypoints.windows(2) {
        let (from, to) = (&leg[0], &leg[1]);
        if t < to.at {
            let duration = to.at - from.at;
            let s = (t - from.at) / duration;
            let d = to.position - from.position;
            let shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            let rate = 30.0 * s * s * (1.0 - 2.0 * s + s * s) / duration;
            let curvature = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s * s) / (duration * duration);
            return PathPoint { p: from.position + d * shape, v: d * rate, a: d * curvature, attitude: None };
        }
    }
    at_rest(waypoints.last().unwrap_or(first))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A central difference of a path sampled at 1 us: its truncation is
    /// `h^2 |p'''| / 6`, below 1e-9 for these paths (|p'''| < 100 m/s^3),
    /// and its rounding `1e-16 |p| / h` about 1e-10.
    const CENTRAL_DIFFERENCE: f64 = 1e-7;

    fn paths() -> Vec<FlightPath> {
        let centre = Vector3::new(0.3, -0.2, 1.0);
        let kinds = vec![
            PathKind::Circle { centre, radius: 1.0, period: 4.0, start: 0.5 },
            PathKind::FigureEight { centre, radius: 0.8, period: 5.0, start: 0.5 },
            PathKind::MinimumJerk {
                waypoints: vec![
                    Waypoint { at: 0.5, position: centre },
                    Waypoint { at: 2.0, position: Vector3::new(1.0, 2.0, 1.5) },
                    Waypoint { at: 3.5, position: Vector3::new(-1.0, 0.0, 0.5) },
                ],
            },
        ];
        kinds.into_iter().map(|kind| FlightPath { kind, ts: 1e-6 }).collect()
    }

    /// Each path's velocity and acceleration are its position's
    /// derivatives (central differences away from the starts, where the
    /// circle's and the figure eight's velocity jump).
    #[test]
    fn velocity_and_acceleration_are_the_derivatives_of_the_position() {
        for path in paths() {
            for k in [700_000u64, 1_300_000, 2_100_000, 2_900_000, 3_400_000] {
                let (before, here, after) = (path.at(k - 1), path.at(k), path.at(k + 1));
                let h = path.ts;
                let v = (after.p - before.p) / (2.0 * h);
                let a = (after.v - before.v) / (2.0 * h);
                assert!(
                    (v - here.v).amax() < CENTRAL_DIFFERENCE,
                    "{:?} at {k}: v {v} against {}",
                    path.kind,
                    here.v
                );
                assert!(
                    (a - here.a).amax() < CENTRAL_DIFFERENCE,
                    "{:?} at {k}: a {a} against {}",
                    path.kind,
                    here.a
                );
            }
        }
    }

    /// The first moving tick is the first whose reference differs from the
    /// rest before it, for starts on the grid and between its points.
    #[test]
    fn the_first_moving_tick_is_the_first_that_moves() {
        let centre = Vector3::zeros();
        let away = Vector3::new(1.0, 0.0, 0.0);
        for start in [0.5, 0.503, 0.0, 1.1, 0.7] {
            let kinds = [
                PathKind::FigureEight { centre, radius: 0.8, period: 5.0, start },
                PathKind::MinimumJerk {
                    waypoints: vec![
                        Waypoint { at: start, position: centre },
                        Waypoint { at: start + 1.0, position: away },
                    ],
                },
            ];
            for kind in kinds {
                let path = FlightPath { kind, ts: 0.01 };
                let k = path.first_moving_tick().expect("it moves");
                let rest = PathPoint { p: centre, ..PathPoint::default() };
                assert_ne!(path.at(k), rest, "{:?}: tick {k} should move", path.kind);
                if k > 0 {
                    assert_eq!(path.at(k - 1), rest, "{:?}: tick {} should rest", path.kind, k - 1);
                }
            }
        }
    }

    /// A flip turns once, its attitude's rate and acceleration the
    /// derivatives of its angle, and holds its position before and after.
    #[test]
    fn a_flip_turns_once_at_the_rate_it_gives() {
        let position = Vector3::new(0.0, 0.0, 2.0);
        let path = FlightPath {
            kind: PathKind::Flip { position, start: 1.0, duration: 0.5, thrust: 0.9 },
            ts: 1e-6,
        };
        // The angle of a turn about x: 2 atan2(i, w), exact to the rounding
        // everywhere (acos of w loses half the digits near 0).
        let angle = |k: u64| {
            let q = path.at(k).attitude.expect("turning").q_GBd;
            2.0 * q.i.atan2(q.w)
        };
        // Half a turn, through the rounding of sin and cos of pi / 2.
        const HALF_TURN_ROUNDING: f64 = 1e-12;
        for k in [1_100_000u64, 1_200_000, 1_300_000] {
            let a = path.at(k).attitude.expect("turning");
            // Unwrapped across the cut at pi: the step is far from 2 pi.
            let mut d = angle(k + 1) - angle(k - 1);
            d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
            assert!((d / (2.0 * path.ts) - a.w_d.x).abs() < CENTRAL_DIFFERENCE, "{k}: {d} {}", a.w_d.x);
            let dw = (path.at(k + 1).attitude.unwrap().w_d.x - path.at(k - 1).attitude.unwrap().w_d.x)
                / (2.0 * path.ts);
            assert!((dw - a.w_d_dot.x).abs() < CENTRAL_DIFFERENCE, "{k}: {dw} {}", a.w_d_dot.x);
            assert_eq!(path.at(k).p, position);
        }
        assert_eq!(path.at(999_999).attitude, None);
        assert_eq!(path.at(1_500_000).attitude, None);
        assert_eq!(path.at(0).p, position);
        assert_eq!(path.first_moving_tick(), Some(0), "held away from O's start");
        assert!(
            (angle(1_250_000) - std::f64::consts::PI).abs() < HALF_TURN_ROUNDING,
            "half way: upside down"
        );
    }

    /// A start far past any run is never reached, and says so at once (a
    /// guess saturated at u64::MAX once wrapped and counted up for ever).
    #[test]
    fn a_start_past_every_tick_is_never() {
        let kind = PathKind::FigureEight { centre: Vector3::zeros(), radius: 0.8, period: 5.0, start: 1e300 };
        assert_eq!(FlightPath { kind, ts: 1e-3 }.first_moving_tick(), Some(u64::MAX));
        let kind = PathKind::Flip { position: Vector3::zeros(), start: 1e14, duration: 1.0, thrust: 0.9 };
        assert_eq!(FlightPath { kind, ts: 1e-3 }.first_moving_tick(), Some(u64::MAX));
    }

    /// Where each path is before and after it moves, and at its waypoints.
    #[test]
    fn the_paths_start_and_end_where_they_say() {
        let p = paths();
        let centre = Vector3::new(0.3, -0.2, 1.0);
        assert_eq!(p[0].at(0).p, centre + Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(p[0].at(0).v, Vector3::zeros());
        assert_eq!(p[1].at(0).p, centre);
        assert_eq!(p[2].at(0).p, centre);
        assert_eq!(p[2].at(2_000_000).p, Vector3::new(1.0, 2.0, 1.5));
        assert_eq!(p[2].at(2_000_000).v, Vector3::zeros());
        assert_eq!(p[2].at(9_000_000).p, Vector3::new(-1.0, 0.0, 0.5));
    }
}
