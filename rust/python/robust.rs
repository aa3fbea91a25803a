//! The decisive robustness study's units of work ([`crate::sim::study`]'s `robust` module):
//! tune a class on the in-sample realisations of D, fly controllers through realisations,
//! and the study's statistics. `it2fpid.robustness.study` runs them (locally or on an
//! executor) and writes the report.
use pyo3::prelude::*;

use super::convert::{int_arg, opt_int_arg};
use super::errors::Wrap;
use super::interrupt::interruptible;
use super::uncertainty::contender_from;
use crate::error::UnknownName;
use crate::random::SplitMix64;
use crate::sim::study::{
    self, Class, Contrast, ControllerSetting, Evaluated, FlightSpec, Risk, RobustDesign,
    RobustTuned, Waypoints,
};

/// The study's base flight, on the first `n_waypoints` of eq. (22) (None: all six).
fn base(n_waypoints: Option<&Bound<'_, PyAny>>) -> PyResult<FlightSpec> {
    let mut b = study::study_base();
    let most = crate::reference::PAPER_WAYPOINTS as u64;
    if let Some(n) = opt_int_arg(n_waypoints, "n_waypoints", 2, most)? {
        b.course.waypoints = Waypoints::Paper(n as usize);
    }
    Ok(b)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_robust_tune.txt"))]
#[pyfunction]
#[pyo3(signature = (class_, seed, *, per_stratum=None, budget=None, risk="mean", n_waypoints=None, parallel=true))]
#[allow(clippy::too_many_arguments)]
pub fn _robust_tune(
    py: Python<'_>,
    class_: &Bound<'_, PyAny>,
    seed: &Bound<'_, PyAny>,
    per_stratum: Option<&Bound<'_, PyAny>>,
    budget: Option<&Bound<'_, PyAny>>,
    risk: &str,
    n_waypoints: Option<&Bound<'_, PyAny>>,
    parallel: bool,
) -> PyResult<RobustTuned> {
    let class: Class = Wrap::arg(class_, "class_")?;
    let seed = int_arg(seed, "seed", 0, u64::MAX)?;
    let d = RobustDesign::PROTOCOL;
    let per_stratum = opt_int_arg(per_stratum, "per_stratum", 1, 1 << 16)?;
    let per_stratum = per_stratum.map_or(d.per_stratum_in, |n| n as usize);
    let budget = opt_int_arg(budget, "budget", 10, study::MAX_TUNE_BUDGET as u64)?;
    let budget = budget.map_or(d.budget, |n| n as usize);
    let r: Risk = risk
        .parse()
        .map_err(|e: UnknownName| PyErr::from(e.named("risk")))?;
    let base = base(n_waypoints)?;
    let options = study::TuneOptions {
        parallel,
        ..study::robust_options(budget, seed, r)
    };
    let t = interruptible(py, |c| {
        study::robust_tune(class, &base, per_stratum, &options, c)
    })??;
    Ok(RobustTuned::new(class, seed, risk, t))
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_robust_evaluate.txt"))]
#[pyfunction]
#[pyo3(signature = (controllers, *, per_stratum=None, first=None, n_waypoints=None, parallel=true))]
pub fn _robust_evaluate(
    py: Python<'_>,
    controllers: Vec<Bound<'_, PyAny>>,
    per_stratum: Option<&Bound<'_, PyAny>>,
    first: Option<&Bound<'_, PyAny>>,
    n_waypoints: Option<&Bound<'_, PyAny>>,
    parallel: bool,
) -> PyResult<Evaluated> {
    let per_stratum = opt_int_arg(per_stratum, "per_stratum", 1, 1 << 16)?;
    let per_stratum = per_stratum.map_or(RobustDesign::PROTOCOL.per_stratum_out, |n| n as usize);
    let first = opt_int_arg(first, "first", 0, (1 << 32) - (1 << 16))?;
    let first = first.unwrap_or(study::OUT_OF_SAMPLE_FIRST);
    let base = base(n_waypoints)?;
    let contenders: Vec<study::Contender> = controllers
        .iter()
        .enumerate()
        .map(|(k, v)| contender_from(v, &format!("controllers[{k}]"), k, &base))
        .collect::<PyResult<_>>()?;
    let (scenarios, strata) = study::realisations(&base, per_stratum, first)?;
    let runs = interruptible(py, |c| {
        study::evaluate(&contenders, &scenarios, parallel, c)
    })??;
    Ok(Evaluated::new(&contenders, strata, &runs))
}

/// A contrast's bootstrap resamples (the protocol's by default) and its random stream.
fn bootstrap(
    resamples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<(usize, SplitMix64)> {
    let resamples = opt_int_arg(resamples, "resamples", 100, 1_000_000)?;
    let seed = opt_int_arg(seed, "seed", 0, u64::MAX)?.unwrap_or(0);
    let resamples = resamples.map_or(RobustDesign::PROTOCOL.resamples, |n| n as usize);
    Ok((resamples, SplitMix64::new(seed, 0)))
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_ratio_contrast.txt"))]
#[pyfunction]
#[pyo3(signature = (a, b, strata, *, margin=None, resamples=None, seed=None))]
pub fn _ratio_contrast(
    py: Python<'_>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    strata: Vec<usize>,
    margin: Option<f64>,
    resamples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<Contrast> {
    let (resamples, mut rng) = bootstrap(resamples, seed)?;
    Ok(py.detach(|| study::ratio_contrast(&a, &b, &strata, margin, resamples, &mut rng))?)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_slope_trend.txt"))]
#[pyfunction]
#[pyo3(signature = (x, costs, strata, *, resamples=None, seed=None))]
pub fn _slope_trend(
    py: Python<'_>,
    x: Vec<f64>,
    costs: Vec<Vec<f64>>,
    strata: Vec<usize>,
    resamples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<Contrast> {
    let (resamples, mut rng) = bootstrap(resamples, seed)?;
    Ok(py.detach(|| study::slope_trend(&x, &costs, &strata, resamples, &mut rng))?)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_holm.txt"))]
#[pyfunction]
pub fn _holm(p: Vec<f64>) -> Vec<f64> {
    study::holm(&p)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_benjamini_hochberg.txt"))]
#[pyfunction]
pub fn _benjamini_hochberg(p: Vec<f64>) -> Vec<f64> {
    study::benjamini_hochberg(&p)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_linear_null.txt"))]
#[pyfunction]
pub fn _linear_null(controller: &Bound<'_, PyAny>) -> PyResult<ControllerSetting> {
    let c = contender_from(controller, "controllers[0]", 0, &study::study_base())?;
    Ok(study::linear_null(&c)?.setting())
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_at_alpha.txt"))]
#[pyfunction]
#[pyo3(signature = (controller, alpha, *, slope_matched=false))]
pub fn _at_alpha(
    controller: &Bound<'_, PyAny>,
    alpha: f64,
    slope_matched: bool,
) -> PyResult<ControllerSetting> {
    let c = contender_from(controller, "controllers[0]", 0, &study::study_base())?;
    Ok(study::at_alpha(&c, alpha, slope_matched)?.setting())
}
