//! Deliberately wrong equation models, for the mutation guard: each must
//! fail the cross-check against rapier wherever its slip acts, or the
//! cross-check proves nothing.
//!
//! Four are the correct [`EquationModel`] built from wrong inputs (a flipped
//! reaction-torque sign, the products of inertia dropped, the payload left
//! out of the inertia, the rotor forces' lines of action moved with the
//! CoG). The others implement the paper's printed equations (13)-(22) in
//! their own Euler-angle form ([`PaperForm`]): with every printed slip (not
//! a literal transcription: see [`Mutant::PaperWithSlips`]), with only the
//! slip that needs a lateral payload offset to show, and with every slip
//! corrected (a control that must pass everywhere).

#![allow(non_snake_case)]

pub mod campaign;
pub mod power;
mod slip;

pub use slip::Slip;

use std::num::NonZeroU32;

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use quadcog_equations::{EquationModel, EquationOptions};
use quadcog_plant::{BodyState, EulerAngles, Input, MOTOR_COUNT, MotorLoads, Plant, rotation_from_euler};
use quadcog_vehicle::mass::point_inertia;
use quadcog_vehicle::state_after;
use quadcog_vehicle::{MassProperties, PayloadChange, Rotor, Vehicle, VehiclePlant};

use quadcog_harness::{Run, RunError, Trajectory};
use quadcog_multibody::COMPOUND_TOLERANCE;
use quadcog_registry::ModelKind;
use quadcog_scenario::Scenario;
use quadcog_verdict::Summary;

/// The model the mutants are judged against (`quadcog mutants`, the
/// screen-based guard): the compound assembly, whose screening tolerance
/// [`Mutant::judge`] applies.
pub const REFERENCE: ModelKind = quadcog_models::COMPOUND;

/// A CoG this far off the thrust axis (m, in x or y) counts as off it:
/// the parts' sums of a vehicle symmetric about the axis leave at most a
/// few ulps of its arm (about 1e-17 m); any real offset is above a micron.
const OFF_AXIS_FLOOR_M: f64 = 1e-12;

/// Products of inertia above this fraction of the largest moment count:
/// a symmetric vehicle's cancel to a few ulps (1e-16 of it); an off-axis
/// part's are 1e-4 of it or more.
const PRODUCT_FLOOR: f64 = 1e-9;

/// A wrong (or, for the control, a re-derived) equation model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mutant {
    /// Reaction torques with the opposite sign (`tau_z = M1 + M3 - M2 - M4`).
    FlippedReactionSign,
    /// The inertia tensor about O without its products of inertia.
    ProductsOfInertiaDropped,
    /// Mass and CoG with the payload, inertia without it.
    PayloadInertiaIgnored,
    /// Thrust applied through the CoG, with the rotor couples kept: the rotor
    /// layout measured from the CoG instead of from O.
    ThrustAtCog,
    /// The paper's equations (13)-(22) with every printed slip of
    /// [`PaperSlips`], in the paper's Euler-angle form. Not a literal
    /// transcription, in two places where the print cannot be taken
    /// literally: `m` is the total mass (eq. 12 names the vehicle without
    /// payload `m`, and the later equations use `m` without saying which),
    /// and the gravity moment is eq. (22)'s, K-row slip included, not eq.
    /// (21)'s, whose moment rows repeat the force rows (a force is no
    /// moment). Eq. (22)'s row 2 is eq. (20)'s, with its sign slip.
    PaperWithSlips,
    /// Only the slip of eqs. (13)/(15) that multiplies `y_G` (sign of `p'` in
    /// the Z row): invisible unless the payload is offset laterally.
    PaperLateralSlipOnly,
    /// The paper's form with every slip corrected: not a mutant, the control
    /// that shows [`PaperForm`] itself is right.
    PaperCorrected,
    /// At a grasp the mass properties switch but O keeps its velocities:
    /// the momentum of the inelastic attach ignored.
    GraspMomentumIgnored,
    /// The motor lag skipped: the motors follow their command at once
    /// although the vehicle's lag (the effect left out of one model).
    MotorLagSkipped,
    /// At a release the model keeps the mass properties with the payload.
    ReleaseKeepsMassProperties,
}

impl Mutant {
    /// Every variant.
    pub const ALL: [Mutant; 10] = [
        Mutant::FlippedReactionSign,
        Mutant::ProductsOfInertiaDropped,
        Mutant::PayloadInertiaIgnored,
        Mutant::ThrustAtCog,
        Mutant::PaperWithSlips,
        Mutant::PaperLateralSlipOnly,
        Mutant::PaperCorrected,
        Mutant::GraspMomentumIgnored,
        Mutant::ReleaseKeepsMassProperties,
        Mutant::MotorLagSkipped,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Mutant::FlippedReactionSign => "flipped-reaction-sign",
            Mutant::ProductsOfInertiaDropped => "products-of-inertia-dropped",
            Mutant::PayloadInertiaIgnored => "payload-inertia-ignored",
            Mutant::ThrustAtCog => "thrust-at-cog",
            Mutant::PaperWithSlips => "paper-slips",
            Mutant::PaperLateralSlipOnly => "paper-lateral-slip-only",
            Mutant::PaperCorrected => "paper-corrected",
            Mutant::GraspMomentumIgnored => "grasp-momentum-ignored",
            Mutant::ReleaseKeepsMassProperties => "release-keeps-mass-properties",
            Mutant::MotorLagSkipped => "motor-lag-skipped",
        }
    }

    /// Whether this mutant's model carries every dynamic `scenario` has, so
    /// that what tells it apart there is its defect alone: the paper's form
    /// has the paper's plant only (instantaneous motors, still air, no
    /// drag), and is judged only where the scenario has no effect beyond
    /// it. Elsewhere it would be told apart by what it lacks, not by its
    /// slip, and is not counted.
    pub fn fits(self, scenario: &Scenario) -> bool {
        match self {
            Mutant::PaperWithSlips | Mutant::PaperLateralSlipOnly | Mutant::PaperCorrected => {
                scenario.effects().is_empty()
            }
            _ => true,
        }
    }

    /// Whether the defect acts in `scenario` (what the cross-check must then
    /// catch), where the mutant [`fits`](Mutant::fits); physics decides,
    /// from the payload's position and the mass properties flown.
    pub fn acts_in(self, scenario: &Scenario) -> bool {
        // Every payload aboard at some time: at the start, or grasped.
        let aboard: Vec<Vector3<f64>> = scenario.payloads_aboard().iter().map(|p| p.p_OL_B()).collect();
        let lateral = aboard.iter().any(|l| l.y != 0.0);
        // Every configuration flown: the vehicle at the start, then after
        // each payload change. Its parts may put the CoG off the thrust
        // axis and make products of inertia of their own (an imported
        // vehicle's do), as an off-axis payload does.
        let mut configurations = vec![scenario.vehicle().clone()];
        for event in scenario.events() {
            let next = configurations[configurations.len() - 1].after(&event.change);
            configurations.push(next);
        }
        let mass = |v: &Vehicle| v.mass_properties();
        let cog_off_axis = configurations.iter().any(|v| {
            let c = mass(v).p_OC_B;
            c.x.abs().max(c.y.abs()) > OFF_AXIS_FLOOR_M
        });
        let products = configurations.iter().any(|v| {
            let i = mass(v).I_O_B;
            let scale = i.diagonal().amax();
            [i[(0, 1)], i[(0, 2)], i[(1, 2)]].iter().any(|p| p.abs() > PRODUCT_FLOOR * scale)
        });
        let changes = |grasp: bool| {
            scenario.events().iter().any(|e| matches!(e.change, PayloadChange::Grasp(_)) == grasp)
        };
        match self {
            // The yaw doublet needs reaction torques; roll doublets make the
            // paper's gravity slip act.
            Mutant::FlippedReactionSign | Mutant::PaperWithSlips => true,
            // A payload on the z axis adds no product of inertia and moves
            // the CoG only along the thrust; parts off the axes may do
            // either.
            Mutant::ProductsOfInertiaDropped => products,
            Mutant::ThrustAtCog => cog_off_axis,
            Mutant::PayloadInertiaIgnored => !aboard.is_empty(),
            // The paper's z-row slip multiplies the lateral gravity terms.
            Mutant::PaperLateralSlipOnly => lateral,
            // Every slip corrected: an independent implementation of the
            // same physics.
            Mutant::PaperCorrected => false,
            // A vehicle in flight has velocities for the attach to change.
            Mutant::GraspMomentumIgnored => changes(true),
            Mutant::ReleaseKeepsMassProperties => changes(false),
            Mutant::MotorLagSkipped => scenario.vehicle().motor_time_constant().is_some(),
        }
    }

    /// The model for `scenario`.
    pub fn build(self, scenario: &Scenario) -> Box<dyn VehiclePlant + Send> {
        self.build_refined(scenario, NonZeroU32::MIN)
    }

    /// [`Mutant::build`] with `refinement` times the equation model's RK4
    /// steps: the mutant's own finer run, from which the verdict estimates
    /// its integration error as it does the reference's.
    pub fn build_refined(self, scenario: &Scenario, refinement: NonZeroU32) -> Box<dyn VehiclePlant + Send> {
        // The equation model's settings, or its defaults in a registry
        // without it.
        let options = scenario.settings_as(&quadcog_equations::Equations).unwrap_or_default();
        self.build_for(
            scenario.vehicle(),
            options.with_rk4_steps(options.rk4_steps().saturating_mul(refinement)),
        )
    }

    /// The model for `vehicle` (its payload aboard); a payload change
    /// rebuilds it with the same mutation.
    fn build_for(self, vehicle: &Vehicle, options: EquationOptions) -> Box<dyn VehiclePlant + Send> {
        let paper =
            |slips| -> Box<dyn VehiclePlant + Send> { Box::new(PaperForm::new(vehicle, slips, options)) };
        match self {
            Mutant::PaperWithSlips => paper(PaperSlips::ALL),
            Mutant::PaperLateralSlipOnly => paper(PaperSlips { z_row_sign: true, ..PaperSlips::NONE }),
            Mutant::PaperCorrected => paper(PaperSlips::NONE),
            _ => Box::new(Named::new(self, vehicle, options)),
        }
    }

    /// The mass properties and rotors an equation-model mutant integrates
    /// for `vehicle`.
    fn mutated(self, vehicle: &Vehicle) -> (MassProperties, [Rotor; MOTOR_COUNT]) {
        let mut mass = vehicle.mass_properties();
        let mut rotors = *vehicle.rotors();
        match self {
            Mutant::FlippedReactionSign => rotors.iter_mut().for_each(|r| r.reaction_sign = -r.reaction_sign),
            Mutant::ProductsOfInertiaDropped => mass.I_O_B = Matrix3::from_diagonal(&mass.I_O_B.diagonal()),
            Mutant::PayloadInertiaIgnored => mass.I_O_B = vehicle.nominal_mass_properties().I_O_B,
            Mutant::ThrustAtCog => rotors.iter_mut().for_each(|r| r.p_OJ_B += mass.p_OC_B),
            // Correct mass properties: their fault is in the event.
            Mutant::GraspMomentumIgnored | Mutant::ReleaseKeepsMassProperties | Mutant::MotorLagSkipped => {}
            Mutant::PaperWithSlips | Mutant::PaperLateralSlipOnly | Mutant::PaperCorrected => {
                unreachable!("the paper-form mutants are built by build_for")
            }
        }
        mass.I_C_B = mass.I_O_B - point_inertia(&mass.p_OC_B) * mass.mass;
        (mass, rotors)
    }
}

/// A mutated equation model under the mutant's name, rebuilt with the same
/// mutation at a payload change.
struct Named {
    mutant: Mutant,
    model: EquationModel,
    vehicle: Vehicle,
    options: EquationOptions,
}

impl Named {
    fn new(mutant: Mutant, vehicle: &Vehicle, options: EquationOptions) -> Self {
        let (mass, rotors) = mutant.mutated(vehicle);
        // Wrong on purpose: the model flies the vehicle without its lag.
        let flown =
            if mutant == Mutant::MotorLagSkipped { vehicle.without_motor_lag() } else { vehicle.clone() };
        let model = EquationModel::from_mass_properties(&flown, mass, &rotors, options)
            .expect("mutated mass matrices stay positive definite");
        Self { mutant, model, vehicle: vehicle.clone(), options }
    }
}

impl Plant for Named {
    fn name(&self) -> &str {
        self.mutant.name()
    }
    fn set_state(&mut self, state: &BodyState) {
        self.model.set_state(state)
    }
    fn state(&self) -> BodyState {
        self.model.state()
    }
    fn acting(&self, command: &MotorLoads) -> MotorLoads {
        self.model.acting(command)
    }
    fn advance(&mut self, input: &Input, dt: f64) {
        self.model.advance(input, dt)
    }
}

/// Rebuilt with the same mutation; the state of O maps through the one
/// mapping, [`state_after`], with the mutant's own mass properties (those
/// it integrates), except where the mutant is wrong about the event itself.
impl VehiclePlant for Named {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    fn carry(&mut self, next: &Vehicle, _state: &BodyState) {
        let change = match next.payload() {
            Some(p) => PayloadChange::Grasp(p),
            None => PayloadChange::Release,
        };
        // Wrong on purpose: the payload leaves, the model keeps its mass
        // properties.
        if self.mutant == Mutant::ReleaseKeepsMassProperties && change == PayloadChange::Release {
            return;
        }
        let s = self.state();
        let before = *self.model.mass_properties();
        let motors = self.model.clone();
        *self = Named::new(self.mutant, next, self.options);
        let state = match self.mutant {
            // Wrong on purpose: the payload attaches, O keeps its velocities.
            Mutant::GraspMomentumIgnored => s,
            _ => state_after(&change, &before, self.model.mass_properties(), &s),
        };
        self.set_state(&state);
        // The motors carry on as they were.
        self.model.carry_motors_from(&motors);
    }
}

/// Which of the paper's printed slips a [`PaperForm`] keeps
/// (docs/paper-errata.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperSlips {
    /// Eq. (12): CoG from the payload alone, `m_o l_o / (m + m_o)`.
    pub eq12_cog: bool,
    /// Eqs. (13)/(15): `y_G (r q - p')` in the Z row (`M(3,4) = -m y_G`).
    pub z_row_sign: bool,
    /// Eq. (13): no products of inertia.
    pub products_dropped: bool,
    /// Eq. (16): the acceleration couplings counted again in `C_B(v) v`.
    pub double_counted_coupling: bool,
    /// Eq. (20): `+m g cos(theta) sin(phi)` in the body-y gravity force.
    pub gravity_y_sign: bool,
    /// Eq. (22): `m g z_G cos(phi) cos(theta)` in the roll gravity moment.
    pub roll_gravity_moment: bool,
}

impl PaperSlips {
    /// Every printed slip.
    pub const ALL: PaperSlips = PaperSlips {
        eq12_cog: true,
        z_row_sign: true,
        products_dropped: true,
        double_counted_coupling: true,
        gravity_y_sign: true,
        roll_gravity_moment: true,
    };
    /// Every slip corrected.
    pub const NONE: PaperSlips = PaperSlips {
        eq12_cog: false,
        z_row_sign: false,
        products_dropped: false,
        double_counted_coupling: false,
        gravity_y_sign: false,
        roll_gravity_moment: false,
    };
}

/// The paper's model in its own form: Euler angles integrated through
/// `Q(phi, theta)` (eq. 8), body velocities through `M_B nu' + C_B(nu) nu =
/// G_B + U_B` (eqs. 14-22), RK4 at the controller period.
pub struct PaperForm {
    name: &'static str,
    m: f64,
    r_G: Vector3<f64>,
    I: Matrix3<f64>,
    M_inv: Matrix6<f64>,
    slips: PaperSlips,
    gravity: f64,
    p_OJ_B: [Vector3<f64>; MOTOR_COUNT],
    reaction_sign: [f64; MOTOR_COUNT],
    /// (x, y, z, phi, theta, psi, u, v, w, p, q, r).
    x: [f64; 12],
    /// The vehicle and options it was built for: what a payload change
    /// rebuilds it from.
    vehicle: Vehicle,
    options: EquationOptions,
}

impl PaperForm {
    /// The paper-form model of `vehicle` (its payload included), keeping
    /// `slips`, with the gravity of `options`.
    pub fn new(vehicle: &Vehicle, slips: PaperSlips, options: EquationOptions) -> Self {
        let (mass, payload, rotors) = (vehicle.mass_properties(), vehicle.payload(), vehicle.rotors());
        let gravity = options.gravity();
        let m = mass.mass;
        // Eq. (12) takes the bare vehicle's CoG at O.
        let r_G = match (slips.eq12_cog, payload) {
            (true, Some(p)) => p.p_OL_B() * (p.mass() / m),
            (true, None) => Vector3::zeros(),
            (false, _) => mass.p_OC_B,
        };
        let I =
            if slips.products_dropped { Matrix3::from_diagonal(&mass.I_O_B.diagonal()) } else { mass.I_O_B };
        let S = r_G.cross_matrix() * m;
        let mut M = Matrix6::zeros();
        M.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m));
        M.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-S));
        M.fixed_view_mut::<3, 3>(3, 0).copy_from(&S);
        M.fixed_view_mut::<3, 3>(3, 3).copy_from(&I);
        if slips.z_row_sign {
            M[(2, 3)] = -m * r_G.y;
        }
        if slips.double_counted_coupling {
            // Eq. (16)'s C_B(v) v repeats every off-diagonal acceleration
            // term of M_B (as printed): moved to the left they double.
            let mut coupling = M;
            coupling.fixed_view_mut::<3, 3>(0, 0).fill(0.0);
            coupling.fixed_view_mut::<3, 3>(3, 3).fill(0.0);
            M += coupling;
        }
        let M_inv = M.try_inverse().expect("the paper's mass matrix is invertible for these vehicles");
        let name = match slips {
            PaperSlips::ALL => "paper-slips",
            PaperSlips::NONE => "paper-corrected",
            _ => "paper-lateral-slip-only",
        };
        Self {
            name,
            m,
            r_G,
            I,
            M_inv,
            slips,
            gravity,
            p_OJ_B: rotors.map(|r| r.p_OJ_B),
            reaction_sign: rotors.map(|r| r.reaction_sign),
            x: [0.0; 12],
            vehicle: vehicle.clone(),
            options,
        }
    }

    fn derivative(&self, x: &[f64; 12], loads: &MotorLoads) -> [f64; 12] {
        let (phi, theta, psi) = (x[3], x[4], x[5]);
        let v = Vector3::new(x[6], x[7], x[8]);
        let w = Vector3::new(x[9], x[10], x[11]);
        let (m, r, mg) = (self.m, &self.r_G, self.m * self.gravity);
        let (s_phi, c_phi) = phi.sin_cos();
        let (s_th, c_th) = theta.sin_cos();
        // Eq. (20), and eq. (22) for the moments.
        let f_g = Vector3::new(
            mg * s_th,
            if self.slips.gravity_y_sign { mg * c_th * s_phi } else { -mg * c_th * s_phi },
            -mg * c_th * c_phi,
        );
        let f_g_true = Vector3::new(mg * s_th, -mg * c_th * s_phi, -mg * c_th * c_phi);
        let mut tau_g = r.cross(&f_g_true);
        if self.slips.roll_gravity_moment {
            tau_g.x = -mg * r.y * c_phi * c_th + mg * r.z * c_phi * c_th;
        }
        // Eqs. (17)-(18).
        let mut f_u = Vector3::zeros();
        let mut tau_u = Vector3::zeros();
        for i in 0..MOTOR_COUNT {
            let f = Vector3::new(0.0, 0.0, loads.thrust[i]);
            f_u += f;
            tau_u += self.p_OJ_B[i].cross(&f);
            tau_u.z += self.reaction_sign[i] * loads.reaction[i];
        }
        // Eq. (16) without its acceleration terms.
        let c_f = (w.cross(&v) + w.cross(&w.cross(r))) * m;
        let c_tau = w.cross(&(self.I * w)) + r.cross(&w.cross(&v)) * m;
        let f = f_u + f_g - c_f;
        let tau = tau_u + tau_g - c_tau;
        let nu_dot = self.M_inv * Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        // Eqs. (6) and (8).
        let R = rotation_from_euler(&EulerAngles { phi, theta, psi });
        let p_dot = R * v;
        let t_th = s_th / c_th;
        let (p, q, rr) = (w.x, w.y, w.z);
        [
            p_dot.x,
            p_dot.y,
            p_dot.z,
            p + s_phi * t_th * q + c_phi * t_th * rr,
            c_phi * q - s_phi * rr,
            (s_phi * q + c_phi * rr) / c_th,
            nu_dot[0],
            nu_dot[1],
            nu_dot[2],
            nu_dot[3],
            nu_dot[4],
            nu_dot[5],
        ]
    }
}

fn axpy(x: &[f64; 12], k: &[f64; 12], h: f64) -> [f64; 12] {
    std::array::from_fn(|i| x[i] + h * k[i])
}

impl Plant for PaperForm {
    fn name(&self) -> &str {
        self.name
    }
    fn set_state(&mut self, s: &BodyState) {
        let e = s.euler();
        self.x = [
            s.p_GO_G.x, s.p_GO_G.y, s.p_GO_G.z, e.phi, e.theta, e.psi, s.v_GO_B.x, s.v_GO_B.y, s.v_GO_B.z,
            s.w_GB_B.x, s.w_GB_B.y, s.w_GB_B.z,
        ];
    }
    fn state(&self) -> BodyState {
        let x = &self.x;
        let q = rotation_from_euler(&EulerAngles { phi: x[3], theta: x[4], psi: x[5] });
        BodyState {
            p_GO_G: Vector3::new(x[0], x[1], x[2]),
            q_GB: q,
            v_GO_B: Vector3::new(x[6], x[7], x[8]),
            w_GB_B: Vector3::new(x[9], x[10], x[11]),
        }
    }
    /// `rk4_steps` classical RK4 steps of `h / rk4_steps` (one by default),
    /// as the equation model takes them.
    fn advance(&mut self, input: &Input, h: f64) {
        let loads = &input.command;
        let steps = self.options.rk4_steps().get();
        let h = h / f64::from(steps);
        for _ in 0..steps {
            let x = self.x;
            let k1 = self.derivative(&x, loads);
            let k2 = self.derivative(&axpy(&x, &k1, h / 2.0), loads);
            let k3 = self.derivative(&axpy(&x, &k2, h / 2.0), loads);
            let k4 = self.derivative(&axpy(&x, &k3, h), loads);
            self.x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
    }
}

/// Rebuilt for the vehicle after the change (its slips kept).
impl VehiclePlant for PaperForm {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    fn carry(&mut self, next: &Vehicle, state: &BodyState) {
        *self = PaperForm::new(next, self.slips, self.options);
        self.set_state(state);
    }
}

/// What the mutation guard found for one mutant in one scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The mutant left the scenario's limits (counts as caught).
    Diverged(RunError),
    /// The mutant ran to the end; `caught` when its difference from the
    /// reference breaks the compound assembly's tolerance.
    Compared {
        /// Its difference from the reference run.
        summary: Summary,
        /// Whether the tolerance caught it.
        caught: bool,
    },
}

impl Outcome {
    /// Whether the cross-check caught the mutant.
    pub fn caught(&self) -> bool {
        match self {
            Outcome::Diverged(_) => true,
            Outcome::Compared { caught, .. } => *caught,
        }
    }
}

impl Mutant {
    /// Runs the mutant through `scenario` and judges it against
    /// `reference`, the compound assembly's run of the same scenario, with
    /// the compound tolerance.
    pub fn judge(self, scenario: &Scenario, reference: &Trajectory) -> Outcome {
        match Run::record(self.build(scenario).as_mut(), scenario, &BodyState::at_rest_level(), &mut |_| {})
            .completed()
        {
            Err(e) => Outcome::Diverged(e),
            Ok(run) => {
                let summary = Summary::of(reference, &run);
                let caught = !summary.failures(&COMPOUND_TOLERANCE).is_empty();
                Outcome::Compared { summary, caught }
            }
        }
    }
}
