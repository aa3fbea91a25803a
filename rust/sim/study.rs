//! The case study of Section IV: fly the Y6 with three DI-IT2-FPID position sub-controllers
//! through the eq. (22) waypoints, compute Table II, and sweep gains for the claims of IV-C.
use nalgebra::Vector3;
use rayon::prelude::*;

use super::closed_loop::{SimConfig, SimLog, Simulator};
use super::metrics::{flight_metrics, FlightMetrics};
use super::trajectory::{Reference, ReferenceKind};
use crate::control::{
    AxisOptions, Fpid, FpidGains, GeometricGains, Pid, PositionController, VelocityController,
};
use crate::fuzzy::Fou;
use crate::uav::{SimError, State, Y6Params, Y6};

/// The paper's parameter settings (Section IV-C): `alpha1 = alpha2` = 0.3, 0.5, 0.9.
pub const PAPER_SETTINGS: [(&str, f64); 3] = [("PS-1", 0.3), ("PS-2", 0.5), ("PS-3", 0.9)];

/// Gains used by the reproduction unless others are given: the same for all three settings.
/// Chosen by the default `it2fpid sweep` grid (400 gain sets, `docs/case_study.md`) with a
/// stated rule: among the gain sets where all seven claims of Section IV-C hold (1 of 400),
/// the one with the lowest PS-2 mean squared error.
pub const DEFAULT_GAINS: FpidGains = FpidGains {
    kp: 1.0,
    kd: 0.2,
    ka: 8.0,
    kb: 1.0,
};

/// Which sub-controller flies each axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisKind {
    /// The DI-IT2-FPID with the spec's `fou` and `gains` (`alpha1 = alpha2 = 1`: type-1).
    Fuzzy,
    /// The conventional PID baseline `kp e + ki int e + kd de` (the spec's `fou` and `gains`
    /// are then unused).
    Pid { kp: f64, ki: f64, kd: f64 },
}

/// Everything one flight needs, with the paper's defaults.
#[derive(Debug, Clone)]
pub struct FlightSpec {
    pub axis: AxisKind,
    pub fou: Fou,
    pub gains: FpidGains,
    pub options: AxisOptions,
    pub reference: Reference,
    pub config: SimConfig,
    pub vehicle: Y6Params,
    pub velocity_gains: Option<GeometricGains>,
}

impl FlightSpec {
    /// PS with `alpha1 = alpha2 = alpha`, default gains, 6 waypoints of eq. (22), step reference.
    pub fn paper(alpha: f64) -> Result<Self, SimError> {
        let fou = Fou::new(alpha, alpha).map_err(|e| SimError::InvalidParameter {
            name: "alpha".into(),
            value: format!("{alpha}"),
            reason: e.to_string(),
        })?;
        Ok(FlightSpec {
            axis: AxisKind::Fuzzy,
            fou,
            gains: DEFAULT_GAINS,
            options: AxisOptions::default(),
            reference: Reference::paper(6, ReferenceKind::Step)?,
            config: SimConfig::default(),
            vehicle: Y6Params::default(),
            velocity_gains: None,
        })
    }
}

/// One flight: the log, the reference at the log times (n x 3) and its metrics.
#[derive(Debug, Clone)]
pub struct Flight {
    pub log: SimLog,
    pub reference: Vec<f64>,
    pub metrics: FlightMetrics,
}

/// Fly one spec: start in hover at the first waypoint, for the reference's duration.
pub fn fly(spec: &FlightSpec) -> Result<Flight, SimError> {
    let vehicle = Y6::new(spec.vehicle.clone())?;
    let gains = spec
        .velocity_gains
        .clone()
        .unwrap_or_else(|| GeometricGains::for_vehicle(vehicle.params()));
    let controller = VelocityController::new(&vehicle, gains)?;
    let start = spec.reference.sample(0.0).0;
    let initial = State {
        position: start,
        rotor_speeds: vehicle.hover_rotor_speeds()?,
        ..State::default()
    };
    let mut sim = Simulator::new(vehicle, controller, spec.config)?;
    let duration = spec.reference.duration();
    match spec.axis {
        AxisKind::Fuzzy => {
            let a = Fpid::new(spec.gains, spec.fou, spec.options)?;
            let mut position =
                PositionController::new([a.clone(), a.clone(), a], spec.reference.clone(), 0.0);
            sim.run(&mut position, &initial, duration)?;
        }
        AxisKind::Pid { kp, ki, kd } => {
            let a = Pid::new(kp, ki, kd, spec.options)?;
            let mut position =
                PositionController::new([a.clone(), a.clone(), a], spec.reference.clone(), 0.0);
            sim.run(&mut position, &initial, duration)?;
        }
    }
    let log = sim.take_log();
    let mut reference = Vec::with_capacity(3 * log.len());
    for &t in &log.t {
        reference.extend_from_slice(spec.reference.sample(t).0.as_slice());
    }
    let steps: Vec<(f64, [f64; 3], [f64; 3])> = spec
        .reference
        .segments()
        .iter()
        .map(|s| (s.t_start, arr(s.from), arr(s.to)))
        .collect();
    let metrics = flight_metrics(&log.t, &log.position, &reference, &steps);
    Ok(Flight {
        log,
        reference,
        metrics,
    })
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Fly PS-1, PS-2, PS-3 with the same everything else.
pub fn reproduce(base: &FlightSpec) -> Result<Vec<(&'static str, f64, Flight)>, SimError> {
    PAPER_SETTINGS
        .iter()
        .map(|&(name, alpha)| {
            let spec = FlightSpec {
                fou: Fou::new(alpha, alpha).expect("paper settings are valid"),
                ..base.clone()
            };
            Ok((name, alpha, fly(&spec)?))
        })
        .collect()
}

/// The claims of Section IV-C, in this order.
pub const CLAIMS: [&str; 7] = [
    "PS-1 rises fastest",
    "PS-1 has the most overshoot",
    "PS-1 oscillates most (longest or no settling)",
    "PS-3 rises slowest",
    "PS-3 has the least overshoot",
    "PS-2 has the lowest mean squared error",
    "PS-2 has the lowest settling time",
];

/// Summary of one flight in a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub mse: f64,
    pub overshoot: f64,
    pub rise_time: Option<f64>,
    pub settling_time: Option<f64>,
}

impl From<&FlightMetrics> for Summary {
    fn from(m: &FlightMetrics) -> Self {
        Summary {
            mse: m.mse,
            overshoot: m.overshoot,
            rise_time: m.rise_time,
            settling_time: m.settling_time,
        }
    }
}

/// One gain set of a sweep: the three flights' summaries (or the error that stopped one) and
/// which claims hold.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    pub gains: FpidGains,
    pub outcome: Result<[Summary; 3], SimError>,
    pub claims: [bool; 7],
}

/// "Never" counts as longer than any time.
fn time_key(t: Option<f64>) -> f64 {
    t.unwrap_or(f64::INFINITY)
}

/// Which claims of Section IV-C hold for the three summaries (strict inequalities).
pub fn claims(s: &[Summary; 3]) -> [bool; 7] {
    let rise = s.map(|x| time_key(x.rise_time));
    let settle = s.map(|x| time_key(x.settling_time));
    let os = s.map(|x| x.overshoot);
    let mse = s.map(|x| x.mse);
    [
        rise[0] < rise[1] && rise[0] < rise[2],
        os[0] > os[1] && os[0] > os[2],
        settle[0] > settle[1] && settle[0] > settle[2],
        rise[2] > rise[0] && rise[2] > rise[1],
        os[2] < os[0] && os[2] < os[1],
        mse[1] < mse[0] && mse[1] < mse[2],
        settle[1] < settle[0] && settle[1] < settle[2],
    ]
}

/// The cartesian product of the given gain values, kp slowest.
pub fn gain_grid(
    kp: &[f64],
    kd: &[f64],
    ka: &[f64],
    kb: &[f64],
) -> Result<Vec<FpidGains>, SimError> {
    let mut out = Vec::with_capacity(kp.len() * kd.len() * ka.len() * kb.len());
    for &p in kp {
        for &d in kd {
            for &a in ka {
                for &b in kb {
                    out.push(FpidGains::new(p, d, a, b)?);
                }
            }
        }
    }
    if out.is_empty() {
        return Err(SimError::InvalidParameter {
            name: "gains".into(),
            value: "[]".into(),
            reason: "the sweep grid is empty".into(),
        });
    }
    Ok(out)
}

fn sweep_one(base: &FlightSpec, gains: FpidGains) -> SweepRow {
    let spec = FlightSpec {
        gains,
        ..base.clone()
    };
    let outcome = reproduce(&spec).map(|v| [0, 1, 2].map(|i| Summary::from(&v[i].2.metrics)));
    let claims = outcome.as_ref().map_or([false; 7], claims);
    SweepRow {
        gains,
        outcome,
        claims,
    }
}

/// Fly the three settings for every gain set, on every core (`parallel`) or one. Each flight is
/// deterministic and independent, and rayon's `collect` keeps the order, so both give
/// identical rows.
pub fn sweep(base: &FlightSpec, grid: &[FpidGains], parallel: bool) -> Vec<SweepRow> {
    if parallel {
        grid.par_iter().map(|&g| sweep_one(base, g)).collect()
    } else {
        grid.iter().map(|&g| sweep_one(base, g)).collect()
    }
}

/// Fraction of rows where each claim holds, and where all of them hold together.
pub fn claim_fractions(rows: &[SweepRow]) -> ([f64; 7], f64) {
    let n = rows.len().max(1) as f64;
    let mut f = [0.0; 7];
    for r in rows {
        for (fi, &c) in f.iter_mut().zip(&r.claims) {
            *fi += c as u8 as f64 / n;
        }
    }
    let all = rows.iter().filter(|r| r.claims.iter().all(|&c| c)).count() as f64 / n;
    (f, all)
}

#[cfg(test)]
mod tests;
