//! Field converters of the core's result structs (feature `python`): the functions their
//! `#[pyo3(into_py_with = ...)]` attributes name. A leaf below `sim`, so that the core's
//! structs convert by derive without naming the binding above them.
use std::borrow::Cow;

use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

/// An axis index (0, 1, 2) by name ("x", "y", "z"): a field converter of the derived dicts.
pub fn axis_name<'py>(i: Cow<'_, usize>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    Ok(pyo3::types::PyString::new(py, ["x", "y", "z"][*i % 3]).into_any())
}

/// A float, or `None` when it is not finite (JSON has no infinity): a field converter of the
/// derived dicts.
pub fn finite_or_none<'py>(x: Cow<'_, f64>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match Some(*x).filter(|x| x.is_finite()) {
        Some(x) => pyo3::types::PyFloat::new(py, x).into_any(),
        None => py.None().into_bound(py),
    })
}

/// A dict, or an empty one for `None`: a field converter of the derived dicts whose key is
/// always a dict.
pub fn dict_or_empty<'py, T>(v: Cow<'_, Option<T>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>
where
    T: Clone + IntoPyObject<'py>,
{
    match v.into_owned() {
        Some(d) => d.into_bound_py_any(py),
        None => Ok(pyo3::types::PyDict::new(py).into_any()),
    }
}

/// A flat row-major buffer as a numpy array of rows of shape `row` (moved, not copied): the
/// field converters of the derived [`crate::sim::SimLog`] dict.
// the derive hands an owned field as `Cow::Owned(Vec)`: taking it whole moves the buffer
#[allow(clippy::owned_cow)]
fn rows<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>, row: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let data = v.into_owned();
    let width: usize = row.iter().product();
    let mut shape = vec![data.len() / width.max(1)];
    shape.extend_from_slice(row);
    let a = numpy::PyArray1::from_vec(py, data);
    if row.is_empty() {
        Ok(a.into_any())
    } else {
        Ok(numpy::PyArrayMethods::reshape(&a, shape)?.into_any())
    }
}

/// `n` samples as an array of shape `(n,)`.
#[allow(clippy::owned_cow)]
pub fn column<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    rows(v, py, &[])
}

/// `n x 3` samples as an array of shape `(n, 3)`.
#[allow(clippy::owned_cow)]
pub fn rows3<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    rows(v, py, &[3])
}

/// `n x 6` samples as an array of shape `(n, 6)`.
#[allow(clippy::owned_cow)]
pub fn rows6<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    rows(v, py, &[6])
}

/// `n` observations of a stepper as an array of shape `(n, 21)` (the stepper's
/// `OBSERVATION_LEN`, written out: this leaf names nothing of `sim`).
#[allow(clippy::owned_cow)]
pub fn observations<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    rows(v, py, &[21])
}

/// `n x 3 x 3` samples as an array of shape `(n, 3, 3)`.
#[allow(clippy::owned_cow)]
pub fn rows3x3<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    rows(v, py, &[3, 3])
}

/// `n x 10` samples as an array of shape `(n, 10)` (the navigation filter's covariance diagonal).
#[allow(clippy::owned_cow)]
pub fn rows10<'py>(v: Cow<'_, Vec<f64>>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    rows(v, py, &[10])
}
