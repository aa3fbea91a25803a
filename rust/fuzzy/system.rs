//! The reference DI-IT2-FLC (Section II): rule grid + IT2 triangular sets + product t-norm firing
//! intervals (eq. 5) + exact Karnik-Mendel type reduction (eq. 12) + centre output (eq. 11).
//!
//! This is the definition every closed form is tested against, so it is computed literally:
//! lower firing degrees are products of lower memberships, never `alpha1 * alpha2` times an upper
//! degree (that identity is a finding, checked by tests, not an assumption).
use super::error::FuzzyError;
use super::rules::RuleBase;
use super::sets::{Fou, Partition};
use super::type_reduction::{centre, km_sorted, Firing};

/// A double-input IT2 fuzzy system over any `n2 x n1` grid of singleton consequents.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzySystem {
    sets1: Partition,
    sets2: Partition,
    rules: RuleBase,
    fou: Fou,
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
        Ok(FuzzySystem {
            sets1,
            sets2,
            rules,
            fou,
        })
    }

    /// The paper's system: N/Z/P on both inputs and the rules of Table I.
    pub fn table1(fou: Fou) -> Self {
        FuzzySystem {
            sets1: Partition::npz(),
            sets2: Partition::npz(),
            rules: RuleBase::table1(),
            fou,
        }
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
    pub fn evaluate(&self, s1: f64, s2: f64) -> f64 {
        let (yl, yr) = self.type_reduce(s1, s2);
        centre(yl, yr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::type_reduction::karnik_mendel;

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
