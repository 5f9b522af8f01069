//! The scenario's wind (docs/model.md section 8): a steady velocity in {G}
//! and gusts added on whole ticks, a function of the tick like the
//! references, held over each controller interval.

use nalgebra::Vector3;
use quadcog_input::{FieldError, Fields};
use serde::Deserialize;

/// The `[wind]` section as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Steady wind, in {G}, m/s (default still air).
    #[serde(default, deserialize_with = "quadcog_input::exact::array")]
    pub velocity: [f64; 3],
    /// Gusts added to it.
    #[serde(default)]
    pub gusts: Vec<GustSpec>,
}

/// One gust as written: `velocity` added on `[start, start + width)`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// Start, s (a whole number of controller periods).
    pub start: f64,
    /// Duration, s (positive, a whole number of controller periods).
    pub width: f64,
    /// Added wind, in {G}, m/s.
    #[serde(deserialize_with = "quadcog_input::exact::array")]
    pub velocity: [f64; 3],
}

/// A validated gust, on the tick grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gust {
    /// First tick it blows.
    pub start: u64,
    /// Number of ticks it blows (at least one).
    pub width: u64,
    /// Added wind, in {G}, m/s.
    pub v_G: Vector3<f64>,
}

/// The wind of a scenario, validated: every number finite, gusts on the
/// tick grid. Still air is the default.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Wind {
    steady_G: Vector3<f64>,
    gusts: Vec<Gust>,
}

impl Wind {
    /// Validates `spec` for a run of `ticks` periods of `ts`; `ticks_of`
    /// reads a time as whole ticks (the scenario's grid rule).
    pub(crate) fn from_spec(
        f: &Fields<'_>,
        spec: &WindSpec,
        ts: f64,
        ticks_of: impl Fn(&str, f64) -> Result<u64, FieldError>,
    ) -> Result<Self, FieldError> {
        let steady_G = Vector3::from(f.finite3("wind.velocity", &spec.velocity)?);
        let mut gusts = Vec::new();
        for (i, g) in spec.gusts.iter().enumerate() {
            let field = format!("wind.gusts[{i}]");
            f.positive(&format!("{field}.width"), g.width)?;
            let width = ticks_of(&format!("{field}.width"), g.width)?;
            if width == 0 {
                return Err(f.invalid(
                    &format!("{field}.width"),
                    format!(
                        "{} s is shorter than a period {} s",
                        quadcog_input::short(g.width),
                        quadcog_input::short(ts)
                    ),
                ));
            }
            let v_G = Vector3::from(f.finite3(&format!("{field}.velocity"), &g.velocity)?);
            gusts.push(Gust { start: ticks_of(&format!("{field}.start"), g.start)?, width, v_G });
        }
        // A gust of zero velocity blows nothing: dropped, as an absent
        // effect is (it would only mark a false excitation).
        gusts.retain(|g| g.v_G != Vector3::zeros());
        Ok(Self { steady_G, gusts })
    }

    /// A steady wind with no gusts.
    pub fn steady(v_G: Vector3<f64>) -> Self {
        Self { steady_G: v_G, gusts: Vec::new() }
    }

    /// The same wind with `gust` added.
    pub fn with_gust(mut self, gust: Gust) -> Self {
        if gust.v_G != Vector3::zeros() && gust.width > 0 {
            self.gusts.push(gust);
        }
        self
    }

    /// The wind at tick `k`, in {G}, m/s: the steady wind plus every gust
    /// blowing at `k` (overlapping gusts add up).
    #[inline]
    pub fn at(&self, k: u64) -> Vector3<f64> {
        let mut v = self.steady_G;
        for g in &self.gusts {
            if (g.start..g.start + g.width).contains(&k) {
                v += g.v_G;
            }
        }
        v
    }

    /// Still air at every tick.
    pub fn is_still(&self) -> bool {
        self.steady_G == Vector3::zeros() && self.gusts.is_empty()
    }

    /// The steady wind, in {G}, m/s.
    pub fn steady_G(&self) -> Vector3<f64> {
        self.steady_G
    }

    /// The gusts, as validated.
    pub fn gusts(&self) -> &[Gust] {
        &self.gusts
    }

    /// The ticks at which the wind changes: each gust's start and end.
    pub fn changes(&self) -> impl Iterator<Item = u64> + '_ {
        self.gusts.iter().flat_map(|g| [g.start, g.start + g.width])
    }

    /// The strongest wind over ticks `0..=last`, m/s (the wind is constant
    /// between changes, so the changes and tick 0 are every value it takes).
    pub fn strongest(&self, last: u64) -> f64 {
        std::iter::once(0)
            .chain(self.changes())
            .filter(|&k| k <= last)
            .map(|k| self.at(k).norm())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gusts_add_on_their_half_open_interval_and_overlap() {
        let w = Wind::steady(Vector3::new(1.0, 0.0, 0.0))
            .with_gust(Gust { start: 10, width: 5, v_G: Vector3::new(0.0, 2.0, 0.0) })
            .with_gust(Gust { start: 12, width: 10, v_G: Vector3::new(0.0, 0.0, -1.0) });
        assert_eq!(w.at(9), Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(w.at(10), Vector3::new(1.0, 2.0, 0.0));
        assert_eq!(w.at(12), Vector3::new(1.0, 2.0, -1.0));
        assert_eq!(w.at(15), Vector3::new(1.0, 0.0, -1.0), "the first gust ends before its start + width");
        assert_eq!(w.at(22), Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(w.strongest(100), 6f64.sqrt());
        assert_eq!(w.strongest(11), 5f64.sqrt(), "only the ticks of the run");
        assert!(!w.is_still() && Wind::default().is_still());
    }
}
