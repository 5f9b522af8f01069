//! The example of docs/controllers.md, run in the suite: a controller
//! registered at run time is flown by every model, the verdict PASSes the
//! models under it and still FAILs a slip of one of them; a bug in the
//! controller (a gain typo) is not a model mismatch: the verdict PASSes,
//! and the tracking says the flight got worse. And the shipped scenarios
//! of the geometric controller: a 1e-5 slip of one rotor's joint in one
//! engine model FAILs under it on every one of them. (One test binary for
//! both: each links the workspace.)

#[path = "../examples/adding_a_controller.rs"]
mod adding_a_controller;

use std::sync::Arc;

use quadcog_flights::{Depth, Study, run_study};
use quadcog_registry::Registry;
use quadcog_scenario::{ParsedScenario, Scenario, ScenarioError};
use quadcog_verdict::Outcome;

/// Seconds of the paper's scenario flown: the altitude step at 1 s and the
/// whole roll doublet (3 s to 5 s).
const SECONDS: f64 = 5.0;

/// A slip the verdict catches in every model on every shipped scenario
/// under the paper's PID (docs/power.md: every 1e-6 slip of a listed
/// number FAILs), ten times larger.
const SLIP: &str = "compound:payload.mass=1.00001";

/// The gain typo: every gain of the PD a third of what was meant (0.3 for
/// 1: a slipped digit).
const TYPO_SCALE: f64 = 0.3;

fn scenario(registry: &Arc<Registry>, controller: &str) -> Result<Scenario, ScenarioError> {
    let dir = quadcog_scenario::fixtures_dir().join("scenarios");
    let text = std::fs::read_to_string(dir.join("paper-payload-0.2kg.toml")).expect("the shipped scenario");
    ParsedScenario::parse_in(&format!("{text}\n{controller}\n"), &dir.join("edited.toml"), registry)?
        .resolve()
        .map(|s| s.with_duration(SECONDS).expect("a whole number of periods"))
}

fn pd(registry: &Arc<Registry>, scale: f64) -> Scenario {
    let section = format!("[controller]\nkind = \"pd\"\n\n[controller.settings]\nscale = {scale}\n");
    scenario(registry, &section).expect("the PD scenario resolves")
}

fn verdict(s: &Scenario) -> Study {
    run_study(s, Depth::Verdict { max_levels: 3 }, &|_, _| {})
}

/// RMS of the reference run's altitude error, m.
fn altitude_rms(study: &Study) -> f64 {
    let s = &study.scenario;
    let samples = &study.reference.samples;
    let sum: f64 = samples.iter().enumerate().map(|(k, x)| (x.z - s.schedule().at(k as u64).z).powi(2)).sum();
    (sum / samples.len() as f64).sqrt()
}

#[test]
fn a_controller_registered_at_run_time_is_flown_by_every_model_and_judged() {
    let registry = Arc::new(adding_a_controller::registry());
    assert_eq!(registry.controllers(), ["pid", "geometric", "process", "pd"]);
    let plain = pd(&registry, 1.0);
    assert_eq!(plain.law().name(), "pd");
    assert_eq!(plain.mixer().kind(), quadcog_controller::MixerKind::Vehicle, "a new kind's default");
    let study = verdict(&plain);
    assert_eq!(study.outcome(), Outcome::Pass, "{:?}", quadcog_report::words::study_lines(&study));
    // A model slip is still caught under the new controller.
    let slip = quadcog_mutants::Slip::parse_in(SLIP, &registry).expect("a slip");
    let slipped = verdict(&slip.apply(&plain).expect("applies"));
    assert_eq!(slipped.outcome(), Outcome::Fail, "{SLIP} under the PD");
    // A gain typo is the controller's: both models fly the same wrong
    // controller, so the verdict PASSes, and the tracking is what shows it.
    let typo = verdict(&pd(&registry, TYPO_SCALE));
    assert_eq!(typo.outcome(), Outcome::Pass, "the typo is no model mismatch");
    let (good, bad) = (altitude_rms(&study), altitude_rms(&typo));
    assert!(bad > good, "the typo flies worse: RMS {good} m, with it {bad} m");
    println!("altitude RMS: PD {good:.4} m, with the gain typo x{TYPO_SCALE} {bad:.4} m");
    // docs/controllers.md gives both, as this test measures them.
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/controllers.md"))
        .expect("the page");
    let words = page.split_whitespace().collect::<Vec<_>>().join(" ");
    let said = format!("from an RMS of {good:.2} m to {bad:.2} m");
    assert!(words.contains(&said), "docs/controllers.md should say {said:?}");
}

#[test]
fn a_controller_section_that_cannot_be_used_is_one_line_naming_the_field() {
    let registry = Arc::new(adding_a_controller::registry());
    let error = |section: &str| scenario(&registry, section).expect_err(section).to_string();
    let e = error("[controller]\nkind = \"lqr\"");
    assert!(
        e.contains("controller.kind")
            && e.contains("names no controller")
            && e.contains("pid, geometric, process, pd"),
        "{e}"
    );
    let e = error("[controller]\nkind = \"pd\"\n\n[controller.settings]\nscale = -1.0");
    assert!(e.contains("controller.settings.scale") && e.contains("positive"), "{e}");
    let e = error("[controller]\nkind = \"pd\"\n\n[controller.settings]\nscal = 1.0");
    assert!(e.contains("controller.settings") && e.contains("scal"), "{e}");
    let e = error("[controller.settings]\nscale = 1.0");
    assert!(e.contains("controller.settings.scale") && e.contains("[gains]"), "the PID has none: {e}");
    let e = error("[controller]\nmixer = \"x\"");
    assert!(e.contains("controller.mixer") && e.contains("paper, vehicle"), "{e}");
    assert!(!e.contains('\n'), "one line: {e}");
    // A path that cannot be flown: one line naming its field.
    let path = |p: &str| error(&format!("[reference.path]\n{p}"));
    let circle = |radius: &str| {
        path(&format!(
            "kind = \"circle\"\ncentre = [0.0, 0.0, 1.0]\nradius = {radius}\nperiod = 4.0\nstart = 1.0"
        ))
    };
    let e = circle("-1.0");
    assert!(e.contains("reference.path.radius") && e.contains("positive"), "{e}");
    let e = circle("nan");
    assert!(e.contains("reference.path.radius"), "{e}");
    let e = path(
        "kind = \"minimum-jerk\"\nwaypoints = [{ at = 2.0, position = [0.0, 0.0, 1.0] }, { at = 1.0, position = [1.0, 0.0, 1.0] }]",
    );
    assert!(e.contains("reference.path.waypoints[1].at") && e.contains("not after"), "{e}");
    let e = path("kind = \"minimum-jerk\"\nwaypoints = []");
    assert!(e.contains("reference.path.waypoints") && e.contains("at least one"), "{e}");
    let e =
        path("kind = \"figure-eight\"\ncentre = [0.0, 0.0, 5000.0]\nradius = 1.0\nperiod = 4.0\nstart = 1.0");
    assert!(e.contains("reference.path.centre") && e.contains("1000 m"), "{e}");
    let e = path("kind = \"spiral\"");
    assert!(e.contains("reference") && e.contains("spiral"), "{e}");
    let e = error("[controller]\nkind = \"geometric\"\n\n[controller.settings]\nattitude_frequency = 5000.0");
    assert!(e.contains("controller.settings.attitude_frequency") && e.contains("Nyquist"), "{e}");
}

/// A controller bug that stops the run: from tick `from` on it asks for a
/// thrust that is not a number.
#[derive(Debug, Clone)]
struct NanAfter {
    tick: u64,
    from: u64,
    pid: quadcog_controller::Pid,
}

impl quadcog_controller::ControlLaw for NanAfter {
    fn name(&self) -> &str {
        "nan-after"
    }

    fn demand(
        &mut self,
        r: &quadcog_controller::Reference,
        m: &quadcog_controller::Measurement,
        pilot: Option<&quadcog_plant::EulerAngles>,
    ) -> quadcog_controller::Demand {
        let mut d = self.pid.demand(r, m, pilot);
        if self.tick >= self.from {
            d.thrust = f64::NAN;
        }
        self.tick += 1;
        d
    }

    fn set_nominal_mass(&mut self, mass: f64) {
        self.pid.set_nominal_mass(mass);
    }

    fn boxed_clone(&self) -> Box<dyn quadcog_controller::ControlLaw> {
        Box::new(self.clone())
    }
}

struct NanKind;

impl quadcog_registry::ControllerKind for NanKind {
    type Settings = ();

    fn name(&self) -> &str {
        "nan-after"
    }

    fn default_settings(&self) {}

    fn parse_settings(
        &self,
        _: &toml::Value,
        _: &quadcog_registry::SectionContext<'_>,
    ) -> Result<(), quadcog_input::FieldError> {
        Ok(())
    }

    fn build(
        &self,
        config: &quadcog_controller::ControllerConfig,
        _: &(),
    ) -> Box<dyn quadcog_controller::ControlLaw> {
        Box::new(NanAfter { tick: 0, from: 1500, pid: quadcog_controller::Pid::new(*config) })
    }
}

/// A controller that asks for a thrust that is not a number stops every
/// run at that tick with one line naming the controller, the tick and what
/// it asked for; the study gives it as a failure, not a model's (no
/// verdict: `quadcog compare` prints the line and writes nothing).
#[test]
fn a_controller_that_asks_for_a_nan_stops_the_run_in_one_line() {
    let mut registry = adding_a_controller::registry();
    registry.register_controller(NanKind).expect("a free name");
    let registry = Arc::new(registry);
    let s = scenario(&registry, "[controller]\nkind = \"nan-after\"").expect("resolves");
    let study = verdict(&s);
    let fault = study.diverged.iter().find(|e| e.is_fault()).expect("the controller's failure");
    let line = fault.to_string();
    assert!(
        line.contains("the controller nan-after failed")
            && line.contains("at tick 1500 (t = 1.500 s)")
            && line.contains("thrust = NaN"),
        "{line}"
    );
    assert!(!line.contains('\n'), "one line: {line}");
}

/// The slip: rotor 1's joint 1e-5 of its x further out in the compound
/// assembly (2.9e-6 m on the paper vehicle, 2.8e-7 m on the Crazyflie,
/// 1.4e-6 m on the x4); docs/power.md: every 1e-6 slip of a listed number
/// FAILs on every shipped scenario of the PID.
const JOINT_SLIP: &str = "compound:rotor.1.joint.0=1.00001";

#[test]
fn a_model_slip_fails_under_the_geometric_controller() {
    let geometric: Vec<_> = quadcog_scenario::shipped_names()
        .into_iter()
        .map(|n| quadcog_models::resolve(&n).unwrap())
        .filter(|s| s.law().name() == quadcog_controller::GEOMETRIC_NAME)
        .collect();
    assert_eq!(geometric.len(), 4, "the four shipped scenarios of the geometric controller");
    for scenario in &geometric {
        let slip = quadcog_mutants::Slip::parse_in(JOINT_SLIP, scenario.registry()).expect("a slip");
        let flown = scenario.with_duration(SECONDS).expect("a whole number of periods");
        let study = verdict(&slip.apply(&flown).expect("applies"));
        let lines = quadcog_report::words::study_lines(&study);
        assert_eq!(study.outcome(), Outcome::Fail, "{}: {JOINT_SLIP} passes: {lines:?}", scenario.name());
    }
}

/// The outside controller of `examples/outside_controller/pd.py` (the
/// PD in Python, in a process of its own) with `parameters`, as a
/// scenario's section.
fn outside(command: &[&str], timeout: f64, parameters: &str) -> String {
    let command: Vec<String> = command.iter().map(|c| format!("{c:?}")).collect();
    format!(
        "[controller]\nkind = \"process\"\n\n[controller.settings]\ncommand = [{}]\ntimeout = {timeout:?}\nparameters = {{ {parameters} }}\n",
        command.join(", ")
    )
}

/// The example's program, by its absolute path.
fn pd_py() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/examples/outside_controller/pd.py").to_owned()
}

/// One run through the equation model.
fn one_run(s: &Scenario) -> quadcog_harness::Run {
    use quadcog_harness::BuildPlant;
    let mut plant = s.build(quadcog_models::EQUATIONS);
    quadcog_harness::Run::record(plant.as_mut(), s, &quadcog_plant::BodyState::at_rest_level(), &mut |_| {})
}

/// The outside PD flies every run of the verdict to the bit as the Rust PD
/// does (the same arithmetic in the same order: the tick frame carries
/// what the law reads, the demand comes back unrounded), the verdict
/// PASSes under it, and a model slip still FAILs.
#[test]
fn an_outside_controller_flies_to_the_bit_as_the_same_law_in_rust() {
    let registry = Arc::new(adding_a_controller::registry());
    let rust = verdict(&pd(&registry, 1.0));
    let section = outside(&["python3", &pd_py()], 30.0, "scale = 1.0");
    let s = scenario(&registry, &section).expect("the outside scenario resolves");
    assert_eq!(s.law().name(), "process");
    let study = verdict(&s);
    assert_eq!(study.outcome(), Outcome::Pass, "{:?}", quadcog_report::words::study_lines(&study));
    assert_eq!(study.reference.samples, rust.reference.samples, "the outside PD is the Rust PD to the bit");
    let slip = quadcog_mutants::Slip::parse_in(SLIP, &registry).expect("a slip");
    assert_eq!(verdict(&slip.apply(&s).expect("applies")).outcome(), Outcome::Fail, "{SLIP} outside");
}

/// An outside controller that answers motor voltages (an autopilot's motor
/// outputs: `examples/outside_controller/pd_motors.py`, the PD mixed in
/// Python through the paper's mixer) flies to the bit as the Rust PD under
/// the paper's mixer: quadcog clamps its voltages and does not mix them.
#[test]
fn an_outside_controller_that_commands_the_motors_flies_as_the_same_law_and_mixer_in_rust() {
    let registry = Arc::new(adding_a_controller::registry());
    let paper_mixer =
        "[controller]\nkind = \"pd\"\nmixer = \"paper\"\n\n[controller.settings]\nscale = 1.0\n";
    let rust = one_run(&scenario(&registry, paper_mixer).expect("the PD under the paper's mixer"));
    let motors = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/outside_controller/pd_motors.py");
    let section = outside(&["python3", motors], 30.0, "")
        .replace("kind = \"process\"", "kind = \"process\"\nmixer = \"paper\"");
    let s = scenario(&registry, &section).expect("resolves");
    let run = one_run(&s);
    assert_eq!(run.diverged, None);
    assert_eq!(run.trajectory.samples, rust.trajectory.samples, "the motors' voltages fly as the Rust PD's");
    assert!(
        run.trajectory.commands.iter().any(|c| c != &run.trajectory.commands[0]),
        "it commanded something"
    );
}

/// A controller program written for the test into `dir`: the example's PD
/// until tick `at`, then `then` (Python statements).
fn faulty(dir: &std::path::Path, name: &str, at: u64, then: &str) -> String {
    let path = dir.join(name);
    let text = format!(
        "import sys, time, math\nimport quadcog_controller as qc\nsys.path.insert(0, {examples:?})\nimport pd\n\nclass Faulty(pd.Pd):\n    def demand(self, tick, m, r, pilot):\n        if tick >= {at}:\n{body}\n        return super().demand(tick, m, r, pilot)\n\nqc.serve(Faulty)\n",
        examples = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/outside_controller"),
        body = then.lines().map(|l| format!("            {l}\n")).collect::<String>(),
    );
    std::fs::write(&path, text).expect("the test's controller");
    path.display().to_string()
}

/// An outside controller that stalls, crashes, answers nothing, breaks the
/// handshake or cannot start stops the run at that tick in one line naming
/// the controller, the tick and what happened; a scenario that names no
/// command is refused at its field.
#[test]
fn an_outside_controller_that_fails_stops_the_run_in_one_line() {
    /// Long enough for python3 to start under load, short enough for a
    /// test: the stall is shown overdue after it.
    const STALL_TIMEOUT_S: f64 = 3.0;
    let registry = Arc::new(adding_a_controller::registry());
    let dir = std::env::temp_dir().join(format!("quadcog-outside-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let cases = [
        (
            faulty(&dir, "stall.py", 7, "time.sleep(600)"),
            "at tick 7 (t = 0.007 s)",
            "did not answer within 3 s (timeout in [controller.settings]); killed",
        ),
        (
            faulty(
                &dir,
                "crash.py",
                9,
                "sys.stderr.write('segfault in the autopilot\\n')\nsys.stderr.flush()\nsys.exit(3)",
            ),
            "at tick 9 (t = 0.009 s)",
            "it crashed (exit status: 3); its last word: segfault in the autopilot",
        ),
        (
            faulty(&dir, "nan.py", 4, "return (math.nan, 0.0, 0.0, 0.0)"),
            "at tick 4 (t = 0.004 s)",
            "thrust = NaN",
        ),
        (
            faulty(
                &dir,
                "short.py",
                2,
                "sys.stdout.buffer.write(b'12345678')\nsys.stdout.flush()\nsys.exit(0)",
            ),
            "at tick 2 (t = 0.002 s)",
            "closed its output: it exited",
        ),
    ];
    for (program, tick, what) in &cases {
        let s = scenario(&registry, &outside(&["python3", program], STALL_TIMEOUT_S, "")).expect("resolves");
        let run = one_run(&s);
        let line = run.diverged.as_ref().expect("the controller's failure").to_string();
        assert!(
            line.contains("the controller process failed") && line.contains(tick) && line.contains(what),
            "{program}: {line}"
        );
        assert!(!line.contains('\n'), "one line: {line}");
    }
    // A program that does not speak the controller role.
    let wrong = dir.join("wrong.py");
    std::fs::write(&wrong, "import sys\nsys.stdin.readline()\nprint('{\"protocol\": 2, \"role\": \"engine\", \"name\": \"x\", \"version\": \"1\"}', flush=True)\nsys.stdin.read()\n").unwrap();
    let s = scenario(&registry, &outside(&["python3", &wrong.display().to_string()], 30.0, "")).unwrap();
    let line = one_run(&s).diverged.expect("refused").to_string();
    assert!(line.contains("at tick 0") && line.contains("welcomed as \"engine\" of protocol 2"), "{line}");
    // A program that is not there.
    let s = scenario(&registry, &outside(&["./no-such-controller"], 30.0, "")).unwrap();
    let line = one_run(&s).diverged.expect("cannot start").to_string();
    assert!(
        line.contains("at tick 0") && line.contains("cannot start") && line.contains("no-such-controller"),
        "{line}"
    );
    // Settings that cannot be used: one line at their field.
    let e = scenario(&registry, "[controller]\nkind = \"process\"").expect_err("no command").to_string();
    assert!(e.contains("controller.settings") && e.contains("needs its command"), "{e}");
    let e = scenario(&registry, &outside(&[], 30.0, "")).expect_err("empty").to_string();
    assert!(e.contains("controller.settings.command") && e.contains("names no program"), "{e}");
    let e = scenario(&registry, &outside(&["python3"], -1.0, "")).expect_err("timeout").to_string();
    assert!(e.contains("controller.settings.timeout"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
