//! Errors of a flight: every lower layer's error, converted once with `From`.
use thiserror::Error;

use crate::control::SourceError;
use crate::error::ParamError;
use crate::uav::error::HoverInfeasible;
use crate::uav::{Diverged, VehicleError};

/// What can stop a flight (or a study made of flights).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FlightError {
    /// A parameter of the flight, vehicle, controller, reference or study is out of its domain.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The vehicle cannot hover within its motor limits.
    #[error(transparent)]
    HoverInfeasible(#[from] HoverInfeasible),
    /// The state became non-finite or left the envelope.
    #[error(transparent)]
    Diverged(#[from] Diverged),
    /// The flight was interrupted (e.g. by Ctrl-C) before it ended.
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Simulation time at the interruption \[s\].
        t: f64,
    },
    /// The velocity source failed (e.g. a Python callable raised).
    #[error(transparent)]
    Source(#[from] SourceError),
}

impl From<VehicleError> for FlightError {
    fn from(e: VehicleError) -> Self {
        match e {
            VehicleError::Param(p) => FlightError::Param(p),
            VehicleError::HoverInfeasible(h) => FlightError::HoverInfeasible(h),
            VehicleError::Diverged(d) => FlightError::Diverged(d),
        }
    }
}
