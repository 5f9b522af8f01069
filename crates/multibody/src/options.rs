//! The engine settings: which assembly, its step and substeps, gravity, the
//! workarounds of rapier's traps (each can be switched off to show its trap
//! test fails) and the deliberate faults of the mutation guard.

use std::num::{NonZeroU32, NonZeroUsize};

use quadcog_input::{FieldError, Fields};
use quadcog_plant::STANDARD_GRAVITY;

/// How the vehicle is put together in rapier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Assembly {
    /// Every part its own rigid body, welded by reduced-coordinate multibody
    /// fixed joints: the analogue of the paper's SimMechanics model.
    Welded,
    /// One rigid body carrying every part's mass properties (parry's, from
    /// each part's colliders, summed outside rapier).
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
    pub(crate) assembly: Assembly,
    pub(crate) max_engine_dt: f64,
    pub(crate) substeps: NonZeroUsize,
    pub(crate) gravity: f64,
    pub(crate) fault: Option<EngineFault>,
    /// Workarounds switched off (bit per [`Workaround`]).
    off: u32,
}

/// A workaround of a rapier trap (docs/multibody.md, "Traps"). Each trap test switches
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
    /// Each body's mass properties are the sum of its colliders' (parry's,
    /// each from its shape), added in f64 outside rapier and handed over as
    /// principal values and axes (nalgebra's eigen-decomposition); the
    /// colliders themselves are not inserted (nothing touches, and each
    /// would cost an AABB update and a broad-phase entry every step). Off,
    /// the colliders are inserted and rapier adds them, diagonalising the
    /// sum with glamx's closed-form 3x3 solver, whose absolute threshold
    /// (`d_max < 1e-20` on squared cross products of `I - lambda E`)
    /// returns the x axis as an eigenvector once the inertia is a few 1e-5
    /// kg m^2: a Crazyflie's (2.4e-5) came out 1 % wrong in the compound
    /// body, the paper vehicle's (2e-2) exact.
    OwnInertiaSum,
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
    /// The body drag applied at O, and its airspeed taken there, instead of
    /// at the centre of pressure.
    BodyDragAtO,
    /// Each joint's airspeed for the rotor drag without the rotation's
    /// `w x p` term (the velocity of the centre of mass used for every
    /// joint).
    RotorDragWithoutRotation,
    /// The wind's components taken in {B} instead of {G} (the airspeed
    /// `v - R wind` instead of `v - wind`).
    WindInBodyFrame,
    /// The body drag's sign flipped (`+ rho CdA |v| v / 2`: the air pushes
    /// the vehicle along).
    BodyDragSignFlipped,
    /// The body drag's `|v| v` written `v^2`: it loses its sign and pushes
    /// along -axis whichever way the air flows.
    BodyDragSquared,
}

impl EngineFault {
    /// Every fault of the paper's plant (they act in every scenario with a
    /// payload).
    pub const ALL: [EngineFault; 4] = [
        EngineFault::LeverArmAboutO,
        EngineFault::LastColliderMassDropped,
        EngineFault::ReactionSignFlipped,
        EngineFault::ThrustInWorldFrame,
    ];

    /// Every fault of the air's loads (they act where the vehicle has
    /// drag, and the wind's where there is wind).
    pub const AIR: [EngineFault; 5] = [
        EngineFault::BodyDragAtO,
        EngineFault::RotorDragWithoutRotation,
        EngineFault::WindInBodyFrame,
        EngineFault::BodyDragSignFlipped,
        EngineFault::BodyDragSquared,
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
            // accurate (measured in docs/multibody.md).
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
    /// interval passed to [`quadcog_plant::Plant::advance`] is split into the fewest equal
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
