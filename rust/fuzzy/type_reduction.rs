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
use super::error::FuzzyError;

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

/// Eq. (11): the output is the centre of the type-reduced interval.
#[inline]
pub fn centre(yl: f64, yr: f64) -> f64 {
    0.5 * (yl + yr)
}

/// `(yl, yr)` of eq. (12) for any number of rules, in any order.
///
/// Errors: a firing interval outside `0 <= lower <= upper < inf` or a non-finite consequent
/// (`BadFiring`, `BadConsequent`), and [`FuzzyError::NoRuleFires`] when every upper degree is 0,
/// because then no weight vector has a positive sum and eq. (12) has no value.
pub fn karnik_mendel(rules: &[Firing]) -> Result<(f64, f64), FuzzyError> {
    for (index, r) in rules.iter().enumerate() {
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
    let mut sorted = rules.to_vec();
    sorted.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
    km_sorted(&sorted).ok_or(FuzzyError::NoRuleFires)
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
#[inline]
pub fn km_sorted(rules: &[Firing]) -> Option<(f64, f64)> {
    if !rules.iter().any(|r| r.upper > 0.0) {
        return None;
    }
    let (mut n0, mut d0) = (0.0, 0.0);
    for r in rules {
        n0 += r.lower * r.consequent;
        d0 += r.lower;
    }
    // a zero denominator (nothing fires at that switch point) is never a candidate
    let better = |best: &mut Option<(f64, f64)>, n: f64, d: f64, lower: bool| {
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
    let (mut left, mut right) = (None, None);
    better(&mut left, n0, d0, true);
    better(&mut right, n0, d0, false);
    let (mut nl, mut dl) = (n0, d0);
    for r in rules {
        nl += (r.upper - r.lower) * r.consequent;
        dl += r.upper - r.lower;
        better(&mut left, nl, dl, true);
    }
    let (mut nr, mut dr) = (n0, d0);
    for r in rules.iter().rev() {
        nr += (r.upper - r.lower) * r.consequent;
        dr += r.upper - r.lower;
        better(&mut right, nr, dr, false);
    }
    match (left, right) {
        (Some((ln, ld)), Some((rn, rd))) => Some((ln / ld, rn / rd)),
        _ => None,
    }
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
    fn all_lower_degrees_zero_is_exact() {
        // the review's counterexample: a subtractive yr denominator returned 4.0 here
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
