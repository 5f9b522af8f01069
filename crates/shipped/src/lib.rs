//! quadcog's shipped data compiled in (`build.rs`), and its unpacking into
//! the data directory where no checkout is at hand (`quadcog_input::data`
//! says where that is): the `quadcog` binary and the Python package carry
//! it alike.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use quadcog_input::data::{DataDir, DataFrom, MARKER, data_dir};

/// `FILES` (each shipped file's path in the repository and its bytes) and
/// their `DIGEST`.
mod shipped {
    include!(concat!(env!("OUT_DIR"), "/shipped_data.rs"));
}

/// The digest of the data this build carries.
pub const DIGEST: &str = shipped::DIGEST;

/// How many files this build carries.
pub fn carried() -> usize {
    shipped::FILES.len()
}

/// The data directory, made ready: a checkout (or a folder holding the
/// data as one does) is read as it stands; an unpacked copy of another
/// build's data, an empty folder or none is given this build's.
pub fn ready() -> Result<DataDir> {
    let dir = data_dir();
    if dir.from == DataFrom::Checkout
        || dir.is_a_checkout()
        || unpacked_digest(&dir.root).as_deref() == Some(DIGEST)
    {
        return Ok(dir);
    }
    unpack(&dir.root).with_context(|| {
        let hint = match dir.from {
            DataFrom::Env => "QUADCOG_DATA names it: name a new or empty folder, or a checkout",
            _ => "set QUADCOG_DATA to a folder that can be written",
        };
        format!("cannot unpack the shipped data into {} ({hint})", dir.root.display())
    })?;
    Ok(dir)
}

/// The most of a marker read: a digest and its newline are 17 bytes, so a
/// larger file (a marker someone replaced) is read only this far and its
/// digest does not match.
const MARKER_BYTES: u64 = 64;

/// The digest an unpacked copy at `root` says it holds (the marker's first
/// [`MARKER_BYTES`] bytes).
fn unpacked_digest(root: &Path) -> Option<String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(root.join(MARKER)).ok()?.take(MARKER_BYTES).read_to_string(&mut text).ok()?;
    Some(text.trim().to_owned())
}

/// Writes every carried file into `root`, all or none: into a sibling
/// folder first, which then takes `root`'s place. `root` must be absent,
/// empty, or an unpacked copy (its marker): no other folder is replaced.
fn unpack(root: &Path) -> Result<()> {
    let parent = root.parent().context("the data directory has no parent folder")?;
    let name = root.file_name().context("the data directory has no name")?.to_string_lossy().into_owned();
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let aside = |what: &str| parent.join(format!(".{name}.{what}-{}", std::process::id()));
    let fresh = aside("unpacking");
    let _ = std::fs::remove_dir_all(&fresh);
    let written = write_all(&fresh);
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&fresh);
        return Err(e);
    }
    let old: Option<PathBuf> = if root.join(MARKER).is_file() {
        let old = aside("old");
        std::fs::rename(root, &old).with_context(|| format!("moving aside {}", root.display()))?;
        Some(old)
    } else if root.exists() {
        let empty = std::fs::read_dir(root).map(|mut d| d.next().is_none()).unwrap_or(false);
        if !empty {
            let _ = std::fs::remove_dir_all(&fresh);
            bail!("it holds other files and no shipped data");
        }
        std::fs::remove_dir(root).with_context(|| format!("removing the empty {}", root.display()))?;
        None
    } else {
        None
    };
    let placed = std::fs::rename(&fresh, root);
    if let Some(old) = old {
        let _ = std::fs::remove_dir_all(old);
    }
    match placed {
        Ok(()) => Ok(()),
        // Another process unpacked the same data first.
        Err(_) if unpacked_digest(root).as_deref() == Some(DIGEST) => {
            let _ = std::fs::remove_dir_all(&fresh);
            Ok(())
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&fresh);
            Err(e).with_context(|| format!("placing {}", root.display()))
        }
    }
}

/// Every carried file under `dir`, then the marker.
fn write_all(dir: &Path) -> Result<()> {
    for (name, bytes) in shipped::FILES {
        let path = dir.join(name);
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder).with_context(|| format!("creating {}", folder.display()))?;
        }
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    let marker = dir.join(MARKER);
    std::fs::write(&marker, format!("{DIGEST}\n")).with_context(|| format!("writing {}", marker.display()))
}
