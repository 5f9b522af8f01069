use super::*;

impl Scenario {
    /// Reads a shipped scenario by name, or a scenario file by path, for
    /// the models of `registry`.
    pub fn resolve_in(name_or_path: &str, registry: &Arc<Registry>) -> Result<Self, ScenarioError> {
        let path = Path::new(name_or_path);
        if path.is_file() {
            return Self::load_in(path, registry);
        }
        let dir = fixtures_dir().join("scenarios");
        let shipped = dir.join(format!("{name_or_path}.toml"));
        if shipped.is_file() {
            return Self::load_in(&shipped, registry);
        }
        Err(ScenarioError::Unknown { name: name_or_path.to_owned(), known: shipped_names().join(", "), dir })
    }

    /// Reads and validates a scenario file, and loads its vehicle, for the
    /// models of `registry`.
    pub fn load_in(path: &Path, registry: &Arc<Registry>) -> Result<Self, ScenarioError> {
        let text = quadcog_input::read_file(path, quadcog_input::MAX_TOML_BYTES)?;
        ParsedScenario::parse_in(&text, path, registry)?.resolve()
    }

    /// The models it can be run through.
    pub fn registry(&self) -> &Registry {
        &self.registry
    }

    /// Every model, the reference first ([`Registry::all`]).
    pub fn models(&self) -> Vec<ModelKind> {
        self.registry.all()
    }

    /// The engines ([`Registry::engines`]).
    pub fn engines(&self) -> Vec<ModelKind> {
        self.registry.engines()
    }

    /// Why `model` cannot fly this scenario with its settings here (a
    /// feature it lacks, a step that does not divide the controller
    /// period: [`quadcog_registry::Model::refusal`]), if it cannot.
    pub fn refusal(&self, model: ModelKind) -> Option<String> {
        let flight = quadcog_registry::Flight {
            vehicle: self.vehicle_for(model),
            ts: self.ts(),
            wind: !self.wind().is_still(),
            events: !self.events().is_empty(),
        };
        self.configured(model).refusal(&flight)
    }

    /// The integration steps one flight of `model` at refinement 1 costs:
    /// the ticks times its steps a controller period
    /// ([`quadcog_registry::Model::steps_per_period`]). What a budget
    /// counts, before anything flies.
    pub fn flight_steps(&self, model: ModelKind) -> f64 {
        self.ticks() as f64 * self.configured(model).steps_per_period(self.ts())
    }

    /// Every model flown that cannot fly this scenario, with its refusal.
    pub fn refusals(&self) -> Vec<(ModelKind, String)> {
        self.models().into_iter().filter_map(|m| self.refusal(m).map(|why| (m, why))).collect()
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Free text.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// What the scenario computes from, as text: the vehicle (and each
    /// slipped copy) by [`Vehicle::identity`], the reference, the ticks,
    /// the controller, the events, the wind, each model's settings and the
    /// limits, exactly; not its name, its words, its file or its
    /// acknowledgements. Two files that fly the same are one identity; a
    /// sharded sweep or power table records its digest, so that `merge`
    /// refuses parts of two different files that share a name.
    pub fn identity(&self) -> String {
        let Self {
            name: _,
            description: _,
            origin: _,
            vehicle,
            slipped,
            changes,
            schedule,
            ticks,
            controller,
            nominal_mass,
            law,
            mixer,
            events,
            wind,
            registry: _,
            configured,
            limits,
            acknowledged: _,
        } = self;
        let slipped: Vec<(ModelKind, String)> = slipped.iter().map(|(m, v)| (*m, v.identity())).collect();
        format!(
            "{:?}",
            (
                vehicle.identity(),
                slipped,
                changes,
                schedule,
                ticks,
                controller,
                nominal_mass,
                (law, mixer),
                events,
                wind,
                configured,
                limits
            )
        )
    }

    /// The file it was read from.
    pub fn origin(&self) -> &Path {
        &self.origin
    }

    /// The vehicle, its payload (if any) among its parts.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The vehicle `model` flies: its changed copy if it has one.
    pub fn vehicle_for(&self, model: ModelKind) -> &Vehicle {
        self.slipped.iter().find(|(m, _)| *m == model).map_or(&self.vehicle, |(_, v)| v)
    }

    /// Whether the file's `[implausible]` table acknowledges `field` (one
    /// of [`plausible::fields`]): what a study that replaces the
    /// scenario's values checks its own against.
    pub fn acknowledges(&self, field: &str) -> bool {
        self.acknowledged.0.contains_key(field)
    }

    /// Whether `payload` may fly this scenario in place of its own,
    /// checked as the file's payload is (reach, lift, a rigid composite;
    /// the file's `[implausible]` acknowledgements hold): what a command
    /// that puts payloads of its own aboard (`sweep`, `linearise`) checks
    /// before it flies them. `origin` labels the error (the arguments the
    /// payload came from).
    pub fn check_payload(&self, payload: &Payload, origin: &str) -> Result<(), ScenarioError> {
        let (vehicle, f) = (self.vehicle.without_payload(), Fields::new(origin));
        payload_plausible(&vehicle, payload, &self.acknowledged, &f)?;
        match vehicle.with_payload(payload).composite_problem() {
            Some(problem) => Err(f.invalid("payload", format!("with it aboard, {problem}")).into()),
            None => Ok(()),
        }
    }

    /// The changes of some model's copy of the vehicle, in order, as
    /// their makers wrote them (`quadcog_mutants::Slip`).
    pub fn changes(&self) -> &[String] {
        &self.changes
    }

    /// Reference signals on the tick grid.
    pub fn schedule(&self) -> &ReferenceSchedule {
        &self.schedule
    }

    /// Number of controller intervals; the trajectory has `ticks + 1` rows.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The controller.
    pub fn controller(&self) -> &ControllerConfig {
        &self.controller
    }

    /// The settings `model` reads from this scenario (its section of
    /// `[integration]`, else its defaults for the period), typed by the
    /// model's own parse ([`Configured::settings_as`]); `None` if the
    /// scenario's registry holds no model of that name, or one whose
    /// section `model` does not read.
    pub fn settings_as<M: Model>(&self, model: &M) -> Option<M::Settings> {
        let held = self.registry.named(model.name())?;
        let f = Fields::file(&self.origin);
        let plausible = |field: &str, ok: bool, problem: &dyn Fn() -> String| {
            self.acknowledged.check(&f, field, ok, problem)
        };
        let cx = SectionContext {
            origin: &self.origin,
            section: format!("integration.{}", model.name()),
            plausible: &plausible,
            ts: self.ts(),
        };
        self.configured[held.index()].settings_as(model, &cx)
    }

    /// `model` with this scenario's settings (what builds its plant:
    /// `quadcog_harness::BuildPlant`): a handle of another registry is a
    /// programming error.
    pub fn configured(&self, model: ModelKind) -> &Configured {
        match self.registry.named(model.name()) {
            Some(m) if m == model => &self.configured[m.index()],
            _ => panic!("model {model} is not of this scenario's registry ({:?})", self.registry),
        }
    }

    /// `Some` for an engine: its order, screen and step at each
    /// refinement with this scenario's settings.
    pub fn engine(&self, model: ModelKind) -> Option<EngineAt<'_>> {
        self.configured(model).engine()
    }

    /// Divergence limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The controller kind with the scenario's settings
    /// (`[controller] kind`, `[controller.settings]`).
    pub fn law(&self) -> &ConfiguredController {
        &self.law
    }

    /// The mixer the controller flies with (`[controller] mixer`, else the
    /// kind's own), for the vehicle as the controller knows it.
    pub fn mixer(&self) -> &Mixer {
        &self.mixer
    }

    /// A new controller for one run: the kind's law (its state zero) with
    /// the mixer, on [`Scenario::controller`]'s period, nominal mass and
    /// actuator. Every run of a scenario gets the same one.
    pub fn new_controller(&self) -> Controller {
        Controller::of(self.law.law(&self.controller), self.mixer, &self.controller)
    }

    /// Controller period, s.
    pub fn ts(&self) -> f64 {
        self.controller.ts()
    }

    /// The payload aboard, if any.
    pub fn payload(&self) -> Option<Payload> {
        self.vehicle.payload()
    }

    /// What the controller's nominal mass was set to.
    pub fn nominal_mass(&self) -> NominalMass {
        self.nominal_mass
    }

    /// The first tick at which anything excites the vehicle: 0 with a
    /// payload aboard from the start (its weight and moment act at once)
    /// or a steady wind, else the first change of a reference (a path's
    /// first motion among them), the first payload event or the first
    /// gust; past the end when nothing does.
    pub fn first_excitation_tick(&self) -> u64 {
        if self.payload().is_some() || self.wind.steady_G() != Vector3::zeros() {
            return 0;
        }
        let s = &self.schedule;
        let path = s.path.as_ref().and_then(|p| p.first_moving_tick());
        let reference = [&s.z, &s.phi, &s.theta, &s.psi, &s.x, &s.y]
            .into_iter()
            .flat_map(|signal| &signal.segments)
            .filter_map(|segment| match *segment {
                quadcog_controller::Segment::Step { start, amplitude }
                | quadcog_controller::Segment::Doublet { start, amplitude, .. } => {
                    (amplitude != 0.0).then_some(start)
                }
            });
        let events = self.events.iter().map(|e| e.tick);
        let gusts = self.wind.gusts().iter().map(|g| g.start);
        reference.chain(events).chain(gusts).chain(path).min().unwrap_or(self.ticks + 1)
    }

    /// The dynamics beyond the paper that are on (docs/model.md section 8),
    /// by name: empty for the paper's plant.
    pub fn effects(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.vehicle.motor_time_constant().is_some() {
            out.push("motor lag");
        }
        if let Some(aero) = self.vehicle.aero() {
            if aero.has_rotor_drag() {
                out.push("rotor drag");
            }
            if aero.has_body_drag() {
                out.push("body drag");
            }
        }
        if !self.wind.is_still() {
            out.push("wind");
        }
        out
    }

    /// True for the paper's own plant and problem: the paper's vehicle (its
    /// parts and actuator), a payload fixed for the run and none of the
    /// dynamics beyond the paper (what the paper's claims are about).
    pub fn is_papers(&self) -> bool {
        let paper = Vehicle::paper();
        self.events.is_empty()
            && self.effects().is_empty()
            && self.law.name() == quadcog_controller::PID_NAME
            && self.mixer.kind() == MixerKind::Paper
            && self.schedule.path.is_none()
            && self.vehicle.without_payload().parts() == paper.parts()
            && self.vehicle.actuator() == paper.actuator()
    }

    /// The payload changes in flight, in time order.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// The wind.
    pub fn wind(&self) -> &Wind {
        &self.wind
    }

    /// Every payload aboard at some time: the one at the start, then each
    /// grasped one.
    pub fn payloads_aboard(&self) -> Vec<Payload> {
        let grasped = self.events.iter().filter_map(|e| match e.change {
            PayloadChange::Grasp(p) => Some(p),
            PayloadChange::Release => None,
        });
        self.payload().into_iter().chain(grasped).collect()
    }

    /// The mass the controller compensates after event `index` (with
    /// `"true"`, the vehicle's mass with the payload then aboard; else
    /// unchanged).
    pub fn controller_mass_after(&self, index: usize) -> f64 {
        if self.nominal_mass != NominalMass::True {
            return self.controller.nominal_mass();
        }
        let payload = match self.events[index].change {
            PayloadChange::Grasp(p) => p.mass(),
            PayloadChange::Release => 0.0,
        };
        self.vehicle.nominal_mass_properties().mass + payload
    }
}
