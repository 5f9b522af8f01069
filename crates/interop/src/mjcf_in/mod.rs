//! A vehicle read from an MJCF file, as MuJoCo's compiler reads it.
//!
//! The vehicle is the body with the free joint and its subtree; every
//! body below it is welded to it. Mass properties come from `<inertial>`
//! elements, or from the geoms as MuJoCo computes them (`inertiafromgeom`,
//! `mass` or `density`, the primitive shapes); `default` classes,
//! `childclass`, `pos`, `quat`, `axisangle`, `euler` (with `eulerseq`),
//! `xyaxes`, `zaxis` and `fromto` are followed, angles in the compiler's
//! unit. The rotors are the sites that thrust actuators (`motor` or
//! `general`) drive: the gear gives the thrust axis and the moment about
//! it per unit of control, gain and bias give `F = a u + b` and
//! `M = s (c u + d)`, `ctrlrange` the command's limits, `dyntype="filter"`
//! the motor lag. [`Mjcf`] keeps each rotor as the file states it (its own
//! axis, gains and range), so that `quadcog check` can judge a file that
//! the vehicle schema cannot hold; [`Mjcf::to_spec`] is the vehicle
//! description, refused in one line where the schema cannot carry it.
//!
//! The choices where MuJoCo's documentation is silent are in
//! docs/interop.md; the CI compiles the test files in MuJoCo and compares
//! (scripts/mujoco_check.py).

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use quadcog_vehicle::mass::satisfies_triangle_inequality;
use quadcog_vehicle::{
    Actuator, AeroSpec, InertiaTensorSpec, MotorSpec, PartSpec, RotorAction, RotorSpec,
    SEA_LEVEL_AIR_DENSITY, VehicleSpec, principal_moments,
};

use crate::InteropError;
use crate::dom::{self, Element};
use crate::xml::shorts;
use quadcog_input::short;

/// The prefix of quadcog's own entries in an MJCF `<custom>` section:
/// `quadcog:non_physical_inertia:<part>` (text, the reason),
/// `quadcog:aero:<field>` (numeric), which `quadcog export` writes and
/// MuJoCo keeps as user data.
pub const QUADCOG_CUSTOM_PREFIX: &str = "quadcog:";

/// How far two rotors' thrust axes, or a thrust axis and the body z, may
/// differ (each component of the difference of unit vectors) and still be
/// one axis: a few ulps of a quaternion turned into a matrix.
pub const MJCF_AXIS_TOLERANCE: f64 = 1e-12;

/// MuJoCo's default density of a geom, kg/m^3 (water).
pub(super) const DEFAULT_DENSITY: f64 = 1000.0;

/// One rotor as the file states it: the site, its actuators, and what
/// one unit of control does there, in {B}.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfRotor {
    /// The site's name.
    pub site: String,
    /// The actuators that drive it (one, or a thrust and a torque).
    pub actuators: Vec<String>,
    /// What one unit of control does there (the site is the propeller
    /// joint `J_i`).
    pub action: RotorAction,
    /// The first-order lag of the control, s, when the actuator filters.
    pub time_constant: Option<f64>,
}

/// An MJCF vehicle as the file states it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mjcf {
    /// The model's name.
    pub model: String,
    /// The free body's name.
    pub body: String,
    /// Every body and geom with mass in the free body's subtree, at O in {B}.
    pub parts: Vec<PartSpec>,
    /// The rotors, in motor order.
    pub rotors: Vec<MjcfRotor>,
    /// `[aero]` from quadcog's `<custom>` entries, when the file has them.
    pub aero: Option<AeroSpec>,
    /// What the vehicle cannot carry, one line each.
    pub not_carried: Vec<String>,
}

pub(super) type Attributes = BTreeMap<String, String>;

mod actuators;
mod custom;
mod defaults;
mod not_carried;
mod reader;
mod spec;
mod walk;

use actuators::*;
use custom::*;
use defaults::*;
use not_carried::*;
use reader::*;
use walk::*;

/// The root `<mujoco>` of `text` read into an [`Mjcf`]; `rotor_sites`
/// names the rotor sites in motor order (default: the order of their first
/// actuator in the file). `origin` names the file in errors. The stages:
/// the compiler and the default classes, quadcog's custom entries, the
/// vehicle's subtree, its rotors, what it does not carry.
pub fn read_mjcf(text: &str, origin: &str, rotor_sites: Option<&[String]>) -> Result<Mjcf, InteropError> {
    let root = dom::parse(text, origin)?;
    if root.name != "mujoco" {
        return Err(InteropError::element(
            origin,
            format!("<{}>", root.name),
            "is not <mujoco>: not an MJCF file",
        ));
    }
    let mut not_carried = Vec::new();
    let reader = Reader::of(&root, origin, &mut not_carried)?;
    let r = &reader;
    // Anywhere in the file (in <worldbody>, <actuator> or <default> it was
    // skipped without a word): what it would bring in is not read.
    if let Some((child, parent)) = root.find_descendant(&["include", "replicate", "attach"]) {
        return Err(r.error(
            &format!("<{}> in <{parent}>", child.name),
            "is not read: flatten the model first (MuJoCo's `mj_saveLastXML` writes one file)",
        ));
    }
    let custom = Custom::read(&root, r)?;
    let (body, scenery) = the_vehicle(&root, r)?;
    let body_name = body.get("name").unwrap_or("vehicle").to_owned();
    let mut walk = Walk::new(r);
    walk.body(body, Frame::B, MAIN, true)?;
    let Walk { mut parts, sites, meshes, colliding, outside_group, joints, .. } = walk;
    if outside_group > 0 {
        let [lo, hi] = r.compiler.group_range;
        not_carried.push(format!(
            "{outside_group} geoms of groups outside <compiler inertiagrouprange=\"{lo} {hi}\">: no mass or \
             inertia, as in MuJoCo"
        ));
    }
    check_inertias(&mut parts, &custom.acknowledged, r)?;
    if parts.is_empty() {
        return Err(r.error(&format!("body '{body_name}'"), "and its subtree have no mass"));
    }
    let rotors = rotors(&root, r, &sites, rotor_sites, &mut not_carried)?;
    tally(&root, r, Seen { meshes, colliding, scenery, joints: &joints }, &mut not_carried)?;
    Ok(Mjcf {
        model: root.get("model").unwrap_or("mjcf").to_owned(),
        body: body_name,
        parts,
        rotors,
        aero: custom.aero(r)?,
        not_carried,
    })
}
