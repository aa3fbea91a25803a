//! Python binding of the Y6 model, the geometric velocity controller and the closed loop.
//!
//! Errors: invalid input raises `ValueError` naming the parameter and the bad value; a
//! flight that becomes non-finite or leaves the envelope raises `FlightDivergedError`
//! (a `ValueError` subclass) naming the time and the state. Exceptions raised by a Python
//! velocity callable propagate unchanged. No Rust panic is reachable from these entry
//! points (every fallible path returns `PyResult`).

use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::control::{GeometricGains, VelocityCommand, VelocityController};
use crate::sim::{
    ConstantVelocity, SimConfig, SimLog, Simulator, VelocitySource, VelocitySteps, Waypoint,
};
use crate::uav::{Envelope, SimError, State, Y6Params, Y6};

pyo3::create_exception!(
    _core,
    FlightDivergedError,
    PyValueError,
    "The simulated state became non-finite or left the sane envelope \
     (|position| > 1e4 m, |velocity| > 500 m/s or |angular_velocity| > 1000 rad/s)."
);

pub(super) fn to_py_err(e: SimError) -> PyErr {
    match e {
        SimError::Diverged { .. } => FlightDivergedError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

pub(super) fn value_error(name: &str, value: impl std::fmt::Display, reason: &str) -> PyErr {
    PyValueError::new_err(format!("invalid {name} = {value}: {reason}"))
}

pub(super) fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unrepresentable>".to_owned())
}

/// Read an array-like of floats with the exact `shape` (row-major), all finite.
pub(super) fn read_array(
    obj: &Bound<'_, PyAny>,
    name: &str,
    shape: &[usize],
) -> PyResult<Vec<f64>> {
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|_| {
        value_error(
            name,
            repr(obj),
            &format!("expected an array-like of floats with shape {shape:?}"),
        )
    })?;
    let view = arr.as_array();
    if view.shape() != shape {
        return Err(value_error(
            name,
            repr(obj),
            &format!("expected shape {shape:?}, got {:?}", view.shape()),
        ));
    }
    let v: Vec<f64> = view.iter().copied().collect();
    if !v.iter().all(|x| x.is_finite()) {
        return Err(value_error(name, repr(obj), "must be finite (no NaN/inf)"));
    }
    Ok(v)
}

fn read_vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from_column_slice(&read_array(obj, name, &[3])?))
}

fn read_vec6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector6<f64>> {
    Ok(Vector6::from_column_slice(&read_array(obj, name, &[6])?))
}

fn read_mat3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    Ok(Matrix3::from_row_slice(&read_array(obj, name, &[3, 3])?))
}

/// A scalar (broadcast to all three axes) or a 3-vector.
fn read_scalar_or_vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    if let Ok(x) = obj.extract::<f64>() {
        if !x.is_finite() {
            return Err(value_error(name, x, "must be finite"));
        }
        return Ok(Vector3::repeat(x));
    }
    read_vec3(obj, name)
}

fn read_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    obj.extract::<f64>()
        .map_err(|_| value_error(name, repr(obj), "expected a float"))
}

/// An optional scalar argument: `None` (or absent) gives `default`, else [`read_f64`].
fn read_f64_or(obj: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<f64> {
    match obj {
        Some(o) if !o.is_none() => read_f64(o, name),
        _ => Ok(default),
    }
}

/// Error for an object that is already borrowed (e.g. a re-entrant call from a Python
/// `__float__` running while `Tricopter.step` holds the vehicle mutably).
fn busy(name: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    value_error(
        name,
        repr(obj),
        "is in use by a call in progress (re-entrant use from a callback); pass it again after that call returns",
    )
}

fn vec_array<'py>(py: Python<'py>, s: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, s)
}

fn mat_array<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut rows = Vec::with_capacity(R * C);
    for i in 0..R {
        for j in 0..C {
            rows.push(m[(i, j)]);
        }
    }
    Ok(PyArray1::from_vec(py, rows).reshape([R, C])?.into_any())
}

const PARAM_KEYS: [&str; 13] = [
    "mass",
    "inertia",
    "rotor_positions",
    "rotor_directions",
    "thrust_coefficients",
    "moment_coefficients",
    "motor_time_constant",
    "motor_time_constant_up",
    "motor_time_constant_down",
    "min_rotor_speed",
    "max_rotor_speed",
    "gravity",
    "linear_drag",
];

/// Vehicle parameters from keyword arguments; missing keys keep the defaults.
pub(super) fn params_from_dict(d: Option<&Bound<'_, PyDict>>) -> PyResult<Y6Params> {
    let mut p = Y6Params::default();
    let Some(d) = d else { return Ok(p) };
    // `motor_time_constant` sets both; the specific keys, if also present, win.
    if let Some(v) = d.get_item("motor_time_constant")? {
        let tau = read_f64(&v, "motor_time_constant")?;
        p.motor_time_constant_up = tau;
        p.motor_time_constant_down = tau;
    }
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let name = key.as_str();
        match name {
            "mass" => p.mass = read_f64(&v, name)?,
            "inertia" => p.inertia = read_mat3(&v, name)?,
            "rotor_positions" => {
                p.rotor_positions =
                    SMatrix::<f64, 6, 3>::from_row_slice(&read_array(&v, name, &[6, 3])?)
                        .transpose()
            }
            "rotor_directions" => p.rotor_directions = read_vec6(&v, name)?,
            "thrust_coefficients" => p.thrust_coefficients = read_vec6(&v, name)?,
            "moment_coefficients" => p.moment_coefficients = read_vec6(&v, name)?,
            "motor_time_constant" => {}
            "motor_time_constant_up" => p.motor_time_constant_up = read_f64(&v, name)?,
            "motor_time_constant_down" => p.motor_time_constant_down = read_f64(&v, name)?,
            "min_rotor_speed" => p.min_rotor_speed = read_f64(&v, name)?,
            "max_rotor_speed" => p.max_rotor_speed = read_f64(&v, name)?,
            "gravity" => p.gravity = read_f64(&v, name)?,
            "linear_drag" => p.linear_drag = read_f64(&v, name)?,
            _ => {
                return Err(value_error(
                    "vehicle parameter name",
                    format!("{name:?}"),
                    &format!("unknown; expected one of {PARAM_KEYS:?}"),
                ))
            }
        }
    }
    Ok(p)
}

fn params_to_dict<'py>(py: Python<'py>, p: &Y6Params) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mass", p.mass)?;
    d.set_item("inertia", mat_array(py, &p.inertia)?)?;
    d.set_item(
        "rotor_positions",
        mat_array(py, &p.rotor_positions.transpose())?,
    )?;
    d.set_item(
        "rotor_directions",
        vec_array(py, p.rotor_directions.as_slice()),
    )?;
    d.set_item(
        "thrust_coefficients",
        vec_array(py, p.thrust_coefficients.as_slice()),
    )?;
    d.set_item(
        "moment_coefficients",
        vec_array(py, p.moment_coefficients.as_slice()),
    )?;
    d.set_item("motor_time_constant_up", p.motor_time_constant_up)?;
    d.set_item("motor_time_constant_down", p.motor_time_constant_down)?;
    d.set_item("min_rotor_speed", p.min_rotor_speed)?;
    d.set_item("max_rotor_speed", p.max_rotor_speed)?;
    d.set_item("gravity", p.gravity)?;
    d.set_item("linear_drag", p.linear_drag)?;
    Ok(d)
}

fn state_to_dict<'py>(py: Python<'py>, s: &State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("position", vec_array(py, s.position.as_slice()))?;
    d.set_item("velocity", vec_array(py, s.velocity.as_slice()))?;
    d.set_item("rotation", mat_array(py, &s.rotation)?)?;
    d.set_item(
        "angular_velocity",
        vec_array(py, s.angular_velocity.as_slice()),
    )?;
    d.set_item("rotor_speeds", vec_array(py, s.rotor_speeds.as_slice()))?;
    Ok(d)
}

/// Default state: at rest at the origin, level, rotors at hover speed (if feasible).
fn default_state(v: &Y6) -> State {
    State {
        rotor_speeds: v.hover_rotor_speeds().unwrap_or_else(|_| Vector6::zeros()),
        ..State::default()
    }
}

fn state_from_parts(
    v: &Y6,
    position: Option<&Bound<'_, PyAny>>,
    velocity: Option<&Bound<'_, PyAny>>,
    rotation: Option<&Bound<'_, PyAny>>,
    angular_velocity: Option<&Bound<'_, PyAny>>,
    rotor_speeds: Option<&Bound<'_, PyAny>>,
) -> PyResult<State> {
    let mut s = default_state(v);
    if let Some(x) = position {
        s.position = read_vec3(x, "position")?;
    }
    if let Some(x) = velocity {
        s.velocity = read_vec3(x, "velocity")?;
    }
    if let Some(x) = rotation {
        s.rotation = read_mat3(x, "rotation")?;
    }
    if let Some(x) = angular_velocity {
        s.angular_velocity = read_vec3(x, "angular_velocity")?;
    }
    if let Some(x) = rotor_speeds {
        s.rotor_speeds = read_vec6(x, "rotor_speeds")?;
    }
    v.validate_state(&s).map_err(to_py_err)?;
    Ok(s)
}

const STATE_KEYS: [&str; 5] = [
    "position",
    "velocity",
    "rotation",
    "angular_velocity",
    "rotor_speeds",
];

/// A state from a mapping with (a subset of) the keys of `Tricopter.state`.
fn state_from_mapping(v: &Y6, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<State> {
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| value_error(name, repr(obj), "expected a dict of state arrays"))?;
    for k in d.keys() {
        let key: String = k.extract()?;
        if !STATE_KEYS.contains(&key.as_str()) {
            return Err(value_error(
                &format!("{name} key"),
                format!("{key:?}"),
                &format!("unknown; expected a subset of {STATE_KEYS:?}"),
            ));
        }
    }
    let get = |k: &str| d.get_item(k);
    state_from_parts(
        v,
        get("position")?.as_ref(),
        get("velocity")?.as_ref(),
        get("rotation")?.as_ref(),
        get("angular_velocity")?.as_ref(),
        get("rotor_speeds")?.as_ref(),
    )
}

/// Y6 coaxial tricopter (rigid body + first-order motors, RK4). Rotor gyroscopic torques
/// and the reaction torques of rotor spin-up/spin-down are not modelled.
///
/// `Tricopter(**params)`; see `params` for the keys. `motor_time_constant` sets both the
/// spin-up and spin-down constants.
#[pyclass(module = "it2fpid._core", name = "Tricopter")]
pub struct PyTricopter {
    vehicle: Y6,
    state: State,
    time: f64,
}

#[pymethods]
impl PyTricopter {
    #[new]
    #[pyo3(signature = (**params))]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let vehicle = Y6::new(params_from_dict(params)?).map_err(to_py_err)?;
        let state = default_state(&vehicle);
        Ok(Self {
            vehicle,
            state,
            time: 0.0,
        })
    }

    /// Reset the state (missing parts: origin, at rest, level, hover rotor speeds) and time.
    #[pyo3(signature = (position=None, velocity=None, rotation=None, angular_velocity=None, rotor_speeds=None))]
    fn reset(
        &mut self,
        position: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        rotation: Option<&Bound<'_, PyAny>>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
        rotor_speeds: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        self.state = state_from_parts(
            &self.vehicle,
            position,
            velocity,
            rotation,
            angular_velocity,
            rotor_speeds,
        )?;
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
        let dt = read_f64(dt, "dt")?;
        let w = read_vec6(rotor_speed_commands, "rotor_speed_commands")?;
        let mut next = self.state.clone();
        self.vehicle
            .try_step(&mut next, &w, dt, self.time + dt, &Envelope::default())
            .map_err(to_py_err)?;
        self.state = next;
        self.time += dt;
        Ok(())
    }

    /// Dict of copies: position (3,), velocity (3,), rotation (3, 3) body->world,
    /// angular_velocity (3,) body, rotor_speeds (6,).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_to_dict(py, &self.state)
    }

    /// Time since the last reset \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.time
    }

    /// The parameters as a dict (accepted back by `Tricopter(**params)`).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_to_dict(py, self.vehicle.params())
    }

    /// Rotor speeds (6,) giving thrust m g and zero moment.
    fn hover_rotor_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = self.vehicle.hover_rotor_speeds().map_err(to_py_err)?;
        Ok(vec_array(py, w.as_slice()))
    }

    /// Allocation matrix A (4, 6): [thrust; Mx; My; Mz] = A @ rotor_speeds**2.
    #[getter]
    fn allocation_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        mat_array(py, self.vehicle.allocator().matrix())
    }

    /// Maximum total thrust over weight.
    #[getter]
    fn thrust_to_weight(&self) -> f64 {
        self.vehicle.params().thrust_to_weight()
    }

    /// [thrust N, Mx, My, Mz N m] (4,) produced by rotor speeds (6,).
    fn wrench<'py>(
        &self,
        py: Python<'py>,
        rotor_speeds: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = read_vec6(rotor_speeds, "rotor_speeds")?;
        Ok(vec_array(
            py,
            self.vehicle.allocator().wrench(&w).as_slice(),
        ))
    }

    /// Rotor speeds (6,) for a wrench [thrust, Mx, My, Mz] (4,), with motor limits
    /// (priority: roll/pitch, then thrust - lowered freely, raised at most to m g - and yaw
    /// sacrificed first; see `Allocator` in rust/uav/y6.rs).
    fn allocate<'py>(
        &self,
        py: Python<'py>,
        wrench: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = nalgebra::Vector4::from_column_slice(&read_array(wrench, "wrench", &[4])?);
        Ok(vec_array(
            py,
            self.vehicle.allocator().allocate(&u).as_slice(),
        ))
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

const GAIN_KEYS: [&str; 5] = [
    "k_v",
    "k_r",
    "k_omega",
    "max_tilt",
    "min_vertical_acceleration",
];

pub(super) fn gains_from_dict(
    p: &Y6Params,
    d: Option<&Bound<'_, PyDict>>,
) -> PyResult<GeometricGains> {
    let mut g = GeometricGains::for_vehicle(p);
    let Some(d) = d else { return Ok(g) };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let name = key.as_str();
        match name {
            "k_v" => g.k_v = read_scalar_or_vec3(&v, name)?,
            "k_r" => g.k_r = read_scalar_or_vec3(&v, name)?,
            "k_omega" => g.k_omega = read_scalar_or_vec3(&v, name)?,
            "max_tilt" => g.max_tilt = read_f64(&v, name)?,
            "min_vertical_acceleration" => g.min_vertical_acceleration = read_f64(&v, name)?,
            _ => {
                return Err(value_error(
                    "gain name",
                    format!("{name:?}"),
                    &format!("unknown; expected one of {GAIN_KEYS:?}"),
                ))
            }
        }
    }
    Ok(g)
}

fn gains_to_dict<'py>(py: Python<'py>, g: &GeometricGains) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("k_v", vec_array(py, g.k_v.as_slice()))?;
    d.set_item("k_r", vec_array(py, g.k_r.as_slice()))?;
    d.set_item("k_omega", vec_array(py, g.k_omega.as_slice()))?;
    d.set_item("max_tilt", g.max_tilt)?;
    d.set_item("min_vertical_acceleration", g.min_vertical_acceleration)?;
    Ok(d)
}

/// `None` -> defaults, `Tricopter` -> its parameters, dict -> `Tricopter(**dict)` parameters.
fn vehicle_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Y6> {
    let params = match obj {
        None => Y6Params::default(),
        Some(o) if o.is_none() => Y6Params::default(),
        Some(o) => {
            if let Ok(t) = o.cast::<PyTricopter>() {
                t.try_borrow()
                    .map_err(|_| busy("vehicle", o))?
                    .vehicle
                    .params()
                    .clone()
            } else if let Ok(d) = o.cast::<PyDict>() {
                params_from_dict(Some(d))?
            } else {
                return Err(value_error(
                    "vehicle",
                    repr(o),
                    "expected None, a Tricopter or a dict of Tricopter parameters",
                ));
            }
        }
    };
    Y6::new(params).map_err(to_py_err)
}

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
    controller: VelocityController,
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
        let g = gains_from_dict(vehicle.params(), gains)?;
        let controller = VelocityController::new(&vehicle, g).map_err(to_py_err)?;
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
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let desired_yaw = read_f64_or(desired_yaw, "desired_yaw", 0.0)?;
        let s = state_from_mapping(&self.vehicle, state, "state")?;
        let v = read_vec3(desired_velocity, "desired_velocity")?;
        if !desired_yaw.is_finite() {
            return Err(value_error("desired_yaw", desired_yaw, "must be finite"));
        }
        let w = self
            .controller
            .command(&s, &VelocityCommand::new(v, desired_yaw));
        Ok(vec_array(py, w.as_slice()))
    }

    /// The gains as a dict (per-axis arrays).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        gains_to_dict(py, self.controller.gains())
    }

    /// The vehicle parameters of the internal model.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_to_dict(py, self.vehicle.params())
    }
}

/// Built-in piecewise-constant velocity schedule: row k of `velocities` (k, 3) [m/s] and
/// `yaws[k]` [rad] apply from `times[k]` [s] on; hover before `times[0]`.
#[pyclass(module = "it2fpid._core", name = "VelocitySteps")]
#[derive(Clone)]
pub struct PyVelocitySteps {
    inner: VelocitySteps,
}

#[pymethods]
impl PyVelocitySteps {
    #[new]
    #[pyo3(signature = (times, velocities, yaws=None))]
    fn new(
        times: &Bound<'_, PyAny>,
        velocities: &Bound<'_, PyAny>,
        yaws: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let times: Vec<f64> = {
            let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = times
                .extract()
                .map_err(|_| value_error("times", repr(times), "expected a 1-D array of floats"))?;
            if arr.as_array().ndim() != 1 {
                return Err(value_error("times", repr(times), "must be 1-D"));
            }
            arr.as_array().iter().copied().collect()
        };
        let n = times.len();
        let v = read_array(velocities, "velocities", &[n, 3])?;
        let yaw = match yaws {
            Some(y) if !y.is_none() => read_array(y, "yaws", &[n])?,
            _ => vec![0.0; n],
        };
        let cmds = (0..n)
            .map(|k| VelocityCommand::new(Vector3::from_column_slice(&v[3 * k..3 * k + 3]), yaw[k]))
            .collect();
        Ok(Self {
            inner: VelocitySteps::new(times, cmds).map_err(to_py_err)?,
        })
    }
}

/// Built-in proportional waypoint law: desired velocity `gain * (position - p)` [m/s]
/// saturated to `|v| <= max_speed`, fixed `yaw` [rad].
#[pyclass(module = "it2fpid._core", name = "Waypoint")]
#[derive(Clone)]
pub struct PyWaypoint {
    inner: Waypoint,
}

#[pymethods]
impl PyWaypoint {
    #[new]
    #[pyo3(signature = (position, gain=None, max_speed=None, yaw=None))]
    fn new(
        position: &Bound<'_, PyAny>,
        gain: Option<&Bound<'_, PyAny>>,
        max_speed: Option<&Bound<'_, PyAny>>,
        yaw: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let gain = read_f64_or(gain, "gain", 1.0)?;
        let max_speed = read_f64_or(max_speed, "max_speed", 2.0)?;
        let yaw = read_f64_or(yaw, "yaw", 0.0)?;
        let target = read_vec3(position, "position")?;
        Ok(Self {
            inner: Waypoint::new(target, gain, max_speed, yaw).map_err(to_py_err)?,
        })
    }
}

/// Velocity source calling a Python function `f(t, state) -> v` or `(v, yaw)`.
struct PySource<'py> {
    f: Bound<'py, PyAny>,
    error: Option<PyErr>,
}

impl PySource<'_> {
    fn call(&self, t: f64, state: &State) -> PyResult<VelocityCommand> {
        let py = self.f.py();
        let out = self.f.call1((t, state_to_dict(py, state)?))?;
        let name = format!("controller return value at t = {t} s");
        if let Ok(tup) = out.cast::<PyTuple>() {
            if tup.len() == 2 {
                let v = read_vec3(&tup.get_item(0)?, &name)?;
                let yaw = read_f64(&tup.get_item(1)?, &name)?;
                if !yaw.is_finite() {
                    return Err(value_error(&name, yaw, "yaw must be finite"));
                }
                return Ok(VelocityCommand::new(v, yaw));
            }
        }
        Ok(VelocityCommand::new(read_vec3(&out, &name)?, 0.0))
    }
}

impl VelocitySource for PySource<'_> {
    fn desired_velocity(
        &mut self,
        t: f64,
        _: f64,
        state: &State,
    ) -> Result<VelocityCommand, SimError> {
        self.call(t, state).map_err(|e| {
            self.error = Some(e);
            SimError::Source {
                t,
                message: "Python callable raised".to_owned(),
            }
        })
    }
}

pub(super) fn log_to_dict<'py>(py: Python<'py>, log: SimLog) -> PyResult<Bound<'py, PyDict>> {
    let n = log.len();
    let d = PyDict::new(py);
    let put = |name: &str, data: Vec<f64>, shape: &[usize]| -> PyResult<()> {
        let a = PyArray1::from_vec(py, data);
        if shape.len() == 1 {
            d.set_item(name, a)
        } else {
            d.set_item(name, a.reshape(shape)?)
        }
    };
    put("t", log.t, &[n])?;
    put("position", log.position, &[n, 3])?;
    put("velocity", log.velocity, &[n, 3])?;
    put("rotation", log.rotation, &[n, 3, 3])?;
    put("angular_velocity", log.angular_velocity, &[n, 3])?;
    put("rotor_speeds", log.rotor_speeds, &[n, 6])?;
    put("rotor_commands", log.rotor_commands, &[n, 6])?;
    put("desired_velocity", log.desired_velocity, &[n, 3])?;
    put("desired_yaw", log.desired_yaw, &[n])?;
    Ok(d)
}

/// Closed-loop flight. See the `.pyi` stub for the full contract.
#[pyfunction]
#[pyo3(signature = (
    controller, duration, *, physics_dt=None, control_dt=None, attitude_dt=None, log_dt=None,
    initial_state=None, vehicle=None, gains=None
))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    controller: &Bound<'py, PyAny>,
    duration: &Bound<'py, PyAny>,
    physics_dt: Option<&Bound<'py, PyAny>>,
    control_dt: Option<&Bound<'py, PyAny>>,
    attitude_dt: Option<&Bound<'py, PyAny>>,
    log_dt: Option<&Bound<'py, PyAny>>,
    initial_state: Option<&Bound<'py, PyAny>>,
    vehicle: Option<&Bound<'py, PyAny>>,
    gains: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let duration = read_f64(duration, "duration")?;
    let physics_dt = read_f64_or(physics_dt, "physics_dt", 0.001)?;
    let control_dt = read_f64_or(control_dt, "control_dt", 0.01)?;
    let attitude_dt = read_f64_or(attitude_dt, "attitude_dt", physics_dt)?;
    let log_dt = read_f64_or(log_dt, "log_dt", control_dt)?;
    let y6 = vehicle_from(vehicle)?;
    let ctl = match gains {
        Some(g) if !g.is_none() => {
            if let Ok(c) = g.cast::<PyVelocityController>() {
                c.try_borrow()
                    .map_err(|_| busy("gains", g))?
                    .controller
                    .clone()
            } else if let Ok(d) = g.cast::<PyDict>() {
                let gg = gains_from_dict(y6.params(), Some(d))?;
                VelocityController::new(&y6, gg).map_err(to_py_err)?
            } else {
                return Err(value_error(
                    "gains",
                    repr(g),
                    "expected None, a dict of gains or a VelocityController",
                ));
            }
        }
        _ => VelocityController::new(&y6, GeometricGains::for_vehicle(y6.params()))
            .map_err(to_py_err)?,
    };
    let config = SimConfig {
        physics_dt,
        attitude_dt,
        control_dt,
        log_dt,
        envelope: Envelope::default(),
    };
    let x0 = match initial_state {
        Some(s) if !s.is_none() => state_from_mapping(&y6, s, "initial_state")?,
        _ => default_state(&y6),
    };
    let mut sim = Simulator::new(y6, ctl, config).map_err(to_py_err)?;

    let result = if let Ok(steps) = controller.cast::<PyVelocitySteps>() {
        let mut src = steps
            .try_borrow()
            .map_err(|_| busy("controller", controller))?
            .inner
            .clone();
        py.detach(|| sim.run(&mut src, &x0, duration).map(|_| ()))
    } else if let Ok(wp) = controller.cast::<PyWaypoint>() {
        let mut src = wp
            .try_borrow()
            .map_err(|_| busy("controller", controller))?
            .inner;
        py.detach(|| sim.run(&mut src, &x0, duration).map(|_| ()))
    } else if controller.is_callable() {
        let mut src = PySource {
            f: controller.clone(),
            error: None,
        };
        let r = sim.run(&mut src, &x0, duration).map(|_| ());
        if let Some(e) = src.error.take() {
            return Err(e);
        }
        r
    } else {
        let v = read_vec3(controller, "controller")?;
        let mut src = ConstantVelocity(VelocityCommand::new(v, 0.0));
        py.detach(|| sim.run(&mut src, &x0, duration).map(|_| ()))
    };
    result.map_err(to_py_err)?;
    log_to_dict(py, sim.take_log())
}

/// Register the classes, `simulate` and `FlightDivergedError` on the `_core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTricopter>()?;
    m.add_class::<PyVelocityController>()?;
    m.add_class::<PyVelocitySteps>()?;
    m.add_class::<PyWaypoint>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add(
        "FlightDivergedError",
        m.py().get_type::<FlightDivergedError>(),
    )?;
    Ok(())
}
