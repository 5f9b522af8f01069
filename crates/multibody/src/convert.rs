//! Conversions between rapier's glam types and the workspace's nalgebra types.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{Matrix, Rotation, Vector};

pub(crate) fn vec_to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn vec_to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn rot_to_na(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z))
}

pub(crate) fn rot_to_glam(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

pub(crate) fn mat_to_na(m: &Matrix) -> Matrix3<f64> {
    // glam matrices are column-major: x_axis is the first column.
    Matrix3::from_columns(&[vec_to_na(m.x_axis), vec_to_na(m.y_axis), vec_to_na(m.z_axis)])
}
