//! Rule grids: rule `(i1, i2)` reads "IF sigma1 is A_{1,i1} and sigma2 is A_{2,i2} THEN phi is
//! C_{i1,i2}" (eq. 4) with a singleton consequent (Fig. 1b).
use super::error::FuzzyError;
use crate::error::{Expected, ParamError};

/// An `n2 x n1` grid of singleton consequents; rows follow sigma2 and columns sigma1, as Table I
/// is printed.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBase {
    n1: usize,
    n2: usize,
    consequents: Vec<f64>,
}

impl RuleBase {
    /// `consequents` is row-major: entry `i2 * n1 + i1` is the consequent of set `i1` of sigma1
    /// and set `i2` of sigma2.
    pub fn new(n1: usize, n2: usize, consequents: Vec<f64>) -> Result<Self, FuzzyError> {
        if n1 < 2 || n2 < 2 || consequents.len() != n1 * n2 {
            return Err(ParamError::formatted(
                "rules",
                format!("n1 = {n1}, n2 = {n2}, {} values", consequents.len()),
                Expected::Custom("must be an (n2, n1) grid with n1, n2 >= 2".into()),
            )
            .into());
        }
        if let Some((i, v)) = consequents.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ParamError::new(
                format!("rules[{}, {}]", i / n1, i % n1),
                v,
                Expected::Finite,
            )
            .into());
        }
        Ok(RuleBase {
            n1,
            n2,
            consequents,
        })
    }

    /// Table I: N = -1, Z = 0, P = 1, consequent `clamp(i1 + i2, N, P)` with N/Z/P read as -1/0/1.
    pub fn table1() -> Self {
        #[rustfmt::skip]
        let c = vec![
            // sigma1:  N     Z    P
            -1.0, -1.0, 0.0, // sigma2 = N
            -1.0,  0.0, 1.0, // sigma2 = Z
             0.0,  1.0, 1.0, // sigma2 = P
        ];
        RuleBase {
            n1: 3,
            n2: 3,
            consequents: c,
        }
    }

    /// Number of sets of sigma1 (columns).
    pub fn n1(&self) -> usize {
        self.n1
    }

    /// Number of sets of sigma2 (rows).
    pub fn n2(&self) -> usize {
        self.n2
    }

    /// Consequent of set `i1` of sigma1 and set `i2` of sigma2.
    pub fn consequent(&self, i1: usize, i2: usize) -> f64 {
        self.consequents[i2 * self.n1 + i1]
    }

    /// Row-major consequents (rows sigma2, columns sigma1).
    pub fn consequents(&self) -> &[f64] {
        &self.consequents
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_reads_as_printed() {
        let r = RuleBase::table1();
        // (sigma1, sigma2) -> consequent, straight from Table I
        assert_eq!(r.consequent(0, 0), -1.0); // N, N -> N
        assert_eq!(r.consequent(2, 0), 0.0); // P, N -> Z
        assert_eq!(r.consequent(0, 2), 0.0); // N, P -> Z
        assert_eq!(r.consequent(1, 1), 0.0); // Z, Z -> Z
        assert_eq!(r.consequent(2, 1), 1.0); // P, Z -> P
        assert_eq!(r.consequent(1, 0), -1.0); // Z, N -> N
    }

    #[test]
    fn bad_grids_are_rejected() {
        assert!(RuleBase::new(3, 3, vec![0.0; 8]).is_err());
        assert!(RuleBase::new(1, 3, vec![0.0; 3]).is_err());
        let mut c = vec![0.0; 9];
        c[4] = f64::NAN;
        assert!(RuleBase::new(3, 3, c).is_err());
    }
}
