//! What an export or an import cannot do, in one line naming the element.

/// Characters of a parser's message, or of an element's label, a refusal
/// repeats: both quote the file (a URDF's parser quoted a line of 200,000
/// numbers it did not expect, 200 KB).
const QUOTED_CHARS: usize = 160;

/// An export or import that cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum InteropError {
    /// The file is not a URDF or MJCF file the parser reads.
    #[error("{origin}: not a readable {format}: {}", quadcog_input::clip(.problem, QUOTED_CHARS))]
    Parse {
        /// The file.
        origin: String,
        /// `URDF` or `MJCF file`.
        format: &'static str,
        /// What the parser said (on one line).
        problem: String,
    },
    /// An element the vehicle schema cannot represent, or that is wrong.
    #[error("{origin}: {}: {problem}", quadcog_input::clip(.element, QUOTED_CHARS))]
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
