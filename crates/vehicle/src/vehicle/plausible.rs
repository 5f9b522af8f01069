/// Plausible motor time constants, s, `[lo, hi)`: an electric motor with its
/// propeller answers in a millisecond (a tiny rotor) to a few hundred
/// milliseconds (a large, heavy one); outside, a file must say why.
pub const PLAUSIBLE_MOTOR_TIME_CONSTANT: (f64, f64) = (1e-3, 1.0);

/// Plausible air densities, kg/m^3, `[lo, hi]`: from the air at 9 km
/// (0.47 at Everest's summit) to cold air at sea level (1.45 at -30 C);
/// outside, a file must say why.
pub const PLAUSIBLE_AIR_DENSITY: (f64, f64) = (0.4, 1.6);

/// Plausible arm lengths (the mean distance of the propeller joints from
/// the z axis of {B}), m, `[lo, hi]`: from a nano quadrotor's 1 cm (the
/// Crazyflie's is 4 cm) to 5 m, past the largest heavy-lift multirotors
/// (about 2 m); outside, a file must say why.
pub const PLAUSIBLE_ARM_LENGTH: (f64, f64) = (0.01, 5.0);

/// Most plausible thrust-to-weight ratio at full voltage (the four rotors'
/// `a v_max + b` against the vehicle's weight without payload): racing
/// quadrotors reach about 15, the paper's vehicle and the Crazyflie about
/// 2. Past 100 a file must say why (a `v_max` of 1e308 V flew).
pub const PLAUSIBLE_THRUST_TO_WEIGHT: f64 = 100.0;

/// The `[implausible]` key that acknowledges a thrust-to-weight ratio past
/// [`PLAUSIBLE_THRUST_TO_WEIGHT`]: the actuator's numbers make it.
pub const THRUST_TO_WEIGHT_FIELD: &str = "actuator";

/// The `[implausible]` key that acknowledges an arm length outside
/// [`PLAUSIBLE_ARM_LENGTH`]: the rotors' joints make it.
pub const ARM_LENGTH_FIELD: &str = "rotor.joint";

/// Every part (and a scenario's payload) sits within this many arm lengths
/// of O on a vehicle of this kind; farther is refused unless the file says
/// why.
pub const PLAUSIBLE_REACH_ARM_LENGTHS: f64 = 3.0;
