//! `e^a` for `a <= 0`, the exponential of a Gaussian membership `exp(-z^2 / 2)`, written so
//! that a loop over many points vectorises: no call into libm (which the compiler cannot
//! vectorise), no branch, no float-to-integer conversion.
//!
//! The usual reduction: `a = k ln 2 + r` with `k` the nearest integer to `a / ln 2` and
//! `|r| <= ln 2 / 2`, `ln 2` split in two (fdlibm's `ln2_hi`, whose low bits are zero so that
//! `k ln2_hi` is exact, and `ln2_lo`); `e^r` by its Taylor polynomial of degree 13 (the
//! truncation about `6e-18` relatively at the ends), as `1 + (r + r^2 q(r))` with `q` by
//! Estrin's scheme; then the exact factor `2^k` from the bits. Every operation is one IEEE 754
//! rounding (Rust neither fuses nor reassociates), so the result has the same bits on every
//! CPU level ([`crate::simd`]) and in a scalar call as in a vectorised loop. Its error,
//! measured over a million arguments, is at most 1 ulp from libm's `exp` (the test allows 2).
//!
//! Below [`FAST_MIN`] (where `e^a` nears the subnormal range) and for NaN the callers take
//! `f64::exp` instead: [`exp_nonpositive`] does so itself; a vectorised loop checks first
//! whether any argument needs it ([`needs_libm`]) and, if one does, takes
//! [`exp_nonpositive`] for the whole slice.

/// The smallest argument of the polynomial path: `e^-700` is about `1e-304`, so `2^k` is a
/// normal number and the product with `e^r` cannot land below `2^-1022`.
pub const FAST_MIN: f64 = -700.0;

/// fdlibm's `ln2_hi` (`6.93147180369123816490e-01`) and `ln2_lo`
/// (`1.90821492927058770002e-10`), from their bits.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// `1.5 2^52`: adding it rounds to an integer (to nearest, ties to even), which then sits in
/// the low bits of the sum's mantissa.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
/// `1 / k!` for `k = 2..=13`.
const C: [f64; 12] = [
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// Whether `a` is left to `f64::exp`: below [`FAST_MIN`], or NaN.
#[inline(always)]
pub fn needs_libm(a: f64) -> bool {
    a < FAST_MIN || a.is_nan()
}

/// `e^a` by the polynomial for `a` in `[FAST_MIN, 0]`; any other argument is first clamped
/// to that range (a caller that may pass one fixes it with [`needs_libm`]).
#[inline(always)]
pub fn exp_fast(a: f64) -> f64 {
    let a = if a >= FAST_MIN { a } else { FAST_MIN };
    let a = if a <= 0.0 { a } else { 0.0 };
    let t = a * INV_LN2 + SHIFTER;
    let kf = t - SHIFTER;
    // k in -1010..=0: the low bits of t's mantissa, as a two's-complement difference
    let k = t.to_bits().wrapping_sub(SHIFTER.to_bits());
    let scale = f64::from_bits(k.wrapping_add(1023) << 52);
    let r = (a - kf * LN2_HI) - kf * LN2_LO;
    // e^r = 1 + (r + r^2 q(r)), q of degree 11 by Estrin's scheme: a short chain of
    // dependent operations, so that the loops over points overlap them
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p0 = C[0] + C[1] * r;
    let p1 = C[2] + C[3] * r;
    let p2 = C[4] + C[5] * r;
    let p3 = C[6] + C[7] * r;
    let p4 = C[8] + C[9] * r;
    let p5 = C[10] + C[11] * r;
    let q0 = p0 + p1 * r2;
    let q1 = p2 + p3 * r2;
    let q2 = p4 + p5 * r2;
    let q = (q0 + q1 * r4) + q2 * r8;
    (1.0 + (r + r2 * q)) * scale
}

/// `e^a` for `a <= 0` (and NaN): [`exp_fast`], or `f64::exp` where [`needs_libm`].
#[inline(always)]
pub fn exp_nonpositive(a: f64) -> f64 {
    if needs_libm(a) {
        a.exp()
    } else {
        exp_fast(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance of `a` from `b` in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        let ulp = f64::from_bits(b.to_bits() + 1) - b;
        (a - b).abs() / ulp
    }

    #[test]
    fn within_two_ulp_of_libm_on_a_million_arguments() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut worst = 0.0f64;
        for i in 0..1_000_000 {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            // half over the whole fast range, half over memberships' usual [-10, 0]
            let a = if i % 2 == 0 { FAST_MIN * u } else { -10.0 * u };
            worst = worst.max(ulps(exp_nonpositive(a), a.exp()));
        }
        println!("exp_nonpositive: worst {worst} ulp of libm over 1e6 arguments");
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    fn edges() {
        assert_eq!(exp_nonpositive(0.0).to_bits(), 1.0f64.to_bits());
        assert_eq!(exp_nonpositive(-0.0).to_bits(), 1.0f64.to_bits());
        assert_eq!(exp_nonpositive(-1e-300), 1.0);
        assert_eq!(exp_nonpositive(f64::NEG_INFINITY), 0.0);
        assert!(exp_nonpositive(f64::NAN).is_nan());
        // the libm side of the cut, subnormal results included
        for a in [-700.5, -708.0, -740.0, -745.0, -746.0, -1e308] {
            assert_eq!(exp_nonpositive(a).to_bits(), a.exp().to_bits(), "{a}");
        }
        // the fast side of the cut and the ends of a reduction interval
        for a in [
            FAST_MIN,
            -0.5 * std::f64::consts::LN_2,
            -std::f64::consts::LN_2,
            -1.0,
        ] {
            assert!(ulps(exp_nonpositive(a), a.exp()) <= 2.0, "{a}");
        }
        // monotone over a fine grid around 0 and across reduction boundaries
        let mut prev = 1.0f64;
        for i in 1..200_000 {
            let a = -(i as f64) * 1e-4;
            let v = exp_nonpositive(a);
            assert!(v <= prev, "{a}");
            prev = v;
        }
    }
}
