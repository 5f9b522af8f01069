//! Mass properties of shapes and of the composite vehicle about the body
//! origin O.
//!
//! Each part A's inertia about its own centre of mass `Acm` comes from its
//! shape (or an explicit value) and is moved to O by the parallel-axis
//! theorem `I_O = I_Acm + m (|p|^2 E - p p^T)` with `p = p_OAcm_B`. Summing over the parts
//! gives the mass, the first moment and the full inertia tensor about O, from
//! which the CoG `p_OC_B` and the inertia about the CoG follow.

use nalgebra::{Matrix3, Vector3};

use crate::description::{Axis, ShapeSpec};

/// Mass, centre of gravity and inertia of a rigid body or assembly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass, kg.
    pub mass: f64,
    /// Centre of gravity C measured from the body origin O, in {B}, m
    /// (the paper's `r_G`).
    pub p_OC_B: Vector3<f64>,
    /// Inertia tensor about O, in {B}, kg m^2 (products of inertia included).
    pub I_O_B: Matrix3<f64>,
    /// Inertia tensor about the CoG C, in {B}, kg m^2.
    pub I_C_B: Matrix3<f64>,
}

/// `|p|^2 E - p p^T`: the inertia of a unit point mass at `p` about the origin.
pub fn point_inertia(p: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * p.norm_squared() - p * p.transpose()
}

/// Accumulates parts; [`MassAccumulator::finish`] gives the composite.
#[derive(Debug, Clone, Copy)]
pub struct MassAccumulator {
    mass: f64,
    first_moment_B: Vector3<f64>,
    I_O_B: Matrix3<f64>,
}

impl Default for MassAccumulator {
    fn default() -> Self {
        Self { mass: 0.0, first_moment_B: Vector3::zeros(), I_O_B: Matrix3::zeros() }
    }
}

impl MassAccumulator {
    /// Adds a body of mass `mass` whose centre of mass is at `p_OAcm_B` and whose
    /// inertia about that centre is `I_Acm_B`.
    pub fn add(&mut self, mass: f64, p_OAcm_B: &Vector3<f64>, I_Acm_B: &Matrix3<f64>) {
        self.mass += mass;
        self.first_moment_B += p_OAcm_B * mass;
        self.I_O_B += I_Acm_B + point_inertia(p_OAcm_B) * mass;
    }

    /// The composite mass properties. The mass must be positive.
    pub fn finish(&self) -> MassProperties {
        let p_OC_B = self.first_moment_B / self.mass;
        let I_C_B = self.I_O_B - point_inertia(&p_OC_B) * self.mass;
        MassProperties { mass: self.mass, p_OC_B, I_O_B: self.I_O_B, I_C_B }
    }
}

/// Principal inertia about the centre of a shape of uniform density and mass
/// `mass`, along the {B} axes `[Ixx, Iyy, Izz]`, kg m^2.
///
/// - solid cylinder: `m r^2 / 2` about its axis, `m (3 r^2 + h^2) / 12` across;
/// - square tube of side `s`, wall `t`, inner side `b = s - 2t` (outer box
///   minus inner box): `m (s^2 + b^2) / 6` about its axis,
///   `m (L^2 + s^2 + b^2) / 12` across;
/// - brick: `m (ly^2 + lz^2) / 12` and its permutations;
/// - point: zero.
pub fn shape_principal_inertia(shape: &ShapeSpec, mass: f64) -> [f64; 3] {
    match *shape {
        ShapeSpec::Cylinder { radius, height, axis } => along_axis(
            axis,
            mass * radius * radius / 2.0,
            mass * (3.0 * radius * radius + height * height) / 12.0,
        ),
        ShapeSpec::SquareTube { length, side, wall, axis } => {
            let inner = side - 2.0 * wall;
            let s2_b2 = side * side + inner * inner;
            along_axis(axis, mass * s2_b2 / 6.0, mass * (length * length + s2_b2) / 12.0)
        }
        ShapeSpec::Brick { size: [lx, ly, lz] } => [
            mass * (ly * ly + lz * lz) / 12.0,
            mass * (lx * lx + lz * lz) / 12.0,
            mass * (lx * lx + ly * ly) / 12.0,
        ],
        ShapeSpec::Point => [0.0; 3],
    }
}

fn along_axis(axis: Axis, about_axis: f64, across: f64) -> [f64; 3] {
    let mut principal = [across; 3];
    principal[axis.index()] = about_axis;
    principal
}

/// True when principal moments `[I1, I2, I3]` satisfy the triangle inequality
/// `Ii <= Ij + Ik`, which every real mass distribution does. Equality (a thin
/// rod or plate) is allowed up to rounding.
pub fn satisfies_triangle_inequality(principal: &[f64; 3]) -> bool {
    // Rounding slack: a few ulps of the largest sum.
    let slack = 8.0 * f64::EPSILON * principal.iter().sum::<f64>();
    (0..3).all(|i| principal[i] <= principal[(i + 1) % 3] + principal[(i + 2) % 3] + slack)
}

/// The velocities of O just after a point mass at rest in {G} attaches
/// rigidly (a perfectly inelastic impulsive grasp): linear momentum and
/// angular momentum about the point of {G} that coincides with O are
/// conserved. With the spatial mass matrix about O,
/// `M = [[m E, -m S(r_C)], [m S(r_C), I_O]]` (`S(a) b = a x b`), the
/// momentum of the vehicle moving with `(v_O, w)` is `M (v_O, w)` (`m v_C`
/// and `I_O w + m r_C x v_O`); the payload at rest adds none. So
/// `M_after (v_O', w') = M_before (v_O, w)`. Everything in {B}; the
/// attitude and the position of O do not jump.
pub fn grasp_velocities(
    before: &MassProperties,
    after: &MassProperties,
    v_GO_B: &Vector3<f64>,
    w_GB_B: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let momentum = |m: &MassProperties, v: &Vector3<f64>, w: &Vector3<f64>| {
        (m.mass * (v + w.cross(&m.p_OC_B)), m.I_O_B * w + m.mass * m.p_OC_B.cross(v))
    };
    let (P, H) = momentum(before, v_GO_B, w_GB_B);
    let S = after.p_OC_B.cross_matrix() * after.mass;
    let mut M = nalgebra::Matrix6::zeros();
    M.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * after.mass));
    M.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-S));
    M.fixed_view_mut::<3, 3>(3, 0).copy_from(&S);
    M.fixed_view_mut::<3, 3>(3, 3).copy_from(&after.I_O_B);
    let rhs = nalgebra::Vector6::new(P.x, P.y, P.z, H.x, H.y, H.z);
    let nu = M.cholesky().expect("a vehicle's spatial mass matrix is positive definite").solve(&rhs);
    (Vector3::new(nu[0], nu[1], nu[2]), Vector3::new(nu[3], nu[4], nu[5]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Two ways of computing an inertia from the same numbers (a difference
    /// of two boxes against the tube formula): a few ulps, relative.
    const FORMULA_RELATIVE: f64 = 1e-12;
    /// One product against its decimal value: one ulp, relative.
    const ONE_ULP: f64 = 1e-15;

    #[test]
    fn tube_equals_outer_minus_inner_brick() {
        // Direct difference of two solid boxes of the same density.
        let (length, side, wall, mass) = (0.66, 0.010, 0.001, 0.02376);
        let inner = side - 2.0 * wall;
        let density = mass / (length * (side * side - inner * inner));
        let m_out = density * length * side * side;
        let m_in = density * length * inner * inner;
        let outer = shape_principal_inertia(&ShapeSpec::Brick { size: [length, side, side] }, m_out);
        let hole = shape_principal_inertia(&ShapeSpec::Brick { size: [length, inner, inner] }, m_in);
        let tube =
            shape_principal_inertia(&ShapeSpec::SquareTube { length, side, wall, axis: Axis::X }, mass);
        for i in 0..3 {
            assert_relative_eq!(tube[i], outer[i] - hole[i], max_relative = FORMULA_RELATIVE);
        }
    }

    #[test]
    fn cylinder_axis_is_respected() {
        let z =
            shape_principal_inertia(&ShapeSpec::Cylinder { radius: 0.1, height: 0.3, axis: Axis::Z }, 2.0);
        let x =
            shape_principal_inertia(&ShapeSpec::Cylinder { radius: 0.1, height: 0.3, axis: Axis::X }, 2.0);
        assert_relative_eq!(z[2], 2.0 * 0.1 * 0.1 / 2.0, max_relative = ONE_ULP);
        assert_eq!(x[0], z[2]);
        assert_eq!(x[1], z[0]);
    }

    #[test]
    fn triangle_inequality() {
        assert!(satisfies_triangle_inequality(&[1.0, 1.0, 2.0]));
        assert!(satisfies_triangle_inequality(&[0.0, 0.0, 0.0]));
        assert!(!satisfies_triangle_inequality(&[0.00248, 0.00248, 0.01157]));
    }
}
