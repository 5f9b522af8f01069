//! The vehicle as a URDF for ROS tools (and PyBullet, Gazebo, MuJoCo).
//!
//! The root link `base` is {B} at O and has no mass; each part is a link
//! whose frame sits at the part's centre of mass (a fixed joint from
//! `base`, no rotation), with its `<inertial>` mass and full inertia in
//! {B}; a massless link `rotor_<i>` sits at each propeller joint J_i. What
//! URDF has no element for (the actuator map, the reaction signs, the
//! motor lag, the non-physical acknowledgements) is written in elements of
//! the [`QUADCOG_URDF_NAMESPACE`], which URDF readers skip.

use std::fmt::Write;

use crate::InteropError;
use crate::mjcf::{header, non_physical_parts};
use crate::xml::{attr, num, tensor_entries, vec3};
use quadcog_vehicle::Vehicle;

/// The namespace of quadcog's extension elements in an exported URDF.
pub const QUADCOG_URDF_NAMESPACE: &str = "https://example.invalid/quadcog/urdf";

/// The rotor links an exported URDF has, in motor order, unless a part
/// has one of these names (then `_` is appended until none has): what
/// `quadcog import --rotors` names to read one back, and what the file's
/// `<quadcog:rotor>` elements say.
pub const EXPORTED_ROTOR_LINKS: [&str; 4] = ["rotor_1", "rotor_2", "rotor_3", "rotor_4"];

/// The root link of an exported URDF, {B} at O, unless a part has this
/// name (then `_` is appended until none has).
pub(crate) const ROOT_LINK: &str = "base";

/// The names export gives the root and the rotor links: the defaults,
/// each with `_` appended until no part has it, so that no generated name
/// clashes with a part's (which an imported file may have: a ROS URDF's
/// root link is often `base`).
fn link_names(vehicle: &Vehicle) -> (String, [String; 4]) {
    let taken = |n: &str| vehicle.parts().iter().any(|p| p.name == n);
    let free = |base: &str| {
        let mut name = base.to_owned();
        while taken(&name) {
            name.push('_');
        }
        name
    };
    (free(ROOT_LINK), EXPORTED_ROTOR_LINKS.map(free))
}

/// The rotor links, in motor order, that a URDF written by `quadcog
/// export` names in its `<quadcog:rotor>` elements; `None` for any other
/// URDF (then `quadcog import --rotors` names them).
pub fn exported_rotor_links(text: &str) -> Option<[String; 4]> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut links: [Option<String>; 4] = Default::default();
    loop {
        match reader.read_event().ok()? {
            quick_xml::events::Event::Empty(e) if e.name().as_ref() == b"quadcog:rotor" => {
                let get = |k: &str| {
                    e.try_get_attribute(k)
                        .ok()
                        .flatten()
                        .and_then(|a| a.unescape_value().ok())
                        .map(|v| v.into_owned())
                };
                let index: usize = get("index")?.parse().ok()?;
                *links.get_mut(index.checked_sub(1)?)? = Some(get("link")?);
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
    }
    let [a, b, c, d] = links;
    Some([a?, b?, c?, d?])
}

/// A fixed joint from the root `root` to the link `child` (both
/// attribute-escaped names) at `p` from O.
fn fixed_joint(out: &mut String, root: &str, child: &str, p: &nalgebra::Vector3<f64>) {
    let _ = writeln!(out, "  <joint name=\"{child}_joint\" type=\"fixed\">");
    let _ = writeln!(out, "    <parent link=\"{root}\"/>");
    let _ = writeln!(out, "    <child link=\"{child}\"/>");
    let _ = writeln!(out, "    <origin xyz=\"{}\" rpy=\"0 0 0\"/>", vec3(p));
    let _ = writeln!(out, "  </joint>");
}

/// The vehicle (its payload, if any, aboard) as URDF; `source` names where
/// it came from in the header. The root and rotor links get names no part
/// has.
pub fn to_urdf(vehicle: &Vehicle, source: &str) -> Result<String, InteropError> {
    let (root, rotor_links) = link_names(vehicle);
    let root = attr(&root);
    let rotor_links = rotor_links.map(|l| attr(&l));
    let act = vehicle.actuator();
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    out.push_str(&header(vehicle, source, "URDF"));
    let _ =
        writeln!(out, "<robot name=\"{}\" xmlns:quadcog=\"{QUADCOG_URDF_NAMESPACE}\">", attr(vehicle.name()));
    let _ = writeln!(out, "  <!-- {{B}} at O: the root link carries no mass -->");
    let _ = writeln!(out, "  <link name=\"{root}\"/>");
    for part in vehicle.parts() {
        let I = &part.I_Acm_B;
        let name = attr(&part.name);
        let _ = writeln!(out, "  <link name=\"{name}\">");
        let _ = writeln!(out, "    <inertial>");
        let _ = writeln!(out, "      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>");
        let _ = writeln!(out, "      <mass value=\"{}\"/>", num(part.mass));
        let [xx, xy, xz, yy, yz, zz] = tensor_entries(I);
        let _ = writeln!(
            out,
            "      <inertia ixx=\"{xx}\" ixy=\"{xy}\" ixz=\"{xz}\" iyy=\"{yy}\" iyz=\"{yz}\" izz=\"{zz}\"/>"
        );
        let _ = writeln!(out, "    </inertial>");
        let _ = writeln!(out, "  </link>");
        fixed_joint(&mut out, &root, &name, &part.p_OAcm_B);
    }
    for (r, link) in vehicle.rotors().iter().zip(&rotor_links) {
        let _ = writeln!(out, "  <!-- propeller joint J_{}: thrust along this link's z -->", r.index);
        let _ = writeln!(out, "  <link name=\"{link}\"/>");
        fixed_joint(&mut out, &root, link, &r.p_OJ_B);
    }
    let _ = writeln!(out, "  <!-- quadcog's extension: URDF readers skip these elements -->");
    let lag = match vehicle.motor_time_constant() {
        Some(tau) => format!(" time_constant=\"{}\"", num(tau)),
        None => String::new(),
    };
    let _ = writeln!(
        out,
        "  <quadcog:actuator a=\"{}\" b=\"{}\" c=\"{}\" d=\"{}\" v_min=\"{}\" v_max=\"{}\"{lag}/>",
        num(act.a),
        num(act.b),
        num(act.c),
        num(act.d),
        num(act.v_min),
        num(act.v_max)
    );
    for (r, link) in vehicle.rotors().iter().zip(&rotor_links) {
        let _ = writeln!(
            out,
            "  <quadcog:rotor index=\"{}\" link=\"{link}\" reaction_sign=\"{}\"/>",
            r.index,
            num(r.reaction_sign)
        );
    }
    for (name, reason) in non_physical_parts(vehicle) {
        let _ = writeln!(
            out,
            "  <quadcog:non_physical_inertia link=\"{}\" reason=\"{}\"/>",
            attr(&name),
            attr(&reason)
        );
    }
    let _ = writeln!(out, "</robot>");
    Ok(out)
}
