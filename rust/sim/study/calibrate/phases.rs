//! The phases of the search (random points, the chains' starts, the chains, the finish) and
//! the problem they share; each phase is a unit of work of a distributed calibration.
use crate::error::{Expected, ParamError};
use crate::sim::engine::Cancel;
use crate::sim::error::FlightError;
use crate::sim::study::montecarlo::{Reader, RecordError, Writer};
use crate::sim::study::spec::FlightSpec;
use crate::sim::study::sweep::claims;
use std::sync::Mutex;

use super::objective::{relative_errors, CATEGORIES};
use super::problem::{keep_better, map_maybe_par, summaries, Found, Problem, Scored};
use super::report::{robustness, Alternative, Calibration, ROBUSTNESS_LEVELS};
use super::space::{CalibrationOptions, CalibrationSpace, ReferenceChoice};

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
        profile: None,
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
    random_in(&validated(base, space, options, cancel)?, ks)
}

fn random_in(problem: &Problem<'_>, ks: std::ops::Range<usize>) -> Result<Vec<Found>, FlightError> {
    let ks: Vec<usize> = ks.collect();
    let random = map_maybe_par(&ks, problem.options.parallel, |&k| problem.random_point(k));
    if problem.cancel.is_cancelled() {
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
    chain_in(&validated(base, space, options, cancel)?, j, start)
}

fn chain_in(
    problem: &Problem<'_>,
    j: usize,
    start: &Scored,
) -> Result<(Found, usize), FlightError> {
    let options = problem.options;
    let per_chain = (options.budget - random_points(options)) / options.chains;
    let out = problem.chain(j, start, per_chain);
    if problem.cancel.is_cancelled() {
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
        let flights = problem.triple(&setup.apply(base))?;
        let table = summaries(&flights, &setup.metric.spec);
        Ok(Alternative {
            objective: problem.objective(&table),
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
    search(&validated(base, space, options, cancel)?)
}

fn search(problem: &Problem<'_>) -> Result<Calibration, FlightError> {
    let (space, options) = (problem.space, problem.options);
    let random = random_in(problem, 0..random_points(options))?;
    let starts = calibrate_starts(space, options, &random)?;
    let idx: Vec<usize> = (0..options.chains).collect();
    let chains = map_maybe_par(&idx, options.parallel, |&j| {
        chain_in(problem, j, &starts[j])
    })
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;
    calibrate_finish(
        problem.base,
        space,
        options,
        &random,
        &chains,
        problem.cancel,
    )
}

/// [`calibrate`], and the best objective of every setup it flew per reference type of
/// `space.references` (rows) and metric definition of `space.metrics` (columns): what each
/// definition would have scored at the best point the search flew for it. The search and its
/// result are [`calibrate`]'s, bit for bit (a cell is infinite if no point of its type flew).
pub fn calibrate_profile(
    base: &FlightSpec,
    space: &CalibrationSpace,
    options: &CalibrationOptions,
    cancel: &Cancel,
) -> Result<(Calibration, Vec<Vec<f64>>), FlightError> {
    let n = space.metrics.len();
    let cells = Mutex::new(vec![f64::INFINITY; space.references.len() * n]);
    let problem = Problem {
        profile: Some(&cells),
        ..validated(base, space, options, cancel)?
    };
    let c = search(&problem)?;
    let cells = cells.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok((c, cells.chunks(n.max(1)).map(<[f64]>::to_vec).collect()))
}

/// Points of the search (each optional: a category a chunk found nothing in) as the record
/// a worker of a distributed calibration sends back, in the encoding of
/// [`crate::sim::study::Run::to_bytes`]: the count, then per point a flag (present) and its
/// objective, its reference (a flag: a line), its coordinates (a count and the values) and
/// its metric's index. A [`Found`] is three points, one per category.
pub fn points_to_bytes<'a>(points: impl IntoIterator<Item = Option<&'a Scored>>) -> Vec<u8> {
    let points: Vec<_> = points.into_iter().collect();
    let mut w = Writer::new();
    w.u64(points.len() as u64);
    for p in points {
        w.flag(p.is_some());
        let Some(p) = p else { continue };
        w.f64(p.f);
        w.flag(p.kind == ReferenceChoice::Line);
        w.u64(p.x.len() as u64);
        for &x in &p.x {
            w.f64(x);
        }
        w.u64(p.metric as u64);
    }
    w.finish()
}

/// The points of [`points_to_bytes`]; a buffer of another version, cut short or with bytes
/// left over is an error (what the points mean is [`Scored::check`]'s).
pub fn points_from_bytes(bytes: &[u8]) -> Result<Vec<Option<Scored>>, RecordError> {
    let mut r = Reader::new(bytes)?;
    let n = r.count(1)?;
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        if !r.flag()? {
            points.push(None);
            continue;
        }
        let f = r.f64()?;
        let kind = match r.flag()? {
            true => ReferenceChoice::Line,
            false => ReferenceChoice::Step,
        };
        let k = r.count(8)?;
        let x = (0..k).map(|_| r.f64()).collect::<Result<_, _>>()?;
        let metric = usize::try_from(r.u64()?).unwrap_or(usize::MAX);
        points.push(Some(Scored { f, kind, x, metric }));
    }
    r.end()?;
    Ok(points)
}
