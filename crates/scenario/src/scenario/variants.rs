use super::*;
use crate::scenario::parse::mixer_for;

impl Scenario {
    /// The same scenario with `model` flying `vehicle` (its copy made
    /// wrong on purpose, on top of earlier changes of that model), `what`
    /// recorded among the changes; the other models and the controller
    /// keep the vehicle as written.
    pub fn with_vehicle_of(&self, model: ModelKind, vehicle: Vehicle, what: String) -> Self {
        let mut out = self.clone();
        out.slipped.retain(|(m, _)| *m != model);
        out.slipped.push((model, vehicle));
        out.changes.push(what);
        out
    }

    /// The same scenario with `payload` aboard instead of its own (none
    /// for `None`); references and gains stay, and so does the
    /// controller's nominal mass unless it is the `"true"` mass, which
    /// follows the payload.
    /// Slipped copies get the same payload (a slip of the payload itself is
    /// replaced).
    pub fn with_payload(&self, payload: Option<&Payload>) -> Self {
        let carry = |v: &Vehicle| match payload {
            Some(p) => v.with_payload(p),
            None => v.without_payload(),
        };
        let slipped = self.slipped.iter().map(|(m, v)| (*m, carry(v))).collect();
        let vehicle = carry(&self.vehicle);
        // A mass in kg stays as validated; the others are a vehicle's mass.
        let controller = match self.nominal_mass {
            NominalMass::Kilograms(_) => self.controller,
            NominalMass::Nominal => self.controller.with_mass_of(&vehicle.nominal_mass_properties()),
            NominalMass::True => self.controller.with_mass_of(&vehicle.mass_properties()),
        };
        Self { vehicle, slipped, controller, ..self.clone() }
    }

    /// The same scenario flown by `vehicle` instead (its payload replaced by
    /// the scenario's, slips dropped), in `wind`: how a study compares a
    /// vehicle with and without an effect. The controller's nominal mass
    /// follows the vehicle as the file's setting says; the wind is checked
    /// as [`Scenario::with_wind`] checks it.
    pub fn with_vehicle_in(&self, vehicle: &Vehicle, wind: Wind) -> Result<Self, FieldError> {
        let vehicle = match self.payload() {
            Some(p) => vehicle.with_payload(&p),
            None => vehicle.without_payload(),
        };
        // The controller for this vehicle (its arm length, actuator and
        // allocation), with the scenario's period, gains, gravity, kind and
        // mixer.
        let c = &self.controller;
        let controller = ControllerConfig::paper(&vehicle)
            .with_ts(c.ts())
            .and_then(|n| n.with_gains(*c.gains()))
            .and_then(|n| n.with_gravity(c.gravity()))
            .and_then(|n| match self.nominal_mass {
                NominalMass::Kilograms(_) => n.with_nominal_mass(c.nominal_mass()),
                other => n.with_nominal_mass(other.of(&vehicle)),
            })?;
        let mixer = mixer_for(&vehicle, self.mixer.kind())
            .map_err(|problem| Fields::file(&self.origin).invalid("controller.mixer", problem))?;
        let out =
            Self { vehicle, slipped: Vec::new(), changes: Vec::new(), controller, mixer, ..self.clone() };
        out.with_wind(wind)
    }

    /// The same scenario with the controller compensating `nominal_mass`
    /// (the counterfactual of claim 4: a controller that knows the
    /// payload).
    pub fn with_nominal_mass(&self, nominal_mass: NominalMass) -> Result<Self, FieldError> {
        let f = Fields::file(&self.origin);
        let mass = f.positive("controller.nominal_mass", nominal_mass.of(&self.vehicle))?;
        let controller = self.controller.with_nominal_mass(mass).map_err(|e| e.in_file(&self.origin, ""))?;
        Ok(Self { controller, nominal_mass, ..self.clone() })
    }

    /// The same scenario in `wind` (checked as the file's: at most
    /// [`plausible::MAX_WIND`], and only on a vehicle with drag).
    pub fn with_wind(&self, wind: Wind) -> Result<Self, FieldError> {
        let f = Fields::file(&self.origin);
        if !wind.is_still() && self.vehicle.aero().is_none() {
            return Err(f.invalid("wind", "the vehicle has no [aero] drag, so the wind would act on nothing"));
        }
        let strongest = wind.strongest(self.ticks);
        if strongest > plausible::MAX_WIND {
            return Err(f.invalid(
                "wind",
                format!("{} m/s is more than {} m/s", short(strongest), plausible::MAX_WIND),
            ));
        }
        Ok(Self { wind, ..self.clone() })
    }

    /// The same scenario with only its first `n` events (a valid list cut
    /// short stays valid): what a study compares against to isolate the
    /// effect of event `n`.
    pub fn with_first_events(&self, n: usize) -> Self {
        Self { events: self.events[..n.min(self.events.len())].to_vec(), ..self.clone() }
    }

    /// The same scenario flown with `gains` (each finite).
    pub fn with_gains(&self, gains: Gains) -> Result<Self, FieldError> {
        Ok(Self { controller: self.controller.with_gains(gains)?, ..self.clone() })
    }

    /// The same scenario flown by the controller kind `kind` of its
    /// registry, at that kind's default settings, with the scenario's
    /// mixer and gains kept: how a program swaps in a law of its own (the
    /// Python package's `with_controller`). An unknown kind, or one that
    /// needs settings, is the error at `controller.kind` or
    /// `controller.settings`.
    pub fn with_controller(&self, kind: &str) -> Result<Self, FieldError> {
        let plausible = |_: &str, _: bool, _: &dyn Fn() -> String| Ok(());
        let law =
            self.registry.configure_controller(&self.origin, Some(kind), None, &plausible, self.ts())?;
        let mut out = self.clone();
        out.changes.push(format!("flown by the controller {kind}"));
        out.law = law;
        Ok(out)
    }

    /// The same scenario run for `duration` seconds instead (a positive
    /// whole number of controller periods).
    pub fn with_duration(&self, duration: f64) -> Result<Self, FieldError> {
        let f = Fields::file(&self.origin);
        Ok(Self { ticks: duration_ticks(&f, duration, self.ts())?, ..self.clone() })
    }
}
