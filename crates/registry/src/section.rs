//! What a settings parser is given: the file, the section, the plausible
//! bounds (a model's `[integration.<name>]`, a controller's
//! `[controller.settings]`).

use std::path::Path;

use quadcog_input::{FieldError, Fields};

/// The check of one plausible bound: the field's dotted path, whether the
/// value is plausible, and what to say when it is not.
pub type PlausibleCheck<'a> = &'a dyn Fn(&str, bool, &dyn Fn() -> String) -> Result<(), FieldError>;

/// What a model's settings parser may use: the file, the dotted path of
/// the section, and the file's `[implausible]` acknowledgements.
pub struct SectionContext<'a> {
    /// The scenario file.
    pub origin: &'a Path,
    /// The section's dotted path (`integration.welded`).
    pub section: String,
    /// Checks one plausible bound ([`SectionContext::plausible`]).
    pub plausible: PlausibleCheck<'a>,
    /// The scenario's controller period, s.
    pub ts: f64,
}

impl SectionContext<'_> {
    /// Checks that name the file.
    pub fn fields(&self) -> Fields<'_> {
        Fields::file(self.origin)
    }

    /// An error of a settings type's own check (labelled, with a field
    /// relative to the section), as found in this section of the file.
    pub fn relabel(&self, e: FieldError) -> FieldError {
        e.in_file(self.origin, &self.section)
    }

    /// The dotted path of `field` of the section.
    pub fn path(&self, field: &str) -> String {
        format!("{}.{field}", self.section)
    }

    /// An error at `field` of the section.
    pub fn invalid(&self, field: &str, problem: impl Into<String>) -> FieldError {
        self.fields().invalid(&self.path(field), problem)
    }

    /// Ok when `ok` or when the file acknowledges `field` of the section
    /// in its `[implausible]` table (the field must be one of the model's
    /// [`crate::Model::bounded_fields`]); else an error saying what is
    /// implausible and how to acknowledge it.
    pub fn plausible(&self, field: &str, ok: bool, problem: &dyn Fn() -> String) -> Result<(), FieldError> {
        (self.plausible)(&self.path(field), ok, problem)
    }

    /// The section deserialized into `T`; a field that does not match the
    /// schema is an error naming its dotted path.
    pub fn deserialize<T: serde::de::DeserializeOwned>(
        &self,
        section: &toml::Value,
    ) -> Result<T, FieldError> {
        serde_path_to_error::deserialize(section.clone()).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { self.section.clone() } else { self.path(&path) };
            self.fields().invalid(&field, e.inner().message().to_owned())
        })
    }
}
