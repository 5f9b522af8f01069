//! A vehicle's conventions, checked before any flight (`quadcog check`):
//! the errors that published models carry and no simulation shows until a
//! controller meets them.
//!
//! A [`Layout`] is what the checks need: the mass and CoG, and per rotor
//! its point, thrust axis, thrust and moment per unit of command and the
//! command's range, as a file states them ([`Layout::of`] for a quadcog
//! vehicle; the CLI builds one from an MJCF file as it stands). [`check`]
//! returns [`Conventions`]: one [`Finding`] per check, each a summary and
//! one line per failure naming the rotors, the numbers and what a
//! controller would suffer.
//!
//! - **allocation**: the matrix of each rotor's thrust and roll, pitch and
//!   yaw moments about the CoG per unit of command; its rank, its
//!   conditioning, which axes can be commanded alone; a rank below 4 names
//!   the rows that are parallel and the rotors that make them so.
//! - **spin**: same-spin rotors on the diagonals; the reaction sign
//!   consistent with the spin the file states.
//! - **thrust axes**: parallel, along +z of {B}, rising with the command.
//! - **hover**: feasible inside the command's range, and the margin left
//!   on each axis from there.
//! - **cog**: inside the rotors' polygon.
//! - **mixer**: whether the controller's mixer (docs/model.md section 4:
//!   rotor 1 front, 2 right, 3 rear, 4 left, reaction signs -, +, -, +)
//!   fits the vehicle, and what it would get wrong if not. Reported, but
//!   it does not decide [`Conventions::holds`]: a vehicle is not defective
//!   because the paper's mixer was written for another layout.
//!
//! ```
//! use quadcog_conventions::{Layout, check};
//! use quadcog_controller::ControllerConfig;
//! use quadcog_vehicle::Vehicle;
//! let paper = Vehicle::paper();
//! let config = ControllerConfig::paper(&paper);
//! let layout = Layout::of(&paper, config.gravity());
//! let conventions = check(&layout, Some(&config));
//! assert!(conventions.holds());
//! assert_eq!(conventions.allocation.rank, 4);
//! ```
#![allow(non_snake_case)]

use std::fmt::Write;

use nalgebra::{DMatrix, Matrix4, Vector3, Vector4};
use quadcog_controller::ControllerConfig;
use quadcog_input::short;
use quadcog_vehicle::{Spin, Vehicle};
use serde::Serialize;

/// A singular value below this fraction of the largest is zero: a layout
/// that is degenerate in exact arithmetic leaves about 1e-16 of rounding
/// there; a real vehicle's smallest is 1e-2 or more of its largest.
pub const RANK_TOLERANCE: f64 = 1e-9;
/// Two unit vectors closer than this (rad, nearly) are one direction:
/// rows of the allocation matrix, or thrust axes. Rounding of a turn
/// written in decimals is about 1e-16; a tilt a designer means is 1e-2.
pub const AXIS_TOLERANCE: f64 = 1e-9;
/// A coupling of the controller's mixer with the vehicle below this
/// fraction of the commanded axis is a fit: it is below the smallest slip
/// the verdict detects on the shipped scenarios (1e-6, docs/power.md), so
/// it changes no verdict.
pub const MIXER_FIT_TOLERANCE: f64 = 1e-6;

/// The most iterations the allocation matrix's SVD may take: a 4 x 4
/// matrix converges in a few dozen; a thousand is far beyond any that
/// converges at all.
pub const MAX_SVD_ITERATIONS: usize = 1000;

/// The four axes of the allocation matrix, in its row order.
pub const AXES: [&str; 4] = ["thrust", "roll", "pitch", "yaw"];

/// One rotor as the checks see it, in {B}.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorLayout {
    /// How messages name it: `rotor 1`, or with its site.
    pub label: String,
    /// Its number in motor order, 1-based.
    pub number: usize,
    /// The propeller joint J_i from O, m.
    pub p_OJ_B: Vector3<f64>,
    /// The thrust's direction (a unit vector).
    pub n_B: Vector3<f64>,
    /// Thrust per unit of command along `n_B`, N/u.
    pub a: f64,
    /// Thrust at zero command, N.
    pub b: f64,
    /// Moment about `n_B` per unit of command, N m/u; its sign is the
    /// reaction sign.
    pub c: f64,
    /// Moment about `n_B` at zero command, N m.
    pub d: f64,
    /// The command's range, u.
    pub range: [f64; 2],
    /// The propeller's spin, seen from above, where the file states it.
    pub spin: Option<Spin>,
}

/// What the checks need of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The vehicle's name.
    pub name: String,
    /// Its total mass, kg.
    pub mass: f64,
    /// Its CoG C from O, in {B}, m.
    pub p_OC_B: Vector3<f64>,
    /// Gravity, m/s^2.
    pub gravity: f64,
    /// The unit of the command (`V` for a quadcog vehicle).
    pub unit: String,
    /// The rotors in motor order.
    pub rotors: Vec<RotorLayout>,
}

impl Layout {
    /// The layout of a validated vehicle (its payload, if any, aboard):
    /// every thrust along +z of {B}, one actuator for all four, the
    /// reaction signs and any `spin` its file states.
    pub fn of(vehicle: &Vehicle, gravity: f64) -> Self {
        let act = vehicle.actuator();
        let mp = vehicle.mass_properties();
        let rotors = vehicle
            .rotors()
            .iter()
            .map(|r| RotorLayout {
                label: format!("rotor {}", r.index),
                number: r.index,
                p_OJ_B: r.p_OJ_B,
                n_B: Vector3::z(),
                a: act.a,
                b: act.b,
                c: r.reaction_sign * act.c,
                d: r.reaction_sign * act.d,
                range: [act.v_min, act.v_max],
                spin: vehicle.spec().rotors.iter().find(|s| s.index as usize == r.index).and_then(|s| s.spin),
            })
            .collect();
        Self {
            name: vehicle.name().to_owned(),
            mass: mp.mass,
            p_OC_B: mp.p_OC_B,
            gravity,
            unit: "V".into(),
            rotors,
        }
    }
}

/// Which check a [`Finding`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Check {
    /// The allocation matrix.
    Allocation,
    /// Spin directions.
    Spin,
    /// Thrust axes.
    ThrustAxes,
    /// Hover inside the command's range.
    Hover,
    /// The CoG inside the rotors' polygon.
    Cog,
    /// The controller's mixer (reported; does not decide the exit code).
    Mixer,
}

impl Check {
    /// Its name in the output.
    pub fn name(self) -> &'static str {
        match self {
            Check::Allocation => "allocation",
            Check::Spin => "spin",
            Check::ThrustAxes => "thrust axes",
            Check::Hover => "hover",
            Check::Cog => "cog",
            Check::Mixer => "mixer",
        }
    }
}

/// The outcome of one check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// The check.
    pub check: Check,
    /// Whether it holds (for the mixer: whether it fits).
    pub holds: bool,
    /// Whether it decides [`Conventions::holds`] (every check but the
    /// mixer).
    pub counts: bool,
    /// One line: what was found.
    pub summary: String,
    /// One line per failure: the rotors, the numbers, and what a
    /// controller would suffer.
    pub problems: Vec<String>,
}

/// The allocation matrix and what its numbers say.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Allocation {
    /// Rows thrust, roll, pitch, yaw (N, N m about the CoG) per unit of
    /// each rotor's command, one column per rotor.
    pub matrix: Vec<[f64; 4]>,
    /// The singular values of the matrix with each row scaled to unit
    /// length, largest first (dimensionless).
    pub singular_values: Vec<f64>,
    /// Its rank.
    pub rank: usize,
    /// The ratio of the largest singular value to the smallest (infinite
    /// at a rank below 4).
    pub condition: f64,
    /// The axes that can each be commanded alone.
    pub commandable: Vec<&'static str>,
}

/// Hover and the margin left from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hover {
    /// The command of each rotor that holds the vehicle level, u.
    pub commands: Vec<f64>,
    /// Whether every command lies inside its range.
    pub feasible: bool,
    /// Per axis (thrust N, roll, pitch, yaw N m): how far it can be pushed
    /// up and down from hover before a rotor reaches its range's end.
    pub margins: Vec<[f64; 2]>,
}

/// Every check of one vehicle configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conventions {
    /// The vehicle's name.
    pub vehicle: String,
    /// Its mass, kg.
    pub mass: f64,
    /// Its CoG from O in {B}, m.
    pub p_OC_B: [f64; 3],
    /// The allocation matrix.
    pub allocation: Allocation,
    /// Hover, when the matrix has rank 4 and four rotors.
    pub hover: Option<Hover>,
    /// The findings, in the order of [`Check`].
    pub findings: Vec<Finding>,
}

impl Conventions {
    /// Whether every check that counts holds (the mixer's fit does not
    /// count).
    pub fn holds(&self) -> bool {
        self.findings.iter().all(|f| f.holds || !f.counts)
    }

    /// The failed checks' lines, and the mixer's if it does not fit: what
    /// a flight prints before its verdict.
    pub fn preflight_lines(&self) -> Vec<String> {
        self.findings
            .iter()
            .filter(|f| !f.holds)
            .flat_map(|f| {
                let label = if f.counts { "FAIL" } else { "note" };
                f.problems.iter().map(move |p| format!("{label} {}: {p}", f.check.name()))
            })
            .collect()
    }

    /// The findings as text, one line per check and one per problem.
    pub fn text(&self) -> String {
        let mut out = String::new();
        for f in &self.findings {
            let label = match (f.holds, f.counts) {
                (true, true) => "ok  ",
                (false, true) => "FAIL",
                (true, false) => "fits",
                (false, false) => "note",
            };
            let _ = writeln!(out, "  {label} {:12} {}", f.check.name(), f.summary);
            for p in &f.problems {
                let _ = writeln!(out, "       {:12} - {p}", "");
            }
        }
        out
    }
}

fn list(numbers: &[usize]) -> String {
    let text: Vec<String> = numbers.iter().map(usize::to_string).collect();
    words(&text.iter().map(String::as_str).collect::<Vec<_>>())
}

/// `["a", "b", "c"]` as `a, b and c`.
fn words(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

fn sign(x: f64) -> &'static str {
    if x < 0.0 { "-1" } else { "+1" }
}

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
fn matrix(layout: &Layout) -> DMatrix<f64> {
    let n = layout.rotors.len();
    DMatrix::from_fn(4, n, |row, i| {
        let r = &layout.rotors[i];
        let force = r.n_B * r.a;
        let moment = (r.p_OJ_B - layout.p_OC_B).cross(&force) + r.n_B * r.c;
        [force.z, moment.x, moment.y, moment.z][row]
    })
}

/// The wrench of every rotor at zero command, in the matrix's rows.
fn bias(layout: &Layout) -> Vector4<f64> {
    layout.rotors.iter().fold(Vector4::zeros(), |sum, r| {
        let force = r.n_B * r.b;
        let moment = (r.p_OJ_B - layout.p_OC_B).cross(&force) + r.n_B * r.d;
        sum + Vector4::new(force.z, moment.x, moment.y, moment.z)
    })
}

fn allocation(layout: &Layout, A: &DMatrix<f64>) -> (Allocation, Finding) {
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
                problems.push(parallel_rows(layout, &rows, j, k));
            }
        }
    }
    if rank < 4 && n >= 4 && problems.is_empty() {
        for v in &null {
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

fn spin(layout: &Layout) -> Finding {
    let rotors = &layout.rotors;
    let mut problems = Vec::new();
    for r in rotors {
        if r.c == 0.0 {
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
            if r.c != 0.0 && r.c.signum() != expected {
                problems.push(format!(
                    "{} spins {} (seen from above) but its reaction sign is {}: a propeller spun {} turns the body the other way ({})",
                    r.label,
                    s.name(),
                    sign(r.c),
                    s.name(),
                    sign(expected)
                ));
            }
        }
    }
    if rotors.len() != 4 || rotors.iter().any(|r| r.c == 0.0) {
        let summary = "not judged: it needs four rotors, each with a reaction moment".into();
        return Finding { check: Check::Spin, holds: problems.is_empty(), counts: true, summary, problems };
    }
    // The rotors in their order around their centre.
    let centre = rotors.iter().map(|r| r.p_OJ_B).sum::<Vector3<f64>>() / 4.0;
    let mut ring: Vec<usize> = (0..4).collect();
    let angle = |i: usize| {
        let p = rotors[i].p_OJ_B - centre;
        p.y.atan2(p.x)
    };
    ring.sort_by(|&a, &b| angle(a).total_cmp(&angle(b)));
    let positive: Vec<usize> = rotors.iter().filter(|r| r.c > 0.0).map(|r| r.number).collect();
    let negative: Vec<usize> = rotors.iter().filter(|r| r.c < 0.0).map(|r| r.number).collect();
    if positive.is_empty() || negative.is_empty() {
        problems.push(format!(
            "all four rotors turn the body the same way (reaction sign {}): nothing balances their reaction, so yaw cannot be held",
            sign(rotors[0].c)
        ));
    } else {
        for j in 0..4 {
            let (p, q) = (ring[j], ring[(j + 1) % 4]);
            if rotors[p].c.signum() == rotors[q].c.signum() {
                let (a, b) = (rotors[p].number.min(rotors[q].number), rotors[p].number.max(rotors[q].number));
                problems.push(format!(
                    "rotors {a} and {b} are neighbours and turn the body the same way (reaction sign {}): same-spin rotors belong on the diagonals, or yaw drags roll or pitch with it",
                    sign(rotors[p].c)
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

fn degrees(u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    // The angle from the chord: no cancellation for small angles.
    (2.0 * ((u - v).norm() / 2.0).min(1.0).asin()).to_degrees()
}

fn thrust_axes(layout: &Layout) -> Finding {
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
        if r.a <= 0.0 {
            problems.push(format!(
                "{}'s thrust does not rise with its command (a = {} N/{}): the controller's every thrust command would act backwards",
                r.label,
                short(r.a),
                layout.unit
            ));
        }
        if r.n_B.z <= 0.0 {
            problems.push(format!(
                "{} thrusts {} ({}, {}, {}) of {{B}}: its thrust cannot hold the vehicle up",
                r.label,
                if r.n_B.z < 0.0 { "down, along" } else { "sideways, along" },
                short(r.n_B.x),
                short(r.n_B.y),
                short(r.n_B.z)
            ));
        }
    }
    for r in &layout.rotors[1..] {
        if (r.n_B - first.n_B).norm() > AXIS_TOLERANCE {
            problems.push(format!(
                "{}'s thrust axis is {} degrees from {}'s: the thrusts are not parallel, so collective thrust also pushes sideways and yaws",
                r.label,
                short(degrees(&r.n_B, &first.n_B)),
                first.label
            ));
        }
    }
    let lean = degrees(&first.n_B, &Vector3::z());
    if problems.is_empty() && (first.n_B - Vector3::z()).norm() > AXIS_TOLERANCE {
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

fn hover(layout: &Layout, A: &DMatrix<f64>, rank: usize) -> (Option<Hover>, Finding) {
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
        let [lo, hi] = r.range;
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
                        let [lo, hi] = layout.rotors[i].range;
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
        let [lo, hi] = layout.rotors[0].range;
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

/// The convex hull of points in the xy plane, counter-clockwise, as
/// indices (Andrew's monotone chain).
fn hull(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let cross = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (points[o], points[a], points[b]);
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<usize> = Vec::new();
    for &i in &order {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], i) <= 0.0 {
            lower.pop();
        }
        lower.push(i);
    }
    let mut upper: Vec<usize> = Vec::new();
    for &i in order.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], i) <= 0.0 {
            upper.pop();
        }
        upper.push(i);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

fn cog(layout: &Layout) -> Finding {
    let points: Vec<(f64, f64)> = layout.rotors.iter().map(|r| (r.p_OJ_B.x, r.p_OJ_B.y)).collect();
    let ring = hull(&points);
    let (cx, cy) = (layout.p_OC_B.x, layout.p_OC_B.y);
    let where_ = format!("({}, {}) m", short(cx), short(cy));
    if ring.len() < 3 {
        let problems = vec![format!(
            "the rotors enclose no area (they lie on one line), so the CoG at {where_} cannot be inside them"
        )];
        return Finding {
            check: Check::Cog,
            holds: false,
            counts: true,
            summary: "no polygon".into(),
            problems,
        };
    }
    // The signed distance to each edge, positive inside (counter-clockwise).
    let mut nearest = (f64::INFINITY, 0, 0);
    for j in 0..ring.len() {
        let (a, b) = (ring[j], ring[(j + 1) % ring.len()]);
        let (ax, ay) = points[a];
        let (bx, by) = points[b];
        let length = (bx - ax).hypot(by - ay);
        let distance = ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)) / length;
        if distance < nearest.0 {
            nearest = (distance, a, b);
        }
    }
    let (distance, a, b) = nearest;
    let edge = format!("the edge from {} to {}", layout.rotors[a].label, layout.rotors[b].label);
    if distance > 0.0 {
        Finding {
            check: Check::Cog,
            holds: true,
            counts: true,
            summary: format!(
                "at {where_} in xy, inside the rotors' polygon, {} m from its nearest edge ({edge})",
                short(distance)
            ),
            problems: Vec::new(),
        }
    } else {
        Finding {
            check: Check::Cog,
            holds: false,
            counts: true,
            summary: format!("at {where_} in xy, outside the rotors' polygon"),
            problems: vec![format!(
                "the CoG at {where_} lies {} m outside the rotors' polygon, beyond {edge}: hover needs a rotor to pull down, which none can",
                short(-distance)
            )],
        }
    }
}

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

fn mixer(layout: &Layout, A: &DMatrix<f64>, config: &ControllerConfig) -> Finding {
    if layout.rotors.len() != 4 {
        return Finding {
            check: Check::Mixer,
            holds: false,
            counts: false,
            summary: "the controller's mixer drives four rotors".into(),
            problems: vec![format!("the vehicle has {} rotors; the mixer drives four", layout.rotors.len())],
        };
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
    // Where the rotors sit and how they turn, against the mixer's picture.
    if !problems.is_empty() {
        let centre = layout.rotors.iter().map(|r| r.p_OJ_B).sum::<Vector3<f64>>() / 4.0;
        for (r, (place, direction, reaction)) in layout.rotors.iter().zip(MIXER_ROTORS) {
            let p = r.p_OJ_B - centre;
            let at = p.y.atan2(p.x).to_degrees();
            let expected = direction[1].atan2(direction[0]).to_degrees();
            let off = (at - expected + 540.0).rem_euclid(360.0) - 180.0;
            if off.abs() > 1e-6 {
                problems.push(format!(
                    "{} sits at {} degrees about the rotors' centre, where the mixer puts rotor {} ({place}, {} degrees)",
                    r.label,
                    short(at),
                    r.number,
                    short(expected)
                ));
            }
            if r.c != 0.0 && r.c.signum() != reaction {
                problems.push(format!(
                    "{} turns the body {} where the mixer takes rotor {}'s reaction sign as {}",
                    r.label,
                    sign(r.c),
                    r.number,
                    sign(reaction)
                ));
            }
        }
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

/// Every check of `layout`; the mixer's fit when `controller` is given.
pub fn check(layout: &Layout, controller: Option<&ControllerConfig>) -> Conventions {
    let A = matrix(layout);
    let (allocation, allocation_finding) = allocation(layout, &A);
    let rank = allocation.rank;
    let (hover_result, hover_finding) = hover(layout, &A, rank);
    let mut findings =
        vec![allocation_finding, spin(layout), thrust_axes(layout), hover_finding, cog(layout)];
    if let Some(config) = controller {
        findings.push(mixer(layout, &A, config));
    }
    Conventions {
        vehicle: layout.name.clone(),
        mass: layout.mass,
        p_OC_B: layout.p_OC_B.into(),
        allocation,
        hover: hover_result,
        findings,
    }
}
