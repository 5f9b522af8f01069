use super::*;

pub(super) fn spin(layout: &Layout) -> Finding {
    let rotors = &layout.rotors;
    let mut problems = Vec::new();
    for r in rotors {
        if r.action.c == 0.0 {
            problems
                .push(format!("{} has no reaction moment: its spin is unknown and it gives no yaw", r.label));
        }
        if let Some(s) = r.spin {
            // A propeller spun counter-clockwise seen from above (angular
            // velocity +z) is driven by a +z torque from the motor, whose
            // reaction turns the body about -z.
            let expected = match s {
                Spin::Ccw => -1.0,
                Spin::Cw => 1.0,
            };
            if r.action.c != 0.0 && r.action.c.signum() != expected {
                problems.push(format!(
                    "{} spins {} (seen from above) but its reaction sign is {}: a propeller spun {} turns the body the other way ({})",
                    r.label,
                    s.name(),
                    sign(r.action.c),
                    s.name(),
                    sign(expected)
                ));
            }
        }
    }
    if rotors.len() != 4 || rotors.iter().any(|r| r.action.c == 0.0) {
        let summary = "not judged: it needs four rotors, each with a reaction moment".into();
        return Finding { check: Check::Spin, holds: problems.is_empty(), counts: true, summary, problems };
    }
    // The rotors in their order around their centre.
    let centre = rotors.iter().map(|r| r.action.p_OJ_B).sum::<Vector3<f64>>() / 4.0;
    let mut ring: Vec<usize> = (0..4).collect();
    let angle = |i: usize| {
        let p = rotors[i].action.p_OJ_B - centre;
        p.y.atan2(p.x)
    };
    ring.sort_by(|&a, &b| angle(a).total_cmp(&angle(b)));
    let positive: Vec<usize> = rotors.iter().filter(|r| r.action.c > 0.0).map(|r| r.number).collect();
    let negative: Vec<usize> = rotors.iter().filter(|r| r.action.c < 0.0).map(|r| r.number).collect();
    if positive.is_empty() || negative.is_empty() {
        problems.push(format!(
            "all four rotors turn the body the same way (reaction sign {}): nothing balances their reaction, so yaw cannot be held",
            sign(rotors[0].action.c)
        ));
    } else {
        for j in 0..4 {
            let (p, q) = (ring[j], ring[(j + 1) % 4]);
            if rotors[p].action.c.signum() == rotors[q].action.c.signum() {
                let (a, b) = (rotors[p].number.min(rotors[q].number), rotors[p].number.max(rotors[q].number));
                problems.push(format!(
                    "rotors {a} and {b} are neighbours and turn the body the same way (reaction sign {}): same-spin rotors belong on the diagonals, or yaw drags roll or pitch with it",
                    sign(rotors[p].action.c)
                ));
            }
        }
    }
    let summary = format!(
        "rotors {} turn the body one way (reaction sign -1) and {} the other (+1){}",
        list(&negative),
        list(&positive),
        if problems.is_empty() { ", on the diagonals" } else { "" }
    );
    Finding { check: Check::Spin, holds: problems.is_empty(), counts: true, summary, problems }
}
