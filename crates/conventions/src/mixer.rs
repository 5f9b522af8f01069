use super::*;

/// A coupling of the controller's mixer with the vehicle below this
/// fraction of the commanded axis is a fit: it is below the smallest slip
/// the verdict detects on the shipped scenarios (1e-6, docs/power.md), so
/// it changes no verdict.
pub const MIXER_FIT_TOLERANCE: f64 = 1e-6;

/// Where the controller's mixer puts each rotor (its direction from the
/// rotors' centre) and the reaction sign it assumes (docs/model.md
/// section 4: `tau_x = l (F4 - F2)`, `tau_y = l (F3 - F1)`,
/// `tau_z = k (F2 + F4 - F1 - F3)`).
const MIXER_ROTORS: [(&str, [f64; 2], f64); 4] = [
    ("front, +x", [1.0, 0.0], -1.0),
    ("right, -y", [0.0, -1.0], 1.0),
    ("rear, -x", [-1.0, 0.0], -1.0),
    ("left, +y", [0.0, 1.0], 1.0),
];

/// The mixer a flight's controller uses, as the fit check reads it.
#[derive(Debug, Clone, Copy)]
pub enum MixerFit<'a> {
    /// The paper's, for the controller of this configuration (its arm
    /// length and actuator).
    Paper(&'a ControllerConfig),
    /// The vehicle's allocation, inverted ([`Mixer::of_vehicle`]), with
    /// the controller's actuator.
    Vehicle(&'a Mixer, &'a Actuator),
}

pub(super) fn mixer_fit(layout: &Layout, A: &DMatrix<f64>, fit: MixerFit<'_>) -> Finding {
    match fit {
        MixerFit::Paper(config) => mixer(layout, A, config),
        MixerFit::Vehicle(m, act) => allocation_mixer(layout, A, m, act),
    }
}

/// The finding of a layout that has not four rotors (every mixer drives
/// four), if it has not.
fn not_four(layout: &Layout) -> Option<Finding> {
    (layout.rotors.len() != 4).then(|| Finding {
        check: Check::Mixer,
        holds: false,
        counts: false,
        summary: "the controller's mixer drives four rotors".into(),
        problems: vec![format!("the vehicle has {} rotors; the mixer drives four", layout.rotors.len())],
    })
}

/// The fit of a vehicle's allocation, inverted: it fits when the layout's
/// allocation times the mixer's volts per command is the identity (which
/// it is, up to rounding, for the vehicle it was made from).
fn allocation_mixer(layout: &Layout, A: &DMatrix<f64>, m: &Mixer, act: &Actuator) -> Finding {
    if let Some(refused) = not_four(layout) {
        return refused;
    }
    // Volts per unit of each command: the mixer is affine, so its linear
    // part is its answer to each unit command less its answer to none.
    let zero = m.unclamped(&Demand::default(), act);
    let unit = |command: usize| {
        let mut d = [0.0; 4];
        d[command] = 1.0;
        Demand { thrust: d[0], tau_x: d[1], tau_y: d[2], tau_z: d[3] }
    };
    let X = Matrix4::from_fn(|i, command| m.unclamped(&unit(command), act)[i] - zero[i]);
    let G = Matrix4::from_iterator(A.iter().copied()) * X;
    let reach = layout.rotors.iter().map(|r| r.action.p_OJ_B.xy().norm()).fold(0.0, f64::max);
    let D = Matrix4::from_diagonal(&Vector4::new(1.0, 1.0 / reach, 1.0 / reach, 1.0 / reach));
    let Gn = D * G * D.try_inverse().unwrap_or_else(Matrix4::identity);
    let problems = command_problems(&G, &Gn);
    let summary = if problems.is_empty() {
        "the vehicle's own allocation, inverted, fits: each moment command moves its own axis only".to_owned()
    } else {
        "the vehicle's allocation, inverted, does not fit this configuration".to_owned()
    };
    Finding { check: Check::Mixer, holds: problems.is_empty(), counts: false, summary, problems }
}

fn mixer(layout: &Layout, A: &DMatrix<f64>, config: &ControllerConfig) -> Finding {
    if let Some(refused) = not_four(layout) {
        return refused;
    }
    let act = config.actuator();
    let l = config.arm_length();
    let k = act.c / act.a;
    // Volts per unit of each command (T, tau_x, tau_y, tau_z), the mixer's
    // linear part (docs/model.md section 4).
    let per = |i: usize, command: usize| -> f64 {
        let force = match (i, command) {
            (_, 0) => 0.25,
            (1, 1) => -0.5 / l,
            (3, 1) => 0.5 / l,
            (0, 2) => -0.5 / l,
            (2, 2) => 0.5 / l,
            (0 | 2, 3) => -0.25 / k,
            (1 | 3, 3) => 0.25 / k,
            _ => 0.0,
        };
        force / act.a
    };
    let X = Matrix4::from_fn(per);
    let A4 = Matrix4::from_iterator(A.iter().copied());
    let G = A4 * X;
    // Moments as forces at the arm: every entry dimensionless.
    let D = Matrix4::from_diagonal(&Vector4::new(1.0, 1.0 / l, 1.0 / l, 1.0 / l));
    let Gn = D * G * D.try_inverse().expect("a diagonal of positive numbers");
    let mut problems = command_problems(&G, &Gn);
    // Where the rotors sit and how they turn, against the mixer's picture.
    if !problems.is_empty() {
        problems.extend(placement_problems(layout));
    }
    let coupling: Vec<String> = (1..4)
        .filter(|&m| G[(m, 0)].abs() > MIXER_FIT_TOLERANCE * l)
        .map(|m| format!("{} {} N m", AXES[m], short(G[(m, 0)])))
        .collect();
    let trim = if coupling.is_empty() {
        String::new()
    } else {
        format!(
            "; each newton of thrust also makes {} about the CoG (its offset from the rotors' centre), which the integrators trim",
            coupling.join(", ")
        )
    };
    let summary = if problems.is_empty() {
        format!(
            "the paper's mixer (rotor 1 front, 2 right, 3 rear, 4 left; reaction signs -1, +1, -1, +1; arm {} m, k = c/a = {} m) fits: each moment command moves its own axis only{trim}",
            short(l),
            short(k)
        )
    } else {
        format!(
            "the paper's mixer (rotor 1 front, 2 right, 3 rear, 4 left; reaction signs -1, +1, -1, +1; arm {} m) does not fit this vehicle",
            short(l)
        )
    };
    Finding { check: Check::Mixer, holds: problems.is_empty(), counts: false, summary, problems }
}

/// What the mixer's commands do on this vehicle against what they ask
/// for: `G` the allocation times the mixer, `Gn` the same with moments as
/// forces at the arm (every entry dimensionless).
fn command_problems(G: &Matrix4<f64>, Gn: &Matrix4<f64>) -> Vec<String> {
    let mut problems = Vec::new();
    for command in 1..4 {
        let gain = Gn[(command, command)];
        let name = AXES[command];
        if gain <= 0.0 {
            problems.push(format!(
                "a {name} command {} (gain {}): the {name} loop would diverge",
                if gain < 0.0 {
                    format!("turns the vehicle the wrong way about {name}")
                } else {
                    format!("makes no {name} at all")
                },
                short(G[(command, command)])
            ));
        } else if (gain - 1.0).abs() > MIXER_FIT_TOLERANCE {
            problems.push(format!(
                "a {name} command gets {} of the {name} moment it asks for",
                short(G[(command, command)])
            ));
        }
        for other in 0..4 {
            if other != command && Gn[(other, command)].abs() > MIXER_FIT_TOLERANCE * gain.abs().max(1.0) {
                let unit = if other == 0 { "N" } else { "N m" };
                problems.push(format!(
                    "a {name} command also {} {} {unit} per N m of {name} asked",
                    match other {
                        0 => "changes the thrust by",
                        1 => "rolls by",
                        2 => "pitches by",
                        _ => "yaws by",
                    },
                    short(G[(other, command)])
                ));
            }
        }
    }
    if (Gn[(0, 0)] - 1.0).abs() > MIXER_FIT_TOLERANCE {
        problems.push(format!("a thrust command gets {} of the thrust it asks for", short(G[(0, 0)])));
    }
    problems
}

/// How far a rotor sits from where the mixer puts it about the rotors'
/// centre, degrees, and still counts as there (rounding of the atan2).
const PLACE_DEGREES: f64 = 1e-6;

/// Where the rotors sit and how they turn, against the mixer's picture
/// (rotor 1 front, 2 right, 3 rear, 4 left; its reaction signs).
fn placement_problems(layout: &Layout) -> Vec<String> {
    let mut problems = Vec::new();
    let centre = layout.rotors.iter().map(|r| r.action.p_OJ_B).sum::<Vector3<f64>>() / 4.0;
    for (r, (place, direction, reaction)) in layout.rotors.iter().zip(MIXER_ROTORS) {
        let p = r.action.p_OJ_B - centre;
        let at = p.y.atan2(p.x).to_degrees();
        let expected = direction[1].atan2(direction[0]).to_degrees();
        let off = (at - expected + 540.0).rem_euclid(360.0) - 180.0;
        if off.abs() > PLACE_DEGREES {
            problems.push(format!(
            "{} sits at {} degrees about the rotors' centre, where the mixer puts rotor {} ({place}, {} degrees)",
            r.label,
            short(at),
            r.number,
            short(expected)
        ));
        }
        if r.action.c != 0.0 && r.action.c.signum() != reaction {
            problems.push(format!(
                "{} turns the body {} where the mixer takes rotor {}'s reaction sign as {}",
                r.label,
                sign(r.action.c),
                r.number,
                sign(reaction)
            ));
        }
    }
    problems
}
