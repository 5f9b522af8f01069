//! `quadcog._quadcog`, the Python package's native module: scenarios
//! (`scenario`), flights and studies (`flight`), a model written in
//! Python judged in-process (`model`), and the exceptions (`errors`).
//! The package's Python half (`python/quadcog/`) wraps what it returns in
//! its `Trajectory` and `Verdict` (docs/python.md).
//!
//! Every long call releases the GIL and stops within a tick of a Ctrl-C
//! (`interruptible`): the KeyboardInterrupt is raised, nothing is left
//! half-written.

use std::sync::Arc;
use std::time::Duration;

use pyo3::prelude::*;
use quadcog_flights::Stop;
use quadcog_registry::Registry;

mod control;
mod errors;
mod flight;
mod model;
mod scenario;

pub use errors::{EngineError, InputError, QuadcogError};

/// How often a long call, the GIL released, takes it back to ask whether
/// Python has a signal to handle (Ctrl-C): well within the second the
/// package promises, and rare enough to cost nothing.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a thread of its own with the GIL released, while this
/// thread asks Python for pending signals every [`SIGNAL_POLL`]: on Ctrl-C
/// the [`Stop`] given to `work` is requested, `work` is waited for (a
/// stopped study ends at its next tick), and the KeyboardInterrupt is
/// returned in place of what it made.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&Stop) -> T + Send) -> PyResult<T> {
    let stop = Stop::new();
    py.detach(|| {
        std::thread::scope(|s| {
            let handle = s.spawn(|| work(&stop));
            let mut signal: Option<PyErr> = None;
            while !handle.is_finished() {
                std::thread::park_timeout(SIGNAL_POLL);
                if signal.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.request();
                    signal = Some(e);
                }
            }
            let made = handle.join().map_err(|panic| {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                    .unwrap_or_default();
                QuadcogError::new_err(format!("internal error (a bug of quadcog): {what}"))
            });
            match signal {
                Some(e) => Err(e),
                None => made,
            }
        })
    })
}

/// The registry a call flies: the built-ins, the outside engines of the
/// data directory, `QUADCOG_ENGINES` and `folders`, the Python models
/// `here`, flying `models` (the built-ins when empty); and the scenario's
/// Python controller, if it has one.
fn registry(
    folders: &[std::path::PathBuf],
    here: &[model::PythonModel],
    models: &[String],
    controller: Option<Arc<control::PythonController>>,
) -> PyResult<Arc<Registry>> {
    for dir in folders {
        if !dir.is_dir() {
            return Err(InputError::new_err(format!("engines: {}: no such folder", dir.display())));
        }
    }
    let mut registry = quadcog_models::with_engines(folders).map_err(QuadcogError::new_err)?;
    if let Some(c) = controller {
        registry
            .register_controller(quadcog_engines::HereController(c))
            .map_err(|e| QuadcogError::new_err(e.to_string()))?;
    }
    // `models` (the built-ins when empty), and every Python model given.
    let mut flown = if models.is_empty() {
        quadcog_models::builtin().registered().into_iter().map(str::to_owned).collect()
    } else {
        models.to_vec()
    };
    for m in here {
        registry.register(m.model()).map_err(|e| InputError::new_err(format!("engines: {e}")))?;
        if !flown.iter().any(|n| n == m.name()) {
            flown.push(m.name().to_owned());
        }
    }
    let registry =
        quadcog_models::flying(&registry, &flown).map_err(|e| InputError::new_err(format!("models: {e}")))?;
    Ok(Arc::new(registry))
}

/// `text` (JSON) as Python values.
pub(crate) fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// The native half of the `quadcog` package.
#[pymodule]
fn _quadcog(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("QuadcogError", py.get_type::<QuadcogError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("EngineError", py.get_type::<EngineError>())?;
    m.add("__version__", quadcog::common::VERSION)?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<flight::Study>()?;
    m.add_function(wrap_pyfunction!(scenario::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::data_dir, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::inspect, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::check, m)?)?;
    m.add_function(wrap_pyfunction!(flight::fly, m)?)?;
    m.add_function(wrap_pyfunction!(flight::compare, m)?)?;
    Ok(())
}
