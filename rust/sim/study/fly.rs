//! One flight, and the reproduction of Table II.
use super::spec::{AxisKind, FlightSpec};
use super::{Setting, PAPER_SETTINGS};
use crate::control::{
    AxisController, Fpid, Pid, PositionController, SourceError, VelocityCommand,
    VelocityController, VelocitySource,
};
use crate::fuzzy::Fou;
use crate::sim::metrics::StepMetrics;
use crate::sim::study::{
    relative_errors, Entry, MetricDefinitions, Named, SetupReport, Summary, TableRow,
};
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::lanes::{F64x2, F64x4, LANES};
use crate::reference::Reference;
use crate::sim::disturbance::Environment;
use crate::sim::engine::Simulator;
use crate::sim::error::FlightError;
use crate::sim::log::SimLog;
use crate::sim::metrics::{
    effort, flight_metrics, Effort, FlightMetrics, Limits, MetricSpec, Step,
};
use crate::sim::{LaneRun, Stepper};
use crate::uav::Y6;

/// One flight: the log, the reference at the log times (n x 3) and its metrics.
#[derive(Debug, Clone)]
pub struct Flight {
    /// The time series.
    pub log: SimLog,
    /// Reference position at the log times, `n x 3` row-major \[m\].
    pub reference: Vec<f64>,
    /// The course's segments, as the metrics see them.
    pub steps: Vec<Step>,
    /// Table II for this flight, under the spec's metric definitions.
    pub metrics: FlightMetrics,
    /// What the flight spent: command rate and time at the limits.
    pub effort: Effort,
}

impl Flight {
    /// Table II for this flight under other definitions (no new flight needed).
    pub fn metrics_under(&self, spec: &MetricSpec) -> FlightMetrics {
        flight_metrics(
            &self.log.t,
            &self.log.position,
            &self.reference,
            &self.steps,
            spec,
        )
    }
}

/// One column of the reproduction: the setting, the spec flown and the flight.
#[derive(Debug, Clone)]
pub struct PaperFlight {
    /// PS-1, PS-2 or PS-3.
    pub setting: Setting,
    /// The spec flown (the base spec with this setting's FOU).
    pub spec: FlightSpec,
    /// The flight.
    pub flight: Flight,
}

/// Fly one spec: start in hover at the first waypoint, for the reference's duration.
pub fn fly(spec: &FlightSpec) -> Result<Flight, FlightError> {
    fly_until(spec, &|| false)
}

/// [`fly`], stopping with [`FlightError::Interrupted`] when `interrupted` says so (polled
/// every [`crate::sim::INTERRUPT_EVERY`] physics steps).
pub fn fly_until(spec: &FlightSpec, interrupted: &dyn Fn() -> bool) -> Result<Flight, FlightError> {
    match spec.axis {
        AxisKind::Fuzzy => fly_with(
            spec,
            Fpid::new(spec.gains, spec.fou, spec.options)?
                .with_law(spec.law)
                .with_system(spec.system.clone()),
            interrupted,
        ),
        AxisKind::Pid { kp, ki, kd } => {
            fly_with(spec, Pid::new(kp, ki, kd, spec.options)?, interrupted)
        }
    }
}

/// A flight put together and not yet flown.
struct Prepared<S> {
    sim: Simulator,
    initial: crate::uav::State,
    position: S,
    environment: Environment,
    duration: f64,
}

/// The plant of `spec`: its simulator, start (hover at the reference's first point) and
/// reference.
struct Plant {
    sim: Simulator,
    initial: crate::uav::State,
    reference: Reference,
}

/// Put the plant of `spec` together: the one place where reference, vehicle and inner loop
/// are put together.
fn plant(spec: &FlightSpec) -> Result<Plant, FlightError> {
    let reference = spec.validate()?;
    let vehicle = Y6::new(spec.vehicle.clone())?;
    let gains = spec.velocity_controller_gains();
    let controller = VelocityController::new(&vehicle, gains)?;
    let initial = crate::uav::State {
        position: reference.sample(0.0).0,
        rotor_speeds: vehicle.hover_rotor_speeds()?,
        ..crate::uav::State::default()
    };
    let sim = Simulator::new(vehicle, controller, spec.config)?;
    Ok(Plant {
        sim,
        initial,
        reference,
    })
}

/// Put `spec` together with `axis` (cloned onto x, y and z): the one place where the outer
/// loop joins the plant.
fn prepare<C: AxisController + Clone>(
    spec: &FlightSpec,
    axis: C,
) -> Result<Prepared<PositionController<C>>, FlightError> {
    let Plant {
        sim,
        initial,
        reference,
    } = plant(spec)?;
    let ratios = sim.ratios();
    let environment = spec.disturbance.environment_with_gravity(
        spec.config.physics_dt,
        ratios.control,
        ratios.attitude,
        sim.vehicle().params().gravity,
    )?;
    let duration = reference.duration();
    let position = PositionController::new([axis.clone(), axis.clone(), axis], reference, 0.0);
    Ok(Prepared {
        sim,
        initial,
        position,
        environment,
        duration,
    })
}

/// The flight of `spec` one control period at a time, its outer loop left to the caller: the
/// plant, inner loop, start and environment (wind, noise, their seed and run) of [`fly`], for
/// `duration` seconds (`None`: the course's). The spec's axis controller is not flown.
pub fn stepper(spec: &FlightSpec, duration: Option<f64>) -> Result<Stepper, FlightError> {
    let Plant {
        sim,
        initial,
        reference,
    } = plant(spec)?;
    let duration = duration.unwrap_or(reference.duration());
    let gravity = sim.vehicle().params().gravity;
    Stepper::new(
        sim,
        reference,
        spec.disturbance.clone(),
        gravity,
        initial,
        duration,
    )
}

/// The flight of `spec` from its log: the reference at the log times and the metrics.
fn finish(spec: &FlightSpec, reference: &Reference, log: SimLog) -> Flight {
    let mut samples = Vec::with_capacity(3 * log.len());
    for &t in &log.t {
        samples.extend_from_slice(reference.sample(t).0.as_slice());
    }
    let steps: Vec<Step> = reference
        .segments()
        .iter()
        .map(|s| Step {
            t_start: s.t_start,
            t_arrive: s.t_start + s.travel,
            from: s.from.into(),
            to: s.to.into(),
        })
        .collect();
    let metrics = flight_metrics(&log.t, &log.position, &samples, &steps, &spec.metrics);
    let limits = Limits {
        min_rotor_speed: spec.vehicle.min_rotor_speed,
        max_rotor_speed: spec.vehicle.max_rotor_speed,
        max_tilt: spec
            .velocity_gains
            .as_ref()
            .map_or(crate::control::geometric::DEFAULT_MAX_TILT, |g| g.max_tilt),
    };
    let effort = effort(&log.t, &log.rotor_commands, &log.rotation, &limits);
    Flight {
        effort,
        log,
        reference: samples,
        steps,
        metrics,
    }
}

/// Fly `spec` with `axis` (any single-axis controller, cloned onto x, y and z) in place of the
/// spec's own.
pub fn fly_with<C: AxisController + Clone>(
    spec: &FlightSpec,
    axis: C,
    interrupted: &dyn Fn() -> bool,
) -> Result<Flight, FlightError> {
    let Prepared {
        mut sim,
        initial,
        mut position,
        mut environment,
        duration,
    } = prepare(spec, axis)?;
    sim.run_through(
        &mut position,
        &initial,
        duration,
        interrupted,
        &mut environment,
    )?;
    Ok(finish(spec, position.reference(), sim.take_log()))
}

/// The outer loop of a spec, fuzzy or PID, as one type (a lockstep run needs one type of
/// source for all its lanes).
#[derive(Clone, Debug)]
enum Axes {
    Fuzzy(PositionController<Fpid>),
    Pid(PositionController<Pid>),
}

impl VelocitySource for Axes {
    #[inline]
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &crate::uav::State,
    ) -> Result<VelocityCommand, SourceError> {
        match self {
            Axes::Fuzzy(p) => p.desired_velocity(t, dt, state),
            Axes::Pid(p) => p.desired_velocity(t, dt, state),
        }
    }
    fn reset(&mut self) {
        match self {
            Axes::Fuzzy(p) => p.reset(),
            Axes::Pid(p) => p.reset(),
        }
    }
}

impl Axes {
    fn reference(&self) -> &Reference {
        match self {
            Axes::Fuzzy(p) => p.reference(),
            Axes::Pid(p) => p.reference(),
        }
    }
}

impl<S> Prepared<S> {
    fn map<T>(self, f: impl FnOnce(S) -> T) -> Prepared<T> {
        Prepared {
            sim: self.sim,
            initial: self.initial,
            position: f(self.position),
            environment: self.environment,
            duration: self.duration,
        }
    }
}

fn prepare_spec(spec: &FlightSpec) -> Result<Prepared<Axes>, FlightError> {
    Ok(match spec.axis {
        AxisKind::Fuzzy => prepare(
            spec,
            Fpid::new(spec.gains, spec.fou, spec.options)?
                .with_law(spec.law)
                .with_system(spec.system.clone()),
        )?
        .map(Axes::Fuzzy),
        AxisKind::Pid { kp, ki, kd } => {
            prepare(spec, Pid::new(kp, ki, kd, spec.options)?)?.map(Axes::Pid)
        }
    })
}

/// Whether two prepared flights through calm air can share a lockstep run: the same vehicle,
/// controller, rates and duration.
fn can_share<S>(a: &Prepared<S>, b: &Prepared<S>) -> bool {
    a.duration == b.duration
        && a.sim.config() == b.sim.config()
        && a.sim.vehicle() == b.sim.vehicle()
        && a.sim.controller() == b.sim.controller()
}

/// [`fly_until`] of every spec: flights that share their vehicle, velocity controller, rates
/// and duration and fly in calm air (the case study's three) are flown up to `lanes` (1 to
/// [`LANES`]; 1: none) at a time in lockstep on one core
/// ([`Simulator::run_lockstep_split`]), the others one by one; `parallel`: the groups and the
/// lone flights on rayon's threads, and a lockstep run hands its flights back to fly on alone,
/// one a thread, once a thread of the pool is idle. Entry `i` is the bits of
/// `fly_until(&specs[i], interrupted)` (up to the time an interruption is seen) wherever a run
/// was split.
pub fn fly_all_until(
    specs: &[FlightSpec],
    lanes: usize,
    parallel: bool,
    interrupted: &(dyn Fn() -> bool + Sync),
) -> Vec<Result<Flight, FlightError>> {
    let lanes = lanes.clamp(1, LANES);
    // groups of indices into `specs`, each flown by one lockstep run or alone
    let mut groups: Vec<Vec<(usize, Prepared<Axes>)>> = Vec::new();
    let mut alone: Vec<usize> = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        if lanes == 1 {
            alone.push(i);
            continue;
        }
        match prepare_spec(spec) {
            Ok(p) if p.environment.is_calm() => {
                match groups
                    .iter_mut()
                    .find(|g| g.len() < lanes && can_share(&g[0].1, &p))
                {
                    Some(g) => g.push((i, p)),
                    None => groups.push(vec![(i, p)]),
                }
            }
            // alone, or an error `fly_until` also returns before it flies
            _ => alone.push(i),
        }
    }
    // one lone flight in a group of its own: the scalar loop is faster than one lane (and
    // `fly_until`'s loop, for the spec's own axis type, faster than one for the `Axes` enum:
    // 51 against 68 ms for three case-study flights, one core)
    for g in groups.iter().filter(|g| g.len() == 1) {
        alone.push(g[0].0);
    }
    groups.retain(|g| g.len() > 1);
    let idle = Idle::new(groups.len() + alone.len());
    let fly_group =
        |group: Vec<(usize, Prepared<Axes>)>| -> Vec<(usize, Result<Flight, FlightError>)> {
            let _task = idle.start();
            let mut index = Vec::with_capacity(group.len());
            let mut initial = Vec::with_capacity(group.len());
            let mut sources = Vec::with_capacity(group.len());
            // the simulator and duration of the first (all share them: `can_share`)
            let mut first = None;
            for (i, p) in group {
                index.push(i);
                initial.push(p.initial);
                sources.push(p.position);
                first.get_or_insert((p.sim, p.duration));
            }
            let Some((sim, duration)) = first else {
                return Vec::new(); // no group is empty
            };
            // on rayon's threads, the flights are split off when a thread falls idle (the
            // pair of the case study when its third flight lands) and finished one a thread
            let split = || parallel && idle.idle();
            let runs = match index.len() {
                2 => sim.run_lockstep_split::<F64x2, _>(
                    &mut sources,
                    &initial,
                    duration,
                    interrupted,
                    &split,
                ),
                _ => sim.run_lockstep_split::<F64x4, _>(
                    &mut sources,
                    &initial,
                    duration,
                    interrupted,
                    &split,
                ),
            };
            let runs = runs.map(|mut runs| {
                let unfinished = |(_, run): &(&mut Axes, &mut LaneRun)| !run.is_finished();
                let rest = |(source, run): (&mut Axes, &mut LaneRun)| {
                    let _task = idle.start();
                    sim.fly_rest(source, run, interrupted);
                };
                // the rests queued before this task ends: no moment looks idle between
                idle.queue(runs.iter().filter(|r| !r.is_finished()).count());
                if parallel {
                    drop(_task);
                    let each = sources.par_iter_mut().zip(&mut runs);
                    each.filter(unfinished).for_each(rest);
                } else {
                    sources
                        .iter_mut()
                        .zip(&mut runs)
                        .filter(unfinished)
                        .for_each(rest);
                }
                runs
            });
            match runs {
                Ok(runs) => index
                    .iter()
                    .zip(runs)
                    .zip(&sources)
                    .map(|((&i, run), source)| {
                        let flight = run
                            .outcome
                            .map(|()| finish(&specs[i], source.reference(), run.log));
                        (i, flight)
                    })
                    .collect(),
                Err(e) => index.iter().map(|&i| (i, Err(e.clone().into()))).collect(),
            }
        };
    let fly_alone = |i: usize| {
        let _task = idle.start();
        vec![(i, fly_until(&specs[i], interrupted))]
    };
    let done: Vec<Vec<(usize, Result<Flight, FlightError>)>> = if parallel {
        groups
            .into_par_iter()
            .map(fly_group)
            .chain(alone.into_par_iter().map(fly_alone))
            .collect()
    } else {
        groups
            .into_iter()
            .map(fly_group)
            .chain(alone.into_iter().map(fly_alone))
            .collect()
    };
    let mut out: Vec<Option<Result<Flight, FlightError>>> = specs.iter().map(|_| None).collect();
    for (i, r) in done.into_iter().flatten() {
        out[i] = Some(r);
    }
    // every spec went to exactly one group or to `alone`
    debug_assert!(out.iter().all(Option::is_some));
    out.into_iter().flatten().collect()
}

/// The tasks of one [`fly_all_until`] on rayon's threads: whether a thread is idle, so that a
/// lockstep run hands its flights back to be finished one a thread. A guess, not a rule: it
/// sees only this call's tasks, so a call from a task of rayon's (nested in an outer parallel
/// loop, as the calibration's flight triples are, whose other tasks keep the threads busy)
/// never splits. The results do not depend on it, only the speed.
struct Idle {
    threads: usize,
    /// Tasks queued and not started.
    waiting: AtomicUsize,
    /// Tasks started and not finished.
    running: AtomicUsize,
}

/// A started task of [`Idle`]; finished when dropped.
struct Task<'a>(&'a Idle);

impl Drop for Task<'_> {
    fn drop(&mut self) {
        self.0.running.fetch_sub(1, Ordering::Relaxed);
    }
}

impl Idle {
    /// The report of these results.
    pub fn new(tasks: usize) -> Self {
        let nested = rayon::current_thread_index().is_some();
        Idle {
            threads: if nested {
                0
            } else {
                rayon::current_num_threads()
            },
            waiting: AtomicUsize::new(tasks),
            running: AtomicUsize::new(0),
        }
    }

    fn queue(&self, tasks: usize) {
        self.waiting.fetch_add(tasks, Ordering::Relaxed);
    }

    fn start(&self) -> Task<'_> {
        self.waiting.fetch_sub(1, Ordering::Relaxed);
        self.running.fetch_add(1, Ordering::Relaxed);
        Task(self)
    }

    fn idle(&self) -> bool {
        self.waiting.load(Ordering::Relaxed) == 0
            && self.running.load(Ordering::Relaxed) < self.threads
    }
}

/// Flights per lockstep run by default: two, one [`F64x2`] (an SSE2 register) of lanes.
/// Four lanes (an AVX2 register's worth, [`F64x4`]) fly more flights per core but not
/// reliably: how well the compiler vectorises the four-lane kernel depends on the build.
pub const DEFAULT_LANES: usize = 2;

/// Most flights one lockstep run of [`reproduce`] takes; 1: every flight alone.
static MAX_LANES: AtomicUsize = AtomicUsize::new(DEFAULT_LANES);

/// Let [`reproduce`] and the sweep ([`crate::sim::study::sweep()`]) fly at most `lanes`
/// (clamped to `1..=LANES`) flights in one lockstep run from now on (process-wide; 1: none in
/// lockstep), for benchmarks and tests: the results do not change, only the speed.
pub fn set_max_lanes(lanes: usize) {
    MAX_LANES.store(lanes.clamp(1, LANES), Ordering::Relaxed);
}

/// The setting of [`set_max_lanes`] (default [`DEFAULT_LANES`]).
pub fn max_lanes() -> usize {
    MAX_LANES.load(Ordering::Relaxed)
}

/// Fly PS-1, PS-2, PS-3 with the same everything else, the three in parallel.
pub fn reproduce(base: &FlightSpec) -> Result<Vec<PaperFlight>, FlightError> {
    reproduce_until(base, true, &|| false)
}

/// [`reproduce`], interruptible like [`fly_until`]. In calm air two of the three flights fly in
/// lockstep ([`fly_all_until`] with [`max_lanes`] lanes), the third alone; `parallel`: the
/// pair and the third on rayon's threads (each flight is deterministic and independent, so the
/// result is the same either way).
pub fn reproduce_until(
    base: &FlightSpec,
    parallel: bool,
    interrupted: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<PaperFlight>, FlightError> {
    reproduce_in_lanes(base, max_lanes(), parallel, interrupted)
}

/// [`reproduce_until`] with up to `lanes` flights per lockstep run (1: each alone).
pub(crate) fn reproduce_in_lanes(
    base: &FlightSpec,
    lanes: usize,
    parallel: bool,
    interrupted: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<PaperFlight>, FlightError> {
    let specs: Vec<FlightSpec> = PAPER_SETTINGS
        .iter()
        .map(|setting| FlightSpec {
            fou: Fou::new_unchecked(setting.alpha, setting.alpha),
            ..base.clone()
        })
        .collect();
    let flights = fly_all_until(&specs, lanes, parallel, interrupted);
    PAPER_SETTINGS
        .into_iter()
        .zip(specs)
        .zip(flights)
        .map(|((setting, spec), flight)| {
            Ok(PaperFlight {
                setting,
                spec,
                flight: flight?,
            })
        })
        .collect()
}

/// The `metrics` dict of a flight: the summary, `error_kind`, `flight_time`, `max_error`,
/// `instability` (a sentence or None), `definitions` and the per-event `steps`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct MetricsReport {
    /// Mean squared error \[m^2\].
    pub mse: f64,
    /// The first row of Table II under the definitions (or its relative error, or the error kind's name).
    pub error: f64,
    /// Overshoot \[m\] (or its relative error).
    pub overshoot: f64,
    /// Rise time \[s\]; `None`: never rose (or no ratio).
    pub rise_time: Option<f64>,
    /// Settling time \[s\]; `None`: never settled (or no ratio).
    pub settling_time: Option<f64>,
    /// No instability.
    pub stable: bool,
    /// Name of the error of the first row (`"mse"`, `"rms"`, `"mae"`).
    pub error_kind: &'static str,
    /// Duration of the flight \[s\].
    pub flight_time: f64,
    /// Largest tracking error \[m\].
    pub max_error: f64,
    /// The instability in words; `None`: stable.
    pub instability: Option<String>,
    /// The metric definitions.
    pub definitions: MetricDefinitions,
    /// The per-event metrics.
    pub steps: Vec<StepMetrics>,
}

impl MetricsReport {
    /// The metrics of a flight that lasted `flight_time` \[s\].
    pub fn new(m: &FlightMetrics, flight_time: f64) -> Self {
        MetricsReport {
            mse: m.mse,
            error: m.error,
            overshoot: m.overshoot,
            rise_time: m.rise_time,
            settling_time: m.settling_time,
            stable: m.is_stable(),
            error_kind: m.spec.error.name(),
            flight_time,
            max_error: m.max_error,
            instability: m.instability.map(|i| i.to_string()),
            definitions: MetricDefinitions::from(&m.spec),
            steps: m.steps.clone(),
        }
    }
}

/// What a flight reports beside its log: the reference it tracked, its metrics and effort,
/// and the setting flown (a system's FOU is its sets', so no alphas then).
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct FlightReport {
    /// Reference position at the log times, `(n, 3)` \[m\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::rows3))]
    pub reference: Vec<f64>,
    /// Table II for this flight.
    pub metrics: MetricsReport,
    /// What the flight spent.
    pub effort: Effort,
    /// FOU parameter alpha1; `None` for a system.
    pub alpha1: Option<f64>,
    /// FOU parameter alpha2; `None` for a system.
    pub alpha2: Option<f64>,
    /// Error scale \[1/m\].
    pub kp: f64,
    /// Derivative scale \[s/m\].
    pub kd: f64,
    /// Proportional output \[m/s\].
    pub ka: f64,
    /// Integral output \[m/s^2\].
    pub kb: f64,
    /// The law of the fuzzy map.
    pub law: &'static str,
}

impl FlightReport {
    /// The report of `flight`, flown by `spec`, and the flight's log.
    pub fn new(flight: Flight, spec: &FlightSpec) -> (SimLog, Self) {
        let flight_time = flight.log.t.last().copied().unwrap_or(0.0);
        let g = spec.gains;
        let table_i = spec.system.is_none();
        let report = FlightReport {
            reference: flight.reference,
            metrics: MetricsReport::new(&flight.metrics, flight_time),
            effort: flight.effort,
            alpha1: table_i.then(|| spec.fou.alpha1()),
            alpha2: table_i.then(|| spec.fou.alpha2()),
            kp: g.kp,
            kd: g.kd,
            ka: g.ka,
            kb: g.kb,
            law: spec.law.name(),
        };
        (flight.log, report)
    }
}

/// `ours / paper - 1` of one setting's entries; PS-1's settling time is the paper's "-": None.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct RelativeErrors {
    /// The first row of Table II under the definitions (or its relative error, or the error kind's name).
    pub error: Option<f64>,
    /// Overshoot \[m\] (or its relative error).
    pub overshoot: Option<f64>,
    /// Rise time \[s\]; `None`: never rose (or no ratio).
    pub rise_time: Option<f64>,
    /// Settling time \[s\]; `None`: never settled (or no ratio).
    pub settling_time: Option<f64>,
}

/// One column of Table II as `reproduce` returns it.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Table2Row {
    /// FOU parameter alpha1.
    pub alpha1: f64,
    /// FOU parameter alpha2.
    pub alpha2: f64,
    /// Error scale \[1/m\].
    pub kp: f64,
    /// Derivative scale \[s/m\].
    pub kd: f64,
    /// Proportional output \[m/s\].
    pub ka: f64,
    /// Integral output \[m/s^2\].
    pub kb: f64,
    /// `"step"` or `"line"`.
    pub reference: &'static str,
    /// Speed of a line reference \[m/s\]; `None` for a step.
    pub speed: Option<f64>,
    /// Mean squared error \[m^2\].
    pub mse: f64,
    /// The first row of Table II under the definitions (or its relative error, or the error kind's name).
    pub error: f64,
    /// Name of the error of the first row (`"mse"`, `"rms"`, `"mae"`).
    pub error_kind: &'static str,
    /// Overshoot \[m\] (or its relative error).
    pub overshoot: f64,
    /// Rise time \[s\]; `None`: never rose (or no ratio).
    pub rise_time: Option<f64>,
    /// Settling time \[s\]; `None`: never settled (or no ratio).
    pub settling_time: Option<f64>,
    /// Duration of the flight \[s\].
    pub flight_time: f64,
    /// No instability.
    pub stable: bool,
    /// The instability in words; `None`: stable.
    pub instability: Option<String>,
    /// The metric definition: its name, or its index in the searched list.
    pub metric: String,
    /// The metric definitions.
    pub definitions: MetricDefinitions,
    /// `ours / paper - 1` per entry; `None`: no ratio.
    pub relative_error: RelativeErrors,
}

impl Table2Row {
    /// The report of these results.
    pub fn new(
        pf: &crate::sim::study::PaperFlight,
        i: usize,
        relative: &[Option<f64>; 11],
    ) -> Self {
        let m = &pf.flight.metrics;
        let setup = SetupReport::new(&pf.spec.gains, pf.spec.course.kind, &pf.spec.metrics);
        let rel = |row| Entry::at(row, i).and_then(|e| e.of(relative));
        Table2Row {
            alpha1: pf.setting.alpha,
            alpha2: pf.setting.alpha,
            kp: setup.kp,
            kd: setup.kd,
            ka: setup.ka,
            kb: setup.kb,
            reference: setup.reference,
            speed: setup.speed,
            mse: m.mse,
            error: m.error,
            error_kind: m.spec.error.name(),
            overshoot: m.overshoot,
            rise_time: m.rise_time,
            settling_time: m.settling_time,
            flight_time: pf.flight.log.t.last().copied().unwrap_or(0.0),
            stable: m.is_stable(),
            instability: m.instability.map(|x| x.to_string()),
            metric: setup.metric,
            definitions: MetricDefinitions::from(&m.spec),
            relative_error: RelativeErrors {
                error: rel(TableRow::Error),
                overshoot: rel(TableRow::Overshoot),
                rise_time: rel(TableRow::RiseTime),
                settling_time: rel(TableRow::SettlingTime),
            },
        }
    }
}

/// Table II of the paper's three flights ([`reproduce`]), one row per setting, with the
/// relative errors of the three together.
pub fn table2(flights: &[PaperFlight; 3]) -> Named<Table2Row> {
    let summaries = [0, 1, 2].map(|i| Summary::from(&flights[i].flight.metrics));
    let relative = relative_errors(&summaries);
    Named(
        flights
            .iter()
            .enumerate()
            .map(|(i, pf)| (pf.setting.name, Table2Row::new(pf, i, &relative)))
            .collect(),
    )
}
