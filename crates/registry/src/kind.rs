//! A model's handle: its place in a registry and its name, held inline
//! ([`ModelKind`]), and the rules of a name. A record read back is placed
//! by its registry ([`crate::Place`]).

/// The longest model name, bytes: a handle holds its name inline, so that
/// it is a small `Copy` value that owns what it says (no name outlives its
/// registry by being leaked, and none is looked up in a global).
pub const MAX_NAME_LEN: usize = 32;

/// A model of a registry: its position (the reference is 0) and its name.
/// A handle is only meaningful in the registry that holds that model at
/// that place: every lookup checks both, so a handle of another registry
/// finds nothing. The built-in models' handles (`quadcog_models::COMPOUND`,
/// ...) are the same in every registry that begins with them.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct ModelKind {
    index: u16,
    len: u8,
    name: [u8; MAX_NAME_LEN],
}

impl ModelKind {
    /// The handle of the model named `name` at place `index`: what
    /// [`crate::Registry::register`] returns, written as a constant where a list
    /// of models is fixed (the built-in list).
    ///
    /// # Panics
    /// If `name` is longer than [`MAX_NAME_LEN`] (a registration refuses
    /// such a name first: [`crate::RegistryError::BadName`]); in a constant, at
    /// compile time.
    pub const fn new(index: u16, name: &str) -> Self {
        let bytes = name.as_bytes();
        assert!(bytes.len() <= MAX_NAME_LEN, "a model name is at most MAX_NAME_LEN bytes");
        let mut inline = [0u8; MAX_NAME_LEN];
        let mut i = 0;
        while i < bytes.len() {
            inline[i] = bytes[i];
            i += 1;
        }
        Self { index, len: bytes.len() as u8, name: inline }
    }

    /// Lower-case name used on the command line, in file names and as the
    /// scenario section `[integration.<name>]`.
    pub fn name(&self) -> &str {
        // `new` copied the bytes of a `&str` whole, so they are UTF-8.
        std::str::from_utf8(&self.name[..usize::from(self.len)]).expect("a name copied from a str")
    }

    /// Its position in the registry (the reference is 0): what keys a
    /// model's colour in the figures.
    pub fn index(self) -> usize {
        usize::from(self.index)
    }
}

impl PartialOrd for ModelKind {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for ModelKind {
    /// By place, then name.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (self.index, self.name()).cmp(&(other.index, other.name()))
    }
}

impl std::fmt::Debug for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelKind").field("index", &self.index).field("name", &self.name()).finish()
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for ModelKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// The place of a handle read back from a record before its registry
/// places it ([`crate::Place`]): no registry holds a model there.
pub(crate) const UNPLACED: u16 = u16::MAX;

/// A record's model, read back by its name alone: the handle is placed
/// by the registry that reads the record ([`crate::Place::place`]); until then
/// no registry finds it.
impl<'de> serde::Deserialize<'de> for ModelKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = <std::borrow::Cow<'de, str> as serde::Deserialize>::deserialize(d)?;
        if !valid_name(&name) {
            return Err(serde::de::Error::custom(name_problem(&name)));
        }
        Ok(ModelKind::new(UNPLACED, &name))
    }
}

/// Whether `name` can name a model: at most [`MAX_NAME_LEN`] lower-case
/// letters, digits and '-'.
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= MAX_NAME_LEN
        && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

/// What is wrong with a name `valid_name` refuses, in one line.
pub(crate) fn name_problem(name: &str) -> String {
    format!(
        "model name {name:?}: use at most {MAX_NAME_LEN} lower-case letters, digits and '-' (it names files and \
         a scenario section)"
    )
}
