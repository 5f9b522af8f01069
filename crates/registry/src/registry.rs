use std::num::NonZeroU32;
use std::path::Path;
use std::sync::Arc;

use quadcog_input::{FieldError, Fields};
use quadcog_vehicle::{Vehicle, VehiclePlant};

use crate::controllers::{
    ConfiguredController, ControllerKind, GeometricKind, PaperPid, RegisteredController,
};
use crate::kind::{ModelKind, UNPLACED, name_problem, valid_name};
use crate::section::{PlausibleCheck, SectionContext};

/// An engine's quick-screen tolerances against the reference over a
/// scenario at its default settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Euler angles, rad.
    pub angles: f64,
    /// Altitude, m.
    pub z: f64,
    /// x and y relative to the largest excursion.
    pub xy_relative: f64,
}

/// What makes a model an engine: a step the verdict refines.
pub struct EngineDef<S> {
    /// Order of accuracy in its step: the verdict's Richardson
    /// extrapolation and its observed-order band are built on it (rapier's
    /// semi-implicit Euler: 1).
    pub order: f64,
    /// The quick screen's fixed tolerances against the reference.
    pub screen: Tolerance,
    /// Its step at a refinement level, from its settings.
    pub step: fn(&S, NonZeroU32) -> EngineStep,
}

impl<S> Clone for EngineDef<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for EngineDef<S> {}

/// An engine's order and screen, without its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engine {
    /// Order of accuracy in its step ([`EngineDef::order`]).
    pub order: f64,
    /// The quick screen's fixed tolerances ([`EngineDef::screen`]).
    pub screen: Tolerance,
}

/// An engine's step at a refinement level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineStep {
    /// Longest engine step, s.
    pub dt: f64,
    /// Substeps per engine step.
    pub substeps: usize,
}

/// A model: everything about it, in one place.
pub trait Model: Send + Sync + 'static {
    /// Its validated settings, as its section of a scenario file set them
    /// (or its defaults).
    type Settings: Clone + std::fmt::Debug + Send + Sync + 'static;

    /// Lower-case name: on the command line, in file names, and the
    /// scenario file's section `[integration.<name>]`.
    fn name(&self) -> &str;

    /// `Some` for an engine: a model with a step the verdict refines.
    fn engine(&self) -> Option<EngineDef<Self::Settings>> {
        None
    }

    /// The settings of a scenario whose file has no section for the model.
    fn default_settings(&self) -> Self::Settings;

    /// The settings of a scenario with controller period `ts` (s) whose
    /// file has no section for the model: [`Model::default_settings`]
    /// unless the model fits its defaults to the period (an outside
    /// engine's step to one that divides it).
    fn default_settings_for(&self, ts: f64) -> Self::Settings {
        let _ = ts;
        self.default_settings()
    }

    /// The integration steps one controller period of `ts` s costs the
    /// model with `settings` at refinement 1 (a refinement multiplies
    /// them): what a run's budget counts. An engine's default is its
    /// steps a period, `ceil(ts / dt)` times its substeps; a model with no
    /// engine step, 1.
    fn steps_per_period(&self, settings: &Self::Settings, ts: f64) -> f64 {
        match self.engine() {
            Some(e) => {
                let step = (e.step)(settings, NonZeroU32::MIN);
                (ts / step.dt).ceil().max(1.0) * step.substeps.max(1) as f64
            }
            None => 1.0,
        }
    }

    /// The model's section of a scenario file, parsed and validated.
    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<Self::Settings, FieldError>;

    /// The fields of its section that plausible bounds apply to (what a
    /// file's `[implausible]` may name, after `integration.<name>.`).
    fn bounded_fields(&self) -> &'static [&'static str] {
        &[]
    }

    /// Why the model with `settings` cannot fly `flight`: one line naming
    /// the model and what it lacks; `None` when it can. The built-in
    /// models fly everything; an outside engine says which features it
    /// supports, and its step must divide the controller period
    /// (docs/engines.md).
    fn refusal(&self, settings: &Self::Settings, flight: &Flight<'_>) -> Option<String> {
        let _ = (settings, flight);
        None
    }

    /// The model of `vehicle` with `settings` at `refinement`: an engine's
    /// step divided by it; the reference's own step divided by it too (its
    /// refinement 2 estimates its own error).
    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &Self::Settings,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send>;
}

/// What a flight asks of a model beyond a rigid body under its rotors'
/// loads: what [`Model::refusal`] is asked about.
#[derive(Debug, Clone, Copy)]
pub struct Flight<'a> {
    /// The vehicle the model flies (its payload aboard, its slip if any).
    pub vehicle: &'a Vehicle,
    /// The controller period, s.
    pub ts: f64,
    /// Whether the scenario has wind.
    pub wind: bool,
    /// Whether the scenario grasps or releases a payload in flight.
    pub events: bool,
}

/// Why a model cannot be registered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RegistryError {
    /// A model of that name is registered already.
    #[error("a model named {0:?} is registered already")]
    Taken(String),
    /// A controller kind of that name is registered already.
    #[error("a controller named {0:?} is registered already")]
    ControllerTaken(String),
    /// The name cannot be used.
    #[error("{}", name_problem(.0))]
    BadName(String),
    /// The registry is full.
    #[error("a registry holds at most {} models", UNPLACED)]
    Full,
}

/// A record read back (a shard's rows, a campaign's cases) holds its
/// models by name; `place` finds each in the registry that reads it, so
/// that the handles are that registry's (the registry is passed, never
/// looked up: there is no registry of the process).
pub trait Place {
    /// Places every model handle of `self` in `registry`; an error names
    /// a model it does not hold.
    fn place(&mut self, registry: &Registry) -> Result<(), String>;
}

impl Place for ModelKind {
    fn place(&mut self, registry: &Registry) -> Result<(), String> {
        *self = registry.parse(self.name())?;
        Ok(())
    }
}

impl<T: Place> Place for Vec<T> {
    fn place(&mut self, registry: &Registry) -> Result<(), String> {
        self.iter_mut().try_for_each(|t| t.place(registry))
    }
}

impl<T: Place> Place for Option<T> {
    fn place(&mut self, registry: &Registry) -> Result<(), String> {
        self.iter_mut().try_for_each(|t| t.place(registry))
    }
}

/// A model with the settings of one scenario ([`Registry::configure`]).
#[derive(Clone)]
pub struct Configured {
    model: Arc<dyn ConfiguredModel>,
    /// The scenario file's section it was read from; `None` at defaults.
    section: Option<toml::Value>,
}

impl std::fmt::Debug for Configured {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.model.debug(f)
    }
}

impl Configured {
    /// The model of `vehicle` at `refinement`.
    pub fn build(&self, vehicle: &Vehicle, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        self.model.build(vehicle, refinement)
    }
    /// `Some` for an engine: its order, screen and step.
    pub fn engine(&self) -> Option<EngineAt<'_>> {
        self.model.engine()
    }
    /// Why it cannot fly `flight` ([`Model::refusal`]), if it cannot.
    pub fn refusal(&self, flight: &Flight<'_>) -> Option<String> {
        self.model.refusal(flight)
    }
    /// Integration steps a controller period of `ts` costs at refinement
    /// 1 ([`Model::steps_per_period`]).
    pub fn steps_per_period(&self, ts: f64) -> f64 {
        self.model.steps_per_period(ts)
    }
    /// The settings `model` reads where this was configured: its parse of
    /// the same section (`cx` says where it is), or its defaults for the
    /// period when the file had none. Typed by `model` itself, so that code
    /// that needs a model's settings (the mutants and the linearisation
    /// need the equation model's) asks that model, not a value behind
    /// `Any`; `None` when the section is not one `model` reads (another
    /// model of the same name).
    pub fn settings_as<M: Model>(&self, model: &M, cx: &SectionContext<'_>) -> Option<M::Settings> {
        match &self.section {
            None => Some(model.default_settings_for(cx.ts)),
            Some(section) => model.parse_settings(section, cx).ok(),
        }
    }
}

/// An engine with the settings of one scenario: its order, its screen, and
/// its step at each refinement.
pub struct EngineAt<'a> {
    /// Order of accuracy in its step.
    pub order: f64,
    /// The quick screen's fixed tolerances against the reference.
    pub screen: Tolerance,
    step: Box<dyn Fn(NonZeroU32) -> EngineStep + 'a>,
}

impl EngineAt<'_> {
    /// Its step at `refinement`.
    pub fn step(&self, refinement: NonZeroU32) -> EngineStep {
        (self.step)(refinement)
    }
}

trait ConfiguredModel: Send + Sync {
    fn build(&self, vehicle: &Vehicle, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send>;
    fn engine(&self) -> Option<EngineAt<'_>>;
    fn refusal(&self, flight: &Flight<'_>) -> Option<String>;
    fn steps_per_period(&self, ts: f64) -> f64;
    fn debug(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result;
}

struct Bound<M: Model> {
    model: Arc<M>,
    settings: M::Settings,
}

impl<M: Model> ConfiguredModel for Bound<M> {
    fn build(&self, vehicle: &Vehicle, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        self.model.build(vehicle, &self.settings, refinement)
    }
    fn engine(&self) -> Option<EngineAt<'_>> {
        M::engine(&self.model).map(|e| EngineAt {
            order: e.order,
            screen: e.screen,
            step: Box::new(move |r| (e.step)(&self.settings, r)),
        })
    }
    fn refusal(&self, flight: &Flight<'_>) -> Option<String> {
        self.model.refusal(&self.settings, flight)
    }
    fn steps_per_period(&self, ts: f64) -> f64 {
        self.model.steps_per_period(&self.settings, ts)
    }
    fn debug(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {:?}", self.model.name(), self.settings)
    }
}

/// A registered model, its settings type erased.
trait Registered: Send + Sync {
    fn name(&self) -> &str;
    fn engine(&self) -> Option<Engine>;
    fn bounded_fields(&self) -> &'static [&'static str];
    fn defaults(&self) -> Configured;
    fn defaults_for(&self, ts: f64) -> Configured;
    fn parse(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<Configured, FieldError>;
}

impl<M: Model> Registered for Arc<M> {
    fn name(&self) -> &str {
        M::name(self)
    }
    fn engine(&self) -> Option<Engine> {
        M::engine(self).map(|e| Engine { order: e.order, screen: e.screen })
    }
    fn bounded_fields(&self) -> &'static [&'static str] {
        M::bounded_fields(self)
    }
    fn defaults(&self) -> Configured {
        let model = Arc::new(Bound { model: Arc::clone(self), settings: self.default_settings() });
        Configured { model, section: None }
    }
    fn defaults_for(&self, ts: f64) -> Configured {
        let model = Arc::new(Bound { model: Arc::clone(self), settings: self.default_settings_for(ts) });
        Configured { model, section: None }
    }
    fn parse(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<Configured, FieldError> {
        let settings = self.parse_settings(section, cx)?;
        let model = Arc::new(Bound { model: Arc::clone(self), settings });
        Ok(Configured { model, section: Some(section.clone()) })
    }
}

/// The models a scenario can be run through, in order: the reference
/// first. Cloning shares the models.
#[derive(Clone)]
pub struct Registry {
    models: Vec<Arc<dyn Registered>>,
    /// Whether each model is flown ([`Registry::flying`]).
    flown: Vec<bool>,
    /// The controller kinds a scenario may name, the paper's PID first
    /// (the default).
    controllers: Vec<Arc<dyn RegisteredController>>,
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.models.iter().map(|m| m.name())).finish()
    }
}

impl Registry {
    /// A registry holding `reference` alone: the model every engine is
    /// judged against, at place 0. Engines and other models follow it
    /// ([`Registry::register`]).
    pub fn new<M: Model>(reference: M) -> Result<Self, RegistryError> {
        let mut r = Self { models: Vec::new(), flown: Vec::new(), controllers: Vec::new() };
        r.register(reference)?;
        r.register_controller(PaperPid)?;
        r.register_controller(GeometricKind)?;
        Ok(r)
    }

    /// Adds the controller kind `kind`: a scenario resolved in the registry
    /// may then name it in `[controller] kind` ([`ControllerKind`]). Every
    /// registry holds the paper's PID ([`PaperPid`], the default) and the
    /// geometric controller ([`GeometricKind`]).
    pub fn register_controller<C: ControllerKind>(&mut self, kind: C) -> Result<(), RegistryError> {
        let name = kind.name();
        if !valid_name(name) {
            return Err(RegistryError::BadName(name.to_owned()));
        }
        if self.controllers.iter().any(|c| c.name() == name) {
            return Err(RegistryError::ControllerTaken(name.to_owned()));
        }
        self.controllers.push(Arc::new(Arc::new(kind)));
        Ok(())
    }

    /// Every registered controller kind's name, the default first.
    pub fn controllers(&self) -> Vec<&str> {
        self.controllers.iter().map(|c| c.name()).collect()
    }

    /// The controller kind `kind` names (the default when `None`) with the
    /// scenario's `[controller.settings]` `section` (its defaults when
    /// `None`); an unknown name is an error at `controller.kind` listing
    /// the registered ones.
    pub fn configure_controller(
        &self,
        origin: &Path,
        kind: Option<&str>,
        section: Option<&toml::Value>,
        plausible: PlausibleCheck<'_>,
        ts: f64,
    ) -> Result<ConfiguredController, FieldError> {
        let registered = match kind {
            None => &self.controllers[0],
            Some(name) => self.controllers.iter().find(|c| c.name() == name).ok_or_else(|| {
                Fields::file(origin).invalid(
                    "controller.kind",
                    format!("names no controller (the controllers are: {})", self.controllers().join(", ")),
                )
            })?,
        };
        match section {
            None => match registered.needs_settings() {
                Some(why) => Err(Fields::file(origin).invalid("controller.settings", why)),
                None => Ok(registered.defaults()),
            },
            Some(section) => {
                let cx = SectionContext { origin, section: "controller.settings".into(), plausible, ts };
                registered.parse(section, &cx)
            }
        }
    }

    /// Adds `model` after the models already held: every scenario resolved
    /// in the registry can then be run through it, its section is read
    /// from scenario files, and the study and the verdict include it (an
    /// engine is judged against the reference).
    pub fn register<M: Model>(&mut self, model: M) -> Result<ModelKind, RegistryError> {
        let name = model.name();
        if !valid_name(name) {
            return Err(RegistryError::BadName(name.to_owned()));
        }
        if self.named(name).is_some() {
            return Err(RegistryError::Taken(name.to_owned()));
        }
        let index =
            u16::try_from(self.models.len()).ok().filter(|&i| i != UNPLACED).ok_or(RegistryError::Full)?;
        let kind = ModelKind::new(index, name);
        self.models.push(Arc::new(Arc::new(model)));
        self.flown.push(true);
        Ok(kind)
    }

    /// A copy that flies only the models named in `names` and the
    /// reference (`quadcog compare --models`): a model left out stays
    /// registered, so its section of a scenario file is still read and its
    /// handle and its name still find it, but [`Registry::all`] and
    /// [`Registry::engines`] no longer list it, and no study flies it. An
    /// unknown name is an error listing the registered ones.
    pub fn flying(&self, names: &[&str]) -> Result<Registry, String> {
        let mut out = self.clone();
        for (i, m) in self.models.iter().enumerate() {
            out.flown[i] = i == 0 || names.contains(&m.name());
        }
        for name in names {
            self.parse(name)?;
        }
        Ok(out)
    }

    /// A copy that no longer flies `models` (the reference always flies):
    /// what a campaign case flies when an outside engine cannot fly it.
    pub fn leaving_out(&self, models: &[ModelKind]) -> Registry {
        let mut out = self.clone();
        for (i, m) in self.models.iter().enumerate() {
            if i > 0 && models.iter().any(|k| k.index() == i && k.name() == m.name()) {
                out.flown[i] = false;
            }
        }
        out
    }

    /// Every registered model's name, flown or not.
    pub fn registered(&self) -> Vec<&str> {
        self.models.iter().map(|m| m.name()).collect()
    }

    /// The reference: the first model, which every engine is judged
    /// against.
    pub fn reference(&self) -> ModelKind {
        // `new` registers it, and nothing removes a model.
        self.kind(0)
    }

    /// Every model flown, the reference first: the one list of model
    /// names ([`Registry::flying`] leaves some out).
    pub fn all(&self) -> Vec<ModelKind> {
        (0..self.models.len()).filter(|&i| self.flown[i]).map(|i| self.kind(i)).collect()
    }

    /// The engines: the models with a step the verdict refines, in order.
    pub fn engines(&self) -> Vec<ModelKind> {
        self.all().into_iter().filter(|&m| self.engine(m).is_some()).collect()
    }

    /// `Some` for an engine of this registry.
    pub fn engine(&self, model: ModelKind) -> Option<Engine> {
        self.get(model).and_then(|m| m.engine())
    }

    /// The model named `name`, if the registry holds one (flown or not).
    pub fn named(&self, name: &str) -> Option<ModelKind> {
        (0..self.models.len()).map(|i| self.kind(i)).find(|m| m.name() == name)
    }

    /// The model named `name`, or an error listing the names.
    pub fn parse(&self, name: &str) -> Result<ModelKind, String> {
        self.named(name).ok_or_else(|| format!("unknown model {name:?}: expected one of {}", self.names()))
    }

    /// The models' names, flown or not, comma-separated.
    pub fn names(&self) -> String {
        self.registered().join(", ")
    }

    /// Every field the model's plausible bounds apply to, as
    /// `integration.<model>.<field>`.
    pub fn bounded_fields(&self) -> Vec<String> {
        self.models
            .iter()
            .flat_map(|m| m.bounded_fields().iter().map(move |f| format!("integration.{}.{f}", m.name())))
            .collect()
    }

    /// Each model configured for a scenario of controller period `ts`
    /// (s): by its section of `[integration]` in `sections` if it has one,
    /// else at its defaults for that period. A section that names no model
    /// of the registry is an error.
    pub fn configure(
        &self,
        origin: &Path,
        sections: &std::collections::BTreeMap<String, toml::Value>,
        plausible: PlausibleCheck<'_>,
        ts: f64,
    ) -> Result<Vec<Configured>, FieldError> {
        let mut found: Vec<Option<Configured>> = vec![None; self.models.len()];
        for (name, section) in sections {
            let model = self.named(name).ok_or_else(|| {
                Fields::file(origin).invalid(
                    &format!("integration.{name}"),
                    format!("names no model (the models are: {})", self.names()),
                )
            })?;
            let cx = SectionContext { origin, section: format!("integration.{name}"), plausible, ts };
            found[model.index()] = Some(self.models[model.index()].parse(section, &cx)?);
        }
        Ok(self.models.iter().zip(found).map(|(m, c)| c.unwrap_or_else(|| m.defaults_for(ts))).collect())
    }

    /// `model` of `vehicle` at its default settings and its own step, with
    /// that step if it is an engine: what a physics test checks in every
    /// model alike. `None` for a handle of another registry.
    pub fn build_default(
        &self,
        model: ModelKind,
        vehicle: &Vehicle,
    ) -> Option<(Box<dyn VehiclePlant + Send>, Option<EngineStep>)> {
        let c = self.get(model)?.defaults();
        let step = c.engine().map(|e| e.step(NonZeroU32::MIN));
        Some((c.build(vehicle, NonZeroU32::MIN), step))
    }

    fn kind(&self, index: usize) -> ModelKind {
        // `register` keeps the length within u16.
        ModelKind::new(index as u16, self.models[index].name())
    }

    fn get(&self, model: ModelKind) -> Option<&Arc<dyn Registered>> {
        self.models.get(model.index()).filter(|m| m.name() == model.name())
    }
}

#[cfg(test)]
mod tests;
