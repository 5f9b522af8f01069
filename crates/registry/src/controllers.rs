//! Controllers as the registry holds them: a [`ControllerKind`] (its name,
//! its typed settings, the mixer it flies with, its law), registered once
//! and configured per scenario.

use std::sync::Arc;

use quadcog_controller::{
    ControlLaw, ControllerConfig, GEOMETRIC_NAME, Geometric, GeometricGains, MixerKind, PID_NAME, Pid,
};
use quadcog_input::FieldError;

use crate::section::SectionContext;

/// A controller kind: everything about it, in one place, as a
/// [`crate::Model`] is a model's. A scenario names it in
/// `[controller] kind` and sets it in `[controller.settings]`; every run
/// of a verdict flies a law built from the same settings.
pub trait ControllerKind: Send + Sync + 'static {
    /// Its validated settings.
    type Settings: Clone + std::fmt::Debug + Send + Sync + 'static;

    /// Lower-case name, as `[controller] kind` writes it.
    fn name(&self) -> &str;

    /// The settings of a scenario whose file has no
    /// `[controller.settings]`.
    fn default_settings(&self) -> Self::Settings;

    /// Why a scenario must write `[controller.settings]` for it (an outside
    /// controller's command), if it must: a scenario without the section
    /// is then an error at `controller.settings` with these words; by
    /// default, none ([`ControllerKind::default_settings`] serve).
    fn needs_settings(&self) -> Option<&str> {
        None
    }

    /// The scenario's `[controller.settings]`, parsed and validated (`cx`
    /// names the section `controller.settings`).
    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<Self::Settings, FieldError>;

    /// The mixer it flies with when the scenario's `[controller] mixer`
    /// names none: the vehicle's allocation, unless the law was written
    /// for the paper's layout.
    fn default_mixer(&self) -> MixerKind {
        MixerKind::Vehicle
    }

    /// Its law for a controller that knows `config` (the period, the
    /// nominal mass it compensates, gravity, the actuator, the scenario's
    /// `[gains]`) with `settings`, its state zero.
    fn build(&self, config: &ControllerConfig, settings: &Self::Settings) -> Box<dyn ControlLaw>;
}

/// The paper's PID (docs/model.md section 4): every registry's default
/// controller, flown with the paper's mixer unless the scenario names
/// another. Its gains are the scenario's `[gains]`; it has no settings of
/// its own.
#[derive(Debug, Clone, Copy, Default)]
pub struct PaperPid;

impl ControllerKind for PaperPid {
    type Settings = ();

    fn name(&self) -> &str {
        PID_NAME
    }

    fn default_settings(&self) {}

    fn parse_settings(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<(), FieldError> {
        match section.as_table().and_then(|t| t.keys().next()) {
            None => Ok(()),
            Some(key) => {
                Err(cx
                    .invalid(key, "the PID has no settings of its own: its gains are the scenario's [gains]"))
            }
        }
    }

    fn default_mixer(&self) -> MixerKind {
        MixerKind::Paper
    }

    fn build(&self, config: &ControllerConfig, _: &()) -> Box<dyn ControlLaw> {
        Box::new(Pid::new(*config))
    }
}

/// The settings of the geometric controller (`[controller.settings]`):
/// natural frequencies, rad/s, and the damping ratio its gains are tuned
/// to on the nominal vehicle ([`GeometricGains::tuned`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeometricSettings {
    /// Of each translational axis, rad/s (default 2).
    pub position_frequency: f64,
    /// Of each rotational axis, rad/s (default 20).
    pub attitude_frequency: f64,
    /// Damping ratio of both (default 0.9).
    pub damping: f64,
}

impl Default for GeometricSettings {
    fn default() -> Self {
        Self { position_frequency: 2.0, attitude_frequency: 20.0, damping: 0.9 }
    }
}

/// The geometric tracking controller on SE(3) (Lee, Leok, McClamroch
/// 2010; [`Geometric`]), through the vehicle's allocation by default:
/// every registry holds it.
#[derive(Debug, Clone, Copy, Default)]
pub struct GeometricKind;

impl ControllerKind for GeometricKind {
    type Settings = GeometricSettings;

    fn name(&self) -> &str {
        GEOMETRIC_NAME
    }

    fn default_settings(&self) -> GeometricSettings {
        GeometricSettings::default()
    }

    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<GeometricSettings, FieldError> {
        let s: GeometricSettings = cx.deserialize(section)?;
        let f = cx.fields();
        f.positive(&cx.path("position_frequency"), s.position_frequency)?;
        f.positive(&cx.path("attitude_frequency"), s.attitude_frequency)?;
        f.positive(&cx.path("damping"), s.damping)?;
        // The attitude loop must be slower than the controller's Nyquist
        // frequency, or the discrete loop is no longer the continuous one.
        let nyquist = std::f64::consts::PI / cx.ts;
        if s.attitude_frequency >= nyquist {
            return Err(cx.invalid(
                "attitude_frequency",
                format!(
                    "{} rad/s is not below the controller's Nyquist frequency, {} rad/s",
                    s.attitude_frequency, nyquist
                ),
            ));
        }
        Ok(s)
    }

    fn build(&self, config: &ControllerConfig, s: &GeometricSettings) -> Box<dyn ControlLaw> {
        let gains = GeometricGains::tuned(
            config.nominal_mass(),
            config.inertia(),
            s.position_frequency,
            s.attitude_frequency,
            s.damping,
        );
        Box::new(Geometric::new(config, gains))
    }
}

/// A controller kind with one scenario's settings: what builds each run's
/// law.
#[derive(Clone)]
pub struct ConfiguredController {
    bound: Arc<dyn BoundController>,
}

impl std::fmt::Debug for ConfiguredController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.bound.debug(f)
    }
}

impl ConfiguredController {
    /// The kind's name.
    pub fn name(&self) -> &str {
        self.bound.name()
    }
    /// The mixer it flies with when the scenario names none.
    pub fn default_mixer(&self) -> MixerKind {
        self.bound.default_mixer()
    }
    /// A new law (its state zero) for a controller that knows `config`.
    pub fn law(&self, config: &ControllerConfig) -> Box<dyn ControlLaw> {
        self.bound.law(config)
    }
}

trait BoundController: Send + Sync {
    fn name(&self) -> &str;
    fn default_mixer(&self) -> MixerKind;
    fn law(&self, config: &ControllerConfig) -> Box<dyn ControlLaw>;
    fn debug(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result;
}

struct Bound<C: ControllerKind> {
    kind: Arc<C>,
    settings: C::Settings,
}

impl<C: ControllerKind> BoundController for Bound<C> {
    fn name(&self) -> &str {
        self.kind.name()
    }
    fn default_mixer(&self) -> MixerKind {
        self.kind.default_mixer()
    }
    fn law(&self, config: &ControllerConfig) -> Box<dyn ControlLaw> {
        self.kind.build(config, &self.settings)
    }
    fn debug(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {:?}", self.kind.name(), self.settings)
    }
}

/// A registered controller kind, its settings type erased.
pub(crate) trait RegisteredController: Send + Sync {
    fn name(&self) -> &str;
    fn defaults(&self) -> ConfiguredController;
    fn needs_settings(&self) -> Option<&str>;
    fn parse(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<ConfiguredController, FieldError>;
}

impl<C: ControllerKind> RegisteredController for Arc<C> {
    fn name(&self) -> &str {
        C::name(self)
    }
    fn defaults(&self) -> ConfiguredController {
        ConfiguredController {
            bound: Arc::new(Bound { kind: Arc::clone(self), settings: self.default_settings() }),
        }
    }
    fn needs_settings(&self) -> Option<&str> {
        ControllerKind::needs_settings(&**self)
    }
    fn parse(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<ConfiguredController, FieldError> {
        let settings = self.parse_settings(section, cx)?;
        Ok(ConfiguredController { bound: Arc::new(Bound { kind: Arc::clone(self), settings }) })
    }
}
