//! The lockstep protocol, version [`PROTOCOL_VERSION`] (docs/engines.md):
//! one JSON line each way, then binary frames of little-endian f64.
//!
//! - quadcog writes the **hello**: `{"protocol", "engine", "vehicle"
//!   (`engine_view`), "files" (the vehicle as `quadcog export` writes it:
//!   `mjcf`, `urdf` when the vehicle is physical, `inspect`), "dt" (the
//!   engine step of this run, s), "refinement", "needs" (the features this
//!   flight uses), "fault" (null, or the fault the adapter is asked to
//!   make on purpose)}`.
//! - the engine answers with its **welcome**: `{"protocol", "engine",
//!   "version", "order", "features"}`.
//! - then quadcog sends frames and the engine answers each with a state
//!   frame of [`STATE_LEN`] f64: `p_GO_G` (3), `q_GB` (w, i, j, k), `v_GO_B`
//!   (3), `w_GB_B` (3), the four acting thrusts `F_i`, N.
//!   - reset, [`RESET`] and the state of O (13 f64): the engine takes the
//!     state; its motors start at the next advance's voltages.
//!   - advance, [`ADVANCE`], the period `Ts`, the four voltages and the
//!     wind `w_G` (3): 9 f64. The engine advances `Ts` in steps of `dt`
//!     under the voltages and wind held constant.
//!   - carry, [`CARRY`], the vehicle's new mass, `p_OC_B`, `I_C_B` (xx, yy,
//!     zz, xy, xz, yz) and the state of O after the change: 24 f64, sent
//!     at a payload's grasp or release to an engine that supports payload
//!     events. The engine takes the mass properties and the state; its
//!     motors' states carry on.
//! - at the end of a run, quadcog either closes the engine's standard
//!   input (the engine exits) or, to an engine whose welcome named
//!   protocol [`MANY_RUNS`] or later, sends the next frame, [`NEXT`] (1
//!   f64), then the next run's hello line: the engine answers with its
//!   welcome for that run, in the same process.
//!
//! quadcog's hello names [`PROTOCOL_VERSION`]; an engine welcomes with the
//! protocol it speaks, [`OLDEST_PROTOCOL`] to [`PROTOCOL_VERSION`]: one of
//! protocol 1 flies one run per process, as before the next frame was.

use quadcog_vehicle::Vehicle;
use serde::{Deserialize, Serialize};

/// The protocol's version: the newest quadcog speaks, which its hello
/// names.
pub const PROTOCOL_VERSION: u32 = 2;

/// The oldest protocol quadcog still speaks: an engine whose welcome
/// names one outside [`OLDEST_PROTOCOL`]..=[`PROTOCOL_VERSION`] is refused.
pub const OLDEST_PROTOCOL: u32 = 1;

/// The first protocol whose engines serve many runs in one process (the
/// next frame).
pub const MANY_RUNS: u32 = 2;

/// The tag of a reset frame.
pub const RESET: f64 = 1.0;
/// The tag of an advance frame.
pub const ADVANCE: f64 = 2.0;
/// The tag of a carry frame: the vehicle's mass properties change in
/// flight (a payload grasped or released), sent only to an engine that
/// supports payload events.
pub const CARRY: f64 = 3.0;
/// The tag of the next frame: the run is over, the next run's hello line
/// follows (protocol [`MANY_RUNS`]).
pub const NEXT: f64 = 4.0;
/// f64 in a reset frame: the tag and the state of O.
pub const RESET_LEN: usize = 14;
/// f64 in a carry frame: the tag, the mass, `p_OC_B` (3), `I_C_B` (xx,
/// yy, zz, xy, xz, yz) and the state of O after the change (13).
pub const CARRY_LEN: usize = 24;
/// f64 in an advance frame: the tag, `Ts`, four voltages, the wind.
pub const ADVANCE_LEN: usize = 9;
/// f64 in the engine's answer: the state of O and four acting thrusts.
pub const STATE_LEN: usize = 17;

/// The longest hello or welcome line, bytes.
pub const MAX_LINE: usize = 1 << 20;

/// What a flight may ask of an engine beyond a rigid body under four
/// thrusts and reaction torques.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Feature {
    /// First-order motor lag (docs/model.md section 8).
    MotorLag,
    /// Rotor drag at the propeller joints.
    RotorDrag,
    /// Body drag at the centre of pressure.
    BodyDrag,
    /// Wind (the air's velocity in {G}).
    Wind,
    /// A payload grasped or released in flight.
    PayloadEvents,
    /// A vehicle whose composite or a part breaks the triangle inequality
    /// (the paper's).
    NonPhysicalInertia,
}

impl Feature {
    /// In words, with its name.
    pub fn describe(self) -> &'static str {
        match self {
            Feature::MotorLag => "motor lag (motor_lag)",
            Feature::RotorDrag => "rotor drag (rotor_drag)",
            Feature::BodyDrag => "body drag (body_drag)",
            Feature::Wind => "wind (wind)",
            Feature::PayloadEvents => "payload events (payload_events)",
            Feature::NonPhysicalInertia => {
                "an inertia that breaks the triangle inequality (non_physical_inertia)"
            }
        }
    }
}

/// The vehicle as an engine needs it, in the project's names and SI
/// units, everything in {B}: its mass, the CoG C from O, the inertia about
/// C and about O, the actuator (`F = a V + b` along +z of {B} at each
/// propeller joint, `M = c V + d` about +z times the rotor's reaction
/// sign), each rotor's joint, the motor time constant (null: none), the
/// air's loads (null: none), and `inspect`'s report (every part).
pub fn engine_view(vehicle: &Vehicle) -> serde_json::Value {
    view(vehicle, &quadcog_interop::inspect(vehicle))
}

/// [`engine_view`] with the vehicle's inspection made already.
pub(crate) fn view(vehicle: &Vehicle, inspection: &quadcog_interop::Inspection) -> serde_json::Value {
    let mp = vehicle.mass_properties();
    let act = vehicle.actuator();
    let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    let m3 = |m: &nalgebra::Matrix3<f64>| [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]);
    let rotors: Vec<serde_json::Value> = vehicle
        .rotors()
        .iter()
        .map(|r| serde_json::json!({"index": r.index, "p_OJ_B": v3(&r.p_OJ_B), "reaction_sign": r.reaction_sign}))
        .collect();
    let aero = vehicle.aero().map(|a| {
        serde_json::json!({
            "rotor_drag": a.rotor_drag,
            "drag_area": v3(&a.drag_area),
            "p_OCp_B": v3(&a.p_OCp_B),
            "air_density": a.air_density,
        })
    });
    serde_json::json!({
        "name": vehicle.name(),
        "mass": mp.mass,
        "p_OC_B": v3(&mp.p_OC_B),
        "I_C_B": m3(&mp.I_C_B),
        "I_O_B": m3(&mp.I_O_B),
        "actuator": {"a": act.a, "b": act.b, "c": act.c, "d": act.d, "v_min": act.v_min, "v_max": act.v_max},
        "rotors": rotors,
        "motor_time_constant": vehicle.motor_time_constant(),
        "aero": aero,
        "gravity": quadcog_plant::STANDARD_GRAVITY,
        "inspect": inspection,
    })
}

/// The engine's welcome.
#[derive(Debug, Clone, Deserialize)]
pub(crate) struct Welcome {
    pub protocol: u32,
    pub engine: String,
    pub version: String,
    pub order: f64,
    pub features: Vec<Feature>,
}

/// Little-endian bytes of a frame of quadcog's (`values`, at most
/// [`CARRY_LEN`] of them), on the stack: the first `8 values.len()` bytes.
pub(crate) fn frame(values: &[f64]) -> [u8; CARRY_LEN * 8] {
    debug_assert!(values.len() <= CARRY_LEN, "a frame of quadcog is at most a carry");
    let mut out = [0u8; CARRY_LEN * 8];
    for (chunk, x) in out.chunks_exact_mut(8).zip(values) {
        chunk.copy_from_slice(&x.to_le_bytes());
    }
    out
}

/// The controller role's version (docs/controllers.md): an outside
/// controller's process is told `"role": "controller"` and this number in
/// its hello, and must welcome with both.
pub const CONTROLLER_PROTOCOL: u32 = 1;

/// The tag of a tick frame to a controller: it answers with its demand.
pub const TICK: f64 = 1.0;
/// The tag of a mass frame to a controller: it compensates the mass from
/// now on (a payload grasped or released); no answer.
pub const MASS: f64 = 2.0;
/// The tag of a reset frame to a controller: its state cleared; no answer.
pub const CLEAR: f64 = 3.0;

/// f64 in a tick frame: the tag and the tick `k`; the measurement (`z`,
/// `z_dot`, `phi`, `theta`, `psi`, their rates, `cos(phi) cos(theta)`,
/// then the state of O: `p_GO_G` (3), `q_GB` (w, i, j, k), `v_GO_B` (3),
/// `w_GB_B` (3)); the reference (`z`, `phi`, `theta`, `psi`, `x`, `y`,
/// `v_G` (3), `a_G` (3)); whether a pilot is followed (1 or 0) and the
/// pilot's sensed `phi`, `theta`, `psi`; whether the reference is an
/// attitude (1 or 0: a flip's turn) and that attitude: `q_GBd` (w, i, j,
/// k), `W_d` (3), `dW_d/dt` (3), the thrust as a fraction of the nominal
/// weight.
pub const TICK_LEN: usize = 52;
/// f64 in a mass frame: the tag and the mass, kg.
pub const MASS_LEN: usize = 2;
/// f64 in a controller's answer: the demand, thrust along +z of {B} (N)
/// and the moments about O in {B} (N m).
pub const DEMAND_LEN: usize = 4;
