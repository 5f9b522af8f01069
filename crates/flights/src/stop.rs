//! A study stopped from outside it: a caller's Ctrl-C (the Python
//! package's `KeyboardInterrupt`) ends every run at its next tick.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use quadcog_plant::{BodyState, Input, MotorLoads, Plant};
use quadcog_vehicle::{Vehicle, VehiclePlant};

/// What a stopped run says: the fault its loop ends it with.
pub const STOPPED: &str = "stopped: the study was interrupted";

/// A request to stop a study ([`crate::Plan::stopped_by`]), set from any
/// thread. Once set, every run of the study ends at its next tick as a
/// fault ([`STOPPED`], a `RunError::Engine`), so that no verdict is given
/// on what flew: a stopped study is to be thrown away.
#[derive(Debug, Clone, Default)]
pub struct Stop(Arc<AtomicBool>);

impl Stop {
    /// A request not yet made.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every run to stop.
    pub fn request(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether a stop was asked for.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// One request is equal only to itself (its clones).
impl PartialEq for Stop {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// A plant that says [`STOPPED`] once its study is asked to stop, and is
/// its plant otherwise: every call passed on, so that a run not stopped is
/// bit for bit the run without it.
pub(crate) struct Stoppable {
    pub(crate) plant: Box<dyn VehiclePlant + Send>,
    pub(crate) stop: Stop,
}

impl Plant for Stoppable {
    fn name(&self) -> &str {
        self.plant.name()
    }
    fn set_state(&mut self, state: &BodyState) {
        self.plant.set_state(state);
    }
    fn state(&self) -> BodyState {
        self.plant.state()
    }
    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        self.plant.acting(command)
    }
    fn advance(&mut self, input: &Input, dt: f64) {
        self.plant.advance(input, dt);
    }
    fn fault(&self) -> Option<String> {
        self.plant.fault().or_else(|| self.stop.requested().then(|| STOPPED.to_owned()))
    }
}

impl VehiclePlant for Stoppable {
    fn vehicle(&self) -> &Vehicle {
        self.plant.vehicle()
    }
    fn carry(&mut self, vehicle: &Vehicle, state: &BodyState) {
        self.plant.carry(vehicle, state);
    }
}
