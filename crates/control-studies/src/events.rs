//! What a payload change in flight does to the closed loop: for each event
//! of a scenario, the run with it against the same run without it (every
//! earlier event kept), so that the difference is the event's own
//! transient, with the controller compensating the payload-free mass (the
//! paper's case) and with it told the mass aboard (`nominal_mass = "true"`).

use quadcog_harness::BuildPlant;
use quadcog_harness::{Run, RunError, Trajectory};
use quadcog_plant::{BodyState, wrap_angle};
use quadcog_scenario::{NominalMass, Scenario};
use quadcog_vehicle::PayloadChange;

/// Recovery band of the altitude, m: the 2 % band of the scenarios' 1 m
/// step.
pub const ALTITUDE_BAND: f64 = 0.02;
/// Recovery band of the attitude, rad: 5 % of the 0.1 rad doublets.
pub const ATTITUDE_BAND: f64 = 0.005;
/// How long after each event its transient is followed, s: the altitude
/// loop (damping ratio 0.08) takes 40-46 s to settle to 2 % after the
/// step, so the run is extended to this long after the event if it ends
/// sooner.
pub const WINDOW: f64 = 60.0;

/// One event's transient under one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Transient {
    /// Index of the event in the scenario.
    pub event: usize,
    /// Its time, s.
    pub time: f64,
    /// `grasp` or `release`.
    pub kind: &'static str,
    /// What the controller compensates.
    pub controller: NominalMass,
    /// Largest |z difference| the event makes, m, signed.
    pub z_peak: f64,
    /// Time after the event from which the z difference stays inside
    /// [`ALTITUDE_BAND`], s; `None` if it is still outside when the
    /// [`WINDOW`] closes.
    pub z_recovery: Option<f64>,
    /// Largest attitude difference (roll or pitch) the event makes, rad,
    /// signed.
    pub attitude_peak: f64,
    /// As [`Self::z_recovery`] for the attitude and [`ATTITUDE_BAND`].
    pub attitude_recovery: Option<f64>,
    /// The difference over the window: (time after the event, z, roll,
    /// pitch), for the figures.
    pub difference: Vec<(f64, f64, f64, f64)>,
}

/// Signed value of largest magnitude.
fn peak(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |p: f64, x| if x.abs() > p.abs() { x } else { p })
}

/// Time after which `values` (at `times`) stay inside `band`.
fn recovery(times: &[f64], values: &[f64], band: f64) -> Option<f64> {
    match values.iter().rposition(|v| v.abs() > band) {
        None => Some(0.0),
        Some(k) if k + 1 < values.len() => Some(times[k + 1]),
        Some(_) => None,
    }
}

/// The transients of every event of `scenario` (equation model), with the
/// controller compensating the payload-free mass and the mass aboard.
pub fn transients(scenario: &Scenario) -> Result<Vec<Transient>, RunError> {
    let mut out = Vec::new();
    let ts = scenario.ts();
    for controller in [NominalMass::Nominal, NominalMass::True] {
        let base = scenario.with_nominal_mass(controller).expect("the vehicle's masses are positive");
        let run = |s: &Scenario| -> Result<Trajectory, RunError> {
            Run::record(
                s.build(quadcog_models::REFERENCE).as_mut(),
                s,
                &BodyState::at_rest_level(),
                &mut |_| {},
            )
            .completed()
        };
        for (i, event) in base.events().iter().enumerate() {
            // Later events are in neither run: the window runs to the end.
            let window = (WINDOW / ts).round() as u64;
            let long =
                base.with_duration((event.tick + window) as f64 * ts).expect("a whole number of periods");
            let with = run(&long.with_first_events(i + 1))?;
            let without = run(&long.with_first_events(i))?;
            let start = event.tick as usize;
            let end = with.samples.len();
            let difference: Vec<(f64, f64, f64, f64)> = (start..end.min(with.samples.len()))
                .map(|k| {
                    let (a, b) = (&with.samples[k], &without.samples[k]);
                    (
                        (k - start) as f64 * ts,
                        a.z - b.z,
                        wrap_angle(a.phi - b.phi),
                        wrap_angle(a.theta - b.theta),
                    )
                })
                .collect();
            let times: Vec<f64> = difference.iter().map(|d| d.0).collect();
            let z: Vec<f64> = difference.iter().map(|d| d.1).collect();
            let attitude: Vec<f64> =
                difference.iter().map(|d| if d.2.abs() > d.3.abs() { d.2 } else { d.3 }).collect();
            out.push(Transient {
                event: i,
                time: event.tick as f64 * ts,
                kind: match event.change {
                    PayloadChange::Grasp(_) => "grasp",
                    PayloadChange::Release => "release",
                },
                controller,
                z_peak: peak(z.iter().copied()),
                z_recovery: recovery(&times, &z, ALTITUDE_BAND),
                attitude_peak: peak(attitude.iter().copied()),
                attitude_recovery: recovery(&times, &attitude, ATTITUDE_BAND),
                difference,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovery_is_the_time_from_which_values_stay_inside() {
        let t = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(recovery(&t, &[0.5, 0.3, 0.01, 0.0], 0.02), Some(2.0));
        assert_eq!(recovery(&t, &[0.0, 0.0, 0.0, 0.0], 0.02), Some(0.0));
        assert_eq!(recovery(&t, &[0.5, 0.0, 0.0, 0.5], 0.02), None);
        assert_eq!(peak([0.1, -0.3, 0.2].into_iter()), -0.3);
    }
}
