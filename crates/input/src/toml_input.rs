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
    within_values(text).map_err(|problem| fields.invalid(".", problem))?;
    let deserializer =
        toml::Deserializer::parse(text).map_err(|e| fields.invalid(".", one_line(text, &e)))?;
    serde_path_to_error::deserialize(deserializer)
        .map_err(|e| fields.invalid(&e.path().to_string(), one_line(text, e.inner())))
}

/// Most values a TOML document quadcog reads may hold: array items and
/// table headers, counted before it is parsed. The largest shipped file
/// holds a few hundred; the parser holds about 150 bytes a value, so the
/// bound keeps a 16 MiB file's parse under 20 MB, where a vehicle whose
/// `joint` held 3.9 million numbers took 600 MB and a scenario of 390,000
/// reference steps 710 MB (and flew).
pub const MAX_TOML_VALUES: usize = 100_000;

/// Ok when `text` holds at most [`MAX_TOML_VALUES`] values (commas and
/// table headers outside strings and comments); else the line where the
/// count passed the bound. A lexical count, not a parse: a document it
/// passes may still be refused by the parser, never the other way round
/// for a document that parses.
pub fn within_values(text: &str) -> Result<(), String> {
    let bytes = text.as_bytes();
    let (mut i, mut values, mut line, mut line_start) = (0, 0usize, 1usize, true);
    while i < bytes.len() {
        let b = bytes[i];
        let rest = &bytes[i..];
        let counted = match b {
            b'\n' => {
                line += 1;
                line_start = true;
                i += 1;
                continue;
            }
            b' ' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'#' => {
                i += rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len());
                continue;
            }
            b'"' | b'\'' => {
                let quote = b;
                let triple = rest.starts_with(&[quote; 3]);
                let (open, close): (usize, &[u8]) = if triple { (3, &rest[..3]) } else { (1, &rest[..1]) };
                let mut j = open;
                while j < rest.len() && !rest[j..].starts_with(close) && (triple || rest[j] != b'\n') {
                    // A basic string's escape hides the next byte (a
                    // line-ending backslash, its newline).
                    let step = if quote == b'"' && rest[j] == b'\\' { 2 } else { 1 };
                    line += rest[j..(j + step).min(rest.len())].iter().filter(|&&c| c == b'\n').count();
                    j += step;
                }
                i += (j + close.len()).min(rest.len());
                line_start = false;
                continue;
            }
            b',' => true,
            b'[' => line_start,
            _ => false,
        };
        line_start = false;
        if counted {
            values += 1;
            if values > MAX_TOML_VALUES {
                return Err(format!(
                    "holds more than {MAX_TOML_VALUES} values (array items and tables) by line {line}: no vehicle or scenario has so many"
                ));
            }
        }
        i += 1;
    }
    Ok(())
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

    /// Values past the bound are refused before the parse, naming the
    /// line; commas and brackets in strings and comments do not count.
    #[test]
    fn values_are_counted_before_the_parse() {
        let fields = Fields::new("f.toml");
        let many = format!("a = 1\nb = [{}]\n", vec!["0"; MAX_TOML_VALUES + 2].join(","));
        let e = from_toml_str::<toml::Table>(&many, &fields).unwrap_err().to_string();
        assert!(e.contains(&format!("more than {MAX_TOML_VALUES} values")) && e.contains("by line 2"), "{e}");
        let headers = "[[t]]\n".repeat(MAX_TOML_VALUES + 1);
        assert!(within_values(&headers).is_err());
        let quiet = format!(
            "d = \"{c}\"\ne = '{c}'\nf = \"\"\"\n{c}\n\"\"\"\ng = \"\\\"{c}\"\n# {c}\nh = [[1, 2], [3]]\n",
            c = ",".repeat(MAX_TOML_VALUES + 1)
        );
        assert_eq!(within_values(&quiet), Ok(()));
        assert_eq!(from_toml_str::<toml::Table>(&quiet, &fields).map(|t| t.len()).unwrap(), 5);
    }

    /// A key given twice is named, with its line.
    #[test]
    fn a_duplicate_key_is_named() {
        let fields = Fields::new("f.toml");
        let e = from_toml_str::<toml::Table>("name = \"a\"\nmass = 1\nname = \"b\"\n", &fields).unwrap_err();
        assert_eq!(e.to_string(), "f.toml: .: duplicate key \"name\" (line 3)");
    }
}
