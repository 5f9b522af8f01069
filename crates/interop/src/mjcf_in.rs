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
    ActuatorSpec, AeroSpec, InertiaTensorSpec, MotorSpec, PartSpec, RotorSpec, SEA_LEVEL_AIR_DENSITY,
    VehicleSpec, principal_moments,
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
const DEFAULT_DENSITY: f64 = 1000.0;

/// One rotor as the file states it: the site, its actuators, and what
/// one unit of control does there, in {B}.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfRotor {
    /// The site's name.
    pub site: String,
    /// The actuators that drive it (one, or a thrust and a torque).
    pub actuators: Vec<String>,
    /// The site (the propeller joint J_i) from O, in {B}, m.
    pub p_OJ_B: Vector3<f64>,
    /// The thrust's direction in {B} (a unit vector).
    pub n_B: Vector3<f64>,
    /// Thrust per unit of control, along `n_B`, N/u.
    pub a: f64,
    /// Thrust at zero control, N.
    pub b: f64,
    /// Moment about `n_B` per unit of control, N m/u (its sign is the
    /// reaction sign).
    pub c: f64,
    /// Moment about `n_B` at zero control, N m.
    pub d: f64,
    /// The control's range, u.
    pub range: [f64; 2],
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

type Attributes = BTreeMap<String, String>;

/// The default classes: each class's parent and its element templates
/// (`geom`, `site`, `joint`, `actuator`: every actuator shortcut writes the
/// one actuator template).
#[derive(Default)]
struct Defaults {
    parent: BTreeMap<String, Option<String>>,
    templates: BTreeMap<(String, String), Attributes>,
}

const MAIN: &str = "main";

fn template_kind(element: &str) -> Option<&'static str> {
    match element {
        "geom" => Some("geom"),
        "site" => Some("site"),
        "joint" => Some("joint"),
        "general" | "motor" | "position" | "velocity" | "intvelocity" | "damper" | "cylinder" | "muscle"
        | "adhesion" => Some("actuator"),
        _ => None,
    }
}

impl Defaults {
    fn read(&mut self, e: &Element, parent: Option<&str>, r: &Reader) -> Result<(), InteropError> {
        let class = match parent {
            None => e.get("class").unwrap_or(MAIN).to_owned(),
            Some(_) => e
                .get("class")
                .ok_or_else(|| r.error("<default>", "a nested <default> needs a class"))?
                .to_owned(),
        };
        if self.parent.insert(class.clone(), parent.map(str::to_owned)).is_some() {
            return Err(r.error(&format!("default class '{class}'"), "is defined twice"));
        }
        for child in &e.children {
            if child.name == "default" {
                self.read(child, Some(&class), r)?;
            } else if let Some(kind) = template_kind(&child.name) {
                let t = self.templates.entry((class.clone(), kind.to_owned())).or_default();
                for (k, v) in &child.attributes {
                    t.insert(k.clone(), v.clone());
                }
            }
        }
        Ok(())
    }

    /// The attributes of `e` (a `kind` element) with its class's defaults
    /// beneath them: the class chain from `main` down, then `e`'s own.
    fn resolve(&self, e: &Element, kind: &str, class: &str, r: &Reader) -> Result<Attributes, InteropError> {
        let class = e.get("class").unwrap_or(class);
        if !self.parent.contains_key(class) && class != MAIN {
            return Err(
                r.error(&e.label(0), &format!("names the default class '{class}', which is not defined"))
            );
        }
        let mut chain = vec![class.to_owned()];
        while let Some(Some(p)) = self.parent.get(chain.last().expect("non-empty")) {
            chain.push(p.clone());
        }
        let mut out = Attributes::new();
        for c in chain.iter().rev() {
            if let Some(t) = self.templates.get(&(c.clone(), kind.to_owned())) {
                out.extend(t.iter().map(|(k, v)| (k.clone(), v.clone())));
            }
        }
        out.extend(e.attributes.iter().filter(|(k, _)| k != "class").map(|(k, v)| (k.clone(), v.clone())));
        Ok(out)
    }
}

/// The compiler settings that change what a file means.
struct Compiler {
    degrees: bool,
    eulerseq: String,
    /// `auto`, `true` or `false`.
    inertiafromgeom: String,
    group_range: [i64; 2],
}

struct Reader<'a> {
    origin: &'a str,
    compiler: Compiler,
    defaults: Defaults,
}

/// A frame in {B}: where its origin is and how it is turned; `turned` is
/// false while it is exactly {B}'s orientation (no rounding).
#[derive(Debug, Clone, Copy)]
struct Frame {
    p: Vector3<f64>,
    R: Matrix3<f64>,
    turned: bool,
}

impl Frame {
    const B: Frame = Frame {
        p: Vector3::new(0.0, 0.0, 0.0),
        R: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        turned: false,
    };

    fn then(&self, local: &Frame) -> Frame {
        let p = if self.turned { self.p + self.R * local.p } else { self.p + local.p };
        match (self.turned, local.turned) {
            (false, false) => Frame { p, ..Frame::B },
            (false, true) => Frame { p, R: local.R, turned: true },
            (true, false) => Frame { p, R: self.R, turned: true },
            (true, true) => Frame { p, R: self.R * local.R, turned: true },
        }
    }

    /// A tensor about a point, written in this frame, in {B}.
    fn tensor_in_B(&self, I: &Matrix3<f64>) -> Matrix3<f64> {
        if self.turned { self.R * I * self.R.transpose() } else { *I }
    }
}

/// At most [`ECHO_CHARS`] characters of an attribute's text, for a
/// message (an MJCF `pos` of two million numbers was echoed whole).
fn echo(text: &str) -> std::borrow::Cow<'_, str> {
    quadcog_input::clip(text, ECHO_CHARS)
}

/// Characters of an attribute a message repeats.
const ECHO_CHARS: usize = 40;

impl<'a> Reader<'a> {
    fn error(&self, element: &str, problem: &str) -> InteropError {
        InteropError::element(self.origin, element, problem)
    }

    /// The numbers of an attribute, at most `most` of them: one more is an
    /// error before it is parsed (an attribute of millions of numbers
    /// costs no more than its text).
    fn numbers(&self, what: &str, key: &str, text: &str, most: usize) -> Result<Vec<f64>, InteropError> {
        let mut out = Vec::new();
        for (i, t) in text.split_whitespace().enumerate() {
            if i == most {
                return Err(
                    self.error(what, &format!("{key}=\"{}\" has more than {most} numbers", echo(text)))
                );
            }
            let x = t.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                self.error(what, &format!("{key}=\"{}\": '{}' is not a finite number", echo(text), echo(t)))
            })?;
            out.push(x);
        }
        Ok(out)
    }

    fn fixed<const N: usize>(
        &self,
        what: &str,
        attrs: &Attributes,
        key: &str,
    ) -> Result<Option<[f64; N]>, InteropError> {
        let Some(text) = attrs.get(key) else { return Ok(None) };
        let v = self.numbers(what, key, text, N)?;
        let n = v.len();
        v.try_into()
            .map(Some)
            .map_err(|_| self.error(what, &format!("{key}=\"{}\" has {n} numbers, expected {N}", echo(text))))
    }

    /// The numbers of `key`, the first `N` given and the rest from `fill`
    /// (MuJoCo's `gainprm`, `biasprm`, `dynprm`, `size`).
    fn padded<const N: usize>(
        &self,
        what: &str,
        attrs: &Attributes,
        key: &str,
        fill: [f64; N],
    ) -> Result<[f64; N], InteropError> {
        let Some(text) = attrs.get(key) else { return Ok(fill) };
        let v = self.numbers(what, key, text, N)?;
        let mut out = fill;
        out[..v.len()].copy_from_slice(&v);
        Ok(out)
    }

    fn angle(&self, x: f64) -> f64 {
        if self.compiler.degrees { x.to_radians() } else { x }
    }

    /// The frame of an element from `pos` and its orientation attributes.
    fn frame(&self, what: &str, attrs: &Attributes) -> Result<Frame, InteropError> {
        let p = self.fixed::<3>(what, attrs, "pos")?.map(Vector3::from).unwrap_or_else(Vector3::zeros);
        let given: Vec<&str> = ["quat", "axisangle", "euler", "xyaxes", "zaxis"]
            .into_iter()
            .filter(|k| attrs.contains_key(*k))
            .collect();
        if given.len() > 1 {
            return Err(self
                .error(what, &format!("has {} orientations ({}): give one", given.len(), given.join(", "))));
        }
        let R: Option<Matrix3<f64>> = match given.first().copied() {
            None => None,
            Some("quat") => {
                let [w, x, y, z] = self.fixed::<4>(what, attrs, "quat")?.expect("given");
                if [w, x, y, z] == [1.0, 0.0, 0.0, 0.0] {
                    None
                } else {
                    // Scaled by its largest component first: the norm of
                    // "1e200 1e200 0 0" is inf, and q / inf a zero turn.
                    let scale = [w, x, y, z].iter().fold(0.0_f64, |m, c| m.max(c.abs()));
                    if scale == 0.0 {
                        return Err(self.error(what, "quat is zero"));
                    }
                    let q = nalgebra::Quaternion::new(w / scale, x / scale, y / scale, z / scale);
                    Some(*UnitQuaternion::from_quaternion(q).to_rotation_matrix().matrix())
                }
            }
            Some("axisangle") => {
                let [x, y, z, angle] = self.fixed::<4>(what, attrs, "axisangle")?.expect("given");
                let axis = unit(&Vector3::new(x, y, z))
                    .ok_or_else(|| self.error(what, "axisangle has a zero axis"))?;
                (angle != 0.0).then(|| *Rotation3::from_axis_angle(&axis, self.angle(angle)).matrix())
            }
            Some("euler") => {
                let angles = self.fixed::<3>(what, attrs, "euler")?.expect("given");
                let seq: Vec<char> = self.compiler.eulerseq.chars().collect();
                let mut R = Matrix3::identity();
                for (axis, a) in seq.iter().zip(angles) {
                    let unit = match axis.to_ascii_lowercase() {
                        'x' => Vector3::x_axis(),
                        'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let turn = *Rotation3::from_axis_angle(&unit, self.angle(a)).matrix();
                    // Lower case: about the turned (moving) axes; upper: the fixed ones.
                    R = if axis.is_ascii_lowercase() { R * turn } else { turn * R };
                }
                (angles != [0.0; 3]).then_some(R)
            }
            Some("xyaxes") => {
                let v = self.fixed::<6>(what, attrs, "xyaxes")?.expect("given");
                let x = Vector3::new(v[0], v[1], v[2]);
                let y = Vector3::new(v[3], v[4], v[5]);
                let x = unit(&x).ok_or_else(|| self.error(what, "xyaxes has a zero x axis"))?.into_inner();
                let y = unit(&y).ok_or_else(|| self.error(what, "xyaxes has a zero y axis"))?.into_inner();
                let y = (y - x * x.dot(&y))
                    .try_normalize(0.0)
                    .ok_or_else(|| self.error(what, "xyaxes: its y axis is parallel to its x axis"))?;
                Some(Matrix3::from_columns(&[x, y, x.cross(&y)]))
            }
            _ => {
                let z = Vector3::from(self.fixed::<3>(what, attrs, "zaxis")?.expect("given"));
                let z = unit(&z).ok_or_else(|| self.error(what, "zaxis is zero"))?;
                Some(z_to(&z))
            }
        };
        Ok(match R {
            None => Frame { p, ..Frame::B },
            Some(R) => Frame { p, R, turned: true },
        })
    }
}

/// `v` as a unit vector, `None` when it is zero; scaled by its largest
/// component before its norm is taken, so that an axis of 1e200s is one
/// (its norm is inf, and `v / inf` a zero vector that passed as a unit).
fn unit(v: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    let scale = v.amax();
    (scale > 0.0).then(|| Unit::new_normalize(v / scale))
}

/// The smallest rotation that takes the z axis to the unit vector `z`
/// (MuJoCo's `zaxis` and `fromto`).
fn z_to(z: &Vector3<f64>) -> Matrix3<f64> {
    match UnitQuaternion::rotation_between(&Vector3::z(), z) {
        Some(q) => *q.to_rotation_matrix().matrix(),
        // Opposite: half a turn about x.
        None => Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
    }
}

/// A geom's mass, and its inertia about its centre in its own frame, as
/// MuJoCo computes them for a solid primitive of uniform density.
fn geom_mass_properties(
    kind: &str,
    size: [f64; 3],
    mass: Option<f64>,
    density: f64,
) -> Option<(f64, [f64; 3])> {
    use std::f64::consts::PI;
    let [s0, s1, s2] = size;
    // Volume, and the inertia per unit mass along x, y, z.
    let (volume, per_mass): (f64, [f64; 3]) = match kind {
        "sphere" => (4.0 / 3.0 * PI * s0.powi(3), [0.4 * s0 * s0; 3]),
        "box" => (
            8.0 * s0 * s1 * s2,
            [(s1 * s1 + s2 * s2) / 3.0, (s0 * s0 + s2 * s2) / 3.0, (s0 * s0 + s1 * s1) / 3.0],
        ),
        "ellipsoid" => (
            4.0 / 3.0 * PI * s0 * s1 * s2,
            [(s1 * s1 + s2 * s2) / 5.0, (s0 * s0 + s2 * s2) / 5.0, (s0 * s0 + s1 * s1) / 5.0],
        ),
        "cylinder" => {
            let (r, h) = (s0, 2.0 * s1);
            let lateral = (3.0 * r * r + h * h) / 12.0;
            (PI * r * r * h, [lateral, lateral, r * r / 2.0])
        }
        "capsule" => {
            // A cylinder of height h and two hemispheres (one sphere) of
            // radius r, each about the capsule's centre.
            let (r, h) = (s0, 2.0 * s1);
            let (cylinder, sphere) = (PI * r * r * h, 4.0 / 3.0 * PI * r.powi(3));
            let volume = cylinder + sphere;
            let lateral = (cylinder * (3.0 * r * r + h * h) / 12.0
                + sphere * (0.4 * r * r + h * h / 4.0 + 3.0 * h * r / 8.0))
                / volume;
            let axial = (cylinder * r * r / 2.0 + sphere * 0.4 * r * r) / volume;
            (volume, [lateral, lateral, axial])
        }
        _ => return None,
    };
    let m = mass.unwrap_or(density * volume);
    Some((m, per_mass.map(|i| m * i)))
}

/// `names` of a kind counted for a not-carried line.
fn counted(n: usize, one: &str, many: &str) -> String {
    if n == 1 { format!("1 {one}") } else { format!("{n} {many}") }
}

struct Walk<'r, 'a> {
    r: &'r Reader<'a>,
    /// The parts' names, and each repeated name's next suffix.
    names: std::collections::HashSet<String>,
    next_suffix: std::collections::HashMap<String, usize>,
    parts: Vec<PartSpec>,
    sites: Vec<(String, Frame)>,
    /// The sites' names the file gave (MuJoCo refuses a repeated one).
    site_names: std::collections::HashSet<String>,
    meshes: usize,
    colliding: usize,
    /// Geoms whose group is outside `inertiagrouprange`: no mass.
    outside_group: usize,
    joints: Vec<String>,
}

impl Walk<'_, '_> {
    /// `name`, or `name_k` with the first `k` from 2 that no part has:
    /// the names taken and each name's next suffix are kept, so that a
    /// file of many geoms of one name stays linear.
    fn unique(&mut self, name: String) -> String {
        let mut out = name.clone();
        if self.names.contains(&out) {
            let next = self.next_suffix.entry(name.clone()).or_insert(2);
            while self.names.contains(&out) {
                out = format!("{name}_{next}");
                *next += 1;
            }
        }
        self.names.insert(out.clone());
        out
    }

    fn part(
        &mut self,
        name: String,
        mass: f64,
        at: &Frame,
        I_own: &Matrix3<f64>,
        what: &str,
    ) -> Result<(), InteropError> {
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(self
                .r
                .error(what, &format!("mass {} must be a finite non-negative number", short(mass))));
        }
        if mass == 0.0 {
            return Ok(());
        }
        let I = at.tensor_in_B(I_own);
        let tensor = InertiaTensorSpec {
            ixx: I[(0, 0)],
            iyy: I[(1, 1)],
            izz: I[(2, 2)],
            ixy: I[(0, 1)],
            ixz: I[(0, 2)],
            iyz: I[(1, 2)],
        };
        let name = self.unique(name);
        self.parts.push(PartSpec {
            name,
            mass,
            position: at.p.into(),
            shape: None,
            inertia: None,
            inertia_tensor: Some(tensor),
            orientation: None,
            non_physical_inertia: None,
        });
        Ok(())
    }

    /// The body `e` at `at` in {B} (its own pose already applied), its
    /// elements, then its children; `class` is the childclass in force.
    fn body(&mut self, e: &Element, at: Frame, class: &str, is_root: bool) -> Result<(), InteropError> {
        let r = self.r;
        let body_name = e.get("name").unwrap_or("body").to_owned();
        let what = format!("body '{body_name}'");
        let class = e.get("childclass").unwrap_or(class).to_owned();
        let inertial = e.children_named("inertial").next();
        let from_geoms = match r.compiler.inertiafromgeom.as_str() {
            "true" => true,
            "false" => false,
            _ => inertial.is_none(),
        };
        if let (Some(i), false) = (inertial, from_geoms) {
            let attrs: Attributes = i.attributes.iter().cloned().collect();
            let w = format!("{what} <inertial>");
            let mass = self.r.fixed::<1>(&w, &attrs, "mass")?.ok_or_else(|| r.error(&w, "has no mass"))?[0];
            let frame = r.frame(&w, &attrs)?;
            let I = match (r.fixed::<3>(&w, &attrs, "diaginertia")?, r.fixed::<6>(&w, &attrs, "fullinertia")?)
            {
                (Some(d), None) => Matrix3::from_diagonal(&Vector3::from(d)),
                (None, Some([xx, yy, zz, xy, xz, yz])) => {
                    if frame.turned {
                        return Err(
                            r.error(&w, "has fullinertia and an orientation: MuJoCo allows one of them")
                        );
                    }
                    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
                }
                (None, None) => return Err(r.error(&w, "has neither diaginertia nor fullinertia")),
                (Some(_), Some(_)) => {
                    return Err(r.error(&w, "has both diaginertia and fullinertia: give one"));
                }
            };
            self.part(body_name.clone(), mass, &at.then(&frame), &I, &w)?;
        }
        let mut geom_count = 0;
        for child in &e.children {
            match child.name.as_str() {
                "geom" => {
                    geom_count += 1;
                    self.geom(child, &at, &class, &body_name, geom_count, from_geoms)?;
                }
                "site" => self.site(child, &at, &class, &body_name)?,
                "freejoint" if is_root => {}
                "joint" => {
                    let attrs = r.defaults.resolve(child, "joint", &class, r)?;
                    let kind = attrs.get("type").map(String::as_str).unwrap_or("hinge");
                    if kind == "free" && is_root {
                        continue;
                    }
                    if kind == "free" || child.name == "freejoint" {
                        return Err(
                            r.error(&what, "has a free joint below the vehicle's: one vehicle per file")
                        );
                    }
                    let name = attrs.get("name").cloned().unwrap_or_else(|| format!("in body '{body_name}'"));
                    self.joints.push(format!("{kind} joint {name}"));
                }
                "freejoint" => {
                    return Err(r.error(&what, "has a free joint below the vehicle's: one vehicle per file"));
                }
                "body" => self.nested(child, &at, &class)?,
                "frame" => {
                    let attrs: Attributes = child.attributes.iter().cloned().collect();
                    let frame = r.frame("frame", &attrs)?;
                    let inner = child.get("childclass").unwrap_or(&class).to_owned();
                    // A frame groups elements of the body it is in.
                    let mut as_body = child.clone();
                    as_body.name = "body".into();
                    as_body.attributes =
                        vec![("name".into(), body_name.clone()), ("childclass".into(), inner)];
                    if as_body.children.iter().any(|c| c.name == "inertial") {
                        return Err(
                            r.error("frame", "holds an <inertial>: MuJoCo allows that only in a body")
                        );
                    }
                    self.frame_children(&as_body, at.then(&frame), from_geoms)?;
                }
                "include" | "replicate" | "attach" | "composite" | "flexcomp" | "plugin" => {
                    return Err(r.error(
                        &what,
                        &format!(
                            "holds <{}>: flatten the model first (MuJoCo's `mj_saveLastXML` writes one file)",
                            child.name
                        ),
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// A site of a body (or a frame) at `at`.
    fn site(&mut self, e: &Element, at: &Frame, class: &str, body_name: &str) -> Result<(), InteropError> {
        let r = self.r;
        let attrs = r.defaults.resolve(e, "site", class, r)?;
        let frame = r.frame(&e.label(self.sites.len()), &attrs)?;
        if let Some(name) = attrs.get("name")
            && !self.site_names.insert(name.clone())
        {
            // MuJoCo refuses it; the rotors name their sites, and the
            // first of two would have been taken without a word.
            return Err(
                r.error(&format!("site '{}'", echo(name)), "repeats a site's name (MuJoCo refuses it)")
            );
        }
        let name =
            attrs.get("name").cloned().unwrap_or_else(|| format!("{body_name}_site{}", self.sites.len() + 1));
        self.sites.push((name, at.then(&frame)));
        Ok(())
    }

    /// A body nested in a body (or a frame) at `at`, welded to it.
    fn nested(&mut self, e: &Element, at: &Frame, class: &str) -> Result<(), InteropError> {
        let attrs: Attributes = e.attributes.iter().cloned().collect();
        let frame = self.r.frame(&e.label(0), &attrs)?;
        self.body(e, at.then(&frame), class, false)
    }

    /// The geoms, sites and bodies of a `<frame>` (carried as a body of the
    /// same name, whose mass source is its enclosing body's).
    fn frame_children(&mut self, e: &Element, at: Frame, from_geoms: bool) -> Result<(), InteropError> {
        let r = self.r;
        let class = e.get("childclass").unwrap_or(MAIN).to_owned();
        let body_name = e.get("name").unwrap_or("body").to_owned();
        let mut k = 0;
        for child in &e.children {
            match child.name.as_str() {
                "geom" => {
                    k += 1;
                    self.geom(child, &at, &class, &format!("{body_name}_frame"), k, from_geoms)?;
                }
                "site" => self.site(child, &at, &class, &body_name)?,
                "body" => self.nested(child, &at, &class)?,
                "frame" => {
                    let attrs: Attributes = child.attributes.iter().cloned().collect();
                    let frame = r.frame("frame", &attrs)?;
                    let mut inner = child.clone();
                    inner.attributes = vec![
                        ("name".into(), body_name.clone()),
                        ("childclass".into(), child.get("childclass").unwrap_or(&class).to_owned()),
                    ];
                    self.frame_children(&inner, at.then(&frame), from_geoms)?;
                }
                "joint" | "freejoint" => return Err(r.error("frame", "holds a joint: a frame has none")),
                _ => {}
            }
        }
        Ok(())
    }

    fn geom(
        &mut self,
        e: &Element,
        body: &Frame,
        class: &str,
        body_name: &str,
        k: usize,
        counts: bool,
    ) -> Result<(), InteropError> {
        let r = self.r;
        let attrs = r.defaults.resolve(e, "geom", class, r)?;
        let what = match attrs.get("name") {
            Some(n) => format!("geom '{n}'"),
            None => format!("geom #{k} of body '{body_name}'"),
        };
        let kind = attrs.get("type").map(String::as_str).unwrap_or("sphere").to_owned();
        let contype = attrs.get("contype").map(String::as_str).unwrap_or("1");
        let conaffinity = attrs.get("conaffinity").map(String::as_str).unwrap_or("1");
        if contype != "0" || conaffinity != "0" {
            self.colliding += 1;
        }
        if kind == "mesh" {
            self.meshes += 1;
        }
        let group = attrs
            .get("group")
            .map(|g| g.trim().parse::<i64>())
            .transpose()
            .map_err(|_| r.error(&what, "group is not an integer"))?
            .unwrap_or(0);
        let [lo, hi] = r.compiler.group_range;
        if !counts {
            return Ok(());
        }
        if !(lo..=hi).contains(&group) {
            self.outside_group += 1;
            return Ok(());
        }
        let mass = r.fixed::<1>(&what, &attrs, "mass")?.map(|m| m[0]);
        let density = r.fixed::<1>(&what, &attrs, "density")?.map(|d| d[0]).unwrap_or(DEFAULT_DENSITY);
        if mass == Some(0.0) || (mass.is_none() && density == 0.0) {
            return Ok(());
        }
        if attrs.get("shellinertia").is_some_and(|s| s == "true") {
            return Err(r.error(&what, "has shellinertia=\"true\": only solid geoms are carried"));
        }
        match kind.as_str() {
            "mesh" | "sdf" | "hfield" => {
                return Err(r.error(
                    &what,
                    &format!(
                        "is a {kind} with mass and its body has no <inertial>: quadcog reads no mesh files; give the \
                         body an <inertial>, or the geom mass=\"0\" if it is only seen"
                    ),
                ));
            }
            "plane" => return Ok(()),
            _ => {}
        }
        let mut size = r.padded::<3>(&what, &attrs, "size", [0.0; 3])?;
        let mut frame = r.frame(&what, &attrs)?;
        if let Some(ft) = r.fixed::<6>(&what, &attrs, "fromto")? {
            if !matches!(kind.as_str(), "capsule" | "cylinder") {
                return Err(r.error(
                    &what,
                    &format!("a {kind} with fromto: only capsules and cylinders are carried so"),
                ));
            }
            let (from, to) = (Vector3::new(ft[0], ft[1], ft[2]), Vector3::new(ft[3], ft[4], ft[5]));
            let axis = to - from;
            let length = axis.norm();
            if length == 0.0 {
                return Err(r.error(&what, "fromto has equal ends"));
            }
            size[1] = 0.5 * length;
            frame = Frame {
                p: 0.5 * (from + to),
                R: z_to(&(axis / length)),
                turned: axis.x != 0.0 || axis.y != 0.0 || axis.z < 0.0,
            };
        }
        let needed = match kind.as_str() {
            "sphere" => 1,
            "capsule" | "cylinder" => 2,
            "ellipsoid" | "box" => 3,
            other => {
                return Err(r.error(&what, &format!("type \"{other}\" is not a geom type quadcog knows")));
            }
        };
        if size[..needed].iter().any(|&s| s <= 0.0) {
            return Err(r.error(
                &what,
                &format!("a {kind} needs {needed} positive size numbers, got {}", shorts(&size)),
            ));
        }
        let (m, moments) = geom_mass_properties(&kind, size, mass, density).expect("a primitive");
        let name = attrs.get("name").cloned().unwrap_or_else(|| format!("{body_name}_geom{k}"));
        self.part(name, m, &body.then(&frame), &Matrix3::from_diagonal(&Vector3::from(moments)), &what)
    }
}

/// The root `<mujoco>` of `text` read into an [`Mjcf`]; `rotor_sites`
/// names the rotor sites in motor order (default: the order of their first
/// actuator in the file). `origin` names the file in errors.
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
    let mut compiler = Compiler {
        degrees: true,
        eulerseq: "xyz".into(),
        inertiafromgeom: "auto".into(),
        group_range: [0, 5],
    };
    let probe = Reader {
        origin,
        compiler: Compiler {
            degrees: true,
            eulerseq: String::new(),
            inertiafromgeom: String::new(),
            group_range: [0, 5],
        },
        defaults: Defaults::default(),
    };
    for c in root.children_named("compiler") {
        if let Some(a) = c.get("angle") {
            compiler.degrees = match a {
                "degree" => true,
                "radian" => false,
                other => {
                    return Err(probe.error("<compiler>", &format!("angle=\"{other}\": degree or radian")));
                }
            };
        }
        if let Some(s) = c.get("eulerseq") {
            if s.len() != 3 || !s.chars().all(|ch| "xyzXYZ".contains(ch)) {
                return Err(
                    probe.error("<compiler>", &format!("eulerseq=\"{s}\": three of x, y, z, X, Y, Z"))
                );
            }
            compiler.eulerseq = s.to_owned();
        }
        if let Some(s) = c.get("inertiafromgeom") {
            compiler.inertiafromgeom = s.to_owned();
        }
        if let Some(g) = c.get("inertiagrouprange") {
            let v: Vec<i64> = g.split_whitespace().filter_map(|t| t.parse().ok()).collect();
            compiler.group_range = v
                .try_into()
                .map_err(|_| probe.error("<compiler>", "inertiagrouprange needs two integers"))?;
        }
        // A number MuJoCo reads, or the file is refused as MuJoCo refuses
        // it (settotalmass="abc" was ignored).
        let number = |key: &str| -> Result<Option<f64>, InteropError> {
            c.get(key)
                .map(|m| {
                    m.trim().parse::<f64>().ok().filter(|m| m.is_finite()).ok_or_else(|| {
                        probe.error("<compiler>", &format!("{key}=\"{}\" is not a finite number", echo(m)))
                    })
                })
                .transpose()
        };
        if number("settotalmass")?.is_some_and(|m| m > 0.0) {
            return Err(probe.error(
                "<compiler>",
                "settotalmass rescales every body's mass: write the masses themselves",
            ));
        }
        for key in ["boundmass", "boundinertia"] {
            if number(key)?.is_some_and(|m| m > 0.0) {
                not_carried.push(format!(
                    "<compiler {key}>: MuJoCo raises lighter bodies to it; quadcog keeps the file's numbers"
                ));
            }
        }
        if c.get("balanceinertia") == Some("true") {
            not_carried.push("<compiler balanceinertia>: MuJoCo mends non-physical inertias; quadcog keeps the file's numbers".into());
        }
    }
    let mut reader = Reader { origin, compiler, defaults: Defaults::default() };
    for d in root.children_named("default") {
        let mut defaults = std::mem::take(&mut reader.defaults);
        defaults.read(d, None, &reader)?;
        reader.defaults = defaults;
    }
    let r = &reader;
    // Anywhere in the file (in <worldbody>, <actuator> or <default> it was
    // skipped without a word): what it would bring in is not read.
    if let Some((child, parent)) = root.find_descendant(&["include", "replicate", "attach"]) {
        return Err(r.error(
            &format!("<{}> in <{parent}>", child.name),
            "is not read: flatten the model first (MuJoCo's `mj_saveLastXML` writes one file)",
        ));
    }
    // The custom entries quadcog export writes.
    let mut acknowledged: BTreeMap<String, String> = BTreeMap::new();
    let mut aero_numbers: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for custom in root.children_named("custom") {
        for c in &custom.children {
            let Some(name) = c.get("name").and_then(|n| n.strip_prefix(QUADCOG_CUSTOM_PREFIX)) else {
                continue;
            };
            if let (Some(part), "text") = (name.strip_prefix("non_physical_inertia:"), c.name.as_str()) {
                acknowledged.insert(part.to_owned(), c.get("data").unwrap_or_default().to_owned());
            } else if let (Some(field), "numeric") = (name.strip_prefix("aero:"), c.name.as_str()) {
                let data = c.get("data").unwrap_or_default();
                aero_numbers.insert(
                    field.to_owned(),
                    r.numbers(
                        &format!("numeric '{}'", echo(c.get("name").unwrap_or_default())),
                        "data",
                        data,
                        3,
                    )?,
                );
            }
        }
    }
    let worldbodies: Vec<&Element> = root.children_named("worldbody").collect();
    let free = |b: &Element| {
        b.children.iter().any(|c| {
            c.name == "freejoint"
                || (c.name == "joint"
                    && r.defaults
                        .resolve(c, "joint", b.get("childclass").unwrap_or(MAIN), r)
                        .ok()
                        .and_then(|a| a.get("type").cloned())
                        .as_deref()
                        == Some("free"))
        })
    };
    let mut vehicles = Vec::new();
    let mut scenery = 0;
    for w in &worldbodies {
        for b in w.children_named("body") {
            if free(b) { vehicles.push(b) } else { scenery += 1 }
        }
        if w.children_named("geom").next().is_some() {
            scenery += 1;
        }
    }
    let body = match vehicles.as_slice() {
        [b] => *b,
        [] => return Err(r.error("<worldbody>", "has no body with a free joint: no vehicle to import")),
        many => {
            let names: Vec<String> =
                many.iter().enumerate().take(3).map(|(i, b)| echo(&b.label(i)).into_owned()).collect();
            let more = if many.len() > 3 { ", ..." } else { "" };
            return Err(r.error(
                "<worldbody>",
                &format!("has {} free bodies ({}{more}): one vehicle per file", many.len(), names.join(", ")),
            ));
        }
    };
    let body_name = body.get("name").unwrap_or("vehicle").to_owned();
    let mut walk = Walk {
        r,
        names: std::collections::HashSet::new(),
        next_suffix: std::collections::HashMap::new(),
        parts: Vec::new(),
        sites: Vec::new(),
        site_names: std::collections::HashSet::new(),
        meshes: 0,
        colliding: 0,
        outside_group: 0,
        joints: Vec::new(),
    };
    walk.body(body, Frame::B, MAIN, true)?;
    let Walk { mut parts, sites, meshes, colliding, outside_group, joints, .. } = walk;
    if outside_group > 0 {
        let [lo, hi] = r.compiler.group_range;
        not_carried.push(format!(
            "{outside_group} geoms of groups outside <compiler inertiagrouprange=\"{lo} {hi}\">: no mass or \
             inertia, as in MuJoCo"
        ));
    }
    for part in &mut parts {
        let I = part.inertia_tensor.expect("every part has its tensor").matrix();
        let moments = principal_moments(&I);
        if moments.iter().any(|&m| m < 0.0) {
            return Err(r.error(
                &format!("part '{}'", part.name),
                &format!(
                    "its inertia is not positive semi-definite (principal moments {})",
                    shorts(&moments)
                ),
            ));
        }
        if !satisfies_triangle_inequality(&moments) {
            match acknowledged.get(&part.name) {
                Some(reason) => part.non_physical_inertia = Some(reason.clone()),
                None => {
                    return Err(r.error(
                        &format!("body or geom '{}'", part.name),
                        &format!("principal moments {} break the triangle inequality A + B >= C (no mass distribution has them; MuJoCo refuses them too)", shorts(&moments)),
                    ));
                }
            }
        }
    }
    if parts.is_empty() {
        return Err(r.error(&format!("body '{body_name}'"), "and its subtree have no mass"));
    }
    // The actuators, grouped by the site they drive.
    let mut by_site: Vec<(String, Vec<Actuated>)> = Vec::new();
    let mut site_index: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut others = Vec::new();
    for section in root.children_named("actuator") {
        for (i, a) in section.children.iter().enumerate() {
            if template_kind(&a.name) != Some("actuator") {
                continue;
            }
            let attrs = r.defaults.resolve(a, "actuator", MAIN, r)?;
            let what = match attrs.get("name") {
                Some(n) => format!("actuator '{n}'"),
                None => format!("actuator #{} (<{}>)", i + 1, a.name),
            };
            let Some(site) = attrs.get("site").cloned() else {
                let target = ["joint", "jointinparent", "tendon", "body", "slidersite"]
                    .into_iter()
                    .find(|k| attrs.contains_key(*k))
                    .unwrap_or("nothing");
                others.push(format!("{what} drives a {target}, not a site: not a rotor"));
                continue;
            };
            if !matches!(a.name.as_str(), "motor" | "general") {
                return Err(r.error(
                    &what,
                    &format!(
                        "is a <{}> on site '{site}': a rotor's thrust is a <motor> or a <general>",
                        a.name
                    ),
                ));
            }
            if attrs.contains_key("refsite") {
                return Err(r.error(
                    &what,
                    "has a refsite: its wrench is in another frame; a rotor's acts in its own site's",
                ));
            }
            let act = actuated(r, &what, &a.name, &attrs, &mut not_carried)?;
            match site_index.get(&site) {
                Some(&k) => by_site[k].1.push(act),
                None => {
                    site_index.insert(site.clone(), by_site.len());
                    by_site.push((site, vec![act]));
                }
            }
        }
    }
    if !others.is_empty() {
        not_carried.push(format!("actuators on joints, tendons or bodies: {}", others.join("; ")));
    }
    let mut rotors = Vec::new();
    // The first site of each name, as MuJoCo's lookup by name finds it.
    let mut site_frames: std::collections::HashMap<&str, Frame> = std::collections::HashMap::new();
    for (name, frame) in &sites {
        site_frames.entry(name.as_str()).or_insert(*frame);
    }
    for (site, acts) in &by_site {
        let frame = site_frames.get(site.as_str()).copied().ok_or_else(|| {
            r.error(
                &format!("actuator '{}'", acts[0].name),
                &format!("drives the site '{site}', which is not on the vehicle's body or below it"),
            )
        })?;
        rotors.push(rotor(r, site, &frame, acts)?);
    }
    if let Some(order) = rotor_sites {
        let mut ordered = Vec::new();
        for (i, name) in order.iter().enumerate() {
            let Some(k) = rotors.iter().position(|x: &MjcfRotor| x.site == *name) else {
                let known: Vec<&str> = rotors.iter().map(|x| x.site.as_str()).collect();
                return Err(r.error(
                    &format!("rotor site '{name}' (motor {})", i + 1),
                    &format!("is not an actuated site; those are {}", known.join(", ")),
                ));
            };
            ordered.push(rotors.remove(k));
        }
        if let Some(left) = rotors.first() {
            return Err(r.error(&format!("site '{}'", left.site), "is actuated but not named in --rotors"));
        }
        rotors = ordered;
    }
    // What the vehicle does not carry, one line per kind.
    let count = |name: &str| root.children_named(name).map(|s| s.children.len()).sum::<usize>();
    let tally = |name: &str| -> usize {
        let mut n = 0;
        let mut stack: Vec<&Element> = vec![&root];
        while let Some(e) = stack.pop() {
            n += usize::from(e.name == name);
            stack.extend(e.children.iter());
        }
        n
    };
    for (section, one, many) in [
        ("sensor", "sensor", "sensors"),
        ("contact", "contact pair or exclusion", "contact pairs and exclusions"),
        ("equality", "equality constraint", "equality constraints"),
        ("tendon", "tendon", "tendons"),
        ("keyframe", "keyframe", "keyframes"),
    ] {
        let n = count(section);
        if n > 0 {
            not_carried.push(format!("{} (<{section}>)", counted(n, one, many)));
        }
    }
    for (element, one, many) in [("camera", "camera", "cameras"), ("light", "light", "lights")] {
        let n = tally(element);
        if n > 0 {
            not_carried.push(counted(n, one, many));
        }
    }
    if meshes > 0 {
        not_carried.push(format!(
            "{}: seen only, their files are not read",
            counted(meshes, "mesh geom", "mesh geoms")
        ));
    }
    if colliding > 0 {
        not_carried.push(format!(
            "contacts: {} of the vehicle collide in MuJoCo; quadcog flies in free air",
            counted(colliding, "geom", "geoms")
        ));
    }
    if scenery > 0 {
        not_carried.push(format!(
            "the world's {}: scenery, not the vehicle",
            counted(scenery, "other body or geom", "other bodies and geoms")
        ));
    }
    if !joints.is_empty() {
        not_carried.push(format!(
            "{}, taken as welded (the vehicle is one rigid body): {}",
            counted(joints.len(), "joint", "joints"),
            joints.join(", ")
        ));
    }
    for option in root.children_named("option") {
        let fluid: Vec<&str> = ["density", "viscosity"]
            .into_iter()
            .filter(|key| {
                option.get(key).and_then(|v| v.trim().parse::<f64>().ok()).is_some_and(|v| v != 0.0)
            })
            .collect();
        if !fluid.is_empty() {
            not_carried.push(format!(
                "the fluid model (<option {}>): quadcog's air is [aero] (docs/model.md section 8)",
                fluid.join(", ")
            ));
        }
        if let Some(g) = option.get("gravity") {
            let g = r.numbers("<option>", "gravity", g, 3)?;
            if g != [0.0, 0.0, -9.81] {
                not_carried.push(format!(
                    "<option gravity> {g:?}: gravity belongs to the scenario (9.81 m/s^2 along -z by default)"
                ));
            }
        }
    }
    if root_has_attribute(&root, "fluidshape") {
        not_carried.push("the fluid model (geom fluidshape)".into());
    }
    let aero = if aero_numbers.is_empty() {
        None
    } else {
        let one = |k: &str, default: f64| -> Result<f64, InteropError> {
            match aero_numbers.get(k).map(Vec::as_slice) {
                None => Ok(default),
                Some([x]) => Ok(*x),
                Some(v) => Err(r.error(
                    &format!("numeric 'quadcog:aero:{k}'"),
                    &format!("has {} numbers, expected 1", v.len()),
                )),
            }
        };
        let three = |k: &str| -> Result<[f64; 3], InteropError> {
            match aero_numbers.get(k) {
                None => Ok([0.0; 3]),
                Some(v) => v.clone().try_into().map_err(|v: Vec<f64>| {
                    r.error(
                        &format!("numeric 'quadcog:aero:{k}'"),
                        &format!("has {} numbers, expected 3", v.len()),
                    )
                }),
            }
        };
        Some(AeroSpec {
            rotor_drag: one("rotor_drag", 0.0)?,
            drag_area: three("drag_area")?,
            centre_of_pressure: three("centre_of_pressure")?,
            air_density: one("air_density", SEA_LEVEL_AIR_DENSITY)?,
        })
    };
    Ok(Mjcf {
        model: root.get("model").unwrap_or("mjcf").to_owned(),
        body: body_name,
        parts,
        rotors,
        aero,
        not_carried,
    })
}

fn root_has_attribute(e: &Element, key: &str) -> bool {
    let mut stack = vec![e];
    while let Some(e) = stack.pop() {
        if e.get(key).is_some_and(|v| v != "none") {
            return true;
        }
        stack.extend(e.children.iter());
    }
    false
}

/// One actuator on a site: its wrench per unit of its scalar force in the
/// site's frame, and the force's law.
struct Actuated {
    name: String,
    force: Vector3<f64>,
    torque: Vector3<f64>,
    gain: f64,
    bias: f64,
    range: [f64; 2],
    time_constant: Option<f64>,
}

fn actuated(
    r: &Reader,
    what: &str,
    element: &str,
    attrs: &Attributes,
    not_carried: &mut Vec<String>,
) -> Result<Actuated, InteropError> {
    let gear = r.padded::<6>(what, attrs, "gear", [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])?;
    let (gain, bias, dyn_kind) = if element == "motor" {
        (1.0, 0.0, "none".to_owned())
    } else {
        let gaintype = attrs.get("gaintype").map(String::as_str).unwrap_or("fixed");
        if gaintype != "fixed" {
            return Err(r.error(what, &format!("gaintype=\"{gaintype}\": a rotor's thrust is fixed-gain")));
        }
        let gainprm =
            r.padded::<10>(what, attrs, "gainprm", [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])?;
        let biastype = attrs.get("biastype").map(String::as_str).unwrap_or("none");
        let biasprm = r.padded::<10>(what, attrs, "biasprm", [0.0; 10])?;
        let bias = match biastype {
            "none" => 0.0,
            "affine" => {
                if biasprm[1] != 0.0 || biasprm[2] != 0.0 {
                    return Err(r.error(what, "biasprm has terms in the actuator's length or velocity: a rotor's bias is a constant"));
                }
                biasprm[0]
            }
            other => {
                return Err(r.error(what, &format!("biastype=\"{other}\": a rotor's bias is none or affine")));
            }
        };
        (gainprm[0], bias, attrs.get("dyntype").cloned().unwrap_or_else(|| "none".into()))
    };
    let time_constant = match dyn_kind.as_str() {
        "none" => None,
        "filter" | "filterexact" => {
            let tau =
                r.padded::<10>(what, attrs, "dynprm", [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])?[0];
            if tau <= 0.0 {
                return Err(r.error(
                    what,
                    &format!("dynprm {}: a filter's time constant must be positive", short(tau)),
                ));
            }
            Some(tau)
        }
        other => {
            return Err(r.error(
                what,
                &format!("dyntype=\"{other}\": a rotor's motor is none or a first-order filter"),
            ));
        }
    };
    let limited = attrs.get("ctrllimited").map(String::as_str).unwrap_or("auto");
    let range = match (limited, r.fixed::<2>(what, attrs, "ctrlrange")?) {
        ("false", _) | (_, None) => {
            return Err(r.error(what, "has no control range (ctrlrange, ctrllimited): quadcog's controller clamps each motor's command to it"));
        }
        (_, Some([lo, hi])) if lo < hi => [lo, hi],
        (_, Some(range)) => return Err(r.error(what, &format!("ctrlrange {} is empty", shorts(&range)))),
    };
    if attrs.get("forcelimited").map(String::as_str) != Some("false") && attrs.contains_key("forcerange") {
        not_carried.push(format!("{what}: its forcerange (quadcog limits the command, not the force)"));
    }
    if attrs.get("actearly").is_some_and(|v| v == "true") {
        not_carried.push(format!("{what}: actearly (MuJoCo's discrete timing of the filter)"));
    }
    Ok(Actuated {
        name: attrs.get("name").cloned().unwrap_or_else(|| what.to_owned()),
        force: Vector3::new(gear[0], gear[1], gear[2]),
        torque: Vector3::new(gear[3], gear[4], gear[5]),
        gain,
        bias,
        range,
        time_constant,
    })
}

fn axes(v: &Vector3<f64>) -> String {
    let names: Vec<&str> =
        ["x", "y", "z"].into_iter().zip(v.iter()).filter(|(_, c)| **c != 0.0).map(|(n, _)| n).collect();
    names.join(", ")
}

/// The rotor a site's actuators make: one actuator with a thrust and a
/// moment about it, or a thrust and a torque driven together.
fn rotor(r: &Reader, site: &str, frame: &Frame, acts: &[Actuated]) -> Result<MjcfRotor, InteropError> {
    let what = format!("site '{site}'");
    let names: Vec<String> = acts.iter().map(|a| a.name.clone()).collect();
    let thrusts: Vec<&Actuated> = acts.iter().filter(|a| a.force != Vector3::zeros()).collect();
    let torques: Vec<&Actuated> = acts.iter().filter(|a| a.force == Vector3::zeros()).collect();
    let described = || {
        acts.iter()
            .map(|a| match (a.force != Vector3::zeros(), a.torque != Vector3::zeros()) {
                (true, true) => {
                    format!("a force along {} with a moment about {}", axes(&a.force), axes(&a.torque))
                }
                (true, false) => format!("a force along {}", axes(&a.force)),
                (false, _) => format!("a moment about {}", axes(&a.torque)),
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let (thrust, torque) = match (thrusts.as_slice(), torques.as_slice()) {
        ([t], []) => (*t, None),
        ([t], [m]) if t.torque == Vector3::zeros() => (*t, Some(*m)),
        _ => {
            return Err(r.error(
                &what,
                &format!(
                    "carries {} ({}): a rotor is one thrust along its axis with its reaction moment about it; this is a body wrench, not a rotor",
                    counted(acts.len(), "actuator", "actuators"),
                    described()
                ),
            ));
        }
    };
    // Scaled before the norm: a gear of 1e200s is an axis like any other
    // (its norm overflowed, and a valid gear read "not about its thrust
    // axis").
    let scale = thrust.force.amax();
    let scaled = thrust.force / scale;
    let n_site = scaled.normalize();
    let n_B = frame.tensor_axis(&n_site);
    let force_scale = scale * scaled.norm();
    if !force_scale.is_finite() {
        return Err(
            r.error(&what, &format!("its gear {} overflows a number", shorts(thrust.force.as_slice())))
        );
    }
    // The moment's part along the thrust axis, per unit of its actuator's force.
    let (moment, law) = match torque {
        None => (thrust.torque, thrust),
        Some(m) => (m.torque, m),
    };
    let along = moment.dot(&n_site);
    if (moment - n_site * along).amax() > MJCF_AXIS_TOLERANCE * moment.amax().max(f64::MIN_POSITIVE) {
        return Err(r.error(
            &what,
            &format!(
                "its moment gear {} is not about its thrust axis {}: a rotor's reaction acts about its axis",
                shorts(moment.as_slice()),
                shorts(thrust.force.as_slice())
            ),
        ));
    }
    if let Some(m) = torque
        && (m.range != thrust.range || m.time_constant != thrust.time_constant)
    {
        return Err(r.error(
            &what,
            &format!(
                "its thrust '{}' and moment '{}' differ in ctrlrange or dynamics: one motor drives both",
                thrust.name, m.name
            ),
        ));
    }
    Ok(MjcfRotor {
        site: site.to_owned(),
        actuators: names,
        p_OJ_B: frame.p,
        n_B,
        a: force_scale * thrust.gain,
        b: force_scale * thrust.bias,
        c: along * law.gain,
        d: along * law.bias,
        range: thrust.range,
        time_constant: thrust.time_constant,
    })
}

impl Frame {
    /// A direction written in this frame, in {B}.
    fn tensor_axis(&self, v: &Vector3<f64>) -> Vector3<f64> {
        if self.turned { self.R * v } else { *v }
    }
}

impl Mjcf {
    /// The vehicle description, refused in one line where the schema
    /// cannot carry the file: not four rotors, a thrust not along +z of
    /// {B}, rotors with different gains, ranges or lags. `--like`'s
    /// `[aero]` is used when the file has none of its own.
    pub fn to_spec(&self, origin: &str, like_aero: Option<AeroSpec>) -> Result<VehicleSpec, InteropError> {
        let error = |element: String, problem: String| InteropError::element(origin, element, problem);
        if self.rotors.len() != 4 {
            let sites: Vec<&str> = self.rotors.iter().map(|r| r.site.as_str()).collect();
            return Err(error(
                "<actuator>".into(),
                format!(
                    "drives {} ({}): a quadrotor has four, each a thrust on a site",
                    counted(self.rotors.len(), "rotor", "rotors"),
                    if sites.is_empty() { "none".to_owned() } else { sites.join(", ") }
                ),
            ));
        }
        let first = &self.rotors[0];
        for (i, r) in self.rotors.iter().enumerate() {
            let what = format!("rotor {} (site '{}')", i + 1, r.site);
            if (r.n_B - Vector3::z()).amax() > MJCF_AXIS_TOLERANCE {
                return Err(error(
                    what,
                    format!(
                        "thrusts along {} of {{B}}: the vehicle schema carries thrust along +z of {{B}} only (`quadcog check` judges the file as it is)",
                        shorts(r.n_B.as_slice())
                    ),
                ));
            }
            if r.c == 0.0 {
                return Err(error(
                    what,
                    "has no reaction moment about its axis: its yaw gear is 0, so yaw cannot be commanded"
                        .into(),
                ));
            }
            let same = r.a == first.a
                && r.b == first.b
                && r.c.abs() == first.c.abs()
                && r.d * r.c.signum() == first.d * first.c.signum();
            if !same {
                return Err(error(
                    what,
                    format!(
                        "F = {} u + {}, M = {} u + {} differs from rotor 1's F = {} u + {}, M = {} u + {}: the vehicle schema has one actuator for all four",
                        short(r.a),
                        short(r.b),
                        short(r.c),
                        short(r.d),
                        short(first.a),
                        short(first.b),
                        short(first.c),
                        short(first.d)
                    ),
                ));
            }
            if r.range != first.range || r.time_constant != first.time_constant {
                return Err(error(
                    what,
                    format!(
                        "its control range {} or lag {:?} s differs from rotor 1's {}, {:?} s",
                        shorts(&r.range),
                        r.time_constant.map(short),
                        shorts(&first.range),
                        first.time_constant.map(short)
                    ),
                ));
            }
        }
        let sign = first.c.signum();
        let rotors = self
            .rotors
            .iter()
            .enumerate()
            .map(|(i, r)| RotorSpec {
                index: i as u32 + 1,
                joint: r.p_OJ_B.into(),
                reaction_sign: r.c.signum(),
                spin: None,
                motor: None,
                propeller: None,
            })
            .collect();
        let sites: Vec<&str> = self.rotors.iter().map(|r| r.site.as_str()).collect();
        Ok(VehicleSpec {
            name: self.model.clone(),
            description: format!(
                "Imported from {origin} (MJCF model '{}', body '{}') by quadcog import, rotors at the sites {} in motor order.",
                self.model,
                self.body,
                sites.join(", ")
            ),
            parts: self.parts.clone(),
            rotors,
            actuator: ActuatorSpec {
                a: first.a,
                b: first.b,
                c: first.c.abs(),
                d: first.d * sign,
                v_min: first.range[0],
                v_max: first.range[1],
            },
            motor: first.time_constant.map(|time_constant| MotorSpec { time_constant }),
            aero: self.aero.or(like_aero),
            implausible: BTreeMap::new(),
        })
    }
}
