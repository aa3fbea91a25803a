//! The report of a calibration: the best setup's match, the alternatives and the robustness
//! of the match to perturbed gains.
use crate::control::FpidGains;
use crate::random::SplitMix64;
use crate::sim::error::FlightError;
use crate::sim::study::sweep::{claims, Summary};

use super::objective::relative_errors;
use super::problem::{map_maybe_par, summaries, Problem};
use super::space::{CalibrationOptions, Setup, SetupReport};
use super::ENTRIES;
use crate::sim::study::{Named, CLAIMS, SETTING_NAMES};

/// The perturbation levels of the robustness report: every gain times `1 + level u`, `u`
/// uniform in `[-1, 1]`, jointly.
pub const ROBUSTNESS_LEVELS: [f64; 2] = [0.1, 0.2];

/// How the match to Table II fares when the gains are perturbed.
#[derive(Debug, Clone, PartialEq)]
pub struct Robustness {
    /// The perturbation level (0.1 = +-10 %).
    pub level: f64,
    /// Perturbed gain sets flown.
    pub samples: usize,
    /// Of which had an unstable or diverged flight (skipped below).
    pub unstable: usize,
    /// Fraction of the stable samples where each claim holds.
    pub claim_fractions: [f64; 7],
    /// Fraction where all seven hold.
    pub all_claims: f64,
    /// Per entry, the median over the stable samples of `|ours / paper - 1|` (a time never
    /// reached counts as infinite).
    pub median_error: [f64; 11],
    /// Per entry, the worst.
    pub worst_error: [f64; 11],
    /// Median over the stable samples of the sample's worst entry error.
    pub median_worst_entry: f64,
    /// Worst over the stable samples of the sample's worst entry error.
    pub worst_worst_entry: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The best setup found.
    pub setup: Setup,
    /// Its objective.
    pub objective: f64,
    /// PS-1..3 under the chosen definitions.
    pub table: [Summary; 3],
    /// Per entry of [`super::ENTRIES`], `ours / paper - 1`; `None`: never reached.
    pub relative_error: [Option<f64>; 11],
    /// Which claims of Section IV-C hold.
    pub claims: [bool; 7],
    /// Flight triples flown by the search (the robustness report flies more).
    pub evaluations: usize,
    /// One report per [`ROBUSTNESS_LEVELS`].
    pub robustness: Vec<Robustness>,
    /// For each constrained category of [`super::CATEGORIES`], the best setup the search flew that
    /// satisfies it (`None`: none did), to say what the constraint costs.
    pub alternatives: Vec<(&'static str, Option<Alternative>)>,
}

/// A setup and its match, without the robustness report.
#[derive(Debug, Clone, PartialEq)]
pub struct Alternative {
    /// The setup.
    pub setup: Setup,
    /// Its objective.
    pub objective: f64,
    /// PS-1..3 under its definitions.
    pub table: [Summary; 3],
    /// Per entry of [`super::ENTRIES`], `ours / paper - 1`.
    pub relative_error: [Option<f64>; 11],
    /// Which claims hold.
    pub claims: [bool; 7],
}

pub(super) fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

pub(super) fn robustness(
    problem: &Problem<'_>,
    setup: &Setup,
    level: f64,
    l: usize,
    options: &CalibrationOptions,
) -> Result<Robustness, FlightError> {
    let ks: Vec<usize> = (0..options.robustness_samples).collect();
    let rows = map_maybe_par(&ks, options.parallel, |&k| {
        let mut rng = SplitMix64::new(options.seed, (2u64 << 32) + ((l as u64) << 24) + k as u64);
        let mut u = || 1.0 + level * (2.0 * rng.uniform() - 1.0);
        let g = setup.gains;
        let perturbed = Setup {
            gains: FpidGains {
                kp: g.kp * u(),
                kd: g.kd * u(),
                ka: g.ka * u(),
                kb: g.kb * u(),
            },
            ..setup.clone()
        };
        problem
            .triple(&perturbed.apply(problem.base))
            .map(|f| summaries(&f, &setup.metric.spec))
    });
    if problem.cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    let stable: Vec<[Summary; 3]> = rows
        .into_iter()
        .filter_map(|r| r.ok())
        .filter(|s| s.iter().all(|x| x.stable))
        .collect();
    let n = stable.len();
    let mut fractions = [0.0; 7];
    let mut all = 0.0;
    let mut per_entry: Vec<Vec<f64>> = (0..11).map(|_| Vec::with_capacity(n)).collect();
    let mut worst_entry = Vec::with_capacity(n);
    for s in &stable {
        let c = claims(s);
        for (f, &ok) in fractions.iter_mut().zip(&c) {
            *f += ok as u8 as f64 / n as f64;
        }
        all += c.iter().all(|&x| x) as u8 as f64 / n as f64;
        let e = relative_errors(s).map(|x| x.map_or(f64::INFINITY, f64::abs));
        for (v, x) in per_entry.iter_mut().zip(e) {
            v.push(x);
        }
        worst_entry.push(e.iter().copied().fold(0.0, f64::max));
    }
    let mut worst_error = [f64::NAN; 11];
    let mut median_error = [f64::NAN; 11];
    for i in 0..11 {
        worst_error[i] = per_entry[i].iter().copied().fold(f64::NAN, f64::max);
        median_error[i] = median(&mut per_entry[i]);
    }
    Ok(Robustness {
        level,
        samples: options.robustness_samples,
        unstable: options.robustness_samples - n,
        claim_fractions: fractions,
        all_claims: all,
        median_error,
        worst_error,
        median_worst_entry: median(&mut worst_entry.clone()),
        worst_worst_entry: worst_entry.iter().copied().fold(f64::NAN, f64::max),
    })
}

/// A calibrated setup and its match to Table II.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct MatchReport {
    /// The setup.
    pub setup: SetupReport,
    /// The objective.
    pub objective: f64,
    /// PS-1..3 summaries.
    pub table: Named<Summary>,
    /// Per `TABLE_ENTRIES`.
    pub relative_error: Named<Option<f64>>,
    /// Per `CLAIMS`.
    pub claims: Named<bool>,
}

impl MatchReport {
    /// The report of these results.
    pub fn new(a: &crate::sim::study::Alternative) -> Self {
        let s = &a.setup;
        MatchReport {
            setup: SetupReport::new(&s.gains, s.kind, &s.metric.spec),
            objective: a.objective,
            table: Named::of(SETTING_NAMES, a.table),
            relative_error: Named::of(ENTRIES, a.relative_error),
            claims: Named::of(CLAIMS, a.claims),
        }
    }
}

/// The robustness report at one level; a non-finite statistic (no stable sample, or a time
/// never reached) is None.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct RobustnessReport {
    /// Perturbation level (0.1: +-10 %).
    pub level: f64,
    /// Perturbed gain sets flown.
    pub samples: usize,
    /// Samples with an unstable or failed flight.
    pub unstable: usize,
    /// Per claim, the fraction of stable samples where it holds.
    pub claim_fractions: Named<f64>,
    /// Fraction where all claims hold.
    pub all_claims: f64,
    /// Per entry, the median error; `None` if not finite.
    pub median_error: Named<Option<f64>>,
    /// Per entry, the worst error; `None` if not finite.
    pub worst_error: Named<Option<f64>>,
    /// Median over the samples of the worst entry error; `None` if not finite.
    pub median_worst_entry: Option<f64>,
    /// Worst over the samples of the worst entry error; `None` if not finite.
    pub worst_worst_entry: Option<f64>,
}

impl From<&crate::sim::study::Robustness> for RobustnessReport {
    fn from(r: &crate::sim::study::Robustness) -> Self {
        let finite = |x: f64| Some(x).filter(|x| x.is_finite());
        RobustnessReport {
            level: r.level,
            samples: r.samples,
            unstable: r.unstable,
            claim_fractions: Named::of(CLAIMS, r.claim_fractions),
            all_claims: r.all_claims,
            median_error: Named::of(ENTRIES, r.median_error.map(finite)),
            worst_error: Named::of(ENTRIES, r.worst_error.map(finite)),
            median_worst_entry: finite(r.median_worst_entry),
            worst_worst_entry: finite(r.worst_worst_entry),
        }
    }
}

/// The result of `calibrate`.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct CalibrationReport {
    /// The setup.
    pub setup: SetupReport,
    /// The objective.
    pub objective: f64,
    /// PS-1..3 summaries.
    pub table: Named<Summary>,
    /// `ours / paper - 1` per entry; `None`: no ratio.
    pub relative_error: Named<Option<f64>>,
    /// Per claim of Section IV-C, whether it holds.
    pub claims: Named<bool>,
    /// Flight triples flown by the search.
    pub evaluations: usize,
    /// The budget.
    pub budget: usize,
    /// The seed.
    pub seed: u64,
    /// One report per level.
    pub robustness: Vec<RobustnessReport>,
    /// The best setup of each constrained category, or `None`.
    pub alternatives: Named<Option<MatchReport>>,
}

impl CalibrationReport {
    /// The report of the calibration `c`, run with `options`.
    pub fn new(c: &crate::sim::study::Calibration, options: &CalibrationOptions) -> Self {
        let best = MatchReport::new(&crate::sim::study::Alternative {
            setup: c.setup.clone(),
            objective: c.objective,
            table: c.table,
            relative_error: c.relative_error,
            claims: c.claims,
        });
        CalibrationReport {
            setup: best.setup,
            objective: best.objective,
            table: best.table,
            relative_error: best.relative_error,
            claims: best.claims,
            evaluations: c.evaluations,
            budget: options.budget,
            seed: options.seed,
            robustness: c.robustness.iter().map(RobustnessReport::from).collect(),
            alternatives: Named(
                c.alternatives
                    .iter()
                    .map(|(label, a)| (*label, a.as_ref().map(MatchReport::new)))
                    .collect(),
            ),
        }
    }
}
