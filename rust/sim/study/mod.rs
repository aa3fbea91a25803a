//! The case study of Section IV: fly the Y6 with three DI-IT2-FPID position sub-controllers
//! through the eq. (22) waypoints ([`fly`]), compute Table II for PS-1..3 ([`reproduce`]), and
//! sweep gains for the claims of Section IV-C ([`sweep`]); and the paper's future work: tune
//! controllers alike ([`tune`], by Nelder-Mead or IPOP-CMA-ES, [`cmaes`]) and compare them
//! under wind and sensor noise ([`montecarlo`]), and the decisive robustness study: tuning on
//! the expected cost over a disturbance distribution ([`robust_tune`]), the linear null and
//! the pure FOU family ([`linear_null`], [`at_alpha`]), and its statistics
//! ([`ratio_contrast`], [`holm`], [`benjamini_hochberg`]).
//!
//! Every fact of the study is stated here once: the paper's settings, its Table II, the default
//! gains and the default sweep grid. The binding exports them; the CLI and the plots read them.
mod calibrate;
mod changes;
mod cmaes;
mod constants;
mod fly;
mod inputs;
mod montecarlo;
mod optim;
mod robust;
mod spec;
mod stats;
mod sweep;
mod tune;

pub use calibrate::{
    calibrate, calibrate_chain, calibrate_finish, calibrate_profile, calibrate_random,
    calibrate_starts, entries, metric_choices, metric_name, objective, objective_over,
    paper_entries, points_from_bytes, points_to_bytes, random_points, relative_errors, Alternative,
    Calibration, CalibrationOptions, CalibrationReport, CalibrationSpace, Entry, Found,
    MatchReport, MetricChoice, MetricDefinitions, Model, ReferenceChoice, Robustness,
    RobustnessReport, Scales, Scored, Setup, SetupReport, TableRow, CATEGORIES, ENTRIES,
    INFEASIBLE, MAX_BUDGET, PAPER_ALPHAS, PAPER_ERROR_RANGE, ROBUSTNESS_LEVELS,
};
pub use changes::{FlightChanges, Over, WindAt};
pub use cmaes::{cmaes, default_population, CmaesReport, CMAES_SIGMA0};
pub use constants::Constants;
pub use inputs::{input_range, InputRange};
pub use montecarlo::{
    default_contenders, montecarlo, montecarlo_runs, summarise, Contender, ControllerSetting,
    ControllerSpec, ControllerSummary, MonteCarlo, PairedDifference, PerQuantity, Quantity,
    RecordError, Run, RunValues, CONTENDER_NAMES, MAX_FLIGHTS, QUANTITIES,
};
pub use optim::{nelder_mead, Minimum};
pub use robust::{
    at_alpha, evaluate, linear_null, linear_null_axis, realisation, realisations, robust_options,
    robust_tune, run_cost, small_signal_slope, study_base, Class, Evaluated, RobustDesign,
    RobustTuned, Stratum, BREEZE_SPEED, DESIGN_SEED, FAILURE_COST, GUST, OUT_OF_SAMPLE_FIRST,
};
pub use stats::{
    benjamini_hochberg, holm, ratio_contrast, slope_trend, Contrast, Stat, BOOTSTRAP_RESAMPLES,
    CONFIDENCE,
};
pub use tune::{
    flight_cost, tune, tune_chain, tune_finish, tune_over, tuning_cost, Optimiser, Risk, TuneKind,
    TuneOptions, TuneReport, Tuned, FPID_BOX, MAX_TUNE_BUDGET, PID_BOX,
};

pub use fly::{
    fly, fly_all_until, fly_until, fly_with, max_lanes, reproduce, reproduce_until, set_max_lanes,
    stepper, table2, Flight, FlightReport, MetricsReport, PaperFlight, RelativeErrors, Table2Row,
    DEFAULT_LANES,
};
pub use spec::{AxisKind, ControllerKind, Course, FlightSpec, Waypoints, STUDY_ALTITUDE};
pub use sweep::{
    claim_fractions, claims, fractions_of, gain_grid, sweep, Claim, Summary, SweepReport, SweepRow,
    SweepRowReport, MAX_GRID,
};

use crate::control::FpidGains;
use crate::reference::ReferenceKind;
use crate::sim::metrics::{ErrorKind, MetricSpec, TimeOrigin};

/// One of the paper's parameter settings (Section IV-C), `alpha1 = alpha2 = alpha`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    /// "PS-1", "PS-2" or "PS-3".
    pub name: &'static str,
    /// `alpha1 = alpha2`.
    pub alpha: f64,
}

/// The paper's parameter settings (Section IV-C): `alpha1 = alpha2` = 0.3, 0.5, 0.9.
pub const PAPER_SETTINGS: [Setting; 3] = [
    Setting {
        name: "PS-1",
        alpha: 0.3,
    },
    Setting {
        name: "PS-2",
        alpha: 0.5,
    },
    Setting {
        name: "PS-3",
        alpha: 0.9,
    },
];

/// One column of the paper's Table II, as printed (a Python dict of the same keys).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct PaperRow {
    /// "Mean squared error, \[m\]" (a squared error has unit m^2).
    pub mse: f64,
    /// Overshoot \[m\].
    pub overshoot: f64,
    /// Rise time \[s\].
    pub rise_time: f64,
    /// Settling time (5 %) \[s\]; `None` is the paper's "-".
    pub settling_time: Option<f64>,
}

impl PaperRow {
    /// The printed column as a summary of a stable flight (its error the printed first row).
    pub fn summary(&self) -> Summary {
        Summary {
            mse: self.mse,
            error: self.mse,
            overshoot: self.overshoot,
            rise_time: Some(self.rise_time),
            settling_time: self.settling_time,
            stable: true,
        }
    }
}

/// Table II of the paper, PS-1, PS-2, PS-3 in this order.
pub const PAPER_TABLE_II: [PaperRow; 3] = [
    PaperRow {
        mse: 0.777,
        overshoot: 0.405,
        rise_time: 0.80,
        settling_time: None,
    },
    PaperRow {
        mse: 0.748,
        overshoot: 0.069,
        rise_time: 1.18,
        settling_time: Some(1.71),
    },
    PaperRow {
        mse: 0.821,
        overshoot: 0.031,
        rise_time: 3.32,
        settling_time: Some(2.53),
    },
];

/// A named setup of the paper's flight: the gains (the same for PS-1..3), the reference and
/// the metric definitions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// "normalised", "calibrated" or "saturated".
    pub name: &'static str,
    /// The gains.
    pub gains: FpidGains,
    /// Step or line reference.
    pub kind: ReferenceKind,
    /// Name of the metric definition ([`metric_choices`]).
    pub metric: &'static str,
    /// The metric definitions.
    pub metrics: MetricSpec,
}

/// The reproduction's default: the best setup found by `it2fpid calibrate --scales
/// normalised --budget 2000 --seed 0` ([`CalibrationSpace::normalised`]): kp and kd fixed a
/// priori by the paper's normalisation of `e` and `de` onto \[-1, 1\] (`kp = 1/10 m`, the
/// course's largest step; `kd = 1/speed`, its largest reference velocity), the first row read
/// as the RMS error \[m\], ka, kb and the line's speed fitted. The rule: take the
/// calibration's result as it is; CI re-runs that command and checks that it still finds
/// exactly this preset. Its derivative input spans its range (docs/case_study.md).
pub const NORMALISED: Preset = Preset {
    name: "normalised",
    gains: FpidGains {
        kp: 0.1,
        kd: 0.15936086012552486,
        ka: 15.55486850136179,
        kb: 0.19127852003751336,
    },
    kind: ReferenceKind::Line {
        speed: 6.275066532725307,
    },
    metric: "all/rms/10-90/arrival",
    metrics: MetricSpec {
        error: ErrorKind::Rms,
        origin: TimeOrigin::Arrival,
        ..MetricSpec::DEFAULT
    },
};

/// The free fit: the best setup found by `it2fpid calibrate --budget 2000 --seed 0`, every
/// gain searched (CI re-runs that command and checks that it still finds exactly this
/// preset). It degenerates to a single-input loop: kd = 2.7e-4 s/m keeps the derivative
/// input below 5e-4, and kd = 0 moves no Table II entry by 1 % (docs/case_study.md).
pub const CALIBRATED: Preset = Preset {
    name: "calibrated",
    gains: FpidGains {
        kp: 0.14583963424230098,
        kd: 0.00026813886441910575,
        ka: 4.50091078356877,
        kb: 0.025274863935704488,
    },
    kind: ReferenceKind::Line {
        speed: 1.751578287662468,
    },
    metric: "all/rms/0-100/arrival",
    metrics: MetricSpec {
        error: ErrorKind::Rms,
        rise: (0.0, 1.0),
        origin: TimeOrigin::Arrival,
        ..MetricSpec::DEFAULT
    },
};

/// The first reproduction setup, kept as a result: gains kp = 1, kd = 0.2, ka = 8,
/// kb = 1, chosen from the first sweep grid (the one gain set of 400 where all seven claims
/// held), step reference, the default metric definitions. With kp = 1 the error input
/// saturates over most of every step, so the FOU acts only in the last centimetres and the
/// three settings fly almost alike.
pub const SATURATED: Preset = Preset {
    name: "saturated",
    gains: FpidGains {
        kp: 1.0,
        kd: 0.2,
        ka: 8.0,
        kb: 1.0,
    },
    kind: ReferenceKind::Step,
    metric: "all/mse/10-90/step",
    metrics: MetricSpec::DEFAULT,
};

/// Every preset; the first is the default.
pub const PRESETS: [Preset; 3] = [NORMALISED, CALIBRATED, SATURATED];

/// Their names, in the same order.
pub const PRESET_NAMES: [&str; 3] = [PRESETS[0].name, PRESETS[1].name, PRESETS[2].name];

impl Preset {
    /// The preset named `name`.
    pub fn by_name(name: &str) -> Option<&'static Preset> {
        PRESETS.iter().find(|p| p.name == name)
    }
}

impl std::str::FromStr for Preset {
    type Err = crate::error::UnknownName;

    /// One of [`PRESET_NAMES`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Preset::by_name(s)
            .copied()
            .ok_or_else(|| crate::error::UnknownName::one_of(s, &PRESET_NAMES))
    }
}

/// Gains used by the reproduction unless others are given: the default preset's.
pub const DEFAULT_GAINS: FpidGains = PRESETS[0].gains;

/// `(kp, ki, kd)` of the PID baseline when none are given: a pure proportional law.
pub const DEFAULT_PID_GAINS: (f64, f64, f64) = (1.0, 0.0, 0.0);

/// The values of each gain a sweep combines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepGrid<'a> {
    /// Values of `kp`.
    pub kp: &'a [f64],
    /// Values of `kd`.
    pub kd: &'a [f64],
    /// Values of `ka`.
    pub ka: &'a [f64],
    /// Values of `kb`.
    pub kb: &'a [f64],
}

/// The factors of each gain of a preset that the default sweep combines (kp, kd, ka, kb):
/// 5 x 5 x 4 x 4 = 400 gain sets from half to twice each gain.
pub const SWEEP_FACTORS: [&[f64]; 4] = [
    &[0.5, 0.71, 1.0, 1.41, 2.0],
    &[0.5, 0.71, 1.0, 1.41, 2.0],
    &[0.5, 0.75, 1.0, 1.5],
    &[0.5, 0.75, 1.0, 1.5],
];

/// The default sweep's values of kp, kd, ka, kb around `gains` ([`SWEEP_FACTORS`]).
pub fn sweep_values(gains: FpidGains) -> [Vec<f64>; 4] {
    let g = [gains.kp, gains.kd, gains.ka, gains.kb];
    std::array::from_fn(|i| SWEEP_FACTORS[i].iter().map(|f| f * g[i]).collect())
}

/// The claims of Section IV-C, in the order of [`Claim::ALL`].
pub const CLAIMS: [&str; 7] = {
    let mut out = [""; 7];
    let mut i = 0;
    while i < 7 {
        out[i] = Claim::ALL[i].name();
        i += 1;
    }
    out
};

/// An ordered dict of named values: the Python form of the core's per-setting, per-entry and
/// per-claim arrays (keys `PS-1`.., `TABLE_ENTRIES`, `CLAIMS`).
pub struct Named<T>(pub Vec<(&'static str, T)>);

impl<T> Named<T> {
    /// `values` under `names`, in order.
    pub fn of<const N: usize>(names: [&'static str; N], values: [T; N]) -> Self {
        Named(names.into_iter().zip(values).collect())
    }
}

#[cfg(feature = "python")]
impl<'py, T: pyo3::IntoPyObject<'py>> pyo3::IntoPyObject<'py> for Named<T> {
    type Target = pyo3::types::PyDict;
    type Output = pyo3::Bound<'py, pyo3::types::PyDict>;
    type Error = pyo3::PyErr;

    fn into_pyobject(self, py: pyo3::Python<'py>) -> pyo3::PyResult<Self::Output> {
        use pyo3::types::PyDictMethods;
        let d = pyo3::types::PyDict::new(py);
        for (k, v) in self.0 {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
}

/// The names of PS-1..3.
pub const SETTING_NAMES: [&str; 3] = [
    PAPER_SETTINGS[0].name,
    PAPER_SETTINGS[1].name,
    PAPER_SETTINGS[2].name,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_preset_names_its_metric_definitions() {
        let choices = metric_choices();
        for p in PRESETS {
            let c = choices.iter().find(|c| c.name == p.metric).expect(p.metric);
            assert_eq!(c.spec, p.metrics, "{}", p.name);
            assert_eq!(Preset::by_name(p.name), Some(&p));
        }
        assert_eq!(DEFAULT_GAINS, PRESETS[0].gains);
        // the normalised preset's scalings are its rule's, to the bit
        assert_eq!(NORMALISED.gains.kp, 1.0 / PAPER_ERROR_RANGE);
        let ReferenceKind::Line { speed } = NORMALISED.kind else {
            panic!("the normalised preset flies a line")
        };
        assert_eq!(NORMALISED.gains.kd, 1.0 / speed);
    }

    #[test]
    fn named_choices_parse_their_names_and_name_the_rest() {
        use crate::reference::ReferenceShape;
        for p in PRESETS {
            assert_eq!(p.name.parse::<Preset>(), Ok(p));
        }
        for (i, n) in ReferenceShape::NAMES.iter().enumerate() {
            assert_eq!(
                n.parse::<ReferenceShape>().unwrap().name(),
                ReferenceShape::NAMES[i]
            );
        }
        assert_eq!("pid".parse(), Ok(ControllerKind::Pid));
        let e = "lqr"
            .parse::<ControllerKind>()
            .unwrap_err()
            .named("controller");
        assert_eq!(
            e.to_string(),
            "invalid controller = \"lqr\": must be one of [\"fpid\", \"pid\"]"
        );
    }

    #[test]
    fn claims_and_entries_are_named_in_their_order() {
        assert_eq!(CLAIMS[5], Claim::Ps2LowestError.name());
        assert_eq!(Claim::ALL.map(|c| c as usize), [0, 1, 2, 3, 4, 5, 6]);
        assert_eq!(Entry::ALL.map(|e| e as usize), std::array::from_fn(|i| i));
        assert_eq!(Entry::at(TableRow::SettlingTime, 0), None);
        assert_eq!(
            Entry::at(TableRow::SettlingTime, 1).map(Entry::name),
            Some("PS-2 settling_time")
        );
        assert_eq!(ENTRIES[9], "PS-2 settling_time");
    }
}
