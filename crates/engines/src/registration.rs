//! An outside engine as the registry sees it: its name, its settings
//! section (`[integration.<name>] dt = ...`), its order and ladder, how a
//! run of it is built.

use std::num::NonZeroU32;
use std::sync::Arc;

use quadcog_input::FieldError;
use quadcog_registry::{EngineDef, EngineStep, Flight, Model, SectionContext};
use quadcog_vehicle::{Vehicle, VehiclePlant};
use serde::Deserialize;

use crate::here::InProcess;
use crate::plant::OutsidePlant;
use crate::spec::{EngineSpec, MAX_DT, MIN_DT};

/// An outside engine: a [`Model`] whose plant is a process, or an engine
/// in quadcog's own process ([`Outside::in_process`]).
#[derive(Debug, Clone)]
pub struct Outside {
    spec: Arc<EngineSpec>,
    here: Option<Arc<dyn InProcess>>,
}

impl Outside {
    /// The model of `spec`.
    pub fn new(spec: EngineSpec) -> Self {
        Self { spec: Arc::new(spec), here: None }
    }

    /// The model of `spec` (its `command`, `dir` and `timeout` unused)
    /// whose runs `here` starts in this process: judged as any outside
    /// engine is, its frames answered without a pipe.
    pub fn in_process(spec: EngineSpec, here: Arc<dyn InProcess>) -> Self {
        Self { spec: Arc::new(spec), here: Some(here) }
    }

    /// Its registration.
    pub fn spec(&self) -> &EngineSpec {
        &self.spec
    }
}

/// The engine file's step `dt` fitted to the controller period `ts`: `dt`
/// itself where whole steps of it make the period, else the largest step
/// under it that does (`ts / ceil(ts / dt)`: a 1 ms engine flies a 0.5 ms
/// controller at 0.5 ms, a 1.5 ms one at 0.75 ms). The ladder starts
/// there; a step a scenario's section sets is taken as set (and refused
/// if it does not divide the period).
pub fn fitted(dt: f64, ts: f64) -> f64 {
    if crate::plant::divides(dt, ts) || !(dt > 0.0 && ts > 0.0) {
        return dt;
    }
    ts / (ts / dt).ceil()
}

/// An outside engine's settings in a scenario: its step at refinement 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideSettings {
    /// The engine step, s.
    pub dt: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Section {
    dt: Option<f64>,
}

impl Model for Outside {
    type Settings = OutsideSettings;

    fn name(&self) -> &str {
        &self.spec.name
    }

    fn engine(&self) -> Option<EngineDef<OutsideSettings>> {
        Some(EngineDef {
            order: self.spec.order,
            screen: self.spec.screen,
            step: |s, r| EngineStep { dt: s.dt / f64::from(r.get()), substeps: 1 },
        })
    }

    fn default_settings(&self) -> OutsideSettings {
        OutsideSettings { dt: self.spec.dt }
    }

    fn default_settings_for(&self, ts: f64) -> OutsideSettings {
        OutsideSettings { dt: fitted(self.spec.dt, ts) }
    }

    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<OutsideSettings, FieldError> {
        let s: Section = cx.deserialize(section)?;
        let dt = s.dt.unwrap_or_else(|| fitted(self.spec.dt, cx.ts));
        if !(dt.is_finite() && (MIN_DT..=MAX_DT).contains(&dt)) {
            return Err(cx.invalid("dt", format!("{dt} s: must be in [{MIN_DT}, {MAX_DT}] s")));
        }
        Ok(OutsideSettings { dt })
    }

    fn refusal(&self, settings: &OutsideSettings, flight: &Flight<'_>) -> Option<String> {
        let needs = crate::spec::needs(flight.vehicle, flight.wind, flight.events);
        crate::spec::refusal(&self.spec, &needs).or_else(|| {
            (!crate::plant::divides(settings.dt, flight.ts)).then(|| {
                format!(
                    "the engine {} cannot fly this scenario: its step {} s (set in [integration.{}]) does not divide \
                     the controller period {} s (set a divisor, or leave dt out: the step of {} is then fitted to \
                     the period)",
                    self.spec.name,
                    settings.dt,
                    self.spec.name,
                    flight.ts,
                    crate::spec::shown_file(&self.spec)
                )
            })
        })
    }

    fn build(
        &self,
        vehicle: &Vehicle,
        settings: &OutsideSettings,
        refinement: NonZeroU32,
    ) -> Box<dyn VehiclePlant + Send> {
        let dt = settings.dt / f64::from(refinement.get());
        Box::new(OutsidePlant::start(&self.spec, self.here.as_ref(), vehicle, dt, refinement.get()))
    }
}

#[cfg(test)]
mod tests {
    use super::fitted;

    #[test]
    fn an_engine_step_is_fitted_to_a_controller_period_it_does_not_divide() {
        assert_eq!(fitted(1e-3, 2e-3), 1e-3, "whole steps make the period: kept");
        assert_eq!(fitted(1e-3, 5e-4), 5e-4, "a period shorter than the step: one step a period");
        assert_eq!(fitted(1e-3, 1.5e-3), 7.5e-4, "the largest step under it that divides it");
        for (dt, ts) in [(1e-3, 2.1e-3), (2.5e-4, 1e-4), (1e-3, 7e-4), (3e-4, 1e-3)] {
            let fit = fitted(dt, ts);
            // Over half the step, or the period itself when it is shorter.
            assert!(fit <= dt && (fit > dt / 2.0 || fit == ts), "{dt} for {ts}: {fit}");
            assert!(crate::plant::divides(fit, ts), "{dt} for {ts}: {fit} does not divide it");
        }
    }
}
