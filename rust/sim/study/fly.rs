//! One flight, and the reproduction of Table II.
use super::spec::{AxisKind, FlightSpec};
use super::{Setting, PAPER_SETTINGS};
use crate::control::{
    AxisController, Fpid, GeometricGains, Pid, PositionController, SourceError, VelocityCommand,
    VelocityController, VelocitySource,
};
use crate::fuzzy::Fou;
use crate::lanes::LANES;
use crate::reference::Reference;
use crate::sim::disturbance::Calm;
use crate::sim::disturbance::Environment;
use crate::sim::engine::Simulator;
use crate::sim::error::FlightError;
use crate::sim::log::SimLog;
use crate::sim::metrics::{flight_metrics, FlightMetrics, MetricSpec, Step};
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
            Fpid::new(spec.gains, spec.fou, spec.options)?,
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
    reference: Reference,
    environment: Environment,
    duration: f64,
}

/// Put `spec` together with `axis` (cloned onto x, y and z): the one place where reference,
/// controllers and plant are put together.
fn prepare<C: AxisController + Clone>(
    spec: &FlightSpec,
    axis: C,
) -> Result<Prepared<PositionController<C>>, FlightError> {
    let reference = spec.validate()?;
    let vehicle = Y6::new(spec.vehicle.clone())?;
    let gains = spec
        .velocity_gains
        .clone()
        .unwrap_or_else(|| GeometricGains::for_vehicle(vehicle.params()));
    let controller = VelocityController::new(&vehicle, gains)?;
    let initial = crate::uav::State {
        position: reference.sample(0.0).0,
        rotor_speeds: vehicle.hover_rotor_speeds()?,
        ..crate::uav::State::default()
    };
    let ratios = spec.config.ratios()?;
    let environment =
        spec.disturbance
            .environment(spec.config.physics_dt, ratios.control, ratios.attitude)?;
    let sim = Simulator::new(vehicle, controller, spec.config)?;
    let duration = reference.duration();
    let position =
        PositionController::new([axis.clone(), axis.clone(), axis], reference.clone(), 0.0);
    Ok(Prepared {
        sim,
        initial,
        position,
        reference,
        environment,
        duration,
    })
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
    Flight {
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
    fly_prepared(spec, prepare(spec, axis)?, interrupted)
}

fn fly_prepared<S: VelocitySource>(
    spec: &FlightSpec,
    prepared: Prepared<S>,
    interrupted: &dyn Fn() -> bool,
) -> Result<Flight, FlightError> {
    let Prepared {
        mut sim,
        initial,
        mut position,
        reference,
        mut environment,
        duration,
    } = prepared;
    if environment.is_calm() {
        sim.run_in(&mut position, &initial, duration, interrupted, &mut Calm)?;
    } else {
        sim.run_in(
            &mut position,
            &initial,
            duration,
            interrupted,
            &mut environment,
        )?;
    }
    Ok(finish(spec, &reference, sim.take_log()))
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

impl<S> Prepared<S> {
    fn map<T>(self, f: impl FnOnce(S) -> T) -> Prepared<T> {
        Prepared {
            sim: self.sim,
            initial: self.initial,
            position: f(self.position),
            reference: self.reference,
            environment: self.environment,
            duration: self.duration,
        }
    }
}

fn prepare_spec(spec: &FlightSpec) -> Result<Prepared<Axes>, FlightError> {
    Ok(match spec.axis {
        AxisKind::Fuzzy => {
            prepare(spec, Fpid::new(spec.gains, spec.fou, spec.options)?)?.map(Axes::Fuzzy)
        }
        AxisKind::Pid { kp, ki, kd } => {
            prepare(spec, Pid::new(kp, ki, kd, spec.options)?)?.map(Axes::Pid)
        }
    })
}

/// Whether two prepared flights can share a lockstep run: calm air, the same vehicle,
/// controller, rates and duration.
fn can_share<S>(a: &Prepared<S>, b: &Prepared<S>) -> bool {
    a.environment.is_calm()
        && b.environment.is_calm()
        && a.duration == b.duration
        && a.sim.config() == b.sim.config()
        && a.sim.vehicle() == b.sim.vehicle()
        && a.sim.controller() == b.sim.controller()
}

/// [`fly_until`] of every spec, on one core: flights that share their vehicle, velocity
/// controller, rates and duration and fly in calm air (the case study's three, a sweep's
/// gain sets) are flown up to [`LANES`] at a time in lockstep
/// ([`Simulator::run_lockstep`]), the others one by one. Entry `i` is the bits of
/// `fly_until(&specs[i], interrupted)`.
pub fn fly_all_until(
    specs: &[FlightSpec],
    interrupted: &dyn Fn() -> bool,
) -> Vec<Result<Flight, FlightError>> {
    let mut out: Vec<Option<Result<Flight, FlightError>>> = specs.iter().map(|_| None).collect();
    let mut ready: Vec<(usize, Prepared<Axes>)> = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        match prepare_spec(spec) {
            Ok(p) if p.environment.is_calm() => ready.push((i, p)),
            Ok(p) => out[i] = Some(fly_prepared(spec, p, interrupted)),
            Err(e) => out[i] = Some(Err(e)),
        }
    }
    while !ready.is_empty() {
        // the first waiting flight and up to LANES - 1 more that can share with it
        let mut group = vec![ready.remove(0)];
        let mut j = 0;
        while j < ready.len() && group.len() < LANES {
            if can_share(&group[0].1, &ready[j].1) {
                group.push(ready.remove(j));
            } else {
                j += 1;
            }
        }
        let duration = group[0].1.duration;
        let initial: Vec<_> = group.iter().map(|(_, p)| p.initial.clone()).collect();
        let mut sources: Vec<Axes> = group.iter().map(|(_, p)| p.position.clone()).collect();
        let runs =
            group[0]
                .1
                .sim
                .run_lockstep::<LANES, _>(&mut sources, &initial, duration, interrupted);
        match runs {
            Ok(runs) => {
                for ((i, p), run) in group.iter().zip(runs) {
                    out[*i] = Some(
                        run.outcome
                            .map(|()| finish(&specs[*i], &p.reference, run.log)),
                    );
                }
            }
            Err(e) => {
                for (i, _) in &group {
                    out[*i] = Some(Err(e.clone().into()));
                }
            }
        }
    }
    // every entry was set above, exactly once
    debug_assert!(out.iter().all(Option::is_some));
    out.into_iter().flatten().collect()
}

/// Fly PS-1, PS-2, PS-3 with the same everything else, the three in parallel.
pub fn reproduce(base: &FlightSpec) -> Result<Vec<PaperFlight>, FlightError> {
    reproduce_until(base, true, &|| false)
}

/// [`reproduce`], interruptible like [`fly_until`]; `parallel`: the three flights on rayon's
/// threads (each flight is deterministic and independent, so the result is the same).
pub fn reproduce_until(
    base: &FlightSpec,
    parallel: bool,
    interrupted: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<PaperFlight>, FlightError> {
    let one = |setting: Setting| -> Result<PaperFlight, FlightError> {
        let spec = FlightSpec {
            fou: Fou::new_unchecked(setting.alpha, setting.alpha),
            ..base.clone()
        };
        let flight = fly_until(&spec, interrupted)?;
        Ok(PaperFlight {
            setting,
            spec,
            flight,
        })
    };
    let [a, b, c] = PAPER_SETTINGS;
    let (fa, fb, fc) = if parallel {
        let (fa, (fb, fc)) = rayon::join(|| one(a), || rayon::join(|| one(b), || one(c)));
        (fa, fb, fc)
    } else {
        (one(a), one(b), one(c))
    };
    Ok(vec![fa?, fb?, fc?])
}
