//! Every CPU dispatch level (rust/simd.rs) gives the bits of the plain one-point code, for each
//! element-wise function of the fuzzy core, on edge cases and on random inputs.
use super::closed_form::{self, fuzzy_map_product};
use super::{FuzzySystem, Partition, RuleBase};
use crate::fuzzy::Fou;
use crate::simd::{self, Level};
use proptest::prelude::*;

/// Signed zeros, the kinks (0, +-1 and their neighbours), subnormals, tiny, huge, infinite and
/// NaN values, and a few ordinary ones.
fn edges() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        1.0f64.next_up(),
        1.0f64.next_down(),
        (-1.0f64).next_up(),
        (-1.0f64).next_down(),
        0.5,
        -0.5,
        1.2,
        -1.2,
        0.3,
        -0.7,
        5e-324,
        -5e-324,
        1e-310,
        -1e-310,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        1.8e-132,
        -1.8e-132,
        1e-300,
        -1e-300,
        1e-17,
        -1e-17,
        1e300,
        -1e300,
        f64::MAX,
        -f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -f64::NAN,
        f64::from_bits(0x7ff0_0000_0000_0001), // a signalling NaN
    ];
    v.extend([0.25, 0.75, -0.25, -0.75].map(|x: f64| x.next_up()));
    v
}

/// Every pair of edge values, then `random` pseudo-random points: uniform on [-1.5, 1.5]^2 and
/// raw bit patterns (any float, NaNs with payloads included). The count is odd, so every
/// vector loop also runs its scalar remainder.
fn points(random: usize) -> (Vec<f64>, Vec<f64>) {
    let e = edges();
    let (mut x, mut y): (Vec<f64>, Vec<f64>) = e
        .iter()
        .flat_map(|&a| e.iter().map(move |&b| (a, b)))
        .unzip();
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        state
    };
    for i in 0..random | 1 {
        let (a, b) = (next(), next());
        if i % 4 == 3 {
            x.push(f64::from_bits(a));
            y.push(f64::from_bits(b));
        } else {
            x.push((a >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.5);
            y.push((b >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.5);
        }
    }
    (x, y)
}

/// The FOUs tried: type-1, the paper's settings, thin ones down to the thinnest accepted.
fn fous() -> Vec<Fou> {
    [
        (1.0, 1.0),
        (0.5, 0.5),
        (0.2, 0.9),
        (0.3, 0.3),
        (1e-3, 1e-3),
        (1.01e-75, 1.01e-75),
        (1e-150, 1.0),
    ]
    .iter()
    .map(|&(a, b)| Fou::new(a, b).unwrap())
    .collect()
}

fn assert_same_bits(what: &str, level: Level, x: &[f64], y: &[f64], got: &[f64], want: &[f64]) {
    for i in 0..want.len() {
        assert!(
            got[i].to_bits() == want[i].to_bits(),
            "{what} at level {}: ({:e}, {:e}) gives {:e} ({:#x}), one point at a time {:e} ({:#x})",
            level.name(),
            x[i],
            y[i],
            got[i],
            got[i].to_bits(),
            want[i],
            want[i].to_bits()
        );
    }
}

/// `f` at each point, one call at a time through an opaque box: the compiler cannot vectorise
/// it, so this is the plain scalar code whatever the build.
fn one_at_a_time<T>(x: &[f64], y: &[f64], f: impl Fn(f64, f64) -> T) -> Vec<T> {
    x.iter()
        .zip(y)
        .map(|(&a, &b)| f(std::hint::black_box(a), std::hint::black_box(b)))
        .collect()
}

#[test]
fn the_closed_form_gives_the_same_bits_at_every_level() {
    let (x, y) = points(4001);
    let n = x.len();
    for fou in fous() {
        let a = fou.product();
        let phi = one_at_a_time(&x, &y, |s1, s2| fuzzy_map_product(s1, s2, a));
        let tr = one_at_a_time(&x, &y, |s1, s2| closed_form::type_reduce(s1, s2, fou));
        let (tl, trr): (Vec<f64>, Vec<f64>) = tr.into_iter().unzip();
        let grad = one_at_a_time(&x, &y, |s1, s2| closed_form::gradient(s1, s2, fou));
        let (g1, g2): (Vec<f64>, Vec<f64>) = grad.into_iter().unzip();
        let reg = one_at_a_time(&x, &y, |s1, s2| {
            closed_form::region(s1, s2, fou).map_or(0.0, |r| r as u8 as f64)
        });
        let cont = one_at_a_time(&x, &y, |s1, _| closed_form::contours(s1, fou));
        let (c12, c23): (Vec<f64>, Vec<f64>) = cont.into_iter().unzip();
        for level in Level::available() {
            let mut out = vec![0.0; n];
            closed_form::fuzzy_map_slice_at(level, &x, &y, fou, &mut out);
            assert_same_bits("fuzzy_map", level, &x, &y, &out, &phi);
            let (mut l, mut r) = (vec![0.0; n], vec![0.0; n]);
            closed_form::type_reduce_slice_at(level, &x, &y, fou, &mut l, &mut r);
            assert_same_bits("type_reduce yl", level, &x, &y, &l, &tl);
            assert_same_bits("type_reduce yr", level, &x, &y, &r, &trr);
            let mut pairs = vec![(0.0, 0.0); n];
            simd::map2(level, &x, &y, &mut pairs, move |s1, s2| {
                closed_form::gradient(s1, s2, fou)
            });
            let (p1, p2): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
            assert_same_bits("gradient d1", level, &x, &y, &p1, &g1);
            assert_same_bits("gradient d2", level, &x, &y, &p2, &g2);
            simd::map2(level, &x, &y, &mut out, move |s1, s2| {
                closed_form::region(s1, s2, fou).map_or(0.0, |r| r as u8 as f64)
            });
            assert_same_bits("region", level, &x, &y, &out, &reg);
            simd::map1(level, &x, &mut pairs, move |s1| {
                closed_form::contours(s1, fou)
            });
            let (p1, p2): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
            assert_same_bits("contours omega12", level, &x, &y, &p1, &c12);
            assert_same_bits("contours omega23", level, &x, &y, &p2, &c23);
        }
    }
}

#[test]
fn the_fou_functions_give_the_same_bits_at_every_level() {
    // alpha products over (0, 1] and values over the whole domain of the inverse of eq. (18)
    let (x, _) = points(2001);
    let alphas: Vec<f64> = x
        .iter()
        .map(|v| v.abs().clamp(1e-70, 1.0))
        .filter(|a| a.is_finite())
        .collect();
    let values: Vec<f64> = alphas.iter().map(|&a| (a + 1.0 / a) * 0.75).collect();
    let agg = one_at_a_time(&alphas, &alphas, |a, b| {
        closed_form::aggressiveness(Fou::new_unchecked(a, b))
    });
    let inv = one_at_a_time(&values, &values, |v, _| {
        closed_form::alpha_product_for_aggressiveness(v).unwrap_or(f64::NAN)
    });
    for level in Level::available() {
        let mut out = vec![0.0; alphas.len()];
        simd::map2(level, &alphas, &alphas, &mut out, |a, b| {
            closed_form::aggressiveness(Fou::new_unchecked(a, b))
        });
        assert_same_bits("aggressiveness", level, &alphas, &alphas, &out, &agg);
        simd::map1(level, &values, &mut out, |v| {
            closed_form::alpha_product_for_aggressiveness(v).unwrap_or(f64::NAN)
        });
        assert_same_bits("alpha_product", level, &values, &values, &out, &inv);
    }
}

/// `evaluate_slice_at` and `type_reduce_slice_at` of `sys` at every level against the
/// one-point code, at `(x, y)`.
fn check_system(sys: &FuzzySystem, x: &[f64], y: &[f64]) {
    let n = x.len();
    let phi = one_at_a_time(x, y, |a, b| sys.evaluate(a, b));
    let (tl, tr): (Vec<f64>, Vec<f64>) = one_at_a_time(x, y, |a, b| sys.type_reduce(a, b))
        .into_iter()
        .unzip();
    for level in Level::available() {
        let mut out = vec![0.0; n];
        sys.evaluate_slice_at(level, x, y, &mut out);
        assert_same_bits("FuzzySystem.evaluate", level, x, y, &out, &phi);
        let (mut l, mut r) = (vec![0.0; n], vec![0.0; n]);
        sys.type_reduce_slice_at(level, x, y, &mut l, &mut r);
        assert_same_bits("FuzzySystem.type_reduce yl", level, x, y, &l, &tl);
        assert_same_bits("FuzzySystem.type_reduce yr", level, x, y, &r, &tr);
    }
}

#[test]
fn the_km_system_gives_the_same_bits_at_every_level() {
    let (x, y) = points(4001);
    for fou in fous() {
        check_system(&FuzzySystem::table1(fou), &x, &y);
    }
    // ties of 0.0 and -0.0 (equal, different bits: which one a minimum or maximum keeps
    // shows), ties of the largest consequent, one consequent everywhere
    for rules in [
        vec![0.0, -0.0, 0.0, -0.0, 1.0, -0.0, 0.0, 0.0, -1.0],
        vec![-0.0, 0.0, -0.0, 0.0, -0.0, 0.0, 1.0, 1.0, 1.0],
        vec![1.0, 1.0, 0.5, 1.0, 1.0, 1.0, 0.5, 1.0, 1.0],
        vec![-0.0; 9],
        vec![2.5; 9],
    ] {
        for fou in [Fou::new(0.5, 0.5).unwrap(), Fou::type1()] {
            let sys = FuzzySystem::new(
                Partition::npz(),
                Partition::npz(),
                RuleBase::new(3, 3, rules.clone()).unwrap(),
                fou,
            )
            .unwrap();
            check_system(&sys, &x, &y);
        }
    }
    // grids of two and three cores whose cells need no sorting (the vector form's `fixed`
    // case: the consequents do not decrease along either input, nor from the right set of
    // sigma1 to the upper set of sigma2), at several scales (consequents near 2^-100 leave
    // some points to the tracked search) and with ties; inputs also on the inner core 0.25
    let (mut xf, mut yf) = (x.clone(), y.clone());
    for (a, b) in [
        (0.25, 0.25),
        (0.25, -0.0),
        (-0.0, 0.25),
        (1.0, 0.25),
        (0.25, -1.0),
    ] {
        xf.extend([a, b]);
        yf.extend([b, a]);
    }
    for (n1, n2) in [(2, 2), (2, 3), (3, 2), (3, 3)] {
        for (step1, step2) in [(1.0, 1.0), (0.5, 2.0), (0.0, 0.0), (1e-31, 3e-30)] {
            let rules: Vec<f64> = (0..n1 * n2)
                .map(|i| ((i % n1) as f64 - 1.0) * step1 + ((i / n1) as f64 - 1.0) * step2)
                .collect();
            let cores = |n: usize| match n {
                2 => Partition::new("cores", vec![-1.0, 1.0]).unwrap(),
                _ => Partition::new("cores", vec![-1.0, 0.25, 1.0]).unwrap(),
            };
            let sys = FuzzySystem::new(
                cores(n1),
                cores(n2),
                RuleBase::new(n1, n2, rules).unwrap(),
                Fou::new(0.6, 0.8).unwrap(),
            )
            .unwrap();
            assert!(
                sys.vector_form_is_fixed(),
                "{n1} x {n2}, steps {step1}, {step2}"
            );
            check_system(&sys, &xf, &yf);
        }
    }
    // grids of every size the vector form covers and beyond it, uneven cores, ties among
    // consequents, consequents beyond 2^100 and below 2^-100 (the tracked search)
    for (n1, n2) in [(2, 2), (2, 5), (4, 3), (5, 5), (8, 8), (8, 9), (12, 3)] {
        for scale in [1.0, 1e-40, 1e40, 3.0] {
            let cores = |n: usize| {
                let mut c: Vec<f64> = (0..n).map(|k| (k as f64).powf(1.3)).collect();
                let top = c[n - 1];
                c.iter_mut().for_each(|v| *v = 2.0 * *v / top - 1.0);
                Partition::new("cores", c).unwrap()
            };
            let rules: Vec<f64> = (0..n1 * n2)
                .map(|i| ((i * 7 % 5) as f64 - 2.0) * 0.5 * scale)
                .collect();
            let sys = FuzzySystem::new(
                cores(n1),
                cores(n2),
                RuleBase::new(n1, n2, rules).unwrap(),
                Fou::new(0.4, 0.7).unwrap(),
            )
            .unwrap();
            check_system(&sys, &x, &y);
        }
    }
}

proptest! {
    // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
    #![proptest_config(prop::test_runner::contextualize_config(
        ProptestConfig::with_cases(200)
    ))]

    /// Any valid system (cores at any scale, consequents up to `f64::MAX`, FOUs down to the
    /// thinnest) on inputs next to its cores and anywhere.
    #[test]
    fn any_system_gives_the_same_bits_at_every_level(
        sys in super::system::tests::any_system(),
        raw in prop::collection::vec((any::<u64>(), any::<u64>()), 1..200),
    ) {
        let (c1, c2) = (sys.sets1().cores().to_vec(), sys.sets2().cores().to_vec());
        let near = |c: &[f64], r: u64| {
            let v = c[(r % c.len() as u64) as usize];
            f64::from_bits((v.to_bits() as i64 + (r >> 60) as i64 - 8) as u64)
        };
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for &(a, b) in &raw {
            match a % 3 {
                0 => { x.push(near(&c1, b)); y.push(near(&c2, a >> 2)); }
                1 => { x.push(f64::from_bits(a)); y.push(f64::from_bits(b)); }
                _ => {
                    let span = |c: &[f64], r: u64| {
                        let t = (r >> 11) as f64 / (1u64 << 53) as f64 * 1.4 - 0.2;
                        c[0] + t * (c[c.len() - 1] - c[0])
                    };
                    x.push(span(&c1, a));
                    y.push(span(&c2, b));
                }
            }
        }
        check_system(&sys, &x, &y);
    }
}
