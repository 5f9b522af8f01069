//! Compiles the shipped data into the crate (`$OUT_DIR/shipped_data.rs`:
//! every file of [`SHIPPED`] with its path in the repository, and their
//! digest), which `src/lib.rs` unpacks where no checkout is at hand
//! (`quadcog_input::data`). The `quadcog` binary and the Python package
//! carry it alike.

use std::path::{Path, PathBuf};

/// The folders of the repository that are the shipped data: what a
/// scenario, a vehicle, a golden check or an outside engine reads. The
/// records of `fixtures/campaign` and `fixtures/power` are the tests', not
/// the program's.
const SHIPPED: [&str; 8] = [
    "fixtures/scenarios",
    "fixtures/vehicles",
    "fixtures/golden",
    "fixtures/engines",
    "fixtures/tumbling",
    "fixtures/mjcf",
    "fixtures/urdf",
    "engines",
];

/// Every file under `dir`, sorted; hidden entries and Python's caches left
/// out.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut paths: Vec<PathBuf> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
    paths.sort();
    for path in paths {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.starts_with('.') || name == "__pycache__" || name.ends_with(".pyc") {
            continue;
        }
        if path.is_dir() {
            files(&path, out);
        } else if path.is_file() {
            out.push(path);
        }
    }
}

/// FNV-1a, 64 bits: what tells one build's data from another's.
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

fn embed() {
    // `fixtures` and `engines` here are links to the repository's own, which
    // a source package (the Python package's sdist) carries as folders.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all = Vec::new();
    for dir in SHIPPED {
        println!("cargo:rerun-if-changed={}", root.join(dir).display());
        files(&root.join(dir), &mut all);
    }
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut code = String::from("/// The shipped data: each file's path in the repository and its bytes.\n");
    code.push_str("pub static FILES: &[(&str, &[u8])] = &[\n");
    for path in &all {
        let name = path.strip_prefix(root).expect("under the root").to_string_lossy().replace('\\', "/");
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        fnv(&mut hash, name.as_bytes());
        fnv(&mut hash, &(bytes.len() as u64).to_le_bytes());
        fnv(&mut hash, &bytes);
        let absolute = path.canonicalize().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        code.push_str(&format!("    ({name:?}, include_bytes!({:?})),\n", absolute.display().to_string()));
    }
    code.push_str("];\n/// A digest of [`FILES`]: the paths and the bytes.\n");
    code.push_str(&format!("pub const DIGEST: &str = \"{hash:016x}\";\n"));
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("shipped_data.rs");
    std::fs::write(&out, code).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
}

fn main() {
    embed();
}
