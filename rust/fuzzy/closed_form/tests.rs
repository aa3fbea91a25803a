//! The closed form against the definition (rule base + exact KM), and the paper's claims.
use super::*;
use crate::fuzzy::printed;
use crate::fuzzy::FuzzySystem;
use proptest::prelude::*;

fn km(s1: f64, s2: f64, fou: Fou) -> (f64, f64) {
    FuzzySystem::table1(fou).type_reduce(s1, s2)
}

fn fou(a1: f64, a2: f64) -> Fou {
    Fou::new(a1, a2).unwrap()
}

/// Rounding allowance for one evaluation of phi, yl or yr: the class sums carry a few ulps of
/// absolute error and every denominator is at least `a = alpha1 alpha2`, so a result is good to
/// about `eps / a`. Used only where two computations of the same exact value are compared.
fn round_tol(a: f64) -> f64 {
    16.0 * f64::EPSILON / a
}

const FOUS: [(f64, f64); 7] = [
    (0.3, 0.3),
    (0.5, 0.5),
    (0.9, 0.9),
    (1.0, 1.0),
    (0.2, 0.85),
    (1.0, 0.05),
    (0.01, 0.7),
];

fn assert_matches_km(s1: f64, s2: f64, f: Fou) {
    let (yl, yr) = km(s1, s2, f);
    let (cl, cr) = type_reduce(s1, s2, f);
    let phi = fuzzy_map(s1, s2, f);
    let tol = 8.0 * f64::EPSILON;
    assert!(
        (yl - cl).abs() <= tol,
        "yl at ({s1}, {s2}), {f:?}: km {yl} closed {cl}"
    );
    assert!(
        (yr - cr).abs() <= tol,
        "yr at ({s1}, {s2}), {f:?}: km {yr} closed {cr}"
    );
    assert!(
        (0.5 * (yl + yr) - phi).abs() <= tol,
        "phi at ({s1}, {s2}), {f:?}"
    );
}

#[test]
fn closed_form_equals_km_on_grids_axes_corners_and_beyond_the_square() {
    for &(a1, a2) in &FOUS {
        let f = fou(a1, a2);
        for i in -60..=60 {
            for j in -60..=60 {
                // step 1/40 covers the axes, the edges, the corners and the saturated band
                assert_matches_km(i as f64 / 40.0, j as f64 / 40.0, f);
            }
        }
    }
}

#[test]
fn closed_form_equals_km_on_the_contours() {
    for &(a1, a2) in &FOUS {
        let f = fou(a1, a2);
        for i in -100..=100 {
            let x = i as f64 / 100.0;
            let (w12, w23) = contours(x, f);
            assert_matches_km(x, w12, f);
            assert_matches_km(x, w23, f);
        }
    }
}

proptest! {
    // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
    #![proptest_config(prop::test_runner::contextualize_config(
        ProptestConfig::with_cases(4000)
    ))]

    #[test]
    fn closed_form_equals_km_at_random_points(s1 in -1.5..1.5f64, s2 in -1.5..1.5f64, a1 in 0.001..=1.0f64, a2 in 0.001..=1.0f64) {
        assert_matches_km(s1, s2, fou(a1, a2));
    }

    #[test]
    fn region_is_where_the_signs_of_yl_and_yr_say(s1 in -1.2..1.2f64, s2 in -1.2..1.2f64, a in 0.01..1.0f64) {
        let f = fou(a, 1.0);
        let (yl, yr) = km(s1, s2, f);
        // keep clear of the contours by more than rounding
        prop_assume!(yl.abs() > 1e-12 && yr.abs() > 1e-12);
        let expect = if yr < 0.0 { Region::Omega1 } else if yl < 0.0 { Region::Omega2 } else { Region::Omega3 };
        prop_assert_eq!(region(s1, s2, f), Some(expect));
    }

    /// Lemma 1 (eq. 19): yr = 0 on omega12 and yl = 0 on omega23; and the signs on either side.
    #[test]
    fn lemma1_zero_crossings_on_the_contours(x in -1.0..=1.0f64, a in 0.01..=1.0f64, d in 1e-6..0.5f64) {
        let f = fou(a, 1.0);
        let (w12, w23) = contours(x, f);
        let (_, yr) = km(x, w12, f);
        let (yl, _) = km(x, w23, f);
        // the contour point itself is rounded; yr and yl move at most 1/a per unit of sigma2
        prop_assert!(yr.abs() <= round_tol(a), "yr({x}, omega12) = {yr}");
        prop_assert!(yl.abs() <= round_tol(a), "yl({x}, omega23) = {yl}");
        prop_assume!(x.abs() > 1e-9 && x.abs() < 1.0 - 1e-9);
        // yr < 0 below omega12, > 0 above; yl < 0 below omega23, > 0 above (within the square)
        if w12 - d >= -1.0 { prop_assert!(km(x, w12 - d, f).1 < 0.0); }
        if w12 + d <= 1.0 { prop_assert!(km(x, w12 + d, f).1 > 0.0); }
        if w23 - d >= -1.0 { prop_assert!(km(x, w23 - d, f).0 < 0.0); }
        if w23 + d <= 1.0 { prop_assert!(km(x, w23 + d, f).0 > 0.0); }
    }

    /// Theorem 1, quantitatively: |dphi/ds_j| <= 1/(alpha1 alpha2) on every piece (module docs of
    /// the Python tests give the derivation), so |phi(p) - phi(q)| <= (|dx| + |dy|)/(alpha1 alpha2).
    #[test]
    fn theorem1_lipschitz_on_close_pairs_across_contours(x in -1.0..=1.0f64, t in 0.0..1.0f64, a in 0.02..=1.0f64,
            h in 1e-9..1e-3f64, ang in 0.0..std::f64::consts::TAU, which in 0..3u8) {
        let f = fou(a, 1.0);
        let (w12, w23) = contours(x, f);
        // a point on a contour or anywhere, and a close partner in any direction
        let y = match which { 0 => w12, 1 => w23, _ => -1.0 + 2.0 * t };
        let (x2, y2) = (x + h * ang.cos(), y + h * ang.sin());
        let lhs = (fuzzy_map(x, y, f) - fuzzy_map(x2, y2, f)).abs();
        let rhs = ((x - x2).abs() + (y - y2).abs()) / a;
        prop_assert!(lhs <= rhs + 2.0 * round_tol(a), "{lhs} > {rhs}");
    }

    #[test]
    fn odd_symmetry(s1 in -1.5..1.5f64, s2 in -1.5..1.5f64, a in 0.01..=1.0f64) {
        let f = fou(a, 1.0);
        let tol = 2.0 * round_tol(a);
        prop_assert!((fuzzy_map(-s1, -s2, f) + fuzzy_map(s1, s2, f)).abs() <= tol);
        let (yl, yr) = km(s1, s2, f);
        let (ml, mr) = km(-s1, -s2, f);
        prop_assert!((ml + yr).abs() <= tol && (mr + yl).abs() <= tol);
    }

    #[test]
    fn monotone_in_each_input_and_bounded(s1 in -1.5..1.5f64, s2 in -1.5..1.5f64, d in 0.0..0.5f64, a in 0.01..=1.0f64) {
        let f = fou(a, 1.0);
        let phi = fuzzy_map(s1, s2, f);
        prop_assert!(fuzzy_map(s1 + d, s2, f) >= phi - 2.0 * round_tol(a));
        prop_assert!(fuzzy_map(s1, s2 + d, f) >= phi - 2.0 * round_tol(a));
        prop_assert!(phi.abs() <= 1.0);
    }

    /// Remark 1 checked on the definition: only alpha1 * alpha2 matters.
    #[test]
    fn km_system_depends_only_on_alpha_product(s1 in -1.2..1.2f64, s2 in -1.2..1.2f64, a1 in 0.05..=1.0f64, r in 0.05..=1.0f64) {
        // (a1, a2) and (a2, a1) and (a1*a2, 1) share the product
        let a2 = r;
        let base = km(s1, s2, fou(a1, a2));
        for other in [fou(a2, a1), fou(a1 * a2, 1.0), fou(1.0, a1 * a2)] {
            let o = km(s1, s2, other);
            let tol = 2.0 * round_tol(a1 * a2);
            prop_assert!((o.0 - base.0).abs() <= tol && (o.1 - base.1).abs() <= tol);
        }
    }

    #[test]
    fn gradient_matches_central_differences_off_the_kinks(s1 in -1.3..1.3f64, s2 in -1.3..1.3f64, a in 0.05..=1.0f64) {
        let f = fou(a, 1.0);
        let (w12, w23) = contours(s1, f);
        let far = |v: f64, k: f64| (v - k).abs() > 1e-3;
        prop_assume!([0.0, 1.0, -1.0].iter().all(|&k| far(s1, k) && far(s2, k)));
        prop_assume!(far(s2.clamp(-1.0, 1.0), w12) && far(s2.clamp(-1.0, 1.0), w23));
        let h = 1e-6;
        let fd = |dx: f64, dy: f64| (fuzzy_map(s1 + dx, s2 + dy, f) - fuzzy_map(s1 - dx, s2 - dy, f)) / (2.0 * h);
        let (gx, gy) = gradient(s1, s2, f);
        prop_assert!((gx - fd(h, 0.0)).abs() <= 1e-6, "d/ds1 {} vs {}", gx, fd(h, 0.0));
        prop_assert!((gy - fd(0.0, h)).abs() <= 1e-6, "d/ds2 {} vs {}", gy, fd(0.0, h));
        // the Lipschitz bound of Theorem 1 comes from this bound on each partial derivative
        prop_assert!(gx.abs() <= 1.0 / a + 1e-12 && gy.abs() <= 1.0 / a + 1e-12);
    }
}

/// Theorem 1's test has teeth: splice the branches with the printed omega12 and it fails.
#[test]
fn lipschitz_check_catches_the_discontinuity_of_the_printed_omega12() {
    let a: f64 = 0.3;
    // yr with the R = 3 / R = 6 choice made by the printed contour instead of the sign of yr
    let spliced = |x: f64, y: f64| {
        let u = class_sums(x, y);
        let wr = if y <= printed::omega12(x, a) { 1.0 } else { a };
        (u.p - a * u.n) / (a * u.n + u.p + wr * u.z)
    };
    let mut worst: f64 = 0.0;
    for i in 1..100 {
        let x = i as f64 / 100.0;
        let y = printed::omega12(x, a);
        let h = 1e-9;
        worst = worst.max((spliced(x, y + h) - spliced(x, y - h)).abs() / (2.0 * h) * a);
    }
    assert!(worst > 1.0, "expected a jump, worst scaled slope {worst}");
}

#[test]
fn slope_at_origin_is_eq18_along_the_diagonal_only() {
    for a in [0.05, 0.3, 0.5, 0.9, 1.0] {
        let f = fou(a, 1.0);
        let h = 1e-8;
        // one-sided slope along (1, 1)/sqrt(2), from the definition
        let slope = (FuzzySystem::table1(f).evaluate(h, h) - 0.0) / (h * std::f64::consts::SQRT_2);
        let eq18 = aggressiveness(f);
        assert!(
            (slope - eq18).abs() <= 1e-6 * eq18,
            "a = {a}: {slope} vs {eq18}"
        );
        // and along -(1, 1)/sqrt(2) by odd symmetry; the slope into the second quadrant differs
        let other = FuzzySystem::table1(f).evaluate(-h, h) / (h * std::f64::consts::SQRT_2);
        if a < 1.0 {
            assert!((other - eq18).abs() > 1e-3, "a = {a}");
        }
    }
}

#[test]
fn aggressiveness_inverse_round_trips_and_rejects_unreachable_values() {
    for a in [1e-6, 0.01, 0.3, 0.5, 0.9, 0.999] {
        let g = aggressiveness(fou(a, 1.0));
        let back = alpha_product_for_aggressiveness(g).unwrap();
        // the inverse is ill-conditioned near a = 1 (dg/da -> 0): allow a few ulps of g,
        // propagated through |da/dg| = sqrt(2) / (1/a^2 - 1)
        let tol = 4.0 * f64::EPSILON * g * std::f64::consts::SQRT_2 / (1.0 / (a * a) - 1.0);
        assert!(
            (back - a).abs() <= tol.max(4.0 * f64::EPSILON * a),
            "a = {a}, back {back}, tol {tol}"
        );
    }
    // at the type-1 end the error is of order sqrt(eps): a + 1/a - 2 ~ (1 - a)^2
    let at_type1 = alpha_product_for_aggressiveness(std::f64::consts::SQRT_2).unwrap();
    assert!(
        at_type1 <= 1.0 && 1.0 - at_type1 <= 4.0 * f64::EPSILON.sqrt(),
        "{at_type1}"
    );
    for bad in [1.0, -3.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(alpha_product_for_aggressiveness(bad).is_err());
    }
    // huge targets: a ~ 1 / (sqrt(2) value), no overflow to 0, down to the thinnest FOU
    for g in [1e100, 1e149, MAX_AGGRESSIVENESS] {
        let a = alpha_product_for_aggressiveness(g).unwrap();
        assert!(
            (a * g * std::f64::consts::SQRT_2 - 1.0).abs() < 1e-15,
            "{g}: {a}"
        );
    }
    assert_eq!(
        alpha_product_for_aggressiveness(MAX_AGGRESSIVENESS),
        Ok(crate::fuzzy::sets::MIN_ALPHA_PRODUCT)
    );
    // beyond it the product would be no valid FOU (it returned 0.0 from 6e307 on, where
    // sqrt(2) * value overflowed, and products below 1e-150 before that)
    for g in [MAX_AGGRESSIVENESS.next_up(), 1e200, 6e307, f64::MAX] {
        let e = alpha_product_for_aggressiveness(g).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "invalid value = {g:?}: must be finite and in [1.4142135623730951, \
                 7.071067811865476e149], the aggressiveness of the type-1 FOU up to that of the \
                 thinnest accepted, alpha1 * alpha2 = 1e-150"
            )
        );
    }
}

#[test]
fn type1_map_is_p_minus_n() {
    let f = Fou::type1();
    for i in -20..=20 {
        for j in -20..=20 {
            let (x, y) = (i as f64 / 20.0, j as f64 / 20.0);
            let u = class_sums(x, y);
            let (yl, yr) = km(x, y, f);
            assert!((yl - yr).abs() < 1e-15);
            assert!((fuzzy_map(x, y, f) - (u.p - u.n)).abs() < 1e-15);
        }
    }
}

#[test]
fn gradient_is_nan_on_the_kinks_where_one_sided_slopes_differ() {
    let f = fou(0.4, 1.0);
    let h = 1e-7;
    let slope_x =
        |x: f64, y: f64, s: f64| (fuzzy_map(x + s * h, y, f) - fuzzy_map(x, y, f)) / (s * h);
    let slope_y =
        |x: f64, y: f64, s: f64| (fuzzy_map(x, y + s * h, f) - fuzzy_map(x, y, f)) / (s * h);
    for t in [-0.7, -0.3, 0.2, 0.6] {
        // axes
        assert!(
            gradient(0.0, t, f).0.is_nan()
                && (slope_x(0.0, t, 1.0) - slope_x(0.0, t, -1.0)).abs() > 1e-3
        );
        assert!(
            gradient(t, 0.0, f).1.is_nan()
                && (slope_y(t, 0.0, 1.0) - slope_y(t, 0.0, -1.0)).abs() > 1e-3
        );
        // saturation edges
        assert!(
            gradient(1.0, t, f).0.is_nan()
                && (slope_x(1.0, t, 1.0) - slope_x(1.0, t, -1.0)).abs() > 1e-3
        );
        // beyond the edge the saturated input has no effect
        assert_eq!(gradient(1.5, t, f).0, 0.0);
    }
    // on a contour (where the computed point lands exactly on yr = 0 or yl = 0) the slopes jump
    let x = -0.5;
    let (w12, _) = contours(x, f);
    assert!((slope_y(x, w12, 1.0) - slope_y(x, w12, -1.0)).abs() > 1e-3);
    assert!(gradient(0.0, 0.0, f).0.is_nan());
}

/// Where each printed formula of eqs. (15)-(17) agrees with the definition. This table is
/// `docs/closed_form_audit.md`; the test fails if either the formulas or the doc drift.
#[test]
fn audit_of_the_printed_formulas() {
    type F = fn(f64, f64, f64) -> f64;
    type Truth = fn((f64, f64), f64) -> f64;
    // (name, formula, the quantity it claims to be, the regions it is stated on)
    let rows: [(&str, F, Truth, &[Region]); 7] = [
        (
            "phi_L3 (15)",
            printed::phi_l3,
            |y, _| y.0,
            &[Region::Omega1, Region::Omega2],
        ),
        (
            "phi_L6 (15)",
            printed::phi_l6,
            |y, _| y.0,
            &[Region::Omega3],
        ),
        (
            "phi_R3 (15)",
            printed::phi_r3,
            |y, _| y.1,
            &[Region::Omega1],
        ),
        (
            "phi_R6 (15)",
            printed::phi_r6,
            |y, _| y.1,
            &[Region::Omega2, Region::Omega3],
        ),
        ("phi_1 (16)", printed::phi_1, |_, p| p, &[Region::Omega1]),
        ("phi_2 (16)", printed::phi_2, |_, p| p, &[Region::Omega2]),
        ("phi_3 (16)", printed::phi_3, |_, p| p, &[Region::Omega3]),
    ];
    // quadrants Q1 (+,+), Q2 (-,+), Q3 (-,-), Q4 (+,-); "holds" = within 1e-12 at every sampled
    // point of (stated regions) n (quadrant), "fails" = somewhere off by more, "-" = no points
    let expected: [(&str, [&str; 4]); 7] = [
        ("phi_L3 (15)", ["-", "fails", "holds", "fails"]),
        ("phi_L6 (15)", ["holds", "fails", "-", "fails"]),
        ("phi_R3 (15)", ["-", "fails", "holds", "fails"]),
        ("phi_R6 (15)", ["fails", "fails", "-", "fails"]),
        ("phi_1 (16)", ["-", "fails", "fails", "fails"]),
        ("phi_2 (16)", ["-", "holds", "-", "fails"]),
        ("phi_3 (16)", ["holds", "fails", "-", "fails"]),
    ];
    let mut table = String::new();
    for &(a1, a2) in &[(0.3, 0.3), (0.5, 0.5), (0.9, 0.9), (0.2, 0.7)] {
        let f = fou(a1, a2);
        let a = f.product();
        for (row, exp) in rows.iter().zip(expected.iter()) {
            let mut got = ["-"; 4];
            for (q, (sx, sy)) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
                .iter()
                .enumerate()
            {
                let mut seen = false;
                let mut worst: f64 = 0.0;
                for i in 1..40 {
                    for j in 1..40 {
                        let (x, y) = (sx * i as f64 / 40.0, sy * j as f64 / 40.0);
                        if !row.3.contains(&region(x, y, f).unwrap()) {
                            continue;
                        }
                        let (yl, yr) = km(x, y, f);
                        if yl.abs() < 1e-9 || yr.abs() < 1e-9 {
                            continue; // on a contour the region is a matter of rounding
                        }
                        seen = true;
                        let truth = row.2((yl, yr), 0.5 * (yl + yr));
                        worst = worst.max((row.1(x, y, a) - truth).abs());
                    }
                }
                got[q] = if !seen {
                    "-"
                } else if worst <= 1e-12 {
                    "holds"
                } else {
                    "fails"
                };
            }
            table.push_str(&format!("{a1} {a2} {} {:?}\n", row.0, got));
            assert_eq!(&got, &exp.1, "{} at alpha = ({a1}, {a2})", row.0);
        }
    }
    println!("{table}");
}

#[test]
fn audit_of_the_printed_contours() {
    for a in [0.09, 0.25, 0.81, 0.14] {
        let f = fou(a, 1.0);
        for i in -50..=50 {
            let x = i as f64 / 50.0;
            let (w12, w23) = contours(x, f);
            assert!(
                (printed::omega23(x, a) - w23).abs() < 1e-15,
                "omega23 holds everywhere"
            );
            // printed omega12 is the true one with its two branches swapped: each printed branch
            // is the true formula of the other half-line (continued across the axis)
            let branch_swapped = if x < 0.0 {
                -x / (a + (1.0 - a) * x)
            } else {
                -a * x / (1.0 + (1.0 - a) * x)
            };
            let p = printed::omega12(x, a);
            if (a + (1.0 - a) * x).abs() > 1e-3 {
                assert!(
                    (p - branch_swapped).abs() <= 1e-13 * branch_swapped.abs().max(1.0),
                    "{x}: {p}"
                );
            }
            if x != 0.0 {
                assert!(
                    (printed::omega12(x, a) - w12).abs() > 1e-3,
                    "printed omega12 fails at {x}"
                );
            }
        }
    }
}

/// Inputs near the kinks of the memberships, where a membership is tiny: 0, +-10^-x down to the
/// subnormals, 1 - 10^-x, and ordinary values.
fn hostile_input() -> impl Strategy<Value = f64> {
    let sign = prop::bool::ANY.prop_map(|neg| if neg { -1.0 } else { 1.0 });
    prop_oneof![
        1 => Just(0.0),
        3 => (sign.clone(), 0.0..323.0f64).prop_map(|(s, x)| s * 10f64.powf(-x)),
        1 => (sign, 1.0..17.0f64).prop_map(|(s, x)| s * (1.0 - 10f64.powf(-x))),
        1 => -1.5..1.5f64,
    ]
}

/// FOU parameters down to the smallest accepted product, 1e-150, log-uniformly.
fn thin_fou() -> impl Strategy<Value = Fou> {
    (0.0..=150.0f64, 0.0..=1.0f64).prop_map(|(total, split)| {
        let (a1, a2) = (
            10f64.powf(-total * split),
            10f64.powf(-total * (1.0 - split)),
        );
        Fou::new(a1, a2)
            .or_else(|_| Fou::new(a1, 1e-150 / a1))
            .unwrap()
    })
}

proptest! {
    // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
    #![proptest_config(prop::test_runner::contextualize_config(
        ProptestConfig::with_cases(4000)
    ))]

    /// The definition (rule base, memberships of eq. 6, exact KM) and the closed form agree to a
    /// few ulps of the output range [-1, 1] at inputs whose memberships are tiny or subnormal and
    /// for FOUs as thin as accepted: no membership or lower degree cancels or underflows into a
    /// different answer.
    #[test]
    fn fuzzy_system_equals_closed_form_at_tiny_inputs_and_tiny_alphas(
        s1 in hostile_input(), s2 in hostile_input(), f in thin_fou()
    ) {
        let (yl, yr) = km(s1, s2, f);
        let (cl, cr) = type_reduce(s1, s2, f);
        let phi = FuzzySystem::table1(f).evaluate(s1, s2);
        let tol = 8.0 * f64::EPSILON;
        prop_assert!((yl - cl).abs() <= tol, "yl {} vs closed form {}", yl, cl);
        prop_assert!((yr - cr).abs() <= tol, "yr {} vs closed form {}", yr, cr);
        prop_assert!((phi - fuzzy_map(s1, s2, f)).abs() <= tol, "phi {} vs closed form {}", phi, fuzzy_map(s1, s2, f));
    }
}

/// The largest aggressiveness an accepted FOU reaches: eq. (18) at the thinnest product.
fn thinnest_aggressiveness() -> f64 {
    let max = aggressiveness(Fou::new(crate::fuzzy::sets::MIN_ALPHA_PRODUCT, 1.0).unwrap());
    assert_eq!(max, MAX_AGGRESSIVENESS);
    max
}

fn ulps_apart(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

proptest! {
    // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
    #![proptest_config(prop::test_runner::contextualize_config(
        ProptestConfig::with_cases(4000)
    ))]

    /// Every accepted target, sqrt(2) up to the aggressiveness of the thinnest FOU, has an
    /// inverse that is a valid FOU product in [MIN_ALPHA_PRODUCT, 1], and eq. (18) of it gives
    /// the target back to a few ulps (log-uniform targets, and targets just above sqrt(2) where
    /// the inverse is ill-conditioned).
    #[test]
    fn aggressiveness_inverse_is_a_valid_fou_and_round_trips_over_the_whole_accepted_range(
        t in 0.0..=1.0f64, near in 1.0..17.0f64, which in 0..3u8
    ) {
        let max = thinnest_aggressiveness();
        let v = match which {
            0 => std::f64::consts::SQRT_2 * (max / std::f64::consts::SQRT_2).powf(t),
            1 => std::f64::consts::SQRT_2 * (1.0 + 10f64.powf(-near)),
            _ => max * (1.0 - 10f64.powf(-near)),
        }
        .clamp(std::f64::consts::SQRT_2, max);
        let a = alpha_product_for_aggressiveness(v).unwrap();
        prop_assert!((crate::fuzzy::sets::MIN_ALPHA_PRODUCT..=1.0).contains(&a), "{} -> {}", v, a);
        let back = aggressiveness(Fou::new(a, 1.0).unwrap());
        prop_assert!(ulps_apart(back, v) <= 4, "{} -> {} -> {} ({} ulps)", v, a, back, ulps_apart(back, v));
    }

    /// Beyond the aggressiveness of the thinnest FOU the inverse would be no valid FOU product:
    /// a parameter error naming `value` and stating the largest accepted value.
    #[test]
    fn aggressiveness_beyond_the_thinnest_fou_is_an_error_naming_value(t in 0.0..=1.0f64) {
        let max = thinnest_aggressiveness();
        let v = (max * (f64::MAX / max).powf(t)).max(max.next_up());
        let e = alpha_product_for_aggressiveness(v).unwrap_err();
        let FuzzyError::Param(p) = e else { panic!("{e:?}") };
        prop_assert_eq!(p.name.as_ref(), "value");
        prop_assert!(p.to_string().contains(&format!("{max:e}")), "{}", p);
    }
}

/// Double-double arithmetic (about 106 bits), for references of the contours.
mod dd {
    /// `x + y` exactly, as `(sum, error)`.
    pub fn two_sum(x: f64, y: f64) -> (f64, f64) {
        let s = x + y;
        let v = s - x;
        (s, (x - (s - v)) + (y - v))
    }

    /// `x * y` exactly (no underflow), as `(product, error)`.
    pub fn two_prod(x: f64, y: f64) -> (f64, f64) {
        let p = x * y;
        (p, x.mul_add(y, -p))
    }

    pub fn add(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
        let (s, e) = two_sum(x.0, y.0);
        let e = e + x.1 + y.1;
        two_sum(s, e)
    }

    pub fn mul(x: (f64, f64), y: f64) -> (f64, f64) {
        let (p, e) = two_prod(x.0, y);
        two_sum(p, e + x.1 * y)
    }

    pub fn div(x: (f64, f64), y: (f64, f64)) -> f64 {
        let q = x.0 / y.0;
        // one Newton correction: r = x - q y, q + r / y
        let qy = mul(y, q);
        let r = add(x, (-qy.0, -qy.1));
        q + (r.0 + r.1) / y.0
    }
}

/// `(omega12, omega23)` of eq. (17) to about 100 bits: `a t / ((1 - t) + a t)` and
/// `t / (t + a (1 - t))`, `t = |s1|`, at a scale of 2^600 (exact) so that nothing underflows.
fn contours_reference(s1: f64, a: f64) -> (f64, f64) {
    let scale = 2f64.powi(600);
    let x = s1.clamp(-1.0, 1.0);
    let t = x.abs();
    let c = dd::two_sum(1.0, -t); // 1 - t, exact
    let c = (c.0 * scale, c.1 * scale);
    let at = dd::two_prod(a * scale, t);
    let thin = dd::div(at, dd::add(c, at));
    let wide = dd::div((t * scale, 0.0), dd::add((t * scale, 0.0), dd::mul(c, a)));
    if x < 0.0 {
        (thin, wide)
    } else {
        (-wide + 0.0, -thin + 0.0)
    }
}

/// `|x - reference| <= 5 u |reference|`, `u = 2^-53`: the bound of the summed-up roundings
/// of `contours_product` (plus one subnormal ulp, for results below the normal range).
fn assert_contour_close(x: f64, reference: f64, what: &str) {
    let bound = 5.0 * f64::EPSILON / 2.0 * reference.abs() + 5e-324;
    assert!(
        x.is_finite() && (x - reference).abs() <= bound,
        "{what}: {x:e} vs reference {reference:e} ({:.2} u)",
        (x - reference).abs() / (f64::EPSILON / 2.0 * reference.abs())
    );
}

const TINY_PRODUCTS: [f64; 12] = [
    1.0,
    0.5,
    1e-8,
    1.1e-16,
    1e-20,
    1e-100,
    1e-150,
    1e-300,
    f64::MIN_POSITIVE,
    1e-310,
    1e-320,
    5e-324,
];

#[test]
fn contours_are_exact_at_the_corners_and_close_to_the_exact_value_at_tiny_products() {
    let near1 = 1.0 - f64::EPSILON / 2.0;
    let inputs = [
        1.0,
        near1,
        1.0 - 1e-9,
        0.75,
        0.5 + f64::EPSILON,
        0.5,
        0.3,
        1e-3,
        1e-10,
        1.5,
    ];
    for a in TINY_PRODUCTS {
        // the corners: omega12(-1) = 1 and omega23(1) = -1 for every a (a form with
        // 1 - (1 - a) gives inf for a < 1.1e-16, where it cancels to 0)
        assert_eq!(contours_product(-1.0, a).0, 1.0, "a = {a:e}");
        assert_eq!(contours_product(1.0, a).1, -1.0, "a = {a:e}");
        assert_eq!(contours_product(0.0, a), (0.0, 0.0));
        for t in inputs {
            for s1 in [t, -t] {
                let (w12, w23) = contours_product(s1, a);
                let (r12, r23) = contours_reference(s1, a);
                assert_contour_close(w12, r12, &format!("omega12({s1}) at a = {a:e}"));
                assert_contour_close(w23, r23, &format!("omega23({s1}) at a = {a:e}"));
                assert!(w12 <= w23, "omega12 <= omega23 at {s1}, a = {a:e}");
            }
        }
    }
    // the checked path agrees, down to the smallest accepted product
    for (a1, a2) in [(1e-10, 1e-10), (1e-150, 1.0), (1e-75, 1e-75)] {
        let Ok(f) = Fou::new(a1, a2) else { continue };
        for s1 in [-1.0, -near1, -0.5, 0.25, near1, 1.0] {
            assert_eq!(contours(s1, f), contours_product(s1, a1 * a2));
        }
        assert_eq!(region(-1.0, 1.0, f), Some(Region::Omega1));
        assert_eq!(region(1.0, -1.0, f), Some(Region::Omega1));
        assert_eq!(region(-1.0, -1.0, f), Some(Region::Omega1));
        assert_eq!(region(1.0, 1.0, f), Some(Region::Omega3));
    }
}

#[test]
fn type1_contours_are_the_antidiagonal_bit_for_bit() {
    for i in -100..=100 {
        let x = i as f64 / 100.0;
        assert_eq!(contours_product(x, 1.0), (-x + 0.0, -x + 0.0));
    }
}

proptest! {
    // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
    #![proptest_config(prop::test_runner::contextualize_config(
        ProptestConfig::with_cases(4000)
    ))]

    /// Any product in (0, 1] (log-uniform down to the subnormals) and any input, near the
    /// corners included: both contours within 5 u of the ~100-bit reference.
    #[test]
    fn contours_are_close_to_the_exact_value_for_every_product(
        la in 0.0..323.0f64, t in 0.0..=1.0f64, near in 1.0..16.0f64, which in 0..3u8, neg in prop::bool::ANY
    ) {
        let a = 10f64.powf(-la).max(5e-324);
        let t = match which {
            0 => t,
            1 => 1.0 - 10f64.powf(-near),
            _ => 10f64.powf(-near),
        };
        let s1 = if neg { -t } else { t };
        let (w12, w23) = contours_product(s1, a);
        let (r12, r23) = contours_reference(s1, a);
        assert_contour_close(w12, r12, &format!("omega12({s1}) at a = {a:e}"));
        assert_contour_close(w23, r23, &format!("omega23({s1}) at a = {a:e}"));
    }
}

/// The map as the module docs write it, one operation at a time: the clamp, `n = max(-x, 0)`,
/// `p = max(x, 0)`, `z = 1 - (n + p)`, the weights `a` or 1 by comparisons with 0. The kernels
/// are rewritten for speed (memberships in six operations, `a Z` shared, the sign bit for the
/// comparison); this is what they must equal, bit for bit.
fn literal(s1: f64, s2: f64, a: f64) -> (f64, f64, f64) {
    let m = |s: f64| {
        let x = s.clamp(-1.0, 1.0);
        let n = if x < 0.0 { -x } else { 0.0 };
        let p = if x > 0.0 { x } else { 0.0 };
        (n, 1.0 - (n + p), p)
    };
    let ((n1, z1, p1), (n2, z2, p2)) = (m(s1), m(s2));
    let (cn, cz, cp) = (
        n1 * (n2 + z2) + z1 * n2,
        z1 * z2 + n1 * p2 + p1 * n2,
        p1 * (p2 + z2) + z1 * p2,
    );
    let nl = a * cp - cn;
    let dl = cn + a * cp + if nl < 0.0 { a } else { 1.0 } * cz;
    let nr = cp - a * cn;
    let dr = a * cn + cp + if nr < 0.0 { 1.0 } else { a } * cz;
    if s1.is_nan() || s2.is_nan() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    (0.5 * (nl * dr + nr * dl) / (dl * dr), nl / dl, nr / dr)
}

/// Inputs where a rewrite could go wrong: signed zeros, the kinks and their neighbours,
/// subnormals, huge values, infinities, NaN.
fn awkward() -> Vec<f64> {
    let mut v = vec![
        0.0,
        f64::MIN_POSITIVE,
        5e-324,
        1e-300,
        0.5,
        1.0,
        1e300,
        f64::MAX,
    ];
    v.extend([
        f64::INFINITY,
        1.0 - f64::EPSILON / 2.0,
        1.0 + f64::EPSILON,
        0.25,
    ]);
    let mut all: Vec<f64> = v.iter().flat_map(|&x| [x, -x]).collect();
    all.push(f64::NAN);
    all
}

#[test]
fn the_kernels_are_the_literal_map_to_the_bit_on_awkward_inputs() {
    let products = [1.0, 0.5, 0.09, 1e-100, MIN_ALPHA_PRODUCT];
    for &a in &products {
        let fou = Fou::new(a, 1.0).unwrap();
        for &x in &awkward() {
            for &y in &awkward() {
                let (phi, yl, yr) = literal(x, y, a);
                let (l, r) = type_reduce(x, y, fou);
                let got = [fuzzy_map_product(x, y, a), l, r];
                for (g, w) in got.iter().zip([phi, yl, yr]) {
                    assert_eq!(g.to_bits(), w.to_bits(), "({x:e}, {y:e}), a = {a:e}");
                }
            }
        }
    }
}

proptest! {
    // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
    #![proptest_config(prop::test_runner::contextualize_config(
        ProptestConfig::with_cases(4000)
    ))]

    /// Anywhere on the plane and beyond the saturation, any FOU.
    #[test]
    fn the_kernels_are_the_literal_map_to_the_bit(
        x in -1.5f64..1.5,
        y in -1.5f64..1.5,
        bits in any::<(u64, u64)>(),
        a in MIN_ALPHA_PRODUCT..=1.0f64,
    ) {
        let fou = Fou::new(a, 1.0).unwrap();
        for (x, y) in [(x, y), (f64::from_bits(bits.0), f64::from_bits(bits.1)), (x, 0.0)] {
            let (phi, yl, yr) = literal(x, y, a);
            let (l, r) = type_reduce(x, y, fou);
            prop_assert_eq!(fuzzy_map_product(x, y, a).to_bits(), phi.to_bits());
            prop_assert_eq!((l.to_bits(), r.to_bits()), (yl.to_bits(), yr.to_bits()));
        }
    }
}
