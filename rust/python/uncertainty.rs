//! Tuning and Monte Carlo from Python: `tune`, `montecarlo` and their distributed phases.
//! Arguments in; the core validates, flies and builds the results, which convert by derive.
//! The records workers send back are the core's bytes ([`study::Run::to_bytes`],
//! [`study::Minimum::to_bytes`]), so a local study never builds its records as Python objects.
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString};
use pyo3::IntoPyObject;

use super::convert::{self, int_arg, opt_f64_arg, opt_int_arg, pid_gains_arg};
use super::convert::{keyword_function, keywords};
use super::disturbance::{name_of, noise_from, wind_from};
use super::errors::{type_error, Wrap};
use super::interrupt::interruptible;
use super::study::{apply_flight_kwargs, flight_function, reject_unknown, FlightKwargs};
use crate::error::{Expected, ParamError};
use crate::sim::study::{
    self, Contender, ControllerSpec, FlightSpec, MonteCarlo, TuneKind, TuneOptions, TuneReport,
    CONTENDER_NAMES,
};

keywords! {
    /// A controller setting as a dict (`controllers=` items, `controller=` of `tune`).
    SettingDict { name, controller, alpha, kp, kd, ka, kb, pid_gains, system }
}

/// The controller setting `what` (`controllers[k]`, or the single `controller` of `tune`): a
/// name of [`CONTENDER_NAMES`] or a dict of `SettingDict::KEYS`, read into the core's
/// [`ControllerSpec`] (which fills the defaults: `base`'s gains, ...).
pub fn contender_from(
    v: &Bound<'_, PyAny>,
    what: &str,
    k: usize,
    base: &FlightSpec,
) -> PyResult<Contender> {
    if v.is_instance_of::<PyString>() {
        return Ok(Contender::named(&name_of(v, what)?, base)?);
    }
    let d = SettingDict::read(v, what)?;
    let field = |key: &str| format!("{what}.{key}");
    let str_of = |v: &Option<Bound<'_, PyAny>>, key: &str| {
        v.as_ref().map(|v| name_of(v, &field(key))).transpose()
    };
    let f64_of = |v: &Option<Bound<'_, PyAny>>, key: &str| opt_f64_arg(v, &field(key));
    let spec = ControllerSpec {
        name: str_of(&d.name, "name")?,
        controller: str_of(&d.controller, "controller")?,
        alpha: f64_of(&d.alpha, "alpha")?,
        kp: f64_of(&d.kp, "kp")?,
        kd: f64_of(&d.kd, "kd")?,
        ka: f64_of(&d.ka, "ka")?,
        kb: f64_of(&d.kb, "kb")?,
        pid_gains: d
            .pid_gains
            .as_ref()
            .map(|v| pid_gains_arg(v, &field("pid_gains")))
            .transpose()?,
        system: d
            .system
            .as_ref()
            .map(|v| super::fls::system_arg(v, &format!("{what}.")))
            .transpose()?,
    };
    Ok(spec.contender(what, k, base)?)
}

type Flight<'a> = dyn Fn(FlightSpec) -> PyResult<FlightSpec> + 'a;

/// The `**kwargs` of a hidden phase of `function` as its flight keywords, after
/// [`refuse_study_keys`].
fn phase_flight<'a>(
    kwargs: Option<&'a Bound<'_, PyDict>>,
    function: &'a str,
) -> PyResult<impl Fn(FlightSpec) -> PyResult<FlightSpec> + 'a> {
    refuse_study_keys(kwargs, function)?;
    Ok(move |base| apply_flight_kwargs(base, kwargs, function, false))
}

/// A `TypeError` for a keyword a study sets itself (its runs, its controllers) or for any
/// other keyword its signature does not name.
fn refuse_study_keys(rest: Option<&Bound<'_, PyDict>>, function: &str) -> PyResult<()> {
    if let Some(kw) = rest {
        for k in ["run", "controller", "pid_gains"] {
            if kw.contains(k)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "{function}() got an unexpected keyword argument {k:?}: the runs are the \
                     study's and the controllers are given by its first argument"
                )));
            }
        }
    }
    Ok(())
}

/// The base spec of a study: the flight keywords over the study's flight model
/// ([`FlightSpec::study_model`]; what `vehicle` and `velocity_gains` state overrides it), and
/// `wind`, `noise`, `seed`.
fn study_spec(
    flight: &Flight<'_>,
    wind: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    seed: u64,
) -> PyResult<FlightSpec> {
    let mut spec = flight(FlightSpec::study())?;
    spec.disturbance.wind = wind_from(wind, spec.course.start_altitude())?;
    spec.disturbance.noise = noise_from(noise)?;
    spec.disturbance.seed = seed;
    spec.validate()?;
    Ok(spec)
}

/// Everything `montecarlo` reads from its arguments: the spec, the controllers, `n_runs`.
struct McSetup {
    spec: FlightSpec,
    contenders: Vec<Contender>,
    n_runs: u64,
}

fn mc_setup(
    controllers: Option<&Bound<'_, PyAny>>,
    n_runs: Option<&Bound<'_, PyAny>>,
    wind: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    flight: &Flight<'_>,
) -> PyResult<McSetup> {
    let n_runs = opt_int_arg(n_runs, "n_runs", 1, study::MAX_FLIGHTS as u64)?;
    let n_runs = n_runs.unwrap_or(MonteCarlo::DEFAULT_RUNS);
    let seed = opt_int_arg(seed, "seed", 0, u64::MAX)?.unwrap_or(0);
    let spec = study_spec(flight, wind, noise, seed)?;
    let contenders: Vec<Contender> = match controllers.filter(|v| !v.is_none()) {
        None => CONTENDER_NAMES
            .iter()
            .map(|n| Contender::named(n, &spec))
            .collect::<Result<_, _>>()?,
        Some(v) if v.is_instance_of::<PyString>() => {
            return Err(type_error("controllers", v, "a list of names or dicts"))
        }
        Some(v) => {
            let items: Vec<Bound<'_, PyAny>> = v
                .try_iter()
                .map_err(|_| type_error("controllers", v, "a list of names or dicts"))?
                .collect::<PyResult<_>>()?;
            items
                .iter()
                .enumerate()
                .map(|(k, item)| contender_from(item, &format!("controllers[{k}]"), k, &spec))
                .collect::<PyResult<_>>()?
        }
    };
    Contender::check_names(&contenders)?;
    Ok(McSetup {
        spec,
        contenders,
        n_runs,
    })
}

flight_function! {
    study pub fn montecarlo<'py>(
        py: Python<'py>,
        controllers: Option<&Bound<'py, PyAny>>,
        n_runs: Option<&Bound<'py, PyAny>>,
        wind: Option<&Bound<'py, PyAny>>,
        noise: Option<&Bound<'py, PyAny>>,
        seed: Option<&Bound<'py, PyAny>>,
        parallel: bool,
    ) signature (
        controllers=None, n_runs=None, *, wind=None, noise=None, seed=None, parallel=true,
    ) flight kw, rest rest -> PyResult<Bound<'py, PyAny>> {
        refuse_study_keys(rest, "montecarlo")?;
        reject_unknown(rest, "montecarlo")?;
        let flight = |base| kw.apply(base, false);
        let s = mc_setup(controllers, n_runs, wind, noise, seed, &flight)?;
        let mc = interruptible(py, |c| {
            study::montecarlo(&s.spec, &s.contenders, s.n_runs, parallel, c)
        })??;
        Ok(mc.into_pyobject(py)?.into_any())
    }
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_montecarlo_runs.txt"))]
#[pyfunction]
#[pyo3(signature = (controllers, n_runs, start, stop, *, wind=None, noise=None, seed=None, parallel=true, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn _montecarlo_runs<'py>(
    py: Python<'py>,
    controllers: Option<&Bound<'py, PyAny>>,
    n_runs: Option<&Bound<'py, PyAny>>,
    start: u64,
    stop: u64,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(u64, Bound<'py, PyBytes>)> {
    let flight = phase_flight(kwargs, "montecarlo")?;
    let s = mc_setup(controllers, n_runs, wind, noise, seed, &flight)?;
    if start > stop || stop > s.n_runs {
        return Err(ParamError::formatted(
            "runs",
            format!("{start}..{stop}"),
            Expected::Custom(format!("must lie within 0..n_runs = 0..{}", s.n_runs).into()),
        )
        .into());
    }
    let runs = interruptible(py, |c| {
        study::montecarlo_runs(&s.spec, &s.contenders, start..stop, parallel, c)
    })??;
    Ok((s.n_runs, PyBytes::new(py, &study::Run::to_bytes(&runs))))
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_montecarlo_result.txt"))]
#[pyfunction]
#[pyo3(signature = (controllers, n_runs, records, *, wind=None, noise=None, seed=None, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn _montecarlo_result<'py>(
    py: Python<'py>,
    controllers: Option<&Bound<'py, PyAny>>,
    n_runs: Option<&Bound<'py, PyAny>>,
    records: Vec<Bound<'py, PyBytes>>,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let flight = phase_flight(kwargs, "montecarlo")?;
    let s = mc_setup(controllers, n_runs, wind, noise, seed, &flight)?;
    let runs = convert::records(&records, "records", study::Run::from_bytes)?;
    let runs = runs.into_iter().flatten().collect();
    let mc = interruptible(py, |c| {
        MonteCarlo::from_runs(&s.spec, &s.contenders, s.n_runs, runs, c)
    })??;
    Ok(mc.into_pyobject(py)?.into_any())
}

/// Everything `tune` reads from its arguments.
struct TuneSetup {
    spec: FlightSpec,
    kind: TuneKind,
    start: Contender,
    options: TuneOptions,
    free_alpha: bool,
}

keywords! {
    /// The keywords of `tune` and its phases as given, but for `free_alpha` and `parallel`.
    TuneKwargs { controller, budget, seed, overshoot_weight, chains, optimiser, wind, noise }
}

fn tune_setup(
    kw: &TuneKwargs<'_>,
    free_alpha: bool,
    parallel: bool,
    flight: &Flight<'_>,
) -> PyResult<TuneSetup> {
    let mut options = TuneOptions {
        parallel,
        ..TuneOptions::default()
    };
    options.optimiser = Wrap::opt(&kw.optimiser, "optimiser")?.unwrap_or(options.optimiser);
    if let Some(n) = opt_int_arg(&kw.chains, "chains", 1, 64)? {
        options.chains = n as usize;
    }
    if let Some(n) = opt_int_arg(&kw.budget, "budget", 1, study::MAX_TUNE_BUDGET as u64)? {
        options.budget = n as usize;
    }
    options.seed = opt_int_arg(&kw.seed, "seed", 0, u64::MAX)?.unwrap_or(options.seed);
    let weight = opt_f64_arg(&kw.overshoot_weight, "overshoot_weight")?;
    options.overshoot_weight = weight.unwrap_or(options.overshoot_weight);
    options.validate()?;
    let spec = study_spec(flight, kw.wind.as_ref(), kw.noise.as_ref(), 0)?;
    let start = match &kw.controller {
        None => Contender::named("PS-2", &spec)?,
        Some(v) => contender_from(v, "controller", 0, &spec)?,
    };
    let kind = TuneKind::of(&start, free_alpha);
    Ok(TuneSetup {
        spec,
        kind,
        start,
        options,
        free_alpha,
    })
}

flight_function! {
    study pub fn tune<'py>(
        py: Python<'py>,
        controller: Option<Bound<'py, PyAny>>,
        free_alpha: bool,
        budget: Option<Bound<'py, PyAny>>,
        seed: Option<Bound<'py, PyAny>>,
        overshoot_weight: Option<Bound<'py, PyAny>>,
        chains: Option<Bound<'py, PyAny>>,
        optimiser: Option<Bound<'py, PyAny>>,
        parallel: bool,
        wind: Option<Bound<'py, PyAny>>,
        noise: Option<Bound<'py, PyAny>>,
    ) signature (
        controller=None, *, free_alpha=false, budget=None, seed=None, overshoot_weight=None,
        chains=None, optimiser=None, parallel=true, wind=None, noise=None,
    ) flight kw, rest rest -> PyResult<TuneReport> {
        refuse_study_keys(rest, "tune")?;
        reject_unknown(rest, "tune")?;
        let own = TuneKwargs {
            controller,
            budget,
            seed,
            overshoot_weight,
            chains,
            optimiser,
            wind,
            noise,
        };
        let s = tune_setup(&own, free_alpha, parallel, &|base| kw.apply(base, false))?;
        let name = s.start.name.clone();
        let t = interruptible(py, |c| {
            study::tune(&s.spec, s.kind, &s.start, &name, &s.options, c)
        })??;
        Ok(TuneReport::new(&s.spec, s.free_alpha, &s.options, t)?)
    }
}

keyword_function! {
    [controller budget seed overshoot_weight chains optimiser wind noise]
    TuneKwargs pub fn _tune_phase<'py>(
        py: Python<'py>,
        phase: &str,
        data: &Bound<'py, PyAny>,
        free_alpha: bool,
        parallel: bool
    ) (phase, data, *, free_alpha=false, parallel=true,) own, kwargs
        -> PyResult<Bound<'py, PyAny>> {
        let flight = phase_flight(kwargs, "tune")?;
        let s = tune_setup(&own, free_alpha, parallel, &flight)?;
        let name = s.start.name.clone();
        match phase {
            "chains" => Ok(s.options.chains.into_pyobject(py)?.into_any()),
            "chain" => {
                let j = int_arg(data, "chain", 0, u64::MAX)? as usize;
                let m = interruptible(py, |c| {
                    study::tune_chain(
                        std::slice::from_ref(&s.spec),
                        s.kind,
                        &s.start,
                        &name,
                        &s.options,
                        j,
                        c,
                    )
                })??;
                Ok(PyBytes::new(py, &m.to_bytes()).into_any())
            }
            "result" => {
                let found: Vec<Bound<'py, PyBytes>> = data.extract()?;
                let minima = convert::records(&found, "chains", study::Minimum::from_bytes)?;
                let t = interruptible(py, |c| {
                    study::tune_finish(
                        std::slice::from_ref(&s.spec),
                        s.kind,
                        &s.start,
                        &name,
                        &s.options,
                        &minima,
                        c,
                    )
                })??;
                let report = TuneReport::new(&s.spec, s.free_alpha, &s.options, t)?;
                Ok(report.into_pyobject(py)?.into_any())
            }
            other => Err(ParamError::formatted(
                "phase",
                format!("{other:?}"),
                Expected::OneOf(&["chains", "chain", "result"]),
            )
            .into()),
        }
    }
}
