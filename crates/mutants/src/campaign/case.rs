use super::*;

/// The slip a campaign puts in one model by default: a hundred times the
/// detection threshold of the numbers drawn (docs/cross-validation.md:
/// 1e-6 or smaller on the shipped scenarios).
pub const DEFAULT_SLIP: f64 = 1e-4;

/// The most engine steps per model a campaign's verdict refines to (as
/// `quadcog compare`: `h` to `h/8`).
pub const MAX_LEVELS: usize = 4;

/// A payload change in flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// A payload taken aboard: the paper's 0.15 kg at (0.02, -0.01,
    /// -0.12) m, the Crazyflie's 4 g at (3, -2, -15) mm.
    Grasp,
    /// The payload let go.
    Release,
}

/// A reference doublet: start and width (s, on the tick grid), amplitude
/// (rad, signed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Doublet {
    /// Start, s.
    pub start: f64,
    /// Width of each half, s.
    pub width: f64,
    /// Amplitude, rad.
    pub amplitude: f64,
}

/// The effects a case flies (docs/model.md section 8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Effects {
    /// Motor time constant, s.
    pub tau: Option<f64>,
    /// Rotor drag, s/m.
    pub rotor_drag: f64,
    /// Drag areas in {B}, m^2.
    pub drag_area: [f64; 3],
    /// Centre of pressure in {B}, m.
    pub centre_of_pressure: [f64; 3],
    /// Steady wind in {G}, m/s.
    pub wind: [f64; 3],
    /// One gust: start, width (s), velocity in {G} (m/s).
    pub gust: (f64, f64, [f64; 3]),
}

/// One drawn case: every number that defines its scenario (times on the
/// tick grid), and the slip it carries in the second verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The case's index.
    pub id: u64,
    /// Controller period, s.
    pub ts: f64,
    /// Duration, s.
    pub duration: f64,
    /// Payload mass (kg) and position `p_OL_B` (m) at the start.
    pub payload: Option<(f64, [f64; 3])>,
    /// A payload change in flight, and when (s).
    pub event: Option<(EventKind, f64)>,
    /// `[kp, ki, kd]` of altitude, roll, pitch, yaw.
    pub gains: [[f64; 3]; 4],
    /// The altitude step: start (s), amplitude (m).
    pub step: (f64, f64),
    /// Roll, pitch and yaw doublets.
    pub doublets: [Doublet; 3],
    /// Actuator offsets: thrust `b` (N), torque `d` (N m).
    pub b: f64,
    /// See `b`.
    pub d: f64,
    /// Voltage limit, V.
    pub v_max: f64,
    /// Divergence limits: tilt (rad), rate (rad/s).
    pub limits: (f64, f64),
    /// The effects, in half the cases.
    pub effects: Option<Effects>,
    /// The slip's model (drawn among the models that fly the case).
    pub slip_model: ModelKind,
    /// The slip's number: an index into [`visible_numbers`] (taken modulo
    /// its length, which depends on the scenario).
    pub slip_number: usize,
    /// The envelope it is drawn from (the paper's unless said).
    #[serde(default, skip_serializing_if = "Envelope::is_paper")]
    pub envelope: Envelope,
}

/// A time on the tick grid of period `ts`.
fn on_grid(t: f64, ts: f64) -> f64 {
    (t / ts).round() * ts
}

/// The random stream of case `id` of seed `seed`: ChaCha8 keyed by the
/// seed, one stream a case.
fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(id);
    rng
}

/// Case `id` of the campaign seeded `seed` with the models `registry`
/// flies: the same case wherever and whenever it is drawn. The drawn
/// numbers do not depend on the models; the slip's model is drawn among
/// those that can fly the case ([`Case::refusals`]).
pub fn draw(seed: u64, id: u64, registry: &Arc<Registry>) -> Case {
    draw_in(Envelope::Paper, seed, id, registry)
}

/// [`draw`] from `envelope`: case `id` of seed `seed` there.
pub fn draw_in(envelope: Envelope, seed: u64, id: u64, registry: &Arc<Registry>) -> Case {
    let e = envelope.ranges();
    let within = |r: &mut ChaCha8Rng, (lo, hi): (f64, f64)| r.random_range(lo..hi);
    let mut r = stream(seed, id);
    let ts = [5e-4, 1e-3, 2e-3][r.random_range(0..3usize)];
    let duration = on_grid(r.random_range(2.0..8.0), ts);
    let at = |fraction: f64| on_grid(fraction * duration, ts);
    let payload = r.random_bool(0.75).then(|| {
        let m = within(&mut r, e.payload_mass);
        let xy = (-e.payload_xy, e.payload_xy);
        (m, [within(&mut r, xy), within(&mut r, xy), within(&mut r, e.payload_z)])
    });
    let event = r.random_bool(0.5).then(|| {
        let kind = if payload.is_some() { EventKind::Release } else { EventKind::Grasp };
        (kind, at(r.random_range(0.2..0.8)))
    });
    let mut gains = e.gains;
    for g in gains.iter_mut().flatten() {
        *g *= r.random_range(0.5..2.0);
    }
    let step = (at(r.random_range(0.05..0.2)), within(&mut r, e.step));
    let doublets = [(); 3].map(|()| {
        let start = at(r.random_range(0.1..0.6));
        let width = at(r.random_range(0.05..0.15)).max(ts);
        let a = r.random_range(0.05..0.2);
        Doublet { start, width, amplitude: if r.random_bool(0.5) { -a } else { a } }
    });
    let (b, d, v_max) = (within(&mut r, e.b), within(&mut r, e.d), within(&mut r, e.v_max));
    let limits = (r.random_range(0.8..1.5), r.random_range(20.0..60.0));
    let effects = r.random_bool(0.5).then(|| {
        let tau = r.random_bool(0.5).then(|| within(&mut r, e.tau));
        let rotor_drag = within(&mut r, e.rotor_drag);
        let drag_area = [(); 3].map(|()| within(&mut r, e.drag_area));
        let cp = (-e.centre_of_pressure, e.centre_of_pressure);
        let centre_of_pressure = [(); 3].map(|()| within(&mut r, cp));
        let wind = [(); 3].map(|()| within(&mut r, (-e.wind, e.wind)));
        let (start, width) = (at(r.random_range(0.1..0.6)), at(r.random_range(0.05..0.3)).max(ts));
        let gust = (start, width, [(); 3].map(|()| within(&mut r, (-e.gust, e.gust))));
        Effects { tau, rotor_drag, drag_area, centre_of_pressure, wind, gust }
    });
    let mut case = Case {
        id,
        ts,
        duration,
        payload,
        event,
        gains,
        step,
        doublets,
        b,
        d,
        v_max,
        limits,
        effects,
        slip_model: registry.reference(),
        slip_number: 0,
        envelope,
    };
    let left_out: Vec<ModelKind> = case.refusals(seed, registry).into_iter().map(|(m, _)| m).collect();
    // The reference always flies (`Registry::leaving_out`): the list is never empty.
    let reference = registry.reference();
    let models: Vec<ModelKind> =
        registry.all().into_iter().filter(|&m| m == reference || !left_out.contains(&m)).collect();
    case.slip_model = models[r.random_range(0..models.len())];
    case.slip_number = r.random_range(0..64usize);
    case
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", v[0], v[1], v[2])
}

impl Case {
    /// The case's scenario name in campaign `seed`.
    pub fn name(&self, seed: u64) -> String {
        format!("campaign-{seed}-case-{}", self.id)
    }

    /// The case as a scenario file naming `vehicle_file`, and that vehicle
    /// file: every number written in its shortest exact form, so the files
    /// fly the very case.
    pub fn files(&self, seed: u64, vehicle_file: &str) -> (String, String) {
        let gains: Vec<String> = GAIN_AXES
            .iter()
            .zip(&self.gains)
            .map(|(name, g)| format!("{name} = {{ kp = {}, ki = {}, kd = {} }}", g[0], g[1], g[2]))
            .collect();
        let doublet = |d: &Doublet| {
            format!(
                "[{{ kind = \"doublet\", start = {}, width = {}, amplitude = {} }}]",
                d.start, d.width, d.amplitude
            )
        };
        let payload = self
            .payload
            .map_or(String::new(), |(m, p)| format!("\n[payload]\nmass = {m}\nposition = {}\n", vec3(p)));
        let event = self.event.map_or(String::new(), |(kind, at)| match kind {
            EventKind::Release => format!("\n[[event]]\nkind = \"release\"\nat = {at}\n"),
            EventKind::Grasp => format!(
                "\n[[event]]\nkind = \"grasp\"\nat = {at}\nmass = {}\nposition = {}\n",
                self.envelope.ranges().grasped.0,
                vec3(self.envelope.ranges().grasped.1)
            ),
        });
        let wind = self.effects.as_ref().map_or(String::new(), |e| {
            let (start, width, v) = e.gust;
            format!(
                "\n[wind]\nvelocity = {}\ngusts = [{{ start = {start}, width = {width}, velocity = {} }}]\n",
                vec3(e.wind),
                vec3(v)
            )
        });
        let scenario = format!(
            "# Case {id} of `quadcog campaign --seed {seed}` (docs/scale-out.md).\n\
             name = \"{name}\"\nvehicle = \"{vehicle_file}\"\nduration = {duration}\nts = {ts}\n{payload}\n\
             [reference]\nz = [{{ kind = \"step\", start = {}, amplitude = {} }}]\nphi = {}\ntheta = {}\npsi = {}\n\n\
             [gains]\n{}\n\n[limits]\nmax_tilt = {}\nmax_rate = {}\n{event}{wind}",
            self.step.0,
            self.step.1,
            doublet(&self.doublets[0]),
            doublet(&self.doublets[1]),
            doublet(&self.doublets[2]),
            gains.join("\n"),
            self.limits.0,
            self.limits.1,
            id = self.id,
            name = self.name(seed),
            duration = self.duration,
            ts = self.ts,
        );
        let e = self.envelope.ranges();
        let mut vehicle = e
            .vehicle
            .replace("b = 0.0", &format!("b = {}", self.b))
            .replace("d = 0.0", &format!("d = {}", self.d))
            .replace(e.v_max_line, &format!("v_max = {}", self.v_max));
        if let Some(e) = &self.effects {
            if let Some(tau) = e.tau {
                vehicle += &format!("\n[motor]\ntime_constant = {tau}\n");
            }
            vehicle += &format!(
                "\n[aero]\nrotor_drag = {}\ndrag_area = {}\ncentre_of_pressure = {}\n",
                e.rotor_drag,
                vec3(e.drag_area),
                vec3(e.centre_of_pressure)
            );
        }
        (scenario, vehicle)
    }

    /// The case's scenario in `registry`, or why the drawn numbers make
    /// none (a message naming the field).
    pub fn scenario(&self, seed: u64, registry: &Arc<Registry>) -> Result<Scenario, String> {
        let vehicle_file = "case-vehicle.toml";
        let (text, vehicle_text) = self.files(seed, vehicle_file);
        let vehicle = Vehicle::from_toml_str(&vehicle_text, vehicle_file).map_err(|e| e.to_string())?;
        quadcog_scenario::ParsedScenario::parse_in(&text, std::path::Path::new("case.toml"), registry)
            .and_then(|p| p.with_vehicle(&vehicle))
            .map_err(|e| e.to_string())
    }

    /// The models `registry` flies that cannot fly the case, each with its
    /// one-line refusal (none for a case that makes no scenario: it is
    /// judged by no model).
    pub fn refusals(&self, seed: u64, registry: &Arc<Registry>) -> Vec<(ModelKind, String)> {
        self.scenario(seed, registry).map_or_else(|_| Vec::new(), |s| s.refusals())
    }

    /// The slip of `size` the case carries in its second verdict.
    pub fn slip(&self, scenario: &Scenario, size: f64) -> Slip {
        let numbers = visible_numbers_in(self.envelope, scenario);
        Slip {
            model: self.slip_model,
            path: numbers[self.slip_number % numbers.len()].clone(),
            factor: 1.0 + size,
        }
    }
}
