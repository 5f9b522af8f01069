//! From a demand to motor voltages: the paper's "+" mixer, or the
//! vehicle's own allocation inverted.

use nalgebra::{Matrix4, Vector4};
use quadcog_plant::MOTOR_COUNT;
use quadcog_vehicle::{Actuator, Vehicle};

use crate::output::Demand;

/// The allocation of `vehicle`: `(M, w0)` with `w = M v + w0` the
/// thrust and moments about O of the motor voltages `v`.
fn allocation(vehicle: &Vehicle) -> (Matrix4<f64>, Vector4<f64>) {
    let act = vehicle.actuator();
    let mut m = Matrix4::zeros();
    let mut offset = Vector4::zeros();
    for (i, r) in vehicle.rotors().iter().enumerate() {
        let (x, y, s) = (r.p_OJ_B.x, r.p_OJ_B.y, r.reaction_sign);
        m.set_column(i, &Vector4::new(act.a, act.a * y, -act.a * x, s * act.c));
        offset += Vector4::new(act.b, act.b * y, -act.b * x, s * act.d);
    }
    (m, offset)
}

/// The farthest rotor joint's distance from the z axis of {B}, m.
fn reach(vehicle: &Vehicle) -> f64 {
    vehicle.rotors().iter().map(|r| r.p_OJ_B.xy().norm()).fold(0.0, f64::max)
}

/// The ratio of the least to the greatest singular value of `vehicle`'s
/// allocation in the units of [`MIN_ALLOCATION_CONDITION`]: 1 / sqrt 2 for
/// a "+" or an "x" of alternating reaction signs, 0 for a singular one.
pub fn allocation_condition(vehicle: &Vehicle) -> f64 {
    condition_of(&allocation(vehicle).0, vehicle.actuator(), reach(vehicle))
}

/// [`allocation_condition`] of the allocation `m` of rotors reaching
/// `reach` with `act`.
fn condition_of(m: &Matrix4<f64>, act: &Actuator, reach: f64) -> f64 {
    let scale = Vector4::new(1.0 / act.a, 1.0 / (act.a * reach), 1.0 / (act.a * reach), 1.0 / act.c);
    let singular = (Matrix4::from_diagonal(&scale) * m).singular_values();
    let condition = singular.min() / singular.max();
    if condition.is_finite() { condition } else { 0.0 }
}

/// The smallest ratio of the least to the greatest singular value of a
/// vehicle's allocation (thrust in units of `a`, moments in units of `a`
/// times the farthest rotor's reach, yaw in units of `c`) that
/// [`Mixer::of_vehicle`] inverts. A "+" or an "x" of alternating reaction
/// signs has 1 / sqrt 2 ([`allocation_condition`]); an allocation below
/// 1e-6 would multiply a demand's rounding a million times, and one with
/// two rotors on one spot or all reaction signs alike is singular (0).
pub const MIN_ALLOCATION_CONDITION: f64 = 1e-6;

/// Which mixer a scenario's `[controller] mixer` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MixerKind {
    /// The paper's mixer for its "+" layout (docs/model.md section 4).
    Paper,
    /// The vehicle's own allocation, inverted: any four-rotor layout.
    Vehicle,
}

impl MixerKind {
    /// `paper`, `vehicle`.
    pub fn name(self) -> &'static str {
        match self {
            MixerKind::Paper => "paper",
            MixerKind::Vehicle => "vehicle",
        }
    }

    /// The kind a scenario names, if it is one.
    pub fn parse(name: &str) -> Option<Self> {
        [MixerKind::Paper, MixerKind::Vehicle].into_iter().find(|k| k.name() == name)
    }
}

/// Turns a [`Demand`] into the unclamped voltages of the four motors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mixer {
    /// The paper's: it inverts `tau_x = l (F4 - F2)`, `tau_y = l (F3 - F1)`,
    /// `tau_z = k (F2 + F4 - F1 - F3)` with `k = c / a`, each motor's
    /// thrust a quarter of the collective (rotor 1 front, 2 right, 3 rear,
    /// 4 left; reaction signs -1, +1, -1, +1). Its divisors are inverted
    /// once, so a tick has no division.
    Paper {
        /// `1 / (2 l)`, 1/m.
        inv_two_l: f64,
        /// `1 / (4 k)` with `k = c / a`, 1/m.
        inv_four_k: f64,
        /// `1 / a`, V/N.
        inv_a: f64,
    },
    /// The vehicle's: with motor `i`'s thrust `a v_i + b` along +z of {B}
    /// at its propeller joint `(x_i, y_i)` from O and its reaction
    /// `s_i (c v_i + d)` about +z, the demand is `w = M v + w0` with
    /// column `i` of `M` = `(a, a y_i, -a x_i, s_i c)` and
    /// `w0 = (4 b, b sum y_i, -b sum x_i, d sum s_i)`; the mixer applies
    /// `v = M^-1 (w - w0)`.
    Allocation {
        /// `M^-1`, V per (N, N m, N m, N m).
        inverse: Matrix4<f64>,
        /// `w0`: the demand at zero volts, (N, N m, N m, N m).
        offset: Vector4<f64>,
    },
}

impl Mixer {
    /// The paper's mixer for arm length `l`, m, and `actuator` (its `a` and
    /// `c` positive, as a validated vehicle's are).
    pub fn paper(l: f64, actuator: &Actuator) -> Self {
        Mixer::Paper {
            inv_two_l: 0.5 / l,
            inv_four_k: 0.25 * actuator.a / actuator.c,
            inv_a: 1.0 / actuator.a,
        }
    }

    /// The allocation of `vehicle`'s rotors (their joints, reaction signs
    /// and actuator), inverted; an error says why it cannot be (a layout
    /// whose allocation is singular or nearly so,
    /// [`MIN_ALLOCATION_CONDITION`]).
    pub fn of_vehicle(vehicle: &Vehicle) -> Result<Self, String> {
        let (m, offset) = allocation(vehicle);
        let reach = reach(vehicle);
        let condition = condition_of(&m, vehicle.actuator(), reach);
        let inverse = m.try_inverse().filter(|_| condition >= MIN_ALLOCATION_CONDITION && reach > 0.0);
        match inverse {
            Some(inverse) if inverse.iter().all(|x| x.is_finite()) => {
                Ok(Mixer::Allocation { inverse, offset })
            }
            _ => Err(format!(
                "the vehicle's allocation cannot be inverted (its condition is {condition:.1e}, below {MIN_ALLOCATION_CONDITION:.0e}): its rotors' joints and reaction signs do not give four independent commands"
            )),
        }
    }

    /// Which mixer it is.
    pub fn kind(&self) -> MixerKind {
        match self {
            Mixer::Paper { .. } => MixerKind::Paper,
            Mixer::Allocation { .. } => MixerKind::Vehicle,
        }
    }

    /// The demand the voltages `v` stand for: the map the mixer inverts,
    /// forwards (the paper's `tau_x = l (F4 - F2)`, ..., or the vehicle's
    /// `w = M v + w0`), for a law that commands the motors itself.
    pub fn demand_of(&self, v: &[f64; MOTOR_COUNT], a: &Actuator) -> Demand {
        match self {
            Mixer::Paper { inv_two_l, inv_four_k, .. } => {
                let f = v.map(|v| a.a * v + a.b);
                let (l, k) = (0.5 / inv_two_l, 0.25 / inv_four_k);
                Demand {
                    thrust: f.iter().sum(),
                    tau_x: l * (f[3] - f[1]),
                    tau_y: l * (f[2] - f[0]),
                    tau_z: k * (f[1] + f[3] - f[0] - f[2]),
                }
            }
            Mixer::Allocation { inverse, offset } => {
                let nan = Matrix4::repeat(f64::NAN);
                let w = inverse.try_inverse().unwrap_or(nan) * Vector4::from(*v) + offset;
                Demand { thrust: w[0], tau_x: w[1], tau_y: w[2], tau_z: w[3] }
            }
        }
    }

    /// The voltages the mixer asks for, before any clamp, V.
    #[inline]
    pub fn unclamped(&self, d: &Demand, a: &Actuator) -> [f64; MOTOR_COUNT] {
        match self {
            Mixer::Paper { inv_two_l, inv_four_k, inv_a } => {
                let (quarter, roll, pitch, yaw) =
                    (0.25 * d.thrust, d.tau_x * inv_two_l, d.tau_y * inv_two_l, d.tau_z * inv_four_k);
                let wanted = [
                    quarter - pitch - yaw,
                    quarter - roll + yaw,
                    quarter + pitch - yaw,
                    quarter + roll + yaw,
                ];
                wanted.map(|f| (f - a.b) * inv_a)
            }
            Mixer::Allocation { inverse, offset } => {
                let v = inverse * (Vector4::new(d.thrust, d.tau_x, d.tau_y, d.tau_z) - offset);
                [v[0], v[1], v[2], v[3]]
            }
        }
    }
}
