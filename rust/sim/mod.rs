//! Closed-loop simulation engine.

pub mod closed_loop;
pub mod metrics;
pub mod study;
pub mod trajectory;

pub use closed_loop::{
    ConstantVelocity, FnSource, SimConfig, SimLog, Simulator, VelocitySource, VelocitySteps,
    Waypoint, MAX_LOG_SAMPLES,
};

#[cfg(test)]
mod tests;
