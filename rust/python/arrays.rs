//! numpy conversion and ufunc-style broadcasting shared by every binding.
//!
//! Inputs are converted without Python attribute lookups on the way: Python floats, ints and
//! bools (and numpy float64 scalars, a float subclass) are read directly, a float64 ndarray is
//! copied if small and borrowed if not, and anything else goes through one call of a cached
//! `numpy.asarray` (to learn its dtype) and a cast of real dtypes to float64 in numpy's C code.
//! When every input of an element-wise function is a scalar, the kernel runs once and the
//! result is a numpy scalar, as a ufunc gives. No `unsafe`: the crate forbids it.
use numpy::ndarray::{aview0, ArrayD, ArrayViewD, Dimension, IxDyn, ShapeError};
use numpy::{
    dtype, AllowTypeChange, Element, IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn,
    PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods, ToPyArray,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyFloat, PyInt};

/// Below this many elements the GIL is kept: releasing it costs more than it saves.
const DETACH_MIN: usize = 4096;

/// Arrays up to this many elements are copied, in and out: cheaper than numpy's borrow registry
/// on the way in and than a Rust-owned buffer object on the way out.
const COPY_MAX: usize = 1024;

fn short_repr(obj: &Bound<'_, PyAny>) -> String {
    let r = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unrepresentable>".into());
    if r.chars().count() > 80 {
        format!("{}...", r.chars().take(77).collect::<String>())
    } else {
        r
    }
}

/// The shape of a scalar. An empty slice into real memory: the usual dangling one turns `==` of
/// two shapes into a masked load from an unmapped page, a microcode assist of ~70 ns on x86.
static NO_AXES: [usize; 1] = [0];

/// One converted input: a real scalar, or float64 values with at least one axis: a C-order
/// copy when small, else a read-only borrow of the caller's array (or of a cast of it).
pub enum Input<'py> {
    Scalar(f64),
    Copy { values: Vec<f64>, shape: IxDyn },
    Array(PyReadonlyArrayDyn<'py, f64>),
}

impl Input<'_> {
    /// The value of a scalar input, `None` for an array.
    #[inline]
    pub fn scalar(&self) -> Option<f64> {
        match self {
            Input::Scalar(v) => Some(*v),
            Input::Copy { .. } | Input::Array(_) => None,
        }
    }

    pub fn shape(&self) -> &[usize] {
        match self {
            Input::Scalar(_) => &NO_AXES[..0],
            Input::Copy { shape, .. } => shape.slice(),
            Input::Array(a) => a.shape(),
        }
    }

    pub fn ndim(&self) -> usize {
        self.shape().len()
    }

    pub fn len(&self) -> usize {
        match self {
            Input::Scalar(_) => 1,
            Input::Copy { values, .. } => values.len(),
            Input::Array(a) => a.len(),
        }
    }

    /// All the values in C order as one slice, when they are laid out so.
    pub fn as_slice(&self) -> Option<&[f64]> {
        match self {
            Input::Scalar(v) => Some(std::slice::from_ref(v)),
            Input::Copy { values, .. } => Some(values),
            Input::Array(a) if a.is_c_contiguous() => a.as_slice().ok(),
            Input::Array(_) => None,
        }
    }

    /// All the values, in C order.
    pub fn values(&self) -> Values<'_> {
        match self.as_slice() {
            Some(s) => Values::Slice(s.iter()),
            None => Values::Strided(self.as_array().into_iter()),
        }
    }

    /// The values as an array view (0-d for a scalar).
    pub fn as_array(&self) -> ArrayViewD<'_, f64> {
        match self {
            Input::Scalar(v) => aview0(v).into_dyn(),
            // cannot fail: the copy was made with this shape
            Input::Copy { values, shape } => ArrayViewD::from_shape(shape.clone(), values)
                .unwrap_or_else(|_| aview0(&f64::NAN).into_dyn()),
            Input::Array(a) => a.as_array(),
        }
    }
}

/// Iterator over the values of an [`Input`].
pub enum Values<'a> {
    Slice(std::slice::Iter<'a, f64>),
    Strided(numpy::ndarray::iter::Iter<'a, f64, IxDyn>),
}

impl<'a> Iterator for Values<'a> {
    type Item = &'a f64;

    #[inline]
    fn next(&mut self) -> Option<&'a f64> {
        match self {
            Values::Slice(it) => it.next(),
            Values::Strided(it) => it.next(),
        }
    }
}

fn not_real(name: &str, obj: &Bound<'_, PyAny>, why: &str) -> String {
    format!("{name} must be real numbers, got {}{why}", short_repr(obj))
}

/// numpy's own complaint about `obj`, restated with the parameter's name and value: a
/// `TypeError` stays a `TypeError` and a `ValueError` (e.g. a ragged list) a `ValueError`, with
/// the original as `__cause__`. Anything else (KeyboardInterrupt, MemoryError, an error of the
/// object's own making in `__array__`, ...) is not about the value and propagates unchanged.
fn restate(name: &str, obj: &Bound<'_, PyAny>, e: PyErr) -> PyErr {
    let py = obj.py();
    let why = format!(" ({e})");
    let new = if e.is_instance_of::<PyTypeError>(py) {
        PyTypeError::new_err(not_real(name, obj, &why))
    } else if e.is_instance_of::<PyValueError>(py) {
        PyValueError::new_err(not_real(name, obj, &why))
    } else {
        return e;
    };
    new.set_cause(py, Some(e));
    new
}

/// Any real array-like (scalar, list, ndarray of bool/int/uint/float) as an [`Input`]: a scalar
/// for Python numbers, numpy scalars and 0-d arrays, else a read-only float64 array. A non-real
/// dtype (strings, objects, complex, ...) or an object numpy cannot read as an array is a
/// `TypeError` naming `name` and showing the value. The caller's object is never modified.
#[inline(always)]
pub fn as_f64<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Input<'py>> {
    // float and its subclasses (numpy.float64 is one): the stored double, as numpy reads it
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(Input::Scalar(f.value()));
    }
    // int and bool; beyond int64 numpy decides (uint64 or object), as for a list of them
    if let Ok(i) = obj.cast::<PyInt>() {
        if let Ok(v) = i.extract::<i64>() {
            return Ok(Input::Scalar(v as f64));
        }
    }
    not_a_python_number(name, obj)
}

/// [`as_f64`] for anything but a Python float or int.
#[inline(never)]
fn not_a_python_number<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Input<'py>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return from_f64_array(name, obj, a);
    }
    // anything else: its dtype as numpy discovers it, then a cast of real kinds to float64
    let py = obj.py();
    let arr = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => {
            static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
            let any = ASARRAY
                .import(py, "numpy", "asarray")?
                .call1((obj,))
                .map_err(|e| restate(name, obj, e))?;
            any.cast_into::<PyUntypedArray>()
                .map_err(|e| PyTypeError::new_err(not_real(name, obj, &format!(" ({e})"))))?
        }
    };
    let dt = arr.dtype();
    if !matches!(dt.kind(), b'b' | b'i' | b'u' | b'f') {
        let why = format!(" of dtype {dt}");
        return Err(PyTypeError::new_err(not_real(name, obj, &why)));
    }
    if let Ok(a) = arr.cast::<PyArrayDyn<f64>>() {
        return from_f64_array(name, obj, a);
    }
    // arr.astype(float64) in C: PyArray_FromAny with a forced cast, a new aligned array
    let like = arr
        .extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>()
        .map_err(|e| restate(name, obj, e))?;
    from_f64_array(name, obj, &like)
}

/// A float64 ndarray as an [`Input`]: a scalar if 0-d, a copy if small, else a read-only borrow
/// (of an aligned copy if it is not aligned).
fn from_f64_array<'py>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    a: &Bound<'py, PyArrayDyn<f64>>,
) -> PyResult<Input<'py>> {
    if !a.is_aligned() {
        return from_f64_array(name, obj, &a.cast_array::<f64>(false)?);
    }
    let shape = a.shape();
    if shape.iter().product::<usize>() <= COPY_MAX {
        let values = match a.is_c_contiguous() {
            true => a.to_vec().ok(),
            false => None,
        }
        .unwrap_or_else(|| a.to_owned_array().iter().copied().collect());
        if shape.is_empty() {
            return Ok(Input::Scalar(values.first().copied().unwrap_or(f64::NAN)));
        }
        let shape = IxDyn(shape);
        return Ok(Input::Copy { values, shape });
    }
    a.try_readonly()
        .map(Input::Array)
        .map_err(|e| PyValueError::new_err(not_real(name, obj, &format!(" ({e})"))))
}

/// numpy's broadcasting rule over named shapes.
pub fn broadcast_shape(shapes: &[(&str, &[usize])]) -> PyResult<Vec<usize>> {
    let nd = shapes.iter().map(|s| s.1.len()).max().unwrap_or(0);
    let mut out = vec![1usize; nd];
    for (_, s) in shapes {
        for (i, &d) in s.iter().rev().enumerate() {
            let o = &mut out[nd - 1 - i];
            if *o == 1 {
                *o = d;
            } else if d != 1 && d != *o {
                let all: Vec<String> = shapes.iter().map(|(n, s)| format!("{n} {s:?}")).collect();
                return Err(PyValueError::new_err(format!(
                    "shapes do not broadcast together: {}",
                    all.join(", ")
                )));
            }
        }
    }
    Ok(out)
}

/// Run `work` without the GIL when the job is large enough to be worth it.
pub fn maybe_detach<T: Send>(py: Python<'_>, n: usize, work: impl FnOnce() -> T + Send) -> T {
    if n >= DETACH_MIN {
        py.detach(work)
    } else {
        work()
    }
}

/// One input of an element-wise kernel, after broadcasting.
#[derive(Clone, Copy)]
pub enum Src<'a> {
    Scalar(f64),
    Slice(&'a [f64]),
}

impl Src<'_> {
    #[inline(always)]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Src::Scalar(c) => *c,
            Src::Slice(s) => s[i],
        }
    }
}

/// The inputs as `Src`s when no real broadcasting is needed (each input is one element or
/// already the full size `n` in C order); `None` otherwise.
#[inline]
pub fn direct<'a, const N: usize>(inputs: [&'a Input<'_>; N], n: usize) -> Option<[Src<'a>; N]> {
    let mut out = [Src::Scalar(0.0); N];
    for (o, a) in out.iter_mut().zip(inputs) {
        let s = a.as_slice()?;
        *o = match s.len() {
            1 => Src::Scalar(s[0]),
            // same count + broadcastable means same shape up to leading 1s: same element order
            len if len == n => Src::Slice(s),
            _ => return None,
        };
    }
    Some(out)
}

/// `f` over `n` points of [`direct`] inputs.
fn run_direct<const N: usize, O, F>(src: [Src<'_>; N], n: usize, f: &F) -> Vec<O>
where
    F: Fn([f64; N]) -> O,
{
    // every input a full slice: cut to `n` first, the loop has neither dispatch nor bounds
    // checks (about twice as fast for a kernel of a few ns)
    let mut slices: [&[f64]; N] = [&[]; N];
    let all = src.iter().zip(slices.iter_mut()).all(|(s, o)| match s {
        Src::Slice(v) if v.len() >= n => {
            *o = &v[..n];
            true
        }
        _ => false,
    });
    if all {
        (0..n).map(|i| f(slices.map(|s| s[i]))).collect()
    } else {
        (0..n).map(|i| f(src.map(|s| s.at(i)))).collect()
    }
}

/// The values of `inputs` when every one is a scalar.
fn all_scalars<const N: usize>(inputs: &[(&str, &Input<'_>); N]) -> Option<[f64; N]> {
    let mut x = [0.0; N];
    for (xi, (_, a)) in x.iter_mut().zip(inputs) {
        *xi = a.scalar()?;
    }
    Some(x)
}

/// Apply `f` element-wise over broadcast inputs, in C order. Returns the shape and the values.
/// All-scalar inputs call `f` once and give shape `()`.
pub fn map_elementwise<const N: usize, O, F>(
    py: Python<'_>,
    inputs: [(&str, &Input<'_>); N],
    f: F,
) -> PyResult<(Vec<usize>, Vec<O>)>
where
    O: Copy + Default + Send,
    F: Fn([f64; N]) -> O + Sync,
{
    if let Some(x) = all_scalars(&inputs) {
        return Ok((Vec::new(), vec![f(x)]));
    }
    let shapes: [(&str, &[usize]); N] = inputs.map(|(n, a)| (n, a.shape()));
    let shape = broadcast_shape(&shapes)?;
    let n: usize = shape.iter().product();
    if let Some(src) = direct(inputs.map(|(_, a)| a), n) {
        return Ok((shape, maybe_detach(py, n, || run_direct(src, n, &f))));
    }
    let views: [ArrayViewD<'_, f64>; N] = inputs.map(|(_, a)| a.as_array());
    let mut broadcast = Vec::with_capacity(N);
    for v in &views {
        // cannot fail: broadcast_shape accepted these shapes
        let b = v
            .broadcast(IxDyn(&shape))
            .ok_or_else(|| PyValueError::new_err("internal: broadcast failed"))?;
        broadcast.push(b);
    }
    let out = maybe_detach(py, n, || {
        let mut out = vec![O::default(); n];
        let mut iters: Vec<_> = broadcast.iter().map(|b| b.iter()).collect();
        for o in out.iter_mut() {
            let mut x = [0.0; N];
            for (xi, it) in x.iter_mut().zip(iters.iter_mut()) {
                *xi = it.next().copied().unwrap_or(f64::NAN);
            }
            *o = f(x);
        }
        out
    });
    Ok((shape, out))
}

/// A float64 result: an ndarray of `shape`, or a numpy scalar for shape `()`, like a ufunc.
pub fn to_py<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    scalar_or_array(py, shape, values)
}

/// Same as [`to_py`] for any plain numpy element type (f64, i8, ...).
pub fn scalar_or_array<'py, T>(
    py: Python<'py>,
    shape: Vec<usize>,
    values: Vec<T>,
) -> PyResult<Bound<'py, PyAny>>
where
    T: Element + Copy + IntoPyObject<'py>,
{
    match (shape.len(), &values[..]) {
        (0, &[v]) => numpy_scalar(py, v),
        (0, _) => Err(PyValueError::new_err("internal: a scalar of many values")),
        (_, v) if v.len() <= COPY_MAX => small_array(py, &shape, v),
        _ => Ok(ArrayD::from_shape_vec(IxDyn(&shape), values)
            .map_err(internal)?
            .into_pyarray(py)
            .into_any()),
    }
}

fn internal(e: ShapeError) -> PyErr {
    PyValueError::new_err(format!("internal: {e}"))
}

/// A numpy-owned copy of `values`: for a few values, cheaper than handing over a Vec.
fn small_array<'py, T: Element + Copy>(
    py: Python<'py>,
    shape: &[usize],
    values: &[T],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(if shape.len() == 1 {
        values.to_pyarray(py).into_any()
    } else {
        ArrayViewD::from_shape(IxDyn(shape), values)
            .map_err(internal)?
            .to_pyarray(py)
            .into_any()
    })
}

/// The numpy scalar (`numpy.float64`, `numpy.int8`, ...) of `v`, as `a[()]` of a 0-d array
/// would give: the dtype's scalar type called on `v` (no array in between).
fn numpy_scalar<'py, T>(py: Python<'py>, v: T) -> PyResult<Bound<'py, PyAny>>
where
    T: Element + IntoPyObject<'py>,
{
    dtype::<T>(py).typeobj().call1((v,))
}

/// Pairs of results up to this many are split on the stack.
const STACK_MAX: usize = 64;

/// Split a vector of pairs into two results of the same shape.
pub fn pair_to_py<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
    values: Vec<(f64, f64)>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = values.len();
    if let (0, &[(a, b)]) = (shape.len(), &values[..]) {
        return Ok((numpy_scalar(py, a)?, numpy_scalar(py, b)?));
    }
    if n <= STACK_MAX {
        // each half through a buffer on the stack, copied out
        let mut buf = [0.0; STACK_MAX];
        let half = |buf: &mut [f64; STACK_MAX], pick: fn(&(f64, f64)) -> f64| {
            for (b, p) in buf.iter_mut().zip(&values) {
                *b = pick(p);
            }
            small_array(py, &shape, &buf[..n])
        };
        return Ok((half(&mut buf, |p| p.0)?, half(&mut buf, |p| p.1)?));
    }
    let (a, b): (Vec<f64>, Vec<f64>) = values.into_iter().unzip();
    Ok((to_py(py, shape.clone(), a)?, to_py(py, shape, b)?))
}
