//! [`km_sorted`](super::km_sorted) of eight lists at once, one list per lane: the exact
//! reduction of eq. (12) for eight points of a system whose rules all fire, so that the walks
//! over the switch points, which are chains of dependent adds and compares in one list, run
//! side by side in vector registers.
//!
//! # The bits of `km_sorted`
//! Lane `l` does the operations of `km_sorted` on list `l`, in its order: the same scan (the
//! `if x > max` updates become selects), the same scale, the same sums, the same comparison of
//! each candidate with the best so far, the same clamp. A lane that would leave that path
//! (a rule that does not fire, or weights or consequents outside the common scale's range,
//! where `km_sorted` tracks a scale per rule) is marked, and its list is left to `km_sorted`
//! itself.
use super::{frexp_exponent, COMMON_MAX_C, COMMON_MIN_C, COMMON_MIN_DENOMINATOR, COMMON_MIN_W};
use crate::float::pow2;

/// Lists per call: one per lane of an AVX-512 register of `f64`.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lane = [f64; LANES];

/// `(y_l, y_r)` of each lane's list, and whether lane `l` has `km_sorted`'s value: rule `r` of
/// lane `l` has firing `[lower[r][l], upper[r][l]]` and consequent `cons[r][l]`, each lane's
/// rules sorted by consequent ([`f64::total_cmp`]), at least one rule. A lane is `false` where
/// a rule does not fire (`upper` not > 0), a degree is infinite or NaN, a consequent is NaN,
/// or the degrees or consequents need `km_sorted`'s tracked scale (an infinite consequent
/// does); its values then mean nothing.
#[inline(always)]
pub fn km_sorted_lanes(
    lower: &[Lane],
    upper: &[Lane],
    cons: &[Lane],
) -> (Lane, Lane, [bool; LANES]) {
    let n = cons.len();
    assert!(
        n > 0 && lower.len() == n && upper.len() == n,
        "km_sorted_lanes: lengths differ"
    );
    // the scan of `km_sorted`: every rule fires here, so its `upper > 0` guard is always taken
    let (mut w_max, mut l_max) = ([0.0; LANES], [0.0; LANES]);
    let (mut c_min, mut c_max) = ([f64::INFINITY; LANES], [f64::NEG_INFINITY; LANES]);
    let mut fires = [true; LANES];
    for ((lo, up), c) in lower.iter().zip(upper).zip(cons) {
        for l in 0..LANES {
            // finite degrees and a number for a consequent, as `km_sorted` is given; a lane
            // without them is left to the caller
            let valid = (up[l] < f64::INFINITY) & (lo[l].abs() < f64::INFINITY) & !c[l].is_nan();
            fires[l] &= (up[l] > 0.0) & valid;
            w_max[l] = if up[l] > w_max[l] { up[l] } else { w_max[l] };
            l_max[l] = if lo[l] > l_max[l] { lo[l] } else { l_max[l] };
            c_min[l] = if c[l] < c_min[l] { c[l] } else { c_min[l] };
            c_max[l] = if c[l] > c_max[l] { c[l] } else { c_max[l] };
        }
    }
    let (u_first, u_last) = (upper[0], upper[n - 1]);
    let mut ok = [false; LANES];
    let mut same = [false; LANES];
    let mut scale = [1.0; LANES];
    for l in 0..LANES {
        if !fires[l] {
            continue;
        }
        if c_min[l] == c_max[l] {
            same[l] = true;
            ok[l] = true;
            continue;
        }
        let c_abs = if -c_min[l] > c_max[l] {
            -c_min[l]
        } else {
            c_max[l]
        };
        if w_max[l] >= COMMON_MIN_W && (COMMON_MIN_C..=COMMON_MAX_C).contains(&c_abs) {
            let s = pow2(-frexp_exponent(w_max[l]));
            let t = COMMON_MIN_DENOMINATOR;
            let (lm, u0, u1) = (l_max[l] * s, u_first[l] * s, u_last[l] * s);
            if lm >= t || (l_max[l] == 0.0 && u0 >= t && u1 >= t) {
                scale[l] = s;
                ok[l] = true;
            }
        }
    }
    // `search` with the common scale: the sums at every lower degree, then the walks
    let (mut n0, mut d0) = ([0.0; LANES], [0.0; LANES]);
    for (lo, c) in lower.iter().zip(cons) {
        for l in 0..LANES {
            let w = lo[l] * scale[l];
            n0[l] += w * c[l];
            d0[l] += w;
        }
    }
    let (ln, ld, lhas) = walk((n0, d0), 0..n, true, lower, upper, cons, &scale);
    let (rn, rd, rhas) = walk((n0, d0), (0..n).rev(), false, lower, upper, cons, &scale);
    let (mut yl, mut yr) = ([0.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        let clamp = |y: f64| {
            if y < c_min[l] {
                c_min[l]
            } else if y > c_max[l] {
                c_max[l]
            } else {
                y
            }
        };
        if same[l] {
            (yl[l], yr[l]) = (c_min[l], c_min[l]);
        } else {
            ok[l] &= lhas[l] && rhas[l];
            (yl[l], yr[l]) = (clamp(ln[l] / ld[l]), clamp(rn[l] / rd[l]));
        }
    }
    (yl, yr, ok)
}

/// One walk of `search` in every lane: from the sums `start` at the lower degrees, rule after
/// rule of `order` to its upper degree, the best pair so far (`lower_end`: the smallest ratio,
/// the first of equals; else the largest, the first of equals) and whether there is one.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn walk(
    start: (Lane, Lane),
    order: impl Iterator<Item = usize>,
    lower_end: bool,
    lower: &[Lane],
    upper: &[Lane],
    cons: &[Lane],
    scale: &Lane,
) -> (Lane, Lane, [bool; LANES]) {
    let (mut bn, mut bd, mut has) = ([0.0; LANES], [0.0; LANES], [false; LANES]);
    let (mut an, mut ad) = start;
    better(&an, &ad, lower_end, &mut bn, &mut bd, &mut has);
    for r in order {
        let (lo, up, c) = (&lower[r], &upper[r], &cons[r]);
        for l in 0..LANES {
            let w = (up[l] - lo[l]) * scale[l];
            an[l] += w * c[l];
            ad[l] += w;
        }
        better(&an, &ad, lower_end, &mut bn, &mut bd, &mut has);
    }
    (bn, bd, has)
}

/// `search`'s `better` in every lane: a zero denominator is never a candidate; `n/d` replaces
/// the best `bn/bd` unless it is no better, compared as `n bd` against `bn d`.
#[inline(always)]
fn better(
    an: &Lane,
    ad: &Lane,
    lower_end: bool,
    bn: &mut Lane,
    bd: &mut Lane,
    has: &mut [bool; LANES],
) {
    for l in 0..LANES {
        let (n, d) = (an[l], ad[l]);
        // `&`, not `&&`: both sides are cheap, and no branch stays in the vector loop
        let keep = has[l]
            & if lower_end {
                n * bd[l] >= bn[l] * d
            } else {
                n * bd[l] <= bn[l] * d
            };
        // `d > 0 or NaN`: the scalar code skips a candidate only where `d <= 0`
        let take = ((d > 0.0) | d.is_nan()) & !keep;
        bn[l] = if take { n } else { bn[l] };
        bd[l] = if take { d } else { bd[l] };
        has[l] |= take;
    }
}

#[cfg(test)]
mod tests {
    use super::super::{km_sorted, Firing};
    use super::*;
    use crate::simd::Level;
    use proptest::prelude::*;

    fn firing() -> impl Strategy<Value = Firing> {
        // ties and signed zeros among the consequents, rules that do not fire, degrees from
        // tiny (the tracked scale) to 1; now and then an infinite or NaN degree or consequent,
        // which no good lane may hold
        let inf = f64::INFINITY;
        (
            prop::sample::select(vec![0.0, 1e-300, 1e-160, 0.01, 0.3, 0.7, 1.0, 1.0, inf]),
            prop_oneof![19 => 0.0..=1.0f64, 1 => Just(f64::NAN)],
            prop::sample::select(vec![
                -1.0,
                -0.5,
                -0.0,
                0.0,
                0.5,
                1.0,
                2.0,
                1e-120,
                3e110,
                -0.5,
                1.0,
                0.5,
                inf,
                -inf,
                f64::NAN,
            ]),
            prop::bool::weighted(0.5),
            prop::bool::weighted(0.1),
        )
            .prop_map(|(u, frac, c, spread, zero_lower)| {
                let upper = if spread { u * (0.5 + frac) } else { u };
                Firing {
                    lower: if zero_lower { 0.0 } else { upper * frac },
                    upper,
                    consequent: c,
                }
            })
    }

    fn lists() -> impl Strategy<Value = Vec<Vec<Firing>>> {
        (1usize..=16)
            .prop_flat_map(|n| prop::collection::vec(prop::collection::vec(firing(), n), LANES))
    }

    proptest! {
        // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
        #![proptest_config(prop::test_runner::contextualize_config(
            ProptestConfig { cases: 2000, ..ProptestConfig::default() }
        ))]
        /// Every lane marked good has the bits of `km_sorted` on its list, on every CPU level;
        /// no lane holding an infinite or NaN degree or a NaN consequent is marked good, and a
        /// lane whose rules all fire at degrees near 1 with everyday consequents is.
        #[test]
        fn each_good_lane_has_the_bits_of_km_sorted(mut lists in lists()) {
            let n = lists[0].len();
            for list in &mut lists {
                list.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
            }
            let mut lower = vec![[0.0; LANES]; n];
            let mut upper = vec![[0.0; LANES]; n];
            let mut cons = vec![[0.0; LANES]; n];
            for (l, list) in lists.iter().enumerate() {
                for (r, f) in list.iter().enumerate() {
                    (lower[r][l], upper[r][l], cons[r][l]) = (f.lower, f.upper, f.consequent);
                }
            }
            let run = |level: Level| {
                level.run(
                    #[inline(always)]
                    || km_sorted_lanes(&lower, &upper, &cons),
                )
            };
            let bits = |v: Lane| v.map(f64::to_bits);
            let (yl, yr, ok) = run(Level::Baseline);
            for level in Level::available() {
                let (a, b, k) = run(level);
                prop_assert_eq!(k, ok, "{:?}", level);
                for l in (0..LANES).filter(|&l| ok[l]) {
                    prop_assert_eq!((bits(a)[l], bits(b)[l]), (bits(yl)[l], bits(yr)[l]));
                }
            }
            for (l, list) in lists.iter().enumerate() {
                let valid = list.iter().all(|f| {
                    f.lower.is_finite() && f.upper.is_finite() && !f.consequent.is_nan()
                });
                let everyday = valid && list.iter().all(|f| {
                    f.upper >= 0.01 && f.consequent.abs() <= 2.0 && f.consequent.abs() >= 0.5
                });
                prop_assert!(valid || !ok[l], "lane {} of {:?}", l, list);
                prop_assert!(!everyday || ok[l], "lane {} of {:?}", l, list);
                if ok[l] {
                    let (a, b) = km_sorted(list).expect("a firing list");
                    prop_assert_eq!((yl[l].to_bits(), yr[l].to_bits()), (a.to_bits(), b.to_bits()),
                        "lane {} of {:?}", l, list);
                }
            }
        }
    }
}
