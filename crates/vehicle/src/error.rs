//! The one error type of this crate: every message names the source and the
//! field path, on one line.

use quadcog_input::FieldError;

/// A vehicle or payload description that could not be read or is unphysical.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The file could not be read.
    #[error(transparent)]
    Io(#[from] quadcog_input::ReadError),
    /// The text is not valid TOML, does not match the schema (unknown,
    /// missing or mistyped field), or describes no physical vehicle.
    #[error(transparent)]
    Field(#[from] FieldError),
}

impl VehicleError {
    /// The field path the error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            VehicleError::Io(_) => None,
            VehicleError::Field(e) => Some(&e.field),
        }
    }
}
