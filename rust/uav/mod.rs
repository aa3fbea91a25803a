//! Y6 coaxial tricopter model: parameters, control allocation, motors and rigid-body dynamics.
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

pub mod dynamics;
pub mod y6;

pub use dynamics::{Envelope, MotorDecay, SimError, State};
pub use y6::{Allocator, Matrix4x6, Matrix6x4, Y6Params, NUM_ROTORS, Y6};

#[cfg(test)]
mod tests;
