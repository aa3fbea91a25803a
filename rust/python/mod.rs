//! The one PyO3 binding module (cargo feature `python`), imported as `it2fpid._core`.
//!
//! It only converts: arguments in ([`convert`], [`arrays`] for the ufunc-style functions),
//! results out, core errors to Python exceptions in one place ([`errors`]). Defaults,
//! validation and the maths live in the core; the facts of the paper are exported from it
//! as constants.
//!
//! **Results by pyo3's derive, not serde.** A core result struct converts to the dict Python
//! sees by `#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]` beside its
//! definition (its fields are the keys, in order), numpy fields through `into_py_with`
//! converters ([`crate::pyfield::rows3`], ...), named arrays through the ordered `Named`
//! wrapper. pyo3 is linked anyway and its derive moves a `Vec<f64>` into numpy without a
//! copy, where `pythonize` would add serde and a dependency and build lists of floats; keyword
//! arguments are read by explicit signatures so that `inspect.signature` lists them (as
//! structs of raw values by [`convert::keywords`], converted each under its parameter's name),
//! and named choices by the core's `FromStr` through [`errors::Wrap`].
//!
//! **Docstrings from the stub.** The Python API is documented once, in
//! `python/it2fpid/_core.pyi`; `build.rs` writes each docstring to `$OUT_DIR/doc/<key>.txt`
//! (`fly`, `Tricopter`, `Tricopter.step`) and each item here embeds its own by
//! `#[doc = include_str!(...)]`, so `help()` shows what the stub says.

// the Python docstrings embedded from the stub are numpydoc, which Markdown's lazy
// continuation rules misread (a `>>>` line is no block quote)
#![allow(clippy::doc_lazy_continuation)]

use pyo3::prelude::*;

mod arrays;
mod control;
mod convert;
mod disturbance;
mod errors;
mod fls;
mod fuzzy;
mod gym;
mod interrupt;
mod metrics;
mod robust;
pub(crate) mod sim;
mod study;
mod threads;
mod uav;
mod uncertainty;
mod wind;

#[pymodule]
mod _core {
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::control::{PyFuzzyPid, PyPid, PyVelocityController};
    #[pymodule_export]
    use super::errors::FlightDivergedError;
    #[pymodule_export]
    use super::fls::{_fls_names, _fls_read, _fls_reduce, _fls_write, PyFlsSet, PyFlsSystem};
    #[pymodule_export]
    use super::fuzzy::{
        aggressiveness, alpha_product_for_aggressiveness, contours, fuzzy_map, gradient,
        karnik_mendel, region, type_reduce, PyFuzzySystem,
    };
    #[pymodule_export]
    use super::gym::{PyStepper, PySteppers};
    #[pymodule_export]
    use super::robust::{
        _at_alpha, _benjamini_hochberg, _holm, _linear_null, _ratio_contrast, _robust_evaluate,
        _robust_tune, _slope_trend,
    };
    #[pymodule_export]
    use super::sim::{simulate, PyVelocitySteps, PyWaypoint};
    #[pymodule_export]
    use super::study::{
        _calibrate_phase, _sweep_result, _sweep_rows, calibrate, fly, reproduce, sweep,
    };
    #[pymodule_export]
    use super::threads::{_set_par_min, get_num_threads, set_num_threads};
    #[pymodule_export]
    use super::uav::PyTricopter;
    #[pymodule_export]
    use super::uncertainty::{_montecarlo_result, _montecarlo_runs, _tune_phase, montecarlo, tune};
    #[pymodule_export]
    use super::wind::dryden_gusts;

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_simd_paths.txt"))]
    #[pyfunction]
    fn _simd_paths() -> Vec<&'static str> {
        crate::simd::Level::available()
            .into_iter()
            .map(|l| l.name())
            .collect()
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_simd_path.txt"))]
    #[pyfunction]
    fn _simd_path() -> &'static str {
        crate::simd::selected().name()
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_set_simd_path.txt"))]
    #[pyfunction]
    #[pyo3(signature = (name))]
    fn _set_simd_path(name: Option<&str>) -> PyResult<()> {
        use crate::simd::{set_forced, Level};
        let level = match name {
            None => None,
            Some(n) => Some(Level::from_name(n).ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!(
                    "unknown path {n:?}: one of {:?}",
                    Level::ALL.map(Level::name)
                ))
            })?),
        };
        set_forced(level).map_err(|l| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "this CPU has no {} path (it has {:?})",
                l.name(),
                _simd_paths()
            ))
        })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_set_lanes.txt"))]
    #[pyfunction]
    #[pyo3(signature = (n))]
    fn _set_lanes(n: Option<usize>) {
        crate::sim::study::set_max_lanes(n.unwrap_or(crate::sim::study::DEFAULT_LANES));
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_lanes.txt"))]
    #[pyfunction]
    fn _lanes() -> usize {
        crate::sim::study::max_lanes()
    }

    /// The facts of the paper and the defaults of the study, stated once in the core.
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        let py = m.py();
        // RAYON_NUM_THREADS is read at import, as rayon reads it when its pool starts
        super::threads::init();
        // rust-numpy loads numpy's C API on first use, running Python code; a KeyboardInterrupt
        // landing there would make it panic inside a user's call (Ctrl-C during the first
        // karnik_mendel of a process), so it is loaded here, at import, once
        // (numpy imported first: a numpy that cannot be imported is that ImportError, where
        // rust-numpy's own import would panic)
        py.import("numpy")?;
        let _ = numpy::PyArray1::<f64>::zeros(py, [0], false);
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        let constants = crate::sim::study::Constants::new().into_pyobject(py)?;
        for (name, value) in constants.iter() {
            m.add(name.cast_into::<pyo3::types::PyString>()?, value)?;
        }
        Ok(())
    }
}
