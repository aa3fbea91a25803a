//! Summaries of a Monte Carlo: mean, sample standard deviation and a percentile bootstrap
//! confidence interval of the mean (Efron and Tibshirani, "An Introduction to the Bootstrap",
//! 1993, ch. 13), seeded so that a study is reproducible.
use crate::random::SplitMix64;

/// Resamples of a bootstrap interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Confidence level of the intervals.
pub const CONFIDENCE: f64 = 0.95;

/// Mean, spread and interval of one quantity over the runs where it is defined.
/// In Python a dict whose undefined values (NaN) are `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Stat {
    /// Runs that gave a value.
    pub n: usize,
    /// Their mean (NaN when `n = 0`, reported as missing).
    #[cfg_attr(feature = "python", pyo3(into_py_with = py::finite))]
    pub mean: f64,
    /// Sample standard deviation (`n - 1` in the denominator; 0 for one value).
    #[cfg_attr(feature = "python", pyo3(into_py_with = py::finite))]
    pub std: f64,
    /// 95 % percentile-bootstrap interval of the mean.
    #[cfg_attr(feature = "python", pyo3(into_py_with = py::finite_pair))]
    pub ci: (f64, f64),
}

impl Stat {
    /// The summary of `x` with a bootstrap drawn from `rng`.
    pub fn of(x: &[f64], rng: &mut SplitMix64) -> Stat {
        let n = x.len();
        if n == 0 {
            return Stat {
                n,
                mean: f64::NAN,
                std: f64::NAN,
                ci: (f64::NAN, f64::NAN),
            };
        }
        let mean = x.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
            .map(|_| {
                let s: f64 = (0..n)
                    .map(|_| x[((rng.uniform() * n as f64) as usize).min(n - 1)])
                    .sum();
                s / n as f64
            })
            .collect();
        means.sort_by(f64::total_cmp);
        let q = |p: f64| means[((p * (BOOTSTRAP_RESAMPLES - 1) as f64).round()) as usize];
        let tail = 0.5 * (1.0 - CONFIDENCE);
        Stat {
            n,
            mean,
            std,
            ci: (q(tail), q(1.0 - tail)),
        }
    }
}

/// A statistic in Python: a float, or `None` where it is undefined (no runs).
#[cfg(feature = "python")]
pub(super) mod py {
    use std::borrow::Cow;

    use pyo3::prelude::*;
    use pyo3::IntoPyObjectExt;

    fn defined(x: f64) -> Option<f64> {
        Some(x).filter(|x| x.is_finite())
    }

    pub(crate) fn finite<'py>(x: Cow<'_, f64>, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        defined(*x).into_bound_py_any(py)
    }

    pub(crate) fn finite_pair<'py>(
        x: Cow<'_, (f64, f64)>,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyAny>> {
        (defined(x.0), defined(x.1)).into_bound_py_any(py)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interval_covers_the_true_mean_about_95_percent_of_the_time() {
        let mut data = SplitMix64::new(1, 0);
        let mut boot = SplitMix64::new(1, 1);
        let trials = 400;
        let covered = (0..trials)
            .filter(|_| {
                let x: Vec<f64> = (0..40).map(|_| 2.0 + data.normal()).collect();
                let s = Stat::of(&x, &mut boot);
                s.ci.0 <= 2.0 && 2.0 <= s.ci.1
            })
            .count();
        // percentile intervals of n = 40 undercover slightly; 400 trials: sd 1.1 %
        let rate = covered as f64 / trials as f64;
        assert!((0.90..=0.98).contains(&rate), "{rate}");
        let s = Stat::of(&[1.0, 2.0, 3.0], &mut boot);
        assert_eq!((s.n, s.mean, s.std), (3, 2.0, 1.0));
        assert!(Stat::of(&[], &mut boot).mean.is_nan());
    }
}
