//! `Tricopter`: the Y6 model stepped from Python.
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{self, f64_arg, f64_args, mat_out, vec4_arg, vec6_arg, vec_out};
use super::errors::repr;
use crate::uav::{Envelope, State, Y6};

/// Y6 coaxial tricopter (rigid body + first-order motors, RK4). Rotor gyroscopic torques
/// and the reaction torques of rotor spin-up/spin-down are not modelled.
///
/// `Tricopter(**params)`; see `params` for the keys. `motor_time_constant` sets both the
/// spin-up and spin-down constants.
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
    #[pyo3(signature = (**params))]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let vehicle = Y6::new(convert::params_from(params)?)?;
        let state = vehicle.hover_state(nalgebra::Vector3::zeros());
        Ok(Self {
            vehicle,
            state,
            time: 0.0,
        })
    }

    /// Reset the state (missing parts: origin, at rest, level, hover rotor speeds) and time.
    #[pyo3(signature = (**state))]
    fn reset(&mut self, state: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        self.state = state_from(&self.vehicle, state)?;
        self.time = 0.0;
        Ok(())
    }

    /// One RK4 step of `dt` seconds with rotor-speed commands (rad/s, clamped to the limits)
    /// held constant. On divergence the state is left unchanged.
    fn step(
        &mut self,
        rotor_speed_commands: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        f64_args!(dt);
        let w = vec6_arg(rotor_speed_commands, "rotor_speed_commands")?;
        let mut next = self.state.clone();
        self.vehicle
            .try_step(&mut next, &w, dt, self.time + dt, &Envelope::default())?;
        self.state = next;
        self.time += dt;
        Ok(())
    }

    /// Dict of copies: position (3,), velocity (3,), rotation (3, 3) body->world,
    /// angular_velocity (3,) body, rotor_speeds (6,).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        convert::state::to_dict(py, &self.state)
    }

    /// Time since the last reset \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.time
    }

    /// The parameters as a dict (accepted back by `Tricopter(**params)`).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        convert::params::to_dict(py, self.vehicle.params())
    }

    /// Rotor speeds (6,) giving thrust m g and zero moment.
    fn hover_rotor_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(vec_out(py, self.vehicle.hover_rotor_speeds()?.as_slice()))
    }

    /// Allocation matrix A (4, 6): [thrust; Mx; My; Mz] = A @ rotor_speeds**2.
    #[getter]
    fn allocation_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        mat_out(py, self.vehicle.allocator().matrix())
    }

    /// Maximum total thrust over weight (finite; inf for a weightless vehicle, gravity = 0).
    #[getter]
    fn thrust_to_weight(&self) -> f64 {
        self.vehicle.params().thrust_to_weight()
    }

    /// [thrust N, Mx, My, Mz N m] (4,) produced by rotor speeds (6,), each in
    /// [0, max_rotor_speed] (else ValueError naming `rotor_speeds[i]`).
    fn wrench<'py>(
        &self,
        py: Python<'py>,
        rotor_speeds: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = vec6_arg(rotor_speeds, "rotor_speeds")?;
        Ok(vec_out(py, self.vehicle.wrench(&w)?.as_slice()))
    }

    /// Rotor speeds (6,) for a wrench [thrust, Mx, My, Mz] (4,), with motor limits
    /// (priority: roll/pitch, then thrust - lowered freely, raised at most to m g - and yaw
    /// sacrificed first; see `docs/allocation.md`).
    fn allocate<'py>(
        &self,
        py: Python<'py>,
        wrench: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let u = vec4_arg(wrench, "wrench")?;
        Ok(vec_out(
            py,
            self.vehicle.allocator().allocate(&u).as_slice(),
        ))
    }

    /// Pickle and copy: the parameters as constructor keywords ...
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(py), self.params(py)?))
    }

    /// ... and the state and time, restored by `__setstate__`.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyDict>, f64)> {
        Ok((self.state(py)?, self.time))
    }

    fn __setstate__(&mut self, state: (Bound<'_, PyDict>, Bound<'_, PyAny>)) -> PyResult<()> {
        let (s, time) = state;
        self.state = state_from(&self.vehicle, Some(&s))?;
        self.time = crate::check::non_negative("time", f64_arg(&time, "time")?)?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        let p = self.vehicle.params();
        format!(
            "Tricopter(mass={}, thrust_to_weight={:.3}, t={})",
            p.mass,
            p.thrust_to_weight(),
            self.time
        )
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

/// Error for an object that is already borrowed (e.g. a re-entrant call from a Python
/// `__float__` running while `Tricopter.step` holds the vehicle mutably).
pub fn busy(name: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(format!(
        "invalid {name} = {}: is in use by a call in progress (re-entrant use from a \
         callback); pass it again after that call returns",
        repr(obj)
    ))
}
