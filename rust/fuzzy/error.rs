//! Typed errors of the fuzzy core. Bad parameters (alphas, cores, rule grids, targets of eq. 18)
//! are a [`ParamError`] naming the parameter and its value; the rest are the domain failures of
//! eq. (12).
use thiserror::Error;

pub use crate::error::ParamError;

/// What can go wrong when building or evaluating a fuzzy system.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FuzzyError {
    /// A parameter outside its domain: an FOU parameter `alpha_j` of eq. (10) outside (0, 1],
    /// their product below [`crate::fuzzy::sets::MIN_ALPHA_PRODUCT`], bad cores, a bad rule
    /// grid, an aggressiveness outside [sqrt(2),
    /// [`crate::fuzzy::closed_form::MAX_AGGRESSIVENESS`]].
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A firing interval that is not 0 <= lower <= upper < inf.
    #[error(
        "firing interval of rule {index} must satisfy 0 <= lower <= upper < inf, got [{lower}, {upper}]"
    )]
    BadFiring {
        /// Position of the rule in the caller's list.
        index: usize,
        /// Lower firing degree.
        lower: f64,
        /// Upper firing degree.
        upper: f64,
    },
    /// A consequent that is NaN or infinite.
    #[error("consequent of rule {index} must be finite, got {value:?}")]
    BadConsequent {
        /// Position of the rule in the caller's list.
        index: usize,
        /// The consequent.
        value: f64,
    },
    /// Every upper firing degree is zero: the type-reduced set of eq. (12) is empty and no output
    /// is defined. The systems built by [`crate::fuzzy::FuzzySystem`] never reach this, because
    /// their triangular partitions cover the whole (saturated) input plane.
    #[error("no rule fires (every upper firing degree is zero), so eq. (12) is undefined")]
    NoRuleFires,
    /// The working copy of the rules that the exact type reduction sorts could not be
    /// allocated (it needs two of them, each the size of the rules, beside the caller's).
    #[error("unable to allocate {bytes} bytes for a working copy of {rules} rules")]
    OutOfMemory {
        /// Number of rules.
        rules: usize,
        /// Bytes of the copy that could not be had.
        bytes: usize,
    },
}
