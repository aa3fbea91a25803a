//! Powers of two on `f64`, built from the bits: the exponent of a float, exact `2^k`, and
//! scaling by `2^k`. The exact Karnik-Mendel search ([`crate::fuzzy::type_reduction`]) and the
//! geometric controller ([`crate::control::geometric`]) scale values to about 1 with these, so
//! that neither overflow nor underflow can distort what they compute.
//!
//! One convention throughout: [`ilogb`] is IEEE 754's `logB`, `floor(log2 |x|)` (so `x 2^-e`
//! is in `[1, 2)`); a caller wanting C's `frexp` exponent (`x 2^-e` in `[1/2, 1)`) adds one.
//! Two scalings with distinct names, since they round differently near the subnormal range:
//! [`scalbn`] rounds once (C's `scalbn`), [`scale_by_steps`] in steps of `2^1000`, each of
//! which may round when it lands below `2^-1022`.

/// `floor(log2 |x|)` for finite `x != 0`, subnormals included (`-1074..=1023`), as IEEE 754's
/// `logB`; `-1075` for a zero and `1024` for an infinity or a NaN (so that `.max(-1022)` and
/// `.clamp(-1022, 1022)` keep a caller's scale a normal power of two).
#[inline(always)]
pub fn ilogb(x: f64) -> i32 {
    let bits = x.to_bits() & !(1u64 << 63);
    let biased = (bits >> 52) as i32;
    if biased == 0 {
        // a subnormal's leading bit stands for 2^(its position - 1074); a zero has none
        (64 - bits.leading_zeros()) as i32 - 1075
    } else {
        biased - 1023
    }
}

/// `2^k` exactly, for `k` in `-1074..=1023` (subnormal below `-1022`).
#[inline(always)]
pub fn pow2(k: i32) -> f64 {
    debug_assert!((-1074..=1023).contains(&k));
    if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (k + 1074))
    }
}

/// `x 2^k` correctly rounded (one rounding, in the last product), for any `k` and any `x`: 0
/// or an infinity beyond the float range. musl's `scalbn`.
pub fn scalbn(x: f64, k: i32) -> f64 {
    let (mut y, mut n) = (x, k);
    if n > 1023 {
        y *= pow2(1023);
        n -= 1023;
        if n > 1023 {
            y *= pow2(1023);
            n = (n - 1023).min(1023);
        }
    } else if n < -1022 {
        // land the final factor above 2^-969 so that only the last product rounds
        y *= pow2(-1022 + 53);
        n += 1022 - 53;
        if n < -1022 {
            y *= pow2(-1022 + 53);
            n = (n + 1022 - 53).max(-1022);
        }
    }
    y * pow2(n)
}

/// `x 2^n` for any `n` (0 or an infinity beyond the float range), in steps of `2^1000` and a
/// last step of at most that. Each step is exact unless it lands below `2^-1022`, so this is
/// [`scalbn`] except that a result reached through a subnormal intermediate may be rounded
/// twice. The geometric controller's scaling, kept so that its flights do not change by a bit.
pub fn scale_by_steps(mut x: f64, mut n: i32) -> f64 {
    while n > 1000 {
        x *= pow2(1000);
        n -= 1000;
        if !x.is_finite() || x == 0.0 {
            return x;
        }
    }
    while n < -1000 {
        x *= pow2(-1000);
        n += 1000;
        if x == 0.0 {
            return x;
        }
    }
    x * pow2(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLES: [f64; 10] = [
        5e-324,
        1e-310,
        f64::MIN_POSITIVE,
        0.5,
        0.75,
        1.0,
        3.0,
        1e300,
        f64::MAX,
        -2.5,
    ];

    #[test]
    fn ilogb_is_floor_log2_over_the_whole_range() {
        for x in SAMPLES {
            let e = ilogb(x);
            assert!(
                scalbn(x.abs(), -e) >= 1.0 && scalbn(x.abs(), -e) < 2.0,
                "{x}"
            );
        }
        assert_eq!(ilogb(5e-324), -1074);
        assert_eq!(ilogb(f64::MIN_POSITIVE), -1022);
        assert_eq!(ilogb(f64::MIN_POSITIVE / 2.0), -1023);
        assert_eq!(ilogb(1.0), 0);
        assert_eq!(ilogb(-1.0), 0);
        assert_eq!(ilogb(1.999), 0);
        assert_eq!(ilogb(f64::MAX), 1023);
        assert_eq!(ilogb(0.0), -1075);
        assert_eq!(ilogb(-0.0), -1075);
        assert_eq!(ilogb(f64::INFINITY), 1024);
        assert_eq!(ilogb(f64::NAN), 1024);
        for k in -1074..=1023 {
            assert_eq!(ilogb(pow2(k)), k);
        }
    }

    #[test]
    fn pow2_is_exact_from_the_least_subnormal_to_the_largest_power() {
        assert_eq!(pow2(-1074), 5e-324);
        assert_eq!(pow2(-1022), f64::MIN_POSITIVE);
        assert_eq!(pow2(0), 1.0);
        assert_eq!(pow2(1023), 2f64.powi(1023));
        for k in -1073..=1023 {
            assert_eq!(pow2(k), 2.0 * pow2(k - 1), "{k}");
        }
    }

    #[test]
    fn scalbn_rounds_once() {
        for x in SAMPLES {
            let e = ilogb(x);
            assert_eq!(scalbn(scalbn(x, -e), e), x, "{x}");
        }
        assert_eq!(scalbn(1.0, -1074), 5e-324);
        assert_eq!(scalbn(1.0, -1075), 0.0); // a tie, to even
        assert_eq!(scalbn(3.0, -1075), 2.0 * 5e-324); // 1.5 ulp rounds to even, once
        assert_eq!(scalbn(1.0, 1024), f64::INFINITY);
        assert_eq!(scalbn(5e-324, 1074 + 1023), 2f64.powi(1023));
        assert_eq!(scalbn(f64::MAX, -2098), 5e-324); // (2 - 2^-52) 2^-1075 rounds up
        assert_eq!(scalbn(f64::MAX, -2100), 0.0);
        assert_eq!(scalbn(-3.0, 2), -12.0);
        assert!(scalbn(f64::NAN, 3).is_nan());
    }

    #[test]
    fn scale_by_steps_is_exact_while_it_stays_normal() {
        for x in SAMPLES {
            for n in [-1500, -1000, -7, 0, 7, 1000, 1500] {
                let want = scalbn(x, n);
                if want.abs() >= f64::MIN_POSITIVE {
                    assert_eq!(scale_by_steps(x, n).to_bits(), want.to_bits(), "{x} {n}");
                }
            }
        }
        assert_eq!(scale_by_steps(1.0, 2000), f64::INFINITY);
        assert_eq!(scale_by_steps(1.0, -2000), 0.0);
        assert_eq!(scale_by_steps(3.0, -1074 - 1), scalbn(3.0, -1075));
        assert_eq!(scale_by_steps(0.0, 5000), 0.0);
    }

    #[test]
    fn the_two_scalings_differ_only_by_a_second_rounding_below_the_normal_range() {
        // 2.6 2^-1074 after the first step of 2^-1000 rounds to 3 2^-1074, whose half is a
        // tie that goes to even (2 2^-1074); once rounded, 1.3 2^-1074 is 1 2^-1074
        let x = 2.6 * pow2(-74);
        assert_eq!(scale_by_steps(x, -1001), 2.0 * 5e-324);
        assert_eq!(scalbn(x, -1001), 5e-324);
    }
}
