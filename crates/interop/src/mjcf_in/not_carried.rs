//! What a file holds that the vehicle does not carry, one line per kind.

use super::*;

/// What the walk of the vehicle's subtree saw that it does not carry.
pub(super) struct Seen<'w> {
    /// Mesh geoms (their files are not read).
    pub(super) meshes: usize,
    /// Geoms that collide in MuJoCo.
    pub(super) colliding: usize,
    /// The world's other bodies and geoms.
    pub(super) scenery: usize,
    /// The joints below the free body, taken as welded.
    pub(super) joints: &'w [String],
}

/// Adds to `not_carried` a line for each kind of element, setting and
/// option of `root` the vehicle does not carry.
pub(super) fn tally(
    root: &Element,
    r: &Reader,
    seen: Seen,
    not_carried: &mut Vec<String>,
) -> Result<(), InteropError> {
    let Seen { meshes, colliding, scenery, joints } = seen;
    let count = |name: &str| root.children_named(name).map(|s| s.children.len()).sum::<usize>();
    let tally = |name: &str| -> usize {
        let mut n = 0;
        let mut stack: Vec<&Element> = vec![root];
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
    if root_has_attribute(root, "fluidshape") {
        not_carried.push("the fluid model (geom fluidshape)".into());
    }
    Ok(())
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
