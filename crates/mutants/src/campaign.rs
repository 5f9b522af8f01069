//! Verdict campaigns: the verdict's false-alarm and miss rates, measured on
//! scenarios drawn from the envelope a user would fly (none of them
//! shipped), with confidence bounds (docs/scale-out.md).
//!
//! Case `id` of seed `S` is drawn from its own random stream (ChaCha8 keyed
//! by `S`, stream `id`), so any case can be drawn alone, on any machine, in
//! any shard. Each case is judged twice: with the models as they are (a
//! FAIL is a false alarm) and with one slip of a given size in one drawn
//! number and model the case can show ([`visible_numbers`]; a PASS is a
//! miss). INCONCLUSIVE is counted apart from both.
//!
//! The envelope ([`draw`]): the paper's vehicle; a controller period of
//! 0.5, 1 or 2 ms; 2 to 8 s of flight; a payload of 0.01-0.5 kg anywhere
//! in a box under the frame (x, y within 0.1 m of O, z from 0.05 to 0.25 m
//! below it) in three cases of four, else none; a grasp (when none is
//! aboard) or a release (when one is) in flight in half the cases; every
//! gain 0.5-2x Table V; an altitude step of 0.5-2 m and roll, pitch and yaw
//! doublets of 0.05-0.2 rad of either sign at random times; actuator
//! offsets b within -0.2..0.3 N and d within +-2 mN m, a voltage limit of
//! 8-11.1 V; divergence limits of 0.8-1.5 rad of tilt and 20-60 rad/s.
//! Half the cases fly the effects of docs/model.md section 8: motor lag of
//! 10-100 ms in half of those, always rotor drag of 0-0.05 s/m and drag
//! areas of 0-0.06 m^2 at a centre of pressure within 3 cm of O, in a
//! steady wind of up to 4 m/s per axis with one gust of up to 3 m/s per
//! axis.
//!
//! The models are a value ([`Registry`]): the campaign flies the models
//! it flies (`--models`, outside engines included). A case an outside
//! engine cannot fly (a feature it lacks: payload events, drag, wind) is
//! judged without that engine, and its record says so ([`LeftOut`]); the
//! slip is drawn among the models that fly the case.

use std::sync::Arc;

use crate::Slip;
use quadcog_registry::{ModelKind, Place, Registry};
use quadcog_scenario::Scenario;
use quadcog_vehicle::{Number, PAPER_VEHICLE_TOML, PartNumber, Vehicle};
use quadcog_verdict::{Flights, verdict_runs};
use quadcog_verdict::{ModelVerdict, Verdict};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// The slip a campaign puts in one model by default: a hundred times the
/// detection threshold of the numbers drawn (docs/cross-validation.md:
/// 1e-6 or smaller on the shipped scenarios).
pub const DEFAULT_SLIP: f64 = 1e-4;

/// The most engine steps per model a campaign's verdict refines to (as
/// `quadcog compare`: `h` to `h/8`).
pub const MAX_LEVELS: usize = 4;

/// Table V's gains `[kp, ki, kd]` for altitude, roll, pitch, yaw.
const TABLE_V: [[f64; 3]; 4] = [[3.0, 0.45, 0.6], [0.5, 0.075, 0.1], [0.5, 0.075, 0.1], [5.0, 0.75, 1.0]];

/// The axes' names in a scenario's `[gains]`.
pub const GAIN_AXES: [&str; 4] = ["altitude", "roll", "pitch", "yaw"];

/// The Crazyflie 2.x (+) as shipped (imported from its URDF): the vehicle
/// of the Crazyflie envelope.
pub const CRAZYFLIE_VEHICLE_TOML: &str = include_str!("../../../fixtures/vehicles/crazyflie2-plus.toml");

/// The vehicle a campaign's cases fly and the ranges their numbers are
/// drawn from (`quadcog campaign --envelope`, docs/scale-out.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Envelope {
    /// The paper's vehicle: 1.61 kg, its centre's inertia non-physical
    /// (an engine of physical vehicles refuses it).
    #[default]
    Paper,
    /// The Crazyflie 2.x (+) of `fixtures/vehicles/crazyflie2-plus.toml`:
    /// 27 g, a physical rigid body (every engine flies it), the paper's
    /// ranges scaled to it.
    Crazyflie,
}

impl Envelope {
    /// Every envelope, the default first.
    pub const ALL: [Envelope; 2] = [Envelope::Paper, Envelope::Crazyflie];

    /// Its name, as `--envelope` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Envelope::Paper => "paper",
            Envelope::Crazyflie => "crazyflie",
        }
    }

    /// The envelope named `name`, or a line naming the ones there are.
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|e| e.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|e| e.name()).collect();
            format!("no envelope {name:?}: the envelopes are {}", names.join(", "))
        })
    }

    /// The paper's envelope (what a record leaves unsaid).
    pub fn is_paper(&self) -> bool {
        *self == Envelope::Paper
    }

    /// Its vehicle and ranges.
    fn ranges(self) -> &'static Ranges {
        match self {
            Envelope::Paper => &PAPER,
            Envelope::Crazyflie => &CRAZYFLIE,
        }
    }
}

/// The numbers an envelope draws from: each a half-open range `lo..hi`
/// (or a half-width `+-w`), in SI units.
struct Ranges {
    /// The vehicle's file, its actuator at `b = 0.0`, `d = 0.0` and the
    /// voltage limit `v_max_line`.
    vehicle: &'static str,
    v_max_line: &'static str,
    payload_mass: (f64, f64),
    /// x and y of the payload within +-this of O; z within `payload_z`.
    payload_xy: f64,
    payload_z: (f64, f64),
    /// The payload a grasp takes aboard (when none is aboard at the start).
    grasped: (f64, [f64; 3]),
    /// The gains drawn around: `[kp, ki, kd]` of altitude, roll, pitch, yaw.
    gains: [[f64; 3]; 4],
    step: (f64, f64),
    b: (f64, f64),
    d: (f64, f64),
    v_max: (f64, f64),
    tau: (f64, f64),
    rotor_drag: (f64, f64),
    drag_area: (f64, f64),
    centre_of_pressure: f64,
    wind: f64,
    gust: f64,
    /// Under these a steady wind component, a drag area and a rotor drag
    /// make drags whose 1e-4 slip the short case's bands cannot show
    /// ([`VISIBLE_WIND`]).
    visible_wind: f64,
    visible_area: f64,
    visible_rotor_drag: f64,
}

/// The paper's envelope (docs/scale-out.md).
const PAPER: Ranges = Ranges {
    vehicle: PAPER_VEHICLE_TOML,
    v_max_line: "v_max = 11.1",
    payload_mass: (0.01, 0.5),
    payload_xy: 0.1,
    payload_z: (-0.25, -0.05),
    grasped: (0.15, [0.02, -0.01, -0.12]),
    gains: TABLE_V,
    step: (0.5, 2.0),
    b: (-0.2, 0.3),
    d: (-0.002, 0.002),
    v_max: (8.0, 11.1),
    tau: (0.01, 0.1),
    rotor_drag: (0.0, 0.05),
    drag_area: (0.0, 0.06),
    centre_of_pressure: 0.03,
    wind: 4.0,
    gust: 3.0,
    visible_wind: VISIBLE_WIND,
    visible_area: VISIBLE_AREA,
    visible_rotor_drag: VISIBLE_ROTOR_DRAG,
};

/// The Crazyflie's: the paper's ranges scaled to a 27 g vehicle with 4 cm
/// arms (docs/scale-out.md). Payloads of 0.2-8 g (the paper's 0.6-31 % of
/// the mass) within 1.5 cm of O in x and y and 0.8-4 cm below it (the
/// paper's box by the arm ratio, about 1/6); crazyflie-plus-payload's
/// gains (the paper's poles) times 0.5-2; steps of 0.2-1 m; the thrust
/// offset b within -3..+5 mN and d within +-30 uN m (the paper's share of
/// the hover thrust and torque); a voltage limit of 3.2-4.2 V (at 8 g the
/// hover takes 2.4 V); motor lag of 10-50 ms; rotor drag as the paper's
/// (its unit is per thrust); drag areas of up to 1e-3 m^2 (the paper's
/// drag over weight) at a centre of pressure within 5 mm of O; wind of up
/// to 2 m/s a component, gusts of 1.5 m/s.
const CRAZYFLIE: Ranges = Ranges {
    vehicle: CRAZYFLIE_VEHICLE_TOML,
    v_max_line: "v_max = 4.2",
    payload_mass: (0.0002, 0.008),
    payload_xy: 0.015,
    payload_z: (-0.04, -0.008),
    grasped: (0.004, [0.003, -0.002, -0.015]),
    gains: [
        [0.05, 0.0075, 0.01],
        [5.4e-4, 8.1e-5, 1.08e-4],
        [5.4e-4, 8.1e-5, 1.08e-4],
        [3.17e-3, 4.76e-4, 6.34e-4],
    ],
    step: (0.2, 1.0),
    b: (-0.003, 0.005),
    d: (-3e-5, 3e-5),
    v_max: (3.2, 4.2),
    tau: (0.01, 0.05),
    rotor_drag: (0.0, 0.05),
    drag_area: (0.0, 0.001),
    centre_of_pressure: 0.005,
    wind: 2.0,
    gust: 1.5,
    visible_wind: 0.5,
    visible_area: 1.5e-4,
    visible_rotor_drag: VISIBLE_ROTOR_DRAG,
};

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

/// A payload coordinate smaller than this (1 mm) moves the CoG by under
/// 0.1 mm: its relative slip is too small a moment to show in a short case.
pub const VISIBLE_OFFSET: f64 = 1e-3;

/// A steady wind component (m/s), a drag area (m^2) and a rotor drag (s/m)
/// under these make drags of under ~1e-2 N, whose 1e-4 slip moves the
/// short case by less than its bands can show; over them, the drag's
/// numbers act from t = 0 like the masses.
pub const VISIBLE_WIND: f64 = 1.0;
/// See [`VISIBLE_WIND`].
pub const VISIBLE_AREA: f64 = 0.01;
/// See [`VISIBLE_WIND`].
pub const VISIBLE_ROTOR_DRAG: f64 = 0.005;

/// The numbers a case may slip, from every family, each one that acts once
/// the case's doublets have moved every axis: masses (the controller's
/// nominal mass meets the true weight at once), the motors' and
/// propellers' masses, the centre's inertias (each axis has a doublet), the
/// motors' radial positions and the joints' in-plane coordinates (their
/// moments), the payload's mass and lever arm in x and y while it is
/// aboard from the start, the drag's numbers where the wind makes them act.
/// The joints' z cannot be seen (the thrust acts along it:
/// docs/cross-validation.md). For the paper's vehicle, which the default
/// envelope flies.
pub fn visible_numbers(s: &Scenario) -> Vec<String> {
    visible_numbers_in(Envelope::Paper, s)
}

/// [`visible_numbers`] of a case of `envelope`: the Crazyflie's one part,
/// its mass and its tensor's diagonal, in place of the paper's parts.
pub fn visible_numbers_in(envelope: Envelope, s: &Scenario) -> Vec<String> {
    let part = |name: String, n: PartNumber| Number::Part(name, n);
    let mut out = Vec::new();
    match envelope {
        Envelope::Paper => {
            out.push(part("centre".into(), PartNumber::Mass));
            out.extend((1..=4).map(|i| part(format!("motor-{i}"), PartNumber::Mass)));
            out.extend((1..=4).map(|i| part(format!("propeller-{i}"), PartNumber::Mass)));
            out.extend((0..3).map(|i| part("centre".into(), PartNumber::Inertia(i))));
            out.push(part("motor-1".into(), PartNumber::Position(0)));
            out.push(part("motor-2".into(), PartNumber::Position(1)));
        }
        Envelope::Crazyflie => {
            out.push(part("base_link".into(), PartNumber::Mass));
            out.extend(["ixx", "iyy", "izz"].map(|k| part("base_link".into(), PartNumber::InertiaTensor(k))));
        }
    }
    let e = envelope.ranges();
    out.extend([(1, 0), (2, 1), (3, 0), (4, 1)].map(|(r, i)| Number::RotorJoint(r, i)));
    if let Some(p) = s.payload() {
        out.push(Number::PayloadMass);
        let l = p.p_OL_B();
        out.extend((0..2).filter(|&i| l[i].abs() > VISIBLE_OFFSET).map(Number::PayloadPosition));
    }
    if let Some(a) = s.vehicle().aero() {
        let w = s.wind().steady_G();
        if a.rotor_drag > e.visible_rotor_drag && w.xy().amax() > e.visible_wind {
            out.push(Number::RotorDrag);
        }
        out.extend(
            (0..3)
                .filter(|&i| a.drag_area[i] > e.visible_area && w[i].abs() > e.visible_wind)
                .map(Number::DragArea),
        );
    }
    out.iter().map(Number::to_string).collect()
}

/// One engine model's part of a verdict, as a campaign keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelJudged {
    /// The engine model.
    pub model: ModelKind,
    /// `PASS`, `FAIL`, `INCONCLUSIVE`.
    pub outcome: String,
    /// The rule that decided it.
    pub rule: String,
    /// The largest `extrapolated / band` of its columns.
    pub worst_ratio: f64,
    /// The engine steps judged (3, or 4 after a refinement).
    pub levels: usize,
}

/// A verdict, as a campaign keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    /// `PASS`, `FAIL`, `INCONCLUSIVE`.
    pub outcome: String,
    /// The rule of the first model whose outcome is the verdict's.
    pub rule: String,
    /// The end of the judged window, s.
    pub judged_until_s: f64,
    /// Why it ends there (`full`, `horizon`, `reference-divergence`).
    pub window: String,
    /// Ticks of the window at which the pilot held a motor at a voltage
    /// limit.
    pub clamped_ticks: usize,
    /// Each engine model.
    pub models: Vec<ModelJudged>,
}

fn worst_ratio(m: &ModelVerdict) -> f64 {
    m.channels.iter().map(|c| c.ratio()).filter(|r| r.is_finite()).fold(0.0, f64::max)
}

impl Judged {
    fn of(v: &Verdict) -> Self {
        let deciding = v.models.iter().find(|m| m.outcome == v.verdict);
        Self {
            outcome: v.verdict.label().into(),
            rule: deciding.map_or("", |m| m.rule.name()).into(),
            judged_until_s: v.judged_until_s,
            window: v.window.cause().into(),
            clamped_ticks: v.clamped_ticks,
            models: v
                .models
                .iter()
                .map(|m| ModelJudged {
                    model: m.model,
                    outcome: m.outcome.label().into(),
                    rule: m.rule.name().into(),
                    worst_ratio: worst_ratio(m),
                    levels: m.engine_dt.len(),
                })
                .collect(),
        }
    }

    /// The engine model `model`'s own part of the verdict, if it was judged.
    pub fn own(&self, model: ModelKind) -> Option<&ModelJudged> {
        self.models.iter().find(|m| m.model == model)
    }

    /// The outcome that counts for a slip in `model`: an engine model's own
    /// outcome, whatever the other models do; for the reference, which
    /// every engine model is judged against, the verdict's (its slip is
    /// caught when any engine model FAILs it).
    pub fn own_outcome(&self, model: ModelKind) -> &str {
        self.own(model).map_or(self.outcome.as_str(), |m| m.outcome.as_str())
    }

    /// The largest ratio over `models` (all when `None`).
    pub fn worst_ratio(&self, model: Option<ModelKind>) -> f64 {
        self.models
            .iter()
            .filter(|m| model.is_none_or(|k| m.model == k))
            .map(|m| m.worst_ratio)
            .fold(0.0, f64::max)
    }
}

/// An outside engine a case was judged without: it cannot fly the case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeftOut {
    /// The engine.
    pub model: ModelKind,
    /// Its refusal: the features it lacks.
    pub why: String,
}

/// What a case found: both verdicts, or why the case is not a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Found {
    /// The correct models' verdict and the slipped one's.
    Judged {
        /// The slip.
        slip: SlipRecord,
        /// With the models as they are.
        correct: Box<Judged>,
        /// With the slip.
        slipped: Box<Judged>,
        /// The engines that cannot fly the case, left out of both verdicts.
        left_out: Vec<LeftOut>,
    },
    /// The drawn numbers make no valid scenario (the message).
    Invalid(String),
    /// No engine model flown can fly the case (their refusals).
    Refused(String),
    /// An outside engine failed on the case (its one line: crash, timeout,
    /// malformed frame); no verdict is given on runs cut short so.
    EngineFailed(String),
    /// quadcog panicked on the case (a defect: the message); the campaign
    /// goes on with the next case.
    Crashed(String),
}

/// A slip, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlipRecord {
    /// The model.
    pub model: ModelKind,
    /// The vehicle path.
    pub path: String,
    /// The factor.
    pub factor: f64,
}

impl SlipRecord {
    /// As `--slip` takes it.
    pub fn slip(&self) -> Slip {
        Slip { model: self.model, path: self.path.clone(), factor: self.factor }
    }
}

/// One case of a campaign and what it found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The case.
    pub case: Case,
    /// What it found.
    pub found: Found,
}

/// A record read back names its models; the registry that reads it places
/// them: the case's slipped model, and every model of what it found.
impl Place for Record {
    fn place(&mut self, registry: &Registry) -> Result<(), String> {
        self.case.slip_model.place(registry)?;
        if let Found::Judged { slip, correct, slipped, left_out } = &mut self.found {
            slip.model.place(registry)?;
            for judged in [correct, slipped] {
                judged.models.iter_mut().try_for_each(|m| m.model.place(registry))?;
            }
            left_out.iter_mut().try_for_each(|l| l.model.place(registry))?;
        }
        Ok(())
    }
}

/// Runs case `case` of campaign `seed` with a slip of `size`: the verdict
/// with the models as they are, then with the slip, re-running only the
/// runs that fly the slipped model (the others are the same runs). A panic
/// is recorded as [`Found::Crashed`] (the default hook has printed it), so
/// that one defect does not cost a shard its other cases.
pub fn run_case(seed: u64, case: &Case, size: f64, registry: &Arc<Registry>) -> Record {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| judge_case(seed, case, size, registry)))
        .unwrap_or_else(|payload| {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Record { case: case.clone(), found: Found::Crashed(message) }
        })
}

fn judge_case(seed: u64, case: &Case, size: f64, registry: &Arc<Registry>) -> Record {
    let refused = case.refusals(seed, registry);
    let fleet = Arc::new(registry.leaving_out(&refused.iter().map(|(m, _)| *m).collect::<Vec<_>>()));
    if fleet.engines().is_empty() {
        let why = refused.into_iter().map(|(_, why)| why).collect::<Vec<_>>().join("; ");
        return Record { case: case.clone(), found: Found::Refused(why) };
    }
    let scenario = match case.scenario(seed, &fleet) {
        Ok(s) => s,
        Err(e) => return Record { case: case.clone(), found: Found::Invalid(e) },
    };
    let mut flights = Flights::fly(&scenario, &verdict_runs(scenario.registry()), &|_, _| {});
    let correct = flights.refined_verdict(&scenario, MAX_LEVELS, &|_, _| {});
    if let Some(e) = flights.engine_fault() {
        return Record { case: case.clone(), found: Found::EngineFailed(e.to_string()) };
    }
    let correct = Judged::of(&correct);
    let slip = case.slip(&scenario, size);
    let slipped = match slip.apply(&scenario) {
        Ok(s) => s,
        Err(e) => return Record { case: case.clone(), found: Found::Invalid(e.to_string()) },
    };
    // The slipped copy may ask what the engine cannot fly (a slipped
    // inertia past the triangle inequality, for an engine of physical
    // vehicles only).
    if let Some(why) = slipped.refusal(slip.model) {
        return Record { case: case.clone(), found: Found::Refused(why) };
    }
    let mut slipped_flights = flights.slipped(&slipped, slip.model);
    let slipped_verdict = slipped_flights.refined_verdict(&slipped, MAX_LEVELS, &|_, _| {});
    if let Some(e) = slipped_flights.engine_fault() {
        return Record { case: case.clone(), found: Found::EngineFailed(e.to_string()) };
    }
    let slipped_verdict = Judged::of(&slipped_verdict);
    Record {
        case: case.clone(),
        found: Found::Judged {
            slip: SlipRecord { model: slip.model, path: slip.path, factor: slip.factor },
            correct: Box::new(correct),
            slipped: Box::new(slipped_verdict),
            left_out: refused.into_iter().map(|(model, why)| LeftOut { model, why }).collect(),
        },
    }
}

/// The exact (Clopper-Pearson) two-sided confidence interval of a binomial
/// proportion: `k` events in `n` trials, at `confidence` (0.95): the `p`
/// at which `P(X >= k) = alpha / 2` and the one at which
/// `P(X <= k) = alpha / 2`, found by bisection on the binomial tails
/// (summed in logarithms; exact to the bisection's 1e-12). `(0, 1)` for
/// `n = 0`.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let tail = (1.0 - confidence) / 2.0;
    // P(X <= k) for X ~ Binomial(n, p).
    let cdf = |k: u64, p: f64| -> f64 {
        if p <= 0.0 {
            return 1.0;
        }
        if p >= 1.0 {
            return if k >= n { 1.0 } else { 0.0 };
        }
        let (lp, lq) = (p.ln(), (1.0 - p).ln());
        let mut log_choose = 0.0; // ln C(n, 0)
        let mut sum = 0.0;
        for i in 0..=k.min(n) {
            if i > 0 {
                log_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
            }
            sum += (log_choose + i as f64 * lp + (n - i) as f64 * lq).exp();
        }
        sum.min(1.0)
    };
    // The p in (0, 1) where `f`, monotone in p, crosses `target`.
    let bisect = |f: &dyn Fn(f64) -> f64, increasing: bool| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        while hi - lo > 1e-12 {
            let mid = 0.5 * (lo + hi);
            if (f(mid) < tail) == increasing {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    // Lower: P(X >= k) = 1 - P(X <= k - 1) grows with p.
    let lower = if k == 0 { 0.0 } else { bisect(&|p| 1.0 - cdf(k - 1, p), true) };
    // Upper: P(X <= k) falls with p.
    let upper = if k >= n { 1.0 } else { bisect(&|p| cdf(k, p), false) };
    (lower, upper)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bisection's resolution and the tails' rounding.
    const BOUND_TOLERANCE: f64 = 1e-9;
    /// Half the last printed digit of a seven-digit reference value.
    const PRINTED: f64 = 1e-6;

    #[test]
    fn clopper_pearson_meets_its_closed_forms_and_a_published_value() {
        // k = 0: upper = 1 - (alpha/2)^(1/n); k = n: lower = (alpha/2)^(1/n).
        for n in [1u64, 10, 300, 1000] {
            let (lo, hi) = clopper_pearson(0, n, 0.95);
            assert_eq!(lo, 0.0);
            assert!((hi - (1.0 - 0.025f64.powf(1.0 / n as f64))).abs() < BOUND_TOLERANCE, "{n}: {hi}");
            let (lo, hi) = clopper_pearson(n, n, 0.95);
            assert_eq!(hi, 1.0);
            assert!((lo - 0.025f64.powf(1.0 / n as f64)).abs() < BOUND_TOLERANCE, "{n}: {lo}");
        }
        // 5 of 20 at 95 %, as R's binom.test prints it (seven digits).
        let (lo, hi) = clopper_pearson(5, 20, 0.95);
        assert!((lo - 0.086_571_5).abs() < PRINTED && (hi - 0.491_045_9).abs() < PRINTED, "{lo} {hi}");
    }

    use quadcog_multibody::{Assembly, MultibodyOptions, Rapier};
    use quadcog_registry::{EngineDef, Flight, Model, SectionContext};

    /// The compound assembly, refusing payload events: what an outside
    /// engine without them is to a campaign.
    struct Eventless;

    impl Model for Eventless {
        type Settings = MultibodyOptions;
        fn name(&self) -> &'static str {
            "eventless"
        }
        fn engine(&self) -> Option<EngineDef<MultibodyOptions>> {
            Rapier(Assembly::Compound).engine()
        }
        fn default_settings(&self) -> MultibodyOptions {
            Rapier(Assembly::Compound).default_settings()
        }
        fn parse_settings(
            &self,
            section: &toml::Value,
            cx: &SectionContext<'_>,
        ) -> Result<MultibodyOptions, quadcog_input::FieldError> {
            Rapier(Assembly::Compound).parse_settings(section, cx)
        }
        fn refusal(&self, _: &MultibodyOptions, flight: &Flight<'_>) -> Option<String> {
            flight.events.then(|| "eventless cannot fly payload events".to_owned())
        }
        fn build(
            &self,
            vehicle: &Vehicle,
            settings: &MultibodyOptions,
            refinement: std::num::NonZeroU32,
        ) -> Box<dyn quadcog_vehicle::VehiclePlant + Send> {
            Rapier(Assembly::Compound).build(vehicle, settings, refinement)
        }
    }

    /// A model that cannot fly a case is never its slip's model, and is
    /// where it can; the drawn numbers are the same whatever the models.
    #[test]
    fn the_slip_is_drawn_among_the_models_that_fly_the_case() {
        let builtin = Arc::new(quadcog_models::builtin());
        let mut r = quadcog_models::builtin();
        let eventless = r.register(Eventless).unwrap();
        let r = Arc::new(r);
        let mut slipped_where_it_flies = 0;
        for id in 0..60 {
            let case = draw(3, id, &r);
            let refusals = case.refusals(3, &r);
            if case.event.is_some() {
                assert_eq!(refusals.len(), 1, "case {id}: {refusals:?}");
                assert_ne!(case.slip_model, eventless, "case {id} has an event");
            } else {
                assert!(refusals.is_empty(), "case {id}: {refusals:?}");
                slipped_where_it_flies += usize::from(case.slip_model == eventless);
            }
            let b = draw(3, id, &builtin);
            assert_eq!(Case { slip_model: b.slip_model, slip_number: b.slip_number, ..case }, b, "case {id}");
        }
        assert!(slipped_where_it_flies > 0, "the model is drawn where it can fly");
    }

    #[test]
    fn a_case_is_drawn_alone_the_same_and_unlike_its_neighbours() {
        let r = Arc::new(quadcog_models::builtin());
        assert_eq!(draw(7, 12, &r), draw(7, 12, &r));
        assert_ne!(draw(7, 12, &r), Case { id: 12, ..draw(7, 13, &r) });
        assert_ne!(draw(7, 12, &r), Case { id: 12, ..draw(8, 12, &r) });
        // Every drawn case of each envelope is a valid scenario whose file
        // form parses back to the same numbers, and each of its visible
        // numbers names a number of its vehicle.
        for envelope in Envelope::ALL {
            for id in 0..40 {
                let case = draw_in(envelope, 3, id, &r);
                let s = case.scenario(3, &r).unwrap_or_else(|e| panic!("{envelope:?} case {id}: {e}"));
                assert_eq!(s.ts(), case.ts);
                let numbers = visible_numbers_in(envelope, &s);
                assert!(!numbers.is_empty());
                for n in 0..numbers.len() {
                    let slip = Case { slip_number: n, ..case.clone() }.slip(&s, DEFAULT_SLIP);
                    slip.apply(&s).unwrap_or_else(|e| panic!("{envelope:?} case {id}: {}: {e}", slip.path));
                }
            }
        }
        // The paper's envelope is the default: its cases are `draw`'s.
        assert_eq!(draw_in(Envelope::Paper, 7, 12, &r), draw(7, 12, &r));
        assert_ne!(draw_in(Envelope::Crazyflie, 7, 12, &r), draw(7, 12, &r));
    }
}
