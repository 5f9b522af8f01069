//! A model written in Python, judged in-process exactly as an outside
//! engine is (`quadcog_engines::Outside::in_process`): the same hello, the
//! same frames and checks, a Python call in place of each pipe exchange.
//!
//! The class's shape (docs/python.md): class attributes `name` (a model
//! name: lower-case letters, digits, '-'), `order` (of accuracy in its
//! step), `dt` (its step at refinement 1, s), `features` (what it flies
//! beyond a rigid body under four thrusts: the engines' feature names) and
//! `version`; `__init__(self, hello)` (the hello as a dict: the vehicle,
//! the step of this run, the files); `reset(state)`, `advance(ts,
//! voltages, wind)` and `carry(mass, p_OC_B, I_C_B, state)`, each
//! returning the 17 values of a state frame.

use std::sync::Arc;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use quadcog_engines::{ADVANCE, Answerer, CARRY, InProcess, Outside, PROTOCOL_VERSION, RESET, STATE_LEN};

use crate::errors::{self, raised};

/// A model class written in Python, ready to register.
pub(crate) struct PythonModel {
    spec: quadcog_engines::EngineSpec,
    class: Arc<Py<PyAny>>,
    version: String,
}

/// The class attribute `name` of `class`, or the input error naming it.
fn attribute<'py, T: FromPyObjectOwned<'py>>(
    class: &Bound<'py, PyAny>,
    who: &str,
    name: &str,
) -> PyResult<T> {
    let value = class.getattr(name).map_err(|_| {
        errors::input(
            class.py(),
            format!("engines: the model class {who} has no attribute {name:?}"),
            None,
            Some(name.into()),
        )
    })?;
    value.extract::<T>().map_err(|e| {
        let e: PyErr = e.into();
        errors::input(
            class.py(),
            format!("engines: the model class {who}: {name}: {e}"),
            None,
            Some(name.into()),
        )
    })
}

impl PythonModel {
    /// The model of `class`, its attributes checked as an engine file's
    /// fields are.
    pub(crate) fn of(py: Python<'_>, class: &Bound<'_, PyAny>) -> PyResult<Self> {
        let who: String =
            class.getattr("__qualname__").and_then(|n| n.extract()).unwrap_or_else(|_| class.to_string());
        let name: String = attribute(class, &who, "name")?;
        let order: f64 = attribute(class, &who, "order")?;
        let dt: f64 = attribute(class, &who, "dt")?;
        let features: Vec<String> =
            if class.hasattr("features")? { attribute(class, &who, "features")? } else { Vec::new() };
        let version: String =
            if class.hasattr("version")? { attribute(class, &who, "version")? } else { "0".into() };
        for method in ["reset", "advance"] {
            if !class.hasattr(method)? {
                return Err(errors::input(
                    py,
                    format!("engines: the model class {who} has no method {method}()"),
                    None,
                    Some(method.into()),
                ));
            }
        }
        // Checked as an engine file is: the same fields, the same bounds.
        let mut file = toml::Table::new();
        file.insert("name".into(), name.into());
        file.insert("command".into(), toml::Value::Array(vec!["(in-process)".into()]));
        file.insert("order".into(), order.into());
        file.insert("dt".into(), dt.into());
        file.insert("features".into(), toml::Value::Array(features.into_iter().map(Into::into).collect()));
        let path = std::path::PathBuf::from(format!("{who}/engine.toml"));
        let spec =
            quadcog_engines::EngineSpec::from_toml_str(&file.to_string(), &path).map_err(|e| match e {
                quadcog_engines::EngineError::Field(f) => errors::input(
                    py,
                    format!("engines: the model class {who}: {}: {}", f.field, f.problem),
                    None,
                    Some(f.field),
                ),
                other => errors::input(py, format!("engines: the model class {who}: {other}"), None, None),
            })?;
        Ok(Self { spec, class: Arc::new(class.clone().unbind()), version })
    }

    /// Its model name.
    pub(crate) fn name(&self) -> &str {
        &self.spec.name
    }

    /// The model to register.
    pub(crate) fn model(&self) -> Outside {
        let starter =
            Starter { class: self.class.clone(), spec: self.spec.clone(), version: self.version.clone() };
        Outside::in_process(self.spec.clone(), Arc::new(starter))
    }
}

/// Starts runs of a Python model class: an instance a run.
struct Starter {
    class: Arc<Py<PyAny>>,
    spec: quadcog_engines::EngineSpec,
    version: String,
}

impl std::fmt::Debug for Starter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the Python model {}", self.spec.name)
    }
}

impl InProcess for Starter {
    fn start(&self, hello: &str) -> Result<(String, Box<dyn Answerer>), String> {
        Python::attach(|py| {
            let hello = crate::from_json(py, hello).map_err(|e| raised(py, "the hello", e))?;
            let instance = self.class.bind(py).call1((hello,)).map_err(|e| raised(py, "__init__()", e))?;
            let welcome = serde_json::json!({
                "protocol": PROTOCOL_VERSION,
                "engine": self.spec.name,
                "version": self.version,
                "order": self.spec.order,
                "features": self.spec.features,
            });
            let answerer: Box<dyn Answerer> = Box::new(Run { instance: instance.unbind() });
            Ok((welcome.to_string(), answerer))
        })
    }
}

/// One run: the instance of the class.
struct Run {
    instance: Py<PyAny>,
}

/// `values` as a new numpy array.
fn array<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// A state frame from what a Python call returned: any sequence of 17
/// numbers (a numpy array read in place).
fn state_frame(answer: &Bound<'_, PyAny>) -> Result<[f64; STATE_LEN], String> {
    let values: Vec<f64> = match answer.extract::<PyReadonlyArray1<'_, f64>>() {
        Ok(a) => a.as_slice().map(<[f64]>::to_vec).unwrap_or_else(|_| a.as_array().to_vec()),
        Err(_) => answer.extract().map_err(|_| {
            format!(
                "answered {}, not a sequence of {STATE_LEN} numbers",
                answer.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            )
        })?,
    };
    values
        .try_into()
        .map_err(|v: Vec<f64>| format!("answered {} numbers, not the {STATE_LEN} of a state frame", v.len()))
}

impl Answerer for Run {
    fn answer(&mut self, frame: &[f64]) -> Result<[f64; STATE_LEN], String> {
        Python::attach(|py| {
            let me = self.instance.bind(py);
            let (call, answer) = match frame[0] {
                t if t == RESET => ("reset()", me.call_method1("reset", (array(py, &frame[1..14]),))),
                t if t == ADVANCE => (
                    "advance()",
                    me.call_method1("advance", (frame[1], array(py, &frame[2..6]), array(py, &frame[6..9]))),
                ),
                t if t == CARRY => (
                    "carry()",
                    me.call_method1(
                        "carry",
                        (
                            frame[1],
                            array(py, &frame[2..5]),
                            array(py, &frame[5..11]),
                            array(py, &frame[11..24]),
                        ),
                    ),
                ),
                other => return Err(format!("quadcog sent a frame of tag {other}, which no model answers")),
            };
            let answer = answer.map_err(|e| raised(py, call, e))?;
            state_frame(&answer).map_err(|e| format!("{call} {e}"))
        })
    }
}
