//! `quadcog.fly` (one model through a scenario, numpy arrays) and
//! `quadcog.compare` (every model through the verdict: a [`Study`]).

use std::ops::ControlFlow;
use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadcog_flights::{Depth, Plan, Stop, run_plan};
use quadcog_harness::{Observer, Step, simulate};
use quadcog_plant::BodyState;
use quadcog_verdict::DEFAULT_MAX_LEVELS;

use crate::errors;
use crate::model::PythonModel;
use crate::scenario::{Scenario, columns, invocation};
use crate::{EngineError, QuadcogError, interruptible};

/// The `engines` argument: folders of outside engines (each
/// `NAME/engine.toml`, or one engine's folder) and models written in
/// Python (classes).
fn engines_of(
    py: Python<'_>,
    engines: Option<Vec<Bound<'_, PyAny>>>,
) -> PyResult<(Vec<PathBuf>, Vec<PythonModel>)> {
    let (mut folders, mut here) = (Vec::new(), Vec::new());
    for e in engines.unwrap_or_default() {
        if e.is_instance_of::<pyo3::types::PyType>() {
            here.push(PythonModel::of(py, &e)?);
        } else {
            let path: PathBuf = e.extract().map_err(|_| {
                errors::input(
                    py,
                    format!("engines: {e}: neither a folder of outside engines nor a model class"),
                    None,
                    Some("engines".into()),
                )
            })?;
            folders.push(path);
        }
    }
    Ok((folders, here))
}

/// Every sample of a run, in the columns `fly` returns.
#[derive(Default)]
struct Columns {
    t: Vec<f64>,
    position: Vec<f64>,
    euler: Vec<f64>,
    quaternion: Vec<f64>,
    velocity: Vec<f64>,
    rates: Vec<f64>,
    thrust: Vec<f64>,
    volts: Vec<f64>,
}

/// Records the columns, and stops the run once asked to.
struct Recording<'a> {
    columns: Columns,
    stop: &'a Stop,
}

impl Observer for Recording<'_> {
    fn observe(&mut self, step: &Step) -> ControlFlow<()> {
        let s = step.sample();
        let c = &mut self.columns;
        let q = step.state.q_GB.quaternion();
        c.t.push(s.t);
        c.position.extend([s.x, s.y, s.z]);
        c.euler.extend([s.phi, s.theta, s.psi]);
        c.quaternion.extend([q.w, q.i, q.j, q.k]);
        c.velocity.extend([s.u, s.v, s.w]);
        c.rates.extend([s.p, s.q, s.r]);
        c.thrust.extend(s.thrust);
        c.volts.extend(step.output.volts);
        if self.stop.requested() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    }
}

/// Flies `scenario` through one model (`model`: a name of the registry,
/// "equations" by default) and returns its trajectory as a dict of numpy
/// arrays (see `quadcog.Trajectory`). `engines`: folders of outside
/// engines and model classes written in Python to fly beside the
/// built-ins. Raises `quadcog.InputError` for a model or scenario that
/// cannot be flown, `quadcog.QuadcogError` when the run leaves the
/// scenario's limits (naming the time and the channel), and
/// `quadcog.EngineError` when an outside engine fails.
#[pyfunction]
#[pyo3(signature = (scenario, model="equations", engines=None))]
pub fn fly<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    model: &str,
    engines: Option<Vec<Bound<'py, PyAny>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (folders, here) = engines_of(py, engines)?;
    let registry = crate::registry(&folders, &here, &[], scenario.controller())?;
    let kind = registry
        .parse(model)
        .map_err(|e| errors::input(py, format!("model: {e}"), None, Some("model".into())))?;
    let scenario = scenario.in_registry(py, registry.clone())?;
    if let Some(refusal) = scenario.refusal(kind) {
        return Err(errors::input(py, format!("{}: {refusal}", scenario.origin().display()), None, None));
    }
    let cx = invocation(registry).map_err(|e| errors::of(&e))?;
    cx.within_budget(scenario.origin(), &format!("a run of {kind}"), scenario.flight_steps(kind))
        .map_err(|e| errors::of(&e))?;
    let ended = interruptible(py, |stop| {
        let mut plant = quadcog_harness::BuildPlant::build(&scenario, kind);
        let mut recording = Recording { columns: Columns::default(), stop };
        let ended = simulate(plant.as_mut(), &scenario, &BodyState::at_rest_level(), &mut recording);
        ended.map(|_| recording.columns)
    })?;
    let c = ended.map_err(|e| {
        if e.is_fault() { EngineError::new_err(e.to_string()) } else { QuadcogError::new_err(e.to_string()) }
    })?;
    let d = PyDict::new(py);
    d.set_item("model", kind.name())?;
    d.set_item("scenario", scenario.name())?;
    d.set_item("t", numpy::IntoPyArray::into_pyarray(c.t, py))?;
    for (key, values, width) in [
        ("position", c.position, 3),
        ("euler", c.euler, 3),
        ("quaternion", c.quaternion, 4),
        ("velocity", c.velocity, 3),
        ("rates", c.rates, 3),
        ("thrust", c.thrust, 4),
        ("voltage", c.volts, 4),
    ] {
        d.set_item(key, columns(py, values, width)?)?;
    }
    Ok(d)
}

/// A study: what `quadcog compare` flew and judged (`quadcog.Verdict`
/// wraps it).
#[pyclass(module = "quadcog", frozen)]
pub struct Study {
    study: quadcog_flights::Study,
    preflight: Vec<String>,
}

#[pymethods]
impl Study {
    /// `verdict.json` as the command line writes it (None for a quick
    /// screen, which gives no verdict).
    #[getter]
    fn verdict_json(&self) -> PyResult<Option<String>> {
        self.study
            .verdict
            .as_ref()
            .map(|v| quadcog_report::study::verdict_json(v, &self.preflight))
            .transpose()
            .map_err(|e| QuadcogError::new_err(e.to_string()))
    }

    /// PASS, FAIL or INCONCLUSIVE.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.study.outcome().label()
    }

    /// The lines `quadcog compare` prints: (outcome, line) pairs.
    fn lines(&self) -> Vec<(String, String)> {
        quadcog_report::words::study_lines(&self.study)
            .into_iter()
            .map(|(o, line)| (o.label().to_owned(), line))
            .collect()
    }

    /// What the vehicle's conventions found wrong, one line each.
    #[getter]
    fn preflight(&self) -> Vec<String> {
        self.preflight.clone()
    }

    /// report.md as the command line writes it.
    fn markdown(&self) -> String {
        quadcog_report::study::markdown(&self.study, &self.preflight)
    }

    /// Writes into `dir` what `quadcog compare --out DIR` writes (the CSVs,
    /// the figures, report.md, verdict.json), all of it or nothing;
    /// returns the files written.
    fn report(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Vec<String>> {
        // The figures take a second or two: without the GIL.
        let written = py.detach(|| -> anyhow::Result<Vec<PathBuf>> {
            let staged = quadcog::common::out_dir(&dir)?;
            let files = quadcog_report::study::write_study(&dir, &self.study, &self.preflight)?;
            staged.commit()?;
            Ok(files)
        });
        let files = written.map_err(|e| errors::of(&e))?;
        Ok(files.into_iter().map(|f| f.display().to_string()).collect())
    }
}

/// Flies `scenario` through every model and judges each engine model
/// against the reference (`quadcog compare`); `models`: the names to fly
/// (the built-ins by default; the reference is always flown); `engines`:
/// folders of outside engines and model classes written in Python;
/// `quick`: the screen only (one run a model, no verdict). Raises
/// `quadcog.EngineError` when an outside engine or a Python model fails
/// (no verdict is given).
#[pyfunction]
#[pyo3(signature = (scenario, models=None, engines=None, quick=false))]
pub fn compare<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    models: Option<Vec<String>>,
    engines: Option<Vec<Bound<'py, PyAny>>>,
    quick: bool,
) -> PyResult<Study> {
    let (folders, here) = engines_of(py, engines)?;
    let registry = crate::registry(&folders, &here, &models.unwrap_or_default(), scenario.controller())?;
    let scenario = scenario.in_registry(py, registry.clone())?;
    let depth = if quick { Depth::Quick } else { Depth::Verdict { max_levels: DEFAULT_MAX_LEVELS } };
    let cx = invocation(registry).map_err(|e| errors::of(&e))?;
    let what = "the study at its worst (every refinement the verdict may add)";
    cx.within_budget(scenario.origin(), what, quadcog_flights::worst_steps(&scenario, depth))
        .map_err(|e| errors::of(&e))?;
    let preflight = quadcog::preflight::lines(&quadcog::preflight::scenario(&scenario));
    let study = interruptible(py, |stop| {
        let plan = Plan::new(scenario.registry(), depth).stopped_by(stop.clone());
        run_plan(&scenario, &plan, &|_, _| {})
    })?;
    if let Some(fault) = study.diverged.iter().find(|e| e.is_fault()) {
        return Err(EngineError::new_err(fault.to_string()));
    }
    Ok(Study { study, preflight })
}
