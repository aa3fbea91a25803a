//! Bindings of the general IT2 toolkit ([`crate::fls`]), private to `it2fpid._core`
//! (`_FlsSet`, `_FlsTsk`, `_fls_reduce`, `_fls_read`, `_fls_write`): `python/it2fpid/fls.py`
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
    FlsError, Input, It2Set, Mamdani, Method, Mf, Output, Reduced, Reducer, Shape, TNorm, Tsk,
};

/// A set's MF as `(kind, parameters, height)`, the arguments of the constructors below.
type MfSpec = (&'static str, Vec<f64>, f64);

fn mf_spec(m: &Mf) -> MfSpec {
    let (kind, params) = m.shape().params();
    (kind, params, m.height())
}

/// The reducer named `name` (`bmm` with its weights), or `default` for `None`.
fn reducer_or(
    default: Reducer,
    name: Option<&Bound<'_, PyAny>>,
    m: f64,
    n: f64,
) -> PyResult<Reducer> {
    name.map_or(Ok(default), |r| reducer(r, m, n))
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

/// An IT2 TSK system (private: built by `it2fpid.fls.TSK`).
#[pyclass(name = "_FlsTsk", module = "it2fpid._core", frozen)]
pub struct PyFlsTsk {
    inner: Tsk,
}

type InputSpec<'py> = (String, Vec<(String, PyRef<'py, PyFlsSet>)>);

#[pymethods]
impl PyFlsTsk {
    #[new]
    #[pyo3(signature = (inputs, rules, t_norm, reducer_name, m, n))]
    fn new(
        inputs: Vec<InputSpec<'_>>,
        rules: Vec<String>,
        t_norm: &Bound<'_, PyAny>,
        reducer_name: &Bound<'_, PyAny>,
        m: f64,
        n: f64,
    ) -> PyResult<Self> {
        let t_norm: TNorm = Wrap::arg(t_norm, "t_norm")?;
        let reducer = reducer(reducer_name, m, n)?;
        let inputs = inputs
            .into_iter()
            .map(|(name, sets)| Input {
                name,
                sets: sets.into_iter().map(|(s, set)| (s, set.inner)).collect(),
            })
            .collect();
        let rules: Vec<&str> = rules.iter().map(String::as_str).collect();
        Ok(PyFlsTsk {
            inner: Tsk::from_text(inputs, &rules, t_norm, reducer)?,
        })
    }

    /// The output names, in order.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.inner.outputs().to_vec()
    }

    /// Number of rules.
    #[getter]
    fn n_rules(&self) -> usize {
        self.inner.rules().len()
    }

    /// 0 if every consequent is a constant, else 1.
    #[getter]
    fn order(&self) -> usize {
        self.inner.order()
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
        t_norm_name(self.inner.t_norm())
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
        let red = reducer_or(self.inner.reducer(), reducer_name, m, n)?;
        let t = &self.inner;
        let size = (t.inputs().len(), t.outputs().len(), t.rules().len());
        evaluate_rows(py, "TSK.evaluate", x, size, &|xs, out, stop| {
            t.evaluate_into(xs, red, out, stop)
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
        let red = reducer_or(self.inner.reducer(), reducer_name, m, n)?;
        let t = &self.inner;
        let size = (t.inputs().len(), t.outputs().len(), t.rules().len());
        one_point(py, "TSK.evaluate", x, size, &|xs, out, stop| {
            t.evaluate_into(xs, red, out, stop)
        })
    }

    /// The firing intervals, `(n, n_rules, 2)`, at the rows of `x`.
    #[pyo3(signature = (x))]
    fn firing<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.inner;
        let size = (t.inputs().len(), t.rules().len());
        let mut ws = t.workspace();
        firing_rows(py, "TSK.firing", x, size, move |p, buf| {
            t.firing_into(p, &mut ws, buf)
        })
    }

    /// The same system: inputs, sets, rules, t-norm and reducer.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyFlsTsk>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self
            .inner
            .inputs()
            .iter()
            .map(|i| i.name.as_str())
            .collect();
        format!(
            "TSK(inputs={names:?}, outputs={:?}, rules=<{}>, t_norm={:?}, reducer={:?})",
            self.inner.outputs(),
            self.inner.rules().len(),
            match self.inner.t_norm() {
                TNorm::Product => "product",
                TNorm::Min => "min",
            },
            self.inner.reducer().name()
        )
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
    let [points, cols] = [x.shape()[0], x.shape()[1]];
    if cols != d {
        return Err(PyValueError::new_err(format!(
            "invalid X = <array of shape ({points}, {cols})>: must have one column per input ({d})"
        )));
    }
    let total = points
        .checked_mul(outs)
        .filter(|&t| t <= MAX_ELEMENTS)
        .ok_or_else(|| PyValueError::new_err(format!("{function}: {points} points: too many")))?;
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

/// The numpy side of a system's `firing`: `(n, n_rules, 2)`, `fire` giving the `n_rules`
/// intervals `(lower, upper)` of each row of `x` in turn.
fn firing_rows<'py>(
    py: Python<'py>,
    function: &str,
    x: PyReadonlyArray2<'py, f64>,
    (d, r): (usize, usize),
    mut fire: impl FnMut(&[f64], &mut [(f64, f64)]) + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let [points, cols] = [x.shape()[0], x.shape()[1]];
    if cols != d {
        return Err(PyValueError::new_err(format!(
            "invalid X = <array of shape ({points}, {cols})>: must have one column per input ({d})"
        )));
    }
    let total = points
        .checked_mul(2 * r)
        .filter(|&t| t <= MAX_ELEMENTS)
        .ok_or_else(|| PyValueError::new_err(format!("{function}: {points} points: too many")))?;
    let shape = [points, r, 2];
    let mut out: Vec<f64> = try_vec(function, "the firing intervals", &shape, "float64", total)?;
    let xs = x.as_slice()?;
    maybe_detach(py, points * r, || {
        let mut buf = vec![(0.0, 0.0); r];
        for p in xs.chunks_exact(d) {
            fire(p, &mut buf);
            out.extend(buf.iter().flat_map(|&(l, u)| [l, u]));
        }
    });
    array_to_py(py, &shape, out)
}

/// An IT2 Mamdani system (private: built by `it2fpid.fls.Mamdani`).
#[pyclass(name = "_FlsMamdani", module = "it2fpid._core", frozen)]
pub struct PyFlsMamdani {
    /// Shared with the fuzzy PIDs that fly it (its samples can be large).
    inner: Arc<Mamdani>,
}

/// A set's name, its centroid interval and its height point.
type SetSummary = (String, ((f64, f64), f64));

type OutputSpec<'py> = (String, (f64, f64), Vec<(String, PyRef<'py, PyFlsSet>)>);

#[pymethods]
impl PyFlsMamdani {
    #[new]
    #[pyo3(signature = (inputs, outputs, rules, t_norm, reducer_name, m, n, method, points))]
    #[allow(clippy::too_many_arguments)]
    fn new(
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
        let inputs = inputs
            .into_iter()
            .map(|(name, sets)| Input {
                name,
                sets: sets.into_iter().map(|(s, set)| (s, set.inner)).collect(),
            })
            .collect();
        let outputs = outputs
            .into_iter()
            .map(|(name, domain, sets)| Output {
                name,
                domain,
                sets: sets.into_iter().map(|(s, set)| (s, set.inner)).collect(),
            })
            .collect();
        let rules: Vec<&str> = rules.iter().map(String::as_str).collect();
        Ok(PyFlsMamdani {
            inner: Arc::new(Mamdani::from_text(
                inputs, outputs, &rules, t_norm, reducer, method, points,
            )?),
        })
    }

    /// The output names, in order.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.inner
            .outputs()
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    /// Number of rules.
    #[getter]
    fn n_rules(&self) -> usize {
        self.inner.rules().len()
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

    /// The method's name.
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method().name()
    }

    /// The t-norm's name.
    #[getter]
    fn t_norm(&self) -> &'static str {
        t_norm_name(self.inner.t_norm())
    }

    /// Samples per output domain.
    #[getter]
    fn points(&self) -> usize {
        self.inner.points()
    }

    /// Each output's sets: `{output: {set: ((c_l, c_r), height point)}}` on the samples.
    fn set_summaries(&self) -> Vec<(String, Vec<SetSummary>)> {
        let m = &self.inner;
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
        let red = reducer_or(self.inner.reducer(), reducer_name, m, n)?;
        let t = &self.inner;
        let size = (t.inputs().len(), t.outputs().len(), t.work_per_point());
        evaluate_rows(py, "Mamdani.evaluate", x, size, &|xs, out, stop| {
            t.evaluate_into(xs, red, out, stop)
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
        let red = reducer_or(self.inner.reducer(), reducer_name, m, n)?;
        let t = &self.inner;
        let size = (t.inputs().len(), t.outputs().len(), t.work_per_point());
        one_point(py, "Mamdani.evaluate", x, size, &|xs, out, stop| {
            t.evaluate_into(xs, red, out, stop)
        })
    }

    /// The firing intervals, `(n, n_rules, 2)`, at the rows of `x`.
    #[pyo3(signature = (x))]
    fn firing<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.inner;
        let size = (t.inputs().len(), t.rules().len());
        let mut ws = t.workspace();
        firing_rows(py, "Mamdani.firing", x, size, move |p, buf| {
            t.firing_into(p, &mut ws, buf)
        })
    }

    /// The same system.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyFlsMamdani>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        let ins: Vec<&str> = m.inputs().iter().map(|i| i.name.as_str()).collect();
        let outs: Vec<&str> = m.outputs().iter().map(|o| o.name.as_str()).collect();
        format!(
            "Mamdani(inputs={ins:?}, outputs={outs:?}, {} rules, method={:?}, points={}, \
             reducer={:?})",
            m.rules().len(),
            m.method().name(),
            m.points(),
            m.reducer().name()
        )
    }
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

/// What `it2fpid.fls._from_core` wraps into an `fls.TSK`: the system, its inputs' sets and
/// its rules as text.
fn parts(tsk: Tsk) -> (PyFlsTsk, Vec<InputOut>, Vec<String>) {
    let inputs = tsk
        .inputs()
        .iter()
        .map(|i| {
            let sets = i
                .sets
                .iter()
                .map(|(n, s)| (n.clone(), PyFlsSet { inner: *s }))
                .collect();
            (i.name.clone(), sets)
        })
        .collect();
    let rules = tsk.rule_texts();
    (PyFlsTsk { inner: tsk }, inputs, rules)
}

fn t_norm_name(t: TNorm) -> &'static str {
    match t {
        TNorm::Product => "product",
        TNorm::Min => "min",
    }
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
    let name = format!("{prefix}system");
    let inner = match v.getattr("_inner") {
        Ok(i) => i,
        Err(e) if !e.is_instance_of::<PyAttributeError>(v.py()) => return Err(e),
        Err(_) => v.clone(),
    };
    let system: MapSystem = if let Ok(t) = inner.cast::<PyFlsTsk>() {
        Arc::new(t.get().inner.clone()).into()
    } else if let Ok(m) = inner.cast::<PyFlsMamdani>() {
        Arc::clone(&m.get().inner).into()
    } else {
        return Err(type_error(
            &name,
            v,
            "an it2fpid.fls.TSK or fls.Mamdani of two inputs and one output",
        ));
    };
    SystemMap::new(system).map_err(|e| e.prefixed(prefix).into())
}

/// A fuzzy PID's system back as an `fls.TSK` or `fls.Mamdani` (a controller setting of a
/// study's report, `FuzzyPID.__getnewargs_ex__`).
impl<'py> IntoPyObject<'py> for MapSystem {
    type Target = PyAny;
    type Output = Bound<'py, PyAny>;
    type Error = PyErr;

    fn into_pyobject(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let fls = py.import("it2fpid.fls")?;
        match &self {
            MapSystem::Tsk(t) => fls.getattr("_from_core")?.call1(parts(Tsk::clone(t))),
            MapSystem::Mamdani(m) => {
                let inputs: Vec<InputOut> = m
                    .inputs()
                    .iter()
                    .map(|i| (i.name.clone(), set_row(&i.sets)))
                    .collect();
                let outputs: Vec<OutputOut> = m
                    .outputs()
                    .iter()
                    .map(|o| (o.name.clone(), o.domain, set_row(&o.sets)))
                    .collect();
                let rules = m.rule_texts();
                let core = PyFlsMamdani {
                    inner: Arc::clone(m),
                };
                fls.getattr("_mamdani_from_core")?
                    .call1((core, inputs, outputs, rules))
            }
        }
    }
}

/// `system` (the core of an `fls.TSK` or `fls.Mamdani`) as the text of a file of format
/// `format`.
#[pyfunction]
#[pyo3(signature = (system, format))]
pub fn _fls_write(system: &Bound<'_, PyAny>, format: &Bound<'_, PyAny>) -> PyResult<String> {
    let format: Format = Wrap::arg(format, "format")?;
    if let Ok(m) = system.cast::<PyFlsMamdani>() {
        return Ok(crate::fls::files::write_mamdani(&m.get().inner, format)?);
    }
    let tsk = system.cast::<PyFlsTsk>()?;
    Ok(crate::fls::files::write(&tsk.get().inner, format)?)
}
