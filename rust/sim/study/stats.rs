//! Summaries of a Monte Carlo: mean, sample standard deviation and a percentile bootstrap
//! confidence interval of the mean (Efron and Tibshirani, "An Introduction to the Bootstrap",
//! 1993, ch. 13), seeded so that a study is reproducible.
use crate::error::ParamError;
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
                let s: f64 = (0..n).map(|_| x[draw(rng, n)]).sum();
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

/// A contrast of two controllers' expected costs, `R = J(a) / J(b) - 1`, with its cluster
/// bootstrap ([`ratio_contrast`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Contrast {
    /// `R` of the data.
    pub estimate: f64,
    /// 95 % percentile interval of `R*`.
    pub ci: (f64, f64),
    /// Standard deviation of `R*`.
    pub se: f64,
    /// Two-sided `p = min(1, 2 min(P*(R <= 0), P*(R >= 0)))`, each tail counted as
    /// `(1 + count) / (1 + B)`.
    pub p: f64,
    /// TOST `max(P*(R <= -margin), P*(R >= margin))`, counted alike; NaN where no margin
    /// applies.
    pub p_tost: f64,
}

/// The realisations of each stratum: `strata[r]` is realisation `r`'s stratum.
fn by_stratum(strata: &[usize]) -> Vec<Vec<usize>> {
    let n = strata.iter().max().map_or(0, |m| m + 1);
    let mut out = vec![Vec::new(); n];
    for (r, &h) in strata.iter().enumerate() {
        out[h].push(r);
    }
    out.retain(|v| !v.is_empty());
    out
}

/// An index drawn uniformly from `0..n` (`n > 0`).
fn draw(rng: &mut SplitMix64, n: usize) -> usize {
    ((rng.uniform() * n as f64) as usize).min(n - 1)
}

/// One two-stage cluster resample: the seeds drawn with replacement, then for each drawn
/// seed the realisations drawn with replacement within each stratum, the same draw for every
/// row of `rows` (the controllers compared). Returns each row's mean.
fn resample(rows: &[&[Vec<f64>]], groups: &[Vec<usize>], rng: &mut SplitMix64) -> Vec<f64> {
    let seeds = rows[0].len();
    let mut sums = vec![0.0; rows.len()];
    let mut count = 0usize;
    for _ in 0..seeds {
        let s = draw(rng, seeds);
        for g in groups {
            for _ in 0..g.len() {
                let r = g[draw(rng, g.len())];
                for (sum, row) in sums.iter_mut().zip(rows) {
                    *sum += row[s][r];
                }
                count += 1;
            }
        }
    }
    sums.iter().map(|s| s / count as f64).collect()
}

/// The mean of a seeds x realisations table.
fn grand_mean(x: &[Vec<f64>]) -> f64 {
    let n: usize = x.iter().map(Vec::len).sum();
    x.iter().flatten().sum::<f64>() / n as f64
}

/// Percentile interval, standard deviation and tail counts of bootstrap values `rs`.
fn summarise_draws(mut rs: Vec<f64>, estimate: f64, margin: Option<f64>) -> Contrast {
    let b = rs.len() as f64;
    let tail = |count: usize| (1.0 + count as f64) / (1.0 + b);
    let below = |t: f64| rs.iter().filter(|&&r| r <= t).count();
    let above = |t: f64| rs.iter().filter(|&&r| r >= t).count();
    let p = (2.0 * tail(below(0.0)).min(tail(above(0.0)))).min(1.0);
    let p_tost = margin.map_or(f64::NAN, |m| tail(below(-m)).max(tail(above(m))));
    let mean = rs.iter().sum::<f64>() / b;
    let se = (rs.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (b - 1.0)).sqrt();
    rs.sort_by(f64::total_cmp);
    let q = |p: f64| rs[((p * (b - 1.0)).round()) as usize];
    let t = 0.5 * (1.0 - CONFIDENCE);
    Contrast {
        estimate,
        ci: (q(t), q(1.0 - t)),
        se,
        p,
        p_tost,
    }
}

/// The contrast `R = J(a) / J(b) - 1` of two controllers flown through the same
/// realisations, `a[s][r]` and `b[s][r]` the costs of tuning seed `s` in realisation `r`
/// (`strata[r]` its stratum), `J` the mean over seeds and realisations. Its distribution is
/// the two-stage cluster bootstrap of `resamples` draws from `rng` (seeds, then realisations
/// within strata, the same draw for both), so the interval carries the tuning seeds'
/// variance. `margin` is the equivalence margin of the TOST (`None`: none). The tables must be
/// of equal, non-empty shape, a row per seed and a finite cost per realisation.
pub fn ratio_contrast(
    a: &[Vec<f64>],
    b: &[Vec<f64>],
    strata: &[usize],
    margin: Option<f64>,
    resamples: usize,
    rng: &mut SplitMix64,
) -> Result<Contrast, ParamError> {
    check_table(a, "a", strata.len())?;
    check_table(b, "b", strata.len())?;
    if a.len() != b.len() {
        return Err(ParamError::custom(
            "b",
            b.len(),
            "must have as many seeds as a",
        ));
    }
    let groups = by_stratum(strata);
    let estimate = grand_mean(a) / grand_mean(b) - 1.0;
    let rs: Vec<f64> = (0..resamples)
        .map(|_| {
            let m = resample(&[a, b], &groups, rng);
            m[0] / m[1] - 1.0
        })
        .collect();
    Ok(summarise_draws(rs, estimate, margin))
}

/// `Ok` if `rows` is a cost table of `n` realisations: not empty, every row `n` finite costs;
/// else the error naming `name`.
fn check_table(rows: &[Vec<f64>], name: &'static str, n: usize) -> Result<(), ParamError> {
    let bad = |r: &Vec<f64>| r.len() != n || r.iter().any(|v| !v.is_finite());
    if rows.is_empty() || rows.iter().any(bad) {
        return Err(ParamError::custom(
            name,
            format!("{} rows", rows.len()),
            format!("must be a non-empty list of rows of {n} finite costs"),
        ));
    }
    Ok(())
}

/// The least-squares slope of `J` against `x`, `J_i` the mean of `costs[i][r]` over the
/// realisations (one controller per `x_i`, all through the same realisations), with its
/// bootstrap over the realisations within strata (the same draw for every `x_i`). `costs`
/// has a row per `x_i` (at least 2) and a finite cost per realisation.
pub fn slope_trend(
    x: &[f64],
    costs: &[Vec<f64>],
    strata: &[usize],
    resamples: usize,
    rng: &mut SplitMix64,
) -> Result<Contrast, ParamError> {
    check_table(costs, "costs", strata.len())?;
    if costs.len() != x.len() || x.len() < 2 {
        return Err(ParamError::custom(
            "x",
            x.len(),
            "must give one value per row, at least 2",
        ));
    }
    let groups = by_stratum(strata);
    let slope = |j: &[f64]| {
        let n = x.len() as f64;
        let (mx, mj) = (x.iter().sum::<f64>() / n, j.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(j).map(|(a, b)| (a - mx) * (b - mj)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        sxy / sxx
    };
    let means: Vec<f64> = costs
        .iter()
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    // one "seed" per controller row: wrap each row as a one-seed table
    let tables: Vec<Vec<Vec<f64>>> = costs.iter().map(|c| vec![c.clone()]).collect();
    let rows: Vec<&[Vec<f64>]> = tables.iter().map(Vec::as_slice).collect();
    let rs: Vec<f64> = (0..resamples)
        .map(|_| slope(&resample(&rows, &groups, rng)))
        .collect();
    Ok(summarise_draws(rs, slope(&means), None))
}

/// Holm's step-down adjustment of `p` (Holm 1979), in the input's order.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut out = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

/// Benjamini-Hochberg adjusted p-values (q-values) of `p` (Benjamini and Hochberg 1995), in
/// the input's order: a hypothesis is rejected at FDR `q` when its value is `<= q`.
pub fn benjamini_hochberg(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut out = vec![0.0; m];
    let mut running: f64 = 1.0;
    for k in (0..m).rev() {
        let i = order[k];
        running = running.min((m as f64 * p[i] / (k + 1) as f64).min(1.0));
        out[i] = running;
    }
    out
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

    #[test]
    fn holm_and_bh_match_their_textbook_examples() {
        // Holm: sorted p 0.01, 0.02, 0.03, 0.04 -> 0.04, 0.06, 0.06, 0.06
        let h = holm(&[0.03, 0.01, 0.04, 0.02]);
        let want = [0.06, 0.04, 0.06, 0.06];
        for (a, b) in h.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{h:?}");
        }
        // BH: m = 4, p 0.01, 0.02, 0.03, 0.2 -> 0.04, 0.04, 0.04, 0.2
        let q = benjamini_hochberg(&[0.2, 0.03, 0.01, 0.02]);
        let want = [0.2, 0.04, 0.04, 0.04];
        for (a, b) in q.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{q:?}");
        }
        assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
        assert_eq!(holm(&[0.4, 0.01]), vec![0.4, 0.02]);
    }

    #[test]
    fn a_clear_ratio_is_decided_and_a_null_one_is_not() {
        let mut data = SplitMix64::new(5, 0);
        let strata: Vec<usize> = (0..40).map(|r| r % 4).collect();
        let table = |m: f64, data: &mut SplitMix64| -> Vec<Vec<f64>> {
            (0..5)
                .map(|_| (0..40).map(|_| m + 0.05 * data.normal()).collect())
                .collect()
        };
        let b = table(1.0, &mut data);
        let a = table(0.8, &mut data);
        let mut rng = SplitMix64::new(1, 0);
        let c = ratio_contrast(&a, &b, &strata, Some(0.03), 2000, &mut rng).unwrap();
        assert!((c.estimate + 0.2).abs() < 0.02, "{c:?}");
        assert!(c.ci.0 < c.estimate && c.estimate < c.ci.1);
        assert!(c.p < 0.01 && c.p_tost > 0.5, "{c:?}");
        // the same costs: R = 0 exactly, equivalent within 3 %, no difference
        let c = ratio_contrast(&b, &b, &strata, Some(0.03), 2000, &mut rng).unwrap();
        assert_eq!(c.estimate, 0.0);
        assert!(c.p > 0.9 && c.p_tost < 0.01, "{c:?}");
        // a trend of slope 2 over x is found
        let x = [0.0, 0.5, 1.0];
        let costs: Vec<Vec<f64>> = x
            .iter()
            .map(|v| {
                (0..40)
                    .map(|_| 1.0 + 2.0 * v + 0.1 * data.normal())
                    .collect()
            })
            .collect();
        let t = slope_trend(&x, &costs, &strata, 2000, &mut rng).unwrap();
        assert!((t.estimate - 2.0).abs() < 0.1 && t.p < 0.01, "{t:?}");
        assert!(t.p_tost.is_nan());
        // tables that are not one are refused, naming them
        let e = ratio_contrast(&a, &b[..2], &strata, None, 10, &mut rng).unwrap_err();
        assert_eq!(e.name, "b");
        let e = ratio_contrast(&[], &b, &strata, None, 10, &mut rng).unwrap_err();
        assert_eq!(e.name, "a");
        let mut nan = b.clone();
        nan[0][3] = f64::NAN;
        let e = ratio_contrast(&a, &nan, &strata, None, 10, &mut rng).unwrap_err();
        assert_eq!(e.name, "b");
        let e = slope_trend(&x[..2], &costs, &strata, 10, &mut rng).unwrap_err();
        assert_eq!(e.name, "x");
        let e = slope_trend(&x, &costs, &strata[..5], 10, &mut rng).unwrap_err();
        assert_eq!(e.name, "costs");
    }
}
