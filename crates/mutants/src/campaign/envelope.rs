use super::*;

/// Table V's gains `[kp, ki, kd]` for altitude, roll, pitch, yaw.
const TABLE_V: [[f64; 3]; 4] = [[3.0, 0.45, 0.6], [0.5, 0.075, 0.1], [0.5, 0.075, 0.1], [5.0, 0.75, 1.0]];

/// The axes' names in a scenario's `[gains]`.
pub const GAIN_AXES: [&str; 4] = ["altitude", "roll", "pitch", "yaw"];

/// The Crazyflie 2.x (+) as shipped (imported from its URDF): the vehicle
/// of the Crazyflie envelope.
pub const CRAZYFLIE_VEHICLE_TOML: &str = include_str!("../../../../fixtures/vehicles/crazyflie2-plus.toml");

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
    pub(super) fn ranges(self) -> &'static Ranges {
        match self {
            Envelope::Paper => &PAPER,
            Envelope::Crazyflie => &CRAZYFLIE,
        }
    }
}

/// The numbers an envelope draws from: each a half-open range `lo..hi`
/// (or a half-width `+-w`), in SI units.
pub(super) struct Ranges {
    /// The vehicle's file, its actuator at `b = 0.0`, `d = 0.0` and the
    /// voltage limit `v_max_line`.
    pub(super) vehicle: &'static str,
    pub(super) v_max_line: &'static str,
    pub(super) payload_mass: (f64, f64),
    /// x and y of the payload within +-this of O; z within `payload_z`.
    pub(super) payload_xy: f64,
    pub(super) payload_z: (f64, f64),
    /// The payload a grasp takes aboard (when none is aboard at the start).
    pub(super) grasped: (f64, [f64; 3]),
    /// The gains drawn around: `[kp, ki, kd]` of altitude, roll, pitch, yaw.
    pub(super) gains: [[f64; 3]; 4],
    pub(super) step: (f64, f64),
    pub(super) b: (f64, f64),
    pub(super) d: (f64, f64),
    pub(super) v_max: (f64, f64),
    pub(super) tau: (f64, f64),
    pub(super) rotor_drag: (f64, f64),
    pub(super) drag_area: (f64, f64),
    pub(super) centre_of_pressure: f64,
    pub(super) wind: f64,
    pub(super) gust: f64,
    /// Under these a steady wind component, a drag area and a rotor drag
    /// make drags whose 1e-4 slip the short case's bands cannot show
    /// ([`VISIBLE_WIND`]).
    pub(super) visible_wind: f64,
    pub(super) visible_area: f64,
    pub(super) visible_rotor_drag: f64,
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
