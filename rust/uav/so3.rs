//! SO(3) helpers: the hat and vee maps and the orthonormality defect.

use nalgebra::{Matrix3, Vector3};

use crate::lanes::{mul, Real};

/// `hat(w) x = w x x`.
#[inline(always)]
pub fn hat<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -w[2], w[1], w[2], z, -w[0], -w[1], w[0], z)
}

/// Inverse of [`hat`]: the axial vector of the skew-symmetric part of `m`
/// (`vee(hat(w)) = w`; for a non-skew `m` the symmetric part is discarded).
#[inline(always)]
pub fn vee<T: Real>(m: &Matrix3<T>) -> Vector3<T> {
    let half = T::splat(0.5);
    Vector3::new(
        half * (m[(2, 1)] - m[(1, 2)]),
        half * (m[(0, 2)] - m[(2, 0)]),
        half * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `|| R^T R - I ||_max`, the orthonormality defect of a rotation matrix.
pub fn orthonormality_error(r: &Matrix3<f64>) -> f64 {
    (r.transpose() * r - Matrix3::identity()).amax()
}

/// One Newton-Schulz step `R <- R (3I - R^T R) / 2` back towards SO(3): removes the symmetric
/// (non-orthogonal) part of a small drift to second order without rotating `R`.
#[inline(always)]
pub fn reorthonormalise<T: Real>(r: &Matrix3<T>) -> Matrix3<T> {
    // `1.5 I - (R^T R) / 2` with each of its six distinct entries formed once: entry (i, j) of
    // nalgebra's `R^T R` is `(r_0i r_0j + r_1i r_1j) + r_2i r_2j` (the rows in order), and
    // products and sums of two commute exactly, so the product is symmetric to the bit and
    // these are its bits
    let s = |i: usize, j: usize, d: f64| {
        T::splat(d)
            - ((r[(0, i)] * r[(0, j)] + r[(1, i)] * r[(1, j)]) + r[(2, i)] * r[(2, j)])
                * T::splat(0.5)
    };
    let (s00, s11, s22) = (s(0, 0, 1.5), s(1, 1, 1.5), s(2, 2, 1.5));
    let (s01, s02, s12) = (s(0, 1, 0.0), s(0, 2, 0.0), s(1, 2, 0.0));
    mul(
        r,
        &Matrix3::new(s00, s01, s02, s01, s11, s12, s02, s12, s22),
    )
}
