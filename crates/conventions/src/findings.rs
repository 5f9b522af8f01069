use super::*;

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

pub(super) fn list(numbers: &[usize]) -> String {
    let text: Vec<String> = numbers.iter().map(usize::to_string).collect();
    words(&text.iter().map(String::as_str).collect::<Vec<_>>())
}

/// `["a", "b", "c"]` as `a, b and c`.
pub(super) fn words(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

pub(super) fn sign(x: f64) -> &'static str {
    if x < 0.0 { "-1" } else { "+1" }
}
