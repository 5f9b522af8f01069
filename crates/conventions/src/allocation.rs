use super::*;

/// A singular value below this fraction of the largest is zero: a layout
/// that is degenerate in exact arithmetic leaves about 1e-16 of rounding
/// there; a real vehicle's smallest is 1e-2 or more of its largest.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// The most iterations the allocation matrix's SVD may take: a 4 x 4
/// matrix converges in a few dozen; a thousand is far beyond any that
/// converges at all.
pub const MAX_SVD_ITERATIONS: usize = 1000;

/// The four axes of the allocation matrix, in its row order.
pub const AXES: [&str; 4] = ["thrust", "roll", "pitch", "yaw"];

/// Unit vectors closer than [`AXIS_TOLERANCE`] up to sign: the distance
/// between them (or between one and the other's opposite), nearly the
/// angle, with no cancellation.
fn parallel(u: &[f64], v: &[f64]) -> bool {
    let (nu, nv) = (norm(u), norm(v));
    if nu == 0.0 || nv == 0.0 {
        return false;
    }
    let diff = u.iter().zip(v).map(|(a, b)| (a / nu - b / nv).powi(2)).sum::<f64>().sqrt();
    let sum = u.iter().zip(v).map(|(a, b)| (a / nu + b / nv).powi(2)).sum::<f64>().sqrt();
    diff.min(sum) <= AXIS_TOLERANCE
}

fn norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |n, x| n.hypot(*x))
}

/// The allocation matrix about the CoG: column `i` is rotor `i`'s thrust
/// along z of {B} and its moments per unit of command.
pub(super) fn matrix(layout: &Layout) -> DMatrix<f64> {
    let n = layout.rotors.len();
    DMatrix::from_fn(4, n, |row, i| {
        let r = &layout.rotors[i];
        let force = r.action.n_B * r.action.a;
        let moment = (r.action.p_OJ_B - layout.p_OC_B).cross(&force) + r.action.n_B * r.action.c;
        [force.z, moment.x, moment.y, moment.z][row]
    })
}

/// The wrench of every rotor at zero command, in the matrix's rows.
pub(super) fn bias(layout: &Layout) -> Vector4<f64> {
    layout.rotors.iter().fold(Vector4::zeros(), |sum, r| {
        let force = r.action.n_B * r.action.b;
        let moment = (r.action.p_OJ_B - layout.p_OC_B).cross(&force) + r.action.n_B * r.action.d;
        sum + Vector4::new(force.z, moment.x, moment.y, moment.z)
    })
}

pub(super) fn allocation(layout: &Layout, A: &DMatrix<f64>) -> (Allocation, Finding) {
    let n = layout.rotors.len();
    let rows: Vec<Vec<f64>> = (0..4).map(|k| A.row(k).iter().copied().collect()).collect();
    let scaled = DMatrix::from_fn(4, n, |k, i| {
        let s = norm(&rows[k]);
        if s == 0.0 { 0.0 } else { A[(k, i)] / s }
    });
    // nalgebra's SVD iterates until it converges, which a matrix whose
    // entries span hundreds of decades (a gear of 1e300 beside one of 1)
    // never does: the iterations are bounded, and a matrix that does not
    // converge within them, or holds a non-finite entry, is a failed check.
    let finite = A.iter().all(|x| x.is_finite());
    let svd =
        if finite { scaled.clone().try_svd(true, false, f64::EPSILON, MAX_SVD_ITERATIONS) } else { None };
    let Some(svd) = svd else {
        let matrix = (0..n).map(|i| [A[(0, i)], A[(1, i)], A[(2, i)], A[(3, i)]]).collect();
        let why = if finite {
            format!(
                "it did not converge in {MAX_SVD_ITERATIONS} iterations (its entries span too many decades)"
            )
        } else {
            "it has a non-finite entry (a gain or a place beyond f64)".to_owned()
        };
        let problems = vec![format!("the allocation matrix cannot be decomposed: {why}")];
        return (
            Allocation {
                matrix,
                singular_values: Vec::new(),
                rank: 0,
                condition: f64::INFINITY,
                commandable: Vec::new(),
            },
            Finding {
                check: Check::Allocation,
                holds: false,
                counts: true,
                summary: "not decomposed".into(),
                problems,
            },
        );
    };
    let mut singular: Vec<f64> = svd.singular_values.iter().copied().collect();
    singular.sort_by(|a, b| b.total_cmp(a));
    let largest = singular.first().copied().unwrap_or(0.0);
    let rank = singular.iter().filter(|&&s| s > RANK_TOLERANCE * largest).count();
    let condition = if rank == 4 { largest / singular[3] } else { f64::INFINITY };
    // The left null space: the combinations of rows that vanish.
    let mut null: Vec<Vector4<f64>> = Vec::new();
    if let Some(u) = &svd.u {
        for (j, s) in svd.singular_values.iter().enumerate() {
            if *s <= RANK_TOLERANCE * largest {
                null.push(Vector4::from_iterator(u.column(j).iter().copied()));
            }
        }
    }
    let commandable: Vec<&'static str> = if rank == 4 {
        AXES.to_vec()
    } else if n >= 4 {
        (0..4).filter(|&k| null.iter().all(|v| v[k].abs() <= RANK_TOLERANCE)).map(|k| AXES[k]).collect()
    } else {
        Vec::new()
    };
    let problems = row_problems(layout, &rows, &null, rank);
    let summary = if rank == 4 {
        format!(
            "rank 4, condition {} (rows scaled to unit length): thrust, roll, pitch and yaw can each be commanded alone",
            short(condition)
        )
    } else {
        format!(
            "rank {rank} of 4: {} can be commanded alone",
            if commandable.is_empty() { "no axis".to_owned() } else { words(&commandable) }
        )
    };
    let matrix = (0..n).map(|i| [A[(0, i)], A[(1, i)], A[(2, i)], A[(3, i)]]).collect();
    let holds = problems.is_empty() && rank == 4;
    (
        Allocation { matrix, singular_values: singular, rank, condition, commandable },
        Finding { check: Check::Allocation, holds, counts: true, summary, problems },
    )
}

/// One line for two parallel rows `j < k` of the allocation matrix: which
/// axis drags which, and the rotors that make it so.
fn parallel_rows(layout: &Layout, rows: &[Vec<f64>], j: usize, k: usize) -> String {
    let head = format!("{} cannot be commanded without {}", AXES[k], AXES[j]);
    let numbers = |f: &dyn Fn(usize) -> bool| -> Vec<usize> {
        layout.rotors.iter().enumerate().filter(|(i, _)| f(*i)).map(|(_, r)| r.number).collect()
    };
    match (j, k) {
        (0, 3) => {
            let s = sign(rows[3][0]);
            format!(
                "{head}: every rotor turns the body the same way (reaction sign {s}), so nothing balances their reaction and yaw follows thrust"
            )
        }
        (1 | 2, 3) => {
            // A side: the rotors whose moment about this axis has one sign.
            let sides: [(&str, bool); 2] = if j == 1 {
                [("left, +y", true), ("right, -y", false)]
            } else {
                [("rear, -x", true), ("front, +x", false)]
            };
            let mut groups = Vec::new();
            for (side, positive) in sides {
                let on_side = |i: usize| rows[j][i] != 0.0 && (rows[j][i] > 0.0) == positive;
                for spin in [true, false] {
                    let same = numbers(&|i| on_side(i) && (rows[3][i] > 0.0) == spin);
                    if same.len() >= 2 {
                        groups.push(format!(
                            "rotors {} spin the same way on the same side ({side})",
                            list(&same)
                        ));
                    }
                }
            }
            let why = if groups.is_empty() {
                "each rotor's yaw moment is proportional to its moment about that axis".to_owned()
            } else {
                groups.join("; ")
            };
            format!("{head}: {why}; same-spin rotors belong on the diagonals")
        }
        (1, 2) => {
            format!("{head}: the rotors lie on one line through the CoG, so they cannot roll and pitch apart")
        }
        (0, 1 | 2) => format!(
            "{head}: every rotor sits on one line beside the CoG, so thrust always turns the vehicle about {}",
            AXES[k]
        ),
        _ => format!("{head}: their rows are parallel"),
    }
}

/// What keeps the rows of a layout's allocation from commanding each axis
/// alone: a rotor count other than four, an axis no rotor makes, two
/// parallel rows, or (when none of these says why) the dependence of the
/// left null space `null` of a matrix of `rank` below 4.
fn row_problems(layout: &Layout, rows: &[Vec<f64>], null: &[Vector4<f64>], rank: usize) -> Vec<String> {
    let n = layout.rotors.len();
    let mut problems = Vec::new();
    if n != 4 {
        problems.push(format!(
            "{} rotors: a quadrotor has four; at most {} of the four axes can be commanded",
            n,
            n.min(4)
        ));
    }
    for (k, row) in rows.iter().enumerate() {
        if norm(row) == 0.0 {
            problems.push(format!(
                "no rotor makes any {}{}: that axis cannot be commanded at all",
                AXES[k],
                if k == 0 { "" } else { " moment" }
            ));
        }
    }
    for j in 0..4 {
        for k in j + 1..4 {
            if parallel(&rows[j], &rows[k]) {
                problems.push(parallel_rows(layout, rows, j, k));
            }
        }
    }
    if rank < 4 && n >= 4 && problems.is_empty() {
        for v in null {
            let mut terms = String::new();
            for k in (0..4).filter(|&k| v[k].abs() > RANK_TOLERANCE) {
                let sign = match (terms.is_empty(), v[k] < 0.0) {
                    (true, false) => "",
                    (true, true) => "-",
                    (false, false) => " + ",
                    (false, true) => " - ",
                };
                let _ = write!(terms, "{sign}{} {}", short(v[k].abs()), AXES[k]);
            }
            problems.push(format!(
            "the rows are dependent ({terms} = 0, rows scaled to unit length): {} cannot each be commanded alone",
            words(&(0..4).filter(|&k| v[k].abs() > RANK_TOLERANCE).map(|k| AXES[k]).collect::<Vec<_>>())
        ));
        }
    }
    problems
}
