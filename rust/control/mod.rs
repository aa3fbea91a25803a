//! Flight controllers.
//!
//! [`geometric`] holds the SE(3) velocity controller (Lee, Leok, McClamroch 2010) that turns a
//! [`VelocityCommand`] into rotor-speed commands. Outer loops (e.g. the fuzzy PID position
//! controller) produce [`VelocityCommand`]s through [`crate::sim::VelocitySource`].

pub mod fpid;
pub mod geometric;
pub mod position;

pub use fpid::{AxisController, AxisOptions, Fpid, FpidGains, Pid};
pub use geometric::{ControlOutput, GeometricGains, Setpoint, VelocityController};
pub use position::PositionController;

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
