//! Scenario files: the shipped ones load, bad ones get one line naming the
//! file and the field, and divergence stops a run with the time and the
//! channel.

use quadcog_harness::BuildPlant;
use std::path::{Path, PathBuf};

use quadcog_harness::{Run, RunError};
use quadcog_plant::BodyState;
use quadcog_scenario::ScenarioError;
use quadcog_scenario::{fixtures_dir, shipped_names};

fn shipped_text(name: &str) -> String {
    std::fs::read_to_string(fixtures_dir().join("scenarios").join(format!("{name}.toml"))).unwrap()
}

/// Parses `text` as if it were a shipped scenario file (so the vehicle path
/// resolves) and returns the error.
fn error_of(text: &str) -> ScenarioError {
    let origin: PathBuf = fixtures_dir().join("scenarios").join("edited.toml");
    let err = quadcog_models::from_toml_str(text, &origin).expect_err("must be rejected");
    let message = err.to_string();
    assert!(!message.contains('\n'), "not one line: {message}");
    assert!(message.contains("edited.toml") || message.contains("paper.toml"), "names no file: {message}");
    err
}

fn edited(from: &str, to: &str) -> String {
    let text = shipped_text("paper-payload-0.2kg");
    assert!(text.contains(from), "{from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn shipped_scenarios_load() {
    let names = shipped_names();
    assert_eq!(
        names,
        [
            "all-effects-lateral-0.2kg",
            "crazyflie-plus-payload",
            "crazyflie-x-figure-eight",
            "crazyflie-x-flip",
            "crazyflie-x-payload",
            "grasp-climb-release",
            "hover-no-payload",
            "lateral-payload-0.2kg",
            "motor-lag-doublets",
            "paper-circle-geometric",
            "paper-payload-0.1kg",
            "paper-payload-0.2kg",
            "release-during-doublet",
            "wind-gust-payload-0.2kg",
            "x4-minimum-jerk"
        ]
    );
    // The scenarios of the geometric controller fly paths
    // (docs/controllers.md), each through its vehicle's allocation.
    let (paths, names): (Vec<String>, Vec<String>) =
        names.into_iter().partition(|n| quadcog_models::resolve(n).unwrap().schedule().path.is_some());
    assert_eq!(
        paths,
        ["crazyflie-x-figure-eight", "crazyflie-x-flip", "paper-circle-geometric", "x4-minimum-jerk"]
    );
    for name in &paths {
        let s = quadcog_models::resolve(name).unwrap();
        assert_eq!(s.law().name(), quadcog_controller::GEOMETRIC_NAME, "{name}");
        assert_eq!(s.mixer().kind(), quadcog_controller::MixerKind::Vehicle, "{name}");
    }
    // The scenarios in wind fly references of their own.
    let (windy, still): (Vec<String>, Vec<String>) =
        names.into_iter().partition(|n| !quadcog_models::resolve(n).unwrap().wind().is_still());
    assert_eq!(windy, ["all-effects-lateral-0.2kg", "wind-gust-payload-0.2kg"]);
    let effects = |n: &str| quadcog_models::resolve(n).unwrap().effects();
    assert_eq!(effects(&windy[0]), ["motor lag", "rotor drag", "body drag", "wind"]);
    assert_eq!(effects(&windy[1]), ["rotor drag", "body drag", "wind"]);
    // The second vehicle (docs/interop.md), as a "+" and as the "x" it
    // flies as, flies references scaled to it.
    let (second, still): (Vec<String>, Vec<String>) = still
        .into_iter()
        .partition(|n| quadcog_models::resolve(n).unwrap().vehicle().name().starts_with("crazyflie2"));
    assert_eq!(second, ["crazyflie-plus-payload", "crazyflie-x-payload"]);
    for name in &second {
        let crazyflie = quadcog_models::resolve(name).unwrap();
        assert_eq!((crazyflie.ticks(), crazyflie.schedule().at(1000).z), (10_000, 0.5));
    }
    for name in still {
        let s = quadcog_models::resolve(&name).unwrap();
        assert_eq!(s.ticks(), 20_000);
        assert_eq!(s.schedule().at(999).z, 0.0);
        assert_eq!(s.schedule().at(1000).z, 1.0);
        assert_eq!(
            *s.schedule(),
            quadcog_controller::ReferenceSchedule::paper(),
            "{name}: references of section 5"
        );
    }
}

#[test]
fn field_paths_in_errors() {
    let cases = [
        (edited("duration = 20.0", "duration = -1.0"), "duration"),
        (edited("duration = 20.0", "duration = 20.0\nspeed = 3"), "speed"),
        (edited("start = 3.0", "start = 3.0005"), "reference.phi[0].start"),
        (
            edited("width = 1.0, amplitude = 0.1 }]\ntheta", "width = 0.0, amplitude = 0.1 }]\ntheta"),
            "reference.phi[0].width",
        ),
        (edited("mass = 0.2", "mass = nan"), "payload.mass"),
        (edited("position = [0.02, 0.0, -0.15]", "position = [0.02, inf, -0.15]"), "payload.position[1]"),
        (edited("kind = \"step\"", "kind = \"ramp\""), "reference.z[0].kind"),
        (edited("[payload]", "[limits]\nmax_tilt = 0.0\n\n[payload]"), "limits.max_tilt"),
        (
            edited("[payload]", "[integration]\nwelded = { engine_dt = 1e-4, substeps = 0 }\n\n[payload]"),
            "integration.welded.substeps",
        ),
        (
            edited(
                "[payload]",
                "[integration]\nwelded = { engine_dt = 1e-4, substeps = 1, gravity = 9 }\n\n[payload]",
            ),
            "integration.welded.gravity",
        ),
        (
            edited(
                "[payload]",
                "[integration]\nwelded = { engine_dt = \"fast\", substeps = 1 }\n\n[payload]",
            ),
            "integration.welded.engine_dt",
        ),
        (edited("[payload]", "[integration]\nmujoco = { dt = 1e-4 }\n\n[payload]"), "integration.mujoco"),
        (
            edited(
                "[payload]",
                "[gains]\naltitude = { kp = 3, ki = 0.45, kd = nan }\nroll = { kp = 0.5, ki = 0.075, kd = 0.1 }\npitch = { kp = 0.5, ki = 0.075, kd = 0.1 }\nyaw = { kp = 5, ki = 0.75, kd = 1 }\n\n[payload]",
            ),
            "gains.altitude.kd",
        ),
        (edited("[payload]", "[controller]\nnominal_mass = -1.0\n\n[payload]"), "controller.nominal_mass"),
        (
            edited("[payload]", "[controller]\nnominal_mass = \"known\"\n\n[payload]"),
            "controller.nominal_mass",
        ),
        (edited("[payload]", "[controller]\nnominal_mass = true\n\n[payload]"), "controller.nominal_mass"),
    ];
    for (text, field) in cases {
        let err = error_of(&text);
        assert_eq!(err.field(), Some(field), "{err}");
    }
}

/// The controller's nominal mass: the payload-free mass by default, the
/// mass with the payload for `"true"` (and it follows a swapped payload), or
/// a number of kg.
#[test]
fn the_controller_nominal_mass_is_a_scenario_option() {
    let with = |value: &str| {
        let text = edited("[payload]", &format!("[controller]\nnominal_mass = {value}\n\n[payload]"));
        quadcog_models::from_toml_str(&text, &fixtures_dir().join("scenarios").join("edited.toml")).unwrap()
    };
    let shipped = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    let nominal = shipped.vehicle().nominal_mass_properties().mass;
    let true_mass = shipped.vehicle().mass_properties().mass;
    assert!(true_mass > nominal, "the payload adds mass");
    assert_eq!(shipped.controller().nominal_mass(), nominal);
    assert_eq!(with("\"nominal\"").controller().nominal_mass(), nominal);
    let known = with("\"true\"");
    assert_eq!(known.controller().nominal_mass(), true_mass);
    assert_eq!(known.with_payload(None).controller().nominal_mass(), nominal, "follows the payload");
    assert_eq!(with("2").controller().nominal_mass(), 2.0);
    assert_eq!(with("1.75").with_payload(None).controller().nominal_mass(), 1.75, "a number stays");
    let counterfactual = shipped.with_nominal_mass(quadcog_scenario::NominalMass::True).unwrap();
    assert_eq!(counterfactual.controller().nominal_mass(), true_mass);
}

/// Values no real vehicle of this kind has are refused, naming the field
/// and how to acknowledge them; an acknowledgement with a reason lets them
/// through, and one that names no bounded field or gives no reason is an
/// error itself.
#[test]
fn implausible_values_are_refused_unless_the_file_says_why() {
    let origin = fixtures_dir().join("scenarios").join("edited.toml");
    let cases = [
        (edited("position = [0.02, 0.0, -0.15]", "position = [1e9, 0.0, 0.0]"), "payload.position"),
        (edited("mass = 0.2", "mass = 2.5"), "payload.mass"),
        (edited("duration = 20.0", "duration = 20.0\nts = 1e-6"), "ts"),
        (
            edited(
                "[payload]",
                "[gains]\naltitude = { kp = 3, ki = 0.45, kd = 0.6 }\nroll = { kp = 0.5, ki = -0.075, kd = 0.1 }\npitch = { kp = 0.5, ki = 0.075, kd = 0.1 }\nyaw = { kp = 5, ki = 0.75, kd = 1 }\n\n[payload]",
            ),
            "gains.roll.ki",
        ),
        (
            edited("[payload]", "[integration.equations]\nrk4_steps = 100000\n\n[payload]"),
            "integration.equations.rk4_steps",
        ),
        (
            edited("[payload]", "[integration]\ncompound = { engine_dt = 1e-12, substeps = 4 }\n\n[payload]"),
            "integration.compound.engine_dt",
        ),
        (
            edited("[payload]", "[integration]\nwelded = { engine_dt = 1e-4, substeps = 1000 }\n\n[payload]"),
            "integration.welded.substeps",
        ),
    ];
    for (text, field) in cases {
        let err = error_of(&text);
        assert_eq!(err.field(), Some(field), "{err}");
        assert!(err.to_string().contains("[implausible]"), "{err}");
        let acknowledged = format!("{text}\n[implausible]\n{field:?} = \"tested on purpose\"\n");
        // TOML tables may come in any order: the acknowledgement goes last.
        quadcog_models::from_toml_str(&acknowledged, &origin).unwrap_or_else(|e| panic!("{field}: {e}"));
    }
    // An acknowledged 1e308 kg payload is still no rigid body: with it
    // aboard the composite's inertia rounds away (the equation model used
    // to panic on it).
    let absurd = edited("mass = 0.2", "mass = 1e308");
    assert_eq!(error_of(&absurd).field(), Some("payload.mass"));
    let acknowledged = format!("{absurd}\n[implausible]\n\"payload.mass\" = \"tested on purpose\"\n");
    let err = error_of(&acknowledged);
    assert_eq!(err.field(), Some("payload"), "{err}");
    assert!(err.to_string().contains("its inertia about the CoG is not"), "{err}");
    let typo = format!("{}\n[implausible]\n\"gains.rol.kd\" = \"x\"\n", shipped_text("paper-payload-0.2kg"));
    assert_eq!(error_of(&typo).field(), Some("implausible.gains.rol.kd"));
    let blank = format!("{}\n[implausible]\n\"ts\" = \" \"\n", shipped_text("paper-payload-0.2kg"));
    assert_eq!(error_of(&blank).field(), Some("implausible.ts"));
}

/// The reference, the nominal mass and the duration, each plausible:
/// before, an altitude step of 1e308 m, a 100 rad roll doublet,
/// `nominal_mass = 5000` for a 1.8 kg vehicle and a duration of 1e-300 s
/// (no tick flown, and the verdict said PASS) were all flown. Each is one
/// line naming the field; the first three fly when the file says why (one
/// key for the reference, as for events), the duration never. A segment
/// after the run's end is allowed: a scenario shortened by its duration
/// alone keeps its later references.
#[test]
fn the_reference_the_nominal_mass_and_the_duration_are_plausible() {
    let origin = fixtures_dir().join("scenarios").join("edited.toml");
    let cases = [
        (
            edited("start = 1.0, amplitude = 1.0", "start = 1.0, amplitude = 1e308"),
            "reference.z[0].amplitude",
            "reference",
        ),
        (
            edited(
                "start = 3.0, width = 1.0, amplitude = 0.1",
                "start = 3.0, width = 1.0, amplitude = 100.0",
            ),
            "reference.phi[0].amplitude",
            "reference",
        ),
        (
            edited("[payload]", "[controller]\nnominal_mass = 5000.0\n\n[payload]"),
            "controller.nominal_mass",
            "controller.nominal_mass",
        ),
    ];
    for (text, field, key) in cases {
        let err = error_of(&text);
        assert_eq!(err.field(), Some(field), "{err}");
        assert!(err.to_string().contains("[implausible]"), "{err}");
        let acknowledged = format!("{text}\n[implausible]\n{key:?} = \"tested on purpose\"\n");
        quadcog_models::from_toml_str(&acknowledged, &origin).unwrap_or_else(|e| panic!("{field}: {e}"));
    }
    // A flip through pi is plausible (fixtures/tumbling command 3.5 rad),
    // and so is a nominal mass a few times off on purpose.
    for text in [
        edited("start = 3.0, width = 1.0, amplitude = 0.1", "start = 3.0, width = 1.0, amplitude = 3.5"),
        edited("duration = 20.0", "duration = 2.0"),
        edited("[payload]", "[controller]\nnominal_mass = 5.0\n\n[payload]"),
    ] {
        quadcog_models::from_toml_str(&text, &origin).unwrap_or_else(|e| panic!("{e}"));
    }
    let err = error_of(&edited("duration = 20.0", "duration = 1e-300"));
    assert_eq!(err.field(), Some("duration"), "{err}");
    assert!(err.to_string().contains("less than one controller period"), "{err}");
}

/// Payload events: on the tick grid, in order, within the run, a grasp only
/// with no payload aboard and a release only with one; each mistake a
/// one-line error naming the event.
#[test]
fn payload_events_are_validated() {
    let release = |at: &str| format!("[[event]]\nkind = \"release\"\nat = {at}\n\n[payload]");
    let grasp = |at: &str| {
        format!(
            "[[event]]\nkind = \"grasp\"\nat = {at}\nmass = 0.1\nposition = [0.0, 0.0, -0.1]\n\n[payload]"
        )
    };
    let cases = [
        (edited("[payload]", &grasp("2.0")), "event[0]"),
        (
            edited(
                "[payload]",
                &format!("{}\n{}", release("2.0").replace("\n\n[payload]", "\n"), release("3.0")),
            ),
            "event[1]",
        ),
        (
            edited(
                "[payload]",
                &format!("{}\n{}", release("5.0").replace("\n\n[payload]", "\n"), grasp("4.0")),
            ),
            "event[1].at",
        ),
        (edited("[payload]", &release("2.0005")), "event[0].at"),
        (edited("[payload]", &release("25.0")), "event[0].at"),
        (edited("[payload]", "[[event]]\nkind = \"drop\"\nat = 2.0\n\n[payload]"), "event[0]"),
    ];
    for (text, field) in cases {
        let err = error_of(&text);
        assert!(err.field().is_some_and(|f| f.starts_with(field)), "{field}: {err}");
    }
    let s = quadcog_models::resolve("grasp-climb-release").unwrap();
    assert_eq!(s.events().len(), 2);
    assert_eq!((s.events()[0].tick, s.events()[1].tick), (1500, 9000));
    assert_eq!(s.payloads_aboard().len(), 1);
    assert!(s.payload().is_none(), "nothing aboard at the start");
    // The controller is not told unless the scenario says so; told, it
    // compensates the mass aboard after each event.
    let nominal = s.vehicle().nominal_mass_properties().mass;
    assert_eq!((s.controller_mass_after(0), s.controller_mass_after(1)), (nominal, nominal));
    let told = s.with_nominal_mass(quadcog_scenario::NominalMass::True).unwrap();
    assert_eq!(told.controller_mass_after(0), nominal + 0.15);
    assert_eq!(told.controller_mass_after(1), nominal);
}

#[test]
fn a_bad_vehicle_file_is_named() {
    let dir = std::env::temp_dir().join(format!("quadcog-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let vehicle = dir.join("vehicle.toml");
    let paper = std::fs::read_to_string(fixtures_dir().join("vehicles/paper.toml")).unwrap();
    std::fs::write(&vehicle, paper.replacen("wall = 0.001", "wall = 0.009", 1)).unwrap();
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        shipped_text("hover-no-payload").replace("../vehicles/paper.toml", "vehicle.toml"),
    )
    .unwrap();
    let err = quadcog_models::load(&scenario).unwrap_err();
    assert_eq!(err.field(), Some("part[1].shape.wall"));
    assert!(err.to_string().starts_with(&vehicle.display().to_string()), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unknown_scenario_lists_the_shipped_ones() {
    let err = quadcog_models::resolve("paper-payload-9kg").unwrap_err().to_string();
    assert!(err.contains("paper-payload-0.2kg") && err.contains("hover-no-payload"), "{err}");
    let err = quadcog_models::load(Path::new("/nonexistent.toml")).unwrap_err().to_string();
    assert!(err.starts_with("/nonexistent.toml: cannot read"), "{err}");
}

#[test]
fn divergence_names_the_time_and_the_channel() {
    // Wild gains make the attitude loop unstable: caught as a tilt.
    let text = edited(
        "[payload]",
        "[gains]\naltitude = { kp = 3, ki = 0.45, kd = 0.6 }\nroll = { kp = 0.5, ki = 0.075, kd = -0.5 }\npitch = { kp = 0.5, ki = 0.075, kd = -0.5 }\nyaw = { kp = 5, ki = 0.75, kd = 1 }\n\n[implausible]\n\"gains.roll.kd\" = \"unstable on purpose\"\n\"gains.pitch.kd\" = \"unstable on purpose\"\n\n[payload]",
    );
    let wild = quadcog_models::from_toml_str(&text, &fixtures_dir().join("scenarios/wild.toml")).unwrap();
    let err = Run::record(
        wild.build(quadcog_models::EQUATIONS).as_mut(),
        &wild,
        &BodyState::at_rest_level(),
        &mut |_| {},
    )
    .completed()
    .unwrap_err();
    let RunError::Diverged { channel, time, .. } = &err else { panic!("{err}: not a divergence") };
    assert!(["phi", "theta", "norm(w_GB)"].contains(channel), "{err}");
    assert!(*time > 0.0 && *time < 20.0, "{err}");
    let message = err.to_string();
    assert!(message.contains("at t = ") && message.contains("limits.max_tilt"), "{message}");
}

/// Parsing a scenario does no I/O: a file naming a vehicle that does not
/// exist parses, says where it will look, and fails only when resolved,
/// naming the vehicle file; `with_vehicle` completes it without I/O.
#[test]
fn scenario_parsing_is_pure_and_the_vehicle_is_a_separate_step() {
    let text = edited("../vehicles/paper.toml", "../vehicles/nothere.toml");
    let origin = fixtures_dir().join("scenarios").join("edited.toml");
    let parsed = quadcog_models::parse(&text, &origin).unwrap();
    assert!(parsed.vehicle_path().ends_with("vehicles/nothere.toml"), "{}", parsed.vehicle_path().display());
    let err = parsed.clone().resolve().unwrap_err().to_string();
    assert!(err.contains("nothere.toml") && err.contains("cannot read"), "{err}");
    let scenario = parsed.with_vehicle(&quadcog_vehicle::Vehicle::paper()).unwrap();
    assert_eq!(scenario.payload().map(|p| p.mass()), Some(0.2));
    assert_eq!(
        scenario.vehicle().nominal_mass_properties().mass,
        quadcog_vehicle::Vehicle::paper().mass_properties().mass
    );
}

/// The first excitation: a payload aboard from t = 0 excites at once;
/// without one, the first reference change (the altitude step at 1 s).
#[test]
fn the_first_excitation_is_the_payload_or_the_first_reference_change() {
    assert_eq!(quadcog_models::resolve("paper-payload-0.2kg").unwrap().first_excitation_tick(), 0);
    assert_eq!(quadcog_models::resolve("hover-no-payload").unwrap().first_excitation_tick(), 1000);
    // grasp-climb-release starts empty: its first excitation is the earlier
    // of its first reference change and its first grasp.
    let s = quadcog_models::resolve("grasp-climb-release").unwrap();
    let first_event = s.events().first().map(|e| e.tick).unwrap();
    assert!(s.first_excitation_tick() <= first_event);
}

fn windy(from: &str, to: &str) -> String {
    let text = shipped_text("wind-gust-payload-0.2kg");
    assert!(text.contains(from), "{from:?}");
    text.replacen(from, to, 1)
}

/// `[wind]`: finite velocities, gusts on the tick grid with a positive
/// width, at most 30 m/s summed unless the file says why, and only on a
/// vehicle with drag; each a one-line error naming the field.
#[test]
fn the_wind_is_validated() {
    let cases = [
        (windy("velocity = [2.0, 0.0, 0.0]", "velocity = [2.0, nan, 0.0]"), "wind.velocity"),
        (windy("start = 4.0, width = 2.0", "start = 4.0005, width = 2.0"), "wind.gusts[0].start"),
        (windy("start = 4.0, width = 2.0", "start = 4.0, width = 0.0"), "wind.gusts[0].width"),
        (windy("start = 6.5, width = 1.0", "start = 6.5, width = -1.0"), "wind.gusts[1].width"),
        (windy("velocity = [0.0, 0.0, -2.0]", "velocity = [0.0, 0.0, inf]"), "wind.gusts[1].velocity"),
        (windy("velocity = [2.0, 0.0, 0.0]", "velocity = [0.0, 29.0, 0.0]"), "wind"),
        (windy("velocity = [2.0, 0.0, 0.0]", "speed = 3.0"), "wind"),
        (windy("paper-drag.toml", "paper.toml"), "wind"),
    ];
    for (text, field) in cases {
        let origin: PathBuf = fixtures_dir().join("scenarios").join("edited.toml");
        let err = quadcog_models::from_toml_str(&text, &origin).expect_err("must be rejected");
        let message = err.to_string();
        assert!(!message.contains('\n'), "not one line: {message}");
        assert!(err.field().is_some_and(|f| f.starts_with(field)), "{field}: {message}");
    }
    // The 29 m/s breeze plus the 3 m/s gust is 32 m/s: meant, it says why.
    let strong = windy("velocity = [2.0, 0.0, 0.0]", "velocity = [0.0, 29.0, 0.0]");
    let meant = format!("{strong}\n[implausible]\n\"wind\" = \"a storm, on purpose\"\n");
    let origin: PathBuf = fixtures_dir().join("scenarios").join("edited.toml");
    assert!(quadcog_models::from_toml_str(&meant, &origin).is_ok());
    // The wind on the tick grid, held: the steady breeze, then the gusts.
    let s = quadcog_models::resolve("wind-gust-payload-0.2kg").unwrap();
    let w = s.wind();
    assert_eq!(w.at(3999), nalgebra::Vector3::new(2.0, 0.0, 0.0));
    assert_eq!(w.at(4000), nalgebra::Vector3::new(2.0, 3.0, 0.0));
    assert_eq!(w.at(6000), nalgebra::Vector3::new(2.0, 0.0, 0.0));
    assert_eq!(w.at(6500), nalgebra::Vector3::new(2.0, 0.0, -2.0));
    assert_eq!(s.first_excitation_tick(), 0, "a steady wind excites at once");
}

/// A scenario's name becomes part of the output files' names: a name that
/// could leave `--out` (a separator, `..`), hide a file, or overflow a
/// file name is refused naming the field; the message does not repeat a
/// long name. Before, `name = "x/../../../pwned"` wrote `pwned.csv`
/// three directories above `--out`.
#[test]
fn a_name_that_could_leave_the_output_folder_is_refused() {
    let named = |name: &str| edited("name = \"paper-payload-0.2kg\"", &format!("name = {name:?}"));
    for (name, words) in [
        ("x/../../../pwned", "holds '/'"),
        ("..", "begins with '.'"),
        (".hidden", "begins with '.'"),
        ("a\\b", "holds '\\\\'"),
        ("a b", "holds ' '"),
        ("caf\u{e9}", "holds '\u{e9}'"),
    ] {
        let err = error_of(&named(name));
        assert_eq!(err.field(), Some("name"), "{name}: {err}");
        assert!(err.to_string().contains(words), "{name}: {err}");
    }
    let long = "x".repeat(quadcog_scenario::MAX_NAME_LEN + 1);
    let err = error_of(&named(&long)).to_string();
    assert!(err.contains("more than 100") && !err.contains(&long), "{err}");
    // What the shipped and drawn scenarios are called stays accepted.
    let origin = fixtures_dir().join("scenarios").join("ok.toml");
    assert!(quadcog_models::from_toml_str(&named("seed-2027-case_153.v2"), &origin).is_ok());
}

/// A payload change at the run's last tick and a gust that starts at it or
/// later act on nothing flown: refused, naming the event or the gust,
/// unless `[implausible]` says why (one key for each list: `events`,
/// `wind`); a change or a gust one period earlier is flown.
#[test]
fn a_change_or_a_gust_at_the_end_of_the_run_is_implausible() {
    let text = |name: &str, from: &str, to: &str| {
        let text = shipped_text(name);
        assert!(text.contains(from), "{from:?}");
        text.replacen(from, to, 1)
    };
    let origin: PathBuf = fixtures_dir().join("scenarios").join("edited.toml");
    let load = |t: &str| quadcog_models::from_toml_str(t, &origin);
    // grasp-climb-release: 20 s, its release at 9 s.
    let release_at_end = text("grasp-climb-release", "at = 9.0", "at = 20.0");
    let err = error_of(&release_at_end);
    assert_eq!(err.field(), Some("event[1].at"), "{err}");
    assert!(err.to_string().contains("[implausible] \"events\""), "{err}");
    assert!(load(&format!("{release_at_end}\n[implausible]\n\"events\" = \"on purpose\"\n")).is_ok());
    assert!(load(&text("grasp-climb-release", "at = 9.0", "at = 19.999")).is_ok(), "a period before the end");
    // wind-gust-payload-0.2kg: 12 s, its second gust from 6.5 s.
    for late in ["12.0", "13.0"] {
        let gust_late = text("wind-gust-payload-0.2kg", "start = 6.5", &format!("start = {late}"));
        let err = error_of(&gust_late);
        assert_eq!(err.field(), Some("wind.gusts[1].start"), "{err}");
        assert!(err.to_string().contains("not before the end of the run (12 s)"), "{err}");
        assert!(load(&format!("{gust_late}\n[implausible]\n\"wind\" = \"on purpose\"\n")).is_ok());
    }
    assert!(load(&text("wind-gust-payload-0.2kg", "start = 6.5", "start = 11.999")).is_ok());
}

/// What docs/controllers.md and the scenario file say of `crazyflie-x-flip`:
/// held at 2 m when the turn starts, it rolls through pi, no motor reaches
/// a voltage limit, it falls to between 0 and 0.5 m and climbs back above
/// 1.5 m by the end.
#[test]
fn the_flip_rolls_through_pi_with_every_motor_free_and_climbs_back() {
    let s = quadcog_models::resolve("crazyflie-x-flip").unwrap();
    let mut plant = s.build(quadcog_models::EQUATIONS);
    let t = Run::record(plant.as_mut(), &s, &BodyState::at_rest_level(), &mut |_| {}).completed().unwrap();
    let start = 6000;
    // The hold at 2 m settles to within this before the turn (the position
    // loop at 1 rad/s has had 6 s).
    const HELD_M: f64 = 0.05;
    assert!((t.samples[start].z - 2.0).abs() < HELD_M, "held at {} m", t.samples[start].z);
    let most_roll = t.samples.iter().map(|x| x.phi.abs()).fold(0.0, f64::max);
    assert!(most_roll > 3.0, "it rolls through pi: |phi| reaches only {most_roll}");
    let free = quadcog_controller::Clamp::Free;
    assert!(t.commands.iter().all(|c| c.clamps == [free; 4]), "a motor reached a voltage limit");
    let lowest = t.samples[start..].iter().map(|x| x.z).fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.0 && lowest < 0.5, "it falls to {lowest} m");
    assert!(
        t.samples.last().unwrap().z > 1.5,
        "it climbs back: {} m at the end",
        t.samples.last().unwrap().z
    );
}
