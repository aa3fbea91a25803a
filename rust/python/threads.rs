//! `set_num_threads(n)` / `get_num_threads()`: the Python face of the worker threads of the
//! element-wise functions ([`crate::elementwise::pool`]), read from `RAYON_NUM_THREADS` at
//! import.
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

use crate::elementwise::pool::{self, ThreadsError, MAX_THREADS};
use crate::error::{Expected, ParamError};

/// Read `RAYON_NUM_THREADS` now (at import), so that a later change of the variable does not
/// matter, as for rayon.
pub fn init() {
    pool::num_threads();
}

/// Split large element-wise calls over `n` threads from now on.
///
/// The element-wise functions (:func:`fuzzy_map`, :func:`type_reduce`, :func:`region`,
/// :func:`contours`, :func:`gradient`, :func:`aggressiveness`,
/// :func:`alpha_product_for_aggressiveness`) and the :class:`FuzzySystem` methods cut a call
/// of enough work (about 65,536 points of :func:`fuzzy_map`) into spans computed on a pool of
/// ``n`` threads. Every point is computed by the same code whichever thread runs it, so the
/// results are the same bits for every ``n``; 1 is the serial code. At import the count is
/// ``RAYON_NUM_THREADS`` if that is a positive integer, else the number of CPUs the process
/// may run on. :func:`sweep` keeps rayon's global pool (``RAYON_NUM_THREADS`` alone).
///
/// Parameters
/// ----------
/// n : int
///     The number of threads, 1 to 1024. Anything with ``__index__`` (a numpy integer) is
///     read as an int; a bool is not.
///
/// Returns
/// -------
/// None
///
/// Raises
/// ------
/// TypeError
///     If ``n`` is not an int.
/// ValueError
///     If ``n`` is outside 1..1024.
/// RuntimeError
///     If the operating system will not start ``n`` threads.
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> before = it2fpid.get_num_threads()
/// >>> it2fpid.set_num_threads(2)
/// >>> it2fpid.get_num_threads()
/// 2
/// >>> it2fpid.set_num_threads(before)
#[pyfunction]
#[pyo3(signature = (n))]
pub fn set_num_threads(n: &Bound<'_, PyAny>) -> PyResult<()> {
    let out_of_range = || {
        let e = ParamError::formatted(
            "n",
            n.to_string(),
            Expected::IntegerIn(1, MAX_THREADS as u64),
        );
        PyValueError::new_err(format!("set_num_threads: {e}"))
    };
    // an int or anything with `__index__` (numpy integers), as Python reads an index; not a
    // bool
    let not_int = || -> PyResult<PyErr> {
        Ok(PyTypeError::new_err(format!(
            "set_num_threads: n must be an int, got {} of type {}",
            n.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
            n.get_type().name()?
        )))
    };
    let index = if n.is_instance_of::<PyBool>() {
        None
    } else if n.is_instance_of::<PyInt>() {
        Some(n.clone())
    } else if n.hasattr("__index__")? {
        n.call_method0("__index__")
            .ok()
            .filter(|i| i.is_instance_of::<PyInt>())
    } else {
        None
    };
    let Some(index) = index else {
        return Err(not_int()?);
    };
    let threads = match index.extract::<i64>() {
        Ok(v) if (1..=MAX_THREADS as i64).contains(&v) => v as usize,
        _ => return Err(out_of_range()),
    };
    pool::set_num_threads(threads).map_err(|e| match e {
        ThreadsError::OutOfRange(_) => out_of_range(),
        e @ ThreadsError::Refused { .. } => {
            PyRuntimeError::new_err(format!("set_num_threads: {e}"))
        }
    })
}

/// The number of threads the element-wise functions split large calls over.
///
/// Returns
/// -------
/// int
///     The count :func:`set_num_threads` set last; before any call of it, the one read at
///     import (``RAYON_NUM_THREADS`` if a positive integer, else the number of CPUs).
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> it2fpid.get_num_threads() >= 1
/// True
#[pyfunction]
#[pyo3(signature = ())]
pub fn get_num_threads() -> usize {
    pool::num_threads()
}

/// Split calls from `n` units of work on (hidden, for benchmarks; `None`: the default,
/// 65,536 points of `fuzzy_map`, again). The results do not change, only the speed.
#[pyfunction]
#[pyo3(signature = (n))]
pub fn _set_par_min(n: Option<usize>) {
    pool::set_par_min(n);
}
