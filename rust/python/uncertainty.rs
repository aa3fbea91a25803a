//! Tuning and Monte Carlo from Python: `tune`, `montecarlo` and their distributed phases.
//! Dicts in, dicts out; the core validates and flies.
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use super::convert::{dict_arg, f64_arg, f64_args, int_arg};
use super::disturbance::{course_altitude, name_of, noise_dict, noise_from, wind_dict, wind_from};
use super::errors::{type_error, unknown_keyword};
use super::interrupt::interruptible;
use super::metrics::{metrics_dict, reals};
use crate::error::{Expected, ParamError};
use crate::sim::study::{
    self, AxisKind, Contender, FlightSpec, Stat, TuneKind, TuneOptions, QUANTITIES,
};

/// The names `controllers` may use.
pub const CONTENDER_NAMES: [&str; 5] = ["PS-1", "PS-2", "PS-3", "T1", "PID"];
const CONTENDER_KEYS: [&str; 8] = [
    "name",
    "controller",
    "alpha",
    "kp",
    "kd",
    "ka",
    "kb",
    "pid_gains",
];

/// A named controller with `base`'s fuzzy gains (PS-1..3, T1) or the default PID.
fn named_contender(name: &str, base: &FlightSpec) -> PyResult<Contender> {
    let all = study::default_contenders();
    let i = CONTENDER_NAMES
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| {
            PyErr::from(ParamError::formatted(
                "controllers",
                format!("{name:?}"),
                Expected::OneOf(&CONTENDER_NAMES),
            ))
        })?;
    let mut c = all[i].clone();
    if let AxisKind::Fuzzy = c.axis {
        c.gains = base.gains;
    }
    Ok(c)
}

/// A controller setting: a name of [`CONTENDER_NAMES`] or a dict of [`CONTENDER_KEYS`]
/// (`controller` "fpid" (default) or "pid"; `alpha` default 1, the type-1 FPID; missing gains:
/// `base`'s).
pub fn contender_from(v: &Bound<'_, PyAny>, k: usize, base: &FlightSpec) -> PyResult<Contender> {
    let what = format!("controllers[{k}]");
    if v.is_instance_of::<PyString>() {
        return named_contender(&name_of(v, &what)?, base);
    }
    let d = dict_arg(v, &what)?;
    let mut name = format!("controller {k}");
    let (mut kind, mut alpha, mut gains) = ("fpid".to_string(), 1.0, base.gains);
    let mut pid = study::DEFAULT_PID_GAINS;
    for (key, val) in d.iter() {
        let key = name_of(&key, &format!("{what} key"))?;
        if !CONTENDER_KEYS.contains(&key.as_str()) {
            return Err(unknown_keyword(&what, &key, &CONTENDER_KEYS));
        }
        if val.is_none() {
            continue;
        }
        let field = format!("{what}.{key}");
        match key.as_str() {
            "name" => name = name_of(&val, &field)?,
            "controller" => kind = name_of(&val, &field)?,
            "alpha" => alpha = f64_arg(&val, &field)?,
            "kp" => gains.kp = f64_arg(&val, &field)?,
            "kd" => gains.kd = f64_arg(&val, &field)?,
            "ka" => gains.ka = f64_arg(&val, &field)?,
            "kb" => gains.kb = f64_arg(&val, &field)?,
            _ => {
                let [a, b, c] = reals::<3>(&val, &field, "a tuple (kp, ki, kd) of real numbers")?;
                pid = (a, b, c);
            }
        }
    }
    match kind.as_str() {
        "fpid" => {
            crate::control::FpidGains::new(gains.kp, gains.kd, gains.ka, gains.kb)
                .map_err(|e| e.prefixed(&format!("{what}.")))?;
            Ok(Contender::fuzzy(&name, alpha, gains)
                .map_err(|e| e.prefixed(&format!("{what}.")))?)
        }
        "pid" => {
            let (a, b, c) = pid;
            crate::control::Pid::new(a, b, c, base.options)
                .map_err(|e| e.prefixed(&format!("{what}.")))?;
            Ok(Contender::pid(&name, a, b, c))
        }
        other => Err(ParamError::formatted(
            format!("{what}.controller"),
            format!("{other:?}"),
            Expected::OneOf(&["fpid", "pid"]),
        )
        .into()),
    }
}

/// A controller as the dict [`contender_from`] reads back.
pub fn contender_dict<'py>(py: Python<'py>, c: &Contender) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &c.name)?;
    match c.axis {
        AxisKind::Fuzzy => {
            d.set_item("controller", "fpid")?;
            d.set_item("alpha", c.fou.alpha1())?;
            super::study::put_gains(&d, &c.gains)?;
        }
        AxisKind::Pid { kp, ki, kd } => {
            d.set_item("controller", "pid")?;
            d.set_item("pid_gains", (kp, ki, kd))?;
        }
    }
    Ok(d)
}

fn stat_dict<'py>(py: Python<'py>, s: &Stat) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let f = |x: f64| Some(x).filter(|x| x.is_finite());
    d.set_item("n", s.n)?;
    d.set_item("mean", f(s.mean))?;
    d.set_item("std", f(s.std))?;
    d.set_item("ci", (f(s.ci.0), f(s.ci.1)))?;
    Ok(d)
}

/// The keywords `montecarlo` and `tune` take for themselves.
const STUDY_KEYS: [&str; 3] = ["wind", "noise", "seed"];

/// The base spec of a study: the fly options, the vehicle with RotorS rotor drag unless the
/// options set `rotor_drag`, and `wind`, `noise`, `seed`.
fn study_spec(
    kwargs: Option<&Bound<'_, PyDict>>,
    function: &str,
    wind: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    seed: u64,
) -> PyResult<FlightSpec> {
    if let Some(kw) = kwargs {
        for k in STUDY_KEYS {
            if kw.contains(k)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "{function}() takes {k:?} as its own keyword only once"
                )));
            }
        }
        // the study chooses these itself: the runs, and the controllers from its own argument
        for k in ["run", "controller", "pid_gains"] {
            if kw.contains(k)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "{function}() got an unexpected keyword argument {k:?}: the runs are the \
                     study's and the controllers are given by its first argument"
                )));
            }
        }
    }
    let mut base = FlightSpec::default();
    base.vehicle.rotor_drag = crate::uav::defaults::ROTORS_ROTOR_DRAG;
    let mut spec = super::study::apply_flight_kwargs(base, kwargs, function, false)?;
    spec.disturbance.wind = wind_from(wind, course_altitude(&spec))?;
    spec.disturbance.noise = noise_from(noise)?;
    spec.disturbance.seed = seed;
    spec.validate()?;
    Ok(spec)
}

fn runs_list<'py>(
    py: Python<'py>,
    contenders: &[Contender],
    runs: &[study::Run],
) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for r in runs {
        let d = PyDict::new(py);
        d.set_item("controller", &contenders[r.controller].name)?;
        d.set_item("run", r.run)?;
        for (q, name) in QUANTITIES.iter().enumerate().take(5) {
            d.set_item(*name, r.quantity(q))?;
        }
        d.set_item("stable", r.quantity(5) == Some(1.0))?;
        d.set_item("bounded", r.quantity(6) == Some(1.0))?;
        match &r.outcome {
            Ok(m) => {
                d.set_item("instability", m.instability.map(|i| i.to_string()))?;
                d.set_item("failed", None::<String>)?;
            }
            Err(msg) => {
                d.set_item("instability", "the flight failed")?;
                d.set_item("failed", msg)?;
            }
        }
        out.append(d)?;
    }
    Ok(out)
}

/// The units of the summarised quantities for a spec whose error is `error_unit`.
fn units<'py>(py: Python<'py>, error_unit: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (q, u) in QUANTITIES
        .iter()
        .zip([error_unit, "m", "m", "s", "s", "1", "1"])
    {
        d.set_item(*q, u)?;
    }
    Ok(d)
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
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<McSetup> {
    let n_runs = match n_runs.filter(|v| !v.is_none()) {
        None => 100,
        Some(v) => int_arg(v, "n_runs", 1, study::MAX_FLIGHTS as u64)?,
    };
    let seed = match seed.filter(|v| !v.is_none()) {
        None => 0,
        Some(v) => int_arg(v, "seed", 0, u64::MAX)?,
    };
    let spec = study_spec(kwargs, "montecarlo", wind, noise, seed)?;
    let contenders: Vec<Contender> = match controllers.filter(|v| !v.is_none()) {
        None => CONTENDER_NAMES
            .iter()
            .map(|n| named_contender(n, &spec))
            .collect::<PyResult<_>>()?,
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
                .map(|(k, item)| contender_from(item, k, &spec))
                .collect::<PyResult<_>>()?
        }
    };
    // the summary is keyed by name
    for (k, c) in contenders.iter().enumerate() {
        if contenders[..k].iter().any(|d| d.name == c.name) {
            return Err(ParamError::formatted(
                format!("controllers[{k}].name"),
                format!("{:?}", c.name),
                Expected::Custom("must differ from the other controllers' names".into()),
            )
            .into());
        }
    }
    Ok(McSetup {
        spec,
        contenders,
        n_runs,
    })
}

fn get_f64(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        None => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid runs: a record without {key:?}"
        ))),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => Ok(Some(f64_arg(&v, &format!("runs[].{key}"))?)),
    }
}

/// The result dict of `montecarlo` from the run records (in any order; each (controller,
/// run) exactly once): the same bits whether the records were flown here or on workers.
fn mc_result<'py>(
    py: Python<'py>,
    setup: &McSetup,
    records: &Bound<'py, PyList>,
) -> PyResult<Bound<'py, PyDict>> {
    let McSetup {
        spec,
        contenders,
        n_runs,
    } = setup;
    let n = *n_runs as usize;
    let names: Vec<String> = contenders.iter().map(|c| c.name.clone()).collect();
    if (names.len() as u128) * (n as u128) > study::MAX_FLIGHTS as u128 {
        return Err(ParamError::new(
            "n_runs",
            n,
            Expected::Custom(
                format!(
                    "must be at most {} with {} controllers",
                    study::MAX_FLIGHTS / names.len().max(1),
                    names.len()
                )
                .into(),
            ),
        )
        .into());
    }
    let mut slots: Vec<Option<(study::RunValues, Bound<'py, PyAny>)>> =
        (0..names.len() * n).map(|_| None).collect();
    for item in records.iter() {
        let d = dict_arg(&item, "runs[]")?;
        let name: String = name_of(
            &d.get_item("controller")?.ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err("a run without controller")
            })?,
            "runs[].controller",
        )?;
        let c = names.iter().position(|x| *x == name).ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!("a run of unknown controller {name:?}"))
        })?;
        let k = match d.get_item("run")? {
            Some(v) => int_arg(&v, "runs[].run", 0, n as u64 - 1)? as usize,
            None => return Err(pyo3::exceptions::PyValueError::new_err("a run without run")),
        };
        let mut values = [None; QUANTITIES.len()];
        for (q, key) in QUANTITIES.iter().enumerate().take(5) {
            values[q] = get_f64(d, key)?;
        }
        let flag = |key: &str| -> PyResult<f64> {
            Ok(
                if d.get_item(key)?
                    .is_some_and(|v| v.is_truthy().unwrap_or(false))
                {
                    1.0
                } else {
                    0.0
                },
            )
        };
        values[5] = Some(flag("stable")?);
        values[6] = Some(flag("bounded")?);
        let failed = d.get_item("failed")?.is_some_and(|v| !v.is_none());
        let slot = &mut slots[c * n + k];
        if slot.is_some() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "run {k} of {name:?} given twice"
            )));
        }
        *slot = Some((study::RunValues { values, failed }, item.clone()));
    }
    let mut values = Vec::with_capacity(slots.len());
    let ordered = PyList::empty(py);
    for (i, s) in slots.into_iter().enumerate() {
        let (v, rec) = s.ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "run {} of {:?} is missing",
                i % n,
                names[i / n]
            ))
        })?;
        values.push(v);
        ordered.append(rec)?;
    }
    let seed = spec.disturbance.seed;
    let (summaries, differences) =
        interruptible(py, |c| study::summarise(&names, &values, n, seed, c))?
            .ok_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err(()))?;
    let d = PyDict::new(py);
    let cs = PyList::empty(py);
    for c in contenders {
        cs.append(contender_dict(py, c)?)?;
    }
    d.set_item("controllers", cs)?;
    d.set_item("n_runs", n_runs)?;
    d.set_item("seed", seed)?;
    d.set_item("wind", wind_dict(py, &spec.disturbance.wind)?)?;
    d.set_item("noise", noise_dict(py, &spec.disturbance.noise)?)?;
    d.set_item("quantities", QUANTITIES.to_vec())?;
    let unit = if spec.metrics.error.name() == "mse" {
        "m^2"
    } else {
        "m"
    };
    d.set_item("error_kind", spec.metrics.error.name())?;
    d.set_item("units", units(py, unit)?)?;
    d.set_item("confidence", study::CONFIDENCE)?;
    d.set_item("runs", ordered)?;
    let summary = PyDict::new(py);
    for s in &summaries {
        let sd = PyDict::new(py);
        sd.set_item("n_failed", s.n_failed)?;
        for (q, st) in QUANTITIES.iter().zip(&s.stats) {
            sd.set_item(*q, stat_dict(py, st)?)?;
        }
        summary.set_item(&s.name, sd)?;
    }
    d.set_item("summary", summary)?;
    let diffs = PyList::empty(py);
    for p in &differences {
        let pd = stat_dict(py, &p.stat)?;
        pd.set_item("a", &names[p.a])?;
        pd.set_item("b", &names[p.b])?;
        pd.set_item("quantity", QUANTITIES[p.quantity])?;
        diffs.append(pd)?;
    }
    d.set_item("differences", diffs)?;
    Ok(d)
}

/// Fly `controllers` through `n_runs` paired realisations of `wind` and `noise`. See the stub.
#[pyfunction]
#[pyo3(signature = (controllers=None, n_runs=None, *, wind=None, noise=None, seed=None, parallel=true, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo<'py>(
    py: Python<'py>,
    controllers: Option<&Bound<'py, PyAny>>,
    n_runs: Option<&Bound<'py, PyAny>>,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = mc_setup(controllers, n_runs, wind, noise, seed, kwargs)?;
    let runs = interruptible(py, |c| {
        study::montecarlo_runs(&setup.spec, &setup.contenders, 0..setup.n_runs, parallel, c)
    })??;
    let records = runs_list(py, &setup.contenders, &runs)?;
    mc_result(py, &setup, &records)
}

/// Runs `start..stop` of every controller of a `montecarlo` call, as its run records: the
/// unit of work of a distributed Monte Carlo (`it2fpid.montecarlo(..., executor=...)`).
/// `stop = start` checks the arguments and flies nothing.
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
) -> PyResult<Bound<'py, PyList>> {
    let setup = mc_setup(controllers, n_runs, wind, noise, seed, kwargs)?;
    if start > stop || stop > setup.n_runs {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid runs {start}..{stop}: must lie within 0..n_runs = 0..{}",
            setup.n_runs
        )));
    }
    let runs = interruptible(py, |c| {
        study::montecarlo_runs(&setup.spec, &setup.contenders, start..stop, parallel, c)
    })??;
    runs_list(py, &setup.contenders, &runs)
}

/// The result of a `montecarlo` call from its run records (gathered from workers).
#[pyfunction]
#[pyo3(signature = (controllers, n_runs, records, *, wind=None, noise=None, seed=None, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn _montecarlo_result<'py>(
    py: Python<'py>,
    controllers: Option<&Bound<'py, PyAny>>,
    n_runs: Option<&Bound<'py, PyAny>>,
    records: &Bound<'py, PyList>,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = mc_setup(controllers, n_runs, wind, noise, seed, kwargs)?;
    mc_result(py, &setup, records)
}

/// Everything `tune` reads from its arguments.
struct TuneSetup {
    spec: FlightSpec,
    kind: TuneKind,
    start: Contender,
    options: TuneOptions,
    free_alpha: bool,
}

#[allow(clippy::too_many_arguments)]
fn tune_setup(
    py: Python<'_>,
    controller: Option<&Bound<'_, PyAny>>,
    free_alpha: bool,
    budget: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    overshoot_weight: Option<&Bound<'_, PyAny>>,
    chains: Option<&Bound<'_, PyAny>>,
    parallel: bool,
    wind: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<TuneSetup> {
    let mut options = TuneOptions {
        parallel,
        ..TuneOptions::default()
    };
    if let Some(v) = chains.filter(|v| !v.is_none()) {
        options.chains = int_arg(v, "chains", 1, 64)? as usize;
    }
    if let Some(v) = budget.filter(|v| !v.is_none()) {
        options.budget = int_arg(v, "budget", 1, study::MAX_TUNE_BUDGET as u64)? as usize;
    }
    if let Some(v) = seed.filter(|v| !v.is_none()) {
        options.seed = int_arg(v, "seed", 0, u64::MAX)?;
    }
    f64_args!(?overshoot_weight);
    if let Some(w) = overshoot_weight {
        options.overshoot_weight = w;
    }
    options.validate()?;
    let spec = study_spec(kwargs, "tune", wind, noise, 0)?;
    let start = match controller.filter(|v| !v.is_none()) {
        None => named_contender("PS-2", &spec)?,
        Some(v) => contender_from(v, 0, &spec)
            .map_err(|e| rename(py, e, "controllers[0]", "controller"))?,
    };
    let kind = match start.axis {
        AxisKind::Pid { .. } => TuneKind::Pid,
        AxisKind::Fuzzy if free_alpha => TuneKind::Fuzzy { alpha: None },
        AxisKind::Fuzzy => TuneKind::Fuzzy {
            alpha: Some(start.fou.alpha1()),
        },
    };
    Ok(TuneSetup {
        spec,
        kind,
        start,
        options,
        free_alpha,
    })
}

fn tune_dict<'py>(py: Python<'py>, s: &TuneSetup, t: study::Tuned) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("controller", contender_dict(py, &t.contender)?)?;
    d.set_item("cost", t.cost)?;
    d.set_item("initial_cost", t.initial_cost)?;
    d.set_item("evaluations", t.evaluations)?;
    d.set_item("free_alpha", s.free_alpha)?;
    d.set_item("budget", s.options.budget)?;
    d.set_item("seed", s.options.seed)?;
    d.set_item("overshoot_weight", s.options.overshoot_weight)?;
    let flight_time = s.spec.course.reference()?.duration();
    d.set_item("metrics", metrics_dict(py, &t.metrics, flight_time)?)?;
    Ok(d)
}

/// Tune one controller's gains on the course. See the stub.
#[pyfunction]
#[pyo3(signature = (
    controller=None, *, free_alpha=false, budget=None, seed=None, overshoot_weight=None,
    chains=None, parallel=true, wind=None, noise=None, **kwargs
))]
#[allow(clippy::too_many_arguments)]
pub fn tune<'py>(
    py: Python<'py>,
    controller: Option<&Bound<'py, PyAny>>,
    free_alpha: bool,
    budget: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    overshoot_weight: Option<&Bound<'py, PyAny>>,
    chains: Option<&Bound<'py, PyAny>>,
    parallel: bool,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = tune_setup(
        py,
        controller,
        free_alpha,
        budget,
        seed,
        overshoot_weight,
        chains,
        parallel,
        wind,
        noise,
        kwargs,
    )?;
    let name = s.start.name.clone();
    let t = interruptible(py, |c| {
        study::tune(&s.spec, s.kind, &s.start, &name, &s.options, c)
    })??;
    tune_dict(py, &s, t)
}

/// The keywords of `tune` itself (the others are the flight's).
const TUNE_OWN: [&str; 9] = [
    "controller",
    "free_alpha",
    "budget",
    "seed",
    "overshoot_weight",
    "chains",
    "parallel",
    "wind",
    "noise",
];

/// One phase of a `tune` call (its keywords in `kwargs`), the units of work of a distributed
/// tuning: `"chains"` -> the number of chains; `"chain"`, data `j` -> `(x, cost, evaluations)`
/// of chain `j`; `"result"`, data the chains' triples in order -> the result of `tune`.
#[pyfunction]
#[pyo3(signature = (phase, data, **kwargs))]
pub fn _tune_phase<'py>(
    py: Python<'py>,
    phase: &str,
    data: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (own, rest) = (PyDict::new(py), PyDict::new(py));
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let to = if TUNE_OWN.contains(&key.as_str()) {
                &own
            } else {
                &rest
            };
            to.set_item(k, v)?;
        }
    }
    let g = |k: &str| own.get_item(k).ok().flatten();
    let flag = |k: &str, default: bool| g(k).map_or(Ok(default), |v| v.is_truthy());
    let s = tune_setup(
        py,
        g("controller").as_ref(),
        flag("free_alpha", false)?,
        g("budget").as_ref(),
        g("seed").as_ref(),
        g("overshoot_weight").as_ref(),
        g("chains").as_ref(),
        flag("parallel", true)?,
        g("wind").as_ref(),
        g("noise").as_ref(),
        Some(&rest),
    )?;
    let name = s.start.name.clone();
    match phase {
        "chains" => Ok(s.options.chains.into_pyobject(py)?.into_any()),
        "chain" => {
            let j = int_arg(data, "chain", 0, u64::MAX)? as usize;
            let m = interruptible(py, |c| {
                study::tune_chain(&s.spec, s.kind, &s.start, &name, &s.options, j, c)
            })??;
            Ok((m.x, m.f, m.evaluations).into_pyobject(py)?.into_any())
        }
        "result" => {
            let found: Vec<(Vec<f64>, f64, usize)> = data.extract()?;
            let minima: Vec<study::Minimum> = found
                .into_iter()
                .map(|(x, f, evaluations)| study::Minimum { x, f, evaluations })
                .collect();
            let t = interruptible(py, |c| {
                study::tune_finish(&s.spec, s.kind, &s.start, &name, &s.options, &minima, c)
            })??;
            Ok(tune_dict(py, &s, t)?.into_any())
        }
        other => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "unknown phase {other:?}"
        ))),
    }
}

/// The same exception with `from` replaced by `to` in its message (the single controller of
/// `tune` is `controller`, not `controllers[0]`).
fn rename(py: Python<'_>, e: PyErr, from: &str, to: &str) -> PyErr {
    let msg = e.value(py).to_string().replace(from, to);
    if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py) {
        pyo3::exceptions::PyTypeError::new_err(msg)
    } else if e.is_instance_of::<pyo3::exceptions::PyValueError>(py) {
        pyo3::exceptions::PyValueError::new_err(msg)
    } else {
        e
    }
}
