//! Monte Carlo of controllers under wind and sensor noise, paired: run `k` of every controller
//! meets the same realisation (the same turbulence, gusts and sensor errors: the streams of
//! `(seed, k)`, [`crate::sim::disturbance`]), so that differences between controllers are
//! measured on the same disturbances.
//!
//! The unit of work is one flight (controller, run); flights run in parallel on rayon's pool
//! and keep only their metrics (no time series). Each flight is a pure function of its inputs
//! and `(seed, k)`: the result is the same whatever the threads and whatever the number of
//! runs (run `k` of a 10-run study is run `k` of a 1000-run one).
use rayon::prelude::*;

use super::spec::{AxisKind, FlightSpec};
use super::stats::Stat;
use super::{fly::fly_until, DEFAULT_GAINS, DEFAULT_PID_GAINS, PAPER_SETTINGS};
use crate::control::FpidGains;
use crate::error::{Expected, ParamError};
use crate::fuzzy::Fou;
use crate::random::SplitMix64;
use crate::sim::disturbance::MAX_RUN;
use crate::sim::error::FlightError;
use crate::sim::metrics::{FlightMetrics, Instability};
use crate::sim::Cancel;

/// One controller of a comparison: a name, the axis law and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Contender {
    /// How results name it ("PS-1", "T1", "PID", or the user's).
    pub name: String,
    /// Fuzzy PID or PID (with its gains).
    pub axis: AxisKind,
    /// FOU of the fuzzy PID (`alpha1 = alpha2 = 1`: the type-1 FPID).
    pub fou: Fou,
    /// Gains of the fuzzy PID.
    pub gains: FpidGains,
}

impl Contender {
    /// The DI-IT2-FPID named `name` with `alpha1 = alpha2 = alpha` and `gains`.
    pub fn fuzzy(name: &str, alpha: f64, gains: FpidGains) -> Result<Self, ParamError> {
        Ok(Contender {
            name: name.to_string(),
            axis: AxisKind::Fuzzy,
            fou: Fou::new(alpha, alpha).map_err(|e| {
                ParamError::new("alpha", alpha, Expected::Custom(e.to_string().into()))
            })?,
            gains,
        })
    }

    /// The PID named `name`.
    pub fn pid(name: &str, kp: f64, ki: f64, kd: f64) -> Self {
        Contender {
            name: name.to_string(),
            axis: AxisKind::Pid { kp, ki, kd },
            fou: Fou::type1(),
            gains: DEFAULT_GAINS,
        }
    }

    /// `base` flown by this controller.
    pub fn apply(&self, base: &FlightSpec) -> FlightSpec {
        FlightSpec {
            axis: self.axis,
            fou: self.fou,
            gains: self.gains,
            ..base.clone()
        }
    }

    /// The alpha product `alpha1 alpha2` (1 for the type-1 FPID and the PID).
    pub fn alpha(&self) -> f64 {
        match self.axis {
            AxisKind::Fuzzy => self.fou.alpha1(),
            AxisKind::Pid { .. } => 1.0,
        }
    }
}

/// The default field: PS-1..3, the type-1 FPID (all with the default gains) and the PID.
pub fn default_contenders() -> Vec<Contender> {
    let mut c: Vec<Contender> = PAPER_SETTINGS
        .iter()
        .map(|s| Contender {
            name: s.name.to_string(),
            axis: AxisKind::Fuzzy,
            fou: Fou::new_unchecked(s.alpha, s.alpha),
            gains: DEFAULT_GAINS,
        })
        .collect();
    c.push(Contender {
        name: "T1".to_string(),
        axis: AxisKind::Fuzzy,
        fou: Fou::type1(),
        gains: DEFAULT_GAINS,
    });
    let (kp, ki, kd) = DEFAULT_PID_GAINS;
    c.push(Contender::pid("PID", kp, ki, kd));
    c
}

/// Most flights one Monte Carlo may fly (controllers x runs).
pub const MAX_FLIGHTS: usize = 10_000_000;

/// The quantities summarised, in this order: the metric spec's error (m or m^2), the mean
/// overshoot (m), the largest tracking error (m), the mean rise and settling times (s; over
/// the runs that rose / settled), stability (1 stable, 0 not: the metric spec's test, a
/// growing oscillation or an error bound) and boundedness (1 when the flight completed with
/// its tracking error within the spec's error bound). Under sensor noise the
/// growing-oscillation test also flags a vehicle that wanders after a drifting GNSS bias, so
/// the breakdown of a controller under disturbances is read from `bounded`.
pub const QUANTITIES: [&str; 7] = [
    "error",
    "overshoot",
    "max_error",
    "rise_time",
    "settling_time",
    "stable",
    "bounded",
];

/// One flight of a Monte Carlo: its metrics, or why it ended early (a divergence).
#[derive(Debug, Clone)]
pub struct Run {
    /// Index of the controller.
    pub controller: usize,
    /// Run index `k` (the realisation).
    pub run: u64,
    /// The metrics, or the failure's message.
    pub outcome: Result<FlightMetrics, String>,
}

impl Run {
    /// The value of quantity `q` ([`QUANTITIES`]) for this flight; `None` when undefined
    /// (a failed flight; a time never reached). A failed flight counts as unstable.
    pub fn quantity(&self, q: usize) -> Option<f64> {
        let m = match &self.outcome {
            Ok(m) => m,
            Err(_) => return (q >= 5).then_some(0.0),
        };
        let yes = |b: bool| Some(if b { 1.0 } else { 0.0 });
        match q {
            0 => Some(m.error),
            1 => Some(m.overshoot),
            2 => Some(m.max_error),
            3 => m.rise_time,
            4 => m.settling_time,
            5 => yes(m.instability.is_none()),
            _ => yes(!matches!(
                m.instability,
                Some(Instability::ErrorBound { .. })
            )),
        }
    }
}

/// The summary of one controller.
#[derive(Debug, Clone)]
pub struct ControllerSummary {
    /// Its name.
    pub name: String,
    /// Flights that failed (diverged).
    pub n_failed: usize,
    /// One [`Stat`] per quantity of [`QUANTITIES`].
    pub stats: Vec<Stat>,
}

/// A paired difference `a - b` of one quantity over the runs where both are defined.
#[derive(Debug, Clone)]
pub struct PairedDifference {
    /// Index of `a`.
    pub a: usize,
    /// Index of `b`.
    pub b: usize,
    /// Index in [`QUANTITIES`].
    pub quantity: usize,
    /// The summary of the differences.
    pub stat: Stat,
}

/// The result of [`montecarlo`].
#[derive(Debug, Clone)]
pub struct MonteCarlo {
    /// The controllers, in the order given.
    pub contenders: Vec<Contender>,
    /// Every flight, controller-major then run.
    pub runs: Vec<Run>,
    /// One summary per controller.
    pub summaries: Vec<ControllerSummary>,
    /// Every ordered pair `a < b` and every quantity.
    pub differences: Vec<PairedDifference>,
}

/// Check a study's controllers and run count; the specs each controller flies.
fn specs_of(
    base: &FlightSpec,
    contenders: &[Contender],
    n_runs: u64,
) -> Result<Vec<FlightSpec>, FlightError> {
    base.validate()?;
    if contenders.is_empty() {
        return Err(ParamError::formatted(
            "controllers",
            "[]".into(),
            Expected::Custom("must name at least one controller".into()),
        )
        .into());
    }
    let flights = (contenders.len() as u128) * (n_runs as u128);
    if !(1..=MAX_RUN).contains(&n_runs) || flights > MAX_FLIGHTS as u128 {
        return Err(ParamError::new(
            "n_runs",
            n_runs,
            Expected::Custom(
                format!(
                    "must be an integer >= 1 with n_runs x {} controllers <= {MAX_FLIGHTS}",
                    contenders.len()
                )
                .into(),
            ),
        )
        .into());
    }
    contenders
        .iter()
        .map(|c| {
            let s = c.apply(base);
            s.validate().map(|_| s).map_err(FlightError::from)
        })
        .collect()
}

/// Runs `runs` (a part of `0..n_runs`) of every controller, controller-major: the unit of work
/// of a distributed Monte Carlo. Each flight depends only on its inputs and `(seed, k)`, so any
/// split of the runs gives the same flights as [`montecarlo`].
pub fn montecarlo_runs(
    base: &FlightSpec,
    contenders: &[Contender],
    runs: std::ops::Range<u64>,
    parallel: bool,
    cancel: &Cancel,
) -> Result<Vec<Run>, FlightError> {
    let specs = specs_of(base, contenders, runs.end.max(1))?;
    let work: Vec<(usize, u64)> = (0..contenders.len())
        .flat_map(|c| runs.clone().map(move |k| (c, k)))
        .collect();
    let one = |&(c, k): &(usize, u64)| -> Result<Run, FlightError> {
        let mut spec = specs[c].clone();
        spec.disturbance.run = k;
        let outcome = match fly_until(&spec, &|| cancel.is_cancelled()) {
            Ok(f) => Ok(f.metrics),
            Err(FlightError::Interrupted { t }) => return Err(FlightError::Interrupted { t }),
            Err(e @ FlightError::Diverged(_)) => Err(e.to_string()),
            Err(e) => return Err(e),
        };
        Ok(Run {
            controller: c,
            run: k,
            outcome,
        })
    };
    let out: Vec<Run> = if parallel {
        work.par_iter().map(one).collect::<Result<_, _>>()?
    } else {
        work.iter().map(one).collect::<Result<_, _>>()?
    };
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(out)
}

/// What the summary needs of one flight: its [`QUANTITIES`] and whether it failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunValues {
    /// [`Run::quantity`] of every quantity.
    pub values: [Option<f64>; QUANTITIES.len()],
    /// The flight stopped early.
    pub failed: bool,
}

impl Run {
    /// The values the summary uses.
    pub fn values(&self) -> RunValues {
        RunValues {
            values: std::array::from_fn(|q| self.quantity(q)),
            failed: self.outcome.is_err(),
        }
    }
}

/// Summaries and paired differences of `runs` (controller-major, `n` runs each) with the
/// bootstrap streams of `seed`: the same for a local and a distributed study. Each statistic
/// has its own stream, so they are computed in parallel (2000 resamples of `n` draws each);
/// `cancel` is looked at before each one (`None` then).
pub fn summarise(
    names: &[String],
    runs: &[RunValues],
    n: usize,
    seed: u64,
    cancel: &Cancel,
) -> Option<(Vec<ControllerSummary>, Vec<PairedDifference>)> {
    // the bootstrap streams: far from the flights' (8k + j), one per statistic
    let boot = |i: u64| SplitMix64::new(seed, u64::MAX - i);
    let of = |c: usize| &runs[c * n..(c + 1) * n];
    let (m, nq) = (names.len(), QUANTITIES.len());
    // every statistic: (stream, controller a, controller b or None, quantity)
    let mut jobs: Vec<(usize, usize, Option<usize>, usize)> = Vec::new();
    for c in 0..m {
        for q in 0..nq {
            jobs.push((c * nq + q, c, None, q));
        }
    }
    for a in 0..m {
        for b in a + 1..m {
            for q in 0..nq {
                jobs.push(((m * nq) + ((a * m + b) * nq + q), a, Some(b), q));
            }
        }
    }
    let stats: Vec<Option<Stat>> = jobs
        .par_iter()
        .map(|&(i, a, b, q)| {
            if cancel.is_cancelled() {
                return None;
            }
            let x: Vec<f64> = match b {
                None => of(a).iter().filter_map(|r| r.values[q]).collect(),
                Some(b) => of(a)
                    .iter()
                    .zip(of(b))
                    .filter_map(|(x, y)| Some(x.values[q]? - y.values[q]?))
                    .collect(),
            };
            Some(Stat::of(&x, &mut boot(i as u64)))
        })
        .collect();
    let stats: Vec<Stat> = stats.into_iter().collect::<Option<_>>()?;
    let summaries = (0..m)
        .map(|c| ControllerSummary {
            name: names[c].clone(),
            n_failed: of(c).iter().filter(|r| r.failed).count(),
            stats: stats[c * nq..(c + 1) * nq].to_vec(),
        })
        .collect();
    let differences = jobs[m * nq..]
        .iter()
        .zip(&stats[m * nq..])
        .map(|(&(_, a, b, q), st)| PairedDifference {
            a,
            b: b.unwrap_or(a),
            quantity: q,
            stat: *st,
        })
        .collect();
    Some((summaries, differences))
}

/// Fly every controller through runs `0..n_runs` of `base.disturbance.seed` (`base`'s
/// disturbance, its `run` replaced by each `k`) and summarise. `cancel` stops the study with
/// [`FlightError::Interrupted`].
pub fn montecarlo(
    base: &FlightSpec,
    contenders: &[Contender],
    n_runs: u64,
    parallel: bool,
    cancel: &Cancel,
) -> Result<MonteCarlo, FlightError> {
    specs_of(base, contenders, n_runs)?;
    let runs = montecarlo_runs(base, contenders, 0..n_runs, parallel, cancel)?;
    let names: Vec<String> = contenders.iter().map(|c| c.name.clone()).collect();
    let values: Vec<RunValues> = runs.iter().map(Run::values).collect();
    let (summaries, differences) = summarise(
        &names,
        &values,
        n_runs as usize,
        base.disturbance.seed,
        cancel,
    )
    .ok_or(FlightError::Interrupted { t: 0.0 })?;
    Ok(MonteCarlo {
        contenders: contenders.to_vec(),
        runs,
        summaries,
        differences,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::wind::Intensity;
    use crate::uav::{defaults, Noise, Wind};
    use nalgebra::Vector3;

    fn windy() -> FlightSpec {
        let mut base = FlightSpec::default();
        base.vehicle.rotor_drag = defaults::ROTORS_ROTOR_DRAG;
        base.course.waypoints = super::super::Waypoints::Paper(3);
        base.disturbance.wind = Wind::of_intensity(Intensity::Light, 1.0, Vector3::x()).unwrap();
        base.disturbance.noise = Noise::CONSUMER.scaled(0.25);
        base.disturbance.seed = 11;
        base
    }

    fn bits(mc: &MonteCarlo) -> Vec<(usize, u64, Option<u64>)> {
        mc.runs
            .iter()
            .map(|r| {
                let e = r.outcome.as_ref().ok().map(|m| m.error.to_bits());
                (r.controller, r.run, e)
            })
            .collect()
    }

    #[test]
    fn runs_are_paired_reproducible_and_independent_of_the_count_and_threads() {
        let base = windy();
        let c = default_contenders();
        let field = [c[1].clone(), c[4].clone()];
        let cancel = Cancel::new();
        let par = montecarlo(&base, &field, 3, true, &cancel).unwrap();
        let ser = montecarlo(&base, &field, 3, false, &cancel).unwrap();
        assert_eq!(bits(&par), bits(&ser));
        let two = montecarlo(&base, &field, 2, true, &cancel).unwrap();
        for r in &two.runs {
            let same = &par.runs[r.controller * 3 + r.run as usize];
            assert_eq!(
                bits(&MonteCarlo {
                    runs: vec![r.clone()],
                    ..two.clone()
                }),
                bits(&MonteCarlo {
                    runs: vec![same.clone()],
                    ..two.clone()
                })
            );
        }
        // the realisations differ from run to run, and from the calm flight
        let e: Vec<f64> = par.runs[..3]
            .iter()
            .map(|r| r.quantity(0).unwrap())
            .collect();
        assert!(e[0] != e[1] && e[1] != e[2], "{e:?}");
        let calm = FlightSpec {
            disturbance: Default::default(),
            ..base.clone()
        };
        let still = montecarlo(&calm, &field[..1], 1, true, &cancel).unwrap();
        assert_ne!(still.runs[0].quantity(0), par.runs[0].quantity(0));
        // summaries: n, mean within the interval; differences for the one pair
        let s = &par.summaries[0].stats[0];
        assert_eq!(s.n, 3);
        assert!(s.ci.0 <= s.mean && s.mean <= s.ci.1);
        assert_eq!(par.differences.len(), QUANTITIES.len());
        // bad counts are named
        let e = montecarlo(&base, &field, 0, true, &cancel).unwrap_err();
        assert!(e.to_string().contains("n_runs"), "{e}");
    }
}
