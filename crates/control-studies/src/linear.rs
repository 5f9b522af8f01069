//! The closed loop linearised about hover trim: eigenvalues of the
//! one-tick map, the small-signal view of the stability envelope.
//!
//! The state of the map is the vehicle's (altitude and its rate, Z-Y-X
//! angles, body rates) and the controller's four integrators, at constant
//! references (z = 1 m, level, yaw 0). Horizontal position and velocity are
//! left out: at a level hover nothing depends on them (they are pure
//! integrators of the tilt, eigenvalues exactly 1). The Jacobian is taken
//! by central differences of one controller tick (controller, zero-order
//! hold, RK4) around the trim; the loop is locally stable when every
//! eigenvalue lies inside the unit circle.

use nalgebra::{SMatrix, SVector, Vector3};
use quadcog_controller::{Integrators, MixerKind, Reference};
use quadcog_equations::EquationModel;
use quadcog_plant::{BodyState, EulerAngles, Plant};

use quadcog_harness::tick;
use quadcog_scenario::Scenario;

/// Number of states of the linearised map.
pub const STATES: usize = 12;
type State = SVector<f64, STATES>;

/// Central-difference step for each state (m, m/s, rad, rad/s, integrals):
/// the truncation error of a central difference is ~eps^2 |f'''| and the
/// rounding ~1e-16 / eps: 1e-6 balances both far below the 1e-3 margin the
/// stability verdicts need.
const PERTURBATION: f64 = 1e-6;

/// The hover trim of a payload and the one-tick closed-loop map about it.
pub struct Linearisation {
    /// Largest eigenvalue modulus of the one-tick map.
    pub spectral_radius: f64,
    /// Every eigenvalue (re, im).
    pub eigenvalues: Vec<(f64, f64)>,
    /// Whether a trim exists within the voltage limits.
    pub trim_within_limits: bool,
}

/// Why `scenario` cannot be linearised here, if it cannot: its controller
/// is not the PID, whose integrators this map holds.
pub fn linearisable(scenario: &Scenario) -> Option<String> {
    (scenario.law().name() != quadcog_controller::PID_NAME).then(|| {
        format!(
            "the linearisation holds the PID's integrators; scenario {} flies the controller {:?}",
            scenario.name(),
            scenario.law().name()
        )
    })
}

fn pack(s: &BodyState, i: &Integrators) -> State {
    let e = s.euler();
    let z_dot = s.v_GO_G().z;
    State::from_column_slice(&[
        s.p_GO_G.z, z_dot, e.phi, e.theta, e.psi, s.w_GB_B.x, s.w_GB_B.y, s.w_GB_B.z, i.z, i.phi, i.theta,
        i.psi,
    ])
}

fn unpack(x: &State) -> (BodyState, Integrators) {
    let euler = EulerAngles { phi: x[2], theta: x[3], psi: x[4] };
    let q = quadcog_plant::rotation_from_euler(&euler);
    // Vertical velocity in {G}, no horizontal velocity.
    let v_GO_B = q.inverse() * Vector3::new(0.0, 0.0, x[1]);
    let state = BodyState {
        p_GO_G: Vector3::new(0.0, 0.0, x[0]),
        q_GB: q,
        v_GO_B,
        w_GB_B: Vector3::new(x[5], x[6], x[7]),
    };
    (state, Integrators { z: x[8], phi: x[9], theta: x[10], psi: x[11] })
}

/// Linearises `scenario`'s closed loop (its vehicle and payload, gains,
/// period) about hover at z = 1 m. The state is that of O and the
/// integrators: a vehicle whose motors lag (`[motor]`) is linearised
/// without its lag (`quadcog linearise` refuses one). A vehicle with drag
/// (`[aero]`) is linearised with it, in still air: the rotor drag adds its
/// linear damping of the in-plane velocities, and the body drag, quadratic
/// in the airspeed, has no linear part at hover. The scenario's wind is
/// not in it (`quadcog linearise` refuses a windy scenario).
///
/// The law is the PID's (its integrators are the controller's state and
/// the trim's): `quadcog linearise` refuses a scenario of another kind
/// ([`linearisable`]).
pub fn linearise(scenario: &Scenario) -> Linearisation {
    let model = EquationModel::new(
        scenario.vehicle(),
        // The equation model's settings, or its defaults in a registry
        // without it.
        scenario.settings_as(&quadcog_equations::Equations).unwrap_or_default(),
    );
    let actuator = scenario.vehicle().actuator();
    let trim = model.hover_trim(actuator).expect("four rotors balance any CoG");
    let volts_ok = trim.thrust.iter().all(|f| {
        let v = (f - actuator.b) / actuator.a;
        v >= actuator.v_min && v <= actuator.v_max
    });
    let c = scenario.controller();
    let g = c.gains();
    let l = c.arm_length();
    let f = trim.thrust;
    // The moments about O the trim thrusts make: the paper's mixer's
    // picture of them, or, through the vehicle's allocation, each rotor's
    // thrust at its joint.
    let (tau_x, tau_y) = match scenario.mixer().kind() {
        MixerKind::Paper => (l * (f[3] - f[1]), l * (f[2] - f[0])),
        MixerKind::Vehicle => {
            let rotors = scenario.vehicle().rotors();
            let at = |i: usize| rotors[i].p_OJ_B;
            ((0..4).map(|i| at(i).y * f[i]).sum(), (0..4).map(|i| -at(i).x * f[i]).sum())
        }
    };
    // Integrators that make the controller output the trim at zero error.
    let trim_integrals = Integrators {
        z: (f.iter().sum::<f64>() - c.nominal_mass() * c.gravity()) / g.altitude.ki,
        phi: tau_x / g.roll.ki,
        theta: tau_y / g.pitch.ki,
        psi: 0.0,
    };
    let hover = BodyState { p_GO_G: Vector3::new(0.0, 0.0, 1.0), ..BodyState::at_rest_level() };
    let x0 = pack(&hover, &trim_integrals);
    let reference = Reference { z: 1.0, ..Reference::default() };
    let step = |x: &State| -> State {
        let (state, integrals) = unpack(x);
        let mut plant = model.clone();
        plant.set_state(&state);
        let mut controller = scenario.new_controller();
        let i = integrals;
        controller.set_law_state(&[i.z, i.phi, i.theta, i.psi]);
        tick(&mut plant, &mut controller, &reference, c.ts());
        let after = match controller.law_state()[..] {
            [z, phi, theta, psi] => Integrators { z, phi, theta, psi },
            _ => unreachable!("the PID's state is its four integrators"),
        };
        pack(&plant.state(), &after)
    };
    let mut jacobian = SMatrix::<f64, STATES, STATES>::zeros();
    for j in 0..STATES {
        let mut plus = x0;
        let mut minus = x0;
        plus[j] += PERTURBATION;
        minus[j] -= PERTURBATION;
        jacobian.set_column(j, &((step(&plus) - step(&minus)) / (2.0 * PERTURBATION)));
    }
    let eigenvalues: Vec<(f64, f64)> = jacobian.complex_eigenvalues().iter().map(|z| (z.re, z.im)).collect();
    let spectral_radius = eigenvalues.iter().map(|(re, im)| re.hypot(*im)).fold(0.0, f64::max);
    Linearisation { spectral_radius, eigenvalues, trim_within_limits: volts_ok }
}
