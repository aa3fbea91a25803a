//! The decisive robustness study (its protocol is in `docs/robustness.md`): controllers tuned
//! alike on the expected cost over a stated disturbance distribution D, and compared on fresh
//! realisations of it.
//!
//! **D**: four strata of equal weight ([`Stratum`]), each with the consumer sensors without
//! the GNSS bias, the navigation filter, and the wind turned about the vertical by an angle
//! drawn for each realisation. Realisation `i` of stratum `h` is run `h 2^32 + i` of
//! [`DESIGN_SEED`] (so the strata, the in-sample realisations `0..K/4` and the out-of-sample
//! ones from [`OUT_OF_SAMPLE_FIRST`] never share a random stream), flown on the study model
//! ([`FlightSpec::study_model`]) of the `calibrated` preset's course.
//!
//! **Cost of a flight**: `RMS error + 1 x mean overshoot` \[m\], [`FAILURE_COST`] for a
//! flight that ends early ([`super::flight_cost`] with `failure_cost`).
use nalgebra::Vector3;
use rayon::prelude::*;

use super::montecarlo::{Contender, ControllerSetting, Run};
use super::spec::{AxisKind, FlightSpec};
use super::tune::{tune_over, Optimiser, Risk, TuneKind, TuneOptions, Tuned};
use super::{CALIBRATED, PAPER_SETTINGS};
use crate::control::FpidGains;
use crate::error::{Expected, ParamError};
use crate::fuzzy::Fou;
use crate::sim::error::FlightError;
use crate::sim::Cancel;
use crate::uav::wind::{Dryden, Gust, Intensity};
use crate::uav::{Noise, Wind};

/// The cost of a flight that ends early \[m\]: the length of the course's long leg.
pub const FAILURE_COST: f64 = 10.0;

/// The design of the decisive study as its protocol states it (`docs/robustness.md`): the
/// realisations of each stratum a tuning flies (in sample) and an evaluation flies (out of
/// sample), a tuning's budget of flights and a contrast's bootstrap resamples. The defaults
/// of the study's functions and of `it2fpid.decisive.Design`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct RobustDesign {
    /// In-sample realisations per stratum.
    pub per_stratum_in: usize,
    /// Out-of-sample realisations per stratum.
    pub per_stratum_out: usize,
    /// Flights of a tuning.
    pub budget: usize,
    /// Bootstrap resamples of a contrast.
    pub resamples: usize,
}

impl RobustDesign {
    /// The protocol's design.
    pub const PROTOCOL: RobustDesign = RobustDesign {
        per_stratum_in: 4,
        per_stratum_out: 75,
        budget: 200,
        resamples: 10_000,
    };
}

/// The seed of every realisation of D.
pub const DESIGN_SEED: u64 = 20_261_224;

/// Index of the first out-of-sample realisation of a stratum.
pub const OUT_OF_SAMPLE_FIRST: u64 = 1 << 20;

/// Runs set aside for each stratum (`2^32`: the run index stays far below
/// [`crate::sim::disturbance::MAX_RUN`]).
const STRATUM_RUNS: u64 = 1 << 32;

/// The mean wind of the `breeze` stratum \[m/s\].
pub const BREEZE_SPEED: f64 = 4.0;

/// The bump gust of the `gust` stratum: amplitude \[m/s\] along the mean wind, length \[m\],
/// start \[s\].
pub const GUST: (f64, f64, f64) = (4.0, 30.0, 25.0);

/// A stratum of D.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stratum {
    /// No wind.
    Calm,
    /// Mean [`BREEZE_SPEED`], light Dryden turbulence at the course's height carried at it.
    Breeze,
    /// The standard light wind at the course's height (MIL-F-8785C) with its turbulence.
    Light,
    /// `Light` plus a 1-cosine bump gust ([`GUST`]) along the mean wind.
    Gust,
}

impl Stratum {
    /// The strata, in order.
    pub const ALL: [Stratum; 4] = [
        Stratum::Calm,
        Stratum::Breeze,
        Stratum::Light,
        Stratum::Gust,
    ];
    /// Their names.
    pub const NAMES: [&'static str; 4] = ["calm", "breeze", "light", "gust"];

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The wind of this stratum at `altitude` \[m\], along x before the random turn.
    pub fn wind(self, altitude: f64) -> Result<Wind, ParamError> {
        let light = || -> Result<Wind, ParamError> {
            Ok(Wind {
                random_direction: true,
                ..Wind::of_intensity(Intensity::Light, altitude, Vector3::x())?
            })
        };
        Ok(match self {
            Stratum::Calm => Wind::default(),
            Stratum::Breeze => Wind {
                mean: Vector3::x() * BREEZE_SPEED,
                turbulence: Some(Dryden::low_altitude(
                    BREEZE_SPEED,
                    altitude,
                    Intensity::Light,
                    None,
                    None,
                )?),
                gusts: Vec::new(),
                random_direction: true,
            },
            Stratum::Light => light()?,
            Stratum::Gust => {
                let mut w = light()?;
                let (amplitude, length, start) = GUST;
                w.gusts.push(Gust {
                    amplitude: Vector3::x() * amplitude,
                    length,
                    start,
                    airspeed: w.mean.norm(),
                    symmetric: true,
                });
                w
            }
        })
    }
}

/// The flight of the study before a controller or a realisation is set: the `calibrated`
/// preset's course, reference and metric definitions on the study model, with the consumer
/// sensors without the GNSS bias.
pub fn study_base() -> FlightSpec {
    let mut base = FlightSpec::study();
    base.disturbance.noise = Noise {
        position_bias: 0.0,
        ..Noise::CONSUMER
    };
    base.disturbance.seed = DESIGN_SEED;
    base
}

/// Realisation `index` of `stratum` on `base` (its wind and run replaced).
pub fn realisation(
    base: &FlightSpec,
    stratum: Stratum,
    index: u64,
) -> Result<FlightSpec, ParamError> {
    if index >= STRATUM_RUNS {
        return Err(ParamError::new(
            "index",
            index,
            Expected::IntegerIn(0, STRATUM_RUNS - 1),
        ));
    }
    let mut spec = base.clone();
    spec.disturbance.wind = stratum.wind(base.course.start_altitude())?;
    spec.disturbance.run = stratum as u64 * STRATUM_RUNS + index;
    Ok(spec)
}

/// `per_stratum` realisations of each stratum from index `first`, stratum-major, with their
/// strata.
pub fn realisations(
    base: &FlightSpec,
    per_stratum: usize,
    first: u64,
) -> Result<(Vec<FlightSpec>, Vec<usize>), ParamError> {
    if per_stratum == 0 || per_stratum > 1 << 16 {
        return Err(ParamError::new(
            "per_stratum",
            per_stratum,
            Expected::IntegerIn(1, 1 << 16),
        ));
    }
    let mut specs = Vec::with_capacity(4 * per_stratum);
    let mut strata = Vec::with_capacity(4 * per_stratum);
    for h in Stratum::ALL {
        for i in 0..per_stratum as u64 {
            specs.push(realisation(base, h, first + i)?);
            strata.push(h as usize);
        }
    }
    Ok((specs, strata))
}

/// A class of controllers the study tunes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// The DI-IT2-FPID at one of the paper's settings (0, 1, 2: PS-1..3).
    Paper(usize),
    /// The DI-IT2-FPID with alpha free in `[0.05, 1]`.
    It2,
    /// The type-1 fuzzy PID (alpha 1).
    T1,
    /// The PID.
    Pid,
}

impl Class {
    /// The classes, in the order of the study.
    pub const ALL: [Class; 6] = [
        Class::Paper(0),
        Class::Paper(1),
        Class::Paper(2),
        Class::It2,
        Class::T1,
        Class::Pid,
    ];
    /// Their names.
    pub const NAMES: [&'static str; 6] = ["PS-1", "PS-2", "PS-3", "IT2", "T1", "PID"];

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Class::Paper(i) => PAPER_SETTINGS[i].name,
            Class::It2 => "IT2",
            Class::T1 => "T1",
            Class::Pid => "PID",
        }
    }

    /// What is tuned and its start: the `calibrated` gains (alpha 0.5 for `IT2`), the PID
    /// from `(1, 0, 0)`.
    pub fn start(self) -> (TuneKind, Contender) {
        let fuzzy = |alpha: f64| Contender {
            name: self.name().to_string(),
            axis: AxisKind::Fuzzy,
            fou: Fou::new_unchecked(alpha, alpha),
            gains: CALIBRATED.gains,
            system: None,
        };
        match self {
            Class::Paper(i) => {
                let a = PAPER_SETTINGS[i].alpha;
                (TuneKind::Fuzzy { alpha: Some(a) }, fuzzy(a))
            }
            Class::It2 => (TuneKind::Fuzzy { alpha: None }, fuzzy(0.5)),
            Class::T1 => (TuneKind::Fuzzy { alpha: Some(1.0) }, fuzzy(1.0)),
            Class::Pid => {
                let (kp, ki, kd) = super::DEFAULT_PID_GAINS;
                (TuneKind::Pid, Contender::pid(self.name(), kp, ki, kd))
            }
        }
    }
}

impl std::str::FromStr for Class {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Class::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| crate::error::UnknownName::one_of(s, &Class::NAMES))
    }
}

/// The tuning options of the study: IPOP-CMA-ES, one chain, `budget` evaluations of the
/// cost by `risk`, failures at [`FAILURE_COST`].
pub fn robust_options(budget: usize, seed: u64, risk: Risk) -> TuneOptions {
    TuneOptions {
        budget,
        seed,
        chains: 1,
        optimiser: Optimiser::Cmaes,
        risk,
        failure_cost: Some(FAILURE_COST),
        ..TuneOptions::default()
    }
}

/// Tune `class` on the in-sample realisations of D (`per_stratum` of each stratum from index
/// 0 on `base`) with `options`.
pub fn robust_tune(
    class: Class,
    base: &FlightSpec,
    per_stratum: usize,
    options: &TuneOptions,
    cancel: &Cancel,
) -> Result<Tuned, FlightError> {
    let (scenarios, _) = realisations(base, per_stratum, 0)?;
    let (kind, start) = class.start();
    tune_over(&scenarios, kind, &start, class.name(), options, cancel)
}

/// A class tuned on the in-sample realisations ([`robust_tune`]), as reported.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct RobustTuned {
    /// The class's name.
    pub class_: &'static str,
    /// The tuning's seed.
    pub seed: u64,
    /// The risk's name ([`Risk::NAMES`]).
    pub risk: String,
    /// The tuned controller.
    pub controller: ControllerSetting,
    /// Its cost over the realisations, by the risk.
    pub cost: f64,
    /// The cost of each realisation's flight.
    pub costs: Vec<f64>,
    /// The cost of the class's starting gains.
    pub initial_cost: f64,
    /// Flights flown.
    pub evaluations: usize,
    /// The best point's coordinates on a bound of the search box.
    pub on_bound: Vec<&'static str>,
}

impl RobustTuned {
    /// The report of `t`, `class` tuned with `seed` by the risk named `risk`.
    pub fn new(class: Class, seed: u64, risk: &str, t: Tuned) -> Self {
        RobustTuned {
            class_: class.name(),
            seed,
            risk: risk.to_owned(),
            controller: t.contender.setting(),
            cost: t.cost,
            costs: t.costs,
            initial_cost: t.initial_cost,
            evaluations: t.evaluations,
            on_bound: t.on_bound,
        }
    }
}

/// Flights of several controllers through the same realisations ([`evaluate`]), as reported:
/// arrays controller-major, `n_controllers * n_realisations` long, a missing statistic NaN.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Evaluated {
    /// The controllers' names.
    pub names: Vec<String>,
    /// The stratum of each realisation.
    pub strata: Vec<usize>,
    /// Each flight's cost ([`run_cost`]).
    pub cost: Vec<f64>,
    /// Whether each flight ended early.
    pub failed: Vec<bool>,
    /// Whether each flight hit the ground.
    pub crashed: Vec<bool>,
    /// Each flight's command rate.
    pub command_rate: Vec<f64>,
    /// Each flight's time at the limits.
    pub saturated_time: Vec<f64>,
}

impl Evaluated {
    /// The report of `runs`, `contenders` flown through realisations of `strata`.
    pub fn new(contenders: &[Contender], strata: Vec<usize>, runs: &[Run]) -> Self {
        Evaluated {
            names: contenders.iter().map(|c| c.name.clone()).collect(),
            strata,
            cost: runs.iter().map(run_cost).collect(),
            failed: runs.iter().map(|r| r.failed.is_some()).collect(),
            crashed: runs.iter().map(|r| r.crashed).collect(),
            command_rate: runs
                .iter()
                .map(|r| r.command_rate.unwrap_or(f64::NAN))
                .collect(),
            saturated_time: runs
                .iter()
                .map(|r| r.saturated_time.unwrap_or(f64::NAN))
                .collect(),
        }
    }
}

/// The cost of a flight of the study from its record.
pub fn run_cost(run: &Run) -> f64 {
    match (run.failed.is_some(), run.error, run.overshoot) {
        (false, Some(e), Some(o)) if (e + o).is_finite() => e + o,
        _ => FAILURE_COST,
    }
}

/// Fly each of `contenders` through each of `scenarios` (contender-major records, run index
/// the realisation's position in `scenarios`).
pub fn evaluate(
    contenders: &[Contender],
    scenarios: &[FlightSpec],
    parallel: bool,
    cancel: &Cancel,
) -> Result<Vec<Run>, FlightError> {
    let n = scenarios.len();
    let one = |k: usize| -> Result<Run, FlightError> {
        let (c, r) = (&contenders[k / n], k % n);
        let spec = c.apply(&scenarios[r]);
        spec.validate()?;
        Run::flown(&c.name, r as u64, &spec, cancel)
    };
    let total = contenders.len() * n;
    let out: Vec<Run> = if parallel {
        (0..total)
            .into_par_iter()
            .map(one)
            .collect::<Result<_, _>>()?
    } else {
        (0..total).map(one).collect::<Result<_, _>>()?
    };
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(out)
}

/// `g = (a + 1/a) / 2`, `a = alpha1 alpha2`: the map's small-signal slope where `e` and `de`
/// share a sign, `phi = g (sigma1 + sigma2)` (eq. (18) divided by `sqrt 2`).
pub fn small_signal_slope(fou: Fou) -> f64 {
    let a = fou.product();
    0.5 * (a + 1.0 / a)
}

/// The linear null of a fuzzy PID on Table I: the PID with its small-signal gains, `P = g (ka
/// kp + kb kd)`, `I = g kb kp`, `D = g ka kd` ([`small_signal_slope`]), named `"<name> null"`.
/// A PID, or a fuzzy PID on a system (whose small-signal gains are not derived), is refused.
pub fn linear_null(c: &Contender) -> Result<Contender, ParamError> {
    if !matches!(c.axis, AxisKind::Fuzzy) || c.system.is_some() {
        return Err(ParamError::custom(
            "controller",
            &c.name,
            "must be a fuzzy PID on Table I (a system's small-signal gains are not derived)",
        ));
    }
    Ok(Contender {
        name: format!("{} null", c.name),
        axis: linear_null_axis(c.fou, c.gains),
        ..Contender::pid("", 0.0, 0.0, 0.0)
    })
}

/// The PID axis of [`linear_null`] for a fuzzy PID with `fou` and `gains`.
pub fn linear_null_axis(fou: Fou, gains: FpidGains) -> AxisKind {
    let g = small_signal_slope(fou);
    let FpidGains { kp, kd, ka, kb } = gains;
    AxisKind::Pid {
        kp: g * (ka * kp + kb * kd),
        ki: g * kb * kp,
        kd: g * ka * kd,
    }
}

/// `c`'s gains at `alpha1 = alpha2 = alpha`; `slope_matched`: `ka`, `kb` divided by
/// [`small_signal_slope`] so that the map's slope at the origin stays that of the type-1 map.
pub fn at_alpha(c: &Contender, alpha: f64, slope_matched: bool) -> Result<Contender, ParamError> {
    if c.system.is_some() {
        return Err(ParamError::custom(
            "alpha",
            alpha,
            "has no meaning for a controller with a system (its sets carry their own FOU)",
        ));
    }
    let fou = Fou::new(alpha, alpha)
        .map_err(|e| ParamError::new("alpha", alpha, Expected::Custom(e.to_string().into())))?;
    let k = if slope_matched {
        1.0 / small_signal_slope(fou)
    } else {
        1.0
    };
    Ok(Contender {
        name: format!(
            "{} alpha {alpha}{}",
            c.name,
            if slope_matched { " matched" } else { "" }
        ),
        axis: AxisKind::Fuzzy,
        fou,
        gains: FpidGains {
            ka: c.gains.ka * k,
            kb: c.gains.kb * k,
            ..c.gains
        },
        system: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{AxisController, AxisOptions, Fpid, Pid};

    #[test]
    fn the_realisations_differ_and_repeat() {
        let base = study_base();
        let (a, strata) = realisations(&base, 2, 0).unwrap();
        assert_eq!(strata, vec![0, 0, 1, 1, 2, 2, 3, 3]);
        let runs: Vec<u64> = a.iter().map(|s| s.disturbance.run).collect();
        let mut unique = runs.clone();
        unique.dedup();
        assert_eq!(unique.len(), 8);
        let (out, _) = realisations(&base, 2, OUT_OF_SAMPLE_FIRST).unwrap();
        assert!(out.iter().all(|s| !runs.contains(&s.disturbance.run)));
        assert!(a[0].disturbance.wind.is_calm());
        assert_eq!(a[7].disturbance.wind.gusts.len(), 1);
        assert!((a[4].disturbance.wind.mean.norm() - 8.5).abs() < 0.1);
        assert_eq!(a[2].disturbance.wind.mean.norm(), BREEZE_SPEED);
        assert_eq!(a[0].disturbance.noise.position_bias, 0.0);
        assert!(realisations(&base, 0, 0).is_err());
    }

    #[test]
    fn the_linear_null_has_the_fuzzy_pids_small_signal_response() {
        // both laws on a small error ramp in the quadrant where e and de share a sign
        for alpha in [0.3, 0.7, 1.0] {
            let gains = FpidGains::new(0.8, 0.3, 2.0, 0.5).unwrap();
            let c = Contender {
                name: "x".into(),
                axis: AxisKind::Fuzzy,
                fou: Fou::new(alpha, alpha).unwrap(),
                gains,
                system: None,
            };
            let AxisKind::Pid { kp, ki, kd } = linear_null(&c).unwrap().axis else {
                panic!()
            };
            let o = AxisOptions::default();
            let mut f = Fpid::new(gains, c.fou, o).unwrap();
            let mut p = Pid::new(kp, ki, kd, o).unwrap();
            let dt = 0.01;
            for k in 1..=50 {
                // e grows at 1e-4 m/s: de = 1e-4, e = 1e-4 t
                let e = 1e-4 * k as f64 * dt;
                let (u, v) = (f.step(e, 1e-4, dt), p.step(e, 1e-4, dt));
                // the integral of de is e only up to the first step's offset
                assert!(
                    (u - v).abs() <= 1e-3 * v.abs() + 1e-12,
                    "{alpha} {k}: {u} {v}"
                );
            }
        }
        let pid = Contender::pid("p", 1.0, 0.0, 0.0);
        assert_eq!(linear_null(&pid).unwrap_err().name, "controller");
    }

    #[test]
    fn slope_matching_keeps_the_type1_slope() {
        let c = Class::T1.start().1;
        let m = at_alpha(&c, 0.3, true).unwrap();
        let g = small_signal_slope(m.fou);
        assert!((m.gains.ka * g - c.gains.ka).abs() < 1e-12 * c.gains.ka);
        assert_eq!(at_alpha(&c, 0.3, false).unwrap().gains, c.gains);
        assert!(at_alpha(&c, 0.0, false).is_err());
        assert_eq!("IT2".parse::<Class>(), Ok(Class::It2));
    }

    #[test]
    fn a_failed_flight_costs_the_failure_cost() {
        let failed = Run::of("PID", 0, Err("diverged".into()));
        assert_eq!(run_cost(&failed), FAILURE_COST);
    }
}
