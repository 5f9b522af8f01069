//! The invariants of `ARCHITECTURE.md`, enforced by reading the tree (as
//! rust-analyzer's `tidy` tests do): the layer rule from the Cargo
//! manifests, no module circle inside a crate, one front door for the
//! crates split by concept, a core that knows no model, a registry that
//! is a value, a verdict that words nothing, which crates may import
//! rapier or draw, which do no I/O, a code-map heading for every crate, no
//! literal tolerance in a test, and no citation of a file outside the
//! repository.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod citations;
mod layers;
mod map;
mod modules;
mod state;
mod tolerances;
#[allow(unused_imports)]
use citations::*;
#[allow(unused_imports)]
use layers::*;
#[allow(unused_imports)]
use map::*;
#[allow(unused_imports)]
use modules::*;
#[allow(unused_imports)]
use state::*;
#[allow(unused_imports)]
use tolerances::*;
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}
