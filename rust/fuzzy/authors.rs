//! The fuzzy map as the authors' ROS node evaluates it: the closed form coded in
//! `DI_IT2_FLC_FM::phi` of `src/DI-IT2-FLC-FM.cpp` in the public repository
//! `andriyukr/controllers`, with its helpers `phi1`, `phi2`, `phi3`, `omega12` and `omega23`.
//!
//! With `a = alpha1 * alpha2`, `x = sigma1`, `y = sigma2` (the node multiplies `alpha1` and
//! `alpha2` everywhere, so it too depends on the product only):
//!
//! * region: `Omega1` if `y <= omega12(x)`, else `Omega2` if `y <= omega23(x)`, else `Omega3`
//!   (`phi`); a point on a contour goes to the lower region, as in eq. (13);
//! * `omega12(x) = -a x / (x - a x + 1)` for `x <= 0`, `-x / (x + a - a x)` for `x > 0`: the
//!   corrected eq. (17) (the printed one has its branches swapped), so the node's contours
//!   are the true ones;
//! * `omega23(x) = -x / (a - x + a x)` for `x <= 0`, `-a x / (a x - x + 1)` for `x > 0`:
//!   eq. (17) as printed, which is right;
//! * on each region `phi` is half the sum of two fractions (`yr` and `yl`), whose numerators and
//!   denominators are products of `x + 1`, `x - 1`, `y + 1`, `y - 1`, `x`, `y` and `a`. They
//!   are eqs. (16) rederived for one quadrant each: `phi1` is the exact map of quadrant 3
//!   (both inputs <= 0), `phi3` that of quadrant 1 (both >= 0), and `phi2` the exact map of
//!   the `Omega2` strip of quadrant 4 (`x > 0 > y`).
//!
//! So the map equals exact Karnik-Mendel type reduction (eq. 12, [`super::closed_form`]) where
//! `sigma1` and `sigma2` share a sign, and on quadrant 4's `Omega2` strip; elsewhere in
//! quadrants 2 and 4 it does not (see `docs/closed_form_audit.md`). Measured on a 201 x 201
//! grid of [-1, 1]^2: in quadrant 4 it is up to 1 off (at the corner (1, -1) it gives -1 where
//! only Z rules fire and KM gives 0), and in quadrant 2 `phi2`'s denominator vanishes on a
//! curve inside `Omega2` when `a < 1`, so the map has a pole there (|phi| of 59 at (-0.1, 0.3)
//! with `a = 0.25`, 490 at (-0.09, 0.1) with `a = 0.09`). It is not odd either.
//!
//! The node clamps both inputs to [-1, 1] before (`bound`); this function does not, so that
//! the tests can state where it agrees with the definition. Use it through
//! [`crate::control::Law::Authors`].
//!
//! Each formula is written here in a rearranged but equal form (checked against values of the
//! node's expressions in the tests), with `m = (1 + x)(1 + y)` and `q = (1 - x)(1 - y)`:
//!
//! * `phi1 = a (m - 1) / (2 ((1 - a) m + a)) + (m - 1) / (2 (1 - (1 - a) m))`;
//! * `phi2 = (P - a N) / (2 ((1 - a) P + a)) - (N - a P) / (2 ((1 - a) N + a))` with
//!   `P = x (1 + y)`, `N = y (x - 1)`: the quadrant-4 class sums of the P and N rules;
//! * `phi3 = a (1 - q) / (2 ((1 - a) q + a)) + (1 - q) / (2 (1 - (1 - a) q))`.

/// The node's `omega12` \[-\]: the lower contour of eq. (17), corrected branches.
#[inline]
pub fn omega12(x: f64, a: f64) -> f64 {
    if x <= 0.0 {
        -a * x / (1.0 + (1.0 - a) * x)
    } else {
        -x / (a + (1.0 - a) * x)
    }
}

/// The node's `omega23` \[-\]: the upper contour of eq. (17), as printed.
#[inline]
pub fn omega23(x: f64, a: f64) -> f64 {
    if x <= 0.0 {
        -x / (a - (1.0 - a) * x)
    } else {
        -a * x / (1.0 - (1.0 - a) * x)
    }
}

/// The node's `phi1` (its `Omega1` piece): exact on quadrant 3.
#[inline]
pub fn phi1(x: f64, y: f64, a: f64) -> f64 {
    let m = (1.0 + x) * (1.0 + y);
    let u = m - 1.0;
    0.5 * (a * u / ((1.0 - a) * m + a) + u / (1.0 - (1.0 - a) * m))
}

/// The node's `phi2` (its `Omega2` piece): exact on the `Omega2` strip of quadrant 4; its
/// second denominator vanishes inside quadrant 2 when `a < 1`.
#[inline]
pub fn phi2(x: f64, y: f64, a: f64) -> f64 {
    let p = x * (1.0 + y);
    let n = y * (x - 1.0);
    0.5 * ((p - a * n) / ((1.0 - a) * p + a) - (n - a * p) / ((1.0 - a) * n + a))
}

/// The node's `phi3` (its `Omega3` piece): exact on quadrant 1.
#[inline]
pub fn phi3(x: f64, y: f64, a: f64) -> f64 {
    let q = (1.0 - x) * (1.0 - y);
    let w = 1.0 - q;
    0.5 * (a * w / ((1.0 - a) * q + a) + w / (1.0 - (1.0 - a) * q))
}

/// The node's region of `(x, y)`, as eq. (13) numbers them (1, 2 or 3).
#[inline]
pub fn region(x: f64, y: f64, a: f64) -> u8 {
    if y <= omega12(x, a) {
        1
    } else if y <= omega23(x, a) {
        2
    } else {
        3
    }
}

/// `phi(x, y)` as the node computes it, `a = alpha1 * alpha2` in (0, 1], inputs already
/// saturated to [-1, 1]. NaN in, NaN out (a NaN input fails both comparisons and lands in
/// `Omega3`, whose formula returns NaN).
#[inline]
pub fn phi(x: f64, y: f64, a: f64) -> f64 {
    match region(x, y, a) {
        1 => phi1(x, y, a),
        2 => phi2(x, y, a),
        _ => phi3(x, y, a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::closed_form::fuzzy_map_product as km;

    /// Products of the paper's settings (PS-1..3) and the type-1 map.
    const PRODUCTS: [f64; 4] = [0.09, 0.25, 0.81, 1.0];

    fn grid() -> impl Iterator<Item = (f64, f64)> {
        (0..=100)
            .flat_map(|i| (0..=100).map(move |j| (-1.0 + 0.02 * i as f64, -1.0 + 0.02 * j as f64)))
    }

    #[test]
    fn equals_exact_km_where_the_inputs_share_a_sign() {
        for a in PRODUCTS {
            for (x, y) in grid().filter(|(x, y)| x * y >= 0.0) {
                let (ours, theirs) = (km(x, y, a), phi(x, y, a));
                assert!(
                    (ours - theirs).abs() <= 1e-12,
                    "a {a} at ({x}, {y}): {theirs} vs {ours}"
                );
            }
        }
    }

    #[test]
    fn equals_exact_km_on_the_omega2_strip_of_quadrant_4() {
        for a in PRODUCTS {
            for (x, y) in grid().filter(|&(x, y)| x > 0.0 && y < 0.0 && region(x, y, a) == 2) {
                assert!(
                    (km(x, y, a) - phi(x, y, a)).abs() <= 1e-12,
                    "a {a} at ({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn the_contours_are_the_corrected_eq17() {
        // on omega12 the exact yr is 0 and on omega23 the exact yl is 0 (Lemma 1)
        use crate::fuzzy::{closed_form::type_reduce, Fou};
        for alpha in [0.3, 0.5, 0.9] {
            let fou = Fou::new(alpha, alpha).unwrap();
            let a = fou.product();
            for i in 0..=40 {
                let x = -1.0 + 0.05 * i as f64;
                assert!(
                    type_reduce(x, omega12(x, a), fou).1.abs() <= 1e-12,
                    "omega12 at {x}"
                );
                assert!(
                    type_reduce(x, omega23(x, a), fou).0.abs() <= 1e-12,
                    "omega23 at {x}"
                );
            }
        }
    }

    #[test]
    fn values_of_the_nodes_expressions() {
        // the node's expressions as written there, evaluated in double precision
        for (x, y, a, want, r) in [
            (0.3, -0.9, 0.25, -0.7949441001215648, 1),
            (0.9, -0.3, 0.25, 0.7949441001215649, 3),
            (1.0, -1.0, 0.25, -1.0, 1),
            (-0.1, 0.3, 0.25, 59.34426229508059, 2),
            (-0.3, 0.6, 0.25, 0.3103799185888736, 2),
            (-0.6, 0.9, 0.09, -0.014686211541227845, 2),
            (-0.09, 0.1, 0.09, 490.05440696420715, 2),
        ] {
            assert_eq!(region(x, y, a), r, "({x}, {y})");
            let got = phi(x, y, a);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "({x}, {y}): {got}"
            );
        }
    }

    #[test]
    fn differs_from_km_off_the_shared_sign_quadrants() {
        // quadrant 4: the corner (1, -1) fires only Z rules (KM 0), the node gives -1;
        // quadrant 2: the pole of phi2 (|phi| far outside [-1, 1])
        assert_eq!(km(1.0, -1.0, 0.25), 0.0);
        assert_eq!(phi(1.0, -1.0, 0.25), -1.0);
        let worst_q2 = grid()
            .filter(|&(x, y)| x < 0.0 && y > 0.0)
            .map(|(x, y)| phi(x, y, 0.25).abs())
            .fold(0.0, f64::max);
        assert!(worst_q2 > 10.0, "{worst_q2}");
        // with a = 1 (type-1) there is no Omega2 and no pole, but quadrant 4 is still off
        assert!(grid().all(|(x, y)| phi(x, y, 1.0).abs() <= 1.0 + 1e-12));
        assert!((phi(0.3, -0.9, 1.0) - km(0.3, -0.9, 1.0)).abs() > 0.1);
    }

    #[test]
    fn nan_in_nan_out() {
        assert!(phi(f64::NAN, 0.2, 0.25).is_nan());
        assert!(phi(0.2, f64::NAN, 0.25).is_nan());
    }
}
