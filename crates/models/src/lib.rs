//! The built-in models, listed once: [`builtin`] registers the equation
//! model (the reference), then the compound and the welded rapier
//! assemblies. Each model's own crate holds everything about it (its
//! [`quadcog_registry::Model`] implementation: name, settings section and
//! bounds, order, screen, step, build); this crate holds only the list,
//! the handles of its places ([`EQUATIONS`], [`COMPOUND`], [`WELDED`]),
//! and the scenario entry points that resolve in it ([`resolve`],
//! [`load`], [`parse`], [`from_toml_str`]).
//!
//! A shipped model adds one line to [`builtin`] (and a handle beside the
//! others if code names it); nothing else of the workspace names it.
//!
//! ```
//! let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
//! assert_eq!(scenario.registry().reference(), quadcog_models::EQUATIONS);
//! assert_eq!(scenario.engines(), [quadcog_models::COMPOUND, quadcog_models::WELDED]);
//! ```

use std::path::Path;
use std::sync::Arc;

use quadcog_equations::Equations;
use quadcog_multibody::{Assembly, Rapier};
use quadcog_registry::{ModelKind, Registry};
use quadcog_scenario::{ParsedScenario, Scenario, ScenarioError};

/// The closed-form Newton-Euler model (RK4): the reference.
pub const EQUATIONS: ModelKind = ModelKind::new(0, "equations");
/// The reference of the built-in registry: the equation model.
pub const REFERENCE: ModelKind = EQUATIONS;
/// rapier, one compound body.
pub const COMPOUND: ModelKind = ModelKind::new(1, "compound");
/// rapier, one body per part, welded.
pub const WELDED: ModelKind = ModelKind::new(2, "welded");

/// The built-in models, the reference first, each at its handle's place.
pub fn builtin() -> Registry {
    let list = || -> Result<Registry, quadcog_registry::RegistryError> {
        let mut r = Registry::new(Equations)?;
        r.register(Rapier(Assembly::Compound))?;
        r.register(Rapier(Assembly::Welded))?;
        Ok(r)
    };
    // The names are fixed and distinct; the handles' test checks the places.
    list().expect("the built-in models register")
}

/// The handle of a rapier assembly in the built-in registry.
pub fn kind_of(assembly: Assembly) -> ModelKind {
    match assembly {
        Assembly::Compound => COMPOUND,
        Assembly::Welded => WELDED,
    }
}

thread_local! {
    /// The registry records are read back with on this thread ([`reading`]).
    static READING: std::cell::RefCell<Option<Registry>> = const { std::cell::RefCell::new(None) };
}

/// Runs `read` with the models of records read back on this thread found in
/// `registry` (its outside engines too, flown or not): what `merge` does
/// with the registry of its process. Outside a `reading`, a record names a
/// built-in model. Nests; the previous registry is back afterwards, a
/// panic included.
pub fn reading<T>(registry: &Registry, read: impl FnOnce() -> T) -> T {
    struct Restore(Option<Registry>);
    impl Drop for Restore {
        fn drop(&mut self) {
            READING.with_borrow_mut(|r| *r = self.0.take());
        }
    }
    let _restore = Restore(READING.with_borrow_mut(|r| r.replace(registry.clone())));
    read()
}

/// The model a record names: in the registry of the enclosing [`reading`],
/// else among the built-in models.
pub fn record_model(name: &str) -> Result<ModelKind, String> {
    READING.with_borrow(|r| match r {
        Some(registry) => registry.parse(name),
        None => builtin().parse(name),
    })
}

/// A model by its name, for records read back (campaign and power shards):
/// use as `#[serde(deserialize_with = "quadcog_models::by_name")]`; the
/// name is looked up by [`record_model`].
pub fn by_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<ModelKind, D::Error> {
    let name = <String as serde::Deserialize>::deserialize(d)?;
    record_model(&name).map_err(serde::de::Error::custom)
}

/// Reads a shipped scenario by name, or a scenario file by path, for the
/// built-in models ([`Scenario::resolve_in`]).
pub fn resolve(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    Scenario::resolve_in(name_or_path, &Arc::new(builtin()))
}

/// Reads and validates a scenario file, and loads its vehicle, for the
/// built-in models ([`Scenario::load_in`]).
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    Scenario::load_in(path, &Arc::new(builtin()))
}

/// Parses and validates scenario text (no I/O) for the built-in models;
/// `origin` is the file it came from (the vehicle path is relative to it).
pub fn parse(text: &str, origin: &Path) -> Result<ParsedScenario, ScenarioError> {
    ParsedScenario::parse_in(text, origin, &Arc::new(builtin()))
}

/// Parses and validates scenario text, then loads the vehicle it names,
/// for the built-in models.
pub fn from_toml_str(text: &str, origin: &Path) -> Result<Scenario, ScenarioError> {
    parse(text, origin)?.resolve()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_registry_holds_the_three_models_at_their_handles() {
        let r = builtin();
        assert_eq!(r.all(), [EQUATIONS, COMPOUND, WELDED]);
        assert_eq!(r.reference(), REFERENCE);
        assert_eq!(r.engines(), [COMPOUND, WELDED]);
        assert_eq!(r.parse("welded"), Ok(WELDED));
        assert_eq!([Assembly::Compound, Assembly::Welded].map(kind_of), [COMPOUND, WELDED]);
        let err = r.parse("rapier").unwrap_err();
        assert!(err.contains("equations, compound, welded"), "{err}");
    }

    #[test]
    fn a_record_names_a_builtin_model() {
        let read =
            |name: &str| by_name(serde::de::value::StrDeserializer::<serde::de::value::Error>::new(name));
        assert_eq!(read("compound"), Ok(COMPOUND));
        assert!(read("rapier").unwrap_err().to_string().contains("equations, compound, welded"));
    }

    /// Within `reading`, a record names a model of that registry (at its
    /// place there); afterwards, and after a panic, the built-ins again.
    #[test]
    fn a_record_read_with_a_registry_names_its_models() {
        let read =
            |name: &str| by_name(serde::de::value::StrDeserializer::<serde::de::value::Error>::new(name));
        let mut mine = Registry::new(Equations).unwrap();
        let welded = mine.register(Rapier(Assembly::Welded)).unwrap();
        assert_ne!(welded, WELDED, "another place");
        assert_eq!(reading(&mine, || read("welded")), Ok(welded));
        assert!(reading(&mine, || read("compound")).is_err(), "not in that registry");
        assert_eq!(reading(&mine, || reading(&builtin(), || read("welded"))), Ok(WELDED), "nested");
        assert_eq!(reading(&mine, || read("welded")), Ok(welded), "the outer one back");
        let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            reading(&mine, || panic!("while reading"))
        }));
        assert!(panicked.is_err());
        assert_eq!(read("welded"), Ok(WELDED), "the built-ins again after a panic");
    }
}
