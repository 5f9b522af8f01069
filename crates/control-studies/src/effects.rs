//! What each effect of docs/model.md section 8 does to a paper scenario,
//! with and without its payload: the same references flown by the
//! equation model on the paper's plant, with motor lag, with rotor and
//! body drag in still air, with the drag in a wind, and with every effect,
//! and the claims' metrics ([`ClaimMetrics`]) of each run.

use nalgebra::Vector3;
use quadcog_harness::BuildPlant;
use quadcog_harness::{Run, RunError, Trajectory};
use quadcog_plant::BodyState;
use quadcog_scenario::{Scenario, Wind};
use quadcog_vehicle::Vehicle;

use crate::claims::{Axis, ClaimMetrics};

/// One set of effects flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    /// Name, as in the table.
    pub name: &'static str,
    /// The motors lag.
    pub lag: bool,
    /// The vehicle has its rotor and body drag.
    pub drag: bool,
    /// It flies in [`steady_wind`] with [`gust`].
    pub wind: bool,
}

/// The variants, the paper's plant first.
pub const VARIANTS: [Variant; 5] = [
    Variant { name: "paper", lag: false, drag: false, wind: false },
    Variant { name: "motor lag", lag: true, drag: false, wind: false },
    Variant { name: "drag, still air", lag: false, drag: true, wind: false },
    Variant { name: "drag, wind", lag: false, drag: true, wind: true },
    Variant { name: "every effect", lag: true, drag: true, wind: true },
];

/// The steady wind of the windy variants, in {G}, m/s: a 3 m/s breeze
/// from behind (along +x, the direction the payload's pitch trim drifts
/// the vehicle).
pub fn steady_wind() -> Vector3<f64> {
    Vector3::new(3.0, 0.0, 0.0)
}

/// Start of the lateral gust, s: after the paper's doublets (3 to 13 s).
pub const GUST_START: f64 = 14.0;
/// Its length, s.
pub const GUST_WIDTH: f64 = 2.0;

/// The lateral gust of the windy variants, in {G}, m/s.
pub fn gust() -> Vector3<f64> {
    Vector3::new(0.0, 3.0, 0.0)
}

/// One run of the study.
#[derive(Debug, Clone)]
pub struct EffectRun {
    /// What was on.
    pub variant: Variant,
    /// Whether the scenario's payload was aboard.
    pub payload: bool,
    /// The equation model's trajectory.
    pub run: Trajectory,
    /// The claims' metrics of it.
    pub metrics: ClaimMetrics,
    /// Largest roll or pitch from the gust's start to 1 s after its end,
    /// rad.
    pub gust_tilt: f64,
}

impl EffectRun {
    /// The swing overshoot of the first doublet on `axis`, if the
    /// references have one.
    pub fn swing(&self, axis: Axis) -> Option<f64> {
        self.metrics.doublet(axis).map(|d| d.swing_overshoot)
    }

    /// Where O is at the end, in {G}, m.
    pub fn drift(&self) -> (f64, f64) {
        self.run.samples.last().map_or((0.0, 0.0), |s| (s.x, s.y))
    }
}

/// The study of one scenario.
#[derive(Debug, Clone)]
pub struct EffectsStudy {
    /// The scenario's name.
    pub scenario: String,
    /// Every variant with the payload, then every one without.
    pub runs: Vec<EffectRun>,
}

/// Why the study could not be run.
#[derive(Debug, thiserror::Error)]
pub enum EffectsError {
    /// A variant could not be built (the effects' vehicle or the wind
    /// refused).
    #[error("{0}")]
    Build(String),
    /// A run left the divergence limits.
    #[error(transparent)]
    Diverged(#[from] RunError),
}

/// Flies every variant of `base`, with and without its payload; the
/// effects' numbers are those of `effects` (its `[motor]` and `[aero]`
/// sections, put on `base`'s vehicle).
pub fn measure(base: &Scenario, effects: &Vehicle) -> Result<EffectsStudy, EffectsError> {
    let build = |e: String| EffectsError::Build(e);
    let mut runs = Vec::new();
    for payload in [true, false] {
        let scenario = if payload { base.clone() } else { base.with_payload(None) };
        for variant in VARIANTS {
            let mut spec = base.vehicle().spec().clone();
            spec.motor = if variant.lag { effects.spec().motor } else { None };
            spec.aero = if variant.drag { effects.spec().aero } else { None };
            let vehicle = Vehicle::from_spec(&spec, effects.origin()).map_err(|e| build(e.to_string()))?;
            let wind = if variant.wind { windy(&scenario) } else { Wind::default() };
            let s = scenario.with_vehicle_in(&vehicle, wind).map_err(|e| build(e.to_string()))?;
            let mut plant = s.build(quadcog_models::EQUATIONS);
            let run =
                Run::record(plant.as_mut(), &s, &BodyState::at_rest_level(), &mut |_| {}).completed()?;
            let metrics = ClaimMetrics::of(&run, &s);
            let ts = s.ts();
            let (a, b) = (
                ((GUST_START / ts).round() as usize),
                ((GUST_START + GUST_WIDTH + 1.0) / ts).round() as usize,
            );
            let gust_tilt = run.samples[a.min(run.samples.len())..b.min(run.samples.len())]
                .iter()
                .map(|x| x.phi.abs().max(x.theta.abs()))
                .fold(0.0, f64::max);
            runs.push(EffectRun { variant, payload, run, metrics, gust_tilt });
        }
    }
    Ok(EffectsStudy { scenario: base.name().to_owned(), runs })
}

/// The wind of the windy variants, on `scenario`'s tick grid.
fn windy(scenario: &Scenario) -> Wind {
    let ts = scenario.ts();
    let tick = |t: f64| (t / ts).round() as u64;
    Wind::steady(steady_wind()).with_gust(quadcog_scenario::Gust {
        start: tick(GUST_START),
        width: tick(GUST_WIDTH).max(1),
        v_G: gust(),
    })
}
