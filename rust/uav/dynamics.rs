//! Rigid-body dynamics on `R^3 x SO(3)` with first-order motors, integrated by RK4.
//!
//! Equations (world ENU, body FLU, `R` body->world, `Omega` in body axes):
//!
//! ```text
//! p'     = v
//! v'     = (f / m) R e3 - g e3 - (c / m) v                  f = sum_i k_f,i w_i^2
//! R'     = R hat(Omega)
//! J Om'  = M - Omega x J Omega                              M = (A (w∘w))[1..4]
//! w_i'   = (w_cmd,i - w_i) / tau_i      tau_i = tau_up if w_cmd,i > w_i else tau_down
//! ```
//!
//! The motor equation is linear with the command held constant over a physics step
//! (zero-order hold), so it is solved exactly: `w(s) = w_cmd + (w0 - w_cmd) exp(-s / tau)`.
//! `w` approaches `w_cmd` monotonically, so the up/down choice cannot change within a step.
//! The rigid body is integrated by classical RK4 with the rotor wrench evaluated at the
//! exact stage times `0, h/2, h`, which keeps the scheme fourth order. After each step
//! `R` is pulled back to SO(3) with one Newton-Schulz iteration `R <- R (3I - R^T R) / 2`,
//! which removes the symmetric (non-orthogonal) part of the drift to second order in
//! the drift (RK4's per-step drift is `O(h^5)`, so the correction is far below `eps`)
//! without touching the rotation itself.

use nalgebra::{Matrix3, Vector3, Vector4, Vector6};
use thiserror::Error;

use super::y6::Y6;

/// Errors of the vehicle model, controller and simulation engine.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A parameter or input is out of its domain.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name (as spelled in the Python API).
        name: String,
        /// The offending value, formatted.
        value: String,
        /// What was expected.
        reason: String,
    },
    /// The state became non-finite or left the sane [`Envelope`].
    #[error(
        "flight diverged at t = {t} s ({reason}): position = {position:?} m, \
         velocity = {velocity:?} m/s, angular_velocity = {angular_velocity:?} rad/s"
    )]
    Diverged {
        /// Simulation time of the first offending state \[s\].
        t: f64,
        /// Which envelope limit was violated.
        reason: &'static str,
        /// Position at that time \[m\] (world).
        position: [f64; 3],
        /// Velocity at that time \[m/s\] (world).
        velocity: [f64; 3],
        /// Angular velocity at that time \[rad/s\] (body).
        angular_velocity: [f64; 3],
    },
    /// An external velocity source (e.g. a Python callable) failed.
    #[error("velocity source failed at t = {t} s: {message}")]
    Source {
        /// Simulation time of the failing call \[s\].
        t: f64,
        /// Description of the failure.
        message: String,
    },
}

/// Full vehicle state.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Position of the centre of mass, world frame \[m\].
    pub position: Vector3<f64>,
    /// Velocity, world frame \[m/s\].
    pub velocity: Vector3<f64>,
    /// Attitude, rotation body->world (orthonormal, det +1).
    pub rotation: Matrix3<f64>,
    /// Angular velocity, body frame \[rad/s\].
    pub angular_velocity: Vector3<f64>,
    /// Rotor speeds \[rad/s\] (always non-negative; the spin sign is a parameter).
    pub rotor_speeds: Vector6<f64>,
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

/// Sane flight envelope; leaving it stops a simulation with [`SimError::Diverged`].
///
/// The defaults are far outside anything a 1.5 kg multirotor can do (top speeds
/// ~20-30 m/s, body rates < 20 rad/s), so they only ever trigger on numerical blow-up or
/// grossly wrong parameters, never on an aggressive but physical flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// Maximum `|p|` \[m\]. Default 1e4.
    pub max_position: f64,
    /// Maximum `|v|` \[m/s\]. Default 500.
    pub max_velocity: f64,
    /// Maximum `|Omega|` \[rad/s\]. Default 1000.
    pub max_angular_velocity: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            max_position: 1e4,
            max_velocity: 500.0,
            max_angular_velocity: 1000.0,
        }
    }
}

impl Envelope {
    /// `Ok` if `state` is finite and inside the envelope, else [`SimError::Diverged`] at `t`.
    #[inline]
    pub fn check(&self, t: f64, state: &State) -> Result<(), SimError> {
        let reason = if !(state.position.iter().all(|x| x.is_finite())
            && state.velocity.iter().all(|x| x.is_finite())
            && state.angular_velocity.iter().all(|x| x.is_finite())
            && state.rotation.iter().all(|x| x.is_finite())
            && state.rotor_speeds.iter().all(|x| x.is_finite()))
        {
            "non-finite state"
        } else if state.position.norm_squared() > self.max_position.powi(2) {
            "|position| above envelope"
        } else if state.velocity.norm_squared() > self.max_velocity.powi(2) {
            "|velocity| above envelope"
        } else if state.angular_velocity.norm_squared() > self.max_angular_velocity.powi(2) {
            "|angular_velocity| above envelope"
        } else {
            return Ok(());
        };
        Err(SimError::Diverged {
            t,
            reason,
            position: state.position.into(),
            velocity: state.velocity.into(),
            angular_velocity: state.angular_velocity.into(),
        })
    }
}

/// `hat(w) x = w x x`.
#[inline]
pub fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)
}

/// Inverse of [`hat`]: the axial vector of the skew-symmetric part of `m`
/// (`vee(hat(w)) = w`; for a non-skew `m` the symmetric part is discarded).
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `|| R^T R - I ||_max`, the orthonormality defect of a rotation matrix.
pub fn orthonormality_error(r: &Matrix3<f64>) -> f64 {
    (r.transpose() * r - Matrix3::identity()).amax()
}

/// Exact first-order motor decay over half and full step: `exp(-dt / (2 tau))` for both
/// time constants (the full-step factor is its square).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorDecay {
    /// Step \[s\].
    pub dt: f64,
    /// `exp(-dt / (2 tau_up))`.
    pub half_up: f64,
    /// `exp(-dt / (2 tau_down))`.
    pub half_down: f64,
}

/// Time derivative of the rigid-body part of the state.
struct Deriv {
    dp: Vector3<f64>,
    dv: Vector3<f64>,
    dr: Matrix3<f64>,
    dw: Vector3<f64>,
}

impl Y6 {
    #[inline(always)]
    fn rigid_body_derivative(
        &self,
        v: &Vector3<f64>,
        r: &Matrix3<f64>,
        omega: &Vector3<f64>,
        wrench: &Vector4<f64>,
    ) -> Deriv {
        let p = &self.params;
        let moment = Vector3::new(wrench[1], wrench[2], wrench[3]);
        let j_omega = p.inertia * omega;
        let mut dv = r.column(2) * (wrench[0] * self.inv_mass) - v * self.drag_per_mass;
        dv[2] -= p.gravity;
        Deriv {
            dp: *v,
            dv,
            dr: r * hat(omega),
            dw: self.inertia_inv * (moment - omega.cross(&j_omega)),
        }
    }

    /// Advance `state` by one physics step `dt` (s) with rotor-speed commands held
    /// constant (rad/s; clamped to `[min_rotor_speed, max_rotor_speed]`).
    ///
    /// Unchecked fast path: `dt` must be finite and positive and the commands finite
    /// (NaN commands would propagate into the state). See [`Y6::try_step`].
    pub fn step(&self, state: &mut State, commands: &Vector6<f64>, dt: f64) {
        self.step_with(state, commands, &self.motor_decay(dt));
    }

    /// Motor decay factors for step `dt` (s), for [`Y6::step_with`].
    pub fn motor_decay(&self, dt: f64) -> MotorDecay {
        let p = &self.params;
        MotorDecay {
            dt,
            half_up: (-0.5 * dt / p.motor_time_constant_up).exp(),
            half_down: (-0.5 * dt / p.motor_time_constant_down).exp(),
        }
    }

    /// [`Y6::step`] with the motor decay factors precomputed for a fixed step `decay.dt`
    /// (two `exp` calls are a noticeable part of one step).
    pub fn step_with(&self, state: &mut State, commands: &Vector6<f64>, decay: &MotorDecay) {
        let p = &self.params;
        let h = decay.dt;
        // Exact first-order motor response at s = h/2 and s = h.
        let (half_up, half_down) = (decay.half_up, decay.half_down);
        let w0 = state.rotor_speeds;
        let mut w_half = Vector6::zeros();
        let mut w_full = Vector6::zeros();
        for i in 0..6 {
            let c = commands[i].clamp(p.min_rotor_speed, p.max_rotor_speed);
            let k = if c > w0[i] { half_up } else { half_down };
            let e = w0[i] - c;
            w_half[i] = c + e * k;
            w_full[i] = c + e * (k * k);
        }
        let u0 = self.allocator.wrench(&w0);
        let uh = self.allocator.wrench(&w_half);
        let u1 = self.allocator.wrench(&w_full);

        let (v, r, om) = (state.velocity, state.rotation, state.angular_velocity);
        let k1 = self.rigid_body_derivative(&v, &r, &om, &u0);
        let hh = 0.5 * h;
        let k2 = self.rigid_body_derivative(
            &(v + k1.dv * hh),
            &(r + k1.dr * hh),
            &(om + k1.dw * hh),
            &uh,
        );
        let k3 = self.rigid_body_derivative(
            &(v + k2.dv * hh),
            &(r + k2.dr * hh),
            &(om + k2.dw * hh),
            &uh,
        );
        let k4 =
            self.rigid_body_derivative(&(v + k3.dv * h), &(r + k3.dr * h), &(om + k3.dw * h), &u1);
        let h6 = h / 6.0;
        state.position += (k1.dp + (k2.dp + k3.dp) * 2.0 + k4.dp) * h6;
        state.velocity += (k1.dv + (k2.dv + k3.dv) * 2.0 + k4.dv) * h6;
        state.angular_velocity += (k1.dw + (k2.dw + k3.dw) * 2.0 + k4.dw) * h6;
        let r_new = r + (k1.dr + (k2.dr + k3.dr) * 2.0 + k4.dr) * h6;
        state.rotation = r_new * (Matrix3::identity() * 1.5 - (r_new.transpose() * r_new) * 0.5);
        state.rotor_speeds = w_full;
    }

    /// Checked step: validates `dt` and the commands, then checks the new state against
    /// `envelope` (time `t_after` is reported on divergence).
    pub fn try_step(
        &self,
        state: &mut State,
        commands: &Vector6<f64>,
        dt: f64,
        t_after: f64,
        envelope: &Envelope,
    ) -> Result<(), SimError> {
        check_dt("dt", dt)?;
        if let Some(i) = commands.iter().position(|x| !x.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: format!("rotor_speed_commands[{i}]"),
                value: format!("{}", commands[i]),
                reason: "must be finite".to_owned(),
            });
        }
        self.step(state, commands, dt);
        envelope.check(t_after, state)
    }

    /// Check a user-supplied state: finite, rotation orthonormal (defect <= 1e-6) with
    /// det +1, rotor speeds within the motor limits.
    pub fn validate_state(&self, state: &State) -> Result<(), SimError> {
        let bad = |name: &str, value: String, reason: &str| SimError::InvalidParameter {
            name: name.to_owned(),
            value,
            reason: reason.to_owned(),
        };
        for (name, x) in [
            ("position", &state.position),
            ("velocity", &state.velocity),
            ("angular_velocity", &state.angular_velocity),
        ] {
            if !x.iter().all(|v| v.is_finite()) {
                return Err(bad(name, format!("{:?}", x.as_slice()), "must be finite"));
            }
        }
        let r = &state.rotation;
        if !r.iter().all(|x| x.is_finite())
            || orthonormality_error(r) > 1e-6
            || r.determinant() < 0.0
        {
            return Err(bad(
                "rotation",
                super::y6::rows(r),
                "must be a rotation matrix (R^T R = I within 1e-6, det R = +1)",
            ));
        }
        let (lo, hi) = (self.params.min_rotor_speed, self.params.max_rotor_speed);
        if let Some(i) = state
            .rotor_speeds
            .iter()
            .position(|&w| !(w >= lo && w <= hi))
        {
            return Err(bad(
                &format!("rotor_speeds[{i}]"),
                format!("{}", state.rotor_speeds[i]),
                "must lie within [min_rotor_speed, max_rotor_speed]",
            ));
        }
        Ok(())
    }
}

/// `dt` must be finite and positive.
pub fn check_dt(name: &str, dt: f64) -> Result<(), SimError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name: name.to_owned(),
            value: format!("{dt}"),
            reason: "must be finite and > 0".to_owned(),
        })
    }
}
