//! The controller of docs/model.md section 4, identical for every model:
//! a control law ([`ControlLaw`]: the paper's [`Pid`] by default), a mixer
//! ([`Mixer`]: the paper's, or the vehicle's own allocation inverted) and
//! the voltage clamps, in a [`Controller`].
//!
//! The paper's law is a discrete PID at `Ts = 1 ms` with zero-order hold. Each tick reads the
//! sensed state of the body origin O and, per channel with error
//! `e = ref - measured`, computes
//!
//! ```text
//! I_k = I_(k-1) + e_k Ts
//! out = kp e_k + ki I_k - kd (measured rate)      (derivative on measurement)
//! ```
//!
//! Altitude gives the collective thrust `T = (m_nom g + out) / (cos phi cos theta)`
//! with the **nominal** mass (the controller does not know the payload); roll,
//! pitch and yaw give the moments `tau_x, tau_y, tau_z` (yaw error wrapped to
//! (-pi, pi]). The mixer inverts `tau_x = l (F4 - F2)`, `tau_y = l (F3 - F1)`,
//! `tau_z = k (F2 + F4 - F1 - F3)` with `k = c / a`; voltages are clamped to
//! the actuator's limits and the applied thrusts and reaction torques are
//! recomputed from the clamped voltages.
//!
//! References are functions of the integer tick `k` ([`ReferenceSchedule`]),
//! never of an accumulated time.
//!
//! ```
//! use quadcog_controller::{Controller, ControllerConfig, Measurement, ReferenceSchedule};
//! use quadcog_plant::BodyState;
//! use quadcog_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! let mut controller = Controller::new(ControllerConfig::paper(&vehicle));
//! let schedule = ReferenceSchedule::paper();
//! let at_rest = Measurement::from(&BodyState::at_rest_level());
//! let out = controller.tick(&schedule.at(0), &at_rest);
//! // At rest on the reference, each motor carries a quarter of m_nom g.
//! assert!((out.loads.thrust[0] - 1.61 * 9.81 / 4.0).abs() < 1e-12);
//! ```

#![allow(non_snake_case)]

mod controller;
mod geometric;
mod law;
mod mixer;
mod output;
mod path;
mod pid;
mod reference;

pub use controller::Controller;
pub use geometric::{GEOMETRIC_NAME, Geometric, GeometricGains};
pub use law::ControlLaw;
pub use mixer::{MIN_ALLOCATION_CONDITION, Mixer, MixerKind, allocation_condition};
pub use output::{Clamp, ControlOutput, Demand, Measurement};
pub use path::{AttitudeReference, FlightPath, PathKind, PathPoint, Waypoint};
pub use pid::{ControllerConfig, Gains, Integrators, PID_NAME, Pid, PidGains};
pub use reference::{Reference, ReferenceSchedule, Segment, Signal};
