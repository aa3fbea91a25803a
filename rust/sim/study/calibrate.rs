//! Calibration to Table II: search the unknowns of the paper's setup (the four gains, the
//! reference type and speed, and the metric definition from a stated list) for the closest
//! match to the eleven printed numbers, then measure how fragile the match is.
//!
//! **Objective** of a setup (smaller is better): the sum over the eleven entries of Table II
//! (error, overshoot and rise time of PS-1..3, settling time of PS-2 and PS-3) of
//! `ln(ours / paper)^2`, plus [`CalibrationOptions::settle_penalty`] if PS-1 settles (the
//! paper's "-"), plus [`CalibrationOptions::claim_penalty`] for each claim of Section IV-C
//! that fails. A time never reached counts as the hover time, an overshoot below 1 mm as
//! 1 mm (so that a logarithm exists). A setup with an unstable or diverged flight scores
//! [`INFEASIBLE`]. For each flown setup the best metric definition of the list is taken
//! (the flights do not depend on it).
//!
//! **Search**: a quarter of the budget on uniform random points of the box (log scale), then
//! [`CalibrationOptions::chains`] Nelder-Mead chains with restarts ([`super::optim`]) from
//! the best random points of each reference type, sharing the rest of the budget. Random
//! points and chains run in parallel; each draws from its own seeded stream and the best is
//! chosen by (objective, index), so the result is a function of the seed, the budget and the
//! space only, whatever the number of threads.
use rayon::prelude::*;

use super::fly::{reproduce_until, Flight};
use super::optim::nelder_mead;
use super::spec::FlightSpec;
use super::sweep::{claims, Summary};
use super::PAPER_TABLE_II;
use crate::check;
use crate::control::FpidGains;
use crate::error::{Expected, ParamError};
use crate::random::SplitMix64;
use crate::reference::ReferenceKind;
use crate::sim::engine::Cancel;
use crate::sim::error::FlightError;
use crate::sim::metrics::{ErrorKind, FlightMetrics, MetricSpec, TimeOrigin};

/// The score of a setup with an unstable or diverged flight.
pub const INFEASIBLE: f64 = 1e3;

/// The eleven entries of Table II, in the order of [`Calibration::relative_error`].
pub const ENTRIES: [&str; 11] = [
    "PS-1 error",
    "PS-2 error",
    "PS-3 error",
    "PS-1 overshoot",
    "PS-2 overshoot",
    "PS-3 overshoot",
    "PS-1 rise_time",
    "PS-2 rise_time",
    "PS-3 rise_time",
    "PS-2 settling_time",
    "PS-3 settling_time",
];

/// Most flight triples a calibration accepts (about 9 hours on two cores).
pub const MAX_BUDGET: usize = 1_000_000;

/// A named metric definition of the stated list.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricChoice {
    /// e.g. "x/rms/10-90/step".
    pub name: String,
    /// The definitions.
    pub spec: MetricSpec,
}

/// The stated list of metric definitions calibration chooses from: events (every step
/// "all", the 1 m x steps "x", the 10 m y legs "y") x first row (mse, rms, mae) x rise levels
/// (10-90, 0-100) x time origin (step, arrival), 36 definitions, named
/// `events/error/rise/origin`; the band (5 %) and the tail (2 s) are fixed.
pub fn metric_choices() -> Vec<MetricChoice> {
    let mut out = Vec::with_capacity(36);
    let events: [(&str, [bool; 3]); 3] = [
        ("all", [true; 3]),
        ("x", [true, false, false]),
        ("y", [false, true, false]),
    ];
    for (ev, axes) in events {
        for error in [ErrorKind::Mse, ErrorKind::Rms, ErrorKind::Mae] {
            for (rname, rise) in [("10-90", (0.1, 0.9)), ("0-100", (0.0, 1.0))] {
                for origin in [TimeOrigin::Step, TimeOrigin::Arrival] {
                    out.push(MetricChoice {
                        name: format!("{ev}/{}/{rname}/{}", error.name(), origin.name()),
                        spec: MetricSpec {
                            axes,
                            error,
                            rise,
                            origin,
                            ..MetricSpec::default()
                        },
                    });
                }
            }
        }
    }
    out
}

/// A reference type calibration may choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceChoice {
    /// Steps between the waypoints.
    Step,
    /// Lines at a speed from [`CalibrationSpace::speed`].
    Line,
}

/// What calibration searches: ranges `(lo, hi)` (searched on a log scale, `0 < lo < hi`).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSpace {
    /// Range of `kp` \[1/m\].
    pub kp: (f64, f64),
    /// Range of `kd` \[s/m\].
    pub kd: (f64, f64),
    /// Range of `ka` \[m/s\].
    pub ka: (f64, f64),
    /// Range of `kb` \[m/s^2\].
    pub kb: (f64, f64),
    /// Range of the line reference's speed \[m/s\].
    pub speed: (f64, f64),
    /// Reference types to try.
    pub references: Vec<ReferenceChoice>,
    /// Metric definitions to choose from.
    pub metrics: Vec<MetricChoice>,
}

impl Default for CalibrationSpace {
    /// kp 0.05-10, kd 1e-4-2, ka 0.1-50, kb 0.001-10, speed 0.5-20 m/s, step and line, the
    /// 36 definitions of [`metric_choices`].
    fn default() -> Self {
        CalibrationSpace {
            kp: (0.05, 10.0),
            kd: (1e-4, 2.0),
            ka: (0.1, 50.0),
            kb: (0.001, 10.0),
            speed: (0.5, 20.0),
            references: vec![ReferenceChoice::Step, ReferenceChoice::Line],
            metrics: metric_choices(),
        }
    }
}

/// How calibration runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// Flight triples (PS-1..3) the search may fly.
    pub budget: usize,
    /// Seed of every random stream.
    pub seed: u64,
    /// Nelder-Mead chains (shared between the reference types).
    pub chains: usize,
    /// Added to the objective if PS-1 settles (the paper's "-").
    pub settle_penalty: f64,
    /// Added for each failed claim of Section IV-C.
    pub claim_penalty: f64,
    /// Flight triples per perturbation level of the robustness report.
    pub robustness_samples: usize,
    /// Run on every core (else one): the result is the same.
    pub parallel: bool,
}

impl Default for CalibrationOptions {
    /// Budget 2000, seed 0, 4 chains, penalties 1 and 0.5, 100 robustness samples, parallel.
    fn default() -> Self {
        CalibrationOptions {
            budget: 2000,
            seed: 0,
            chains: 4,
            settle_penalty: 1.0,
            claim_penalty: 0.5,
            robustness_samples: 100,
            parallel: true,
        }
    }
}

/// The perturbation levels of the robustness report: every gain times `1 + level u`, `u`
/// uniform in `[-1, 1]`, jointly.
pub const ROBUSTNESS_LEVELS: [f64; 2] = [0.1, 0.2];

/// A setup of the paper's flight: what calibration chooses.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// The gains (the same for PS-1..3).
    pub gains: FpidGains,
    /// Step or line (with its speed).
    pub kind: ReferenceKind,
    /// The metric definition, by name and value.
    pub metric: MetricChoice,
}

impl Setup {
    /// `base` with this setup's gains, reference and metric definitions.
    pub fn apply(&self, base: &FlightSpec) -> FlightSpec {
        let mut spec = base.clone();
        spec.gains = self.gains;
        spec.course.kind = self.kind;
        spec.metrics = self.metric.spec;
        spec
    }
}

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
    /// Per entry of [`ENTRIES`], `ours / paper - 1`; `None`: never reached.
    pub relative_error: [Option<f64>; 11],
    /// Which claims of Section IV-C hold.
    pub claims: [bool; 7],
    /// Flight triples flown by the search (the robustness report flies more).
    pub evaluations: usize,
    /// One report per [`ROBUSTNESS_LEVELS`].
    pub robustness: Vec<Robustness>,
    /// For each constrained category of [`CATEGORIES`], the best setup the search flew that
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
    /// Per entry of [`ENTRIES`], `ours / paper - 1`.
    pub relative_error: [Option<f64>; 11],
    /// Which claims hold.
    pub claims: [bool; 7],
}

/// Table II entries of three summaries, in the order of [`ENTRIES`]; `None`: never reached.
pub fn entries(s: &[Summary; 3]) -> [Option<f64>; 11] {
    [
        Some(s[0].error),
        Some(s[1].error),
        Some(s[2].error),
        Some(s[0].overshoot),
        Some(s[1].overshoot),
        Some(s[2].overshoot),
        s[0].rise_time,
        s[1].rise_time,
        s[2].rise_time,
        s[1].settling_time,
        s[2].settling_time,
    ]
}

/// The paper's entries in the order of [`ENTRIES`].
pub fn paper_entries() -> [f64; 11] {
    let p = &PAPER_TABLE_II;
    let settle = |i: usize| p[i].settling_time.unwrap_or(f64::NAN);
    [
        p[0].mse,
        p[1].mse,
        p[2].mse,
        p[0].overshoot,
        p[1].overshoot,
        p[2].overshoot,
        p[0].rise_time,
        p[1].rise_time,
        p[2].rise_time,
        settle(1),
        settle(2),
    ]
}

/// `ours / paper - 1` per entry.
pub fn relative_errors(s: &[Summary; 3]) -> [Option<f64>; 11] {
    let paper = paper_entries();
    let ours = entries(s);
    std::array::from_fn(|i| ours[i].map(|v| v / paper[i] - 1.0))
}

/// The objective of three summaries (see the module documentation); `hover_time` \[s\] stands
/// in for a time never reached.
pub fn objective(s: &[Summary; 3], hover_time: f64, options: &CalibrationOptions) -> f64 {
    if !s.iter().all(|x| x.stable && x.error.is_finite()) {
        return INFEASIBLE;
    }
    let paper = paper_entries();
    let ours = entries(s);
    let mut total = 0.0;
    for i in 0..11 {
        let floor = if (3..6).contains(&i) { 1e-3 } else { 1e-9 };
        let v = ours[i].unwrap_or(hover_time).max(floor);
        total += (v / paper[i]).ln().powi(2);
    }
    if s[0].settling_time.is_some() {
        total += options.settle_penalty;
    }
    let failed = claims(s).iter().filter(|&&c| !c).count();
    total + options.claim_penalty * failed as f64
}

fn check_range(name: &'static str, r: (f64, f64)) -> Result<(), ParamError> {
    check::positive(name, r.0)?;
    if !(r.1.is_finite() && r.1 > r.0) {
        return Err(ParamError::custom(
            name,
            r,
            "must be a range (lo, hi) with 0 < lo < hi < inf",
        ));
    }
    Ok(())
}

impl CalibrationSpace {
    /// Every range positive and increasing, at least one reference and one definition, each
    /// definition valid.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("kp", self.kp)?;
        check_range("kd", self.kd)?;
        check_range("ka", self.ka)?;
        check_range("kb", self.kb)?;
        check_range("speed", self.speed)?;
        if self.references.is_empty() {
            return Err(ParamError::new("references", "[]", Expected::NonEmpty));
        }
        if self.metrics.is_empty() {
            return Err(ParamError::new("metrics", "[]", Expected::NonEmpty));
        }
        self.metrics.iter().try_for_each(|m| m.spec.validate())
    }

    fn bounds(&self, kind: ReferenceChoice) -> (Vec<f64>, Vec<f64>) {
        let mut r = vec![self.kp, self.kd, self.ka, self.kb];
        if kind == ReferenceChoice::Line {
            r.push(self.speed);
        }
        (
            r.iter().map(|x| x.0.ln()).collect(),
            r.iter().map(|x| x.1.ln()).collect(),
        )
    }
}

impl CalibrationOptions {
    /// Budget in `chains + 1..=MAX_BUDGET`, at least one chain, finite non-negative penalties.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.chains == 0 || self.chains > 64 {
            return Err(ParamError::new(
                "chains",
                self.chains,
                Expected::IntegerIn(1, 64),
            ));
        }
        let least = 4 * self.chains as u64;
        if (self.budget as u64) < least || self.budget > MAX_BUDGET {
            return Err(ParamError::new(
                "budget",
                self.budget,
                Expected::IntegerIn(least, MAX_BUDGET as u64),
            ));
        }
        if self.robustness_samples > MAX_BUDGET {
            return Err(ParamError::new(
                "robustness_samples",
                self.robustness_samples,
                Expected::IntegerIn(0, MAX_BUDGET as u64),
            ));
        }
        check::non_negative("settle_penalty", self.settle_penalty)?;
        check::non_negative("claim_penalty", self.claim_penalty)?;
        Ok(())
    }
}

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
fn triple(spec: &FlightSpec, cancel: &Cancel) -> Result<[Flight; 3], FlightError> {
    let flights = reproduce_until(spec, true, &|| cancel.is_cancelled())?;
    let [a, b, c]: [super::fly::PaperFlight; 3] = flights
        .try_into()
        .expect("reproduce flies the three settings");
    Ok([a.flight, b.flight, c.flight])
}

fn summaries(flights: &[Flight; 3], m: &MetricSpec) -> [Summary; 3] {
    [0, 1, 2].map(|i| {
        let fm: FlightMetrics = flights[i].metrics_under(m);
        Summary::from(&fm)
    })
}

struct Problem<'a> {
    base: &'a FlightSpec,
    space: &'a CalibrationSpace,
    options: &'a CalibrationOptions,
    cancel: &'a Cancel,
}

impl Problem<'_> {
    fn setup(&self, kind: ReferenceChoice, x: &[f64], metric: usize) -> Setup {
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

/// The categories of points a calibration reports: the best overall, and the best among the
/// setups (with their definition) where all seven claims hold, and where PS-1 never settles.
pub const CATEGORIES: [&str; 3] = ["best", "all claims hold", "PS-1 never settles"];

fn in_category(c: usize, s: &[Summary; 3]) -> bool {
    match c {
        0 => true,
        1 => claims(s).iter().all(|&x| x),
        _ => s.iter().all(|x| x.stable) && s[0].settling_time.is_none(),
    }
}

/// `b` becomes `s` if `s` is strictly better (so the first of equals stays: the reduction
/// over a fixed order is deterministic).
fn keep_better(b: &mut Option<Scored>, s: Option<Scored>) {
    if let Some(s) = s {
        if b.as_ref().is_none_or(|b| s.f < b.f) {
            *b = Some(s);
        }
    }
}

fn map_maybe_par<T: Sync, R: Send>(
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

fn validated<'a>(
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

fn median(v: &mut [f64]) -> f64 {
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

fn robustness(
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
        triple(&perturbed.apply(problem.base), problem.cancel)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_summaries() -> [Summary; 3] {
        [0, 1, 2].map(|i| {
            let p = PAPER_TABLE_II[i];
            Summary {
                mse: p.mse,
                error: p.mse,
                overshoot: p.overshoot,
                rise_time: Some(p.rise_time),
                settling_time: p.settling_time,
                stable: true,
            }
        })
    }

    #[test]
    fn the_paper_scores_zero_and_deviations_score_their_log_ratios() {
        let o = CalibrationOptions::default();
        let p = paper_summaries();
        assert_eq!(objective(&p, 10.0, &o), 0.0);
        assert!(relative_errors(&p).iter().all(|e| e.unwrap().abs() < 1e-15));
        // PS-2 overshoot doubled: ln(2)^2, no claim breaks
        let mut q = p;
        q[1].overshoot *= 2.0;
        assert!((objective(&q, 10.0, &o) - 2f64.ln().powi(2)).abs() < 1e-12);
        // PS-1 settles at 1 s: the penalty, plus two claims that fail ("PS-1 oscillates
        // most" and "PS-2 has the lowest settling time"), plus the settling entries are kept
        let mut r = p;
        r[0].settling_time = Some(1.0);
        let expect = o.settle_penalty + 2.0 * o.claim_penalty;
        assert!((objective(&r, 10.0, &o) - expect).abs() < 1e-12);
        // an unstable flight is infeasible
        let mut u = p;
        u[2].stable = false;
        assert_eq!(objective(&u, 10.0, &o), INFEASIBLE);
    }

    #[test]
    fn the_stated_list_has_36_distinct_valid_definitions() {
        let m = metric_choices();
        assert_eq!(m.len(), 36);
        let names: std::collections::HashSet<_> = m.iter().map(|c| c.name.clone()).collect();
        assert_eq!(names.len(), 36);
        assert!(m.iter().all(|c| c.spec.validate().is_ok()));
        assert_eq!(m[0].spec, MetricSpec::default());
        assert_eq!(m[0].name, "all/mse/10-90/step");
    }

    #[test]
    fn bad_options_are_named() {
        let o = CalibrationOptions {
            budget: 3,
            ..Default::default()
        };
        assert_eq!(o.validate().unwrap_err().name, "budget");
        let s = CalibrationSpace {
            kp: (1.0, 0.5),
            ..Default::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "kp");
    }
}
