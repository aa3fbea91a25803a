//! The parameter error shared by every layer: which parameter, its value, what was expected.
//!
//! Each domain keeps its own error enum ([`crate::fuzzy::FuzzyError`],
//! [`crate::uav::VehicleError`], [`crate::sim::FlightError`]); all of them carry a
//! [`ParamError`] for bad input, built by the checks of [`crate::check`], so that one message
//! format names every bad parameter and the binding maps it to one Python exception.
use std::borrow::Cow;
use std::fmt;

/// What a parameter should have been. One `Display` for all messages.
#[derive(Debug, Clone, PartialEq)]
pub enum Expected {
    /// A finite real number (no NaN, no infinity).
    Finite,
    /// Finite and `> 0`.
    Positive,
    /// Finite and `>= 0`.
    NonNegative,
    /// Finite and in `(0, 1]` (the FOU parameters of eq. 10).
    UnitInterval,
    /// Finite and `>= bound`.
    AtLeast(f64),
    /// An integer in `lo..=hi`.
    IntegerIn(u64, u64),
    /// Finite and strictly increasing.
    Increasing,
    /// At least one element.
    NonEmpty,
    /// An array of this shape.
    Shape(Vec<usize>),
    /// One of these names.
    OneOf(&'static [&'static str]),
    /// Anything else, stated in words (e.g. "a rotation matrix (R^T R = I within 1e-6)").
    Custom(Cow<'static, str>),
}

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expected::Finite => write!(f, "must be finite"),
            Expected::Positive => write!(f, "must be finite and > 0"),
            Expected::NonNegative => write!(f, "must be finite and >= 0"),
            Expected::UnitInterval => write!(f, "must be a finite number in (0, 1]"),
            Expected::AtLeast(b) => write!(f, "must be finite and >= {b}"),
            Expected::IntegerIn(lo, hi) => write!(f, "must be an integer in {lo}..={hi}"),
            Expected::Increasing => write!(f, "must be finite and strictly increasing"),
            Expected::NonEmpty => write!(f, "must not be empty"),
            Expected::Shape(s) => write!(f, "must have shape {s:?}"),
            Expected::OneOf(names) => write!(f, "must be one of {names:?}"),
            Expected::Custom(s) => f.write_str(s),
        }
    }
}

/// A parameter outside its domain: `invalid {name} = {value}: {expected}`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parameter's name as spelled in the public (Python) API, e.g. `"kp"` or
    /// `"thrust_coefficients[3]"`.
    pub name: Cow<'static, str>,
    /// The offending value, formatted (arrays row-major, as numpy prints them).
    pub value: String,
    /// What was expected.
    pub expected: Expected,
}

impl ParamError {
    /// A parameter error; `value` is formatted with `Debug` (`NaN`, `inf`, `[1.0, 2.0]`).
    pub fn new(
        name: impl Into<Cow<'static, str>>,
        value: impl fmt::Debug,
        expected: Expected,
    ) -> Self {
        Self {
            name: name.into(),
            value: format!("{value:?}"),
            expected,
        }
    }

    /// A parameter error whose value is already formatted.
    pub fn formatted(
        name: impl Into<Cow<'static, str>>,
        value: String,
        expected: Expected,
    ) -> Self {
        Self {
            name: name.into(),
            value,
            expected,
        }
    }

    /// A parameter error with the expectation in words.
    pub fn custom(
        name: impl Into<Cow<'static, str>>,
        value: impl fmt::Debug,
        expected: impl Into<Cow<'static, str>>,
    ) -> Self {
        Self::new(name, value, Expected::Custom(expected.into()))
    }

    /// The same error with `prefix` before the name (`"wind."` + `"sigma[0]"`): a part's
    /// validation named from the whole's point of view.
    pub fn prefixed(mut self, prefix: &str) -> Self {
        self.name = format!("{prefix}{}", self.name).into();
        self
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {} = {}: {}",
            self.name, self.value, self.expected
        )
    }
}

impl std::error::Error for ParamError {}

/// A name that is none of a choice's names: the `Err` of every named choice's `FromStr`
/// (reference shape, controller, preset, metric definitions), named by the caller, who knows
/// the parameter ([`UnknownName::named`]).
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownName {
    /// The name given.
    pub value: String,
    /// What was expected (usually [`Expected::OneOf`] the choice's names).
    pub expected: Expected,
}

impl UnknownName {
    /// `value` is not one of `names`.
    pub fn one_of(value: &str, names: &'static [&'static str]) -> Self {
        Self {
            value: value.to_owned(),
            expected: Expected::OneOf(names),
        }
    }

    /// The parameter error of parameter `name`: `invalid {name} = "{value}": ...`.
    pub fn named(self, name: impl Into<Cow<'static, str>>) -> ParamError {
        ParamError::new(name, self.value, self.expected)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_the_parameter_the_value_and_the_expectation() {
        let e = ParamError::new("mass", -1.0, Expected::Positive);
        assert_eq!(e.to_string(), "invalid mass = -1.0: must be finite and > 0");
        let e = ParamError::new("alpha1", f64::NAN, Expected::UnitInterval);
        assert_eq!(
            e.to_string(),
            "invalid alpha1 = NaN: must be a finite number in (0, 1]"
        );
    }
}
