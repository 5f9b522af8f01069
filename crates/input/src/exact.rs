//! Fixed-length number lists read exactly: serde's arrays take the first
//! N elements of a longer list and ignore the rest (`[0.02, 0, -0.15,
//! "junk"]` read as a position), so every `[f64; N]` field of an input file
//! goes through [`array()`] (or [`option_array`] when it is optional), which
//! refuses any other length naming both.
//!
//! ```
//! #[derive(serde::Deserialize)]
//! struct Payload {
//!     #[serde(deserialize_with = "quadcog_input::exact::array")]
//!     position: [f64; 3],
//! }
//! let err = toml::from_str::<Payload>("position = [1.0, 2.0, 3.0, 4.0]").err().unwrap();
//! assert!(err.to_string().contains("invalid length 4, expected 3 numbers"));
//! assert_eq!(toml::from_str::<Payload>("position = [1, 2, 3]").unwrap().position, [1.0, 2.0, 3.0]);
//! ```

use serde::de::{Deserialize, Deserializer, Error};

/// Exactly `N` numbers.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let len = v.len();
    v.try_into().map_err(|_| D::Error::invalid_length(len, &format!("{N} numbers").as_str()))
}

/// Exactly `N` numbers, where the field may be absent (use with
/// `#[serde(default)]`).
pub fn option_array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    array(d).map(Some)
}
