//! Metric definitions and results from and to Python: `metrics=` (a dict of definitions, or
//! the name of one of the stated list), and the `metrics` dict of a flight.
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::{f64_arg, reals};
use super::errors::{type_error, unknown_keyword, Wrap};
use crate::sim::metrics::{Axes, MetricSpec, RiseLevels};
use crate::sim::study::MetricChoice;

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

/// `base` with the definitions of `obj` applied: a dict of [`METRIC_KEYS`], or the name of
/// a definition of the stated list ("all/mse/10-90/step", ...). Validated.
pub fn metric_spec_from(obj: &Bound<'_, PyAny>, base: MetricSpec) -> PyResult<MetricSpec> {
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Ok(Wrap::<MetricChoice>::arg(obj, "metrics")?.spec);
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
            "axes" => m.axes = Wrap::<Axes>::arg(&v, "metrics.axes")?.0,
            "min_step" => m.min_step = f64_arg(&v, "metrics.min_step")?,
            // None: no upper bound (an infinite float is accepted too, but never returned)
            "max_step" if v.is_none() => m.max_step = f64::INFINITY,
            "max_step" => m.max_step = f64_arg(&v, "metrics.max_step")?,
            "origin" => m.origin = Wrap::arg(&v, "metrics.origin")?,
            "rise" if v.is_instance_of::<pyo3::types::PyString>() => {
                m.rise = Wrap::<RiseLevels>::arg(&v, "metrics.rise")?.0
            }
            "rise" => {
                let what = "\"10-90\", \"0-100\" or a tuple (lo, hi) of fractions";
                let [lo, hi] = reals(&v, "metrics.rise", what)?;
                m.rise = (lo, hi);
            }
            "band" => m.band = f64_arg(&v, "metrics.band")?,
            "error" => m.error = Wrap::arg(&v, "metrics.error")?,
            "tail" => m.tail = f64_arg(&v, "metrics.tail")?,
            "divergence_factor" => m.divergence_factor = f64_arg(&v, "metrics.divergence_factor")?,
            "growth_factor" => m.growth_factor = f64_arg(&v, "metrics.growth_factor")?,
            other => return Err(unknown_keyword("metrics", other, &METRIC_KEYS)),
        }
    }
    m.validate()?;
    Ok(m)
}
