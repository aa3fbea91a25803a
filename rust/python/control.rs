//! Bindings of the single-axis controllers of Fig. 2: step them from Python (e.g. in a ROS node).
use pyo3::prelude::*;

use super::sim::to_py_err;
use crate::control::fpid::check_step;
use crate::control::{AxisController, AxisOptions, Fpid, FpidGains, Pid};
use crate::fuzzy::Fou;

fn options(integral_limit: Option<f64>, derivative_filter: Option<f64>) -> PyResult<AxisOptions> {
    let o = AxisOptions {
        integral_limit,
        derivative_filter,
    };
    o.validate().map_err(to_py_err)?;
    Ok(o)
}

/// A NaN or infinite error would poison the integral for good: rejected, state untouched.
fn check_inputs(e: f64, de: f64, dt: f64) -> PyResult<()> {
    check_step(dt).map_err(to_py_err)?;
    for (name, v) in [("e", e), ("de", de)] {
        if !v.is_finite() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "{name} must be finite, got {v}"
            )));
        }
    }
    Ok(())
}

/// The DI-IT2-FPID of Fig. 2: sigma1 = sat(kp e), sigma2 = sat(kd de), phi = fuzzy map,
/// I += phi dt, output ka phi + kb I. alpha1 = alpha2 = 1 is the type-1 baseline.
#[pyclass(name = "FuzzyPID", module = "it2fpid._core")]
pub struct PyFuzzyPid {
    inner: Fpid,
}

#[pymethods]
impl PyFuzzyPid {
    #[new]
    #[pyo3(signature = (alpha1, alpha2, kp, kd, ka, kb, *, integral_limit=None, derivative_filter=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        alpha1: f64,
        alpha2: f64,
        kp: f64,
        kd: f64,
        ka: f64,
        kb: f64,
        integral_limit: Option<f64>,
        derivative_filter: Option<f64>,
    ) -> PyResult<Self> {
        let fou = Fou::new(alpha1, alpha2)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        let gains = FpidGains::new(kp, kd, ka, kb).map_err(to_py_err)?;
        let inner = Fpid::new(gains, fou, options(integral_limit, derivative_filter)?)
            .map_err(to_py_err)?;
        Ok(PyFuzzyPid { inner })
    }

    /// One sample: error e, error rate de, interval dt [s] > 0. Returns the output v.
    fn step(&mut self, e: f64, de: f64, dt: f64) -> PyResult<f64> {
        check_inputs(e, de, dt)?;
        Ok(self.inner.step(e, de, dt))
    }

    /// Clear the integral and the derivative filter.
    fn reset(&mut self) {
        self.inner.reset()
    }

    /// The integral of phi so far [s].
    #[getter]
    fn integral(&self) -> f64 {
        self.inner.integral()
    }
}

/// A conventional PID with the same interface: kp e + ki int(e) dt + kd de.
#[pyclass(name = "PID", module = "it2fpid._core")]
pub struct PyPid {
    inner: Pid,
}

#[pymethods]
impl PyPid {
    #[new]
    #[pyo3(signature = (kp, ki, kd, *, integral_limit=None, derivative_filter=None))]
    fn new(
        kp: f64,
        ki: f64,
        kd: f64,
        integral_limit: Option<f64>,
        derivative_filter: Option<f64>,
    ) -> PyResult<Self> {
        let inner =
            Pid::new(kp, ki, kd, options(integral_limit, derivative_filter)?).map_err(to_py_err)?;
        Ok(PyPid { inner })
    }

    /// One sample: error e, error rate de, interval dt [s] > 0. Returns the output.
    fn step(&mut self, e: f64, de: f64, dt: f64) -> PyResult<f64> {
        check_inputs(e, de, dt)?;
        Ok(self.inner.step(e, de, dt))
    }

    fn reset(&mut self) {
        self.inner.reset()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFuzzyPid>()?;
    m.add_class::<PyPid>()?;
    Ok(())
}
