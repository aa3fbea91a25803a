//! Typed errors of the general IT2 toolkit. A bad parameter (a set's corners, a lower MF that
//! exceeds its upper one, a rule weight) is a [`ParamError`] naming it; the rest are the
//! failures of parsing a rule or a file ([`crate::fls::files`]) and of the degenerate cases of type reduction that the
//! contract of [`crate::fls::reducers`] makes errors rather than NaN.
use thiserror::Error;

pub use crate::error::ParamError;

/// What can go wrong when building or evaluating an `fls` system or reducing firing intervals.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FlsError {
    /// A parameter outside its domain, named as in the public API.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A rule that does not parse, or names an unknown input, set or output.
    #[error("invalid rules[{index}] = {text:?}: {message}")]
    Rule {
        /// Position of the rule in the caller's list.
        index: usize,
        /// The rule as given.
        text: String,
        /// What is wrong, and where.
        message: String,
    },
    /// A firing interval that is not `0 <= lower <= upper < inf`.
    #[error(
        "firing interval of rule {index} must satisfy 0 <= lower <= upper < inf, got [{lower}, {upper}]"
    )]
    BadFiring {
        /// Position of the rule.
        index: usize,
        /// Lower firing degree.
        lower: f64,
        /// Upper firing degree.
        upper: f64,
    },
    /// A consequent that is not finite, or an interval consequent whose ends are reversed.
    #[error("consequent of rule {index} must be finite with left <= right, got [{left}, {right}]")]
    BadConsequent {
        /// Position of the rule.
        index: usize,
        /// Left end (the crisp value for a crisp consequent).
        left: f64,
        /// Right end.
        right: f64,
    },
    /// Every upper firing degree is zero at this point: no output is defined.
    #[error(
        "no rule fires at point {point} (every upper firing degree is 0): the output is undefined"
    )]
    NoRuleFires {
        /// Index of the point (0 for a direct reduction).
        point: usize,
    },
    /// A firing rule's consequent is not finite at this point: a first-order consequent at an
    /// infinite input (`0 x` included, as `0 * inf` is NaN).
    #[error(
        "the consequent of rule {rule} is {value} at point {point} (an infinite input in a first-order consequent): the output is undefined"
    )]
    ConsequentNotFinite {
        /// Position of the rule.
        rule: usize,
        /// The consequent's value (an end of an interval one).
        value: f64,
        /// Index of the point.
        point: usize,
    },
    /// A reducer that needs a positive sum of lower firing degrees (`wm`, `bmm` with `m != 0`)
    /// met a point where every lower degree of a firing rule is zero.
    #[error(
        "reducer {reducer:?} needs a positive sum of lower firing degrees, which is 0 at point {point}"
    )]
    ZeroLowerFiring {
        /// The reducer's name.
        reducer: &'static str,
        /// Index of the point.
        point: usize,
    },
    /// A file that does not read: its line (1-based; the line after the last for something
    /// missing at the end), the field and what is wrong.
    #[error("line {line}: invalid {field}: {message}")]
    File {
        /// The line, counted from 1.
        line: usize,
        /// The field (`NumMFs`, `MF2L`, `Type`, `rule`, ...), with its section.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A system that a file format cannot hold exactly.
    #[error("cannot write {what} as .{format}: {message}")]
    Unwritable {
        /// The format's extension.
        format: &'static str,
        /// The part of the system (a set, a rule, the reducer).
        what: String,
        /// Why, and what would do.
        message: String,
    },
    /// The caller asked to stop (Ctrl-C in the binding).
    #[error("interrupted")]
    Interrupted,
}

impl FlsError {
    /// The same error `by` points further on (a span of a split call).
    pub fn shifted(self, by: usize) -> Self {
        match self {
            FlsError::NoRuleFires { point } => FlsError::NoRuleFires { point: point + by },
            FlsError::ConsequentNotFinite { rule, value, point } => FlsError::ConsequentNotFinite {
                rule,
                value,
                point: point + by,
            },
            FlsError::ZeroLowerFiring { reducer, point } => FlsError::ZeroLowerFiring {
                reducer,
                point: point + by,
            },
            e => e,
        }
    }

    /// The same error at point `point` of a many-point call.
    pub fn at_point(self, point: usize) -> Self {
        match self {
            FlsError::NoRuleFires { .. } => FlsError::NoRuleFires { point },
            FlsError::ConsequentNotFinite { rule, value, .. } => {
                FlsError::ConsequentNotFinite { rule, value, point }
            }
            FlsError::ZeroLowerFiring { reducer, .. } => {
                FlsError::ZeroLowerFiring { reducer, point }
            }
            e => e,
        }
    }
}
