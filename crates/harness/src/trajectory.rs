//! Trajectories: one sample per controller tick, the CSV format of
//! docs/model.md section 6, and channel-wise access.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use nalgebra::{UnitQuaternion, Vector3};
use quadcog_plant::{BodyState, EulerAngles, MOTOR_COUNT, rotation_from_euler};

/// A column of the trajectory CSV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// Position of O in {G}, x, m.
    X,
    /// Position of O in {G}, y, m.
    Y,
    /// Position of O in {G}, z, m.
    Z,
    /// Roll, rad.
    Phi,
    /// Pitch, rad.
    Theta,
    /// Yaw, rad.
    Psi,
    /// Velocity of O in {B}, x, m/s.
    U,
    /// Velocity of O in {B}, y, m/s.
    V,
    /// Velocity of O in {B}, z, m/s.
    W,
    /// Body rate about x, rad/s.
    P,
    /// Body rate about y, rad/s.
    Q,
    /// Body rate about z, rad/s.
    R,
    /// Applied thrust of motor `n + 1`, N.
    Thrust(usize),
    /// Component `n` (x, y, z) of an attitude as a rotation vector, rad:
    /// not a CSV column but what the verdict judges in place of the Euler
    /// angles. Of one sample, the rotation of {B} from level ([`Sample::get`]);
    /// of two, the rotation from `b`'s attitude to `a`'s in `b`'s body
    /// frame ([`Channel::difference`]), which neither wraps nor locks.
    Attitude(usize),
}

impl Channel {
    /// Every channel in CSV column order (after `t`).
    pub const ALL: [Channel; 16] = [
        Channel::X,
        Channel::Y,
        Channel::Z,
        Channel::Phi,
        Channel::Theta,
        Channel::Psi,
        Channel::U,
        Channel::V,
        Channel::W,
        Channel::P,
        Channel::Q,
        Channel::R,
        Channel::Thrust(0),
        Channel::Thrust(1),
        Channel::Thrust(2),
        Channel::Thrust(3),
    ];
    /// The Euler angles.
    pub const ANGLES: [Channel; 3] = [Channel::Phi, Channel::Theta, Channel::Psi];
    /// The columns the verdict judges: [`Channel::ALL`] with the attitude as
    /// a rotation ([`Channel::Attitude`]) in place of the Euler angles.
    pub const JUDGED: [Channel; 16] = {
        let mut judged = Channel::ALL;
        let mut i = 0;
        while i < judged.len() {
            judged[i] = match judged[i] {
                Channel::Phi => Channel::Attitude(0),
                Channel::Theta => Channel::Attitude(1),
                Channel::Psi => Channel::Attitude(2),
                other => other,
            };
            i += 1;
        }
        judged
    };

    /// CSV column name.
    pub const fn name(self) -> &'static str {
        match self {
            Channel::X => "x",
            Channel::Y => "y",
            Channel::Z => "z",
            Channel::Phi => "phi",
            Channel::Theta => "theta",
            Channel::Psi => "psi",
            Channel::U => "u",
            Channel::V => "v",
            Channel::W => "w",
            Channel::P => "p",
            Channel::Q => "q",
            Channel::R => "r",
            Channel::Thrust(0) => "F1",
            Channel::Thrust(1) => "F2",
            Channel::Thrust(2) => "F3",
            Channel::Thrust(_) => "F4",
            Channel::Attitude(0) => "att_x",
            Channel::Attitude(1) => "att_y",
            Channel::Attitude(_) => "att_z",
        }
    }

    /// Unit of the channel.
    pub fn unit(self) -> &'static str {
        match self {
            Channel::X | Channel::Y | Channel::Z => "m",
            Channel::Phi | Channel::Theta | Channel::Psi | Channel::Attitude(_) => "rad",
            Channel::U | Channel::V | Channel::W => "m/s",
            Channel::P | Channel::Q | Channel::R => "rad/s",
            Channel::Thrust(_) => "N",
        }
    }

    /// The channel's difference `a - b`, roll and yaw wrapped to (-pi, pi]:
    /// the one difference every comparison, the claims and the figures use
    /// (a roll or yaw difference across +-pi is small, not 2 pi; pitch lies
    /// in [-pi/2, pi/2] and needs no wrap). For [`Channel::Attitude`], the
    /// rotation from `b`'s attitude to `a`'s in `b`'s body frame, from their
    /// Euler angles (the verdict uses the runs' own quaternions:
    /// [`Trajectory::attitude`], [`rotation_between`]).
    #[inline]
    pub fn difference(self, a: &Sample, b: &Sample) -> f64 {
        match self {
            Channel::Phi | Channel::Psi => quadcog_plant::wrap_angle(a.get(self) - b.get(self)),
            Channel::Attitude(i) => rotation_between(&b.attitude(), &a.attitude())[i],
            _ => a.get(self) - b.get(self),
        }
    }
}

/// The rotation vector (axis times angle, rad) of `q_from^-1 q_to`: the
/// rotation from attitude `q_from` to `q_to`, in `q_from`'s body frame, its
/// angle in [0, pi]. Well conditioned everywhere: near the identity it is
/// twice the quaternion's vector part to rounding, and it has no wrap and
/// no gimbal lock.
pub fn rotation_between(q_from: &UnitQuaternion<f64>, q_to: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = (q_from.inverse() * q_to).into_inner();
    // q and -q are one rotation: take the half with w >= 0 (angle <= pi).
    let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
    let s = v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    // angle = 2 atan2(|v|, w); axis = v / |v|.
    v * (2.0 * libm::atan2(s, w) / s)
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One row: the state of O at tick `k` and the thrusts computed there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time `k Ts`, s.
    pub t: f64,
    /// Position of O in {G}, m.
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// See `x`.
    pub z: f64,
    /// Z-Y-X Euler angles, rad.
    pub phi: f64,
    /// See `phi`.
    pub theta: f64,
    /// See `phi`.
    pub psi: f64,
    /// Velocity of O in {B}, m/s.
    pub u: f64,
    /// See `u`.
    pub v: f64,
    /// See `u`.
    pub w: f64,
    /// Angular velocity in {B}, rad/s.
    pub p: f64,
    /// See `p`.
    pub q: f64,
    /// See `p`.
    pub r: f64,
    /// Applied thrusts of that tick, N.
    pub thrust: [f64; MOTOR_COUNT],
}

impl Sample {
    /// The row for `state` at time `t` with `thrust`; `e` are the state's
    /// Euler angles (computed once per tick by the loop).
    pub fn new(t: f64, state: &BodyState, e: &EulerAngles, thrust: [f64; MOTOR_COUNT]) -> Self {
        let (p, v, w) = (&state.p_GO_G, &state.v_GO_B, &state.w_GB_B);
        Self {
            t,
            x: p.x,
            y: p.y,
            z: p.z,
            phi: e.phi,
            theta: e.theta,
            psi: e.psi,
            u: v.x,
            v: v.y,
            w: v.z,
            p: w.x,
            q: w.y,
            r: w.z,
            thrust,
        }
    }

    /// The value of one channel.
    pub fn get(&self, channel: Channel) -> f64 {
        match channel {
            Channel::X => self.x,
            Channel::Y => self.y,
            Channel::Z => self.z,
            Channel::Phi => self.phi,
            Channel::Theta => self.theta,
            Channel::Psi => self.psi,
            Channel::U => self.u,
            Channel::V => self.v,
            Channel::W => self.w,
            Channel::P => self.p,
            Channel::Q => self.q,
            Channel::R => self.r,
            Channel::Thrust(i) => self.thrust[i],
            Channel::Attitude(i) => rotation_between(&UnitQuaternion::identity(), &self.attitude())[i],
        }
    }

    /// The attitude `R_GB` of this sample's Euler angles (exact to rounding
    /// except near gimbal lock, where the angles themselves lose digits; a
    /// recorded run keeps its plant's own: [`Trajectory::attitude`]).
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        rotation_from_euler(&EulerAngles { phi: self.phi, theta: self.theta, psi: self.psi })
    }

    /// The row at time `t` with the channels' values in [`Channel::ALL`] order.
    pub fn from_values(t: f64, v: &[f64; 16]) -> Self {
        Self {
            t,
            x: v[0],
            y: v[1],
            z: v[2],
            phi: v[3],
            theta: v[4],
            psi: v[5],
            u: v[6],
            v: v[7],
            w: v[8],
            p: v[9],
            q: v[10],
            r: v[11],
            thrust: [v[12], v[13], v[14], v[15]],
        }
    }
}

/// The controller's command at a tick, kept beside its sample in memory
/// (not in the CSV): what the verdict's clamp record reads, since with
/// motor dynamics the F columns are the thrust acting, not the command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// The clamped motor voltages, V.
    pub volts: [f64; quadcog_plant::MOTOR_COUNT],
    /// The voltages before the clamp, V: how far a motor is from a limit
    /// (where a run's own decision would have differed from the pilot's it
    /// followed, by how much).
    pub unclamped: [f64; quadcog_plant::MOTOR_COUNT],
    /// The clamp decision applied to each motor: the run's own, or the
    /// pilot's it followed.
    pub clamps: [quadcog_controller::Clamp; quadcog_plant::MOTOR_COUNT],
}

impl Command {
    /// The command of a controller output.
    pub fn of(output: &quadcog_controller::ControlOutput) -> Self {
        Self { volts: output.volts, unclamped: output.unclamped, clamps: output.clamps }
    }
}

/// A whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Model name.
    pub model: String,
    /// Scenario name.
    pub scenario: String,
    /// One sample per tick, `t = 0` and the end included.
    pub samples: Vec<Sample>,
    /// The controller's command at each sample's tick, when the trajectory
    /// was recorded from a run (empty when it was read from a CSV).
    pub commands: Vec<Command>,
    /// The plant's own attitude `q_GB` at each sample's tick, when the
    /// trajectory was recorded from a run (empty when it was read from a
    /// CSV, which keeps Euler angles only): what the verdict compares, with
    /// none of the Euler angles' loss of digits near gimbal lock.
    pub attitudes: Vec<UnitQuaternion<f64>>,
}

impl Trajectory {
    /// A trajectory of `samples` with no commands beside them (read from a
    /// file, or made for a test).
    pub fn new(model: &str, scenario: &str, samples: Vec<Sample>) -> Self {
        Self {
            model: model.to_owned(),
            scenario: scenario.to_owned(),
            samples,
            commands: Vec::new(),
            attitudes: Vec::new(),
        }
    }

    /// Keeps the first `n` samples (and their commands and attitudes).
    pub fn truncate(&mut self, n: usize) {
        self.samples.truncate(n);
        self.commands.truncate(n);
        self.attitudes.truncate(n);
    }

    /// The attitude `q_GB` at sample `k`: the plant's own where it was
    /// recorded, else from the sample's Euler angles ([`Sample::attitude`]).
    pub fn attitude(&self, k: usize) -> UnitQuaternion<f64> {
        self.attitudes.get(k).copied().unwrap_or_else(|| self.samples[k].attitude())
    }
}

/// The CSV header of docs/model.md section 6: `t`, then every channel's
/// name in [`Channel::ALL`] order.
pub const CSV_HEADER: [&str; 17] = {
    let mut header = ["t"; 17];
    let mut i = 0;
    while i < Channel::ALL.len() {
        header[i + 1] = Channel::ALL[i].name();
        i += 1;
    }
    header
};

/// Writes trajectory rows as the CSV of docs/model.md section 6, one at a
/// time (a run streams its rows to the file instead of holding them).
/// Every number in the shortest form that parses back to the same f64
/// (`zmij`: scientific notation where it is shorter, `1` for `1.0`, no `+`
/// in an exponent: the text `ryu` wrote before, digit for digit), so
/// [`Trajectory::read_csv`] gives back the exact values.
pub struct CsvRows<W: Write> {
    out: W,
    line: String,
    number: zmij::Buffer,
}

impl<W: Write> CsvRows<W> {
    /// Starts the file: writes the header.
    pub fn new(mut out: W) -> std::io::Result<Self> {
        out.write_all(CSV_HEADER.join(",").as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self { out, line: String::with_capacity(400), number: zmij::Buffer::new() })
    }

    /// Writes one row.
    pub fn write(&mut self, s: &Sample) -> std::io::Result<()> {
        self.line.clear();
        push_number(&mut self.line, &mut self.number, s.t);
        for c in Channel::ALL {
            self.line.push(',');
            push_number(&mut self.line, &mut self.number, s.get(c));
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }

    /// Flushes and hands back the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Below this magnitude zmij writes no positive exponent (it switches to
/// scientific notation at 1e16; one decade of margin).
const LARGEST_WITHOUT_EXPONENT: f64 = 1e15;

fn push_number(line: &mut String, buffer: &mut zmij::Buffer, x: f64) {
    let text = buffer.format(x);
    let text = text.strip_suffix(".0").unwrap_or(text);
    // zmij writes `1e+21` where ryu wrote `1e21`, and only numbers this
    // large have a positive exponent: testing the magnitude is cheaper than
    // searching every number's text (a third of the formatting's cost).
    if x.abs() >= LARGEST_WITHOUT_EXPONENT {
        line.push_str(&text.replacen("e+", "e", 1));
    } else {
        line.push_str(text);
    }
}

/// A trajectory CSV that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("{origin}: {problem}")]
pub struct CsvError {
    /// The file or label.
    pub origin: String,
    /// What is wrong, with the line where known.
    pub problem: String,
}

impl Trajectory {
    /// Largest horizontal excursion `max(|x|, |y|)`, m.
    pub fn max_excursion(&self) -> f64 {
        self.samples.iter().map(|s| s.x.abs().max(s.y.abs())).fold(0.0, f64::max)
    }

    /// Every `step`-th sample (the first and the last always kept).
    pub fn decimated(&self, step: usize) -> Self {
        let n = self.samples.len();
        let samples = self
            .samples
            .iter()
            .enumerate()
            .filter(|(i, _)| i % step == 0 || *i + 1 == n)
            .map(|(_, s)| *s)
            .collect();
        Self { samples, ..self.clone() }
    }

    /// Writes the CSV of docs/model.md section 6 ([`CsvRows`]).
    pub fn write_csv<W: Write>(&self, out: W) -> std::io::Result<()> {
        let mut rows = CsvRows::new(out)?;
        for s in &self.samples {
            rows.write(s)?;
        }
        rows.finish().map(|_| ())
    }

    /// Reads a CSV written by [`Trajectory::write_csv`].
    pub fn read_csv<R: Read>(input: R, origin: &str, model: &str, scenario: &str) -> Result<Self, CsvError> {
        let err = |problem: String| CsvError { origin: origin.to_owned(), problem };
        let mut r = csv::Reader::from_reader(input);
        let header = r.headers().map_err(|e| err(e.to_string()))?;
        if header.iter().ne(CSV_HEADER.iter().copied()) {
            return Err(err(format!("header {header:?} is not {CSV_HEADER:?}")));
        }
        let mut samples = Vec::new();
        for (i, record) in r.records().enumerate() {
            let line = i + 2;
            let record = record.map_err(|e| err(format!("line {line}: {e}")))?;
            let mut values = [0.0; 17];
            for (j, field) in record.iter().enumerate().take(17) {
                values[j] = field.parse().map_err(|_| {
                    err(format!("line {line}, column {}: {field:?} is not a number", CSV_HEADER[j]))
                })?;
            }
            let mut rest = [0.0; 16];
            rest.copy_from_slice(&values[1..]);
            samples.push(Sample::from_values(values[0], &rest));
        }
        Ok(Self::new(model, scenario, samples))
    }
}

/// File name of a model's trajectory CSV (docs/model.md section 6).
pub fn csv_name(model: &str, scenario: &str) -> String {
    format!("{model}-{scenario}.csv")
}

/// Writes `run` as `dir/<model>-<scenario>.csv`, atomically.
pub fn write_trajectory(dir: &Path, run: &Trajectory) -> Result<PathBuf, quadcog_output::OutputError> {
    let path = dir.join(csv_name(&run.model, &run.scenario));
    quadcog_output::write_file(&path, |w| run.write_csv(w))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    /// The CSV's text of one number.
    fn text(x: f64) -> String {
        let mut line = String::new();
        super::push_number(&mut line, &mut zmij::Buffer::new(), x);
        line
    }

    /// What the CSV wrote with ryu before zmij: the shortest round-trip
    /// text, `.0` dropped.
    fn ryu_text(x: f64) -> String {
        let mut b = ryu::Buffer::new();
        let t = b.format(x);
        t.strip_suffix(".0").unwrap_or(t).to_owned()
    }

    #[test]
    fn the_text_of_every_decade_is_ryus() {
        for e in -325..=308 {
            for m in [1.0, 1.5, 9.999999999999999, std::f64::consts::PI] {
                let x = m * 10f64.powi(e);
                if x.is_finite() {
                    assert_eq!(text(x), ryu_text(x), "{x:e}");
                    assert_eq!(text(-x), ryu_text(-x), "{x:e}");
                }
            }
        }
        assert_eq!(text(0.0), "0");
        assert_eq!(text(1e21), "1e21");
    }

    proptest! {
        #[test]
        fn any_number_reads_back_and_matches_ryu(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assume!(x.is_finite());
            let t = text(x);
            prop_assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits());
            prop_assert_eq!(t, ryu_text(x));
        }
    }

    /// Rounding of rotations of order one: a few ulps.
    const ROTATION_ROUNDING: f64 = 8.0 * f64::EPSILON;

    /// Rounding of the difference of two angles near pi, 2e apart: the
    /// angles' own rounding (ulps of pi) and of the Euler round trip.
    const ANGLE_ROUNDING: f64 = 1e-12;

    /// Relative rounding of a rotation of 1e-12 rad composed onto an
    /// attitude of order one: the attitude's ulps (2e-16) against 1e-12.
    const TINY_ROTATION_RELATIVE: f64 = 1e-3;

    /// How closely `from * exp(d)` comes back to `to`: `angle_to` takes
    /// an arccosine, which near 0 resolves about `sqrt(eps)` = 1.5e-8.
    const ROUND_TRIP: f64 = 1e-7;

    fn roll(phi: f64) -> nalgebra::UnitQuaternion<f64> {
        nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), phi)
    }

    /// Roll wraps at +-pi: two attitudes 2e apart across it are 2e apart,
    /// as the Euler difference (wrapped now) and as a rotation.
    #[test]
    fn a_roll_difference_across_pi_is_small() {
        let e = 1e-3;
        let pi = std::f64::consts::PI;
        let at = |phi: f64| {
            let mut s = super::Sample::from_values(0.0, &[0.0; 16]);
            s.phi = quadcog_plant::wrap_angle(phi);
            s
        };
        let (a, b) = (at(pi + e), at(pi - e));
        assert!(a.phi < 0.0 && b.phi > 0.0, "the two sides of the cut");
        assert!((super::Channel::Phi.difference(&a, &b) - 2.0 * e).abs() < ANGLE_ROUNDING);
        let d = super::rotation_between(&roll(pi - e), &roll(pi + e));
        assert!((d.x - 2.0 * e).abs() < ROTATION_ROUNDING && d.y.abs() < ROTATION_ROUNDING, "{d:?}");
        assert!((super::Channel::Attitude(0).difference(&a, &b) - 2.0 * e).abs() < ANGLE_ROUNDING);
    }

    /// At gimbal lock the Euler angles lose roll and yaw apart, the
    /// rotation does not: a rotation of 1e-12 about body x at pitch pi/2 is
    /// 1e-12 about x.
    #[test]
    fn a_rotation_at_gimbal_lock_is_measured_exactly() {
        let q = nalgebra::UnitQuaternion::from_euler_angles(0.3, std::f64::consts::FRAC_PI_2, -0.2);
        let tiny = 1e-12;
        let turned = q * roll(tiny);
        let d = super::rotation_between(&q, &turned);
        assert!((d.x - tiny).abs() < tiny * TINY_ROTATION_RELATIVE, "{d:?}");
        assert!(d.y.abs() < ROTATION_ROUNDING && d.z.abs() < ROTATION_ROUNDING, "{d:?}");
        // q and -q are one attitude.
        let minus = nalgebra::UnitQuaternion::new_unchecked(-q.into_inner());
        assert!(super::rotation_between(&q, &minus).norm() < ROTATION_ROUNDING);
    }

    proptest! {
        /// The rotation vector turns `from` into `to`, its angle at most pi.
        #[test]
        fn the_rotation_between_two_attitudes_turns_one_into_the_other(
            a in prop::array::uniform3(-3.0f64..3.0),
            b in prop::array::uniform3(-3.0f64..3.0),
        ) {
            let from = nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::from(a));
            let to = nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::from(b));
            let d = super::rotation_between(&from, &to);
            prop_assert!(d.norm() <= std::f64::consts::PI + ROTATION_ROUNDING);
            let back = from * nalgebra::UnitQuaternion::from_scaled_axis(d);
            prop_assert!(back.angle_to(&to) < ROUND_TRIP);
        }
    }
}
