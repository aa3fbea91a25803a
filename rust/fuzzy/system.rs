//! The reference DI-IT2-FLC (Section II): rule grid + IT2 triangular sets + product t-norm firing
//! intervals (eq. 5) + exact Karnik-Mendel type reduction (eq. 12) + centre output (eq. 11).
//!
//! This is the definition every closed form is tested against, so it is computed literally:
//! lower firing degrees are products of lower memberships, never `alpha1 * alpha2` times an upper
//! degree (that identity is a finding, checked by tests, not an assumption).
use super::batch::Batch;
use super::error::FuzzyError;
use super::rules::RuleBase;
use super::sets::{Fou, Partition};
use super::type_reduction::{centre, km_sorted, Firing};
use crate::simd::{self, Level};

/// A double-input IT2 fuzzy system over any `n2 x n1` grid of singleton consequents.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzySystem {
    sets1: Partition,
    sets2: Partition,
    rules: RuleBase,
    fou: Fou,
    /// The tables of the vectorised many-point form (a function of the fields above), if the
    /// partitions are small enough for it.
    batch: Option<Box<Batch>>,
}

/// The grid's size, the alphas and the cores, as Python shows the system.
impl std::fmt::Display for FuzzySystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (r, fou) = (self.rules(), self.fou());
        write!(
            f,
            "FuzzySystem(rules=<{}x{} grid>, alpha1={}, alpha2={}, cores1={:?}, cores2={:?})",
            r.n2(),
            r.n1(),
            fou.alpha1(),
            fou.alpha2(),
            self.sets1().cores(),
            self.sets2().cores()
        )
    }
}

impl FuzzySystem {
    /// Partitions and rule grid must agree: `rules` is `sets2.len() x sets1.len()`.
    pub fn new(
        sets1: Partition,
        sets2: Partition,
        rules: RuleBase,
        fou: Fou,
    ) -> Result<Self, FuzzyError> {
        if rules.n1() != sets1.len() || rules.n2() != sets2.len() {
            return Err(crate::error::ParamError::formatted(
                "rules",
                format!("a {} x {} grid", rules.n2(), rules.n1()),
                crate::error::Expected::Custom(
                    format!(
                        "must have one row per set of sigma2 ({}) and one column per set of sigma1 ({})",
                        sets2.len(),
                        sets1.len()
                    )
                    .into(),
                ),
            )
            .into());
        }
        let batch = Batch::new(&sets1, &sets2, &rules, fou).map(Box::new);
        Ok(FuzzySystem {
            sets1,
            sets2,
            rules,
            fou,
            batch,
        })
    }

    /// The paper's system: N/Z/P on both inputs and the rules of Table I.
    pub fn table1(fou: Fou) -> Self {
        let (sets1, sets2, rules) = (Partition::npz(), Partition::npz(), RuleBase::table1());
        let batch = Batch::new(&sets1, &sets2, &rules, fou).map(Box::new);
        FuzzySystem {
            sets1,
            sets2,
            rules,
            fou,
            batch,
        }
    }

    /// Whether the vector form takes its `fixed` case (rules that need no sorting per cell).
    #[cfg(test)]
    pub(super) fn vector_form_is_fixed(&self) -> bool {
        self.batch.as_ref().is_some_and(|b| b.is_fixed())
    }

    /// The FOU parameters.
    pub fn fou(&self) -> Fou {
        self.fou
    }

    /// The rule grid.
    pub fn rules(&self) -> &RuleBase {
        &self.rules
    }

    /// The partition of sigma1.
    pub fn sets1(&self) -> &Partition {
        &self.sets1
    }

    /// The partition of sigma2.
    pub fn sets2(&self) -> &Partition {
        &self.sets2
    }

    /// Eq. (5) for every rule, row-major like the grid (`i2 * n1 + i1`): `(lower, upper)`.
    /// Written into `out`, which must hold `n1 * n2` pairs; NaN inputs give NaN degrees.
    pub fn firing_intervals_into(&self, s1: f64, s2: f64, out: &mut [(f64, f64)]) {
        let (a1, a2) = (self.fou.alpha1(), self.fou.alpha2());
        let n1 = self.sets1.len();
        for (idx, o) in out.iter_mut().enumerate() {
            let (i1, i2) = (idx % n1, idx / n1);
            let (u1, u2) = (self.sets1.upper(i1, s1), self.sets2.upper(i2, s2));
            let (l1, l2) = (self.sets1.lower(i1, s1, a1), self.sets2.lower(i2, s2, a2));
            *o = if s1.is_nan() || s2.is_nan() {
                (f64::NAN, f64::NAN)
            } else {
                (l1 * l2, u1 * u2)
            };
        }
    }

    /// Eq. (5) for every rule, as a vector (see [`Self::firing_intervals_into`]).
    pub fn firing_intervals(&self, s1: f64, s2: f64) -> Vec<(f64, f64)> {
        let mut out = vec![(0.0, 0.0); self.sets1.len() * self.sets2.len()];
        self.firing_intervals_into(s1, s2, &mut out);
        out
    }

    /// `(yl, yr)` of eq. (12). Only the (at most four) rules whose upper degree can be non-zero
    /// enter the search: the others have `[0, 0]` intervals and add nothing to either sum.
    /// NaN in, NaN out. Never fails: the partitions cover the saturated plane, so some rule fires.
    pub fn type_reduce(&self, s1: f64, s2: f64) -> (f64, f64) {
        if s1.is_nan() || s2.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let (a1, a2) = (self.fou.alpha1(), self.fou.alpha2());
        let p = self.sets1.active(s1);
        let q = self.sets2.active(s2);
        let mu1 = [(p.index, p.left), (p.index + 1, p.right)];
        let mu2 = [(q.index, q.left), (q.index + 1, q.right)];
        let mut r = [Firing {
            lower: 0.0,
            upper: 0.0,
            consequent: 0.0,
        }; 4];
        let mut n = 0;
        for &(i2, m2) in &mu2 {
            for &(i1, m1) in &mu1 {
                r[n] = Firing {
                    lower: (a1 * m1) * (a2 * m2),
                    upper: m1 * m2,
                    consequent: self.rules.consequent(i1, i2),
                };
                n += 1;
            }
        }
        // insertion sort by consequent: four items, no allocation
        for i in 1..4 {
            let mut j = i;
            while j > 0 && r[j - 1].consequent > r[j].consequent {
                r.swap(j - 1, j);
                j -= 1;
            }
        }
        km_sorted(&r).expect("a full triangular partition always fires a rule")
    }

    /// Eq. (11): the crisp output phi.
    #[inline]
    pub fn evaluate(&self, s1: f64, s2: f64) -> f64 {
        let (yl, yr) = self.type_reduce(s1, s2);
        centre(yl, yr)
    }

    /// [`Self::evaluate`] over slices, `out[i] = phi(s1[i], s2[i])`, at the CPU's widest vector
    /// level ([`crate::simd::selected`]); the same bits at every level. Panics if the lengths
    /// differ.
    pub fn evaluate_slice(&self, s1: &[f64], s2: &[f64], out: &mut [f64]) {
        self.evaluate_slice_at(simd::selected(), s1, s2, out)
    }

    /// [`Self::evaluate_slice`] at a given [`Level`] (for tests and benchmarks of each level).
    pub fn evaluate_slice_at(&self, level: Level, s1: &[f64], s2: &[f64], out: &mut [f64]) {
        let n = out.len();
        assert!(
            s1.len() == n && s2.len() == n,
            "evaluate_slice: lengths differ"
        );
        match self.batch.as_deref() {
            // the tables by value: the loop then reads nothing that a store to `out` could change
            Some(&batch) => level.run(
                #[inline(always)]
                move || batch.evaluate(s1, s2, out, |x, y| self.evaluate(x, y)),
            ),
            None => simd::map2(level, s1, s2, out, |x, y| self.evaluate(x, y)),
        }
    }

    /// [`Self::type_reduce`] over slices, `(yl[i], yr[i])` at `(s1[i], s2[i])`, at the
    /// [`crate::simd::selected`] level; the same bits at every level. Panics if the lengths
    /// differ.
    pub fn type_reduce_slice(&self, s1: &[f64], s2: &[f64], yl: &mut [f64], yr: &mut [f64]) {
        self.type_reduce_slice_at(simd::selected(), s1, s2, yl, yr)
    }

    /// [`Self::type_reduce_slice`] at a given [`Level`].
    pub fn type_reduce_slice_at(
        &self,
        level: Level,
        s1: &[f64],
        s2: &[f64],
        yl: &mut [f64],
        yr: &mut [f64],
    ) {
        let n = yl.len();
        assert!(
            s1.len() == n && s2.len() == n && yr.len() == n,
            "type_reduce_slice: lengths differ"
        );
        match self.batch.as_deref() {
            Some(&batch) => level.run(
                #[inline(always)]
                move || batch.type_reduce(s1, s2, yl, yr, |x, y| self.type_reduce(x, y)),
            ),
            None => level.run(
                #[inline(always)]
                move || {
                    for (((l, r), &x), &y) in yl.iter_mut().zip(yr.iter_mut()).zip(s1).zip(s2) {
                        (*l, *r) = self.type_reduce(x, y);
                    }
                },
            ),
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::fuzzy::type_reduction::karnik_mendel;
    use proptest::prelude::*;

    #[test]
    fn fast_path_equals_km_over_all_rules() {
        let sys = FuzzySystem::new(
            Partition::new("cores1", vec![-1.0, -0.3, 0.2, 1.0]).unwrap(),
            Partition::uniform("cores2", 5).unwrap(),
            RuleBase::new(
                4,
                5,
                (0..20).map(|i| ((i * 7) % 11) as f64 / 5.0 - 1.0).collect(),
            )
            .unwrap(),
            Fou::new(0.4, 0.7).unwrap(),
        )
        .unwrap();
        for i in -25..=25 {
            for j in -25..=25 {
                let (s1, s2) = (i as f64 / 20.0, j as f64 / 20.0);
                let all: Vec<Firing> = sys
                    .firing_intervals(s1, s2)
                    .iter()
                    .zip(sys.rules().consequents())
                    .map(|(&(lower, upper), &c)| Firing {
                        lower,
                        upper,
                        consequent: c,
                    })
                    .collect();
                let (yl, yr) = karnik_mendel(&all).unwrap();
                let (fl, fr) = sys.type_reduce(s1, s2);
                assert!(
                    (yl - fl).abs() < 1e-14 && (yr - fr).abs() < 1e-14,
                    "({s1}, {s2})"
                );
            }
        }
    }

    /// A thin FOU: with `alpha1 = alpha2 = 1.01e-75` the map climbs from 0 to -0.5 within
    /// `|sigma2| ~ 1e-150`, so at `(0, -1.8e-132)` it is -0.5; the membership `1 - t` of N
    /// cancelled to 0 there and the output was 0.
    #[test]
    fn tiny_input_with_a_thin_fou_keeps_its_membership_and_its_value() {
        let a = 1.01e-75;
        let sys = FuzzySystem::table1(Fou::new(a, a).unwrap());
        let q = sys.sets2().active(-1.8e-132);
        assert_eq!((q.index, q.left, q.right), (0, 1.8e-132, 1.0));
        // rule (sigma1 Z, sigma2 N) -> N fires with upper 1.8e-132 and lower alpha1 alpha2 times
        // that, 1.8e-282: normal, no underflow
        let (lower, upper) = sys.firing_intervals(0.0, -1.8e-132)[1];
        assert_eq!((lower, upper), (a * (a * 1.8e-132), 1.8e-132));
        assert!(lower.is_normal() && (lower / (a * a * upper) - 1.0).abs() < 4.0 * f64::EPSILON);
        // yl: upper on N (1.8e-132) against lower on Z (1.02e-150), -1 to rounding; yr: the
        // reverse, -1.8e-282
        let (yl, yr) = sys.type_reduce(0.0, -1.8e-132);
        assert_eq!(yl, -1.0);
        assert!((yr / (-lower) - 1.0).abs() < 4.0 * f64::EPSILON, "{yr}");
        assert_eq!(sys.evaluate(0.0, -1.8e-132), -0.5);
        let closed = crate::fuzzy::closed_form::fuzzy_map(0.0, -1.8e-132, sys.fou());
        assert_eq!(closed, -0.5);
    }

    /// A lower degree that underflows cannot change the answer: every candidate of eq. (12)
    /// holds the rule with the largest upper degree `W >= 1/4` at least at its lower degree
    /// `alpha1 alpha2 W >= 2.5e-151`, so a weight below `2^-1022` moves a mean by under 1e-157
    /// of the consequent range.
    #[test]
    fn underflowing_lower_degrees_change_nothing() {
        let sys = FuzzySystem::table1(Fou::new(1e-150, 1.0).unwrap());
        let f = sys.firing_intervals(0.0, -1e-300);
        assert_eq!(f[1].0, 0.0); // (1e-150 * 1) * (1 * 1e-300) underflows
        assert_eq!(f[1].1, 1e-300);
        let (yl, yr) = sys.type_reduce(0.0, -1e-300);
        let closed = crate::fuzzy::closed_form::type_reduce(0.0, -1e-300, sys.fou());
        assert!(
            (yl - closed.0).abs() <= 4.0 * f64::EPSILON * yl.abs(),
            "{yl} {closed:?}"
        );
        assert_eq!(yr, closed.1);
        // yl = -1e-300 / (1e-300 + 1e-150) = -1e-150: the N rule still weighs in
        assert!((yl / -1e-150 - 1.0).abs() < 1e-14, "{yl}");
    }

    /// A finite float from anywhere in the range, either sign.
    fn any_finite() -> impl Strategy<Value = f64> {
        (0u64..0x7ff0_0000_0000_0000, any::<bool>()).prop_map(|(b, neg)| {
            if neg {
                -f64::from_bits(b)
            } else {
                f64::from_bits(b)
            }
        })
    }

    /// Cores at any scale (spacings from 1e-300 to 1e300) and offset.
    fn cores(n: usize) -> impl Strategy<Value = Vec<f64>> {
        (
            -300.0..300.0f64,
            prop::collection::vec(0.1..10.0f64, n - 1),
            -1.0..1.0f64,
        )
            .prop_map(|(e, widths, offset)| {
                let scale = 10f64.powf(e);
                let mut c = vec![offset * scale * 10.0];
                for w in widths {
                    c.push(c[c.len() - 1] + w * scale);
                }
                c
            })
    }

    pub(crate) fn any_system() -> impl Strategy<Value = FuzzySystem> {
        (2usize..5, 2usize..5)
            .prop_flat_map(|(n1, n2)| {
                (
                    cores(n1),
                    cores(n2),
                    prop::collection::vec(
                        prop_oneof![any_finite(), -2.0..2.0f64, Just(f64::MAX), Just(-f64::MAX)],
                        n1 * n2,
                    ),
                    0.0..=150.0f64,
                    0.0..=1.0f64,
                )
            })
            .prop_filter_map("valid cores", |(c1, c2, rules, total, split)| {
                let (n1, n2) = (c1.len(), c2.len());
                let a1 = 10f64.powf(-total * split);
                let a2 = (10f64.powf(-total * (1.0 - split)))
                    .max(1e-150 / a1)
                    .min(1.0);
                FuzzySystem::new(
                    Partition::new("cores1", c1).ok()?,
                    Partition::new("cores2", c2).ok()?,
                    RuleBase::new(n1, n2, rules).ok()?,
                    Fou::new(a1, a2).ok()?,
                )
                .ok()
            })
    }

    proptest! {
        // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
        #![proptest_config(prop::test_runner::contextualize_config(
            ProptestConfig::with_cases(2000)
        ))]

        /// Any valid system (cores at any scale, consequents up to f64::MAX, FOUs down to the
        /// thinnest) at any finite input, on a core, next to one or beyond the edges: a finite
        /// output within the consequents, equal to eq. (12) over every rule of the grid (the
        /// active-pair fast path loses nothing) to rounding of the largest consequent.
        #[test]
        fn every_finite_input_gives_a_finite_output_equal_to_km_over_all_rules(
            sys in any_system(), x in any_finite(), y in any_finite(),
            at in (0usize..5, 0usize..5, -3i32..=3)
        ) {
            // half the inputs sit on or a few ulps beside a core
            let near = |p: &Partition, k: usize, d: i32| {
                let c = p.cores()[k % p.len()];
                f64::from_bits((c.to_bits() as i64 + d as i64) as u64)
            };
            let (s1, s2) = if at.2 % 2 == 0 {
                (near(sys.sets1(), at.0, at.2), near(sys.sets2(), at.1, at.2))
            } else {
                (x, y)
            };
            let (yl, yr) = sys.type_reduce(s1, s2);
            let phi = sys.evaluate(s1, s2);
            let c = sys.rules().consequents();
            let (cmin, cmax) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |m, &v| (m.0.min(v), m.1.max(v)));
            for v in [yl, yr, phi] {
                prop_assert!(v.is_finite() && cmin <= v && v <= cmax, "{} outside [{}, {}]", v, cmin, cmax);
            }
            let all: Vec<Firing> = sys
                .firing_intervals(s1, s2)
                .iter()
                .zip(c)
                .map(|(&(lower, upper), &consequent)| Firing { lower, upper, consequent })
                .collect();
            let (kl, kr) = karnik_mendel(&all).unwrap();
            let tol = 64.0 * f64::EPSILON * cmin.abs().max(cmax.abs());
            prop_assert!((yl - kl).abs() <= tol && (yr - kr).abs() <= tol, "({}, {}) vs ({}, {})", yl, yr, kl, kr);
        }
    }

    #[test]
    fn mismatched_grid_is_rejected() {
        let r = FuzzySystem::new(
            Partition::npz(),
            Partition::uniform("cores2", 4).unwrap(),
            RuleBase::table1(),
            Fou::type1(),
        );
        assert!(matches!(r, Err(FuzzyError::Param(ref p)) if p.name == "rules"));
    }

    #[test]
    fn nan_in_nan_out() {
        let sys = FuzzySystem::table1(Fou::new(0.5, 0.5).unwrap());
        assert!(sys.evaluate(f64::NAN, 0.2).is_nan());
        assert!(sys
            .firing_intervals(0.1, f64::NAN)
            .iter()
            .all(|f| f.0.is_nan() && f.1.is_nan()));
    }
}
