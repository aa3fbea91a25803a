//! The one set of parameter checks. Each returns the value on success, so constructors read
//! `mass: check::positive("mass", mass)?`, and a [`ParamError`] naming the parameter otherwise.
use std::borrow::Cow;

use nalgebra::{Matrix3, SMatrix};

use crate::error::{Expected, ParamError};

type Name = Cow<'static, str>;

fn test<N: Into<Name>>(name: N, x: f64, ok: bool, expected: Expected) -> Result<f64, ParamError> {
    if ok {
        Ok(x)
    } else {
        Err(ParamError::new(name, x, expected))
    }
}

/// `x` is finite.
#[inline]
pub fn finite<N: Into<Name>>(name: N, x: f64) -> Result<f64, ParamError> {
    test(name, x, x.is_finite(), Expected::Finite)
}

/// `x` is finite and `> 0` (steps, masses, time constants).
#[inline]
pub fn positive<N: Into<Name>>(name: N, x: f64) -> Result<f64, ParamError> {
    test(name, x, x.is_finite() && x > 0.0, Expected::Positive)
}

/// `x` is finite and `>= 0` (gains, limits).
#[inline]
pub fn non_negative<N: Into<Name>>(name: N, x: f64) -> Result<f64, ParamError> {
    test(name, x, x.is_finite() && x >= 0.0, Expected::NonNegative)
}

/// `x` is in `(0, 1]` (the FOU parameters of eq. 10).
#[inline]
pub fn unit_interval<N: Into<Name>>(name: N, x: f64) -> Result<f64, ParamError> {
    test(name, x, x > 0.0 && x <= 1.0, Expected::UnitInterval)
}

/// `x` is finite and `>= bound`.
#[inline]
pub fn at_least<N: Into<Name>>(name: N, x: f64, bound: f64) -> Result<f64, ParamError> {
    test(
        name,
        x,
        x.is_finite() && x >= bound,
        Expected::AtLeast(bound),
    )
}

/// Every element is finite; the error shows the whole array (row-major).
pub fn all_finite<N: Into<Name>>(name: N, xs: &[f64]) -> Result<(), ParamError> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ParamError::new(name, xs, Expected::Finite))
    }
}

/// Every element of a matrix is finite; the error shows it row by row.
pub fn matrix_finite<N: Into<Name>, const R: usize, const C: usize>(
    name: N,
    m: &SMatrix<f64, R, C>,
) -> Result<(), ParamError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ParamError::formatted(name, rows(m), Expected::Finite))
    }
}

/// Finite and strictly increasing.
pub fn increasing<N: Into<Name>>(name: N, xs: &[f64]) -> Result<(), ParamError> {
    if xs.iter().all(|x| x.is_finite()) && xs.windows(2).all(|w| w[0] < w[1]) {
        Ok(())
    } else {
        Err(ParamError::new(name, xs, Expected::Increasing))
    }
}

/// An orthonormal matrix with determinant +1 (within `tol` on `R^T R - I`).
pub fn rotation<N: Into<Name>>(name: N, r: &Matrix3<f64>, tol: f64) -> Result<(), ParamError> {
    let defect = (r.transpose() * r - Matrix3::identity()).amax();
    if r.iter().all(|x| x.is_finite()) && defect <= tol && r.determinant() > 0.0 {
        Ok(())
    } else {
        Err(ParamError::formatted(
            name,
            rows(r),
            Expected::Custom(
                format!("must be a rotation matrix (R^T R = I within {tol:e}, det R = +1)").into(),
            ),
        ))
    }
}

/// `[[row 0], [row 1], ...]`: the Python/numpy reading order, unlike nalgebra's column-major
/// `Debug`.
pub fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> String {
    let r: Vec<Vec<f64>> = (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect();
    format!("{r:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_accept_their_domain_and_name_the_rest() {
        assert_eq!(positive("dt", 0.01), Ok(0.01));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = positive("dt", bad).unwrap_err();
            assert_eq!((e.name.as_ref(), e.expected), ("dt", Expected::Positive));
        }
        assert!(non_negative("kp", 0.0).is_ok() && non_negative("kp", -0.0).is_ok());
        assert!(non_negative("kp", -1e-300).is_err());
        assert!(unit_interval("alpha1", 1.0).is_ok() && unit_interval("alpha1", 0.0).is_err());
        assert!(unit_interval("alpha1", f64::NAN).is_err());
        assert!(finite("x", f64::NEG_INFINITY).is_err());
        assert!(at_least("n", 2.0, 2.0).is_ok() && at_least("n", 1.9, 2.0).is_err());
        assert!(increasing("t", &[0.0, 1.0]).is_ok() && increasing("t", &[1.0, 1.0]).is_err());
        assert!(all_finite("w", &[1.0, f64::NAN]).is_err());
        assert!(rotation("R", &Matrix3::identity(), 1e-6).is_ok());
        assert!(rotation("R", &(-Matrix3::<f64>::identity()), 1e-6).is_err());
        let m = nalgebra::Matrix2::new(1.0, 2.0, 3.0, 4.0);
        assert_eq!(rows(&m), "[[1.0, 2.0], [3.0, 4.0]]");
    }
}
