//! The composer: the closed-loop engine, its log and metrics, and the studies of Section IV.
//! The only module that puts reference, controllers and plant together.

pub mod disturbance;
pub mod engine;
pub mod error;
pub mod lockstep;
pub mod log;
pub mod metrics;
pub mod stepper;
pub mod study;

pub use disturbance::{Calm, Disturbance, Environment, Surroundings};
pub use engine::{Cancel, Ratios, SimConfig, Simulator, INTERRUPT_EVERY};
pub use error::FlightError;
pub use lockstep::{LaneRun, SPLIT_EVERY};
pub use log::{SimLog, MAX_LOG_SAMPLES};
pub use stepper::{step_all, Command, Observed, Stepper, Steps, OBSERVATION_LEN};
