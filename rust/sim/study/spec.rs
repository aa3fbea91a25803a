//! The specification of one flight, with the paper's flight as its `Default`.
use nalgebra::Vector3;

use super::{Preset, Setting, PAPER_SETTINGS, PRESETS};
use crate::control::{AxisOptions, FpidGains, GeometricGains, Law, Pid, SystemMap};
use crate::error::{Expected, ParamError};
use crate::fuzzy::Fou;
use crate::reference::{Reference, ReferenceKind, PAPER_HOVER_TIME, PAPER_WAYPOINTS};
use crate::sim::disturbance::Disturbance;
use crate::sim::engine::SimConfig;
use crate::sim::metrics::MetricSpec;
use crate::uav::Y6Params;

/// Which sub-controller flies each axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisKind {
    /// The DI-IT2-FPID with the spec's `fou` and `gains` (`alpha1 = alpha2 = 1`: type-1).
    Fuzzy,
    /// The conventional PID baseline `kp e + ki int e + kd de` (the spec's `fou` and `gains`
    /// are then unused).
    Pid {
        /// Proportional gain \[1/s\].
        kp: f64,
        /// Integral gain \[1/s^2\].
        ki: f64,
        /// Derivative gain (dimensionless).
        kd: f64,
    },
}

/// Which controller flies the axes, by name: `"fpid"` (the default) or `"pid"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ControllerKind {
    /// The DI-IT2-FPID ([`AxisKind::Fuzzy`]).
    #[default]
    Fpid,
    /// The conventional PID baseline ([`AxisKind::Pid`]).
    Pid,
}

impl ControllerKind {
    /// The names, in the order of the variants.
    pub const NAMES: &'static [&'static str] = &["fpid", "pid"];

    /// The axis controller of this kind; `pid_gains` `(kp, ki, kd)` are the PID's.
    pub fn axis(self, pid_gains: (f64, f64, f64)) -> AxisKind {
        match self {
            ControllerKind::Fpid => AxisKind::Fuzzy,
            ControllerKind::Pid => {
                let (kp, ki, kd) = pid_gains;
                AxisKind::Pid { kp, ki, kd }
            }
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "fpid" => Ok(ControllerKind::Fpid),
            "pid" => Ok(ControllerKind::Pid),
            _ => Err(crate::error::UnknownName::one_of(s, Self::NAMES)),
        }
    }
}

/// The waypoints of a course.
#[derive(Debug, Clone, PartialEq)]
pub enum Waypoints {
    /// The first `n` waypoints of eq. (22).
    Paper(usize),
    /// Any waypoints, world \[m\]; the first is the start.
    Custom(Vec<Vector3<f64>>),
}

/// What the reference is made of: waypoints, the hover at each, step or line.
#[derive(Debug, Clone, PartialEq)]
pub struct Course {
    /// The waypoints.
    pub waypoints: Waypoints,
    /// Hover time at each waypoint \[s\].
    pub hover_time: f64,
    /// Step or line reference.
    pub kind: ReferenceKind,
    /// The height \[m\] the eq. (22) waypoints are flown at (their `z_k`); `None`: the
    /// paper's 1 m. Only for the paper's waypoints (custom ones carry their own heights).
    pub altitude: Option<f64>,
}

impl Default for Course {
    /// The paper's: 6 waypoints of eq. (22), 10 s hover, step reference (60 s).
    fn default() -> Self {
        Course {
            waypoints: Waypoints::Paper(PAPER_WAYPOINTS),
            hover_time: PAPER_HOVER_TIME,
            kind: ReferenceKind::Step,
            altitude: None,
        }
    }
}

impl Course {
    /// The reference (validated; the size is checked before anything is allocated).
    pub fn reference(&self) -> Result<Reference, ParamError> {
        match (&self.waypoints, self.altitude) {
            (Waypoints::Paper(n), None) => Reference::paper_with(*n, self.hover_time, self.kind),
            (Waypoints::Paper(n), Some(h)) => {
                Reference::paper_at(*n, self.hover_time, self.kind, h)
            }
            (Waypoints::Custom(w), None) => Reference::new(w, self.hover_time, self.kind),
            (Waypoints::Custom(_), Some(h)) => Err(ParamError::custom(
                "altitude",
                h,
                "applies to the paper's waypoints only: give custom waypoints their heights",
            )),
        }
    }

    /// The height of the course's start \[m\] (clamped at 0): the altitude the wind model is
    /// evaluated at.
    pub fn start_altitude(&self) -> f64 {
        match (&self.waypoints, self.altitude) {
            (Waypoints::Paper(_), Some(h)) => h,
            (Waypoints::Paper(_), None) => crate::reference::PAPER_ALTITUDE,
            (Waypoints::Custom(w), _) => w.first().map_or(0.0, |p| p.z),
        }
        .max(0.0)
    }
}

/// The height the uncertainty studies fly the paper's course at \[m\] (about 33 ft: inside
/// the Dryden low-altitude range of 10-1000 ft, out of ground effect, and a 2 m GNSS bias
/// cannot put the measured vehicle underground).
pub const STUDY_ALTITUDE: f64 = 10.0;

/// Everything one flight needs. `Default` is the paper's flight with PS-2.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightSpec {
    /// Fuzzy PID or PID on each axis.
    pub axis: AxisKind,
    /// FOU of the fuzzy PID.
    pub fou: Fou,
    /// Gains of the fuzzy PID.
    pub gains: FpidGains,
    /// Anti-windup and derivative filter of either axis controller.
    pub options: AxisOptions,
    /// The fuzzy PID's law: the paper's definition (default) or the authors' ROS node's.
    pub law: Law,
    /// A two-input system of [`crate::fls`] flown by the fuzzy PID in place of Table I (its
    /// `fou` and `law` then unused); `None`: Table I with the spec's FOU and law.
    pub system: Option<SystemMap>,
    /// The course flown.
    pub course: Course,
    /// Rates of the loop.
    pub config: SimConfig,
    /// The vehicle.
    pub vehicle: Y6Params,
    /// Gains of the velocity controller; `None`: scaled to the vehicle
    /// ([`GeometricGains::for_vehicle`]) with [`FlightSpec::default_k_vi`].
    pub velocity_gains: Option<GeometricGains>,
    /// The velocity-integral gain `k_vi` \[1/s^2\] of gains this flight scales to its
    /// vehicle (`velocity_gains: None`, or a dict of gains without `k_vi`): 0 for the paper's
    /// flight, [`crate::control::geometric::STUDY_K_VI`] in the model of the uncertainty
    /// studies ([`FlightSpec::study_model`]).
    pub default_k_vi: f64,
    /// The definitions of the metrics computed for the flight.
    pub metrics: MetricSpec,
    /// Wind, sensor noise and their seed and run; `Default`: none (the paper's flight).
    pub disturbance: Disturbance,
}

impl Default for FlightSpec {
    fn default() -> Self {
        FlightSpec::paper(PAPER_SETTINGS[1])
    }
}

impl FlightSpec {
    /// The paper's flight for one of its settings with the default preset
    /// ([`super::CALIBRATED`]): 6 waypoints of eq. (22), 1 kHz physics, 100 Hz position
    /// control.
    pub fn paper(setting: Setting) -> Self {
        FlightSpec::preset(&PRESETS[0], setting)
    }

    /// The paper's flight for one of its settings with a preset's gains, reference and
    /// metric definitions.
    pub fn preset(preset: &Preset, setting: Setting) -> Self {
        FlightSpec {
            axis: AxisKind::Fuzzy,
            fou: Fou::new_unchecked(setting.alpha, setting.alpha),
            gains: preset.gains,
            options: AxisOptions::default(),
            law: Law::Paper,
            system: None,
            course: Course {
                kind: preset.kind,
                ..Course::default()
            },
            config: SimConfig::default(),
            vehicle: Y6Params::default(),
            velocity_gains: None,
            default_k_vi: 0.0,
            metrics: preset.metrics,
            disturbance: Disturbance::default(),
        }
    }

    /// The base of the uncertainty studies (`montecarlo`, `tune`, the decisive study): the
    /// `calibrated` preset's course, gains and metric definitions (PS-2's FOU) under
    /// [`FlightSpec::study_model`]. Not the default preset's: the studies' results were
    /// measured on this course, and the normalised preset's 6.3 m/s line is beyond what the
    /// vehicle tracks in the studies' winds.
    pub fn study() -> Self {
        FlightSpec::preset(&super::CALIBRATED, PAPER_SETTINGS[1]).study_model()
    }

    /// The flight model of the uncertainty studies (`montecarlo`, `tune`) on this spec, where
    /// the paper's flight has none of it: the RotorS rotor drag
    /// ([`crate::uav::defaults::ROTORS_ROTOR_DRAG`]: wind acts on the vehicle through it),
    /// quadratic body drag ([`crate::uav::defaults::STUDY_BODY_DRAG_AREA`] per body axis) and
    /// a velocity-loop integral ([`crate::control::geometric::STUDY_K_VI`] per axis, by
    /// [`FlightSpec::default_k_vi`]), the paper's course flown at [`STUDY_ALTITUDE`] (within
    /// the Dryden model's low-altitude range, out of ground effect) and a ground plane at
    /// z = 0 (touching it ends the flight, counted as crashed), and the controllers seeing
    /// position and velocity through the navigation filter ([`crate::uav::Estimator::Ekf`]).
    /// Keywords a study is given apply on top of it.
    pub fn study_model(mut self) -> Self {
        use crate::uav::defaults::{ROTORS_ROTOR_DRAG, STUDY_BODY_DRAG_AREA};
        self.vehicle.rotor_drag = ROTORS_ROTOR_DRAG;
        self.vehicle.body_drag_area = Vector3::repeat(STUDY_BODY_DRAG_AREA);
        self.default_k_vi = crate::control::geometric::STUDY_K_VI;
        if let Waypoints::Paper(_) = self.course.waypoints {
            self.course.altitude = Some(STUDY_ALTITUDE);
        }
        self.config.envelope.ground = Some(0.0);
        self.disturbance.estimator = crate::uav::Estimator::Ekf;
        if let Some(g) = &mut self.velocity_gains {
            g.k_vi = Vector3::repeat(self.default_k_vi);
        }
        self
    }

    /// The gains the velocity controller flies: [`FlightSpec::velocity_gains`], or those of
    /// the vehicle with [`FlightSpec::default_k_vi`].
    pub fn velocity_controller_gains(&self) -> GeometricGains {
        self.velocity_gains
            .clone()
            .unwrap_or_else(|| GeometricGains {
                k_vi: Vector3::repeat(self.default_k_vi),
                ..GeometricGains::for_vehicle(&self.vehicle)
            })
    }

    /// The paper's flight (default preset) with `alpha1 = alpha2 = alpha` (validated).
    pub fn with_alpha(alpha: f64) -> Result<Self, crate::fuzzy::FuzzyError> {
        Ok(FlightSpec {
            fou: Fou::new(alpha, alpha)?,
            ..FlightSpec::default()
        })
    }

    /// A flight logs one sample per `control_dt`; a course too long for
    /// [`crate::sim::MAX_LOG_SAMPLES`] is refused before anything is allocated, blaming the
    /// parameter of the course that made it long (not the simulator's `duration`).
    fn check_length(&self, reference: &Reference) -> Result<(), ParamError> {
        let duration = reference.duration();
        let samples = duration / self.config.control_dt;
        if samples.is_finite() && samples < crate::sim::MAX_LOG_SAMPLES as f64 {
            return Ok(());
        }
        let n = reference.segments().len() as f64;
        let hover = n * self.course.hover_time;
        // travel time is infinite or NaN when a line speed underflows it: blame the speed
        let travel = duration - hover;
        let (name, value) = if let (ReferenceKind::Line { speed }, true) =
            (self.course.kind, travel.is_nan() || travel > hover)
        {
            ("speed", format!("{speed:e}"))
        } else if self.course.hover_time > PAPER_HOVER_TIME {
            ("hover_time", format!("{:e}", self.course.hover_time))
        } else {
            match &self.course.waypoints {
                Waypoints::Paper(n) => ("n_waypoints", n.to_string()),
                Waypoints::Custom(w) => ("waypoints", format!("{} waypoints", w.len())),
            }
        };
        Err(ParamError::formatted(
            name,
            value,
            Expected::Custom(
                format!(
                    "makes the course last {duration:e} s, more than {:e} samples at \
                     control_dt = {} s (the log limit)",
                    crate::sim::MAX_LOG_SAMPLES as f64,
                    self.config.control_dt
                )
                .into(),
            ),
        ))
    }

    /// This flight with `system` as the fuzzy PID's map in place of Table I's, validated. A law
    /// other than the paper's is refused: it chooses Table I's map, which a system replaces.
    pub fn with_system(mut self, system: SystemMap) -> Result<Self, ParamError> {
        if self.law != Law::Paper {
            return Err(ParamError::formatted(
                "law",
                format!("{:?}", self.law.name()),
                Expected::Custom(
                    "chooses Table I's map, which a system replaces: leave it out".into(),
                ),
            ));
        }
        self.system = Some(system);
        self.validate()?;
        Ok(self)
    }

    /// Check every part, so that a bad parameter is named before any flight; returns the
    /// reference.
    pub fn validate(&self) -> Result<Reference, ParamError> {
        let reference = self.course.reference()?;
        self.config.ratios()?;
        self.check_length(&reference)?;
        self.options.validate()?;
        self.metrics.validate()?;
        if let AxisKind::Pid { kp, ki, kd } = self.axis {
            Pid::new(kp, ki, kd, self.options)?;
            if self.system.is_some() {
                return Err(ParamError::formatted(
                    "system",
                    "a fuzzy system".into(),
                    Expected::Custom("is flown by the fuzzy PID only, not by the PID".into()),
                ));
            }
        }
        FpidGains::new(self.gains.kp, self.gains.kd, self.gains.ka, self.gains.kb)?;
        self.vehicle.validate()?;
        crate::check::non_negative("k_vi", self.default_k_vi)?;
        if let Some(g) = &self.velocity_gains {
            g.validate()?;
        }
        self.disturbance.validate()?;
        Ok(reference)
    }
}
