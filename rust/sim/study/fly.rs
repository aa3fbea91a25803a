//! One flight, and the reproduction of Table II.
use super::spec::{AxisKind, FlightSpec};
use super::{Setting, PAPER_SETTINGS};
use crate::control::{
    AxisController, Fpid, GeometricGains, Pid, PositionController, VelocityController,
};
use crate::fuzzy::Fou;
use crate::sim::disturbance::Calm;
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

/// Fly `spec` with `axis` (any single-axis controller, cloned onto x, y and z) in place of the
/// spec's own: the one place where reference, controllers and plant are put together.
pub fn fly_with<C: AxisController + Clone>(
    spec: &FlightSpec,
    axis: C,
    interrupted: &dyn Fn() -> bool,
) -> Result<Flight, FlightError> {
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
    let mut environment =
        spec.disturbance
            .environment(spec.config.physics_dt, ratios.control, ratios.attitude)?;
    let mut sim = Simulator::new(vehicle, controller, spec.config)?;
    let duration = reference.duration();
    let mut position = PositionController::new([axis.clone(), axis.clone(), axis], reference, 0.0);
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
    let reference = position.reference();
    let log = sim.take_log();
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
    Ok(Flight {
        log,
        reference: samples,
        steps,
        metrics,
    })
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
