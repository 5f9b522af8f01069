//! The actuators that drive sites, each site's made into a rotor.

use super::*;

/// One actuator on a site: its wrench per unit of its scalar force in the
/// site's frame, and the force's law.
pub(super) struct Actuated {
    pub(super) name: String,
    pub(super) force: Vector3<f64>,
    pub(super) torque: Vector3<f64>,
    pub(super) gain: f64,
    pub(super) bias: f64,
    pub(super) range: [f64; 2],
    pub(super) time_constant: Option<f64>,
}

pub(super) fn actuated(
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

pub(super) fn axes(v: &Vector3<f64>) -> String {
    let names: Vec<&str> =
        ["x", "y", "z"].into_iter().zip(v.iter()).filter(|(_, c)| **c != 0.0).map(|(n, _)| n).collect();
    names.join(", ")
}

/// The rotor a site's actuators make: one actuator with a thrust and a
/// moment about it, or a thrust and a torque driven together.
pub(super) fn rotor(
    r: &Reader,
    site: &str,
    frame: &Frame,
    acts: &[Actuated],
) -> Result<MjcfRotor, InteropError> {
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
        action: RotorAction {
            p_OJ_B: frame.p,
            n_B,
            a: force_scale * thrust.gain,
            b: force_scale * thrust.bias,
            c: along * law.gain,
            d: along * law.bias,
            range: thrust.range,
        },
        time_constant: thrust.time_constant,
    })
}

/// The thrust actuators of `root`, grouped by the site they drive, in the
/// order of each site's first; actuators on joints, tendons or bodies are
/// said in `not_carried`.
fn by_site(
    root: &Element,
    r: &Reader,
    not_carried: &mut Vec<String>,
) -> Result<Vec<(String, Vec<Actuated>)>, InteropError> {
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
            let act = actuated(r, &what, &a.name, &attrs, not_carried)?;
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
    Ok(by_site)
}

/// The rotors: each actuated site's, at its frame among `sites`, in the
/// order of `rotor_sites` when given.
pub(super) fn rotors(
    root: &Element,
    r: &Reader,
    sites: &[(String, Frame)],
    rotor_sites: Option<&[String]>,
    not_carried: &mut Vec<String>,
) -> Result<Vec<MjcfRotor>, InteropError> {
    let by_site = by_site(root, r, not_carried)?;
    let mut rotors = Vec::new();
    // The first site of each name, as MuJoCo's lookup by name finds it.
    let mut site_frames: std::collections::HashMap<&str, Frame> = std::collections::HashMap::new();
    for (name, frame) in sites {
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
    Ok(rotors)
}
