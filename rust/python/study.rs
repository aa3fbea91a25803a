//! The case study from Python: `fly`, `reproduce`, `sweep`, `calibrate` and their distributed
//! phases. A flight's keywords, named in each signature ([`flight_function!`]), fill a core
//! [`FlightSpec`] (whose `Default` is the paper's flight); the core validates and flies it and
//! its reports convert to dicts by derive.
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use super::convert::{
    self, array_arg, f64_args, int_arg, keyword_function, keywords, opt_f64_arg, opt_int_arg,
    pid_gains_arg, vector_arg,
};
use super::errors::{type_error, unknown_keyword, Wrap};
use super::interrupt::interruptible;
use super::metrics::metric_spec_from;
use crate::control::FpidGains;
use crate::error::UnknownName;
use crate::fuzzy::Fou;
use crate::reference::ReferenceShape as ReferenceName;
use crate::sim::study::{
    self, CalibrationReport, Flight, FlightChanges, FlightReport, FlightSpec, Named, Over,
    SweepGrid, SweepRowReport, Waypoints,
};

keywords! {
    /// The keyword arguments of a flight as given (`None`: not given, or `None`), read by
    /// name from an explicit signature ([`flight_function!`]) or from a dict
    /// ([`FlightKwargs::from_dict`]), applied to a [`FlightSpec`] by [`FlightKwargs::apply`].
    pub(super) FlightKwargs {
        preset, metrics, kp, kd, ka, kb, law, controller, pid_gains, reference, speed,
        waypoints, n_waypoints, hover_time, altitude, estimator, integral_limit,
        derivative_filter, physics_dt, control_dt, vehicle, velocity_gains, wind, noise,
        seed, run,
    }
}

/// A `#[pyfunction]` taking a flight's keywords by name (listed by `inspect.signature`), its
/// docstring the stub's (`$OUT_DIR/doc/<name>.txt`). To adopt it
/// (`use super::study::flight_function;`) write `flight_function! { fn name<'py>(py:
/// Python<'py>, own: T, ...) signature (own, *, opt=None,) flight kw -> R { body } }` and apply
/// `kw.apply(spec, false)?` in the body. `study fn ... flight kw, rest kwargs` leaves out the
/// keywords a study of its own runs and controllers (`montecarlo`, `tune`) sets itself
/// (`controller`, `pid_gains`, `wind`, `noise`, `seed`, `run`) and hands the body the unnamed
/// keywords to check.
macro_rules! flight_function {
    (
        $vis:vis fn $name:ident<$py:lifetime>($pyv:ident: Python<$py2:lifetime> $(, $arg:ident: $ty:ty)* $(,)?)
        signature ($($sig:tt)*) flight $flight:ident -> $ret:ty $body:block
    ) => {
        $crate::python::convert::keyword_function!(
            [preset metrics kp kd ka kb law controller pid_gains reference speed waypoints
            n_waypoints hover_time altitude estimator integral_limit derivative_filter
            physics_dt control_dt vehicle velocity_gains wind noise seed run]
            FlightKwargs $vis fn $name<$py>($pyv: Python<$py2> $(, $arg: $ty)*) ($($sig)*) $flight, kwargs
            -> $ret {
                // any other keyword is unknown: the TypeError listing the flight's
                $crate::python::study::reject_unknown(kwargs, stringify!($name))?;
                $body
            }
        );
    };
    (
        study $vis:vis fn $name:ident<$py:lifetime>($pyv:ident: Python<$py2:lifetime> $(, $arg:ident: $ty:ty)* $(,)?)
        signature ($($sig:tt)*) flight $flight:ident, rest $rest:ident -> $ret:ty $body:block
    ) => {
        $crate::python::convert::keyword_function!(
            [preset metrics kp kd ka kb law reference speed waypoints n_waypoints hover_time altitude
            estimator integral_limit derivative_filter physics_dt control_dt vehicle velocity_gains]
            FlightKwargs $vis fn $name<$py>($pyv: Python<$py2> $(, $arg: $ty)*) ($($sig)*) $flight, $rest
            -> $ret $body
        );
    };
}
#[allow(unused_imports)] // for the studies of uncertainty.rs
pub(super) use flight_function;

pub(super) fn reject_unknown(kwargs: Option<&Bound<'_, PyDict>>, function: &str) -> PyResult<()> {
    match kwargs.and_then(|kw| kw.keys().iter().next()) {
        Some(key) => Err(unknown_keyword(
            function,
            &key.extract::<String>()?,
            FlightKwargs::KEYS,
        )),
        None => Ok(()),
    }
}

impl FlightKwargs<'_> {
    /// `spec` with these keywords (the core's [`FlightChanges`] rules); `gain_lists`: the
    /// gains are a sweep's lists, not this flight's.
    pub(super) fn apply(&self, spec: FlightSpec, gain_lists: bool) -> PyResult<FlightSpec> {
        let gain = |v, name| match gain_lists {
            true => Ok(None),
            false => opt_f64_arg(v, name),
        };
        // each keyword converted in the order of the signature (the first bad one is the
        // error); `metrics` reads over the preset's, so its error comes when it is applied
        let changes = FlightChanges {
            preset: Wrap::opt(&self.preset, "preset")?,
            metrics: (self.metrics.as_ref())
                .map(|v| Box::new(move |base| metric_spec_from(v, base)) as Over<'_, _, _>),
            kp: gain(&self.kp, "kp")?,
            kd: gain(&self.kd, "kd")?,
            ka: gain(&self.ka, "ka")?,
            kb: gain(&self.kb, "kb")?,
            law: Wrap::opt(&self.law, "law")?,
            controller: Wrap::opt(&self.controller, "controller")?,
            pid_gains: (self.pid_gains.as_ref())
                .map(|v| pid_gains_arg(v, "pid_gains"))
                .transpose()?,
            reference: Wrap::<ReferenceName>::opt(&self.reference, "reference")?,
            speed: opt_f64_arg(&self.speed, "speed")?,
            waypoints: self.waypoints()?,
            hover_time: opt_f64_arg(&self.hover_time, "hover_time")?,
            altitude: opt_f64_arg(&self.altitude, "altitude")?,
            estimator: Wrap::opt(&self.estimator, "estimator")?,
            integral_limit: opt_f64_arg(&self.integral_limit, "integral_limit")?,
            derivative_filter: opt_f64_arg(&self.derivative_filter, "derivative_filter")?,
            physics_dt: opt_f64_arg(&self.physics_dt, "physics_dt")?,
            control_dt: opt_f64_arg(&self.control_dt, "control_dt")?,
            vehicle: match dict(&self.vehicle, "vehicle")? {
                Some(d) => {
                    let stated = d.contains("rotor_drag")?;
                    let over = move |base| convert::params_onto(base, Some(&d));
                    Some((Box::new(over) as Over<'_, _, _>, stated))
                }
                None => None,
            },
            velocity_gains: dict(&self.velocity_gains, "velocity_gains")?.map(|d| {
                Box::new(move |mut g| convert::gains::update(&mut g, &d, &[]).map(|()| g))
                    as Over<'_, _, _>
            }),
            wind: (self.wind.as_ref()).map(|w| {
                Box::new(move |altitude| super::disturbance::wind_from(Some(w), altitude)) as _
            }),
            seed: opt_int_arg(&self.seed, "seed", 0, u64::MAX)?,
            run: opt_int_arg(&self.run, "run", 0, crate::sim::disturbance::MAX_RUN)?,
            noise: (self.noise.as_ref())
                .map(|n| super::disturbance::noise_from(Some(n)))
                .transpose()?,
        };
        changes.apply(spec)
    }

    /// `waypoints=` (an `(n, 3)` array) or `n_waypoints=` (the paper's first `n`), which
    /// wins when both are given.
    fn waypoints(&self) -> PyResult<Option<Waypoints>> {
        let mut out = None;
        if let Some(v) = &self.waypoints {
            let n = v
                .len()
                .map_err(|_| type_error("waypoints", v, "an (n, 3) array"))?;
            let flat = array_arg(v, "waypoints", &[n, 3])?;
            let points = flat.chunks(3).map(Vector3::from_column_slice).collect();
            out = Some(Waypoints::Custom(points));
        }
        if let Some(v) = &self.n_waypoints {
            let most = crate::reference::MAX_PAPER_WAYPOINTS as u64;
            let n = int_arg(v, "n_waypoints", 1, most)?;
            out = Some(Waypoints::Paper(n as usize));
        }
        Ok(out)
    }
}

/// A dict keyword as a dict, else the `TypeError` naming it.
fn dict<'py>(v: &Option<Bound<'py, PyAny>>, name: &str) -> PyResult<Option<Bound<'py, PyDict>>> {
    v.as_ref()
        .map(|v| convert::dict_arg(v, name).cloned())
        .transpose()
}

pub(super) fn apply_flight_kwargs(
    spec: FlightSpec,
    kwargs: Option<&Bound<'_, PyDict>>,
    function: &str,
    gain_lists: bool,
) -> PyResult<FlightSpec> {
    FlightKwargs::from_dict(kwargs, function)?.apply(spec, gain_lists)
}

fn spec_from(fou: Fou, kw: &FlightKwargs<'_>) -> PyResult<FlightSpec> {
    let spec = kw.apply(
        FlightSpec {
            fou,
            ..FlightSpec::default()
        },
        false,
    )?;
    spec.validate()?;
    Ok(spec)
}

/// A flight's log and its report as one dict, the log's velocity commands also under the
/// name `commands`.
fn flight_dict<'py>(py: Python<'py>, f: Flight, spec: &FlightSpec) -> PyResult<Bound<'py, PyDict>> {
    let (log, report) = FlightReport::new(f, spec);
    let d = log.into_pyobject(py)?;
    d.set_item("commands", d.as_any().get_item("desired_velocity")?)?;
    d.update(report.into_pyobject(py)?.as_mapping())?;
    Ok(d)
}

flight_function! {
    pub fn fly<'py>(
        py: Python<'py>,
        alpha1: Option<&Bound<'py, PyAny>>,
        alpha2: Option<&Bound<'py, PyAny>>,
        system: Option<&Bound<'py, PyAny>>,
    ) signature (alpha1=None, alpha2=None, *, system=None,) flight kw -> PyResult<Bound<'py, PyDict>> {
        let spec = match system.filter(|s| !s.is_none()) {
            Some(s) => {
                let why = "has no meaning with system= (its sets carry their own FOU): leave it out";
                super::errors::refuse_alphas([alpha1, alpha2], why)?;
                let system = super::fls::system_arg(s, "")?;
                spec_from(Fou::type1(), &kw)?.with_system(system)?
            }
            None => {
                let (Some(alpha1), Some(alpha2)) = (alpha1, alpha2) else {
                    return Err(pyo3::exceptions::PyTypeError::new_err(
                        "fly() missing a required argument: give alpha1 and alpha2, or system=",
                    ));
                };
                f64_args!(alpha1, alpha2);
                spec_from(Fou::new(alpha1, alpha2)?, &kw)?
            }
        };
        let flight = interruptible(py, |c| study::fly_until(&spec, &|| c.is_cancelled()))??;
        flight_dict(py, flight, &spec)
    }
}

flight_function! {
    pub fn reproduce<'py>(
        py: Python<'py>,
        return_flights: bool,
        parallel: bool,
    ) signature (*, return_flights=false, parallel=true,) flight kw -> PyResult<Bound<'py, PyAny>> {
        reproduce_impl(py, return_flights, parallel, &kw)
    }
}

fn reproduce_impl<'py>(
    py: Python<'py>,
    return_flights: bool,
    parallel: bool,
    kw: &FlightKwargs<'py>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = spec_from(Fou::type1(), kw)?;
    let flights = interruptible(py, |c| {
        study::reproduce_until(&spec, parallel, &|| c.is_cancelled())
    })??;
    let three = <&[_; 3]>::try_from(flights.as_slice())
        .map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("reproduce: not PS-1..3"))?;
    let table = study::table2(three).into_pyobject(py)?;
    if !return_flights {
        return Ok(table.into_any());
    }
    let all = flights
        .into_iter()
        .map(|pf| Ok((pf.setting.name, flight_dict(py, pf.flight, &pf.spec)?)))
        .collect::<PyResult<_>>()?;
    Ok((table, Named(all)).into_pyobject(py)?.into_any())
}

/// The values of one gain for `sweep`: a number or a list of numbers; default its value in
/// the base spec (the preset's).
fn gain_values(v: Option<&Bound<'_, PyAny>>, key: &str, default: f64) -> PyResult<Vec<f64>> {
    match v {
        None => Ok(vec![default]),
        Some(v) => match v.extract::<f64>() {
            Ok(x) => Ok(vec![x]),
            Err(_) => vector_arg(v, key),
        },
    }
}

/// The base spec and the gain sets of a `sweep` call.
fn sweep_setup(kw: &FlightKwargs<'_>) -> PyResult<(FlightSpec, Vec<FpidGains>)> {
    let base = kw.apply(FlightSpec::default(), true)?;
    base.validate()?;
    let d = base.gains;
    let (kp, kd, ka, kb) = (
        gain_values(kw.kp.as_ref(), "kp", d.kp)?,
        gain_values(kw.kd.as_ref(), "kd", d.kd)?,
        gain_values(kw.ka.as_ref(), "ka", d.ka)?,
        gain_values(kw.kb.as_ref(), "kb", d.kb)?,
    );
    let grid = study::gain_grid(&SweepGrid {
        kp: &kp,
        kd: &kd,
        ka: &ka,
        kb: &kb,
    })?;
    Ok((base, grid))
}

/// The rows of a sweep as its result shows them.
fn reports(rows: &[study::SweepRow]) -> Vec<SweepRowReport> {
    rows.iter().map(SweepRowReport::from).collect()
}

flight_function! {
    pub fn sweep<'py>(
        py: Python<'py>,
        parallel: bool,
    ) signature (*, parallel=true,) flight kw -> PyResult<Bound<'py, PyDict>> {
        let (base, grid) = sweep_setup(&kw)?;
        let rows = interruptible(py, |c| study::sweep(&base, &grid, parallel, c))??;
        study::SweepReport::new(&base, reports(&rows)).into_pyobject(py)
    }
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_sweep_rows.txt"))]
#[pyfunction]
#[pyo3(signature = (start, stop, *, parallel=true, **kwargs))]
pub fn _sweep_rows<'py>(
    py: Python<'py>,
    start: usize,
    stop: usize,
    parallel: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(usize, Bound<'py, PyBytes>)> {
    let (base, grid) = sweep_setup(&FlightKwargs::from_dict(kwargs, "sweep")?)?;
    if start > stop || stop > grid.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid rows {start}..{stop}: must lie within 0..{} (the gain sets)",
            grid.len()
        )));
    }
    let rows = interruptible(py, |c| study::sweep(&base, &grid[start..stop], parallel, c))??;
    let bytes = SweepRowReport::to_bytes(&reports(&rows));
    Ok((grid.len(), PyBytes::new(py, &bytes)))
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_sweep_result.txt"))]
#[pyfunction]
#[pyo3(signature = (records, **kwargs))]
pub fn _sweep_result<'py>(
    py: Python<'py>,
    records: Vec<Bound<'py, PyBytes>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (base, grid) = sweep_setup(&FlightKwargs::from_dict(kwargs, "sweep")?)?;
    let rows = convert::records(&records, "records", SweepRowReport::from_bytes)?;
    let rows: Vec<_> = rows.into_iter().flatten().collect();
    if rows.len() != grid.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid rows: {} rows for {} gain sets",
            rows.len(),
            grid.len()
        )));
    }
    study::SweepReport::new(&base, rows).into_pyobject(py)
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

keywords! {
    /// The keywords of `calibrate` as given but for `parallel`: its own, the searched ranges
    /// ([`RANGE_KEYS`]) and the flight's of [`CALIBRATE_KEYS`].
    CalibrateKwargs {
        budget, seed, chains, robustness_samples, settle_penalty, claim_penalty, references,
        metrics, scales, kp, kd, ka, kb, speed, waypoints, n_waypoints, hover_time,
        integral_limit, derivative_filter, physics_dt, control_dt, vehicle, velocity_gains,
    }
}

/// The searched ranges of `calibrate`.
const RANGE_KEYS: [&str; 5] = ["kp", "kd", "ka", "kb", "speed"];

fn range_arg(v: &Bound<'_, PyAny>, name: &str) -> PyResult<(f64, f64)> {
    let [lo, hi] = convert::reals(v, name, "a tuple (lo, hi) of real numbers")?;
    Ok((lo, hi))
}

/// The spec, the searched space and the options of a `calibrate` call.
fn calibrate_setup(
    kw: &CalibrateKwargs<'_>,
    parallel: bool,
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
    if let Some(n) = opt_int_arg(&kw.budget, "budget", 1, max)? {
        options.budget = n as usize;
    }
    options.seed = opt_int_arg(&kw.seed, "seed", 0, u64::MAX)?.unwrap_or(options.seed);
    if let Some(n) = opt_int_arg(&kw.chains, "chains", 1, 64)? {
        options.chains = n as usize;
    }
    if let Some(n) = opt_int_arg(&kw.robustness_samples, "robustness_samples", 0, max)? {
        options.robustness_samples = n as usize;
    }
    let settle_penalty = opt_f64_arg(&kw.settle_penalty, "settle_penalty")?;
    let claim_penalty = opt_f64_arg(&kw.claim_penalty, "claim_penalty")?;
    options.settle_penalty = settle_penalty.unwrap_or(options.settle_penalty);
    options.claim_penalty = claim_penalty.unwrap_or(options.claim_penalty);
    options.validate()?;
    let mut space = study::CalibrationSpace::default();
    if let Some(v) = &kw.scales {
        let name: String = v
            .extract()
            .map_err(|_| type_error("scales", v, "\"searched\" or \"normalised\""))?;
        let scales: study::Scales = name
            .parse()
            .map_err(|e: UnknownName| PyErr::from(e.named("scales")))?;
        if let study::Scales::Normalised { .. } = scales {
            space = study::CalibrationSpace::normalised();
        }
    }
    if let Some(v) = &kw.references {
        let names: Vec<String> = v
            .extract()
            .map_err(|_| type_error("references", v, "a list of \"step\" / \"line\""))?;
        space.references = names
            .iter()
            .map(|n| {
                n.parse()
                    .map_err(|e: UnknownName| e.named("references").into())
            })
            .collect::<PyResult<_>>()?;
    }
    if let Some(v) = &kw.metrics {
        let names: Vec<String> = v
            .extract()
            .map_err(|_| type_error("metrics", v, "a list of names of it2fpid.METRIC_CHOICES"))?;
        space.metrics = names
            .iter()
            .map(|n| {
                n.parse::<study::MetricChoice>().map_err(|_| {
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
    let ranges = [
        (&mut space.kp, &kw.kp),
        (&mut space.kd, &kw.kd),
        (&mut space.ka, &kw.ka),
        (&mut space.kb, &kw.kb),
        (&mut space.speed, &kw.speed),
    ];
    for ((range, v), name) in ranges.into_iter().zip(RANGE_KEYS) {
        if let Some(v) = v {
            *range = range_arg(v, name)?;
        }
    }
    space.validate()?;
    let flight = FlightKwargs {
        waypoints: kw.waypoints.clone(),
        n_waypoints: kw.n_waypoints.clone(),
        hover_time: kw.hover_time.clone(),
        integral_limit: kw.integral_limit.clone(),
        derivative_filter: kw.derivative_filter.clone(),
        physics_dt: kw.physics_dt.clone(),
        control_dt: kw.control_dt.clone(),
        vehicle: kw.vehicle.clone(),
        velocity_gains: kw.velocity_gains.clone(),
        ..Default::default()
    };
    let base = flight.apply(FlightSpec::default(), false)?;
    base.validate()?;
    Ok((base, space, options))
}

keyword_function! {
    [budget seed chains robustness_samples settle_penalty claim_penalty references metrics scales
    kp kd ka kb speed waypoints n_waypoints hover_time integral_limit derivative_filter
    physics_dt control_dt vehicle velocity_gains]
    CalibrateKwargs pub fn calibrate<'py>(py: Python<'py>, parallel: bool) (*, parallel=true,)
        kw, kwargs -> PyResult<Bound<'py, PyDict>> {
        if let Some(key) = kwargs.and_then(|kw| kw.keys().iter().next()) {
            let key: String = key.extract()?;
            return Err(unknown_keyword("calibrate", &key, &CALIBRATE_KEYS));
        }
        let (base, space, options) = calibrate_setup(&kw, parallel)?;
        let c = interruptible(py, |c| study::calibrate(&base, &space, &options, c))??;
        CalibrationReport::new(&c, &options).into_pyobject(py)
    }
}

/// The points workers sent back (`name`, records of [`study::points_to_bytes`]), each one
/// checked against `space`.
fn points(
    records: &[Bound<'_, PyBytes>],
    name: &'static str,
    space: &study::CalibrationSpace,
) -> PyResult<Vec<Option<study::Scored>>> {
    let points: Vec<_> = convert::records(records, name, study::points_from_bytes)?;
    let points: Vec<_> = points.into_iter().flatten().collect();
    for p in points.iter().flatten() {
        p.check(space)?;
    }
    Ok(points)
}

/// The finds of a distributed calibration's chunks (`name`): their points three at a time.
fn finds(
    records: &[Bound<'_, PyBytes>],
    name: &'static str,
    space: &study::CalibrationSpace,
) -> PyResult<Vec<study::Found>> {
    let mut finds = Vec::new();
    for record in records {
        let points = points(std::slice::from_ref(record), name, space)?;
        if points.len() % 3 != 0 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "invalid {name}: a record of {} points, not three a find",
                points.len()
            )));
        }
        let mut points = points.into_iter();
        while let (Some(a), Some(b), Some(c)) = (points.next(), points.next(), points.next()) {
            finds.push([a, b, c]);
        }
    }
    Ok(finds)
}

fn found_bytes<'py>(py: Python<'py>, finds: &[study::Found]) -> Bound<'py, PyBytes> {
    PyBytes::new(
        py,
        &study::points_to_bytes(finds.iter().flatten().map(Option::as_ref)),
    )
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/_calibrate_phase.txt"))]
#[pyfunction]
#[pyo3(signature = (phase, data, **kwargs))]
pub fn _calibrate_phase<'py>(
    py: Python<'py>,
    phase: &str,
    data: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut kw = CalibrateKwargs::default();
    let mut parallel = true;
    for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        if key == "parallel" {
            parallel = v.is_truthy()?;
        } else if !kw.set(&key, v) {
            return Err(unknown_keyword("calibrate", &key, &CALIBRATE_KEYS));
        }
    }
    let (base, space, options) = calibrate_setup(&kw, parallel)?;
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
            Ok(found_bytes(py, &r).into_any())
        }
        "starts" => {
            let random = finds(&data.extract::<Vec<_>>()?, "random", &space)?;
            let starts = study::calibrate_starts(&space, &options, &random)?;
            let starts: Vec<_> = (starts.iter())
                .map(|s| PyBytes::new(py, &study::points_to_bytes([Some(s)])))
                .collect();
            Ok(starts.into_pyobject(py)?.into_any())
        }
        "chain" => {
            let (j, start): (Bound<'py, PyAny>, Bound<'py, PyBytes>) = data.extract()?;
            let j = int_arg(&j, "chain", 0, u64::MAX)? as usize;
            if j >= options.chains {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "invalid chain {j}: there are {}",
                    options.chains
                )));
            }
            let Ok([Some(start)]) = <[_; 1]>::try_from(points(&[start], "start", &space)?) else {
                return Err(pyo3::exceptions::PyValueError::new_err(
                    "invalid start: not one point",
                ));
            };
            let (found, n) = interruptible(py, |c| {
                study::calibrate_chain(&base, &space, &options, j, &start, c)
            })??;
            Ok((found_bytes(py, &[found]), n).into_pyobject(py)?.into_any())
        }
        "finish" => {
            type Chains<'py> = Vec<(Bound<'py, PyBytes>, usize)>;
            let (random, chains): (Vec<Bound<'py, PyBytes>>, Chains<'py>) = data.extract()?;
            let random = finds(&random, "random", &space)?;
            let chains: Vec<(study::Found, usize)> = (chains.iter())
                .map(|(f, n)| {
                    let [found] =
                        <[_; 1]>::try_from(finds(std::slice::from_ref(f), "chains", &space)?)
                            .map_err(|_| {
                                pyo3::exceptions::PyValueError::new_err(
                                    "invalid chains: a chain's record is one find",
                                )
                            })?;
                    Ok((found, *n))
                })
                .collect::<PyResult<_>>()?;
            let c = interruptible(py, |cancel| {
                study::calibrate_finish(&base, &space, &options, &random, &chains, cancel)
            })??;
            Ok(CalibrationReport::new(&c, &options)
                .into_pyobject(py)?
                .into_any())
        }
        other => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "unknown phase {other:?}"
        ))),
    }
}
