//! The model registry: every model a scenario can be run through, each
//! registered once.
//!
//! A model is a [`ModelDef`]: its name, how it is built from a vehicle
//! (which may be slipped or faulted) and its settings at a refinement
//! level, whether it is an engine with a step the verdict refines (and its
//! order of accuracy), and its settings section in the scenario file,
//! `[integration.<name>]`. The harness, the study, the verdict, the claims,
//! the CLI and the plausible bounds read the registry; nothing else names a
//! model. The first model registered is the **reference** (the equation
//! model): the engines are judged against it.
//!
//! The three built-in models are registered when the registry is first
//! read; a program using the library registers its own at run time with
//! [`register`] (see `docs/adding-a-model.md` and the workspace's
//! `examples/adding_a_model.rs`).

use std::any::Any;
use std::num::NonZeroU32;
use std::path::Path;
use std::str::FromStr;
use std::sync::{Arc, OnceLock, RwLock};

use quadcog_input::{FieldError, Fields};
use quadcog_vehicle::{Vehicle, VehiclePlant};

use crate::compare::Tolerance;

/// A model's validated settings, as its section of a scenario file set
/// them (or its defaults): the model's own type inside.
#[derive(Clone)]
pub struct Settings(Arc<dyn Any + Send + Sync>);

impl Settings {
    /// Settings holding `value`.
    pub fn new<T: Any + Send + Sync>(value: T) -> Self {
        Self(Arc::new(value))
    }

    /// The settings as the model's own type, if they are of it.
    pub fn get<T: Any>(&self) -> Option<&T> {
        self.0.downcast_ref()
    }
}

impl std::fmt::Debug for Settings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Settings(..)")
    }
}

/// What makes a model an engine: a step the verdict refines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engine {
    /// Order of accuracy in its step: the verdict's Richardson
    /// extrapolation and its observed-order band are built on it (rapier's
    /// semi-implicit Euler: 1).
    pub order: f64,
    /// The quick screen's fixed tolerances against the reference.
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

/// The check of one plausible bound: the field's dotted path, whether the
/// value is plausible, and what to say when it is not.
pub(crate) type PlausibleCheck<'a> = &'a dyn Fn(&str, bool, &dyn Fn() -> String) -> Result<(), FieldError>;

/// What a model's settings parser may use: the file, the dotted path of
/// the section, and the file's `[implausible]` acknowledgements.
pub struct SectionContext<'a> {
    /// The scenario file.
    pub origin: &'a Path,
    /// The section's dotted path (`integration.welded`).
    pub section: String,
    pub(crate) plausible: PlausibleCheck<'a>,
}

impl SectionContext<'_> {
    /// Checks that name the file.
    pub fn fields(&self) -> Fields<'_> {
        Fields::file(self.origin)
    }

    /// An error of a settings type's own check (labelled, with a field
    /// relative to the section), as found in this section of the file.
    pub fn relabel(&self, e: FieldError) -> FieldError {
        e.in_file(self.origin, &self.section)
    }

    /// The dotted path of `field` of the section.
    pub fn path(&self, field: &str) -> String {
        format!("{}.{field}", self.section)
    }

    /// An error at `field` of the section.
    pub fn invalid(&self, field: &str, problem: impl Into<String>) -> FieldError {
        self.fields().invalid(&self.path(field), problem)
    }

    /// Ok when `ok` or when the file acknowledges `field` of the section
    /// in its `[implausible]` table (the field must be one of the model's
    /// [`ModelDef::bounded_fields`]); else an error saying what is
    /// implausible and how to acknowledge it.
    pub fn plausible(&self, field: &str, ok: bool, problem: &dyn Fn() -> String) -> Result<(), FieldError> {
        (self.plausible)(&self.path(field), ok, problem)
    }

    /// The section deserialized into `T`; a field that does not match the
    /// schema is an error naming its dotted path.
    pub fn deserialize<T: serde::de::DeserializeOwned>(
        &self,
        section: &toml::Value,
    ) -> Result<T, FieldError> {
        serde_path_to_error::deserialize(section.clone()).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { self.section.clone() } else { self.path(&path) };
            self.fields().invalid(&field, e.inner().message().to_owned())
        })
    }
}

/// A model, registered once.
pub trait ModelDef: Send + Sync + 'static {
    /// Lower-case name: on the command line, in file names, and the
    /// scenario file's section `[integration.<name>]`.
    fn name(&self) -> &'static str;

    /// `Some` for an engine: a model with a step the verdict refines.
    fn engine(&self) -> Option<Engine> {
        None
    }

    /// The settings of a scenario whose file has no section for the model.
    fn default_settings(&self) -> Settings;

    /// The model's section of a scenario file, parsed and validated.
    fn parse_settings(&self, section: &toml::Value, cx: &SectionContext<'_>) -> Result<Settings, FieldError>;

    /// The fields of its section that plausible bounds apply to (what a
    /// file's `[implausible]` may name, after `integration.<name>.`).
    fn bounded_fields(&self) -> &'static [&'static str] {
        &[]
    }

    /// The model of `vehicle` with `settings` at `refinement`: an engine's
    /// step divided by it; the reference's own step divided by it too (its
    /// refinement 2 estimates its own error).
    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &Settings,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send>;

    /// An engine's step at `refinement` (`None` for a model without one).
    fn step(&self, _settings: &Settings, _refinement: NonZeroU32) -> Option<EngineStep> {
        None
    }
}

/// Why a model cannot be registered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RegistryError {
    /// A model of that name is registered already.
    #[error("a model named {0:?} is registered already")]
    Taken(String),
    /// The name cannot be used.
    #[error(
        "model name {0:?}: use lower-case letters, digits and '-' (it names files and a scenario section)"
    )]
    BadName(String),
}

/// A registered model: a handle on its [`ModelDef`], in registration
/// order (the reference first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModelKind(u16);

#[allow(non_upper_case_globals)]
impl ModelKind {
    /// The closed-form Newton-Euler model (RK4): the reference.
    pub const Equations: ModelKind = ModelKind(0);
    /// rapier, one compound body.
    pub const Compound: ModelKind = ModelKind(1);
    /// rapier, one body per part, welded.
    pub const Welded: ModelKind = ModelKind(2);
}

impl ModelKind {
    pub(crate) fn at(index: usize) -> Self {
        Self(u16::try_from(index).expect("fewer than 65,536 models"))
    }

    /// Every registered model, the reference first: the one list of model
    /// names.
    pub fn all() -> Vec<ModelKind> {
        (0..len()).map(Self::at).collect()
    }

    /// The engines: the models with a step the verdict refines, in
    /// registration order.
    pub fn engines() -> Vec<ModelKind> {
        Self::all().into_iter().filter(|m| m.is_engine()).collect()
    }

    /// The reference every engine is judged against (registered first).
    pub fn reference() -> ModelKind {
        ModelKind(0)
    }

    /// Its registration.
    pub fn def(self) -> &'static dyn ModelDef {
        at(usize::from(self.0))
    }

    /// Lower-case name used on the command line, in file names and as the
    /// scenario section `[integration.<name>]`.
    pub fn name(self) -> &'static str {
        self.def().name()
    }

    /// Its position in the registry (the reference is 0): what keys a
    /// model's colour in the figures.
    pub fn index(self) -> usize {
        usize::from(self.0)
    }

    /// `Some` for an engine.
    pub fn engine(self) -> Option<Engine> {
        self.def().engine()
    }

    /// True for an engine.
    pub fn is_engine(self) -> bool {
        self.engine().is_some()
    }

    /// The model named `name`, if one is registered.
    pub fn named(name: &str) -> Option<ModelKind> {
        Self::all().into_iter().find(|m| m.name() == name)
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for ModelKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for ModelKind {
    /// By name, as [`ModelKind::named`] (a model registered in this process).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

impl FromStr for ModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ModelKind::named(s).ok_or_else(|| {
            let names: Vec<&str> = ModelKind::all().iter().map(|m| m.name()).collect();
            format!("unknown model {s:?}: expected one of {}", names.join(", "))
        })
    }
}

fn registry() -> &'static RwLock<Vec<&'static dyn ModelDef>> {
    static REGISTRY: OnceLock<RwLock<Vec<&'static dyn ModelDef>>> = OnceLock::new();
    REGISTRY.get_or_init(|| RwLock::new(crate::builtin_models()))
}

/// Registers `model` for the rest of the process: every scenario can then
/// be run through it, its section read from scenario files, and the study
/// and the verdict include it (an engine is judged against the reference).
/// Scenarios resolved before the registration hold no settings of it and
/// fly it at its defaults.
pub fn register(model: Box<dyn ModelDef>) -> Result<ModelKind, RegistryError> {
    let name = model.name();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-') {
        return Err(RegistryError::BadName(name.to_owned()));
    }
    let mut list = registry().write().unwrap_or_else(|e| e.into_inner());
    if list.iter().any(|m| m.name() == name) {
        return Err(RegistryError::Taken(name.to_owned()));
    }
    list.push(Box::leak(model));
    Ok(ModelKind::at(list.len() - 1))
}

/// The number of models registered.
pub(crate) fn len() -> usize {
    registry().read().unwrap_or_else(|e| e.into_inner()).len()
}

/// The model at `index` of the registry.
pub(crate) fn at(index: usize) -> &'static dyn ModelDef {
    registry().read().unwrap_or_else(|e| e.into_inner())[index]
}
