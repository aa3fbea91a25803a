//! What calibration searches and how it runs: the box of the gains and the speed, the
//! reference types, the stated list of metric definitions, the options, and a setup.
use crate::check;
use crate::control::FpidGains;
use crate::error::{Expected, ParamError};
use crate::reference::ReferenceKind;
use crate::sim::metrics::{ErrorKind, MetricSpec, TimeOrigin};
use crate::sim::study::spec::FlightSpec;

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

/// A reference type calibration may choose: steps, or lines at a speed from
/// [`CalibrationSpace::speed`].
pub type ReferenceChoice = crate::reference::ReferenceShape;

/// How the input scalings `kp`, `kd` are set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scales {
    /// Searched over [`CalibrationSpace::kp`] and [`CalibrationSpace::kd`] with the rest.
    Searched,
    /// Fixed a priori by the paper's normalisation of `e` and `de` onto \[-1, 1\] (Section
    /// III): `kp = 1 / error_range` and `kd = 1 / speed`, the line reference's speed being
    /// the largest reference velocity of the course (`de = v* - v` is `speed` where a leg
    /// starts from a hover and `-speed` where it stops). Only line references: a step has
    /// no finite reference velocity to normalise `de` by.
    Normalised {
        /// The largest position error the course asks for \[m\]: its largest step.
        error_range: f64,
    },
}

impl Scales {
    /// The names [`FromStr`](std::str::FromStr) accepts.
    pub const NAMES: &'static [&'static str] = &["searched", "normalised"];

    /// `"searched"` or `"normalised"`.
    pub fn name(self) -> &'static str {
        match self {
            Scales::Searched => "searched",
            Scales::Normalised { .. } => "normalised",
        }
    }
}

/// The largest step of the paper's course, eq. (22): the 10 m legs in y \[m\].
pub const PAPER_ERROR_RANGE: f64 = 10.0;

impl std::str::FromStr for Scales {
    type Err = crate::error::UnknownName;

    /// `"searched"`, or `"normalised"` over the paper's course ([`PAPER_ERROR_RANGE`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "searched" => Ok(Scales::Searched),
            "normalised" => Ok(Scales::Normalised {
                error_range: PAPER_ERROR_RANGE,
            }),
            _ => Err(crate::error::UnknownName::one_of(s, Self::NAMES)),
        }
    }
}

/// What flies each column of Table II.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// The DI-IT2-FPID (Fig. 2) at the column's FOU.
    Fuzzy,
    /// Its linear null: the PID with the fuzzy PID's small-signal gains at the column's FOU
    /// ([`crate::sim::study::linear_null_axis`]), so that the FOU acts only through the
    /// slope of the map at the origin (eq. (18)).
    LinearNull,
}

/// What calibration searches: ranges `(lo, hi)` (searched on a log scale, `0 < lo < hi`),
/// and the problem: which scalings are searched, which FOU flies each column of Table II,
/// which controller, and which columns are fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSpace {
    /// Searched or a-priori input scalings.
    pub scales: Scales,
    /// `alpha1 = alpha2` flown for the columns PS-1, PS-2, PS-3 (the paper's 0.3, 0.5, 0.9;
    /// a permutation of them tests whether the labels matter).
    pub alphas: [f64; 3],
    /// The controller flown.
    pub model: Model,
    /// The columns whose entries enter the objective (the claims of Section IV-C compare
    /// columns and count only when all three are fitted; PS-1's settling penalty only when
    /// PS-1 is).
    pub fit: [bool; 3],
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
            scales: Scales::Searched,
            alphas: PAPER_ALPHAS,
            model: Model::Fuzzy,
            fit: [true; 3],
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

/// The paper's `alpha1 = alpha2` of PS-1, PS-2, PS-3.
pub const PAPER_ALPHAS: [f64; 3] = [
    crate::sim::study::PAPER_SETTINGS[0].alpha,
    crate::sim::study::PAPER_SETTINGS[1].alpha,
    crate::sim::study::PAPER_SETTINGS[2].alpha,
];

impl CalibrationSpace {
    /// The a-priori normalised problem: `kp = 1/10 m`, `kd = 1 / speed`
    /// ([`Scales::Normalised`]), line references only, and the first row read as the RMS
    /// error in metres (the paper prints "Mean squared error, \[m\]": its unit is that of
    /// a root mean square), so the 12 definitions `*/rms/*/*` of [`metric_choices`].
    pub fn normalised() -> Self {
        CalibrationSpace {
            scales: Scales::Normalised {
                error_range: PAPER_ERROR_RANGE,
            },
            references: vec![ReferenceChoice::Line],
            metrics: metric_choices()
                .into_iter()
                .filter(|m| m.spec.error == ErrorKind::Rms)
                .collect(),
            ..CalibrationSpace::default()
        }
    }
}

/// How calibration runs. Its `Default` is exported to Python as `CALIBRATE_DEFAULTS`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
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
        if let Scales::Normalised { error_range } = self.scales {
            check::positive("error_range", error_range)?;
            if self.references.contains(&ReferenceChoice::Step) {
                let names: Vec<&str> = self.references.iter().map(|r| r.name()).collect();
                return Err(ParamError::custom(
                    "references",
                    names,
                    "must be [\"line\"] with normalised scales (a step has no finite \
                     reference velocity to normalise de by)",
                ));
            }
        }
        for (i, &a) in self.alphas.iter().enumerate() {
            if !(a > 0.0 && a <= 1.0) {
                return Err(ParamError::new(
                    ["alphas[0]", "alphas[1]", "alphas[2]"][i],
                    a,
                    Expected::Custom("must be in (0, 1]".into()),
                ));
            }
        }
        if !self.fit.iter().any(|&f| f) {
            return Err(ParamError::new(
                "fit",
                self.fit,
                Expected::Custom("must fit at least one column".into()),
            ));
        }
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

    /// The box of the searched coordinates (log scale): `kp`, `kd` (unless normalised), `ka`,
    /// `kb`, and a line's speed.
    pub(super) fn bounds(&self, kind: ReferenceChoice) -> (Vec<f64>, Vec<f64>) {
        let mut r = match self.scales {
            Scales::Searched => vec![self.kp, self.kd, self.ka, self.kb],
            Scales::Normalised { .. } => vec![self.ka, self.kb],
        };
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

impl std::str::FromStr for MetricChoice {
    type Err = crate::error::UnknownName;

    /// The definition of [`metric_choices`] named `s`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let choices = metric_choices();
        let n = choices.len();
        let example = choices[0].name.clone();
        choices
            .into_iter()
            .find(|c| c.name == s)
            .ok_or_else(|| crate::error::UnknownName {
                value: s.to_owned(),
                expected: Expected::Custom(
                    format!(
                        "must be a dict of definitions or one of the {n} names of \
                     it2fpid.METRIC_CHOICES (e.g. {example:?})"
                    )
                    .into(),
                ),
            })
    }
}

/// The name of `m` in the stated list ([`metric_choices`]), or "custom".
pub fn metric_name(m: &MetricSpec) -> String {
    metric_choices()
        .into_iter()
        .find(|c| c.spec == *m)
        .map_or_else(|| "custom".to_owned(), |c| c.name)
}

/// The metric definitions as Python sees them: a dict of the keys `metrics=` accepts (plus
/// `name`), accepted back by it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct MetricDefinitions {
    /// Name in the stated list, or `"custom"`.
    pub name: String,
    /// Axes counted, letters of `"xyz"`.
    pub axes: String,
    /// Smallest step counted \[m\].
    pub min_step: f64,
    /// `None`: no upper bound.
    pub max_step: Option<f64>,
    /// Time origin (`"step"` or `"arrival"`).
    pub origin: &'static str,
    /// Rise levels (lo, hi) as fractions of the step.
    pub rise: (f64, f64),
    /// Settling band, a fraction of the step.
    pub band: f64,
    /// The first row of Table II under the definitions (or its relative error, or the error kind's name).
    pub error: &'static str,
    /// Tail for the residual \[s\].
    pub tail: f64,
    /// Divergence factor.
    pub divergence_factor: f64,
    /// Growth factor of a growing oscillation.
    pub growth_factor: f64,
}

impl From<&MetricSpec> for MetricDefinitions {
    fn from(m: &MetricSpec) -> Self {
        MetricDefinitions {
            name: metric_name(m),
            axes: m.axes_name(),
            min_step: m.min_step,
            max_step: Some(m.max_step).filter(|x| x.is_finite()),
            origin: m.origin.name(),
            rise: m.rise,
            band: m.band,
            error: m.error.name(),
            tail: m.tail,
            divergence_factor: m.divergence_factor,
            growth_factor: m.growth_factor,
        }
    }
}

/// The gains and the reference of a setup (`reference` "step" / "line", `speed` None for a
/// step), and the name and the definitions of its metrics.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct SetupReport {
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
    /// The metric definition: its name, or its index in the searched list.
    pub metric: String,
    /// The metric definitions.
    pub definitions: MetricDefinitions,
}

impl SetupReport {
    /// The report of these results.
    pub fn new(g: &FpidGains, kind: ReferenceKind, metrics: &MetricSpec) -> Self {
        SetupReport {
            kp: g.kp,
            kd: g.kd,
            ka: g.ka,
            kb: g.kb,
            reference: kind.shape().name(),
            speed: match kind {
                ReferenceKind::Step => None,
                ReferenceKind::Line { speed } => Some(speed),
            },
            metric: metric_name(metrics),
            definitions: MetricDefinitions::from(metrics),
        }
    }
}
