//! Rigid-body dynamics on `R^3 x SO(3)` with first-order motors, integrated by RK4.
//!
//! Equations (world ENU, body FLU, `R` body->world, `Omega` in body axes):
//!
//! ```text
//! p'     = v
//! v'     = (f / m) R e3 - g e3 + F_d / m                    f = sum_i k_f,i w_i^2
//! F_d    = -c v_a - k_d (sum_i w_i) (v_a - (v_a . z_b) z_b)  v_a = v - w_wind, z_b = R e3
//! R'     = R hat(Omega)
//! J Om'  = M - Omega x J Omega                              M = (A (w∘w))[1..4]
//! w_i'   = (w_cmd,i - w_i) / tau_i      tau_i = tau_up if w_cmd,i > w_i else tau_down
//! ```
//!
//! The motor equation is linear with the command held constant over a physics step
//! (zero-order hold), so it is solved exactly: `w(s) = w_cmd + (w0 - w_cmd) exp(-s / tau)`.
//! `w` approaches `w_cmd` monotonically, so the up/down choice cannot change within a step.
//! The drag `F_d` acts on the velocity relative to the air (`w_wind`, world, held constant over
//! a step: the wind is sampled at the wind rate and held, [`crate::uav::wind::WindField`]):
//! linear drag `c` and the rotor drag of RotorS `k_d` ([`super::Y6Params::rotor_drag`]), the
//! rotor speeds taken at each stage like the wrench.
//! The rigid body is integrated by classical RK4 with the rotor wrench evaluated at the
//! exact stage times `0, h/2, h`, which keeps the scheme fourth order. After each step
//! `R` is pulled back to SO(3) with one Newton-Schulz iteration `R <- R (3I - R^T R) / 2`,
//! which removes the symmetric (non-orthogonal) part of the drift to second order in
//! the drift (RK4's per-step drift is `O(h^5)`, so the correction is far below `eps`)
//! without touching the rotation itself.

use nalgebra::{Matrix3, Vector3, Vector4, Vector6};

use super::envelope::Envelope;
use super::error::VehicleError;
use super::so3::{hat, reorthonormalise};
use super::state::{State, StateOf};
use super::vehicle::Y6;
use crate::check;
use crate::lanes::{mul, Lanes, Real};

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
struct Deriv<T: Real> {
    dp: Vector3<T>,
    dv: Vector3<T>,
    dr: Matrix3<T>,
    dw: Vector3<T>,
}

impl Y6 {
    /// The rigid-body derivative of the module equations at one RK4 stage. `wind: None` is
    /// still air: `v_a = v` without the subtraction, the same bits as a zero wind (`x - (+0)` is
    /// `x` for every `x`, `-0` and NaN included). The rotor drag's `sum_i w_i` of `speeds` is
    /// only formed when `k_d != 0` (its one use).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn rigid_body_derivative<T: Real>(
        &self,
        v: &Vector3<T>,
        r: &Matrix3<T>,
        omega: &Vector3<T>,
        wrench: &Vector4<T>,
        wind: Option<&Vector3<T>>,
        speeds: &Vector6<T>,
    ) -> Deriv<T> {
        let p = &self.params;
        let moment = Vector3::new(wrench[1], wrench[2], wrench[3]);
        let j_omega = mul(&p.inertia.map(T::splat), omega);
        let z_b = r.column(2);
        let v_a = match wind {
            Some(w) => v - w,
            None => *v,
        };
        let mut dv =
            z_b * (wrench[0] * T::splat(self.inv_mass)) - v_a * T::splat(self.drag_per_mass);
        // a branch, not a multiplication by 0: without rotor drag the flight is bit-identical
        // to the model without the term
        if p.rotor_drag != 0.0 {
            let in_plane = v_a - z_b * z_b.dot(&v_a);
            dv -= in_plane * (T::splat(p.rotor_drag) * speeds.sum() * T::splat(self.inv_mass));
        }
        dv[2] -= T::splat(p.gravity);
        Deriv {
            dp: *v,
            dv,
            dr: mul(r, &hat(omega)),
            dw: mul(
                &self.inertia_inv.map(T::splat),
                &(moment - omega.cross(&j_omega)),
            ),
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
        let u0 = self.allocator.wrench(&state.rotor_speeds);
        self.advance(state, commands, decay, None, &u0);
    }

    /// [`Y6::step_with`] for `N` states at once, one per lane (lane `i` gets the bits of
    /// `step_with` of state `i`), at the dispatch level of [`crate::simd`]: the physics of a
    /// lockstep run ([`crate::sim::Simulator::run_lockstep`]) alone, for benchmarks.
    pub fn step_lanes<const N: usize>(
        &self,
        state: &mut StateOf<Lanes<N>>,
        commands: &Vector6<Lanes<N>>,
        decay: &MotorDecay,
    ) {
        crate::simd::dispatch(
            #[inline(always)]
            || {
                let u0 = self.allocator.wrench(&state.rotor_speeds);
                self.advance(state, commands, decay, None, &u0);
            },
        )
    }

    /// [`Y6::step_with`] in a wind `wind` (world \[m/s\], held over the step): the drag acts on
    /// the velocity relative to the air.
    pub fn step_in_wind(
        &self,
        state: &mut State,
        commands: &Vector6<f64>,
        decay: &MotorDecay,
        wind: &Vector3<f64>,
    ) {
        let u0 = self.allocator.wrench(&state.rotor_speeds);
        self.advance(state, commands, decay, Some(wind), &u0);
    }

    /// One RK4 step (module equations) given `u0`, the wrench of `state.rotor_speeds`; returns
    /// the wrench of the new rotor speeds, which is the `u0` of the next step: a loop that
    /// passes it on evaluates two wrenches per step instead of three (the same expression of
    /// the same speeds, so the same bits). `wind: None` is still air (the bits of a zero wind).
    ///
    /// Generic over [`Real`]: `T = f64` is one flight, [`crate::lanes::F64x4`] four in
    /// lockstep (lane `i` gets the bits of the `f64` step of flight `i`).
    #[inline(always)]
    pub(crate) fn advance<T: Real>(
        &self,
        state: &mut StateOf<T>,
        commands: &Vector6<T>,
        decay: &MotorDecay,
        wind: Option<&Vector3<T>>,
        u0: &Vector4<T>,
    ) -> Vector4<T> {
        let p = &self.params;
        let h = T::splat(decay.dt);
        // Exact first-order motor response at s = h/2 and s = h.
        let (half_up, half_down) = (T::splat(decay.half_up), T::splat(decay.half_down));
        let w0 = state.rotor_speeds;
        let mut w_half = Vector6::zeros();
        let mut w_full = Vector6::zeros();
        for i in 0..6 {
            let c = commands[i].clamp(p.min_rotor_speed, p.max_rotor_speed);
            let k = T::select(c.gt(w0[i]), half_up, half_down);
            let e = w0[i] - c;
            w_half[i] = c + e * k;
            w_full[i] = c + e * (k * k);
        }

        // The stages in turn, each RK4 sum `k1 + 2 (k2 + k3) + k4` formed as soon as its terms
        // exist (the same expression tree, so the same bits) so that fewer stages stay live.
        let (v, r, om) = (state.velocity, state.rotation, state.angular_velocity);
        let k1 = self.rigid_body_derivative(&v, &r, &om, u0, wind, &w0);
        let hh = T::splat(0.5 * decay.dt);
        let uh = self.allocator.wrench(&w_half);
        let k2 = self.rigid_body_derivative(
            &(v + k1.dv * hh),
            &(r + k1.dr * hh),
            &(om + k1.dw * hh),
            &uh,
            wind,
            &w_half,
        );
        let k3 = self.rigid_body_derivative(
            &(v + k2.dv * hh),
            &(r + k2.dr * hh),
            &(om + k2.dw * hh),
            &uh,
            wind,
            &w_half,
        );
        let two = T::splat(2.0);
        let sum_p = k1.dp + (k2.dp + k3.dp) * two;
        let sum_v = k1.dv + (k2.dv + k3.dv) * two;
        let sum_w = k1.dw + (k2.dw + k3.dw) * two;
        let sum_r = k1.dr + (k2.dr + k3.dr) * two;
        let u1 = self.allocator.wrench(&w_full);
        let k4 = self.rigid_body_derivative(
            &(v + k3.dv * h),
            &(r + k3.dr * h),
            &(om + k3.dw * h),
            &u1,
            wind,
            &w_full,
        );
        let h6 = T::splat(decay.dt / 6.0);
        state.position += (sum_p + k4.dp) * h6;
        state.velocity += (sum_v + k4.dv) * h6;
        state.angular_velocity += (sum_w + k4.dw) * h6;
        let r_new = r + (sum_r + k4.dr) * h6;
        state.rotation = reorthonormalise(&r_new);
        state.rotor_speeds = w_full;
        u1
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
    ) -> Result<(), VehicleError> {
        check::positive("dt", dt)?;
        if let Some(i) = commands.iter().position(|x| !x.is_finite()) {
            return Err(crate::error::ParamError::new(
                format!("rotor_speed_commands[{i}]"),
                commands[i],
                crate::error::Expected::Finite,
            )
            .into());
        }
        self.step(state, commands, dt);
        Ok(envelope.check(t_after, state)?)
    }
}
