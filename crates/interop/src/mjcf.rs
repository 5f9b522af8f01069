//! The vehicle as an MJCF model for MuJoCo.
//!
//! One free body `vehicle` whose frame is {B} (origin O), each part a
//! welded child body at its centre of mass carrying its own mass and full
//! inertia in {B}, a site `rotor_<i>` at each propeller joint J_i (its z
//! axis the body z), and per rotor a thrust actuator along the site's z and
//! a reaction-torque actuator about it, both driven by the motor's voltage:
//! `F = a v + b` (`gainprm = a`, affine `biasprm = b`), `M = s (c v + d)`
//! (gear `s`, the reaction sign). With `[motor]`, both are first-order
//! filters of the voltage (`dyntype="filter"`, `dynprm = tau`). No
//! contacts, gravity -9.81 along z, RK4 at the engine step the tests use.

use std::fmt::Write;

use quadcog_vehicle::mass::satisfies_triangle_inequality;
use quadcog_vehicle::{Vehicle, principal_moments};

use crate::xml::{attr, comment, is_diagonal, num, tensor_entries, vec3};

/// What neither export format carries, for the header comment.
pub(crate) fn not_carried(vehicle: &Vehicle) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(aero) = vehicle.aero() {
        out.push(format!(
            "the air's loads (docs/model.md section 8): rotor drag k_r = {} s/m, drag areas Cd A = {} m^2 \
             along x y z of {{B}} at the centre of pressure {} m from O, air density {} kg/m^3; \
             an engine user adds them as passive forces (docs/interop.md)",
            num(aero.rotor_drag),
            vec3(&aero.drag_area),
            vec3(&aero.p_OCp_B),
            num(aero.air_density)
        ));
    }
    out.push("the wind and payload changes of a scenario (they belong to the run, not the vehicle)".into());
    out
}

/// The reason a part's non-physical inertia is kept, from its file.
pub(crate) fn non_physical_reason(vehicle: &Vehicle, name: &str) -> Option<String> {
    let spec = vehicle.spec();
    let rotor_parts = spec.rotors.iter().flat_map(|r| [&r.motor, &r.propeller]).flatten();
    spec.parts.iter().chain(rotor_parts).find(|p| p.name == name).and_then(|p| p.non_physical_inertia.clone())
}

/// The parts whose principal inertia breaks the triangle inequality, with
/// the reason their file gives.
pub(crate) fn non_physical_parts(vehicle: &Vehicle) -> Vec<(String, String)> {
    vehicle
        .parts()
        .iter()
        .filter(|p| !satisfies_triangle_inequality(&principal_moments(&p.I_Acm_B)))
        .map(|p| {
            let reason = non_physical_reason(vehicle, &p.name).unwrap_or_else(|| "(no reason given)".into());
            (p.name.clone(), reason)
        })
        .collect()
}

/// The header comment both formats share: the source, the frames, the
/// actuators, what is not carried, and any non-physical inertia.
pub(crate) fn header(vehicle: &Vehicle, source: &str, format: &str) -> String {
    let act = vehicle.actuator();
    let mut out = String::new();
    let _ = writeln!(out, "<!--");
    let _ = writeln!(
        out,
        "  {format} of the quadcog vehicle '{}', written by `quadcog export` from {}.",
        vehicle.name(),
        source
    );
    let _ = writeln!(
        out,
        "  Every number is exact: the shortest decimal that reads back as the same f64 (SI units)."
    );
    let _ = writeln!(
        out,
        "  Frames (docs/model.md section 1): {{B}} has its origin at O, x forward (motor 1), y left, z up;"
    );
    let _ = writeln!(out, "  the world is z up, gravity 9.81 m/s^2 along -z.");
    let mp = vehicle.mass_properties();
    let _ =
        writeln!(out, "  Composite: mass {} kg, CoG {} m from O in {{B}}.", num(mp.mass), vec3(&mp.p_OC_B));
    let _ = writeln!(
        out,
        "  Actuators, per rotor i at J_i with the motor voltage v in [{}, {}] V: thrust F = a v + b along",
        num(act.v_min),
        num(act.v_max)
    );
    let _ = writeln!(
        out,
        "  the rotor's z (a = {} N/V, b = {} N); reaction torque s_i (c v + d) about it (c = {} N m/V,",
        num(act.a),
        num(act.b),
        num(act.c)
    );
    let _ = writeln!(out, "  d = {} N m, s_i the rotor's reaction sign).", num(act.d));
    if let Some(tau) = vehicle.motor_time_constant() {
        let _ = writeln!(
            out,
            "  Motor lag: the effective voltage follows the command with a first-order lag, tau = {} s.",
            num(tau)
        );
    }
    for what in not_carried(vehicle) {
        let _ = writeln!(out, "  Not carried: {}.", comment(&what));
    }
    for (name, reason) in non_physical_parts(vehicle) {
        let _ = writeln!(
            out,
            "  NON-PHYSICAL INERTIA: part '{}' breaks the triangle inequality A + B >= C, written exactly \
             ({}). MuJoCo refuses such a body: compile with a physical placeholder, then write the exact \
             inertia into the compiled model (docs/interop.md).",
            name,
            comment(&reason)
        );
    }
    let _ = writeln!(out, "-->");
    out
}

/// The free body's name: `vehicle`, or with as many `_` appended as make
/// it no part's (MuJoCo's body names are unique).
pub(crate) fn free_body_name(vehicle: &Vehicle) -> String {
    let mut name = String::from("vehicle");
    while vehicle.parts().iter().any(|p| p.name == name) {
        name.push('_');
    }
    name
}

/// What MJCF has no element for, as user data MuJoCo keeps and `quadcog
/// import` reads back: the reasons of non-physical inertias and `[aero]`.
fn custom(out: &mut String, vehicle: &Vehicle) {
    let flagged = non_physical_parts(vehicle);
    let aero = vehicle.spec().aero;
    if flagged.is_empty() && aero.is_none() {
        return;
    }
    let p = crate::QUADCOG_CUSTOM_PREFIX;
    let _ = writeln!(out, "  <custom>");
    for (name, reason) in flagged {
        let _ = writeln!(
            out,
            "    <text name=\"{}\" data=\"{}\"/>",
            attr(&format!("{p}non_physical_inertia:{name}")),
            attr(&reason)
        );
    }
    if let Some(a) = aero {
        let _ = writeln!(out, "    <numeric name=\"{p}aero:rotor_drag\" data=\"{}\"/>", num(a.rotor_drag));
        for (key, v) in [("drag_area", a.drag_area), ("centre_of_pressure", a.centre_of_pressure)] {
            let _ = writeln!(
                out,
                "    <numeric name=\"{p}aero:{key}\" data=\"{}\"/>",
                vec3(&nalgebra::Vector3::from(v))
            );
        }
        let _ = writeln!(out, "    <numeric name=\"{p}aero:air_density\" data=\"{}\"/>", num(a.air_density));
    }
    let _ = writeln!(out, "  </custom>");
}

/// The vehicle (its payload, if any, aboard) as MJCF; `source` names
/// where it came from in the header.
pub fn to_mjcf(vehicle: &Vehicle, source: &str) -> String {
    let act = vehicle.actuator();
    let mut out = String::new();
    out.push_str(&header(vehicle, source, "MJCF"));
    let _ = writeln!(out, "<mujoco model=\"{}\">", attr(vehicle.name()));
    // No mass or inertia bound: the exact numbers stay; the free joint's
    // velocities are of O in {G} (alignfree off).
    let _ = writeln!(
        out,
        "  <compiler angle=\"radian\" alignfree=\"false\" boundmass=\"0\" boundinertia=\"0\" autolimits=\"true\"/>"
    );
    let _ = writeln!(out, "  <option timestep=\"0.0001\" integrator=\"RK4\" gravity=\"0 0 -9.81\">");
    let _ = writeln!(out, "    <flag contact=\"disable\"/>");
    let _ = writeln!(out, "  </option>");
    let _ = writeln!(out, "  <worldbody>");
    let _ = writeln!(out, "    <body name=\"{}\" pos=\"0 0 0\">", attr(&free_body_name(vehicle)));
    let _ = writeln!(out, "      <freejoint name=\"root\"/>");
    let flagged = non_physical_parts(vehicle);
    for part in vehicle.parts() {
        let I = &part.I_Acm_B;
        let [xx, xy, xz, yy, yz, zz] = tensor_entries(I);
        let inertia = if is_diagonal(I) {
            format!("diaginertia=\"{xx} {yy} {zz}\"")
        } else {
            format!("fullinertia=\"{xx} {yy} {zz} {xy} {xz} {yz}\"")
        };
        if flagged.iter().any(|(name, _)| *name == part.name) {
            let _ = writeln!(out, "      <!-- NON-PHYSICAL INERTIA (see the header): written exactly -->");
        }
        let _ = writeln!(out, "      <body name=\"{}\" pos=\"{}\">", attr(&part.name), vec3(&part.p_OAcm_B));
        let _ = writeln!(out, "        <inertial pos=\"0 0 0\" mass=\"{}\" {inertia}/>", num(part.mass));
        let _ = writeln!(out, "      </body>");
    }
    for r in vehicle.rotors() {
        let _ = writeln!(out, "      <site name=\"rotor_{}\" pos=\"{}\"/>", r.index, vec3(&r.p_OJ_B));
    }
    let _ = writeln!(out, "    </body>");
    let _ = writeln!(out, "  </worldbody>");
    let _ = writeln!(out, "  <actuator>");
    let dynamics = match vehicle.motor_time_constant() {
        Some(tau) => format!(" dyntype=\"filter\" dynprm=\"{}\"", num(tau)),
        None => String::new(),
    };
    let range = format!("ctrlrange=\"{} {}\"", num(act.v_min), num(act.v_max));
    for r in vehicle.rotors() {
        let i = r.index;
        let _ = writeln!(
            out,
            "    <general name=\"thrust_{i}\" site=\"rotor_{i}\" gear=\"0 0 1 0 0 0\" gainprm=\"{}\" \
             biastype=\"affine\" biasprm=\"{}\" {range}{dynamics}/>",
            num(act.a),
            num(act.b)
        );
        let _ = writeln!(
            out,
            "    <general name=\"reaction_{i}\" site=\"rotor_{i}\" gear=\"0 0 0 0 0 {}\" gainprm=\"{}\" \
             biastype=\"affine\" biasprm=\"{}\" {range}{dynamics}/>",
            num(r.reaction_sign),
            num(act.c),
            num(act.d)
        );
    }
    let _ = writeln!(out, "  </actuator>");
    custom(&mut out, vehicle);
    let _ = writeln!(out, "</mujoco>");
    out
}
