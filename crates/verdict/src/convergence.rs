//! The one comparison vocabulary: the wrapped channel difference
//! ([`Channel::difference`]), the refinement ladder, the observed order and
//! its band, and Richardson's extrapolation. The verdict, the convergence
//! table, the claims and the figures all use these; nothing computes them a
//! second time.

use std::num::NonZeroU32;

use nalgebra::UnitQuaternion;
use quadcog_harness::{Channel, Sample, Trajectory, rotation_between};
use quadcog_plant::EulerAngles;

/// The refinement ladder: engine steps `h`, `h/2`, `h/4` always, then `h/8`
/// and `h/16` when the sequence is not yet asymptotic (each doubles the cost
/// of the finest run).
pub const LADDER: [NonZeroU32; 5] = [
    NonZeroU32::MIN,
    NonZeroU32::new(2).unwrap(),
    NonZeroU32::new(4).unwrap(),
    NonZeroU32::new(8).unwrap(),
    NonZeroU32::new(16).unwrap(),
];

/// The first `N` rungs of [`LADDER`] (`ladder::<3>()`: `h, h/2, h/4`, what
/// the convergence table and a verdict's first sequence fly); `N` above
/// the ladder's five does not compile.
pub const fn ladder<const N: usize>() -> [NonZeroU32; N] {
    const { assert!(N <= LADDER.len(), "the ladder has five rungs") };
    let mut out = [NonZeroU32::MIN; N];
    let mut i = 0;
    while i < N {
        out[i] = LADDER[i];
        i += 1;
    }
    out
}

/// How far an observed order may sit from the engine's order of accuracy.
pub const ORDER_SLACK: f64 = 0.2;

/// The accepted observed orders of an engine of `order`: within
/// [`ORDER_SLACK`] of it ([`ORDER_BAND`] for a first-order engine).
pub fn order_band(order: f64) -> std::ops::RangeInclusive<f64> {
    if order == 1.0 { ORDER_BAND } else { order - ORDER_SLACK..=order + ORDER_SLACK }
}

/// Accepted observed orders of a first-order engine. A second-order
/// remainder `D h^2` moves the observed order by about `D h / (2 C)`, so an
/// order within 0.2 of 1 means the remainder is under ~40 % of the
/// first-order term at the coarsest step, where the extrapolation's error
/// estimate still holds. Outside it the sequence is not yet asymptotic.
pub const ORDER_BAND: std::ops::RangeInclusive<f64> = 0.8..=1.2;

/// The observed order of two successive level-to-level differences of a
/// sequence refined by halves: `log2(coarse / fine)`.
pub fn observed_order(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

/// The weight of the level-to-level difference in Richardson's
/// extrapolation of an engine of `order` refined by halves: `R = x_fine +
/// g (x_fine - x_coarse)`, `g = 1 / (2^order - 1)` (1 for first order).
pub fn richardson_gain(order: f64) -> f64 {
    1.0 / (order.exp2() - 1.0)
}

/// Richardson's first-order extrapolation `R = 2 x_fine - x_coarse`, less a
/// reference `y`, from the two differences it is made of (each wrapped,
/// [`Channel::difference`]): `R - y = (x_fine - y) - (x_coarse - x_fine)`.
pub fn richardson_minus(fine_minus_y: f64, coarse_minus_fine: f64) -> f64 {
    richardson_minus_of_order(fine_minus_y, coarse_minus_fine, 1.0)
}

/// [`richardson_minus`] for an engine whose extrapolation weight is `gain`
/// ([`richardson_gain`]): `R - y = (x_fine - y) - g (x_coarse - x_fine)`.
pub fn richardson_minus_of_order(fine_minus_y: f64, coarse_minus_fine: f64, gain: f64) -> f64 {
    fine_minus_y - coarse_minus_fine * gain
}

/// `R - R'`, the change of the extrapolation from the levels `(a, b)` to
/// `(b, c)`, from the differences `a - b` and `b - c` (weight `gain`):
/// `(c + g (c - b)) - (b + g (b - a))`.
pub fn extrapolation_change(a_minus_b: f64, b_minus_c: f64, gain: f64) -> f64 {
    (a_minus_b * gain - b_minus_c) - b_minus_c * gain
}

/// The extrapolation `R = 2 x_fine - x_coarse` of one sample, channel by
/// channel ([`richardson_minus`] with `y = 0`), its attitude extrapolated as
/// a rotation ([`richardson_attitude`]) from the samples' Euler angles.
pub fn richardson_sample(coarse: &Sample, fine: &Sample) -> Sample {
    extrapolated_sample(coarse, fine, &richardson_attitude(&coarse.attitude(), &fine.attitude()), 1.0)
}

/// The attitude `R = 2 q_fine - q_coarse` on the rotations: `q_fine` turned
/// on by the rotation from `q_coarse` to `q_fine` (each run's attitude a
/// point of one chart, [`rotation_between`]): no wrap, no gimbal lock.
pub fn richardson_attitude(
    q_coarse: &UnitQuaternion<f64>,
    q_fine: &UnitQuaternion<f64>,
) -> UnitQuaternion<f64> {
    attitude_of_gain(q_coarse, q_fine, 1.0)
}

/// [`richardson_attitude`] with the weight `gain` ([`richardson_gain`]):
/// `q_fine` turned on by `gain` times the rotation from `q_coarse`.
fn attitude_of_gain(
    q_coarse: &UnitQuaternion<f64>,
    q_fine: &UnitQuaternion<f64>,
    gain: f64,
) -> UnitQuaternion<f64> {
    q_fine * UnitQuaternion::from_scaled_axis(rotation_between(q_coarse, q_fine) * gain)
}

/// The sample of `R` with attitude `q_R`: every other channel extrapolated
/// as a number, the Euler angles those of `q_R`.
fn extrapolated_sample(coarse: &Sample, fine: &Sample, q_R: &UnitQuaternion<f64>, gain: f64) -> Sample {
    let mut values = [0.0; 16];
    for (v, &ch) in values.iter_mut().zip(&Channel::ALL) {
        *v = richardson_minus_of_order(fine.get(ch), ch.difference(coarse, fine), gain);
    }
    let mut r = Sample::from_values(fine.t, &values);
    let e = EulerAngles::from_rotation(q_R.to_rotation_matrix().matrix());
    (r.phi, r.theta, r.psi) = (e.phi, e.theta, e.psi);
    r
}

/// The extrapolated trajectory `2 x_fine - x_coarse`, its attitudes
/// extrapolated as rotations from the runs' own ([`richardson_attitude`]).
pub fn richardson(coarse: &Trajectory, fine: &Trajectory) -> Trajectory {
    richardson_of_order(coarse, fine, 1.0)
}

/// The extrapolated trajectory of an engine of `order` refined by halves,
/// `x_fine + g (x_fine - x_coarse)` ([`richardson_gain`]): what the verdict
/// judges ([`richardson`] for a first-order engine).
pub fn richardson_of_order(coarse: &Trajectory, fine: &Trajectory, order: f64) -> Trajectory {
    let gain = richardson_gain(order);
    let n = coarse.samples.len().min(fine.samples.len());
    let attitudes: Vec<UnitQuaternion<f64>> =
        (0..n).map(|k| attitude_of_gain(&coarse.attitude(k), &fine.attitude(k), gain)).collect();
    let samples = (0..n)
        .map(|k| extrapolated_sample(&coarse.samples[k], &fine.samples[k], &attitudes[k], gain))
        .collect();
    Trajectory { model: format!("{}-richardson", fine.model), samples, attitudes, ..fine.clone() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounding of the extrapolation of values of order one: a few ulps.
    const ROUNDING: f64 = 4.0 * f64::EPSILON;

    #[test]
    fn richardson_cancels_a_first_order_error_across_the_yaw_cut() {
        // Exact yaw just below pi; the coarse run is 2e, the fine e past it,
        // both wrapped to near -pi: the extrapolation is the exact value.
        let (exact, e) = (std::f64::consts::PI - 1e-3, 2e-3);
        let at = |psi: f64| {
            let mut s = Sample::from_values(0.0, &[0.0; 16]);
            s.psi = quadcog_plant::wrap_angle(psi);
            s
        };
        let r = richardson_sample(&at(exact + 2.0 * e), &at(exact + e));
        assert!(Channel::Psi.difference(&r, &at(exact)).abs() < ROUNDING, "R = {}", r.psi);
    }

    #[test]
    fn the_observed_order_of_a_first_order_sequence_is_one() {
        assert_eq!(observed_order(2.0, 1.0), 1.0);
        assert!(ORDER_BAND.contains(&observed_order(2.0, 1.0)));
        assert!(!ORDER_BAND.contains(&observed_order(4.0, 1.0)));
    }
}
