/// The payload sits within this many arm lengths of O.
pub const REACH_ARM_LENGTHS: f64 = quadcog_vehicle::PLAUSIBLE_REACH_ARM_LENGTHS;
/// Shortest controller period, s (10 kHz: faster than any autopilot
/// loop, and the run's cost grows with it).
pub const MIN_TS: f64 = 1e-4;
/// Longest controller period, s (10 Hz: slower cannot hold attitude).
pub const MAX_TS: f64 = 0.1;
/// Strongest wind, m/s, steady and gusts summed: a strong gale
/// (Beaufort 10 is 24.5 to 28.4 m/s); no vehicle of this kind flies
/// in more.
pub const MAX_WIND: f64 = 30.0;
/// Largest altitude step, m: far above any flight of this kind (120 m
/// is the usual legal ceiling for small drones); the shipped and drawn
/// steps are at most 2 m.
pub const MAX_ALTITUDE_STEP: f64 = 1000.0;
/// Largest attitude step or doublet, rad: one full turn (the flips of
/// fixtures/tumbling command 3.5 rad, through pi); an angle beyond is
/// the same attitude commanded as a spin.
pub const MAX_ATTITUDE_STEP: f64 = std::f64::consts::TAU;
/// The controller's nominal mass (`[controller] nominal_mass` in kg)
/// within this factor of the vehicle's true mass with its payload, both
/// ways: a mass the controller is told wrongly on purpose is a study
/// (`nominal_mass = "nominal"` leaves the payload out); 5000 kg for a
/// 1.8 kg vehicle is a typo.
pub const NOMINAL_MASS_FACTOR: f64 = 10.0;
/// The fields of the scenario itself these bounds apply to; each
/// model's own bounded fields (and their bounds) are the model's
/// ([`fields`]).
pub const SCENARIO_FIELDS: [&str; 19] = [
    "ts",
    "wind",
    "events",
    "reference",
    "controller.nominal_mass",
    "payload.mass",
    "payload.position",
    "gains.altitude.kp",
    "gains.altitude.ki",
    "gains.altitude.kd",
    "gains.roll.kp",
    "gains.roll.ki",
    "gains.roll.kd",
    "gains.pitch.kp",
    "gains.pitch.ki",
    "gains.pitch.kd",
    "gains.yaw.kp",
    "gains.yaw.ki",
    "gains.yaw.kd",
];

/// Every field the bounds apply to (what `[implausible]` may name):
/// the scenario's, then `integration.<model>.<field>` for each model of
/// `registry` ([`quadcog_registry::Model::bounded_fields`]).
pub fn fields(registry: &quadcog_registry::Registry) -> Vec<String> {
    SCENARIO_FIELDS.iter().map(|f| (*f).to_owned()).chain(registry.bounded_fields()).collect()
}
