//! Every class of bad vehicle description gets one error that names the file
//! and the field path, never a panic.
#![allow(non_snake_case)]

use quadcog_vehicle::{PAPER_VEHICLE_TOML, Payload, Vehicle};

fn edited(from: &str, to: &str) -> String {
    assert!(PAPER_VEHICLE_TOML.contains(from), "fixture has no {from:?}");
    PAPER_VEHICLE_TOML.replacen(from, to, 1)
}

/// Parses `text` and returns the one-line message and field path.
fn error_of(text: &str) -> (String, String) {
    let err = Vehicle::from_toml_str(text, "bad.toml").expect_err("must be rejected");
    let message = err.to_string();
    assert!(!message.contains('\n'), "error spans lines: {message}");
    assert!(message.starts_with("bad.toml: "), "error does not name the file: {message}");
    (message, err.field().unwrap_or_default().to_owned())
}

#[test]
fn paper_vehicle_is_valid_and_fixture_on_disk_matches() {
    let v = Vehicle::paper();
    assert_eq!(v.parts().len(), 11);
    let from_disk =
        Vehicle::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/vehicles/paper.toml")).unwrap();
    assert_eq!(from_disk.parts(), v.parts());
}

#[test]
fn unknown_field() {
    let (msg, field) = error_of(&edited("name = \"frame-x\"", "name = \"frame-x\"\ncolour = \"red\""));
    assert_eq!(field, "part[1].colour");
    assert!(msg.contains("unknown field `colour`"), "{msg}");
}

#[test]
fn missing_field() {
    let (msg, field) = error_of(&edited("v_max = 11.1\n", ""));
    assert_eq!(field, "actuator");
    assert!(msg.contains("missing field `v_max`"), "{msg}");
}

#[test]
fn mistyped_field() {
    let (msg, field) = error_of(&edited("a = 0.8", "a = \"0.8\""));
    assert_eq!(field, "actuator.a");
    assert!(msg.contains("line"), "{msg}");
}

#[test]
fn malformed_toml() {
    let (msg, field) = error_of("name = ");
    assert_eq!(field, ".");
    assert!(msg.contains("line 1"), "{msg}");
}

#[test]
fn non_finite_numbers() {
    let (_, field) = error_of(&edited("mass = 1.09832", "mass = nan"));
    assert_eq!(field, "part[0].mass");
    let (_, field) = error_of(&edited("joint = [0.0, -0.285, 0.02]", "joint = [0.0, -inf, 0.02]"));
    assert_eq!(field, "rotor[1].joint[1]");
    let (_, field) = error_of(&edited("c = 0.016", "c = inf"));
    assert_eq!(field, "actuator.c");
}

#[test]
fn non_positive_mass_and_dimensions() {
    let (_, field) = error_of(&edited("mass = 0.02376", "mass = 0.0"));
    assert_eq!(field, "part[1].mass");
    let (_, field) = error_of(&edited("radius = 0.015", "radius = -0.015"));
    assert_eq!(field, "rotor[0].motor.shape.radius");
    let (_, field) = error_of(&edited("size = [0.25, 0.02, 0.002]", "size = [0.25, 0.0, 0.002]"));
    assert_eq!(field, "rotor[0].propeller.shape.size[1]");
    let (_, field) = error_of(&edited("length = 0.66", "length = 0.0"));
    assert_eq!(field, "part[1].shape.length");
}

#[test]
fn tube_wall_thicker_than_half_side() {
    let (msg, field) = error_of(&edited("wall = 0.001", "wall = 0.006"));
    assert_eq!(field, "part[1].shape.wall");
    assert!(msg.contains("thicker than half"), "{msg}");
    // Exactly half is a solid bar: allowed.
    Vehicle::from_toml_str(&edited("wall = 0.001", "wall = 0.005"), "ok.toml").unwrap();
}

#[test]
fn duplicate_and_missing_motor_indices() {
    let (msg, field) = error_of(&edited("index = 2", "index = 1"));
    assert_eq!(field, "rotor[1].index");
    assert!(msg.contains("duplicate motor index 1"), "{msg}");
    let (_, field) = error_of(&edited("index = 4", "index = 5"));
    assert_eq!(field, "rotor[3].index");
    let three: String = {
        let at = PAPER_VEHICLE_TOML.find("[[rotor]]\nindex = 4").unwrap();
        let end = PAPER_VEHICLE_TOML[at..].find("[actuator]").unwrap() + at;
        format!("{}{}", &PAPER_VEHICLE_TOML[..at], &PAPER_VEHICLE_TOML[end..])
    };
    let (msg, field) = error_of(&three);
    assert_eq!(field, "rotor");
    assert!(msg.contains("found 3"), "{msg}");
}

#[test]
fn bad_reaction_sign_and_voltage_range() {
    let (_, field) = error_of(&edited("reaction_sign = -1.0", "reaction_sign = 0.5"));
    assert_eq!(field, "rotor[0].reaction_sign");
    let (_, field) = error_of(&edited("v_max = 11.1", "v_max = -1.0"));
    assert_eq!(field, "actuator.v_max");
    let (_, field) = error_of(&edited("a = 0.8", "a = 0.0"));
    assert_eq!(field, "actuator.a");
    let (msg, field) = error_of(&edited("c = 0.016", "c = 0.0"));
    assert_eq!(field, "actuator.c");
    assert!(msg.contains("positive"), "{msg}");
}

#[test]
fn non_physical_inertia_needs_acknowledgement() {
    let at = PAPER_VEHICLE_TOML.find("non_physical_inertia").unwrap();
    let end = PAPER_VEHICLE_TOML[at..].find("\n\n").unwrap() + at;
    let unacknowledged = format!("{}{}", &PAPER_VEHICLE_TOML[..at], &PAPER_VEHICLE_TOML[end..]);
    let (msg, field) = error_of(&unacknowledged);
    assert_eq!(field, "part[0].inertia");
    assert!(msg.contains("triangle inequality"), "{msg}");
    // A stale acknowledgement (physical inertia) is refused too.
    let (_, field) =
        error_of(&edited("inertia = [0.00248, 0.00248, 0.01157]", "inertia = [0.003, 0.003, 0.005]"));
    assert_eq!(field, "part[0].non_physical_inertia");
    let (_, field) =
        error_of(&edited("inertia = [0.00248, 0.00248, 0.01157]", "inertia = [0.003, -0.003, 0.005]"));
    assert_eq!(field, "part[0].inertia[1]");
}

#[test]
fn duplicate_part_names() {
    let (msg, field) = error_of(&edited("name = \"frame-y\"", "name = \"frame-x\""));
    assert_eq!(field, "part[2].name");
    assert!(msg.contains("duplicate part name"), "{msg}");
}

#[test]
fn payload_validation() {
    let err = Payload::new(0.1, nalgebra::Vector3::new(0.0, f64::NAN, 0.0)).unwrap_err();
    assert_eq!(err.field, "payload.position[1]");
    let err = Payload::new(-0.1, nalgebra::Vector3::zeros()).unwrap_err();
    assert_eq!(err.to_string(), "<payload>: payload.mass: must be positive, got -0.1");
}

#[test]
fn missing_file_is_an_io_error_naming_the_file() {
    let err = Vehicle::load("/nonexistent/vehicle.toml").unwrap_err();
    assert!(err.to_string().starts_with("/nonexistent/vehicle.toml: cannot read"), "{err}");
}

/// The mixer divides by the arm length: a vehicle whose propeller joints
/// all sit on the z axis is refused, naming the rotors.
#[test]
fn zero_arm_length_is_refused() {
    let text = PAPER_VEHICLE_TOML
        .replace("joint = [0.285, 0.0, 0.02]", "joint = [0.0, 0.0, 0.02]")
        .replace("joint = [0.0, -0.285, 0.02]", "joint = [0.0, 0.0, 0.02]")
        .replace("joint = [-0.285, 0.0, 0.02]", "joint = [0.0, 0.0, 0.02]")
        .replace("joint = [0.0, 0.285, 0.02]", "joint = [0.0, 0.0, 0.02]");
    let (msg, field) = error_of(&text);
    assert_eq!(field, "rotor");
    assert!(msg.contains("arm length"), "{msg}");
}

/// A part farther from O than a vehicle of this kind reaches is refused,
/// naming the part's position, unless the file says why.
#[test]
fn a_part_out_of_reach_is_refused_unless_acknowledged() {
    let far = edited("position = [0.0, 0.0, 0.0]", "position = [5.0, 0.0, 0.0]");
    let (message, field) = error_of(&far);
    assert_eq!(field, "part[0].position", "{message}");
    assert!(message.contains("arm lengths") && message.contains("[implausible]"), "{message}");
    let acknowledged = format!("{far}\n[implausible]\n\"part[0].position\" = \"a boom on purpose\"\n");
    Vehicle::from_toml_str(&acknowledged, "bad.toml").unwrap();
    let typo = format!("{PAPER_VEHICLE_TOML}\n[implausible]\n\"part[9].position\" = \"x\"\n");
    assert_eq!(error_of(&typo).1, "implausible.part[9].position");
}

/// Regression: a vehicle with rotors but an empty part list (`part = []`)
/// was accepted, and the welded assembly, which hangs every part from the
/// first structural one, would have panicked building it.
#[test]
fn a_vehicle_without_a_structural_part_is_refused() {
    let start = PAPER_VEHICLE_TOML.find("[[part]]").unwrap();
    let end = PAPER_VEHICLE_TOML.find("[[rotor]]").unwrap();
    let first_table = PAPER_VEHICLE_TOML.find("\n[").unwrap() + 1;
    let head = &PAPER_VEHICLE_TOML[..first_table.min(start)];
    let rest =
        format!("{}{}", &PAPER_VEHICLE_TOML[first_table.min(start)..start], &PAPER_VEHICLE_TOML[end..]);
    let (msg, field) = error_of(&format!("{head}part = []\n{rest}"));
    assert_eq!(field, "part");
    assert!(msg.contains("at least one structural part"), "{msg}");
}

/// The centre and each rotor's parts, as the welded tree needs them.
#[test]
fn the_centre_and_the_rotor_parts_are_named_by_validation() {
    let v = Vehicle::paper();
    assert_eq!(v.centre().name, "centre");
    for (i, (motor, propeller)) in v.rotor_parts().iter().enumerate() {
        assert_eq!(motor.expect("the paper rotor has a motor").role, quadcog_vehicle::PartRole::Motor(i + 1));
        assert_eq!(propeller.expect("and a propeller").role, quadcog_vehicle::PartRole::Propeller(i + 1));
    }
}

/// `[motor] time_constant`: finite, non-negative, 0 (no lag) or within the
/// plausible bounds unless the file says why.
#[test]
fn the_motor_time_constant_is_validated() {
    let with =
        |tau: &str, extra: &str| format!("{PAPER_VEHICLE_TOML}\n[motor]\ntime_constant = {tau}\n{extra}");
    let ok = Vehicle::from_toml_str(&with("0.04", ""), "lag.toml").unwrap();
    assert_eq!(ok.motor_time_constant(), Some(0.04));
    let none = Vehicle::from_toml_str(&with("0.0", ""), "lag.toml").unwrap();
    assert_eq!(none.motor_time_constant(), None, "0 is no lag");
    for (tau, problem) in [("-0.01", "negative"), ("nan", "finite"), ("5.0", "outside"), ("1e-5", "outside")]
    {
        let (msg, field) = error_of(&with(tau, ""));
        assert_eq!(field, "motor.time_constant", "{tau}: {msg}");
        assert!(msg.contains(problem) || msg.contains("must be"), "{tau}: {msg}");
    }
    let meant =
        with("5.0", "\n[implausible]\n\"motor.time_constant\" = \"a very large rotor, on purpose\"\n");
    assert_eq!(Vehicle::from_toml_str(&meant, "lag.toml").unwrap().motor_time_constant(), Some(5.0));
    let (msg, field) = error_of(&with("0.04", "time_constant_typo = 1"));
    assert!(field.starts_with("motor"), "{field}: {msg}");
}

/// `[aero]`: drags non-negative and finite, the centre of pressure finite
/// and within reach, the air density positive and plausible unless the
/// file says why; all drags zero is no aero at all.
#[test]
fn the_aero_section_is_validated() {
    let with = |body: &str, extra: &str| format!("{PAPER_VEHICLE_TOML}\n[aero]\n{body}\n{extra}");
    let ok = Vehicle::from_toml_str(
        &with("rotor_drag = 0.02\ndrag_area = [0.01, 0.01, 0.05]\ncentre_of_pressure = [0.0, 0.0, 0.01]", ""),
        "aero.toml",
    )
    .unwrap();
    let aero = ok.aero().expect("drags on");
    assert_eq!(aero.rotor_drag, 0.02);
    assert_eq!(aero.air_density, quadcog_vehicle::SEA_LEVEL_AIR_DENSITY, "the default density");
    assert!(aero.has_rotor_drag() && aero.has_body_drag());
    let off = Vehicle::from_toml_str(&with("rotor_drag = 0.0\ndrag_area = [0.0, 0.0, 0.0]", ""), "aero.toml");
    assert_eq!(off.unwrap().aero(), None, "every drag zero: the effect is skipped");
    for (body, field, problem) in [
        ("rotor_drag = -0.1", "aero.rotor_drag", "negative"),
        ("rotor_drag = nan", "aero.rotor_drag", "finite"),
        ("drag_area = [0.01, -0.01, 0.0]", "aero.drag_area[1]", "negative"),
        ("drag_area = [0.01, 0.01, inf]", "aero.drag_area[2]", "finite"),
        ("rotor_drag = 0.02\ncentre_of_pressure = [0.0, nan, 0.0]", "aero.centre_of_pressure", "finite"),
        (
            "rotor_drag = 0.02\ncentre_of_pressure = [0.0, 0.0, -2.0]",
            "aero.centre_of_pressure",
            "arm lengths",
        ),
        ("rotor_drag = 0.02\nair_density = 0.0", "aero.air_density", "positive"),
        ("rotor_drag = 0.02\nair_density = 12.0", "aero.air_density", "outside"),
        ("rotor_drag = 0.02\ndrag_coefficient = 1.0", "aero", "unknown field"),
    ] {
        let (msg, got) = error_of(&with(body, ""));
        assert!(got.starts_with(field), "{body}: field {got}: {msg}");
        assert!(msg.contains(problem) || msg.contains("must be"), "{body}: {msg}");
    }
    let meant = with(
        "rotor_drag = 0.02\nair_density = 12.0\ncentre_of_pressure = [0.0, 0.0, -2.0]",
        "\n[implausible]\n\"aero.air_density\" = \"a pressurised test chamber\"\n\
         \"aero.centre_of_pressure\" = \"a towed sail\"\n",
    );
    let v = Vehicle::from_toml_str(&meant, "aero.toml").unwrap();
    assert_eq!(v.aero().unwrap().air_density, 12.0);
}

/// The frame-x tube of the paper file, as written there.
const FRAME_X: &str =
    "shape = { kind = \"square-tube\", length = 0.66, side = 0.010, wall = 0.001, axis = \"x\" }";

#[test]
fn full_inertia_tensors_and_orientations_are_checked() {
    let tensor = "inertia_tensor = { ixx = 1e-4, iyy = 1e-4, izz = 1.5e-4, ixy = 2e-5 }";
    // A tensor and principal moments together.
    let (msg, field) = error_of(&edited(FRAME_X, &format!("{FRAME_X}\ninertia = [1, 1, 1]\n{tensor}")));
    assert_eq!(field, "part[1].inertia_tensor");
    assert!(msg.contains("not both"), "{msg}");
    // Neither a shape nor an inertia.
    let (msg, field) = error_of(&edited(FRAME_X, ""));
    assert_eq!(field, "part[1].shape");
    assert!(msg.contains("needs a shape"), "{msg}");
    // A tensor with a negative principal moment (ixy larger than the moments).
    let (msg, field) =
        error_of(&edited(FRAME_X, "inertia_tensor = { ixx = 1e-4, iyy = 1e-4, izz = 1.5e-4, ixy = 2e-4 }"));
    assert_eq!(field, "part[1].inertia_tensor");
    assert!(msg.contains("not positive semi-definite"), "{msg}");
    // A tensor whose principal moments break the triangle inequality.
    let (msg, field) =
        error_of(&edited(FRAME_X, "inertia_tensor = { ixx = 1e-5, iyy = 1e-5, izz = 1e-4, ixy = 1e-6 }"));
    assert_eq!(field, "part[1].inertia_tensor");
    assert!(msg.contains("triangle inequality"), "{msg}");
    // A non-finite entry and a non-finite orientation.
    let (_, field) = error_of(&edited(FRAME_X, "inertia_tensor = { ixx = 1e-4, iyy = 1e-4, izz = inf }"));
    assert_eq!(field, "part[1].inertia_tensor.izz");
    let (_, field) = error_of(&edited(FRAME_X, &format!("{FRAME_X}\norientation = [0, nan, 0]")));
    assert_eq!(field, "part[1].orientation[1]");
    // Without a shape, a tensor is enough.
    let v = Vehicle::from_toml_str(&edited(FRAME_X, tensor), "ok.toml").expect("a part by its tensor");
    assert_eq!(v.parts()[1].shape, None);
    assert_eq!(v.parts()[1].I_Acm_B[(0, 1)], 2e-5);
}

/// Tolerance of a rotated tensor against the same product computed
/// another way (quaternions against the matrix of Euler angles): a few
/// ulps of the largest entry.
const ROTATED_RELATIVE: f64 = 1e-15;

#[test]
fn a_turned_part_carries_its_inertia_into_b() {
    let v = quadcog_testkit::turned_vehicle();
    let battery = v.parts().iter().find(|p| p.name == "battery").expect("a battery part");
    let [roll, pitch, yaw] = [0.5, -0.4, 0.3];
    // R_BA by quaternions about the fixed axes, z last.
    let q = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), yaw)
        * nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::y_axis(), pitch)
        * nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), roll);
    let R_BA = q.to_rotation_matrix().into_inner();
    let expected = R_BA * quadcog_testkit::BATTERY_INERTIA.matrix() * R_BA.transpose();
    let scale = expected.amax();
    assert!((battery.I_Acm_B - expected).amax() <= ROTATED_RELATIVE * scale, "{}", battery.I_Acm_B);
    // The rotors have no bodies of their own; their masses are parts.
    assert!(v.rotor_parts().iter().all(|(m, p)| m.is_none() && p.is_none()));
    let paper = Vehicle::paper().mass_properties();
    let turned_no_battery = v.mass_properties().mass - battery.mass;
    assert!((turned_no_battery - paper.mass).abs() <= ROTATED_RELATIVE * paper.mass);
}

#[test]
fn rotors_without_bodies_name_what_they_lack_in_a_slip() {
    let v = quadcog_testkit::turned_vehicle();
    let err = v.with_slip("rotor.1.motor.mass", 1.1).unwrap_err();
    assert!(err.to_string().contains("rotor 1 has no motor body"), "{err}");
    let err = v.with_slip("part.battery.inertia.0", 1.1).unwrap_err();
    assert!(err.to_string().contains("full inertia_tensor"), "{err}");
    let slipped = v.with_slip("part.battery.inertia_tensor.ixy", 1.5).expect("a tensor entry slips");
    assert_ne!(slipped.mass_properties().I_O_B, v.mass_properties().I_O_B);
    assert!(v.with_slip("part.battery.inertia_tensor.ixw", 1.5).is_err());
}

/// Before, arms of 1e9 m were accepted. An arm length outside
/// `PLAUSIBLE_ARM_LENGTH` is refused, naming `rotor.joint`, the length in
/// short numbers and the bound, unless the file says why.
#[test]
fn an_arm_length_outside_its_plausible_range_is_refused_unless_acknowledged() {
    use quadcog_vehicle::{ARM_LENGTH_FIELD, PLAUSIBLE_ARM_LENGTH};
    let scaled = |arm: &str| {
        PAPER_VEHICLE_TOML
            .replace("joint = [0.285, 0.0, 0.02]", &format!("joint = [{arm}, 0.0, 0.02]"))
            .replace("joint = [0.0, -0.285, 0.02]", &format!("joint = [0.0, -{arm}, 0.02]"))
            .replace("joint = [-0.285, 0.0, 0.02]", &format!("joint = [-{arm}, 0.0, 0.02]"))
            .replace("joint = [0.0, 0.285, 0.02]", &format!("joint = [0.0, {arm}, 0.02]"))
    };
    let (lo, hi) = PLAUSIBLE_ARM_LENGTH;
    for arm in ["1e9", "0.001"] {
        let text = scaled(arm);
        let (message, field) = error_of(&text);
        assert_eq!(field, ARM_LENGTH_FIELD, "{message}");
        assert!(message.contains(&format!("is {arm} m")), "{message}");
        assert!(
            message.contains(&format!("outside {lo} to {hi} m")) && message.contains("[implausible]"),
            "{message}"
        );
    }
    let acknowledged = format!("{}\n[implausible]\n\"rotor.joint\" = \"a scale study\"\n", scaled("1e9"));
    let v = Vehicle::from_toml_str(&acknowledged, "bad.toml").unwrap();
    assert!(v.arm_length() > hi);
    // The top of the range is plausible (the bottom is held by the shipped
    // Crazyflie's 4 cm arms, whose parts sit within their reach).
    Vehicle::from_toml_str(&scaled(&hi.to_string()), "ok.toml").unwrap();
}
