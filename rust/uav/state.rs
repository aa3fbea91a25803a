//! The vehicle state and its validation.

use nalgebra::{Matrix3, Vector3, Vector6};

use super::params::Y6Params;
use crate::check;
use crate::error::{Expected, ParamError};
use crate::lanes::Real;

/// Full vehicle state of one flight.
pub type State = StateOf<f64>;

/// The vehicle state with components of type `T`: [`State`] for one flight, and the state of
/// four flights in lockstep for `T = ` [`crate::lanes::F64x4`] (lane `i` is flight `i`).
#[derive(Clone, Debug, PartialEq)]
pub struct StateOf<T: Real> {
    /// Position of the centre of mass, world frame \[m\].
    pub position: Vector3<T>,
    /// Velocity, world frame \[m/s\].
    pub velocity: Vector3<T>,
    /// Attitude, rotation body->world (orthonormal, det +1).
    pub rotation: Matrix3<T>,
    /// Angular velocity, body frame \[rad/s\].
    pub angular_velocity: Vector3<T>,
    /// Rotor speeds \[rad/s\] (always non-negative; the spin sign is a parameter).
    pub rotor_speeds: Vector6<T>,
}

impl Default for State {
    /// At rest at the origin, level, rotors stopped.
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            rotation: Matrix3::identity(),
            angular_velocity: Vector3::zeros(),
            rotor_speeds: Vector6::zeros(),
        }
    }
}

impl<T: Real> StateOf<T> {
    /// Per lane, whether every component is finite (every component tested, no branch per
    /// component: checked after every physics step).
    #[inline(always)]
    pub fn finite(&self) -> T::Mask {
        let finite = |ok: T::Mask, x: &T| T::and(ok, x.is_finite());
        let ok = self.position.iter().fold(T::all_true(), finite);
        let ok = self.velocity.iter().fold(ok, finite);
        let ok = self.angular_velocity.iter().fold(ok, finite);
        let ok = self.rotation.iter().fold(ok, finite);
        self.rotor_speeds.iter().fold(ok, finite)
    }
}

impl State {
    /// True if every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.finite()
    }

    /// Check a user-supplied state: finite, rotation orthonormal (defect <= 1e-6) with
    /// det +1, rotor speeds within the motor limits of `params`.
    pub fn validate(&self, params: &Y6Params) -> Result<(), ParamError> {
        check::all_finite("position", self.position.as_slice())?;
        check::all_finite("velocity", self.velocity.as_slice())?;
        check::all_finite("angular_velocity", self.angular_velocity.as_slice())?;
        check::rotation("rotation", &self.rotation, 1e-6)?;
        let (lo, hi) = (params.min_rotor_speed, params.max_rotor_speed);
        if let Some(i) = self
            .rotor_speeds
            .iter()
            .position(|&w| !(w >= lo && w <= hi))
        {
            return Err(ParamError::new(
                format!("rotor_speeds[{i}]"),
                self.rotor_speeds[i],
                Expected::Custom("must lie within [min_rotor_speed, max_rotor_speed]".into()),
            ));
        }
        Ok(())
    }
}
