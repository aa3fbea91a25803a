//! numpy conversion and ufunc-style broadcasting shared by every binding.
//!
//! Inputs are converted without Python attribute lookups on the way: Python floats, ints and
//! bools (and numpy float64 scalars, a float subclass) are read directly, a float64 ndarray is
//! copied if small and borrowed if not, and anything else goes through one call of a cached
//! `numpy.asarray` (to learn its dtype) and a cast of real dtypes to float64 in numpy's C code.
//! When every input of an element-wise function is a scalar, the kernel runs once and the
//! result is a numpy scalar, as a ufunc gives. No `unsafe`: the crate forbids it.
//!
//! Hostile sizes and times:
//!
//! * **The output bound.** Every output is counted before anything is allocated or computed,
//!   the way numpy and ndarray count it: the product of its non-zero axis lengths (so an empty
//!   array of absurd shape is refused too). That count must be at most [`MAX_ELEMENTS`] =
//!   `isize::MAX / 8` (2**60 - 1 on 64-bit), so that each float64 output fits in `isize::MAX`
//!   bytes, the largest object Rust and numpy can allocate. A larger count, or one whose
//!   product overflows, is a `ValueError` naming the function, the inputs and their shapes (as
//!   numpy's "array is too big"). Within the bound, an output that cannot be allocated
//!   (`numpy.empty`, or `try_reserve_exact` of a vector, fails) is a `MemoryError` naming the
//!   function, the shape and the size (as numpy's "Unable to allocate ..."). Both are raised
//!   before any work.
//! * **Validation is O(distinct memory).** [`Input::distinct`] collapses the zero-stride axes of
//!   an input to length 1 (exact: those elements are one and the same), so checking a broadcast
//!   view of 2**40 alphas reads one value. A zero-stride view of another dtype is collapsed
//!   before numpy casts it to float64, so the cast is O(distinct memory) too.
//! * **Ctrl-C.** A call of at least [`INTERRUPT_MIN`] output elements runs without the GIL
//!   through [`interruptible`], in chunks of [`CHUNK`] elements with a look at the cancel flag
//!   between chunks; an interrupted call drops its partial output and raises the signal
//!   handler's exception (KeyboardInterrupt). Smaller calls keep the direct path (the GIL is
//!   released from [`DETACH_MIN`] elements on).
//!
//! Speed:
//!
//! * **Outputs in place.** An output of more than [`COPY_MAX`] elements is a `numpy.empty`
//!   array written in place ([`Bufs`]): numpy asks the kernel for huge pages for it, which
//!   saves most of the cost of the first touch of fresh memory (4 KiB page faults alone can
//!   cost as much as the whole `np.add` of 1e7 points).
//! * **The engine is the core's.** Broadcasting, chunks, CPU dispatch and the split over the
//!   worker threads (the serial bits) are [`crate::elementwise`]'s; this module hands it the
//!   inputs as constants, slices or broadcast views ([`run_broadcast`]) and the outputs.
use std::collections::TryReserveError;

use numpy::ndarray::iter::AxisIter;
use numpy::ndarray::{
    aview0, ArrayD, ArrayView1, ArrayViewD, Axis, Dimension, Ix1, IxDyn, ShapeError,
};
use numpy::{
    dtype, AllowTypeChange, Element, IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn,
    PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods, ToPyArray,
};
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyFloat, PyInt, PySlice, PyTuple};

use std::ops::Range;

use super::interrupt::interruptible;
use crate::elementwise::{
    self, Gather, Item, Operand, Outs, Plan, Split, Src, Strided, TooBig, CHUNK, MAX_ELEMENTS,
};
use crate::sim::Cancel;

/// Below this many elements the GIL is kept: releasing it costs more than it saves.
pub const DETACH_MIN: usize = 4096;

/// Arrays up to this many elements are copied, in and out: cheaper than numpy's borrow registry
/// on the way in and than a Rust-owned buffer object on the way out.
const COPY_MAX: usize = 1024;

/// From this many output elements on, a call runs through [`interruptible`] in chunks.
pub const INTERRUPT_MIN: usize = 1 << 20;

// a call too small to release the GIL is one chunk
const _: () = assert!(DETACH_MIN <= CHUNK && CHUNK < INTERRUPT_MIN);

/// A shape as Python prints it: `()`, `(5,)`, `(2, 3)`.
pub fn tuple(shape: &[usize]) -> String {
    match shape {
        [] => "()".into(),
        [d] => format!("({d},)"),
        _ => {
            let d: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
            format!("({})", d.join(", "))
        }
    }
}

use elementwise::count;

/// A byte count as numpy prints it in its MemoryError: "7.28 TiB".
fn bytes(n: u128) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB", "ZiB"];
    let mut x = n as f64;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < units.len() {
        x /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} bytes")
    } else {
        format!("{x:.2} {}", units[u])
    }
}

/// The `MemoryError` of `function` failing to allocate `what`: `arrays` arrays of `shape` and
/// `dtype` (`item_bytes` each element), with the size, as numpy words its own.
pub fn memory_error(
    function: &str,
    what: &str,
    arrays: usize,
    shape: &[usize],
    (dtype, item_bytes): (&str, usize),
) -> PyErr {
    let total = count(shape) as u128 * item_bytes as u128 * arrays as u128;
    let which = match arrays {
        1 => "an array".to_owned(),
        k => format!("{k} arrays"),
    };
    PyMemoryError::new_err(format!(
        "{function}: unable to allocate {} for {what}, {which} with shape {} and data type {dtype}",
        bytes(total),
        tuple(shape)
    ))
}

/// An empty vector with room for exactly `n` elements of `dtype`, or the [`memory_error`] of
/// `function` allocating `what` (one array of `shape`).
pub fn try_vec<T>(
    function: &str,
    what: &str,
    shape: &[usize],
    dtype: &str,
    n: usize,
) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_: TryReserveError| {
        memory_error(function, what, 1, shape, (dtype, std::mem::size_of::<T>()))
    })?;
    Ok(v)
}

/// The shape of a scalar. An empty slice into real memory: the usual dangling one turns `==` of
/// two shapes into a masked load from an unmapped page, a microcode assist of ~70 ns on x86.
static NO_AXES: [usize; 1] = [0];

/// One converted input: a real scalar, or float64 values with at least one axis: a C-order
/// copy when small, else a read-only borrow of the caller's array (or of a cast of it).
pub enum Input<'py> {
    Scalar(f64),
    Copy {
        values: Vec<f64>,
        shape: IxDyn,
    },
    /// `logical`: the caller's shape when the array holds only its distinct memory (its
    /// zero-stride axes were collapsed to length 1 before a cast); `None`: the array's own.
    Array {
        array: PyReadonlyArrayDyn<'py, f64>,
        logical: Option<IxDyn>,
    },
}

impl Input<'_> {
    /// The value of a scalar input, `None` for an array.
    #[inline]
    pub fn scalar(&self) -> Option<f64> {
        match self {
            Input::Scalar(v) => Some(*v),
            Input::Copy { .. } | Input::Array { .. } => None,
        }
    }

    /// The shape of the input as the caller gave it.
    pub fn shape(&self) -> &[usize] {
        match self {
            Input::Scalar(_) => &NO_AXES[..0],
            Input::Copy { shape, .. } => shape.slice(),
            Input::Array {
                logical: Some(s), ..
            } => s.slice(),
            Input::Array { array, .. } => array.shape(),
        }
    }

    pub fn ndim(&self) -> usize {
        self.shape().len()
    }

    /// The number of elements of [`Input::shape`].
    pub fn len(&self) -> usize {
        match self {
            Input::Scalar(_) => 1,
            Input::Copy { values, .. } => values.len(),
            Input::Array { .. } => count(self.shape()),
        }
    }

    /// All the values in C order as one slice, when they are laid out so.
    pub fn as_slice(&self) -> Option<&[f64]> {
        match self {
            Input::Scalar(v) => Some(std::slice::from_ref(v)),
            Input::Copy { values, .. } => Some(values),
            Input::Array {
                array,
                logical: None,
            } if array.is_c_contiguous() => array.as_slice().ok(),
            Input::Array { .. } => None,
        }
    }

    /// The distinct memory of the input: its values with every zero-stride axis collapsed to
    /// length 1 (0-d for a scalar). Exact for anything that depends on the set of values (a
    /// check, a minimum), and O(distinct elements) to visit. Broadcasts back to
    /// [`Input::shape`].
    pub fn distinct(&self) -> ArrayViewD<'_, f64> {
        match self {
            Input::Scalar(v) => aview0(v).into_dyn(),
            // cannot fail: the copy was made with this shape
            Input::Copy { values, shape } => ArrayViewD::from_shape(shape.clone(), values)
                .unwrap_or_else(|_| aview0(&f64::NAN).into_dyn()),
            Input::Array { array, .. } => {
                let mut v = array.as_array();
                for ax in 0..v.ndim() {
                    if v.strides()[ax] == 0 && v.shape()[ax] > 1 {
                        v.collapse_axis(Axis(ax), 0);
                    }
                }
                v
            }
        }
    }

    /// Visit every distinct value (see [`Input::distinct`]): straight from the slice when the
    /// input is laid out as one, else from the collapsed view.
    pub fn for_each_distinct<E>(&self, mut f: impl FnMut(f64) -> Result<(), E>) -> Result<(), E> {
        match self.as_slice() {
            Some(s) => s.iter().try_for_each(|&x| f(x)),
            None => self.distinct().iter().try_for_each(|&x| f(x)),
        }
    }

    /// Every value in C order, in a vector of its own (a `MemoryError` of `function` naming
    /// `name` if it cannot be had).
    pub fn to_vec(&self, function: &str, name: &str) -> PyResult<Vec<f64>> {
        let shape = self.shape();
        let n = self.len();
        if n > MAX_ELEMENTS {
            return Err(PyValueError::new_err(format!(
                "{function}: {name} has shape {}: too many elements (at most {MAX_ELEMENTS})",
                tuple(shape)
            )));
        }
        let mut out = try_vec(function, name, shape, "float64", n)?;
        match self.as_slice() {
            Some(s) => out.extend_from_slice(s),
            None => {
                let d = self.distinct();
                let b = d
                    .broadcast(IxDyn(shape))
                    .ok_or_else(|| PyValueError::new_err("internal: broadcast failed"))?;
                out.extend(b.iter().copied());
            }
        }
        Ok(out)
    }
}

fn not_real(name: &str, obj: &Bound<'_, PyAny>, why: &str) -> String {
    format!(
        "{name} must be real numbers, got {}{why}",
        super::errors::repr(obj)
    )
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
    if dt.kind() == b'O' {
        if let Some(input) = object_numbers(name, obj, &arr)? {
            return Ok(input);
        }
    }
    if !matches!(dt.kind(), b'b' | b'i' | b'u' | b'f') {
        let why = format!(" of dtype {dt}");
        return Err(PyTypeError::new_err(not_real(name, obj, &why)));
    }
    if let Ok(a) = arr.cast::<PyArrayDyn<f64>>() {
        return from_f64_array(name, obj, a);
    }
    cast_to_f64(name, obj, &arr)
}

/// An object array of Python ints and floats (numpy keeps an int beyond 64 bits so) as
/// float64, each correctly rounded as `float(x)` does; an int of 2**1024 or more is a
/// `ValueError` naming the parameter, as for a scalar. `None` if some element is no Python
/// number (the caller reports the dtype).
fn object_numbers<'py>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    arr: &Bound<'py, PyUntypedArray>,
) -> PyResult<Option<Input<'py>>> {
    let flat = arr.call_method0("ravel")?;
    for x in flat.try_iter()? {
        let x = x?;
        if !(x.is_instance_of::<PyInt>() || x.is_instance_of::<PyFloat>()) {
            // not a number numpy reads, yet an exception of its own `__float__` that is not
            // about the value (KeyboardInterrupt, MemoryError, ...) is the caller's to see
            if x.hasattr("__float__")? {
                if let Err(e) = x.call_method0("__float__") {
                    let py = obj.py();
                    if !(e.is_instance_of::<PyTypeError>(py)
                        || e.is_instance_of::<PyValueError>(py))
                    {
                        return Err(e);
                    }
                }
            }
            return Ok(None);
        }
    }
    let cast = match arr.call_method1("astype", ("float64",)) {
        Ok(c) => c,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(obj.py()) => {
            let err = PyValueError::new_err(format!(
                "invalid {name} = {}: must be within the float64 range \
                 (|x| <= 1.7976931348623157e308), an element is too large for float64",
                super::errors::repr(obj)
            ));
            err.set_cause(obj.py(), Some(e));
            return Err(err);
        }
        Err(e) => return Err(e),
    };
    let a = cast.cast_into::<PyArrayDyn<f64>>()?;
    from_f64_array(name, obj, &a).map(Some)
}

/// `arr.astype(float64)` in C (PyArray_FromAny with a forced cast, a new aligned array) as an
/// [`Input`]; of its distinct memory only when it has zero-stride axes.
fn cast_to_f64<'py>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    arr: &Bound<'py, PyUntypedArray>,
) -> PyResult<Input<'py>> {
    if let Some(small) = collapse_zero_strides(arr).map_err(|e| restate(name, obj, e))? {
        let cast = match small.cast::<PyArrayDyn<f64>>() {
            // an unaligned float64 view, which numpy would hand over as it is: an aligned copy
            Ok(a) => a.cast_array::<f64>(false)?,
            Err(_) => small
                .extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>()
                .map_err(|e| restate(name, obj, e))?
                .as_any()
                .cast::<PyArrayDyn<f64>>()?
                .clone(),
        };
        let array = cast
            .try_readonly()
            .map_err(|e| PyValueError::new_err(not_real(name, obj, &format!(" ({e})"))))?;
        return Ok(Input::Array {
            array,
            logical: Some(IxDyn(arr.shape())),
        });
    }
    let like = arr
        .extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>()
        .map_err(|e| restate(name, obj, e))?;
    from_f64_array(name, obj, &like)
}

/// `arr[i0, i1, ...]` with `0:1` on every zero-stride axis longer than 1 and `:` elsewhere (a
/// view of its distinct memory), through `ndarray.__getitem__` itself; `None` if there is no
/// such axis or the array is small enough to cast as it is.
fn collapse_zero_strides<'py>(
    arr: &Bound<'py, PyUntypedArray>,
) -> PyResult<Option<Bound<'py, PyUntypedArray>>> {
    let (shape, strides) = (arr.shape(), arr.strides());
    let zero = |(&d, &s): (&usize, &isize)| s == 0 && d > 1;
    if count(shape) <= COPY_MAX || !shape.iter().zip(strides).any(zero) {
        return Ok(None);
    }
    let py = arr.py();
    let index: Vec<Bound<'py, PySlice>> = shape
        .iter()
        .zip(strides)
        .map(|d| match zero(d) {
            true => PySlice::new(py, 0, 1, 1),
            false => PySlice::full(py),
        })
        .collect();
    static GETITEM: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let view = GETITEM
        .import(py, "numpy", "ndarray")?
        .getattr("__getitem__")?
        .call1((arr, PyTuple::new(py, index)?))?;
    Ok(Some(view.cast_into::<PyUntypedArray>()?))
}

/// A float64 ndarray as an [`Input`]: a scalar if 0-d, a copy if small, else a read-only borrow
/// (of an aligned copy if it is not aligned).
fn from_f64_array<'py>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    a: &Bound<'py, PyArrayDyn<f64>>,
) -> PyResult<Input<'py>> {
    if !a.is_aligned() {
        if collapse_zero_strides(a.as_untyped())?.is_some() {
            return cast_to_f64(name, obj, a.as_untyped());
        }
        return from_f64_array(name, obj, &a.cast_array::<f64>(false)?);
    }
    let shape = a.shape();
    if count(shape) <= COPY_MAX {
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
        .map(|array| Input::Array {
            array,
            logical: None,
        })
        .map_err(|e| PyValueError::new_err(not_real(name, obj, &format!(" ({e})"))))
}

/// numpy's broadcasting rule over named shapes; a `ValueError` naming them if they do not
/// broadcast.
pub fn broadcast_shape(shapes: &[(&str, &[usize])]) -> PyResult<Vec<usize>> {
    let bare: Vec<&[usize]> = shapes.iter().map(|s| s.1).collect();
    elementwise::broadcast_shape(&bare).ok_or_else(|| {
        PyValueError::new_err(format!(
            "shapes do not broadcast together: {}",
            named_shapes(shapes)
        ))
    })
}

fn named_shapes(shapes: &[(&str, &[usize])]) -> String {
    let all: Vec<String> = shapes
        .iter()
        .map(|(n, s)| format!("{n} {}", tuple(s)))
        .collect();
    all.join(", ")
}

/// The element count of an output of `shape` (the broadcast of the named `inputs`), or a
/// `ValueError` naming `function`, the inputs and their shapes when it exceeds
/// [`MAX_ELEMENTS`] ([`elementwise::output_len`]).
pub fn output_len(function: &str, inputs: &[(&str, &[usize])], shape: &[usize]) -> PyResult<usize> {
    elementwise::output_len(shape).map_err(|TooBig(n)| {
        let n = match n {
            Some(n) => n.to_string(),
            None => "more than 2**64".into(),
        };
        PyValueError::new_err(format!(
            "{function}: {} broadcast to shape {} ({n} elements): the output would be too \
             big (at most {MAX_ELEMENTS} = isize::MAX / 8 elements)",
            named_shapes(inputs),
            tuple(shape)
        ))
    })
}

/// Run `work` without the GIL when the job is large enough to be worth it.
pub fn maybe_detach<T: Send>(py: Python<'_>, n: usize, work: impl FnOnce() -> T + Send) -> T {
    if n >= DETACH_MIN {
        py.detach(work)
    } else {
        work()
    }
}

/// `work` (given the cancel flag to poll, if any) in the way its size calls for: with the GIL
/// below [`DETACH_MIN`] elements, without it below [`INTERRUPT_MIN`], through
/// [`interruptible`] from there on. `None` from the work means it saw the flag: the signal
/// handler's exception is raised (KeyboardInterrupt if, oddly, there is none).
pub fn run_sized<T: Send>(
    py: Python<'_>,
    n: usize,
    work: impl FnOnce(Option<&Cancel>) -> Option<T> + Send,
) -> PyResult<T> {
    let out = if n >= INTERRUPT_MIN {
        interruptible(py, |cancel| work(Some(cancel)))?
    } else {
        maybe_detach(py, n, || work(None))
    };
    out.ok_or_else(|| PyKeyboardInterrupt::new_err("interrupted"))
}

/// The distinct memory of an input (see [`Input::distinct`]) broadcast to the output's shape:
/// an [`elementwise::Strided`] operand, read a row (last axis) at a time.
struct View<'a> {
    full: ArrayViewD<'a, f64>,
}

impl Strided for View<'_> {
    fn rows(&self, first: Range<usize>) -> Box<dyn Gather + '_> {
        let span = self
            .full
            .slice_axis(Axis(0), numpy::ndarray::Slice::from(first));
        let (stack, row) = match span.ndim() {
            // one row: the span itself
            1 => (Vec::new(), span.into_dimensionality::<Ix1>().ok()),
            _ => (vec![span.into_outer_iter()], None),
        };
        Box::new(Rows { stack, row, pos: 0 })
    }
}

/// A broadcast view read row by row: the iterators over its outer axes (outermost first,
/// none for a 1-D view), the current row and the position in it.
struct Rows<'a> {
    stack: Vec<AxisIter<'a, f64, IxDyn>>,
    row: Option<ArrayView1<'a, f64>>,
    pos: usize,
}

impl<'a> Rows<'a> {
    /// The next row (last axis) in C order, `None` after the last.
    fn next_row(&mut self) -> Option<ArrayView1<'a, f64>> {
        loop {
            match self.stack.last_mut()?.next() {
                Some(v) if v.ndim() <= 1 => return v.into_dimensionality::<Ix1>().ok(),
                Some(v) => self.stack.push(v.into_outer_iter()),
                None => {
                    self.stack.pop();
                }
            }
        }
    }
}

impl Gather for Rows<'_> {
    /// A row of stride 0 (a broadcast axis) is a fill, a contiguous one a copy, and only rows
    /// of other strides are iterated.
    fn gather(&mut self, buf: &mut Vec<f64>, len: usize) {
        buf.clear();
        while buf.len() < len {
            let row = match &self.row {
                Some(r) if self.pos < r.len() => r,
                _ => match self.next_row() {
                    Some(r) => {
                        self.pos = 0;
                        &*self.row.insert(r)
                    }
                    // cannot happen (the view has every point); NaN rather than a short slice
                    None => break,
                },
            };
            let k = (len - buf.len()).min(row.len() - self.pos);
            let range = self.pos..self.pos + k;
            if row.strides()[0] == 0 {
                buf.resize(buf.len() + k, row[0]);
            } else if let Some(s) = row.to_slice() {
                buf.extend_from_slice(&s[range]);
            } else {
                buf.extend(
                    row.slice_axis(Axis(0), numpy::ndarray::Slice::from(range))
                        .iter()
                        .copied(),
                );
            }
            self.pos += k;
        }
        buf.resize(len, f64::NAN);
    }
}

/// A plain numpy element type of an output, with its name.
pub trait OutElem: Element + Copy + Send + Sync + Default {
    const DTYPE: &'static str;
}

impl OutElem for f64 {
    const DTYPE: &'static str = "float64";
}

impl OutElem for i8 {
    const DTYPE: &'static str = "int8";
}

/// One output array before it is handed to Python: a vector when small (copied out, cheaper
/// than a numpy-owned buffer), else an array numpy allocated (written in place, no copy, and
/// numpy asks the kernel for huge pages for it, which saves most of the page faults of a first
/// touch: about 40 % of a 1e7-point call on a current x86-64 machine).
enum Buf<'py, T: OutElem> {
    /// Up to [`INLINE`] elements: on the stack, no allocation at all.
    Inline([T; INLINE], usize),
    Small(Vec<T>),
    Numpy(Bound<'py, PyArrayDyn<T>>),
}

/// Outputs of at most this many elements are kept on the stack until copied out.
const INLINE: usize = 16;

/// The output arrays of one call, allocated before any work.
pub struct Bufs<'py, 's, T: OutElem> {
    py: Python<'py>,
    shape: &'s [usize],
    a: Buf<'py, T>,
    b: Option<Buf<'py, T>>,
}

/// An uninitialised-looking numpy array (`numpy.empty`) of `shape` and element `T`; numpy's
/// MemoryError is restated as [`memory_error`] of `function`.
fn numpy_empty<'py, T: OutElem>(
    py: Python<'py>,
    function: &str,
    what: &str,
    arrays: usize,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    static EMPTY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let arr = EMPTY
        .import(py, "numpy", "empty")?
        .call1((PyTuple::new(py, shape)?, dtype::<T>(py)))
        .map_err(|e| match e.is_instance_of::<PyMemoryError>(py) {
            true => memory_error(
                function,
                what,
                arrays,
                shape,
                (T::DTYPE, std::mem::size_of::<T>()),
            ),
            false => e,
        })?;
    Ok(arr.cast_into::<PyArrayDyn<T>>()?)
}

impl<'py, 's, T: OutElem> Bufs<'py, 's, T> {
    /// `arrays` (1 or 2) outputs of `shape` (`n` elements each), or the [`memory_error`] of
    /// `function` naming `what`.
    #[inline]
    pub fn new(
        py: Python<'py>,
        function: &str,
        what: &str,
        arrays: usize,
        shape: &'s [usize],
        n: usize,
    ) -> PyResult<Self> {
        let one = || -> PyResult<Buf<'py, T>> {
            if n <= COPY_MAX {
                if n <= INLINE {
                    return Ok(Buf::Inline([T::default(); INLINE], n));
                }
                return Ok(Buf::Small(vec![T::default(); n]));
            }
            numpy_empty(py, function, what, arrays, shape).map(Buf::Numpy)
        };
        Ok(Bufs {
            py,
            shape,
            a: one()?,
            b: if arrays > 1 { Some(one()?) } else { None },
        })
    }

    /// `f` given every element of the outputs to write.
    #[inline]
    pub fn fill<R>(&mut self, f: impl FnOnce(Outs<'_, T>) -> R) -> PyResult<R> {
        let mut ga = Guard::new(&mut self.a)?;
        let mut gb = match &mut self.b {
            Some(b) => Some(Guard::new(b)?),
            None => None,
        };
        let a = ga.slice()?;
        let b = match &mut gb {
            Some(g) => g.slice()?,
            None => &mut [],
        };
        Ok(f(Outs { a, b }))
    }

    /// The arrays, to Python.
    #[inline]
    pub fn into_py(self) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let (py, shape) = (self.py, self.shape);
        let to_py = |buf: Buf<'py, T>| match buf {
            Buf::Numpy(arr) => Ok(arr.into_any()),
            Buf::Inline(v, n) => small_array(py, shape, &v[..n]),
            Buf::Small(v) => array_to_py(py, shape, v),
        };
        let b = match self.b {
            Some(b) => Some(to_py(b)?),
            None => None,
        };
        Ok((to_py(self.a)?, b))
    }
}

/// A buffer borrowed for writing: the vector, or numpy's write lock on the array.
enum Guard<'a, 'py, T: OutElem> {
    Inline(&'a mut [T]),
    Small(&'a mut Vec<T>),
    Numpy(numpy::PyReadwriteArrayDyn<'py, T>),
}

impl<'a, 'py, T: OutElem> Guard<'a, 'py, T> {
    #[inline]
    fn new(buf: &'a mut Buf<'py, T>) -> PyResult<Self> {
        Ok(match buf {
            Buf::Inline(v, n) => Guard::Inline(&mut v[..*n]),
            Buf::Small(v) => Guard::Small(v),
            Buf::Numpy(arr) => Guard::Numpy(
                arr.try_readwrite()
                    .map_err(|e| PyValueError::new_err(format!("internal: {e}")))?,
            ),
        })
    }

    #[inline]
    fn slice(&mut self) -> PyResult<&mut [T]> {
        match self {
            Guard::Inline(v) => Ok(v),
            Guard::Small(v) => Ok(v.as_mut_slice()),
            Guard::Numpy(rw) => rw
                .as_slice_mut()
                .map_err(|e| PyValueError::new_err(format!("internal: {e}"))),
        }
    }
}

/// Each input as a constant (one value) or as all `n` values in C order, where it is so; and
/// whether every one is.
#[inline(always)]
fn direct<'a, const N: usize>(
    inputs: [&'a Input<'_>; N],
    n: usize,
) -> ([Option<Src<'a>>; N], bool) {
    let mut direct: [Option<Src<'_>>; N] = [None; N];
    let mut all = true;
    for (d, a) in direct.iter_mut().zip(inputs) {
        *d = a.as_slice().and_then(|s| Src::direct(s, n));
        all &= d.is_some();
    }
    (direct, all)
}

/// Run `kernel(out, chunk, len)` over the broadcast of `inputs` to `shape` (`n` points) with
/// the core's engine ([`Plan::run`]: chunks, spans on the worker threads, the serial bits);
/// `width` is the output elements per point and `cost` the work of one point in units of the
/// cheapest kernel's ([`elementwise::pool::PAR_MIN`]). Here only the GIL and Ctrl-C: one chunk
/// runs with the GIL, larger calls without it, and the largest through [`run_sized`].
#[allow(clippy::too_many_arguments)]
pub fn run_broadcast<const N: usize, T, K>(
    py: Python<'_>,
    inputs: [&Input<'_>; N],
    shape: &[usize],
    n: usize,
    width: usize,
    cost: usize,
    out: Outs<'_, T>,
    kernel: &K,
) -> PyResult<()>
where
    T: Send,
    K: Fn(Outs<'_, T>, [Src<'_>; N], usize) + Sync,
{
    let (direct, _) = direct(inputs, n);
    // each input that is neither a constant nor in C order: its distinct memory, broadcast
    let mut distinct: [Option<ArrayViewD<'_, f64>>; N] = std::array::from_fn(|_| None);
    let mut operands = direct.map(|d| d.map(Operand::Direct));
    for ((a, o), m) in inputs
        .iter()
        .zip(operands.iter_mut())
        .zip(distinct.iter_mut())
    {
        if o.is_some() {
            continue;
        }
        let d = a.distinct();
        if d.len() == 1 {
            *o = d.iter().next().map(|&x| Operand::Direct(Src::Scalar(x)));
        } else {
            *m = Some(d);
        }
    }
    let mut views: [Option<View<'_>>; N] = std::array::from_fn(|_| None);
    for (v, m) in views.iter_mut().zip(&distinct) {
        if let Some(m) = m {
            // cannot fail: the caller broadcast these shapes
            let full = m
                .broadcast(IxDyn(shape))
                .ok_or_else(|| PyValueError::new_err("internal: broadcast failed"))?;
            *v = Some(View { full });
        }
    }
    let mut views = views.iter();
    let operands = operands.map(|o| {
        let view = views.next().and_then(Option::as_ref);
        match (o, view) {
            (Some(o), _) => o,
            (None, Some(v)) => Operand::Strided(v),
            (None, None) => Operand::Direct(Src::Scalar(f64::NAN)), // cannot happen
        }
    });
    let plan = Plan::new(operands, shape, n);
    let step = elementwise::step(width);
    let total = n.saturating_mul(width);
    if total < DETACH_MIN && n <= step {
        // one chunk with the GIL
        plan.run(out, width, &Split::SERIAL, &|| false, kernel);
        return Ok(());
    }
    let split = plan.split(width, cost);
    run_sized(py, total, move |cancel| {
        let stop = || cancel.is_some_and(Cancel::is_cancelled);
        plan.run(out, width, &split, &stop, kernel).then_some(())
    })
}

/// The values of `inputs` when every one is a scalar.
fn all_scalars<const N: usize>(inputs: &[(&str, &Input<'_>); N]) -> Option<[f64; N]> {
    let mut x = [0.0; N];
    for (xi, (_, a)) in x.iter_mut().zip(inputs) {
        *xi = a.scalar()?;
    }
    Some(x)
}

/// The result of an element-wise function: one item for all-scalar input (a numpy scalar out,
/// as a ufunc gives), else the output arrays.
pub enum Mapped<'py, I> {
    Scalar(I),
    Arrays(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>),
}

/// An element-wise function over broadcast inputs, with a kernel of its own: `one` for
/// all-scalar input, else `kernel(out, chunk, len)` over chunks of the broadcast (see
/// [`run_broadcast`]), writing one item per point into `I::ARRAYS` outputs. The outputs are
/// counted and allocated before any work ([`output_len`], [`MAX_ELEMENTS`]; `MemoryError`
/// naming `function` if they cannot be had), and large calls answer Ctrl-C ([`run_sized`]);
/// `cost` is the work of one point for the split over threads (see [`run_broadcast`]).
pub fn map_with<'py, const N: usize, I, K>(
    py: Python<'py>,
    function: &str,
    inputs: [(&str, &Input<'_>); N],
    cost: usize,
    one: impl FnOnce([f64; N]) -> I,
    kernel: K,
) -> PyResult<Mapped<'py, I>>
where
    I: Item,
    I::Elem: OutElem,
    K: Fn(Outs<'_, I::Elem>, [Src<'_>; N], usize) + Sync,
{
    if let Some(x) = all_scalars(&inputs) {
        return Ok(Mapped::Scalar(one(x)));
    }
    let shapes: [(&str, &[usize]); N] = inputs.map(|(n, a)| (n, a.shape()));
    let shape = broadcast_shape(&shapes)?;
    let n = output_len(function, &shapes, &shape)?;
    if n <= INLINE {
        // a few points on direct inputs: outputs on this stack frame, copied out
        if let (src, true) = direct(inputs.map(|(_, a)| a), n) {
            let mut a = [I::Elem::default(); INLINE];
            let mut b = [I::Elem::default(); INLINE];
            let b_len = if I::ARRAYS > 1 { n } else { 0 };
            let out = Outs {
                a: &mut a[..n],
                b: &mut b[..b_len],
            };
            kernel(out, src.map(|s| s.unwrap_or(Src::Scalar(f64::NAN))), n);
            let first = small_array(py, &shape, &a[..n])?;
            let second = match I::ARRAYS > 1 {
                true => Some(small_array(py, &shape, &b[..n])?),
                false => None,
            };
            return Ok(Mapped::Arrays(first, second));
        }
    }
    let mut bufs = Bufs::<I::Elem>::new(py, function, "the output", I::ARRAYS, &shape, n)?;
    bufs.fill(|out| {
        if n < DETACH_MIN {
            // a small call on direct inputs: the kernel right here, as cheap as it gets
            if let (src, true) = direct(inputs.map(|(_, a)| a), n) {
                kernel(out, src.map(|s| s.unwrap_or(Src::Scalar(f64::NAN))), n);
                return Ok(());
            }
        }
        run_broadcast(py, inputs.map(|(_, a)| a), &shape, n, 1, cost, out, &kernel)
    })??;
    let (a, b) = bufs.into_py()?;
    Ok(Mapped::Arrays(a, b))
}

/// Apply `f` element-wise over broadcast inputs, in C order, into float64 or int8 outputs (one,
/// or two for a pair), at the CPU dispatch level of [`crate::simd::selected`]. All-scalar
/// inputs call `f` once. See [`map_with`] for the sizes and Ctrl-C.
///
/// `f` is copied into each chunk's loop (it must be `Copy`: capture values or shared
/// references): a value the loop reads through a reference could, for all the compiler knows,
/// change with each store to the output, and that alone stops it from vectorising the loop.
pub fn map_elementwise<'py, const N: usize, I, F>(
    py: Python<'py>,
    function: &str,
    inputs: [(&str, &Input<'_>); N],
    f: F,
) -> PyResult<Mapped<'py, I>>
where
    I: Item,
    I::Elem: OutElem,
    F: Fn([f64; N]) -> I + Copy + Sync,
{
    map_with(py, function, inputs, 1, f, elementwise::kernel(f))
}

/// A float64 result: an ndarray, or a numpy scalar for all-scalar input, like a ufunc.
pub fn to_py<'py, T>(py: Python<'py>, m: Mapped<'py, T>) -> PyResult<Bound<'py, PyAny>>
where
    T: Item + Element + IntoPyObject<'py>,
{
    match m {
        Mapped::Scalar(v) => numpy_scalar(py, v),
        Mapped::Arrays(a, _) => Ok(a),
    }
}

/// An ndarray of `shape` holding `values` (a copy if small, else the vector itself).
pub fn array_to_py<'py, T: Element + Copy>(
    py: Python<'py>,
    shape: &[usize],
    values: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    if values.len() <= COPY_MAX && !shape.is_empty() {
        return small_array(py, shape, &values);
    }
    Ok(ArrayD::from_shape_vec(IxDyn(shape), values)
        .map_err(internal)?
        .into_pyarray(py)
        .into_any())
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

/// Two results of the same shape (numpy scalars for all-scalar input).
pub fn pair_to_py<'py>(
    py: Python<'py>,
    m: Mapped<'py, (f64, f64)>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    match m {
        Mapped::Scalar((a, b)) => Ok((numpy_scalar(py, a)?, numpy_scalar(py, b)?)),
        Mapped::Arrays(a, Some(b)) => Ok((a, b)),
        Mapped::Arrays(..) => Err(PyValueError::new_err("internal: one output of two")),
    }
}
