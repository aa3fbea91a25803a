//! numpy conversion and ufunc-style broadcasting shared by every binding.
use numpy::ndarray::{ArrayD, ArrayViewD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Below this many elements the GIL is kept: releasing it costs more than it saves.
const DETACH_MIN: usize = 4096;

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

/// Any real array-like (scalar, list, ndarray of bool/int/uint/float) as a read-only float64
/// array; anything else is a `ValueError` naming `name`. The caller's object is never modified.
pub fn as_f64<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let bad = |why: String| {
        PyValueError::new_err(format!(
            "{name} must be real numbers, got {}{why}",
            short_repr(obj)
        ))
    };
    let arr = if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        a.clone()
    } else {
        let np = obj.py().import("numpy")?;
        let any = np
            .call_method1("asarray", (obj,))
            .map_err(|e| bad(format!(" ({e})")))?;
        let dtype = any.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(bad(format!(" of dtype {}", dtype.str()?)));
        }
        any.call_method1("astype", ("float64",))?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|e| bad(format!(" ({e})")))?
    };
    arr.try_readonly().map_err(|e| bad(format!(" ({e})")))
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

/// Contiguous views as `Src`s when no real broadcasting is needed (each input is one element or
/// already the full size in C order); `None` otherwise.
pub fn direct<'a, const N: usize>(
    views: &'a [ArrayViewD<'a, f64>; N],
    n: usize,
) -> Option<[Src<'a>; N]> {
    let mut out = [Src::Scalar(0.0); N];
    for (o, v) in out.iter_mut().zip(views) {
        *o = if v.len() == 1 {
            Src::Scalar(*v.iter().next()?)
        } else if v.len() == n {
            // same count + broadcastable means same shape up to leading 1s: same element order
            Src::Slice(v.as_slice()?)
        } else {
            return None;
        };
    }
    Some(out)
}

/// Apply `f` element-wise over broadcast inputs, in C order. Returns the shape and the values.
pub fn map_elementwise<const N: usize, O, F>(
    py: Python<'_>,
    inputs: [(&str, &PyReadonlyArrayDyn<'_, f64>); N],
    f: F,
) -> PyResult<(Vec<usize>, Vec<O>)>
where
    O: Copy + Default + Send,
    F: Fn([f64; N]) -> O + Sync,
{
    let shapes: Vec<(&str, &[usize])> = inputs.iter().map(|(n, a)| (*n, a.shape())).collect();
    let shape = broadcast_shape(&shapes)?;
    let n: usize = shape.iter().product();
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
        if let Some(src) = direct(&views, n) {
            for (i, o) in out.iter_mut().enumerate() {
                *o = f(src.map(|s| s.at(i)));
            }
        } else {
            let mut iters: Vec<_> = broadcast.iter().map(|b| b.iter()).collect();
            for o in out.iter_mut() {
                let mut x = [0.0; N];
                for (xi, it) in x.iter_mut().zip(iters.iter_mut()) {
                    *xi = it.next().copied().unwrap_or(f64::NAN);
                }
                *o = f(x);
            }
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

/// Same as [`to_py`] for any numpy element type.
pub fn scalar_or_array<'py, T: numpy::Element>(
    py: Python<'py>,
    shape: Vec<usize>,
    values: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    let scalar = shape.is_empty();
    let arr = ArrayD::from_shape_vec(IxDyn(&shape), values)
        .map_err(|e| PyValueError::new_err(format!("internal: {e}")))?
        .into_pyarray(py)
        .into_any();
    if scalar {
        arr.get_item(())
    } else {
        Ok(arr)
    }
}

/// Split a vector of pairs into two results of the same shape.
pub fn pair_to_py<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
    values: Vec<(f64, f64)>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (a, b): (Vec<f64>, Vec<f64>) = values.into_iter().unzip();
    Ok((to_py(py, shape.clone(), a)?, to_py(py, shape, b)?))
}
