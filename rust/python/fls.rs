//! Bindings of the general IT2 toolkit ([`crate::fls`]), private to `it2fpid._core`
//! (`_FlsSet`, `_FlsSystem`, `_fls_reduce`, `_fls_read`, `_fls_write`): `python/it2fpid/fls.py`
//! gives the public API over them. Conversion only: the shapes, checks, rule grammar,
//! reducers and file formats are the core's.
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use std::sync::Arc;

use pyo3::exceptions::{PyAttributeError, PyValueError};
use pyo3::prelude::*;

use super::arrays::{array_to_py, maybe_detach, run_sized, try_vec};
use super::errors::{type_error, Wrap};
use crate::control::map::MapSystem;
use crate::control::SystemMap;
use crate::elementwise::MAX_ELEMENTS;
use crate::fls::files::{FileSystem, Format};
use crate::fls::sets::Kind;
use crate::fls::split::{split_points, Serial};
use crate::fls::system::Outputs;
use crate::fls::{
    AnySystem, FlsError, Input, It2Set, Mamdani, Method, Mf, Output, Reduced, Reducer, Shape,
    TNorm, Tsk,
};

/// A set's MF as `(kind, parameters, height)`, the arguments of the constructors below.
type MfSpec = (&'static str, Vec<f64>, f64);

fn mf_spec(m: &Mf) -> MfSpec {
    let (kind, params) = m.shape().params();
    (kind, params, m.height())
}

/// A reducer by name, `bmm` with its weights.
fn reducer(name: &Bound<'_, PyAny>, m: f64, n: f64) -> PyResult<Reducer> {
    Ok(match Wrap::<Reducer>::arg(name, "reducer")? {
        Reducer::Bmm { .. } => Reducer::bmm(m, n)?,
        r => r,
    })
}

fn mf(name: &str, kind: &str, params: Vec<f64>, height: f64) -> PyResult<Mf> {
    Ok(Mf::new(
        name,
        Shape::from_params(name, kind, &params)?,
        height,
    )?)
}

/// An interval type-2 set (private: built by `it2fpid.fls.tri`, `gauss`, `pair`, ...).
#[pyclass(name = "_FlsSet", module = "it2fpid._core", frozen)]
pub struct PyFlsSet {
    pub(crate) inner: It2Set,
}

#[pymethods]
impl PyFlsSet {
    /// An upper MF with MATLAB's `LowerScale` and `LowerLag` (left, right).
    #[staticmethod]
    #[pyo3(signature = (kind, params, height, scale, lag_left, lag_right))]
    fn scaled(
        kind: &str,
        params: Vec<f64>,
        height: f64,
        scale: f64,
        lag_left: f64,
        lag_right: f64,
    ) -> PyResult<Self> {
        let upper = mf("upper", kind, params, height)?;
        Ok(PyFlsSet {
            inner: It2Set::scaled(upper, scale, (lag_left, lag_right))?,
        })
    }

    /// Any two type-1 MFs, checked `lower <= upper`.
    #[staticmethod]
    #[pyo3(signature = (upper_kind, upper_params, upper_height, lower_kind, lower_params, lower_height))]
    fn pair(
        upper_kind: &str,
        upper_params: Vec<f64>,
        upper_height: f64,
        lower_kind: &str,
        lower_params: Vec<f64>,
        lower_height: f64,
    ) -> PyResult<Self> {
        let upper = mf("upper", upper_kind, upper_params, upper_height)?;
        let lower = mf("lower", lower_kind, lower_params, lower_height)?;
        Ok(PyFlsSet {
            inner: It2Set::pair(upper, lower)?,
        })
    }

    /// Mendel's Gaussian with an uncertain mean in `[m1, m2]`.
    #[staticmethod]
    #[pyo3(signature = (m1, m2, sigma))]
    fn gauss_mean(m1: f64, m2: f64, sigma: f64) -> PyResult<Self> {
        Ok(PyFlsSet {
            inner: It2Set::gauss_uncertain_mean(m1, m2, sigma)?,
        })
    }

    /// Mendel's Gaussian with an uncertain standard deviation in `[s1, s2]`.
    #[staticmethod]
    #[pyo3(signature = (mean, s1, s2))]
    fn gauss_sigma(mean: f64, s1: f64, s2: f64) -> PyResult<Self> {
        Ok(PyFlsSet {
            inner: It2Set::gauss_uncertain_sigma(mean, s1, s2)?,
        })
    }

    /// `(lower, upper)` at every element of a float64 array, of its shape.
    #[pyo3(signature = (x))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let shape = x.shape().to_vec();
        let x = x.as_array();
        let n = x.len();
        let mut lower: Vec<f64> = try_vec("fls set", "lower", &shape, "float64", n)?;
        let mut upper: Vec<f64> = try_vec("fls set", "upper", &shape, "float64", n)?;
        let set = self.inner;
        maybe_detach(py, n, || {
            for &v in x.iter() {
                let (l, u) = set.eval(v);
                lower.push(l);
                upper.push(u);
            }
        });
        Ok((
            array_to_py(py, &shape, lower)?,
            array_to_py(py, &shape, upper)?,
        ))
    }

    /// How the set is made, as the arguments of the constructor that remakes it:
    /// `("pair", upper, lower)`, `("scaled", upper, scale, lag_left, lag_right)` or
    /// `("gauss_mean", m1, m2, sigma)`, each MF `(kind, params, height)`.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let upper = mf_spec(&self.inner.upper_mf());
        match self.inner.kind() {
            Kind::Pair { lower } => ("pair", upper, mf_spec(&lower)).into_pyobject(py),
            Kind::Scaled { scale, lag } => ("scaled", upper, scale, lag.0, lag.1).into_pyobject(py),
            Kind::GaussMean { m1, m2, sigma } => ("gauss_mean", m1, m2, sigma).into_pyobject(py),
        }
    }

    fn __repr__(&self) -> String {
        self.inner.to_string()
    }
}

impl From<FlsError> for PyErr {
    fn from(e: FlsError) -> Self {
        match e {
            FlsError::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"),
            e => PyValueError::new_err(e.to_string()),
        }
    }
}

/// An IT2 TSK or Mamdani system (private: built by `it2fpid.fls.TSK` and `fls.Mamdani`).
#[pyclass(name = "_FlsSystem", module = "it2fpid._core", frozen)]
pub struct PyFlsSystem {
    /// Shared with the fuzzy PIDs that fly it (a Mamdani system's samples can be large).
    inner: AnySystem,
}

type InputSpec<'py> = (String, Vec<(String, PyRef<'py, PyFlsSet>)>);

type OutputSpec<'py> = (String, (f64, f64), Vec<(String, PyRef<'py, PyFlsSet>)>);

/// A set's name, its centroid interval and its height point.
type SetSummary = (String, ((f64, f64), f64));

fn inputs_of(inputs: Vec<InputSpec<'_>>) -> Vec<Input> {
    let sets = |sets: Vec<(String, PyRef<'_, PyFlsSet>)>| {
        sets.into_iter().map(|(s, set)| (s, set.inner)).collect()
    };
    inputs
        .into_iter()
        .map(|(name, s)| Input {
            name,
            sets: sets(s),
        })
        .collect()
}

impl PyFlsSystem {
    fn as_mamdani(&self) -> Option<&Mamdani> {
        match &self.inner {
            AnySystem::Mamdani(m) => Some(m),
            AnySystem::Tsk(_) => None,
        }
    }

    /// The names messages give the system's `evaluate` and `firing` (static: a one-point
    /// call allocates no message it may never show).
    fn names(&self) -> [&'static str; 2] {
        match self.inner {
            AnySystem::Tsk(_) => ["TSK.evaluate", "TSK.firing"],
            AnySystem::Mamdani(_) => ["Mamdani.evaluate", "Mamdani.firing"],
        }
    }

    /// The reducer `reducer_name` names, the system's own for `None`.
    fn reducer_arg(&self, name: Option<&Bound<'_, PyAny>>, m: f64, n: f64) -> PyResult<Reducer> {
        name.map_or(Ok(self.inner.reducer()), |r| reducer(r, m, n))
    }

    /// `(n_inputs, n_outputs, work a point)`.
    fn sizes(&self) -> (usize, usize, usize) {
        let s = &self.inner;
        (s.inputs().len(), s.output_names().len(), s.work_per_point())
    }
}

#[pymethods]
impl PyFlsSystem {
    #[staticmethod]
    #[pyo3(signature = (inputs, rules, t_norm, reducer_name, m, n))]
    fn tsk(
        inputs: Vec<InputSpec<'_>>,
        rules: Vec<String>,
        t_norm: &Bound<'_, PyAny>,
        reducer_name: &Bound<'_, PyAny>,
        m: f64,
        n: f64,
    ) -> PyResult<Self> {
        let t_norm: TNorm = Wrap::arg(t_norm, "t_norm")?;
        let reducer = reducer(reducer_name, m, n)?;
        let rules: Vec<&str> = rules.iter().map(String::as_str).collect();
        let tsk = Tsk::from_text(inputs_of(inputs), &rules, t_norm, reducer)?;
        Ok(PyFlsSystem {
            inner: Arc::new(tsk).into(),
        })
    }

    #[staticmethod]
    #[pyo3(signature = (inputs, outputs, rules, t_norm, reducer_name, m, n, method, points))]
    #[allow(clippy::too_many_arguments)]
    fn mamdani(
        inputs: Vec<InputSpec<'_>>,
        outputs: Vec<OutputSpec<'_>>,
        rules: Vec<String>,
        t_norm: &Bound<'_, PyAny>,
        reducer_name: &Bound<'_, PyAny>,
        m: f64,
        n: f64,
        method: &Bound<'_, PyAny>,
        points: usize,
    ) -> PyResult<Self> {
        let t_norm: TNorm = Wrap::arg(t_norm, "t_norm")?;
        let method: Method = Wrap::arg(method, "method")?;
        let reducer = reducer(reducer_name, m, n)?;
        let outputs = outputs
            .into_iter()
            .map(|(name, domain, sets)| Output {
                name,
                domain,
                sets: sets.into_iter().map(|(s, set)| (s, set.inner)).collect(),
            })
            .collect();
        let rules: Vec<&str> = rules.iter().map(String::as_str).collect();
        let m = Mamdani::from_text(
            inputs_of(inputs),
            outputs,
            &rules,
            t_norm,
            reducer,
            method,
            points,
        )?;
        Ok(PyFlsSystem {
            inner: Arc::new(m).into(),
        })
    }

    /// The output names, in order.
    #[getter]
    fn outputs(&self) -> Vec<&str> {
        self.inner.output_names()
    }

    /// Number of rules.
    #[getter]
    fn n_rules(&self) -> usize {
        self.inner.n_rules()
    }

    /// A TSK's order: 0 if every consequent is a constant, else 1; None for Mamdani.
    #[getter]
    fn order(&self) -> Option<usize> {
        match &self.inner {
            AnySystem::Tsk(t) => Some(t.order()),
            AnySystem::Mamdani(_) => None,
        }
    }

    /// The default reducer's name.
    #[getter]
    fn reducer(&self) -> &'static str {
        self.inner.reducer().name()
    }

    /// `(m, n)` of the default reducer if it is `bmm`, else None.
    #[getter]
    fn bmm(&self) -> Option<(f64, f64)> {
        match self.inner.reducer() {
            Reducer::Bmm { m, n } => Some((m, n)),
            _ => None,
        }
    }

    /// The t-norm's name.
    #[getter]
    fn t_norm(&self) -> &'static str {
        self.inner.t_norm().name()
    }

    /// A Mamdani system's method's name (None for TSK).
    #[getter]
    fn method(&self) -> Option<&'static str> {
        self.as_mamdani().map(|m| m.method().name())
    }

    /// A Mamdani system's samples per output domain (None for TSK).
    #[getter]
    fn points(&self) -> Option<usize> {
        self.as_mamdani().map(Mamdani::points)
    }

    /// A Mamdani system's output sets: `[(output, [(set, ((c_l, c_r), height point))])]` on
    /// the samples (none for TSK).
    fn set_summaries(&self) -> Vec<(String, Vec<SetSummary>)> {
        let Some(m) = self.as_mamdani() else {
            return Vec::new();
        };
        m.outputs()
            .iter()
            .enumerate()
            .map(|(o, out)| {
                let sets = (0..out.sets.len())
                    .map(|s| (out.sets[s].0.clone(), m.set_summary(o, s)))
                    .collect();
                (out.name.clone(), sets)
            })
            .collect()
    }

    /// `(y_l, y_r, y)`, each `(n, n_outputs)`, at the rows of `x` (`(n, n_inputs)`).
    #[pyo3(signature = (x, reducer_name, m, n))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        reducer_name: Option<&Bound<'py, PyAny>>,
        m: f64,
        n: f64,
    ) -> PyResult<Triple<'py>> {
        let red = self.reducer_arg(reducer_name, m, n)?;
        let ([function, _], s) = (self.names(), &self.inner);
        evaluate_rows(py, function, x, self.sizes(), &|xs, out, stop| {
            s.evaluate_into(xs, red, out, stop)
        })
    }

    /// `y` at one point `x` (`(n_inputs,)`): shape `()` for one output, else `(n_outputs,)`.
    #[pyo3(signature = (x, reducer_name, m, n))]
    fn evaluate_one<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        reducer_name: Option<&Bound<'py, PyAny>>,
        m: f64,
        n: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let red = self.reducer_arg(reducer_name, m, n)?;
        let ([function, _], s) = (self.names(), &self.inner);
        one_point(py, function, x, self.sizes(), &|xs, out, stop| {
            s.evaluate_into(xs, red, out, stop)
        })
    }

    /// The firing intervals, `(n, n_rules, 2)`, at the rows of `x`.
    #[pyo3(signature = (x))]
    fn firing<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let [_, function] = self.names();
        let (d, r) = (self.inner.inputs().len(), self.inner.n_rules());
        let [points, shape] = rows_of(function, &x, d, 2 * r)?;
        let mut out: Vec<f64> = try_vec(
            function,
            "the firing intervals",
            &[points, r, 2],
            "float64",
            shape,
        )?;
        let xs = x.as_slice()?;
        maybe_detach(py, points * r, || self.inner.firing_all(xs, &mut out));
        array_to_py(py, &[points, r, 2], out)
    }

    /// The same system: inputs, sets, rules, t-norm and reducer (and a Mamdani system's
    /// outputs, method and samples).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyFlsSystem>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        let ins: Vec<&str> = s.inputs().iter().map(|i| i.name.as_str()).collect();
        let (outs, rules, red) = (s.output_names(), s.n_rules(), s.reducer().name());
        match &self.inner {
            AnySystem::Tsk(_) => format!(
                "TSK(inputs={ins:?}, outputs={outs:?}, rules=<{rules}>, t_norm={:?}, \
                 reducer={red:?})",
                s.t_norm().name(),
            ),
            AnySystem::Mamdani(m) => format!(
                "Mamdani(inputs={ins:?}, outputs={outs:?}, {rules} rules, method={:?}, \
                 points={}, reducer={red:?})",
                m.method().name(),
                m.points(),
            ),
        }
    }
}

/// Type-reduce firing intervals with consequents `[left, right]`: the core's
/// [`crate::fls::reduce`], its result as a dict.
#[pyfunction]
#[pyo3(signature = (lower, upper, left, right, reducer_name, m, n))]
pub fn _fls_reduce(
    lower: PyReadonlyArray1<'_, f64>,
    upper: PyReadonlyArray1<'_, f64>,
    left: PyReadonlyArray1<'_, f64>,
    right: PyReadonlyArray1<'_, f64>,
    reducer_name: &Bound<'_, PyAny>,
    m: f64,
    n: f64,
) -> PyResult<Reduced> {
    let red = reducer(reducer_name, m, n)?;
    Ok(crate::fls::reduce(
        red,
        lower.as_slice()?,
        upper.as_slice()?,
        left.as_slice()?,
        right.as_slice()?,
    )?)
}

/// The reducers', t-norms' and Mamdani methods' names.
#[pyfunction]
pub fn _fls_names() -> (Vec<&'static str>, Vec<&'static str>, Vec<&'static str>) {
    (
        crate::fls::REDUCER_NAMES.to_vec(),
        crate::fls::system::T_NORM_NAMES.to_vec(),
        crate::fls::mamdani::METHOD_NAMES.to_vec(),
    )
}

/// One input's name and its named sets.
type InputOut = (String, Vec<(String, PyFlsSet)>);

type Triple<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>);

/// The numpy side of a system's `evaluate`: `x` checked against `(n_inputs, n_outputs,
/// work a point)`, the three outputs allocated (sizes checked first), then [`run_points`].
fn evaluate_rows<'py>(
    py: Python<'py>,
    function: &str,
    x: PyReadonlyArray2<'py, f64>,
    (d, outs, rules): (usize, usize, usize),
    run: &Serial<'_>,
) -> PyResult<Triple<'py>> {
    let [points, total] = rows_of(function, &x, d, outs)?;
    let shape = [points, outs];
    let mut yl: Vec<f64> = try_vec(function, "y_l", &shape, "float64", total)?;
    let mut yr: Vec<f64> = try_vec(function, "y_r", &shape, "float64", total)?;
    let mut y: Vec<f64> = try_vec(function, "y", &shape, "float64", total)?;
    yl.resize(total, 0.0);
    yr.resize(total, 0.0);
    y.resize(total, 0.0);
    let out = Outputs {
        y_l: &mut yl,
        y_r: &mut yr,
        y: &mut y,
    };
    run_points(py, x.as_slice()?, (d, outs, rules), out, run)?;
    Ok((
        array_to_py(py, &shape, yl)?,
        array_to_py(py, &shape, yr)?,
        array_to_py(py, &shape, y)?,
    ))
}

/// `run` (a system's serial loop) over the points of `xs` into `out`, `(n_inputs, n_outputs,
/// work a point)`: without the GIL for large inputs and over the threads for larger ones
/// ([`split_points`]), Ctrl-C polled.
fn run_points(
    py: Python<'_>,
    xs: &[f64],
    (d, outs, work): (usize, usize, usize),
    out: Outputs<'_>,
    run: &Serial<'_>,
) -> PyResult<()> {
    let points = xs.len() / d.max(1);
    let result = run_sized(py, points.saturating_mul(work), |cancel| {
        let stop = || cancel.is_some_and(|c| c.is_cancelled());
        match split_points(xs, d, outs, out, work, &stop, run) {
            Err(FlsError::Interrupted) => None,
            r => Some(r),
        }
    })?;
    Ok(result?)
}

/// The numpy side of a system's `evaluate` at one point: `y` of shape `()` for one output,
/// else `(n_outputs,)`; through [`run_points`], as a Mamdani centroid over many samples can be
/// long.
fn one_point<'py>(
    py: Python<'py>,
    function: &str,
    x: PyReadonlyArray1<'py, f64>,
    (d, outs, work): (usize, usize, usize),
    run: &Serial<'_>,
) -> PyResult<Bound<'py, PyAny>> {
    let xs = x.as_slice()?;
    if xs.len() != d {
        return Err(PyValueError::new_err(format!(
            "{function}: invalid x = <array of shape ({},)>: must have one value per input ({d})",
            xs.len()
        )));
    }
    let (mut yl, mut yr, mut y) = (vec![0.0; outs], vec![0.0; outs], vec![0.0; outs]);
    let out = Outputs {
        y_l: &mut yl,
        y_r: &mut yr,
        y: &mut y,
    };
    run_points(py, xs, (d, outs, work), out, run)?;
    let shape: &[usize] = if outs == 1 { &[] } else { &[outs] };
    array_to_py(py, shape, y)
}

/// `[points, points * per_point]` of `x`, checked to have `d` columns and at most
/// [`MAX_ELEMENTS`] outputs (`per_point` a point), else the `ValueError` naming it.
fn rows_of(
    function: &str,
    x: &PyReadonlyArray2<'_, f64>,
    d: usize,
    per_point: usize,
) -> PyResult<[usize; 2]> {
    let [points, cols] = [x.shape()[0], x.shape()[1]];
    if cols != d {
        return Err(PyValueError::new_err(format!(
            "invalid X = <array of shape ({points}, {cols})>: must have one column per input ({d})"
        )));
    }
    let total = points
        .checked_mul(per_point)
        .filter(|&t| t <= MAX_ELEMENTS)
        .ok_or_else(|| PyValueError::new_err(format!("{function}: {points} points: too many")))?;
    Ok([points, total])
}

/// The system in `data` (a file's bytes) of format `format` (`"fis"`, `"t2fis"`): an
/// `fls.TSK`, or an `fls.Mamdani` for a Mamdani `.fis`.
#[pyfunction]
#[pyo3(signature = (data, format))]
pub fn _fls_read(data: &[u8], format: &Bound<'_, PyAny>) -> PyResult<MapSystem> {
    let format: Format = Wrap::arg(format, "format")?;
    Ok(match crate::fls::files::read(data, format)? {
        FileSystem::Tsk(t) => Arc::new(t).into(),
        FileSystem::Mamdani(m) => Arc::new(m).into(),
    })
}

/// A Mamdani output: its name, its domain and its sets.
type OutputOut = (String, (f64, f64), Vec<(String, PyFlsSet)>);

fn set_row(sets: &[(String, It2Set)]) -> Vec<(String, PyFlsSet)> {
    sets.iter()
        .map(|(n, s)| (n.clone(), PyFlsSet { inner: *s }))
        .collect()
}

/// A fuzzy PID's system (`system=` of `fly`, a controller's `"system"`): an `fls.TSK` or
/// `fls.Mamdani` (or the core system it wraps), as a [`SystemMap`]; errors name
/// `{prefix}system`.
pub(super) fn system_arg(v: &Bound<'_, PyAny>, prefix: &str) -> PyResult<SystemMap> {
    let inner = match v.getattr("_inner") {
        Ok(i) => i,
        Err(e) if !e.is_instance_of::<PyAttributeError>(v.py()) => return Err(e),
        Err(_) => v.clone(),
    };
    let Ok(system) = inner.cast::<PyFlsSystem>() else {
        let what = "an it2fpid.fls.TSK or fls.Mamdani of two inputs and one output";
        return Err(type_error(&format!("{prefix}system"), v, what));
    };
    SystemMap::new(system.get().inner.clone()).map_err(|e| e.prefixed(prefix).into())
}

/// A system back as an `fls.TSK` or `fls.Mamdani` (a file read, a controller setting of a
/// study's report, `FuzzyPID.__getnewargs_ex__`) by `it2fpid.fls._from_core` or
/// `_mamdani_from_core`: the system, its inputs' sets, a Mamdani system's outputs and the
/// rules as text.
impl<'py> IntoPyObject<'py> for MapSystem {
    type Target = PyAny;
    type Output = Bound<'py, PyAny>;
    type Error = PyErr;

    fn into_pyobject(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let fls = py.import("it2fpid.fls")?;
        let inputs: Vec<InputOut> = (self.inputs().iter())
            .map(|i| (i.name.clone(), set_row(&i.sets)))
            .collect();
        let rules = self.rule_texts();
        let outputs: Option<Vec<OutputOut>> = match &self {
            AnySystem::Tsk(_) => None,
            AnySystem::Mamdani(m) => Some(
                (m.outputs().iter())
                    .map(|o| (o.name.clone(), o.domain, set_row(&o.sets)))
                    .collect(),
            ),
        };
        let core = PyFlsSystem { inner: self };
        match outputs {
            None => fls.getattr("_from_core")?.call1((core, inputs, rules)),
            Some(outs) => (fls.getattr("_mamdani_from_core")?).call1((core, inputs, outs, rules)),
        }
    }
}

/// `system` (the core of an `fls.TSK` or `fls.Mamdani`) as the text of a file of format
/// `format`.
#[pyfunction]
#[pyo3(signature = (system, format))]
pub fn _fls_write(system: &Bound<'_, PyAny>, format: &Bound<'_, PyAny>) -> PyResult<String> {
    let format: Format = Wrap::arg(format, "format")?;
    Ok(match &system.cast::<PyFlsSystem>()?.get().inner {
        AnySystem::Tsk(t) => crate::fls::files::write(t, format)?,
        AnySystem::Mamdani(m) => crate::fls::files::write_mamdani(m, format)?,
    })
}
