//! Adding a model, end to end (`docs/adding-a-model.md`): a third engine
//! written here, registered at run time, judged by the verdict against the
//! equation model, reported, and compared with its golden, without touching
//! any crate of the workspace. A deliberately wrong variant of it (its
//! thrust one part in 1e5 too strong) is registered beside it, and the
//! verdict FAILs it.
//!
//! The engine is explicit Euler on the equation model's own right-hand side
//! (`EquationModel::derivative`, the state of the CoG), at a fixed engine
//! step: a first-order integrator, so the verdict judges it as it judges
//! rapier, on its convergence sequence.
//!
//! ```text
//! cargo run --release --example adding_a_model -- out/third-model
//! ```
//!
//! The test `tests/adding_a_model.rs` runs [`run`] in the suite.

use quadcog_harness::BuildPlant;
use std::num::NonZeroU32;
use std::path::Path;
use std::sync::Arc;

use quadcog_equations::{EquationModel, EquationOptions, RigidState};
use quadcog_flights::{Depth, Study, run_study};
use quadcog_harness::golden::{GOLDEN_DECIMATION, departures_between};
use quadcog_harness::{Run, Trajectory};
use quadcog_input::FieldError;
use quadcog_plant::{BodyState, Input, Plant};
use quadcog_registry::Tolerance;
use quadcog_registry::{EngineDef, EngineStep, Model, SectionContext};
use quadcog_registry::{ModelKind, Registry};
use quadcog_report::golden::Moved;
use quadcog_scenario::Scenario;
use quadcog_vehicle::{Vehicle, VehiclePlant};
use quadcog_verdict::{DEFAULT_MAX_LEVELS, Outcome};

/// The settings of the Euler engine: its longest step, s. A scenario file
/// may set it in `[integration.euler] engine_dt = 5e-5`.
#[derive(Debug, Clone, Copy, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EulerSettings {
    /// Longest engine step, s.
    pub engine_dt: f64,
}

/// The plant: the equation model's right-hand side, explicit Euler.
struct EulerPlant {
    name: &'static str,
    model: EquationModel,
    x: RigidState,
    engine_dt: f64,
    thrust_gain: f64,
}

impl Plant for EulerPlant {
    fn name(&self) -> &str {
        self.name
    }
    fn set_state(&mut self, state: &BodyState) {
        self.x = self.model.rigid_from_body(state);
    }
    fn state(&self) -> BodyState {
        self.model.body_from_rigid(&self.x)
    }
    fn advance(&mut self, input: &Input, dt: f64) {
        let mut loads = input.command;
        loads.thrust.iter_mut().for_each(|f| *f *= self.thrust_gain);
        let n = (dt / self.engine_dt).ceil().max(1.0);
        let h = dt / n;
        for _ in 0..n as usize {
            self.x = self.x.add_scaled(&self.model.derivative(&self.x, &loads), h).normalized();
        }
    }
}

impl VehiclePlant for EulerPlant {
    fn vehicle(&self) -> &Vehicle {
        VehiclePlant::vehicle(&self.model)
    }
    fn carry(&mut self, vehicle: &Vehicle, state: &BodyState) {
        self.model = EquationModel::new(vehicle, *self.model.options());
        self.set_state(state);
    }
}

/// The registration: a name, an engine of order 1, its settings section,
/// how to build it.
pub struct EulerDef {
    /// `euler`, or the wrong variant's name.
    pub name: &'static str,
    /// What the thrust is multiplied by (1 for the correct model).
    pub thrust_gain: f64,
}

/// Its step at a refinement level: the longest step divided by it.
fn euler_step(s: &EulerSettings, refinement: NonZeroU32) -> EngineStep {
    EngineStep { dt: s.engine_dt / f64::from(refinement.get()), substeps: 1 }
}

impl Model for EulerDef {
    type Settings = EulerSettings;
    fn name(&self) -> &'static str {
        self.name
    }
    fn engine(&self) -> Option<EngineDef<EulerSettings>> {
        // The quick screen's tolerances: explicit Euler at 0.1 ms over 20 s
        // stays within these of RK4 on the paper's scenarios.
        let screen = Tolerance { angles: 1e-3, z: 1e-3, xy_relative: 1e-3 };
        Some(EngineDef { order: 1.0, screen, step: euler_step })
    }
    fn default_settings(&self) -> EulerSettings {
        EulerSettings { engine_dt: 1e-4 }
    }
    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<EulerSettings, FieldError> {
        let s: EulerSettings = cx.deserialize(section)?;
        cx.fields().positive(&cx.path("engine_dt"), s.engine_dt)?;
        Ok(s)
    }
    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &EulerSettings,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send> {
        let engine_dt = euler_step(settings, refinement).dt;
        let model = EquationModel::new(vehicle, EquationOptions::default());
        let x = *model.rigid_state();
        Box::new(EulerPlant { name: self.name, model, x, engine_dt, thrust_gain: self.thrust_gain })
    }
}

/// What the example found.
pub struct Found {
    /// The built-in models and the two engines.
    pub registry: Arc<Registry>,
    /// The whole comparison (every registered model).
    pub study: Study,
    /// The correct Euler engine and its wrong variant.
    pub euler: ModelKind,
    /// The wrong variant.
    pub wrong: ModelKind,
    /// How the wrong variant departs from the correct one's golden.
    pub moved: Moved,
    /// Files written.
    pub files: Vec<std::path::PathBuf>,
}

/// Registers the two engines, runs the verdict on the first `seconds` of
/// the paper's 0.2 kg scenario, writes the report and the golden diff to
/// `out`.
pub fn run(out: &Path, seconds: f64) -> Result<Found, Box<dyn std::error::Error>> {
    let mut registry = quadcog_models::builtin();
    let euler = registry.register(EulerDef { name: "euler", thrust_gain: 1.0 })?;
    let wrong = registry.register(EulerDef { name: "euler-thrust-slip", thrust_gain: 1.0 + 1e-5 })?;
    let registry = Arc::new(registry);
    let scenario = Scenario::resolve_in("paper-payload-0.2kg", &registry)?.with_duration(seconds)?;
    let study = run_study(&scenario, Depth::Verdict { max_levels: DEFAULT_MAX_LEVELS }, &|_, _| {});
    let mut files = quadcog_report::study::write_study(out, &study, &[])?;
    // The golden of the correct engine, and what moved in the wrong one.
    let record = |m: ModelKind| -> Result<Trajectory, quadcog_harness::RunError> {
        Run::record(scenario.build(m).as_mut(), &scenario, &BodyState::at_rest_level(), &mut |_| {})
            .completed()
    };
    let golden = record(euler)?.decimated(GOLDEN_DECIMATION);
    let moved_run = record(wrong)?;
    let departures = departures_between(&golden, &moved_run.decimated(GOLDEN_DECIMATION));
    let moved = Moved { scenario: scenario.name().to_owned(), model: euler.name().to_owned(), departures };
    files.extend(quadcog_report::golden::write_diff(out, &registry, &[(moved.clone(), moved_run, golden)])?);
    Ok(Found { registry, study, euler, wrong, moved, files })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "out/third-model".to_owned());
    let found = run(Path::new(&out), 3.0)?;
    for m in &found.study.verdict.as_ref().expect("the verdict ran").models {
        println!(
            "{} {}: {}",
            m.outcome.label(),
            m.model,
            quadcog_report::words::finding(&m.finding, m.model)
        );
    }
    let outcome = |k: ModelKind| {
        found.study.verdict.as_ref().and_then(|v| v.models.iter().find(|m| m.model == k)).map(|m| m.outcome)
    };
    println!(
        "{} PASSes: {}; {} FAILs: {}; {} channels moved from the golden; wrote {} files to {out}",
        found.euler,
        outcome(found.euler) == Some(Outcome::Pass),
        found.wrong,
        outcome(found.wrong) == Some(Outcome::Fail),
        found.moved.departures.len(),
        found.files.len()
    );
    Ok(())
}
