//! `engines/<name>/engine.toml`: an outside engine's registration.

use std::path::{Path, PathBuf};

use quadcog_input::{FieldError, Fields};
use quadcog_registry::Tolerance;
use quadcog_vehicle::Vehicle;
use serde::Deserialize;

use crate::protocol::Feature;

/// The file that registers an engine, in its own folder.
pub const ENGINE_FILE: &str = "engine.toml";

/// Default of `timeout`, s: the longest wait for one answer of the engine
/// (its handshake included, which may load a large package: Drake's import
/// takes 2-5 s on this machine kind, more under load).
pub const DEFAULT_TIMEOUT: f64 = 60.0;

/// The quick screen's tolerances of an engine whose file names none: the
/// compound assembly's (a first-order engine at its default step).
pub const DEFAULT_SCREEN: Tolerance = Tolerance { angles: 1e-4, z: 5e-4, xy_relative: 5e-4 };

/// Shortest plausible engine step, s (the built-in engines' bound).
pub(crate) const MIN_DT: f64 = 1e-7;

/// Longest plausible engine step, s: one step a 20 ms period at most.
pub(crate) const MAX_DT: f64 = 0.02;

/// An outside engine as its file registers it.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineSpec {
    /// Its name: the folder's (`engines/mujoco` is `mujoco`), or `name` of
    /// the file; a model name (lower-case letters, digits, '-').
    pub name: String,
    /// The folder: the engine's working directory.
    pub dir: PathBuf,
    /// Its command line: the program (a path with a '/' is relative to the
    /// folder, else looked up in PATH) and its arguments.
    pub command: Vec<String>,
    /// Order of accuracy in its step, as the engine's handshake must
    /// confirm.
    pub order: f64,
    /// Its step at refinement 1, s (a scenario's `[integration.<name>]
    /// dt` overrides it).
    pub dt: f64,
    /// Longest wait for one answer, s.
    pub timeout: f64,
    /// What it can fly, as the handshake must confirm.
    pub features: Vec<Feature>,
    /// The quick screen's tolerances.
    pub screen: Tolerance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EngineFile {
    name: Option<String>,
    command: Vec<String>,
    order: f64,
    dt: f64,
    timeout: Option<f64>,
    #[serde(default)]
    features: Vec<Feature>,
    screen: Option<ScreenFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScreenFile {
    angles: f64,
    z: f64,
    xy_relative: f64,
}

/// Why the engines could not be read.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A file or field of an engine is wrong.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// A folder of engines cannot be listed.
    #[error("{0}: cannot list the engines' folder: {1}")]
    Folder(PathBuf, std::io::Error),
    /// Two folders register one name.
    #[error("{0} and {1} both register an engine named {2:?}")]
    Twice(PathBuf, PathBuf, String),
}

impl EngineSpec {
    /// The engine of the file `path` (`<dir>/engine.toml`).
    pub fn load(path: &Path) -> Result<Self, EngineError> {
        let text = quadcog_input::read_text(path, quadcog_input::MAX_TOML_BYTES)
            .map_err(|e| Fields::file(path).invalid(".", format!("cannot read: {e}")))?;
        Self::from_toml_str(&text, path)
    }

    /// The engine of the text of its file `path`.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, EngineError> {
        let f = Fields::file(path);
        let file: EngineFile = quadcog_input::from_toml_str(text, &f)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let folder = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let name = file.name.unwrap_or(folder);
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
        {
            return Err(f
                .invalid(
                    "name",
                    format!(
                        "{name:?}: use lower-case letters, digits and '-' (the folder's name is the default)"
                    ),
                )
                .into());
        }
        // The folder resolved once, against the folder quadcog runs in:
        // the engine runs in it, and a command relative to it is joined to
        // it once (a relative `--engines DIR` is not joined twice).
        let dir = dir.canonicalize().unwrap_or_else(|_| {
            let here = if dir.as_os_str().is_empty() { Path::new(".") } else { dir.as_path() };
            std::path::absolute(here).unwrap_or(dir.clone())
        });
        if file.command.is_empty() || file.command[0].is_empty() {
            return Err(f.invalid("command", "names no program").into());
        }
        if !(file.order.is_finite() && file.order > 0.0 && file.order <= 8.0) {
            return Err(f.invalid("order", format!("{}: must be in (0, 8]", file.order)).into());
        }
        if !(file.dt.is_finite() && (MIN_DT..=MAX_DT).contains(&file.dt)) {
            return Err(f.invalid("dt", format!("{} s: must be in [{MIN_DT}, {MAX_DT}] s", file.dt)).into());
        }
        let timeout = file.timeout.unwrap_or(DEFAULT_TIMEOUT);
        if !(timeout.is_finite() && timeout > 0.0 && timeout <= 3600.0) {
            return Err(f.invalid("timeout", format!("{timeout} s: must be in (0, 3600] s")).into());
        }
        let screen = match file.screen {
            None => DEFAULT_SCREEN,
            Some(s) => {
                for (field, x) in
                    [("screen.angles", s.angles), ("screen.z", s.z), ("screen.xy_relative", s.xy_relative)]
                {
                    if !(x.is_finite() && x > 0.0) {
                        return Err(f.invalid(field, format!("{x}: must be positive")).into());
                    }
                }
                Tolerance { angles: s.angles, z: s.z, xy_relative: s.xy_relative }
            }
        };
        let mut features = file.features;
        features.sort();
        features.dedup();
        Ok(Self {
            name,
            dir,
            command: file.command,
            order: file.order,
            dt: file.dt,
            timeout,
            features,
            screen,
        })
    }

    /// The program to start: a path with a '/' relative to the folder.
    pub fn program(&self) -> PathBuf {
        program_in(&self.dir, &self.command[0])
    }

    /// Whether the engine supports `feature`.
    pub fn supports(&self, feature: Feature) -> bool {
        self.features.contains(&feature)
    }
}

/// Every engine of `folders`, each a folder of engine folders (`engines/`
/// holding `mujoco/engine.toml`, ...) or one engine's folder (holding its
/// `engine.toml`); a folder that does not exist holds none. In folder order, each folder's engines by name; a name registered
/// twice is an error naming both files.
pub fn discover(folders: &[PathBuf]) -> Result<Vec<EngineSpec>, EngineError> {
    let mut out: Vec<EngineSpec> = Vec::new();
    for folder in folders {
        if !folder.is_dir() {
            continue;
        }
        let mut files: Vec<PathBuf> = if folder.join(ENGINE_FILE).is_file() {
            vec![folder.join(ENGINE_FILE)]
        } else {
            let entries = std::fs::read_dir(folder).map_err(|e| EngineError::Folder(folder.clone(), e))?;
            entries
                .filter_map(Result::ok)
                .map(|e| e.path().join(ENGINE_FILE))
                .filter(|p| p.is_file())
                .collect()
        };
        files.sort();
        for file in files {
            let spec = EngineSpec::load(&file)?;
            if let Some(other) = out.iter().find(|o| o.name == spec.name) {
                return Err(EngineError::Twice(other.dir.join(ENGINE_FILE), file, spec.name));
            }
            out.push(spec);
        }
    }
    Ok(out)
}

/// What a flight of `vehicle` asks of an engine: its motor lag, rotor and
/// body drag, whether its inertia is physical, and (from the scenario)
/// wind and payload events.
pub(crate) fn needs(vehicle: &Vehicle, wind: bool, events: bool) -> Vec<Feature> {
    needs_of(vehicle, quadcog_interop::inspect(vehicle).physical, wind, events)
}

/// [`needs`], with whether the vehicle is physical known already.
pub(crate) fn needs_of(vehicle: &Vehicle, physical: bool, wind: bool, events: bool) -> Vec<Feature> {
    let mut out = Vec::new();
    if vehicle.motor_time_constant().is_some() {
        out.push(Feature::MotorLag);
    }
    if let Some(aero) = vehicle.aero() {
        if aero.has_rotor_drag() {
            out.push(Feature::RotorDrag);
        }
        if aero.has_body_drag() {
            out.push(Feature::BodyDrag);
        }
    }
    if wind {
        out.push(Feature::Wind);
    }
    if events {
        out.push(Feature::PayloadEvents);
    }
    if !physical {
        out.push(Feature::NonPhysicalInertia);
    }
    out
}

/// `spec`'s file as a refusal names it: relative to the current directory
/// when it lies under it (a campaign's record names the same file
/// wherever its clone is), else as found.
pub(crate) fn shown_file(spec: &EngineSpec) -> String {
    let file = spec.dir.join(ENGINE_FILE);
    let here = std::env::current_dir().ok().and_then(|d| d.canonicalize().ok());
    here.and_then(|d| file.strip_prefix(d).ok().map(|p| p.display().to_string()))
        .unwrap_or_else(|| file.display().to_string())
}

/// The one line refusing a flight that needs what `spec` lacks, if it
/// does: `needs` as [`needs`] lists them.
pub(crate) fn refusal(spec: &EngineSpec, needs: &[Feature]) -> Option<String> {
    let lacking: Vec<&str> = needs.iter().filter(|f| !spec.supports(**f)).map(|f| f.describe()).collect();
    (!lacking.is_empty()).then(|| {
        format!(
            "the engine {} cannot fly this scenario: it does not support {} ({})",
            spec.name,
            lacking.join(", "),
            shown_file(spec)
        )
    })
}

/// The program a command names, as run in `dir`: a relative path with a
/// '/' is joined to `dir`; a bare name is looked up in PATH.
pub(crate) fn program_in(dir: &Path, program: &str) -> PathBuf {
    let p = Path::new(program);
    if program.contains('/') && p.is_relative() { dir.join(p) } else { p.to_path_buf() }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str =
        "command = [\"python3\", \"engine.py\"]\norder = 1\ndt = 1e-4\nfeatures = [\"wind\"]\n";

    fn spec(text: &str) -> Result<EngineSpec, String> {
        EngineSpec::from_toml_str(text, Path::new("engines/mine/engine.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn an_engine_file_names_its_engine_after_its_folder() {
        let s = spec(GOOD).expect("valid");
        assert_eq!(s.name, "mine");
        assert_eq!(s.program(), Path::new("python3"), "a bare program is looked up in PATH");
        assert_eq!((s.order, s.dt, s.timeout, s.screen), (1.0, 1e-4, DEFAULT_TIMEOUT, DEFAULT_SCREEN));
        assert!(s.supports(Feature::Wind) && !s.supports(Feature::MotorLag));
        // Relative to the folder, resolved once against the current one:
        // the engine starts in its folder, so a relative path would be
        // joined to it twice.
        let relative = spec(&GOOD.replace("\"python3\"", "\"../../.venv/bin/python\"")).unwrap();
        let here = std::env::current_dir().unwrap();
        assert_eq!(relative.program(), here.join("engines/mine/../../.venv/bin/python"));
        assert!(relative.program().is_absolute());
    }

    #[test]
    fn a_bad_engine_file_is_one_line_naming_its_field() {
        for (text, words) in [
            (GOOD.replace("order = 1", "order = 0"), "engines/mine/engine.toml: order: 0: must be in (0, 8]"),
            (GOOD.replace("dt = 1e-4", "dt = 1.0"), "engines/mine/engine.toml: dt: 1 s: must be in"),
            (
                GOOD.replace("[\"python3\", \"engine.py\"]", "[]"),
                "engines/mine/engine.toml: command: names no program",
            ),
            (
                GOOD.replace("\"wind\"", "\"warp\""),
                "engines/mine/engine.toml: features[0]: unknown variant `warp`",
            ),
            (format!("{GOOD}name = \"Mine\"\n"), "engines/mine/engine.toml: name: \"Mine\": use lower-case"),
            (format!("{GOOD}timeout = -1\n"), "engines/mine/engine.toml: timeout: -1 s"),
            (format!("{GOOD}colour = 1\n"), "engines/mine/engine.toml: colour: unknown field"),
        ] {
            let err = spec(&text).unwrap_err();
            assert!(err.starts_with(words), "{words:?}: {err}");
            assert_eq!(err.lines().count(), 1, "{err}");
        }
    }

    #[test]
    fn a_flight_needing_what_an_engine_lacks_is_refused_naming_both() {
        let s = spec(GOOD).unwrap();
        assert_eq!(refusal(&s, &[Feature::Wind]), None);
        let line = refusal(&s, &[Feature::Wind, Feature::MotorLag, Feature::PayloadEvents]).expect("refused");
        assert!(
            line.starts_with("the engine mine cannot fly this scenario: it does not support motor lag (motor_lag), payload events (payload_events)"),
            "{line}"
        );
    }

    #[test]
    fn two_folders_registering_one_name_are_an_error_naming_both_files() {
        let root = std::env::temp_dir().join(format!("quadcog-engines-discover-{}", std::process::id()));
        for folder in ["a/mine", "b/mine"] {
            std::fs::create_dir_all(root.join(folder)).unwrap();
            std::fs::write(root.join(folder).join(ENGINE_FILE), GOOD).unwrap();
        }
        let found = discover(&[root.join("a"), root.join("missing")]).expect("one engine");
        assert_eq!(found.len(), 1);
        let one = discover(&[root.join("b/mine")]).expect("an engine's own folder");
        assert_eq!(one[0].name, "mine");
        let err = discover(&[root.join("a"), root.join("b")]).unwrap_err().to_string();
        assert!(
            err.contains("a/mine/engine.toml and") && err.contains("b/mine/engine.toml both register"),
            "{err}"
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}
