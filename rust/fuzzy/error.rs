//! Typed errors of the fuzzy core. Every message names the offending parameter and its value.
use thiserror::Error;

/// What can go wrong when building or evaluating a fuzzy system.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FuzzyError {
    /// An FOU parameter `alpha_j` of eq. (10) outside (0, 1] (NaN and infinities included).
    #[error("{name} must be a finite number in (0, 1], got {value:?}")]
    AlphaOutOfRange { name: &'static str, value: f64 },
    /// `alpha1 * alpha2` below [`crate::fuzzy::sets::MIN_ALPHA_PRODUCT`]: the map would underflow.
    #[error("alpha1 * alpha2 must be >= 1e-150 (smaller FOUs underflow the map), got alpha1 = {alpha1:?}, alpha2 = {alpha2:?}")]
    AlphaProductTooSmall { alpha1: f64, alpha2: f64 },
    /// A parameter that must be a finite real number is NaN or infinite.
    #[error("{name} must be finite, got {value:?}")]
    NotFinite { name: &'static str, value: f64 },
    /// Eq. (18) is at least sqrt(2) (its value at alpha1*alpha2 = 1), so smaller targets have no
    /// FOU that reaches them.
    #[error("aggressiveness must be a finite number >= sqrt(2) = 1.41421356..., got {value:?}")]
    AggressivenessOutOfRange { value: f64 },
    /// Cores of a triangular partition must be finite and strictly increasing, at least two.
    #[error("{name} must hold at least two finite, strictly increasing cores whose spacings and their reciprocals are normal floats, got {cores:?}")]
    BadCores { name: &'static str, cores: Vec<f64> },
    /// The consequent grid does not match the partitions, or holds a non-finite value.
    #[error("rules: {reason}")]
    BadRules { reason: String },
    /// A firing interval that is not 0 <= lower <= upper < inf.
    #[error(
        "firing interval of rule {index} must satisfy 0 <= lower <= upper < inf, got [{lower}, {upper}]"
    )]
    BadFiring {
        index: usize,
        lower: f64,
        upper: f64,
    },
    /// A consequent that is NaN or infinite.
    #[error("consequent of rule {index} must be finite, got {value:?}")]
    BadConsequent { index: usize, value: f64 },
    /// Every upper firing degree is zero: the type-reduced set of eq. (12) is empty and no output
    /// is defined. The systems built by [`crate::fuzzy::FuzzySystem`] never reach this, because
    /// their triangular partitions cover the whole (saturated) input plane.
    #[error("no rule fires (every upper firing degree is zero), so eq. (12) is undefined")]
    NoRuleFires,
}
