//! The controllers: `FuzzyPID` and `PID` (Fig. 2, one axis, stepped from Python, e.g. in a ROS
//! node or as the update function of a python-control `nlsys`) and `VelocityController`.
//!
//! Every class pickles and copies with its full state: the constructor arguments come from
//! `__getnewargs_ex__`, the memory from `__getstate__` / `__setstate__`.
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{self, borrow, borrow_mut, f64_arg, f64_args, opt_f64_arg, vec3_arg, vec_out};
use super::uav::{state_from, vehicle_from};
use crate::control::{
    AxisController, AxisOptions, AxisState, Fpid, FpidGains, GeometricGains, Pid,
    VelocityController,
};
use crate::fuzzy::Fou;
use crate::uav::Y6;

/// Shared by `FuzzyPID` and `PID`: step, reset and the readable, writable state. Every method
/// borrows through [`borrow`] / [`borrow_mut`], so that a re-entrant call names the class.
macro_rules! axis_pymethods {
    ($py_ty:ident, $name:literal { $($own:tt)* }) => {
        #[pymethods]
        impl $py_ty {
            $($own)*

            #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", $name, ".step.txt"))]
            #[pyo3(signature = (e, de, dt))]
            fn step(
                slf: &Bound<'_, Self>,
                e: &Bound<'_, PyAny>,
                de: &Bound<'_, PyAny>,
                dt: &Bound<'_, PyAny>,
            ) -> PyResult<f64> {
                let mut this = borrow_mut(slf)?;
                f64_args!(e, de, dt);
                Ok(this.inner.try_step(e, de, dt)?)
            }

            /// The constructor call that makes the controller (the core's `Display`).
            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                Ok(borrow(slf)?.inner.to_string())
            }

            #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", $name, ".reset.txt"))]
            #[pyo3(signature = ())]
            fn reset(slf: &Bound<'_, Self>) -> PyResult<()> {
                borrow_mut(slf)?.inner.reset();
                Ok(())
            }

            #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", $name, ".integral.txt"))]
            #[getter]
            fn integral(slf: &Bound<'_, Self>) -> PyResult<f64> {
                Ok(borrow(slf)?.inner.state().integral)
            }

            #[setter]
            fn set_integral(slf: &Bound<'_, Self>, value: &Bound<'_, PyAny>) -> PyResult<()> {
                let mut this = borrow_mut(slf)?;
                let s = AxisState {
                    integral: f64_arg(value, "integral")?,
                    ..this.inner.state()
                };
                Ok(this.inner.set_state(s)?)
            }

            #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", $name, ".rate.txt"))]
            #[getter]
            fn rate(slf: &Bound<'_, Self>) -> PyResult<Option<f64>> {
                Ok(borrow(slf)?.inner.state().rate)
            }

            #[setter]
            fn set_rate(slf: &Bound<'_, Self>, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
                let mut this = borrow_mut(slf)?;
                let s = AxisState {
                    rate: opt_f64_arg(value, "rate")?,
                    ..this.inner.state()
                };
                Ok(this.inner.set_state(s)?)
            }

            #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", $name, ".__getstate__.txt"))]
            #[pyo3(signature = ())]
            fn __getstate__(slf: &Bound<'_, Self>) -> PyResult<(f64, Option<f64>)> {
                let s = borrow(slf)?.inner.state();
                Ok((s.integral, s.rate))
            }

            #[pyo3(signature = (state, /))]
            fn __setstate__(
                slf: &Bound<'_, Self>,
                state: (Bound<'_, PyAny>, Option<Bound<'_, PyAny>>),
            ) -> PyResult<()> {
                let mut this = borrow_mut(slf)?;
                Ok(this.inner.set_state(AxisState {
                    integral: f64_arg(&state.0, "integral")?,
                    rate: opt_f64_arg(state.1.as_ref(), "rate")?,
                })?)
            }
        }
    };
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzyPID.txt"))]
#[pyclass(name = "FuzzyPID", module = "it2fpid._core")]
pub struct PyFuzzyPid {
    inner: Fpid,
}

axis_pymethods!(PyFuzzyPid, "FuzzyPID" {
    #[new]
    #[pyo3(signature = (alpha1, alpha2, kp, kd, ka, kb, *, integral_limit=None, derivative_filter=None, system=None))]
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
        system: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        f64_args!(kp, kd, ka, kb, ?integral_limit, ?derivative_filter);
        let options = AxisOptions {
            integral_limit,
            derivative_filter,
        };
        let gains = FpidGains::new(kp, kd, ka, kb)?;
        let inner = match system.filter(|s| !s.is_none()) {
            Some(s) => {
                let why = "must be None with a system (its sets carry their own FOU)";
                super::errors::refuse_alphas([Some(alpha1), Some(alpha2)], why)?;
                let map = super::fls::system_arg(s, "")?;
                Fpid::new(gains, Fou::type1(), options)?.with_system(Some(map))
            }
            None => {
                f64_args!(alpha1, alpha2);
                Fpid::new(gains, Fou::new(alpha1, alpha2)?, options)?
            }
        };
        Ok(PyFuzzyPid { inner })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzyPID.__getnewargs_ex__.txt"))]
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let this = borrow(slf)?;
        let (f, g) = (this.inner.fou(), this.inner.gains());
        let kwargs = this.inner.options().into_pyobject(py)?;
        let system = this.inner.system().cloned();
        // a system's sets carry the FOU: no alphas then
        let alphas = system.is_none().then(|| (f.alpha1(), f.alpha2()));
        let (a1, a2) = (alphas.map(|a| a.0), alphas.map(|a| a.1));
        if let Some(m) = system {
            kwargs.set_item("system", m.system().clone())?;
        }
        let args = (a1, a2, g.kp, g.kd, g.ka, g.kb).into_pyobject(py)?;
        Ok((args, kwargs))
    }

    /// A copy with the same memory; a system is shared, not checked again.
    fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Self> {
        Ok(PyFuzzyPid {
            inner: borrow(slf)?.inner.clone(),
        })
    }

    /// As [`Self::__copy__`]: the controller holds no Python object.
    #[pyo3(signature = (memo, /))]
    fn __deepcopy__(slf: &Bound<'_, Self>, memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        let _ = memo;
        Self::__copy__(slf)
    }
});

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/PID.txt"))]
#[pyclass(name = "PID", module = "it2fpid._core")]
pub struct PyPid {
    inner: Pid,
}

axis_pymethods!(PyPid, "PID" {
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

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/PID.__getnewargs_ex__.txt"))]
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let this = borrow(slf)?;
        let args = this.inner.gains().into_pyobject(py)?;
        Ok((args, this.inner.options().into_pyobject(py)?))
    }
});

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.txt"))]
#[pyclass(module = "it2fpid._core", name = "VelocityController", frozen)]
pub struct PyVelocityController {
    vehicle: Y6,
    pub(super) controller: VelocityController,
    /// The velocity integral \[m/s^2\] (a lock: the class is frozen).
    integral: std::sync::Mutex<nalgebra::Vector3<f64>>,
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
                Ok(c.get().controller.clone())
            } else if let Ok(d) = g.cast::<PyDict>() {
                convert::str_keys(d, "gains")?;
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
    #[pyo3(
        signature = (vehicle=None, **gains),
        text_signature = "(vehicle=None, *, k_v=..., k_vi=..., max_velocity_integral=..., \
                          k_r=..., k_omega=..., max_tilt=..., min_vertical_acceleration=...)"
    )]
    fn new(
        vehicle: Option<&Bound<'_, PyAny>>,
        gains: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let vehicle = vehicle_from(vehicle)?;
        let controller = VelocityController::new(&vehicle, gains_from(&vehicle, gains)?)?;
        Ok(Self {
            vehicle,
            controller,
            integral: Default::default(),
        })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.command.txt"))]
    #[pyo3(signature = (state, desired_velocity, desired_yaw=None, dt=None))]
    fn command<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'_, PyAny>,
        desired_velocity: &Bound<'_, PyAny>,
        desired_yaw: Option<&Bound<'_, PyAny>>,
        dt: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        f64_args!(?desired_yaw, ?dt);
        let s = state_from(&self.vehicle, Some(convert::dict_arg(state, "state")?))?;
        let v = vec3_arg(desired_velocity, "desired_velocity")?;
        let mut integral = self.integral.lock().unwrap_or_else(|e| e.into_inner());
        let yaw = desired_yaw.unwrap_or(0.0);
        let w = self
            .controller
            .command_with_integral(&s, &v, yaw, dt, &mut integral)?;
        Ok(vec_out(py, w.as_slice()))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.velocity_integral.txt"))]
    #[getter]
    fn velocity_integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let i = *self.integral.lock().unwrap_or_else(|e| e.into_inner());
        vec_out(py, i.as_slice())
    }

    #[setter]
    fn set_velocity_integral(&self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vec3_arg(value, "velocity_integral")?;
        self.controller.check_velocity_integral(&v)?;
        *self.integral.lock().unwrap_or_else(|e| e.into_inner()) = v;
        Ok(())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.reset.txt"))]
    #[pyo3(signature = ())]
    fn reset(&self) {
        *self.integral.lock().unwrap_or_else(|e| e.into_inner()) = nalgebra::Vector3::zeros();
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.__getstate__.txt"))]
    #[pyo3(signature = ())]
    fn __getstate__(&self) -> (Vec<f64>,) {
        let i = *self.integral.lock().unwrap_or_else(|e| e.into_inner());
        (i.as_slice().to_vec(),)
    }

    #[pyo3(signature = (state, /))]
    fn __setstate__(&self, state: (Bound<'_, PyAny>,)) -> PyResult<()> {
        self.set_velocity_integral(&state.0)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.gains.txt"))]
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        convert::gains::to_dict(py, self.controller.gains())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.params.txt"))]
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        convert::params::to_dict(py, self.vehicle.params())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocityController.__getnewargs_ex__.txt"))]
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok(((self.params(py)?,).into_pyobject(py)?, self.gains(py)?))
    }
}
