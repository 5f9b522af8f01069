//! An outside engine in quadcog's own process: a model written in Python
//! through the package (`crates/python`), judged exactly as an engine in a
//! process of its own is (the same hello, welcome, frames, checks and
//! faults), without the process or the pipes.

use crate::protocol::STATE_LEN;

/// One run of an in-process engine: it answers each of the protocol's
/// frames (reset, advance, carry: the values the pipe would carry, the
/// tag first) with a state frame, or says why it cannot.
pub trait Answerer: Send {
    /// The state frame answering `frame`, or what went wrong in one line.
    fn answer(&mut self, frame: &[f64]) -> Result<[f64; STATE_LEN], String>;
}

/// An engine that runs in quadcog's process ([`crate::Outside::in_process`]).
pub trait InProcess: Send + Sync + std::fmt::Debug {
    /// Starts one run from its hello line (the JSON the pipe would carry):
    /// the welcome line and the run's answerer, or why not in one line.
    fn start(&self, hello: &str) -> Result<(String, Box<dyn Answerer>), String>;
}
