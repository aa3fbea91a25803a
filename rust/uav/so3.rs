//! SO(3) helpers: the hat and vee maps and the orthonormality defect.

use nalgebra::{Matrix3, Vector3};

/// `hat(w) x = w x x`.
#[inline]
pub fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)
}

/// Inverse of [`hat`]: the axial vector of the skew-symmetric part of `m`
/// (`vee(hat(w)) = w`; for a non-skew `m` the symmetric part is discarded).
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `|| R^T R - I ||_max`, the orthonormality defect of a rotation matrix.
pub fn orthonormality_error(r: &Matrix3<f64>) -> f64 {
    (r.transpose() * r - Matrix3::identity()).amax()
}

/// One Newton-Schulz step `R <- R (3I - R^T R) / 2` back towards SO(3): removes the symmetric
/// (non-orthogonal) part of a small drift to second order without rotating `R`.
#[inline]
pub fn reorthonormalise(r: &Matrix3<f64>) -> Matrix3<f64> {
    r * (Matrix3::identity() * 1.5 - (r.transpose() * r) * 0.5)
}
