use super::*;

pub(super) fn hover(layout: &Layout, A: &DMatrix<f64>, rank: usize) -> (Option<Hover>, Finding) {
    let weight = layout.mass * layout.gravity;
    let inverse = (layout.rotors.len() == 4 && rank == 4)
        .then(|| Matrix4::from_iterator(A.iter().copied()).try_inverse())
        .flatten();
    let Some(inverse) = inverse else {
        let why = if layout.rotors.len() != 4 {
            "it needs four rotors"
        } else {
            "the allocation matrix is singular"
        };
        let finding = Finding {
            check: Check::Hover,
            holds: false,
            counts: true,
            summary: "not solved".into(),
            problems: vec![format!("hover cannot be solved: {why}")],
        };
        return (None, finding);
    };
    let wrench = Vector4::new(weight, 0.0, 0.0, 0.0) - bias(layout);
    let u = inverse * wrench;
    let mut problems = Vec::new();
    let unit = &layout.unit;
    for (i, r) in layout.rotors.iter().enumerate() {
        let [lo, hi] = r.action.range;
        if u[i] < lo || u[i] > hi {
            problems.push(format!(
                "hover needs {} {unit} on {}, {} its range [{}, {}] {unit}: the vehicle ({} kg) cannot hold itself level",
                short(u[i]),
                r.label,
                if u[i] > hi { "above" } else { "below" },
                short(lo),
                short(hi),
                short(layout.mass)
            ));
        }
    }
    // From hover, how far each axis goes before a rotor's range ends.
    let margins: Vec<[f64; 2]> = (0..4)
        .map(|k| {
            let direction = inverse.column(k);
            let reach = |s: f64| {
                (0..4)
                    .filter_map(|i| {
                        let du = s * direction[i];
                        let [lo, hi] = layout.rotors[i].action.range;
                        if du > 0.0 {
                            Some((hi - u[i]) / du)
                        } else if du < 0.0 {
                            Some((lo - u[i]) / du)
                        } else {
                            None
                        }
                    })
                    .fold(f64::INFINITY, f64::min)
                    .max(0.0)
            };
            [reach(1.0), reach(-1.0)]
        })
        .collect();
    let feasible = problems.is_empty();
    let commands: Vec<f64> = u.iter().copied().collect();
    let summary = {
        let volts: Vec<String> = commands.iter().map(|v| short(*v)).collect();
        let [lo, hi] = layout.rotors[0].action.range;
        let axis = |k: usize, unit: &str| {
            let [up, down] = margins[k];
            if (up - down).abs() <= 1e-9 * up.max(down) {
                format!("{} ±{} {unit}", AXES[k], short(up))
            } else {
                format!("{} +{} / -{} {unit}", AXES[k], short(up), short(down))
            }
        };
        format!(
            "at {} {unit} (range [{}, {}] {unit}); margins from there: {}, {}, {}, {}",
            volts.join(" "),
            short(lo),
            short(hi),
            axis(0, "N"),
            axis(1, "N m"),
            axis(2, "N m"),
            axis(3, "N m")
        )
    };
    (
        Some(Hover { commands, feasible, margins }),
        Finding { check: Check::Hover, holds: feasible, counts: true, summary, problems },
    )
}
