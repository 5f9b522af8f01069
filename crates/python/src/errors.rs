//! The package's exceptions: every error of quadcog is one of them, with
//! the one line the command line would print.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use quadcog_scenario::ScenarioError;
use quadcog_vehicle::VehicleError;

create_exception!(
    quadcog,
    QuadcogError,
    PyException,
    "An error of quadcog: its message is the one line the command line prints."
);
create_exception!(
    quadcog,
    InputError,
    QuadcogError,
    "A scenario, vehicle or argument that cannot be flown: `file` names the file (or None), `field` the dotted field \
     path in it (or None)."
);
create_exception!(
    quadcog,
    EngineError,
    QuadcogError,
    "An outside engine, a model written in Python or an outside controller failed: it crashed, stalled, raised, or \
     answered what the protocol does not allow. No verdict is given."
);

/// The input error `message`, naming `file` and `field`.
pub(crate) fn input(py: Python<'_>, message: String, file: Option<String>, field: Option<String>) -> PyErr {
    let err = InputError::new_err(message);
    let value = err.value(py);
    // Setting an attribute of a fresh exception does not fail.
    let _ = value.setattr("file", file);
    let _ = value.setattr("field", field);
    err
}

/// The input error of a scenario that cannot be read: its file and its
/// field where it names them.
pub(crate) fn scenario(py: Python<'_>, e: &ScenarioError) -> PyErr {
    let file = match e {
        ScenarioError::Field(f) | ScenarioError::Vehicle(VehicleError::Field(f)) => Some(f.origin.clone()),
        ScenarioError::Io(r) | ScenarioError::Vehicle(VehicleError::Io(r)) => {
            Some(r.origin.display().to_string())
        }
        ScenarioError::Unknown { .. } => None,
    };
    let message = quadcog_input::shorten_numbers(&e.to_string().replace('\n', " "));
    input(py, message, file, e.field().map(str::to_owned))
}

/// The input error of what the command line's loaders refused in
/// `file`: the one line they say.
pub(crate) fn loading(py: Python<'_>, e: &anyhow::Error, file: &str) -> PyErr {
    input(py, quadcog::common::one_line(e), Some(file.to_owned()), None)
}

/// A quadcog error of `e`: the one line the command line would print.
pub(crate) fn of(e: &anyhow::Error) -> PyErr {
    QuadcogError::new_err(quadcog::common::one_line(e))
}

/// `e` in one line, as Python names it (`ValueError: ...`), with the call
/// it came from.
pub(crate) fn raised(py: Python<'_>, call: &str, e: PyErr) -> String {
    let at = e
        .traceback(py)
        .and_then(|tb| {
            let mut tb = tb.into_any();
            while let Some(next) = tb.getattr("tb_next").ok().filter(|n| !n.is_none()) {
                tb = next;
            }
            let line: u32 = tb.getattr("tb_lineno").ok()?.extract().ok()?;
            let file: String = tb
                .getattr("tb_frame")
                .ok()?
                .getattr("f_code")
                .ok()?
                .getattr("co_filename")
                .ok()?
                .extract()
                .ok()?;
            Some(format!(" ({file}:{line})"))
        })
        .unwrap_or_default();
    format!("raised in {call}: {e}{at}")
}
