//! The one PyO3 binding module (cargo feature `python`), imported as `it2fpid._core`.
//!
//! It only converts: array-likes in (any real dtype, broadcast like a ufunc), float64 arrays out,
//! typed Rust errors out as `ValueError`s naming the parameter. The maths lives in the core.
use pyo3::prelude::*;

mod arrays;
mod control;
mod fuzzy;
mod sim;
mod study;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    fuzzy::register(m)?;
    sim::register(m)?;
    study::register(m)?;
    control::register(m)?;
    Ok(())
}
