//! Small helpers both writers share: exact numbers and escaped text.

use nalgebra::{Matrix3, Vector3};

/// The shortest decimal that parses back to exactly `x` (ryu).
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 {
        // "0" reads better than "0.0" in an attribute; -0 is written as 0.
        return "0".to_owned();
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(x);
    text.strip_suffix(".0").unwrap_or(text).to_owned()
}

/// Numbers for a message, each with at most six significant digits:
/// `(0.00248, 0.00248, 0.01157)`.
pub(crate) fn shorts(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| quadcog_input::short(*x)).collect();
    format!("({})", parts.join(", "))
}

/// Three numbers separated by spaces.
pub(crate) fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// The six entries of a symmetric tensor, exact, in URDF's order: `ixx`,
/// `ixy`, `ixz`, `iyy`, `iyz`, `izz`.
pub(crate) fn tensor_entries(I: &Matrix3<f64>) -> [String; 6] {
    [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)].map(|ij| num(I[ij]))
}

/// Whether every off-diagonal entry is exactly zero.
pub(crate) fn is_diagonal(m: &Matrix3<f64>) -> bool {
    (0..3).all(|i| (0..3).all(|j| i == j || m[(i, j)] == 0.0))
}

/// Text for an XML attribute value (quotes and markup escaped).
pub(crate) fn attr(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Text for an XML comment: no `--` inside, markup left as it is.
pub(crate) fn comment(text: &str) -> String {
    let mut out = text.replace("--", "- -");
    while out.contains("--") {
        out = out.replace("--", "- -");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_shortest_and_exact() {
        for x in [0.00248, 1.09832, 0.1 + 0.2, -1e-300, 3.0, 123456789.125, f64::MIN_POSITIVE] {
            let text = num(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
        }
        assert_eq!(num(3.0), "3");
        assert_eq!(num(-0.0), "0");
        assert_eq!(comment("a -- b --- c"), "a - - b - - - c");
    }
}
