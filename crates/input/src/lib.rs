//! Reading quadcog's input files, and the one way every value is
//! validated.
//!
//! Every file format (vehicles, scenarios) is parsed with
//! [`from_toml_str`], which reports the dotted path of the offending field,
//! and validated with [`Fields`], whose checks all return the one
//! [`FieldError`]: where (`origin`, a file or a label such as
//! `controller`), which field, and what is wrong, on one line. Settings
//! built from numbers rather than files (controller, engine options) use
//! the same checks with a label as the origin; a loader that sets them
//! from a file relabels the error with [`FieldError::in_file`].
//!
//! ```
//! use quadcog_input::Fields;
//! let fields = Fields::new("scenario.toml");
//! assert_eq!(fields.positive("duration", 20.0), Ok(20.0));
//! let err = fields.positive("duration", -1.0).unwrap_err();
//! assert_eq!(err.to_string(), "scenario.toml: duration: must be positive, got -1");
//! ```

pub mod data;
pub mod exact;
mod field;
mod read;
mod toml_input;

pub use data::{DataDir, DataFrom, data_dir, engines_dir, fixtures_dir};
pub use field::{FieldError, Fields, MAX_MESSAGE_DIGITS, clip, short, shorten_numbers};
pub use read::{
    MAX_DOC_BYTES, MAX_SHARD_BYTES, MAX_TOML_BYTES, MAX_XML_BYTES, ReadError, is_input, open_bounded,
    read_file, read_text, read_text_to_rewrite, refreshes,
};
pub use toml_input::{MAX_TOML_VALUES, from_toml_str, within_values};
