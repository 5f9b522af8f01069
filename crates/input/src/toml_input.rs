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

/// The longest key a message quotes from the text.
const MAX_QUOTED_KEY: usize = 64;

fn one_line(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            // A duplicate's span is the key as written: name it.
            let key = text
                .get(span)
                .map(str::trim)
                .filter(|k| !k.is_empty() && k.len() <= MAX_QUOTED_KEY && !k.contains('\n'));
            match key {
                Some(k) if message.starts_with("duplicate") => format!("{message} {k:?} (line {line})"),
                _ => format!("{message} (line {line})"),
            }
        }
        None => message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A key given twice is named, with its line.
    #[test]
    fn a_duplicate_key_is_named() {
        let fields = Fields::new("f.toml");
        let e = from_toml_str::<toml::Table>("name = \"a\"\nmass = 1\nname = \"b\"\n", &fields).unwrap_err();
        assert_eq!(e.to_string(), "f.toml: .: duplicate key \"name\" (line 3)");
    }
}
