//! Argument conversion: fixed-size arrays in and out, and the struct <-> dict tables of the
//! vehicle parameters, the velocity-controller gains and the state (one macro invocation per
//! struct emits the key list, both directions and the unknown-key error).
//!
//! A wrong type is a `TypeError`, a wrong shape or a non-finite entry a `ValueError`; both
//! name the parameter. Exceptions that are not about the value (KeyboardInterrupt,
//! MemoryError, ...) raised while converting propagate unchanged.
//!
//! The tables stay a macro rather than `#[derive(IntoPyObject, FromPyObject)]` on the core
//! structs: every field is a nalgebra type that needs a converter of its own (so one
//! `into_py_with`/`from_py_with` per field in the core file), the defaults of the gains and of
//! the state depend on the vehicle (no per-field `default`), and the derive's messages would
//! name the Rust struct instead of the parameter and its value.
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::{PyOverflowError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::pyclass::boolean_struct::False;
use pyo3::types::PyDict;
use pyo3::PyClass;

use super::errors::{repr, type_error, unknown_keyword};
use crate::control::GeometricGains;
use crate::error::{Expected, ParamError};
use crate::uav::{State, Y6Params};

/// A float argument: a Python float or int, a numpy scalar, anything with `__float__`. A
/// wrong type is a `TypeError` naming it; an int beyond the float64 range (|x| >= 2**1024) a
/// `ValueError` naming it and the value; any other exception (one raised by the object's own
/// `__float__`, KeyboardInterrupt, ...) propagates unchanged. Every typed float parameter of
/// the binding goes through here (directly or by [`f64_args!`]); pyo3's own `f64` extraction
/// would let the `OverflowError` out without the parameter's name.
pub fn f64_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    obj.extract::<f64>().map_err(|e| {
        // a ValueError can only come from the object's own `__float__` / `__index__`
        let e = if e.is_instance_of::<PyValueError>(obj.py()) {
            e
        } else {
            about_type(e, obj, name, "a real number")
        };
        noted(e, obj.py(), name)
    })
}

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

/// A tuple of three real numbers (a vector of the wind's or turbulence's axes).
pub fn triple_arg(v: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    reals(v, name, "a tuple of three real numbers")
}

/// The gains `(kp, ki, kd)` of a PID.
pub fn pid_gains_arg(v: &Bound<'_, PyAny>, name: &str) -> PyResult<(f64, f64, f64)> {
    let [kp, ki, kd] = reals(v, name, "a tuple (kp, ki, kd) of real numbers")?;
    Ok((kp, ki, kd))
}

/// [`f64_arg`] of an optional argument; absent or `None` is `None`.
pub fn opt_f64_arg<'a, 'py: 'a>(
    obj: impl Into<Option<&'a Bound<'py, PyAny>>>,
    name: &str,
) -> PyResult<Option<f64>> {
    match obj.into() {
        Some(o) if !o.is_none() => f64_arg(o, name).map(Some),
        _ => Ok(None),
    }
}

/// `let x = f64_arg(x, "x")?;` for each listed argument, so that the name in the error is
/// the Python parameter's (pyo3 names a parameter after its Rust identifier). `?x` reads an
/// optional argument with [`opt_f64_arg`].
macro_rules! f64_args {
    () => {};
    (? $x:ident $(, $($rest:tt)*)?) => {
        let $x = $crate::python::convert::opt_f64_arg($x, stringify!($x))?;
        $($crate::python::convert::f64_args!($($rest)*);)?
    };
    ($x:ident $(, $($rest:tt)*)?) => {
        let $x = $crate::python::convert::f64_arg($x, stringify!($x))?;
        $($crate::python::convert::f64_args!($($rest)*);)?
    };
}
pub(crate) use f64_args;

/// `e` if it is not about the value (KeyboardInterrupt, MemoryError, SystemExit, an exception
/// of the caller's own `__float__` / `__array__`, ...); a `ValueError` naming the parameter if
/// the value does not fit in float64 (an `OverflowError`, e.g. an int of 2**1024 or more, on
/// its own or as an element), else a `TypeError` naming the parameter.
fn about_type(e: PyErr, obj: &Bound<'_, PyAny>, name: &str, expected: &str) -> PyErr {
    let py = obj.py();
    if e.is_instance_of::<PyOverflowError>(py) {
        let err = PyErr::from(ParamError::formatted(
            name.to_owned(),
            repr(obj),
            Expected::Custom(
                "must be within the float64 range (|x| <= 1.7976931348623157e308), \
                 too large for float64"
                    .into(),
            ),
        ));
        err.set_cause(py, Some(e));
        err
    } else if e.is_instance_of::<PyTypeError>(py) || e.is_instance_of::<PyValueError>(py) {
        type_error(name, obj, expected)
    } else {
        e
    }
}

/// `e` with the note "while processing '{name}'" that pyo3 adds to the errors of the arguments
/// it extracts itself (PEP 678; shown in the traceback, matched by `pytest.raises`).
fn noted(e: PyErr, py: Python<'_>, name: &str) -> PyErr {
    let _ = e
        .value(py)
        .call_method1("add_note", (format!("while processing '{name}'"),));
    e
}

/// The elements of `view` in row-major order, allocated with `try_reserve_exact` so that a
/// huge (e.g. zero-stride) input is a `MemoryError` naming it, never an abort.
fn collect(view: numpy::ndarray::ArrayViewD<'_, f64>, name: &str) -> PyResult<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(view.len()).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "{name}: unable to allocate {} float64 elements for an array of shape {:?}",
            view.len(),
            view.shape()
        ))
    })?;
    v.extend(view.iter().copied());
    Ok(v)
}

/// An array-like of reals with the exact `shape` (row-major), all finite.
pub fn array_arg(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|e| {
        about_type(
            e,
            obj,
            name,
            &format!("an array-like of real numbers with shape {shape:?}"),
        )
    })?;
    let view = arr.as_array();
    if view.shape() != shape {
        let why = format!("must have shape {shape:?}, got {:?}", view.shape());
        return Err(invalid(obj, name, why));
    }
    let v = collect(view, name)?;
    if !v.iter().all(|x| x.is_finite()) {
        return Err(invalid(obj, name, "must be finite (no NaN/inf)".into()));
    }
    Ok(v)
}

/// A 1-D array-like of reals of any length.
pub fn vector_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|e| about_type(e, obj, name, "a 1-D array-like of real numbers"))?;
    let view = arr.as_array();
    if view.ndim() != 1 {
        let why = format!("must be 1-D, got shape {:?}", view.shape());
        return Err(invalid(obj, name, why));
    }
    collect(view, name)
}

/// The `ValueError` "invalid {name} = {repr(obj)}: {why}".
fn invalid(obj: &Bound<'_, PyAny>, name: &str, why: String) -> PyErr {
    ParamError::formatted(name.to_owned(), repr(obj), Expected::Custom(why.into())).into()
}

/// An `(N,)` vector: `vec_arg::<3>` for a point or a velocity.
pub fn vec_arg<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from_column_slice(&array_arg(obj, name, &[N])?))
}

/// A (3,) vector.
pub fn vec3_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    vec_arg(obj, name)
}

/// A (3, 3) matrix, row-major as numpy.
pub fn mat3_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    Ok(Matrix3::from_row_slice(&array_arg(obj, name, &[3, 3])?))
}

/// Rotor positions: (6, 3) in Python, one column per rotor in the core.
fn rotors_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SMatrix<f64, 3, 6>> {
    Ok(SMatrix::<f64, 6, 3>::from_row_slice(&array_arg(obj, name, &[6, 3])?).transpose())
}

/// A scalar (broadcast to all three axes) or a (3,) vector.
fn scalar_or_vec3_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Vector3::repeat(x));
    }
    vec3_arg(obj, name)
}

/// A float64 vector as a numpy array.
pub fn vec_out<'py>(py: Python<'py>, s: &[f64]) -> Bound<'py, PyAny> {
    PyArray1::from_slice(py, s).into_any()
}

/// A matrix as a row-major numpy array of shape (R, C).
pub fn mat_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> PyResult<Bound<'py, PyAny>> {
    let rows: Vec<f64> = (0..R)
        .flat_map(|i| (0..C).map(move |j| m[(i, j)]))
        .collect();
    Ok(PyArray1::from_vec(py, rows).reshape([R, C])?.into_any())
}

fn f64_out<'py>(py: Python<'py>, x: &f64) -> PyResult<Bound<'py, PyAny>> {
    Ok(pyo3::types::PyFloat::new(py, *x).into_any())
}

fn sv_out<'py, const N: usize>(
    py: Python<'py>,
    x: &SVector<f64, N>,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(vec_out(py, x.as_slice()))
}

fn m3_out<'py>(py: Python<'py>, x: &Matrix3<f64>) -> PyResult<Bound<'py, PyAny>> {
    mat_out(py, x)
}

fn rotors_out<'py>(py: Python<'py>, x: &SMatrix<f64, 3, 6>) -> PyResult<Bound<'py, PyAny>> {
    mat_out(py, &x.transpose())
}

/// One struct <-> dict table: `KEYS`, `update` (unknown key: `TypeError`) and `to_dict`.
macro_rules! dict_table {
    ($(#[$doc:meta])* $m:ident for $ty:ty, $what:literal {
        $($key:literal => $field:ident: $read:path, $write:path;)*
    }) => {
        $(#[$doc])*
        pub mod $m {
            use super::*;

            /// The keys, in the order of `to_dict`.
            pub const KEYS: &[&str] = &[$($key),*];

            /// Set the fields named in `d`; keys in `skip` are left to the caller.
            pub fn update(target: &mut $ty, d: &Bound<'_, PyDict>, skip: &[&str]) -> PyResult<()> {
                for (k, v) in d.iter() {
                    let key: String = k
                        .extract()
                        .map_err(|_| type_error(concat!("a key of the ", $what, " parameters"), &k, "a str"))?;
                    match key.as_str() {
                        $($key => target.$field = $read(&v, $key)?,)*
                        other if skip.contains(&other) => {}
                        other => return Err(unknown_keyword($what, other, KEYS)),
                    }
                }
                Ok(())
            }

            /// Every field, as numpy arrays and floats.
            pub fn to_dict<'py>(py: Python<'py>, s: &$ty) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                $(d.set_item($key, $write(py, &s.$field)?)?;)*
                Ok(d)
            }
        }
    };
}

dict_table! {
    /// `Tricopter(**params)` and `Tricopter.params`.
    params for Y6Params, "Tricopter" {
        "mass" => mass: f64_arg, f64_out;
        "inertia" => inertia: mat3_arg, m3_out;
        "rotor_positions" => rotor_positions: rotors_arg, rotors_out;
        "rotor_directions" => rotor_directions: vec_arg, sv_out;
        "thrust_coefficients" => thrust_coefficients: vec_arg, sv_out;
        "moment_coefficients" => moment_coefficients: vec_arg, sv_out;
        "motor_time_constant_up" => motor_time_constant_up: f64_arg, f64_out;
        "motor_time_constant_down" => motor_time_constant_down: f64_arg, f64_out;
        "min_rotor_speed" => min_rotor_speed: f64_arg, f64_out;
        "max_rotor_speed" => max_rotor_speed: f64_arg, f64_out;
        "gravity" => gravity: f64_arg, f64_out;
        "linear_drag" => linear_drag: f64_arg, f64_out;
        "rotor_drag" => rotor_drag: f64_arg, f64_out;
        "body_drag_area" => body_drag_area: scalar_or_vec3_arg, sv_out;
        "air_density" => air_density: f64_arg, f64_out;
    }
}

dict_table! {
    /// `VelocityController(**gains)` and `VelocityController.gains`.
    gains for GeometricGains, "VelocityController" {
        "k_v" => k_v: scalar_or_vec3_arg, sv_out;
        "k_vi" => k_vi: scalar_or_vec3_arg, sv_out;
        "max_velocity_integral" => max_velocity_integral: f64_arg, f64_out;
        "k_r" => k_r: scalar_or_vec3_arg, sv_out;
        "k_omega" => k_omega: scalar_or_vec3_arg, sv_out;
        "max_tilt" => max_tilt: f64_arg, f64_out;
        "min_vertical_acceleration" => min_vertical_acceleration: f64_arg, f64_out;
    }
}

dict_table! {
    /// `Tricopter.state` and the state dicts of `simulate` and `VelocityController.command`.
    state for State, "state" {
        "position" => position: vec3_arg, sv_out;
        "velocity" => velocity: vec3_arg, sv_out;
        "rotation" => rotation: mat3_arg, m3_out;
        "angular_velocity" => angular_velocity: vec3_arg, sv_out;
        "rotor_speeds" => rotor_speeds: vec_arg, sv_out;
    }
}

/// Vehicle parameters from keyword arguments; missing keys keep the defaults.
/// `motor_time_constant` sets both time constants; the specific keys, if also given, win.
pub fn params_from(d: Option<&Bound<'_, PyDict>>) -> PyResult<Y6Params> {
    params_onto(Y6Params::default(), d)
}

/// `p` with the keys of `d` (`motor_time_constant` sets both time constants).
pub fn params_onto(mut p: Y6Params, d: Option<&Bound<'_, PyDict>>) -> PyResult<Y6Params> {
    let Some(d) = d else { return Ok(p) };
    if let Some(v) = d.get_item("motor_time_constant")? {
        let tau = f64_arg(&v, "motor_time_constant")?;
        p.motor_time_constant_up = tau;
        p.motor_time_constant_down = tau;
    }
    params::update(&mut p, d, &["motor_time_constant"])?;
    Ok(p)
}

/// A dict argument with str keys, or a `TypeError` naming it (`"{name} key"` for a key that
/// is not a str).
pub fn dict_arg<'a, 'py>(
    obj: &'a Bound<'py, PyAny>,
    name: &str,
) -> PyResult<&'a Bound<'py, PyDict>> {
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| type_error(name, obj, "a dict"))?;
    str_keys(d, name)?;
    Ok(d)
}

/// `Ok` if every key of `d` is a str, else a `TypeError` naming the parameter `name`: the
/// tables cannot know which argument a dict came from.
pub fn str_keys(d: &Bound<'_, PyDict>, name: &str) -> PyResult<()> {
    match d
        .keys()
        .iter()
        .find(|k| !k.is_instance_of::<pyo3::types::PyString>())
    {
        Some(k) => Err(type_error(&format!("{name} key"), &k, "a str")),
        None => Ok(()),
    }
}

/// Error for an object passed as the argument `name` while a call of its own is in progress
/// (e.g. a `Tricopter` given as `vehicle=` from a `__float__` that `Tricopter.step` runs).
pub fn busy(name: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    invalid(
        obj,
        name,
        "is in use by a call in progress (re-entrant use from a callback); pass it again \
         after that call returns"
            .into(),
    )
}

/// The `RuntimeError` for a method entered while another method of the same object runs and
/// holds it (pyo3's own says only "Already mutably borrowed", naming nothing).
fn in_use<T: PyClass>() -> PyErr {
    PyRuntimeError::new_err(format!(
        "{} is in use (re-entered from an argument's conversion while one of its methods \
         runs); call it again after that call returns",
        T::NAME
    ))
}

/// `slf` borrowed for reading, or the [`in_use`] error naming its class.
pub fn borrow<'py, T: PyClass>(slf: &Bound<'py, T>) -> PyResult<PyRef<'py, T>> {
    slf.try_borrow().map_err(|_| in_use::<T>())
}

/// `slf` borrowed for writing, or the [`in_use`] error naming its class.
pub fn borrow_mut<'py, T: PyClass<Frozen = False>>(
    slf: &Bound<'py, T>,
) -> PyResult<PyRefMut<'py, T>> {
    slf.try_borrow_mut().map_err(|_| in_use::<T>())
}

/// Keyword arguments, or the keys of a dict argument, read by name: `keywords! { /// doc,
/// Name { key, ... } }` makes `Name<'py>` with one optional raw value per key (a `None` value
/// kept as absent), its `KEYS` and readers that refuse an unknown key with the `TypeError`
/// listing them; the caller converts each value, naming it. pyo3's `#[derive(FromPyObject)]`
/// with `from_item_all` does not fit these arguments: it refuses a struct whose keys are all
/// optional, and it reports a bad value as its own `TypeError` ("failed to extract field
/// ..."), where the binding names the parameter and raises `ValueError` for a bad value.
macro_rules! keywords {
    ($(#[$doc:meta])* $vis:vis $name:ident { $($key:ident),* $(,)? }) => {
        $(#[$doc])*
        #[derive(Default)]
        $vis struct $name<'py> {
            $(pub $key: Option<::pyo3::Bound<'py, ::pyo3::PyAny>>,)*
        }

        #[allow(dead_code)]
        impl<'py> $name<'py> {
            /// The keys, in the order of the signature.
            pub const KEYS: &'static [&'static str] = &[$(stringify!($key)),*];

            /// Stores `v` under `key` (`None` keeps the default); false for an unknown key.
            pub fn set(&mut self, key: &str, v: ::pyo3::Bound<'py, ::pyo3::PyAny>) -> bool {
                let v = Some(v).filter(|v| !v.is_none());
                match key {
                    $(stringify!($key) => self.$key = v,)*
                    _ => return false,
                }
                true
            }

            /// From keyword arguments of `function` (absent: none given).
            pub fn from_dict(
                d: Option<&::pyo3::Bound<'py, ::pyo3::types::PyDict>>,
                function: &str,
            ) -> ::pyo3::PyResult<Self> {
                let mut out = Self::default();
                for (k, v) in d.into_iter().flat_map(|d| d.iter()) {
                    let key: String = k.extract()?;
                    if !out.set(&key, v) {
                        return Err($crate::python::errors::unknown_keyword(
                            function, &key, Self::KEYS,
                        ));
                    }
                }
                Ok(out)
            }

            /// From the dict argument `what` (anything else, or a key that is not a str, a
            /// `TypeError` naming it).
            pub fn read(v: &::pyo3::Bound<'py, ::pyo3::PyAny>, what: &str) -> ::pyo3::PyResult<Self> {
                Self::from_dict(Some($crate::python::convert::dict_arg(v, what)?), what)
            }
        }
    };
}
pub(crate) use keywords;

/// A `#[pyfunction]` whose keywords `[$key ...]` (each `=None` in the signature, so that
/// `inspect.signature` lists them) fill `$kw`, a [`keywords!`] struct `$kind`; `**$rest`
/// holds any other keyword for the body to check. Its docstring is the stub's
/// (`$OUT_DIR/doc/<name>.txt`).
macro_rules! keyword_function {
    ([$($key:ident)*] $kind:ident $vis:vis fn $name:ident<$py:lifetime>($($args:tt)*)
        ($($sig:tt)*) $kw:ident, $rest:ident -> $ret:ty $body:block
    ) => {
        #[doc = include_str!(concat!(env!("OUT_DIR"), "/doc/", stringify!($name), ".txt"))]
        #[::pyo3::pyfunction]
        #[pyo3(signature = ($($sig)* $($key=None,)* **$rest))]
        #[allow(clippy::too_many_arguments)]
        $vis fn $name<$py>(
            $($args)*,
            $($key: Option<::pyo3::Bound<$py, ::pyo3::PyAny>>,)*
            $rest: Option<&::pyo3::Bound<$py, ::pyo3::types::PyDict>>,
        ) -> $ret {
            #[allow(clippy::needless_update)]
            let $kw = $kind {
                $($key,)*
                ..Default::default()
            };
            $body
        }
    };
}
pub(crate) use keyword_function;

/// The records `name` that workers sent back, each decoded by `decode`; a record of another
/// build is the error naming `name` and its length.
pub fn records<T>(
    records: &[Bound<'_, pyo3::types::PyBytes>],
    name: &'static str,
    decode: impl Fn(&[u8]) -> Result<T, crate::sim::study::RecordError>,
) -> PyResult<Vec<T>> {
    let one = |r: &Bound<'_, pyo3::types::PyBytes>| {
        let bytes = r.as_bytes();
        decode(bytes).map_err(|e| e.named(name, bytes.len()).into())
    };
    records.iter().map(one).collect()
}

/// [`int_arg`] of an optional argument; absent or `None` is `None`.
pub fn opt_int_arg<'a, 'py: 'a>(
    v: impl Into<Option<&'a Bound<'py, PyAny>>>,
    name: &'static str,
    lo: u64,
    hi: u64,
) -> PyResult<Option<u64>> {
    v.into()
        .filter(|v| !v.is_none())
        .map(|v| int_arg(v, name, lo, hi))
        .transpose()
}

/// An int argument in `lo..=hi`: `TypeError` if not an int, `ValueError` naming it if out of
/// range.
pub fn int_arg(v: &Bound<'_, PyAny>, name: &'static str, lo: u64, hi: u64) -> PyResult<u64> {
    if !v.is_instance_of::<pyo3::types::PyInt>() || v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(type_error(name, v, "an int"));
    }
    let out = || -> PyErr {
        crate::error::ParamError::formatted(
            name,
            repr(v),
            crate::error::Expected::IntegerIn(lo, hi),
        )
        .into()
    };
    let n = v.extract::<u64>().map_err(|_| out())?;
    if n < lo || n > hi {
        return Err(out());
    }
    Ok(n)
}
