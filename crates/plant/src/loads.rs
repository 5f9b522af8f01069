//! Per-motor loads applied at the propeller joints.

/// Number of motors of the vehicle (front = 1, right = 2, rear = 3, left = 4).
pub const MOTOR_COUNT: usize = 4;

/// The applied actuator outputs for one controller interval.
///
/// Index `i` holds motor `i + 1`. Thrust acts along +z of {B} at the
/// propeller joint of the motor; the reaction torque acts about +z of {B}
/// with the sign the vehicle description gives that motor (docs/model.md
/// section 3: `-, +, -, +` for motors 1..4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorLoads {
    /// Thrust magnitude `F_i` of each motor, N.
    pub thrust: [f64; MOTOR_COUNT],
    /// Reaction torque magnitude `M_i` of each motor, N m.
    pub reaction: [f64; MOTOR_COUNT],
}

impl MotorLoads {
    /// True when every thrust and reaction torque is finite.
    pub fn is_finite(&self) -> bool {
        self.thrust.iter().chain(self.reaction.iter()).all(|x| x.is_finite())
    }
}
