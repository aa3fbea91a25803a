//! The closed form of the Table I DI-IT2-FLC (Section III), valid on the whole plane, with its
//! regions (eqs. 13-14), switching contours (eq. 17, corrected), gradient and aggressiveness
//! (eq. 18).
//!
//! # Derivation (checked against [`super::FuzzySystem`] by the tests)
//! Group the nine rules of Table I by consequent and sum their *upper* firing degrees:
//! `N = n1 (n2 + z2) + z1 n2`, `Z = z1 z2 + n1 p2 + p1 n2`, `P = p1 (p2 + z2) + z1 p2`, where
//! `n_j = max(-s_j, 0)`, `z_j = 1 - |s_j|`, `p_j = max(s_j, 0)` are the upper memberships of the
//! saturated input (`N + Z + P = 1`). With the product t-norm every lower degree is
//! `a = alpha1 * alpha2` times the upper one. In eq. (12), `yl` puts upper weight on the
//! consequents below `yl` and lower weight on those above, so N rules are upper, P rules lower and
//! the Z rules upper exactly when `yl > 0`:
//!
//! `yl = (a P - N) / (N + a P + w_l Z)`, `w_l = 1` if `a P >= N` else `a`;
//! `yr = (P - a N) / (a N + P + w_r Z)`, `w_r = a` if `P >= a N` else `1`.
//!
//! The switch of `w_r` is the switch R = 3 / R = 6 of the paper and happens where `yr = 0`; the
//! switch of `w_l` (L = 3 / L = 6) where `yl = 0`. That is Lemma 1 (eq. 19), and it is why the map
//! is continuous (Theorem 1): both branches give 0 on the switching line.
//!
//! # Findings against the printed paper (see `docs/closed_form_audit.md`)
//! * The map depends on the FOU only through `alpha1 * alpha2` (every rule's lower degree is
//!   `alpha1 alpha2` times its upper degree). Remark 1 calls the two parameters "utterly
//!   independent": they are free to choose, but any two settings with equal product give the same
//!   map.
//! * Eq. (17): `omega23` is right; the two branches of `omega12` are swapped (the printed
//!   `sigma1 < 0` branch is the true `sigma1 >= 0` one and vice versa).
//! * Eqs. (15)-(16) each hold in one quadrant only (or nowhere); [`super::printed`] keeps them
//!   verbatim and the tests record where each one holds.
use super::error::FuzzyError;
use super::sets::{Fou, MIN_ALPHA_PRODUCT};
use crate::error::{Expected, ParamError};
use crate::simd::{self, Level};

/// Regions of eq. (13): `Omega1` below `omega12`, `Omega2` between the contours, `Omega3` above
/// `omega23`. A point on `omega12` is in `Omega1` and a point on `omega23` in `Omega3`, as in
/// eq. (13); where the contours meet (the origin and the corners (1, -1), (-1, 1)) `Omega1` wins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Region {
    /// Omega1 of eq. (13): `L = R = 3`, below omega12.
    Omega1 = 1,
    /// Omega2: `L = 3, R = 6`, between the contours.
    Omega2 = 2,
    /// Omega3: `L = R = 6`, above omega23.
    Omega3 = 3,
}

/// Upper firing degrees summed by consequent class N, Z, P, after saturation to [-1, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassSums {
    /// Rules with consequent N (-1).
    pub n: f64,
    /// Rules with consequent Z (0).
    pub z: f64,
    /// Rules with consequent P (+1).
    pub p: f64,
}

/// `(n, z, p)` of the input saturated to [-1, 1], `x = s.clamp(-1, 1)`: `n = max(-x, 0)`,
/// `z = 1 - |x|`, `p = max(x, 0)`.
///
/// Written for the vector loops in six operations, not the clamp's two and three each after
/// it: `|x| = min(|s|, 1)` and `p = max(min(s, 1), 0)`, and `n = |x| - p`, exact because one of
/// `n` and `p` is 0 (`|x| - |x|` is `+0.0`, like the `max`). The same bits as the plain form
/// for every input that is a number; a NaN input gives numbers here, and the callers' NaN
/// checks decide.
#[inline(always)]
fn memberships(s: f64) -> (f64, f64, f64) {
    let abs = s.abs();
    let t = if abs < 1.0 { abs } else { 1.0 };
    let hi = if s < 1.0 { s } else { 1.0 };
    let p = if hi > 0.0 { hi } else { 0.0 };
    (t - p, 1.0 - t, p)
}

/// Class sums of Table I at `(s1, s2)`. A NaN input is not checked for (it gives numbers):
/// the functions of the map check for it.
#[inline(always)]
pub fn class_sums(s1: f64, s2: f64) -> ClassSums {
    let (n1, z1, p1) = memberships(s1);
    let (n2, z2, p2) = memberships(s2);
    ClassSums {
        n: n1 * (n2 + z2) + z1 * n2,
        z: z1 * z2 + n1 * p2 + p1 * n2,
        p: p1 * (p2 + z2) + z1 * p2,
    }
}

/// Numerators and denominators of `yl` and `yr` (see the module docs).
#[inline(always)]
fn fractions(u: ClassSums, a: f64) -> (f64, f64, f64, f64) {
    // the Z weight `a` or 1 times Z: `a Z` is formed once for both ends (and `1 Z` is `Z`).
    // The weight goes by the sign bit of `nl` (`nr`), which the vector loops select on without
    // a comparison: the same as `< 0` because neither is ever -0.0 (a difference of two sums
    // of non-negative products, none -0.0, is -0.0 only if its first term is); a NaN input's
    // result is NaN by the callers' checks whichever weight it takes.
    let az = a * u.z;
    let nl = a * u.p - u.n;
    let dl = u.n + a * u.p + if nl.is_sign_negative() { az } else { u.z };
    let nr = u.p - a * u.n;
    let dr = a * u.n + u.p + if nr.is_sign_negative() { u.z } else { az };
    (nl, dl, nr, dr)
}

/// `(yl, yr)` of eq. (12) for Table I in closed form. NaN in, NaN out.
#[inline(always)]
pub fn type_reduce(s1: f64, s2: f64, fou: Fou) -> (f64, f64) {
    let (nl, dl, nr, dr) = fractions(class_sums(s1, s2), fou.product());
    if s1.is_nan() || s2.is_nan() {
        return (f64::NAN, f64::NAN);
    }
    (nl / dl, nr / dr)
}

/// `phi(s1, s2)` of eqs. (11) and (14), one division. `a = alpha1 * alpha2` must be in (0, 1]
/// (use [`fuzzy_map`] for a checked [`Fou`]). NaN in, NaN out.
#[inline(always)]
pub fn fuzzy_map_product(s1: f64, s2: f64, a: f64) -> f64 {
    let (nl, dl, nr, dr) = fractions(class_sums(s1, s2), a);
    // dl, dr >= a > 0 because N + Z + P = 1 and every weight is at least a
    let phi = 0.5 * (nl * dr + nr * dl) / (dl * dr);
    if s1.is_nan() || s2.is_nan() {
        f64::NAN
    } else {
        phi
    }
}

/// `phi(s1, s2)` of eqs. (11) and (14). NaN in, NaN out.
#[inline]
pub fn fuzzy_map(s1: f64, s2: f64, fou: Fou) -> f64 {
    fuzzy_map_product(s1, s2, fou.product())
}

/// `phi` over slices: `out[i] = phi(s1[i], s2[i])`, at the CPU's widest vector level
/// ([`crate::simd::selected`]). Branch-free, so the compiler vectorises it; every level gives
/// the bits of [`fuzzy_map`]. Panics if the lengths differ (callers check shapes first).
pub fn fuzzy_map_slice(s1: &[f64], s2: &[f64], fou: Fou, out: &mut [f64]) {
    fuzzy_map_slice_at(simd::selected(), s1, s2, fou, out)
}

/// [`fuzzy_map_slice`] at a given [`Level`] (for tests and benchmarks of each level).
pub fn fuzzy_map_slice_at(level: Level, s1: &[f64], s2: &[f64], fou: Fou, out: &mut [f64]) {
    let a = fou.product();
    simd::map2(level, s1, s2, out, move |x, y| fuzzy_map_product(x, y, a));
}

/// `(yl, yr)` over slices, at the [`crate::simd::selected`] level; the bits of
/// [`type_reduce`]. Panics if the lengths differ.
pub fn type_reduce_slice(s1: &[f64], s2: &[f64], fou: Fou, yl: &mut [f64], yr: &mut [f64]) {
    type_reduce_slice_at(simd::selected(), s1, s2, fou, yl, yr)
}

/// [`type_reduce_slice`] at a given [`Level`].
pub fn type_reduce_slice_at(
    level: Level,
    s1: &[f64],
    s2: &[f64],
    fou: Fou,
    yl: &mut [f64],
    yr: &mut [f64],
) {
    let n = yl.len();
    assert!(s1.len() == n && s2.len() == n && yr.len() == n);
    level.run(
        #[inline(always)]
        move || {
            for (((l, r), &x), &y) in yl.iter_mut().zip(yr.iter_mut()).zip(s1).zip(s2) {
                (*l, *r) = type_reduce(x, y, fou);
            }
        },
    )
}

/// The switching contours `(omega12(s1), omega23(s1))` of eq. (17), corrected:
///
/// * `s1 < 0`: `omega12 = -a s1 / (1 + (1 - a) s1)`, `omega23 = -s1 / (a - (1 - a) s1)`;
/// * `s1 >= 0`: `omega12 = -s1 / (a + (1 - a) s1)`, `omega23 = -a s1 / (1 - (1 - a) s1)`;
///
/// with `a = alpha1 * alpha2`. `omega12` is where `yr = 0` and `omega23` where `yl = 0`
/// (Lemma 1). `s1` is saturated to [-1, 1] first; NaN in, NaN out. See [`contours_product`]
/// for the accuracy.
#[inline]
pub fn contours(s1: f64, fou: Fou) -> (f64, f64) {
    contours_product(s1, fou.product())
}

/// [`contours`] of the product `a = alpha1 * alpha2`, any `a` in (0, 1] (also below
/// [`MIN_ALPHA_PRODUCT`], down to the subnormals).
///
/// Written without cancellation, so that each contour is within a few ulps (relative error at
/// most about `5 * 2^-53`; the tests compare with exact rationals) of its exact value at every
/// `s1` and `a`, and exactly -1 or 1 at the corners `|s1| = 1`: with `t = |s1|`, the
/// denominator `1 - (1 - a) t` of the printed form cancels as `t -> 1` (to 0 when
/// `a < 1.1e-16`: an infinite contour), so where `(1 - a) t > 1/2` it is summed instead as
/// `(1 - t) + a t` (`1 - t` is exact there, both terms are >= 0); the other denominator,
/// `a + (1 - a) t`, is a sum of non-negative terms already. For a subnormal `a` the product
/// `a t` is formed at a scale of `2^600` (exact), so that it keeps its 53 bits.
#[inline]
pub fn contours_product(s1: f64, a: f64) -> (f64, f64) {
    let x = s1.clamp(-1.0, 1.0);
    let t = x.abs();
    let b = 1.0 - a;
    // omega12 for s1 < 0 and -omega23 for s1 >= 0: a t / (1 - b t)
    let thin = {
        let bt = b * t;
        if bt <= 0.5 {
            a * t / (1.0 - bt) // 1 - bt >= 1/2: no cancellation
        } else if a >= 2.0 * f64::MIN_POSITIVE {
            let p = a * t;
            p / ((1.0 - t) + p) // t > 1/2: 1 - t is exact
        } else {
            const SCALE: f64 = f64::from_bits((1023 + 600) << 52); // 2^600
            let p = (a * SCALE) * t;
            p / ((1.0 - t) * SCALE + p)
        }
    };
    // -omega12 for s1 >= 0 and omega23 for s1 < 0: t / (a + b t), both terms >= 0
    let wide = t / (a + b * t);
    // `+ 0.0` turns the -0.0 at the origin into 0.0
    if x < 0.0 {
        (thin, wide)
    } else if x >= 0.0 {
        (-wide + 0.0, -thin + 0.0)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// The region of eq. (13) of the saturated point, from the contours of eq. (17). `None` for NaN.
#[inline]
pub fn region(s1: f64, s2: f64, fou: Fou) -> Option<Region> {
    let (w12, w23) = contours(s1, fou);
    let y = s2.clamp(-1.0, 1.0);
    if y.is_nan() || w12.is_nan() {
        None
    } else if y <= w12 {
        Some(Region::Omega1)
    } else if y < w23 {
        Some(Region::Omega2)
    } else {
        Some(Region::Omega3)
    }
}

/// Memberships and their derivatives; `None` on a kink (s = 0 or |s| = 1).
#[inline]
fn memberships_d(s: f64) -> Option<[f64; 6]> {
    if s == 0.0 || s.abs() == 1.0 {
        return None;
    }
    let (n, z, p) = memberships(s);
    // derivatives of (n, z, p); zero beyond the edge, where the input is saturated
    let d = if s.abs() > 1.0 {
        (0.0, 0.0, 0.0)
    } else if s < 0.0 {
        (-1.0, 1.0, 0.0)
    } else {
        (0.0, -1.0, 1.0)
    };
    Some([n, z, p, d.0, d.1, d.2])
}

/// `(dphi/ds1, dphi/ds2)` where phi is differentiable off its kink set.
///
/// phi is piecewise rational; its pieces meet on the axes `s_j = 0`, on the edges `|s_j| = 1`
/// (the saturation) and, for `alpha1 alpha2 < 1`, on the contours `omega12` and `omega23`, where
/// the one-sided gradients differ (tests show it). On that set this returns `(NaN, NaN)`, also at
/// the few isolated points of it (such as the corners (1, 1), where phi is locally constant) where
/// the one-sided gradients happen to agree, rather than decide differentiability by a floating-
/// point comparison. Beyond the edges the derivative with respect to a saturated input is 0.
pub fn gradient(s1: f64, s2: f64, fou: Fou) -> (f64, f64) {
    const NAN2: (f64, f64) = (f64::NAN, f64::NAN);
    let a = fou.product();
    let (Some(m1), Some(m2)) = (memberships_d(s1), memberships_d(s2)) else {
        return NAN2;
    };
    if s1.is_nan() || s2.is_nan() {
        return NAN2;
    }
    let [n1, z1, p1, dn1, dz1, dp1] = m1;
    let [n2, z2, p2, dn2, dz2, dp2] = m2;
    let u = ClassSums {
        n: n1 * (n2 + z2) + z1 * n2,
        z: z1 * z2 + n1 * p2 + p1 * n2,
        p: p1 * (p2 + z2) + z1 * p2,
    };
    // d(N, Z, P)/ds1 and d(N, Z, P)/ds2
    let dx = ClassSums {
        n: dn1 * (n2 + z2) + dz1 * n2,
        z: dz1 * z2 + dn1 * p2 + dp1 * n2,
        p: dp1 * (p2 + z2) + dz1 * p2,
    };
    let dy = ClassSums {
        n: n1 * (dn2 + dz2) + z1 * dn2,
        z: z1 * dz2 + n1 * dp2 + p1 * dn2,
        p: p1 * (dp2 + dz2) + z1 * dp2,
    };
    let (nl, dl, nr, dr) = fractions(u, a);
    if a < 1.0 && u.z > 0.0 && (nl == 0.0 || nr == 0.0) {
        return NAN2; // on a switching contour: the Z weight jumps, so does the gradient
    }
    let wl = if nl < 0.0 { a } else { 1.0 };
    let wr = if nr < 0.0 { 1.0 } else { a };
    let (yl, yr) = (nl / dl, nr / dr);
    // y = n/d  =>  dy = (dn - y dd) / d
    let part = |d: ClassSums| {
        let dyl = ((a * d.p - d.n) - yl * (d.n + a * d.p + wl * d.z)) / dl;
        let dyr = ((d.p - a * d.n) - yr * (a * d.n + d.p + wr * d.z)) / dr;
        0.5 * (dyl + dyr)
    };
    (part(dx), part(dy))
}

/// Eq. (18) of the product `a = alpha1 alpha2`.
const fn eq18(a: f64) -> f64 {
    std::f64::consts::FRAC_1_SQRT_2 * (a + 1.0 / a)
}

/// Eq. (18): the aggressiveness `(sqrt 2 / 2)(a + 1/a)`, `a = alpha1 alpha2`. It is the slope of
/// phi at the origin along `(1, 1)/sqrt 2` (and along `-(1, 1)/sqrt 2`): a one-sided directional
/// derivative, because phi has a kink at the origin and no gradient there. Finite for every
/// [`Fou`]: at most [`MAX_AGGRESSIVENESS`].
pub fn aggressiveness(fou: Fou) -> f64 {
    eq18(fou.product())
}

/// The aggressiveness of the thinnest FOU accepted, eq. (18) at `alpha1 alpha2 =`
/// [`MIN_ALPHA_PRODUCT`] (about 7.07e149): the largest value
/// [`alpha_product_for_aggressiveness`] accepts.
pub const MAX_AGGRESSIVENESS: f64 = eq18(MIN_ALPHA_PRODUCT);

/// The inverse of eq. (18): the product `alpha1 * alpha2` in [`MIN_ALPHA_PRODUCT`, 1] whose
/// aggressiveness is `value`. The domain is what accepted FOUs reach: `value` in
/// `[sqrt(2), MAX_AGGRESSIVENESS]`, from the type-1 FOU to the thinnest one (the other root of
/// `a + 1/a = k`, `> 1`, is not an FOU, and a larger `value` would need a product below
/// `MIN_ALPHA_PRODUCT`); anything else is a [`FuzzyError::Param`] naming `value`. Eq. (18) of the
/// result gives `value` back to a few ulps.
pub fn alpha_product_for_aggressiveness(value: f64) -> Result<f64, FuzzyError> {
    use std::f64::consts::SQRT_2;
    if !(SQRT_2..=MAX_AGGRESSIVENESS).contains(&value) {
        return Err(ParamError::new(
            "value",
            value,
            Expected::Custom(
                format!(
                    "must be finite and in [{SQRT_2}, {MAX_AGGRESSIVENESS:e}], the \
                     aggressiveness of the type-1 FOU up to that of the thinnest accepted, \
                     alpha1 * alpha2 = {MIN_ALPHA_PRODUCT:e}"
                )
                .into(),
            ),
        )
        .into());
    }
    // a + 1/a = k; the root in (0, 1] is (k - sqrt(k^2 - 4)) / 2 = 2 / (k + sqrt(k^2 - 4)),
    // written without cancellation and without squaring k; k <= 1e150, so nothing overflows.
    // The clamp keeps rounding at either end of the domain inside [MIN_ALPHA_PRODUCT, 1].
    let k = SQRT_2 * value;
    let root = ((1.0 - 2.0 / k) * (1.0 + 2.0 / k)).max(0.0).sqrt();
    Ok((2.0 / (k * (1.0 + root))).clamp(MIN_ALPHA_PRODUCT, 1.0))
}

#[cfg(test)]
mod tests;
