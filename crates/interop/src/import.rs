//! A vehicle description from a URDF: the parts from the links'
//! `<inertial>` elements, expressed at O (the root link's frame) through
//! the chain of fixed joints, the rotor points from named links' frames,
//! and everything a URDF does not say (the actuator map, the reaction
//! signs, `[motor]`, `[aero]`) from a vehicle file the new one is like.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Matrix3, Rotation3, Vector3};
use quadcog_vehicle::mass::satisfies_triangle_inequality;
use quadcog_vehicle::{InertiaTensorSpec, PartSpec, RotorSpec, VehicleSpec, principal_moments, rotation_rpy};
use quick_xml::events::{BytesStart, Event};

use crate::InteropError;
use crate::xml::shorts;

/// How far a rotor link's z axis may point from the body z axis (each
/// component of the difference of unit vectors): rounding of the rpy of a
/// chain of joints, a few ulps; anything larger is a tilted rotor, which
/// the actuator model (thrust along z of {B}) cannot represent.
pub const ROTOR_AXIS_TOLERANCE: f64 = 1e-12;

/// What the event scan of the raw text finds that the URDF parser does not
/// report: which links have an `<inertial>`, and quadcog's own
/// `non_physical_inertia` acknowledgements.
#[derive(Debug, Default)]
struct Scan {
    with_inertial: BTreeSet<String>,
    non_physical: BTreeMap<String, String>,
}

fn attribute(e: &BytesStart<'_>, key: &str) -> Option<String> {
    e.try_get_attribute(key).ok().flatten().and_then(|a| a.unescape_value().ok()).map(|v| v.into_owned())
}

/// `names` joined for a message: the first ten, then how many more.
fn listed(names: &[&str]) -> String {
    const SHOWN: usize = 10;
    let head = names[..names.len().min(SHOWN)].join(", ");
    match names.len().checked_sub(SHOWN) {
        Some(more) if more > 0 => format!("{head} and {more} more"),
        _ => head,
    }
}

/// The farthest a URDF origin may place a link or its centre of mass from
/// its parent's frame, m: a kilometre is no vehicle's.
pub const MAX_ORIGIN_DISTANCE: f64 = 1e3;
/// The largest roll, pitch or yaw of a URDF origin, rad: a few turns; far
/// beyond, the angle's sine and cosine lose every digit.
pub const MAX_ORIGIN_ANGLE: f64 = 100.0;

/// Why `pose` cannot place a part: a non-finite or absurd number.
fn pose_problem(pose: &urdf_rs::Pose) -> Option<String> {
    let (xyz, rpy) = (*pose.xyz, *pose.rpy);
    if xyz.iter().chain(&rpy).any(|x| !x.is_finite()) {
        return Some(format!("<origin> has a non-finite number: xyz {xyz:?}, rpy {rpy:?}"));
    }
    // hypot: the norm of 1e300 m is 1e300, not an overflow.
    let distance = xyz.iter().fold(0.0, |d: f64, &x| d.hypot(x));
    if distance > MAX_ORIGIN_DISTANCE {
        return Some(format!(
            "<origin xyz> is {} m from its parent's frame, more than {MAX_ORIGIN_DISTANCE} m",
            quadcog_input::short(distance)
        ));
    }
    rpy.iter().find(|a| a.abs() > MAX_ORIGIN_ANGLE).map(|a| {
        format!("<origin rpy> has {} rad, more than {MAX_ORIGIN_ANGLE} rad", quadcog_input::short(*a))
    })
}

/// How deep a URDF's elements may nest: `robot > link > visual > geometry >
/// mesh` is five; the XML readers below recurse per level, and a file
/// nested thousands deep would overflow the stack.
pub const MAX_XML_DEPTH: usize = 64;

/// The longest attribute value a URDF may hold, in bytes: its values are
/// three numbers, a name or a mesh's path; one of 63 MiB (33 million
/// numbers in an `xyz`) took the parser 586 MB to refuse.
pub const MAX_URDF_ATTRIBUTE_BYTES: usize = 4096;

/// Ok unless an attribute of `e` is longer than
/// [`MAX_URDF_ATTRIBUTE_BYTES`]; checked before the URDF is parsed.
fn short_attributes(e: &BytesStart<'_>, origin: &str, at: u64) -> Result<(), InteropError> {
    match e.attributes().flatten().find(|a| a.value.len() > MAX_URDF_ATTRIBUTE_BYTES) {
        Some(a) => Err(InteropError::Parse {
            format: "URDF",
            origin: origin.to_owned(),
            problem: format!(
                "at byte {at}: <{} {}> is {} bytes, more than {MAX_URDF_ATTRIBUTE_BYTES} (a URDF's attribute is a few \
                 numbers, a name or a path)",
                String::from_utf8_lossy(e.name().as_ref()),
                String::from_utf8_lossy(a.key.as_ref()),
                a.value.len()
            ),
        }),
        None => Ok(()),
    }
}

fn scan(text: &str, origin: &str) -> Result<Scan, InteropError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut out = Scan::default();
    // The names of the open elements, and the link's name while a link
    // (a child of <robot>) is open.
    let mut stack: Vec<Vec<u8>> = Vec::new();
    let mut link: Option<String> = None;
    loop {
        let event = reader.read_event().map_err(|e| InteropError::Parse {
            format: "URDF",
            origin: origin.to_owned(),
            problem: format!("at byte {}: {e}", reader.buffer_position()),
        })?;
        if let Event::Start(e) | Event::Empty(e) = &event {
            short_attributes(e, origin, reader.buffer_position())?;
        }
        match event {
            Event::Start(e) => {
                if stack.len() >= MAX_XML_DEPTH {
                    return Err(InteropError::Parse {
                        format: "URDF",
                        origin: origin.to_owned(),
                        problem: format!(
                            "at byte {}: elements nested more than {MAX_XML_DEPTH} deep (a URDF is about 5)",
                            reader.buffer_position()
                        ),
                    });
                }
                let name = e.name().as_ref().to_vec();
                if stack.len() == 1 && name == b"link" {
                    link = attribute(&e, "name");
                } else if name == b"inertial"
                    && let Some(l) = &link
                {
                    out.with_inertial.insert(l.clone());
                }
                stack.push(name);
            }
            Event::Empty(e) => {
                let name = e.name();
                if name.as_ref() == b"inertial"
                    && let Some(l) = &link
                {
                    out.with_inertial.insert(l.clone());
                }
                if name.as_ref() == b"quadcog:non_physical_inertia"
                    && let Some(l) = attribute(&e, "link")
                {
                    out.non_physical.insert(l, attribute(&e, "reason").unwrap_or_default());
                }
            }
            Event::End(_) => {
                stack.pop();
                if stack.len() == 1 {
                    link = None;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

/// A link's pose in the root frame: where its origin is, and how it is
/// turned.
#[derive(Debug, Clone, Copy)]
struct Frame {
    p: Vector3<f64>,
    R: Matrix3<f64>,
}

fn pose_frame(pose: &urdf_rs::Pose) -> Frame {
    let (xyz, rpy) = (Vector3::from(*pose.xyz), Vector3::from(*pose.rpy));
    let R = if rpy == Vector3::zeros() { Matrix3::identity() } else { rotation_rpy(&rpy) };
    Frame { p: xyz, R }
}

fn compose(a: &Frame, b: &Frame) -> Frame {
    Frame { p: a.p + a.R * b.p, R: a.R * b.R }
}

/// The parts, rotors and sections of a vehicle description read from the
/// URDF `text` (`origin` names it in errors) with the actuator, reaction
/// signs, `[motor]`, `[aero]` and their acknowledgements of `like`; the
/// rotor points are the frames of the links `rotors` names, in motor
/// order. The result still goes through the vehicle's validation.
pub fn from_urdf(
    text: &str,
    origin: &str,
    like: &VehicleSpec,
    rotors: &[String; 4],
) -> Result<VehicleSpec, InteropError> {
    let scanned = scan(text, origin)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| InteropError::Parse {
        format: "URDF",
        origin: origin.to_owned(),
        problem: e.to_string().replace('\n', " "),
    })?;
    let element = |what: String, problem: String| InteropError::element(origin, what, problem);
    fixed_joints(&robot, origin)?;
    let tree = Tree::of(&robot, origin)?;
    let rotor_names: Vec<&str> = rotors.iter().map(String::as_str).collect();
    rotor_links(&rotor_names, &tree, origin)?;
    let mut parts = Vec::new();
    let root_link = robot.links.iter().filter(|l| l.name == tree.root);
    for link in root_link.chain(robot.links.iter().filter(|l| l.name != tree.root)) {
        parts.extend(part(link, &robot, &tree, &scanned, &rotor_names, origin)?);
    }
    if parts.is_empty() {
        return Err(element("robot".into(), "has no link with a mass".into()));
    }
    let rotor_specs = rotor_specs(&rotor_names, &tree, like, origin)?;
    // The `[implausible]` keys of the `--like` file that carry over: those
    // of its `[motor]` and `[aero]` sections (its part positions are not
    // the new vehicle's).
    let implausible = like
        .implausible
        .iter()
        .filter(|(k, _)| quadcog_vehicle::BOUNDED_SECTION_FIELDS.contains(&k.as_str()))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    Ok(VehicleSpec {
        name: robot.name.clone(),
        description: format!(
            "Imported from {origin} (URDF robot '{}') by quadcog import, rotors {}; the actuator, the \
             reaction signs{}{} from the vehicle '{}'.",
            robot.name,
            rotor_names.join(", "),
            if like.motor.is_some() { ", [motor]" } else { "" },
            if like.aero.is_some() { ", [aero]" } else { "" },
            like.name
        ),
        parts,
        rotors: rotor_specs,
        actuator: like.actuator,
        motor: like.motor,
        aero: like.aero,
        implausible,
    })
}

/// Every joint is fixed and posed in finite numbers: the vehicle is one
/// rigid body.
fn fixed_joints(robot: &urdf_rs::Robot, origin: &str) -> Result<(), InteropError> {
    let element = |what: String, problem: String| InteropError::element(origin, what, problem);
    for joint in &robot.joints {
        if let Some(problem) = pose_problem(&joint.origin) {
            return Err(element(format!("joint '{}'", joint.name), problem));
        }
        if !matches!(joint.joint_type, urdf_rs::JointType::Fixed) {
            return Err(element(
                format!("joint '{}'", joint.name),
                format!(
                    "is {:?}: only fixed joints can be imported (the vehicle is one rigid body; a spinning \
                     propeller's joint is fixed here, its speed is the actuator's business)",
                    joint.joint_type
                )
                .to_lowercase(),
            ));
        }
    }
    Ok(())
}

/// The links as one tree: each name once, every joint between two links,
/// each link the child of one joint at most, one root, and each link's
/// frame in the root's.
struct Tree<'u> {
    /// The links' names, in the file's order.
    names: Vec<&'u str>,
    /// The root link's name.
    root: &'u str,
    /// Each link's frame in the root's, through the fixed joints.
    frames: BTreeMap<&'u str, Frame>,
}

impl<'u> Tree<'u> {
    /// The tree of `robot`'s links, or the one line saying why they are none.
    fn of(robot: &'u urdf_rs::Robot, origin: &str) -> Result<Self, InteropError> {
        let element = |what: String, problem: String| InteropError::element(origin, what, problem);
        // A vehicle is one tree of links: each name once, every joint between
        // two links, each link the child of one joint at most, one root, and
        // every link reached from it (a link left over sits on a cycle). One
        // pass over the joints and one walk from the root: linear in the file.
        let mut names: Vec<&str> = Vec::with_capacity(robot.links.len());
        let mut known: BTreeSet<&str> = BTreeSet::new();
        for l in &robot.links {
            if !known.insert(l.name.as_str()) {
                return Err(element(
                    format!("link '{}'", l.name),
                    "is defined twice: a link's name is its key".into(),
                ));
            }
            names.push(l.name.as_str());
        }
        let mut parent_joint: BTreeMap<&str, &str> = BTreeMap::new();
        let mut children: BTreeMap<&str, Vec<&urdf_rs::Joint>> = BTreeMap::new();
        for joint in &robot.joints {
            for link in [&joint.parent.link, &joint.child.link] {
                if !known.contains(link.as_str()) {
                    return Err(element(
                        format!("joint '{}'", joint.name),
                        format!("names no link '{link}'"),
                    ));
                }
            }
            if let Some(other) = parent_joint.insert(joint.child.link.as_str(), joint.name.as_str()) {
                return Err(element(
                    format!("link '{}'", joint.child.link),
                    format!(
                        "is the child of two joints ('{other}' and '{}'): a vehicle is one tree",
                        joint.name
                    ),
                ));
            }
            children.entry(joint.parent.link.as_str()).or_default().push(joint);
        }
        let roots: Vec<&str> = names.iter().copied().filter(|n| !parent_joint.contains_key(n)).collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => {
                return Err(element(
                    "robot".into(),
                    "has no root link (every link is a joint's child)".into(),
                ));
            }
            _ => {
                return Err(element(
                    "robot".into(),
                    format!("has {} root links ({}): a vehicle is one tree", roots.len(), listed(&roots)),
                ));
            }
        };
        // Each link's frame in the root's, through the fixed joints.
        let mut frames: BTreeMap<&str, Frame> = BTreeMap::new();
        frames.insert(root, Frame { p: Vector3::zeros(), R: Matrix3::identity() });
        let mut queue = std::collections::VecDeque::from([root]);
        while let Some(link) = queue.pop_front() {
            let at = frames[link];
            for joint in children.get(link).into_iter().flatten() {
                let child = joint.child.link.as_str();
                frames.insert(child, compose(&at, &pose_frame(&joint.origin)));
                queue.push_back(child);
            }
        }
        if let Some(left) = names.iter().find(|n| !frames.contains_key(*n)) {
            return Err(element(
                format!("link '{left}'"),
                format!(
                    "is not reached from the root link '{root}': its joints form a cycle (through '{}')",
                    parent_joint.get(left).copied().unwrap_or_default()
                ),
            ));
        }
        Ok(Tree { names, root, frames })
    }
}

/// The four rotor links exist, each named for one motor.
fn rotor_links(rotor_names: &[&str], tree: &Tree, origin: &str) -> Result<(), InteropError> {
    let element = |what: String, problem: String| InteropError::element(origin, what, problem);
    let names = &tree.names;
    for (i, name) in rotor_names.iter().enumerate() {
        if !names.contains(name) {
            return Err(element(
                format!("rotor link '{name}' (motor {})", i + 1),
                format!("does not exist; the links are {}", listed(names)),
            ));
        }
        if rotor_names[..i].contains(name) {
            return Err(element(format!("rotor link '{name}'"), "is named for two motors".into()));
        }
    }
    Ok(())
}

/// The part a link is (none for a massless link, or a rotor's or the
/// root's frame without an `<inertial>`), at its place in the root's frame.
fn part(
    link: &urdf_rs::Link,
    robot: &urdf_rs::Robot,
    tree: &Tree,
    scanned: &Scan,
    rotor_names: &[&str],
    origin: &str,
) -> Result<Option<PartSpec>, InteropError> {
    let element = |what: String, problem: String| InteropError::element(origin, what, problem);
    let root = tree.root;
    let name = link.name.as_str();
    let what = format!("link '{name}'");
    if !scanned.with_inertial.contains(name) {
        if rotor_names.contains(&name) || (name == root && robot.links.len() > 1) {
            // A rotor's or the root's frame may be massless.
            return Ok(None);
        }
        return Err(element(
            what,
            "has no <inertial>: its mass is unknown (give it one, with mass 0 for a frame)".into(),
        ));
    }
    let inertial = &link.inertial;
    let mass = inertial.mass.value;
    if !mass.is_finite() || mass < 0.0 {
        return Err(element(
            what,
            format!("<mass value> must be a finite non-negative number, got {}", quadcog_input::short(mass)),
        ));
    }
    if mass == 0.0 {
        return Ok(None);
    }
    if let Some(problem) = pose_problem(&inertial.origin) {
        return Err(element(format!("{what} <inertial>"), problem));
    }
    let frame = tree.frames[name];
    let at = compose(&frame, &pose_frame(&inertial.origin));
    let i = &inertial.inertia;
    let tensor = InertiaTensorSpec { ixx: i.ixx, iyy: i.iyy, izz: i.izz, ixy: i.ixy, ixz: i.ixz, iyz: i.iyz };
    if tensor.entries().iter().any(|x| !x.is_finite()) {
        return Err(element(
            what,
            format!("<inertia> has a non-finite entry: {}", shorts(&tensor.entries())),
        ));
    }
    let moments = principal_moments(&tensor.matrix());
    let zero = tensor.entries().iter().all(|&x| x == 0.0);
    if !zero && moments.iter().any(|&m| m <= 0.0) {
        return Err(element(
            what,
            format!(
                "<inertia> is not positive definite (principal moments {}); a point mass has \
                 every entry 0",
                shorts(&moments)
            ),
        ));
    }
    let non_physical_inertia = match (satisfies_triangle_inequality(&moments), scanned.non_physical.get(name))
    {
        (true, _) => None,
        (false, Some(reason)) => Some(reason.clone()),
        (false, None) => {
            return Err(element(
                what,
                format!(
                    "<inertia> principal moments {} break the triangle inequality A + B >= C \
                     (no mass distribution has them); a file written by quadcog export says why in \
                     <quadcog:non_physical_inertia>",
                    shorts(&moments)
                ),
            ));
        }
    };
    let orientation = (at.R != Matrix3::identity()).then(|| {
        let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(at.R).euler_angles();
        [roll, pitch, yaw]
    });
    Ok(Some(PartSpec {
        name: name.to_owned(),
        mass,
        position: at.p.into(),
        shape: None,
        inertia: None,
        inertia_tensor: Some(tensor),
        orientation,
        non_physical_inertia,
    }))
}

/// Each rotor link's joint in the root's frame, its thrust along z of
/// {B}, and the `--like` vehicle's reaction sign for its motor.
fn rotor_specs(
    rotor_names: &[&str],
    tree: &Tree,
    like: &VehicleSpec,
    origin: &str,
) -> Result<Vec<RotorSpec>, InteropError> {
    let element = |what: String, problem: String| InteropError::element(origin, what, problem);
    let (root, frames) = (tree.root, &tree.frames);
    let mut rotor_specs = Vec::new();
    for (i, name) in rotor_names.iter().enumerate() {
        let Some(frame) = frames.get(name) else {
            return Err(element(
                format!("rotor link '{name}'"),
                format!("is not connected to the root '{root}'"),
            ));
        };
        let z = frame.R * Vector3::z();
        if (z - Vector3::z()).amax() > ROTOR_AXIS_TOLERANCE {
            return Err(element(
                format!("rotor link '{name}'"),
                format!(
                    "its z axis is {} in the root frame, not the body z axis: thrust acts along \
                     z of {{B}} only",
                    shorts(z.as_slice())
                ),
            ));
        }
        let index = i as u32 + 1;
        let like_rotor = like.rotors.iter().find(|r| r.index == index).ok_or_else(|| {
            element(format!("rotor link '{name}'"), format!("the --like vehicle has no rotor {index}"))
        })?;
        rotor_specs.push(RotorSpec {
            index,
            joint: frame.p.into(),
            reaction_sign: like_rotor.reaction_sign,
            motor: None,
            propeller: None,
            spin: None,
        });
    }
    Ok(rotor_specs)
}
