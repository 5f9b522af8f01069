//! The rapier world of one vehicle, its loads, its sensing, and the
//! [`Plant`] implementation.

use std::num::{NonZeroU32, NonZeroUsize};

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use quadcog_input::{FieldError, Fields};
use quadcog_plant::{BodyState, Input, MOTOR_COUNT, MotorLoads, Plant, STANDARD_GRAVITY};
use quadcog_vehicle::mass::MassAccumulator;
use quadcog_vehicle::{MassProperties, Part, PartRole, Vehicle, VehiclePlant};
use rapier3d_f64::prelude::*;

use crate::convert::{mat_to_na, rot_to_glam, rot_to_na, vec_to_glam, vec_to_na};
use crate::parts::part_colliders;

/// How the vehicle is put together in rapier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Assembly {
    /// Every part its own rigid body, welded by reduced-coordinate multibody
    /// fixed joints: the analogue of the paper's SimMechanics model.
    Welded,
    /// One rigid body carrying every part as a collider; rapier aggregates
    /// the mass properties.
    Compound,
}

impl Assembly {
    /// Lower-case name (`welded`, `compound`), used in file names.
    pub fn name(self) -> &'static str {
        match self {
            Assembly::Welded => "welded",
            Assembly::Compound => "compound",
        }
    }
}

impl std::fmt::Display for Assembly {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Engine settings: the defaults of [`MultibodyOptions::new`], changed only
/// through checked setters, so a model built from them cannot fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyOptions {
    assembly: Assembly,
    max_engine_dt: f64,
    substeps: NonZeroUsize,
    gravity: f64,
    fault: Option<EngineFault>,
    /// Workarounds switched off (bit per [`Workaround`]).
    off: u16,
}

/// A workaround of a rapier trap (rapier-notes.md). Each trap test switches
/// its workaround off with [`MultibodyOptions::without`] and shows that the
/// test then fails: the suite itself proves each one is needed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Workaround {
    /// Bodies may not sleep (`can_sleep(false)`).
    KeepAwake,
    /// Forces are cleared every step (they accumulate until reset).
    ResetForces,
    /// Torques are cleared every step as well as forces (`reset_forces`
    /// leaves them).
    ResetTorques,
    /// World gravity along -z instead of rapier's default -y.
    GravityAlongZ,
    /// The multibody's default joint damping of 0.1 is zeroed (welded).
    ZeroJointDamping,
    /// Velocities are converted between rapier's (centre-of-mass velocity,
    /// angular velocity in world axes) and the state's (velocity of O,
    /// angular velocity in body axes); off, they are copied as they are,
    /// consistently both ways, so a round trip alone cannot see it.
    ConvertVelocities,
    /// Every collider's mass is set; off, shape-derived parts keep rapier's
    /// default density of 1.
    ColliderMassSet,
    /// Explicit inertia is given in the collider's own axes; off, in the
    /// body's axes (wrong for a rotated collider: parry's cylinder axis is
    /// local y).
    InertiaInColliderAxes,
    /// Colliders are in no collision group and the multibody's
    /// self-contacts are off (welded); off, both keep rapier's defaults.
    NoContacts,
    /// The welded tree hangs from a massless root at the composite CoG;
    /// off, the root sits at O.
    RootAtCompositeCog,
    /// The welded state is read from the generalized velocity; off, from
    /// the root link's `linvel`/`angvel`, one substep stale.
    GeneralizedVelocity,
    /// The welded assembly takes one substep per engine step; off, it takes
    /// the compound's four.
    OneWeldedSubstep,
    /// After a payload change the compound body's mass properties are
    /// recomputed at once; off, rapier recomputes them at its next step,
    /// and until then they are the old ones.
    RecomputeMassAtChange,
    /// After a payload change the velocities are set from the state of O
    /// (continuous at a release, mapped at a grasp); off, rapier keeps the
    /// velocity of the centre of mass, which moves at the change.
    VelocitiesAtChange,
}

/// A deliberate fault of the engine model, for the mutation guard: each is
/// a mistake a rapier model of this vehicle is easily built with, and the
/// cross-check must catch every one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EngineFault {
    /// The thrust's lever arm taken about O instead of the centre of mass
    /// of the body it acts on (rapier's `add_force_at_point` trap inverted).
    LeverArmAboutO,
    /// The last part's colliders (the payload, when there is one) carry no
    /// mass (compound assembly; the welded one ignores this fault).
    LastColliderMassDropped,
    /// Reaction torques of the wrong sign.
    ReactionSignFlipped,
    /// Thrust held along world z instead of body z (a force in the wrong
    /// frame).
    ThrustInWorldFrame,
}

impl EngineFault {
    /// Every fault.
    pub const ALL: [EngineFault; 4] = [
        EngineFault::LeverArmAboutO,
        EngineFault::LastColliderMassDropped,
        EngineFault::ReactionSignFlipped,
        EngineFault::ThrustInWorldFrame,
    ];
}

/// The checks of the engine settings: errors are labelled `multibody`; a
/// scenario loader relabels them to its file.
const FIELDS: Fields<'static> = Fields::new("multibody");

impl MultibodyOptions {
    /// Default settings for `assembly` (see the crate docs for the
    /// measurements behind them).
    pub fn new(assembly: Assembly) -> Self {
        let max_engine_dt = match assembly {
            Assembly::Compound => DEFAULT_COMPOUND_DT,
            Assembly::Welded => DEFAULT_WELDED_DT,
        };
        let substeps = match assembly {
            Assembly::Compound => DEFAULT_COMPOUND_SUBSTEPS,
            // More than one substep makes forces on multibody links ~10x less
            // accurate (rapier-notes.md; measured in docs/multibody.md).
            Assembly::Welded => NonZeroUsize::MIN,
        };
        Self { assembly, max_engine_dt, substeps, gravity: STANDARD_GRAVITY, fault: None, off: 0 }
    }

    /// The same with a trap's workaround switched off, to show that its
    /// test fails without it.
    pub fn without(self, workaround: Workaround) -> Self {
        Self { off: self.off | (1 << workaround as u8), ..self }
    }

    pub(crate) fn uses(&self, workaround: Workaround) -> bool {
        self.off & (1 << workaround as u8) == 0
    }

    /// The same with a deliberate fault (the mutation guard's engine
    /// mutants).
    pub fn with_fault(self, fault: EngineFault) -> Self {
        Self { fault: Some(fault), ..self }
    }

    /// The same with the longest engine step `dt`, s (positive): each
    /// interval passed to [`Plant::advance`] is split into the fewest equal
    /// steps no longer than this.
    pub fn with_engine_dt(self, dt: f64) -> Result<Self, FieldError> {
        Ok(Self { max_engine_dt: FIELDS.positive("engine_dt", dt)?, ..self })
    }

    /// The same with rapier's `num_solver_iterations`: substeps per engine
    /// step.
    pub fn with_substeps(self, substeps: NonZeroUsize) -> Self {
        Self { substeps, ..self }
    }

    /// The same with gravitational acceleration along -z of {G}, m/s^2
    /// (finite).
    pub fn with_gravity(self, gravity: f64) -> Result<Self, FieldError> {
        Ok(Self { gravity: FIELDS.finite("gravity", gravity)?, ..self })
    }

    /// The same with the engine step divided by `divisor` (a convergence
    /// study's refinement).
    pub fn refined(self, divisor: NonZeroU32) -> Self {
        Self { max_engine_dt: self.max_engine_dt / f64::from(divisor.get()), ..self }
    }

    /// Which assembly to build.
    pub fn assembly(&self) -> Assembly {
        self.assembly
    }
    /// Longest engine step, s.
    pub fn max_engine_dt(&self) -> f64 {
        self.max_engine_dt
    }
    /// Substeps per engine step.
    pub fn substeps(&self) -> NonZeroUsize {
        self.substeps
    }
    /// Gravitational acceleration along -z of {G}, m/s^2.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
}

/// Default engine step of the compound assembly, s.
pub const DEFAULT_COMPOUND_DT: f64 = 1e-4;
/// Default substeps of the compound assembly: four substeps quarter the
/// integrator error at almost no cost for a single body.
pub const DEFAULT_COMPOUND_SUBSTEPS: NonZeroUsize = NonZeroUsize::new(4).unwrap();
/// Default engine step of the welded assembly, s.
pub const DEFAULT_WELDED_DT: f64 = 1e-4;

/// Which rapier bodies make up the vehicle.
#[derive(Debug, Clone)]
enum Bodies {
    Compound {
        body: RigidBodyHandle,
        /// The payload's colliders, if one is aboard.
        payload: Vec<ColliderHandle>,
    },
    Welded {
        /// Massless root (see the crate docs).
        root: RigidBodyHandle,
        /// Where the root's origin (and so its centre of mass) sits: from O,
        /// in {B}. The composite CoG.
        p_OR_B: Vector3<f64>,
        /// Every body: the root first, then each part's (payload included).
        all: Vec<RigidBodyHandle>,
        /// The propeller body of each rotor, where its loads act.
        propellers: [RigidBodyHandle; MOTOR_COUNT],
    },
}

/// The vehicle in a rapier world.
pub struct MultibodyModel {
    world: PhysicsWorld,
    bodies: Bodies,
    options: MultibodyOptions,
    /// The composite CoG C from O, in {B} (from the vehicle description).
    p_OC_B: Vector3<f64>,
    /// Propeller joints from O, in {B}.
    p_OJ_B: [Vector3<f64>; MOTOR_COUNT],
    reaction_sign: [f64; MOTOR_COUNT],
    name: String,
    /// The vehicle as built (its payload, if any, aboard): what a payload
    /// change swaps the payload of.
    vehicle: Vehicle,
}

impl std::fmt::Debug for MultibodyModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MultibodyModel").field("options", &self.options).field("name", &self.name).finish()
    }
}

fn link_body(p_GF_G: &Vector3<f64>, options: &MultibodyOptions) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .translation(vec_to_glam(p_GF_G))
        .can_sleep(!options.uses(Workaround::KeepAwake))
        .allow_fast_rotation(true)
        .linear_damping(0.0)
        .angular_damping(0.0)
}

fn no_contacts(builder: ColliderBuilder, options: &MultibodyOptions) -> ColliderBuilder {
    if options.uses(Workaround::NoContacts) {
        builder.collision_groups(InteractionGroups::none()).solver_groups(InteractionGroups::none())
    } else {
        builder
    }
}

impl MultibodyModel {
    /// Builds `vehicle` (its payload included), level at rest with O at the
    /// origin.
    pub fn new(vehicle: &Vehicle, options: MultibodyOptions) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = if options.uses(Workaround::GravityAlongZ) {
            Vector::new(0.0, 0.0, -options.gravity)
        } else {
            Vector::new(0.0, -options.gravity, 0.0)
        };
        world.integration_parameters.dt = options.max_engine_dt;
        world.integration_parameters.num_solver_iterations =
            if options.assembly == Assembly::Welded && !options.uses(Workaround::OneWeldedSubstep) {
                DEFAULT_COMPOUND_SUBSTEPS.get()
            } else {
                options.substeps.get()
            };
        let p_OC_B = vehicle.mass_properties().p_OC_B;
        let p_OR_B = if options.uses(Workaround::RootAtCompositeCog) { p_OC_B } else { Vector3::zeros() };
        let bodies = match options.assembly {
            Assembly::Compound => build_compound(&mut world, vehicle, &options),
            // The free root integrates its origin with the velocity the
            // dynamics treat as its centre-of-mass velocity: a massless root
            // at the composite CoG keeps both the same point.
            Assembly::Welded => build_welded(&mut world, vehicle, &p_OR_B, &options),
        };
        let mut model = Self {
            world,
            bodies,
            options,
            p_OC_B,
            p_OJ_B: vehicle.rotors().map(|r| r.p_OJ_B),
            reaction_sign: vehicle.rotors().map(|r| r.reaction_sign),
            name: options.assembly.name().to_owned(),
            vehicle: vehicle.clone(),
        };
        model.set_state(&BodyState::at_rest_level());
        model
    }

    /// The engine settings.
    pub fn options(&self) -> &MultibodyOptions {
        &self.options
    }

    /// Mass, CoG and inertia about O of the assembly as rapier holds them
    /// (aggregated over the colliders of the compound body, or summed over
    /// the welded link bodies), in {B}.
    pub fn engine_mass_properties(&self) -> MassProperties {
        let s = self.state();
        let R_BG = s.q_GB.inverse();
        let mut acc = MassAccumulator::default();
        for &h in self.body_handles() {
            let rb = &self.world.bodies[h];
            let local = &rb.mass_properties().local_mprops;
            if local.mass() == 0.0 {
                continue;
            }
            let R_GK = rot_to_na(rb.position().rotation);
            let R_BK = (R_BG * R_GK).to_rotation_matrix().into_inner();
            let p_GK_G = vec_to_na(rb.position().translation);
            let p_OKcm_B = R_BG * (p_GK_G + R_GK * vec_to_na(local.local_com) - s.p_GO_G);
            let I_Kcm_K: Matrix3<f64> = mat_to_na(&local.reconstruct_inertia_matrix());
            acc.add(local.mass(), &p_OKcm_B, &(R_BK * I_Kcm_K * R_BK.transpose()));
        }
        acc.finish()
    }

    /// The underlying rapier world (read-only), for inspection in tests.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Position of O, R_GB, velocity of O and angular velocity, in {G},
    /// converted from what rapier holds.
    fn reference_frame(&self) -> (Vector3<f64>, UnitQuaternion<f64>, Vector3<f64>, Vector3<f64>) {
        // X: the point whose velocity rapier holds (the compound body's
        // centre of mass, the welded root's origin); angular velocity in {G}.
        let (p_GO_G, q_GB, v_GX_G, w_GB_G) = self.engine_frame();
        if self.options.uses(Workaround::ConvertVelocities) {
            let p_OX_G = q_GB * self.p_OX_B();
            (p_GO_G, q_GB, v_GX_G - w_GB_G.cross(&p_OX_G), w_GB_G)
        } else {
            (p_GO_G, q_GB, v_GX_G, q_GB * w_GB_G)
        }
    }

    /// From O, in {B}, the point X whose velocity rapier holds.
    fn p_OX_B(&self) -> Vector3<f64> {
        match &self.bodies {
            Bodies::Compound { .. } => self.p_OC_B,
            Bodies::Welded { p_OR_B, .. } => *p_OR_B,
        }
    }

    /// Position of O, R_GB, and rapier's own velocities: of the point X
    /// (see [`Self::p_OX_B`]) and the angular velocity, both in {G}.
    fn engine_frame(&self) -> (Vector3<f64>, UnitQuaternion<f64>, Vector3<f64>, Vector3<f64>) {
        match &self.bodies {
            Bodies::Compound { body, .. } => {
                let rb = &self.world.bodies[*body];
                let q_GB = rot_to_na(rb.position().rotation);
                // linvel() is the velocity of the centre of mass, not of O.
                (vec_to_na(rb.position().translation), q_GB, vec_to_na(rb.linvel()), vec_to_na(rb.angvel()))
            }
            Bodies::Welded { root, p_OR_B, .. } => {
                let link =
                    self.world.multibody_joints.rigid_body_link(*root).expect("root is in a multibody");
                let mb = self.world.multibody_joints.get_multibody(link.multibody).expect("multibody exists");
                let pose = mb.root().local_to_world();
                let q_GB = rot_to_na(pose.rotation);
                // Link velocities are a substep stale after a step: read the
                // generalized velocity (root: linear velocity of its centre
                // of mass, then angular velocity, both in {G}).
                let (v_GR_G, w_GB_G) = if self.options.uses(Workaround::GeneralizedVelocity) {
                    let gv = mb.generalized_velocity();
                    (Vector3::new(gv[0], gv[1], gv[2]), Vector3::new(gv[3], gv[4], gv[5]))
                } else {
                    let rb = &self.world.bodies[*root];
                    (vec_to_na(rb.linvel()), vec_to_na(rb.angvel()))
                };
                let p_GR_G = vec_to_na(pose.translation);
                (p_GR_G - q_GB * p_OR_B, q_GB, v_GR_G, w_GB_G)
            }
        }
    }

    /// Every rapier body of the vehicle.
    fn body_handles(&self) -> &[RigidBodyHandle] {
        match &self.bodies {
            Bodies::Compound { body, .. } => std::slice::from_ref(body),
            Bodies::Welded { all, .. } => all,
        }
    }

    fn apply_loads(&mut self, loads: &MotorLoads) {
        let s = self.state();
        let R_GB = s.q_GB;
        let z_B_G = R_GB * Vector3::z();
        // Forces and torques accumulate until reset, and reset_forces leaves
        // the torques: clear both, every step, on the bodies the loads act
        // on (and no other: every mutable access to a body makes rapier
        // track it as modified, which grows its modified-body list).
        let loaded = match &self.bodies {
            Bodies::Compound { body, .. } => std::slice::from_ref(body),
            Bodies::Welded { propellers, .. } => &propellers[..],
        };
        for &h in loaded {
            let rb = &mut self.world.bodies[h];
            if self.options.uses(Workaround::ResetForces) {
                rb.reset_forces(false);
            }
            if self.options.uses(Workaround::ResetTorques) {
                rb.reset_torques(false);
            }
        }
        let fault = self.options.fault;
        let thrust_axis_G = if fault == Some(EngineFault::ThrustInWorldFrame) { Vector3::z() } else { z_B_G };
        let reaction_sign = if fault == Some(EngineFault::ReactionSignFlipped) { -1.0 } else { 1.0 };
        for i in 0..MOTOR_COUNT {
            let f_G = thrust_axis_G * loads.thrust[i];
            let p_GJ_G = s.p_GO_G + R_GB * self.p_OJ_B[i];
            let tau_reaction_G = z_B_G * (reaction_sign * self.reaction_sign[i] * loads.reaction[i]);
            // The lever arm is taken about the centre of mass of the body the
            // force acts on, computed here from the current pose (rapier's
            // own world_com can be stale right after set_state).
            let (handle, p_GCm_G) = match &self.bodies {
                Bodies::Compound { body, .. } => (*body, s.p_GO_G + R_GB * self.p_OC_B),
                Bodies::Welded { propellers, .. } => {
                    let rb = &self.world.bodies[propellers[i]];
                    let pose = rb.position();
                    let com = pose.transform_point(rb.mass_properties().local_mprops.local_com);
                    (propellers[i], vec_to_na(com))
                }
            };
            let p_GCm_G = if fault == Some(EngineFault::LeverArmAboutO) { s.p_GO_G } else { p_GCm_G };
            let torque_G = (p_GJ_G - p_GCm_G).cross(&f_G) + tau_reaction_G;
            let rb = &mut self.world.bodies[handle];
            rb.add_force(vec_to_glam(&f_G), false);
            rb.add_torque(vec_to_glam(&torque_G), false);
        }
    }
}

fn build_compound(world: &mut PhysicsWorld, vehicle: &Vehicle, options: &MultibodyOptions) -> Bodies {
    let fault = options.fault;
    let body = world.insert_body(link_body(&Vector3::zeros(), options));
    let last = vehicle.parts().len() - 1;
    let mut payload = Vec::new();
    for (i, part) in vehicle.parts().iter().enumerate() {
        for collider in part_colliders(part, &Vector3::zeros(), options) {
            let collider = if fault == Some(EngineFault::LastColliderMassDropped) && i == last {
                collider.mass(0.0)
            } else {
                collider
            };
            let handle = world.insert_collider(no_contacts(collider, options), Some(body));
            if part.role == PartRole::Payload {
                payload.push(handle);
            }
        }
    }
    Bodies::Compound { body, payload }
}

fn build_welded(
    world: &mut PhysicsWorld,
    vehicle: &Vehicle,
    p_OR_B: &Vector3<f64>,
    options: &MultibodyOptions,
) -> Bodies {
    let root = world.insert_body(link_body(p_OR_B, options));
    let weld = |world: &mut PhysicsWorld,
                parent: RigidBodyHandle,
                p_parent: &Vector3<f64>,
                child: RigidBodyHandle,
                p_child: &Vector3<f64>| {
        let joint = FixedJointBuilder::new()
            .local_anchor1(vec_to_glam(&(p_child - p_parent)))
            .contacts_enabled(false);
        world.insert_multibody_joint(parent, child, joint).expect("a tree of fixed joints is valid");
    };
    let mut all = vec![root];
    let mut body_of = |world: &mut PhysicsWorld, colliders: Vec<ColliderBuilder>, p_OF_B: &Vector3<f64>| {
        let h = world.insert_body(link_body(p_OF_B, options));
        for c in colliders {
            world.insert_collider(no_contacts(c, options), Some(h));
        }
        all.push(h);
        h
    };
    let parts = vehicle.parts();
    let centre_part =
        parts.iter().find(|p| p.role == PartRole::Structure).expect("a vehicle has a structural part");
    let centre =
        body_of(world, part_colliders(centre_part, &centre_part.p_OAcm_B, options), &centre_part.p_OAcm_B);
    weld(world, root, p_OR_B, centre, &centre_part.p_OAcm_B);
    let mut motors = [None; MOTOR_COUNT];
    let mut propellers = [None; MOTOR_COUNT];
    // The payload is welded last, after the propellers.
    let (payload, others): (Vec<&Part>, Vec<&Part>) =
        parts.iter().filter(|p| !std::ptr::eq(*p, centre_part)).partition(|p| p.role == PartRole::Payload);
    for part in others {
        let h = body_of(world, part_colliders(part, &part.p_OAcm_B, options), &part.p_OAcm_B);
        match part.role {
            PartRole::Structure | PartRole::Payload => {
                weld(world, centre, &centre_part.p_OAcm_B, h, &part.p_OAcm_B)
            }
            PartRole::Motor(n) => {
                weld(world, centre, &centre_part.p_OAcm_B, h, &part.p_OAcm_B);
                motors[n - 1] = Some((h, part.p_OAcm_B));
            }
            PartRole::Propeller(n) => propellers[n - 1] = Some((h, part.p_OAcm_B)),
        }
    }
    // Each propeller sits on its motor.
    for (motor, propeller) in motors.iter().zip(&propellers) {
        let ((m, p_m), (p, p_p)) = (motor.expect("four motors"), propeller.expect("four propellers"));
        weld(world, m, &p_m, p, &p_p);
    }
    for part in payload {
        let h = body_of(world, part_colliders(part, &part.p_OAcm_B, options), &part.p_OAcm_B);
        weld(world, centre, &centre_part.p_OAcm_B, h, &part.p_OAcm_B);
    }
    let link = *world.multibody_joints.rigid_body_link(root).expect("root is in the multibody");
    let mb = world.multibody_joints.get_multibody_mut(link.multibody).expect("multibody exists");
    // Every free DOF gets a default damping of 0.1; self-contacts default on.
    if options.uses(Workaround::ZeroJointDamping) {
        mb.damping_mut().fill(0.0);
    }
    mb.set_self_contacts_enabled(!options.uses(Workaround::NoContacts));
    Bodies::Welded {
        root,
        p_OR_B: *p_OR_B,
        all,
        propellers: propellers.map(|p| p.expect("four propellers").0),
    }
}

impl Plant for MultibodyModel {
    fn name(&self) -> &str {
        &self.name
    }

    fn set_state(&mut self, state: &BodyState) {
        let R_GB = state.q_GB;
        let p_OX_G = R_GB * self.p_OX_B();
        // What rapier holds: the velocity of X and the angular velocity, {G}.
        let (v_GX_G, w_GB_G) = if self.options.uses(Workaround::ConvertVelocities) {
            let w_GB_G = R_GB * state.w_GB_B;
            (R_GB * state.v_GO_B + w_GB_G.cross(&p_OX_G), w_GB_G)
        } else {
            (R_GB * state.v_GO_B, state.w_GB_B)
        };
        match &self.bodies {
            Bodies::Compound { body, .. } => {
                let rb = &mut self.world.bodies[*body];
                rb.set_position(Pose::from_parts(vec_to_glam(&state.p_GO_G), rot_to_glam(&R_GB)), true);
                rb.set_linvel(vec_to_glam(&v_GX_G), true);
                rb.set_angvel(vec_to_glam(&w_GB_G), true);
            }
            Bodies::Welded { root, .. } => {
                let root = *root;
                let p_GR_G = state.p_GO_G + p_OX_G;
                let v_GR_G = v_GX_G;
                self.world.bodies[root]
                    .set_position(Pose::from_parts(vec_to_glam(&p_GR_G), rot_to_glam(&R_GB)), true);
                let link = *self.world.multibody_joints.rigid_body_link(root).expect("root in multibody");
                let mb = self.world.multibody_joints.get_multibody_mut(link.multibody).expect("multibody");
                mb.forward_kinematics(&self.world.bodies, true);
                mb.update_rigid_bodies(&mut self.world.bodies, true);
                // Builder velocities of multibody links are ignored: set the
                // generalized velocity (root: CoM velocity, then angular).
                let mut gv = mb.generalized_velocity_mut();
                gv.fill(0.0);
                for k in 0..3 {
                    gv[k] = v_GR_G[k];
                    gv[3 + k] = w_GB_G[k];
                }
            }
        }
    }

    fn state(&self) -> BodyState {
        let (p_GO_G, q_GB, v_GO_G, w_GB_G) = self.reference_frame();
        let R_BG = q_GB.inverse();
        BodyState { p_GO_G, q_GB, v_GO_B: R_BG * v_GO_G, w_GB_B: R_BG * w_GB_G }
    }

    fn advance(&mut self, input: &Input, dt: f64) {
        let n = (dt / self.options.max_engine_dt).ceil().max(1.0) as usize;
        self.world.integration_parameters.dt = dt / n as f64;
        for _ in 0..n {
            self.apply_loads(&input.command);
            self.world.step();
        }
    }
}

impl VehiclePlant for MultibodyModel {
    fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// Compound: the payload's colliders are removed or added on the one
    /// body and its mass properties recomputed. Welded: the tree is built
    /// again with or without the payload's body and joint (its massless root
    /// must sit at the new composite CoG, and a multibody cannot move its
    /// root against its links in place). Then the velocities are set from
    /// `state`.
    fn carry(&mut self, next: &Vehicle, state: &BodyState) {
        match &mut self.bodies {
            Bodies::Compound { body, payload } => {
                let body = *body;
                for h in payload.drain(..) {
                    self.world.remove_collider(h);
                }
                if let Some(part) = next.parts().iter().find(|p| p.role == PartRole::Payload) {
                    for c in part_colliders(part, &Vector3::zeros(), &self.options) {
                        payload.push(self.world.insert_collider(no_contacts(c, &self.options), Some(body)));
                    }
                }
                if self.options.uses(Workaround::RecomputeMassAtChange) {
                    let rb = &mut self.world.bodies[body];
                    rb.recompute_mass_properties_from_colliders(&self.world.colliders);
                }
                self.p_OC_B = next.mass_properties().p_OC_B;
                self.vehicle = next.clone();
                if self.options.uses(Workaround::VelocitiesAtChange) {
                    self.set_state(state);
                }
            }
            Bodies::Welded { .. } => {
                *self = MultibodyModel::new(next, self.options);
                self.set_state(state);
            }
        }
    }
}
