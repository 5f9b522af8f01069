//! What a control law is to the loop: the demand at a tick, its state,
//! and what it is told of the payload.

use quadcog_plant::EulerAngles;

use crate::output::{Demand, Measurement};
use crate::reference::Reference;

/// A control law: at each tick it reads the reference and what was sensed
/// of the body origin O and asks for a collective thrust along +z of {B}
/// and moments about O in {B} ([`Demand`]); the mixer of its
/// [`crate::Controller`] turns the demand into motor voltages and the
/// clamps, which are the pilot's decisions a verdict shares, whatever law
/// computed the demand. A law is deterministic: the same ticks give the
/// same demands, bit for bit, in every run of a verdict.
pub trait ControlLaw: std::fmt::Debug + Send + Sync {
    /// Its name, as a scenario's `[controller] kind` writes it.
    fn name(&self) -> &str;

    /// The demand at this tick (its state advances). `pilot` is the
    /// Euler angles a pilot sensed at this tick, when the run follows one:
    /// a law that wraps angle errors takes them on the pilot's branch
    /// (where the vehicle turns through pi the sensed angle jumps by
    /// 2 pi); a law without a wrapped error ignores it.
    fn demand(&mut self, reference: &Reference, sensed: &Measurement, pilot: Option<&EulerAngles>) -> Demand;

    /// Compensates `mass`, kg, from now on (a payload-aware controller
    /// told of a grasp or a release); its state is kept. A mass that is not
    /// positive and finite is ignored (the scenario validates it).
    fn set_nominal_mass(&mut self, mass: f64);

    /// Its internal state (the PID's four integrators), for a closed loop
    /// linearised with it; a law without state keeps the default, none.
    fn state(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Replaces its internal state; `state` has [`ControlLaw::state`]'s
    /// length (a longer or shorter one is a programming error and leaves
    /// the law as it was).
    fn set_state(&mut self, state: &[f64]) {
        let _ = state;
    }

    /// Its state cleared: the law as built.
    fn reset(&mut self) {}

    /// The motor voltages its last demand stands for, V, when the law
    /// commands the motors itself (an autopilot's motor outputs): the
    /// controller then flies these, unmixed, through the clamps, and
    /// records the demand its mixer's forward map makes of them
    /// ([`crate::Mixer::demand_of`]). A law that asks for thrust and
    /// moments keeps the default, none.
    fn motor_voltages(&self) -> Option<[f64; quadcog_plant::MOTOR_COUNT]> {
        None
    }

    /// Why it could not give its last demand, if it could not (an outside
    /// controller that stalled, crashed or broke its protocol): its demand
    /// is then not finite, and the run stops at that tick with these
    /// words. A law that cannot fail keeps the default, none.
    fn fault(&self) -> Option<String> {
        None
    }

    /// A copy of it, state and all.
    fn boxed_clone(&self) -> Box<dyn ControlLaw>;
}

impl Clone for Box<dyn ControlLaw> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}
