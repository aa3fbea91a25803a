//! Y6 coaxial tricopter model (Section IV-A): parameters, control allocation, motors and
//! rigid-body dynamics. The plant depends only on [`crate::error`] and [`crate::check`].
//!
//! Conventions used throughout the crate (and by the Python binding):
//!
//! * SI units: metres, seconds, kilograms, radians, newtons, rad/s for rotor speeds.
//! * World frame ENU with `z` up; gravity acts along `-z`.
//! * Body frame FLU (x forward, y left, z up). The rotation matrix `R` maps body
//!   coordinates to world coordinates (`v_world = R v_body`).
//! * Angular velocity `Omega` is expressed in the body frame.
//! * Rotor spin sign `d_i = +1` means the rotor spins counter-clockwise seen from
//!   above (its angular velocity points along `+z_body`); its aerodynamic drag then
//!   applies a reaction moment `-d_i k_m,i w_i^2` about `z_body` to the airframe.
//!
//! Files, bottom up: [`params`] (and their sources), [`so3`], [`state`], [`envelope`],
//! [`allocation`], [`vehicle`] (the validated `Y6`), [`dynamics`] (its equations of motion);
//! the environment: [`wind`] (Dryden turbulence, gusts), [`atmosphere`] (the wind the vehicle
//! flies through), [`sensors`] (what the controllers measure), [`estimator`] (the
//! navigation filter they may see through).

pub mod allocation;
pub mod atmosphere;
pub mod dynamics;
pub mod envelope;
pub mod error;
pub mod estimator;
pub mod params;
pub mod sensors;
pub mod so3;
pub mod state;
pub mod vehicle;
pub mod wind;

pub use allocation::Allocator;
pub use atmosphere::{
    GustSpec, TurbulenceSpec, Wind, WindDirection, WindField, WindLevel, WindSpec,
};
pub use dynamics::MotorDecay;
pub use envelope::{Diverged, DivergenceReason, Envelope};
pub use error::VehicleError;
pub use estimator::{Ekf, Estimate, Estimator, FilterDiverged};
pub use params::{
    defaults, Matrix4x6, Matrix6x4, Y6Params, MAX_FULL_SPEED_WRENCH, MAX_ROTOR_SPEED_LIMIT,
    NUM_ROTORS,
};
pub use sensors::{GnssFix, ImuSample, Noise, Reading, Sensors};
pub use state::{State, StateOf};
pub use vehicle::Y6;

#[cfg(test)]
mod tests;
