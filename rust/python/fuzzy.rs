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

/// The fuzzy map phi(s1, s2) of the Table I controller, eqs. (11) and (14), in closed form.
///
/// The centre of the type-reduced interval of eq. (12), computed piecewise over the regions of eq.
/// (13); the same values as :class:`FuzzySystem` with Table I rules, without the Karnik-Mendel
/// search. All the inputs broadcast together like the inputs of a numpy ufunc (scalars, lists,
/// arrays of any real dtype).
///
/// Parameters
/// ----------
/// s1, s2 : array_like
///     The normalised inputs of the controller (dimensionless): the scaled error and its rate,
///     saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
/// alpha1, alpha2 : array_like
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.
///
/// Returns
/// -------
/// numpy.float64 or numpy.ndarray of float64
///     phi in [-1, 1] (dimensionless), of the broadcast shape; a numpy scalar when every input
///     is a scalar.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers (strings, complex, objects, ...), naming it.
/// ValueError
///     If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
///     do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
///     the input and showing its value or shape.
/// MemoryError
///     If the output cannot be allocated (before any work).
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> round(float(it2fpid.fuzzy_map(0.5, 0.2, 0.5, 0.5)), 6)
/// 0.564935
/// >>> it2fpid.fuzzy_map([0.5, -0.5], 0.2, 0.5, 0.5).round(4).tolist()
/// [0.5649, -0.3409]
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

/// The type-reduced interval (yl, yr) of eq. (12) for the Table I controller, in closed form.
///
/// phi of :func:`fuzzy_map` is its centre, eq. (11). All the inputs broadcast together like the
/// inputs of a numpy ufunc (scalars, lists, arrays of any real dtype).
///
/// Parameters
/// ----------
/// s1, s2 : array_like
///     The normalised inputs of the controller (dimensionless): the scaled error and its rate,
///     saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
/// alpha1, alpha2 : array_like
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.
///
/// Returns
/// -------
/// yl, yr : numpy.float64 or numpy.ndarray of float64
///     The left and right ends of the interval (dimensionless, yl <= yr), each of the broadcast
///     shape; numpy scalars when every input is a scalar.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers (strings, complex, objects, ...), naming it.
/// ValueError
///     If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
///     do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
///     the input and showing its value or shape.
/// MemoryError
///     If the output cannot be allocated (before any work).
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> yl, yr = it2fpid.type_reduce(0.5, 0.2, 0.5, 0.5)
/// >>> round(float(yl), 6), round(float(yr), 6)
/// (0.272727, 0.857143)
#[pyfunction]
#[pyo3(signature = (s1, s2, alpha1, alpha2))]
pub fn type_reduce<'py>(
    py: Python<'py>,
    s1: &Bound<'py, PyAny>,
    s2: &Bound<'py, PyAny>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let out = over_plane(
        py,
        "type_reduce",
        [s1, s2, alpha1, alpha2],
        closed_form::type_reduce,
    )?;
    pair_to_py(py, out)
}

/// The region of eq. (13) each input pair lies in: 1, 2 or 3 for Omega1, Omega2, Omega3.
///
/// The regions are bounded by the switching contours of eq. (17) (see :func:`contours`); on each,
/// phi has its own closed form. All the inputs broadcast together like the inputs of a numpy ufunc
/// (scalars, lists, arrays of any real dtype).
///
/// Parameters
/// ----------
/// s1, s2 : array_like
///     The normalised inputs of the controller (dimensionless): the scaled error and its rate,
///     saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
/// alpha1, alpha2 : array_like
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.
///
/// Returns
/// -------
/// numpy.int8 or numpy.ndarray of int8
///     1, 2 or 3, of the broadcast shape; 0 where an input is NaN. A numpy scalar when every
///     input is a scalar.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers (strings, complex, objects, ...), naming it.
/// ValueError
///     If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
///     do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
///     the input and showing its value or shape.
/// MemoryError
///     If the output cannot be allocated (before any work).
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> it2fpid.region([0.1, 0.5, 0.9], 0.05, 0.5, 0.5).tolist()
/// [3, 3, 3]
#[pyfunction]
#[pyo3(signature = (s1, s2, alpha1, alpha2))]
pub fn region<'py>(
    py: Python<'py>,
    s1: &Bound<'py, PyAny>,
    s2: &Bound<'py, PyAny>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let out: Mapped<'_, i8> = over_plane(py, "region", [s1, s2, alpha1, alpha2], |x, y, fou| {
        closed_form::region(x, y, fou).map_or(0i8, |r| r as i8)
    })?;
    to_py(py, out)
}

/// The switching contours (omega12(s1), omega23(s1)) of eq. (17), corrected.
///
/// The printed omega12 has its two branches swapped; this is the corrected one (the printed
/// form is kept in the core, ``it2fpid::fuzzy::printed``, for the tests that show where it
/// fails). Inputs broadcast like the inputs of a numpy ufunc.
///
/// Parameters
/// ----------
/// s1 : array_like
///     The first normalised input (dimensionless), saturated to [-1, 1]. Any real dtype.
/// alpha1, alpha2 : array_like
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150.
///
/// Returns
/// -------
/// omega12, omega23 : numpy.float64 or numpy.ndarray of float64
///     The s2 values (dimensionless) of the contour between Omega1 and Omega2 and of the one
///     between Omega2 and Omega3, each of the broadcast shape; numpy scalars when every input
///     is a scalar.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers (strings, complex, objects, ...), naming it.
/// ValueError
///     If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
///     do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
///     the input and showing its value or shape.
/// MemoryError
///     If the output cannot be allocated (before any work).
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> w12, w23 = it2fpid.contours(0.5, 0.5, 0.5)
/// >>> round(float(w12), 6), round(float(w23), 6)
/// (-0.8, -0.2)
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

/// The gradient (dphi/ds1, dphi/ds2) of the fuzzy map of :func:`fuzzy_map`, eq. (14).
///
/// Exact where phi is differentiable; NaN on its kink set (the axes, the edges |s| = 1 and the
/// switching contours of eq. (17)), 0 for a saturated input. All the inputs broadcast together like
/// the inputs of a numpy ufunc (scalars, lists, arrays of any real dtype).
///
/// Parameters
/// ----------
/// s1, s2 : array_like
///     The normalised inputs of the controller (dimensionless): the scaled error and its rate,
///     saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
/// alpha1, alpha2 : array_like
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.
///
/// Returns
/// -------
/// dphi_ds1, dphi_ds2 : numpy.float64 or numpy.ndarray of float64
///     The partial derivatives (dimensionless), each of the broadcast shape; numpy scalars when
///     every input is a scalar.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers (strings, complex, objects, ...), naming it.
/// ValueError
///     If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
///     do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
///     the input and showing its value or shape.
/// MemoryError
///     If the output cannot be allocated (before any work).
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> g1, g2 = it2fpid.gradient(0.5, 0.2, 0.5, 0.5)
/// >>> round(float(g1), 6), round(float(g2), 6)
/// (0.53466, 0.334163)
#[pyfunction]
#[pyo3(signature = (s1, s2, alpha1, alpha2))]
pub fn gradient<'py>(
    py: Python<'py>,
    s1: &Bound<'py, PyAny>,
    s2: &Bound<'py, PyAny>,
    alpha1: &Bound<'py, PyAny>,
    alpha2: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let out = over_plane(
        py,
        "gradient",
        [s1, s2, alpha1, alpha2],
        closed_form::gradient,
    )?;
    pair_to_py(py, out)
}

/// The aggressiveness of eq. (18): the slope of phi at the origin along the diagonal.
///
/// (sqrt(2)/2)(a + 1/a) with a = alpha1 * alpha2; sqrt(2) for the type-1 controller
/// (a = 1), larger for smaller a. Inputs broadcast like the inputs of a numpy ufunc.
///
/// Parameters
/// ----------
/// alpha1, alpha2 : array_like
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150.
///
/// Returns
/// -------
/// numpy.float64 or numpy.ndarray of float64
///     The slope (dimensionless, >= sqrt(2)), of the broadcast shape; a numpy scalar when both
///     inputs are scalars.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers, naming it.
/// ValueError
///     If an alpha is outside (0, 1] or NaN, or the shapes do not broadcast, naming it.
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> round(float(it2fpid.aggressiveness(0.5, 0.5)), 6)
/// 3.005204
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

/// The inverse of eq. (18): the product alpha1 * alpha2 that gives an aggressiveness.
///
/// The root a in (0, 1] of (sqrt(2)/2)(a + 1/a) = value; any alpha1, alpha2 in (0, 1] with
/// that product design a controller of that slope at the origin. Broadcasts like a ufunc.
///
/// Parameters
/// ----------
/// value : array_like
///     The aggressiveness (dimensionless), each element at least sqrt(2).
///
/// Returns
/// -------
/// numpy.float64 or numpy.ndarray of float64
///     The product in (0, 1], of the shape of ``value``; a numpy scalar for a scalar.
///
/// Raises
/// ------
/// TypeError
///     If ``value`` is not real numbers.
/// ValueError
///     If an element is below sqrt(2) or NaN, naming ``value`` and showing it.
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> a = it2fpid.alpha_product_for_aggressiveness(2.0)
/// >>> round(float(a), 6)
/// 0.414214
/// >>> round(float(it2fpid.aggressiveness(a, 1.0)), 12)
/// 2.0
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

/// The type-reduced interval (yl, yr) of eq. (12) for any rules, by exact Karnik-Mendel.
///
/// The optimum over every switch point of the rules sorted by consequent, not an iterate:
/// ``yl`` is the least and ``yr`` the greatest weighted mean of the consequents with weights
/// within the firing intervals. Exact over the whole float range (subnormal to the largest
/// float64). Large calls run without the GIL and answer Ctrl-C (KeyboardInterrupt).
///
/// Parameters
/// ----------
/// lower, upper : array_like
///     The lower and upper firing degrees of eq. (5), 1-D of one length, with
///     0 <= lower <= upper < inf; any order of the rules.
/// consequents : array_like
///     The singleton consequent of each rule (finite), 1-D of the same length.
///
/// Returns
/// -------
/// (float, float)
///     yl <= yr, within the consequents of the rules that fire.
///
/// Raises
/// ------
/// TypeError
///     If an input is not real numbers, naming it.
/// ValueError
///     If the inputs are not 1-D of one length, if an interval or a consequent is invalid
///     (naming the rule), or if no rule fires (every upper degree 0).
/// MemoryError
///     If the rules cannot be gathered into memory.
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> yl, yr = it2fpid.karnik_mendel([0.2, 0.5], [0.6, 1.0], [-1.0, 1.0])
/// >>> round(yl, 6), round(yr, 6)
/// (-0.090909, 0.666667)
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

/// The general double-input interval type-2 fuzzy system of Section II.
///
/// An (n2, n1) grid of singleton consequents (rows follow sigma2, columns sigma1, as Table I is
/// printed) over triangular IT2 partitions of each input (eqs. 6-10), product t-norm firing
/// intervals (eq. 5), exact Karnik-Mendel type reduction (eq. 12) and the centre output
/// (eq. 11). With the default rules it is the Table I controller, whose output
/// :func:`fuzzy_map` gives in closed form. Immutable; picklable.
///
/// Parameters
/// ----------
/// rules : array_like, optional
///     The consequent grid, 2-D of shape (n2, n1), each finite; default None, Table I (3 x 3).
/// alpha1, alpha2 : float, optional
///     The heights of the lower membership functions of eq. (10), each in (0, 1], their
///     product at least 1e-150; default 1.0 (None too), the type-1 sets.
/// cores1, cores2 : array_like, optional
///     Keyword only. The cores of the n1 (n2) sets of each input (dimensionless), 1-D,
///     finite and strictly increasing, one per column (row) of ``rules``; default None,
///     evenly spaced on [-1, 1].
///
/// Raises
/// ------
/// TypeError
///     If an argument is of a wrong type (an alpha that is an array, say), naming it.
/// ValueError
///     If a value is invalid (an alpha outside (0, 1], a grid that is not 2-D, cores of the
///     wrong length or order), naming the argument and showing the value.
///
/// Examples
/// --------
/// >>> import it2fpid
/// >>> fs = it2fpid.FuzzySystem(None, 0.5, 0.5)
/// >>> round(float(fs.evaluate(0.5, 0.2)), 6)
/// 0.564935
/// >>> fs.rules.shape
/// (3, 3)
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

    /// The height of the lower membership functions of the first input, eq. (10).
    #[getter]
    fn alpha1(&self) -> f64 {
        self.inner.fou().alpha1()
    }

    /// The height of the lower membership functions of the second input, eq. (10).
    #[getter]
    fn alpha2(&self) -> f64 {
        self.inner.fou().alpha2()
    }

    /// The consequent grid, shape (n2, n1): rows sigma2, columns sigma1.
    #[getter]
    fn rules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner.rules();
        array_to_py(py, &[r.n2(), r.n1()], r.consequents().to_vec())
    }

    /// The cores of the sets of the first input (dimensionless), strictly increasing.
    #[getter]
    fn cores1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.inner.sets1().cores();
        array_to_py(py, &[c.len()], c.to_vec())
    }

    /// The cores of the sets of the second input (dimensionless), strictly increasing.
    #[getter]
    fn cores2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.inner.sets2().cores();
        array_to_py(py, &[c.len()], c.to_vec())
    }

    /// The output phi = (yl + yr) / 2 of eq. (11), by exact Karnik-Mendel (eq. 12).
    ///
    /// Parameters
    /// ----------
    /// s1, s2 : array_like
    ///     The normalised inputs (dimensionless), saturated to [-1, 1]; they broadcast together
    ///     like the inputs of a numpy ufunc. NaN gives NaN.
    ///
    /// Returns
    /// -------
    /// numpy.float64 or numpy.ndarray of float64
    ///     phi, of the broadcast shape; a numpy scalar when both inputs are scalars.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     If an input is not real numbers, naming it.
    /// ValueError
    ///     If the shapes do not broadcast or the output would be too big.
    ///
    /// Examples
    /// --------
    /// >>> import it2fpid
    /// >>> fs = it2fpid.FuzzySystem()
    /// >>> fs.evaluate([0.0, 1.0], 0.0).tolist()
    /// [0.0, 1.0]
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

    /// The type-reduced interval (yl, yr) of eq. (12), by exact Karnik-Mendel.
    ///
    /// Parameters
    /// ----------
    /// s1, s2 : array_like
    ///     The normalised inputs (dimensionless), saturated to [-1, 1]; they broadcast together
    ///     like the inputs of a numpy ufunc.
    ///
    /// Returns
    /// -------
    /// yl, yr : numpy.float64 or numpy.ndarray of float64
    ///     The ends of the interval (yl <= yr), each of the broadcast shape; numpy scalars when
    ///     both inputs are scalars.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     If an input is not real numbers, naming it.
    /// ValueError
    ///     If the shapes do not broadcast or the output would be too big.
    ///
    /// Examples
    /// --------
    /// >>> import it2fpid
    /// >>> yl, yr = it2fpid.FuzzySystem(None, 0.5, 0.5).type_reduce(0.5, 0.2)
    /// >>> round(float(yl), 6), round(float(yr), 6)
    /// (0.272727, 0.857143)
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

    /// The firing intervals (lower, upper) of eq. (5) of every rule.
    ///
    /// Parameters
    /// ----------
    /// s1, s2 : array_like
    ///     The normalised inputs (dimensionless), saturated to [-1, 1]; they broadcast together
    ///     like the inputs of a numpy ufunc.
    ///
    /// Returns
    /// -------
    /// lower, upper : numpy.ndarray of float64
    ///     The product t-norm firing degrees, in [0, 1], each of shape
    ///     ``broadcast(s1, s2).shape + (n2, n1)``, laid out like ``rules``.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     If an input is not real numbers, naming it.
    /// ValueError
    ///     If the shapes do not broadcast or the outputs would have more than 2**60 - 1 elements
    ///     each (counted before any work).
    /// MemoryError
    ///     If the outputs cannot be allocated.
    ///
    /// Examples
    /// --------
    /// >>> import it2fpid
    /// >>> lower, upper = it2fpid.FuzzySystem(None, 0.5, 0.5).firing(0.5, 0.2)
    /// >>> lower.shape, round(float(lower[1, 1]), 6), round(float(upper[1, 1]), 6)
    /// ((3, 3), 0.1, 0.4)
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

    /// The constructor arguments, for pickling and copying (the system has no memory).
    #[pyo3(signature = ())]
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, pyo3::types::PyTuple>,
        Bound<'py, pyo3::types::PyDict>,
    )> {
        let args = (self.rules(py)?, self.alpha1(), self.alpha2()).into_pyobject(py)?;
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("cores1", self.cores1(py)?)?;
        kwargs.set_item("cores2", self.cores2(py)?)?;
        Ok((args, kwargs))
    }

    /// The grid's size, the alphas and the cores.
    fn __repr__(&self) -> String {
        let r = self.inner.rules();
        format!(
            "FuzzySystem(rules=<{}x{} grid>, alpha1={}, alpha2={}, cores1={:?}, cores2={:?})",
            r.n2(),
            r.n1(),
            self.inner.fou().alpha1(),
            self.inner.fou().alpha2(),
            self.inner.sets1().cores(),
            self.inner.sets2().cores()
        )
    }
}
