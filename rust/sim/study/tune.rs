//! Tuning a controller's gains on a course, the same way for the DI-IT2-FPID, the type-1 FPID
//! and the PID, so that comparisons are between equally tuned controllers.
//!
//! **Cost** of a flight: `error + w overshoot`, with `error` the first row of the spec's metric
//! definitions (by default of the calibrated preset: the RMS tracking error over all axes, m)
//! and `overshoot` its mean overshoot over the counted steps (m), `w` =
//! [`TuneOptions::overshoot_weight`] (default 1); an unstable or failed flight costs
//! [`super::INFEASIBLE`].
//!
//! **Robust cost**: over several flights of the same controller (the realisations of a
//! disturbance distribution, [`tune_over`]), the mean of their costs or its CVaR
//! ([`Risk`]); with [`TuneOptions::failure_cost`] a flight that ends early costs that value
//! and the metrics' instability flag is not used (under turbulence its growth test measures
//! the wind, not the controller).
//!
//! **Search**: the gains in a log box ([`FPID_BOX`], [`PID_BOX`]: a decade or more beyond the
//! calibration's box on each side that tuning reached), and `alpha` in `[0.05, 1]` when it is
//! free; chains of Nelder-Mead ([`super::nelder_mead`]) or IPOP-CMA-ES ([`super::cmaes`])
//! ([`Optimiser`]), the first from the given gains, the others from seeded random points, the
//! budget split evenly. Deterministic for `(seed, budget, chains)` whatever the threads.
use rayon::prelude::*;

use super::calibrate::INFEASIBLE;
use super::cmaes::cmaes;
use super::fly::fly_until;
use super::fly::MetricsReport;
use super::montecarlo::{Contender, ControllerSetting, Reader, RecordError, Writer};
use super::optim::{nelder_mead, Minimum};
use super::spec::{AxisKind, FlightSpec};
use crate::check;
use crate::control::{FpidGains, SystemMap};
use crate::error::{Expected, ParamError};
use crate::fuzzy::Fou;
use crate::random::SplitMix64;
use crate::sim::error::FlightError;
use crate::sim::metrics::FlightMetrics;
use crate::sim::Cancel;

/// Which law to tune.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TuneKind {
    /// The fuzzy PID at `alpha1 = alpha2 = alpha` (1: type-1), or with alpha searched too
    /// (`None`).
    Fuzzy {
        /// The FOU parameter, or `None` for free.
        alpha: Option<f64>,
    },
    /// The PID.
    Pid,
}

impl TuneKind {
    /// The law of `start` tuned: its PID gains, or its fuzzy gains at its alpha (searched too
    /// when `free_alpha`).
    pub fn of(start: &Contender, free_alpha: bool) -> TuneKind {
        match start.axis {
            AxisKind::Pid { .. } => TuneKind::Pid,
            AxisKind::Fuzzy if free_alpha => TuneKind::Fuzzy { alpha: None },
            AxisKind::Fuzzy => TuneKind::Fuzzy {
                alpha: Some(start.fou.alpha1()),
            },
        }
    }
}

/// The search of a tuning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Optimiser {
    /// Nelder-Mead with restarts ([`super::nelder_mead`]).
    #[default]
    NelderMead,
    /// IPOP-CMA-ES ([`super::cmaes`]); a generation's points are flown in parallel.
    Cmaes,
}

impl Optimiser {
    /// The names, in the order of the variants.
    pub const NAMES: &'static [&'static str] = &["nelder-mead", "cmaes"];
}

impl std::str::FromStr for Optimiser {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "nelder-mead" => Ok(Optimiser::NelderMead),
            "cmaes" => Ok(Optimiser::Cmaes),
            _ => Err(crate::error::UnknownName::one_of(s, Self::NAMES)),
        }
    }
}

/// How the costs of a controller's flights over several realisations make one cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Risk {
    /// Their mean (the expected cost).
    #[default]
    Mean,
    /// The conditional value at risk: the mean of the worst `ceil(tail n)` of the `n` costs
    /// (`tail` 0.1: CVaR-90).
    Cvar {
        /// The fraction of the worst costs averaged, in `(0, 1]`.
        tail: f64,
    },
}

impl Risk {
    /// The names of the risks a study is tuned by: the mean, CVaR-90.
    pub const NAMES: [&'static str; 2] = ["mean", "cvar90"];

    /// The one cost of `costs` (not empty).
    pub fn of(self, costs: &[f64]) -> f64 {
        match self {
            Risk::Mean => costs.iter().sum::<f64>() / costs.len() as f64,
            Risk::Cvar { tail } => {
                let k = ((tail * costs.len() as f64).ceil() as usize).clamp(1, costs.len());
                let mut sorted = costs.to_vec();
                sorted.sort_by(|a, b| b.total_cmp(a));
                sorted[..k].iter().sum::<f64>() / k as f64
            }
        }
    }
}

impl std::str::FromStr for Risk {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "mean" => Ok(Risk::Mean),
            "cvar90" => Ok(Risk::Cvar { tail: 0.1 }),
            _ => Err(crate::error::UnknownName::one_of(s, &Self::NAMES)),
        }
    }
}

/// Budget, seed, search and cost of a tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneOptions {
    /// Evaluations the search may spend (an evaluation flies every realisation once: flights
    /// for one course).
    pub budget: usize,
    /// Seed of the chains' random starts and restarts.
    pub seed: u64,
    /// Weight `w` of the mean overshoot in the cost \[1\].
    pub overshoot_weight: f64,
    /// Chains (run in parallel).
    pub chains: usize,
    /// Run the chains (and a generation's flights) on rayon's threads (same result either
    /// way).
    pub parallel: bool,
    /// The search.
    pub optimiser: Optimiser,
    /// How the costs of several realisations make one.
    pub risk: Risk,
    /// `None`: an unstable or failed flight costs [`super::INFEASIBLE`]. `Some(c)`: a flight
    /// that ends early (diverged, hit the ground) costs `c` \[m\] and the instability flag
    /// is not used.
    pub failure_cost: Option<f64>,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            // four Nelder-Mead chains of 300 flights: the PS-2 tuning of the calm course ends
            // within 1 % of its best cost from every seed (docs/robustness.md); two of 150
            // did so from two of five
            budget: 1200,
            seed: 0,
            overshoot_weight: 1.0,
            chains: 4,
            parallel: true,
            optimiser: Optimiser::NelderMead,
            risk: Risk::Mean,
            failure_cost: None,
        }
    }
}

/// Largest budget of one tuning.
pub const MAX_TUNE_BUDGET: usize = 1_000_000;

impl TuneOptions {
    /// `chains >= 1`, `budget >= 10 chains` and at most [`MAX_TUNE_BUDGET`], weight finite
    /// and `>= 0`.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(1..=64).contains(&self.chains) {
            return Err(ParamError::new(
                "chains",
                self.chains,
                Expected::IntegerIn(1, 64),
            ));
        }
        let least = 10 * self.chains;
        if self.budget < least || self.budget > MAX_TUNE_BUDGET {
            return Err(ParamError::new(
                "budget",
                self.budget,
                Expected::IntegerIn(least as u64, MAX_TUNE_BUDGET as u64),
            ));
        }
        check::non_negative("overshoot_weight", self.overshoot_weight)?;
        if let Risk::Cvar { tail } = self.risk {
            if !(tail > 0.0 && tail <= 1.0) {
                return Err(ParamError::new(
                    "cvar_tail",
                    tail,
                    Expected::Custom("must be in (0, 1]".into()),
                ));
            }
        }
        if let Some(c) = self.failure_cost {
            check::positive("failure_cost", c)?;
        }
        Ok(())
    }
}

/// The cost of a flight's metrics (module documentation).
pub fn tuning_cost(m: &FlightMetrics, overshoot_weight: f64) -> f64 {
    if m.instability.is_some() {
        return INFEASIBLE;
    }
    let c = m.error + overshoot_weight * m.overshoot;
    if c.is_finite() {
        c.min(INFEASIBLE)
    } else {
        INFEASIBLE
    }
}

/// The cost of one flight (module documentation): `None` is a flight that ended early.
pub fn flight_cost(outcome: Option<&FlightMetrics>, options: &TuneOptions) -> f64 {
    match (outcome, options.failure_cost) {
        (Some(m), None) => tuning_cost(m, options.overshoot_weight),
        (None, None) => INFEASIBLE,
        (Some(m), Some(failed)) => {
            let c = m.error + options.overshoot_weight * m.overshoot;
            if c.is_finite() {
                c
            } else {
                failed
            }
        }
        (None, Some(failed)) => failed,
    }
}

/// The result of a tuning as `tune` reports it: the controller found, its cost and the
/// options it was found with.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct TuneReport {
    /// The tuned controller.
    pub controller: ControllerSetting,
    /// Its cost.
    pub cost: f64,
    /// The cost of the starting controller.
    pub initial_cost: f64,
    /// Flights flown.
    pub evaluations: usize,
    /// Whether the FOU was searched too.
    pub free_alpha: bool,
    /// The budget.
    pub budget: usize,
    /// The seed.
    pub seed: u64,
    /// The weight of the overshoot in the cost.
    pub overshoot_weight: f64,
    /// Its metrics on the course; empty (`None`) when its flight ended early, which only a
    /// tuning with a failure cost returns (a plain one fails instead).
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::dict_or_empty))]
    pub metrics: Option<MetricsReport>,
}

impl TuneReport {
    /// The report of `t`, tuned on `spec`'s course with `options` (`free_alpha`: the FOU
    /// searched too).
    pub fn new(
        spec: &FlightSpec,
        free_alpha: bool,
        options: &TuneOptions,
        t: Tuned,
    ) -> Result<Self, ParamError> {
        let flight_time = spec.course.reference()?.duration();
        Ok(TuneReport {
            controller: t.contender.setting(),
            cost: t.cost,
            initial_cost: t.initial_cost,
            evaluations: t.evaluations,
            free_alpha,
            budget: options.budget,
            seed: options.seed,
            overshoot_weight: options.overshoot_weight,
            metrics: t.metrics.map(|m| MetricsReport::new(&m, flight_time)),
        })
    }
}

/// What a tuning found.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The tuned controller.
    pub contender: Contender,
    /// Its cost (of its flights over the realisations, by the options' [`Risk`]).
    pub cost: f64,
    /// The cost of each realisation's flight, in order.
    pub costs: Vec<f64>,
    /// Its metrics on the course (the first realisation's flight; `None` when it ended early).
    pub metrics: Option<FlightMetrics>,
    /// The best point's coordinates on a bound of the search box, by name (`"kp"`, ...,
    /// `"alpha"`).
    pub on_bound: Vec<&'static str>,
    /// The cost of the starting gains.
    pub initial_cost: f64,
    /// Flights flown.
    pub evaluations: usize,
}

impl Minimum {
    /// A chain's result as bytes, the record a worker sends back (the encoding of
    /// [`super::Run::to_bytes`]: the point's length and coordinates, the value, the
    /// evaluations).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new();
        w.u64(self.x.len() as u64);
        for &v in &self.x {
            w.f64(v);
        }
        w.f64(self.f);
        w.u64(self.evaluations as u64);
        w.finish()
    }

    /// The result of [`Minimum::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Minimum, RecordError> {
        let mut r = Reader::new(bytes)?;
        let n = r.count(8)?;
        let x = (0..n).map(|_| r.f64()).collect::<Result<_, _>>()?;
        let f = r.f64()?;
        let evaluations = r.u64()? as usize;
        r.end()?;
        Ok(Minimum { x, f, evaluations })
    }
}

/// The fuzzy PID's box: `kp` \[1/m\], `kd` \[s/m\], `ka` \[m/s\], `kb` \[m/s^2\], lower then
/// upper bounds.
pub const FPID_BOX: ([f64; 4], [f64; 4]) = ([1e-3, 1e-4, 0.1, 1e-4], [20.0, 5.0, 200.0, 10.0]);
/// The PID's box: `kp` \[1/s\], `ki` \[1/s^2\], `kd` \[1\].
pub const PID_BOX: ([f64; 3], [f64; 3]) = ([0.05, 1e-4, 1e-4], [20.0, 10.0, 10.0]);
const ALPHA_BOX: (f64, f64) = (0.05, 1.0);

struct Problem<'a> {
    /// The realisations every point is flown through (one: a plain tuning).
    scenarios: &'a [FlightSpec],
    kind: TuneKind,
    lo: Vec<f64>,
    hi: Vec<f64>,
    options: &'a TuneOptions,
    cancel: &'a Cancel,
    name: &'a str,
    /// The start's system, flown at every point (fuzzy kinds).
    system: Option<SystemMap>,
}

impl Problem<'_> {
    /// The controller at search point `x` (log10 gains, then alpha).
    fn contender(&self, x: &[f64]) -> Contender {
        let g = |i: usize| 10f64.powf(x[i]);
        match self.kind {
            TuneKind::Pid => Contender::pid(self.name, g(0), g(1), g(2)),
            TuneKind::Fuzzy { alpha } => {
                let a = alpha.unwrap_or_else(|| x[4]);
                Contender {
                    name: self.name.to_string(),
                    axis: AxisKind::Fuzzy,
                    fou: Fou::new_unchecked(a, a),
                    gains: FpidGains {
                        kp: g(0),
                        kd: g(1),
                        ka: g(2),
                        kb: g(3),
                    },
                    system: self.system.clone(),
                }
            }
        }
    }

    /// The flight of `contender` through realisation `i`: its metrics, or `None` if it ended
    /// early (or the tuning was cancelled: the cost is then never used).
    fn flight(&self, contender: &Contender, i: usize) -> Option<FlightMetrics> {
        if self.cancel.is_cancelled() {
            return None;
        }
        fly_until(&contender.apply(&self.scenarios[i]), &|| {
            self.cancel.is_cancelled()
        })
        .ok()
        .map(|f| f.metrics)
    }

    /// The cost of each realisation's flight at `x`.
    fn costs(&self, x: &[f64]) -> Vec<f64> {
        let c = self.contender(x);
        let one = |i: usize| flight_cost(self.flight(&c, i).as_ref(), self.options);
        if self.options.parallel && self.scenarios.len() > 1 {
            (0..self.scenarios.len()).into_par_iter().map(one).collect()
        } else {
            (0..self.scenarios.len()).map(one).collect()
        }
    }

    fn cost(&self, x: &[f64]) -> f64 {
        self.options.risk.of(&self.costs(x))
    }

    /// The costs of a generation's points, every (point, realisation) flight in parallel.
    fn batch(&self, xs: &[Vec<f64>]) -> Vec<f64> {
        if !self.options.parallel {
            return xs.iter().map(|x| self.cost(x)).collect();
        }
        let n = self.scenarios.len();
        let contenders: Vec<Contender> = xs.iter().map(|x| self.contender(x)).collect();
        let flat: Vec<f64> = (0..xs.len() * n)
            .into_par_iter()
            .map(|k| {
                let m = self.flight(&contenders[k / n], k % n);
                flight_cost(m.as_ref(), self.options)
            })
            .collect();
        flat.chunks(n).map(|c| self.options.risk.of(c)).collect()
    }

    /// The names of `x`'s coordinates on a bound of the box.
    fn on_bound(&self, x: &[f64]) -> Vec<&'static str> {
        let names: &[&'static str] = match self.kind {
            TuneKind::Pid => &["kp", "ki", "kd"],
            TuneKind::Fuzzy { .. } => &["kp", "kd", "ka", "kb", "alpha"],
        };
        // within 1e-6 of the side: a point the search projected onto the bound
        (0..x.len())
            .filter(|&i| {
                let tol = 1e-6 * (self.hi[i] - self.lo[i]);
                x[i] <= self.lo[i] + tol || x[i] >= self.hi[i] - tol
            })
            .map(|i| names[i])
            .collect()
    }
}

/// First stream of the chains (streams `TUNE_STREAMS + j`), far from the flights' `8k + i`.
const TUNE_STREAMS: u64 = 3 << 62;

/// A tuning's search problem and its start, built once for the chains and the result.
struct Setup<'a> {
    problem: Problem<'a>,
    x0: Vec<f64>,
}

fn setup<'a>(
    scenarios: &'a [FlightSpec],
    kind: TuneKind,
    start: &Contender,
    name: &'a str,
    options: &'a TuneOptions,
    cancel: &'a Cancel,
) -> Result<Setup<'a>, FlightError> {
    options.validate()?;
    if scenarios.is_empty() {
        return Err(ParamError::new(
            "scenarios",
            0,
            Expected::Custom("must hold at least one flight".into()),
        )
        .into());
    }
    for s in scenarios {
        s.validate()?;
    }
    if let (TuneKind::Fuzzy { alpha: None }, Some(_)) = (kind, &start.system) {
        return Err(ParamError::formatted(
            "free_alpha",
            "True".into(),
            Expected::Custom(
                "has no meaning for a controller with a system (its sets carry their own FOU)"
                    .into(),
            ),
        )
        .into());
    }
    if let TuneKind::Fuzzy { alpha: Some(a) } = kind {
        Fou::new(a, a)
            .map_err(|e| ParamError::new("alpha", a, Expected::Custom(e.to_string().into())))?;
    }
    let log = |b: &[f64]| -> Vec<f64> { b.iter().map(|v| v.log10()).collect() };
    let (mut lo, mut hi) = match kind {
        TuneKind::Pid => (log(&PID_BOX.0), log(&PID_BOX.1)),
        TuneKind::Fuzzy { .. } => (log(&FPID_BOX.0), log(&FPID_BOX.1)),
    };
    if let TuneKind::Fuzzy { alpha: None } = kind {
        lo.push(ALPHA_BOX.0);
        hi.push(ALPHA_BOX.1);
    }
    let problem = Problem {
        scenarios,
        kind,
        lo,
        hi,
        options,
        cancel,
        name,
        system: start.system.clone(),
    };
    let mut x0: Vec<f64> = match (kind, start.axis) {
        (TuneKind::Pid, AxisKind::Pid { kp, ki, kd }) => vec![kp, ki, kd],
        (TuneKind::Pid, AxisKind::Fuzzy) => {
            let (kp, ki, kd) = super::DEFAULT_PID_GAINS;
            vec![kp, ki, kd]
        }
        (TuneKind::Fuzzy { .. }, _) => {
            let g = start.gains;
            vec![g.kp, g.kd, g.ka, g.kb]
        }
    };
    for (i, v) in x0.iter_mut().enumerate() {
        // a zero gain is the box's floor
        *v = v.max(10f64.powf(problem.lo[i])).log10();
    }
    if let TuneKind::Fuzzy { alpha: None } = kind {
        x0.push(start.alpha().clamp(ALPHA_BOX.0, ALPHA_BOX.1));
    }
    Ok(Setup { problem, x0 })
}

/// Chain `j` of a tuning (of `options.chains`): from the start for `j = 0`, else from the
/// seeded random point of stream `j`; `(budget - 1) / chains` evaluations, each flying every
/// realisation of `scenarios` once. The unit of work of a distributed tuning: a pure function
/// of its arguments.
pub fn tune_chain(
    scenarios: &[FlightSpec],
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    j: usize,
    cancel: &Cancel,
) -> Result<Minimum, FlightError> {
    let Setup { problem, x0 } = setup(scenarios, kind, start, name, options, cancel)?;
    if j >= options.chains {
        return Err(ParamError::new(
            "chain",
            j,
            Expected::IntegerIn(0, options.chains as u64 - 1),
        )
        .into());
    }
    let per_chain = (options.budget - 1) / options.chains;
    // a stream domain of its own: a flight's disturbance draws from streams 8k..8k+7 of the
    // same seed (rust/sim/disturbance.rs)
    let mut rng = SplitMix64::new(options.seed, TUNE_STREAMS + j as u64);
    let x = if j == 0 {
        x0
    } else {
        (0..x0.len())
            .map(|i| problem.lo[i] + rng.uniform() * (problem.hi[i] - problem.lo[i]))
            .collect()
    };
    let m = match options.optimiser {
        Optimiser::NelderMead => {
            let mut f = |x: &[f64]| problem.cost(x);
            nelder_mead(
                &mut f,
                &x,
                &problem.lo,
                &problem.hi,
                0.15,
                per_chain,
                &mut rng,
            )
        }
        Optimiser::Cmaes => {
            let mut f = |xs: &[Vec<f64>]| problem.batch(xs);
            cmaes(&mut f, &x, &problem.lo, &problem.hi, per_chain, &mut rng).minimum
        }
    };
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(m)
}

/// The result of a tuning from its chains (in chain order): the start, then the chains in
/// order, strict improvement only (a fixed reduction); the best flown once more through
/// every realisation.
pub fn tune_finish(
    scenarios: &[FlightSpec],
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    chains: &[Minimum],
    cancel: &Cancel,
) -> Result<Tuned, FlightError> {
    let Setup { problem, x0 } = setup(scenarios, kind, start, name, options, cancel)?;
    if chains.len() != options.chains {
        return Err(ParamError::new(
            "chains",
            chains.len(),
            Expected::Custom(
                format!("must be the results of all {} chains", options.chains).into(),
            ),
        )
        .into());
    }
    if let Some(m) = chains
        .iter()
        .find(|m| m.x.len() != x0.len() || m.x.iter().any(|v| !v.is_finite()))
    {
        return Err(ParamError::new(
            "chains[].x",
            &m.x,
            Expected::Custom(format!("must be {} finite coordinates", x0.len()).into()),
        )
        .into());
    }
    let initial_cost = problem.cost(&x0);
    // the counts may come from another process: summed without overflow
    let evaluations = chains
        .iter()
        .try_fold(1usize, |sum, m| sum.checked_add(m.evaluations))
        .ok_or_else(|| {
            let counts: Vec<usize> = chains.iter().map(|m| m.evaluations).collect();
            ParamError::new(
                "chains[].evaluations",
                format!("{counts:?}"),
                Expected::Custom("must add up to a count of flights".into()),
            )
        })?;
    let mut best = (x0.clone(), initial_cost);
    for m in chains {
        if m.f < best.1 {
            best = (m.x.clone(), m.f);
        }
    }
    let contender = problem.contender(&best.0);
    let costs = problem.costs(&best.0);
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    let metrics = match fly_until(&contender.apply(&scenarios[0]), &|| cancel.is_cancelled()) {
        Ok(f) => Some(f.metrics),
        Err(FlightError::Interrupted { t }) => return Err(FlightError::Interrupted { t }),
        // a plain tuning's failed best is its own error, as before
        Err(e) if options.failure_cost.is_none() => return Err(e),
        Err(_) => None,
    };
    Ok(Tuned {
        cost: options.risk.of(&costs),
        costs,
        metrics,
        on_bound: problem.on_bound(&best.0),
        contender,
        initial_cost,
        evaluations,
    })
}

/// Tune `kind` through the flights `scenarios` (one: its course and its disturbance, if any;
/// several: the realisations of a disturbance distribution, every evaluation flying each
/// once, common random numbers) from `start` (its gains; its alpha when alpha is free).
/// `name` names the result. The chains run in parallel unless `options.parallel` is false
/// ([`tune_chain`], [`tune_finish`]: the same result).
pub fn tune_over(
    scenarios: &[FlightSpec],
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    cancel: &Cancel,
) -> Result<Tuned, FlightError> {
    setup(scenarios, kind, start, name, options, cancel)?;
    let chain = |j: usize| tune_chain(scenarios, kind, start, name, options, j, cancel);
    let idx: Vec<usize> = (0..options.chains).collect();
    let found: Vec<Minimum> = if options.parallel {
        idx.par_iter()
            .map(|&j| chain(j))
            .collect::<Result<_, _>>()?
    } else {
        idx.iter().map(|&j| chain(j)).collect::<Result<_, _>>()?
    };
    tune_finish(scenarios, kind, start, name, options, &found, cancel)
}

/// Tune `kind` on `base`'s course (and its disturbance, if any): [`tune_over`] of one flight.
pub fn tune(
    base: &FlightSpec,
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    cancel: &Cancel,
) -> Result<Tuned, FlightError> {
    tune_over(
        std::slice::from_ref(base),
        kind,
        start,
        name,
        options,
        cancel,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_tuned_is_the_start_controllers() {
        let base = FlightSpec::default();
        let ps2 = Contender::named("PS-2", &base).unwrap();
        assert_eq!(
            TuneKind::of(&ps2, false),
            TuneKind::Fuzzy { alpha: Some(0.5) }
        );
        assert_eq!(TuneKind::of(&ps2, true), TuneKind::Fuzzy { alpha: None });
        let pid = Contender::named("PID", &base).unwrap();
        assert_eq!(TuneKind::of(&pid, true), TuneKind::Pid);
    }

    #[test]
    fn a_chain_result_survives_bytes_bit_for_bit() {
        let m = Minimum {
            x: vec![0.1, -2.5e-300, f64::MAX],
            f: 1.0 / 3.0,
            evaluations: 149,
        };
        let bytes = m.to_bytes();
        assert_eq!(Minimum::from_bytes(&bytes), Ok(m));
        assert!(matches!(
            Minimum::from_bytes(&bytes[..bytes.len() - 1]),
            Err(RecordError::Truncated { .. })
        ));
    }

    #[test]
    fn cvar_is_the_mean_of_the_worst_tail() {
        let c = [1.0, 5.0, 2.0, 4.0, 3.0];
        assert_eq!(Risk::Mean.of(&c), 3.0);
        // ceil(0.1 * 5) = 1: the worst one; ceil(0.4 * 5) = 2: the worst two
        assert_eq!(Risk::Cvar { tail: 0.1 }.of(&c), 5.0);
        assert_eq!(Risk::Cvar { tail: 0.4 }.of(&c), 4.5);
        assert_eq!(Risk::Cvar { tail: 1.0 }.of(&c), 3.0);
        let bad = TuneOptions {
            risk: Risk::Cvar { tail: 0.0 },
            ..TuneOptions::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("cvar_tail"));
        assert_eq!("cmaes".parse(), Ok(Optimiser::Cmaes));
        assert!("bfgs".parse::<Optimiser>().is_err());
    }

    #[test]
    fn a_robust_cmaes_tuning_improves_and_is_the_same_serial_and_parallel() {
        use super::super::{realisations, study_base, Class, Waypoints};
        let mut base = study_base();
        base.course.waypoints = Waypoints::Paper(2);
        let (scenarios, _) = realisations(&base, 1, 0).unwrap();
        let (kind, start) = Class::Pid.start();
        let o = TuneOptions {
            budget: 24,
            chains: 1,
            optimiser: Optimiser::Cmaes,
            failure_cost: Some(10.0),
            ..TuneOptions::default()
        };
        let cancel = Cancel::new();
        let par = tune_over(&scenarios, kind, &start, "PID", &o, &cancel).unwrap();
        let ser = tune_over(
            &scenarios,
            kind,
            &start,
            "PID",
            &TuneOptions {
                parallel: false,
                ..o
            },
            &cancel,
        )
        .unwrap();
        assert_eq!(par.cost.to_bits(), ser.cost.to_bits());
        assert_eq!(par.contender, ser.contender);
        assert_eq!(par.costs.len(), 4);
        assert!(
            par.cost < par.initial_cost,
            "{} {}",
            par.cost,
            par.initial_cost
        );
        assert_eq!(par.cost, Risk::Mean.of(&par.costs));
        assert_eq!(par.evaluations, 24);
    }
}
