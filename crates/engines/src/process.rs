//! An outside engine's process: starting it, its pipes and watchdog, and
//! the processes kept between runs for an engine that serves many
//! (protocol 2's next frame).
//!
//! Every process alive is in [`LIVE`], with its run's files while it flies
//! one: what [`end_all`] kills on a signal. A process of protocol 2 whose
//! run ended well waits in [`IDLE`] for the next run of its engine, at most
//! [`MAX_IDLE`] of them an engine; [`end_idle`] ends them at the program's
//! end.

use std::io::{BufRead, BufReader, Read, Write};
use std::os::fd::AsRawFd;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::protocol::{MAX_LINE, STATE_LEN, frame};
use crate::spec::EngineSpec;

/// Why an engine's run cannot go on, in the words that follow the engine's
/// name (`the engine mujoco ...`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum LinkError {
    /// The run's folder could not be made.
    #[error("cannot make a folder for its files in {} (TMPDIR, which must exist): {error}", .dir.display())]
    Folder { dir: PathBuf, error: String },
    /// A file of the run could not be written.
    #[error("cannot write {}: {error}", .path.display())]
    Write { path: PathBuf, error: String },
    /// The engine's program could not be started.
    #[error("cannot start {} ({error}; command in {})", .program.display(), .file.display())]
    Start { program: PathBuf, error: String, file: PathBuf },
    /// The engine did not answer within its timeout, and was killed.
    #[error("did not answer within {seconds} s (timeout in {set_in}); killed")]
    Overdue { seconds: f64, set_in: &'static str },
    /// The engine's pipe failed: how it ended, with its last word.
    #[error("{0}")]
    Ended(String),
    /// The engine said what the protocol does not allow.
    #[error("{0}")]
    Protocol(String),
    /// The run asks for what the engine does not support.
    #[error("does not support {0}")]
    Unsupported(String),
    /// The engine's step does not divide the controller period.
    #[error(
        "cannot advance the controller period {period} s in whole steps of {dt} s: choose a dt that divides it \
         (engine.toml, or [integration.{engine}] dt)"
    )]
    Step { period: f64, dt: f64, engine: String },
    /// An in-process engine's answer failed (a model written in Python
    /// raised, or answered what is not a state frame).
    #[error("{0}")]
    Raised(String),
    /// One of the above, at a moment of the run.
    #[error("{when}: {error}")]
    At { when: &'static str, error: Box<LinkError> },
}

/// How long an engine may take to exit once its input is closed, before it
/// is killed.
const EXIT_GRACE: Duration = Duration::from_secs(2);

/// How long an engine whose pipe failed may take to exit by itself, so
/// that its exit status can be told, before it is killed.
const ENDED_GRACE: Duration = Duration::from_millis(500);

/// Lines of the engine's standard error kept for a message.
const STDERR_LINES: usize = 20;

/// Bytes of each such line kept.
const STDERR_LINE_BYTES: u64 = 300;

/// Processes of one engine kept between runs. A study flies an engine's
/// runs at once (h, h/2, h/4 and the twin: four), and the next study of a
/// campaign as many again: four processes serve them all; more would only
/// hold memory.
const MAX_IDLE: usize = 4;

/// Every engine process alive.
static LIVE: Mutex<Vec<Live>> = Mutex::new(Vec::new());

/// A live engine process: its number, the process, the files of the run it
/// flies (none between runs).
type Live = (u64, Arc<Mutex<Child>>, Option<PathBuf>);

/// Processes between runs, by their engine's [`key`].
static IDLE: Mutex<Vec<(String, Link)>> = Mutex::new(Vec::new());

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Kills the engine and every process of its group: it leads a group of
/// its own ([`Link::spawn`]), so a child it forked, a wrapper script's
/// background job included, ends with it (one that left the group with
/// `setsid` does not, but it cannot hold a read past the timeout:
/// [`Link::readable`]). The group is signalled only while the engine is
/// not yet reaped: until then its pid, the group's id, cannot be another
/// process's. Every path reaps after this ([`reap_after_its_group`]).
fn kill(child: &mut Child) {
    if let Ok(pid) = libc::pid_t::try_from(child.id())
        && waitable(child).is_some()
    {
        // SAFETY: kill(2) with a negative pid signals that process group;
        // it touches no memory of ours. The group is the engine's own (it
        // was started as its leader, and is not reaped), so no other
        // process is named.
        unsafe {
            libc::kill(-pid, libc::SIGKILL);
        }
    }
    let _ = child.kill();
}

/// Whether the engine is still ours to signal (`Some`: running or exited
/// and not yet reaped) and whether it has exited (`Some(true)`), without
/// reaping it (`waitid(2)` with `WNOWAIT`).
fn waitable(child: &Child) -> Option<bool> {
    let pid = libc::id_t::try_from(child.id()).ok()?;
    // SAFETY: waitid(2) writes only the siginfo_t we own; WNOWAIT leaves
    // the child waitable, WNOHANG returns at once.
    unsafe {
        let mut info: libc::siginfo_t = std::mem::zeroed();
        let r = libc::waitid(libc::P_PID, pid, &mut info, libc::WEXITED | libc::WNOHANG | libc::WNOWAIT);
        (r == 0).then(|| info.si_pid() != 0)
    }
}

/// Waits up to `grace` for the engine to exit, kills what is left of its
/// group (the engine too, if it has not exited), then reaps it: its exit
/// status if it exited by itself within the grace.
fn reap_after_its_group(child: &Mutex<Child>, grace: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    let exited = loop {
        // The guard is dropped before the sleep: the watchdog may lock it.
        let state = waitable(&lock(child));
        match state {
            Some(false) if start.elapsed() < grace => std::thread::sleep(Duration::from_millis(5)),
            Some(exited) => break exited,
            // Reaped already (or not ours): nothing of its group is named.
            None => break false,
        }
    };
    let mut child = lock(child);
    // Unreaped still: the group's id is the engine's (a SIGKILL to an
    // engine that has exited changes nothing of its status).
    kill(&mut child);
    let status = child.wait().ok();
    if exited { status } else { None }
}

/// Kills every engine process this process started that is still alive,
/// and removes its run's files: for a program about to exit without
/// unwinding (a signal handler's `std::process::exit`). Every other exit
/// path ends its engines as their runs are dropped, and [`end_idle`] those
/// kept between runs.
pub fn end_all() {
    let live = std::mem::take(&mut *lock(&LIVE));
    for (_, child, files) in live {
        let mut child = lock(&child);
        kill(&mut child);
        let _ = child.wait();
        if let Some(files) = files {
            let _ = std::fs::remove_dir_all(files);
        }
    }
    // Dead already: dropping them only reaps.
    let idle = std::mem::take(&mut *lock(&IDLE));
    drop(idle);
}

/// Ends the engine processes kept between runs, as a run's end does: their
/// input closed (at once, so that they end together), then killed if they
/// have not exited within the grace. For a program's end: one that does
/// not call it leaves them to end when its pipes close with it.
pub fn end_idle() {
    let mut idle = std::mem::take(&mut *lock(&IDLE));
    for (_, link) in &mut idle {
        drop(link.stdin.take());
    }
    drop(idle);
}

/// The engine a process serves: processes are only shared by the same
/// name, folder and command.
fn key(spec: &EngineSpec) -> String {
    format!("{}\0{}\0{:?}", spec.name, spec.dir.display(), spec.command)
}

/// A process of `spec`'s engine kept between runs, if one is alive.
pub(crate) fn take_idle(spec: &EngineSpec) -> Option<Link> {
    let key = key(spec);
    loop {
        let mut idle = lock(&IDLE);
        let i = idle.iter().position(|(k, _)| *k == key)?;
        let (_, mut link) = idle.swap_remove(i);
        drop(idle);
        let running = waitable(&link.child()) == Some(false);
        if running {
            link.timeout = Duration::from_secs_f64(spec.timeout);
            link.stderr.clear();
            return Some(link);
        }
    }
}

/// Keeps `link`, whose run ended well, for the next run of `spec`'s
/// engine; beyond [`MAX_IDLE`], or for an engine whose kept process once
/// failed the next run ([`keep_none`]), it is ended.
pub(crate) fn keep_idle(spec: &EngineSpec, mut link: Link) {
    link.run_ended();
    let key = key(spec);
    if lock(&KEEP_NONE).contains(&key) {
        return;
    }
    let mut idle = lock(&IDLE);
    if idle.iter().filter(|(k, _)| *k == key).count() < MAX_IDLE {
        idle.push((key, link));
    } else {
        drop(idle);
        drop(link);
    }
}

/// Engines whose kept process failed a next run: each of their runs now
/// starts a process of its own.
static KEEP_NONE: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// A kept process of `spec`'s engine did not welcome its next run (`why`):
/// the run starts a new process, and so will every later run of the engine
/// in this program, which says so once on standard error (a bug of the
/// engine's that one process per run hides: state that outlives a run).
pub(crate) fn keep_none(spec: &EngineSpec, why: &str) {
    let key = key(spec);
    let mut none = lock(&KEEP_NONE);
    if !none.contains(&key) {
        none.push(key.clone());
        eprintln!(
            "warning: the engine {} did not take a next run in its process ({why}); each of its runs now starts a process of its own",
            spec.name
        );
    }
    drop(none);
    let ended: Vec<_> = {
        let mut idle = lock(&IDLE);
        let (ended, kept) = std::mem::take(&mut *idle).into_iter().partition(|(k, _)| *k == key);
        *idle = kept;
        ended
    };
    drop(ended);
}

/// The engine's process and its pipes.
pub(crate) struct Link {
    id: u64,
    child: Arc<Mutex<Child>>,
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
    watch: Arc<Watch>,
    /// The watchdog's thread, joined when the link ends.
    watchdog: Option<JoinHandle<()>>,
    stderr: Stderr,
    timeout: Duration,
    /// Where its timeout is set, in words.
    timeout_set_in: &'static str,
    /// The files of the run it flies.
    files: Option<PathBuf>,
    /// The protocol its welcome named: 2 serves many runs.
    pub(crate) protocol: u32,
}

/// The watchdog of one engine's writes: a thread that kills the engine
/// and its group when a write is overdue (an engine that does not read a
/// hello larger than its pipe holds). Reads wait by `poll(2)` instead
/// ([`Link::readable`]).
struct Watch {
    /// When the answer now awaited is overdue, in ms since `start`; 0 when
    /// none is awaited.
    deadline: AtomicU64,
    start: Instant,
    /// Whether the watchdog killed the engine.
    fired: AtomicBool,
    /// Whether the process is ended.
    done: AtomicBool,
}

/// How often the watchdog looks at its deadline.
const WATCH_PERIOD: Duration = Duration::from_millis(50);

impl Watch {
    /// The watchdog of `child`, and its thread.
    fn start(child: Arc<Mutex<Child>>) -> (Arc<Self>, JoinHandle<()>) {
        let watch = Arc::new(Self {
            deadline: AtomicU64::new(0),
            start: Instant::now(),
            fired: AtomicBool::new(false),
            done: AtomicBool::new(false),
        });
        let w = Arc::clone(&watch);
        // It looks every WATCH_PERIOD, and at once when the link ends
        // (unparked): the end waits for no period.
        let thread = std::thread::spawn(move || {
            while !w.done.load(Ordering::SeqCst) {
                std::thread::park_timeout(WATCH_PERIOD);
                let deadline = w.deadline.load(Ordering::SeqCst);
                if deadline != 0 && w.now() > deadline {
                    w.fired.store(true, Ordering::SeqCst);
                    kill(&mut lock(&child));
                    return;
                }
            }
        });
        (watch, thread)
    }

    fn now(&self) -> u64 {
        u64::try_from(self.start.elapsed().as_millis()).unwrap_or(u64::MAX)
    }

    fn arm(&self, timeout: Duration) {
        let ms = u64::try_from(timeout.as_millis()).unwrap_or(u64::MAX);
        self.deadline.store(self.now().saturating_add(ms).max(1), Ordering::SeqCst);
    }

    fn disarm(&self) {
        self.deadline.store(0, Ordering::SeqCst);
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.watch.done.store(true, Ordering::SeqCst);
        if let Some(watchdog) = &self.watchdog {
            watchdog.thread().unpark();
        }
        lock(&LIVE).retain(|(id, ..)| *id != self.id);
        // Closing its input ends the engine; one that does not end is
        // killed. Its group goes either way: a child it left behind dies.
        drop(self.stdin.take());
        reap_after_its_group(&self.child, EXIT_GRACE);
        self.run_ended();
        if let Some(watchdog) = self.watchdog.take() {
            let _ = watchdog.join();
        }
        self.stderr.join();
    }
}

/// What to start: a program, its arguments and folder, the longest wait
/// for one answer, and the file that says so (named when it cannot start).
pub(crate) struct Launch {
    /// The program.
    pub program: PathBuf,
    /// Its arguments.
    pub args: Vec<String>,
    /// Its working directory.
    pub dir: PathBuf,
    /// Longest wait for one answer, s.
    pub timeout: f64,
    /// The file that names the command.
    pub file: PathBuf,
    /// Where the timeout is set, in words.
    pub timeout_set_in: &'static str,
}

impl Launch {
    /// `spec`'s engine.
    pub(crate) fn of(spec: &EngineSpec) -> Self {
        Self {
            program: spec.program(),
            args: spec.command[1..].to_vec(),
            dir: spec.dir.clone(),
            timeout: spec.timeout,
            file: spec.dir.join(crate::ENGINE_FILE),
            timeout_set_in: crate::ENGINE_FILE,
        }
    }
}

impl Link {
    /// Starts `launch`'s program (in its folder, the shipped helpers
    /// `quadcog_engine.py` and `quadcog_controller.py` of the data
    /// directory's `engines/` on its PYTHONPATH) for a run whose files, if
    /// any, are `files`.
    pub(crate) fn spawn(launch: &Launch, files: Option<PathBuf>) -> Result<Self, LinkError> {
        static PROCESSES: AtomicU64 = AtomicU64::new(0);
        let shipped = quadcog_input::engines_dir();
        let python_path = match std::env::var_os("PYTHONPATH") {
            Some(p) if !p.is_empty() => {
                let mut paths = vec![shipped.clone()];
                paths.extend(std::env::split_paths(&p));
                std::env::join_paths(paths).unwrap_or_else(|_| shipped.into())
            }
            _ => shipped.into(),
        };
        let spawned = Command::new(&launch.program)
            .args(&launch.args)
            .current_dir(&launch.dir)
            // The leader of a group of its own: ended as a group.
            .process_group(0)
            .env("PYTHONPATH", python_path)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn();
        let mut child = match spawned {
            Ok(child) => child,
            Err(e) => {
                if let Some(files) = &files {
                    let _ = std::fs::remove_dir_all(files);
                }
                return Err(LinkError::Start {
                    program: launch.program.clone(),
                    error: e.to_string(),
                    file: launch.file.clone(),
                });
            }
        };
        let stdout = child.stdout.take().expect("piped");
        let stderr = Stderr::keep(child.stderr.take().expect("piped"));
        let stdin = child.stdin.take();
        let child = Arc::new(Mutex::new(child));
        let id = PROCESSES.fetch_add(1, Ordering::Relaxed);
        lock(&LIVE).push((id, Arc::clone(&child), files.clone()));
        let (watch, watchdog) = Watch::start(Arc::clone(&child));
        Ok(Link {
            id,
            watch,
            watchdog: Some(watchdog),
            child,
            stdin,
            stdout: BufReader::with_capacity(1 << 12, stdout),
            stderr,
            timeout: Duration::from_secs_f64(launch.timeout),
            timeout_set_in: launch.timeout_set_in,
            files,
            protocol: 1,
        })
    }

    /// The process now flies the run whose files are `files`.
    pub(crate) fn run_starts(&mut self, files: PathBuf) {
        self.run_ended();
        if let Some(entry) = lock(&LIVE).iter_mut().find(|(id, ..)| *id == self.id) {
            entry.2 = Some(files.clone());
        }
        self.files = Some(files);
    }

    /// The run's files are removed.
    fn run_ended(&mut self) {
        if let Some(files) = self.files.take() {
            let _ = std::fs::remove_dir_all(files);
        }
        if let Some(entry) = lock(&LIVE).iter_mut().find(|(id, ..)| *id == self.id) {
            entry.2 = None;
        }
    }

    fn child(&self) -> MutexGuard<'_, Child> {
        lock(&self.child)
    }

    pub(crate) fn send(&mut self, values: &[f64]) -> Result<(), LinkError> {
        self.write(&frame(values)[..8 * values.len()])
    }

    /// Writes `bytes` then `line` and a newline, at once.
    pub(crate) fn send_with_line(&mut self, bytes: &[u8], line: &str) -> Result<(), LinkError> {
        let mut all = Vec::with_capacity(bytes.len() + line.len() + 1);
        all.extend_from_slice(bytes);
        all.extend_from_slice(line.as_bytes());
        all.push(b'\n');
        self.write(&all)
    }

    /// Writes `bytes` to the engine, with the watchdog armed: an engine
    /// that does not read a hello larger than its pipe holds is killed.
    pub(crate) fn write(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let stdin = self.stdin.as_mut().ok_or_else(|| LinkError::Ended("its input is closed".into()))?;
        self.watch.arm(self.timeout);
        let written = stdin.write_all(bytes).and_then(|()| stdin.flush());
        self.watch.disarm();
        if self.watch.fired.load(Ordering::SeqCst) {
            return Err(self.overdue());
        }
        written.map_err(|e| self.ended(&format!("cannot be written to ({e})")))
    }

    fn overdue(&self) -> LinkError {
        LinkError::Overdue { seconds: self.timeout.as_secs_f64(), set_in: self.timeout_set_in }
    }

    /// Waits until the engine's output has bytes buffered or to read (or
    /// is closed), at most until `deadline`: past it the engine and its
    /// group are killed. The wait is `poll(2)` on the pipe itself, so no
    /// process that keeps the pipe open (a child that left the group)
    /// holds a read past the timeout, and a tick costs no second thread's
    /// wake-up.
    fn readable(&mut self, deadline: Instant) -> Result<(), LinkError> {
        if !self.stdout.buffer().is_empty() {
            return Ok(());
        }
        let fd = self.stdout.get_ref().as_raw_fd();
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                kill(&mut self.child());
                return Err(self.overdue());
            }
            let ms = libc::c_int::try_from(left.as_millis().max(1)).unwrap_or(libc::c_int::MAX);
            let mut pfd = libc::pollfd { fd, events: libc::POLLIN, revents: 0 };
            // SAFETY: one pollfd of a pipe this link owns, valid for the
            // call; poll(2) writes only its revents.
            let n = unsafe { libc::poll(&mut pfd, 1, ms) };
            if n > 0 {
                return Ok(());
            }
            if n < 0 && std::io::Error::last_os_error().kind() != std::io::ErrorKind::Interrupted {
                return Err(LinkError::Ended(format!(
                    "cannot be waited for ({})",
                    std::io::Error::last_os_error()
                )));
            }
        }
    }

    /// The engine's welcome line, at most [`MAX_LINE`] bytes, within the
    /// timeout.
    pub(crate) fn welcome_line(&mut self) -> Result<String, LinkError> {
        let deadline = Instant::now() + self.timeout;
        let mut line = Vec::new();
        loop {
            self.readable(deadline)?;
            let chunk = match self.stdout.fill_buf() {
                Ok(chunk) => chunk,
                Err(e) => return Err(self.ended(&format!("cannot be read ({e})"))),
            };
            if chunk.is_empty() {
                let what = if line.is_empty() {
                    "closed its output before its welcome"
                } else {
                    "closed its output in its welcome"
                };
                return Err(self.ended(what));
            }
            let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
                Some(i) => (i + 1, true),
                None => (chunk.len(), false),
            };
            let take = take.min(MAX_LINE - line.len());
            line.extend_from_slice(&chunk[..take]);
            self.stdout.consume(take);
            if done && line.ends_with(b"\n") {
                return Ok(String::from_utf8_lossy(&line).trim().to_owned());
            }
            if line.len() >= MAX_LINE {
                return Err(LinkError::Protocol(format!("sent a welcome longer than {MAX_LINE} bytes")));
            }
        }
    }

    /// The engine's next state frame, within the timeout.
    pub(crate) fn state(&mut self) -> Result<[f64; STATE_LEN], LinkError> {
        self.answer::<STATE_LEN>()
    }

    /// The next answer of `N` f64, within the timeout.
    pub(crate) fn answer<const N: usize>(&mut self) -> Result<[f64; N], LinkError> {
        let deadline = Instant::now() + self.timeout;
        let mut bytes = [[0u8; 8]; N];
        let flat = bytes.as_flattened_mut();
        let mut filled = 0;
        while filled < flat.len() {
            self.readable(deadline)?;
            match self.stdout.read(&mut flat[filled..]) {
                Ok(0) | Err(_) => return Err(self.ended("closed its output")),
                Ok(n) => filled += n,
            }
        }
        Ok(bytes.map(f64::from_le_bytes))
    }

    /// What happened to an engine whose pipe failed: how it exited, if it
    /// did, with the last line of its standard error.
    fn ended(&mut self, what: &str) -> LinkError {
        // A failed pipe ends the engine's run: it and its group go now.
        let status = reap_after_its_group(&self.child, ENDED_GRACE);
        let how = match status {
            Some(s) if s.success() => format!("{what}: it exited"),
            Some(s) => format!("{what}: it crashed ({s})"),
            None => what.to_owned(),
        };
        // Its last word once the reader of standard error has read to the
        // pipe's end (it closes with the group).
        match self.stderr.last(STDERR_CLOSE_WAIT) {
            Some(line) => LinkError::Ended(format!("{how}; its last word: {line}")),
            None => LinkError::Ended(how),
        }
    }
}

/// How long an ended engine's standard error may take to reach its end
/// (the group is gone, so the pipe closes at once, unless a process that
/// left the group holds it: then what was read by then is its last word).
const STDERR_CLOSE_WAIT: Duration = Duration::from_millis(200);

/// The last lines of an engine's standard error and whether the pipe has
/// ended.
#[derive(Default)]
struct StderrLines {
    lines: Vec<String>,
    closed: bool,
}

/// Keeps the last [`STDERR_LINES`] lines of an engine's standard error,
/// each its first [`STDERR_LINE_BYTES`] bytes (the rest skipped: an engine
/// that writes without a newline costs no memory), read on a thread of
/// its own, which says when the pipe ends.
struct Stderr {
    kept: Arc<(Mutex<StderrLines>, Condvar)>,
    reader: Option<JoinHandle<()>>,
}

impl Stderr {
    fn keep(pipe: std::process::ChildStderr) -> Self {
        let kept = Arc::new((Mutex::new(StderrLines::default()), Condvar::new()));
        let shared = Arc::clone(&kept);
        let reader = std::thread::spawn(move || {
            let (lines, ended) = &*shared;
            read_lines(pipe, lines);
            lock(lines).closed = true;
            ended.notify_all();
        });
        Stderr { kept, reader: Some(reader) }
    }

    /// Forgets the lines kept (a kept process starts a new run).
    fn clear(&self) {
        lock(&self.kept.0).lines.clear();
    }

    /// The last line, once the pipe has ended or `wait` has passed.
    fn last(&self, wait: Duration) -> Option<String> {
        self.last_and_closed(wait).0
    }

    /// The last line and whether the pipe had ended, waiting up to `wait`
    /// for it to end.
    fn last_and_closed(&self, wait: Duration) -> (Option<String>, bool) {
        let (lines, ended) = &*self.kept;
        let kept = ended
            .wait_timeout_while(lock(lines), wait, |l| !l.closed)
            .map_or_else(|e| e.into_inner().0, |r| r.0);
        (kept.lines.last().cloned(), kept.closed)
    }

    /// Joins the reader once the pipe has ended (within
    /// [`STDERR_CLOSE_WAIT`]): a reader that has seen the end only has its
    /// notification left to send, so it is joined whether or not it has
    /// returned yet. A reader of a pipe that a process outside the group
    /// holds open is left to end when that process closes it.
    fn join(&mut self) {
        let (_, closed) = self.last_and_closed(STDERR_CLOSE_WAIT);
        if let Some(reader) = self.reader.take_if(|r| closed || r.is_finished()) {
            let _ = reader.join();
        }
    }
}

/// Reads `pipe` line by line into `kept` until it ends.
fn read_lines(pipe: std::process::ChildStderr, kept: &Mutex<StderrLines>) {
    let mut reader = BufReader::new(pipe);
    loop {
        let mut line = Vec::new();
        match (&mut reader).take(STDERR_LINE_BYTES).read_until(b'\n', &mut line) {
            Ok(0) | Err(_) => break,
            Ok(_) => {}
        }
        if !line.ends_with(b"\n") && reader.skip_until(b'\n').is_err() {
            break;
        }
        let line = String::from_utf8_lossy(&line).trim().to_owned();
        if line.is_empty() {
            continue;
        }
        let mut kept = lock(kept);
        if kept.lines.len() == STDERR_LINES {
            kept.lines.remove(0);
        }
        kept.lines.push(line);
    }
}
