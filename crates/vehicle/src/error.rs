//! The one error type of this crate: every message names the source and the
//! field path, on one line.

use std::path::PathBuf;

/// A vehicle or payload description that could not be read or is unphysical.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The file could not be read.
    #[error("{origin}: cannot read: {source}")]
    Io {
        /// The file.
        origin: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML, or does not match the schema (unknown,
    /// missing or mistyped field).
    #[error("{origin}: {field}: {message}")]
    Parse {
        /// The file (or a label for text that came from elsewhere).
        origin: PathBuf,
        /// Dotted path of the offending field, `.` for the document itself.
        field: String,
        /// What is wrong, on one line.
        message: String,
    },
    /// The description parsed but is not a physical vehicle.
    #[error("{origin}: {field}: {problem}")]
    Invalid {
        /// The file (or a label for text that came from elsewhere).
        origin: PathBuf,
        /// Dotted path of the offending field, e.g. `rotor[2].motor.mass`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

impl VehicleError {
    /// The field path the error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            VehicleError::Io { .. } => None,
            VehicleError::Parse { field, .. } | VehicleError::Invalid { field, .. } => Some(field),
        }
    }
}
