//! `Tricopter`: the Y6 model stepped from Python.
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

pub use super::convert::busy;
use super::convert::{self, borrow, borrow_mut, f64_arg, f64_args, mat_out, vec_arg, vec_out};
use crate::uav::{Envelope, State, Y6};

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.txt"))]
#[pyclass(module = "it2fpid._core", name = "Tricopter")]
pub struct PyTricopter {
    pub(super) vehicle: Y6,
    state: State,
    time: f64,
}

/// A state from (a subset of) the keys of `Tricopter.state`, the rest hover at the origin.
pub fn state_from(v: &Y6, d: Option<&Bound<'_, PyDict>>) -> PyResult<State> {
    let mut s = v.hover_state(nalgebra::Vector3::zeros());
    if let Some(d) = d {
        convert::state::update(&mut s, d, &[])?;
    }
    v.validate_state(&s)?;
    Ok(s)
}

#[pymethods]
impl PyTricopter {
    #[new]
    #[pyo3(
        signature = (**params),
        text_signature = "(*, mass=..., inertia=..., rotor_positions=..., rotor_directions=..., \
                          thrust_coefficients=..., moment_coefficients=..., \
                          motor_time_constant=..., motor_time_constant_up=..., \
                          motor_time_constant_down=..., min_rotor_speed=..., \
                          max_rotor_speed=..., gravity=..., linear_drag=..., rotor_drag=..., \
                          body_drag_area=..., air_density=...)"
    )]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let vehicle = Y6::new(convert::params_from(params)?)?;
        let state = vehicle.hover_state(nalgebra::Vector3::zeros());
        Ok(Self {
            vehicle,
            state,
            time: 0.0,
        })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.reset.txt"))]
    #[pyo3(
        signature = (**state),
        text_signature = "($self, *, position=..., velocity=..., rotation=..., \
                          angular_velocity=..., rotor_speeds=...)"
    )]
    fn reset(slf: &Bound<'_, Self>, state: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let mut this = borrow_mut(slf)?;
        this.state = state_from(&this.vehicle, state)?;
        this.time = 0.0;
        Ok(())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.step.txt"))]
    #[pyo3(signature = (rotor_speed_commands, dt))]
    fn step(
        slf: &Bound<'_, Self>,
        rotor_speed_commands: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let mut this = borrow_mut(slf)?;
        f64_args!(dt);
        let w = vec_arg(rotor_speed_commands, "rotor_speed_commands")?;
        let this = &mut *this;
        let mut next = this.state.clone();
        this.vehicle
            .try_step(&mut next, &w, dt, this.time + dt, &Envelope::default())?;
        this.state = next;
        this.time += dt;
        Ok(())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.state.txt"))]
    #[getter]
    fn state<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        convert::state::to_dict(slf.py(), &borrow(slf)?.state)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.time.txt"))]
    #[getter]
    fn time(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.time)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.params.txt"))]
    #[getter]
    fn params<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        convert::params::to_dict(slf.py(), borrow(slf)?.vehicle.params())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.hover_rotor_speeds.txt"))]
    #[pyo3(signature = ())]
    fn hover_rotor_speeds<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let w = borrow(slf)?.vehicle.hover_rotor_speeds()?;
        Ok(vec_out(slf.py(), w.as_slice()))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.allocation_matrix.txt"))]
    #[getter]
    fn allocation_matrix<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        mat_out(slf.py(), borrow(slf)?.vehicle.allocator().matrix())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.thrust_to_weight.txt"))]
    #[getter]
    fn thrust_to_weight(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.vehicle.params().thrust_to_weight())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.wrench.txt"))]
    #[pyo3(signature = (rotor_speeds))]
    fn wrench<'py>(
        slf: &Bound<'py, Self>,
        rotor_speeds: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let this = borrow(slf)?;
        let w = vec_arg(rotor_speeds, "rotor_speeds")?;
        Ok(vec_out(slf.py(), this.vehicle.wrench(&w)?.as_slice()))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.allocate.txt"))]
    #[pyo3(signature = (wrench))]
    fn allocate<'py>(
        slf: &Bound<'py, Self>,
        wrench: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let this = borrow(slf)?;
        let u = vec_arg(wrench, "wrench")?;
        Ok(vec_out(
            slf.py(),
            this.vehicle.allocator().allocate(&u).as_slice(),
        ))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.__getnewargs_ex__.txt"))]
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(slf.py()), Self::params(slf)?))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Tricopter.__getstate__.txt"))]
    #[pyo3(signature = ())]
    fn __getstate__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyDict>, f64)> {
        Ok((Self::state(slf)?, borrow(slf)?.time))
    }

    #[pyo3(signature = (state, /))]
    fn __setstate__(
        slf: &Bound<'_, Self>,
        state: (Bound<'_, PyDict>, Bound<'_, PyAny>),
    ) -> PyResult<()> {
        let mut this = borrow_mut(slf)?;
        let (s, time) = state;
        convert::str_keys(&s, "state")?;
        this.state = state_from(&this.vehicle, Some(&s))?;
        this.time = crate::check::non_negative("time", f64_arg(&time, "time")?)?;
        Ok(())
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let this = borrow(slf)?;
        let p = this.vehicle.params();
        Ok(format!(
            "Tricopter(mass={}, thrust_to_weight={:.3}, t={})",
            p.mass,
            p.thrust_to_weight(),
            this.time
        ))
    }
}

/// `None` -> defaults, `Tricopter` -> its parameters, dict -> `Tricopter(**dict)` parameters.
pub fn vehicle_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Y6> {
    let params = match obj {
        None => crate::uav::Y6Params::default(),
        Some(o) if o.is_none() => crate::uav::Y6Params::default(),
        Some(o) => {
            if let Ok(t) = o.cast::<PyTricopter>() {
                t.try_borrow()
                    .map_err(|_| busy("vehicle", o))?
                    .vehicle
                    .params()
                    .clone()
            } else if let Ok(d) = o.cast::<PyDict>() {
                convert::str_keys(d, "vehicle")?;
                convert::params_from(Some(d))?
            } else {
                return Err(super::errors::type_error(
                    "vehicle",
                    o,
                    "None, a Tricopter or a dict of Tricopter parameters",
                ));
            }
        }
    };
    Ok(Y6::new(params)?)
}
