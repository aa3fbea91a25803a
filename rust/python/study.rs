//! The case study from Python: `fly`, `reproduce`, `sweep`. Keyword arguments fill the fields
//! of a core [`FlightSpec`] (whose `Default` is the paper's flight) in one match; the core
//! validates and flies it.
use nalgebra::Vector3;
use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::control::gains_from;
use super::convert::{self, array_arg, f64_arg, f64_args, vector_arg};
use super::errors::{type_error, unknown_keyword};
use super::interrupt::interruptible;
use super::sim::log_to_dict;
use crate::control::FpidGains;
use crate::fuzzy::Fou;
use crate::reference::{ReferenceKind, DEFAULT_LINE_SPEED};
use crate::sim::metrics::FlightMetrics;
use crate::sim::study::{
    self, AxisKind, Flight, FlightSpec, Summary, SweepGrid, Waypoints, CLAIMS, DEFAULT_PID_GAINS,
    PAPER_SETTINGS,
};
use crate::sim::SimConfig;
use crate::uav::Y6;

/// The keyword arguments of `fly`, `reproduce` and `sweep`.
const FLIGHT_KEYS: [&str; 17] = [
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
fn apply_flight_kwargs(
    mut spec: FlightSpec,
    kwargs: Option<&Bound<'_, PyDict>>,
    function: &str,
    gain_lists: bool,
) -> PyResult<FlightSpec> {
    let Some(kw) = kwargs else { return Ok(spec) };
    let (mut reference, mut speed) = (None, DEFAULT_LINE_SPEED);
    let (mut controller, mut pid_gains) = (None, DEFAULT_PID_GAINS);
    let (mut vehicle, mut velocity_gains) = (None, None);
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
            "kp" | "kd" | "ka" | "kb" if gain_lists => {}
            "kp" => spec.gains.kp = f64_arg(&v, name)?,
            "kd" => spec.gains.kd = f64_arg(&v, name)?,
            "ka" => spec.gains.ka = f64_arg(&v, name)?,
            "kb" => spec.gains.kb = f64_arg(&v, name)?,
            "controller" => controller = Some(str_arg(&v, name)?),
            "pid_gains" => {
                pid_gains = v
                    .extract::<(f64, f64, f64)>()
                    .map_err(|_| type_error(name, &v, "a tuple (kp, ki, kd) of real numbers"))?
            }
            "reference" => reference = Some(str_arg(&v, name)?),
            "speed" => speed = f64_arg(&v, name)?,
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
            _ => return Err(unknown_keyword(function, name, &FLIGHT_KEYS)),
        }
    }
    // the attitude loop runs with the physics and the log at the position-control rate
    spec.config = SimConfig::with_rates(spec.config.physics_dt, spec.config.control_dt);
    spec.course.kind = match reference.as_deref() {
        None | Some("step") => ReferenceKind::Step,
        Some("line") => ReferenceKind::Line { speed },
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
    if let Some(d) = vehicle {
        spec.vehicle = convert::params_from(Some(&d))?;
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

fn put_gains(d: &Bound<'_, PyDict>, g: &FpidGains) -> PyResult<()> {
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
#[pyo3(signature = (*, return_flights=false, **kwargs))]
pub fn reproduce<'py>(
    py: Python<'py>,
    return_flights: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = spec_from(Fou::type1(), kwargs, "reproduce")?;
    let flights = interruptible(py, |c| study::reproduce_until(&spec, &|| c.is_cancelled()))??;
    let (table, all) = (PyDict::new(py), PyDict::new(py));
    for pf in flights {
        let row = PyDict::new(py);
        row.set_item("alpha1", pf.setting.alpha)?;
        row.set_item("alpha2", pf.setting.alpha)?;
        put_gains(&row, &pf.spec.gains)?;
        let flight_time = pf.flight.log.t.last().copied().unwrap_or(0.0);
        let m = metrics_dict(py, &pf.flight.metrics, flight_time)?;
        for key in [
            "mse",
            "overshoot",
            "rise_time",
            "settling_time",
            "flight_time",
        ] {
            row.set_item(key, m.get_item(key)?)?;
        }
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
/// [`study::DEFAULT_GAINS`].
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

/// Fly PS-1..3 for every combination of the given gain values (each a number or a list),
/// on both cores unless `parallel=False`; report which claims of Section IV-C hold.
#[pyfunction]
#[pyo3(signature = (*, parallel=true, **kwargs))]
pub fn sweep<'py>(
    py: Python<'py>,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = apply_flight_kwargs(FlightSpec::default(), kwargs, "sweep", true)?;
    base.validate()?;
    let d = study::DEFAULT_GAINS;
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
    let rows = interruptible(py, |c| study::sweep(&base, &grid, parallel, c))??;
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
    out.set_item("rows", list)?;
    Ok(out)
}
