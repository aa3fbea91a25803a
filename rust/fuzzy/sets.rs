//! Interval type-2 triangular fuzzy sets, eqs. (6)-(10).
//!
//! Each input has a *partition*: triangular upper MFs with cores `a_0 < a_1 < ... < a_{n-1}`,
//! each reaching 0 at its neighbours' cores (eq. 6), so at most two successive sets are active and
//! their upper memberships sum to 1. The lower MF of every set of input `j` is `alpha_j` times its
//! upper MF (eqs. 7 and 10). Inputs beyond the outer cores saturate to the edge, so the outer sets
//! act as shoulders.
use super::error::FuzzyError;
use crate::check;
use crate::error::{Expected, ParamError};

/// Check one FOU parameter of eq. (10): finite and in (0, 1].
pub fn check_alpha(name: &'static str, value: f64) -> Result<f64, FuzzyError> {
    Ok(check::unit_interval(name, value)?)
}

/// Smallest `alpha1 * alpha2` accepted. The map's denominators are at least this product and
/// the closed form multiplies two of them, so below ~1.5e-154 they underflow to 0 and the map
/// turns NaN; 1e-150 keeps a margin. (No FOU that thin is a meaningful design.)
pub const MIN_ALPHA_PRODUCT: f64 = 1e-150;

/// Check `alpha1 * alpha2 >= MIN_ALPHA_PRODUCT`.
pub fn check_product(alpha1: f64, alpha2: f64) -> Result<(), FuzzyError> {
    if alpha1 * alpha2 >= MIN_ALPHA_PRODUCT {
        Ok(())
    } else {
        Err(ParamError::formatted(
            "alpha1 * alpha2",
            format!("{alpha1:?} * {alpha2:?}"),
            Expected::Custom("must be >= 1e-150 (smaller FOUs underflow the map)".into()),
        )
        .into())
    }
}

/// The two FOU parameters of eq. (10): lower MF height `alpha1` on input 1 and `alpha2` on input 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fou {
    alpha1: f64,
    alpha2: f64,
}

impl Fou {
    /// Both parameters must be finite and in (0, 1]; `alpha1 = alpha2 = 1` is the type-1 system.
    /// Their product must be at least [`MIN_ALPHA_PRODUCT`].
    pub fn new(alpha1: f64, alpha2: f64) -> Result<Self, FuzzyError> {
        let fou = Fou {
            alpha1: check_alpha("alpha1", alpha1)?,
            alpha2: check_alpha("alpha2", alpha2)?,
        };
        check_product(alpha1, alpha2)?;
        Ok(fou)
    }

    /// An FOU the caller has already validated (e.g. element-wise over an array checked up
    /// front). Checked only in debug builds: no silent fallback.
    #[inline]
    pub fn new_unchecked(alpha1: f64, alpha2: f64) -> Self {
        debug_assert!(
            Fou::new(alpha1, alpha2).is_ok(),
            "invalid FOU {alpha1}, {alpha2}"
        );
        Fou { alpha1, alpha2 }
    }

    /// The type-1 special case, `alpha1 = alpha2 = 1`.
    pub fn type1() -> Self {
        Fou {
            alpha1: 1.0,
            alpha2: 1.0,
        }
    }

    /// Lower-MF height of input 1.
    pub fn alpha1(&self) -> f64 {
        self.alpha1
    }

    /// Lower-MF height of input 2.
    pub fn alpha2(&self) -> f64 {
        self.alpha2
    }

    /// `alpha1 * alpha2`. With the product t-norm every rule's lower firing degree is this times
    /// its upper one (eq. 5 with eq. 7), so the Table I map depends on the FOU only through it.
    pub fn product(&self) -> f64 {
        self.alpha1 * self.alpha2
    }
}

/// The two active sets of a partition at one input value: sets `k = index` and `k + 1` with upper
/// memberships `(a_{k+1} - s) / w` and `(s - a_k) / w`, `w = a_{k+1} - a_k` (eq. 6 on the segment
/// between their cores).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Active {
    /// The left set of the active pair.
    pub index: usize,
    /// Upper membership of set `index`.
    pub left: f64,
    /// Upper membership of set `index + 1`.
    pub right: f64,
}

fn bad_cores(name: &'static str, cores: &[f64]) -> FuzzyError {
    ParamError::new(
        name,
        cores,
        Expected::Custom(
            "must hold at least two finite, strictly increasing cores whose spacings and their \
             reciprocals are normal floats"
                .into(),
        ),
    )
    .into()
}

/// A fully overlapping triangular partition of one input (the upper MFs of eq. 6).
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    cores: Vec<f64>,
}

impl Partition {
    /// Cores must be finite and strictly increasing, at least two of them.
    pub fn new(name: &'static str, cores: Vec<f64>) -> Result<Self, FuzzyError> {
        // every width and its reciprocal must be finite normal numbers, so that the
        // memberships neither overflow nor lose all precision
        let ok = cores.len() >= 2
            && cores.iter().all(|c| c.is_finite())
            && cores.windows(2).all(|w| {
                let width = w[1] - w[0];
                w[0] < w[1] && width.is_normal() && (1.0 / width).is_normal()
            });
        if !ok {
            return Err(bad_cores(name, &cores));
        }
        Ok(Partition { cores })
    }

    /// `n` sets with cores evenly spaced on [-1, 1]; `n = 3` gives the paper's N, Z, P.
    pub fn uniform(name: &'static str, n: usize) -> Result<Self, FuzzyError> {
        if n < 2 {
            return Err(ParamError::new(
                name,
                n,
                Expected::Custom("needs at least two sets".into()),
            )
            .into());
        }
        let step = 2.0 / (n - 1) as f64;
        let cores = (0..n)
            .map(|k| {
                if k == n - 1 {
                    1.0
                } else {
                    -1.0 + k as f64 * step
                }
            })
            .collect();
        Partition::new(name, cores)
    }

    /// N, Z, P with cores -1, 0, 1 (Fig. 1a).
    pub fn npz() -> Self {
        Partition {
            cores: vec![-1.0, 0.0, 1.0],
        }
    }

    /// Number of sets.
    pub fn len(&self) -> usize {
        self.cores.len()
    }

    /// Never true for a valid partition (at least two sets).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The cores `a_k`, increasing.
    pub fn cores(&self) -> &[f64] {
        &self.cores
    }

    /// Clamp an input to [first core, last core]; NaN stays NaN.
    pub fn saturate(&self, s: f64) -> f64 {
        s.clamp(self.cores[0], self.cores[self.cores.len() - 1])
    }

    /// The two active sets at `s` (saturated first). `s` must not be NaN.
    ///
    /// Each membership is its own slope of eq. (8), `(a_{k+1} - s) / w` and `(s - a_k) / w`,
    /// with `w = a_{k+1} - a_k`: the same expressions as [`Self::upper`], so the same bits.
    /// Neither is formed as `1 - t`, which cancels: at `s = -1.8e-132` on N, Z, P it gave N a
    /// membership of 0 instead of 1.8e-132, and with a thin FOU (slope `1 / (alpha1 alpha2)` at
    /// the origin) that moved the output from -0.5 to 0. Both are exact at the cores.
    pub fn active(&self, s: f64) -> Active {
        let s = self.saturate(s);
        let last = self.cores.len() - 2;
        // index of the segment [a_k, a_{k+1}] holding s; the last segment is closed on the right
        let k = self.cores[1..=last].partition_point(|&c| c <= s);
        let (a, b) = (self.cores[k], self.cores[k + 1]);
        let width = b - a;
        Active {
            index: k,
            left: (b - s) / width,
            right: (s - a) / width,
        }
    }

    /// Upper membership of set `k` at `s`, eq. (8) as printed (max of min of the two slopes, 0),
    /// with the outer sets as shoulders after saturation. Used as the literal definition in tests.
    pub fn upper(&self, k: usize, s: f64) -> f64 {
        let s = self.saturate(s);
        let c = &self.cores;
        let rising = if k == 0 {
            1.0
        } else {
            (s - c[k - 1]) / (c[k] - c[k - 1])
        };
        let falling = if k + 1 == c.len() {
            1.0
        } else {
            (c[k + 1] - s) / (c[k + 1] - c[k])
        };
        rising.min(falling).max(0.0)
    }

    /// Lower membership of set `k`, eq. (7) with eq. (10): `alpha` times the upper one.
    pub fn lower(&self, k: usize, s: f64, alpha: f64) -> f64 {
        alpha * self.upper(k, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_outside_unit_interval_is_rejected_with_its_name() {
        for bad in [0.0, -0.1, 1.0 + 1e-12, f64::NAN, f64::INFINITY] {
            let err = Fou::new(0.5, bad).unwrap_err();
            assert!(matches!(
                err,
                FuzzyError::Param(ParamError { ref name, expected: Expected::UnitInterval, .. })
                    if name == "alpha2"
            ));
        }
        assert!(Fou::new(1.0, 1e-150).is_ok());
        // the product would underflow the map's denominators
        assert!(matches!(
            Fou::new(1e-100, 1e-100),
            Err(FuzzyError::Param(ParamError { ref name, .. })) if name == "alpha1 * alpha2"
        ));
    }

    #[test]
    fn active_sets_are_eq8_to_the_bit_and_sum_to_one() {
        let p = Partition::new("cores1", vec![-1.0, -0.2, 0.5, 1.0]).unwrap();
        let tiny = [1e-300, 1.8e-132, 1e-17, 5e-324, -1e-300, -1.8e-132, -5e-324];
        let near = |c: f64| tiny.map(|t| c + t);
        let points = (-300..=300)
            .map(|i| i as f64 / 200.0)
            .chain(tiny)
            .chain(near(-0.2))
            .chain(near(0.5))
            .chain(near(1.0))
            .chain(near(-1.0));
        for s in points {
            let a = p.active(s);
            assert!((a.left + a.right - 1.0).abs() < 1e-15);
            for k in 0..p.len() {
                let expect = if k == a.index {
                    a.left
                } else if k == a.index + 1 {
                    a.right
                } else {
                    0.0
                };
                assert_eq!(p.upper(k, s), expect, "k={k} s={s}");
            }
        }
    }

    #[test]
    fn tiny_memberships_do_not_cancel() {
        // the left membership was 1 - t with t = (s - a_k) / w, which cancels to 0 next to a_{k+1}
        let p = Partition::npz();
        for t in [1.8e-132, 1e-300, 5e-324, 1e-17] {
            let a = p.active(-t);
            assert_eq!((a.index, a.left, a.right), (0, t, 1.0 - t), "{t}");
            let a = p.active(1.0 - t);
            assert_eq!((a.index, a.left), (1, 1.0 - (1.0 - t)), "{t}");
        }
        // exact at the cores, whatever the widths
        let p = Partition::new("cores1", vec![-1.0, -0.3, 0.2, 1.0]).unwrap();
        for (k, &c) in p.cores().iter().enumerate() {
            assert_eq!(p.upper(k, c), 1.0);
            let a = p.active(c);
            assert!(a.index == k && a.left == 1.0 || a.index + 1 == k && a.right == 1.0);
        }
    }

    #[test]
    fn npz_matches_fig1a() {
        let p = Partition::npz();
        assert_eq!(p, Partition::uniform("cores1", 3).unwrap());
        assert_eq!(
            (p.upper(0, -0.25), p.upper(1, -0.25), p.upper(2, -0.25)),
            (0.25, 0.75, 0.0)
        );
        assert_eq!(
            (p.upper(0, 7.0), p.upper(1, 7.0), p.upper(2, 7.0)),
            (0.0, 0.0, 1.0)
        );
        assert_eq!(p.lower(1, 0.0, 0.3), 0.3);
    }

    #[test]
    fn bad_cores_are_rejected() {
        assert!(Partition::new("cores1", vec![0.0]).is_err());
        assert!(Partition::new("cores2", vec![0.0, 0.0]).is_err());
        assert!(Partition::new("cores2", vec![0.0, f64::NAN]).is_err());
        assert!(Partition::new("cores1", vec![-1e308, 1e308]).is_err()); // width overflows
        assert!(Partition::new("cores1", vec![0.0, 5e-324]).is_err()); // 1/width overflows
        assert!(Partition::uniform("cores1", 1).is_err());
    }
}
