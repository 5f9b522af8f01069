//! What both assemblies share about their rapier world: its settings, the
//! builder of every body (awake, undamped, fast rotation allowed) and
//! collider (in no collision group), the conversion between rapier's
//! velocities and the state of O, and reading the mass properties back.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use quadcog_plant::BodyState;
use quadcog_vehicle::MassProperties;
use quadcog_vehicle::mass::MassAccumulator;
use rapier3d_f64::prelude::*;

use crate::convert::{mat_to_na, rot_to_na, vec_to_glam, vec_to_na};
use crate::options::{Assembly, DEFAULT_COMPOUND_SUBSTEPS, MultibodyOptions, Workaround};

/// A world with gravity along -z of {G} and the options' step and
/// substeps (the welded assembly's one substep unless that workaround is
/// off).
pub(crate) fn new_world(options: &MultibodyOptions) -> PhysicsWorld {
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
    world
}

/// A dynamic body whose origin sits at `p_GF_G`.
pub(crate) fn link_body(p_GF_G: &Vector3<f64>, options: &MultibodyOptions) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .translation(vec_to_glam(p_GF_G))
        .can_sleep(!options.uses(Workaround::KeepAwake))
        .allow_fast_rotation(true)
        .linear_damping(0.0)
        .angular_damping(0.0)
}

/// The collider in no collision or solver group (unless that workaround is
/// off).
pub(crate) fn no_contacts(builder: ColliderBuilder, options: &MultibodyOptions) -> ColliderBuilder {
    if options.uses(Workaround::NoContacts) {
        builder.collision_groups(InteractionGroups::none()).solver_groups(InteractionGroups::none())
    } else {
        builder
    }
}

/// What rapier holds of a point X of the vehicle (the compound body's
/// centre of mass, the welded root's origin): the velocity of X and the
/// angular velocity, both in {G}, for the state of O. `p_OX_B` is X from O.
pub(crate) fn engine_velocities(
    state: &BodyState,
    p_OX_B: &Vector3<f64>,
    options: &MultibodyOptions,
) -> (Vector3<f64>, Vector3<f64>) {
    let R_GB = state.q_GB;
    if options.uses(Workaround::ConvertVelocities) {
        let w_GB_G = R_GB * state.w_GB_B;
        (R_GB * state.v_GO_B + w_GB_G.cross(&(R_GB * p_OX_B)), w_GB_G)
    } else {
        (R_GB * state.v_GO_B, state.w_GB_B)
    }
}

/// The state of O from the pose of O and what rapier holds of the point X
/// (its velocity and the angular velocity, in {G}): the inverse of
/// [`engine_velocities`].
pub(crate) fn state_of_o(
    p_GO_G: Vector3<f64>,
    q_GB: UnitQuaternion<f64>,
    v_GX_G: Vector3<f64>,
    w_GB_G: Vector3<f64>,
    p_OX_B: &Vector3<f64>,
    options: &MultibodyOptions,
) -> BodyState {
    let (v_GO_G, w_GB_G) = if options.uses(Workaround::ConvertVelocities) {
        (v_GX_G - w_GB_G.cross(&(q_GB * p_OX_B)), w_GB_G)
    } else {
        (v_GX_G, q_GB * w_GB_G)
    };
    let R_BG = q_GB.inverse();
    BodyState { p_GO_G, q_GB, v_GO_B: R_BG * v_GO_G, w_GB_B: R_BG * w_GB_G }
}

/// Mass, CoG and inertia about O of `bodies` as rapier holds them, in {B}
/// of the state `s`.
pub(crate) fn mass_properties_of(
    world: &PhysicsWorld,
    bodies: &[RigidBodyHandle],
    s: &BodyState,
) -> MassProperties {
    let R_BG = s.q_GB.inverse();
    let mut acc = MassAccumulator::default();
    for &h in bodies {
        let rb = &world.bodies[h];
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
