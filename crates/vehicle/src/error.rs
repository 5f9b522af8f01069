//! The one error type of this crate: every message names the source and the
//! field path, on one line.

use std::path::PathBuf;

use quadcog_input::FieldError;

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
    /// The text is not valid TOML, does not match the schema (unknown,
    /// missing or mistyped field), or describes no physical vehicle.
    #[error(transparent)]
    Field(#[from] FieldError),
}

impl VehicleError {
    /// The field path the error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            VehicleError::Io { .. } => None,
            VehicleError::Field(e) => Some(&e.field),
        }
    }
}
