//! `quadcog.Scenario`: a shipped scenario or a scenario file, resolved,
//! with its changed copies; the shipped list; a vehicle's inspection and
//! conventions.

use std::sync::Arc;

use nalgebra::Vector3;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadcog::common::{DEFAULT_MAX_DURATION, DEFAULT_MAX_STEPS, Invocation};
use quadcog_registry::Registry;
use quadcog_vehicle::Payload;

use crate::control::PythonController;
use crate::errors;

/// A change made to a scenario after it was read, replayed when the
/// scenario is resolved again in a call's own registry.
#[derive(Debug, Clone)]
enum Edit {
    /// `with_payload`: a payload of mass (kg) at p_OL_B (m), or none.
    Payload(Option<(f64, [f64; 3])>),
    /// `with_duration`, s.
    Duration(f64),
    /// `with_controller`: a controller class written in Python.
    Controller(Arc<PythonController>),
}

/// A scenario: the vehicle and its payload, the controller, the reference,
/// the events and the wind, the models it flies and their steps.
///
/// `Scenario.load(name_or_path)` reads a shipped scenario by name
/// (`quadcog.scenarios()` lists them) or a scenario file. A scenario is a
/// value: `with_payload` and `with_duration` return changed copies.
#[pyclass(module = "quadcog", frozen)]
pub struct Scenario {
    /// The name or path it was loaded from.
    source: String,
    /// The changes made since, in order.
    edits: Vec<Edit>,
    /// Resolved in the default registry.
    pub(crate) inner: quadcog_scenario::Scenario,
}

/// What the command line's loaders are given: `registry`, the data
/// directory made ready, and the command line's default limits.
pub(crate) fn invocation(registry: Arc<Registry>) -> anyhow::Result<Invocation> {
    Ok(Invocation {
        registry,
        data: quadcog_shipped::ready()?,
        max_duration: DEFAULT_MAX_DURATION,
        max_steps: DEFAULT_MAX_STEPS,
    })
}

/// The default registry: the built-ins and every outside engine found,
/// flying the built-ins; with the controller of `edits`, if any.
fn default_registry(edits: &[Edit]) -> PyResult<Arc<Registry>> {
    crate::registry(&[], &[], &[], controller_of(edits))
}

/// The controller class the last `with_controller` of `edits` set.
fn controller_of(edits: &[Edit]) -> Option<Arc<PythonController>> {
    edits.iter().rev().find_map(|e| match e {
        Edit::Controller(c) => Some(Arc::clone(c)),
        _ => None,
    })
}

impl Scenario {
    /// `source` with `edits` applied, resolved in `registry`.
    fn resolve(py: Python<'_>, source: &str, edits: &[Edit], registry: Arc<Registry>) -> PyResult<Self> {
        // Read for its typed error (the file and the field), then held to
        // the command line's limits.
        let mut scenario = quadcog_scenario::Scenario::resolve_in(source, &registry)
            .map_err(|e| errors::scenario(py, &e))?;
        let cx = invocation(registry).map_err(|e| errors::of(&e))?;
        quadcog::common::within_limits(&scenario, &cx)
            .map_err(|e| errors::loading(py, &e, &scenario.origin().display().to_string()))?;
        for edit in edits {
            scenario = match edit {
                Edit::Payload(None) => scenario.with_payload(None),
                Edit::Payload(Some((mass, p))) => {
                    let payload = Payload::new(*mass, Vector3::from(*p)).map_err(|e| {
                        errors::input(py, format!("with_payload: {e}"), None, Some(e.field.clone()))
                    })?;
                    scenario.check_payload(&payload, "with_payload").map_err(|e| errors::scenario(py, &e))?;
                    scenario.with_payload(Some(&payload))
                }
                Edit::Duration(d) => scenario.with_duration(*d).map_err(|e| {
                    errors::input(py, format!("with_duration: {e}"), None, Some("duration".into()))
                })?,
                Edit::Controller(_) => scenario.with_controller(quadcog_engines::HERE_NAME).map_err(|e| {
                    errors::input(py, format!("with_controller: {e}"), None, Some(e.field.clone()))
                })?,
            };
        }
        Ok(Self { source: source.to_owned(), edits: edits.to_vec(), inner: scenario })
    }

    /// The controller class `with_controller` set, if any: a call's
    /// registry holds it.
    pub(crate) fn controller(&self) -> Option<Arc<PythonController>> {
        controller_of(&self.edits)
    }

    /// This scenario resolved again in `registry` (a call's own models).
    pub(crate) fn in_registry(
        &self,
        py: Python<'_>,
        registry: Arc<Registry>,
    ) -> PyResult<quadcog_scenario::Scenario> {
        Ok(Self::resolve(py, &self.source, &self.edits, registry)?.inner)
    }

    fn edited(&self, py: Python<'_>, edit: Edit) -> PyResult<Self> {
        let mut edits = self.edits.clone();
        edits.push(edit);
        let registry = default_registry(&edits)?;
        Self::resolve(py, &self.source, &edits, registry)
    }
}

#[pymethods]
impl Scenario {
    /// Reads a shipped scenario by name (see `quadcog.scenarios()`) or a
    /// scenario file by path. Raises `quadcog.InputError` naming the file
    /// and the field when it cannot be flown.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: std::path::PathBuf) -> PyResult<Self> {
        let source = name_or_path.to_string_lossy().into_owned();
        Self::resolve(py, &source, &[], default_registry(&[])?)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Its one-line description.
    #[getter]
    fn description(&self) -> &str {
        self.inner.description()
    }

    /// The file it was read from.
    #[getter]
    fn origin(&self) -> String {
        self.inner.origin().display().to_string()
    }

    /// The simulated time it flies, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.ticks() as f64 * self.inner.ts()
    }

    /// The controller period Ts, s.
    #[getter]
    fn ts(&self) -> f64 {
        self.inner.ts()
    }

    /// The controller periods it flies (the samples are one more).
    #[getter]
    fn ticks(&self) -> u64 {
        self.inner.ticks()
    }

    /// The models it flies, the reference (equations) first.
    #[getter]
    fn models(&self) -> Vec<String> {
        self.inner.models().iter().map(|m| m.name().to_owned()).collect()
    }

    /// The payload at the start: `(mass kg, (x, y, z) m)`, its position
    /// p_OL_B in the body frame {B} from the body origin O; None without one.
    #[getter]
    fn payload(&self) -> Option<(f64, (f64, f64, f64))> {
        self.inner.payload().map(|p| {
            let l = p.p_OL_B();
            (p.mass(), (l.x, l.y, l.z))
        })
    }

    /// The vehicle with its payload aboard, as `quadcog inspect --json`
    /// says it (a dict: mass, the CoG p_OC_B, the inertia about O and about
    /// the CoG, the principal axes, the rotors, the parts; SI units).
    #[getter]
    fn vehicle<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        inspection(py, self.inner.vehicle())
    }

    /// The reference at every tick, a dict of numpy arrays: `t` (N,) s;
    /// `position` (N,3) x, y, z of O in the ground frame {G}, m (z up);
    /// `euler` (N,3) phi, theta, psi, rad (Z-Y-X: roll, pitch, yaw);
    /// `velocity` and `acceleration` (N,3) of O in {G}, m/s and m/s^2 (the
    /// feed-forward of a path; zero for set points). N = ticks + 1.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.inner.ticks() + 1;
        let (mut t, mut p, mut e, mut v, mut a) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let schedule = self.inner.schedule();
        for k in 0..n {
            let r = schedule.at(k);
            t.push(k as f64 * self.inner.ts());
            p.extend([r.x, r.y, r.z]);
            e.extend([r.phi, r.theta, r.psi]);
            v.extend(r.v_G.iter().copied());
            a.extend(r.a_G.iter().copied());
        }
        let d = PyDict::new(py);
        d.set_item("t", t.into_pyarray(py))?;
        for (key, values) in [("position", p), ("euler", e), ("velocity", v), ("acceleration", a)] {
            d.set_item(key, columns(py, values, 3)?)?;
        }
        Ok(d)
    }

    /// A copy carrying a payload of `mass` kg at `position` (x, y, z) m in
    /// the body frame {B} from O, or none (`mass=None`); references and
    /// gains stay, the controller's nominal mass follows the scenario's
    /// setting.
    #[pyo3(signature = (mass, position=(0.0, 0.0, 0.0)))]
    fn with_payload(&self, py: Python<'_>, mass: Option<f64>, position: (f64, f64, f64)) -> PyResult<Self> {
        let (x, y, z) = position;
        self.edited(py, Edit::Payload(mass.map(|m| (m, [x, y, z]))))
    }

    /// A copy flown by the controller class `controller` (a
    /// `quadcog_controller.Controller`: its `demand(tick, m, r, pilot)`,
    /// `set_mass`, `clear`), in this process: the same class a scenario's
    /// `[controller] kind = "process"` flies in a process of its own, its
    /// frames calls instead (docs/controllers.md). The scenario's mixer and
    /// gains stay.
    fn with_controller(&self, py: Python<'_>, controller: Bound<'_, PyAny>) -> PyResult<Self> {
        let class = PythonController::of(py, &controller)?;
        self.edited(py, Edit::Controller(class))
    }

    /// A copy flying only the first `seconds` s (a whole number of
    /// controller periods; its events and wind within them).
    fn with_duration(&self, py: Python<'_>, seconds: f64) -> PyResult<Self> {
        self.edited(py, Edit::Duration(seconds))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}: {} s, models {})",
            self.inner.name(),
            quadcog_input::short(self.duration()),
            self.models().join(", ")
        )
    }
}

/// `values`, `width` to a row, as an (N, width) numpy array: the vector
/// handed to numpy without a copy, then viewed in rows.
pub(crate) fn columns<'py>(py: Python<'py>, values: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = values.len() / width;
    let flat: Bound<'py, PyArray1<f64>> = values.into_pyarray(py);
    Ok(flat.reshape([rows, width])?.into_any())
}

fn inspection<'py>(py: Python<'py>, vehicle: &quadcog_vehicle::Vehicle) -> PyResult<Bound<'py, PyAny>> {
    let report = quadcog_interop::inspect(vehicle);
    let text = serde_json::to_string(&report).map_err(|e| crate::QuadcogError::new_err(e.to_string()))?;
    crate::from_json(py, &text)
}

/// The shipped scenarios: `(name, description)` pairs, as `quadcog
/// scenarios` lists them.
#[pyfunction]
pub fn scenarios(py: Python<'_>) -> PyResult<Vec<(String, String)>> {
    let registry = default_registry(&[])?;
    quadcog_shipped::ready().map_err(|e| errors::of(&e))?;
    quadcog_scenario::shipped_names()
        .into_iter()
        .map(|name| {
            let s = quadcog_scenario::Scenario::resolve_in(&name, &registry)
                .map_err(|e| errors::scenario(py, &e))?;
            Ok((name, s.description().to_owned()))
        })
        .collect()
}

/// The data directory the package reads (its scenarios, vehicles, goldens
/// and outside engines): `QUADCOG_DATA`, or its own unpacked copy.
#[pyfunction]
pub fn data_dir() -> PyResult<String> {
    let dir = quadcog_shipped::ready().map_err(|e| errors::of(&e))?;
    Ok(dir.root.display().to_string())
}

/// A vehicle's composite mass properties, as `quadcog inspect --json`
/// says them: `vehicle` is a vehicle file, or a shipped scenario's name or a
/// scenario file (its vehicle with its payload aboard).
#[pyfunction]
pub fn inspect<'py>(py: Python<'py>, vehicle: std::path::PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let cx = invocation(default_registry(&[])?).map_err(|e| errors::of(&e))?;
    let arg = vehicle.to_string_lossy();
    let (v, _) = quadcog::common::load_vehicle(&cx, &arg).map_err(|e| errors::loading(py, &e, &arg))?;
    inspection(py, &v)
}

/// A vehicle's conventions before any flight, as `quadcog check --json`
/// says them: a dict with `holds` (whether every check holds) and each
/// configuration's findings. `vehicle`: a vehicle file, or a shipped
/// scenario's name or a scenario file (every configuration it flies).
#[pyfunction]
pub fn check<'py>(py: Python<'py>, vehicle: std::path::PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let cx = invocation(default_registry(&[])?).map_err(|e| errors::of(&e))?;
    let arg = vehicle.to_string_lossy();
    let (text, _) = quadcog::cmd::check::json(&arg, &[], &cx).map_err(|e| errors::loading(py, &e, &arg))?;
    crate::from_json(py, &text)
}
