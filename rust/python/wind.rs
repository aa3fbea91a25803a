//! Turbulence from Python: `dryden_gusts`.
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use super::convert::{f64_args, int_arg, opt_int_arg, triple_arg};
use super::errors::Wrap;
use super::interrupt::interruptible;
use crate::uav::wind::{self, Dryden, Intensity, MAX_GUST_SAMPLES};

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/dryden_gusts.txt"))]
#[pyfunction]
#[pyo3(signature = (
    n, dt, *, airspeed, altitude, intensity=None, sigma=None, length_scales=None, seed=None
))]
#[allow(clippy::too_many_arguments)]
pub fn dryden_gusts<'py>(
    py: Python<'py>,
    n: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    airspeed: &Bound<'py, PyAny>,
    altitude: &Bound<'py, PyAny>,
    intensity: Option<&Bound<'py, PyAny>>,
    sigma: Option<&Bound<'py, PyAny>>,
    length_scales: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = int_arg(n, "n", 0, MAX_GUST_SAMPLES as u64)? as usize;
    f64_args!(dt, airspeed, altitude);
    let intensity = match intensity.filter(|v| !v.is_none()) {
        None => Intensity::Light,
        Some(v) => Wrap::arg(v, "intensity")?,
    };
    let triple = |v: Option<&Bound<'py, PyAny>>, name: &str| -> PyResult<Option<[f64; 3]>> {
        v.map(|v| triple_arg(v, name)).transpose()
    };
    let sigma = triple(sigma, "sigma")?;
    let length = triple(length_scales, "length_scales")?;
    let seed = opt_int_arg(seed, "seed", 0, u64::MAX)?.unwrap_or(0);
    let field = Dryden::low_altitude(airspeed, altitude, intensity, sigma, length)?;
    let samples = interruptible(py, |c| {
        wind::dryden_gusts(n, dt, &field, seed, &|| c.is_cancelled())
    })??;
    let Some(samples) = samples else {
        return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(()));
    };
    Ok(PyArray1::from_vec(py, samples).reshape([n, 3])?.into_any())
}
