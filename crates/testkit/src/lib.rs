//! What the quadcog tests share, so that a strategy or a standard payload
//! is written once: the payloads of docs/model.md section 5 and the proptest
//! strategies for payloads, states of O and rotor loads. A dev-dependency
//! only (`publish = false`).
//!
//! ```
//! use proptest::prelude::*;
//! use quadcog_testkit::{lateral_payload, payload};
//!
//! assert_eq!(lateral_payload().mass(), 0.2);
//! proptest!(|(p in payload())| { prop_assert!(p.mass() > 0.0); });
//! ```

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use quadcog_plant::{BodyState, MotorLoads};
use quadcog_vehicle::{InertiaTensorSpec, PartSpec, Payload, Vehicle};

/// Where the paper hangs its payload: `l_o = (0.02, 0, -0.15)` m in {B}
/// (docs/model.md section 5).
pub const PAPER_PAYLOAD_POSITION: [f64; 3] = [0.02, 0.0, -0.15];
/// The lateral scenario's payload position, `(0.02, 0.03, -0.15)` m in {B}:
/// every term of the equations acts (docs/model.md section 5).
pub const LATERAL_PAYLOAD_POSITION: [f64; 3] = [0.02, 0.03, -0.15];

/// The paper's payload of `mass` kg at [`PAPER_PAYLOAD_POSITION`].
pub fn paper_payload(mass: f64) -> Payload {
    Payload::new(mass, Vector3::from(PAPER_PAYLOAD_POSITION)).expect("a positive mass at a finite position")
}

/// The lateral scenario's 0.2 kg payload at [`LATERAL_PAYLOAD_POSITION`].
pub fn lateral_payload() -> Payload {
    Payload::new(0.2, Vector3::from(LATERAL_PAYLOAD_POSITION)).expect("a positive mass at a finite position")
}

/// The paper vehicle written the way a URDF import writes a vehicle, with
/// every schema feature a part can use: the motors and propellers are
/// ordinary parts (the rotors carry no bodies), the propellers of rotors 2
/// and 4 are turned (`orientation`), and a battery known only by a full
/// inertia tensor with products of inertia hangs under O, turned as well.
/// A different vehicle from the paper's (the turns change the inertia),
/// physical in every part but the centre.
pub fn turned_vehicle() -> Vehicle {
    let mut spec = Vehicle::paper().spec().clone();
    for rotor in &mut spec.rotors {
        let (mut motor, mut propeller) = (
            rotor.motor.take().expect("the paper rotor has a motor"),
            rotor.propeller.take().expect("and a propeller"),
        );
        if rotor.index % 2 == 0 {
            propeller.orientation = Some(TURN_RPY);
            motor.orientation = Some([0.0, 0.0, 0.4]);
        }
        spec.parts.extend([motor, propeller]);
    }
    spec.parts.push(PartSpec {
        name: "battery".into(),
        mass: 0.15,
        position: [0.01, -0.02, -0.03],
        shape: None,
        inertia: None,
        inertia_tensor: Some(BATTERY_INERTIA),
        orientation: Some([0.5, -0.4, 0.3]),
        non_physical_inertia: None,
    });
    spec.name = "paper-turned".into();
    Vehicle::from_spec(&spec, std::path::Path::new("<turned vehicle>")).expect("the turned vehicle is valid")
}

/// Every shipped vehicle file (`fixtures/vehicles/*.toml`), then the
/// paper vehicle with the standard 0.2 kg and lateral payloads aboard,
/// then [`turned_vehicle`]: the vehicles a check over "every vehicle"
/// runs on.
pub fn shipped_and_varied_vehicles() -> Vec<Vehicle> {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/vehicles"));
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .expect("the shipped vehicles")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut out: Vec<Vehicle> =
        files.iter().map(|f| Vehicle::load(f).expect("a shipped vehicle is valid")).collect();
    let paper = Vehicle::paper();
    out.push(paper.with_payload(&paper_payload(0.2)));
    out.push(paper.with_payload(&lateral_payload()));
    out.push(turned_vehicle());
    out
}

/// The rotor links of `fixtures/urdf/crazyflie2-plus.urdf` in motor
/// order, as `quadcog import --rotors` takes them.
pub const CRAZYFLIE_URDF_ROTORS: &str = "prop_front,prop_right,prop_rear,prop_left";

/// The arguments of `quadcog import` for a URDF edited from the shipped
/// Crazyflie's: its vehicle file `like` for what a URDF does not say, its
/// [`CRAZYFLIE_URDF_ROTORS`], the vehicle written to `out`.
pub fn crazyflie_import_args<'a>(urdf: &'a str, like: &'a str, out: &'a str) -> [&'a str; 8] {
    ["import", urdf, "--like", like, "--rotors", CRAZYFLIE_URDF_ROTORS, "--out", out]
}

/// The turn of [`turned_vehicle`]'s even propellers (roll, pitch, yaw), rad.
pub const TURN_RPY: [f64; 3] = [0.1, 0.2, 0.3];

/// [`turned_vehicle`]'s battery inertia about its centre in its own frame,
/// kg m^2: principal moments about 2e-4 to 4e-4, products a tenth of that.
pub const BATTERY_INERTIA: InertiaTensorSpec =
    InertiaTensorSpec { ixx: 2e-4, iyy: 3e-4, izz: 4e-4, ixy: 1e-5, ixz: -2e-5, iyz: 3e-5 };

prop_compose! {
    /// A payload of 0.01-0.8 kg anywhere in a box around the centre body
    /// (x, y within 0.2 m, z from 0.25 m below O to 0.1 m above).
    pub fn payload()(mass in 0.01f64..0.8, x in -0.2f64..0.2, y in -0.2f64..0.2, z in -0.25f64..0.1) -> Payload {
        Payload::new(mass, Vector3::new(x, y, z)).expect("a positive mass at a finite position")
    }
}

prop_compose! {
    /// A state of O within 5 m of the origin, tilted up to 1.2 rad about
    /// each Z-Y-X axis, moving up to 3 m/s per axis and turning up to
    /// `max_w` rad/s per axis.
    pub fn state(max_w: f64)(
        p in prop::array::uniform3(-5.0f64..5.0),
        rpy in prop::array::uniform3(-1.2f64..1.2),
        v in prop::array::uniform3(-3.0f64..3.0),
        w in prop::array::uniform3(-max_w..max_w),
    ) -> BodyState {
        BodyState {
            p_GO_G: Vector3::from(p),
            q_GB: UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            v_GO_B: Vector3::from(v),
            w_GB_B: Vector3::from(w),
        }
    }
}

prop_compose! {
    /// Rotor loads within the paper actuator's range: thrusts up to
    /// `0.8 N/V x 11.1 V` and reaction torques `0.016 N m/V` times a voltage
    /// up to 11.1 V.
    pub fn loads()(thrust in prop::array::uniform4(0.0f64..8.88), volts in prop::array::uniform4(0.0f64..11.1)) -> MotorLoads {
        MotorLoads { thrust, reaction: volts.map(|v| 0.016 * v) }
    }
}

/// Byte ranges of the numbers in `text` (a digit run with its sign, point
/// and exponent, not part of a name): where the fuzz suites put a hostile
/// value in place of a number.
pub fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            out.push((start, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}
