//! The field error and the checks that produce it.

use std::fmt;
use std::path::Path;

/// A value that cannot be used: the file (or label) it came from, the
/// dotted path of the field, and what is wrong, on one line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{origin}: {field}: {problem}")]
pub struct FieldError {
    /// The file as it was resolved, or a label (`controller`, `multibody`).
    pub origin: String,
    /// Dotted path of the field, e.g. `rotor[2].motor.mass`; `.` for the
    /// document itself.
    pub field: String,
    /// What is wrong.
    pub problem: String,
}

impl FieldError {
    /// The same error, as found in `origin` under the field path `prefix`
    /// (empty for none): how a loader reports a check made by a settings
    /// type on the values it read.
    pub fn in_file(self, origin: &Path, prefix: &str) -> Self {
        let field = if prefix.is_empty() { self.field } else { format!("{prefix}.{}", self.field) };
        Self { origin: origin.display().to_string(), field, problem: self.problem }
    }
}

/// The checks of one source of values: every failure names the source and
/// the field.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a> {
    origin: Origin<'a>,
}

#[derive(Debug, Clone, Copy)]
enum Origin<'a> {
    Label(&'a str),
    File(&'a Path),
}

impl fmt::Display for Origin<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Label(l) => f.write_str(l),
            Origin::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl<'a> Fields<'a> {
    /// Checks of values labelled `origin` (a file name or a settings label).
    pub const fn new(origin: &'a str) -> Self {
        Self { origin: Origin::Label(origin) }
    }

    /// Checks of values read from the file `path`.
    pub const fn file(path: &'a Path) -> Self {
        Self { origin: Origin::File(path) }
    }

    /// An error at `field`.
    pub fn invalid(&self, field: &str, problem: impl Into<String>) -> FieldError {
        FieldError { origin: self.origin.to_string(), field: field.to_owned(), problem: problem.into() }
    }

    /// `x`, if finite.
    pub fn finite(&self, field: &str, x: f64) -> Result<f64, FieldError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.invalid(field, format!("must be finite, got {}", short(x))))
        }
    }

    /// `x`, if finite and positive.
    pub fn positive(&self, field: &str, x: f64) -> Result<f64, FieldError> {
        self.finite(field, x)?;
        if x > 0.0 { Ok(x) } else { Err(self.invalid(field, format!("must be positive, got {}", short(x)))) }
    }

    /// `x`, if finite and not negative.
    pub fn non_negative(&self, field: &str, x: f64) -> Result<f64, FieldError> {
        self.finite(field, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(field, format!("must not be negative, got {}", short(x))))
        }
    }

    /// `x`, if every component is finite (the error names `field[i]`).
    pub fn finite3(&self, field: &str, x: &[f64; 3]) -> Result<[f64; 3], FieldError> {
        for (i, &xi) in x.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), xi)?;
        }
        Ok(*x)
    }

    /// `text`, if it is not blank.
    pub fn not_blank<'t>(&self, field: &str, text: &'t str) -> Result<&'t str, FieldError> {
        if text.trim().is_empty() { Err(self.invalid(field, "must not be empty")) } else { Ok(text) }
    }
}

/// `text` cut to at most `chars` characters, with `...` where it was
/// cut: what a message repeats of a file's text (a parser's error quoting
/// the 200,000 numbers it did not expect).
pub fn clip(text: &str, chars: usize) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(chars) {
        Some((at, _)) => format!("{}...", &text[..at]).into(),
        None => text.into(),
    }
}

/// Most digits a number in a message keeps as it was written
/// ([`shorten_numbers`]): a u64 as the input wrote it.
pub const MAX_MESSAGE_DIGITS: usize = 20;

/// `text` with every number of more than [`MAX_MESSAGE_DIGITS`] digits
/// written [`short`]: what a message another crate formatted says of a
/// huge or tiny input (serde writes `1e-300` as 302 digits).
pub fn shorten_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        out.push_str(&rest[..start]);
        rest = &rest[start..];
        let end = rest.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(rest.len());
        let number = rest[..end].trim_end_matches('.');
        let digits = number.bytes().filter(u8::is_ascii_digit).count();
        match number.parse::<f64>() {
            Ok(x) if digits > MAX_MESSAGE_DIGITS => out.push_str(&short(x)),
            _ => out.push_str(number),
        }
        rest = &rest[number.len()..];
    }
    out.push_str(rest);
    out
}

/// `x` with at most six significant digits, for messages: `1.26592`,
/// `0.2`, `1e300` (never three hundred digits of a huge or tiny number).
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-4..6).contains(&exponent) {
        let decimals = (5 - exponent).max(0) as usize;
        let text = format!("{x:.decimals$}");
        if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_owned() } else { text }
    } else {
        let text = format!("{x:.5e}");
        let (mantissa, exp) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        format!("{mantissa}e{exp}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quote is cut by characters, not bytes, and says where.
    #[test]
    fn a_quote_is_clipped_by_characters() {
        assert_eq!(clip("abc", 3), "abc");
        assert_eq!(clip("\u{e9}\u{e9}\u{e9}\u{e9}", 2), "\u{e9}\u{e9}...");
    }

    /// Only numbers past 20 digits are rewritten, sign and text kept.
    #[test]
    fn long_numbers_in_a_message_are_shortened() {
        let tiny = format!("got `0.{}1`, expected u32", "0".repeat(299));
        assert_eq!(shorten_numbers(&tiny), "got `1e-300`, expected u32");
        let huge = format!("must be -1 or +1, got -1{}.", "0".repeat(300));
        assert_eq!(shorten_numbers(&huge), "must be -1 or +1, got -1e300.");
        let kept = "case 18446744073709551615 at t = 1.5 s, v1.2.3";
        assert_eq!(shorten_numbers(kept), kept);
    }

    /// Six significant digits at most, trailing zeros dropped.
    #[test]
    fn short_numbers_have_six_significant_digits() {
        for (x, text) in [
            (1.2659174, "1.26592"),
            (0.2, "0.2"),
            (-1e300, "-1e300"),
            (123456789.0, "1.23457e8"),
            (1.5e-7, "1.5e-7"),
            (42.0, "42"),
            (0.000123456789, "0.000123457"),
        ] {
            assert_eq!(short(x), text, "{x}");
        }
    }

    #[test]
    fn every_check_names_origin_and_field() {
        let f = Fields::file(Path::new("dir/v.toml"));
        assert_eq!(
            f.finite("a", f64::NAN).unwrap_err().to_string(),
            "dir/v.toml: a: must be finite, got NaN"
        );
        assert_eq!(f.positive("b", 0.0).unwrap_err().to_string(), "dir/v.toml: b: must be positive, got 0");
        assert_eq!(
            f.non_negative("c", -2.0).unwrap_err().to_string(),
            "dir/v.toml: c: must not be negative, got -2"
        );
        let e = f.finite3("p", &[0.0, f64::INFINITY, 0.0]).unwrap_err();
        assert_eq!(e.field, "p[1]");
        assert_eq!(f.not_blank("name", " ").unwrap_err().problem, "must not be empty");
        assert_eq!(f.non_negative("c", 0.0), Ok(0.0));
    }

    #[test]
    fn a_settings_error_is_relabelled_to_the_file_and_its_table() {
        let e = Fields::new("controller").positive("ts", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "controller: ts: must be positive, got -1");
        let e = e.in_file(Path::new("s.toml"), "");
        assert_eq!(e.to_string(), "s.toml: ts: must be positive, got -1");
        let e = Fields::new("multibody").positive("engine_dt", 0.0).unwrap_err();
        assert_eq!(
            e.in_file(Path::new("s.toml"), "integration.welded").field,
            "integration.welded.engine_dt"
        );
    }
}
