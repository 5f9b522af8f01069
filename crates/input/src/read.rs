//! Reading an input file within bounds: a regular file of at most a
//! stated size, in UTF-8. A file someone else wrote may be a device
//! (`/dev/zero`), a FIFO that never ends, or merely enormous; each is one
//! error before memory runs out.

use std::io::Read;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The most bytes a TOML input (a scenario, a vehicle) may have: the
/// largest shipped one is under 4 KiB, a vehicle of a thousand parts
/// under 1 MiB.
pub const MAX_TOML_BYTES: u64 = 16 << 20;

/// The most bytes a URDF or MJCF may have: meshes live in files of their
/// own, and the largest robot descriptions of ROS and MuJoCo Menagerie
/// are a few MiB.
pub const MAX_XML_BYTES: u64 = 64 << 20;

/// The most bytes a shard's part may have: a campaign shard of 10,000
/// cases is about 40 MiB, a sweep's of 100,000 cells 42 MiB (a larger
/// study takes more shards). Its rows are held once parsed (about 0.7 of
/// the text): at 256 MiB the worst part's were past the 256 MB bound on
/// an input's memory.
pub const MAX_SHARD_BYTES: u64 = 64 << 20;

/// The most bytes a document whose generated table a command rewrites
/// (`--doc`) may have: the longest page of docs/ is under 64 KiB.
pub const MAX_DOC_BYTES: u64 = 16 << 20;

/// The files this process read with [`read_text`], as (device, inode): an
/// output never replaces one ([`is_input`]), so that a command cannot
/// write over what it read (`export v.toml --out v.toml`). One set for the
/// process, as a process runs one command; it only grows, but by one
/// entry per file read.
static INPUTS: Mutex<Vec<(u64, u64)>> = Mutex::new(Vec::new());

fn inputs() -> std::sync::MutexGuard<'static, Vec<(u64, u64)>> {
    INPUTS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Whether the file `meta` describes (followed through links) is one this
/// process read as an input with [`read_text`].
pub fn is_input(meta: &std::fs::Metadata) -> bool {
    inputs().contains(&(meta.dev(), meta.ino()))
}

/// The command writes the input at `path` anew on purpose (a vehicle file
/// refreshed by `import --like FILE --out FILE`): an output may replace it
/// from now on. A path that does not exist changes nothing.
pub fn refreshes(path: &Path) {
    if let Ok(meta) = std::fs::metadata(path) {
        inputs().retain(|&id| id != (meta.dev(), meta.ino()));
    }
}

/// A file that could not be read: which, and why.
#[derive(Debug, thiserror::Error)]
#[error("{origin}: cannot read: {source}", origin = .origin.display())]
pub struct ReadError {
    /// The file.
    pub origin: PathBuf,
    /// The cause.
    #[source]
    pub source: std::io::Error,
}

/// [`read_text`], its error naming the file.
pub fn read_file(path: &Path, limit: u64) -> Result<String, ReadError> {
    read_text(path, limit).map_err(|source| ReadError { origin: path.to_owned(), source })
}

/// `path` as UTF-8 text of at most `limit` bytes, remembered as an input
/// of the process (an output never replaces it: [`is_input`]). A path that
/// is not a regular file (a device, a FIFO, a socket, a directory), a
/// larger file, or bytes that are not UTF-8 (with the line of the first
/// bad byte) are an [`std::io::ErrorKind::InvalidData`] error saying so.
pub fn read_text(path: &Path, limit: u64) -> std::io::Result<String> {
    let (text, meta) = read_bounded(path, limit)?;
    remember(&meta);
    Ok(text)
}

/// `path` opened as a stream of at most `limit` bytes, checked and
/// remembered as [`read_text`] does (a regular file, no larger than
/// `limit`, an input of the process); a byte past `limit` (the file grew)
/// is an [`std::io::ErrorKind::InvalidData`] error of the read. For an
/// input parsed as it is read, whose text is never held whole (a shard's
/// part). The parser checks the UTF-8.
pub fn open_bounded(path: &Path, limit: u64) -> std::io::Result<impl Read> {
    let meta = regular_within(path, limit)?;
    let file = std::fs::File::open(path)?;
    remember(&meta);
    Ok(Bounded::new(std::io::BufReader::new(file), limit))
}

/// A reader that ends with an error one byte past its limit.
struct Bounded<R> {
    inner: R,
    left: u64,
    limit: u64,
}

impl<R> Bounded<R> {
    fn new(inner: R, limit: u64) -> Self {
        Self { inner, left: limit, limit }
    }
}

impl<R: Read> Read for Bounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        if self.left == 0 {
            // At the limit: the file ends here, or it grew.
            let mut one = [0u8];
            return match self.inner.read(&mut one)? {
                0 => Ok(0),
                _ => Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("grew past the {} MiB an input of its kind may have", self.limit >> 20),
                )),
            };
        }
        let n = buf.len().min(usize::try_from(self.left).unwrap_or(usize::MAX));
        let read = self.inner.read(&mut buf[..n])?;
        self.left -= read as u64;
        Ok(read)
    }
}

fn remember(meta: &std::fs::Metadata) {
    let id = (meta.dev(), meta.ino());
    let mut read = inputs();
    if !read.contains(&id) {
        read.push(id);
    }
}

/// [`read_text`] for a file the command then rewrites in place (a
/// document whose generated table `--doc` replaces): bounded the same, not
/// remembered as an input.
pub fn read_text_to_rewrite(path: &Path, limit: u64) -> std::io::Result<String> {
    read_bounded(path, limit).map(|(text, _)| text)
}

/// The metadata of `path` if it is a regular file of at most `limit`
/// bytes; else the error saying what it is.
fn regular_within(path: &Path, limit: u64) -> std::io::Result<std::fs::Metadata> {
    let invalid = |what: String| std::io::Error::new(std::io::ErrorKind::InvalidData, what);
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a directory" } else { "a device, FIFO or socket" };
        return Err(invalid(format!("is {kind}, not a regular file")));
    }
    if meta.len() > limit {
        return Err(invalid(format!(
            "is {} bytes, more than the {} MiB an input of its kind may have",
            meta.len(),
            limit >> 20
        )));
    }
    Ok(meta)
}

fn read_bounded(path: &Path, limit: u64) -> std::io::Result<(String, std::fs::Metadata)> {
    let invalid = |what: String| std::io::Error::new(std::io::ErrorKind::InvalidData, what);
    let meta = regular_within(path, limit)?;
    // The file may grow between the check and the read: the reader stops
    // one byte past the limit.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    Bounded::new(std::fs::File::open(path)?, limit).read_to_end(&mut bytes)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        let column = 1 + at - bytes[..at].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        invalid(format!("is not UTF-8 text: line {line}, byte {column} of the line (0x{:02x})", bytes[at]))
    })?;
    Ok((text, meta))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("quadcog-read-{name}-{}", std::process::id()));
        std::fs::write(&p, bytes).unwrap();
        p
    }

    /// Forgets and removes a test's file. Its inode may be the next temp
    /// file's: a remembered one would make that file an input.
    fn remove(p: &Path) {
        refreshes(p);
        std::fs::remove_file(p).unwrap();
    }

    /// A file within the limit reads; a larger one, a directory and
    /// bytes that are not UTF-8 are refused saying which.
    #[test]
    fn reads_are_bounded_and_say_why_not() {
        let ok = temp("ok", b"a = 1\n");
        assert_eq!(read_text(&ok, 16).unwrap(), "a = 1\n");
        let e = read_text(&ok, 4).unwrap_err().to_string();
        assert!(e.contains("is 6 bytes, more than"), "{e}");
        let dir = std::env::temp_dir();
        assert!(read_text(&dir, 16).unwrap_err().to_string().contains("is a directory"));
        let bad = temp("bad", b"a = 1\nb = \"\xff\"\n");
        let e = read_text(&bad, 64).unwrap_err().to_string();
        assert!(e.contains("line 2, byte 6 of the line (0xff)"), "{e}");
        for p in [ok, bad] {
            remove(&p);
        }
    }

    /// A file read is an input until the command says it refreshes it; a
    /// file read to be rewritten is none.
    #[test]
    fn what_was_read_is_an_input() {
        let a = temp("input-a", b"a = 1\n");
        let b = temp("input-b", b"b = 1\n");
        let meta = |p: &Path| std::fs::metadata(p).unwrap();
        assert!(!is_input(&meta(&a)));
        read_text(&a, 16).unwrap();
        read_text_to_rewrite(&b, 16).unwrap();
        assert!(is_input(&meta(&a)));
        assert!(!is_input(&meta(&b)));
        refreshes(&a);
        assert!(!is_input(&meta(&a)));
        for p in [a, b] {
            remove(&p);
        }
    }

    /// A stream ends at the file's end, or with an error a byte past its
    /// limit; a file larger than the limit is refused before it opens.
    #[test]
    fn a_stream_is_bounded() {
        let p = temp("stream", b"0123456789");
        let mut text = String::new();
        open_bounded(&p, 10).unwrap().read_to_string(&mut text).unwrap();
        assert_eq!(text, "0123456789");
        assert!(open_bounded(&p, 9).is_err());
        let mut reader = open_bounded(&p, 10).unwrap();
        std::fs::write(&p, b"0123456789ab").unwrap();
        let e = reader.read_to_string(&mut String::new()).unwrap_err().to_string();
        assert!(e.contains("grew past"), "{e}");
        remove(&p);
    }

    /// A device is refused before a byte is read (`/dev/zero` never ends).
    #[cfg(unix)]
    #[test]
    fn a_device_is_refused() {
        let e = read_text(Path::new("/dev/zero"), MAX_TOML_BYTES).unwrap_err().to_string();
        assert!(e.contains("a device, FIFO or socket"), "{e}");
    }
}
