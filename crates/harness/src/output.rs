//! Atomic file output: every file is written to a temporary sibling and
//! renamed into place, so a failure or Ctrl-C never leaves a half-written
//! file under the final name (not durable across a power loss: no fsync).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::trajectory::Trajectory;

/// Writes `path` atomically with what `fill` writes.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // A directory made for this file goes again if the file fails.
    let made_dir = !dir.exists();
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = std::io::BufWriter::with_capacity(1 << 16, std::fs::File::create(&tmp)?);
        fill(&mut file)?;
        // No fsync: the rename is atomic against the process ending at any
        // moment (Ctrl-C, a kill, a panic), which is what a half-written
        // output comes from here; durability across a power loss is not
        // promised. An fsync doubled the process time of a 20 s run
        // (docs/performance.md).
        file.into_inner().map_err(|e| e.into_error()).map(|_| ())
    })();
    match result {
        Ok(()) => std::fs::rename(&tmp, path),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            if made_dir {
                // Only if empty: another file may have landed there.
                let _ = std::fs::remove_dir(dir);
            }
            Err(e)
        }
    }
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

/// File name of a model's trajectory CSV (docs/model.md section 6).
pub fn csv_name(model: &str, scenario: &str) -> String {
    format!("{model}-{scenario}.csv")
}

/// Writes `run` as `dir/<model>-<scenario>.csv`, atomically.
pub fn write_trajectory(dir: &Path, run: &Trajectory) -> Result<PathBuf, OutputError> {
    let path = dir.join(csv_name(&run.model, &run.scenario));
    write_file(&path, |w| run.write_csv(w))?;
    Ok(path)
}
