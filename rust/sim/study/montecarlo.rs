//! Monte Carlo of controllers under wind and sensor noise, paired: run `k` of every controller
//! meets the same realisation (the same turbulence, gusts and sensor errors: the streams of
//! `(seed, k)`, [`crate::sim::disturbance`]), so that differences between controllers are
//! measured on the same disturbances.
//!
//! The unit of work is one flight (controller, run); flights run in parallel on rayon's pool
//! and keep only their metrics (no time series). Each flight is a pure function of its inputs
//! and `(seed, k)`: the result is the same whatever the threads and whatever the number of
//! runs (run `k` of a 10-run study is run `k` of a 1000-run one).
use rayon::prelude::*;

use super::spec::{AxisKind, FlightSpec};
use super::stats::{Stat, CONFIDENCE};
use super::{fly::fly_until, CALIBRATED, DEFAULT_PID_GAINS, PAPER_SETTINGS};
use crate::control::map::MapSystem;
use crate::control::{FpidGains, SystemMap};
use crate::error::{Expected, ParamError};
use crate::fuzzy::Fou;
use crate::random::SplitMix64;
use crate::sim::disturbance::MAX_RUN;
use crate::sim::error::FlightError;
use crate::sim::metrics::{Effort, ErrorKind, FlightMetrics, Instability};
use crate::sim::Cancel;
use crate::uav::{Noise, Wind};

/// One controller of a comparison: a name, the axis law and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Contender {
    /// How results name it ("PS-1", "T1", "PID", or the user's).
    pub name: String,
    /// Fuzzy PID or PID (with its gains).
    pub axis: AxisKind,
    /// FOU of the fuzzy PID (`alpha1 = alpha2 = 1`: the type-1 FPID).
    pub fou: Fou,
    /// Gains of the fuzzy PID.
    pub gains: FpidGains,
    /// A two-input [`crate::fls`] system the fuzzy PID flies in place of Table I (`fou` then
    /// unused); `None`: Table I.
    pub system: Option<SystemMap>,
}

impl Contender {
    /// The DI-IT2-FPID named `name` with `alpha1 = alpha2 = alpha` and `gains`.
    pub fn fuzzy(name: &str, alpha: f64, gains: FpidGains) -> Result<Self, ParamError> {
        Ok(Contender {
            name: name.to_string(),
            axis: AxisKind::Fuzzy,
            fou: Fou::new(alpha, alpha).map_err(|e| {
                ParamError::new("alpha", alpha, Expected::Custom(e.to_string().into()))
            })?,
            gains,
            system: None,
        })
    }

    /// The PID named `name`.
    pub fn pid(name: &str, kp: f64, ki: f64, kd: f64) -> Self {
        Contender {
            name: name.to_string(),
            axis: AxisKind::Pid { kp, ki, kd },
            fou: Fou::type1(),
            gains: CALIBRATED.gains,
            system: None,
        }
    }

    /// `base` flown by this controller.
    pub fn apply(&self, base: &FlightSpec) -> FlightSpec {
        FlightSpec {
            axis: self.axis,
            fou: self.fou,
            gains: self.gains,
            system: self.system.clone(),
            ..base.clone()
        }
    }

    /// The alpha product `alpha1 alpha2` (1 for the type-1 FPID and the PID).
    pub fn alpha(&self) -> f64 {
        match self.axis {
            AxisKind::Fuzzy => self.fou.alpha1(),
            AxisKind::Pid { .. } => 1.0,
        }
    }
}

/// The default field: PS-1..3, the type-1 FPID (all with the `calibrated` preset's gains, on
/// its course: [`FlightSpec::study`]) and the PID.
pub fn default_contenders() -> Vec<Contender> {
    let mut c: Vec<Contender> = PAPER_SETTINGS
        .iter()
        .map(|s| Contender {
            name: s.name.to_string(),
            axis: AxisKind::Fuzzy,
            fou: Fou::new_unchecked(s.alpha, s.alpha),
            gains: CALIBRATED.gains,
            system: None,
        })
        .collect();
    c.push(Contender {
        name: "T1".to_string(),
        axis: AxisKind::Fuzzy,
        fou: Fou::type1(),
        gains: CALIBRATED.gains,
        system: None,
    });
    let (kp, ki, kd) = DEFAULT_PID_GAINS;
    c.push(Contender::pid("PID", kp, ki, kd));
    c
}

/// The names of [`default_contenders`], in order: the controllers a study takes by name.
pub const CONTENDER_NAMES: [&str; 5] = ["PS-1", "PS-2", "PS-3", "T1", "PID"];

impl Contender {
    /// The controller named `name` (one of [`CONTENDER_NAMES`]), the fuzzy ones with `base`'s
    /// gains; another name is an error naming `controllers`.
    pub fn named(name: &str, base: &FlightSpec) -> Result<Contender, ParamError> {
        let i = CONTENDER_NAMES
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| {
                ParamError::formatted(
                    "controllers",
                    format!("{name:?}"),
                    Expected::OneOf(&CONTENDER_NAMES),
                )
            })?;
        let mut c = default_contenders().swap_remove(i);
        if let AxisKind::Fuzzy = c.axis {
            c.gains = base.gains;
        }
        Ok(c)
    }

    /// No two of `contenders` share a name (a summary is keyed by name); else the error names
    /// `controllers[k].name` of the first repeat.
    pub fn check_names(contenders: &[Contender]) -> Result<(), ParamError> {
        for (k, c) in contenders.iter().enumerate() {
            if contenders[..k].iter().any(|d| d.name == c.name) {
                return Err(ParamError::formatted(
                    format!("controllers[{k}].name"),
                    format!("{:?}", c.name),
                    Expected::Custom("must differ from the other controllers' names".into()),
                ));
            }
        }
        Ok(())
    }
}

/// A controller as a caller states it (a dict of `controllers=`, `controller=` of `tune`):
/// every part optional, the defaults filled in one place, [`ControllerSpec::contender`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ControllerSpec {
    /// How results name it; `None`: `controller {k}`.
    pub name: Option<String>,
    /// `"fpid"` (`None`) or `"pid"`.
    pub controller: Option<String>,
    /// `alpha1 = alpha2` of the fuzzy PID; `None`: 1, the type-1 FPID.
    pub alpha: Option<f64>,
    /// Error scale \[1/m\]; `None`: the base flight's.
    pub kp: Option<f64>,
    /// Derivative scale \[s/m\]; `None`: the base flight's.
    pub kd: Option<f64>,
    /// Proportional output \[m/s\]; `None`: the base flight's.
    pub ka: Option<f64>,
    /// Integral output \[m/s^2\]; `None`: the base flight's.
    pub kb: Option<f64>,
    /// `(kp, ki, kd)` of the PID; `None`: [`DEFAULT_PID_GAINS`].
    pub pid_gains: Option<(f64, f64, f64)>,
    /// The fuzzy PID's [`crate::fls`] system in place of Table I (`alpha` then not given);
    /// `None`: Table I.
    pub system: Option<SystemMap>,
}

impl ControllerSpec {
    /// The controller, item `k` of a study's list named `what` (`controllers[k]`), over
    /// `base`'s gains and axis options; validated, parameters named `what.key`.
    pub fn contender(
        &self,
        what: &str,
        k: usize,
        base: &FlightSpec,
    ) -> Result<Contender, ParamError> {
        let name = self
            .name
            .clone()
            .unwrap_or_else(|| format!("controller {k}"));
        let prefixed = |e: ParamError| e.prefixed(&format!("{what}."));
        match self.controller.as_deref().unwrap_or("fpid") {
            "fpid" => {
                let g = base.gains;
                let gains = FpidGains {
                    kp: self.kp.unwrap_or(g.kp),
                    kd: self.kd.unwrap_or(g.kd),
                    ka: self.ka.unwrap_or(g.ka),
                    kb: self.kb.unwrap_or(g.kb),
                };
                FpidGains::new(gains.kp, gains.kd, gains.ka, gains.kb).map_err(prefixed)?;
                if let (Some(a), Some(_)) = (self.alpha, &self.system) {
                    return Err(prefixed(ParamError::custom(
                        "alpha",
                        a,
                        "has no meaning with a system (its sets carry their own FOU)",
                    )));
                }
                let mut c =
                    Contender::fuzzy(&name, self.alpha.unwrap_or(1.0), gains).map_err(prefixed)?;
                c.system = self.system.clone();
                Ok(c)
            }
            "pid" if self.system.is_some() => Err(ParamError::formatted(
                format!("{what}.system"),
                "a fuzzy system".into(),
                Expected::Custom("is flown by the fuzzy PID only, not by the PID".into()),
            )),
            "pid" => {
                let (a, b, c) = self.pid_gains.unwrap_or(DEFAULT_PID_GAINS);
                crate::control::Pid::new(a, b, c, base.options).map_err(prefixed)?;
                Ok(Contender::pid(&name, a, b, c))
            }
            other => Err(ParamError::formatted(
                format!("{what}.controller"),
                format!("{other:?}"),
                Expected::OneOf(&["fpid", "pid"]),
            )),
        }
    }
}

/// Most flights one Monte Carlo may fly (controllers x runs).
pub const MAX_FLIGHTS: usize = 10_000_000;

/// A quantity summarised per controller. Under sensor noise the growing-oscillation test of
/// [`Quantity::Stable`] also flags a vehicle that wanders after a drifting GNSS bias, so the
/// breakdown of a controller under disturbances is read from [`Quantity::Bounded`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// The metric spec's error \[m, or m^2 for the MSE\].
    Error,
    /// The mean overshoot over the counted steps \[m\].
    Overshoot,
    /// The largest tracking error \[m\].
    MaxError,
    /// The mean rise time over the steps that rose \[s\].
    RiseTime,
    /// The mean settling time over the steps that settled \[s\].
    SettlingTime,
    /// 1 stable, 0 not: the metric spec's test (a growing oscillation or an error bound).
    Stable,
    /// 1 when the flight completed with its tracking error within the spec's error bound.
    Bounded,
    /// The RMS rate of the rotor-speed commands \[rad/s^2\] ([`mod@crate::sim::metrics::effort`]).
    CommandRate,
    /// The time at a rotor-speed or tilt limit \[s\] ([`mod@crate::sim::metrics::effort`]).
    SaturatedTime,
}

impl Quantity {
    /// Every quantity, in the order of the results.
    pub const ALL: [Quantity; 9] = [
        Quantity::Error,
        Quantity::Overshoot,
        Quantity::MaxError,
        Quantity::RiseTime,
        Quantity::SettlingTime,
        Quantity::Stable,
        Quantity::Bounded,
        Quantity::CommandRate,
        Quantity::SaturatedTime,
    ];

    /// Its key in the results.
    pub const fn name(self) -> &'static str {
        match self {
            Quantity::Error => "error",
            Quantity::Overshoot => "overshoot",
            Quantity::MaxError => "max_error",
            Quantity::RiseTime => "rise_time",
            Quantity::SettlingTime => "settling_time",
            Quantity::Stable => "stable",
            Quantity::Bounded => "bounded",
            Quantity::CommandRate => "command_rate",
            Quantity::SaturatedTime => "saturated_time",
        }
    }

    /// Its unit when the error is measured as `error`.
    pub fn unit(self, error: ErrorKind) -> &'static str {
        match self {
            Quantity::Error if error == ErrorKind::Mse => "m^2",
            Quantity::Error | Quantity::Overshoot | Quantity::MaxError => "m",
            Quantity::RiseTime | Quantity::SettlingTime | Quantity::SaturatedTime => "s",
            Quantity::Stable | Quantity::Bounded => "1",
            Quantity::CommandRate => "rad/s^2",
        }
    }

    /// Its place in [`Quantity::ALL`] (the bootstrap streams are numbered by it).
    fn index(self) -> usize {
        self as usize
    }
}

/// The names of `Quantity::ALL`, in order.
pub const QUANTITIES: [&str; 9] = {
    let mut names = [""; 9];
    let mut i = 0;
    while i < names.len() {
        names[i] = Quantity::ALL[i].name();
        i += 1;
    }
    names
};

/// One value per [`Quantity`], by name (a dict keyed by [`QUANTITIES`] in Python).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
#[allow(missing_docs)]
pub struct PerQuantity<T> {
    pub error: T,
    pub overshoot: T,
    pub max_error: T,
    pub rise_time: T,
    pub settling_time: T,
    pub stable: T,
    pub bounded: T,
    pub command_rate: T,
    pub saturated_time: T,
}

impl<T> PerQuantity<T> {
    /// `f` of every quantity.
    pub fn from_fn(mut f: impl FnMut(Quantity) -> T) -> Self {
        PerQuantity {
            error: f(Quantity::Error),
            overshoot: f(Quantity::Overshoot),
            max_error: f(Quantity::MaxError),
            rise_time: f(Quantity::RiseTime),
            settling_time: f(Quantity::SettlingTime),
            stable: f(Quantity::Stable),
            bounded: f(Quantity::Bounded),
            command_rate: f(Quantity::CommandRate),
            saturated_time: f(Quantity::SaturatedTime),
        }
    }

    /// The value of `q`.
    pub fn get(&self, q: Quantity) -> &T {
        match q {
            Quantity::Error => &self.error,
            Quantity::Overshoot => &self.overshoot,
            Quantity::MaxError => &self.max_error,
            Quantity::RiseTime => &self.rise_time,
            Quantity::SettlingTime => &self.settling_time,
            Quantity::Stable => &self.stable,
            Quantity::Bounded => &self.bounded,
            Quantity::CommandRate => &self.command_rate,
            Quantity::SaturatedTime => &self.saturated_time,
        }
    }
}

/// A controller as a setting (a `controllers=` item in Python, which reads it back).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
#[allow(missing_docs)]
pub enum ControllerSetting {
    /// A fuzzy PID, `controller` "fpid", `alpha1 = alpha2 = alpha`, its gains.
    Fuzzy {
        name: String,
        controller: &'static str,
        alpha: f64,
        kp: f64,
        kd: f64,
        ka: f64,
        kb: f64,
    },
    /// A fuzzy PID on an [`crate::fls`] system, `controller` "fpid", its gains and system.
    System {
        name: String,
        controller: &'static str,
        system: MapSystem,
        kp: f64,
        kd: f64,
        ka: f64,
        kb: f64,
    },
    /// A PID, `controller` "pid", `pid_gains` `(kp, ki, kd)`.
    Pid {
        name: String,
        controller: &'static str,
        pid_gains: (f64, f64, f64),
    },
}

impl Contender {
    /// This controller as a setting.
    pub fn setting(&self) -> ControllerSetting {
        match (self.axis, &self.system) {
            (AxisKind::Fuzzy, Some(system)) => ControllerSetting::System {
                name: self.name.clone(),
                controller: "fpid",
                system: system.system().clone(),
                kp: self.gains.kp,
                kd: self.gains.kd,
                ka: self.gains.ka,
                kb: self.gains.kb,
            },
            (AxisKind::Fuzzy, None) => ControllerSetting::Fuzzy {
                name: self.name.clone(),
                controller: "fpid",
                alpha: self.fou.alpha1(),
                kp: self.gains.kp,
                kd: self.gains.kd,
                ka: self.gains.ka,
                kb: self.gains.kb,
            },
            (AxisKind::Pid { kp, ki, kd }, _) => ControllerSetting::Pid {
                name: self.name.clone(),
                controller: "pid",
                pid_gains: (kp, ki, kd),
            },
        }
    }
}

/// One flight of a Monte Carlo: its `Quantity` values, or why it ended early (a
/// divergence). The record that travels between processes ([`Run::to_bytes`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Run {
    /// Name of the controller.
    pub controller: String,
    /// Run index `k` (the realisation).
    pub run: u64,
    /// `Quantity::Error`; `None` for a failed flight (and so on below).
    pub error: Option<f64>,
    /// `Quantity::Overshoot`.
    pub overshoot: Option<f64>,
    /// `Quantity::MaxError`.
    pub max_error: Option<f64>,
    /// `Quantity::RiseTime`; `None` too when no step rose.
    pub rise_time: Option<f64>,
    /// `Quantity::SettlingTime`; `None` too when no step settled.
    pub settling_time: Option<f64>,
    /// `Quantity::Stable`; a failed flight is unstable.
    pub stable: bool,
    /// `Quantity::Bounded`; a failed flight is not.
    pub bounded: bool,
    /// `Quantity::CommandRate`.
    pub command_rate: Option<f64>,
    /// `Quantity::SaturatedTime`.
    pub saturated_time: Option<f64>,
    /// Whether the flight ended on the ground (a failed flight).
    pub crashed: bool,
    /// What the metric spec's stability test found, if anything.
    pub instability: Option<String>,
    /// Why the flight stopped early, if it did.
    pub failed: Option<String>,
}

impl Run {
    /// Run `run` of `controller`, flown to `metrics` or failed with a message.
    pub fn of(
        controller: &str,
        run: u64,
        outcome: Result<(&FlightMetrics, &Effort), String>,
    ) -> Run {
        let controller = controller.to_string();
        match outcome {
            Ok((m, e)) => Run {
                controller,
                run,
                error: Some(m.error),
                overshoot: Some(m.overshoot),
                max_error: Some(m.max_error),
                rise_time: m.rise_time,
                settling_time: m.settling_time,
                stable: m.instability.is_none(),
                bounded: !matches!(m.instability, Some(Instability::ErrorBound { .. })),
                command_rate: Some(e.command_rate),
                saturated_time: Some(e.saturated_time),
                crashed: false,
                instability: m.instability.as_ref().map(ToString::to_string),
                failed: None,
            },
            Err(message) => Run {
                controller,
                run,
                error: None,
                overshoot: None,
                max_error: None,
                rise_time: None,
                settling_time: None,
                stable: false,
                bounded: false,
                command_rate: None,
                saturated_time: None,
                crashed: false,
                instability: Some("the flight failed".to_string()),
                failed: Some(message),
            },
        }
    }

    /// Fly `spec` as run `run` of `controller`: its record, a divergence (or a crash on the
    /// ground) recorded as a failed flight; any other error (an interruption) returned.
    pub fn flown(
        controller: &str,
        run: u64,
        spec: &FlightSpec,
        cancel: &Cancel,
    ) -> Result<Run, FlightError> {
        match fly_until(spec, &|| cancel.is_cancelled()) {
            Ok(f) => Ok(Run::of(controller, run, Ok((&f.metrics, &f.effort)))),
            Err(FlightError::Diverged(d)) => {
                let crashed = d.reason == crate::uav::DivergenceReason::Ground;
                let mut r = Run::of(controller, run, Err(FlightError::Diverged(d).to_string()));
                r.crashed = crashed;
                Ok(r)
            }
            Err(e) => Err(e),
        }
    }

    /// The value of `q` for this flight (1 or 0 for the flags); `None` when undefined (a
    /// failed flight; a time never reached).
    pub fn quantity(&self, q: Quantity) -> Option<f64> {
        let flag = |b: bool| Some(if b { 1.0 } else { 0.0 });
        match q {
            Quantity::Error => self.error,
            Quantity::Overshoot => self.overshoot,
            Quantity::MaxError => self.max_error,
            Quantity::RiseTime => self.rise_time,
            Quantity::SettlingTime => self.settling_time,
            Quantity::Stable => flag(self.stable),
            Quantity::Bounded => flag(self.bounded),
            Quantity::CommandRate => self.command_rate,
            Quantity::SaturatedTime => self.saturated_time,
        }
    }

    /// The values the summary uses.
    pub fn values(&self) -> RunValues {
        RunValues {
            values: PerQuantity::from_fn(|q| self.quantity(q)),
            failed: self.failed.is_some(),
            crashed: self.crashed,
        }
    }

    /// `runs` as bytes: a version byte, the count, then each record's fields (strings as a
    /// length and UTF-8, options as a flag and the value; integers and floats little-endian,
    /// 8 bytes), so that a worker's flights reach the reduction bit for bit.
    pub fn to_bytes(runs: &[Run]) -> Vec<u8> {
        let mut w = Writer::new();
        w.u64(runs.len() as u64);
        for r in runs {
            w.str(&r.controller);
            w.u64(r.run);
            for x in [
                r.error,
                r.overshoot,
                r.max_error,
                r.rise_time,
                r.settling_time,
                r.command_rate,
                r.saturated_time,
            ] {
                w.opt_f64(x);
            }
            w.flag(r.stable);
            w.flag(r.bounded);
            w.flag(r.crashed);
            w.opt_str(r.instability.as_deref());
            w.opt_str(r.failed.as_deref());
        }
        w.finish()
    }

    /// The runs of [`Run::to_bytes`]; a buffer of another version, cut short or with bytes
    /// left over is an error.
    pub fn from_bytes(bytes: &[u8]) -> Result<Vec<Run>, RecordError> {
        // the smallest record: an empty name, the run, seven absent values, five flags
        const LEAST: u64 = 8 + 8 + 7 + 3 + 2;
        let mut r = Reader::new(bytes)?;
        let n = r.count(LEAST)?;
        if n > MAX_FLIGHTS {
            return Err(RecordError::TooMany { found: n });
        }
        let mut runs = Vec::with_capacity(n);
        for _ in 0..n {
            runs.push(Run {
                controller: r.str()?,
                run: r.u64()?,
                error: r.opt_finite()?,
                overshoot: r.opt_finite()?,
                max_error: r.opt_finite()?,
                rise_time: r.opt_finite()?,
                settling_time: r.opt_finite()?,
                command_rate: r.opt_finite()?,
                saturated_time: r.opt_finite()?,
                stable: r.flag()?,
                bounded: r.flag()?,
                crashed: r.flag()?,
                instability: r.opt_str()?,
                failed: r.opt_str()?,
            });
        }
        r.end()?;
        Ok(runs)
    }
}

/// First byte of every record buffer: the version of the encoding ([`Run::to_bytes`]).
const RECORD_VERSION: u8 = 2;

/// Why a buffer is not a record of this build's encoding.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RecordError {
    /// No version byte.
    #[error("an empty buffer")]
    Empty,
    /// Another version of the encoding.
    #[error("encoding version {found}, this build reads version {RECORD_VERSION}")]
    Version {
        /// The version byte found.
        found: u8,
    },
    /// The buffer ends inside a field.
    #[error("{needed} bytes needed at byte {at} of {len}")]
    Truncated {
        /// Where the field starts.
        at: usize,
        /// Its size.
        needed: u64,
        /// The buffer's size.
        len: usize,
    },
    /// A flag byte other than 0 or 1.
    #[error("byte {at} is {found}, not a flag (0 or 1)")]
    Flag {
        /// Where.
        at: usize,
        /// The byte.
        found: u8,
    },
    /// A string that is not UTF-8.
    #[error("the string at byte {at} is not UTF-8")]
    Utf8 {
        /// Where it starts.
        at: usize,
    },
    /// Bytes after the last record.
    #[error("{0} bytes left after the last record")]
    Trailing(usize),
    /// A metric that is NaN or infinite (a flown run's metrics are finite, or absent).
    #[error("the value at byte {at} is not a finite number")]
    NotFinite {
        /// Where it starts.
        at: usize,
    },
    /// More records than a study may hold.
    #[error("{found} records, more than the {MAX_FLIGHTS} flights a study may hold")]
    TooMany {
        /// The count found.
        found: usize,
    },
}

impl RecordError {
    /// The error as a bad value of parameter `name`, a buffer of `len` bytes.
    pub fn named(self, name: &'static str, len: usize) -> ParamError {
        ParamError::formatted(
            name,
            format!("{len} bytes"),
            Expected::Custom(format!("not a record of this build: {self}").into()),
        )
    }
}

/// The encoder of the records.
pub(super) struct Writer(Vec<u8>);

impl Writer {
    pub(super) fn new() -> Self {
        Writer(vec![RECORD_VERSION])
    }

    pub(super) fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }

    pub(super) fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }

    pub(super) fn flag(&mut self, b: bool) {
        self.0.push(u8::from(b));
    }

    pub(super) fn opt_f64(&mut self, x: Option<f64>) {
        self.flag(x.is_some());
        if let Some(x) = x {
            self.f64(x);
        }
    }

    pub(super) fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }

    fn opt_str(&mut self, s: Option<&str>) {
        self.flag(s.is_some());
        if let Some(s) = s {
            self.str(s);
        }
    }

    pub(super) fn finish(self) -> Vec<u8> {
        self.0
    }
}

/// The decoder of [`Writer`]'s buffers: every length is checked before it is read.
pub(super) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub(super) fn new(bytes: &'a [u8]) -> Result<Self, RecordError> {
        match bytes.first() {
            None => Err(RecordError::Empty),
            Some(&RECORD_VERSION) => Ok(Reader { bytes, at: 1 }),
            Some(&found) => Err(RecordError::Version { found }),
        }
    }

    fn take(&mut self, n: u64) -> Result<&'a [u8], RecordError> {
        let left = (self.bytes.len() - self.at) as u64;
        if n > left {
            return Err(RecordError::Truncated {
                at: self.at,
                needed: n,
                len: self.bytes.len(),
            });
        }
        let s = &self.bytes[self.at..self.at + n as usize];
        self.at += n as usize;
        Ok(s)
    }

    fn eight(&mut self) -> Result<[u8; 8], RecordError> {
        let mut b = [0; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(b)
    }

    pub(super) fn u64(&mut self) -> Result<u64, RecordError> {
        Ok(u64::from_le_bytes(self.eight()?))
    }

    pub(super) fn f64(&mut self) -> Result<f64, RecordError> {
        Ok(f64::from_le_bytes(self.eight()?))
    }

    /// A count of items of at least `least` bytes each, checked against what is left (so
    /// that a corrupt count cannot ask for a huge allocation).
    pub(super) fn count(&mut self, least: u64) -> Result<usize, RecordError> {
        let at = self.at;
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.saturating_mul(least) > left {
            return Err(RecordError::Truncated {
                at,
                needed: n.saturating_mul(least),
                len: self.bytes.len(),
            });
        }
        Ok(n as usize)
    }

    pub(super) fn flag(&mut self) -> Result<bool, RecordError> {
        let at = self.at;
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            found => Err(RecordError::Flag { at, found }),
        }
    }

    pub(super) fn opt_f64(&mut self) -> Result<Option<f64>, RecordError> {
        Ok(if self.flag()? {
            Some(self.f64()?)
        } else {
            None
        })
    }

    /// [`Self::opt_f64`] that refuses NaN and infinities.
    fn opt_finite(&mut self) -> Result<Option<f64>, RecordError> {
        let at = self.at + 1;
        match self.opt_f64()? {
            Some(value) if !value.is_finite() => Err(RecordError::NotFinite { at }),
            v => Ok(v),
        }
    }

    pub(super) fn str(&mut self) -> Result<String, RecordError> {
        let n = self.u64()?;
        let at = self.at;
        let s = self.take(n)?;
        String::from_utf8(s.to_vec()).map_err(|_| RecordError::Utf8 { at })
    }

    fn opt_str(&mut self) -> Result<Option<String>, RecordError> {
        Ok(if self.flag()? {
            Some(self.str()?)
        } else {
            None
        })
    }

    pub(super) fn end(self) -> Result<(), RecordError> {
        match self.bytes.len() - self.at {
            0 => Ok(()),
            n => Err(RecordError::Trailing(n)),
        }
    }
}

/// The summary of one controller.
#[derive(Debug, Clone)]
pub struct ControllerSummary {
    /// Its name.
    pub name: String,
    /// Flights that failed (diverged or crashed).
    pub n_failed: usize,
    /// Of those, the flights that crashed into the ground.
    pub n_crashed: usize,
    /// The summary of every quantity.
    pub stats: PerQuantity<Stat>,
}

/// A paired difference `a - b` of one quantity over the runs where both are defined: its
/// [`Stat`] and what was compared.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct PairedDifference {
    /// Runs where both are defined.
    pub n: usize,
    /// Mean of the differences (NaN when `n = 0`).
    #[cfg_attr(feature = "python", pyo3(into_py_with = super::stats::py::finite))]
    pub mean: f64,
    /// Their sample standard deviation.
    #[cfg_attr(feature = "python", pyo3(into_py_with = super::stats::py::finite))]
    pub std: f64,
    /// 95 % percentile-bootstrap interval of the mean.
    #[cfg_attr(feature = "python", pyo3(into_py_with = super::stats::py::finite_pair))]
    pub ci: (f64, f64),
    /// Name of `a`.
    pub a: String,
    /// Name of `b`.
    pub b: String,
    /// The quantity.
    pub quantity: Quantity,
}

impl PairedDifference {
    /// The summary of the differences.
    pub fn stat(&self) -> Stat {
        Stat {
            n: self.n,
            mean: self.mean,
            std: self.std,
            ci: self.ci,
        }
    }
}

/// The result of a Monte Carlo ([`montecarlo`], [`MonteCarlo::from_runs`]): what was flown,
/// every flight and the summaries (in Python, the dict of `it2fpid.montecarlo`).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct MonteCarlo {
    /// The controllers, in the order given.
    #[cfg_attr(feature = "python", pyo3(into_py_with = py::settings))]
    pub controllers: Vec<Contender>,
    /// Runs per controller.
    pub n_runs: u64,
    /// Seed of the realisations and of the bootstrap.
    pub seed: u64,
    /// The wind every flight met (its realisation `k` in run `k`).
    pub wind: Wind,
    /// The sensor noise.
    pub noise: Noise,
    /// [`QUANTITIES`].
    pub quantities: Vec<&'static str>,
    /// Name of the error measure (`Quantity::Error`).
    pub error_kind: &'static str,
    /// Unit of every quantity.
    pub units: PerQuantity<&'static str>,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// Every flight, controller-major then run.
    pub runs: Vec<Run>,
    /// One summary per controller.
    #[cfg_attr(feature = "python", pyo3(into_py_with = py::summaries))]
    pub summary: Vec<ControllerSummary>,
    /// Every ordered pair `a < b` and every quantity.
    pub differences: Vec<PairedDifference>,
}

impl MonteCarlo {
    /// Runs per controller unless told.
    pub const DEFAULT_RUNS: u64 = 100;

    /// The study of `contenders` on `base` from its flights, in any order (gathered from
    /// workers): each run `0..n_runs` of each controller exactly once. The same bits as
    /// [`montecarlo`], whatever the order and the split.
    pub fn from_runs(
        base: &FlightSpec,
        contenders: &[Contender],
        n_runs: u64,
        runs: Vec<Run>,
        cancel: &Cancel,
    ) -> Result<MonteCarlo, FlightError> {
        specs_of(base, contenders, n_runs)?;
        let n = n_runs as usize;
        let count = runs.len();
        let bad = |why: String| -> FlightError {
            ParamError::formatted(
                "runs",
                format!("{count} runs"),
                Expected::Custom(why.into()),
            )
            .into()
        };
        let mut slots: Vec<Option<Run>> = vec![None; contenders.len() * n];
        for r in runs {
            let c = contenders
                .iter()
                .position(|c| c.name == r.controller)
                .ok_or_else(|| bad(format!("a run of unknown controller {:?}", r.controller)))?;
            if r.run >= n_runs {
                return Err(bad(format!(
                    "run {} of {:?} is beyond n_runs = {n_runs}",
                    r.run, r.controller
                )));
            }
            let slot = &mut slots[c * n + r.run as usize];
            if slot.is_some() {
                return Err(bad(format!(
                    "run {} of {:?} given twice",
                    r.run, r.controller
                )));
            }
            *slot = Some(r);
        }
        let runs: Vec<Run> = slots
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                s.ok_or_else(|| {
                    bad(format!(
                        "run {} of {:?} is missing",
                        i % n,
                        contenders[i / n].name
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        let names: Vec<String> = contenders.iter().map(|c| c.name.clone()).collect();
        let values: Vec<RunValues> = runs.iter().map(Run::values).collect();
        let seed = base.disturbance.seed;
        let (summary, differences) = summarise(&names, &values, n, seed, cancel)
            .ok_or(FlightError::Interrupted { t: 0.0 })?;
        let error = base.metrics.error;
        Ok(MonteCarlo {
            controllers: contenders.to_vec(),
            n_runs,
            seed,
            wind: base.disturbance.wind.clone(),
            noise: base.disturbance.noise,
            quantities: QUANTITIES.to_vec(),
            error_kind: error.name(),
            units: PerQuantity::from_fn(|q| q.unit(error)),
            confidence: CONFIDENCE,
            runs,
            summary,
            differences,
        })
    }
}

/// Check a study's controllers and run count; the specs each controller flies.
fn specs_of(
    base: &FlightSpec,
    contenders: &[Contender],
    n_runs: u64,
) -> Result<Vec<FlightSpec>, FlightError> {
    base.validate()?;
    if contenders.is_empty() {
        return Err(ParamError::formatted(
            "controllers",
            "[]".into(),
            Expected::Custom("must name at least one controller".into()),
        )
        .into());
    }
    let flights = (contenders.len() as u128) * (n_runs as u128);
    if !(1..=MAX_RUN).contains(&n_runs) || flights > MAX_FLIGHTS as u128 {
        return Err(ParamError::new(
            "n_runs",
            n_runs,
            Expected::Custom(
                format!(
                    "must be an integer >= 1 with n_runs x {} controllers <= {MAX_FLIGHTS}",
                    contenders.len()
                )
                .into(),
            ),
        )
        .into());
    }
    contenders
        .iter()
        .map(|c| {
            let s = c.apply(base);
            s.validate().map(|_| s).map_err(FlightError::from)
        })
        .collect()
}

/// Runs `runs` (a part of `0..n_runs`) of every controller, controller-major: the unit of work
/// of a distributed Monte Carlo. Each flight depends only on its inputs and `(seed, k)`, so any
/// split of the runs gives the same flights as [`montecarlo`].
pub fn montecarlo_runs(
    base: &FlightSpec,
    contenders: &[Contender],
    runs: std::ops::Range<u64>,
    parallel: bool,
    cancel: &Cancel,
) -> Result<Vec<Run>, FlightError> {
    let specs = specs_of(base, contenders, runs.end.max(1))?;
    let work: Vec<(usize, u64)> = (0..contenders.len())
        .flat_map(|c| runs.clone().map(move |k| (c, k)))
        .collect();
    let one = |&(c, k): &(usize, u64)| -> Result<Run, FlightError> {
        let mut spec = specs[c].clone();
        spec.disturbance.run = k;
        Run::flown(&contenders[c].name, k, &spec, cancel)
    };
    let out: Vec<Run> = if parallel {
        work.par_iter().map(one).collect::<Result<_, _>>()?
    } else {
        work.iter().map(one).collect::<Result<_, _>>()?
    };
    if cancel.is_cancelled() {
        return Err(FlightError::Interrupted { t: 0.0 });
    }
    Ok(out)
}

/// What the summary needs of one flight: its quantities and whether it failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunValues {
    /// [`Run::quantity`] of every quantity.
    pub values: PerQuantity<Option<f64>>,
    /// The flight stopped early.
    pub failed: bool,
    /// It stopped on the ground.
    pub crashed: bool,
}

/// Summaries and paired differences of `runs` (controller-major, `n` runs each) with the
/// bootstrap streams of `seed`: the same for a local and a distributed study. Each statistic
/// has its own stream, so they are computed in parallel (2000 resamples of `n` draws each);
/// `cancel` is looked at before each one (`None` then).
pub fn summarise(
    names: &[String],
    runs: &[RunValues],
    n: usize,
    seed: u64,
    cancel: &Cancel,
) -> Option<(Vec<ControllerSummary>, Vec<PairedDifference>)> {
    // the bootstrap streams: far from the flights' (8k + j), one per statistic
    let boot = |i: u64| SplitMix64::new(seed, u64::MAX - i);
    let of = |c: usize| &runs[c * n..(c + 1) * n];
    let (m, nq) = (names.len(), Quantity::ALL.len());
    // every statistic: (stream, controller a, controller b or None, quantity)
    let mut jobs: Vec<(usize, usize, Option<usize>, Quantity)> = Vec::new();
    for c in 0..m {
        for q in Quantity::ALL {
            jobs.push((c * nq + q.index(), c, None, q));
        }
    }
    for a in 0..m {
        for b in a + 1..m {
            for q in Quantity::ALL {
                jobs.push(((m * nq) + ((a * m + b) * nq + q.index()), a, Some(b), q));
            }
        }
    }
    let stats: Vec<Option<Stat>> = jobs
        .par_iter()
        .map(|&(i, a, b, q)| {
            if cancel.is_cancelled() {
                return None;
            }
            let x: Vec<f64> = match b {
                None => of(a).iter().filter_map(|r| *r.values.get(q)).collect(),
                Some(b) => of(a)
                    .iter()
                    .zip(of(b))
                    .filter_map(|(x, y)| Some((*x.values.get(q))? - (*y.values.get(q))?))
                    .collect(),
            };
            Some(Stat::of(&x, &mut boot(i as u64)))
        })
        .collect();
    let stats: Vec<Stat> = stats.into_iter().collect::<Option<_>>()?;
    let summaries = (0..m)
        .map(|c| ControllerSummary {
            name: names[c].clone(),
            n_failed: of(c).iter().filter(|r| r.failed).count(),
            n_crashed: of(c).iter().filter(|r| r.crashed).count(),
            stats: PerQuantity::from_fn(|q| stats[c * nq + q.index()]),
        })
        .collect();
    let differences = jobs[m * nq..]
        .iter()
        .zip(&stats[m * nq..])
        .map(|(&(_, a, b, q), st)| PairedDifference {
            n: st.n,
            mean: st.mean,
            std: st.std,
            ci: st.ci,
            a: names[a].clone(),
            b: names[b.unwrap_or(a)].clone(),
            quantity: q,
        })
        .collect();
    Some((summaries, differences))
}

/// Fly every controller through runs `0..n_runs` of `base.disturbance.seed` (`base`'s
/// disturbance, its `run` replaced by each `k`) and summarise. `cancel` stops the study with
/// [`FlightError::Interrupted`].
pub fn montecarlo(
    base: &FlightSpec,
    contenders: &[Contender],
    n_runs: u64,
    parallel: bool,
    cancel: &Cancel,
) -> Result<MonteCarlo, FlightError> {
    specs_of(base, contenders, n_runs)?;
    let runs = montecarlo_runs(base, contenders, 0..n_runs, parallel, cancel)?;
    MonteCarlo::from_runs(base, contenders, n_runs, runs, cancel)
}

/// The Python forms of the fields that are not a plain derive.
#[cfg(feature = "python")]
mod py {
    use std::borrow::Cow;
    use std::convert::Infallible;

    use pyo3::prelude::*;
    use pyo3::types::{PyDict, PyString};
    use pyo3::IntoPyObjectExt;

    use super::{Contender, ControllerSummary, Quantity};

    /// The controllers as their settings.
    // `into_py_with` hands over the field itself, a `Vec`
    #[allow(clippy::owned_cow)]
    pub(super) fn settings<'py>(
        c: Cow<'_, Vec<Contender>>,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let settings: Vec<_> = c.iter().map(Contender::setting).collect();
        settings.into_bound_py_any(py)
    }

    /// `{name: {"n_failed": n, "n_crashed": n, quantity: stat, ...}}` in the controllers'
    /// order.
    #[allow(clippy::owned_cow)]
    pub(super) fn summaries<'py>(
        s: Cow<'_, Vec<ControllerSummary>>,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let out = PyDict::new(py);
        for c in s.iter() {
            let d = PyDict::new(py);
            d.set_item("n_failed", c.n_failed)?;
            d.set_item("n_crashed", c.n_crashed)?;
            d.update(c.stats.into_pyobject(py)?.as_mapping())?;
            out.set_item(&c.name, d)?;
        }
        Ok(out.into_any())
    }

    impl<'py> IntoPyObject<'py> for Quantity {
        type Target = PyString;
        type Output = Bound<'py, PyString>;
        type Error = Infallible;

        fn into_pyobject(self, py: Python<'py>) -> Result<Bound<'py, PyString>, Infallible> {
            Ok(PyString::new(py, self.name()))
        }
    }

    impl<'py> IntoPyObject<'py> for &Quantity {
        type Target = PyString;
        type Output = Bound<'py, PyString>;
        type Error = Infallible;

        fn into_pyobject(self, py: Python<'py>) -> Result<Bound<'py, PyString>, Infallible> {
            (*self).into_pyobject(py)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::wind::Intensity;
    use crate::uav::{defaults, Noise, Wind};
    use nalgebra::Vector3;

    fn windy() -> FlightSpec {
        let mut base = FlightSpec::default();
        base.vehicle.rotor_drag = defaults::ROTORS_ROTOR_DRAG;
        base.course.waypoints = super::super::Waypoints::Paper(3);
        base.disturbance.wind = Wind::of_intensity(Intensity::Light, 1.0, Vector3::x()).unwrap();
        base.disturbance.noise = Noise::CONSUMER.scaled(0.25);
        base.disturbance.seed = 11;
        base
    }

    fn bits(mc: &MonteCarlo) -> Vec<(String, u64, Option<u64>)> {
        mc.runs
            .iter()
            .map(|r| (r.controller.clone(), r.run, r.error.map(f64::to_bits)))
            .collect()
    }

    #[test]
    fn runs_are_paired_reproducible_and_independent_of_the_count_and_threads() {
        let base = windy();
        let c = default_contenders();
        let field = [c[1].clone(), c[4].clone()];
        let cancel = Cancel::new();
        let par = montecarlo(&base, &field, 3, true, &cancel).unwrap();
        let ser = montecarlo(&base, &field, 3, false, &cancel).unwrap();
        assert_eq!(bits(&par), bits(&ser));
        let two = montecarlo(&base, &field, 2, true, &cancel).unwrap();
        for r in &two.runs {
            let c = field.iter().position(|c| c.name == r.controller).unwrap();
            let same = &par.runs[c * 3 + r.run as usize];
            assert_eq!(
                bits(&MonteCarlo {
                    runs: vec![r.clone()],
                    ..two.clone()
                }),
                bits(&MonteCarlo {
                    runs: vec![same.clone()],
                    ..two.clone()
                })
            );
        }
        // the realisations differ from run to run, and from the calm flight
        let e: Vec<f64> = par.runs[..3].iter().map(|r| r.error.unwrap()).collect();
        assert!(e[0] != e[1] && e[1] != e[2], "{e:?}");
        let calm = FlightSpec {
            disturbance: Default::default(),
            ..base.clone()
        };
        let still = montecarlo(&calm, &field[..1], 1, true, &cancel).unwrap();
        assert_ne!(still.runs[0].error, par.runs[0].error);
        // summaries: n, mean within the interval; differences for the one pair
        let s = &par.summary[0].stats.error;
        assert_eq!(s.n, 3);
        assert!(s.ci.0 <= s.mean && s.mean <= s.ci.1);
        assert_eq!(par.differences.len(), Quantity::ALL.len());
        // bad counts are named
        let e = montecarlo(&base, &field, 0, true, &cancel).unwrap_err();
        assert!(e.to_string().contains("n_runs"), "{e}");
    }

    #[test]
    fn run_records_survive_bytes_bit_for_bit_and_bad_buffers_are_named() {
        let flown = Run {
            controller: "PS-1".into(),
            run: 7,
            error: Some(0.1 + 0.2),
            overshoot: Some(-0.0),
            max_error: Some(f64::MIN_POSITIVE),
            rise_time: None,
            settling_time: Some(3.5),
            stable: true,
            bounded: true,
            command_rate: Some(1234.5),
            saturated_time: Some(0.0),
            crashed: false,
            instability: Some("growing oscillation \u{e9}".into()),
            failed: None,
        };
        let mut failed = Run::of("PID", u64::MAX, Err("crashed".into()));
        failed.crashed = true;
        let runs = vec![flown, failed];
        let bytes = Run::to_bytes(&runs);
        let back = Run::from_bytes(&bytes).unwrap();
        assert_eq!(back, runs);
        assert_eq!(
            back[0].overshoot.map(f64::to_bits),
            Some((-0.0f64).to_bits())
        );
        assert_eq!(Run::from_bytes(&Run::to_bytes(&[])).unwrap(), vec![]);
        assert_eq!(Run::from_bytes(&[]), Err(RecordError::Empty));
        let mut other = bytes.clone();
        other[0] = 9;
        assert_eq!(
            Run::from_bytes(&other),
            Err(RecordError::Version { found: 9 })
        );
        for cut in 1..bytes.len() {
            assert!(
                matches!(
                    Run::from_bytes(&bytes[..cut]),
                    Err(RecordError::Truncated { .. })
                ),
                "{cut}"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(Run::from_bytes(&longer), Err(RecordError::Trailing(1)));
        // a metric that is not finite is refused, naming its byte
        let mut nan = runs.clone();
        for bad in [f64::NAN, f64::NEG_INFINITY] {
            nan[1].settling_time = Some(bad);
            let bytes = Run::to_bytes(&nan);
            let Err(RecordError::NotFinite { at }) = Run::from_bytes(&bytes) else {
                panic!("{bad} accepted");
            };
            assert_eq!(bytes[at..at + 8], bad.to_le_bytes());
        }
        // a corrupt count cannot ask for more records than the bytes could hold
        let mut huge = bytes.clone();
        huge[1..9].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(matches!(
            Run::from_bytes(&huge),
            Err(RecordError::Truncated { .. })
        ));
        let e = RecordError::Empty.named("records", 0).to_string();
        assert!(e.contains("records"), "{e}");
    }

    #[test]
    fn a_study_from_runs_in_any_order_is_the_study() {
        let base = windy();
        let field = [
            default_contenders()[0].clone(),
            default_contenders()[4].clone(),
        ];
        let cancel = Cancel::new();
        let mc = montecarlo(&base, &field, 2, true, &cancel).unwrap();
        let mut runs = mc.runs.clone();
        runs.reverse();
        let again = MonteCarlo::from_runs(&base, &field, 2, runs.clone(), &cancel).unwrap();
        assert_eq!(again.runs, mc.runs);
        // NaN marks a statistic without values: compare the bits, as Debug prints them
        let bits = |m: &MonteCarlo| format!("{:?} {:?}", m.differences, m.summary);
        assert_eq!(bits(&again), bits(&mc));
        assert_eq!(mc.units.error, "m");
        assert_eq!(mc.units.rise_time, "s");
        runs.pop();
        let e = MonteCarlo::from_runs(&base, &field, 2, runs.clone(), &cancel).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        runs.push(runs[0].clone());
        let e = MonteCarlo::from_runs(&base, &field, 2, runs, &cancel).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
        assert_eq!(QUANTITIES[5], Quantity::Stable.name());
    }

    #[test]
    fn a_controller_spec_fills_its_defaults_and_names_its_bad_parts() {
        let mut base = FlightSpec::default();
        base.gains.kp = 0.7;
        // a named fuzzy controller takes the base's gains; the PID its own
        let ps2 = Contender::named("PS-2", &base).unwrap();
        assert_eq!((ps2.gains, ps2.fou.alpha1()), (base.gains, 0.5));
        assert_eq!(
            Contender::named("PID", &base).unwrap().gains,
            CALIBRATED.gains
        );
        let e = Contender::named("PS-4", &base).unwrap_err();
        assert_eq!(e.name, "controllers");
        // every part missing: the type-1 FPID with the base's gains, named by its place
        let c = ControllerSpec::default()
            .contender("controllers[2]", 2, &base)
            .unwrap();
        assert_eq!(
            (c.name.as_str(), c.gains, c.alpha()),
            ("controller 2", base.gains, 1.0)
        );
        let pid = ControllerSpec {
            controller: Some("pid".into()),
            ..ControllerSpec::default()
        };
        let (kp, ki, kd) = DEFAULT_PID_GAINS;
        assert_eq!(
            pid.contender("c", 0, &base).unwrap().axis,
            AxisKind::Pid { kp, ki, kd }
        );
        let name = |s: ControllerSpec| s.contender("controllers[1]", 1, &base).unwrap_err().name;
        let kd = ControllerSpec {
            kd: Some(-1.0),
            ..ControllerSpec::default()
        };
        assert_eq!(name(kd), "controllers[1].kd");
        let kind = ControllerSpec {
            controller: Some("lqr".into()),
            ..ControllerSpec::default()
        };
        assert_eq!(name(kind), "controllers[1].controller");
        let alpha = ControllerSpec {
            alpha: Some(2.0),
            ..ControllerSpec::default()
        };
        assert_eq!(name(alpha), "controllers[1].alpha");
        let twice = [ps2.clone(), c, ps2];
        assert_eq!(
            Contender::check_names(&twice).unwrap_err().name,
            "controllers[2].name"
        );
        assert!(Contender::check_names(&twice[..2]).is_ok());
    }
}
