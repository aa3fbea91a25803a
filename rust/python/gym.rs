//! The Y6 one control period at a time from Python: `Stepper`, the engine under
//! `it2fpid.gym.Y6Env`. A step is one call into the core ([`crate::sim::Stepper::step`]), the
//! physics, allocation and 1 kHz inner loop of `fly` with the command held; its result is the
//! core's [`crate::sim::Observed`] by derive.
//!
//! A step takes a few microseconds, too short to poll Ctrl-C within or to be worth releasing the
//! GIL for. The stepper pickles and copies by replay: its constructor keywords, the seed and run
//! of its last reset and the commands since, flown again on unpickling (the flight is
//! deterministic, so the copy is the same bits).
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{borrow, borrow_mut, int_arg};
use super::errors::unknown_keyword;
use super::sim::log_to_dict;
use super::study::{FlightKwargs, FLIGHT_KEYS};
use crate::control::VelocityCommand;
use crate::sim::study::{self, FlightSpec};
use crate::sim::{Observed, Stepper, OBSERVATION_LEN};

/// The flight keywords of an outer loop the stepper leaves to its caller.
const OUTER_LOOP_KEYS: [&str; 10] = [
    "metrics",
    "kp",
    "kd",
    "ka",
    "kb",
    "law",
    "controller",
    "pid_gains",
    "integral_limit",
    "derivative_filter",
];

/// The Y6 of ``fly`` one position-control period at a time, its outer loop left to the caller.
///
/// The plant, the geometric velocity controller (at 1 kHz), the wind and the sensors of
/// ``fly`` with the same keywords, flown from hover at the course's first point; each
/// :meth:`step` holds a velocity command for ``control_dt`` and returns what the position
/// controller of ``fly`` would see next. Driven by the commands of ``fly``'s controller it flies
/// ``fly``'s flight bit for bit. ``it2fpid.gym.Y6Env`` is the gymnasium environment over it.
///
/// Parameters
/// ----------
/// duration : float, optional
///     Length of an episode [s], rounded up to whole control periods; default the course's.
/// **options
///     The course, vehicle and disturbance keywords of ``fly``: ``preset``, ``reference``,
///     ``speed``, ``waypoints``, ``n_waypoints``, ``hover_time``, ``altitude``, ``estimator``,
///     ``physics_dt``, ``control_dt``, ``vehicle``, ``velocity_gains``, ``wind``, ``noise``,
///     ``seed``, ``run``. The keywords of ``fly``'s position controller (``kp``, ...,
///     ``controller``, ``metrics``) are a TypeError: the caller is the position controller.
///
/// Raises
/// ------
/// TypeError
///     An unknown keyword or one of the wrong type.
/// ValueError
///     A bad value, naming the parameter.
///
/// Examples
/// --------
/// >>> s = it2fpid.Stepper(n_waypoints=1, hover_time=1.0)
/// >>> out = s.step(0.0, 0.0, 0.1, 0.0)
/// >>> round(out["t"], 6), len(out["observation"])
/// (0.01, 21)
#[pyclass(module = "it2fpid._core", name = "Stepper")]
pub struct PyStepper {
    inner: Stepper,
    /// The constructor's keywords, for pickling.
    options: Py<PyDict>,
    /// Seed and run of the last reset.
    reset: (u64, u64),
    /// The commands since the last reset, `[vx, vy, vz, yaw]` each.
    history: Vec<[f64; 4]>,
}

impl PyStepper {
    fn build(options: &Bound<'_, PyDict>) -> PyResult<Stepper> {
        let rest = PyDict::new(options.py());
        let mut duration = None;
        for (k, v) in options.iter() {
            let key: String = k.extract()?;
            if key == "duration" {
                if !v.is_none() {
                    duration = Some(super::convert::f64_arg(&v, "duration")?);
                }
            } else if OUTER_LOOP_KEYS.contains(&key.as_str())
                || !FLIGHT_KEYS.contains(&key.as_str())
            {
                let known: Vec<&str> = std::iter::once("duration")
                    .chain(
                        FLIGHT_KEYS
                            .into_iter()
                            .filter(|k| !OUTER_LOOP_KEYS.contains(k)),
                    )
                    .collect();
                return Err(unknown_keyword("Stepper", &key, &known));
            } else {
                rest.set_item(k, v)?;
            }
        }
        let spec =
            FlightKwargs::from_dict(Some(&rest), "Stepper")?.apply(FlightSpec::default(), false)?;
        spec.validate()?;
        Ok(study::stepper(&spec, duration)?)
    }

    fn command(vx: f64, vy: f64, vz: f64, yaw: f64) -> VelocityCommand {
        VelocityCommand::new(nalgebra::Vector3::new(vx, vy, vz), yaw)
    }
}

#[pymethods]
impl PyStepper {
    #[new]
    #[pyo3(signature = (*, duration=None, **options))]
    fn new(
        py: Python<'_>,
        duration: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let options = match options {
            Some(d) => d.copy()?,
            None => PyDict::new(py),
        };
        // kept with the others: the keywords pickling hands back
        if let Some(d) = duration {
            options.set_item("duration", d)?;
        }
        let inner = Self::build(&options)?;
        let d = inner.disturbance();
        Ok(PyStepper {
            reset: (d.seed, d.run),
            inner,
            options: options.unbind(),
            history: Vec::new(),
        })
    }

    /// Back to the start: hover at the course's first point, the random streams of ``seed``
    /// and ``run`` (``None``: those of the last reset, at first the constructor's).
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``t`` [s], ``observation`` (21,), the true ``position`` and ``velocity`` (3,) and
    ///     the ``reference`` position (3,) at ``t``, ``last`` (whether ``t`` ends the episode).
    #[pyo3(signature = (seed=None, run=None))]
    fn reset(
        slf: &Bound<'_, Self>,
        seed: Option<&Bound<'_, PyAny>>,
        run: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Observed> {
        let mut this = borrow_mut(slf)?;
        let seed = match seed {
            Some(v) if !v.is_none() => int_arg(v, "seed", 0, u64::MAX)?,
            _ => this.reset.0,
        };
        let run = match run {
            Some(v) if !v.is_none() => int_arg(v, "run", 0, crate::sim::disturbance::MAX_RUN)?,
            _ => this.reset.1,
        };
        let out = this.inner.reset(seed, run)?;
        this.reset = (seed, run);
        this.history.clear();
        Ok(out)
    }

    /// One control period with the velocity command ``(vx, vy, vz)`` [m/s, world] and yaw
    /// [rad] held.
    ///
    /// Returns
    /// -------
    /// dict
    ///     As :meth:`reset`, at the end of the period.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A non-finite command (naming ``action``; nothing moves), a step after the
    ///     episode's end or after a failed step; ``FlightDivergedError`` when the flight
    ///     leaves the envelope (the episode is then over).
    #[pyo3(signature = (vx, vy, vz, yaw=0.0))]
    fn step(slf: &Bound<'_, Self>, vx: f64, vy: f64, vz: f64, yaw: f64) -> PyResult<Observed> {
        let mut this = borrow_mut(slf)?;
        let out = this.inner.step(&Self::command(vx, vy, vz, yaw))?;
        this.history.push([vx, vy, vz, yaw]);
        Ok(out)
    }

    /// The flight so far, ``fly``'s columns (``t``, ``position``, ..., ``desired_velocity``),
    /// sampled at the start of every period flown.
    #[pyo3(signature = ())]
    fn log<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let log = borrow(slf)?.inner.log().clone();
        log_to_dict(slf.py(), log)
    }

    /// Time at the start of the next period [s].
    #[getter]
    fn time(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.time())
    }

    /// Length of an episode [s].
    #[getter]
    fn duration(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.duration())
    }

    /// The position-control period [s].
    #[getter]
    fn control_dt(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.simulator().config().control_dt)
    }

    /// The course's waypoints, ``(n, 3)`` [m], the first one the start.
    #[getter]
    fn waypoints<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let w: Vec<f64> = borrow(slf)?
            .inner
            .reference()
            .segments()
            .iter()
            .flat_map(|s| s.to.iter().copied())
            .collect();
        crate::pyfield::rows3(std::borrow::Cow::Owned(w), slf.py())
    }

    /// Length of the observation vector.
    #[classattr]
    const OBSERVATION_LEN: usize = OBSERVATION_LEN;

    /// The constructor's keywords, for pickling and copying.
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let options = borrow(slf)?.options.bind(py).copy()?;
        Ok((PyTuple::empty(py), options))
    }

    /// ``(seed, run, commands)``: the last reset and the commands since.
    #[pyo3(signature = ())]
    fn __getstate__(slf: &Bound<'_, Self>) -> PyResult<(u64, u64, Vec<[f64; 4]>)> {
        let this = borrow(slf)?;
        Ok((this.reset.0, this.reset.1, this.history.clone()))
    }

    /// Reset with the seed and run and fly the commands again.
    #[pyo3(signature = (state, /))]
    fn __setstate__(slf: &Bound<'_, Self>, state: (u64, u64, Vec<[f64; 4]>)) -> PyResult<()> {
        let mut this = borrow_mut(slf)?;
        let (seed, run, commands) = state;
        this.inner.reset(seed, run)?;
        this.reset = (seed, run);
        this.history.clear();
        for [vx, vy, vz, yaw] in commands {
            // a step that failed was not recorded: every one recorded flies again
            this.inner.step(&Self::command(vx, vy, vz, yaw))?;
            this.history.push([vx, vy, vz, yaw]);
        }
        Ok(())
    }
}

/// Vehicles [`PySteppers::step`] steps between two runs of Python's signal handlers (some
/// milliseconds of work).
const POLL_EVERY: usize = 1024;

/// What one step of [`PySteppers`] ends with: row `i` of each array is vehicle `i`'s.
#[derive(IntoPyObject)]
struct StepsOut {
    /// Time at the end of the step \[s\], `(n,)`.
    #[pyo3(into_py_with = crate::pyfield::column)]
    t: Vec<f64>,
    /// The observations, `(n, 21)`.
    #[pyo3(into_py_with = crate::pyfield::observations)]
    observation: Vec<f64>,
    /// True positions, `(n, 3)` \[m\].
    #[pyo3(into_py_with = crate::pyfield::rows3)]
    position: Vec<f64>,
    /// True velocities, `(n, 3)` \[m/s\].
    #[pyo3(into_py_with = crate::pyfield::rows3)]
    velocity: Vec<f64>,
    /// Reference positions, `(n, 3)` \[m\].
    #[pyo3(into_py_with = crate::pyfield::rows3)]
    reference: Vec<f64>,
    /// Whether each vehicle's episode ends at `t`.
    last: Vec<bool>,
    /// Why a vehicle's step failed (a divergence), else None.
    error: Vec<Option<String>>,
}

/// ``n`` copies of :class:`Stepper` stepped in one call: the engine of
/// ``it2fpid.gym.Y6VectorEnv``. Vehicle ``i`` flies the bits a lone ``Stepper`` with the same
/// keywords, seed, run and commands flies.
///
/// Parameters
/// ----------
/// n : int
///     Number of vehicles, >= 1.
/// **options
///     As :class:`Stepper` takes them.
#[pyclass(module = "it2fpid._core", name = "Steppers")]
pub struct PySteppers {
    inner: Vec<Stepper>,
}

#[pymethods]
impl PySteppers {
    #[new]
    #[pyo3(signature = (n, **options))]
    fn new(
        py: Python<'_>,
        n: &Bound<'_, PyAny>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let n = int_arg(n, "n", 1, 1 << 20)? as usize;
        let options = match options {
            Some(d) => d.copy()?,
            None => PyDict::new(py),
        };
        let one = PyStepper::build(&options)?;
        Ok(PySteppers {
            inner: vec![one; n],
        })
    }

    /// Number of vehicles.
    fn __len__(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(borrow(slf)?.inner.len())
    }

    /// Vehicle ``i`` back to its start with the random streams of ``seed`` and ``run``.
    #[pyo3(signature = (i, seed, run=None))]
    fn reset(
        slf: &Bound<'_, Self>,
        i: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        run: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Observed> {
        let mut this = borrow_mut(slf)?;
        let n = this.inner.len() as u64;
        let i = int_arg(i, "i", 0, n - 1)? as usize;
        let seed = int_arg(seed, "seed", 0, u64::MAX)?;
        let run = match run {
            Some(v) if !v.is_none() => int_arg(v, "run", 0, crate::sim::disturbance::MAX_RUN)?,
            _ => 0,
        };
        Ok(this.inner[i].reset(seed, run)?)
    }

    /// One control period of every vehicle whose ``active`` entry is true, vehicle ``i`` with
    /// the command ``commands[i] = (vx, vy, vz, yaw)`` held; an inactive one reports where it
    /// stands.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A command array of another shape than ``(n, 4)``, a non-finite command of an active
    ///     vehicle (naming ``action``; no vehicle moves) or an active vehicle whose episode is
    ///     over. A divergence is not raised: its message is the vehicle's ``error``.
    #[pyo3(signature = (commands, active))]
    fn step(
        slf: &Bound<'_, Self>,
        commands: &Bound<'_, PyAny>,
        active: Vec<bool>,
    ) -> PyResult<StepsOut> {
        let mut this = borrow_mut(slf)?;
        let n = this.inner.len();
        let c = super::convert::array_arg(commands, "commands", &[n, 4])?;
        if active.len() != n {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "active must have {n} entries, got {}",
                active.len()
            )));
        }
        let command =
            |i: usize| PyStepper::command(c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]);
        for (i, s) in this.inner.iter().enumerate() {
            if active[i] && !command(i).is_finite() {
                let v = &c[4 * i..4 * i + 4];
                return Err(crate::error::ParamError::new(
                    format!("action[{i}]"),
                    v,
                    crate::error::Expected::Finite,
                )
                .into());
            }
            if active[i] && s.is_over() {
                return Err(crate::error::ParamError::custom(
                    format!("t[{i}]"),
                    s.time(),
                    "the episode is over: reset it before the next step",
                )
                .into());
            }
        }
        let mut out = StepsOut {
            t: Vec::with_capacity(n),
            observation: Vec::with_capacity(n * OBSERVATION_LEN),
            position: Vec::with_capacity(3 * n),
            velocity: Vec::with_capacity(3 * n),
            reference: Vec::with_capacity(3 * n),
            last: Vec::with_capacity(n),
            error: Vec::with_capacity(n),
        };
        let py = slf.py();
        for (i, s) in this.inner.iter_mut().enumerate() {
            // a step is microseconds; many vehicles add up: Ctrl-C between them (a stopped
            // call leaves the vehicles stepped so far stepped, the episode to be reset)
            if i % POLL_EVERY == POLL_EVERY - 1 {
                py.check_signals()?;
            }
            let (o, error) = if active[i] {
                match s.step(&command(i)) {
                    Ok(o) => (o, None),
                    Err(e) => (s.observed(), Some(e.to_string())),
                }
            } else {
                (s.observed(), None)
            };
            out.t.push(o.t);
            out.observation.extend_from_slice(&o.observation);
            out.position.extend_from_slice(&o.position);
            out.velocity.extend_from_slice(&o.velocity);
            out.reference.extend_from_slice(&o.reference);
            out.last.push(o.last);
            out.error.push(error);
        }
        Ok(out)
    }
}
