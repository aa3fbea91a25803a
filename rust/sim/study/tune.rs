//! Tuning a controller's gains on a course, the same way for the DI-IT2-FPID, the type-1 FPID
//! and the PID, so that comparisons are between equally tuned controllers.
//!
//! **Cost** of a flight: `error + w overshoot`, with `error` the first row of the spec's metric
//! definitions (by default of the calibrated preset: the RMS tracking error over all axes, m)
//! and `overshoot` its mean overshoot over the counted steps (m), `w` =
//! [`TuneOptions::overshoot_weight`] (default 1); an unstable or failed flight costs
//! [`super::INFEASIBLE`].
//!
//! **Search**: the gains in a log box ([`FPID_BOX`], [`PID_BOX`]: a decade or more beyond the
//! calibration's box on each side that tuning reached), and `alpha` in `[0.05, 1]` when it is
//! free; Nelder-Mead chains
//! ([`super::nelder_mead`]) in parallel, the first from the given gains, the others from
//! seeded random points, the budget split evenly. Deterministic for `(seed, budget, chains)`
//! whatever the threads.
use rayon::prelude::*;

use super::calibrate::INFEASIBLE;
use super::fly::fly_until;
use super::montecarlo::{Contender, Reader, RecordError, Writer};
use super::optim::{nelder_mead, Minimum};
use super::spec::{AxisKind, FlightSpec};
use crate::check;
use crate::control::FpidGains;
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

/// Budget, seed and cost weight of a tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneOptions {
    /// Flights the search may fly.
    pub budget: usize,
    /// Seed of the chains' random starts and restarts.
    pub seed: u64,
    /// Weight `w` of the mean overshoot in the cost \[1\].
    pub overshoot_weight: f64,
    /// Nelder-Mead chains (run in parallel).
    pub chains: usize,
    /// Run the chains on rayon's threads (same result either way).
    pub parallel: bool,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            budget: 300,
            seed: 0,
            overshoot_weight: 1.0,
            chains: 2,
            parallel: true,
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

/// What a tuning found.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The tuned controller.
    pub contender: Contender,
    /// Its cost.
    pub cost: f64,
    /// Its metrics on the course.
    pub metrics: FlightMetrics,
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
    base: &'a FlightSpec,
    kind: TuneKind,
    lo: Vec<f64>,
    hi: Vec<f64>,
    options: &'a TuneOptions,
    cancel: &'a Cancel,
    name: &'a str,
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
                }
            }
        }
    }

    fn flight(&self, x: &[f64]) -> Option<FlightMetrics> {
        if self.cancel.is_cancelled() {
            return None;
        }
        fly_until(&self.contender(x).apply(self.base), &|| {
            self.cancel.is_cancelled()
        })
        .ok()
        .map(|f| f.metrics)
    }

    fn cost(&self, x: &[f64]) -> f64 {
        self.flight(x).map_or(INFEASIBLE, |m| {
            tuning_cost(&m, self.options.overshoot_weight)
        })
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
    base: &'a FlightSpec,
    kind: TuneKind,
    start: &Contender,
    name: &'a str,
    options: &'a TuneOptions,
    cancel: &'a Cancel,
) -> Result<Setup<'a>, FlightError> {
    options.validate()?;
    base.validate()?;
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
        base,
        kind,
        lo,
        hi,
        options,
        cancel,
        name,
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
/// seeded random point of stream `j`; `(budget - 1) / chains` flights. The unit of work of a
/// distributed tuning: a pure function of its arguments.
pub fn tune_chain(
    base: &FlightSpec,
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    j: usize,
    cancel: &Cancel,
) -> Result<Minimum, FlightError> {
    let Setup { problem, x0 } = setup(base, kind, start, name, options, cancel)?;
    if j >= options.chains {
        return Err(ParamError::new(
            "chain",
            j,
            Expected::IntegerIn(0, options.chains as u64 - 1),
        )
        .into());
    }
    let per_chain = (options.budget - 1) / options.chains;
    // a stream domain of its own: a flight's disturbance draws from streams 8k..8k+3 of the
    // same seed (rust/sim/disturbance.rs)
    let mut rng = SplitMix64::new(options.seed, TUNE_STREAMS + j as u64);
    let x = if j == 0 {
        x0
    } else {
        (0..x0.len())
            .map(|i| problem.lo[i] + rng.uniform() * (problem.hi[i] - problem.lo[i]))
            .collect()
    };
    let mut f = |x: &[f64]| problem.cost(x);
    let m = nelder_mead(
        &mut f,
        &x,
        &problem.lo,
        &problem.hi,
        0.15,
        per_chain,
        &mut rng,
    );
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(m)
}

/// The result of a tuning from its chains (in chain order): the start, then the chains in
/// order, strict improvement only (a fixed reduction); the best flown once more.
pub fn tune_finish(
    base: &FlightSpec,
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    chains: &[Minimum],
    cancel: &Cancel,
) -> Result<Tuned, FlightError> {
    let Setup { problem, x0 } = setup(base, kind, start, name, options, cancel)?;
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
    let flight = fly_until(&contender.apply(base), &|| cancel.is_cancelled())?;
    Ok(Tuned {
        cost: tuning_cost(&flight.metrics, options.overshoot_weight),
        metrics: flight.metrics,
        contender,
        initial_cost,
        evaluations,
    })
}

/// Tune `kind` on `base`'s course (and its disturbance, if any) from `start` (its gains; its
/// alpha when alpha is free). `name` names the result. The chains run in parallel unless
/// `options.parallel` is false ([`tune_chain`], [`tune_finish`]: the same result).
pub fn tune(
    base: &FlightSpec,
    kind: TuneKind,
    start: &Contender,
    name: &str,
    options: &TuneOptions,
    cancel: &Cancel,
) -> Result<Tuned, FlightError> {
    setup(base, kind, start, name, options, cancel)?;
    let chain = |j: usize| tune_chain(base, kind, start, name, options, j, cancel);
    let idx: Vec<usize> = (0..options.chains).collect();
    let found: Vec<Minimum> = if options.parallel {
        idx.par_iter()
            .map(|&j| chain(j))
            .collect::<Result<_, _>>()?
    } else {
        idx.iter().map(|&j| chain(j)).collect::<Result<_, _>>()?
    };
    tune_finish(base, kind, start, name, options, &found, cancel)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
