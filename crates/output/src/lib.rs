//! Atomic file output: every file is written to a temporary sibling and
//! renamed into place, so a failure or Ctrl-C never leaves a half-written
//! file under the final name (not durable across a power loss: no fsync).
//!
//! Within a [`Staging`] (what a command of the CLI opens on its `--out`)
//! the renames wait for [`Staging::commit`]: until then every file is its
//! temporary sibling, and a command that fails, or a signal
//! ([`abandon_staged`]), removes them all, so either all of a command's
//! outputs are replaced or none are.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What the open staging holds: the temporary files written or being
/// written, each with its final path, and the directories made for them.
#[derive(Default)]
struct Staged {
    /// (temporary, final); the final path is `None` while the file is
    /// being written.
    files: Vec<(PathBuf, Option<PathBuf>)>,
    /// Directories made for staged files, outermost last.
    made: Vec<PathBuf>,
}

/// The process's open staging, if any: one at a time, as a process runs
/// one command.
static STAGED: Mutex<Option<Staged>> = Mutex::new(None);

fn staged() -> std::sync::MutexGuard<'static, Option<Staged>> {
    STAGED.lock().unwrap_or_else(|e| e.into_inner())
}

/// The temporary files being written outside a staging, so that a signal
/// removes them too.
static WRITING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn writing() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    WRITING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Holds every file written until [`Staging::commit`]; dropped without a
/// commit, it removes them. It is the process's one staging: a file any
/// thread writes while it is open is staged.
#[must_use = "a staging that is dropped removes what was written"]
pub struct Staging {
    _open: (),
}

/// Why a staging cannot be opened or committed.
#[derive(Debug, thiserror::Error)]
pub enum StagingError {
    /// Another staging is open in this process.
    #[error("another set of outputs is being written by this process")]
    Open,
    /// A final path is a directory, so no file can take its place.
    #[error("{0}: is a directory: no output was replaced")]
    Directory(PathBuf),
    /// A rename failed.
    #[error("{path}: cannot write: {source}")]
    Rename {
        /// The final path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

impl Staging {
    /// Opens the staging: from now on [`write_atomic`] keeps each file as
    /// its temporary sibling.
    pub fn open() -> Result<Self, StagingError> {
        let mut s = staged();
        if s.is_some() {
            return Err(StagingError::Open);
        }
        *s = Some(Staged::default());
        Ok(Self { _open: () })
    }

    /// Renames every staged file into place, after checking that each
    /// final path can take a file: a final path that is a directory
    /// replaces nothing.
    pub fn commit(self) -> Result<usize, StagingError> {
        // Held through the renames: a signal's abandon waits for them.
        let mut guard = staged();
        let staged = guard.take().unwrap_or_default();
        let files: Vec<(PathBuf, PathBuf)> =
            staged.files.into_iter().filter_map(|(tmp, to)| to.map(|to| (tmp, to))).collect();
        if let Some((_, to)) = files.iter().find(|(_, to)| to.is_dir()) {
            let to = to.clone();
            remove(files.iter().map(|(tmp, _)| tmp), &staged.made);
            return Err(StagingError::Directory(to));
        }
        // What was checked when the file was written may have changed
        // since (a link made meanwhile): checked again, before any rename.
        for (_, to) in &files {
            if let Err(source) = may_replace(to) {
                let path = to.clone();
                remove(files.iter().map(|(tmp, _)| tmp), &staged.made);
                return Err(StagingError::Rename { path, source });
            }
        }
        for (i, (tmp, to)) in files.iter().enumerate() {
            if let Err(source) = std::fs::rename(tmp, to) {
                remove(files[i..].iter().map(|(tmp, _)| tmp), &[]);
                return Err(StagingError::Rename { path: to.clone(), source });
            }
        }
        Ok(files.len())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // After a commit there is nothing left to remove.
        abandon_staged();
        *staged() = None;
    }
}

fn remove<'a>(files: impl Iterator<Item = &'a PathBuf>, made: &[PathBuf]) {
    for tmp in files {
        let _ = std::fs::remove_file(tmp);
    }
    for dir in made {
        // Only if empty: another file may have landed there.
        let _ = std::fs::remove_dir(dir);
    }
}

/// Removes every file of the open staging, those being written too, the
/// directories made for them, and every temporary file being written
/// outside a staging; returns how many files were removed. The staging
/// stays open (a file finished after this is refused, and the staging's
/// drop removes what is left). What a signal handler calls.
pub fn abandon_staged() -> usize {
    let loose = std::mem::take(&mut *writing());
    remove(loose.iter(), &[]);
    let mut s = staged();
    let Some(staged) = s.as_mut() else { return loose.len() };
    let files = std::mem::take(&mut staged.files);
    remove(files.iter().map(|(tmp, _)| tmp), &std::mem::take(&mut staged.made));
    files.len() + loose.len()
}

/// Whether an output may take the place of `path`: when nothing is there,
/// or a regular file that is not one of the process's inputs
/// ([`quadcog_input::is_input`]). A link is never replaced (the rename
/// would put a file where the link was, and the file it names would keep
/// its content: `--out` naming `/proc/self/fd/1`), nor a device, FIFO or
/// socket (`--out /dev/null` run as root would replace the system's), nor
/// what the command read (`export v.toml --out v.toml`). An
/// [`std::io::ErrorKind::InvalidInput`] error saying which.
pub fn may_replace(path: &Path) -> std::io::Result<()> {
    let refuse = |what: &str| Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, what.to_owned()));
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
        Ok(meta) => meta,
    };
    if meta.file_type().is_symlink() {
        refuse("is a symbolic link: an output never replaces one (name the file it points to, or remove it)")
    } else if meta.is_dir() {
        refuse("is a directory: no output was replaced")
    } else if !meta.is_file() {
        refuse("is a device, FIFO or socket, not a regular file: an output never replaces one")
    } else if quadcog_input::is_input(&meta) {
        refuse("is an input of this command: an output never replaces what the command reads")
    } else {
        Ok(())
    }
}

/// Writes `path` atomically with what `fill` writes: renamed into place at
/// once, or, within a [`Staging`], at its commit. Refused before anything
/// is written where an output may not go ([`may_replace`]).
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    may_replace(path)?;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // The directories made for this file (innermost first) go again if
    // the file fails.
    let made: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_owned)
        .collect();
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    // Within a staging the file is known before it is written, so that a
    // signal removes it even half-written.
    let staging = staged().as_mut().map(|s| {
        s.files.push((tmp.clone(), None));
        s.made.extend(made.iter().cloned());
    });
    if staging.is_none() {
        writing().push(tmp.clone());
    }
    let result = (|| {
        let mut file = std::io::BufWriter::with_capacity(1 << 16, create_new(&tmp)?);
        fill(&mut file)?;
        // No fsync: the rename is atomic against the process ending at any
        // moment (Ctrl-C, a kill, a panic), which is what a half-written
        // output comes from here; durability across a power loss is not
        // promised. An fsync doubled the process time of a 20 s run
        // (docs/performance.md).
        file.into_inner().map_err(|e| e.into_error()).map(|_| ())
    })();
    let result = match (result, staging) {
        (Ok(()), None) => {
            let mut loose = writing();
            match loose.iter().position(|t| *t == tmp) {
                Some(i) => {
                    loose.swap_remove(i);
                    std::fs::rename(&tmp, path)
                }
                // Removed meanwhile by a signal's abandon.
                None => Err(std::io::Error::other("interrupted: the output was abandoned")),
            }
        }
        (Ok(()), Some(())) => stage(&tmp, path),
        (Err(e), _) => Err(e),
    };
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
        writing().retain(|t| *t != tmp);
        if let Some(s) = staged().as_mut() {
            s.files.retain(|(t, _)| *t != tmp);
        }
        for d in &made {
            // Only if empty: another file may have landed there.
            let _ = std::fs::remove_dir(d);
        }
    }
    result
}

/// Creates `tmp` afresh, never through what is there: a file left by an
/// earlier process of the same id (or a link put in its place) is removed
/// first (removing a link leaves the file it names alone).
fn create_new(tmp: &Path) -> std::io::Result<std::fs::File> {
    let open = || std::fs::OpenOptions::new().write(true).create_new(true).open(tmp);
    match open() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            std::fs::remove_file(tmp)?;
            open()
        }
        other => other,
    }
}

/// Marks the staged `tmp` as written, to become `path` at the commit; a
/// path written twice keeps its last content. An error if the staging
/// was abandoned meanwhile (a signal): the file goes too.
fn stage(tmp: &Path, path: &Path) -> std::io::Result<()> {
    let mut s = staged();
    let abandoned = || std::io::Error::other("interrupted: the outputs were abandoned");
    let s = s.as_mut().ok_or_else(abandoned)?;
    let at = s.files.iter().position(|(t, to)| t == tmp && to.is_none()).ok_or_else(abandoned)?;
    s.files[at].1 = Some(path.to_owned());
    let mut seen = false;
    // Keep the last entry for `path` (the one just marked, which is the
    // last written); earlier ones shared its temporary name, now rewritten.
    for i in (0..s.files.len()).rev() {
        if s.files[i].1.as_deref() == Some(path) {
            if seen {
                s.files.remove(i);
            }
            seen = true;
        }
    }
    Ok(())
}

/// A file that could not be written, with its path.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot write: {source}")]
pub struct OutputError {
    /// The file.
    pub path: PathBuf,
    /// The cause.
    #[source]
    pub source: std::io::Error,
}

/// [`write_atomic`] with the path in the error.
pub fn write_file(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    write_atomic(path, fill).map_err(|source| OutputError { path: path.to_owned(), source })
}
