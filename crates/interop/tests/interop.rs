//! Export, import and inspection: round trips to rounding, the
//! shipped Crazyflie import reproduced byte for byte, and one clear error
//! for each URDF the vehicle schema cannot represent.

use std::path::Path;

use nalgebra::Vector3;
use quadcog_interop::{EXPORTED_ROTOR_LINKS, InteropError, from_urdf, inspect, to_mjcf, to_urdf};
use quadcog_vehicle::{MassProperties, Payload, Vehicle, VehicleSpec};

/// The round trip's bound, relative to each quantity's largest
/// entry: export writes the shortest decimal of each f64 (exact), import
/// reads it back, so only the re-summed composite's rounding remains.
const ROUND_TRIP_RELATIVE: f64 = 1e-14;

fn fixtures() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

fn rotor_links() -> [String; 4] {
    EXPORTED_ROTOR_LINKS.map(String::from)
}

fn assert_same_mass_properties(a: &MassProperties, b: &MassProperties, what: &str) {
    let rel = |d: f64, scale: f64| if scale == 0.0 { d } else { d / scale };
    let mass = rel((a.mass - b.mass).abs(), a.mass);
    let cog = rel((a.p_OC_B - b.p_OC_B).amax(), a.p_OC_B.amax());
    let inertia = rel((a.I_O_B - b.I_O_B).amax(), a.I_O_B.amax());
    assert!(
        mass <= ROUND_TRIP_RELATIVE && cog <= ROUND_TRIP_RELATIVE && inertia <= ROUND_TRIP_RELATIVE,
        "{what}: mass {mass:e}, CoG {cog:e}, I_O {inertia:e} relative"
    );
}

fn round_trip(vehicle: &Vehicle, what: &str) -> Vehicle {
    let urdf = to_urdf(vehicle, what).expect("exports");
    let spec = from_urdf(&urdf, what, vehicle.spec(), &rotor_links()).expect("imports");
    let back = Vehicle::from_spec(&spec, Path::new(what)).expect("valid");
    assert_same_mass_properties(&vehicle.mass_properties(), &back.mass_properties(), what);
    for (a, b) in vehicle.rotors().iter().zip(back.rotors()) {
        assert_eq!((a.p_OJ_B, a.reaction_sign), (b.p_OJ_B, b.reaction_sign), "{what}: rotor {}", a.index);
    }
    back
}

#[test]
fn urdf_round_trips_keep_the_mass_properties() {
    let paper = Vehicle::paper();
    let back = round_trip(&paper, "paper");
    // The non-physical centre comes back flagged with its reason.
    let centre = back.spec().parts.iter().find(|p| p.name == "centre").expect("the centre");
    assert_eq!(centre.non_physical_inertia, paper.spec().parts[0].non_physical_inertia);
    round_trip(&paper.with_payload(&quadcog_testkit::lateral_payload()), "paper with a lateral payload");
    let turned = quadcog_testkit::turned_vehicle();
    round_trip(&turned, "turned");
    let crazyflie = Vehicle::load(fixtures().join("vehicles/crazyflie2-plus.toml")).expect("shipped");
    round_trip(&crazyflie, "crazyflie");
    // The actuator, [motor] and [aero] come from --like.
    let effects = Vehicle::load(fixtures().join("vehicles/paper-all-effects.toml")).expect("shipped");
    let back = round_trip(&effects, "all effects");
    assert_eq!(back.motor_time_constant(), effects.motor_time_constant());
    assert_eq!(back.aero(), effects.aero());
    assert_eq!(back.actuator(), effects.actuator());
}

#[test]
fn the_shipped_crazyflie_is_its_urdf_imported() {
    let urdf = std::fs::read_to_string(fixtures().join("urdf/crazyflie2-plus.urdf")).expect("shipped");
    let shipped = Vehicle::load(fixtures().join("vehicles/crazyflie2-plus.toml")).expect("shipped");
    let rotors = ["prop_front", "prop_right", "prop_rear", "prop_left"].map(String::from);
    let spec =
        from_urdf(&urdf, "fixtures/urdf/crazyflie2-plus.urdf", shipped.spec(), &rotors).expect("imports");
    assert_eq!(&spec, shipped.spec(), "re-run: quadcog import (docs/interop.md)");
    let report = inspect(&Vehicle::from_spec(&spec, Path::new("x")).expect("valid"));
    assert!(report.physical);
    assert_eq!(report.mass, 0.027);
}

/// The paper vehicle as URDF with one edit.
fn edited(from: &str, to: &str) -> String {
    let urdf = to_urdf(&Vehicle::paper(), "paper").expect("exports");
    assert!(urdf.contains(from), "no {from:?} in the export");
    urdf.replacen(from, to, 1)
}

fn import_error(urdf: &str, rotors: &[String; 4]) -> String {
    let err: InteropError =
        from_urdf(urdf, "bad.urdf", Vehicle::paper().spec(), rotors).expect_err("refused");
    let message = err.to_string();
    assert!(!message.contains('\n') && message.starts_with("bad.urdf: "), "{message}");
    message
}

#[test]
fn what_the_schema_cannot_represent_is_one_line_naming_the_element() {
    let r = rotor_links();
    let moving = edited(
        "<joint name=\"motor-1_joint\" type=\"fixed\">",
        "<joint name=\"motor-1_joint\" type=\"continuous\">",
    );
    assert!(import_error(&moving, &r).contains("joint 'motor-1_joint': is continuous"));
    let no_inertial = edited(
        "<link name=\"rotor_1\"/>",
        "<link name=\"rotor_1\"/>\n  <link name=\"camera\"/>\n  <joint name=\"cam\" type=\"fixed\"><parent link=\"base\"/><child link=\"camera\"/></joint>",
    );
    assert!(import_error(&no_inertial, &r).contains("link 'camera': has no <inertial>"));
    let missing = ["rotor_1", "rotor_2", "rotor_9", "rotor_4"].map(String::from);
    assert!(
        import_error(&edited("", ""), &missing).contains("rotor link 'rotor_9' (motor 3): does not exist")
    );
    let tilted = edited(
        "<child link=\"rotor_2\"/>\n    <origin xyz=\"0 -0.285 0.02\" rpy=\"0 0 0\"/>",
        "<child link=\"rotor_2\"/>\n    <origin xyz=\"0 -0.285 0.02\" rpy=\"0.1 0 0\"/>",
    );
    assert!(import_error(&tilted, &r).contains("rotor link 'rotor_2': its z axis is"));
    let negative = edited("ixx=\"0.00248\"", "ixx=\"-0.00248\"");
    assert!(import_error(&negative, &r).contains("link 'centre': <inertia> is not positive definite"));
    let unflagged = edited("<quadcog:non_physical_inertia link=\"centre\"", "<quadcog:other link=\"centre\"");
    assert!(import_error(&unflagged, &r).contains("link 'centre': <inertia> principal moments"));
    assert!(import_error("<robot", &r).contains("not a readable URDF"));
    // A rotor turned about z keeps its axis: accepted.
    let yawed = edited(
        "<child link=\"rotor_2\"/>\n    <origin xyz=\"0 -0.285 0.02\" rpy=\"0 0 0\"/>",
        "<child link=\"rotor_2\"/>\n    <origin xyz=\"0 -0.285 0.02\" rpy=\"0 0 1.2\"/>",
    );
    assert!(from_urdf(&yawed, "ok.urdf", Vehicle::paper().spec(), &r).is_ok());
}

#[test]
fn parts_through_a_chain_of_turned_joints_land_at_o() {
    // A part two joints from the root, each turned: its centre and its
    // inertia in {B} follow the chain.
    let urdf = r#"<robot name="chain">
      <link name="body"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="arm"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="1e-4" iyy="2e-4" izz="2.5e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j1" type="fixed"><parent link="body"/><child link="arm"/><origin xyz="0 0 0.05" rpy="0 0 1.5707963267948966"/></joint>
      <link name="r1"/><link name="r2"/><link name="r3"/><link name="r4"/>
      <joint name="a" type="fixed"><parent link="body"/><child link="r1"/><origin xyz="0.2 0 0"/></joint>
      <joint name="b" type="fixed"><parent link="body"/><child link="r2"/><origin xyz="0 -0.2 0"/></joint>
      <joint name="c" type="fixed"><parent link="body"/><child link="r3"/><origin xyz="-0.2 0 0"/></joint>
      <joint name="d" type="fixed"><parent link="body"/><child link="r4"/><origin xyz="0 0.2 0"/></joint>
    </robot>"#;
    let rotors = ["r1", "r2", "r3", "r4"].map(String::from);
    let spec: VehicleSpec = from_urdf(urdf, "chain.urdf", Vehicle::paper().spec(), &rotors).expect("imports");
    let v = Vehicle::from_spec(&spec, Path::new("chain.urdf")).expect("valid");
    let arm = v.parts().iter().find(|p| p.name == "arm").expect("the arm");
    // Turned a quarter about z, the arm's 0.1 m along its x is along y of {B}.
    assert!((arm.p_OAcm_B - Vector3::new(0.0, 0.1, 0.05)).amax() < ROUND_TRIP_RELATIVE);
    // And its Ixx, Iyy swap.
    assert!((arm.I_Acm_B[(0, 0)] - 2e-4).abs() < ROUND_TRIP_RELATIVE * 2e-4);
    assert!((arm.I_Acm_B[(1, 1)] - 1e-4).abs() < ROUND_TRIP_RELATIVE * 2e-4);
    assert_eq!(v.rotors()[1].p_OJ_B, Vector3::new(0.0, -0.2, 0.0));
}

#[test]
fn the_mjcf_carries_every_part_site_and_actuator() {
    let effects = Vehicle::load(fixtures().join("vehicles/paper-all-effects.toml")).expect("shipped");
    let vehicle = effects.with_payload(&Payload::new(0.2, Vector3::new(0.02, 0.0, -0.15)).expect("valid"));
    let mjcf = to_mjcf(&vehicle, "test");
    for part in vehicle.parts() {
        assert!(mjcf.contains(&format!("<body name=\"{}\"", part.name)), "{}", part.name);
    }
    for i in 1..=4 {
        assert!(mjcf.contains(&format!("<site name=\"rotor_{i}\"")));
        assert!(
            mjcf.contains(&format!("name=\"thrust_{i}\""))
                && mjcf.contains(&format!("name=\"reaction_{i}\""))
        );
    }
    let tau = effects.motor_time_constant().expect("lagged");
    assert_eq!(mjcf.matches(&format!("dyntype=\"filter\" dynprm=\"{tau}\"")).count(), 8);
    assert!(mjcf.contains("Not carried: the air's loads"));
    assert!(mjcf.contains("NON-PHYSICAL INERTIA: part 'centre'"));
    // The reaction signs ride on the gears: (-, +, -, +).
    assert_eq!(mjcf.matches("gear=\"0 0 0 0 0 -1\"").count(), 2);
    assert_eq!(mjcf.matches("gear=\"0 0 0 0 0 1\"").count(), 2);
    // The turned vehicle's battery has products of inertia: a full tensor.
    assert!(to_mjcf(&quadcog_testkit::turned_vehicle(), "test").contains("fullinertia="));
}

#[test]
fn inspect_reports_what_an_engine_needs() {
    // docs/model.md section 2: the paper vehicle about its CoG
    // breaks A + B >= C without a payload and with 0.1 kg, not with 0.2 kg;
    // its centre always does.
    let paper = Vehicle::paper();
    let margin = |m: f64| {
        let v = if m > 0.0 { paper.with_payload(&quadcog_testkit::paper_payload(m)) } else { paper.clone() };
        inspect(&v)
    };
    let (none, light, heavy) = (margin(0.0), margin(0.1), margin(0.2));
    assert!(!none.composite_physical && !light.composite_physical && heavy.composite_physical);
    assert!(!heavy.physical, "the centre part breaks it");
    // The margins docs/interop.md quotes, to their four decimals.
    let four = |x: f64| (x * 1e4).round() / 1e4;
    assert_eq!(
        [four(none.triangle_margin), four(light.triangle_margin), four(heavy.triangle_margin)],
        [-0.0065, -0.0022, 0.0015]
    );
    // The principal axes are orthonormal and right-handed.
    let axes = heavy.principal_axes_B.map(Vector3::from);
    assert!((axes[0].cross(&axes[1]) - axes[2]).amax() < ROUND_TRIP_RELATIVE * 100.0);
    assert_eq!(heavy.rotors.iter().map(|r| r.reaction_sign).collect::<Vec<_>>(), [-1, 1, -1, 1]);
}

/// A body and four rotor links on fixed joints, with `extra` inside the
/// robot element.
fn small_robot(extra: &str) -> String {
    format!(
        r#"<robot name="t">
      <link name="body"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="r1"/><link name="r2"/><link name="r3"/><link name="r4"/>
      <joint name="a" type="fixed"><parent link="body"/><child link="r1"/><origin xyz="0.2 0 0"/></joint>
      <joint name="b" type="fixed"><parent link="body"/><child link="r2"/><origin xyz="0 -0.2 0"/></joint>
      <joint name="c" type="fixed"><parent link="body"/><child link="r3"/><origin xyz="-0.2 0 0"/></joint>
      <joint name="d" type="fixed"><parent link="body"/><child link="r4"/><origin xyz="0 0.2 0"/></joint>
      {extra}
    </robot>"#
    )
}

const MASSLESS: &str =
    r#"<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>"#;

/// What is not a tree is refused in one line naming the link: a joint
/// cycle (which used to panic), a link with two parents, a name given
/// twice; and a file nested past the depth limit (which used to overflow
/// the stack).
#[test]
fn a_urdf_that_is_not_a_tree_is_refused_naming_the_link() {
    let r = ["r1", "r2", "r3", "r4"].map(String::from);
    assert!(from_urdf(&small_robot(""), "t.urdf", Vehicle::paper().spec(), &r).is_ok());
    let cycle = small_robot(&format!(
        r#"<link name="p">{MASSLESS}</link><link name="q">{MASSLESS}</link>
        <joint name="pq" type="fixed"><parent link="p"/><child link="q"/></joint>
        <joint name="qp" type="fixed"><parent link="q"/><child link="p"/></joint>"#
    ));
    let e = import_error(&cycle, &r);
    assert!(e.contains("link 'p': is not reached from the root link 'body': its joints form a cycle"), "{e}");
    let two_parents =
        small_robot(r#"<joint name="e" type="fixed"><parent link="r1"/><child link="r2"/></joint>"#);
    let e = import_error(&two_parents, &r);
    assert!(e.contains("link 'r2': is the child of two joints ('b' and 'e')"), "{e}");
    let twice = small_robot(r#"<link name="r3"/>"#);
    assert!(import_error(&twice, &r).contains("link 'r3': is defined twice"));
    let deep = small_robot(&format!("{}{}", "<a>".repeat(30_000), "</a>".repeat(30_000)));
    let e = import_error(&deep, &r);
    assert!(e.contains(&format!("nested more than {} deep", quadcog_interop::MAX_XML_DEPTH)), "{e}");
}

/// Before, an origin of 1e300 imported (the trouble surfaced later, in
/// the vehicle's checks, as "inf m"). An origin that is not finite, lies
/// more than `MAX_ORIGIN_DISTANCE` from its parent's frame or turns more
/// than `MAX_ORIGIN_ANGLE` is refused in one line naming the joint or the
/// link's inertial.
#[test]
fn an_absurd_urdf_origin_is_refused_naming_the_element() {
    use quadcog_interop::{MAX_ORIGIN_ANGLE, MAX_ORIGIN_DISTANCE};
    let r = ["r1", "r2", "r3", "r4"].map(String::from);
    let base = small_robot("");
    let far = base.replace(r#"<origin xyz="0.2 0 0"/>"#, r#"<origin xyz="1e300 0 0"/>"#);
    let e = import_error(&far, &r);
    assert!(
        e.contains(&format!(
            "joint 'a': <origin xyz> is 1e300 m from its parent's frame, more than {MAX_ORIGIN_DISTANCE} m"
        )),
        "{e}"
    );
    let infinite = base.replace(r#"<origin xyz="0 -0.2 0"/>"#, r#"<origin xyz="0 inf 0"/>"#);
    assert!(import_error(&infinite, &r).contains("joint 'b': <origin> has a non-finite number"));
    let turned = base.replace(
        r#"<inertial><mass value="1"/>"#,
        r#"<inertial><origin xyz="0 0 0" rpy="1e9 0 0"/><mass value="1"/>"#,
    );
    let e = import_error(&turned, &r);
    assert!(
        e.contains(&format!(
            "link 'body' <inertial>: <origin rpy> has 1e9 rad, more than {MAX_ORIGIN_ANGLE} rad"
        )),
        "{e}"
    );
}

/// A long chain of massless links imports (the walk from the root is
/// linear; it used to rescan every joint per link), and the rotor error
/// of a file with many links lists ten of them, not all.
#[test]
fn a_long_chain_imports_and_errors_stay_one_short_line() {
    const LINKS: usize = 20_000;
    let chain: String = (0..LINKS)
        .map(|i| {
            let parent = if i == 0 { "body".to_owned() } else { format!("l{}", i - 1) };
            format!(
                r#"<link name="l{i}">{MASSLESS}</link><joint name="j{i}" type="fixed"><parent link="{parent}"/><child link="l{i}"/></joint>"#
            )
        })
        .collect();
    let urdf = small_robot(&chain);
    let r = ["r1", "r2", "r3", "r4"].map(String::from);
    assert!(from_urdf(&urdf, "t.urdf", Vehicle::paper().spec(), &r).is_ok());
    let missing = ["r1", "r2", "nope", "r4"].map(String::from);
    let e = import_error(&urdf, &missing);
    assert!(e.contains(&format!("and {} more", LINKS + 5 - 10)) && e.len() < 300, "{e}");
}
