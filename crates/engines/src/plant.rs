//! One run of an outside engine: the handshake, and the frames of each
//! tick (its process: `process.rs`).

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quadcog_input::short;
use quadcog_plant::{BodyState, Input, MOTOR_COUNT, MotorLoads, Plant};
use quadcog_vehicle::{Vehicle, VehiclePlant};

use crate::here::{Answerer, InProcess};
use crate::process::{Link, LinkError};
use crate::protocol::{
    ADVANCE, CARRY, CARRY_LEN, Feature, NEXT, OLDEST_PROTOCOL, PROTOCOL_VERSION, RESET, RESET_LEN, STATE_LEN,
    Welcome, frame,
};
use crate::spec::EngineSpec;

/// The environment variable that asks adapters for a fault on purpose:
/// `FAULT` for every engine, `ENGINE:FAULT` for one (docs/engines.md).
pub const FAULT_VARIABLE: &str = "QUADCOG_ENGINE_FAULT";

/// How far from 1 the norm of the attitude quaternion an engine sends may
/// be. The protocol's `q_GB` is a rotation, normalised by the engine: the
/// shipped ones normalise theirs (MuJoCo's adapter divides by its norm,
/// Drake's is made from its rotation matrix, the example engine's is
/// normalised each step), which leaves the norm at rounding level. 1e-6 is far above rounding and far below any scaling a defect
/// makes (a norm of 1.9 was taken as a rotation before); an unnormalised
/// quaternion's drift over a flight would move the attitude far more than
/// the verdict's bands allow anyway.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// A fresh folder for one run's vehicle files, in the temporary folder
/// (`TMPDIR`), which must exist: quadcog makes no folder above its own.
fn run_folder(engine: &str) -> Result<PathBuf, LinkError> {
    static RUNS: AtomicU64 = AtomicU64::new(0);
    let n = RUNS.fetch_add(1, Ordering::Relaxed);
    let tmp = std::env::temp_dir();
    let dir = tmp.join(format!("quadcog-{engine}-{}-{n}", std::process::id()));
    std::fs::create_dir(&dir).map_err(|e| LinkError::Folder { dir: tmp.clone(), error: e.to_string() })?;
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

/// Writes the vehicle's files for a run into a fresh folder; the folder
/// and the hello, or why not.
fn hello(
    spec: &EngineSpec,
    vehicle: &Vehicle,
    dt: f64,
    refinement: u32,
) -> Result<(PathBuf, String), LinkError> {
    let files = run_folder(&spec.name)?;
    let write = |name: &str, text: &str| -> Result<PathBuf, LinkError> {
        let path = files.join(name);
        std::fs::write(&path, text).map_err(|e| {
            let _ = std::fs::remove_dir_all(&files);
            LinkError::Write { path: path.clone(), error: e.to_string() }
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
    let inspect = write(
        "inspect.json",
        &serde_json::to_string_pretty(&inspection)
            .map_err(|e| LinkError::Write { path: files.join("inspect.json"), error: e.to_string() })?,
    )?;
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
    Ok((files, hello.to_string()))
}

/// Starts a run of `spec`'s engine: a process kept from an earlier run
/// when one serves many (the next frame and this run's hello), else a new
/// one (the hello); the link, or why not. A kept process that does not
/// welcome the run is ended and a new one asked instead, so that a kept
/// process never changes what a run says.
fn start(
    spec: &EngineSpec,
    vehicle: &Vehicle,
    dt: f64,
    refinement: u32,
) -> Result<(Link, Welcome), LinkError> {
    if let Some(mut link) = crate::process::take_idle(spec) {
        let (files, hello) = hello(spec, vehicle, dt, refinement)?;
        link.run_starts(files);
        let next = frame(&[NEXT]);
        match link.send_with_line(&next[..8], &hello).and_then(|()| greeted(spec, &mut link)) {
            Ok(welcome) => return Ok((link, welcome)),
            // Ended, with this run's files: a new process has them written
            // again, and none of this engine is kept from now on.
            Err(e) => {
                drop(link);
                crate::process::keep_none(spec, &e.to_string());
            }
        }
    }
    fresh(spec, vehicle, dt, refinement)
}

/// [`start`] in a new process.
fn fresh(
    spec: &EngineSpec,
    vehicle: &Vehicle,
    dt: f64,
    refinement: u32,
) -> Result<(Link, Welcome), LinkError> {
    let (files, hello) = hello(spec, vehicle, dt, refinement)?;
    let mut link = Link::spawn(&crate::process::Launch::of(spec), Some(files))?;
    link.send_with_line(&[], &hello)?;
    let welcome = greeted(spec, &mut link)?;
    Ok((link, welcome))
}

/// The engine's welcome, checked against its file.
fn greeted(spec: &EngineSpec, link: &mut Link) -> Result<Welcome, LinkError> {
    let line = link.welcome_line()?;
    let welcome = welcomed(spec, &line)?;
    link.protocol = welcome.protocol;
    Ok(welcome)
}

/// A run of the in-process engine `here`: its files and hello, its
/// welcome checked as a process's is.
fn here_start(
    spec: &EngineSpec,
    here: &dyn InProcess,
    vehicle: &Vehicle,
    dt: f64,
    refinement: u32,
) -> Result<(Channel, Welcome), LinkError> {
    let (files, hello) = hello(spec, vehicle, dt, refinement)?;
    // The folder goes with the channel, or now.
    let folder = Folder(files);
    let (line, answerer) = here.start(&hello).map_err(LinkError::Raised)?;
    let welcome = welcomed(spec, &line)?;
    Ok((Channel::Here { answerer, _files: folder }, welcome))
}

/// The welcome line `line`, checked against the engine's file.
fn welcomed(spec: &EngineSpec, line: &str) -> Result<Welcome, LinkError> {
    let welcome: Welcome = serde_json::from_str(line).map_err(|e| {
        let quoted: String = line.chars().take(80).collect();
        LinkError::Protocol(format!("sent a malformed welcome ({e}): {quoted:?}"))
    })?;
    let who = format!("{} {}", welcome.engine, welcome.version);
    if !(OLDEST_PROTOCOL..=PROTOCOL_VERSION).contains(&welcome.protocol) {
        return Err(LinkError::Protocol(format!(
            "{who} speaks protocol {}, quadcog {OLDEST_PROTOCOL} to {PROTOCOL_VERSION}",
            welcome.protocol
        )));
    }
    if welcome.order != spec.order {
        return Err(LinkError::Protocol(format!(
            "{who} says its order is {}, its engine.toml {}",
            welcome.order, spec.order
        )));
    }
    if let Some(f) = spec.features.iter().find(|f| !welcome.features.contains(f)) {
        return Err(LinkError::Protocol(format!(
            "{who} does not support {}, which its engine.toml claims",
            f.describe()
        )));
    }
    Ok(welcome)
}

/// A run's folder of vehicle files, removed with the run (a process's
/// link removes its own).
struct Folder(PathBuf);

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// How a run's frames reach its engine.
enum Channel {
    /// The pipes of a process.
    Pipe(Link),
    /// A call in this process.
    Here {
        /// The run's answerer.
        answerer: Box<dyn Answerer>,
        /// The run's vehicle files.
        _files: Folder,
    },
}

impl Channel {
    /// Sends `values` and reads the engine's state frame.
    fn exchange(&mut self, values: &[f64]) -> Result<[f64; STATE_LEN], LinkError> {
        match self {
            Channel::Pipe(link) => link.send(values).and_then(|()| link.state()),
            Channel::Here { answerer, .. } => answerer.answer(values).map_err(LinkError::Raised),
        }
    }
}

/// An outside engine's run: the state of O as the engine last said it.
pub(crate) struct OutsidePlant {
    vehicle: Vehicle,
    link: Option<Channel>,
    fault: Option<LinkError>,
    state: BodyState,
    /// The engine's acting thrusts, after an advance with motor lag.
    lagged_thrust: Option<[f64; MOTOR_COUNT]>,
    features: Vec<Feature>,
    /// Controller periods advanced since the last reset.
    periods: u64,
    /// The engine step of this run, s.
    dt: f64,
    /// The engine's file: a process that serves many runs is kept for the
    /// next of this engine.
    spec: EngineSpec,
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
    /// Starts the engine of `spec` for `vehicle` at step `dt`: its
    /// process, or a run of `here` in this process.
    pub(crate) fn start(
        spec: &EngineSpec,
        here: Option<&std::sync::Arc<dyn InProcess>>,
        vehicle: &Vehicle,
        dt: f64,
        refinement: u32,
    ) -> Self {
        let started = match here {
            Some(here) => here_start(spec, here.as_ref(), vehicle, dt, refinement),
            None => start(spec, vehicle, dt, refinement).map(|(link, w)| (Channel::Pipe(link), w)),
        };
        let (link, fault, features) = match started {
            Ok((link, welcome)) => (Some(link), None, welcome.features),
            Err(e) => (None, Some(e), Vec::new()),
        };
        Self {
            vehicle: vehicle.clone(),
            link,
            fault,
            state: BodyState::at_rest_level(),
            lagged_thrust: None,
            features,
            periods: 0,
            dt,
            spec: spec.clone(),
        }
    }

    fn fail(&mut self, what: LinkError) {
        if self.fault.is_none() {
            self.fault = Some(what);
        }
        self.link = None;
    }

    /// Reads a state frame into the state, or fails.
    fn take_state(&mut self, values: [f64; STATE_LEN]) -> Result<(), LinkError> {
        if let Some(i) = values.iter().position(|x| !x.is_finite()) {
            const NAMES: [&str; STATE_LEN] = [
                "p_GO_G.x", "p_GO_G.y", "p_GO_G.z", "q_GB.w", "q_GB.i", "q_GB.j", "q_GB.k", "v_GO_B.x",
                "v_GO_B.y", "v_GO_B.z", "w_GB_B.x", "w_GB_B.y", "w_GB_B.z", "F_1", "F_2", "F_3", "F_4",
            ];
            return Err(LinkError::Protocol(format!(
                "sent a non-finite state: {} = {}",
                NAMES[i], values[i]
            )));
        }
        let q = Quaternion::new(values[3], values[4], values[5], values[6]);
        let norm = q.norm();
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            return Err(LinkError::Protocol(format!(
                "sent a quaternion of norm {}, not of norm 1 within {QUATERNION_NORM_TOLERANCE:e} (normalise it \
                 before sending)",
                short(norm)
            )));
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

/// The state of O as the frames carry it: `p_GO_G`, `q_GB` (w, i, j, k),
/// `v_GO_B`, `w_GB_B`.
fn state_values(state: &BodyState) -> [f64; 13] {
    let q = state.q_GB.quaternion();
    let (p, v, w) = (&state.p_GO_G, &state.v_GO_B, &state.w_GB_B);
    [p.x, p.y, p.z, q.w, q.i, q.j, q.k, v.x, v.y, v.z, w.x, w.y, w.z]
}

impl Plant for OutsidePlant {
    fn name(&self) -> &str {
        &self.spec.name
    }

    fn set_state(&mut self, state: &BodyState) {
        self.state = *state;
        self.lagged_thrust = None;
        self.periods = 0;
        let Some(link) = self.link.as_mut() else { return };
        let mut values = [0.0; RESET_LEN];
        values[0] = RESET;
        values[1..].copy_from_slice(&state_values(state));
        let result = link.exchange(&values).and_then(|v| self.take_state(v));
        // The motors start again from the next command.
        self.lagged_thrust = None;
        if let Err(e) = result {
            self.fail(LinkError::At { when: "at its reset", error: Box::new(e) });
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
            self.fail(LinkError::Unsupported(format!(
                "{}, which the scenario asks for",
                Feature::Wind.describe()
            )));
            return;
        }
        if !divides(self.dt, dt) {
            self.fail(LinkError::Step { period: dt, dt: self.dt, engine: self.spec.name.clone() });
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
        let result = link.exchange(&values).and_then(|v| self.take_state(v));
        self.periods += 1;
        if let Err(e) = result {
            self.fail(e);
        }
    }

    fn fault(&self) -> Option<String> {
        self.fault.as_ref().map(LinkError::to_string)
    }
}

impl Drop for OutsidePlant {
    /// A run that ended well leaves its process, if it serves many runs,
    /// to the next run of its engine; any other ends with it.
    fn drop(&mut self) {
        if let Some(Channel::Pipe(link)) = self.link.take()
            && self.fault.is_none()
            && link.protocol >= crate::protocol::MANY_RUNS
        {
            crate::process::keep_idle(&self.spec, link);
        }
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
            self.fail(LinkError::Unsupported(Feature::PayloadEvents.describe().to_owned()));
            return;
        }
        let Some(link) = self.link.as_mut() else { return };
        let mp = vehicle.mass_properties();
        let (c, i) = (&mp.p_OC_B, &mp.I_C_B);
        let mut values = [0.0; CARRY_LEN];
        values[..11].copy_from_slice(&[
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
        ]);
        values[11..].copy_from_slice(&state_values(state));
        let result = link.exchange(&values).and_then(|v| self.take_state(v));
        if let Err(e) = result {
            self.fail(LinkError::At { when: "at a payload change", error: Box::new(e) });
        }
    }
}
