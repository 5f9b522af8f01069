//! TOML reading with the path of the offending field, shared by every quadcog
//! file format (vehicles, scenarios).

use serde::de::DeserializeOwned;

use crate::field::{FieldError, Fields};

/// Deserializes `text` into `T`. A document that is not TOML, or does not
/// match the schema (unknown, missing or mistyped field), is one
/// [`FieldError`] of `fields`' origin naming the dotted path of the field
/// (`part[2].mass`, `.` for the document itself), with the line number
/// where TOML knows it.
pub fn from_toml_str<T: DeserializeOwned>(text: &str, fields: &Fields<'_>) -> Result<T, FieldError> {
    let deserializer =
        toml::Deserializer::parse(text).map_err(|e| fields.invalid(".", one_line(text, &e)))?;
    serde_path_to_error::deserialize(deserializer)
        .map_err(|e| fields.invalid(&e.path().to_string(), one_line(text, e.inner())))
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
