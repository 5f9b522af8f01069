//! A controller in a process of its own (docs/controllers.md): the way an
//! autopilot's software-in-the-loop build is attached. The lockstep
//! protocol's controller role, version [`CONTROLLER_PROTOCOL`]: quadcog
//! starts the program at a run's first tick, writes its **hello** line
//! (`{"protocol", "role": "controller", "controller", "ts",
//! "nominal_mass", "gravity", "arm_length", "inertia", "actuator",
//! "gains", "parameters"}`), reads its **welcome** line (`{"protocol",
//! "role": "controller", "name", "version", "output"}`), then, each
//! tick, sends a tick frame ([`TICK_LEN`] f64) and reads its answer
//! ([`DEMAND_LEN`] f64): the demand (`"output": "demand"`, the default),
//! or the four motor voltages (`"voltages"`: an autopilot's motor
//! outputs, clamped but not mixed); a mass frame tells it of a payload's
//! grasp or release. At the run's end its input is closed.
//!
//! A scenario names it `[controller] kind = "process"` with
//! `[controller.settings] command = [...]` (a path with a '/' relative to
//! the scenario's folder, where it runs), `timeout` (s, the longest wait
//! for one answer) and `parameters` (a table handed over in the hello).
//! Whatever fails (it cannot start, stalls past its timeout, crashes,
//! answers what the protocol does not allow) is the run's fault at that
//! tick, in one line ([`ControlLaw::fault`]).
//!
//! The same law may run in quadcog's own process ([`HereController`], a
//! Python class through the package): the same frames, each a call.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use quadcog_controller::{
    AttitudeReference, ControlLaw, ControllerConfig, Demand, Measurement, PidGains, Reference,
};
use quadcog_input::FieldError;
use quadcog_plant::EulerAngles;
use quadcog_registry::{ControllerKind, SectionContext};
use serde::Deserialize;

use crate::process::{Launch, Link, LinkError};
use crate::protocol::{CLEAR, CONTROLLER_PROTOCOL, DEMAND_LEN, MASS, MASS_LEN, TICK, TICK_LEN};

/// The kind's name, as `[controller] kind` writes it.
pub const PROCESS_NAME: &str = "process";

/// Default of `timeout`, s: the longest wait for one answer (the first
/// includes the program's start: a Python interpreter's import of numpy
/// takes a second or two on this machine kind).
pub const DEFAULT_CONTROLLER_TIMEOUT: f64 = 30.0;

/// Longest `timeout` a scenario may set, s.
const MAX_TIMEOUT: f64 = 3600.0;

/// The settings of an outside controller, as a scenario's
/// `[controller.settings]` writes them.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct SettingsFile {
    command: Vec<String>,
    timeout: Option<f64>,
    #[serde(default)]
    parameters: toml::Table,
}

/// An outside controller's validated settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessSettings {
    /// The program and its arguments (the program resolved against the
    /// scenario's folder when it holds a '/').
    pub command: Vec<String>,
    /// Where it runs: the scenario's folder.
    pub dir: PathBuf,
    /// Longest wait for one answer, s.
    pub timeout: f64,
    /// The table handed over in the hello, as JSON.
    pub parameters: serde_json::Value,
    /// The scenario file that names it.
    pub file: PathBuf,
}

/// A controller in a process of its own, as the registry holds it.
#[derive(Debug, Clone, Copy, Default)]
pub struct ProcessController;

impl ControllerKind for ProcessController {
    type Settings = ProcessSettings;

    fn name(&self) -> &str {
        PROCESS_NAME
    }

    fn default_settings(&self) -> ProcessSettings {
        ProcessSettings {
            command: Vec::new(),
            dir: PathBuf::new(),
            timeout: DEFAULT_CONTROLLER_TIMEOUT,
            parameters: serde_json::Value::Null,
            file: PathBuf::new(),
        }
    }

    fn needs_settings(&self) -> Option<&str> {
        Some("an outside controller needs its command: [controller.settings] command = [\"program\", ...]")
    }

    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<ProcessSettings, FieldError> {
        let file: SettingsFile = cx.deserialize(section)?;
        if file.command.first().is_none_or(|p| p.is_empty()) {
            return Err(cx.invalid("command", "names no program"));
        }
        let timeout = file.timeout.unwrap_or(DEFAULT_CONTROLLER_TIMEOUT);
        if !(timeout.is_finite() && timeout > 0.0 && timeout <= MAX_TIMEOUT) {
            return Err(cx.invalid("timeout", format!("{timeout} s: must be in (0, {MAX_TIMEOUT}] s")));
        }
        let parameters = serde_json::to_value(&file.parameters)
            .map_err(|e| cx.invalid("parameters", format!("cannot be handed over as JSON: {e}")))?;
        let folder = cx.origin.parent().unwrap_or(Path::new("."));
        let dir = std::path::absolute(if folder.as_os_str().is_empty() { Path::new(".") } else { folder })
            .unwrap_or_else(|_| folder.to_path_buf());
        Ok(ProcessSettings { command: file.command, dir, timeout, parameters, file: cx.origin.to_path_buf() })
    }

    fn build(&self, config: &ControllerConfig, settings: &ProcessSettings) -> Box<dyn ControlLaw> {
        Box::new(ProcessLaw::new(Source::Process(Arc::new(settings.clone())), *config))
    }
}

/// The kind's name of a controller in quadcog's own process, as the run's
/// messages name it.
pub const HERE_NAME: &str = "python";

/// A controller law that answers the controller role's frames in quadcog's
/// own process (a Python class through the package): the same hello,
/// welcome, tick, mass and clear frames as a process's, each a call.
pub trait ControllerAnswerer: Send + Sync {
    /// The answer to a tick frame ([`DEMAND_LEN`] values), none to a mass
    /// or clear frame; or what went wrong, in one line.
    fn answer(&mut self, frame: &[f64]) -> Result<Option<[f64; DEMAND_LEN]>, String>;
}

/// A controller in quadcog's own process ([`HereController`]).
pub trait InProcessController: Send + Sync + std::fmt::Debug {
    /// What the messages call it (`the Python controller Pd`).
    fn describe(&self) -> String;
    /// Starts one run's law from its hello line: the welcome line and its
    /// answerer, or why not in one line.
    fn start(&self, hello: &str) -> Result<(String, Box<dyn ControllerAnswerer>), String>;
}

/// A controller kind whose law runs in this process, registered by a
/// program for its own calls (the Python package's `with_controller`):
/// flown, faulted and judged as an outside controller in a process is.
#[derive(Debug, Clone)]
pub struct HereController(pub Arc<dyn InProcessController>);

impl ControllerKind for HereController {
    type Settings = ();

    fn name(&self) -> &str {
        HERE_NAME
    }

    fn default_settings(&self) {}

    fn parse_settings(&self, _: &toml::Value, cx: &SectionContext<'_>) -> Result<(), FieldError> {
        Err(cx.invalid(
            ".",
            "a controller in this process takes no [controller.settings]: its class holds them",
        ))
    }

    fn build(&self, config: &ControllerConfig, (): &()) -> Box<dyn ControlLaw> {
        Box::new(ProcessLaw::new(Source::Here(Arc::clone(&self.0)), *config))
    }
}

/// Where a law's answers come from.
#[derive(Debug, Clone)]
enum Source {
    /// A program, started at the run's first tick.
    Process(Arc<ProcessSettings>),
    /// A law in this process.
    Here(Arc<dyn InProcessController>),
}

/// How a run's frames reach its law.
enum Channel {
    /// The pipes of its process.
    Pipe(Link),
    /// Calls in this process.
    Here(Box<dyn ControllerAnswerer>),
}

impl Channel {
    /// The answer to a tick frame.
    fn ask(&mut self, frame: &[f64; TICK_LEN]) -> Result<[f64; DEMAND_LEN], LinkError> {
        match self {
            Channel::Pipe(link) => {
                link.write(&frame.map(f64::to_le_bytes).concat())?;
                link.answer::<DEMAND_LEN>()
            }
            Channel::Here(answerer) => answerer
                .answer(frame)
                .map_err(LinkError::Raised)?
                .ok_or_else(|| LinkError::Raised("answered nothing to a tick".into())),
        }
    }

    /// Sends a frame that has no answer.
    fn tell(&mut self, values: &[f64]) -> Result<(), LinkError> {
        match self {
            Channel::Pipe(link) => link.send(values),
            Channel::Here(answerer) => answerer.answer(values).map(|_| ()).map_err(LinkError::Raised),
        }
    }
}

/// The law of one run: its process (or its law in this process), started
/// at the first tick.
struct ProcessLaw {
    source: Source,
    config: ControllerConfig,
    link: Option<Channel>,
    /// Why it could not give its last demand.
    fault: Option<String>,
    /// The next tick's number.
    tick: u64,
    /// The name and version its welcome gave.
    welcomed: Option<String>,
    /// What its answers are, as its welcome said.
    output: Output,
    /// Its last answer, when it answers voltages.
    voltages: Option<[f64; DEMAND_LEN]>,
}

impl std::fmt::Debug for ProcessLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProcessLaw").field("source", &self.source).field("tick", &self.tick).finish()
    }
}

/// The welcome of an outside controller.
#[derive(Debug, Deserialize)]
struct Welcome {
    protocol: u32,
    role: String,
    /// Its name and version, for the messages.
    name: String,
    version: String,
    /// What its answers are: `"demand"` (the default: thrust and moments)
    /// or `"voltages"` (the four motor voltages, unmixed).
    #[serde(default)]
    output: Output,
}

/// What an outside controller's answers are.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Output {
    /// Thrust along +z of {B}, N, and the moments about O in {B}, N m:
    /// mixed by the scenario's mixer.
    #[default]
    Demand,
    /// The four motor voltages, V: clamped, not mixed.
    Voltages,
}

impl ProcessLaw {
    /// The law of `source` for a controller that knows `config`, its
    /// process not yet started.
    fn new(source: Source, config: ControllerConfig) -> Self {
        Self {
            source,
            config,
            link: None,
            fault: None,
            tick: 0,
            welcomed: None,
            output: Output::Demand,
            voltages: None,
        }
    }

    /// The command as the messages name it (with the name and version it
    /// welcomed with).
    fn program(&self) -> String {
        let program = match &self.source {
            Source::Process(settings) => settings.command.join(" "),
            Source::Here(here) => here.describe(),
        };
        match &self.welcomed {
            Some(w) => format!("{program} ({w})"),
            None => program,
        }
    }

    fn launch(settings: &ProcessSettings) -> Launch {
        let command = &settings.command;
        Launch {
            program: crate::spec::program_in(&settings.dir, &command[0]),
            args: command[1..].to_vec(),
            dir: settings.dir.clone(),
            timeout: settings.timeout,
            file: settings.file.clone(),
            timeout_set_in: "[controller.settings]",
        }
    }

    /// The hello line.
    fn hello(&self) -> String {
        let c = &self.config;
        let gains = |k: &PidGains| serde_json::json!({"kp": k.kp, "ki": k.ki, "kd": k.kd});
        let g = c.gains();
        let a = c.actuator();
        let i = c.inertia();
        let inertia = [0, 1, 2].map(|r| [i[(r, 0)], i[(r, 1)], i[(r, 2)]]);
        serde_json::json!({
            "protocol": CONTROLLER_PROTOCOL,
            "role": "controller",
            "controller": self.name(),
            "ts": c.ts(),
            "nominal_mass": c.nominal_mass(),
            "gravity": c.gravity(),
            "arm_length": c.arm_length(),
            "inertia": inertia,
            "actuator": {"a": a.a, "b": a.b, "c": a.c, "d": a.d, "v_min": a.v_min, "v_max": a.v_max},
            "gains": {"altitude": gains(&g.altitude), "roll": gains(&g.roll), "pitch": gains(&g.pitch), "yaw": gains(&g.yaw)},
            "parameters": match &self.source {
                Source::Process(settings) => settings.parameters.clone(),
                Source::Here(_) => serde_json::Value::Null,
            },
        })
        .to_string()
    }

    /// Its process (or its law here), started and welcomed.
    fn started(&mut self) -> Result<&mut Channel, LinkError> {
        if self.link.is_none() {
            let hello = self.hello();
            let (channel, line) = match &self.source {
                Source::Process(settings) => {
                    let mut link = Link::spawn(&Self::launch(settings), None)?;
                    link.send_with_line(&[], &hello).map_err(|e| at("its hello", e))?;
                    let line = link.welcome_line().map_err(|e| at("its welcome", e))?;
                    (Channel::Pipe(link), line)
                }
                Source::Here(here) => {
                    let (line, answerer) = here.start(&hello).map_err(LinkError::Raised)?;
                    (Channel::Here(answerer), line)
                }
            };
            let welcome: Welcome = serde_json::from_str(&line).map_err(|e| {
                LinkError::Protocol(format!(
                    "welcomed with {line:?}, not the controller role's welcome ({e})"
                ))
            })?;
            if welcome.protocol != CONTROLLER_PROTOCOL || welcome.role != "controller" {
                return Err(LinkError::Protocol(format!(
                    "welcomed as {:?} of protocol {} (quadcog speaks the controller role of protocol {CONTROLLER_PROTOCOL})",
                    welcome.role, welcome.protocol
                )));
            }
            self.welcomed = Some(format!("{} {}", welcome.name, welcome.version));
            self.output = welcome.output;
            self.link = Some(channel);
        }
        Ok(self.link.as_mut().expect("started"))
    }

    fn tick_frame(&self, r: &Reference, m: &Measurement, pilot: Option<&EulerAngles>) -> [f64; TICK_LEN] {
        let (e, w, b) = (&m.euler, &m.euler_rates, &m.body);
        let q = b.q_GB.quaternion();
        let p = pilot.copied().unwrap_or_default();
        let (attitude, a) = match &r.attitude {
            Some(a) => (1.0, *a),
            None => (0.0, AttitudeReference::none()),
        };
        let qd = a.q_GBd.quaternion();
        [
            TICK,
            self.tick as f64,
            m.z,
            m.z_dot,
            e.phi,
            e.theta,
            e.psi,
            w.phi_dot,
            w.theta_dot,
            w.psi_dot,
            m.cos_phi_cos_theta,
            b.p_GO_G.x,
            b.p_GO_G.y,
            b.p_GO_G.z,
            q.w,
            q.i,
            q.j,
            q.k,
            b.v_GO_B.x,
            b.v_GO_B.y,
            b.v_GO_B.z,
            b.w_GB_B.x,
            b.w_GB_B.y,
            b.w_GB_B.z,
            r.z,
            r.phi,
            r.theta,
            r.psi,
            r.x,
            r.y,
            r.v_G.x,
            r.v_G.y,
            r.v_G.z,
            r.a_G.x,
            r.a_G.y,
            r.a_G.z,
            if pilot.is_some() { 1.0 } else { 0.0 },
            p.phi,
            p.theta,
            p.psi,
            attitude,
            qd.w,
            qd.i,
            qd.j,
            qd.k,
            a.w_d.x,
            a.w_d.y,
            a.w_d.z,
            a.w_d_dot.x,
            a.w_d_dot.y,
            a.w_d_dot.z,
            a.thrust,
        ]
    }

    fn ask(&mut self, frame: &[f64; TICK_LEN]) -> Result<[f64; DEMAND_LEN], LinkError> {
        self.started()?.ask(frame)
    }

    /// Sends a frame that has no answer, if the process is started.
    fn tell(&mut self, values: &[f64]) {
        if self.fault.is_some() {
            return;
        }
        if let Some(link) = self.link.as_mut()
            && let Err(e) = link.tell(values)
        {
            self.fault = Some(format!("{}: {e}", self.program()));
        }
    }
}

/// `error` at a moment of the handshake.
fn at(when: &'static str, error: LinkError) -> LinkError {
    LinkError::At { when, error: Box::new(error) }
}

/// A demand that is not one: the run stops at it with the law's fault.
const NO_DEMAND: Demand = Demand { thrust: f64::NAN, tau_x: f64::NAN, tau_y: f64::NAN, tau_z: f64::NAN };

impl ControlLaw for ProcessLaw {
    fn name(&self) -> &str {
        match self.source {
            Source::Process(_) => PROCESS_NAME,
            Source::Here(_) => HERE_NAME,
        }
    }

    fn demand(&mut self, reference: &Reference, sensed: &Measurement, pilot: Option<&EulerAngles>) -> Demand {
        if self.fault.is_some() {
            return NO_DEMAND;
        }
        let frame = self.tick_frame(reference, sensed, pilot);
        self.tick += 1;
        self.voltages = None;
        match self.ask(&frame) {
            Ok(volts) if self.output == Output::Voltages => {
                // The controller records the demand its mixer makes of them.
                self.voltages = Some(volts);
                NO_DEMAND
            }
            Ok([thrust, tau_x, tau_y, tau_z]) => Demand { thrust, tau_x, tau_y, tau_z },
            Err(e) => {
                self.fault = Some(format!("{} {e}", self.program()));
                self.link = None;
                NO_DEMAND
            }
        }
    }

    fn set_nominal_mass(&mut self, mass: f64) {
        if let Ok(config) = self.config.with_nominal_mass(mass) {
            self.config = config;
            let frame: [f64; MASS_LEN] = [MASS, mass];
            self.tell(&frame);
        }
    }

    fn reset(&mut self) {
        self.tick = 0;
        self.tell(&[CLEAR]);
    }

    fn motor_voltages(&self) -> Option<[f64; DEMAND_LEN]> {
        self.voltages
    }

    fn fault(&self) -> Option<String> {
        self.fault.clone()
    }

    /// A copy that starts a process of its own at its first tick: the
    /// state of a process cannot be copied.
    fn boxed_clone(&self) -> Box<dyn ControlLaw> {
        Box::new(ProcessLaw::new(self.source.clone(), self.config))
    }
}
