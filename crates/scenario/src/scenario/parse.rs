use super::*;

/// `path` as named in the file `origin`: relative to the file's directory,
/// made absolute and lexically normalised (`.` and `..` folded), so that an
/// error shows where the file was looked for.
fn resolved(origin: &Path, path: &Path) -> PathBuf {
    let joined = origin.parent().unwrap_or(Path::new("")).join(path);
    let absolute = std::path::absolute(&joined).unwrap_or(joined);
    let mut out = PathBuf::new();
    for part in absolute.components() {
        match part {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// How far a time may sit from the tick grid and still be read as on it,
/// relative to the larger of the time and the period: decimal times such as
/// 3.0 s at 1 ms are off the binary grid by a few ulps; a time one
/// microsecond off at 1 ms (1e-3 relative) is refused.
const TICK_GRID_RELATIVE: f64 = 1e-9;

/// A time as a whole number of controller periods `ts`.
/// Most controller periods a time in a scenario may count: 2^53, the
/// largest range of integers an f64 holds exactly.
const MAX_TICKS: f64 = 9_007_199_254_740_992.0;

fn grid_ticks(f: &Fields<'_>, field: &str, t: f64, ts: f64) -> Result<u64, FieldError> {
    f.non_negative(field, t)?;
    let k = (t / ts).round();
    // Past 2^53 periods a tick count is no longer exact in f64, and past
    // 2^64 it saturated (1e300 s read as 18446744073709550 s).
    if k > MAX_TICKS {
        return Err(f.invalid(
            field,
            format!("{} s is more than 2^53 controller periods ({} s)", short(t), short(ts)),
        ));
    }
    if (k * ts - t).abs() > TICK_GRID_RELATIVE * ts.max(t) {
        return Err(f.invalid(
            field,
            format!("{} s is not a whole number of controller periods ({} s)", short(t), short(ts)),
        ));
    }
    Ok(k as u64)
}

/// A run's duration as its ticks: positive, on the grid, and at least one
/// controller period (1e-300 s was on the grid as 0 ticks: nothing flown,
/// and the verdict said PASS).
pub(super) fn duration_ticks(f: &Fields<'_>, duration: f64, ts: f64) -> Result<u64, FieldError> {
    f.positive("duration", duration)?;
    let ticks = grid_ticks(f, "duration", duration, ts)?;
    if ticks == 0 {
        return Err(f.invalid(
            "duration",
            format!(
                "{} s is less than one controller period ({} s): nothing would be flown",
                short(duration),
                short(ts)
            ),
        ));
    }
    Ok(ticks)
}

fn signal(f: &Fields<'_>, field: &str, segments: &[SegmentSpec], ts: f64) -> Result<Signal, FieldError> {
    let mut out = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        let g = format!("{field}[{i}]");
        out.push(match *s {
            SegmentSpec::Step { start, amplitude } => Segment::Step {
                start: grid_ticks(f, &format!("{g}.start"), start, ts)?,
                amplitude: f.finite(&format!("{g}.amplitude"), amplitude)?,
            },
            SegmentSpec::Doublet { start, width, amplitude } => {
                f.positive(&format!("{g}.width"), width)?;
                Segment::Doublet {
                    start: grid_ticks(f, &format!("{g}.start"), start, ts)?,
                    width: grid_ticks(f, &format!("{g}.width"), width, ts)?,
                    amplitude: f.finite(&format!("{g}.amplitude"), amplitude)?,
                }
            }
        });
    }
    Ok(Signal { segments: out })
}

/// The events, checked: on the tick grid, within the run, in time order
/// (two at one tick are out of order too), a grasp only with no payload
/// aboard and a release only with one.
fn events(
    f: &Fields<'_>,
    origin: &Path,
    specs: &[EventSpec],
    mut aboard: bool,
    ts: f64,
    last_tick: u64,
) -> Result<Vec<Event>, FieldError> {
    let mut out: Vec<Event> = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        let field = format!("event[{i}]");
        let at = match *spec {
            EventSpec::Grasp { at, .. } | EventSpec::Release { at } => at,
        };
        let tick = grid_ticks(f, &format!("{field}.at"), at, ts)?;
        if tick > last_tick {
            return Err(
                f.invalid(&format!("{field}.at"), format!("{} s is after the end of the run", short(at)))
            );
        }
        if let Some(previous) = out.last().filter(|e| e.tick >= tick) {
            return Err(f.invalid(
                &format!("{field}.at"),
                format!(
                    "{} s is not after the previous event ({} s): events must be in time order",
                    short(at),
                    short(previous.tick as f64 * ts)
                ),
            ));
        }
        let change = match *spec {
            EventSpec::Grasp { mass, position, .. } => {
                if aboard {
                    return Err(f.invalid(&field, "a grasp with a payload already aboard (release it first)"));
                }
                let p = Payload::from_spec(&PayloadSpec { mass, position }, origin, &field)?;
                aboard = true;
                PayloadChange::Grasp(p)
            }
            EventSpec::Release { .. } => {
                if !aboard {
                    return Err(f.invalid(&field, "a release with no payload aboard"));
                }
                aboard = false;
                PayloadChange::Release
            }
        };
        out.push(Event { tick, change });
    }
    Ok(out)
}

/// The mixer of `kind` for `vehicle` (the paper's from its arm length and
/// actuator; the vehicle's allocation inverted), or why it cannot be.
pub(super) fn mixer_for(vehicle: &Vehicle, kind: MixerKind) -> Result<Mixer, String> {
    match kind {
        MixerKind::Paper => Ok(Mixer::paper(vehicle.arm_length(), vehicle.actuator())),
        MixerKind::Vehicle => Mixer::of_vehicle(vehicle),
    }
}

fn pid(p: &PidSpec) -> PidGains {
    PidGains { kp: p.kp, ki: p.ki, kd: p.kd }
}

/// A scenario's name names files under `--out`: ASCII letters, digits,
/// `.`, `-` and `_`, not beginning with `.` (no separator, no `..`, no
/// hidden file), at most [`MAX_NAME_LEN`] characters.
fn check_name(f: &Fields<'_>, name: &str) -> Result<(), FieldError> {
    let len = name.chars().count();
    if len > MAX_NAME_LEN {
        return Err(f.invalid(
            "name",
            format!("is {len} characters long, more than {MAX_NAME_LEN}: it names the output files"),
        ));
    }
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_');
    if let Some(c) = name.chars().find(|&c| !allowed(c)) {
        return Err(f.invalid(
            "name",
            format!("holds {c:?}: a name may hold only ASCII letters, digits, '.', '-' and '_' (it names the output files)"),
        ));
    }
    if name.starts_with('.') {
        return Err(f.invalid(
            "name",
            "begins with '.': it names the output files, which would be hidden or outside --out",
        ));
    }
    Ok(())
}

impl ParsedScenario {
    /// Parses and validates scenario text (no I/O) for the models of
    /// `registry`: their sections of `[integration]` are theirs to read.
    pub fn parse_in(text: &str, origin: &Path, registry: &Arc<Registry>) -> Result<Self, ScenarioError> {
        let f = Fields::file(origin);
        let spec: ScenarioSpec = from_toml_str(text, &f)?;
        f.not_blank("name", &spec.name)?;
        check_name(&f, &spec.name)?;
        let ack = Acknowledged::new(&f, &spec.implausible, registry)?;
        let ts = f.positive("ts", spec.ts.unwrap_or(DEFAULT_TS))?;
        ack.check(&f, "ts", (plausible::MIN_TS..=plausible::MAX_TS).contains(&ts), || {
            format!("{} s is outside {} to {} s", short(ts), plausible::MIN_TS, plausible::MAX_TS)
        })?;
        let ticks = duration_ticks(&f, spec.duration, ts)?;
        let vehicle_path = resolved(origin, &spec.vehicle);
        let payload = match &spec.payload {
            Some(p) => Some(Payload::from_spec(p, origin, "payload")?),
            None => None,
        };
        let schedule = schedule(&f, &ack, &spec.reference, ts)?;
        let gains = gains(&f, &ack, spec.gains.as_ref(), origin)?;
        let nominal_mass = spec.controller.nominal_mass.unwrap_or_default();
        if let NominalMass::Kilograms(m) = nominal_mass {
            f.positive("controller.nominal_mass", m)?;
        }
        let plausible =
            |field: &str, ok: bool, problem: &dyn Fn() -> String| ack.check(&f, field, ok, problem);
        let configured = registry.configure(origin, &spec.integration, &plausible, ts)?;
        let c = &spec.controller;
        let law =
            registry.configure_controller(origin, c.kind.as_deref(), c.settings.as_ref(), &plausible, ts)?;
        let mixer = match c.mixer.as_deref() {
            None => None,
            Some(name) => Some(MixerKind::parse(name).ok_or_else(|| {
                f.invalid(
                    "controller.mixer",
                    format!("{name:?} is not a mixer (the mixers are: paper, vehicle)"),
                )
            })?),
        };
        let events = events(&f, origin, &spec.events, payload.is_some(), ts, ticks)?;
        let wind = match &spec.wind {
            None => Wind::default(),
            Some(w) => Wind::from_spec(&f, w, ts, |field, t| grid_ticks(&f, field, t, ts))?,
        };
        acting_before_the_end(&f, &ack, &spec, &events, &wind, ticks, ts)?;
        let d = Limits::default();
        let l = &spec.limits;
        let limits = Limits {
            max_tilt: f.positive("limits.max_tilt", l.max_tilt.unwrap_or(d.max_tilt))?,
            max_speed: f.positive("limits.max_speed", l.max_speed.unwrap_or(d.max_speed))?,
            max_rate: f.positive("limits.max_rate", l.max_rate.unwrap_or(d.max_rate))?,
        };
        let parsed = Self {
            name: spec.name,
            description: spec.description,
            origin: origin.to_owned(),
            vehicle_path,
            payload,
            schedule,
            ticks,
            ts,
            gains,
            nominal_mass,
            law,
            mixer,
            registry: Arc::clone(registry),
            configured,
            limits,
            acknowledged: ack,
            events,
            wind,
        };
        Ok(parsed)
    }

    /// The vehicle file the scenario names, resolved relative to the
    /// scenario file (absolute, `.` and `..` folded).
    pub fn vehicle_path(&self) -> &Path {
        &self.vehicle_path
    }

    /// Loads the vehicle the scenario names and completes the scenario.
    pub fn resolve(self) -> Result<Scenario, ScenarioError> {
        let vehicle = Vehicle::load(&self.vehicle_path)?;
        self.with_vehicle(&vehicle)
    }

    /// Completes the scenario with `vehicle` (no I/O): the payload goes
    /// aboard, the controller is the paper's for the vehicle with the
    /// file's period, gains and nominal mass.
    pub fn with_vehicle(self, vehicle: &Vehicle) -> Result<Scenario, ScenarioError> {
        let relabel = |e: FieldError| e.in_file(&self.origin, "");
        if let Some(p) = &self.payload {
            payload_plausible(vehicle, p, &self.acknowledged, &Fields::file(&self.origin))?;
        }
        if !self.wind.is_still() && vehicle.aero().is_none() {
            return Err(Fields::file(&self.origin)
                .invalid(
                    "wind",
                    format!(
                        "the vehicle ({}) has no [aero] drag, so the wind would act on nothing: \
                         give the vehicle [aero] rotor_drag or drag_area, or remove [wind]",
                        vehicle.origin().display()
                    ),
                )
                .into());
        }
        let vehicle = match &self.payload {
            Some(p) => vehicle.with_payload(p),
            None => vehicle.without_payload(),
        };
        if let NominalMass::Kilograms(m) = self.nominal_mass {
            let true_mass = vehicle.mass_properties().mass;
            let k = plausible::NOMINAL_MASS_FACTOR;
            let ratio = m / true_mass;
            self.acknowledged
                .check(
                    &Fields::file(&self.origin),
                    "controller.nominal_mass",
                    (1.0 / k..=k).contains(&ratio),
                    || {
                        format!(
                            "{} kg is not within {k} times the vehicle's {} kg (with its payload, if any)",
                            short(m),
                            short(true_mass)
                        )
                    },
                )
                .map_err(ScenarioError::from)?;
        }
        // Every model integrates the composite: it must be a rigid body
        // (an acknowledged 1e300 kg payload is not one).
        if let Some(problem) = vehicle.composite_problem() {
            let field = if self.payload.is_some() { "payload" } else { "vehicle" };
            return Err(Fields::file(&self.origin)
                .invalid(field, format!("with it aboard, {problem}"))
                .into());
        }
        let controller = ControllerConfig::paper(&vehicle)
            .with_ts(self.ts)
            .and_then(|c| c.with_gains(self.gains))
            .and_then(|c| c.with_gravity(STANDARD_GRAVITY))
            .and_then(|c| c.with_nominal_mass(self.nominal_mass.of(&vehicle)))
            .map_err(relabel)?;
        let mixer = mixer_for(&vehicle, self.mixer.unwrap_or(self.law.default_mixer()))
            .map_err(|problem| Fields::file(&self.origin).invalid("controller.mixer", problem))?;
        Ok(Scenario {
            name: self.name,
            description: self.description,
            origin: self.origin,
            vehicle,
            slipped: Vec::new(),
            changes: Vec::new(),
            schedule: self.schedule,
            ticks: self.ticks,
            controller,
            nominal_mass: self.nominal_mass,
            law: self.law,
            mixer,
            events: self.events,
            wind: self.wind,
            registry: self.registry,
            configured: self.configured,
            limits: self.limits,
            acknowledged: self.acknowledged,
        })
    }
}

/// The reference signals of `r` on the tick grid of `ts`, each segment's
/// amplitude plausible (one key for them all, as for events). A segment
/// that starts after the run's end is flown as nothing, and is allowed: a
/// scenario shortened by its duration alone keeps its later references.
fn schedule(
    f: &Fields<'_>,
    ack: &Acknowledged,
    r: &ReferenceSpec,
    ts: f64,
) -> Result<ReferenceSchedule, FieldError> {
    let schedule = ReferenceSchedule {
        z: signal(f, "reference.z", &r.z, ts)?,
        phi: signal(f, "reference.phi", &r.phi, ts)?,
        theta: signal(f, "reference.theta", &r.theta, ts)?,
        psi: signal(f, "reference.psi", &r.psi, ts)?,
        x: signal(f, "reference.x", &r.x, ts)?,
        y: signal(f, "reference.y", &r.y, ts)?,
        path: r.path.as_ref().map(|p| super::paths::path(f, ack, p, ts)).transpose()?,
    };
    for (field, signal, most, unit) in [
        ("reference.x", &schedule.x, plausible::MAX_ALTITUDE_STEP, "m"),
        ("reference.y", &schedule.y, plausible::MAX_ALTITUDE_STEP, "m"),
        ("reference.z", &schedule.z, plausible::MAX_ALTITUDE_STEP, "m"),
        ("reference.phi", &schedule.phi, plausible::MAX_ATTITUDE_STEP, "rad"),
        ("reference.theta", &schedule.theta, plausible::MAX_ATTITUDE_STEP, "rad"),
        ("reference.psi", &schedule.psi, plausible::MAX_ATTITUDE_STEP, "rad"),
    ] {
        for (i, segment) in signal.segments.iter().enumerate() {
            let (Segment::Step { amplitude, .. } | Segment::Doublet { amplitude, .. }) = *segment;
            ack.check_as(
                f,
                &format!("{field}[{i}].amplitude"),
                "reference",
                amplitude.abs() <= most,
                || format!("{} {unit} is more than {} {unit}", short(amplitude), short(most)),
            )?;
        }
    }
    Ok(schedule)
}

/// The gains of the file (the paper's when it has none), each finite and,
/// unless acknowledged, not negative.
fn gains(
    f: &Fields<'_>,
    ack: &Acknowledged,
    spec: Option<&GainsSpec>,
    origin: &Path,
) -> Result<Gains, FieldError> {
    let gains = match spec {
        Some(g) => {
            Gains { altitude: pid(&g.altitude), roll: pid(&g.roll), pitch: pid(&g.pitch), yaw: pid(&g.yaw) }
                .checked()
                .map_err(|e| e.in_file(origin, ""))?
        }
        None => Gains::default(),
    };
    for (name, g) in
        [("altitude", gains.altitude), ("roll", gains.roll), ("pitch", gains.pitch), ("yaw", gains.yaw)]
    {
        for (k, x) in [("kp", g.kp), ("ki", g.ki), ("kd", g.kd)] {
            ack.check(f, &format!("gains.{name}.{k}"), x >= 0.0, || {
                format!("{x} is negative: every loop needs kp, ki, kd >= 0 to hold its axis")
            })?;
        }
    }
    Ok(gains)
}

/// Every payload change and gust acts on something flown (a change at the
/// run's last tick, or a gust that starts at it or later, acts on
/// nothing), and the wind is plausible, unless acknowledged.
fn acting_before_the_end(
    f: &Fields<'_>,
    ack: &Acknowledged,
    spec: &ScenarioSpec,
    events: &[Event],
    wind: &Wind,
    ticks: u64,
    ts: f64,
) -> Result<(), FieldError> {
    for (i, e) in events.iter().enumerate() {
        ack.check_as(f, &format!("event[{i}].at"), "events", e.tick < ticks, || {
            format!("{} s is the end of the run: the change acts on nothing flown", short(e.tick as f64 * ts))
        })?;
    }
    for (i, g) in spec.wind.iter().flat_map(|w| w.gusts.iter()).enumerate() {
        let field = format!("wind.gusts[{i}].start");
        let start = grid_ticks(f, &field, g.start, ts)?;
        ack.check_as(f, &field, "wind", start < ticks, || {
            format!(
                "{} s is not before the end of the run ({} s): the gust blows on nothing flown",
                short(g.start),
                short(ticks as f64 * ts)
            )
        })?;
    }
    let strongest = wind.strongest(ticks);
    ack.check(f, "wind", strongest <= plausible::MAX_WIND, || {
        format!("{} m/s (steady and gusts summed) is more than {} m/s", short(strongest), plausible::MAX_WIND)
    })?;
    Ok(())
}
