//! The vehicle: validated parameters plus what is derived from them once (allocation, `J^-1`).

use nalgebra::{Matrix3, Vector3, Vector4, Vector6};

use super::allocation::Allocator;
use super::error::{HoverInfeasible, VehicleError};
use super::params::Y6Params;
use super::state::State;
use crate::error::{Expected, ParamError};

/// A Y6 vehicle: validated parameters plus quantities derived once at construction.
#[derive(Clone, Debug, PartialEq)]
pub struct Y6 {
    pub(crate) params: Y6Params,
    pub(crate) allocator: Allocator,
    pub(crate) inertia_inv: Matrix3<f64>,
    pub(crate) inv_mass: f64,
    pub(crate) drag_per_mass: f64,
}

impl Y6 {
    /// Validate `params` and precompute the allocation pseudo-inverse and `J^{-1}`.
    pub fn new(params: Y6Params) -> Result<Self, ParamError> {
        params.validate()?;
        let allocator = Allocator::new(&params)?;
        // `validate` found a Cholesky factor, so the inverse exists
        let inertia_inv = params.inertia.try_inverse().unwrap_or_else(Matrix3::zeros);
        Ok(Self {
            inv_mass: 1.0 / params.mass,
            drag_per_mass: params.linear_drag / params.mass,
            params,
            allocator,
            inertia_inv,
        })
    }

    /// The vehicle parameters.
    pub fn params(&self) -> &Y6Params {
        &self.params
    }

    /// The control allocator built from the parameters.
    pub fn allocator(&self) -> &Allocator {
        &self.allocator
    }

    /// Wrench `[f; Mx; My; Mz]` (N, N m) produced by rotor speeds `w` (rad/s), each in
    /// `[0, max_rotor_speed]` (speeds are non-negative, the spin sign is a parameter; beyond
    /// the maximum no motor of this vehicle turns), else a [`ParamError`] naming
    /// `rotor_speeds[i]`. On that domain the wrench is finite (see [`Y6Params::validate`]).
    pub fn wrench(&self, rotor_speeds: &Vector6<f64>) -> Result<Vector4<f64>, ParamError> {
        let max = self.params.max_rotor_speed;
        if let Some(i) = rotor_speeds.iter().position(|&w| !(0.0..=max).contains(&w)) {
            return Err(ParamError::new(
                format!("rotor_speeds[{i}]"),
                rotor_speeds[i],
                Expected::Custom(format!("must lie within [0, max_rotor_speed = {max}]").into()),
            ));
        }
        Ok(self.allocator.wrench(rotor_speeds))
    }

    /// Rotor speeds (rad/s) producing thrust `m g` and zero moment, i.e. hover.
    ///
    /// Returns an error when hover needs a rotor outside `[min, max]` (infeasible hover).
    pub fn hover_rotor_speeds(&self) -> Result<Vector6<f64>, VehicleError> {
        let u = Vector4::new(self.params.mass * self.params.gravity, 0.0, 0.0, 0.0);
        let q = self.allocator.squared_speeds_unconstrained(&u);
        let (lo, hi) = self.allocator.squared_speed_limits();
        if let Some(rotor) = q.iter().position(|&x| x < lo || x > hi) {
            return Err(HoverInfeasible {
                rotor,
                speed: q[rotor].max(0.0).sqrt(),
            }
            .into());
        }
        Ok(q.map(f64::sqrt))
    }

    /// At rest at `position`, level, rotors at hover speed (stopped if hover is infeasible).
    pub fn hover_state(&self, position: Vector3<f64>) -> State {
        State {
            position,
            rotor_speeds: self
                .hover_rotor_speeds()
                .unwrap_or_else(|_| Vector6::zeros()),
            ..State::default()
        }
    }

    /// Check a user-supplied state against this vehicle (see [`State::validate`]).
    pub fn validate_state(&self, state: &State) -> Result<(), ParamError> {
        state.validate(&self.params)
    }
}
