//! Each vehicle part as parry shapes carrying its mass.
//!
//! Shape-derived parts get only their mass (`ColliderBuilder::mass`): parry
//! computes the inertia from the geometry, independently of the vehicle
//! crate's formulas, and the tests compare the two. The hollow square tube
//! is built exactly as four wall cuboids whose masses are proportional to
//! their cross-section areas. A part turned by its file's `orientation`
//! has its shape turned with it. Parts with an explicit inertia (the
//! paper's centre body, a full tensor read from a URDF), point masses (the
//! payload, a part like any other) and parts without a shape get explicit
//! mass properties: principal values and axes, expressed in the collider's
//! own axes (rapier reads them there). Every part, the payload included,
//! goes through [`part_colliders`].

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};
use quadcog_vehicle::{Axis, Part, ShapeSpec};
use rapier3d_f64::prelude::*;

use crate::convert::{mat_to_na, rot_to_glam, rot_to_na, vec_to_glam, vec_to_na};
use crate::options::{MultibodyOptions, Workaround};

/// Radius of the ball that stands for a point mass (the payload): only for
/// looks, it carries an explicit zero inertia.
const POINT_BALL_RADIUS: f64 = 0.01;

/// Rotation that takes parry's cylinder axis (local y) onto `axis` of {B}.
fn cylinder_rotation(axis: Axis) -> Rotation {
    match axis {
        Axis::X => Rotation::from_rotation_z(-FRAC_PI_2),
        Axis::Y => Rotation::IDENTITY,
        Axis::Z => Rotation::from_rotation_x(FRAC_PI_2),
    }
}

fn unit(axis: usize) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    v[axis] = 1.0;
    v
}

/// The principal moments of `I` and the rotation from its principal axes
/// to {B}: a diagonal tensor as it is (no eigen-solver: rapier's own loses
/// ~1e-9 relative on a repeated eigenvalue, as the paper centre's Ixx =
/// Iyy), else nalgebra's symmetric eigen-decomposition, made right-handed.
pub(crate) fn principal_frame(I: &Matrix3<f64>) -> (Vector, Rotation) {
    let off = [I[(0, 1)], I[(0, 2)], I[(1, 2)]];
    if off.iter().all(|&x| x == 0.0) {
        return (Vector::new(I[(0, 0)], I[(1, 1)], I[(2, 2)]), Rotation::IDENTITY);
    }
    let eigen = SymmetricEigen::new(*I);
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    let e = eigen.eigenvalues;
    (Vector::new(e[0], e[1], e[2]), rot_to_glam(&q))
}

/// Colliders for `part`, posed relative to a body whose frame is {B}
/// translated by `-p_OF_B` (the body origin F sits at `p_OF_B` in {B}).
/// A shape is posed in the part's frame A (`R_BA`); a part without a shape
/// is a small ball carrying its explicit mass properties.
/// `options` says which workarounds are on ([`Workaround::ColliderMassSet`],
/// [`Workaround::InertiaInColliderAxes`]).
pub(crate) fn part_colliders(
    part: &Part,
    p_OF_B: &Vector3<f64>,
    options: &MultibodyOptions,
) -> Vec<ColliderBuilder> {
    let p_FAcm_B = part.p_OAcm_B - p_OF_B;
    let R_BA_na = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(part.R_BA));
    let R_BA = rot_to_glam(&R_BA_na);
    // A collider at `offset_A` from the part's centre, turned by
    // `rotation_A`, both in A.
    let at = |builder: ColliderBuilder, offset_A: Vector3<f64>, rotation_A: Rotation| {
        builder.position(Pose::from_parts(vec_to_glam(&(p_FAcm_B + R_BA_na * offset_A)), R_BA * rotation_A))
    };
    // A collider whose mass is not set gets density 1 and adds mass.
    let with_mass = |builder: ColliderBuilder, mass: f64| {
        if options.uses(Workaround::ColliderMassSet) { builder.mass(mass) } else { builder }
    };
    let explicit = |builder: ColliderBuilder, rotation_A: Rotation| {
        // Rapier reads the principal frame in the collider's own axes: the
        // principal axes in {B}, seen from the collider turned by
        // R_BA rotation_A.
        let (principal, principal_B) = principal_frame(&part.I_Acm_B);
        let frame = if options.uses(Workaround::InertiaInColliderAxes) {
            (R_BA * rotation_A).inverse() * principal_B
        } else {
            principal_B
        };
        at(builder, Vector3::zeros(), rotation_A).mass_properties(
            MassProperties::with_principal_inertia_frame(Vector::ZERO, part.mass, principal, frame),
        )
    };
    let Some(shape) = &part.shape else {
        return vec![explicit(ColliderBuilder::ball(POINT_BALL_RADIUS), Rotation::IDENTITY)];
    };
    match (shape, part.explicit_inertia) {
        (ShapeSpec::Cylinder { radius, height, axis }, explicit_inertia) => {
            let rotation = cylinder_rotation(*axis);
            let builder = ColliderBuilder::cylinder(height / 2.0, *radius);
            if explicit_inertia {
                vec![explicit(builder, rotation)]
            } else {
                vec![with_mass(at(builder, Vector3::zeros(), rotation), part.mass)]
            }
        }
        (ShapeSpec::Brick { size }, false) => {
            vec![with_mass(
                at(
                    ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
                    Vector3::zeros(),
                    Rotation::IDENTITY,
                ),
                part.mass,
            )]
        }
        (ShapeSpec::Brick { size }, true) => {
            vec![explicit(
                ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
                Rotation::IDENTITY,
            )]
        }
        (ShapeSpec::SquareTube { length, side, wall, axis }, false) => {
            let a = axis.index();
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let inner = side - 2.0 * wall;
            let area = side * side - inner * inner;
            let offset = (side - wall) / 2.0;
            // Two walls of full width across b, two of inner width across c.
            let mut walls = Vec::new();
            for (across, along, width) in [(b, c, *side), (c, b, inner)] {
                let mut half = Vector3::zeros();
                half[a] = length / 2.0;
                half[across] = wall / 2.0;
                half[along] = width / 2.0;
                let mass = part.mass * wall * width / area;
                for sign in [-1.0, 1.0] {
                    let cuboid = ColliderBuilder::cuboid(half.x, half.y, half.z);
                    walls.push(with_mass(
                        at(cuboid, unit(across) * (sign * offset), Rotation::IDENTITY),
                        mass,
                    ));
                }
            }
            walls
        }
        (ShapeSpec::SquareTube { length, side, axis, .. }, true) => {
            let mut half = Vector3::from_element(side / 2.0);
            half[axis.index()] = length / 2.0;
            vec![explicit(ColliderBuilder::cuboid(half.x, half.y, half.z), Rotation::IDENTITY)]
        }
        (ShapeSpec::Point, _) => {
            vec![explicit(ColliderBuilder::ball(POINT_BALL_RADIUS), Rotation::IDENTITY)]
        }
    }
}

/// One collider's mass, centre of mass and inertia about that centre, in
/// the frame of the body it belongs to: parry's, from its shape (or its
/// explicit values). With [`Workaround::OwnInertiaSum`] a body gets the
/// [`Share::total`] of its colliders' shares instead of the colliders:
/// rapier's own sum goes through glamx's eigen-solver, which fails on
/// small inertias (docs/multibody.md).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Share {
    mass: f64,
    p_FAcm: Vector3<f64>,
    I_Acm: Matrix3<f64>,
}

impl Share {
    /// The share of the collider `builder` would build.
    pub(crate) fn of(builder: &ColliderBuilder) -> Self {
        let built = builder.clone().build();
        let mp = built.mass_properties();
        let pose = built.position();
        let R = rot_to_na(pose.rotation).to_rotation_matrix().into_inner();
        Self {
            mass: mp.mass(),
            p_FAcm: vec_to_na(pose.transform_point(mp.local_com)),
            I_Acm: R * mat_to_na(&mp.reconstruct_inertia_matrix()) * R.transpose(),
        }
    }

    /// The sum of `shares`, summed in f64 and given as principal values and
    /// axes (nalgebra's eigen-decomposition, or a diagonal as it is).
    pub(crate) fn total<'s>(shares: impl Iterator<Item = &'s Share>) -> MassProperties {
        let mut acc = quadcog_vehicle::mass::MassAccumulator::default();
        for s in shares {
            acc.add(s.mass, &s.p_FAcm, &s.I_Acm);
        }
        let total = acc.finish();
        let (principal, frame) = principal_frame(&total.I_C_B);
        MassProperties::with_principal_inertia_frame(vec_to_glam(&total.p_OC_B), total.mass, principal, frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::{mat_to_na, rot_to_na, vec_to_na};
    use quadcog_vehicle::Vehicle;

    /// A handful of products of order-one numbers: a few ulps.
    const PARRY_RELATIVE: f64 = 1e-14;
    /// A sum of one to four masses, and centres that cancel exactly up to
    /// an ulp or two.
    const ONE_ULP_SCALE: f64 = 1e-15;

    /// Each part's parry colliders (the tube's four walls, explicit inertia
    /// in the collider's axes) carry exactly the vehicle crate's mass and
    /// inertia about the part's centre: parry's own shape formulas agree
    /// with ours, to rounding.
    #[test]
    fn colliders_reproduce_part_mass_properties() {
        let payload = quadcog_testkit::lateral_payload();
        let vehicle = Vehicle::paper().with_payload(&payload);
        assert_eq!(vehicle.parts().len(), Vehicle::paper().parts().len() + 1, "the payload is a part");
        for part in vehicle.parts() {
            let mut acc = quadcog_vehicle::mass::MassAccumulator::default();
            let options = MultibodyOptions::new(crate::Assembly::Compound);
            for c in part_colliders(part, &part.p_OAcm_B, &options) {
                let c = c.build();
                let mp = c.mass_properties();
                let pose = c.position();
                let R = rot_to_na(pose.rotation).to_rotation_matrix().into_inner();
                let com = vec_to_na(pose.transform_point(mp.local_com));
                acc.add(mp.mass(), &com, &(R * mat_to_na(&mp.reconstruct_inertia_matrix()) * R.transpose()));
            }
            let m = acc.finish();
            let scale = part.I_Acm_B.amax().max(1e-30);
            assert!(
                (m.I_O_B - part.I_Acm_B).amax() <= PARRY_RELATIVE * scale,
                "{}: {} vs {}",
                part.name,
                m.I_O_B,
                part.I_Acm_B
            );
            assert!((m.mass - part.mass).abs() <= ONE_ULP_SCALE * part.mass, "{}", part.name);
            assert!(m.p_OC_B.amax() <= ONE_ULP_SCALE, "{}: centre {}", part.name, m.p_OC_B);
        }
    }
}
