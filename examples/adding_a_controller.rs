//! Adding a controller, end to end (docs/controllers.md): a control law
//! written here, registered at run time in one line, named by a scenario
//! (`[controller] kind = "pd"`, its settings in `[controller.settings]`),
//! and flown by every model of the verdict, without touching any crate of
//! the workspace.
//!
//! The law is the paper's PID without its integrators, its gains scaled
//! by `[controller.settings] scale`: a PD on altitude and attitude, whose
//! moments go through the vehicle's own allocation (its default mixer).
//!
//! ```text
//! cargo run --release --example adding_a_controller
//! ```
//!
//! The test `tests/adding_a_controller.rs` runs it in the suite.

use quadcog_controller::{ControlLaw, ControllerConfig, Demand, Measurement, PidGains, Reference};
use quadcog_input::FieldError;
use quadcog_plant::{EulerAngles, wrap_angle};
use quadcog_registry::{ControllerKind, Registry, SectionContext};

/// The settings of the PD: a factor on every gain of the scenario's
/// `[gains]` (1 by default).
#[derive(Debug, Clone, Copy, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdSettings {
    /// Factor on kp and kd, positive.
    pub scale: f64,
}

/// The PD law: the PID's channels with `ki = 0`.
#[derive(Debug, Clone)]
pub struct Pd {
    config: ControllerConfig,
    scale: f64,
}

impl ControlLaw for Pd {
    fn name(&self) -> &str {
        "pd"
    }

    fn demand(&mut self, r: &Reference, m: &Measurement, _pilot: Option<&EulerAngles>) -> Demand {
        let g = self.config.gains();
        let pd = |k: &PidGains, error: f64, rate: f64| self.scale * (k.kp * error - k.kd * rate);
        let (e, w) = (&m.euler, &m.euler_rates);
        let out_z = pd(&g.altitude, r.z - m.z, m.z_dot);
        Demand {
            thrust: (self.config.nominal_mass() * self.config.gravity() + out_z) / m.cos_phi_cos_theta,
            tau_x: pd(&g.roll, r.phi - e.phi, w.phi_dot),
            tau_y: pd(&g.pitch, r.theta - e.theta, w.theta_dot),
            tau_z: pd(&g.yaw, wrap_angle(r.psi - e.psi), w.psi_dot),
        }
    }

    fn set_nominal_mass(&mut self, mass: f64) {
        if let Ok(config) = self.config.with_nominal_mass(mass) {
            self.config = config;
        }
    }

    fn boxed_clone(&self) -> Box<dyn ControlLaw> {
        Box::new(self.clone())
    }
}

/// The PD as the registry holds it.
pub struct PdKind;

impl ControllerKind for PdKind {
    type Settings = PdSettings;

    fn name(&self) -> &str {
        "pd"
    }

    fn default_settings(&self) -> PdSettings {
        PdSettings { scale: 1.0 }
    }

    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<PdSettings, FieldError> {
        let settings: PdSettings = cx.deserialize(section)?;
        cx.fields().positive(&cx.path("scale"), settings.scale)?;
        Ok(settings)
    }

    fn build(&self, config: &ControllerConfig, settings: &PdSettings) -> Box<dyn ControlLaw> {
        Box::new(Pd { config: *config, scale: settings.scale })
    }
}

/// The built-in models and controllers, and the PD: the one line that
/// adds it.
pub fn registry() -> Registry {
    let mut registry = quadcog_models::builtin();
    registry.register_controller(PdKind).expect("the name pd is free");
    registry
}

#[allow(dead_code)]
fn main() {
    let registry = std::sync::Arc::new(registry());
    let dir = quadcog_scenario::fixtures_dir().join("scenarios");
    let text = std::fs::read_to_string(dir.join("paper-payload-0.2kg.toml")).expect("the shipped scenario");
    let text = format!("{text}\n[controller]\nkind = \"pd\"\n\n[controller.settings]\nscale = 1.0\n");
    let scenario = quadcog_scenario::ParsedScenario::parse_in(&text, &dir.join("pd.toml"), &registry)
        .and_then(|p| p.resolve())
        .expect("the scenario resolves");
    let study =
        quadcog_flights::run_study(&scenario, quadcog_flights::Depth::Verdict { max_levels: 3 }, &|_, _| {});
    for (outcome, line) in quadcog_report::words::study_lines(&study) {
        println!("{} {line}", outcome.label());
    }
}
