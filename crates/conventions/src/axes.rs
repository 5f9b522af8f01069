use super::*;

/// Two unit vectors closer than this (rad, nearly) are one direction:
/// rows of the allocation matrix, or thrust axes. Rounding of a turn
/// written in decimals is about 1e-16; a tilt a designer means is 1e-2.
pub const AXIS_TOLERANCE: f64 = 1e-9;

fn degrees(u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    // The angle from the chord: no cancellation for small angles.
    (2.0 * ((u - v).norm() / 2.0).min(1.0).asin()).to_degrees()
}

pub(super) fn thrust_axes(layout: &Layout) -> Finding {
    let mut problems = Vec::new();
    let Some(first) = layout.rotors.first() else {
        return Finding {
            check: Check::ThrustAxes,
            holds: false,
            counts: true,
            summary: "no rotor".into(),
            problems: vec!["the vehicle has no rotor".into()],
        };
    };
    for r in &layout.rotors {
        if r.action.a <= 0.0 {
            problems.push(format!(
                "{}'s thrust does not rise with its command (a = {} N/{}): the controller's every thrust command would act backwards",
                r.label,
                short(r.action.a),
                layout.unit
            ));
        }
        if r.action.n_B.z <= 0.0 {
            problems.push(format!(
                "{} thrusts {} ({}, {}, {}) of {{B}}: its thrust cannot hold the vehicle up",
                r.label,
                if r.action.n_B.z < 0.0 { "down, along" } else { "sideways, along" },
                short(r.action.n_B.x),
                short(r.action.n_B.y),
                short(r.action.n_B.z)
            ));
        }
    }
    for r in &layout.rotors[1..] {
        if (r.action.n_B - first.action.n_B).norm() > AXIS_TOLERANCE {
            problems.push(format!(
                "{}'s thrust axis is {} degrees from {}'s: the thrusts are not parallel, so collective thrust also pushes sideways and yaws",
                r.label,
                short(degrees(&r.action.n_B, &first.action.n_B)),
                first.label
            ));
        }
    }
    let lean = degrees(&first.action.n_B, &Vector3::z());
    if problems.is_empty() && (first.action.n_B - Vector3::z()).norm() > AXIS_TOLERANCE {
        problems.push(format!(
            "every thrust axis leans {} degrees from +z of {{B}}: the controller's altitude law takes thrust along z, so hover tilts the vehicle",
            short(lean)
        ));
    }
    let summary = if problems.is_empty() {
        "parallel, along +z of {B}, each rising with its command".into()
    } else {
        format!("{} of {} rotors off", problems.len().min(layout.rotors.len()), layout.rotors.len())
    };
    Finding { check: Check::ThrustAxes, holds: problems.is_empty(), counts: true, summary, problems }
}
