//! Bindings of the case study (issue "DI-IT2-FPID position control and the paper's case
//! study"): `fly`, `reproduce`, `sweep`.
use nalgebra::Vector3;
use numpy::PyArrayMethods;
use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::sim::{
    gains_from_dict, log_to_dict, params_from_dict, read_array, repr, to_py_err, value_error,
};
use crate::control::{AxisOptions, FpidGains};
use crate::fuzzy::Fou;
use crate::sim::metrics::FlightMetrics;
use crate::sim::study::{
    self, AxisKind, Flight, FlightSpec, Summary, CLAIMS, DEFAULT_GAINS, PAPER_SETTINGS,
};
use crate::sim::trajectory::{paper_waypoints, Reference, ReferenceKind};
use crate::sim::SimConfig;

/// Keyword arguments shared by `fly`, `reproduce` and `sweep` (besides the FOU and the gains).
const FLIGHT_KEYS: [&str; 13] = [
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
];

/// The keyword `key`, with a missing key and an explicit `None` both meaning "use the default".
fn lookup<'py>(kw: Option<&Bound<'py, PyDict>>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(kw
        .map(|d| d.get_item(key))
        .transpose()?
        .flatten()
        .filter(|v| !v.is_none()))
}

fn get<'py, T: FromPyObjectOwned<'py>>(
    kw: Option<&Bound<'py, PyDict>>,
    key: &str,
) -> PyResult<Option<T>> {
    match lookup(kw, key)? {
        None => Ok(None),
        Some(v) => v
            .extract::<T>()
            .map(Some)
            .map_err(|_| value_error(key, repr(&v), "has the wrong type")),
    }
}

fn gain(kw: Option<&Bound<'_, PyDict>>, key: &str, default: f64) -> PyResult<f64> {
    Ok(get::<f64>(kw, key)?.unwrap_or(default))
}

/// Build a flight spec from the FOU, the gains and the shared keyword arguments.
fn spec_from(
    alpha1: f64,
    alpha2: f64,
    gains: FpidGains,
    kw: Option<&Bound<'_, PyDict>>,
    extra: &[&str],
) -> PyResult<FlightSpec> {
    if let Some(d) = kw {
        for k in d.keys() {
            let k: String = k.extract()?;
            if !FLIGHT_KEYS.contains(&k.as_str()) && !extra.contains(&k.as_str()) {
                return Err(value_error(
                    &k,
                    "given",
                    &format!("unknown keyword; expected one of {FLIGHT_KEYS:?}"),
                ));
            }
        }
    }
    let fou = Fou::new(alpha1, alpha2)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    let kind = match get::<String>(kw, "reference")?.as_deref() {
        None | Some("step") => ReferenceKind::Step,
        Some("line") => ReferenceKind::Line {
            speed: gain(kw, "speed", 1.0)?,
        },
        Some(other) => return Err(value_error("reference", other, "must be 'step' or 'line'")),
    };
    let hover = gain(kw, "hover_time", 10.0)?;
    let waypoints = match lookup(kw, "waypoints")? {
        Some(w) => {
            let n = w
                .len()
                .map_err(|_| value_error("waypoints", repr(&w), "must be an (n, 3) array"))?;
            if n == 0 {
                return Err(value_error("waypoints", "[]", "need at least one waypoint"));
            }
            let flat = read_array(&w, "waypoints", &[n, 3])?;
            flat.chunks(3).map(Vector3::from_column_slice).collect()
        }
        _ => {
            let n = get::<i64>(kw, "n_waypoints")?.unwrap_or(6);
            // bounded before anything is allocated: a flight logs at most MAX_LOG_SAMPLES
            let most = (crate::sim::MAX_LOG_SAMPLES / 1000) as i64;
            if !(1..=most).contains(&n) {
                return Err(value_error(
                    "n_waypoints",
                    n,
                    &format!("must be in 1..={most}"),
                ));
            }
            paper_waypoints(n as usize)
        }
    };
    let reference = Reference::new(&waypoints, hover, kind).map_err(to_py_err)?;
    let options = AxisOptions {
        integral_limit: get::<f64>(kw, "integral_limit")?,
        derivative_filter: get::<f64>(kw, "derivative_filter")?,
    };
    options.validate().map_err(to_py_err)?;
    // the attitude loop runs with the physics and the log at the position-control rate
    let (physics_dt, control_dt) = (gain(kw, "physics_dt", 1e-3)?, gain(kw, "control_dt", 1e-2)?);
    let config = SimConfig {
        physics_dt,
        attitude_dt: physics_dt,
        control_dt,
        log_dt: control_dt,
        ..SimConfig::default()
    };
    config.ratios().map_err(to_py_err)?;
    let vehicle = params_from_dict(get::<Bound<'_, PyDict>>(kw, "vehicle")?.as_ref())?;
    let velocity_gains = match get::<Bound<'_, PyDict>>(kw, "velocity_gains")? {
        None => None,
        Some(d) => Some(gains_from_dict(&vehicle, Some(&d))?),
    };
    let axis = match get::<String>(kw, "controller")?.as_deref() {
        None | Some("fpid") => AxisKind::Fuzzy,
        Some("pid") => {
            let (kp, ki, kd) = get::<(f64, f64, f64)>(kw, "pid_gains")?.unwrap_or((1.0, 0.0, 0.0));
            // validated here so that the error names the parameter before any flight
            crate::control::Pid::new(kp, ki, kd, options).map_err(to_py_err)?;
            AxisKind::Pid { kp, ki, kd }
        }
        Some(other) => return Err(value_error("controller", other, "must be 'fpid' or 'pid'")),
    };
    Ok(FlightSpec {
        axis,
        fou,
        gains,
        options,
        reference,
        config,
        vehicle,
        velocity_gains,
    })
}

fn gains_from(kw: Option<&Bound<'_, PyDict>>) -> PyResult<FpidGains> {
    FpidGains::new(
        gain(kw, "kp", DEFAULT_GAINS.kp)?,
        gain(kw, "kd", DEFAULT_GAINS.kd)?,
        gain(kw, "ka", DEFAULT_GAINS.ka)?,
        gain(kw, "kb", DEFAULT_GAINS.kb)?,
    )
    .map_err(to_py_err)
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mse", s.mse)?;
    d.set_item("overshoot", s.overshoot)?;
    d.set_item("rise_time", s.rise_time)?;
    d.set_item("settling_time", s.settling_time)?;
    Ok(d)
}

fn metrics_dict<'py>(
    py: Python<'py>,
    m: &FlightMetrics,
    flight_time: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = summary_dict(py, &Summary::from(m))?;
    d.set_item("flight_time", flight_time)?;
    let steps = PyList::empty(py);
    for s in &m.steps {
        let e = PyDict::new(py);
        e.set_item("axis", ["x", "y", "z"][s.axis])?;
        e.set_item("t0", s.t0)?;
        e.set_item("delta", s.delta)?;
        e.set_item("overshoot", s.overshoot)?;
        e.set_item("rise_time", s.rise_time)?;
        e.set_item("settling_time", s.settling_time)?;
        steps.append(e)?;
    }
    d.set_item("steps", steps)?;
    Ok(d)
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

fn put_gains(d: &Bound<'_, PyDict>, g: &FpidGains) -> PyResult<()> {
    d.set_item("kp", g.kp)?;
    d.set_item("kd", g.kd)?;
    d.set_item("ka", g.ka)?;
    d.set_item("kb", g.kb)?;
    Ok(())
}

/// One flight of the case study. See the `.pyi` stub for the keyword arguments.
#[pyfunction]
#[pyo3(signature = (alpha1, alpha2, **kwargs))]
fn fly<'py>(
    py: Python<'py>,
    alpha1: f64,
    alpha2: f64,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = spec_from(
        alpha1,
        alpha2,
        gains_from(kwargs)?,
        kwargs,
        &["kp", "kd", "ka", "kb"],
    )?;
    let flight = py.detach(|| study::fly(&spec)).map_err(to_py_err)?;
    flight_dict(py, flight, &spec)
}

/// PS-1, PS-2, PS-3 with the same gains: Table II as a dict (and the flights when asked).
#[pyfunction]
#[pyo3(signature = (*, return_flights=false, **kwargs))]
fn reproduce<'py>(
    py: Python<'py>,
    return_flights: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = spec_from(
        1.0,
        1.0,
        gains_from(kwargs)?,
        kwargs,
        &["kp", "kd", "ka", "kb"],
    )?;
    let flights = py.detach(|| study::reproduce(&spec)).map_err(to_py_err)?;
    let table = PyDict::new(py);
    let all = PyDict::new(py);
    for (name, alpha, f) in flights {
        let row = PyDict::new(py);
        row.set_item("alpha1", alpha)?;
        row.set_item("alpha2", alpha)?;
        put_gains(&row, &spec.gains)?;
        let flight_time = f.log.t.last().copied().unwrap_or(0.0);
        let m = metrics_dict(py, &f.metrics, flight_time)?;
        for key in [
            "mse",
            "overshoot",
            "rise_time",
            "settling_time",
            "flight_time",
        ] {
            row.set_item(key, m.get_item(key)?)?;
        }
        table.set_item(name, row)?;
        if return_flights {
            let s = FlightSpec {
                fou: Fou::new(alpha, alpha)
                    .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?,
                ..spec.clone()
            };
            all.set_item(name, flight_dict(py, f, &s)?)?;
        }
    }
    if return_flights {
        Ok((table, all).into_pyobject(py)?.into_any())
    } else {
        Ok(table.into_any())
    }
}

fn read_list(kw: Option<&Bound<'_, PyDict>>, key: &str, default: f64) -> PyResult<Vec<f64>> {
    match lookup(kw, key)? {
        None => Ok(vec![default]),
        Some(v) => {
            if let Ok(x) = v.extract::<f64>() {
                return Ok(vec![x]);
            }
            let n = v
                .len()
                .map_err(|_| value_error(key, repr(&v), "must be a number or a list of numbers"))?;
            read_array(&v, key, &[n])
        }
    }
}

/// Fly PS-1..3 for every combination of the given gain values (each a number or a list),
/// on both cores unless `parallel=False`; report which claims of Section IV-C hold.
#[pyfunction]
#[pyo3(signature = (*, parallel=true, **kwargs))]
fn sweep<'py>(
    py: Python<'py>,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = spec_from(1.0, 1.0, DEFAULT_GAINS, kwargs, &["kp", "kd", "ka", "kb"])?;
    let grid = study::gain_grid(
        &read_list(kwargs, "kp", DEFAULT_GAINS.kp)?,
        &read_list(kwargs, "kd", DEFAULT_GAINS.kd)?,
        &read_list(kwargs, "ka", DEFAULT_GAINS.ka)?,
        &read_list(kwargs, "kb", DEFAULT_GAINS.kb)?,
    )
    .map_err(to_py_err)?;
    let rows = py.detach(|| study::sweep(&base, &grid, parallel));
    let (fractions, all) = study::claim_fractions(&rows);
    let out = PyDict::new(py);
    out.set_item("claims", CLAIMS.to_vec())?;
    let fr = PyDict::new(py);
    for (name, f) in CLAIMS.iter().zip(fractions) {
        fr.set_item(*name, f)?;
    }
    out.set_item("fractions", fr)?;
    out.set_item("all_claims", all)?;
    out.set_item("n_gain_sets", rows.len())?;
    let list = PyList::empty(py);
    for r in &rows {
        let d = PyDict::new(py);
        put_gains(&d, &r.gains)?;
        match &r.outcome {
            Ok(s) => {
                for (i, &(name, _)) in PAPER_SETTINGS.iter().enumerate() {
                    d.set_item(name, summary_dict(py, &s[i])?)?;
                }
                d.set_item("error", py.None())?;
            }
            Err(e) => d.set_item("error", e.to_string())?,
        }
        d.set_item("claims", r.claims.to_vec())?;
        list.append(d)?;
    }
    out.set_item("rows", list)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fly, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    Ok(())
}
