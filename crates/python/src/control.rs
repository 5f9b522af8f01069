//! A controller class written in Python, flown in-process as an outside
//! controller in a process is (`quadcog_engines::HereController`): the
//! package's `quadcog._control` drives it with the shipped
//! `quadcog_controller` helper's decoding, so that one class serves both
//! ways (examples/outside_controller/pd.py).

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyTuple;
use quadcog_engines::{ControllerAnswerer, DEMAND_LEN, InProcessController};

use crate::errors::{self, raised};

/// A controller class written in Python, ready to register.
pub(crate) struct PythonController {
    class: Py<PyAny>,
    who: String,
}

impl std::fmt::Debug for PythonController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the Python controller {}", self.who)
    }
}

impl PythonController {
    /// The controller of `class` (a `quadcog_controller.Controller`: its
    /// `demand`, and `set_mass` and `clear`).
    pub(crate) fn of(py: Python<'_>, class: &Bound<'_, PyAny>) -> PyResult<Arc<Self>> {
        let who: String =
            class.getattr("__qualname__").and_then(|n| n.extract()).unwrap_or_else(|_| class.to_string());
        if !class.is_instance_of::<pyo3::types::PyType>() {
            return Err(errors::input(py, format!("with_controller: {who} is not a class"), None, None));
        }
        for needed in ["demand", "set_mass", "clear", "name", "version", "output"] {
            if !class.hasattr(needed)? {
                return Err(errors::input(
                    py,
                    format!(
                        "with_controller: the class {who} has no {needed} (derive it from quadcog_controller.Controller)"
                    ),
                    None,
                    Some(needed.into()),
                ));
            }
        }
        Ok(Arc::new(Self { class: class.clone().unbind(), who }))
    }
}

impl InProcessController for PythonController {
    fn describe(&self) -> String {
        format!("the Python controller {}", self.who)
    }

    fn start(&self, hello: &str) -> Result<(String, Box<dyn ControllerAnswerer>), String> {
        Python::attach(|py| {
            let driver =
                py.import("quadcog._control").map_err(|e| raised(py, "import quadcog._control", e))?;
            let started = driver
                .call_method1("start", (self.class.bind(py), hello))
                .map_err(|e| raised(py, "__init__()", e))?;
            let (welcome, controller): (String, Py<PyAny>) =
                started.extract().map_err(|e: PyErr| raised(py, "__init__()", e))?;
            let law: Box<dyn ControllerAnswerer> = Box::new(Law { controller, driver: driver.unbind() });
            Ok((welcome, law))
        })
    }
}

/// One run's controller and the driver that asks it.
struct Law {
    controller: Py<PyAny>,
    driver: Py<PyModule>,
}

impl ControllerAnswerer for Law {
    fn answer(&mut self, frame: &[f64]) -> Result<Option<[f64; DEMAND_LEN]>, String> {
        Python::attach(|py| {
            let values = PyTuple::new(py, frame).map_err(|e| raised(py, "a frame", e))?;
            let answer = self
                .driver
                .bind(py)
                .call_method1("answer", (self.controller.bind(py), values))
                .map_err(|e| raised(py, "demand()", e))?;
            if answer.is_none() {
                return Ok(None);
            }
            let values: Vec<f64> = answer.extract().map_err(|e: PyErr| raised(py, "demand()", e))?;
            let values: [f64; DEMAND_LEN] = values
                .try_into()
                .map_err(|v: Vec<f64>| format!("demand() answered {} numbers, not {DEMAND_LEN}", v.len()))?;
            Ok(Some(values))
        })
    }
}
