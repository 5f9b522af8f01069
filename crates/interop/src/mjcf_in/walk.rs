//! The free body's subtree walked into parts (bodies' `<inertial>`s and
//! geoms' mass properties, as MuJoCo computes them) and sites.

use super::*;

/// A geom's mass, and its inertia about its centre in its own frame, as
/// MuJoCo computes them for a solid primitive of uniform density.
pub(super) fn geom_mass_properties(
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
pub(super) fn counted(n: usize, one: &str, many: &str) -> String {
    if n == 1 { format!("1 {one}") } else { format!("{n} {many}") }
}

pub(super) struct Walk<'r, 'a> {
    pub(super) r: &'r Reader<'a>,
    /// The parts' names, and each repeated name's next suffix.
    pub(super) names: std::collections::HashSet<String>,
    pub(super) next_suffix: std::collections::HashMap<String, usize>,
    pub(super) parts: Vec<PartSpec>,
    pub(super) sites: Vec<(String, Frame)>,
    /// The sites' names the file gave (MuJoCo refuses a repeated one).
    pub(super) site_names: std::collections::HashSet<String>,
    pub(super) meshes: usize,
    pub(super) colliding: usize,
    /// Geoms whose group is outside `inertiagrouprange`: no mass.
    pub(super) outside_group: usize,
    pub(super) joints: Vec<String>,
}

impl Walk<'_, '_> {
    /// `name`, or `name_k` with the first `k` from 2 that no part has:
    /// the names taken and each name's next suffix are kept, so that a
    /// file of many geoms of one name stays linear.
    pub(super) fn unique(&mut self, name: String) -> String {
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

    pub(super) fn part(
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
    pub(super) fn body(
        &mut self,
        e: &Element,
        at: Frame,
        class: &str,
        is_root: bool,
    ) -> Result<(), InteropError> {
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
    pub(super) fn site(
        &mut self,
        e: &Element,
        at: &Frame,
        class: &str,
        body_name: &str,
    ) -> Result<(), InteropError> {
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
    pub(super) fn nested(&mut self, e: &Element, at: &Frame, class: &str) -> Result<(), InteropError> {
        let attrs: Attributes = e.attributes.iter().cloned().collect();
        let frame = self.r.frame(&e.label(0), &attrs)?;
        self.body(e, at.then(&frame), class, false)
    }

    /// The geoms, sites and bodies of a `<frame>` (carried as a body of the
    /// same name, whose mass source is its enclosing body's).
    pub(super) fn frame_children(
        &mut self,
        e: &Element,
        at: Frame,
        from_geoms: bool,
    ) -> Result<(), InteropError> {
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

    pub(super) fn geom(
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

/// The vehicle: the one body of `<worldbody>` with a free joint; and how
/// many other bodies and geoms the world holds (scenery).
pub(super) fn the_vehicle<'e>(root: &'e Element, r: &Reader) -> Result<(&'e Element, usize), InteropError> {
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
    Ok((body, scenery))
}

impl<'r, 'a> Walk<'r, 'a> {
    /// A walk of nothing yet, reading with `r`.
    pub(super) fn new(r: &'r Reader<'a>) -> Self {
        Walk {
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
        }
    }
}

/// Every part's inertia is positive semi-definite, and physical or
/// acknowledged as not (`acknowledged`: the reasons quadcog's `<custom>`
/// entries give).
pub(super) fn check_inertias(
    parts: &mut [PartSpec],
    acknowledged: &BTreeMap<String, String>,
    r: &Reader,
) -> Result<(), InteropError> {
    for part in parts.iter_mut() {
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
    Ok(())
}
