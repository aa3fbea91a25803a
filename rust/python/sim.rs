//! The closed loop from Python: `simulate` under a Python callable or a built-in velocity
//! source (`VelocitySteps`, `Waypoint`, a constant velocity).
//!
//! Errors: a wrong type is a `TypeError`, a bad value a `ValueError` naming the parameter; a
//! flight that becomes non-finite or leaves the envelope raises `FlightDivergedError`.
//! Exceptions raised by a Python velocity callable propagate unchanged.

use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::control::controller_from;
use super::convert::{
    self, array_arg, f64_arg, f64_args, opt_int_arg, vec3_arg, vec_out, vector_arg,
};
use super::disturbance::{noise_from, wind_from};
use super::errors::Wrap;
use super::interrupt::{interruptible, with_signals};
use super::uav::{state_from, vehicle_from};
use crate::control::{
    ConstantVelocity, SourceError, VelocityCommand, VelocitySource, VelocitySteps, Waypoint,
};
use crate::sim::{Disturbance, Environment, SimConfig, SimLog, Simulator};
use crate::uav::State;

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocitySteps.txt"))]
#[pyclass(module = "it2fpid._core", name = "VelocitySteps", frozen)]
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
        let times = vector_arg(times, "times")?;
        let n = times.len();
        let v = array_arg(velocities, "velocities", &[n, 3])?;
        let yaw = match yaws {
            Some(y) if !y.is_none() => array_arg(y, "yaws", &[n])?,
            _ => vec![0.0; n],
        };
        let cmds = (0..n)
            .map(|k| VelocityCommand::new(Vector3::from_column_slice(&v[3 * k..3 * k + 3]), yaw[k]))
            .collect();
        Ok(Self {
            inner: VelocitySteps::new(times, cmds)?,
        })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/VelocitySteps.__getnewargs__.txt"))]
    fn __getnewargs__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let c = self.inner.commands();
        let v: Vec<f64> = c.iter().flat_map(|c| c.velocity.iter().copied()).collect();
        let yaws: Vec<f64> = c.iter().map(|c| c.yaw).collect();
        let v = crate::pyfield::rows3(std::borrow::Cow::Owned(v), py)?;
        Ok((vec_out(py, self.inner.times()), v, vec_out(py, &yaws)))
    }
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Waypoint.txt"))]
#[pyclass(module = "it2fpid._core", name = "Waypoint", frozen)]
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
        f64_args!(?gain, ?max_speed, ?yaw);
        let target = vec3_arg(position, "position")?;
        let inner = Waypoint::new(
            target,
            gain.unwrap_or(Waypoint::DEFAULT_GAIN),
            max_speed.unwrap_or(Waypoint::DEFAULT_MAX_SPEED),
            yaw.unwrap_or(0.0),
        )?;
        Ok(Self { inner })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Waypoint.__getnewargs__.txt"))]
    fn __getnewargs__<'py>(&self, py: Python<'py>) -> (Bound<'py, PyAny>, f64, f64, f64) {
        let w = &self.inner;
        (vec_out(py, w.target.as_slice()), w.gain, w.max_speed, w.yaw)
    }
}

/// Velocity source calling a Python function `f(t, state) -> v` or `(v, yaw)`; the exception
/// it raises is kept and re-raised unchanged after the run.
struct PySource<'py> {
    f: Bound<'py, PyAny>,
    error: Option<PyErr>,
}

impl PySource<'_> {
    fn call(&self, t: f64, state: &State) -> PyResult<VelocityCommand> {
        let py = self.f.py();
        let out = self.f.call1((t, convert::state::to_dict(py, state)?))?;
        let name = format!("controller return value at t = {t} s");
        if let Ok(tup) = out.cast::<PyTuple>() {
            if tup.len() == 2 {
                let v = vec3_arg(&tup.get_item(0)?, &name)?;
                let yaw = f64_arg(&tup.get_item(1)?, &name)?;
                let yaw = crate::check::finite(format!("yaw of the {name}"), yaw)?;
                return Ok(VelocityCommand::new(v, yaw));
            }
        }
        Ok(VelocityCommand::new(vec3_arg(&out, &name)?, 0.0))
    }
}

impl VelocitySource for PySource<'_> {
    fn desired_velocity(
        &mut self,
        t: f64,
        _: f64,
        state: &State,
    ) -> Result<VelocityCommand, SourceError> {
        self.call(t, state).map_err(|e| {
            self.error = Some(e);
            SourceError {
                t,
                message: "Python callable raised".to_owned(),
            }
        })
    }
}

/// A built-in source: without the GIL, interruptible by Ctrl-C.
fn run_builtin<S: VelocitySource + Send>(
    py: Python<'_>,
    sim: &mut Simulator,
    src: &mut S,
    x0: &State,
    duration: f64,
    env: &mut Environment,
) -> PyResult<()> {
    interruptible(py, |c| {
        sim.run_through(src, x0, duration, &|| c.is_cancelled(), env)
            .map(|_| ())
    })??;
    Ok(())
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/simulate.txt"))]
#[pyfunction]
#[pyo3(signature = (
    controller, duration, *, physics_dt=None, control_dt=None, attitude_dt=None, log_dt=None,
    initial_state=None, vehicle=None, gains=None, wind=None, noise=None, estimator=None,
    seed=None, run=None
))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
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
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    estimator: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    run: Option<&Bound<'py, PyAny>>,
) -> PyResult<SimLog> {
    f64_args!(duration, ?physics_dt, ?control_dt, ?attitude_dt, ?log_dt);
    let y6 = vehicle_from(vehicle)?;
    let ctl = controller_from(&y6, gains)?;
    // None is the core's default (and attitude_dt follows physics_dt, log_dt control_dt)
    let mut config = SimConfig::with_rates(
        physics_dt.unwrap_or(SimConfig::DEFAULT_PHYSICS_DT),
        control_dt.unwrap_or(SimConfig::DEFAULT_CONTROL_DT),
    );
    config.attitude_dt = attitude_dt.unwrap_or(config.attitude_dt);
    config.log_dt = log_dt.unwrap_or(config.log_dt);
    let x0 = match initial_state {
        Some(s) if !s.is_none() => state_from(&y6, Some(convert::dict_arg(s, "initial_state")?))?,
        _ => state_from(&y6, None)?,
    };
    let mut disturbance = Disturbance {
        wind: wind_from(wind, x0.position.z.max(0.0))?,
        noise: noise_from(noise)?,
        ..Disturbance::default()
    };
    // the core's rule of a windy flight (wind acts through the rotor drag): a vehicle given
    // as a Tricopter, or a dict stating `rotor_drag`, keeps its own
    let stated = match vehicle.filter(|v| !v.is_none()) {
        None => false,
        Some(v) => match v.cast::<PyDict>() {
            Ok(d) => d.contains("rotor_drag")?,
            Err(_) => true,
        },
    };
    let (y6, ctl) = match crate::sim::disturbance::default_rotor_drag(&disturbance.wind, false) {
        Some(drag) if !stated => {
            let mut p = y6.params().clone();
            p.rotor_drag = drag;
            let y6 = crate::uav::Y6::new(p)?;
            let ctl = controller_from(&y6, gains)?;
            (y6, ctl)
        }
        _ => (y6, ctl),
    };
    if let Some(e) = estimator.filter(|e| !e.is_none()) {
        disturbance.estimator = Wrap::arg(e, "estimator")?;
    }
    let d = &mut disturbance;
    d.seed = opt_int_arg(seed, "seed", 0, u64::MAX)?.unwrap_or(d.seed);
    d.run = opt_int_arg(run, "run", 0, crate::sim::disturbance::MAX_RUN)?.unwrap_or(d.run);
    let gravity = y6.params().gravity;
    let ratios = config.ratios()?;
    let mut env = disturbance.environment_with_gravity(
        config.physics_dt,
        ratios.control,
        ratios.attitude,
        gravity,
    )?;
    let mut sim = Simulator::new(y6, ctl, config)?;
    if let Ok(steps) = controller.cast::<PyVelocitySteps>() {
        let mut src = steps.get().inner.clone();
        run_builtin(py, &mut sim, &mut src, &x0, duration, &mut env)?;
    } else if let Ok(wp) = controller.cast::<PyWaypoint>() {
        let mut src = wp.get().inner;
        run_builtin(py, &mut sim, &mut src, &x0, duration, &mut env)?;
    } else if controller.is_callable() {
        // the GIL is held throughout: signal handlers run right here, every poll
        let mut src = PySource {
            f: controller.clone(),
            error: None,
        };
        let (r, signal) = with_signals(py, |stop| {
            sim.run_through(&mut src, &x0, duration, stop, &mut env)
                .map(|_| ())
        });
        // the callable's own exception first: a signal may have landed while it unwound
        if let Some(e) = src.error.take().or(signal) {
            return Err(e);
        }
        r?;
    } else {
        let v = vec3_arg(controller, "controller")?;
        let mut src = ConstantVelocity(VelocityCommand::new(v, 0.0));
        run_builtin(py, &mut sim, &mut src, &x0, duration, &mut env)?;
    }
    // a dict of numpy arrays, moved, not copied (the core's derive)
    Ok(sim.take_log())
}
