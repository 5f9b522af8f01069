//! An outside engine as the registry sees it: its name, its settings
//! section (`[integration.<name>] dt = ...`), its order and ladder, how a
//! run of it is built.

use std::num::NonZeroU32;
use std::sync::Arc;

use quadcog_input::FieldError;
use quadcog_registry::{EngineDef, EngineStep, Flight, Model, SectionContext};
use quadcog_vehicle::{Vehicle, VehiclePlant};
use serde::Deserialize;

use crate::plant::OutsidePlant;
use crate::spec::{EngineSpec, MAX_DT, MIN_DT};

/// An outside engine: a [`Model`] whose plant is a process.
#[derive(Debug, Clone)]
pub struct Outside {
    /// Its name for the registry's `&'static str`: made once per engine
    /// and process ([`Outside::new`]).
    name: &'static str,
    spec: Arc<EngineSpec>,
}

impl Outside {
    /// The model of `spec`. Its name lives as long as the process: a
    /// handful of bytes per engine registered (a model's name is a
    /// `&'static str` throughout the workspace: in every handle, record
    /// and report).
    pub fn new(spec: EngineSpec) -> Self {
        let name: &'static str = Box::leak(spec.name.clone().into_boxed_str());
        Self { name, spec: Arc::new(spec) }
    }

    /// Its registration.
    pub fn spec(&self) -> &EngineSpec {
        &self.spec
    }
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

    fn name(&self) -> &'static str {
        self.name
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

    fn parse_settings(
        &self,
        section: &toml::Value,
        cx: &SectionContext<'_>,
    ) -> Result<OutsideSettings, FieldError> {
        let s: Section = cx.deserialize(section)?;
        let dt = s.dt.unwrap_or(self.spec.dt);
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
                    "the engine {} cannot fly this scenario: its step {} s does not divide the controller period {} s \
                     (set [integration.{}] dt to a divisor, or dt in {})",
                    self.name,
                    settings.dt,
                    flight.ts,
                    self.name,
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
        Box::new(OutsidePlant::start(self.name, &self.spec, vehicle, dt, refinement.get()))
    }
}
