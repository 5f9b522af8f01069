//! One run of an outside engine: its process, the handshake, and the
//! frames of each tick.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quadcog_plant::{BodyState, Input, MOTOR_COUNT, MotorLoads, Plant};
use quadcog_vehicle::{Vehicle, VehiclePlant};

use crate::protocol::{
    ADVANCE, CARRY, CARRY_LEN, Feature, MAX_LINE, PROTOCOL_VERSION, RESET, RESET_LEN, STATE_LEN, Welcome,
    frame, state_of,
};
use crate::spec::EngineSpec;

/// The environment variable that asks adapters for a fault on purpose:
/// `FAULT` for every engine, `ENGINE:FAULT` for one (docs/engines.md).
pub const FAULT_VARIABLE: &str = "QUADCOG_ENGINE_FAULT";

/// The shipped engines' folder, which holds the Python helper
/// `quadcog_engine.py` that every engine process finds on its PYTHONPATH.
pub const SHIPPED_ENGINES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../engines");

/// How long an engine may take to exit once its input is closed, before it
/// is killed.
const EXIT_GRACE: Duration = Duration::from_secs(2);

/// Lines of the engine's standard error kept for a message.
const STDERR_LINES: usize = 20;

/// Bytes of each such line kept.
const STDERR_LINE_BYTES: u64 = 300;

/// Every engine process alive, by run: what [`end_all`] kills.
static LIVE: Mutex<Vec<Live>> = Mutex::new(Vec::new());

/// A live engine: its run, its process, its run's files.
type Live = (u64, Arc<Mutex<Child>>, PathBuf);

/// Kills every engine process this process started that is still alive,
/// and removes its run's files:
/// for a program about to exit without unwinding (a signal handler's
/// `std::process::exit`). Every other exit path ends its engines as their
/// runs are dropped.
pub fn end_all() {
    let live = std::mem::take(&mut *LIVE.lock().unwrap_or_else(|e| e.into_inner()));
    for (_, child, files) in live {
        let mut child = child.lock().unwrap_or_else(|e| e.into_inner());
        let _ = child.kill();
        let _ = child.wait();
        let _ = std::fs::remove_dir_all(files);
    }
}

/// The engine's process and its pipes.
struct Link {
    run: u64,
    child: Arc<Mutex<Child>>,
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
    watch: Arc<Watch>,
    stderr: Arc<Mutex<Vec<String>>>,
    timeout: Duration,
    files: PathBuf,
}

/// The watchdog of one engine: a thread that kills the engine when an
/// answer is overdue, so that a read on the run's own thread needs no
/// timeout of its own (a read through another thread would cost a second
/// wake-up every tick).
struct Watch {
    /// When the answer now awaited is overdue, in ms since `start`; 0 when
    /// none is awaited.
    deadline: AtomicU64,
    start: Instant,
    /// Whether the watchdog killed the engine.
    fired: AtomicBool,
    /// Whether the run is over.
    done: AtomicBool,
}

/// How often the watchdog looks at its deadline.
const WATCH_PERIOD: Duration = Duration::from_millis(50);

impl Watch {
    fn start(child: Arc<Mutex<Child>>) -> Arc<Self> {
        let watch = Arc::new(Self {
            deadline: AtomicU64::new(0),
            start: Instant::now(),
            fired: AtomicBool::new(false),
            done: AtomicBool::new(false),
        });
        let w = Arc::clone(&watch);
        std::thread::spawn(move || {
            while !w.done.load(Ordering::SeqCst) {
                std::thread::sleep(WATCH_PERIOD);
                let deadline = w.deadline.load(Ordering::SeqCst);
                if deadline != 0 && w.now() > deadline {
                    w.fired.store(true, Ordering::SeqCst);
                    let _ = child.lock().unwrap_or_else(|e| e.into_inner()).kill();
                    return;
                }
            }
        });
        watch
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
        LIVE.lock().unwrap_or_else(|e| e.into_inner()).retain(|(run, ..)| *run != self.run);
        // Closing its input ends the engine; one that does not end is killed.
        drop(self.stdin.take());
        let start = Instant::now();
        loop {
            // The guard is dropped before an arm locks the child again.
            let status = self.child().try_wait();
            match status {
                Ok(Some(_)) => break,
                Ok(None) if start.elapsed() < EXIT_GRACE => std::thread::sleep(Duration::from_millis(5)),
                _ => {
                    let _ = self.child().kill();
                    let _ = self.child().wait();
                    break;
                }
            }
        }
        let _ = std::fs::remove_dir_all(&self.files);
    }
}

impl Link {
    fn child(&self) -> std::sync::MutexGuard<'_, Child> {
        self.child.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn send(&mut self, values: &[f64]) -> Result<(), String> {
        self.write(&frame(values)[..8 * values.len()])
    }

    fn send_line(&mut self, line: &str) -> Result<(), String> {
        self.write(format!("{line}\n").as_bytes())
    }

    /// Writes `bytes` to the engine, with the watchdog armed: an engine
    /// that does not read a hello larger than its pipe holds is killed.
    fn write(&mut self, bytes: &[u8]) -> Result<(), String> {
        let stdin = self.stdin.as_mut().ok_or("its input is closed")?;
        self.watch.arm(self.timeout);
        let written = stdin.write_all(bytes).and_then(|()| stdin.flush());
        self.watch.disarm();
        if self.watch.fired.load(Ordering::SeqCst) {
            return Err(self.overdue());
        }
        written.map_err(|e| self.ended(&format!("cannot be written to ({e})")))
    }

    fn overdue(&self) -> String {
        format!("did not answer within {} s (timeout in engine.toml); killed", self.timeout.as_secs_f64())
    }

    /// Runs `read` with the watchdog armed: an engine that does not
    /// answer within the timeout is killed, which ends the read.
    fn watched<T>(&mut self, read: impl FnOnce(&mut BufReader<ChildStdout>) -> T) -> Result<T, String> {
        self.watch.arm(self.timeout);
        let result = read(&mut self.stdout);
        self.watch.disarm();
        if self.watch.fired.load(Ordering::SeqCst) { Err(self.overdue()) } else { Ok(result) }
    }

    /// The engine's welcome line, at most [`MAX_LINE`] bytes.
    fn welcome_line(&mut self) -> Result<String, String> {
        let mut buf = Vec::new();
        let read = self.watched(|out| out.take(MAX_LINE as u64).read_until(b'\n', &mut buf))?;
        match read {
            Ok(_) if buf.ends_with(b"\n") => Ok(String::from_utf8_lossy(&buf).trim().to_owned()),
            Ok(_) if buf.len() >= MAX_LINE => Err(format!("sent a welcome longer than {MAX_LINE} bytes")),
            Ok(_) | Err(_) if buf.is_empty() => Err(self.ended("closed its output before its welcome")),
            Ok(_) => Err(self.ended("closed its output in its welcome")),
            Err(e) => Err(self.ended(&format!("cannot be read ({e})"))),
        }
    }

    /// The engine's next state frame.
    fn state(&mut self) -> Result<[f64; STATE_LEN], String> {
        let mut bytes = [0u8; STATE_LEN * 8];
        match self.watched(|out| out.read_exact(&mut bytes))? {
            Ok(()) => Ok(state_of(&bytes)),
            Err(_) => Err(self.ended("closed its output")),
        }
    }

    /// What happened to an engine whose pipe failed: how it exited, if it
    /// did, with the last line of its standard error.
    fn ended(&mut self, what: &str) -> String {
        let start = Instant::now();
        let status = loop {
            let status = self.child().try_wait();
            match status {
                Ok(Some(status)) => break Some(status),
                Ok(None) if start.elapsed() < Duration::from_millis(500) => {
                    std::thread::sleep(Duration::from_millis(5))
                }
                _ => break None,
            }
        };
        let how = match status {
            Some(s) if s.success() => format!("{what}: it exited"),
            Some(s) => format!("{what}: it crashed ({s})"),
            None => what.to_owned(),
        };
        // The reader of standard error may lag the exit by a moment.
        std::thread::sleep(Duration::from_millis(20));
        let last = self.stderr.lock().unwrap_or_else(|e| e.into_inner()).last().cloned();
        match last {
            Some(line) => format!("{how}; its last word: {line}"),
            None => how,
        }
    }
}

/// A fresh folder for one run's vehicle files.
fn run_folder(engine: &str, n: u64) -> std::io::Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("quadcog-{engine}-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

/// The fault `QUADCOG_ENGINE_FAULT` asks of `engine`, if any.
fn fault_for(engine: &str) -> Option<String> {
    let value = std::env::var(FAULT_VARIABLE).ok().filter(|v| !v.is_empty())?;
    match value.split_once(':') {
        Some((name, fault)) => (name == engine).then(|| fault.to_owned()),
        None => Some(value),
    }
}

/// Writes the vehicle's files and starts the engine; the link, or why not.
fn start(spec: &EngineSpec, vehicle: &Vehicle, dt: f64, refinement: u32) -> Result<(Link, Welcome), String> {
    static RUNS: AtomicU64 = AtomicU64::new(0);
    let run = RUNS.fetch_add(1, Ordering::Relaxed);
    let files =
        run_folder(&spec.name, run).map_err(|e| format!("cannot make a folder for its files: {e}"))?;
    let write = |name: &str, text: &str| -> Result<PathBuf, String> {
        let path = files.join(name);
        std::fs::write(&path, text).map_err(|e| {
            let _ = std::fs::remove_dir_all(&files);
            format!("cannot write {}: {e}", path.display())
        })?;
        Ok(path)
    };
    let source = format!("quadcog's {} run", spec.name);
    let inspection = quadcog_interop::inspect(vehicle);
    // Wind and payload events are the scenario's, refused before any run.
    let needs = crate::spec::needs_of(vehicle, inspection.physical, false, false);
    let mjcf = write("vehicle.xml", &quadcog_interop::to_mjcf(vehicle, &source))?;
    let urdf = match quadcog_interop::to_urdf(vehicle, &source) {
        Ok(text) if inspection.physical => Some(write("vehicle.urdf", &text)?),
        _ => None,
    };
    let inspect =
        write("inspect.json", &serde_json::to_string_pretty(&inspection).map_err(|e| e.to_string())?)?;
    let hello = serde_json::json!({
        "protocol": PROTOCOL_VERSION,
        "engine": spec.name,
        "vehicle": crate::protocol::view(vehicle, &inspection),
        "files": {"mjcf": mjcf, "urdf": urdf, "inspect": inspect},
        "dt": dt,
        "refinement": refinement,
        "needs": needs,
        "fault": fault_for(&spec.name),
    });
    let python_path = match std::env::var_os("PYTHONPATH") {
        Some(p) if !p.is_empty() => {
            let mut paths = vec![PathBuf::from(SHIPPED_ENGINES)];
            paths.extend(std::env::split_paths(&p));
            std::env::join_paths(paths).unwrap_or_else(|_| SHIPPED_ENGINES.into())
        }
        _ => SHIPPED_ENGINES.into(),
    };
    let program = spec.program();
    let spawned = Command::new(&program)
        .args(&spec.command[1..])
        .current_dir(&spec.dir)
        .env("PYTHONPATH", python_path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match spawned {
        Ok(child) => child,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&files);
            return Err(format!(
                "cannot start {} ({e}; command in {})",
                program.display(),
                spec.dir.join(crate::ENGINE_FILE).display()
            ));
        }
    };
    let stdout = child.stdout.take().expect("piped");
    let stderr_pipe = child.stderr.take().expect("piped");
    let stdin = child.stdin.take();
    let stderr = Arc::new(Mutex::new(Vec::new()));
    let kept = Arc::clone(&stderr);
    std::thread::spawn(move || {
        // Each line's first STDERR_LINE_BYTES bytes are kept, the rest
        // skipped: an engine that writes without a newline costs no memory.
        let mut reader = BufReader::new(stderr_pipe);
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
            let mut kept = kept.lock().unwrap_or_else(|e| e.into_inner());
            if kept.len() == STDERR_LINES {
                kept.remove(0);
            }
            kept.push(line);
        }
    });
    let child = Arc::new(Mutex::new(child));
    let watch = Watch::start(Arc::clone(&child));
    let mut link = Link {
        run,
        child,
        stdin,
        stdout: BufReader::with_capacity(1 << 12, stdout),
        watch,
        stderr,
        timeout: Duration::from_secs_f64(spec.timeout),
        files,
    };
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).push((run, Arc::clone(&link.child), link.files.clone()));
    link.send_line(&hello.to_string())?;
    let line = link.welcome_line()?;
    let welcome: Welcome = serde_json::from_str(&line).map_err(|e| {
        let quoted: String = line.chars().take(80).collect();
        format!("sent a malformed welcome ({e}): {quoted:?}")
    })?;
    let who = format!("{} {}", welcome.engine, welcome.version);
    if welcome.protocol != PROTOCOL_VERSION {
        return Err(format!("{who} speaks protocol {}, quadcog {PROTOCOL_VERSION}", welcome.protocol));
    }
    if welcome.order != spec.order {
        return Err(format!("{who} says its order is {}, its engine.toml {}", welcome.order, spec.order));
    }
    if let Some(f) = spec.features.iter().find(|f| !welcome.features.contains(f)) {
        return Err(format!("{who} does not support {}, which its engine.toml claims", f.describe()));
    }
    Ok((link, welcome))
}

/// An outside engine's run: the state of O as the engine last said it.
pub(crate) struct OutsidePlant {
    name: &'static str,
    vehicle: Vehicle,
    link: Option<Link>,
    fault: Option<String>,
    state: BodyState,
    /// The engine's acting thrusts, after an advance with motor lag.
    lagged_thrust: Option<[f64; MOTOR_COUNT]>,
    features: Vec<Feature>,
    /// Controller periods advanced since the last reset.
    periods: u64,
    /// The engine step of this run, s.
    dt: f64,
}

/// How far a whole number of engine steps may miss the controller
/// period, relative: the decimal steps of engine.toml (1e-4 s against
/// 1e-3 s) are not exact in binary, and their quotient is an integer to a
/// few ulps.
const STEP_FIT: f64 = 1e-9;

/// Whether whole engine steps of `dt` make the controller period `ts`
/// (within [`STEP_FIT`]).
pub(crate) fn divides(dt: f64, ts: f64) -> bool {
    let steps = (ts / dt).round();
    steps >= 1.0 && (steps * dt - ts).abs() <= STEP_FIT * ts
}

impl OutsidePlant {
    /// Starts the engine of `spec` for `vehicle` at step `dt`.
    pub(crate) fn start(
        name: &'static str,
        spec: &EngineSpec,
        vehicle: &Vehicle,
        dt: f64,
        refinement: u32,
    ) -> Self {
        let (link, fault, features) = match start(spec, vehicle, dt, refinement) {
            Ok((link, welcome)) => (Some(link), None, welcome.features),
            Err(e) => (None, Some(e), Vec::new()),
        };
        Self {
            name,
            vehicle: vehicle.clone(),
            link,
            fault,
            state: BodyState::at_rest_level(),
            lagged_thrust: None,
            features,
            periods: 0,
            dt,
        }
    }

    fn fail(&mut self, what: String) {
        if self.fault.is_none() {
            self.fault = Some(what);
        }
        self.link = None;
    }

    /// Reads a state frame into the state, or fails.
    fn take_state(&mut self, values: [f64; STATE_LEN]) -> Result<(), String> {
        if let Some(i) = values.iter().position(|x| !x.is_finite()) {
            const NAMES: [&str; STATE_LEN] = [
                "p_GO_G.x", "p_GO_G.y", "p_GO_G.z", "q_GB.w", "q_GB.i", "q_GB.j", "q_GB.k", "v_GO_B.x",
                "v_GO_B.y", "v_GO_B.z", "w_GB_B.x", "w_GB_B.y", "w_GB_B.z", "F_1", "F_2", "F_3", "F_4",
            ];
            return Err(format!("sent a non-finite state: {} = {}", NAMES[i], values[i]));
        }
        let q = Quaternion::new(values[3], values[4], values[5], values[6]);
        let norm = q.norm();
        if !(0.5..2.0).contains(&norm) {
            return Err(format!("sent a quaternion of norm {norm}, not a rotation"));
        }
        self.state = BodyState {
            p_GO_G: Vector3::new(values[0], values[1], values[2]),
            q_GB: UnitQuaternion::from_quaternion(q),
            v_GO_B: Vector3::new(values[7], values[8], values[9]),
            w_GB_B: Vector3::new(values[10], values[11], values[12]),
        };
        self.lagged_thrust = Some([values[13], values[14], values[15], values[16]]);
        Ok(())
    }
}

impl Plant for OutsidePlant {
    fn name(&self) -> &str {
        self.name
    }

    fn set_state(&mut self, state: &BodyState) {
        self.state = *state;
        self.lagged_thrust = None;
        self.periods = 0;
        let Some(link) = self.link.as_mut() else { return };
        let q = state.q_GB.quaternion();
        let (p, v, w) = (&state.p_GO_G, &state.v_GO_B, &state.w_GB_B);
        let values: [f64; RESET_LEN] =
            [RESET, p.x, p.y, p.z, q.w, q.i, q.j, q.k, v.x, v.y, v.z, w.x, w.y, w.z];
        let result = link.send(&values).and_then(|()| link.state()).and_then(|v| self.take_state(v));
        // The motors start again from the next command.
        self.lagged_thrust = None;
        if let Err(e) = result {
            self.fail(format!("at its reset: {e}"));
        }
    }

    fn state(&self) -> BodyState {
        self.state
    }

    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        match (self.vehicle.motor_time_constant(), self.lagged_thrust) {
            (Some(_), Some(thrust)) => {
                let a = self.vehicle.actuator();
                MotorLoads { thrust, reaction: thrust.map(|f| a.reaction((f - a.b) / a.a)) }
            }
            _ => *command,
        }
    }

    fn advance(&mut self, input: &Input, dt: f64) {
        if self.link.is_none() {
            return;
        }
        if input.wind_G != Vector3::zeros() && !self.features.contains(&Feature::Wind) {
            self.fail(format!("does not support {}, which the scenario asks for", Feature::Wind.describe()));
            return;
        }
        if !divides(self.dt, dt) {
            self.fail(format!(
                "cannot advance the controller period {dt} s in whole steps of {} s: choose a dt that divides it (engine.toml, or [integration.{}] dt)",
                self.dt, self.name
            ));
            return;
        }
        let a = self.vehicle.actuator();
        let mut values = [0.0; crate::protocol::ADVANCE_LEN];
        values[0] = ADVANCE;
        values[1] = dt;
        for i in 0..MOTOR_COUNT {
            values[2 + i] = (input.command.thrust[i] - a.b) / a.a;
        }
        values[6..9].copy_from_slice(input.wind_G.as_slice());
        let link = self.link.as_mut().expect("checked");
        let result = link.send(&values).and_then(|()| link.state()).and_then(|v| self.take_state(v));
        self.periods += 1;
        if let Err(e) = result {
            self.fail(e);
        }
    }

    fn fault(&self) -> Option<String> {
        self.fault.clone()
    }
}

impl VehiclePlant for OutsidePlant {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The carry frame: the new vehicle's mass properties and the state of
    /// O after the change; the motors' states carry on (the answer's
    /// thrusts are theirs).
    fn carry(&mut self, vehicle: &Vehicle, state: &BodyState) {
        self.vehicle = vehicle.clone();
        self.state = *state;
        if !self.features.contains(&Feature::PayloadEvents) {
            self.fail(format!("does not support {}", Feature::PayloadEvents.describe()));
            return;
        }
        let Some(link) = self.link.as_mut() else { return };
        let mp = vehicle.mass_properties();
        let (c, i) = (&mp.p_OC_B, &mp.I_C_B);
        let q = state.q_GB.quaternion();
        let (p, v, w) = (&state.p_GO_G, &state.v_GO_B, &state.w_GB_B);
        let values: [f64; CARRY_LEN] = [
            CARRY,
            mp.mass,
            c.x,
            c.y,
            c.z,
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)],
            p.x,
            p.y,
            p.z,
            q.w,
            q.i,
            q.j,
            q.k,
            v.x,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z,
        ];
        let result = link.send(&values).and_then(|()| link.state()).and_then(|v| self.take_state(v));
        if let Err(e) = result {
            self.fail(format!("at a payload change: {e}"));
        }
    }
}
