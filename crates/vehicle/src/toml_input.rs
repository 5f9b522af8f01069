//! TOML reading with the path of the offending field, shared by every quadcog
//! file format (vehicles here, scenarios in the harness).

use serde::de::DeserializeOwned;

/// A TOML document that did not parse or did not match its schema.
#[derive(Debug, Clone, PartialEq)]
pub struct TomlFieldError {
    /// Dotted path of the offending field (`part[2].mass`), `.` for the
    /// document itself.
    pub field: String,
    /// One-line description, with the line number where TOML knows it.
    pub message: String,
}

/// Deserializes `text` into `T`, reporting the field path on failure.
pub fn from_toml_str<T: DeserializeOwned>(text: &str) -> Result<T, TomlFieldError> {
    let deserializer = toml::Deserializer::parse(text)
        .map_err(|e| TomlFieldError { field: ".".to_owned(), message: one_line(text, &e) })?;
    serde_path_to_error::deserialize(deserializer)
        .map_err(|e| TomlFieldError { field: e.path().to_string(), message: one_line(text, e.inner()) })
}

fn one_line(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("{message} (line {line})")
        }
        None => message,
    }
}
