//! The phases of the search (random points, the chains' starts, the chains, the finish) and
//! the problem they share; each phase is a unit of work of a distributed calibration.
use crate::control::FpidGains;
use crate::error::{Expected, ParamError};
use crate::random::SplitMix64;
use crate::reference::ReferenceKind;
use crate::sim::engine::Cancel;
use crate::sim::error::FlightError;
use crate::sim::metrics::{FlightMetrics, MetricSpec};
use crate::sim::study::fly::{reproduce_until, Flight};
use crate::sim::study::optim::nelder_mead;
use crate::sim::study::spec::FlightSpec;
use crate::sim::study::sweep::{claims, Summary};
use rayon::prelude::*;

use super::objective::{in_category, objective, relative_errors, CATEGORIES, INFEASIBLE};
use super::report::{robustness, Alternative, Calibration, ROBUSTNESS_LEVELS};
use super::space::{CalibrationOptions, CalibrationSpace, ReferenceChoice, Setup};

/// One evaluated point of the search: its objective, reference type, coordinates (the logs of
/// kp, kd, ka, kb and, for a line, its speed) and the index of its best metric definition in
/// [`CalibrationSpace::metrics`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scored {
    /// Objective.
    pub f: f64,
    /// Reference type.
    pub kind: ReferenceChoice,
    /// Coordinates (log scale).
    pub x: Vec<f64>,
    /// Index of the metric definition.
    pub metric: usize,
}

/// The best point of each category of [`CATEGORIES`] that one evaluation, or one chain, found.
pub type Found = [Option<Scored>; 3];

impl Scored {
    /// A point handed back from elsewhere (a worker): its coordinates of its reference type's
    /// dimension and finite, its definition one of `space`'s.
    pub fn check(&self, space: &CalibrationSpace) -> Result<(), ParamError> {
        let dim = space.bounds(self.kind).0.len();
        if self.x.len() != dim || self.x.iter().any(|v| !v.is_finite()) {
            return Err(ParamError::new(
                "point.x",
                &self.x,
                Expected::Custom(format!("must be {dim} finite coordinates").into()),
            ));
        }
        if self.metric >= space.metrics.len() {
            return Err(ParamError::new(
                "point.metric",
                self.metric,
                Expected::IntegerIn(0, space.metrics.len() as u64 - 1),
            ));
        }
        Ok(())
    }
}

/// Fly PS-1..3 with `spec` (the three flights in parallel).
pub(super) fn triple(spec: &FlightSpec, cancel: &Cancel) -> Result<[Flight; 3], FlightError> {
    let flights = reproduce_until(spec, true, &|| cancel.is_cancelled())?;
    let [a, b, c]: [crate::sim::study::fly::PaperFlight; 3] = flights
        .try_into()
        .expect("reproduce flies the three settings");
    Ok([a.flight, b.flight, c.flight])
}

pub(super) fn summaries(flights: &[Flight; 3], m: &MetricSpec) -> [Summary; 3] {
    [0, 1, 2].map(|i| {
        let fm: FlightMetrics = flights[i].metrics_under(m);
        Summary::from(&fm)
    })
}

pub(super) struct Problem<'a> {
    pub(super) base: &'a FlightSpec,
    pub(super) space: &'a CalibrationSpace,
    pub(super) options: &'a CalibrationOptions,
    pub(super) cancel: &'a Cancel,
}

impl Problem<'_> {
    pub(super) fn setup(&self, kind: ReferenceChoice, x: &[f64], metric: usize) -> Setup {
        let g = |i: usize| x[i].exp();
        Setup {
            gains: FpidGains {
                kp: g(0),
                kd: g(1),
                ka: g(2),
                kb: g(3),
            },
            kind: match kind {
                ReferenceChoice::Step => ReferenceKind::Step,
                ReferenceChoice::Line => ReferenceKind::Line { speed: g(4) },
            },
            metric: self.space.metrics[metric].clone(),
        }
    }

    /// Per category of [`CATEGORIES`] (the best overall, and the best under each
    /// constraint), the objective of a point and the definition that gives it.
    fn score(&self, kind: ReferenceChoice, x: &[f64]) -> [Option<(f64, usize)>; 3] {
        if self.cancel.is_cancelled() {
            return [Some((f64::INFINITY, 0)), None, None];
        }
        let spec = self.setup(kind, x, 0).apply(self.base);
        let Ok(flights) = triple(&spec, self.cancel) else {
            return [Some((INFEASIBLE, 0)), None, None];
        };
        let hover = self.base.course.hover_time;
        let mut best: [Option<(f64, usize)>; 3] = [None; 3];
        for (i, m) in self.space.metrics.iter().enumerate() {
            let s = summaries(&flights, &m.spec);
            let f = objective(&s, hover, self.options);
            for (c, b) in best.iter_mut().enumerate() {
                if in_category(c, &s) && b.is_none_or(|(v, _)| f < v) {
                    *b = Some((f, i));
                }
            }
        }
        best
    }

    fn scored(&self, kind: ReferenceChoice, x: &[f64]) -> [Option<Scored>; 3] {
        self.score(kind, x).map(|c| {
            c.map(|(f, metric)| Scored {
                f,
                kind,
                x: x.to_vec(),
                metric,
            })
        })
    }

    fn random_point(&self, k: usize) -> [Option<Scored>; 3] {
        let refs = &self.space.references;
        let kind = refs[k % refs.len()];
        let (lo, hi) = self.space.bounds(kind);
        let mut rng = SplitMix64::new(self.options.seed, k as u64);
        let x: Vec<f64> = lo
            .iter()
            .zip(&hi)
            .map(|(l, h)| l + (h - l) * rng.uniform())
            .collect();
        self.scored(kind, &x)
    }

    /// A Nelder-Mead chain on the overall objective; it also keeps the best point of each
    /// constrained category it passes through.
    fn chain(&self, j: usize, start: &Scored, budget: usize) -> ([Option<Scored>; 3], usize) {
        let (lo, hi) = self.space.bounds(start.kind);
        let mut rng = SplitMix64::new(self.options.seed, (1u64 << 32) + j as u64);
        let mut best: [Option<Scored>; 3] = [Some(start.clone()), None, None];
        let mut f = |x: &[f64]| {
            let found = self.scored(start.kind, x);
            let v = found[0].as_ref().map_or(f64::INFINITY, |s| s.f);
            for (b, s) in best.iter_mut().zip(found) {
                keep_better(b, s);
            }
            v
        };
        let m = nelder_mead(&mut f, &start.x, &lo, &hi, 0.1, budget, &mut rng);
        (best, m.evaluations)
    }
}

/// `b` becomes `s` if `s` is strictly better (so the first of equals stays: the reduction
/// over a fixed order is deterministic).
pub(super) fn keep_better(b: &mut Option<Scored>, s: Option<Scored>) {
    if let Some(s) = s {
        if b.as_ref().is_none_or(|b| s.f < b.f) {
            *b = Some(s);
        }
    }
}

pub(super) fn map_maybe_par<T: Sync, R: Send>(
    items: &[T],
    parallel: bool,
    f: impl Fn(&T) -> R + Sync + Send,
) -> Vec<R> {
    if parallel {
        items.par_iter().map(f).collect()
    } else {
        items.iter().map(f).collect()
    }
}

pub(super) fn validated<'a>(
    base: &'a FlightSpec,
    space: &'a CalibrationSpace,
    options: &'a CalibrationOptions,
    cancel: &'a Cancel,
) -> Result<Problem<'a>, FlightError> {
    base.validate()?;
    space.validate()?;
    options.validate()?;
    Ok(Problem {
        base,
        space,
        options,
        cancel,
    })
}

/// Random points of the first phase: a quarter of the budget.
pub fn random_points(options: &CalibrationOptions) -> usize {
    options.budget / 4
}

/// Phase 1, points `ks` of the [`random_points`] seeded random points (each a pure function
/// of its index): the unit of work of a distributed calibration.
pub fn calibrate_random(
    base: &FlightSpec,
    space: &CalibrationSpace,
    options: &CalibrationOptions,
    ks: std::ops::Range<usize>,
    cancel: &Cancel,
) -> Result<Vec<Found>, FlightError> {
    let problem = validated(base, space, options, cancel)?;
    let ks: Vec<usize> = ks.collect();
    let random = map_maybe_par(&ks, options.parallel, |&k| problem.random_point(k));
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(random)
}

/// The chains' starts from all the random points (in index order): the best random points of
/// each reference type (ties: lower index).
pub fn calibrate_starts(
    space: &CalibrationSpace,
    options: &CalibrationOptions,
    random: &[Found],
) -> Result<Vec<Scored>, ParamError> {
    let mut starts: Vec<Scored> = Vec::with_capacity(options.chains);
    let refs = &space.references;
    let overall: Vec<&Scored> = random.iter().filter_map(|r| r[0].as_ref()).collect();
    if overall.is_empty() {
        return Err(ParamError::formatted(
            "random",
            format!("{} points", random.len()),
            Expected::Custom("must hold at least one scored point".into()),
        ));
    }
    for j in 0..options.chains {
        let kind = refs[j % refs.len()];
        let taken = starts.iter().filter(|s| s.kind == kind).count();
        let mut of_kind: Vec<&Scored> =
            overall.iter().copied().filter(|s| s.kind == kind).collect();
        of_kind.sort_by(|a, b| a.f.total_cmp(&b.f));
        let start = of_kind
            .get(taken)
            .or(of_kind.first())
            .map(|s| (*s).clone())
            .unwrap_or_else(|| overall[j % overall.len()].clone());
        starts.push(start);
    }
    Ok(starts)
}

/// Phase 2, chain `j` from `start` with its share of the budget: what it found and the
/// flights it took; a unit of work of a distributed calibration.
pub fn calibrate_chain(
    base: &FlightSpec,
    space: &CalibrationSpace,
    options: &CalibrationOptions,
    j: usize,
    start: &Scored,
    cancel: &Cancel,
) -> Result<(Found, usize), FlightError> {
    let problem = validated(base, space, options, cancel)?;
    let per_chain = (options.budget - random_points(options)) / options.chains;
    let out = problem.chain(j, start, per_chain);
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(out)
}

/// Phase 3 from the random points and the chains (both in index order): the best setups,
/// their Table II and the robustness report.
pub fn calibrate_finish(
    base: &FlightSpec,
    space: &CalibrationSpace,
    options: &CalibrationOptions,
    random: &[Found],
    chains: &[(Found, usize)],
    cancel: &Cancel,
) -> Result<Calibration, FlightError> {
    let problem = validated(base, space, options, cancel)?;
    if random.len() != random_points(options) || chains.len() != options.chains {
        return Err(ParamError::formatted(
            "phases",
            format!("{} random points and {} chains", random.len(), chains.len()),
            Expected::Custom(
                format!(
                    "must be all {} random points and all {} chains",
                    random_points(options),
                    options.chains
                )
                .into(),
            ),
        )
        .into());
    }
    let evaluations = random.len() + chains.iter().map(|c| c.1).sum::<usize>();
    // chains first, then the random points, each in index order: a fixed order
    let mut best: Found = [None, None, None];
    for found in chains.iter().map(|c| &c.0).chain(random.iter()) {
        for (b, s) in best.iter_mut().zip(found) {
            keep_better(b, s.clone());
        }
    }
    let [best, constrained @ ..] = best;
    let best = best.ok_or_else(|| {
        ParamError::formatted(
            "phases",
            "no scored point".into(),
            Expected::Custom("must hold at least one scored point".into()),
        )
    })?;
    let report = |s: &Scored| -> Result<Alternative, FlightError> {
        let setup = problem.setup(s.kind, &s.x, s.metric);
        let flights = triple(&setup.apply(base), cancel)?;
        let table = summaries(&flights, &setup.metric.spec);
        Ok(Alternative {
            objective: objective(&table, base.course.hover_time, options),
            relative_error: relative_errors(&table),
            claims: claims(&table),
            table,
            setup,
        })
    };
    let alternatives = CATEGORIES[1..]
        .iter()
        .zip(&constrained)
        .map(|(&label, s)| Ok((label, s.as_ref().map(report).transpose()?)))
        .collect::<Result<Vec<_>, FlightError>>()?;
    let Alternative {
        setup,
        table,
        objective: f,
        relative_error,
        claims: held,
    } = report(&best)?;
    let robustness = ROBUSTNESS_LEVELS
        .iter()
        .enumerate()
        .map(|(l, &level)| robustness(&problem, &setup, level, l, options))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Calibration {
        objective: f,
        relative_error,
        claims: held,
        table,
        setup,
        evaluations,
        robustness,
        alternatives,
    })
}

/// Search for the setup closest to Table II (see the module documentation), then report its
/// robustness. `base` gives everything that is not searched (waypoints, hover time, vehicle,
/// rates); `cancel` stops the search with [`FlightError::Interrupted`]. The phases
/// ([`calibrate_random`], [`calibrate_starts`], [`calibrate_chain`], [`calibrate_finish`])
/// run here in turn, each in parallel unless `options.parallel` is false.
pub fn calibrate(
    base: &FlightSpec,
    space: &CalibrationSpace,
    options: &CalibrationOptions,
    cancel: &Cancel,
) -> Result<Calibration, FlightError> {
    validated(base, space, options, cancel)?;
    let random = calibrate_random(base, space, options, 0..random_points(options), cancel)?;
    let starts = calibrate_starts(space, options, &random)?;
    let idx: Vec<usize> = (0..options.chains).collect();
    let chains = map_maybe_par(&idx, options.parallel, |&j| {
        calibrate_chain(base, space, options, j, &starts[j], cancel)
    })
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;
    calibrate_finish(base, space, options, &random, &chains, cancel)
}

/// A point of the search: objective `f`, reference `kind`, coordinates `x`, `metric` index.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct ScoredReport {
    /// Objective.
    pub f: f64,
    /// `"step"` or `"line"`.
    pub kind: &'static str,
    /// Coordinates (log scale).
    pub x: Vec<f64>,
    /// The metric definition: its name, or its index in the searched list.
    pub metric: usize,
}

impl From<&crate::sim::study::Scored> for ScoredReport {
    fn from(s: &crate::sim::study::Scored) -> Self {
        ScoredReport {
            f: s.f,
            kind: s.kind.name(),
            x: s.x.clone(),
            metric: s.metric,
        }
    }
}
