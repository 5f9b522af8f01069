//! Outside engines as models: a simulator in its own process (MuJoCo,
//! Drake, a user's own), registered by a file `engines/<name>/engine.toml`
//! and driven in lockstep with the loop over its standard input and output
//! (docs/engines.md, the protocol).
//!
//! [`discover`] reads the engine files of some folders into [`EngineSpec`]s;
//! [`Outside`] is one as a [`quadcog_registry::Model`], which a program
//! registers beside the built-ins; its plant, built per run, starts the
//! engine's process, gives it the vehicle in the handshake and then sends
//! each tick's voltages and wind and reads back the state of O and the
//! acting thrusts. Its `Model::refusal` compares the [`Feature`]s a flight
//! asks for, and the controller period, with what the engine's file says,
//! so that a scenario an engine cannot fly is refused before any run. This is the one model crate that does I/O: it starts processes.
#![allow(non_snake_case)]

mod controller;
mod here;
pub use controller::{
    ControllerAnswerer, DEFAULT_CONTROLLER_TIMEOUT, HERE_NAME, HereController, InProcessController,
    PROCESS_NAME, ProcessController, ProcessSettings,
};
pub use here::{Answerer, InProcess};
mod plant;
pub use plant::FAULT_VARIABLE;
mod process;
pub use process::{end_all, end_idle};
mod protocol;
mod registration;
mod spec;

pub use protocol::{
    ADVANCE, CARRY, CLEAR, CONTROLLER_PROTOCOL, DEMAND_LEN, Feature, MANY_RUNS, MASS, MASS_LEN, NEXT,
    OLDEST_PROTOCOL, PROTOCOL_VERSION, RESET, STATE_LEN, TICK, TICK_LEN, engine_view,
};
pub use registration::{Outside, OutsideSettings};
pub use spec::{DEFAULT_SCREEN, DEFAULT_TIMEOUT, ENGINE_FILE, EngineError, EngineSpec, discover};
