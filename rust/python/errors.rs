//! The one place where core errors become Python exceptions (like polars' `error.rs`).
//!
//! * [`ParamError`], [`FuzzyError`], an infeasible hover: `ValueError`, the message naming the
//!   parameter and its value;
//! * a divergence: [`FlightDivergedError`], a `ValueError` subclass of module `it2fpid` (so it
//!   pickles back from a worker process);
//! * a failing Python velocity source: the original exception, kept by the source itself.
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::error::{Expected, ParamError, UnknownName};
use crate::fuzzy::FuzzyError;
use crate::sim::FlightError;
use crate::uav::VehicleError;

pyo3::create_exception!(
    it2fpid,
    FlightDivergedError,
    PyValueError,
    include_str!(concat!(env!("OUT_DIR"), "/doc/FlightDivergedError.txt"))
);

impl From<ParamError> for PyErr {
    fn from(e: ParamError) -> Self {
        PyValueError::new_err(e.to_string())
    }
}

impl From<FuzzyError> for PyErr {
    fn from(e: FuzzyError) -> Self {
        match e {
            FuzzyError::OutOfMemory { .. } => {
                pyo3::exceptions::PyMemoryError::new_err(e.to_string())
            }
            _ => PyValueError::new_err(e.to_string()),
        }
    }
}

impl From<VehicleError> for PyErr {
    fn from(e: VehicleError) -> Self {
        FlightError::from(e).into()
    }
}

impl From<FlightError> for PyErr {
    fn from(e: FlightError) -> Self {
        match e {
            FlightError::Diverged(_) => FlightDivergedError::new_err(e.to_string()),
            // only reachable if a core loop was cancelled without a Python signal
            FlightError::Interrupted { .. } => {
                pyo3::exceptions::PyKeyboardInterrupt::new_err(e.to_string())
            }
            // a Python source keeps its own exception and re-raises it; this is the fallback
            _ => PyValueError::new_err(e.to_string()),
        }
    }
}

/// A `TypeError` for an argument of the wrong type: names it and shows its `repr`.
pub fn type_error(name: &str, obj: &Bound<'_, PyAny>, expected: &str) -> PyErr {
    PyTypeError::new_err(format!("{name} must be {expected}, got {}", repr(obj)))
}

/// A `TypeError` for an unknown keyword argument, listing the known ones.
pub fn unknown_keyword(function: &str, key: &str, known: &[&str]) -> PyErr {
    PyTypeError::new_err(format!(
        "{function}() got an unexpected keyword argument {key:?}; expected one of {known:?}"
    ))
}

/// A named choice of the core (any `FromStr` whose error is [`UnknownName`]) read from a
/// Python `str`, as polars reads its enums: a non-str is a `TypeError`, an unknown name the
/// core's `ValueError`, both naming the parameter.
pub struct Wrap<T>(pub T);

impl<T: std::str::FromStr<Err = UnknownName>> Wrap<T> {
    /// The choice `v` names, for parameter `name`.
    pub fn arg(v: &Bound<'_, PyAny>, name: &'static str) -> PyResult<T> {
        let s: String = v.extract().map_err(|_| type_error(name, v, "a str"))?;
        s.parse().map_err(|e: UnknownName| e.named(name).into())
    }

    /// [`Wrap::arg`] of an optional argument; absent or `None` is `None`.
    pub fn opt<'a, 'py: 'a>(
        v: impl Into<Option<&'a Bound<'py, PyAny>>>,
        name: &'static str,
    ) -> PyResult<Option<T>> {
        v.into()
            .filter(|v| !v.is_none())
            .map(|v| Self::arg(v, name))
            .transpose()
    }
}

/// The `ValueError` for the first of `alpha1` and `alpha2` given beside a system, whose sets
/// carry their own FOU: the parameter, its value and `why`.
pub fn refuse_alphas(alphas: [Option<&Bound<'_, PyAny>>; 2], why: &'static str) -> PyResult<()> {
    for (v, name) in alphas.into_iter().zip(["alpha1", "alpha2"]) {
        if let Some(v) = v.filter(|v| !v.is_none()) {
            let e = ParamError::formatted(name, repr(v), Expected::Custom(why.into()));
            return Err(e.into());
        }
    }
    Ok(())
}

/// `repr(obj)`, shortened to 80 characters.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    let r = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unrepresentable>".to_owned());
    if r.chars().count() > 80 {
        format!("{}...", r.chars().take(77).collect::<String>())
    } else {
        r
    }
}
