//! Gain sweeps: how often each claim of Section IV-C holds.
use rayon::prelude::*;

use super::fly::{max_lanes, reproduce_in_lanes};
use super::spec::FlightSpec;
use super::SweepGrid;
use crate::check;
use crate::control::FpidGains;
use crate::error::{Expected, ParamError};
use crate::sim::engine::Cancel;
use crate::sim::error::FlightError;
use crate::sim::metrics::FlightMetrics;

/// Summary of one flight in a sweep (a Python dict of the same keys).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Summary {
    /// Mean squared error \[m^2\].
    pub mse: f64,
    /// The first row of Table II under the flight's metric definitions
    /// ([`crate::sim::metrics::MetricSpec::error`]).
    pub error: f64,
    /// Mean overshoot \[m\].
    pub overshoot: f64,
    /// Mean rise time \[s\]; `None`: some step never rose.
    pub rise_time: Option<f64>,
    /// Mean settling time \[s\]; `None`: some step never settled.
    pub settling_time: Option<f64>,
    /// No [`crate::sim::metrics::Instability`].
    pub stable: bool,
}

impl From<&FlightMetrics> for Summary {
    fn from(m: &FlightMetrics) -> Self {
        Summary {
            mse: m.mse,
            error: m.error,
            overshoot: m.overshoot,
            rise_time: m.rise_time,
            settling_time: m.settling_time,
            stable: m.is_stable(),
        }
    }
}

/// One gain set of a sweep: the three flights' summaries (or the error that stopped one) and
/// which claims hold.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The gain set.
    pub gains: FpidGains,
    /// PS-1..3 summaries, or the error that stopped a flight.
    pub outcome: Result<[Summary; 3], FlightError>,
    /// Which claims of [`super::CLAIMS`] hold.
    pub claims: [bool; 7],
}

/// "Never" counts as longer than any time.
fn time_key(t: Option<f64>) -> f64 {
    t.unwrap_or(f64::INFINITY)
}

/// A claim of Section IV-C about PS-1..3 (the order of [`Claim::ALL`] is that of
/// [`super::CLAIMS`] and of every `[bool; 7]` of claims).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Claim {
    /// PS-1 rises fastest.
    Ps1RisesFastest,
    /// PS-1 has the most overshoot.
    Ps1MostOvershoot,
    /// PS-1 oscillates most (longest or no settling).
    Ps1OscillatesMost,
    /// PS-3 rises slowest.
    Ps3RisesSlowest,
    /// PS-3 has the least overshoot.
    Ps3LeastOvershoot,
    /// PS-2 has the lowest mean squared error (the first row of Table II under the chosen
    /// definition, [`Summary::error`]).
    Ps2LowestError,
    /// PS-2 has the lowest settling time.
    Ps2SettlesFastest,
}

impl Claim {
    /// Every claim, in the paper's order.
    pub const ALL: [Claim; 7] = [
        Claim::Ps1RisesFastest,
        Claim::Ps1MostOvershoot,
        Claim::Ps1OscillatesMost,
        Claim::Ps3RisesSlowest,
        Claim::Ps3LeastOvershoot,
        Claim::Ps2LowestError,
        Claim::Ps2SettlesFastest,
    ];

    /// The claim in words, as exported (`CLAIMS`).
    pub const fn name(self) -> &'static str {
        match self {
            Claim::Ps1RisesFastest => "PS-1 rises fastest",
            Claim::Ps1MostOvershoot => "PS-1 has the most overshoot",
            Claim::Ps1OscillatesMost => "PS-1 oscillates most (longest or no settling)",
            Claim::Ps3RisesSlowest => "PS-3 rises slowest",
            Claim::Ps3LeastOvershoot => "PS-3 has the least overshoot",
            Claim::Ps2LowestError => "PS-2 has the lowest mean squared error",
            Claim::Ps2SettlesFastest => "PS-2 has the lowest settling time",
        }
    }

    /// Whether this claim holds in `claims` (one flag per claim of [`Claim::ALL`]).
    pub fn of(self, claims: &[bool; 7]) -> bool {
        claims[self as usize]
    }

    /// Whether this claim holds for three stable summaries (strict inequalities; "never"
    /// counts as longer than any time).
    fn holds(self, s: &[Summary; 3]) -> bool {
        // the setting that must beat the other two, and the quantity it is ranked by
        // (`true`: the largest wins)
        let (i, key, largest): (usize, fn(&Summary) -> f64, bool) = match self {
            Claim::Ps1RisesFastest => (0, |x| time_key(x.rise_time), false),
            Claim::Ps1MostOvershoot => (0, |x| x.overshoot, true),
            Claim::Ps1OscillatesMost => (0, |x| time_key(x.settling_time), true),
            Claim::Ps3RisesSlowest => (2, |x| time_key(x.rise_time), true),
            Claim::Ps3LeastOvershoot => (2, |x| x.overshoot, false),
            Claim::Ps2LowestError => (1, |x| x.error, false),
            Claim::Ps2SettlesFastest => (1, |x| time_key(x.settling_time), false),
        };
        let v = s.map(|x| key(&x));
        (0..3)
            .filter(|&j| j != i)
            .all(|j| if largest { v[i] > v[j] } else { v[i] < v[j] })
    }
}

/// Which claims of Section IV-C hold for the three summaries, in the order of [`Claim::ALL`]
/// (strict inequalities; the "mean squared error" claim compares the first row under the
/// chosen definition, `error`). None holds when a flight is unstable.
pub fn claims(s: &[Summary; 3]) -> [bool; 7] {
    if !s.iter().all(|x| x.stable) {
        return [false; 7];
    }
    Claim::ALL.map(|c| c.holds(s))
}

/// Most gain sets a sweep accepts: each is three 60 s flights, ~30 ms of work, so the limit is
/// about five minutes on two cores (Ctrl-C stops it sooner). Larger studies belong on a cluster.
pub const MAX_GRID: usize = 20_000;

/// The cartesian product of the given gain values, kp slowest. The size is checked before
/// anything is allocated.
pub fn gain_grid(grid: &SweepGrid<'_>) -> Result<Vec<FpidGains>, ParamError> {
    let sizes = [grid.kp.len(), grid.kd.len(), grid.ka.len(), grid.kb.len()];
    let n = sizes
        .iter()
        .try_fold(1usize, |acc, &k| acc.checked_mul(k))
        .filter(|&n| n <= MAX_GRID);
    let n = match n {
        Some(0) => {
            return Err(ParamError::formatted(
                "gains",
                format!("{sizes:?} values of kp, kd, ka, kb"),
                Expected::NonEmpty,
            ))
        }
        Some(n) => n,
        None => {
            return Err(ParamError::formatted(
                "gains",
                format!("{sizes:?} values of kp, kd, ka, kb"),
                Expected::Custom(format!("the grid must hold at most {MAX_GRID} gain sets").into()),
            ))
        }
    };
    for (name, values) in [
        ("kp", grid.kp),
        ("kd", grid.kd),
        ("ka", grid.ka),
        ("kb", grid.kb),
    ] {
        for &v in values {
            check::non_negative(name, v)?;
        }
    }
    let mut out = Vec::with_capacity(n);
    for &p in grid.kp {
        for &d in grid.kd {
            for &a in grid.ka {
                for &b in grid.kb {
                    out.push(FpidGains::new(p, d, a, b)?);
                }
            }
        }
    }
    Ok(out)
}

fn sweep_one(base: &FlightSpec, gains: FpidGains, cancel: &Cancel) -> SweepRow {
    let spec = FlightSpec {
        gains,
        ..base.clone()
    };
    let interrupted = || cancel.is_cancelled();
    let outcome = if cancel.is_cancelled() {
        Err(FlightError::Interrupted { t: 0.0 })
    } else {
        // the gain sets are the unit of parallel work: the three flights of one fly on one
        // thread, two in lockstep (7.85 s against 8.68 s for the default grid with each alone,
        // both cores, `benches/bench_case_study.py --sweep-repeat 1`)
        reproduce_in_lanes(&spec, max_lanes(), false, &interrupted)
            .map(|v| [0, 1, 2].map(|i| Summary::from(&v[i].flight.metrics)))
    };
    let claims = outcome.as_ref().map_or([false; 7], claims);
    SweepRow {
        gains,
        outcome,
        claims,
    }
}

/// Fly the three settings for every gain set, on every core (`parallel`) or one. Each flight is
/// deterministic and independent, and rayon's `collect` keeps the order, so both give
/// identical rows. Setting `cancel` stops every flight at its next poll; the sweep then
/// returns [`FlightError::Interrupted`] and no rows (nothing half-done).
pub fn sweep(
    base: &FlightSpec,
    grid: &[FpidGains],
    parallel: bool,
    cancel: &Cancel,
) -> Result<Vec<SweepRow>, FlightError> {
    let rows: Vec<SweepRow> = if parallel {
        grid.par_iter()
            .map(|&g| sweep_one(base, g, cancel))
            .collect()
    } else {
        grid.iter().map(|&g| sweep_one(base, g, cancel)).collect()
    };
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(rows)
}

impl SweepRow {
    /// All three flights completed and are stable.
    pub fn is_stable(&self) -> bool {
        matches!(&self.outcome, Ok(s) if s.iter().all(|x| x.stable))
    }
}

/// Fraction of the stable rows ([`SweepRow::is_stable`]; unstable and failed flights are
/// counted apart by the caller and skipped here) where each claim holds, and where all of
/// them hold together.
pub fn claim_fractions(rows: &[SweepRow]) -> ([f64; 7], f64) {
    fractions_of(rows.iter().map(|r| (r.is_stable(), r.claims)))
}

/// [`claim_fractions`] of rows given as `(stable, claims)`, in order (a distributed sweep
/// gathers its rows so).
pub fn fractions_of(rows: impl Iterator<Item = (bool, [bool; 7])>) -> ([f64; 7], f64) {
    let rows: Vec<[bool; 7]> = rows.filter(|r| r.0).map(|r| r.1).collect();
    let n = rows.len().max(1) as f64;
    let mut f = [0.0; 7];
    for r in &rows {
        for (fi, &c) in f.iter_mut().zip(r) {
            *fi += c as u8 as f64 / n;
        }
    }
    let all = rows.iter().filter(|r| r.iter().all(|&c| c)).count() as f64 / n;
    (f, all)
}

/// One gain set of a sweep: the gains, PS-1..3 summaries (absent when a flight failed),
/// `error` (None or the failure) and `claims` (one bool per `CLAIMS`).
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub enum SweepRowReport {
    /// The three flights completed.
    Flown {
        /// Error scale \[1/m\].
        kp: f64,
        /// Derivative scale \[s/m\].
        kd: f64,
        /// Proportional output \[m/s\].
        ka: f64,
        /// Integral output \[m/s^2\].
        kb: f64,
        /// PS-1 summary.
        #[cfg_attr(feature = "python", pyo3(item("PS-1")))]
        ps1: Summary,
        /// PS-2 summary.
        #[cfg_attr(feature = "python", pyo3(item("PS-2")))]
        ps2: Summary,
        /// PS-3 summary.
        #[cfg_attr(feature = "python", pyo3(item("PS-3")))]
        ps3: Summary,
        /// Always `None`.
        error: Option<String>,
        /// Per claim of [`Claim::ALL`], whether it holds.
        claims: Vec<bool>,
    },
    /// A flight stopped with an error.
    Failed {
        /// Error scale \[1/m\].
        kp: f64,
        /// Derivative scale \[s/m\].
        kd: f64,
        /// Proportional output \[m/s\].
        ka: f64,
        /// Integral output \[m/s^2\].
        kb: f64,
        /// The error that stopped it.
        error: String,
        /// All false.
        claims: Vec<bool>,
    },
}

impl From<&crate::sim::study::SweepRow> for SweepRowReport {
    fn from(r: &crate::sim::study::SweepRow) -> Self {
        let FpidGains { kp, kd, ka, kb } = r.gains;
        let claims = r.claims.to_vec();
        match &r.outcome {
            Ok([ps1, ps2, ps3]) => SweepRowReport::Flown {
                kp,
                kd,
                ka,
                kb,
                ps1: *ps1,
                ps2: *ps2,
                ps3: *ps3,
                error: None,
                claims,
            },
            Err(e) => SweepRowReport::Failed {
                kp,
                kd,
                ka,
                kb,
                error: e.to_string(),
                claims,
            },
        }
    }
}
