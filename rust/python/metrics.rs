//! Metric definitions and results from and to Python: `metrics=` (a dict of definitions, or
//! the name of one of the stated list), and the `metrics` dict of a flight.
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::f64_arg;
use super::errors::{type_error, unknown_keyword};
use crate::error::{Expected, ParamError};
use crate::sim::metrics::{ErrorKind, FlightMetrics, MetricSpec, TimeOrigin};
use crate::sim::study::metric_choices;

/// The keys of a `metrics=` dict.
pub const METRIC_KEYS: [&str; 10] = [
    "axes",
    "min_step",
    "max_step",
    "origin",
    "rise",
    "band",
    "error",
    "tail",
    "divergence_factor",
    "growth_factor",
];

/// A tuple (or list) of `N` real numbers, each read by [`f64_arg`] as `name[i]` (so an int
/// beyond float64 is a `ValueError` naming it); anything else is a `TypeError` saying `what`.
/// Exceptions that are not about the value (KeyboardInterrupt, ...) propagate.
pub fn reals<const N: usize>(v: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<[f64; N]> {
    let py = v.py();
    let items: Vec<Bound<'_, PyAny>> = v.extract().map_err(|e: PyErr| {
        if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py)
            || e.is_instance_of::<pyo3::exceptions::PyValueError>(py)
        {
            type_error(name, v, what)
        } else {
            e
        }
    })?;
    if items.len() != N {
        return Err(type_error(name, v, what));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(&items) {
        *o = f64_arg(x, name)?;
    }
    Ok(out)
}

fn str_of(v: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| type_error(name, v, "a str"))
}

fn bad(name: &'static str, value: &str, expected: Expected) -> PyErr {
    ParamError::formatted(name, format!("{value:?}"), expected).into()
}

/// `base` with the definitions of `obj` applied: a dict of [`METRIC_KEYS`], or the name of
/// a definition of the stated list ("all/mse/10-90/step", ...). Validated.
pub fn metric_spec_from(obj: &Bound<'_, PyAny>, base: MetricSpec) -> PyResult<MetricSpec> {
    if let Ok(name) = obj.extract::<String>() {
        let choices = metric_choices();
        return match choices.iter().find(|c| c.name == name) {
            Some(c) => Ok(c.spec),
            None => Err(ParamError::formatted(
                "metrics",
                format!("{name:?}"),
                Expected::Custom(
                    format!(
                        "must be a dict of definitions or one of the {} names of \
                         it2fpid.METRIC_CHOICES (e.g. {:?})",
                        choices.len(),
                        choices[0].name
                    )
                    .into(),
                ),
            )
            .into()),
        };
    }
    let d = obj.cast::<PyDict>().map_err(|_| {
        type_error(
            "metrics",
            obj,
            "a dict of metric definitions or a str naming one",
        )
    })?;
    let mut m = base;
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| type_error("a key of metrics", &k, "a str"))?;
        match key.as_str() {
            "axes" => {
                let s = str_of(&v, "metrics.axes")?;
                let ok = !s.is_empty() && s.chars().all(|c| "xyz".contains(c));
                if !ok {
                    return Err(bad(
                        "metrics.axes",
                        &s,
                        Expected::Custom(
                            "must be letters of \"xyz\", e.g. \"x\" or \"xyz\"".into(),
                        ),
                    ));
                }
                m.axes = [s.contains('x'), s.contains('y'), s.contains('z')];
            }
            "min_step" => m.min_step = f64_arg(&v, "metrics.min_step")?,
            // None: no upper bound (an infinite float is accepted too, but never returned)
            "max_step" if v.is_none() => m.max_step = f64::INFINITY,
            "max_step" => m.max_step = f64_arg(&v, "metrics.max_step")?,
            "origin" => {
                let s = str_of(&v, "metrics.origin")?;
                m.origin = TimeOrigin::from_name(&s)
                    .ok_or_else(|| bad("metrics.origin", &s, Expected::OneOf(TimeOrigin::NAMES)))?;
            }
            "rise" => {
                m.rise = if let Ok(s) = v.extract::<String>() {
                    match s.as_str() {
                        "10-90" => (0.1, 0.9),
                        "0-100" => (0.0, 1.0),
                        _ => {
                            return Err(bad(
                                "metrics.rise",
                                &s,
                                Expected::OneOf(&["10-90", "0-100"]),
                            ))
                        }
                    }
                } else {
                    let [lo, hi] = reals(
                        &v,
                        "metrics.rise",
                        "\"10-90\", \"0-100\" or a tuple (lo, hi) of fractions",
                    )?;
                    (lo, hi)
                }
            }
            "band" => m.band = f64_arg(&v, "metrics.band")?,
            "error" => {
                let s = str_of(&v, "metrics.error")?;
                m.error = ErrorKind::from_name(&s)
                    .ok_or_else(|| bad("metrics.error", &s, Expected::OneOf(ErrorKind::NAMES)))?;
            }
            "tail" => m.tail = f64_arg(&v, "metrics.tail")?,
            "divergence_factor" => m.divergence_factor = f64_arg(&v, "metrics.divergence_factor")?,
            "growth_factor" => m.growth_factor = f64_arg(&v, "metrics.growth_factor")?,
            other => return Err(unknown_keyword("metrics", other, &METRIC_KEYS)),
        }
    }
    m.validate()?;
    Ok(m)
}

/// The `metrics` dict of a flight that lasted `flight_time` \[s\].
pub fn metrics_dict<'py>(
    py: Python<'py>,
    m: &FlightMetrics,
    flight_time: f64,
) -> PyResult<Bound<'py, PyDict>> {
    crate::sim::study::MetricsReport::new(m, flight_time).into_pyobject(py)
}
