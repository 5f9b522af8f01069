//! Peak memory of the worst input of each kind quadcog reads (issue 43,
//! docs/robustness.md): each file as large as its reader takes and filled
//! with what costs the most to hold (numbers in one array, reference steps,
//! one MJCF attribute, one shard item), handed to the command that reads it, against the
//! same command on the shipped file it was grown from, measured in the
//! same run. Each is refused, and its peak resident memory (`wait4`'s
//! `ru_maxrss` of that process alone) must stay under [`MAX_PEAK_BYTES`].
//!
//! `cargo bench -p quadcog --bench hostile_memory`

use std::path::{Path, PathBuf};
use std::process::Command;

/// The bound issue 43 sets on any one input's peak memory.
const MAX_PEAK_BYTES: u64 = 256 << 20;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().expect("fixtures")
}

/// The exit code and peak resident bytes of `quadcog ARGS`.
#[expect(clippy::zombie_processes, reason = "wait4 reaps the child, with its rusage")]
fn peak(args: &[&str]) -> (Option<i32>, u64) {
    let child = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("starts");
    let pid = libc::pid_t::try_from(child.id()).expect("a pid");
    let mut status = 0;
    // SAFETY: wait4(2) writes the status and the rusage we own, for the
    // child we started and have not waited for.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        assert_eq!(libc::wait4(pid, &mut status, 0, &mut usage), pid, "waited");
        usage
    };
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    // Linux reports ru_maxrss in KiB.
    (code, u64::try_from(usage.ru_maxrss).unwrap_or(0) * 1024)
}

/// Writes `text` to `path` with the first `from` (which must be there)
/// replaced by `open`, as many copies of `item` joined by `sep` as fit in
/// `bytes`, and `close`: streamed, so that this process stays small (a
/// child's peak counts its parent's until it execs).
fn grown(
    path: &Path,
    text: &str,
    from: &str,
    (open, close): (&str, &str),
    (item, sep): (&str, &str),
    bytes: u64,
) {
    use std::io::Write;
    let at = text.find(from).unwrap_or_else(|| panic!("{from}"));
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).expect("created"));
    w.write_all(&text.as_bytes()[..at]).expect("written");
    w.write_all(open.as_bytes()).expect("written");
    let n = usize::try_from(bytes).expect("fits") / (item.len() + sep.len());
    for i in 0..n {
        if i > 0 {
            w.write_all(sep.as_bytes()).expect("written");
        }
        w.write_all(item.as_bytes()).expect("written");
    }
    w.write_all(close.as_bytes()).expect("written");
    w.write_all(&text.as_bytes()[at + from.len()..]).expect("written");
    w.flush().expect("written");
}

/// One kind of input: the shipped file it grows, where, and how far.
struct Kind<'a> {
    name: &'static str,
    text: &'a str,
    ext: &'static str,
    /// What is replaced: by `ends.0`, `items` up to `room` bytes, `ends.1`.
    from: &'static str,
    ends: (&'static str, &'static str),
    /// The item and its separator.
    items: (&'static str, &'static str),
    room: u64,
}

fn main() {
    let dir = std::env::temp_dir().join(format!("quadcog-bench-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let files = hostile_files(&dir);
    println!("{:<34} {:>10} {:>12} {:>12} {:>7}", "input", "bytes", "peak", "baseline", "ratio");
    let mut worst = 0;
    // `check` reads a vehicle, a scenario or an MJCF file; a URDF is read
    // by `import` (it has no actuators to check).
    let like = fixtures().join("vehicles/crazyflie2-plus.toml");
    let out = dir.join("imported.toml");
    let read = |ext: &str, file: &Path| -> (Option<i32>, u64) {
        let file = file.to_str().unwrap();
        match ext {
            "urdf" => peak(&quadcog_testkit::crazyflie_import_args(
                file,
                like.to_str().unwrap(),
                out.to_str().unwrap(),
            )),
            _ => peak(&["check", file]),
        }
    };
    for (name, ext, h, s, size) in files {
        let (code, bytes) = read(ext, &h);
        let (_, base) = read(ext, &s);
        assert_eq!(code, Some(2), "{name}: refused");
        println!(
            "{name:<34} {size:>10} {:>9.1} MB {:>9.1} MB {:>6.1}x",
            bytes as f64 / 1e6,
            base as f64 / 1e6,
            bytes as f64 / base as f64
        );
        worst = worst.max(bytes);
    }
    worst = worst.max(grown_shard(&dir));
    let _ = std::fs::remove_dir_all(&dir);
    assert!(worst < MAX_PEAK_BYTES, "a peak of {worst} bytes, over {MAX_PEAK_BYTES}");
}

/// A hostile file of each kind (grown to its reader's limit) beside the
/// shipped one it grew from: each kind's name, extension, the two paths
/// and the hostile one's size.
fn hostile_files(dir: &Path) -> Vec<(&'static str, &'static str, PathBuf, PathBuf, u64)> {
    let f = fixtures();
    let vehicle = std::fs::read_to_string(f.join("vehicles/paper.toml")).expect("paper");
    let scenario =
        std::fs::read_to_string(f.join("scenarios/paper-payload-0.2kg.toml")).expect("scenario").replace(
            "\"../vehicles/paper.toml\"",
            &format!("{:?}", f.join("vehicles/paper.toml").display().to_string()),
        );
    let mjcf = std::fs::read_to_string(f.join("mjcf/turned-parts.xml")).expect("mjcf");
    let urdf = std::fs::read_to_string(f.join("urdf/crazyflie2-plus.urdf")).expect("urdf");
    // Room for the rest of each file under its reader's limit.
    let toml_room = quadcog_input::MAX_TOML_BYTES - 64 * 1024;
    let xml_room = quadcog_input::MAX_XML_BYTES - 64 * 1024;
    let kinds = [
        Kind {
            name: "vehicle: one joint of numbers",
            text: &vehicle,
            ext: "toml",
            from: "joint = [0.285, 0.0, 0.02]",
            ends: ("joint = [", "]"),
            items: ("0", ","),
            room: toml_room,
        },
        Kind {
            name: "scenario: reference steps",
            text: &scenario,
            ext: "toml",
            from: "z = [{ kind = \"step\", start = 1.0, amplitude = 1.0 }]",
            ends: ("z = [", "]"),
            items: ("{kind=\"step\",start=1,amplitude=0}", ","),
            room: toml_room,
        },
        Kind {
            name: "URDF: one attribute of numbers",
            text: &urdf,
            ext: "urdf",
            from: "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>",
            ends: ("<origin rpy=\"0 0 0\" xyz=\"", "\"/>"),
            items: ("0", " "),
            room: xml_room,
        },
        Kind {
            name: "MJCF: one attribute of numbers",
            text: &mjcf,
            ext: "xml",
            from: "pos=\"0 .01 -.02\"",
            ends: ("pos=\"", "\""),
            items: ("0.1", " "),
            room: xml_room,
        },
    ];
    kinds
        .into_iter()
        .enumerate()
        .map(|(i, k)| {
            let (h, s) =
                (dir.join(format!("hostile-{i}.{}", k.ext)), dir.join(format!("shipped-{i}.{}", k.ext)));
            grown(&h, k.text, k.from, k.ends, k.items, k.room);
            std::fs::write(&s, k.text).expect("written");
            (k.name, k.ext, h.clone(), s, std::fs::metadata(&h).expect("written").len())
        })
        .collect()
}

/// A shard part at its limit: a one-cell sweep's item repeated (each
/// parsed and held; the part is refused once read, its items' indices
/// repeat), merged beside its baseline, the part it was grown from; its
/// peak.
fn grown_shard(dir: &Path) -> u64 {
    let seed = dir.join("seed");
    let made = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(["sweep", "--mass", "0.2", "--x", "0", "--z", "-0.15", "--shard", "0/1", "--out"])
        .arg(&seed)
        .output()
        .expect("runs");
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    let name = "sweep-shard-0-of-1.json";
    let part = std::fs::read_to_string(seed.join(name)).expect("a part");
    let (open, close) = (part.find("\"items\": [").expect("items") + 10, part.rfind(']').expect("items end"));
    let item = part[open..close].trim().to_owned();
    let grown_dir = dir.join("grown");
    std::fs::create_dir_all(&grown_dir).expect("a folder");
    grown(
        &grown_dir.join(name),
        &part,
        &item,
        ("", ""),
        (&item, ","),
        quadcog_input::MAX_SHARD_BYTES - 64 * 1024,
    );
    let size = std::fs::metadata(grown_dir.join(name)).expect("written").len();
    let out = dir.join("merged");
    let (code, bytes) = peak(&["merge", grown_dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let (_, base) = peak(&["merge", seed.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(2), "shard: refused");
    println!(
        "{:<34} {size:>10} {:>9.1} MB {:>9.1} MB {:>6.1}x",
        "shard: one item repeated",
        bytes as f64 / 1e6,
        base as f64 / 1e6,
        bytes as f64 / base as f64
    );
    bytes
}
