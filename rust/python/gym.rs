//! The Y6 one control period at a time from Python: `Stepper`, the engine under
//! `it2fpid.gym.Y6Env`. A step is one call into the core ([`crate::sim::Stepper::step`], or
//! [`crate::sim::Stepper::step_rates`] for a collective thrust and body rates), the physics,
//! allocation and 1 kHz inner loop of `fly` with the command held; its result is the core's
//! [`crate::sim::Observed`] by derive.
//!
//! A step takes a few microseconds, too short to poll Ctrl-C within or to be worth releasing the
//! GIL for. The stepper pickles and copies by replay: its constructor keywords, the seed and run
//! of its last reset and the commands since, flown again on unpickling (the flight is
//! deterministic, so the copy is the same bits).
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{borrow, borrow_mut, int_arg, opt_f64_arg, opt_int_arg};
use super::errors::unknown_keyword;
use super::interrupt::with_signals;
use super::study::FlightKwargs;
use crate::sim::disturbance::MAX_RUN;
use crate::sim::study::{self, FlightSpec};
use crate::sim::{step_all, Command, Observed, SimLog, Stepper, Steps, OBSERVATION_LEN};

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

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.txt"))]
#[pyclass(module = "it2fpid._core", name = "Stepper")]
pub struct PyStepper {
    inner: Stepper,
    /// The constructor's keywords, for pickling.
    options: Py<PyDict>,
    /// Seed and run of the last reset.
    reset: (u64, u64),
    /// The commands since the last reset.
    history: Vec<Command>,
}

impl PyStepper {
    fn build(options: Option<&Bound<'_, PyDict>>) -> PyResult<Stepper> {
        let mut kw = FlightKwargs::default();
        let mut duration = None;
        for (k, v) in options.into_iter().flat_map(|d| d.iter()) {
            let key: String = k.extract()?;
            if key == "duration" {
                duration = opt_f64_arg(Some(&v), "duration")?;
            } else if OUTER_LOOP_KEYS.contains(&key.as_str()) || !kw.set(&key, v) {
                let known: Vec<&str> = std::iter::once("duration")
                    .chain(
                        FlightKwargs::KEYS
                            .iter()
                            .copied()
                            .filter(|k| !OUTER_LOOP_KEYS.contains(k)),
                    )
                    .collect();
                return Err(unknown_keyword("Stepper", &key, &known));
            }
        }
        let spec = kw.apply(FlightSpec::default(), false)?;
        spec.validate()?;
        Ok(study::stepper(&spec, duration)?)
    }

    /// `command` flown and, if it flies, recorded for the replay.
    fn fly(slf: &Bound<'_, Self>, command: Command) -> PyResult<Observed> {
        let mut this = borrow_mut(slf)?;
        let out = this.inner.fly(command)?;
        this.history.push(command);
        Ok(out)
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
        let inner = Self::build(Some(&options))?;
        let d = inner.disturbance();
        Ok(PyStepper {
            reset: (d.seed, d.run),
            inner,
            options: options.unbind(),
            history: Vec::new(),
        })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.reset.txt"))]
    #[pyo3(signature = (seed=None, run=None))]
    fn reset(
        slf: &Bound<'_, Self>,
        seed: Option<&Bound<'_, PyAny>>,
        run: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Observed> {
        let mut this = borrow_mut(slf)?;
        let seed = opt_int_arg(seed, "seed", 0, u64::MAX)?.unwrap_or(this.reset.0);
        let run = opt_int_arg(run, "run", 0, MAX_RUN)?.unwrap_or(this.reset.1);
        let out = this.inner.reset(seed, run)?;
        this.reset = (seed, run);
        this.history.clear();
        Ok(out)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.step.txt"))]
    #[pyo3(signature = (vx, vy, vz, yaw=0.0))]
    fn step(slf: &Bound<'_, Self>, vx: f64, vy: f64, vz: f64, yaw: f64) -> PyResult<Observed> {
        Self::fly(slf, Command::Velocity([vx, vy, vz, yaw]))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.step_rates.txt"))]
    #[pyo3(signature = (thrust, rates))]
    fn step_rates(
        slf: &Bound<'_, Self>,
        thrust: f64,
        rates: &Bound<'_, PyAny>,
    ) -> PyResult<Observed> {
        let w = super::convert::vec3_arg(rates, "rates")?;
        Self::fly(slf, Command::Rates([thrust, w.x, w.y, w.z]))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.hover_thrust.txt"))]
    #[getter]
    fn hover_thrust(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.rate_loop().hover_thrust())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.max_thrust.txt"))]
    #[getter]
    fn max_thrust(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.rate_loop().max_thrust())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.log.txt"))]
    #[pyo3(signature = ())]
    fn log(slf: &Bound<'_, Self>) -> PyResult<SimLog> {
        Ok(borrow(slf)?.inner.log().clone())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.time.txt"))]
    #[getter]
    fn time(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.time())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.duration.txt"))]
    #[getter]
    fn duration(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.duration())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.control_dt.txt"))]
    #[getter]
    fn control_dt(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(borrow(slf)?.inner.simulator().config().control_dt)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.waypoints.txt"))]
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

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.__getnewargs_ex__.txt"))]
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let options = borrow(slf)?.options.bind(py).copy()?;
        Ok((PyTuple::empty(py), options))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.__getstate__.txt"))]
    #[pyo3(signature = ())]
    fn __getstate__(slf: &Bound<'_, Self>) -> PyResult<State> {
        let this = borrow(slf)?;
        let commands = this.history.iter().map(|c| c.to_record()).collect();
        Ok((this.reset.0, this.reset.1, commands))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Stepper.__setstate__.txt"))]
    #[pyo3(signature = (state, /))]
    fn __setstate__(
        slf: &Bound<'_, Self>,
        state: (u64, u64, Vec<(String, [f64; 4])>),
    ) -> PyResult<()> {
        let mut this = borrow_mut(slf)?;
        let (seed, run, commands) = state;
        let commands = commands
            .iter()
            .map(|(kind, c)| Command::from_record("state", kind, *c))
            .collect::<Result<Vec<_>, _>>()?;
        this.inner.reset(seed, run)?;
        this.reset = (seed, run);
        this.history.clear();
        for c in commands {
            // a step that failed was not recorded: every one recorded flies again
            this.inner.fly(c)?;
            this.history.push(c);
        }
        Ok(())
    }
}

/// What [`PyStepper::__getstate__`] returns: seed, run and the commands flown since.
type State = (u64, u64, Vec<(&'static str, [f64; 4])>);

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Steppers.txt"))]
#[pyclass(module = "it2fpid._core", name = "Steppers")]
pub struct PySteppers {
    inner: Vec<Stepper>,
}

#[pymethods]
impl PySteppers {
    #[new]
    #[pyo3(signature = (n, **options))]
    fn new(n: &Bound<'_, PyAny>, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let n = int_arg(n, "n", 1, 1 << 20)? as usize;
        let one = PyStepper::build(options)?;
        Ok(PySteppers {
            inner: vec![one; n],
        })
    }

    /// Number of vehicles.
    fn __len__(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(borrow(slf)?.inner.len())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Steppers.reset.txt"))]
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
        let run = opt_int_arg(run, "run", 0, MAX_RUN)?.unwrap_or(0);
        Ok(this.inner[i].reset(seed, run)?)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Steppers.step.txt"))]
    #[pyo3(signature = (commands, active))]
    fn step(
        slf: &Bound<'_, Self>,
        commands: &Bound<'_, PyAny>,
        active: Vec<bool>,
    ) -> PyResult<Steps> {
        Self::step_all(slf, commands, active, Command::Velocity)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/Steppers.step_rates.txt"))]
    #[pyo3(signature = (commands, active))]
    fn step_rates(
        slf: &Bound<'_, Self>,
        commands: &Bound<'_, PyAny>,
        active: Vec<bool>,
    ) -> PyResult<Steps> {
        Self::step_all(slf, commands, active, Command::Rates)
    }
}

impl PySteppers {
    /// Row `i` of `commands` ``(n, 4)`` as `kind` for every active vehicle, flown by the
    /// core's [`step_all`] (Ctrl-C between vehicles).
    fn step_all(
        slf: &Bound<'_, Self>,
        commands: &Bound<'_, PyAny>,
        active: Vec<bool>,
        kind: fn([f64; 4]) -> Command,
    ) -> PyResult<Steps> {
        let mut this = borrow_mut(slf)?;
        let n = this.inner.len();
        let c = super::convert::array_arg(commands, "commands", &[n, 4])?;
        if active.len() != n {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "active must have {n} entries, got {}",
                active.len()
            )));
        }
        let commands: Vec<Option<Command>> = c
            .chunks_exact(4)
            .zip(&active)
            .map(|(r, a)| a.then(|| kind([r[0], r[1], r[2], r[3]])))
            .collect();
        let (steps, signal) =
            with_signals(slf.py(), |stop| step_all(&mut this.inner, &commands, stop));
        // the signal handler's exception, not the core's report that the steps stopped
        match signal {
            Some(e) => Err(e),
            None => Ok(steps?),
        }
    }
}
