//! How well a study's reference run followed its references: the flight's
//! quality, which is the controller's business and not the verdict's (a
//! controller bug flies every model alike: docs/controllers.md).

use quadcog_harness::Trajectory;
use quadcog_plant::wrap_angle;
use quadcog_scenario::Scenario;

/// RMS tracking errors of one run over its whole flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracking {
    /// Of the altitude, m.
    pub altitude_rms: f64,
    /// Of the horizontal position, m, where the reference sets one (a path,
    /// or x or y signals); `None` where it sets none (the paper's PID holds
    /// no horizontal position).
    pub horizontal_rms: Option<f64>,
    /// Of the yaw (wrapped), rad.
    pub yaw_rms: f64,
}

/// The tracking errors of `run`, a flight of `scenario`.
pub fn tracking(scenario: &Scenario, run: &Trajectory) -> Tracking {
    let schedule = scenario.schedule();
    let horizontal =
        schedule.path.is_some() || !schedule.x.segments.is_empty() || !schedule.y.segments.is_empty();
    let n = run.samples.len().max(1) as f64;
    let (mut z, mut xy, mut psi) = (0.0, 0.0, 0.0);
    for (k, s) in run.samples.iter().enumerate() {
        let r = schedule.at(k as u64);
        z += (s.z - r.z).powi(2);
        xy += (s.x - r.x).powi(2) + (s.y - r.y).powi(2);
        psi += wrap_angle(s.psi - r.psi).powi(2);
    }
    Tracking {
        altitude_rms: (z / n).sqrt(),
        horizontal_rms: horizontal.then(|| (xy / n).sqrt()),
        yaw_rms: (psi / n).sqrt(),
    }
}
