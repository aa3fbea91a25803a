//! The case study from Python: `fly`, `reproduce`, `sweep`. Keyword arguments fill the fields
//! of a core [`FlightSpec`] (whose `Default` is the paper's flight) in one match; the core
//! validates and flies it.
use nalgebra::Vector3;
use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::control::gains_from;
use super::convert::{self, array_arg, f64_arg, f64_args, int_arg, vector_arg};
use super::errors::{type_error, unknown_keyword};
use super::interrupt::interruptible;
use super::metrics::{
    metric_name, metric_spec_dict, metric_spec_from, metrics_dict, reals, summary_dict,
};
use super::sim::log_to_dict;
use crate::control::FpidGains;
use crate::fuzzy::Fou;
use crate::reference::{ReferenceKind, DEFAULT_LINE_SPEED};
use crate::sim::study::{
    self, AxisKind, Flight, FlightSpec, Preset, SweepGrid, Waypoints, CLAIMS, DEFAULT_PID_GAINS,
    ENTRIES, PAPER_SETTINGS, PRESET_NAMES,
};
use crate::sim::SimConfig;
use crate::uav::Y6;

/// The keyword arguments of `fly`, `reproduce` and `sweep`.
const FLIGHT_KEYS: [&str; 23] = [
    "preset",
    "metrics",
    "kp",
    "kd",
    "ka",
    "kb",
    "controller",
    "pid_gains",
    "reference",
    "speed",
    "waypoints",
    "n_waypoints",
    "hover_time",
    "integral_limit",
    "derivative_filter",
    "physics_dt",
    "control_dt",
    "vehicle",
    "velocity_gains",
    "wind",
    "noise",
    "seed",
    "run",
];

fn str_arg(v: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| type_error(name, v, "a str"))
}

fn one_of(name: &'static str, value: &str, names: &'static [&'static str]) -> PyErr {
    crate::error::ParamError::new(name, value, crate::error::Expected::OneOf(names)).into()
}

/// `spec` with the keyword arguments applied (a missing key or `None` keeps the default).
/// `sweep` passes `gain_lists = true`: its gains are lists, read by [`sweep_grid`].
pub(super) fn apply_flight_kwargs(
    mut spec: FlightSpec,
    kwargs: Option<&Bound<'_, PyDict>>,
    function: &str,
    gain_lists: bool,
) -> PyResult<FlightSpec> {
    let Some(kw) = kwargs else { return Ok(spec) };
    // the preset first: the other keywords change it
    if let Some(v) = kw.get_item("preset")?.filter(|v| !v.is_none()) {
        let name = str_arg(&v, "preset")?;
        let p = Preset::by_name(&name).ok_or_else(|| one_of("preset", &name, &PRESET_NAMES))?;
        spec.gains = p.gains;
        spec.course.kind = p.kind;
        spec.metrics = p.metrics;
    }
    let (mut reference, mut speed) = (None, None);
    let (mut controller, mut pid_gains) = (None, DEFAULT_PID_GAINS);
    let (mut vehicle, mut velocity_gains) = (None, None);
    let (mut wind, mut noise) = (None, None);
    for (k, v) in kw.iter() {
        let key: String = k.extract()?;
        if v.is_none() {
            if !FLIGHT_KEYS.contains(&key.as_str()) {
                return Err(unknown_keyword(function, &key, &FLIGHT_KEYS));
            }
            continue;
        }
        let name = key.as_str();
        match name {
            "preset" => {}
            "metrics" => spec.metrics = metric_spec_from(&v, spec.metrics)?,
            "kp" | "kd" | "ka" | "kb" if gain_lists => {}
            "kp" => spec.gains.kp = f64_arg(&v, name)?,
            "kd" => spec.gains.kd = f64_arg(&v, name)?,
            "ka" => spec.gains.ka = f64_arg(&v, name)?,
            "kb" => spec.gains.kb = f64_arg(&v, name)?,
            "controller" => controller = Some(str_arg(&v, name)?),
            "pid_gains" => {
                let [kp, ki, kd] = reals(&v, name, "a tuple (kp, ki, kd) of real numbers")?;
                pid_gains = (kp, ki, kd)
            }
            "reference" => reference = Some(str_arg(&v, name)?),
            "speed" => speed = Some(f64_arg(&v, name)?),
            "waypoints" => {
                let n = v
                    .len()
                    .map_err(|_| type_error(name, &v, "an (n, 3) array"))?;
                let flat = array_arg(&v, name, &[n, 3])?;
                spec.course.waypoints =
                    Waypoints::Custom(flat.chunks(3).map(Vector3::from_column_slice).collect());
            }
            "n_waypoints" => {
                let out_of_range = || {
                    let most = crate::reference::MAX_PAPER_WAYPOINTS as u64;
                    PyErr::from(crate::error::ParamError::formatted(
                        "n_waypoints",
                        super::errors::repr(&v),
                        crate::error::Expected::IntegerIn(1, most),
                    ))
                };
                if !v.is_instance_of::<pyo3::types::PyInt>() {
                    return Err(type_error(name, &v, "an int"));
                }
                let n = v.extract::<i64>().map_err(|_| out_of_range())?;
                let n = usize::try_from(n).map_err(|_| out_of_range())?;
                spec.course.waypoints = Waypoints::Paper(n);
            }
            "hover_time" => spec.course.hover_time = f64_arg(&v, name)?,
            "integral_limit" => spec.options.integral_limit = Some(f64_arg(&v, name)?),
            "derivative_filter" => spec.options.derivative_filter = Some(f64_arg(&v, name)?),
            "physics_dt" => spec.config.physics_dt = f64_arg(&v, name)?,
            "control_dt" => spec.config.control_dt = f64_arg(&v, name)?,
            "vehicle" => vehicle = Some(convert::dict_arg(&v, name)?.clone()),
            "velocity_gains" => velocity_gains = Some(convert::dict_arg(&v, name)?.clone()),
            "wind" => wind = Some(v.clone()),
            "noise" => noise = Some(v.clone()),
            "seed" => spec.disturbance.seed = int_arg(&v, "seed", 0, u64::MAX)?,
            "run" => {
                spec.disturbance.run = int_arg(&v, "run", 0, crate::sim::disturbance::MAX_RUN)?
            }
            _ => return Err(unknown_keyword(function, name, &FLIGHT_KEYS)),
        }
    }
    // the attitude loop runs with the physics and the log at the position-control rate
    spec.config = SimConfig::with_rates(spec.config.physics_dt, spec.config.control_dt);
    // no `reference`: the preset's; `speed` alone changes a line's speed
    let preset_speed = match spec.course.kind {
        ReferenceKind::Line { speed } => Some(speed),
        ReferenceKind::Step => None,
    };
    spec.course.kind = match reference.as_deref() {
        None if preset_speed.is_none() => ReferenceKind::Step,
        Some("step") => ReferenceKind::Step,
        None | Some("line") => ReferenceKind::Line {
            speed: speed.or(preset_speed).unwrap_or(DEFAULT_LINE_SPEED),
        },
        Some(other) => return Err(one_of("reference", other, &["step", "line"])),
    };
    spec.axis = match controller.as_deref() {
        None | Some("fpid") => AxisKind::Fuzzy,
        Some("pid") => {
            let (kp, ki, kd) = pid_gains;
            AxisKind::Pid { kp, ki, kd }
        }
        Some(other) => return Err(one_of("controller", other, &["fpid", "pid"])),
    };
    if let Some(w) = &wind {
        let altitude = super::disturbance::course_altitude(&spec);
        spec.disturbance.wind = super::disturbance::wind_from(Some(w), altitude)?;
        // the wind acts through drag: a windy flight's default vehicle has RotorS rotor drag
        if !spec.disturbance.wind.is_calm() {
            spec.vehicle.rotor_drag = crate::uav::defaults::ROTORS_ROTOR_DRAG;
        }
    }
    if let Some(n) = &noise {
        spec.disturbance.noise = super::disturbance::noise_from(Some(n))?;
    }
    if let Some(d) = vehicle {
        // a dict without `rotor_drag` keeps the default of this flight (see above)
        let drag = spec.vehicle.rotor_drag;
        spec.vehicle = convert::params_from(Some(&d))?;
        if !d.contains("rotor_drag")? {
            spec.vehicle.rotor_drag = drag;
        }
    }
    if let Some(d) = velocity_gains {
        let y6 = Y6::new(spec.vehicle.clone())?;
        spec.velocity_gains = Some(gains_from(&y6, Some(&d))?);
    }
    Ok(spec)
}

/// The spec of `fly` / `reproduce`, validated so that a bad parameter is named before any
/// flight.
fn spec_from(fou: Fou, kwargs: Option<&Bound<'_, PyDict>>, function: &str) -> PyResult<FlightSpec> {
    let spec = apply_flight_kwargs(
        FlightSpec {
            fou,
            ..FlightSpec::default()
        },
        kwargs,
        function,
        false,
    )?;
    spec.validate()?;
    Ok(spec)
}

/// `reference` ("step" / "line") and `speed` (None for a step).
pub(super) fn put_reference(d: &Bound<'_, PyDict>, kind: ReferenceKind) -> PyResult<()> {
    match kind {
        ReferenceKind::Step => {
            d.set_item("reference", "step")?;
            d.set_item("speed", None::<f64>)?;
        }
        ReferenceKind::Line { speed } => {
            d.set_item("reference", "line")?;
            d.set_item("speed", speed)?;
        }
    }
    Ok(())
}

pub(super) fn put_gains(d: &Bound<'_, PyDict>, g: &FpidGains) -> PyResult<()> {
    d.set_item("kp", g.kp)?;
    d.set_item("kd", g.kd)?;
    d.set_item("ka", g.ka)?;
    d.set_item("kb", g.kb)?;
    Ok(())
}

fn flight_dict<'py>(py: Python<'py>, f: Flight, spec: &FlightSpec) -> PyResult<Bound<'py, PyDict>> {
    let n = f.log.len();
    let flight_time = f.log.t.last().copied().unwrap_or(0.0);
    let metrics = metrics_dict(py, &f.metrics, flight_time)?;
    let d = log_to_dict(py, f.log)?;
    // the position controller's output is the velocity command: the "commands" of the issue
    d.set_item("commands", d.get_item("desired_velocity")?)?;
    d.set_item(
        "reference",
        numpy::PyArray1::from_vec(py, f.reference).reshape([n, 3])?,
    )?;
    d.set_item("metrics", metrics)?;
    d.set_item("alpha1", spec.fou.alpha1())?;
    d.set_item("alpha2", spec.fou.alpha2())?;
    put_gains(&d, &spec.gains)?;
    Ok(d)
}

/// One flight of the case study. See the `.pyi` stub for the keyword arguments.
#[pyfunction]
#[pyo3(signature = (alpha1, alpha2, **kwargs))]
pub fn fly<'py>(
    py: Python<'py>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    f64_args!(alpha1, alpha2);
    let spec = spec_from(Fou::new(alpha1, alpha2)?, kwargs, "fly")?;
    let flight = interruptible(py, |c| study::fly_until(&spec, &|| c.is_cancelled()))??;
    flight_dict(py, flight, &spec)
}

/// PS-1, PS-2, PS-3 with the same gains: Table II as a dict (and the flights when asked).
#[pyfunction]
#[pyo3(signature = (*, return_flights=false, parallel=true, **kwargs))]
pub fn reproduce<'py>(
    py: Python<'py>,
    return_flights: bool,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = spec_from(Fou::type1(), kwargs, "reproduce")?;
    let flights = interruptible(py, |c| {
        study::reproduce_until(&spec, parallel, &|| c.is_cancelled())
    })??;
    let (table, all) = (PyDict::new(py), PyDict::new(py));
    let summaries = [0, 1, 2].map(|i| study::Summary::from(&flights[i].flight.metrics));
    let relative = study::relative_errors(&summaries);
    for (i, pf) in flights.into_iter().enumerate() {
        let row = PyDict::new(py);
        row.set_item("alpha1", pf.setting.alpha)?;
        row.set_item("alpha2", pf.setting.alpha)?;
        put_gains(&row, &pf.spec.gains)?;
        put_reference(&row, pf.spec.course.kind)?;
        let flight_time = pf.flight.log.t.last().copied().unwrap_or(0.0);
        let m = metrics_dict(py, &pf.flight.metrics, flight_time)?;
        for key in [
            "mse",
            "error",
            "error_kind",
            "overshoot",
            "rise_time",
            "settling_time",
            "flight_time",
            "stable",
            "instability",
        ] {
            row.set_item(key, m.get_item(key)?)?;
        }
        row.set_item("metric", metric_name(&pf.spec.metrics))?;
        row.set_item("definitions", m.get_item("definitions")?)?;
        // ours / paper - 1 per entry; PS-1's settling time is the paper's "-": no ratio
        let rel = PyDict::new(py);
        rel.set_item("error", relative[i])?;
        rel.set_item("overshoot", relative[3 + i])?;
        rel.set_item("rise_time", relative[6 + i])?;
        rel.set_item("settling_time", if i == 0 { None } else { relative[8 + i] })?;
        row.set_item("relative_error", rel)?;
        table.set_item(pf.setting.name, row)?;
        if return_flights {
            all.set_item(pf.setting.name, flight_dict(py, pf.flight, &pf.spec)?)?;
        }
    }
    if return_flights {
        Ok((table, all).into_pyobject(py)?.into_any())
    } else {
        Ok(table.into_any())
    }
}

/// The values of one gain for `sweep`: a number or a list of numbers; default its value in
/// the base spec (the preset's).
fn gain_values(kw: Option<&Bound<'_, PyDict>>, key: &str, default: f64) -> PyResult<Vec<f64>> {
    match kw.map(|d| d.get_item(key)).transpose()?.flatten() {
        None => Ok(vec![default]),
        Some(v) if v.is_none() => Ok(vec![default]),
        Some(v) => match v.extract::<f64>() {
            Ok(x) => Ok(vec![x]),
            Err(_) => vector_arg(&v, key),
        },
    }
}

/// The base spec and the gain sets of a `sweep` call.
fn sweep_setup(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<(FlightSpec, Vec<FpidGains>)> {
    let base = apply_flight_kwargs(FlightSpec::default(), kwargs, "sweep", true)?;
    base.validate()?;
    let d = base.gains;
    let (kp, kd, ka, kb) = (
        gain_values(kwargs, "kp", d.kp)?,
        gain_values(kwargs, "kd", d.kd)?,
        gain_values(kwargs, "ka", d.ka)?,
        gain_values(kwargs, "kb", d.kb)?,
    );
    let grid = study::gain_grid(&SweepGrid {
        kp: &kp,
        kd: &kd,
        ka: &ka,
        kb: &kb,
    })?;
    Ok((base, grid))
}

fn rows_list<'py>(py: Python<'py>, rows: &[study::SweepRow]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for r in rows {
        let d = PyDict::new(py);
        put_gains(&d, &r.gains)?;
        match &r.outcome {
            Ok(s) => {
                for (i, setting) in PAPER_SETTINGS.iter().enumerate() {
                    d.set_item(setting.name, summary_dict(py, &s[i])?)?;
                }
                d.set_item("error", py.None())?;
            }
            Err(e) => d.set_item("error", e.to_string())?,
        }
        d.set_item("claims", r.claims.to_vec())?;
        list.append(d)?;
    }
    Ok(list)
}

/// The result dict of `sweep` from its rows in grid order (flown here or gathered from
/// workers): `(stable, claims)` of each row is all the fractions need.
fn sweep_result<'py>(
    py: Python<'py>,
    base: &FlightSpec,
    list: Bound<'py, PyList>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut pairs = Vec::with_capacity(list.len());
    let (mut failed, mut unstable) = (0usize, 0usize);
    for item in list.iter() {
        let d = convert::dict_arg(&item, "rows[]")?;
        let claims: Vec<bool> = d
            .get_item("claims")?
            .ok_or_else(|| pyo3::exceptions::PyValueError::new_err("a row without claims"))?
            .extract()?;
        let claims: [bool; 7] = claims
            .try_into()
            .map_err(|_| pyo3::exceptions::PyValueError::new_err("a row without 7 claims"))?;
        let ok = d.get_item("error")?.is_none_or(|e| e.is_none());
        let mut stable = ok;
        if ok {
            for setting in PAPER_SETTINGS {
                let s = d.get_item(setting.name)?.ok_or_else(|| {
                    pyo3::exceptions::PyValueError::new_err("a row without its settings")
                })?;
                stable &= s.get_item("stable")?.is_truthy()?;
            }
        }
        failed += !ok as usize;
        unstable += (ok && !stable) as usize;
        pairs.push((stable, claims));
    }
    let (fractions, all) = study::fractions_of(pairs.into_iter());
    let out = PyDict::new(py);
    out.set_item("claims", CLAIMS.to_vec())?;
    let fr = PyDict::new(py);
    for (name, f) in CLAIMS.iter().zip(fractions) {
        fr.set_item(*name, f)?;
    }
    out.set_item("fractions", fr)?;
    out.set_item("all_claims", all)?;
    out.set_item("n_gain_sets", list.len())?;
    out.set_item("n_failed", failed)?;
    out.set_item("n_unstable", unstable)?;
    out.set_item("definitions", metric_spec_dict(py, &base.metrics)?)?;
    out.set_item("rows", list)?;
    Ok(out)
}

/// Fly PS-1..3 for every combination of the given gain values (each a number or a list),
/// on both cores unless `parallel=False`; report which claims of Section IV-C hold.
#[pyfunction]
#[pyo3(signature = (*, parallel=true, **kwargs))]
pub fn sweep<'py>(
    py: Python<'py>,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (base, grid) = sweep_setup(kwargs)?;
    let rows = interruptible(py, |c| study::sweep(&base, &grid, parallel, c))??;
    let list = rows_list(py, &rows)?;
    sweep_result(py, &base, list)
}

/// Rows `start..stop` of a `sweep` call's grid, and the grid's size: the unit of work of a
/// distributed sweep. `stop = start` checks the arguments and flies nothing.
#[pyfunction]
#[pyo3(signature = (start, stop, *, parallel=true, **kwargs))]
pub fn _sweep_rows<'py>(
    py: Python<'py>,
    start: usize,
    stop: usize,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(usize, Bound<'py, PyList>)> {
    let (base, grid) = sweep_setup(kwargs)?;
    if start > stop || stop > grid.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid rows {start}..{stop}: must lie within 0..{} (the gain sets)",
            grid.len()
        )));
    }
    let rows = interruptible(py, |c| study::sweep(&base, &grid[start..stop], parallel, c))??;
    Ok((grid.len(), rows_list(py, &rows)?))
}

/// The result of a `sweep` call from its rows, gathered in grid order.
#[pyfunction]
#[pyo3(signature = (rows, **kwargs))]
pub fn _sweep_result<'py>(
    py: Python<'py>,
    rows: Bound<'py, PyList>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (base, grid) = sweep_setup(kwargs)?;
    if rows.len() != grid.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid rows: {} rows for {} gain sets",
            rows.len(),
            grid.len()
        )));
    }
    sweep_result(py, &base, rows)
}

/// The keyword arguments of `calibrate` besides its own: the searched ranges and the parts
/// of the flight that are not searched.
const CALIBRATE_KEYS: [&str; 14] = [
    "kp",
    "kd",
    "ka",
    "kb",
    "speed",
    "waypoints",
    "n_waypoints",
    "hover_time",
    "integral_limit",
    "derivative_filter",
    "physics_dt",
    "control_dt",
    "vehicle",
    "velocity_gains",
];

fn range_arg(v: &Bound<'_, PyAny>, name: &str) -> PyResult<(f64, f64)> {
    let [lo, hi] = reals(v, name, "a tuple (lo, hi) of real numbers")?;
    Ok((lo, hi))
}

/// Per entry; a non-finite statistic (no stable sample, or a time never reached) is None.
fn entry_dict<'py>(py: Python<'py>, values: &[f64; 11]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in ENTRIES.iter().zip(values) {
        d.set_item(*name, Some(*v).filter(|x| x.is_finite()))?;
    }
    Ok(d)
}

fn claims_dict<'py>(py: Python<'py>, c: &[bool; 7]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in CLAIMS.iter().zip(c) {
        d.set_item(*name, *v)?;
    }
    Ok(d)
}

/// The spec, the searched space and the options of a `calibrate` call.
#[allow(clippy::too_many_arguments)]
fn calibrate_setup(
    py: Python<'_>,
    budget: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    chains: Option<&Bound<'_, PyAny>>,
    robustness_samples: Option<&Bound<'_, PyAny>>,
    settle_penalty: Option<&Bound<'_, PyAny>>,
    claim_penalty: Option<&Bound<'_, PyAny>>,
    references: Option<&Bound<'_, PyAny>>,
    metrics: Option<&Bound<'_, PyAny>>,
    parallel: bool,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(
    FlightSpec,
    study::CalibrationSpace,
    study::CalibrationOptions,
)> {
    let mut options = study::CalibrationOptions {
        parallel,
        ..Default::default()
    };
    let max = study::MAX_BUDGET as u64;
    if let Some(v) = budget.filter(|v| !v.is_none()) {
        options.budget = int_arg(v, "budget", 1, max)? as usize;
    }
    if let Some(v) = seed.filter(|v| !v.is_none()) {
        options.seed = int_arg(v, "seed", 0, u64::MAX)?;
    }
    if let Some(v) = chains.filter(|v| !v.is_none()) {
        options.chains = int_arg(v, "chains", 1, 64)? as usize;
    }
    if let Some(v) = robustness_samples.filter(|v| !v.is_none()) {
        options.robustness_samples = int_arg(v, "robustness_samples", 0, max)? as usize;
    }
    f64_args!(?settle_penalty, ?claim_penalty);
    options.settle_penalty = settle_penalty.unwrap_or(options.settle_penalty);
    options.claim_penalty = claim_penalty.unwrap_or(options.claim_penalty);
    options.validate()?;
    let mut space = study::CalibrationSpace::default();
    if let Some(v) = references.filter(|v| !v.is_none()) {
        let names: Vec<String> = v
            .extract()
            .map_err(|_| type_error("references", v, "a list of \"step\" / \"line\""))?;
        space.references = names
            .iter()
            .map(|n| match n.as_str() {
                "step" => Ok(study::ReferenceChoice::Step),
                "line" => Ok(study::ReferenceChoice::Line),
                other => Err(one_of("references", other, &["step", "line"])),
            })
            .collect::<PyResult<_>>()?;
    }
    if let Some(v) = metrics.filter(|v| !v.is_none()) {
        let names: Vec<String> = v
            .extract()
            .map_err(|_| type_error("metrics", v, "a list of names of it2fpid.METRIC_CHOICES"))?;
        let all = study::metric_choices();
        space.metrics = names
            .iter()
            .map(|n| {
                all.iter().find(|c| &c.name == n).cloned().ok_or_else(|| {
                    PyErr::from(crate::error::ParamError::formatted(
                        "metrics",
                        format!("{n:?}"),
                        crate::error::Expected::Custom(
                            "must name definitions of it2fpid.METRIC_CHOICES".into(),
                        ),
                    ))
                })
            })
            .collect::<PyResult<_>>()?;
    }
    let flight_kw = PyDict::new(py);
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            match key.as_str() {
                "kp" => space.kp = range_arg(&v, "kp")?,
                "kd" => space.kd = range_arg(&v, "kd")?,
                "ka" => space.ka = range_arg(&v, "ka")?,
                "kb" => space.kb = range_arg(&v, "kb")?,
                "speed" => space.speed = range_arg(&v, "speed")?,
                other if CALIBRATE_KEYS.contains(&other) => flight_kw.set_item(other, v)?,
                other => return Err(unknown_keyword("calibrate", other, &CALIBRATE_KEYS)),
            }
        }
    }
    space.validate()?;
    let base = apply_flight_kwargs(FlightSpec::default(), Some(&flight_kw), "calibrate", false)?;
    base.validate()?;
    Ok((base, space, options))
}

fn calibration_dict<'py>(
    py: Python<'py>,
    c: &study::Calibration,
    options: &study::CalibrationOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    put_match(
        &out,
        &c.setup,
        c.objective,
        &c.table,
        &c.relative_error,
        &c.claims,
    )?;
    out.set_item("evaluations", c.evaluations)?;
    out.set_item("budget", options.budget)?;
    out.set_item("seed", options.seed)?;
    let rob = PyList::empty(py);
    for r in &c.robustness {
        let d = PyDict::new(py);
        d.set_item("level", r.level)?;
        d.set_item("samples", r.samples)?;
        d.set_item("unstable", r.unstable)?;
        let f = PyDict::new(py);
        for (name, v) in CLAIMS.iter().zip(r.claim_fractions) {
            f.set_item(*name, v)?;
        }
        d.set_item("claim_fractions", f)?;
        d.set_item("all_claims", r.all_claims)?;
        d.set_item("median_error", entry_dict(py, &r.median_error)?)?;
        d.set_item("worst_error", entry_dict(py, &r.worst_error)?)?;
        let finite = |x: f64| Some(x).filter(|x| x.is_finite());
        d.set_item("median_worst_entry", finite(r.median_worst_entry))?;
        d.set_item("worst_worst_entry", finite(r.worst_worst_entry))?;
        rob.append(d)?;
    }
    out.set_item("robustness", rob)?;
    let alt = PyDict::new(py);
    for (label, a) in &c.alternatives {
        match a {
            None => alt.set_item(*label, py.None())?,
            Some(a) => {
                let d = PyDict::new(py);
                put_match(
                    &d,
                    &a.setup,
                    a.objective,
                    &a.table,
                    &a.relative_error,
                    &a.claims,
                )?;
                alt.set_item(*label, d)?;
            }
        }
    }
    out.set_item("alternatives", alt)?;
    Ok(out)
}

/// Search the paper's unknowns for the closest match to Table II. See the `.pyi` stub.
#[pyfunction]
#[pyo3(signature = (
    *, budget=None, seed=None, chains=None, robustness_samples=None, settle_penalty=None,
    claim_penalty=None, references=None, metrics=None, parallel=true, **kwargs
))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    budget: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    chains: Option<&Bound<'py, PyAny>>,
    robustness_samples: Option<&Bound<'py, PyAny>>,
    settle_penalty: Option<&Bound<'py, PyAny>>,
    claim_penalty: Option<&Bound<'py, PyAny>>,
    references: Option<&Bound<'py, PyAny>>,
    metrics: Option<&Bound<'py, PyAny>>,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (base, space, options) = calibrate_setup(
        py,
        budget,
        seed,
        chains,
        robustness_samples,
        settle_penalty,
        claim_penalty,
        references,
        metrics,
        parallel,
        kwargs,
    )?;
    let c = interruptible(py, |cancel| {
        study::calibrate(&base, &space, &options, cancel)
    })??;
    calibration_dict(py, &c, &options)
}

fn scored_dict<'py>(py: Python<'py>, s: &study::Scored) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("f", s.f)?;
    d.set_item(
        "kind",
        match s.kind {
            study::ReferenceChoice::Step => "step",
            study::ReferenceChoice::Line => "line",
        },
    )?;
    d.set_item("x", s.x.clone())?;
    d.set_item("metric", s.metric)?;
    Ok(d)
}

fn scored_from(v: &Bound<'_, PyAny>, space: &study::CalibrationSpace) -> PyResult<study::Scored> {
    let d = convert::dict_arg(v, "point")?;
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?
            .ok_or_else(|| pyo3::exceptions::PyValueError::new_err(format!("a point without {k}")))
    };
    let kind = match get("kind")?.extract::<String>()?.as_str() {
        "step" => study::ReferenceChoice::Step,
        "line" => study::ReferenceChoice::Line,
        other => return Err(one_of("point.kind", other, &["step", "line"])),
    };
    let s = study::Scored {
        f: get("f")?.extract()?,
        kind,
        x: get("x")?.extract()?,
        metric: get("metric")?.extract()?,
    };
    s.check(space)?;
    Ok(s)
}

fn found_list<'py>(py: Python<'py>, f: &study::Found) -> PyResult<Bound<'py, PyList>> {
    let l = PyList::empty(py);
    for s in f {
        match s {
            None => l.append(py.None())?,
            Some(s) => l.append(scored_dict(py, s)?)?,
        }
    }
    Ok(l)
}

fn found_from(v: &Bound<'_, PyAny>, space: &study::CalibrationSpace) -> PyResult<study::Found> {
    let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
    if items.len() != 3 {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "a result without 3 categories",
        ));
    }
    let one = |i: usize| -> PyResult<Option<study::Scored>> {
        if items[i].is_none() {
            Ok(None)
        } else {
            scored_from(&items[i], space).map(Some)
        }
    };
    Ok([one(0)?, one(1)?, one(2)?])
}

/// The keywords of `calibrate` itself (the others are the flight's and the space's).
const CALIBRATE_OWN: [&str; 9] = [
    "budget",
    "seed",
    "chains",
    "robustness_samples",
    "settle_penalty",
    "claim_penalty",
    "references",
    "metrics",
    "parallel",
];

/// One phase of a `calibrate` call (its keywords in `kwargs`), the units of work of a
/// distributed calibration: `"size"` -> (random points, chains); `"random"`, data (start,
/// stop) -> the points' results; `"starts"`, data the random results -> the chains' starts;
/// `"chain"`, data (j, start) -> (result, flights); `"finish"`, data (random, chains) -> the
/// result of `calibrate`.
#[pyfunction]
#[pyo3(signature = (phase, data, **kwargs))]
pub fn _calibrate_phase<'py>(
    py: Python<'py>,
    phase: &str,
    data: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let own = PyDict::new(py);
    let rest = PyDict::new(py);
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if CALIBRATE_OWN.contains(&key.as_str()) {
                own.set_item(k, v)?;
            } else {
                rest.set_item(k, v)?;
            }
        }
    }
    let g = |k: &str| own.get_item(k).ok().flatten();
    let parallel = match g("parallel") {
        Some(v) => v.is_truthy()?,
        None => true,
    };
    let (base, space, options) = calibrate_setup(
        py,
        g("budget").as_ref(),
        g("seed").as_ref(),
        g("chains").as_ref(),
        g("robustness_samples").as_ref(),
        g("settle_penalty").as_ref(),
        g("claim_penalty").as_ref(),
        g("references").as_ref(),
        g("metrics").as_ref(),
        parallel,
        Some(&rest),
    )?;
    match phase {
        "size" => Ok((study::random_points(&options), options.chains)
            .into_pyobject(py)?
            .into_any()),
        "random" => {
            let (a, b): (usize, usize) = data.extract()?;
            let n = study::random_points(&options);
            if a > b || b > n {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "invalid points {a}..{b}: must lie within 0..{n}"
                )));
            }
            let r = interruptible(py, |c| {
                study::calibrate_random(&base, &space, &options, a..b, c)
            })??;
            let l = PyList::empty(py);
            for f in &r {
                l.append(found_list(py, f)?)?;
            }
            Ok(l.into_any())
        }
        "starts" => {
            let random: Vec<study::Found> = data
                .try_iter()?
                .map(|f| found_from(&f?, &space))
                .collect::<PyResult<_>>()?;
            let l = PyList::empty(py);
            for s in study::calibrate_starts(&space, &options, &random)? {
                l.append(scored_dict(py, &s)?)?;
            }
            Ok(l.into_any())
        }
        "chain" => {
            let (j, start): (Bound<'py, PyAny>, Bound<'py, PyAny>) = data.extract()?;
            let j = int_arg(&j, "chain", 0, u64::MAX)? as usize;
            if j >= options.chains {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "invalid chain {j}: there are {}",
                    options.chains
                )));
            }
            let start = scored_from(&start, &space)?;
            let (found, n) = interruptible(py, |c| {
                study::calibrate_chain(&base, &space, &options, j, &start, c)
            })??;
            Ok((found_list(py, &found)?, n).into_pyobject(py)?.into_any())
        }
        "finish" => {
            let (random, chains): (Bound<'py, PyAny>, Bound<'py, PyAny>) = data.extract()?;
            let random: Vec<study::Found> = random
                .try_iter()?
                .map(|f| found_from(&f?, &space))
                .collect::<PyResult<_>>()?;
            let chains: Vec<(study::Found, usize)> = chains
                .try_iter()?
                .map(|c| {
                    let (f, n): (Bound<'py, PyAny>, usize) = c?.extract()?;
                    Ok((found_from(&f, &space)?, n))
                })
                .collect::<PyResult<_>>()?;
            let c = interruptible(py, |cancel| {
                study::calibrate_finish(&base, &space, &options, &random, &chains, cancel)
            })??;
            Ok(calibration_dict(py, &c, &options)?.into_any())
        }
        other => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "unknown phase {other:?}"
        ))),
    }
}

/// `setup`, `objective`, `table`, `relative_error` and `claims` of a calibrated setup.
fn put_match(
    out: &Bound<'_, PyDict>,
    s: &study::Setup,
    objective: f64,
    table: &[study::Summary; 3],
    relative_error: &[Option<f64>; 11],
    claims: &[bool; 7],
) -> PyResult<()> {
    let py = out.py();
    let setup = PyDict::new(py);
    put_gains(&setup, &s.gains)?;
    put_reference(&setup, s.kind)?;
    setup.set_item("metric", s.metric.name.clone())?;
    setup.set_item("definitions", metric_spec_dict(py, &s.metric.spec)?)?;
    out.set_item("setup", setup)?;
    out.set_item("objective", objective)?;
    let t = PyDict::new(py);
    for (setting, row) in PAPER_SETTINGS.iter().zip(table) {
        t.set_item(setting.name, summary_dict(py, row)?)?;
    }
    out.set_item("table", t)?;
    let rel = PyDict::new(py);
    for (name, v) in ENTRIES.iter().zip(relative_error) {
        rel.set_item(*name, *v)?;
    }
    out.set_item("relative_error", rel)?;
    out.set_item("claims", claims_dict(py, claims)?)?;
    Ok(())
}
