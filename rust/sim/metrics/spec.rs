//! What the metrics of Table II mean: the paper does not define them, so every choice is an
//! option with a default, stated once here.
use crate::check;
use crate::error::{Expected, ParamError, UnknownName};

/// The time origin of a step event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeOrigin {
    /// The time the reference leaves the previous waypoint (the step time).
    Step,
    /// The time the reference arrives at the waypoint (equal to [`TimeOrigin::Step`] for a
    /// step reference; the end of the travel for a line reference).
    Arrival,
}

/// The first row of Table II ("Mean squared error, \[m\]" in the paper, which does not say
/// which error it means).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Mean over the samples of `|p* - p|^2` \[m^2\].
    Mse,
    /// Its square root \[m\].
    Rms,
    /// Mean over the samples of `|p* - p|` \[m\].
    Mae,
}

impl ErrorKind {
    /// The names used by the binding and the CLI.
    pub const NAMES: &'static [&'static str] = &["mse", "rms", "mae"];

    /// "mse", "rms" or "mae".
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Mse => "mse",
            ErrorKind::Rms => "rms",
            ErrorKind::Mae => "mae",
        }
    }

    /// Unit of the value.
    pub fn unit(self) -> &'static str {
        match self {
            ErrorKind::Mse => "m^2",
            _ => "m",
        }
    }

    /// The kind named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "mse" => Some(ErrorKind::Mse),
            "rms" => Some(ErrorKind::Rms),
            "mae" => Some(ErrorKind::Mae),
            _ => None,
        }
    }
}

impl TimeOrigin {
    /// The names used by the binding and the CLI.
    pub const NAMES: &'static [&'static str] = &["step", "arrival"];

    /// "step" or "arrival".
    pub fn name(self) -> &'static str {
        match self {
            TimeOrigin::Step => "step",
            TimeOrigin::Arrival => "arrival",
        }
    }

    /// The origin named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "step" => Some(TimeOrigin::Step),
            "arrival" => Some(TimeOrigin::Arrival),
            _ => None,
        }
    }
}

impl std::str::FromStr for ErrorKind {
    type Err = UnknownName;

    /// One of [`ErrorKind::NAMES`].
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        ErrorKind::from_name(s).ok_or_else(|| UnknownName::one_of(s, ErrorKind::NAMES))
    }
}

impl std::str::FromStr for TimeOrigin {
    type Err = UnknownName;

    /// One of [`TimeOrigin::NAMES`].
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        TimeOrigin::from_name(s).ok_or_else(|| UnknownName::one_of(s, TimeOrigin::NAMES))
    }
}

/// The counted axes by name: letters of `"xyz"` (`"x"`, `"xy"`, ...), [`MetricSpec::axes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axes(pub [bool; 3]);

impl std::str::FromStr for Axes {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        if s.is_empty() || !s.chars().all(|c| "xyz".contains(c)) {
            return Err(UnknownName {
                value: s.to_owned(),
                expected: Expected::Custom(
                    "must be letters of \"xyz\", e.g. \"x\" or \"xyz\"".into(),
                ),
            });
        }
        Ok(Axes([s.contains('x'), s.contains('y'), s.contains('z')]))
    }
}

/// The rise levels by name ([`MetricSpec::rise`]): `"10-90"` (0.1, 0.9) or `"0-100"` (0, 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiseLevels(pub (f64, f64));

impl RiseLevels {
    /// The names.
    pub const NAMES: &'static [&'static str] = &["10-90", "0-100"];
}

impl std::str::FromStr for RiseLevels {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        match s {
            "10-90" => Ok(RiseLevels((0.1, 0.9))),
            "0-100" => Ok(RiseLevels((0.0, 1.0))),
            _ => Err(UnknownName::one_of(s, RiseLevels::NAMES)),
        }
    }
}

/// The definitions behind every figure of Table II. `Default` is the definition the project
/// has always used: every step event on every axis, times from the step, 10-90 % rise, 5 %
/// band, mean squared error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricSpec {
    /// Which axes' events count (x, y, z); the error row is computed over the same axes.
    pub axes: [bool; 3],
    /// Smallest step `|target - start|` that counts \[m\].
    pub min_step: f64,
    /// Largest step that counts \[m\] (may be infinite).
    pub max_step: f64,
    /// Where each event's times start.
    pub origin: TimeOrigin,
    /// Rise-time levels, fractions of the step: `(0.1, 0.9)` or `(0.0, 1.0)`; `0 <= lo < hi <= 1`.
    pub rise: (f64, f64),
    /// Settling band, a fraction of the step (0.05).
    pub band: f64,
    /// The first row of Table II.
    pub error: ErrorKind,
    /// Length of the window at the end of each hover in which the residual oscillation is
    /// measured \[s\] (2 s).
    pub tail: f64,
    /// A flight whose tracking error `|p* - p|` ever exceeds this multiple of the largest step
    /// of its course is unstable (2).
    pub divergence_factor: f64,
    /// An event whose oscillation grows by more than this factor from the second to the last
    /// quarter of its segment (peak to peak), with a residual larger than the band, is a
    /// growing oscillation: the flight is unstable (1.5).
    pub growth_factor: f64,
}

impl Default for MetricSpec {
    fn default() -> Self {
        MetricSpec::DEFAULT
    }
}

impl MetricSpec {
    /// The default (see the type's documentation), as a constant.
    pub const DEFAULT: MetricSpec = MetricSpec {
        axes: [true; 3],
        min_step: 0.0,
        max_step: f64::INFINITY,
        origin: TimeOrigin::Step,
        rise: (0.1, 0.9),
        band: 0.05,
        error: ErrorKind::Mse,
        tail: 2.0,
        divergence_factor: 2.0,
        growth_factor: 1.5,
    };
}

impl MetricSpec {
    /// Whether a step of `delta` \[m\] on `axis` counts.
    pub fn counts(&self, axis: usize, delta: f64) -> bool {
        self.axes[axis] && delta != 0.0 && (self.min_step..=self.max_step).contains(&delta.abs())
    }

    /// "xyz", "x", "xy", ...: the counted axes.
    pub fn axes_name(&self) -> String {
        "xyz"
            .chars()
            .zip(self.axes)
            .filter(|&(_, on)| on)
            .map(|(c, _)| c)
            .collect()
    }

    /// Check every field, naming the first bad one (as `metrics.<field>`).
    pub fn validate(&self) -> Result<(), ParamError> {
        if !self.axes.iter().any(|&a| a) {
            return Err(ParamError::new(
                "metrics.axes",
                "",
                Expected::Custom("must name at least one of x, y, z".into()),
            ));
        }
        check::non_negative("metrics.min_step", self.min_step)?;
        if self.max_step.is_nan() || self.max_step < self.min_step {
            return Err(ParamError::new(
                "metrics.max_step",
                self.max_step,
                Expected::Custom(format!("must be >= min_step = {}", self.min_step).into()),
            ));
        }
        let (lo, hi) = self.rise;
        check::unit_interval("metrics.rise[1]", hi)?;
        if !(0.0..hi).contains(&lo) {
            return Err(ParamError::new(
                "metrics.rise[0]",
                lo,
                Expected::Custom(format!("must be in [0, {hi}) (rise[1])").into()),
            ));
        }
        check::unit_interval("metrics.band", self.band)?;
        check::positive("metrics.tail", self.tail)?;
        check::at_least("metrics.divergence_factor", self.divergence_factor, 1.0)?;
        check::at_least("metrics.growth_factor", self.growth_factor, 1.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_counts_every_step_and_validates() {
        let m = MetricSpec::default();
        m.validate().unwrap();
        assert!(m.counts(0, 1.0) && m.counts(1, -10.0) && !m.counts(2, 0.0));
        assert_eq!(m.axes_name(), "xyz");
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = [
            (
                MetricSpec {
                    axes: [false; 3],
                    ..Default::default()
                },
                "metrics.axes",
            ),
            (
                MetricSpec {
                    rise: (0.9, 0.1),
                    ..Default::default()
                },
                "metrics.rise[0]",
            ),
            (
                MetricSpec {
                    band: 0.0,
                    ..Default::default()
                },
                "metrics.band",
            ),
            (
                MetricSpec {
                    min_step: 2.0,
                    max_step: 1.0,
                    ..Default::default()
                },
                "metrics.max_step",
            ),
        ];
        for (m, name) in bad {
            assert_eq!(m.validate().unwrap_err().name.as_ref(), name);
        }
    }
}
