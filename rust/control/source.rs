//! Outer loops: the [`VelocitySource`] interface and the built-in sources.
//!
//! A velocity source is what the simulator samples every `control_dt` to get the set-point of
//! the geometric velocity controller. The fuzzy PID position controller of Fig. 6
//! ([`super::PositionController`]) is one; the others here are simple laws for tests, demos
//! and baselines. Sources are composed with the plant only by the simulator (`sim/`).
use std::fmt;

use nalgebra::Vector3;

use super::VelocityCommand;
use crate::check;
use crate::error::{Expected, ParamError};
use crate::uav::State;

/// A source failed to produce a command (e.g. a Python callable raised).
#[derive(Debug, Clone, PartialEq)]
pub struct SourceError {
    /// Simulation time of the failing call \[s\].
    pub t: f64,
    /// Description of the failure.
    pub message: String,
}

impl fmt::Display for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "velocity source failed at t = {} s: {}",
            self.t, self.message
        )
    }
}

impl std::error::Error for SourceError {}

/// Outer loop producing the velocity set-point.
///
/// Called every `control_dt` with the current time `t` \[s\], the sampling interval `dt`
/// \[s\] (for integrators/differentiators in e.g. a PID position controller) and the full
/// state (position and velocity in the world frame are what a position controller needs).
pub trait VelocitySource {
    /// Velocity command for time `t`. Errors stop the simulation and are returned as is.
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SourceError>;

    /// Called once at the start of every run (clear integrators here).
    fn reset(&mut self) {}
}

impl<S: VelocitySource + ?Sized> VelocitySource for &mut S {
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SourceError> {
        (**self).desired_velocity(t, dt, state)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// A constant velocity command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantVelocity(pub VelocityCommand);

impl VelocitySource for ConstantVelocity {
    fn desired_velocity(
        &mut self,
        _: f64,
        _: f64,
        _: &State,
    ) -> Result<VelocityCommand, SourceError> {
        Ok(self.0)
    }
}

/// Piecewise-constant schedule: command `k` is active for `times[k] <= t < times[k+1]`;
/// before `times[0]` the command is hover ([`VelocityCommand::default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct VelocitySteps {
    times: Vec<f64>,
    commands: Vec<VelocityCommand>,
}

impl VelocitySteps {
    /// `times` must be finite and strictly increasing, commands finite, lengths equal.
    pub fn new(times: Vec<f64>, commands: Vec<VelocityCommand>) -> Result<Self, ParamError> {
        if times.len() != commands.len() {
            return Err(ParamError::formatted(
                "velocities",
                format!("{} rows", commands.len()),
                Expected::Custom("must have one row per switching time".into()),
            ));
        }
        check::increasing("times", &times)?;
        if let Some(k) = commands.iter().position(|c| !c.is_finite()) {
            return Err(ParamError::new(
                format!("velocities[{k}]"),
                commands[k].velocity.as_slice(),
                Expected::Finite,
            ));
        }
        Ok(Self { times, commands })
    }

    /// The switching times \[s\].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The commands, one per switching time.
    pub fn commands(&self) -> &[VelocityCommand] {
        &self.commands
    }
}

impl VelocitySource for VelocitySteps {
    fn desired_velocity(
        &mut self,
        t: f64,
        _: f64,
        _: &State,
    ) -> Result<VelocityCommand, SourceError> {
        let k = self.times.partition_point(|&ti| ti <= t);
        Ok(if k == 0 {
            VelocityCommand::default()
        } else {
            self.commands[k - 1]
        })
    }
}

impl Waypoint {
    /// Default position gain \[1/s\].
    pub const DEFAULT_GAIN: f64 = 1.0;
    /// Default speed limit \[m/s\].
    pub const DEFAULT_MAX_SPEED: f64 = 2.0;
}

/// Proportional waypoint law, the simplest position loop: `v_d = sat(k_p (p* - p))` with the
/// saturation on `|v_d| <= max_speed` (direction preserved), fixed yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Target position, world \[m\].
    pub target: Vector3<f64>,
    /// Position gain `k_p` \[1/s\].
    pub gain: f64,
    /// Speed limit \[m/s\].
    pub max_speed: f64,
    /// Desired yaw \[rad\].
    pub yaw: f64,
}

impl Waypoint {
    /// Validated waypoint law (`gain > 0`, `max_speed > 0`, all finite).
    pub fn new(
        target: Vector3<f64>,
        gain: f64,
        max_speed: f64,
        yaw: f64,
    ) -> Result<Self, ParamError> {
        check::all_finite("position", target.as_slice())?;
        Ok(Self {
            target,
            gain: check::positive("gain", gain)?,
            max_speed: check::positive("max_speed", max_speed)?,
            yaw: check::finite("yaw", yaw)?,
        })
    }
}

impl VelocitySource for Waypoint {
    fn desired_velocity(
        &mut self,
        _: f64,
        _: f64,
        s: &State,
    ) -> Result<VelocityCommand, SourceError> {
        let mut v = (self.target - s.position) * self.gain;
        let n = v.norm();
        if n > self.max_speed {
            v *= self.max_speed / n;
        }
        Ok(VelocityCommand::new(v, self.yaw))
    }
}

/// Adapter turning a closure `FnMut(t, dt, &State) -> VelocityCommand` into a source.
pub struct FnSource<F>(pub F);

impl<F: FnMut(f64, f64, &State) -> VelocityCommand> VelocitySource for FnSource<F> {
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SourceError> {
        Ok((self.0)(t, dt, state))
    }
}
