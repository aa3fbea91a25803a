//! Bindings of the fuzzy core: the Table I closed form, the general Karnik-Mendel system and
//! the analysis functions of Section III.
//!
//! Conversion and dispatch only: every element-wise function goes through
//! [`map_elementwise`] (outputs counted and allocated before any work, Ctrl-C answered in large
//! calls), and every check of an array argument visits its distinct memory only
//! ([`Input::distinct`]).
use super::arrays::{
    array_to_py, as_f64, broadcast_shape, map_elementwise, map_with, output_len, pair_to_py,
    run_broadcast, run_sized, to_py, try_vec, Bufs, Input, Mapped, OutElem,
};
use crate::elementwise::{for_slices, Item, Outs, Src, MAX_ELEMENTS};
use crate::fuzzy::{
    closed_form,
    sets::{check_alpha, check_product},
    Firing, Fou, FuzzySystem, Partition, RuleBase,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

type Arr<'py> = Input<'py>;

/// The time of one point of the exact-KM system in units of one of the closed form (about 8
/// on a current x86-64 machine), for the split of a call over threads.
const KM_COST: usize = 8;

/// Every element of an alpha array must be a valid FOU parameter (eq. 10); returns the
/// smallest. Only the distinct memory is read: a broadcast view of 2**40 alphas is one check.
fn check_alphas(name: &'static str, a: &Arr<'_>) -> PyResult<f64> {
    let mut min = 1.0f64;
    a.for_each_distinct(|v| {
        min = min.min(check_alpha(name, v)?);
        Ok::<(), crate::fuzzy::FuzzyError>(())
    })?;
    Ok(min)
}

/// Both FOU parameters as arrays, every element checked (eq. 10).
fn alphas<'py>(alpha1: &Bound<'py, PyAny>, alpha2: &Bound<'py, PyAny>) -> PyResult<[Arr<'py>; 2]> {
    let a1 = as_f64("alpha1", alpha1)?;
    let a2 = as_f64("alpha2", alpha2)?;
    let min1 = check_alphas("alpha1", &a1)?;
    let min2 = check_alphas("alpha2", &a2)?;
    // the smallest pair bounds every broadcast pair from below (conservative if they never meet)
    check_product(min1, min2)?;
    Ok([a1, a2])
}

/// The one FOU of every point when both alphas hold a single value and add no axes to the
/// broadcast of the `ndim`-dimensional inputs (then they take no part in it).
fn one_fou(a1: &Arr<'_>, a2: &Arr<'_>, ndim: usize) -> Option<Fou> {
    let single = |a: &Arr<'_>| match a.scalar() {
        Some(v) => Some(v),
        None if a.len() == 1 && a.ndim() <= ndim => a.distinct().iter().next().copied(),
        None => None,
    };
    Some(Fou::new_unchecked(single(a1)?, single(a2)?))
}

fn inputs4<'py>(
    s1: &Bound<'py, PyAny>,
    s2: &Bound<'py, PyAny>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<[Arr<'py>; 4]> {
    let [a1, a2] = alphas(alpha1, alpha2)?;
    Ok([as_f64("s1", s1)?, as_f64("s2", s2)?, a1, a2])
}

/// `f(s1, s2, fou)` element-wise over the four broadcast inputs of the plane functions.
fn over_plane<'py, I, F>(
    py: Python<'py>,
    function: &str,
    [s1, s2, alpha1, alpha2]: [&Bound<'py, PyAny>; 4],
    f: F,
) -> PyResult<Mapped<'py, I>>
where
    I: Item,
    I::Elem: OutElem,
    F: Fn(f64, f64, Fou) -> I + Copy + Sync,
{
    let [s1, s2, a1, a2] = inputs4(s1, s2, alpha1, alpha2)?;
    if let Some(fou) = one_fou(&a1, &a2, s1.ndim().max(s2.ndim())) {
        // single alphas take no part in the broadcast: one FOU for every point
        return map_elementwise(py, function, [("s1", &s1), ("s2", &s2)], move |[x, y]| {
            f(x, y, fou)
        });
    }
    map_elementwise(
        py,
        function,
        [("s1", &s1), ("s2", &s2), ("alpha1", &a1), ("alpha2", &a2)],
        move |[x, y, p, q]| f(x, y, Fou::new_unchecked(p, q)),
    )
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/fuzzy_map.txt"))]
#[pyfunction]
#[pyo3(signature = (s1, s2, alpha1, alpha2))]
pub fn fuzzy_map<'py>(
    py: Python<'py>,
    s1: &Bound<'py, PyAny>,
    s2: &Bound<'py, PyAny>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let [s1, s2, a1, a2] = inputs4(s1, s2, alpha1, alpha2)?;
    // the hot path: one FOU, so two inputs and the product hoisted out of the loop
    let out = match one_fou(&a1, &a2, s1.ndim().max(s2.ndim())) {
        Some(fou) => {
            let a = fou.product();
            map_elementwise(py, "fuzzy_map", [("s1", &s1), ("s2", &s2)], move |[x, y]| {
                closed_form::fuzzy_map_product(x, y, a)
            })?
        }
        None => map_elementwise(
            py,
            "fuzzy_map",
            [("s1", &s1), ("s2", &s2), ("alpha1", &a1), ("alpha2", &a2)],
            |[x, y, p, q]| closed_form::fuzzy_map_product(x, y, p * q),
        )?,
    };
    to_py(py, out)
}

type One<'py> = Bound<'py, PyAny>;
type Pair<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>);

/// A `#[pyfunction] $name(s1, s2, alpha1, alpha2)`: [`over_plane`] with `$f`, its result
/// through `$out` ([`to_py`] or [`pair_to_py`]); its docstring the stub's.
macro_rules! plane_function {
    ($name:ident -> $ret:ident, $out:ident, $f:expr) => {
        #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", stringify!($name), ".txt"))]
        #[pyfunction]
        #[pyo3(signature = (s1, s2, alpha1, alpha2))]
        pub fn $name<'py>(
            py: Python<'py>,
            s1: &Bound<'py, PyAny>,
            s2: &Bound<'py, PyAny>,
            alpha1: &Bound<'py, PyAny>,
            alpha2: &Bound<'py, PyAny>,
        ) -> PyResult<$ret<'py>> {
            let inputs = [s1, s2, alpha1, alpha2];
            $out(py, over_plane(py, stringify!($name), inputs, $f)?)
        }
    };
}

plane_function!(type_reduce -> Pair, pair_to_py, closed_form::type_reduce);
plane_function!(region -> One, to_py, |x, y, fou| {
    closed_form::region(x, y, fou).map_or(0i8, |r| r as i8)
});
plane_function!(gradient -> Pair, pair_to_py, closed_form::gradient);

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/contours.txt"))]
#[pyfunction]
#[pyo3(signature = (s1, alpha1, alpha2))]
pub fn contours<'py>(
    py: Python<'py>,
    s1: &Bound<'py, PyAny>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let [a1, a2] = alphas(alpha1, alpha2)?;
    let s1 = as_f64("s1", s1)?;
    let out = match one_fou(&a1, &a2, s1.ndim()) {
        Some(fou) => map_elementwise(py, "contours", [("s1", &s1)], move |[x]| {
            closed_form::contours(x, fou)
        })?,
        None => map_elementwise(
            py,
            "contours",
            [("s1", &s1), ("alpha1", &a1), ("alpha2", &a2)],
            |[x, p, q]| closed_form::contours(x, Fou::new_unchecked(p, q)),
        )?,
    };
    pair_to_py(py, out)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/aggressiveness.txt"))]
#[pyfunction]
#[pyo3(signature = (alpha1, alpha2))]
pub fn aggressiveness<'py>(
    py: Python<'py>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let [a1, a2] = alphas(alpha1, alpha2)?;
    let out = map_elementwise(
        py,
        "aggressiveness",
        [("alpha1", &a1), ("alpha2", &a2)],
        |[p, q]| closed_form::aggressiveness(Fou::new_unchecked(p, q)),
    )?;
    to_py(py, out)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/alpha_product_for_aggressiveness.txt"))]
#[pyfunction]
#[pyo3(signature = (value))]
pub fn alpha_product_for_aggressiveness<'py>(
    py: Python<'py>,
    value: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let v = as_f64("value", value)?;
    v.for_each_distinct(|g| closed_form::alpha_product_for_aggressiveness(g).map(|_| ()))?;
    let out = map_elementwise(
        py,
        "alpha_product_for_aggressiveness",
        [("value", &v)],
        |[g]| closed_form::alpha_product_for_aggressiveness(g).unwrap_or(f64::NAN),
    )?;
    to_py(py, out)
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/karnik_mendel.txt"))]
#[pyfunction]
#[pyo3(signature = (lower, upper, consequents))]
pub fn karnik_mendel(
    py: Python<'_>,
    lower: &Bound<'_, PyAny>,
    upper: &Bound<'_, PyAny>,
    consequents: &Bound<'_, PyAny>,
) -> PyResult<(f64, f64)> {
    // From DETACH_MIN rules on, the core's validation, sort and search run without the GIL
    // (other Python threads go on); from INTERRUPT_MIN rules on every pass (the gathering of
    // the inputs, the validation, the copy and the sort, the walks over the sorted rules)
    // polls for Ctrl-C every `crate::fuzzy::KM_POLL` rules (`karnik_mendel_until`).
    let (l, u, c) = (
        as_f64("lower", lower)?,
        as_f64("upper", upper)?,
        as_f64("consequents", consequents)?,
    );
    if l.ndim() != 1 || l.shape() != u.shape() || l.shape() != c.shape() {
        return Err(PyValueError::new_err(format!(
            "lower, upper and consequents must be 1-D of one length, got shapes {:?}, {:?}, {:?}",
            l.shape(),
            u.shape(),
            c.shape()
        )));
    }
    const FUNCTION: &str = "karnik_mendel";
    let firing = |((&lower, &upper), &consequent): ((&f64, &f64), &f64)| Firing {
        lower,
        upper,
        consequent,
    };
    let n = l.len();
    if n > MAX_ELEMENTS {
        return Err(PyValueError::new_err(format!(
            "{FUNCTION}: {n} rules: too many (at most {})",
            MAX_ELEMENTS
        )));
    }
    // the rules are gathered in chunks between which Ctrl-C is looked at (millions of rules
    // take a noticeable time to gather): contiguous float64 inputs read in place, others
    // (strided, broadcast) through their views
    let mut rules: Vec<Firing> = try_vec(
        FUNCTION,
        "the rules (lower, upper, consequents)",
        &[n],
        "Firing",
        n,
    )?;
    const CHUNK: usize = crate::fuzzy::KM_POLL;
    match (l.as_slice(), u.as_slice(), c.as_slice()) {
        (Some(l), Some(u), Some(c)) => {
            for ((l, u), c) in l.chunks(CHUNK).zip(u.chunks(CHUNK)).zip(c.chunks(CHUNK)) {
                py.check_signals()?;
                rules.extend(l.iter().zip(u).zip(c).map(firing));
            }
        }
        _ => {
            let shape = numpy::ndarray::IxDyn(&[n]);
            let (dl, du, dc) = (l.distinct(), u.distinct(), c.distinct());
            let (bl, bu, bc) = (
                dl.broadcast(shape.clone()),
                du.broadcast(shape.clone()),
                dc.broadcast(shape.clone()),
            );
            let (Some(bl), Some(bu), Some(bc)) = (bl, bu, bc) else {
                return Err(PyValueError::new_err("internal: broadcast failed"));
            };
            for (k, rule) in bl
                .iter()
                .zip(bu.iter())
                .zip(bc.iter())
                .map(firing)
                .enumerate()
            {
                if k % CHUNK == 0 {
                    py.check_signals()?;
                }
                rules.push(rule);
            }
        }
    }
    let n = rules.len();
    run_sized(py, n, |cancel| {
        let interrupted = || cancel.is_some_and(|c| c.is_cancelled());
        crate::fuzzy::karnik_mendel_until(&rules, &interrupted).transpose()
    })?
    .map_err(|e| match e {
        // the parameters behind the rules, as for the gathering's MemoryError above
        crate::fuzzy::FuzzyError::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(
            format!("{FUNCTION}: {e} (lower, upper, consequents)"),
        ),
        e => e.into(),
    })
}

#[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.txt"))]
#[pyclass(name = "FuzzySystem", module = "it2fpid._core", frozen)]
pub struct PyFuzzySystem {
    inner: FuzzySystem,
}

fn cores_or_uniform(
    name: &'static str,
    cores: Option<&Bound<'_, PyAny>>,
    n: usize,
) -> PyResult<Partition> {
    match cores {
        None => Ok(Partition::uniform(name, n)?),
        Some(c) => {
            let arr = as_f64(name, c)?;
            if arr.ndim() != 1 || arr.len() != n {
                return Err(PyValueError::new_err(format!(
                    "{name} must be 1-D with {n} entries (one per set), got shape {:?}",
                    arr.shape()
                )));
            }
            Ok(Partition::new(name, arr.to_vec("FuzzySystem", name)?)?)
        }
    }
}

/// A real scalar argument (a Python or numpy number, or a 0-d array), 1 if None or absent.
fn scalar_arg(name: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(1.0);
    };
    match as_f64(name, obj)? {
        Input::Scalar(v) => Ok(v),
        a => Err(PyTypeError::new_err(format!(
            "{name} must be a real number, got an array of shape {}",
            super::arrays::tuple(a.shape())
        ))),
    }
}

#[pymethods]
impl PyFuzzySystem {
    // `alpha1` and `alpha2` are read like the element-wise functions read theirs (so that a
    // huge int is a TypeError naming it, not an OverflowError); None keeps the default 1.
    #[new]
    #[pyo3(
        signature = (rules=None, alpha1=None, alpha2=None, *, cores1=None, cores2=None),
        text_signature = "(rules=None, alpha1=1.0, alpha2=1.0, *, cores1=None, cores2=None)"
    )]
    fn new(
        rules: Option<&Bound<'_, PyAny>>,
        alpha1: Option<&Bound<'_, PyAny>>,
        alpha2: Option<&Bound<'_, PyAny>>,
        cores1: Option<&Bound<'_, PyAny>>,
        cores2: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let fou = Fou::new(scalar_arg("alpha1", alpha1)?, scalar_arg("alpha2", alpha2)?)?;
        let rules = match rules {
            None => RuleBase::table1(),
            Some(r) => {
                let arr = as_f64("rules", r)?;
                if arr.ndim() != 2 {
                    return Err(PyValueError::new_err(format!(
                        "rules must be a 2-D grid (n2, n1), rows sigma2 and columns sigma1, got shape {:?}",
                        arr.shape()
                    )));
                }
                let (n2, n1) = (arr.shape()[0], arr.shape()[1]);
                RuleBase::new(n1, n2, arr.to_vec("FuzzySystem", "rules")?)?
            }
        };
        let sets1 = cores_or_uniform("cores1", cores1, rules.n1())?;
        let sets2 = cores_or_uniform("cores2", cores2, rules.n2())?;
        let inner = FuzzySystem::new(sets1, sets2, rules, fou)?;
        Ok(PyFuzzySystem { inner })
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.alpha1.txt"))]
    #[getter]
    fn alpha1(&self) -> f64 {
        self.inner.fou().alpha1()
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.alpha2.txt"))]
    #[getter]
    fn alpha2(&self) -> f64 {
        self.inner.fou().alpha2()
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.rules.txt"))]
    #[getter]
    fn rules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner.rules();
        array_to_py(py, &[r.n2(), r.n1()], r.consequents().to_vec())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.cores1.txt"))]
    #[getter]
    fn cores1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.inner.sets1().cores();
        array_to_py(py, &[c.len()], c.to_vec())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.cores2.txt"))]
    #[getter]
    fn cores2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.inner.sets2().cores();
        array_to_py(py, &[c.len()], c.to_vec())
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.evaluate.txt"))]
    #[pyo3(signature = (s1, s2))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        s1: &Bound<'py, PyAny>,
        s2: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (s1, s2) = (as_f64("s1", s1)?, as_f64("s2", s2)?);
        let inner = &self.inner;
        // the core's many-point form (vectorised, dispatched per CPU level) on each chunk
        let out = map_with(
            py,
            "FuzzySystem.evaluate",
            [("s1", &s1), ("s2", &s2)],
            KM_COST,
            |[x, y]| inner.evaluate(x, y),
            |mut out: Outs<'_, f64>, src, len| {
                for_slices(src, len, |start, l, [x, y]| {
                    inner.evaluate_slice(x, y, out.sub(start, l).a)
                })
            },
        )?;
        to_py(py, out)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.type_reduce.txt"))]
    #[pyo3(signature = (s1, s2))]
    fn type_reduce<'py>(
        &self,
        py: Python<'py>,
        s1: &Bound<'py, PyAny>,
        s2: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (s1, s2) = (as_f64("s1", s1)?, as_f64("s2", s2)?);
        let inner = &self.inner;
        let out = map_with(
            py,
            "FuzzySystem.type_reduce",
            [("s1", &s1), ("s2", &s2)],
            KM_COST,
            |[x, y]| inner.type_reduce(x, y),
            |mut out: Outs<'_, f64>, src, len| {
                for_slices(src, len, |start, l, [x, y]| {
                    let o = out.sub(start, l);
                    inner.type_reduce_slice(x, y, o.a, o.b)
                })
            },
        )?;
        pair_to_py(py, out)
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.firing.txt"))]
    #[pyo3(signature = (s1, s2))]
    fn firing<'py>(
        &self,
        py: Python<'py>,
        s1: &Bound<'py, PyAny>,
        s2: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        const FUNCTION: &str = "FuzzySystem.firing";
        let (s1, s2) = (as_f64("s1", s1)?, as_f64("s2", s2)?);
        let shapes = [("s1", s1.shape()), ("s2", s2.shape())];
        let shape = broadcast_shape(&shapes)?;
        let (n1, n2) = (self.inner.rules().n1(), self.inner.rules().n2());
        let m = n1 * n2;
        let mut full = shape.clone();
        full.extend([n2, n1]);
        let total = output_len(FUNCTION, &shapes, &full)?;
        // m >= 1 (a partition has sets), so the points are at most the output elements
        let points = total.checked_div(m).unwrap_or(0);
        let mut bufs = Bufs::<f64>::new(py, FUNCTION, "lower and upper", 2, &full, total)?;
        let inner = &self.inner;
        bufs.fill(|out| {
            run_broadcast(
                py,
                [&s1, &s2],
                &shape,
                points,
                m,
                m,
                out,
                &|out: Outs<'_, f64>, [x, y]: [Src<'_>; 2], len| {
                    let mut buf = vec![(0.0, 0.0); m];
                    let lanes = out.a.chunks_exact_mut(m).zip(out.b.chunks_exact_mut(m));
                    for (i, (lower, upper)) in lanes.take(len).enumerate() {
                        inner.firing_intervals_into(x.at(i), y.at(i), &mut buf);
                        for ((l, u), f) in lower.iter_mut().zip(upper.iter_mut()).zip(&buf) {
                            (*l, *u) = *f;
                        }
                    }
                },
            )
        })??;
        let (lower, upper) = bufs.into_py()?;
        let upper = upper.ok_or_else(|| PyValueError::new_err("internal: one output of two"))?;
        Ok((lower, upper))
    }

    #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/FuzzySystem.__getnewargs_ex__.txt"))]
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, pyo3::types::PyTuple>,
        Bound<'py, pyo3::types::PyDict>,
    )> {
        let args = (self.rules(py)?, self.alpha1(), self.alpha2()).into_pyobject(py)?;
        let cores = [("cores1", self.cores1(py)?), ("cores2", self.cores2(py)?)];
        Ok((args, pyo3::types::IntoPyDict::into_py_dict(cores, py)?))
    }

    /// The grid's size, the alphas and the cores.
    fn __repr__(&self) -> String {
        self.inner.to_string()
    }
}
