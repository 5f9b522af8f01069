//! MJCF in: every exported vehicle reads back to the same numbers, a file
//! written as published models are (classes, geom-derived inertia, sites,
//! gears) imports with its numbers, MJCF's frame conventions give one
//! tensor however a turn is written, what cannot be carried is one line,
//! and the exporters' generated names never clash with a part's.
//! (scripts/mujoco_check.py compiles the same files in MuJoCo and compares
//! its compiled numbers with these.)

use std::path::Path;

use quadcog_interop::{Inspection, exported_rotor_links, from_urdf, inspect, read_mjcf, to_mjcf, to_urdf};
use quadcog_vehicle::{InertiaTensorSpec, PartSpec, Vehicle, VehicleSpec};

fn fixtures() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

fn read(path: &str) -> String {
    std::fs::read_to_string(fixtures().join(path)).expect("shipped")
}

fn import(text: &str) -> VehicleSpec {
    read_mjcf(text, "test.xml", None).expect("reads").to_spec("test.xml", None).expect("a vehicle")
}

/// The inspection's numbers, the strings a format cannot carry dropped:
/// a part's role (motor, propeller) and where its inertia came from.
fn numbers(report: &Inspection) -> Inspection {
    let mut out = report.clone();
    for p in &mut out.parts {
        p.role = "";
        p.inertia_from = "";
    }
    out
}

/// A vehicle written for this test: parts with full inertia tensors,
/// turned, a payload, and the all-effects vehicle's motor lag and air.
fn full_inertia_vehicle() -> Vehicle {
    let mut spec =
        Vehicle::load(fixtures().join("vehicles/paper-all-effects.toml")).expect("shipped").spec().clone();
    spec.name = "full-inertias".into();
    spec.parts.push(PartSpec {
        name: "camera".into(),
        mass: 0.07,
        position: [0.11, -0.03, -0.05],
        shape: None,
        inertia: None,
        inertia_tensor: Some(InertiaTensorSpec {
            ixx: 3e-5,
            iyy: 4e-5,
            izz: 5e-5,
            ixy: 2e-6,
            ixz: -1e-6,
            iyz: 5e-7,
        }),
        orientation: Some([0.3, -0.2, 1.1]),
        non_physical_inertia: None,
    });
    Vehicle::from_spec(&spec, Path::new("<full inertias>")).expect("valid")
}

#[test]
fn every_exported_vehicle_imports_back_to_the_same_numbers() {
    let mut vehicles = quadcog_testkit::shipped_and_varied_vehicles();
    vehicles.push(full_inertia_vehicle());
    for vehicle in &vehicles {
        let what = vehicle.name();
        let mjcf = to_mjcf(vehicle, what);
        let spec = import(&mjcf);
        let back = Vehicle::from_spec(&spec, Path::new(what)).expect("valid");
        // Bit for bit: export writes each number's shortest exact decimal,
        // import reads it, and the parts come back in the same order.
        assert_eq!(numbers(&inspect(&back)), numbers(&inspect(vehicle)), "{what}");
        assert_eq!(back.actuator(), vehicle.actuator(), "{what}");
        assert_eq!(back.motor_time_constant(), vehicle.motor_time_constant(), "{what}");
        assert_eq!(back.aero(), vehicle.aero(), "{what}");
        for (part, original) in back.spec().parts.iter().zip(vehicle.parts()) {
            let kept = quadcog_interop_reason(vehicle, &original.name);
            assert_eq!(part.non_physical_inertia, kept, "{what}: part {}", part.name);
        }
    }
}

fn quadcog_interop_reason(vehicle: &Vehicle, name: &str) -> Option<String> {
    let report = inspect(vehicle);
    let part = report.parts.iter().find(|p| p.name == name).expect("a part");
    if part.physical {
        return None;
    }
    let spec = vehicle.spec();
    let rotor_parts = spec.rotors.iter().flat_map(|r| [&r.motor, &r.propeller]).flatten();
    spec.parts.iter().chain(rotor_parts).find(|p| p.name == name).and_then(|p| p.non_physical_inertia.clone())
}

/// MuJoCo 4.0.1's compiled body inertia of a lone geom of density 1000
/// (printed by `mujoco.MjModel.from_xml_string`, recorded here): a
/// capsule of radius 0.1 and half-length 0.3, and a cylinder of the same.
const MUJOCO_CAPSULE: (f64, [f64; 3]) =
    (23.038346126325152, [1.1006046263076243, 1.1006046263076243, 0.11100294042683936]);
const MUJOCO_CYLINDER: (f64, [f64; 3]) =
    (18.84955592153876, [0.6126105674500096, 0.6126105674500096, 0.0942477796076938]);
const MUJOCO_ELLIPSOID: (f64, [f64; 3]) =
    (25.132741228718345, [0.653451271946677, 0.5026548245743669, 0.25132741228718347]);
/// The geom-derived numbers against MuJoCo's, relative: the same closed
/// forms summed in another order, a few ulps.
const GEOM_RELATIVE: f64 = 1e-14;
/// A closed form of numbers of order 0.1 to 1 evaluated in another order,
/// or one turn written another way, in absolute terms: a few ulps of
/// entries below 1 (kg m^2, kg).
const ULPS: f64 = 1e-16;
/// The same for the small inertias of the published file's parts (1e-5
/// to 1e-4 kg m^2): a few of their ulps.
const SMALL_ULPS: f64 = 1e-18;
/// The published file's total mass, a sum of nine masses below 1 kg.
const MASS_ULPS: f64 = 1e-15;
/// Two orders of the same Euler angles turn the box's tensor differently:
/// its moments are about 3e-2 kg m^2, and a different order moves them by
/// far more than this, and by far more than rounding.
const ANOTHER_ORDER: f64 = 1e-4;

fn lone_geom(geom: &str) -> String {
    format!(
        "<mujoco><worldbody><body><freejoint/><geom {geom}/>{sites}</body></worldbody><actuator>{motors}</actuator></mujoco>",
        sites = (1..=4)
            .map(|i| format!(
                "<site name=\"s{i}\" pos=\"{} {} 0\"/>",
                [1, 0, -1, 0][i - 1],
                [0, -1, 0, 1][i - 1]
            ))
            .collect::<String>(),
        motors = (1..=4)
            .map(|i| format!(
                "<motor site=\"s{i}\" gear=\"0 0 1 0 0 {}\" ctrlrange=\"0 10\"/>",
                [-0.01, 0.01][i % 2]
            ))
            .collect::<String>()
    )
}

#[test]
fn geom_derived_inertia_is_mujocos() {
    for (geom, (mass, moments)) in [
        ("type=\"capsule\" size=\"0.1 0.3\"", MUJOCO_CAPSULE),
        ("type=\"capsule\" fromto=\"0 0 -0.3 0 0 0.3\" size=\"0.1\"", MUJOCO_CAPSULE),
        ("type=\"cylinder\" size=\"0.1 0.3\"", MUJOCO_CYLINDER),
        ("type=\"ellipsoid\" size=\"0.1 0.2 0.3\"", MUJOCO_ELLIPSOID),
    ] {
        let spec = import(&lone_geom(geom));
        let part = &spec.parts[0];
        assert!((part.mass - mass).abs() <= GEOM_RELATIVE * mass, "{geom}: mass {}", part.mass);
        let t = part.inertia_tensor.expect("a tensor");
        for (got, want) in [t.ixx, t.iyy, t.izz].iter().zip(moments) {
            assert!((got - want).abs() <= GEOM_RELATIVE * want, "{geom}: {got} vs {want}");
        }
    }
    // A geom with mass given takes it, not its density's.
    let spec = import(&lone_geom("type=\"box\" size=\"0.1 0.2 0.3\" mass=\"2\""));
    let t = spec.parts[0].inertia_tensor.expect("a tensor");
    assert_eq!(spec.parts[0].mass, 2.0);
    assert!((t.ixx - 2.0 * (0.04 + 0.09) / 3.0).abs() <= ULPS);
}

/// One turn written five ways, and the extrinsic-intrinsic mirror of
/// `eulerseq`: the box's tensor in {B} is the same to rounding.
#[test]
fn every_way_of_writing_a_turn_gives_one_tensor() {
    // 90 degrees about z, then 30 about the turned x: x' = y, so the box's
    // long side (z) tilts about y of {B}.
    let ways = [
        "euler=\"0 0 90\"",
        "axisangle=\"0 0 1 90\"",
        "quat=\"0.7071067811865476 0 0 0.7071067811865476\"",
        "xyaxes=\"0 1 0 -1 0 0\"",
    ];
    let tensor = |turn: &str, compiler: &str| {
        let text = lone_geom(&format!("type=\"box\" size=\"0.1 0.2 0.3\" mass=\"1\" {turn}"))
            .replace("<mujoco>", &format!("<mujoco><compiler {compiler}/>"));
        import(&text).parts[0].inertia_tensor.expect("a tensor").matrix()
    };
    let reference = tensor(ways[0], "angle=\"degree\"");
    for way in ways {
        let t = tensor(way, "angle=\"degree\"");
        assert!((t - reference).amax() <= ULPS, "{way}: {t} vs {reference}");
    }
    // 90 degrees about z turns the box's x into y.
    assert!((reference[(0, 0)] - (0.01 + 0.09) / 3.0).abs() <= ULPS);
    assert_eq!(tensor("euler=\"0 0 1.5707963267948966\"", "angle=\"radian\""), reference);
    // Intrinsic z-y-x by (a, b, c) is extrinsic X-Y-Z by (c, b, a).
    let intrinsic = tensor("euler=\"20 -35 50\"", "eulerseq=\"zyx\"");
    let extrinsic = tensor("euler=\"50 -35 20\"", "eulerseq=\"XYZ\"");
    assert!((intrinsic - extrinsic).amax() <= ULPS);
    assert!(
        (intrinsic - tensor("euler=\"20 -35 50\"", "eulerseq=\"xyz\"")).amax() > ANOTHER_ORDER,
        "the order matters"
    );
    // Huge components are a direction like any other (issue 43: the norm
    // of "1e200 0 0 1e200" overflowed, and the turn read as none).
    for (huge, plain) in [
        ("quat=\"1e200 0 0 1e200\"", ways[2]),
        ("axisangle=\"0 0 1e200 90\"", ways[1]),
        ("xyaxes=\"0 1e200 0 -1e200 0 0\"", ways[3]),
    ] {
        let t = tensor(huge, "angle=\"degree\"");
        assert!((t - tensor(plain, "angle=\"degree\"")).amax() <= ULPS, "{huge}: {t}");
    }
    assert!((tensor("zaxis=\"1e200 0 0\"", "") - tensor("zaxis=\"1 0 0\"", "")).amax() <= ULPS);
    // zaxis and fromto give the smallest turn taking z to the axis.
    let z = tensor("zaxis=\"1 0 0\"", "");
    assert!((z[(0, 0)] - (0.01 + 0.04) / 3.0).abs() <= ULPS, "{z}");
}

#[test]
fn a_published_mjcf_imports_with_its_classes_and_geoms() {
    let text = read("mjcf/x4-published.xml");
    let mjcf = read_mjcf(&text, "x4.xml", None).expect("reads");
    let spec = mjcf.to_spec("x4.xml", None).expect("a vehicle");
    let vehicle = Vehicle::from_spec(&spec, Path::new("x4")).expect("valid");
    // The collision geoms carry the mass; the visual meshes (class
    // `visual`: the class `x4`'s mass 0) carry none; the gimbal's inertial.
    let mass: f64 = [0.4, 0.25, 0.05, 0.05, 0.25, 0.25, 0.25, 0.25, 0.08].iter().sum();
    assert!((vehicle.mass_properties().mass - mass).abs() <= MASS_ULPS, "{}", vehicle.mass_properties().mass);
    let names: Vec<&str> = spec.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["core", "battery", "arm", "arm2", "rotor1", "rotor2", "rotor3", "rotor4", "gimbal"]);
    // The class `collision` makes `core` a box; the class `rotor` an ellipsoid.
    let core = spec.parts[0].inertia_tensor.expect("a tensor");
    assert!((core.ixx - 0.4 * (0.027f64.powi(2) + 0.02f64.powi(2)) / 3.0).abs() <= SMALL_ULPS);
    let rotor = spec.parts[4].inertia_tensor.expect("a tensor");
    assert!((rotor.izz - 0.25 * 2.0 * 0.13f64.powi(2) / 5.0).abs() <= SMALL_ULPS);
    // The motors: ctrlrange from the class, the gear's yaw as the reaction.
    let act = spec.actuator;
    assert_eq!((act.a, act.b, act.c, act.d, act.v_min, act.v_max), (1.0, 0.0, 0.0201, 0.0, 0.0, 13.0));
    let signs: Vec<f64> = spec.rotors.iter().map(|r| r.reaction_sign).collect();
    assert_eq!(signs, [-1.0, 1.0, -1.0, 1.0]);
    assert_eq!(spec.rotors[2].joint, [0.14, 0.18, 0.05]);
    assert!(spec.motor.is_none());
    for kind in ["3 sensors", "1 camera", "1 keyframe", "2 mesh geoms", "contacts", "fluid model", "scenery"]
    {
        assert!(mjcf.not_carried.iter().any(|l| l.contains(kind)), "{kind}: {:?}", mjcf.not_carried);
    }
    // --rotors reorders the sites.
    let order = ["thrust4", "thrust1", "thrust2", "thrust3"].map(String::from);
    let reordered = read_mjcf(&text, "x4.xml", Some(&order)).expect("reads");
    assert_eq!(reordered.rotors[0].site, "thrust4");
}

fn refused(text: &str) -> String {
    let message = match read_mjcf(text, "bad.xml", None) {
        Err(e) => e.to_string(),
        Ok(m) => m.to_spec("bad.xml", None).expect_err("refused").to_string(),
    };
    assert!(!message.contains('\n') && message.starts_with("bad.xml: "), "{message}");
    message
}

#[test]
fn what_cannot_be_carried_is_refused_in_one_line() {
    let published = read("mjcf/x4-published.xml");
    let edit = |from: &str, to: &str| {
        assert!(published.contains(from), "{from}");
        published.replacen(from, to, 1)
    };
    let cases = [
        (
            edit(
                "<geom name=\"shell\" class=\"visual\" mesh=\"shell\"/>",
                "<geom name=\"shell\" class=\"visual\" mesh=\"shell\" mass=\"0.1\"/>",
            ),
            "geom 'shell': is a mesh with mass and its body has no <inertial>",
        ),
        (
            edit(
                "gear=\"0 0 1 0 0 -.0201\"/>",
                "gear=\"0 0 1 0 0 -.0201\"/><motor site=\"thrust1\" gear=\"0 0 0 1 0 0\" ctrlrange=\"0 1\"/><motor site=\"thrust1\" gear=\"0 0 0 0 1 0\" ctrlrange=\"0 1\"/>",
            ),
            "site 'thrust1': carries 3 actuators",
        ),
        (
            edit("<motor class=\"x4\" name=\"thrust4\" site=\"thrust4\" gear=\"0 0 1 0 0 .0201\"/>", ""),
            "drives 3 rotors",
        ),
        (
            edit(
                "<site name=\"thrust2\" pos=\"-.14 .18 .05\"/>",
                "<site name=\"thrust2\" pos=\"-.14 .18 .05\" euler=\"10 0 0\"/>",
            ),
            "rotor 2 (site 'thrust2'): thrusts along",
        ),
        (edit("<motor ctrlrange=\"0 13\"/>", ""), "has no control range"),
        (edit("<freejoint/>", ""), "has no body with a free joint"),
        (
            edit("<worldbody>", "<include file=\"other.xml\"/><worldbody>"),
            "<include> in <mujoco>: is not read",
        ),
        // Anywhere else it was skipped without a word ("every convention
        // holds"); `check` of one in <worldbody> panicked.
        (
            edit("<worldbody>", "<worldbody><include file=\"other.xml\"/>"),
            "<include> in <worldbody>: is not read",
        ),
        (
            edit("<actuator>", "<actuator><include file=\"other.xml\"/>"),
            "<include> in <actuator>: is not read",
        ),
        (edit("<default>", "<default><include file=\"other.xml\"/>"), "<include> in <default>: is not read"),
        (
            edit("<motor class=\"x4\" name=\"thrust1\"", "<position class=\"x4\" name=\"thrust1\""),
            "is a <position>",
        ),
        (
            edit("class=\"rotor\" pos=\"-.14 -.18 .05\"", "class=\"rotr\" pos=\"-.14 -.18 .05\""),
            "default class 'rotr'",
        ),
        (
            edit("diaginertia=\"4e-5 3e-5 2e-5\"", "fullinertia=\"4e-5 3e-5 2e-5 0 0 0\""),
            "fullinertia and an orientation",
        ),
        (
            edit("diaginertia=\"4e-5 3e-5 2e-5\"", "diaginertia=\"4e-5 3e-5 9e-5\""),
            "break the triangle inequality",
        ),
        (
            edit("size=\".06 .027 .02\" pos=\".04 0 .02\"", "size=\".06 .027 .02\" pos=\".04 0 nan\""),
            "is not a finite number",
        ),
        (
            edit("<body name=\"x4\"", "<body name=\"x5\"><freejoint/></body><body name=\"x4\""),
            "2 free bodies",
        ),
        // Issue 43: a repeated site name took the first (MuJoCo refuses
        // it); settotalmass="abc" was ignored; an attribute of millions of
        // numbers was parsed whole and echoed.
        (
            edit(
                "<site name=\"thrust1\" pos=\"-.14 -.18 .05\"/>",
                "<site name=\"thrust1\" pos=\"-.14 -.18 .05\"/><site name=\"thrust1\"/>",
            ),
            "site 'thrust1': repeats a site's name",
        ),
        (
            edit("<compiler autolimits=\"true\"/>", "<compiler autolimits=\"true\" settotalmass=\"abc\"/>"),
            "settotalmass=\"abc\" is not a finite number",
        ),
        (
            edit("pos=\"-.14 -.18 .05\"", &format!("pos=\"{}\"", vec!["1"; 1000].join(" "))),
            "has more than 3 numbers",
        ),
        ("<robot name=\"r\"/>".to_owned(), "is not <mujoco>"),
        ("<mujoco><worldbody>".to_owned(), "not a readable MJCF file"),
    ];
    for (text, expected) in cases {
        let message = refused(&text);
        assert!(message.contains(expected), "expected {expected:?} in {message}");
    }
}

/// A gear of 1e200s is a thrust along z with its reaction (issue 43: its
/// norm overflowed, and it read "not about its thrust axis"); a site
/// actuated by a body thrust and three body moments is a wrench, no rotor.
#[test]
fn a_huge_gear_is_a_rotor_and_a_body_wrench_is_none() {
    let huge = lone_geom("size=\"0.1\"").replace("gear=\"0 0 1 0 0 ", "gear=\"0 0 1e200 0 0 1e200 * ");
    let huge = huge.replace("1e200 * -0.01", "-1e198").replace("1e200 * 0.01", "1e198");
    let mjcf = read_mjcf(&huge, "huge.xml", None).expect("a huge gear is a gear");
    assert_eq!(mjcf.rotors.len(), 4, "{huge}");
    let wrench = "<mujoco><worldbody><body><freejoint/><geom size=\"0.1\"/><site name=\"cog\"/></body></worldbody><actuator>\
        <motor site=\"cog\" gear=\"0 0 1 0 0 0\" ctrlrange=\"0 30\"/><motor site=\"cog\" gear=\"0 0 0 1 0 0\" ctrlrange=\"-1 1\"/>\
        <motor site=\"cog\" gear=\"0 0 0 0 1 0\" ctrlrange=\"-1 1\"/><motor site=\"cog\" gear=\"0 0 0 0 0 1\" ctrlrange=\"-1 1\"/></actuator></mujoco>";
    let message = refused(wrench);
    assert!(
        message.contains("site 'cog': carries 4 actuators") && message.contains("a body wrench, not a rotor"),
        "{message}"
    );
}

/// URDF links named as ROS descriptions name them, and as the exporter
/// names its own: import, export and re-import give the same numbers, in
/// URDF and MJCF alike.
#[test]
fn generated_names_never_clash_with_a_part() {
    let like = Vehicle::paper();
    let link = |name: &str, mass: f64| {
        format!(
            "<link name=\"{name}\"><inertial><origin xyz=\"0.01 0 0\"/><mass value=\"{mass}\"/>\
             <inertia ixx=\"0.01\" ixy=\"0.0001\" ixz=\"0\" iyy=\"0.012\" iyz=\"0\" izz=\"0.02\"/></inertial></link>"
        )
    };
    let joint = |child: &str, xyz: &str| {
        format!(
            "<joint name=\"{child}_j\" type=\"fixed\"><parent link=\"base\"/><child link=\"{child}\"/><origin xyz=\"{xyz}\"/></joint>"
        )
    };
    let urdf = format!(
        "<robot name=\"ros\">{}{}{}<link name=\"rotor_2\"/><link name=\"rotor_3\"/><link name=\"rotor_4\"/>{}{}{}{}{}</robot>",
        link("base", 1.2),
        link("base_link", 0.1),
        link("rotor_1", 0.02),
        joint("base_link", "0 0 0.02"),
        joint("rotor_1", "0.2 0 0.03"),
        joint("rotor_2", "0 -0.2 0.03"),
        joint("rotor_3", "-0.2 0 0.03"),
        joint("rotor_4", "0 0.2 0.03"),
    );
    let rotors = ["rotor_1", "rotor_2", "rotor_3", "rotor_4"].map(String::from);
    let spec = from_urdf(&urdf, "ros.urdf", like.spec(), &rotors).expect("imports");
    let vehicle = Vehicle::from_spec(&spec, Path::new("ros")).expect("valid");
    let names: Vec<&str> = vehicle.parts().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["base", "base_link", "rotor_1"]);
    let exported = to_urdf(&vehicle, "ros").expect("exports: no generated name is a part's");
    let written = exported_rotor_links(&exported).expect("the file names its rotor links");
    assert_eq!(written[0], "rotor_1_", "the rotor link steps aside for the part 'rotor_1'");
    let again = from_urdf(&exported, "again.urdf", like.spec(), &written).expect("re-imports");
    let again = Vehicle::from_spec(&again, Path::new("again")).expect("valid");
    assert_eq!(numbers(&inspect(&again)), numbers(&inspect(&vehicle)));
    let mjcf = to_mjcf(&vehicle, "ros");
    let back = Vehicle::from_spec(&import(&mjcf), Path::new("mjcf")).expect("valid");
    assert_eq!(numbers(&inspect(&back)), numbers(&inspect(&vehicle)));
    // A part named `vehicle`, the MJCF export's free body, steps it aside too.
    let mut spec = vehicle.spec().clone();
    spec.parts[0].name = "vehicle".into();
    let renamed = Vehicle::from_spec(&spec, Path::new("v")).expect("valid");
    let back = Vehicle::from_spec(&import(&to_mjcf(&renamed, "v")), Path::new("mjcf")).expect("valid");
    assert_eq!(numbers(&inspect(&back)), numbers(&inspect(&renamed)));
}

/// Geoms that share a name become parts of distinct names, `g`, `g_2`,
/// `g_3`, ..., stepping past a name a geom already has; a file of
/// thousands of them reads (the names are kept in a set: the first reader
/// searched every part per geom and took minutes on 20,000).
#[test]
fn geoms_of_one_name_get_distinct_names() {
    let names = ["g", "g_2", "g", "g", "g_3"];
    let geoms: String = names
        .iter()
        .map(|n| format!("<geom name=\"{n}\" type=\"sphere\" size=\".01\" mass=\".1\"/>"))
        .collect();
    let text = lone_geom("type=\"box\" size=\".1 .1 .01\" mass=\"1\"").replacen(
        "<site",
        &format!("{geoms}<site"),
        1,
    );
    let spec = import(&text);
    let got: Vec<&str> = spec.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(got[1..], ["g", "g_2", "g_3", "g_4", "g_3_2"]);
    let many = 5_000;
    let geoms = "<geom name=\"g\" type=\"sphere\" size=\".01\" mass=\".001\"/>".repeat(many);
    let text = lone_geom("type=\"box\" size=\".1 .1 .01\" mass=\"1\"").replacen(
        "<site",
        &format!("{geoms}<site"),
        1,
    );
    let spec = import(&text);
    let mut seen: Vec<&str> = spec.parts.iter().map(|p| p.name.as_str()).collect();
    seen.sort_unstable();
    seen.dedup();
    assert_eq!(seen.len(), many + 1, "every part's name is its own");
}

/// `<compiler inertiagrouprange>` leaves geoms of other groups without
/// mass, as MuJoCo does (its `mj_loadXML` of this edit of the published
/// file weighs 0.08 kg, the gimbal's inertial alone: `mujoco` 3 in
/// `.venv`, `sum(model.body_mass)`), and the import now says so: before,
/// 1.83 kg became 0.08 kg without a word.
#[test]
fn geoms_outside_the_inertia_groups_are_said_to_weigh_nothing() {
    let text = read("mjcf/x4-published.xml").replacen(
        "<compiler autolimits=\"true\"/>",
        "<compiler autolimits=\"true\" inertiagrouprange=\"0 0\"/>",
        1,
    );
    let mjcf = read_mjcf(&text, "x4.xml", None).expect("reads");
    let spec = mjcf.to_spec("x4.xml", None).expect("a vehicle");
    let mass: f64 = spec.parts.iter().map(|p| p.mass).sum();
    assert!((mass - 0.08).abs() <= MASS_ULPS, "{mass}");
    let said: Vec<&String> = mjcf.not_carried.iter().filter(|l| l.contains("inertiagrouprange")).collect();
    assert_eq!(said.len(), 1, "{:?}", mjcf.not_carried);
    assert!(
        said[0].contains("geoms of groups outside <compiler inertiagrouprange=\"0 0\">: no mass"),
        "{}",
        said[0]
    );
}
