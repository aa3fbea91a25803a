//! Flight controllers (Fig. 2 and Fig. 6), built on [`crate::fuzzy`], [`crate::fls`],
//! [`crate::uav`] and [`crate::reference`] only.
//!
//! * Outer loop: a [`VelocitySource`] turns the state into a [`VelocityCommand`]
//!   ([`source`]); the paper's is the [`PositionController`] ([`position`]) of three
//!   single-axis controllers ([`axis`]): the DI-IT2-FPID ([`fpid`]), a fuzzy PID on any
//!   two-input system of [`crate::fls`] ([`map`]) or a PID ([`pid`]).
//! * Inner loop: the geometric SE(3) velocity controller ([`geometric`], Lee, Leok,
//!   McClamroch 2010) turns the command into rotor-speed commands.
//! * Below it: the body-rate loop ([`rates`], the rate part of the geometric controller's
//!   attitude law) turns a collective thrust and body rates commanded from outside into
//!   rotor-speed commands.

pub mod axis;
pub mod fpid;
pub mod geometric;
pub mod map;
pub mod pid;
pub mod position;
pub mod rates;
pub mod source;

pub use axis::{AxisController, AxisOptions, AxisState};
pub use fpid::{Fpid, FpidGains, Law};
pub use geometric::{ControlOutput, GeometricGains, Setpoint, VelocityController};
pub use map::SystemMap;
pub use pid::Pid;
pub use position::PositionController;
pub use rates::{RateController, RatesCommand};
pub use source::{
    ConstantVelocity, FnSource, SourceError, VelocitySource, VelocitySteps, Waypoint,
};

use nalgebra::Vector3;

/// Set-point for the velocity controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityCommand {
    /// Desired velocity, world frame \[m/s\].
    pub velocity: Vector3<f64>,
    /// Desired yaw \[rad\]: the heading `b1c = (cos yaw, sin yaw, 0)`. The controller
    /// uses `b1d`, the projection of `b1c` on the plane normal to the desired thrust axis
    /// `b3d`, so while tilted the horizontal projection of `x_body` can differ from `yaw`
    /// (exactly equal when level).
    pub yaw: f64,
    /// Optional feed-forward acceleration, world frame \[m/s^2\] (usually zero).
    pub acceleration: Vector3<f64>,
}

impl Default for VelocityCommand {
    /// Hover: zero velocity, yaw 0, no feed-forward.
    fn default() -> Self {
        Self {
            velocity: Vector3::zeros(),
            yaw: 0.0,
            acceleration: Vector3::zeros(),
        }
    }
}

impl VelocityCommand {
    /// Velocity and yaw, no feed-forward.
    pub fn new(velocity: Vector3<f64>, yaw: f64) -> Self {
        Self {
            velocity,
            yaw,
            acceleration: Vector3::zeros(),
        }
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        self.velocity.iter().all(|x| x.is_finite())
            && self.yaw.is_finite()
            && self.acceleration.iter().all(|x| x.is_finite())
    }
}
