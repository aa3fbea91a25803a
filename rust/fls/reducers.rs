//! Type reducers of interval type-2 TSK systems (centre-of-sets): the exact interval of
//! eq. (12) of the seed paper, the iterative Karnik-Mendel family that searches for its switch
//! points, and three closed forms that approximate it.
//!
//! Every reducer works on the rules that fire (upper degree > 0), sorted by consequent, and
//! each side separately: `y_l` from the left ends of the consequents, `y_r` from the right
//! ends (the same values for crisp consequents). With `f_i <= F_i` the lower and upper firing
//! degrees and `c_1 <= ... <= c_N` the consequents of the firing rules,
//!
//! * `exact`: `y_l = min_L (sum_{i<=L} F_i c_i + sum_{i>L} f_i c_i) / (sum_{i<=L} F_i +
//!   sum_{i>L} f_i)` over every switch point `L`, `y_r` the maximum with the roles of `f` and
//!   `F` swapped; one sort, every switch point scanned, safe over the whole float range (it is
//!   [`crate::fuzzy::type_reduction::km_sorted`], the fuzzy core's).
//! * `km`: Karnik and Mendel, "Centroid of a type-2 fuzzy set", Information Sciences 132
//!   (2001) 195-220; the iteration of Mendel, *Uncertain Rule-Based Fuzzy Logic Systems*
//!   (2001), Sec. 9.5: start from `theta_i = (f_i + F_i) / 2`, find `k` with
//!   `c_k <= y <= c_{k+1}`, recompute `y` with the switch at `k`, stop when `k` repeats.
//! * `ekm`: Wu and Mendel, "Enhanced Karnik-Mendel algorithms", IEEE TFS 17(4) (2009)
//!   923-934: start at `k = round(N / 2.4)` (`y_l`) and `round(N / 1.7)` (`y_r`) and update
//!   the sums by the rules between the old and the new switch point only (the final value is
//!   summed afresh at the final switch point: the updates subtract and can lose digits).
//! * `iasc`: Duran, Bernal and Melgarejo, "Improved iterative algorithm for computing the
//!   generalized centroid of an interval type-2 fuzzy set", NAFIPS 2008: add one rule's
//!   `F_i - f_i` at a time from the all-lower sums, stop when the mean stops improving.
//! * `eiasc`: Wu and Nie, "Comparison and practical implementation of type-reduction
//!   algorithms for type-2 fuzzy sets and systems", FUZZ-IEEE 2011: the same walk, stopped as
//!   soon as `y_l <= c_{L+1}` (`y_r >= c_R`).
//! * `wm`: Wu and Mendel, "Uncertainty bounds and their use in the design of interval type-2
//!   fuzzy logic systems", IEEE TFS 10(5) (2002) 622-639, eqs. (14)-(21): inner bounds
//!   `min(y^(0), y^(N))` for `y_l` and `max(y^(0), y^(N))` for `y_r` (the type-1 outputs
//!   of all-lower and all-upper weights), outer bounds from them; `y_l` and `y_r` are the
//!   midpoints of their bounds.
//! * `nt`: Nie and Tan, "Towards an efficient type-reduction method for interval type-2 fuzzy
//!   logic systems", FUZZ-IEEE 2008: `y = sum (f_i + F_i) c_i / sum (f_i + F_i)`.
//! * `bmm`: Begian, Melek and Mendel, "Parametrized design of interval type-2 fuzzy logic
//!   systems", FUZZ-IEEE 2008: `y = m sum f_i c_i / sum f_i + n sum F_i c_i / sum F_i`.
//!
//! `nt` and `bmm` give a point: applied to each end of the consequents they give two values,
//! returned as the interval (equal for crisp consequents), the output their midpoint.
//!
//! # The degenerate cases, the same for every reducer
//! * No rule fires (every upper degree 0): [`FlsError::NoRuleFires`], never NaN.
//! * Every firing rule has the same consequent on a side (one firing rule, say): that side is
//!   exactly that consequent (its bounds too).
//! * Ties among consequents: any order of tied rules gives the same value; the sort is stable.
//! * Zero lower degrees: well defined for `exact` and the KM family (the walks never divide by
//!   an empty sum); `wm`, and `bmm` with `m != 0`, need `sum f_i > 0` and return
//!   [`FlsError::ZeroLowerFiring`] otherwise.
//! * Rules that do not fire contribute nothing and are left out before the reduction.
//!
//! The iterative and closed-form reducers compute in plain floating point (sums of products)
//! and assume degrees and consequents well inside the float range; `exact` keeps its
//! guarantees over the whole range.
use std::str::FromStr;

use super::error::FlsError;
use crate::error::{Expected, ParamError, UnknownName};
use crate::float::{ilogb, pow2};
use crate::fuzzy::type_reduction::{centre, km_sorted, Firing};

/// The reducers' names, in the order of the module documentation.
pub const REDUCER_NAMES: &[&str] = &["exact", "km", "ekm", "iasc", "eiasc", "wm", "nt", "bmm"];

/// A type reducer (see the module documentation for each one's reference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reducer {
    /// Every switch point scanned after one sort.
    Exact,
    /// Karnik-Mendel (2001).
    Km,
    /// Enhanced Karnik-Mendel, Wu and Mendel (2009).
    Ekm,
    /// Iterative algorithm with stop condition, Duran et al. (2008).
    Iasc,
    /// Enhanced IASC, Wu and Nie (2011).
    Eiasc,
    /// Wu-Mendel uncertainty bounds (2002).
    Wm,
    /// Nie-Tan closed form (2008).
    Nt,
    /// Begian-Melek-Mendel, `m` times the lower and `n` times the upper type-1 output.
    Bmm {
        /// Weight of the lower-degree output.
        m: f64,
        /// Weight of the upper-degree output.
        n: f64,
    },
}

impl FromStr for Reducer {
    type Err = UnknownName;

    /// A reducer by name; `bmm` with its default `m = n = 0.5`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "exact" => Reducer::Exact,
            "km" => Reducer::Km,
            "ekm" => Reducer::Ekm,
            "iasc" => Reducer::Iasc,
            "eiasc" => Reducer::Eiasc,
            "wm" => Reducer::Wm,
            "nt" => Reducer::Nt,
            "bmm" => Reducer::Bmm { m: 0.5, n: 0.5 },
            _ => return Err(UnknownName::one_of(s, REDUCER_NAMES)),
        })
    }
}

impl Reducer {
    /// The reducer's name.
    pub fn name(&self) -> &'static str {
        match self {
            Reducer::Exact => "exact",
            Reducer::Km => "km",
            Reducer::Ekm => "ekm",
            Reducer::Iasc => "iasc",
            Reducer::Eiasc => "eiasc",
            Reducer::Wm => "wm",
            Reducer::Nt => "nt",
            Reducer::Bmm { .. } => "bmm",
        }
    }

    /// `bmm` with weights `m` and `n` (finite, `>= 0`); the name `"bmm"` gives 0.5 and 0.5.
    pub fn bmm(m: f64, n: f64) -> Result<Self, ParamError> {
        for (name, v) in [("m", m), ("n", n)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ParamError::new(name, v, Expected::NonNegative));
            }
        }
        Ok(Reducer::Bmm { m, n })
    }

    /// Whether the reducer's interval is the exact one (to rounding).
    pub fn is_exact(&self) -> bool {
        matches!(
            self,
            Reducer::Exact | Reducer::Km | Reducer::Ekm | Reducer::Iasc | Reducer::Eiasc
        )
    }
}

/// One end of the type-reduced interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct End {
    /// The value.
    pub y: f64,
    /// The switch point, for `exact` and the KM family: for `y_l` the number of firing rules
    /// (sorted by consequent) at their upper degree, the first ones; for `y_r` the number at
    /// their lower degree, the first ones. `c_L <= y_l <= c_{L+1}` (1-based), likewise for
    /// `y_r`.
    pub switch: Option<usize>,
    /// For `wm`: (outer, inner) bound of `y_l`, or (inner, outer) of `y_r`: `lo <= y <= hi`
    /// of the exact end.
    pub bounds: Option<(f64, f64)>,
}

impl End {
    fn plain(y: f64) -> Self {
        End {
            y,
            switch: None,
            bounds: None,
        }
    }
}

/// Which end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

/// The result of [`reduce`]: the interval, the output and each end's details.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Reduced {
    /// Left end of the type-reduced interval.
    pub y_l: f64,
    /// Right end.
    pub y_r: f64,
    /// The output: the midpoint of `[y_l, y_r]`.
    pub y: f64,
    /// Switch point of `y_l` (see [`End::switch`]), `None` for the closed forms.
    pub switch_l: Option<usize>,
    /// Switch point of `y_r`.
    pub switch_r: Option<usize>,
    /// `wm` only: `(outer, inner)` bounds of the exact `y_l`.
    pub bounds_l: Option<(f64, f64)>,
    /// `wm` only: `(inner, outer)` bounds of the exact `y_r`.
    pub bounds_r: Option<(f64, f64)>,
}

/// Reduce firing intervals `[lower_i, upper_i]` with consequents `[left_i, right_i]` (crisp
/// when equal) in any order. Validates every rule, leaves out those that do not fire, sorts
/// (stably) and calls [`reduce_sorted`].
pub fn reduce(
    reducer: Reducer,
    lower: &[f64],
    upper: &[f64],
    left: &[f64],
    right: &[f64],
) -> Result<Reduced, FlsError> {
    let n = lower.len();
    if upper.len() != n || left.len() != n || right.len() != n {
        return Err(ParamError::formatted(
            "lower, upper, consequents",
            format!(
                "lengths {n}, {}, {}, {}",
                upper.len(),
                left.len(),
                right.len()
            ),
            Expected::Custom("must have one entry per rule".into()),
        )
        .into());
    }
    let mut l = Vec::new();
    let mut r = Vec::new();
    for i in 0..n {
        let (f, u) = (lower[i], upper[i]);
        if !(f >= 0.0 && f <= u && u.is_finite()) {
            return Err(FlsError::BadFiring {
                index: i,
                lower: f,
                upper: u,
            });
        }
        let (a, b) = (left[i], right[i]);
        if !(a.is_finite() && b.is_finite() && a <= b) {
            return Err(FlsError::BadConsequent {
                index: i,
                left: a,
                right: b,
            });
        }
        if u > 0.0 {
            l.push(Firing {
                lower: f,
                upper: u,
                consequent: a,
            });
            r.push(Firing {
                lower: f,
                upper: u,
                consequent: b,
            });
        }
    }
    let key = |x: &Firing, y: &Firing| x.consequent.total_cmp(&y.consequent);
    l.sort_by(key);
    let crisp = left == right;
    if !crisp {
        r.sort_by(key);
    }
    let (el, er) = reduce_sorted(reducer, &mut l, (!crisp).then_some(&mut r[..]))?;
    Ok(Reduced {
        y_l: el.y,
        y_r: er.y,
        y: centre(el.y, er.y),
        switch_l: el.switch,
        switch_r: er.switch,
        bounds_l: el.bounds,
        bounds_r: er.bounds,
    })
}

/// The two ends from firing rules already validated, every upper degree > 0, sorted by
/// consequent: `left` by the left ends, `right` (`None`: the same rules, crisp consequents)
/// by the right ends; allocates nothing. A TSK system's evaluation takes
/// [`reduce_sorted_values`], the ends' values alone.
///
/// For every reducer but `exact` (which scales its own way) the degrees are first multiplied
/// in place by the power of two that puts the largest upper degree in [1/2, 1) when it is
/// smaller: exact, and every reducer is invariant to a common factor of the degrees, so only
/// the range changes (tiny and subnormal degrees no longer underflow their products).
pub fn reduce_sorted(
    reducer: Reducer,
    left: &mut [Firing],
    right: Option<&mut [Firing]>,
) -> Result<(End, End), FlsError> {
    if left.is_empty() {
        return Err(FlsError::NoRuleFires { point: 0 });
    }
    let mut right = right;
    if reducer != Reducer::Exact {
        let w = left.iter().fold(0.0f64, |m, x| m.max(x.upper));
        // 2^e in one factor, or two when w is subnormal (e up to 1074)
        let e = -(ilogb(w) + 1);
        let (f1, f2) = if e > 1023 {
            (pow2(1023), pow2(e - 1023))
        } else {
            (pow2(e), 1.0)
        };
        // up only: exact, where a scale down would round subnormal degrees away
        if e > 0 {
            for x in left
                .iter_mut()
                .chain(right.iter_mut().flat_map(|r| r.iter_mut()))
            {
                x.lower = x.lower * f1 * f2;
                x.upper = x.upper * f1 * f2;
            }
        }
    }
    let left: &[Firing] = left;
    let right: Option<&[Firing]> = right.map(|r| &*r);
    if reducer == Reducer::Exact {
        // one scan gives both ends of one list
        let (yl, yr) = exact_ends(left, right);
        let r = right.unwrap_or(left);
        // one consequent: every switch point gives it; the convention of `end`
        let kl = if one_consequent(left) {
            left.len()
        } else {
            switch_at(left, yl)
        };
        let kr = if one_consequent(r) {
            0
        } else {
            switch_at(r, yr)
        };
        return Ok((
            End {
                y: yl,
                switch: Some(kl),
                bounds: None,
            },
            End {
                y: yr,
                switch: Some(kr),
                bounds: None,
            },
        ));
    }
    Ok((
        end(reducer, left, Side::Left)?,
        end(reducer, right.unwrap_or(left), Side::Right)?,
    ))
}

/// The values of [`reduce_sorted`]'s two ends alone, `(y_l, y_r)`: for `exact` without the
/// search for the switch points, which an evaluation does not need.
pub fn reduce_sorted_values(
    reducer: Reducer,
    left: &mut [Firing],
    right: Option<&mut [Firing]>,
) -> Result<(f64, f64), FlsError> {
    if reducer != Reducer::Exact {
        let (l, r) = reduce_sorted(reducer, left, right)?;
        return Ok((l.y, r.y));
    }
    if left.is_empty() {
        return Err(FlsError::NoRuleFires { point: 0 });
    }
    Ok(exact_ends(left, right.map(|r| &*r)))
}

/// `exact`'s `(y_l, y_r)`: of one list, or `y_l` of `left` and `y_r` of `right`.
fn exact_ends(left: &[Firing], right: Option<&[Firing]>) -> (f64, f64) {
    match right {
        None => exact(left),
        Some(r) => (exact(left).0, exact(r).1),
    }
}

fn exact(rules: &[Firing]) -> (f64, f64) {
    // non-empty, validated, firing: km_sorted always has a value
    km_sorted(rules).unwrap_or((f64::NAN, f64::NAN))
}

/// The switch point of an end of value `y` over sorted consequents: the rules with `c_i <= y`
/// (a rule whose consequent equals `y` weighs nothing either way), at least 1 and at most
/// `N - 1` when `N >= 2`.
fn switch_at(rules: &[Firing], y: f64) -> usize {
    let n = rules.len();
    let k = rules.partition_point(|r| r.consequent <= y);
    if n < 2 {
        n
    } else {
        k.clamp(1, n - 1)
    }
}

/// Every firing rule has the same consequent.
fn one_consequent(rules: &[Firing]) -> bool {
    rules[0].consequent == rules[rules.len() - 1].consequent
}

fn end(reducer: Reducer, r: &[Firing], side: Side) -> Result<End, FlsError> {
    if one_consequent(r) {
        let c = r[0].consequent;
        let (switch, bounds) = match reducer {
            Reducer::Wm => (None, Some((c, c))),
            Reducer::Nt | Reducer::Bmm { .. } => (None, None),
            _ => (Some(if side == Side::Left { r.len() } else { 0 }), None),
        };
        return Ok(End {
            y: c,
            switch,
            bounds,
        });
    }
    Ok(match reducer {
        Reducer::Exact => {
            let (yl, yr) = exact(r);
            let y = if side == Side::Left { yl } else { yr };
            End {
                y,
                switch: Some(switch_at(r, y)),
                bounds: None,
            }
        }
        Reducer::Km => with_switch(km(r, side)),
        Reducer::Ekm => with_switch(ekm(r, side)),
        Reducer::Iasc => with_switch(iasc(r, side)),
        Reducer::Eiasc => with_switch(eiasc(r, side)),
        Reducer::Wm => wm(r, side)?,
        Reducer::Nt => {
            let (mut a, mut b) = (0.0, 0.0);
            for x in r {
                let w = x.lower + x.upper;
                a += w * x.consequent;
                b += w;
            }
            End::plain(clamp(a / b, r))
        }
        Reducer::Bmm { m, n } => {
            let (lower, upper) = type1_outputs(r);
            let lo = if m == 0.0 {
                0.0
            } else {
                m * lower.ok_or(FlsError::ZeroLowerFiring {
                    reducer: "bmm",
                    point: 0,
                })?
            };
            End::plain(lo + n * upper)
        }
    })
}

fn with_switch((y, k): (f64, usize)) -> End {
    End {
        y,
        switch: Some(k),
        bounds: None,
    }
}

/// A convex combination of the consequents, kept inside their range against rounding.
fn clamp(y: f64, r: &[Firing]) -> f64 {
    y.clamp(r[0].consequent, r[r.len() - 1].consequent)
}

/// `y` with the first `k` rules at one degree and the rest at the other: for `y_l` the first
/// at their upper degree, for `y_r` at their lower degree.
fn at_switch(r: &[Firing], k: usize, side: Side) -> f64 {
    let (a, b) = sums_at(r, k, side);
    a / b
}

/// The numerator and the denominator of [`at_switch`].
fn sums_at(r: &[Firing], k: usize, side: Side) -> (f64, f64) {
    let (mut a, mut b) = (0.0, 0.0);
    for (i, x) in r.iter().enumerate() {
        let w = if (i < k) == (side == Side::Left) {
            x.upper
        } else {
            x.lower
        };
        a += w * x.consequent;
        b += w;
    }
    (a, b)
}

/// `k` in `1..=N-1` with `c_k <= y <= c_{k+1}` (1-based), clamped (rounding can put `y` an
/// ulp outside the consequents). Rules whose consequent equals `y` take their lower degree on
/// both sides (`y_l`: the first `k` are the rules with `c_i < y`; `y_r`: the first `k`, at
/// their lower degree, those with `c_i <= y`). Their degree does not change `y`, so either
/// choice is a valid switch point; this one keeps a rounded `y` that lands on a consequent
/// from holding the iteration at a false fixed point (a rule of upper degree 1e-308 beside
/// ones of degree 1: the mean rounds to the next consequent, which at its upper degree would
/// stop the search there).
fn find_k(r: &[Firing], y: f64, side: Side) -> usize {
    let k = match side {
        Side::Left => r.partition_point(|x| x.consequent < y),
        Side::Right => r.partition_point(|x| x.consequent <= y),
    };
    k.clamp(1, r.len() - 1)
}

/// Karnik-Mendel: `N >= 2` sorted firing rules, not all of one consequent. Every iterate's
/// denominator holds `F_1` (left) or `F_N` (right), both > 0. Converges in at most `N`
/// iterations (Mendel 2001); the cap only guards the loop.
fn km(r: &[Firing], side: Side) -> (f64, usize) {
    let (mut a, mut b) = (0.0, 0.0);
    for x in r {
        let theta = 0.5 * (x.lower + x.upper);
        a += theta * x.consequent;
        b += theta;
    }
    let mut k = find_k(r, a / b, side);
    let mut y = at_switch(r, k, side);
    for _ in 0..=r.len() {
        let next = find_k(r, y, side);
        if next == k {
            break;
        }
        let t = at_switch(r, next, side);
        // in exact arithmetic every step improves (the monotone convergence of Mendel 2001, Sec. 9.5); a rounded
        // mean that lands on a consequent can point one step back, to a worse switch point,
        // and the two would alternate: keep the better one
        if worse(t, y, side) {
            break;
        }
        (y, k) = (t, next);
    }
    (y, k)
}

/// `t` is a worse end than `y`: larger for `y_l`, smaller for `y_r`.
fn worse(t: f64, y: f64, side: Side) -> bool {
    match side {
        Side::Left => t > y,
        Side::Right => t < y,
    }
}

/// Enhanced Karnik-Mendel (Wu and Mendel 2009, Table II), 1-based indices of the paper
/// mapped to the first `k` rules.
fn ekm(r: &[Firing], side: Side) -> (f64, usize) {
    let n = r.len();
    let start = match side {
        Side::Left => n as f64 / 2.4,
        Side::Right => n as f64 / 1.7,
    };
    let mut k = (start.round() as usize).clamp(1, n - 1);
    let (mut a, mut b) = sums_at(r, k, side);
    let mut y = a / b;
    for _ in 0..=n {
        let next = find_k(r, y, side);
        if next == k {
            break;
        }
        // rules between the two switch points change degree: for y_l those now below the
        // switch go up to F (s = +1), for y_r down to f
        let (lo, hi) = (k.min(next), k.max(next));
        let s = if next > k { 1.0 } else { -1.0 };
        let s = if side == Side::Left { s } else { -s };
        let (mut da, mut db) = (0.0, 0.0);
        for x in &r[lo..hi] {
            let d = x.upper - x.lower;
            da += x.consequent * d;
            db += d;
        }
        let (mut a2, mut b2) = (a + s * da, b + s * db);
        if b2.is_nan() || b2 <= 0.0 {
            // the subtraction cancelled (a tiny degree beside large ones): the sums afresh
            (a2, b2) = sums_at(r, next, side);
        }
        // every step improves in exact arithmetic; a rounded step back is refused (see `km`)
        if worse(a2 / b2, y, side) {
            break;
        }
        (a, b, y, k) = (a2, b2, a2 / b2, next);
    }
    // The paper returns a / b. Those sums subtract when the switch point moves back, and lose
    // digits where a small upper degree sits beside a large one (1e-11 of the result with
    // F = 6e-6 beside F = 1): the value at the final switch point is summed afresh instead,
    // one more pass over the rules, the search itself unchanged.
    (at_switch(r, k, side), k)
}

/// IASC (Duran et al. 2008): from all-lower sums, raise one rule to its upper degree at a
/// time (from the left for `y_l`, the right for `y_r`) until the mean gets worse. Strictly
/// worse: a rule with `F_i = f_i` leaves the mean as it is wherever it comes, so stopping on
/// an unchanged mean could stop before the optimum.
fn iasc(r: &[Firing], side: Side) -> (f64, usize) {
    let n = r.len();
    let (mut a, mut b) = lower_sums(r);
    match side {
        Side::Left => {
            let mut y = r[n - 1].consequent;
            for (k, x) in r.iter().enumerate() {
                let d = x.upper - x.lower;
                a += x.consequent * d;
                b += d;
                let t = a / b;
                if t > y {
                    return (y, k);
                }
                y = t;
            }
            (y, n)
        }
        Side::Right => {
            let mut y = r[0].consequent;
            for k in (0..n).rev() {
                let x = &r[k];
                let d = x.upper - x.lower;
                a += x.consequent * d;
                b += d;
                let t = a / b;
                if t < y {
                    return (y, k + 1);
                }
                y = t;
            }
            (y, 0)
        }
    }
}

/// EIASC (Wu and Nie 2011): the walk of IASC, stopped by the switch condition itself.
fn eiasc(r: &[Firing], side: Side) -> (f64, usize) {
    let n = r.len();
    let (mut a, mut b) = lower_sums(r);
    let mut y = f64::NAN;
    match side {
        Side::Left => {
            for l in 0..n - 1 {
                let x = &r[l];
                let d = x.upper - x.lower;
                a += x.consequent * d;
                b += d;
                y = a / b;
                if y <= r[l + 1].consequent {
                    return (y, l + 1);
                }
            }
            (y, n - 1)
        }
        Side::Right => {
            for k in (1..n).rev() {
                let x = &r[k];
                let d = x.upper - x.lower;
                a += x.consequent * d;
                b += d;
                y = a / b;
                if y >= r[k - 1].consequent {
                    return (y, k);
                }
            }
            (y, 1)
        }
    }
}

fn lower_sums(r: &[Firing]) -> (f64, f64) {
    r.iter().fold((0.0, 0.0), |(a, b), x| {
        (a + x.lower * x.consequent, b + x.lower)
    })
}

/// The type-1 outputs of all-lower weights (`None` when they sum to 0) and all-upper ones.
fn type1_outputs(r: &[Firing]) -> (Option<f64>, f64) {
    let (mut al, mut bl, mut au, mut bu) = (0.0, 0.0, 0.0, 0.0);
    for x in r {
        al += x.lower * x.consequent;
        bl += x.lower;
        au += x.upper * x.consequent;
        bu += x.upper;
    }
    let lower = (bl > 0.0).then(|| clamp(al / bl, r));
    (lower, clamp(au / bu, r))
}

/// Wu-Mendel uncertainty bounds (2002), eqs. (14)-(21) for one end.
fn wm(r: &[Firing], side: Side) -> Result<End, FlsError> {
    let (y0, yn) = type1_outputs(r);
    let y0 = y0.ok_or(FlsError::ZeroLowerFiring {
        reducer: "wm",
        point: 0,
    })?;
    let (c1, cm) = (r[0].consequent, r[r.len() - 1].consequent);
    let (mut sf, mut su, mut p, mut q) = (0.0, 0.0, 0.0, 0.0);
    for x in r {
        sf += x.lower;
        su += x.upper;
        match side {
            Side::Left => {
                p += x.lower * (x.consequent - c1);
                q += x.upper * (cm - x.consequent);
            }
            Side::Right => {
                p += x.upper * (x.consequent - c1);
                q += x.lower * (cm - x.consequent);
            }
        }
    }
    let spread = r.iter().map(|x| x.upper - x.lower).sum::<f64>() / (su * sf);
    let gap = spread * (p * q / (p + q));
    let (lo, hi) = match side {
        // the inner bound of y_l is the smaller type-1 output, that of y_r the larger
        Side::Left => {
            let inner = y0.min(yn);
            (inner - gap, inner)
        }
        Side::Right => {
            let inner = y0.max(yn);
            (inner, inner + gap)
        }
    };
    Ok(End {
        y: 0.5 * (lo + hi),
        switch: None,
        bounds: Some((lo, hi)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::float::scalbn;
    use proptest::prelude::*;

    /// The brute force: every switch point of each end, the plain sums, the extreme kept.
    fn brute(r: &[Firing]) -> (f64, f64) {
        let mut r = r.to_vec();
        r.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..=r.len() {
            for side in [Side::Left, Side::Right] {
                let w: Vec<f64> = r
                    .iter()
                    .enumerate()
                    .map(|(i, x)| {
                        if (i < k) == (side == Side::Left) {
                            x.upper
                        } else {
                            x.lower
                        }
                    })
                    .collect();
                // each candidate's weights relative to its largest, so that subnormal degrees
                // neither underflow their products nor vanish
                let top = w.iter().fold(0.0f64, |m, &v| m.max(v));
                let (mut a, mut b) = (0.0, 0.0);
                for (x, &w) in r.iter().zip(&w) {
                    let w = if top > 0.0 { w / top } else { 0.0 };
                    a += w * x.consequent;
                    b += w;
                }
                if b > 0.0 {
                    match side {
                        Side::Left => lo = lo.min(a / b),
                        Side::Right => hi = hi.max(a / b),
                    }
                }
            }
        }
        (lo, hi)
    }

    /// Rules with ordinary degrees (the domain of the closed forms).
    fn rules() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
        let degree = prop_oneof![2 => Just(0.0), 1 => Just(1.0), 6 => 0.0..=1.0f64];
        rules_of(degree)
    }

    /// Ordinary rules with every degree multiplied by one power of two, down to the
    /// subnormals. (A degree below the rounding of the others' sums, 1e-17 beside 1, is not
    /// here: the iterations compare rounded means, and such a rule can be lost to them; the
    /// exact reducer keeps it.)
    fn hostile_rules() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
        (rules(), prop_oneof![Just(0), -1070i32..0]).prop_map(|(r, k)| {
            r.into_iter()
                .map(|(a, b, c)| (scalbn(a, k), scalbn(b, k), c))
                .collect()
        })
    }

    fn rules_of(
        degree: impl Strategy<Value = f64> + Clone,
    ) -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
        // few distinct consequents half the time: ties
        let consequent = prop_oneof![
            prop::sample::select(vec![-1.0, -0.5, 0.0, 0.5, 1.0]),
            -10.0..10.0f64
        ];
        prop::collection::vec((degree.clone(), degree, consequent), 1..12)
    }

    fn firing(spec: &[(f64, f64, f64)], zero_lower: bool) -> Vec<Firing> {
        spec.iter()
            .map(|&(a, b, c)| Firing {
                lower: if zero_lower { 0.0 } else { a.min(b) },
                upper: a.max(b),
                consequent: c,
            })
            .collect()
    }

    fn split(r: &[Firing]) -> [Vec<f64>; 3] {
        [
            r.iter().map(|x| x.lower).collect(),
            r.iter().map(|x| x.upper).collect(),
            r.iter().map(|x| x.consequent).collect(),
        ]
    }

    proptest! {
        // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
        #![proptest_config(prop::test_runner::contextualize_config(
            ProptestConfig::with_cases(4000)
        ))]

        /// exact and the KM family equal the brute force over every switch point to 1e-12 of
        /// the largest consequent, on every input: ties, zero lower degrees, one rule,
        /// rules that do not fire; their switch points give their ends.
        #[test]
        fn km_family_equals_the_brute_force(spec in hostile_rules(), zero_lower in any::<bool>()) {
            let r = firing(&spec, zero_lower);
            let [l, u, c] = split(&r);
            let firing: Vec<Firing> = r.iter().copied().filter(|x| x.upper > 0.0).collect();
            if firing.is_empty() {
                for red in REDUCER_NAMES {
                    let e = reduce(red.parse().unwrap(), &l, &u, &c, &c).unwrap_err();
                    prop_assert_eq!(e, FlsError::NoRuleFires { point: 0 });
                }
                return Ok(());
            }
            let (lo, hi) = brute(&firing);
            let scale = c.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let mut sorted = firing.clone();
            sorted.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
            // the switch points are checked on the degrees as the reducers see them, scaled
            let top = sorted.iter().fold(0.0f64, |m, x| m.max(x.upper));
            let e = -(ilogb(top) + 1);
            for x in sorted.iter_mut() {
                x.lower = scalbn(x.lower, e);
                x.upper = scalbn(x.upper, e);
            }
            for red in ["exact", "km", "ekm", "iasc", "eiasc"] {
                let out = reduce(red.parse().unwrap(), &l, &u, &c, &c).unwrap();
                prop_assert!((out.y_l - lo).abs() <= 1e-12 * scale, "{} y_l {} vs {}", red, out.y_l, lo);
                prop_assert!((out.y_r - hi).abs() <= 1e-12 * scale, "{} y_r {} vs {}", red, out.y_r, hi);
                // the switch points give the ends
                let (kl, kr) = (out.switch_l.unwrap(), out.switch_r.unwrap());
                let tol = 1e-12 * scale;
                let (at_l, at_r) = (at_switch(&sorted, kl, Side::Left), at_switch(&sorted, kr, Side::Right));
                prop_assert!((at_l - out.y_l).abs() <= tol, "{} L {}: {} vs {}", red, kl, at_l, out.y_l);
                prop_assert!((at_r - out.y_r).abs() <= tol, "{} R {}: {} vs {}", red, kr, at_r, out.y_r);
            }
        }

        /// wm's bounds bracket the exact ends; nt and bmm are their closed formulas.
        #[test]
        fn closed_forms_match_their_formulas(spec in rules(), m in 0.0..=1.0f64) {
            let r = firing(&spec, false);
            let [l, u, c] = split(&r);
            let firing: Vec<Firing> = r.iter().copied().filter(|x| x.upper > 0.0).collect();
            prop_assume!(!firing.is_empty());
            let scale = c.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let tol = 1e-12 * scale;
            let (lo, hi) = brute(&firing);
            let sum_lower: f64 = firing.iter().map(|x| x.lower).sum();
            let one = firing.iter().all(|x| x.consequent == firing[0].consequent);
            match reduce(Reducer::Wm, &l, &u, &c, &c) {
                Ok(w) => {
                    let (a, b) = w.bounds_l.unwrap();
                    let (p, q) = w.bounds_r.unwrap();
                    prop_assert!(a <= lo + tol && lo <= b + tol, "y_l {} not in [{}, {}]", lo, a, b);
                    prop_assert!(p <= hi + tol && hi <= q + tol, "y_r {} not in [{}, {}]", hi, p, q);
                }
                Err(e) => prop_assert!(sum_lower == 0.0 && !one, "{}", e),
            }
            let nt = reduce(Reducer::Nt, &l, &u, &c, &c).unwrap();
            let w: f64 = firing.iter().map(|x| x.lower + x.upper).sum();
            let v: f64 = firing.iter().map(|x| (x.lower + x.upper) * x.consequent).sum();
            prop_assert!((nt.y - v / w).abs() <= tol);
            let n = 1.0 - m;
            match reduce(Reducer::bmm(m, n).unwrap(), &l, &u, &c, &c) {
                Ok(b) => {
                    if !one {
                        let fl: f64 = firing.iter().map(|x| x.lower * x.consequent).sum();
                        let fu: f64 = firing.iter().map(|x| x.upper * x.consequent).sum();
                        let su: f64 = firing.iter().map(|x| x.upper).sum();
                        let want = if m == 0.0 { n * fu / su } else { m * fl / sum_lower + n * fu / su };
                        prop_assert!((b.y - want).abs() <= tol, "{} vs {}", b.y, want);
                    }
                }
                Err(e) => prop_assert!(sum_lower == 0.0 && m != 0.0 && !one, "{}", e),
            }
        }

        /// Interval consequents: each end reduces its own ends of the consequents.
        #[test]
        fn interval_consequents_reduce_each_end(spec in hostile_rules(), widths in prop::collection::vec(0.0..2.0f64, 12)) {
            let r = firing(&spec, false);
            let [l, u, c] = split(&r);
            let right: Vec<f64> = c.iter().zip(&widths).map(|(a, w)| a + w).collect();
            prop_assume!(u.iter().any(|&x| x > 0.0));
            let fire = |cs: &[f64]| -> Vec<Firing> {
                r.iter().zip(cs).filter(|(x, _)| x.upper > 0.0)
                    .map(|(x, &c)| Firing { consequent: c, ..*x }).collect()
            };
            let (lo, _) = brute(&fire(&c));
            let (_, hi) = brute(&fire(&right));
            for red in ["exact", "km", "ekm", "iasc", "eiasc"] {
                let out = reduce(red.parse().unwrap(), &l, &u, &c, &right).unwrap();
                prop_assert!((out.y_l - lo).abs() <= 1e-11 && (out.y_r - hi).abs() <= 1e-11, "{}", red);
            }
        }
    }

    #[test]
    fn degenerate_cases_follow_the_contract() {
        // one rule: its consequent exactly, for every reducer, whatever its lower degree
        for red in REDUCER_NAMES {
            let out = reduce(red.parse().unwrap(), &[0.0], &[0.3], &[0.7], &[0.7]).unwrap();
            assert_eq!((out.y_l, out.y_r, out.y), (0.7, 0.7, 0.7), "{red}");
        }
        // zero lower firing: exact and the KM family put all weight on the extremes
        for red in ["exact", "km", "ekm", "iasc", "eiasc"] {
            let out = reduce(
                red.parse().unwrap(),
                &[0.0, 0.0, 0.0],
                &[1.0, 0.5, 1.0],
                &[-1.0, 0.0, 1.0],
                &[-1.0, 0.0, 1.0],
            )
            .unwrap();
            assert_eq!((out.y_l, out.y_r), (-1.0, 1.0), "{red}");
        }
        let zero = reduce(
            Reducer::Wm,
            &[0.0, 0.0],
            &[1.0, 1.0],
            &[0.0, 1.0],
            &[0.0, 1.0],
        );
        assert!(matches!(
            zero,
            Err(FlsError::ZeroLowerFiring { reducer: "wm", .. })
        ));
        let none = reduce(Reducer::Km, &[0.0], &[0.0], &[1.0], &[1.0]);
        assert_eq!(none, Err(FlsError::NoRuleFires { point: 0 }));
        assert!(matches!(
            reduce(Reducer::Km, &[0.6], &[0.5], &[1.0], &[1.0]),
            Err(FlsError::BadFiring { index: 0, .. })
        ));
        assert!(matches!(
            reduce(Reducer::Km, &[0.1], &[0.5], &[1.0], &[0.0]),
            Err(FlsError::BadConsequent { index: 0, .. })
        ));
        assert!("nope".parse::<Reducer>().is_err());
        assert!(Reducer::bmm(-1.0, 0.5).is_err());
    }

    #[test]
    fn the_paper_example_of_the_fuzzy_core() {
        // it2fpid.karnik_mendel([0.2, 0.5], [0.6, 1.0], [-1.0, 1.0]) = (-1/11, 2/3)
        for red in ["exact", "km", "ekm", "iasc", "eiasc"] {
            let out = reduce(
                red.parse().unwrap(),
                &[0.2, 0.5],
                &[0.6, 1.0],
                &[-1.0, 1.0],
                &[-1.0, 1.0],
            )
            .unwrap();
            assert!((out.y_l + 1.0 / 11.0).abs() < 1e-15 && (out.y_r - 2.0 / 3.0).abs() < 1e-15);
        }
    }
}
