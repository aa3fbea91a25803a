//! Errors of the vehicle model.
use thiserror::Error;

use super::envelope::Diverged;
use crate::error::ParamError;

/// What can go wrong with the vehicle alone (no controller involved).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VehicleError {
    /// A parameter, command, step or state outside its domain.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// No rotor speeds within the motor limits give thrust `m g` and zero moment.
    #[error(transparent)]
    HoverInfeasible(#[from] HoverInfeasible),
    /// The state left the envelope.
    #[error(transparent)]
    Diverged(#[from] Diverged),
}

/// No rotor speeds within the motor limits give thrust `m g` and zero moment.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error(
    "hover is infeasible: rotor {rotor} would need {speed} rad/s, outside \
     [min_rotor_speed, max_rotor_speed]"
)]
pub struct HoverInfeasible {
    /// The first rotor out of limits.
    pub rotor: usize,
    /// The speed it would need \[rad/s\].
    pub speed: f64,
}
