//! The built-in models, listed once: [`builtin`] registers the equation
//! model (the reference), then the compound and the welded rapier
//! assemblies, and, beside the registry's own controllers (the paper's PID
//! and the geometric one), the outside controller of a process
//! (`quadcog_engines::ProcessController`, `[controller] kind = "process"`). Each model's own crate holds everything about it (its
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

use std::path::{Path, PathBuf};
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
        r.register_controller(quadcog_engines::ProcessController)?;
        Ok(r)
    };
    // The names are fixed and distinct; the handles' test checks the places.
    list().expect("the built-in models register")
}

/// The built-ins, then every outside engine of the data directory's
/// `engines/`, of `QUADCOG_ENGINES` (':'-separated folders) and of
/// `folders`, in that order: the registry a program of quadcog flies (the
/// command line, the Python package); or the line saying which engine
/// file is wrong.
pub fn with_engines(folders: &[PathBuf]) -> Result<Registry, String> {
    let shipped = quadcog_input::engines_dir();
    let mut all = vec![std::fs::canonicalize(&shipped).unwrap_or(shipped)];
    if let Some(paths) = std::env::var_os("QUADCOG_ENGINES") {
        all.extend(std::env::split_paths(&paths).filter(|p| !p.as_os_str().is_empty()));
    }
    all.extend(folders.iter().cloned());
    let mut registry = builtin();
    let specs = quadcog_engines::discover(&all).map_err(|e| e.to_string())?;
    for spec in &specs {
        let file = spec.dir.join(quadcog_engines::ENGINE_FILE);
        registry
            .register(quadcog_engines::Outside::new(spec.clone()))
            .map_err(|e| format!("{}: {e}", file.display()))?;
    }
    Ok(registry)
}

/// `registry` flying `models` (names; the reference is always flown), or
/// the built-in models when `models` is empty.
pub fn flying(registry: &Registry, models: &[String]) -> Result<Registry, String> {
    let builtins = builtin();
    let builtins = builtins.registered();
    let flown: Vec<&str> =
        if models.is_empty() { builtins } else { models.iter().map(String::as_str).collect() };
    registry.flying(&flown)
}

/// The handle of a rapier assembly in the built-in registry.
pub fn kind_of(assembly: Assembly) -> ModelKind {
    match assembly {
        Assembly::Compound => COMPOUND,
        Assembly::Welded => WELDED,
    }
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
}
