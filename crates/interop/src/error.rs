//! What an export or an import cannot do, in one line naming the element.

/// An export or import that cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum InteropError {
    /// The file is not a URDF or MJCF file the parser reads.
    #[error("{origin}: not a readable {format}: {problem}")]
    Parse {
        /// The file.
        origin: String,
        /// `URDF` or `MJCF file`.
        format: &'static str,
        /// What the parser said (on one line).
        problem: String,
    },
    /// An element the vehicle schema cannot represent, or that is wrong.
    #[error("{origin}: {element}: {problem}")]
    Element {
        /// The file.
        origin: String,
        /// The element, as `link 'name'` or `joint 'name'`.
        element: String,
        /// What is wrong with it.
        problem: String,
    },
}

impl InteropError {
    pub(crate) fn element(origin: &str, element: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Element { origin: origin.to_owned(), element: element.into(), problem: problem.into() }
    }
}
