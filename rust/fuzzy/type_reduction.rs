//! Exact Karnik-Mendel centre-of-sets type reduction, eq. (12), and the output of eq. (11).
//!
//! For rules with firing intervals `[f_i, F_i]` and singleton consequents `c_i`, the type-reduced
//! set is `[yl, yr]` with
//! `yl = min { sum w_i c_i / sum w_i : f_i <= w_i <= F_i }` and `yr` the maximum. Because
//! `d/dw_i (sum w c / sum w) = (c_i - y) / sum w`, an optimum puts every weight at an end of its
//! interval, upper below the switch point and lower above it for `yl` (the reverse for `yr`),
//! with the rules sorted by consequent. The Karnik-Mendel iteration searches for that switch
//! point; here every switch point is evaluated, so the result is the true optimum, not an
//! iterate. Ties among consequents need no care (any order of tied rules gives the same sums),
//! and rules that do not fire contribute nothing to either sum.
//!
//! The computation is safe over the whole float range (see [`km_sorted`]): any finite degrees
//! and consequents, subnormal to `f64::MAX`, give a finite result within the firing
//! consequents, unchanged by scaling every degree by a power of two.
use super::error::FuzzyError;
use crate::float::{ilogb, pow2, scalbn};

pub mod lanes;

/// One rule's firing interval (eq. 5) and singleton consequent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Firing {
    /// Lower firing degree, eq. (5).
    pub lower: f64,
    /// Upper firing degree, eq. (5).
    pub upper: f64,
    /// Singleton consequent `C_i`.
    pub consequent: f64,
}

/// Eq. (11): the output is the centre of the type-reduced interval. `f64::midpoint`: the
/// bits of `0.5 * (yl + yr)` wherever that cannot overflow, and no overflow when both ends are
/// near `f64::MAX`.
#[inline]
pub fn centre(yl: f64, yr: f64) -> f64 {
    yl.midpoint(yr)
}

/// `(yl, yr)` of eq. (12) for any number of rules, in any order.
///
/// Errors: a firing interval outside `0 <= lower <= upper < inf` or a non-finite consequent
/// (`BadFiring`, `BadConsequent`), and [`FuzzyError::NoRuleFires`] when every upper degree is 0,
/// because then no weight vector has a positive sum and eq. (12) has no value.
pub fn karnik_mendel(rules: &[Firing]) -> Result<(f64, f64), FuzzyError> {
    karnik_mendel_until(rules, &|| false).map(|r| r.expect("never interrupted"))
}

/// Rules per poll of `interrupted` in [`karnik_mendel_until`] (about a millisecond of work).
pub const KM_POLL: usize = 1 << 18;

/// A long type reduction was asked to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Stopped;

/// Why [`sorted_until`] gave no sorted copy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NoCopy {
    Stopped,
    /// The copy of this many bytes could not be allocated.
    OutOfMemory(usize),
}

/// [`karnik_mendel`] that asks `interrupted` every [`KM_POLL`] rules of every pass (the
/// validation, the copy and the sort, the scan and the walks of [`km_sorted`]) and returns
/// `Ok(None)` when it says so: how Ctrl-C reaches a call of millions of rules. The sort is a
/// stable merge sort of stably sorted runs of `KM_POLL` rules, so the order, and the result,
/// are those of one stable sort.
pub fn karnik_mendel_until(
    rules: &[Firing],
    interrupted: &dyn Fn() -> bool,
) -> Result<Option<(f64, f64)>, FuzzyError> {
    for (index, r) in rules.iter().enumerate() {
        if index % KM_POLL == KM_POLL - 1 && interrupted() {
            return Ok(None);
        }
        if !(r.lower >= 0.0 && r.lower <= r.upper && r.upper.is_finite()) {
            return Err(FuzzyError::BadFiring {
                index,
                lower: r.lower,
                upper: r.upper,
            });
        }
        if !r.consequent.is_finite() {
            return Err(FuzzyError::BadConsequent {
                index,
                value: r.consequent,
            });
        }
    }
    let sorted = match sorted_until(rules, interrupted) {
        Ok(sorted) => sorted,
        Err(NoCopy::Stopped) => return Ok(None),
        Err(NoCopy::OutOfMemory(bytes)) => {
            return Err(FuzzyError::OutOfMemory {
                rules: rules.len(),
                bytes,
            })
        }
    };
    match km_sorted_until(&sorted, &interrupted) {
        Ok(Some(y)) => Ok(Some(y)),
        Ok(None) => Err(FuzzyError::NoRuleFires),
        Err(Stopped) => Ok(None),
    }
}

/// A copy of `rules`, made [`KM_POLL`] rules at a time (the first touch of hundreds of
/// megabytes takes a noticeable time of its own); an error, not an abort, when the memory
/// cannot be had.
fn copy_until(rules: &[Firing], interrupted: &dyn Fn() -> bool) -> Result<Vec<Firing>, NoCopy> {
    let mut v = Vec::new();
    v.try_reserve_exact(rules.len())
        .map_err(|_| NoCopy::OutOfMemory(std::mem::size_of_val(rules)))?;
    for chunk in rules.chunks(KM_POLL) {
        if interrupted() {
            return Err(NoCopy::Stopped);
        }
        v.extend_from_slice(chunk);
    }
    Ok(v)
}

/// `rules` sorted by consequent (stable), polling `interrupted` every [`KM_POLL`] rules.
fn sorted_until(rules: &[Firing], interrupted: &dyn Fn() -> bool) -> Result<Vec<Firing>, NoCopy> {
    let key = |a: &Firing, b: &Firing| a.consequent.total_cmp(&b.consequent);
    let mut v = copy_until(rules, interrupted)?;
    if v.len() <= KM_POLL {
        v.sort_by(key);
        return Ok(v);
    }
    for run in v.chunks_mut(KM_POLL) {
        if interrupted() {
            return Err(NoCopy::Stopped);
        }
        run.sort_by(key);
    }
    // bottom-up merges of neighbouring runs, the left one first on ties: stable
    let mut buf = copy_until(&v, interrupted)?;
    let mut width = KM_POLL;
    let n = v.len();
    while width < n {
        let mut start = 0;
        while start < n {
            let (mid, end) = ((start + width).min(n), (start + 2 * width).min(n));
            let (mut i, mut j, mut k) = (start, mid, start);
            while k < end {
                if k % KM_POLL == 0 && interrupted() {
                    return Err(NoCopy::Stopped);
                }
                if j >= end || (i < mid && key(&v[i], &v[j]) != std::cmp::Ordering::Greater) {
                    buf[k] = v[i];
                    i += 1;
                } else {
                    buf[k] = v[j];
                    j += 1;
                }
                k += 1;
            }
            start = end;
        }
        std::mem::swap(&mut v, &mut buf);
        width *= 2;
    }
    Ok(v)
}

/// Eq. (12) on rules already sorted by consequent and already validated; `None` when no rule
/// fires. This is the hot path of [`crate::fuzzy::FuzzySystem`].
///
/// Switch point `k` (0..=n) gives the upper degree to rules `< k` and the lower one to the rest
/// for `yl`, and the lower degree to rules `< k` and the upper one to the rest for `yr`. Both
/// walks start from "every rule at its lower degree" and only ever *add* `upper - lower` (yl
/// from the first rule on, yr from the last rule back), so no denominator is formed by
/// cancellation: a subtraction would leave rounding noise where the true denominator is 0 or
/// tiny, and that noise could win the comparison. Candidates are compared by
/// cross-multiplication, so only the winners are divided.
///
/// # The whole float range
/// Eq. (12) is invariant to scaling every weight by one positive factor, and its value is a
/// convex combination of the firing consequents; the implementation keeps both properties for
/// every finite input. On the raw data the search above overflows once degrees times
/// consequents near 1e308, and it goes wrong when a candidate denominator is tiny next to the
/// largest upper degree `W`: two such candidates' cross-products underflow (to a tie, 0 = 0), and
/// their weights may not even be representable next to `W` (1e-300 against 1e300). So the search
/// runs on scaled data, in one of two ways:
///
/// * *common scale*, when the largest firing consequent in magnitude, `C`, is in
///   `[2^-100, 2^100]` and every positive candidate denominator is at least `2^-450 W`: every
///   degree times the power of two that puts `W` in [1/2, 1). The sums then stay below
///   `2^100` per rule and the cross-products of two denominators above `2^-900`, so an
///   underflowed product moves a compared value by less than `2^-75 C`.
/// * *tracked*, for everything else: a binary exponent carried per candidate, so
///   that each candidate's denominator stays in [1/2, number of rules] however small or large
///   the degrees, on consequents scaled by the power of two that puts `C` in [1/2, 1), the
///   result scaled back. Only a weight below `2^-1074` of its candidate's largest is lost, and
///   it cannot move that candidate's value by a representable amount.
///
/// Both are functions of the degrees scaled to `W` in [1/2, 1), so scaling every degree by an
/// exact `2^k` does not change a bit of the output; and because power-of-two scaling commutes
/// with floating-point arithmetic away from the subnormals, on ordinary inputs both give the bits
/// of the raw search (a test checks the two paths against each other). Rounding in the sums makes
/// the result good to a few ulps of `C`, as before.
///
/// Two more guarantees are cheap: when every firing rule has the same consequent (one firing
/// rule, say) that consequent is returned exactly, and the result is clamped to [min, max] of the
/// firing consequents, where the exact value lies (the rounding of the sums pushed it an ulp
/// outside on 2.6% of random ordinary inputs).
///
/// [`crate::fuzzy::FuzzySystem`] feeds four rules whose upper degrees sum to 1 (so `W >= 1/4`)
/// and whose lower degrees are `alpha1 alpha2` times them: with consequents like Table I's
/// (`C = 1`) it takes the common scale for `alpha1 alpha2` above about `2^-449 = 7e-136`, and
/// the tracked search for thinner FOUs, down to [`crate::fuzzy::sets::MIN_ALPHA_PRODUCT`].
#[inline]
pub fn km_sorted(rules: &[Firing]) -> Option<(f64, f64)> {
    // `|| false` never stops, and the polls it leaves compile away (`karnik_mendel_scalar` of
    // `cargo bench --bench fuzzy_map` measures this path)
    km_sorted_until(rules, &|| false).unwrap_or(None)
}

/// [`km_sorted`] that asks `stop` every [`KM_POLL`] rules of its scan and of each walk.
#[inline(always)]
fn km_sorted_until<P: Fn() -> bool>(
    rules: &[Firing],
    stop: &P,
) -> Result<Option<(f64, f64)>, Stopped> {
    let (mut w_max, mut c_min, mut c_max) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    // the largest lower degree, and the upper degrees of the first and last firing rules: the
    // smallest positive candidate denominator of each walk is the sum of the lower degrees or,
    // when they are all 0, the upper degree of the first rule of the walk that fires
    let (mut l_max, mut u_first, mut u_last) = (0.0f64, 0.0f64, 0.0f64);
    for r in polled(rules.iter(), stop) {
        let r = r?;
        // validated input (no NaN): plain comparisons make min and max
        if r.upper > 0.0 {
            if w_max == 0.0 {
                u_first = r.upper;
            }
            u_last = r.upper;
            if r.upper > w_max {
                w_max = r.upper;
            }
            if r.lower > l_max {
                l_max = r.lower;
            }
            if r.consequent < c_min {
                c_min = r.consequent;
            }
            if r.consequent > c_max {
                c_max = r.consequent;
            }
        }
    }
    if w_max <= 0.0 {
        return Ok(None);
    }
    if c_min == c_max {
        // every weight vector gives this value
        return Ok(Some((c_min, c_min)));
    }
    let clamp = |y: f64| {
        if y < c_min {
            c_min
        } else if y > c_max {
            c_max
        } else {
            y
        }
    };
    let c_abs = if -c_min > c_max { -c_min } else { c_max };
    if w_max >= COMMON_MIN_W && (COMMON_MIN_C..=COMMON_MAX_C).contains(&c_abs) {
        let scale = pow2(-frexp_exponent(w_max));
        let t = COMMON_MIN_DENOMINATOR;
        let (l, u0, u1) = (l_max * scale, u_first * scale, u_last * scale);
        if l >= t || (l_max == 0.0 && u0 >= t && u1 >= t) {
            let Some((l, r)) = search(rules, Common::new(scale), |r: &Firing| r.consequent, stop)?
            else {
                return Ok(None);
            };
            return Ok(Some((clamp(l.0 / l.1), clamp(r.0 / r.1))));
        }
    }
    let ec = frexp_exponent(c_abs);
    let sc = Pow2::new(-ec);
    // a rule that does not fire has weight 0 in every candidate; its consequent is left out, so
    // that a huge one cannot overflow when scaled (0 * inf would be NaN)
    let cons = |r: &Firing| {
        if r.upper > 0.0 {
            sc.apply(r.consequent)
        } else {
            0.0
        }
    };
    let Some((l, r)) = search(rules, Tracked::EMPTY, cons, stop)? else {
        return Ok(None);
    };
    let unscale = Pow2::new(ec);
    // a mean rounded up next to f64::MAX unscales to inf and clamps back
    Ok(Some((
        clamp(unscale.apply(l.0 / l.1)),
        clamp(unscale.apply(r.0 / r.1)),
    )))
}

/// The items of `items` in order, an `Err(Stopped)` in their place once `stop` says so; asked
/// before each run of [`KM_POLL`] items.
#[inline(always)]
fn polled<'a, P: Fn() -> bool>(
    items: impl Iterator<Item = &'a Firing> + 'a,
    stop: &'a P,
) -> impl Iterator<Item = Result<&'a Firing, Stopped>> + 'a {
    items.enumerate().map(move |(i, x)| {
        if i % KM_POLL == KM_POLL - 1 && stop() {
            Err(Stopped)
        } else {
            Ok(x)
        }
    })
}

/// The common scale needs `W >= 2^-1000` (so that `2^-e` is one normal factor)...
pub(super) const COMMON_MIN_W: f64 = f64::from_bits((1023 - 1000) << 52);
/// ... `C` in `[2^-100, 2^100]`...
pub(super) const COMMON_MIN_C: f64 = f64::from_bits((1023 - 100) << 52);
pub(super) const COMMON_MAX_C: f64 = f64::from_bits((1023 + 100) << 52);
/// ... and every positive candidate denominator at least `2^-450` once `W` is in [1/2, 1).
pub(super) const COMMON_MIN_DENOMINATOR: f64 = f64::from_bits((1023 - 450) << 52);

/// The binary exponent `e` with `x` in `[2^(e-1), 2^e)` (C's `frexp`), for finite `x > 0`
/// (subnormals too).
#[inline(always)]
fn frexp_exponent(x: f64) -> i32 {
    ilogb(x) + 1
}

/// Multiplication by `2^k` for `k` in `-1074..=2046` as one or two exact factors: a scale down
/// is one (correctly rounded) product, a scale up beyond `2^1023` two exact ones.
#[derive(Clone, Copy)]
struct Pow2(f64, f64);

impl Pow2 {
    #[inline(always)]
    fn new(k: i32) -> Self {
        if k <= 1023 {
            Pow2(pow2(k), 1.0)
        } else {
            Pow2(pow2(1023), pow2(k - 1023))
        }
    }

    #[inline(always)]
    fn apply(self, x: f64) -> f64 {
        x * self.0 * self.1
    }
}

/// A weighted sum `(sum w c, sum w)` under construction; only the ratio of the pair means
/// anything, so each implementation may keep it at its own scale.
trait Acc: Copy {
    /// Add a weight in the caller's units (a degree, or a difference of two) with its scaled
    /// consequent.
    fn add(&mut self, w: f64, c: f64);
    /// The pair, at a scale where the denominator is comparable with the others'.
    fn pair(&self) -> (f64, f64);
}

/// The common scale: every weight times one power of two.
#[derive(Clone, Copy)]
struct Common {
    n: f64,
    d: f64,
    scale: f64,
}

impl Common {
    fn new(scale: f64) -> Self {
        Common {
            n: 0.0,
            d: 0.0,
            scale,
        }
    }
}

impl Acc for Common {
    #[inline(always)]
    fn add(&mut self, w: f64, c: f64) {
        let w = w * self.scale;
        self.n += w * c;
        self.d += w;
    }

    #[inline(always)]
    fn pair(&self) -> (f64, f64) {
        (self.n, self.d)
    }
}

/// The pair times `2^-e`, with `e` the exponent of the largest weight added so far: the
/// denominator stays in [1/2, number of rules] however small or large the weights, and a weight
/// below `2^-1074` of the largest one (which cannot change the ratio by a representable amount)
/// is the only thing lost.
#[derive(Clone, Copy)]
struct Tracked {
    n: f64,
    d: f64,
    e: i32,
}

impl Tracked {
    const EMPTY: Tracked = Tracked {
        n: 0.0,
        d: 0.0,
        e: 0,
    };
}

impl Acc for Tracked {
    fn add(&mut self, w: f64, c: f64) {
        if w <= 0.0 {
            return;
        }
        let ew = frexp_exponent(w);
        if self.d == 0.0 {
            self.e = ew;
        } else if ew > self.e {
            self.n = scalbn(self.n, self.e - ew);
            self.d = scalbn(self.d, self.e - ew);
            self.e = ew;
        }
        let w = scalbn(w, -self.e);
        self.n += w * c;
        self.d += w;
    }

    fn pair(&self) -> (f64, f64) {
        (self.n, self.d)
    }
}

/// The two walks of [`km_sorted`] with accumulator `A` (consequents from `cons`, already
/// scaled): the winning pairs for `yl` and `yr`; `None` if no candidate has a positive
/// denominator; `Err` once `stop` says so (asked every [`KM_POLL`] rules).
type Winners = Option<((f64, f64), (f64, f64))>;
#[inline(always)]
fn search<A: Acc, P: Fn() -> bool>(
    rules: &[Firing],
    zero: A,
    cons: impl Fn(&Firing) -> f64,
    stop: &P,
) -> Result<Winners, Stopped> {
    // a zero denominator (nothing fires at that switch point) is never a candidate
    let better = |best: &mut Option<(f64, f64)>, acc: &A, lower: bool| {
        let (n, d) = acc.pair();
        if d <= 0.0 {
            return;
        }
        *best = match *best {
            // n/d < bn/bd  <=>  n*bd < bn*d  (both denominators positive)
            Some((bn, bd)) if (lower && n * bd >= bn * d) || (!lower && n * bd <= bn * d) => {
                Some((bn, bd))
            }
            _ => Some((n, d)),
        };
    };
    let mut at_lower = zero;
    for r in polled(rules.iter(), stop) {
        let r = r?;
        at_lower.add(r.lower, cons(r));
    }
    let (mut left, mut right) = (None, None);
    better(&mut left, &at_lower, true);
    better(&mut right, &at_lower, false);
    let mut acc = at_lower;
    for r in polled(rules.iter(), stop) {
        let r = r?;
        acc.add(r.upper - r.lower, cons(r));
        better(&mut left, &acc, true);
    }
    let mut acc = at_lower;
    for r in polled(rules.iter().rev(), stop) {
        let r = r?;
        acc.add(r.upper - r.lower, cons(r));
        better(&mut right, &acc, false);
    }
    Ok(match (left, right) {
        (Some(l), Some(r)) => Some((l, r)),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The definition itself: the minimum and maximum over all 2^n vertices of the weight box.
    /// (An optimum of a linear-fractional function over a box sits at a vertex.)
    fn brute_force(rules: &[Firing]) -> (f64, f64) {
        let n = rules.len();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for mask in 0u32..(1 << n) {
            let (mut num, mut den) = (0.0, 0.0);
            for (i, r) in rules.iter().enumerate() {
                let w = if mask & (1 << i) != 0 {
                    r.upper
                } else {
                    r.lower
                };
                num += w * r.consequent;
                den += w;
            }
            if den > 0.0 {
                lo = lo.min(num / den);
                hi = hi.max(num / den);
            }
        }
        (lo, hi)
    }

    fn firing() -> impl Strategy<Value = Firing> {
        // consequents from a small set so that ties are common; some rules do not fire
        (
            0.0..1.0f64,
            0.0..=1.0f64,
            prop::sample::select(vec![-1.0, -0.5, 0.0, 0.0, 0.5, 1.0, 2.0]),
            prop::bool::weighted(0.2),
        )
            .prop_map(|(u, frac, c, dead)| {
                let upper = if dead { 0.0 } else { u };
                Firing {
                    lower: upper * frac,
                    upper,
                    consequent: c,
                }
            })
    }

    proptest! {
        #[test]
        fn switch_point_search_equals_vertex_enumeration(rules in prop::collection::vec(firing(), 1..9)) {
            let fires = rules.iter().any(|r| r.upper > 0.0);
            match karnik_mendel(&rules) {
                Ok((yl, yr)) => {
                    prop_assert!(fires);
                    let (lo, hi) = brute_force(&rules);
                    prop_assert!((yl - lo).abs() <= 1e-12, "yl {} vs {}", yl, lo);
                    prop_assert!((yr - hi).abs() <= 1e-12, "yr {} vs {}", yr, hi);
                    prop_assert!(yl <= yr + 1e-15);
                }
                Err(e) => {
                    prop_assert!(!fires);
                    prop_assert_eq!(e, FuzzyError::NoRuleFires);
                }
            }
        }

        /// Dyadic degrees and consequents make every sum exact, so any order of the rules
        /// (ties among consequents included) must give bit-identical results.
        #[test]
        fn order_of_rules_does_not_matter(spec in prop::collection::vec((0..=64u32, 0..=8u32, -4..=4i32), 1..9), seed in any::<u64>()) {
            let mut rules: Vec<Firing> = spec
                .iter()
                .map(|&(u, f, c)| {
                    let upper = u as f64 / 64.0;
                    Firing { lower: upper * (f as f64 / 8.0), upper, consequent: c as f64 / 2.0 }
                })
                .collect();
            prop_assume!(rules.iter().any(|r| r.upper > 0.0));
            let a = karnik_mendel(&rules).unwrap();
            let n = rules.len();
            rules.rotate_left((seed % n as u64) as usize);
            rules.reverse();
            let b = karnik_mendel(&rules).unwrap();
            prop_assert_eq!(a, b);
        }
    }

    #[test]
    fn the_interruptible_sort_is_the_stable_sort_and_stops_when_asked() {
        // many ties (consequents from 17 values) over several runs of KM_POLL
        let n = 3 * KM_POLL + 12_345;
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let rules: Vec<Firing> = (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                Firing {
                    lower: u * 0.5,
                    upper: u,
                    consequent: ((x % 17) as f64 - 8.0) / 4.0,
                }
            })
            .collect();
        let mut want = rules.clone();
        want.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
        assert_eq!(sorted_until(&rules, &|| false).unwrap(), want);
        assert_eq!(karnik_mendel(&rules).unwrap(), km_sorted(&want).unwrap());
        let calls = std::cell::Cell::new(0);
        let stop = || {
            calls.set(calls.get() + 1);
            calls.get() > 5
        };
        assert_eq!(karnik_mendel_until(&rules, &stop).unwrap(), None);
        // the scan and the three walks over the sorted rules poll too: each of the four passes
        // over 3.05 KM_POLL rules asks 3 times, and a stop at any of those polls is obeyed
        let polls = std::cell::Cell::new(0);
        let count = || {
            polls.set(polls.get() + 1);
            false
        };
        assert_eq!(km_sorted_until(&want, &count), Ok(km_sorted(&want)));
        assert_eq!(polls.get(), 4 * 3);
        for at in 1..=polls.get() {
            let calls = std::cell::Cell::new(0);
            let stop = || {
                calls.set(calls.get() + 1);
                calls.get() == at
            };
            assert_eq!(
                km_sorted_until(&want, &stop),
                Err(Stopped),
                "stop at poll {at}"
            );
        }
    }

    #[test]
    fn all_lower_degrees_zero_is_exact() {
        // a counterexample: a subtractive yr denominator returned 4.0 here
        let r = [(0.9376, 2.0), (0.2408, 1.0), (0.0837, -0.5), (0.3349, 0.5)].map(
            |(upper, consequent)| Firing {
                lower: 0.0,
                upper,
                consequent,
            },
        );
        assert_eq!(karnik_mendel(&r).unwrap(), (-0.5, 2.0));
    }

    proptest! {
        #[test]
        fn zero_or_tiny_lower_degrees_stay_within_the_consequents(
            rules in prop::collection::vec((0.0..1.0f64, prop::sample::select(vec![0.0, 1e-300, 1e-18, 1e-9]), -2.0..2.0f64), 1..9)
        ) {
            let rules: Vec<Firing> = rules.iter().map(|&(u, f, c)| Firing { lower: u * f, upper: u, consequent: c }).collect();
            prop_assume!(rules.iter().any(|r| r.upper > 0.0));
            let (yl, yr) = karnik_mendel(&rules).unwrap();
            let firing: Vec<f64> = rules.iter().filter(|r| r.upper > 0.0).map(|r| r.consequent).collect();
            let (cmin, cmax) = firing.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &c| (a.0.min(c), a.1.max(c)));
            // a weighted mean of the firing consequents, up to the rounding of one division
            let ulp = 4.0 * f64::EPSILON * (1.0 + cmin.abs().max(cmax.abs()));
            prop_assert!(cmin - ulp <= yl && yl <= yr + ulp && yr <= cmax + ulp, "[{}, {}] outside [{}, {}]", yl, yr, cmin, cmax);
            let (lo, hi) = brute_force(&rules);
            prop_assert!((yl - lo).abs() <= 1e-12 && (yr - hi).abs() <= 1e-12, "({}, {}) vs ({}, {})", yl, yr, lo, hi);
        }
    }

    /// `x * 2^k` for any `k`, in steps that stay normal (rounding only at the end, if at all).
    fn times_pow2(mut x: f64, mut k: i32) -> f64 {
        while k != 0 {
            let s = k.clamp(-1000, 1000);
            x *= 2f64.powi(s);
            k -= s;
        }
        x
    }

    /// Eq. (12) by vertex enumeration over the whole float range: each vertex's weighted mean is
    /// computed with its own largest weight scaled to ~1 and the consequents scaled to ~1, so
    /// neither overflow nor underflow can distort it.
    fn reference(rules: &[Firing]) -> (f64, f64) {
        let firing: Vec<Firing> = rules.iter().copied().filter(|r| r.upper > 0.0).collect();
        let c_abs = firing.iter().fold(0.0f64, |m, r| m.max(r.consequent.abs()));
        let kc = if c_abs > 0.0 {
            -(c_abs.log2().floor() as i32)
        } else {
            0
        };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for mask in 0u32..(1 << firing.len()) {
            let w = |i: usize| {
                if mask & (1 << i) != 0 {
                    firing[i].upper
                } else {
                    firing[i].lower
                }
            };
            let w_max = (0..firing.len()).map(w).fold(0.0f64, f64::max);
            if w_max == 0.0 {
                continue;
            }
            let kw = -(w_max.log2().floor() as i32);
            let (mut num, mut den) = (0.0, 0.0);
            for (i, r) in firing.iter().enumerate() {
                let wi = times_pow2(w(i), kw);
                num += wi * times_pow2(r.consequent, kc);
                den += wi;
            }
            // the exact mean lies in [min, max] of the consequents; rounding may not
            let (cmin, cmax) = firing_range(&firing);
            let y = times_pow2(num / den, -kc).clamp(cmin, cmax);
            lo = lo.min(y);
            hi = hi.max(y);
        }
        (lo, hi)
    }

    /// A degree from anywhere in the float range: zero, ordinary, any finite bit pattern,
    /// subnormal, or a hostile landmark.
    fn degree() -> impl Strategy<Value = f64> {
        prop_oneof![
            2 => Just(0.0),
            3 => 0.0..1.0f64,
            3 => (0u64..0x7ff0_0000_0000_0000).prop_map(f64::from_bits),
            1 => (1u64..(1u64 << 52)).prop_map(f64::from_bits),
            1 => prop::sample::select(vec![1e-300, 1e-310, 5e-324, 1e-200, 1e200, 1e308, f64::MAX]),
        ]
    }

    fn consequent() -> impl Strategy<Value = f64> {
        prop_oneof![
            3 => prop::sample::select(vec![-1.0, -0.5, 0.0, 0.5, 1.0, 2.0]),
            2 => -2.0..2.0f64,
            2 => (0u64..0x7ff0_0000_0000_0000, any::<bool>())
                .prop_map(|(b, neg)| if neg { -f64::from_bits(b) } else { f64::from_bits(b) }),
            1 => prop::sample::select(vec![1e308, -1e308, f64::MAX, -f64::MAX, 1e-310, -5e-324, 1e200, -1e200]),
        ]
    }

    /// Any valid firing interval: two independent degrees, or an upper degree and a fraction of
    /// it (including a zero, a tiny, a subnormal and a full fraction).
    fn any_firing() -> impl Strategy<Value = Firing> {
        let fraction = prop_oneof![
            0.0..=1.0f64,
            prop::sample::select(vec![0.0, 1.0, 1e-300, 1e-150, 5e-324])
        ];
        prop_oneof![
            (degree(), degree(), consequent()).prop_map(|(a, b, c)| Firing {
                lower: a.min(b),
                upper: a.max(b),
                consequent: c,
            }),
            (degree(), fraction, consequent()).prop_map(|(u, f, c)| Firing {
                lower: u * f,
                upper: u,
                consequent: c,
            }),
        ]
    }

    fn firing_range(rules: &[Firing]) -> (f64, f64) {
        rules
            .iter()
            .filter(|r| r.upper > 0.0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                (a.0.min(r.consequent), a.1.max(r.consequent))
            })
    }

    proptest! {
        // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
        #![proptest_config(prop::test_runner::contextualize_config(
            ProptestConfig { cases: 3000, max_global_rejects: 100_000, ..ProptestConfig::default() }
        ))]

        /// A convex combination of the firing consequents: never NaN, never infinite, never
        /// outside [min, max] of the consequents of the rules that fire, for every valid finite
        /// input (subnormal, 1e-300, 1e308 and f64::MAX degrees and consequents included).
        #[test]
        fn every_finite_input_gives_a_finite_output_within_the_firing_consequents(
            rules in prop::collection::vec(any_firing(), 1..9)
        ) {
            prop_assume!(rules.iter().any(|r| r.upper > 0.0));
            let (yl, yr) = karnik_mendel(&rules).unwrap();
            let (cmin, cmax) = firing_range(&rules);
            prop_assert!(yl.is_finite() && yr.is_finite(), "({}, {})", yl, yr);
            prop_assert!(cmin <= yl && yl <= cmax, "yl {} outside [{}, {}]", yl, cmin, cmax);
            prop_assert!(cmin <= yr && yr <= cmax, "yr {} outside [{}, {}]", yr, cmin, cmax);
        }

        /// The optimum over every switch point is the optimum over every vertex of the weight
        /// box, to rounding relative to the largest firing consequent, over the whole float range.
        #[test]
        fn every_finite_input_matches_the_vertex_enumeration_to_rounding(
            rules in prop::collection::vec(any_firing(), 1..7)
        ) {
            prop_assume!(rules.iter().any(|r| r.upper > 0.0));
            let (yl, yr) = karnik_mendel(&rules).unwrap();
            let (lo, hi) = reference(&rules);
            let (cmin, cmax) = firing_range(&rules);
            let tol = 8.0 * (rules.len() + 1) as f64 * f64::EPSILON * cmin.abs().max(cmax.abs());
            prop_assert!((yl - lo).abs() <= tol, "yl {} vs {} (tol {})", yl, lo, tol);
            prop_assert!((yr - hi).abs() <= tol, "yr {} vs {} (tol {})", yr, hi, tol);
        }

        /// One firing rule: every weight vector gives exactly its consequent, whatever its
        /// degrees (1e-300, subnormal, 1e308) and whatever the rules that do not fire hold.
        #[test]
        fn a_single_firing_rule_gives_exactly_its_consequent(
            rule in any_firing(),
            dead in prop::collection::vec(consequent(), 0..4),
            at in 0usize..4,
        ) {
            prop_assume!(rule.upper > 0.0);
            let mut rules: Vec<Firing> = dead
                .iter()
                .map(|&c| Firing { lower: 0.0, upper: 0.0, consequent: c })
                .collect();
            rules.insert(at.min(rules.len()), rule);
            let c = rule.consequent;
            prop_assert_eq!(karnik_mendel(&rules).unwrap(), (c, c));
        }

        /// Eq. (12) is invariant to scaling every weight by the same positive factor. Scaling
        /// all degrees by 2^k (k in -1000..1000) gives a bit-identical output whenever that
        /// scaling is exact (always while the scaled degrees stay normal, and for exact
        /// subnormals). When it is not, the scaled input has lost bits and is a different
        /// problem; its output is then bit-identical to that of the rounded degrees scaled back.
        #[test]
        fn scaling_all_degrees_by_a_power_of_two_leaves_the_output_bit_identical(
            spec in prop::collection::vec((0.0..1.0f64, 0u32..=64, 0.0..=1.0f64, 0u32..=8, consequent(), any::<bool>()), 1..9),
            k in -1000i32..1000,
        ) {
            // half the degrees dyadic (short mantissas, exact even deep in the subnormals)
            let rules: Vec<Firing> = spec
                .iter()
                .map(|&(u, ud, f, fd, c, dyadic)| {
                    let (u, f) = if dyadic { (ud as f64 / 64.0, fd as f64 / 8.0) } else { (u, f) };
                    Firing { lower: u * f, upper: u, consequent: c }
                })
                .collect();
            prop_assume!(rules.iter().any(|r| r.upper > 0.0));
            let scale = |rs: &[Firing], k: i32| -> Vec<Firing> {
                rs.iter()
                    .map(|r| Firing { lower: times_pow2(r.lower, k), upper: times_pow2(r.upper, k), consequent: r.consequent })
                    .collect()
            };
            let scaled = scale(&rules, k);
            let back = scale(&scaled, -k);
            prop_assume!(scaled.iter().any(|r| r.upper > 0.0));
            let out = karnik_mendel(&scaled).unwrap();
            let bits = |p: (f64, f64)| (p.0.to_bits(), p.1.to_bits());
            if back == rules {
                prop_assert_eq!(bits(out), bits(karnik_mendel(&rules).unwrap()), "k = {}", k);
            } else {
                prop_assert_eq!(bits(out), bits(karnik_mendel(&back).unwrap()), "k = {} (lossy)", k);
            }
        }
    }

    fn rule(lower: f64, upper: f64, consequent: f64) -> Firing {
        Firing {
            lower,
            upper,
            consequent,
        }
    }

    fn assert_near(got: (f64, f64), want: (f64, f64), ulps: f64) {
        let close = |a: f64, b: f64| (a - b).abs() <= ulps * f64::EPSILON * b.abs();
        assert!(
            close(got.0, want.0) && close(got.1, want.1),
            "{got:?} vs {want:?}"
        );
    }

    /// Hostile inputs, each with the value of eq. (12) worked out by hand. On
    /// the unscaled single-scale search they gave NaN, inf, 0 or an off value.
    #[test]
    fn hostile_inputs_give_the_value_of_eq12() {
        let third = 1.0 / 3.0;
        // 1e308 weights (the sums overflowed): yl puts the lower degree on the rule at 0.5, yr
        // the upper one
        let r = [
            rule(1e308, 1e308, -1.0),
            rule(0.5e308, 1.7e308, 0.5),
            rule(1e308, 1e308, 1.0),
        ];
        assert_near(karnik_mendel(&r).unwrap(), (0.25 / 2.5, 0.85 / 3.7), 4.0);
        // 1e200 weights and consequents (the products overflowed)
        let r = [rule(1e200, 2e200, -1e200), rule(1e200, 3e200, 1e200)];
        assert_near(karnik_mendel(&r).unwrap(), (-1e200 / 3.0, 0.5e200), 4.0);
        // one firing rule, with a subnormal or tiny lower degree: exactly the consequent
        for r in [
            rule(1e-310, 1.0, 0.5),
            rule(5e-324, 1.0, 0.5),
            rule(1e-300, 2e-300, 0.5),
            rule(0.0, 1.0605160356753638e-133, -0.8627041341676399),
            rule(
                4.437103988394011e-183,
                4.254902303700508e32,
                2.0676588312722278e114,
            ),
        ] {
            let c = r.consequent;
            assert_eq!(karnik_mendel(&[r]).unwrap(), (c, c), "{r:?}");
        }
        // lower degrees of 1e-300 decide yl: the cross-products of the small candidates
        // underflowed to 0 = 0, a tie, and yl came out 0
        let r = [rule(1e-300, 2e-300, -1.0), rule(1e-300, 0.75, 1.0)];
        assert_near(
            karnik_mendel(&r).unwrap(),
            (-third, 1.0 - 2e-300 / 0.75),
            4.0,
        );
        // the same next to an upper degree of 1e300: no common scale holds both
        let r = [rule(1e-300, 2e-300, -1.0), rule(1e-300, 1e300, 1.0)];
        assert_near(karnik_mendel(&r).unwrap(), (-third, 1.0), 4.0);
        // a candidate whose only weight vanishes at the common scale (2^-1074 next to 1)
        let r = [rule(0.0, 5e-324, -1.0), rule(0.0, 1.0, -0.5)];
        assert_eq!(karnik_mendel(&r).unwrap(), (-1.0, -0.5));
        // consequents at the ends of the range
        let r = [rule(0.5, 1.0, -f64::MAX), rule(0.5, 1.0, f64::MAX)];
        let (yl, yr) = karnik_mendel(&r).unwrap();
        assert_near((yl, yr), (-f64::MAX / 3.0, f64::MAX / 3.0), 4.0);
        // and their centre, eq. (11): 0.5 * (yl + yr) overflowed
        let r = [rule(0.5, 1.0, 0.5 * f64::MAX), rule(0.5, 1.0, f64::MAX)];
        let (yl, yr) = karnik_mendel(&r).unwrap();
        assert!(yl > 0.5 * f64::MAX && centre(yl, yr) >= yl && centre(yl, yr) <= yr);
        assert_eq!(centre(0.25, 0.5), 0.375);
    }

    proptest! {
        /// On ordinary inputs the raw search (the implementation before the scaling), the
        /// common-scale one and the exponent-tracking one on scaled consequents agree to the
        /// bit: power-of-two scaling commutes with the arithmetic away from the subnormals.
        #[test]
        fn raw_common_scale_and_tracked_searches_agree_bit_for_bit_on_ordinary_inputs(
            rules in prop::collection::vec(firing(), 1..9),
            k in -60i32..60,
        ) {
            let mut rules: Vec<Firing> = rules
                .iter()
                .map(|r| Firing { consequent: times_pow2(r.consequent, k), ..*r })
                .collect();
            rules.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
            let w_max = rules.iter().fold(0.0f64, |m, r| m.max(r.upper));
            prop_assume!(w_max > 0.0);
            let c_abs = rules.iter().filter(|r| r.upper > 0.0).fold(0.0f64, |m, r| m.max(r.consequent.abs()));
            prop_assume!(c_abs > 0.0);
            let ec = frexp_exponent(c_abs);
            let sc = Pow2::new(-ec);
            let cons = |r: &Firing| if r.upper > 0.0 { sc.apply(r.consequent) } else { 0.0 };
            let raw = search(&rules, Common::new(1.0), |r: &Firing| r.consequent, &|| false).unwrap().unwrap();
            let common = search(&rules, Common::new(pow2(-frexp_exponent(w_max))), |r: &Firing| r.consequent, &|| false).unwrap().unwrap();
            let tracked = search(&rules, Tracked::EMPTY, cons, &|| false).unwrap().unwrap();
            let ratio = |p: (f64, f64)| (p.0 / p.1).to_bits();
            let unscaled = |p: (f64, f64)| Pow2::new(ec).apply(p.0 / p.1).to_bits();
            prop_assert_eq!(ratio(raw.0), ratio(common.0));
            prop_assert_eq!(ratio(raw.1), ratio(common.1));
            prop_assert_eq!(ratio(raw.0), unscaled(tracked.0));
            prop_assert_eq!(ratio(raw.1), unscaled(tracked.1));
        }
    }

    #[test]
    fn scalbn_and_frexp_exponent_cover_the_range() {
        for x in [
            5e-324,
            1e-310,
            f64::MIN_POSITIVE,
            0.5,
            0.75,
            1.0,
            3.0,
            1e300,
            f64::MAX,
        ] {
            let e = frexp_exponent(x);
            assert!(scalbn(x, -e) >= 0.5 && scalbn(x, -e) < 1.0, "{x}");
            assert_eq!(scalbn(scalbn(x, -e), e), x, "{x}");
            assert_eq!(Pow2::new(e).apply(Pow2::new(-e).apply(x)), x, "{x}");
        }
        assert_eq!(scalbn(1.0, -1074), 5e-324);
        assert_eq!(scalbn(1.0, -1075), 0.0); // a tie, to even
        assert_eq!(scalbn(3.0, -1075), 2.0 * 5e-324); // 1.5 ulp rounds to even, once
        assert_eq!(scalbn(1.0, 1024), f64::INFINITY);
        assert_eq!(scalbn(5e-324, 1074 + 1023), 2f64.powi(1023));
        assert_eq!(scalbn(f64::MAX, -2098), 5e-324); // (2 - 2^-52) 2^-1075 rounds up
        assert_eq!(scalbn(f64::MAX, -2100), 0.0);
    }

    #[test]
    fn zero_lower_degrees_still_give_the_extremes() {
        // both lower degrees zero: the box touches w = 0, yet the optimum is defined (+-1)
        let r = [
            Firing {
                lower: 0.0,
                upper: 1.0,
                consequent: -1.0,
            },
            Firing {
                lower: 0.0,
                upper: 1.0,
                consequent: 1.0,
            },
        ];
        assert_eq!(karnik_mendel(&r).unwrap(), (-1.0, 1.0));
    }

    #[test]
    fn type1_interval_collapses_to_the_weighted_mean() {
        let r = [
            Firing {
                lower: 0.25,
                upper: 0.25,
                consequent: -1.0,
            },
            Firing {
                lower: 0.75,
                upper: 0.75,
                consequent: 1.0,
            },
        ];
        assert_eq!(karnik_mendel(&r).unwrap(), (0.5, 0.5));
    }

    #[test]
    fn invalid_input_is_a_typed_error() {
        let bad = Firing {
            lower: 0.6,
            upper: 0.5,
            consequent: 0.0,
        };
        assert!(matches!(
            karnik_mendel(&[bad]),
            Err(FuzzyError::BadFiring { index: 0, .. })
        ));
        let nan = Firing {
            lower: 0.1,
            upper: 0.5,
            consequent: f64::NAN,
        };
        assert!(matches!(
            karnik_mendel(&[nan]),
            Err(FuzzyError::BadConsequent { index: 0, .. })
        ));
        let none = Firing {
            lower: 0.0,
            upper: 0.0,
            consequent: 1.0,
        };
        assert_eq!(karnik_mendel(&[none]), Err(FuzzyError::NoRuleFires));
        assert_eq!(karnik_mendel(&[]), Err(FuzzyError::NoRuleFires));
    }
}
