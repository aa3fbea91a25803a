//! The controllers: `FuzzyPID` and `PID` (Fig. 2, one axis, stepped from Python, e.g. in a ROS
//! node or as the update function of a python-control `nlsys`) and `VelocityController`.
//!
//! Every class pickles and copies with its full state: the constructor arguments come from
//! `__getnewargs_ex__`, the memory from `__getstate__` / `__setstate__`.
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{self, f64_arg, f64_args, opt_f64_arg, vec3_arg, vec_out};
use super::uav::{busy, state_from, vehicle_from};
use crate::control::{
    AxisController, AxisOptions, AxisState, Fpid, FpidGains, GeometricGains, Pid, VelocityCommand,
    VelocityController,
};
use crate::fuzzy::Fou;
use crate::uav::Y6;

/// `None` or the number, as Python prints it.
fn py_opt(x: Option<f64>) -> String {
    x.map_or_else(|| "None".to_owned(), |v| format!("{v:?}"))
}

fn options_kwargs<'py>(py: Python<'py>, o: &AxisOptions) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("integral_limit", o.integral_limit)?;
    d.set_item("derivative_filter", o.derivative_filter)?;
    Ok(d)
}

/// Shared by `FuzzyPID` and `PID`: step, reset and the readable, writable state.
macro_rules! axis_pymethods {
    ($py_ty:ident { $($own:tt)* }) => {
        #[pymethods]
        impl $py_ty {
            $($own)*

            /// One sample: error e, error rate de, interval dt [s] > 0. Returns the output v.
            /// Non-finite inputs raise ValueError and leave the state untouched.
            fn step(
                &mut self,
                e: &Bound<'_, PyAny>,
                de: &Bound<'_, PyAny>,
                dt: &Bound<'_, PyAny>,
            ) -> PyResult<f64> {
                f64_args!(e, de, dt);
                Ok(self.inner.try_step(e, de, dt)?)
            }

            /// Clear the integral and the derivative filter.
            fn reset(&mut self) {
                self.inner.reset()
            }

            /// The integral state (read and write).
            #[getter]
            fn integral(&self) -> f64 {
                self.inner.state().integral
            }

            #[setter]
            fn set_integral(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
                let s = AxisState {
                    integral: f64_arg(value, "integral")?,
                    ..self.inner.state()
                };
                Ok(self.inner.set_state(s)?)
            }

            /// The low-passed error rate of the derivative filter (None before the first
            /// sample or without a filter; read and write).
            #[getter]
            fn rate(&self) -> Option<f64> {
                self.inner.state().rate
            }

            #[setter]
            fn set_rate(&mut self, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
                let s = AxisState {
                    rate: opt_f64_arg(value, "rate")?,
                    ..self.inner.state()
                };
                Ok(self.inner.set_state(s)?)
            }

            /// The whole memory, `(integral, rate)`; `__setstate__` restores it.
            fn __getstate__(&self) -> (f64, Option<f64>) {
                let s = self.inner.state();
                (s.integral, s.rate)
            }

            fn __setstate__(
                &mut self,
                state: (Bound<'_, PyAny>, Option<Bound<'_, PyAny>>),
            ) -> PyResult<()> {
                Ok(self.inner.set_state(AxisState {
                    integral: f64_arg(&state.0, "integral")?,
                    rate: opt_f64_arg(state.1.as_ref(), "rate")?,
                })?)
            }
        }
    };
}

/// The DI-IT2-FPID of Fig. 2: sigma1 = sat(kp e), sigma2 = sat(kd de), phi = fuzzy map,
/// I += phi dt, output ka phi + kb I. alpha1 = alpha2 = 1 is the type-1 baseline.
#[pyclass(name = "FuzzyPID", module = "it2fpid._core")]
pub struct PyFuzzyPid {
    inner: Fpid,
}

axis_pymethods!(PyFuzzyPid {
    #[new]
    #[pyo3(signature = (alpha1, alpha2, kp, kd, ka, kb, *, integral_limit=None, derivative_filter=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        alpha1: &Bound<'_, PyAny>,
        alpha2: &Bound<'_, PyAny>,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        ka: &Bound<'_, PyAny>,
        kb: &Bound<'_, PyAny>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        derivative_filter: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        f64_args!(alpha1, alpha2, kp, kd, ka, kb, ?integral_limit, ?derivative_filter);
        let options = AxisOptions {
            integral_limit,
            derivative_filter,
        };
        let inner = Fpid::new(
            FpidGains::new(kp, kd, ka, kb)?,
            Fou::new(alpha1, alpha2)?,
            options,
        )?;
        Ok(PyFuzzyPid { inner })
    }

    /// The constructor arguments, for pickling and copying.
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let (f, g) = (self.inner.fou(), self.inner.gains());
        let args = (f.alpha1(), f.alpha2(), g.kp, g.kd, g.ka, g.kb).into_pyobject(py)?;
        Ok((args, options_kwargs(py, &self.inner.options())?))
    }

    fn __repr__(&self) -> String {
        let (f, g, o) = (self.inner.fou(), self.inner.gains(), self.inner.options());
        format!(
            "FuzzyPID(alpha1={:?}, alpha2={:?}, kp={:?}, kd={:?}, ka={:?}, kb={:?}, \
             integral_limit={}, derivative_filter={})",
            f.alpha1(),
            f.alpha2(),
            g.kp,
            g.kd,
            g.ka,
            g.kb,
            py_opt(o.integral_limit),
            py_opt(o.derivative_filter)
        )
    }
});

/// A conventional PID with the same interface: kp e + ki int(e) dt + kd de.
#[pyclass(name = "PID", module = "it2fpid._core")]
pub struct PyPid {
    inner: Pid,
}

axis_pymethods!(PyPid {
    #[new]
    #[pyo3(signature = (kp, ki, kd, *, integral_limit=None, derivative_filter=None))]
    fn new(
        kp: &Bound<'_, PyAny>,
        ki: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        derivative_filter: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        f64_args!(kp, ki, kd, ?integral_limit, ?derivative_filter);
        let options = AxisOptions {
            integral_limit,
            derivative_filter,
        };
        Ok(PyPid {
            inner: Pid::new(kp, ki, kd, options)?,
        })
    }

    /// The constructor arguments, for pickling and copying.
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let args = self.inner.gains().into_pyobject(py)?;
        Ok((args, options_kwargs(py, &self.inner.options())?))
    }

    fn __repr__(&self) -> String {
        let ((kp, ki, kd), o) = (self.inner.gains(), self.inner.options());
        format!(
            "PID(kp={kp:?}, ki={ki:?}, kd={kd:?}, integral_limit={}, derivative_filter={})",
            py_opt(o.integral_limit),
            py_opt(o.derivative_filter)
        )
    }
});

/// Geometric SE(3) velocity controller (Lee, Leok, McClamroch 2010).
///
/// `VelocityController(vehicle=None, **gains)`: `vehicle` is a `Tricopter`, a parameter dict
/// or None (default Y6); it supplies the model (mass, inertia, allocation, limits). Gains:
/// `k_v` [1/s], `k_r` [N m/rad], `k_omega` [N m s/rad] (scalars or per-axis (3,)),
/// `max_tilt` [rad], `min_vertical_acceleration` [m/s^2]; unspecified gains take defaults
/// scaled to the vehicle inertia.
#[pyclass(module = "it2fpid._core", name = "VelocityController")]
pub struct PyVelocityController {
    vehicle: Y6,
    pub(super) controller: VelocityController,
}

/// Gains for `vehicle`: its defaults overridden by the keys of `d`.
pub fn gains_from(vehicle: &Y6, d: Option<&Bound<'_, PyDict>>) -> PyResult<GeometricGains> {
    let mut g = GeometricGains::for_vehicle(vehicle.params());
    if let Some(d) = d {
        convert::gains::update(&mut g, d, &[])?;
    }
    Ok(g)
}

/// `None` -> gains for the vehicle, a dict -> those gains, a `VelocityController` -> itself.
pub fn controller_from(
    vehicle: &Y6,
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<VelocityController> {
    match obj {
        Some(g) if !g.is_none() => {
            if let Ok(c) = g.cast::<PyVelocityController>() {
                Ok(c.try_borrow()
                    .map_err(|_| busy("gains", g))?
                    .controller
                    .clone())
            } else if let Ok(d) = g.cast::<PyDict>() {
                Ok(VelocityController::new(
                    vehicle,
                    gains_from(vehicle, Some(d))?,
                )?)
            } else {
                Err(super::errors::type_error(
                    "gains",
                    g,
                    "None, a dict of gains or a VelocityController",
                ))
            }
        }
        _ => Ok(VelocityController::new(
            vehicle,
            gains_from(vehicle, None)?,
        )?),
    }
}

#[pymethods]
impl PyVelocityController {
    #[new]
    #[pyo3(signature = (vehicle=None, **gains))]
    fn new(
        vehicle: Option<&Bound<'_, PyAny>>,
        gains: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let vehicle = vehicle_from(vehicle)?;
        let controller = VelocityController::new(&vehicle, gains_from(&vehicle, gains)?)?;
        Ok(Self {
            vehicle,
            controller,
        })
    }

    /// Rotor-speed commands (6,) [rad/s] for `state` (dict like `Tricopter.state`; missing
    /// keys default to hover at the origin) and a desired velocity (3,) [m/s] and yaw [rad].
    #[pyo3(signature = (state, desired_velocity, desired_yaw=None))]
    fn command<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'_, PyAny>,
        desired_velocity: &Bound<'_, PyAny>,
        desired_yaw: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        f64_args!(?desired_yaw);
        let s = state_from(&self.vehicle, Some(convert::dict_arg(state, "state")?))?;
        let v = vec3_arg(desired_velocity, "desired_velocity")?;
        let yaw = crate::check::finite("desired_yaw", desired_yaw.unwrap_or(0.0))?;
        let w = self.controller.command(&s, &VelocityCommand::new(v, yaw));
        Ok(vec_out(py, w.as_slice()))
    }

    /// The gains as a dict (per-axis arrays).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        convert::gains::to_dict(py, self.controller.gains())
    }

    /// The vehicle parameters of the internal model.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        convert::params::to_dict(py, self.vehicle.params())
    }

    /// The constructor arguments, for pickling and copying (the controller has no memory).
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok(((self.params(py)?,).into_pyobject(py)?, self.gains(py)?))
    }
}
