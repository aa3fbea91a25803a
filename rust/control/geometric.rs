//! Geometric velocity controller on SE(3).
//!
//! After T. Lee, M. Leok, N. H. McClamroch, "Geometric tracking control of a quadrotor UAV
//! on SE(3)", IEEE CDC 2010, and its extended version "Control of complex maneuvers for a
//! quadrotor UAV using geometric methods on SE(3)" (arXiv:1003.2005v4), with the
//! position loop replaced by a velocity loop and the signs rewritten for a z-up (ENU) world:
//!
//! ```text
//! a    = -k_v ∘ (v - v_d) + g e3 + a_ff + a_I                   (commanded acceleration)
//! a_I  <- clamp(a_I - k_vi ∘ (v - v_d) dt, +-a_I,max)          (velocity integral, per axis)
//! a    <- tilt limit: a_z >= a_z,min, |a_xy| <= a_z tan(theta_max)
//! f    = max(m a . R e3, f_min),  f_min = 0.1 m g               (Lee eq. (12), z up)
//! b3d  = a / |a|,  b1c = (cos psi, sin psi, 0)
//! b2d  = b3d x b1c / |b3d x b1c|,  b1d = b2d x b3d,  R_d = [b1d b2d b3d]
//! e_R  = sin(theta) n          = 1/2 vee(E - E^T)               (Lee eq. (10)), theta <= 90 deg
//!        sqrt(2) sin(theta/2) n = vee(E - E^T) / sqrt(2 (1 + tr E)),  theta >  90 deg
//!        (E = R_d^T R, a rotation by theta about the unit axis n)
//! e_Om = Omega - R^T R_d Omega_d,  Omega_d = 0
//! M    = -k_R ∘ e_R - k_Om ∘ e_Om + Omega x J Omega              (Lee eq. (13), Omega_d = 0)
//! ```
//!
//! Beyond 90 deg the attitude error switches to the improved error of the extended paper
//! (a 180 deg yaw command or an inverted start is recovered), the thrust command is floored at
//! [`MIN_THRUST_FRACTION`] of the weight, and `Omega_d = 0`; why: `docs/geometric_controller.md`.

use nalgebra::{Matrix3, Vector3, Vector4, Vector6};

use super::rates::RateController;
use super::VelocityCommand;
use crate::check;
use crate::error::{Expected, ParamError};
use crate::float::{ilogb, pow2, scale_by_steps};
use crate::lanes::{is_diagonal, mul, mul_diagonal_or_full, Real};
use crate::uav::so3::vee;
use crate::uav::{Allocator, State, Y6Params, Y6};

/// Gains and limits of [`VelocityController`].
#[derive(Clone, Debug, PartialEq)]
pub struct GeometricGains {
    /// Velocity gain per world axis \[1/s\] (acceleration per unit velocity error).
    pub k_v: Vector3<f64>,
    /// Velocity-integral gain per world axis \[1/s^2\] (rate of the commanded acceleration
    /// per unit velocity error), `>= 0`; 0 (the default): no integral, the paper's loop.
    /// PX4's and ArduPilot's velocity controllers have one: it holds station in a steady
    /// wind, where a proportional loop keeps a velocity error of `F_wind / (m k_v)`.
    pub k_vi: Vector3<f64>,
    /// Anti-windup bound of the velocity integral \[m/s^2\] per axis, `>= 0`: the integral is
    /// clamped to `[-max, max]` after every update (clamping, not back-calculation: the tilt
    /// limit acts on the sum `a` afterwards, so a clamp at about what the tilt limit can
    /// deliver horizontally keeps the integral from winding beyond what it could ever use).
    pub max_velocity_integral: f64,
    /// Attitude gain per body axis \[N m/rad\].
    pub k_r: Vector3<f64>,
    /// Angular-rate gain per body axis \[N m s/rad\].
    pub k_omega: Vector3<f64>,
    /// Maximum commanded tilt of `b3d` from vertical \[rad\], in `(0, pi/2)`.
    pub max_tilt: f64,
    /// Lower bound on the commanded vertical acceleration `a_z` \[m/s^2\], `> 0`; keeps
    /// `b3d` in the upper hemisphere (a multirotor cannot push itself down).
    pub min_vertical_acceleration: f64,
}

/// Default velocity bandwidth `k_v` \[1/s\]: first-order velocity response with a 0.5 s time
/// constant, well below the attitude loop.
pub const DEFAULT_K_V: f64 = 2.0;
/// Default roll/pitch natural frequency \[rad/s\] (8x the velocity bandwidth; motor lag
/// of 12.5-25 ms costs < 25 deg of phase at this frequency).
pub const DEFAULT_ATTITUDE_FREQUENCY: f64 = 16.0;
/// Default yaw natural frequency \[rad/s\]: the Y6 yaw authority (`k_m/k_f = 0.016 m`
/// acting through the upper/lower speed split) is ~10x smaller than roll/pitch authority.
pub const DEFAULT_YAW_FREQUENCY: f64 = 4.0;
/// Default damping ratio of the attitude loops (critical damping: no overshoot).
pub const DEFAULT_DAMPING: f64 = 1.0;
/// Default tilt limit \[rad\] (35 deg): with `T/W = 2.08` this leaves thrust for
/// altitude hold plus roll/pitch authority (`cos 35 deg = 0.82`).
pub const DEFAULT_MAX_TILT: f64 = 35.0 * std::f64::consts::PI / 180.0;
/// Default minimum vertical acceleration \[m/s^2\].
pub const DEFAULT_MIN_VERTICAL_ACCELERATION: f64 = 1.0;
/// Default bound of the velocity integral \[m/s^2\]: about the horizontal acceleration the
/// default tilt limit leaves at hover (`g tan 35 deg = 6.9`).
pub const DEFAULT_MAX_VELOCITY_INTEGRAL: f64 = 7.0;
/// The velocity-integral gain of the uncertainty studies \[1/s^2\] (the velocity loop's
/// integral corner `k_vi / k_v = 0.5 rad/s`, a quarter of the default velocity bandwidth, so
/// the loop keeps its phase margin): what `montecarlo` and `tune` fly unless told otherwise.
pub const STUDY_K_VI: f64 = 1.0;
/// Floor of the thrust command as a fraction of the weight `m g` (10 %): keeps the rotors
/// spinning when `m a . R e3 <= 0` (tilt beyond 90 deg) so the moments keep authority, while
/// adding at most 0.1 g of downward push when the vehicle is inverted.
pub const MIN_THRUST_FRACTION: f64 = 0.1;
/// `1 + tr(R_d^T R)` below which [`attitude_error`] takes the axis from the symmetric part.
const NEAR_PI: f64 = 1e-6;

impl GeometricGains {
    /// Gains from loop frequencies: `k_R = J_ii w_n^2`, `k_Om = 2 zeta w_n J_ii` per body
    /// axis (the closed attitude loop is then `J e'' + k_Om e' + k_R e = 0` for small errors).
    pub fn from_bandwidth(
        inertia: &Matrix3<f64>,
        k_v: f64,
        attitude_frequency: f64,
        yaw_frequency: f64,
        damping: f64,
    ) -> Self {
        let d = inertia.diagonal();
        let w = Vector3::new(attitude_frequency, attitude_frequency, yaw_frequency);
        Self {
            k_v: Vector3::repeat(k_v),
            k_vi: Vector3::zeros(),
            max_velocity_integral: DEFAULT_MAX_VELOCITY_INTEGRAL,
            k_r: d.component_mul(&w.component_mul(&w)),
            k_omega: d.component_mul(&w) * (2.0 * damping),
            max_tilt: DEFAULT_MAX_TILT,
            min_vertical_acceleration: DEFAULT_MIN_VERTICAL_ACCELERATION,
        }
    }

    /// Default gains for a vehicle (they scale with its inertia).
    pub fn for_vehicle(params: &Y6Params) -> Self {
        Self::from_bandwidth(
            &params.inertia,
            DEFAULT_K_V,
            DEFAULT_ATTITUDE_FREQUENCY,
            DEFAULT_YAW_FREQUENCY,
            DEFAULT_DAMPING,
        )
    }

    /// Check gains: all finite and `> 0`, tilt limit in `(0, pi/2)`.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, g) in [
            ("k_v", &self.k_v),
            ("k_r", &self.k_r),
            ("k_omega", &self.k_omega),
        ] {
            if !g.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(ParamError::new(name, g.as_slice(), Expected::Positive));
            }
        }
        if !self.k_vi.iter().all(|x| x.is_finite() && *x >= 0.0) {
            return Err(ParamError::new(
                "k_vi",
                self.k_vi.as_slice(),
                Expected::NonNegative,
            ));
        }
        check::non_negative("max_velocity_integral", self.max_velocity_integral)?;
        if !(self.max_tilt > 0.0 && self.max_tilt < std::f64::consts::FRAC_PI_2) {
            return Err(ParamError::custom(
                "max_tilt",
                self.max_tilt,
                "must be in (0, pi/2) rad",
            ));
        }
        check::positive("min_vertical_acceleration", self.min_vertical_acceleration)?;
        Ok(())
    }
}

impl Default for GeometricGains {
    /// [`GeometricGains::for_vehicle`] with the default Y6.
    fn default() -> Self {
        Self::for_vehicle(&Y6Params::default())
    }
}

/// A [`VelocityCommand`] with its heading `b1c = (cos psi, sin psi, 0)` precomputed: the
/// set-point changes only at the outer-loop rate while the controller runs at the physics
/// rate, and `sin_cos` is a noticeable part of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    /// The command.
    pub command: VelocityCommand,
    heading: Vector3<f64>,
}

impl Setpoint {
    /// Precompute the heading of `command`.
    pub fn new(command: VelocityCommand) -> Self {
        let (s, c) = command.yaw.sin_cos();
        Self {
            command,
            heading: Vector3::new(c, s, 0.0),
        }
    }

    /// The heading `b1c = (cos psi, sin psi, 0)`.
    pub fn heading(&self) -> &Vector3<f64> {
        &self.heading
    }
}

impl From<VelocityCommand> for Setpoint {
    fn from(command: VelocityCommand) -> Self {
        Self::new(command)
    }
}

/// Intermediate quantities of one controller evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// Collective thrust command \[N\].
    pub thrust: f64,
    /// Body moment command \[N m\].
    pub moment: Vector3<f64>,
    /// Commanded acceleration after the tilt limit (world) \[m/s^2\].
    pub acceleration: Vector3<f64>,
    /// Desired attitude `R_d` (body->world).
    pub desired_rotation: Matrix3<f64>,
    /// Attitude error `e_R` for an error rotation `R_d^T R` of angle `theta` about the unit
    /// axis `n` (dimensionless): `sin(theta) n` up to 90 deg, `sqrt(2) sin(theta / 2) n`
    /// beyond (`sqrt(2)` at `pi`); see [`attitude_error`].
    pub attitude_error: Vector3<f64>,
    /// Angular-velocity error `e_Omega` \[rad/s\].
    pub angular_velocity_error: Vector3<f64>,
}

/// SE(3) velocity controller plus the vehicle model it needs (mass, inertia, allocation).
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityController {
    gains: GeometricGains,
    mass: f64,
    gravity: f64,
    inertia: Matrix3<f64>,
    /// Whether `inertia` is diagonal ([`crate::lanes::mul_diagonal_or_full`]).
    diagonal: bool,
    allocator: Allocator,
    /// `tan(max_tilt)`, fixed at construction (gains are immutable afterwards).
    tan_max_tilt: f64,
    /// `MIN_THRUST_FRACTION m g` \[N\].
    min_thrust: f64,
}

/// Attitude error for `E = R_d^T R`, a rotation by `theta` about the unit axis `n` (module
/// docs): `sin(theta) n` up to 90 deg, `sqrt(2) sin(theta / 2) n` beyond.
pub fn attitude_error(rd_t_r: &Matrix3<f64>) -> Vector3<f64> {
    let e = rd_t_r;
    // vee(E - E^T) = 2 vee(E) = 2 sin(theta) n (scaling by 2 and 0.5 is exact).
    let v = vee(e) * 2.0;
    let tr = e.trace(); // = 1 + 2 cos(theta)
    if tr >= 1.0 {
        return vee(e); // theta <= 90 deg: Lee (CDC 2010) eq. (10)
    }
    let one_plus_tr = 1.0 + tr; // = 4 cos^2(theta / 2)
    if one_plus_tr > NEAR_PI {
        return v / (2.0 * one_plus_tr).sqrt();
    }
    // theta ~ pi: (E + E^T) / 2 - cos(theta) I = (1 - cos theta) n n^T.
    let cos = 0.5 * (tr - 1.0);
    let b = (e + e.transpose()) * 0.5 - Matrix3::identity() * cos;
    let k = b.diagonal().imax();
    let mut n = b.column(k).into_owned();
    let norm = n.norm();
    if norm.is_nan() || norm <= 0.0 {
        return Vector3::zeros(); // not a rotation (NaN input): no meaningful error
    }
    n /= norm;
    if n.dot(&v) < 0.0 {
        n = -n;
    }
    // sqrt(2) sin(theta / 2) = sqrt(1 - cos theta).
    n * (1.0 - cos).max(0.0).sqrt()
}

/// `(v 2^-e, e)` with the largest component of `v 2^-e` in `[1, 2)` (`e = 0` for `v = 0`).
fn scaled(v: &Vector3<f64>) -> (Vector3<f64>, i32) {
    let m = v.amax();
    if m == 0.0 {
        return (*v, 0);
    }
    let e = ilogb(m).max(-1022);
    (v.map(|x| scale_by_steps(x, -e)), e)
}

impl VelocityController {
    /// Controller for `vehicle` (its mass, inertia and allocation form the internal model).
    pub fn new(vehicle: &Y6, gains: GeometricGains) -> Result<Self, ParamError> {
        gains.validate()?;
        let p = vehicle.params();
        Ok(Self {
            tan_max_tilt: gains.max_tilt.tan(),
            min_thrust: MIN_THRUST_FRACTION * p.mass * p.gravity,
            gains,
            mass: p.mass,
            gravity: p.gravity,
            inertia: p.inertia,
            diagonal: is_diagonal(&p.inertia),
            allocator: vehicle.allocator().clone(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &GeometricGains {
        &self.gains
    }

    /// The rate part of this controller's attitude law as a loop of its own
    /// ([`super::rates`]): its angular-rate gain `k_Omega`, inertia and allocation, for a
    /// collective thrust and body rates commanded from outside (the gains were validated at
    /// construction).
    pub fn rate_loop(&self) -> RateController {
        RateController::from_model(
            self.gains.k_omega,
            self.inertia,
            self.allocator.clone(),
            self.mass * self.gravity,
        )
    }

    /// Whether the velocity loop has an integral (some `k_vi > 0` and a bound `> 0`): without
    /// one the integral stays zero and the loop is the paper's, bit for bit.
    #[inline]
    pub fn has_velocity_integral(&self) -> bool {
        self.gains.max_velocity_integral > 0.0 && self.gains.k_vi.iter().any(|&k| k > 0.0)
    }

    /// One update of the velocity integral `a_I` \[m/s^2\] over `dt` \[s\] for the measured
    /// velocity `velocity` and the command's `desired_velocity` (module equations):
    /// `a_I - k_vi (v - v_d) dt`, clamped per axis to `+-max_velocity_integral`. A non-finite
    /// term leaves that axis at its bound (the clamp of an infinity) or unchanged (NaN): the
    /// integral stays finite.
    #[inline]
    pub fn integrate_velocity(
        &self,
        integral: &mut Vector3<f64>,
        velocity: &Vector3<f64>,
        desired_velocity: &Vector3<f64>,
        dt: f64,
    ) {
        let g = &self.gains;
        let max = g.max_velocity_integral;
        for i in 0..3 {
            let next = integral[i] - g.k_vi[i] * (velocity[i] - desired_velocity[i]) * dt;
            if !next.is_nan() {
                integral[i] = next.clamp(-max, max);
            }
        }
    }

    /// Check a velocity integral \[m/s^2\] given from outside: finite and within
    /// `+-max_velocity_integral` on every axis (what [`VelocityController::integrate_velocity`]
    /// keeps it to).
    pub fn check_velocity_integral(&self, integral: &Vector3<f64>) -> Result<(), ParamError> {
        let max = self.gains.max_velocity_integral;
        if integral.iter().all(|x| x.abs() <= max) {
            return Ok(());
        }
        Err(ParamError::new(
            "velocity_integral",
            integral.as_slice(),
            Expected::Custom(
                format!("must be finite and within +-max_velocity_integral = {max}").into(),
            ),
        ))
    }

    /// `sp` with the velocity integral `integral` \[m/s^2\] added to its feed-forward
    /// acceleration: what [`VelocityController::command_at`] then flies is the law with the
    /// integral (module equations).
    #[inline]
    pub fn with_integral(sp: &Setpoint, integral: &Vector3<f64>) -> Setpoint {
        let mut out = *sp;
        out.command.acceleration += integral;
        out
    }

    /// The rotor-speed command for `state` tracking `velocity` \[m/s\] at `yaw` \[rad\] with
    /// the velocity integral `integral` \[m/s^2\] kept by the caller, as the closed loop keeps
    /// it; with `dt` \[s\] the integral then advances one step. A non-finite `yaw`, or a `dt`
    /// that is not > 0, is refused before anything changes.
    pub fn command_with_integral(
        &self,
        state: &State,
        velocity: &Vector3<f64>,
        yaw: f64,
        dt: Option<f64>,
        integral: &mut Vector3<f64>,
    ) -> Result<Vector6<f64>, ParamError> {
        let yaw = check::finite("desired_yaw", yaw)?;
        if let Some(dt) = dt {
            check::positive("dt", dt)?;
        }
        let sp = Setpoint::new(VelocityCommand::new(*velocity, yaw));
        let w = self.command_at(state, &Self::with_integral(&sp, integral));
        if let Some(dt) = dt {
            self.integrate_velocity(integral, &state.velocity, velocity, dt);
        }
        Ok(w)
    }

    /// Thrust and moment for `state` and `cmd` (see the module equations).
    pub fn wrench(&self, state: &State, cmd: &VelocityCommand) -> ControlOutput {
        self.wrench_at(state, &Setpoint::new(*cmd))
    }

    /// [`VelocityController::wrench`] with the heading precomputed.
    ///
    /// Finite for every finite state and command (and any validated gains and vehicle):
    /// where `|a|` is beyond `[1e-150, 1e150]` (its squares would over- or underflow) the
    /// acceleration is handled at a power-of-two scale, and a moment whose terms overflow
    /// (e.g. the gyroscopic `Omega x J Omega` beyond `|Omega| ~ 1e154`) is summed at a common
    /// power-of-two scale and, if it is beyond the float range, brought back to a magnitude of
    /// 1e300 with its direction kept; the allocator saturates such requests anyway. Inside
    /// those ranges the result is the plain formula, bit for bit.
    ///
    /// Inlined: [`VelocityController::command_at`] uses the thrust and the moment only, and the
    /// rest of the output need not be formed or stored in the loop.
    #[inline]
    pub fn wrench_at(&self, state: &State, sp: &Setpoint) -> ControlOutput {
        let cmd = &sp.command;
        let g = &self.gains;
        let mut a = -g.k_v.component_mul(&(state.velocity - cmd.velocity)) + cmd.acceleration;
        a[2] = (a[2] + self.gravity).max(g.min_vertical_acceleration);
        let r = &state.rotation;
        // a[2] >= min_vertical_acceleration > 0; a may be infinite (k_v (v - v_d) overflows),
        // never NaN
        let (a, b3, thrust) = if a[2] >= 1e-150 && a.amax() <= 1e150 {
            self.tilt_limited(a, r)
        } else {
            self.far_tilt_limited(a, r)
        };
        let thrust = thrust.min(f64::MAX).max(self.min_thrust);
        let b1c = &sp.heading;
        // b3 has a positive z component, so it is never parallel to the horizontal b1c.
        let b2 = b3.cross(b1c).normalize();
        let b1 = b2.cross(&b3);
        let rd = Matrix3::from_columns(&[b1, b2, b3]);
        let rd_t_r = rd.transpose() * r;
        let e_r = attitude_error(&rd_t_r);
        let omega = &state.angular_velocity;
        let e_w = *omega;
        let mut moment = -g.k_r.component_mul(&e_r) - g.k_omega.component_mul(&e_w)
            + omega.cross(&mul_diagonal_or_full(&self.inertia, self.diagonal, omega));
        if !moment.iter().fold(true, |ok, x| ok & x.is_finite()) {
            moment = self.far_moment(&e_r, omega);
        }
        ControlOutput {
            thrust,
            moment,
            acceleration: a,
            desired_rotation: rd,
            attitude_error: e_r,
            angular_velocity_error: e_w,
        }
    }

    /// The tilt limit on `a` (|a| in [1e-150, 1e150] or so, where squares neither over- nor
    /// underflow), the thrust axis `b3 = a / |a|` and `m a . R e3` (before the floor).
    #[inline(always)]
    fn tilt_limited(
        &self,
        mut a: Vector3<f64>,
        r: &Matrix3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, f64) {
        // Plain sqrt: libm's overflow-safe hypot is several times slower and |a| is small.
        let horizontal = (a[0] * a[0] + a[1] * a[1]).sqrt();
        let max_horizontal = a[2] * self.tan_max_tilt;
        if horizontal > max_horizontal {
            let s = max_horizontal / horizontal;
            a[0] *= s;
            a[1] *= s;
        }
        let thrust = self.mass * a.dot(&r.column(2));
        (a, a.normalize(), thrust)
    }

    /// [`VelocityController::tilt_limited`] for any `a` with `a[2] > 0` (infinite components
    /// read as +-`f64::MAX`): the horizontal part and the result at power-of-two scales of
    /// their own, so that nothing over- or underflows; the acceleration returned is clamped
    /// to the float range.
    #[cold]
    fn far_tilt_limited(
        &self,
        a: Vector3<f64>,
        r: &Matrix3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, f64) {
        let a = a.map(|x| x.clamp(-f64::MAX, f64::MAX));
        // the horizontal part as d 2^kxy, with |d| in [1, 2 sqrt 2) (less if subnormal)
        let kxy = ilogb(a[0].abs().max(a[1].abs())).max(-1022);
        let d = nalgebra::Vector2::new(scale_by_steps(a[0], -kxy), scale_by_steps(a[1], -kxy));
        let hd = d.norm();
        let limited = hd > 0.0 && hd > scale_by_steps(a[2], -kxy) * self.tan_max_tilt;
        // the result as v 2^k, v of order 1 (its largest component in [1, 2 tan(max_tilt)])
        let (v, k) = if limited {
            // |a_xy| brought to a_z tan(max_tilt), at the scale of a_z
            let k = ilogb(a[2]).max(-1022);
            let vz = scale_by_steps(a[2], -k);
            let s = vz * self.tan_max_tilt / hd;
            (Vector3::new(d[0] * s, d[1] * s, vz), k)
        } else {
            let k = ilogb(a.amax()).max(-1022);
            (a.map(|x| scale_by_steps(x, -k)), k)
        };
        let thrust = scale_by_steps(self.mass * v.dot(&r.column(2)), k);
        let a = v.map(|x| scale_by_steps(x, k).clamp(-f64::MAX, f64::MAX));
        (a, v.normalize(), thrust)
    }

    /// `-k_R e_R - k_Om Omega + Omega x J Omega` when the plain sum overflows: each term as
    /// `2^E t` with `t` of order 1 (gains, `Omega` and `J` scaled by powers of two), summed at
    /// the largest `E`; beyond the float range, scaled to magnitude 1e300, direction kept.
    #[cold]
    fn far_moment(&self, e_r: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
        let g = &self.gains;
        let (kr, ekr) = scaled(&g.k_r);
        let (ko, eko) = scaled(&g.k_omega);
        let (w, ew) = scaled(omega);
        let ej = ilogb(self.inertia.amax()).clamp(-1022, 1022);
        let j = self.inertia * pow2(-ej);
        let terms = [
            (-kr.component_mul(e_r), ekr),
            (-ko.component_mul(&w), eko + ew),
            (w.cross(&(j * w)), 2 * ew + ej),
        ];
        // the scale of the largest non-zero term (a zero term, e.g. the gyroscopic one about
        // a principal axis, has no scale)
        let nonzero = |t: &&(Vector3<f64>, i32)| t.0.amax() > 0.0;
        let Some(top) = terms.iter().filter(nonzero).map(|t| t.1).max() else {
            return Vector3::zeros();
        };
        let sum: Vector3<f64> = terms
            .iter()
            .map(|(t, e)| t.map(|x| scale_by_steps(x, e - top)))
            .sum();
        let (unit, e) = scaled(&sum);
        if unit.amax() == 0.0 {
            Vector3::zeros()
        } else if top.saturating_add(e) < 1000 {
            unit.map(|x| scale_by_steps(x, top + e))
        } else {
            unit * (1e300 / unit.amax())
        }
    }

    /// Rotor-speed commands \[rad/s\] for `state` and `cmd`.
    #[inline]
    pub fn command(&self, state: &State, cmd: &VelocityCommand) -> Vector6<f64> {
        self.command_at(state, &Setpoint::new(*cmd))
    }

    /// [`VelocityController::command`] with the heading precomputed.
    #[inline]
    pub fn command_at(&self, state: &State, sp: &Setpoint) -> Vector6<f64> {
        let (w, plain) = self.plain_command(
            &state.velocity,
            &state.rotation,
            &state.angular_velocity,
            &sp.command.velocity,
            &sp.command.acceleration,
            &sp.heading,
        );
        if plain {
            w
        } else {
            self.general_command(state, sp)
        }
    }

    /// [`VelocityController::command_at`] through the whole law (every range, every
    /// saturation).
    #[cold]
    #[inline(never)]
    fn general_command(&self, state: &State, sp: &Setpoint) -> Vector6<f64> {
        let out = self.wrench_at(state, sp);
        self.allocator.allocate(&Vector4::new(
            out.thrust,
            out.moment[0],
            out.moment[1],
            out.moment[2],
        ))
    }

    /// The common case of [`VelocityController::command_at`], for one flight or lanes of
    /// several (`crate::lanes`): the acceleration in the plain range of
    /// [`VelocityController::wrench_at`], an attitude error below 90 deg, a finite moment and
    /// an allocation without saturation ([`Allocator`]'s plain case). Returns the commands and,
    /// per lane, whether that case applies; where it does, they are `command_at`'s bits (the
    /// same operations in the same order: the tilt limit's branch becomes a select of the
    /// same values), where it does not they are meaningless.
    #[inline(always)]
    pub(crate) fn plain_command<T: Real>(
        &self,
        velocity: &Vector3<T>,
        r: &Matrix3<T>,
        omega: &Vector3<T>,
        desired_velocity: &Vector3<T>,
        feed_forward: &Vector3<T>,
        b1c: &Vector3<T>,
    ) -> (Vector6<T>, T::Mask) {
        let g = &self.gains;
        let splat = |v: &Vector3<f64>| v.map(T::splat);
        let mut a = -splat(&g.k_v).component_mul(&(velocity - desired_velocity)) + feed_forward;
        a[2] = (a[2] + T::splat(self.gravity)).max(T::splat(g.min_vertical_acceleration));
        let (big, tiny) = (T::splat(1e150), T::splat(1e-150));
        let in_range = a
            .iter()
            .fold(a[2].ge(tiny), |ok, x| T::and(ok, x.abs().le(big)));
        // tilt_limited
        let horizontal = (a[0] * a[0] + a[1] * a[1]).sqrt();
        let max_horizontal = a[2] * T::splat(self.tan_max_tilt);
        let limited = horizontal.gt(max_horizontal);
        let s = max_horizontal / horizontal;
        a[0] = T::select(limited, a[0] * s, a[0]);
        a[1] = T::select(limited, a[1] * s, a[1]);
        let thrust = T::splat(self.mass) * a.dot(&r.column(2));
        let b3 = normalized(&a);
        let thrust = thrust
            .min(T::splat(f64::MAX))
            .max(T::splat(self.min_thrust));
        let b2 = normalized(&b3.cross(b1c));
        let b1 = b2.cross(&b3);
        let rd = Matrix3::from_columns(&[b1, b2, b3]);
        let e = mul(&rd.transpose(), r);
        // attitude_error below 90 deg
        let small_angle = e.trace().ge(T::one());
        let e_r = vee(&e);
        let moment = -splat(&g.k_r).component_mul(&e_r) - splat(&g.k_omega).component_mul(omega)
            + omega.cross(&mul_diagonal_or_full(
                &self.inertia.map(T::splat),
                self.diagonal,
                omega,
            ));
        let finite = moment.iter().fold(T::and(in_range, small_angle), |ok, x| {
            T::and(ok, x.is_finite())
        });
        let (w, allocated) = self
            .allocator
            .plain(&Vector4::new(thrust, moment[0], moment[1], moment[2]));
        (w, T::and(finite, allocated))
    }
}

/// `v / |v|` as nalgebra's `normalize` forms it (`|v| = sqrt(v . v)`, each component divided).
#[inline(always)]
fn normalized<T: Real>(v: &Vector3<T>) -> Vector3<T> {
    let n = v.dot(v).sqrt();
    v.map(|x| x / n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn controller(gains: GeometricGains, params: Y6Params) -> (VelocityController, Y6) {
        let y6 = Y6::new(params).unwrap();
        (VelocityController::new(&y6, gains).unwrap(), y6)
    }

    fn tilted() -> Matrix3<f64> {
        *nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.1).matrix()
    }

    #[test]
    fn a_command_with_its_integral_refuses_a_bad_yaw_or_step_and_advances_the_integral() {
        let gains = GeometricGains {
            k_vi: Vector3::repeat(1.0),
            max_velocity_integral: 5.0,
            ..GeometricGains::default()
        };
        let (c, y6) = controller(gains, Y6Params::default());
        let s = y6.hover_state(Vector3::zeros());
        let v = Vector3::new(1.0, 0.0, 0.0);
        let mut integral = Vector3::zeros();
        let e = c.command_with_integral(&s, &v, f64::NAN, None, &mut integral);
        assert_eq!(e.unwrap_err().name, "desired_yaw");
        let e = c.command_with_integral(&s, &v, 0.0, Some(0.0), &mut integral);
        assert_eq!(e.unwrap_err().name, "dt");
        let held = c
            .command_with_integral(&s, &v, 0.0, None, &mut integral)
            .unwrap();
        assert_eq!(integral, Vector3::zeros());
        let stepped = c
            .command_with_integral(&s, &v, 0.0, Some(0.01), &mut integral)
            .unwrap();
        assert_eq!(held, stepped);
        assert!(integral.x > 0.0 && integral.y == 0.0);
    }

    /// The printed law, as it was computed before the far-range paths were added.
    fn plain(c: &VelocityController, s: &State, cmd: &VelocityCommand) -> (f64, Vector3<f64>) {
        let g = &c.gains;
        let mut a = -g.k_v.component_mul(&(s.velocity - cmd.velocity)) + cmd.acceleration;
        a[2] = (a[2] + c.gravity).max(g.min_vertical_acceleration);
        let horizontal = (a[0] * a[0] + a[1] * a[1]).sqrt();
        let max_horizontal = a[2] * c.tan_max_tilt;
        if horizontal > max_horizontal {
            let k = max_horizontal / horizontal;
            a[0] *= k;
            a[1] *= k;
        }
        let thrust = (c.mass * a.dot(&s.rotation.column(2))).max(c.min_thrust);
        let b3 = a.normalize();
        let b1c = Vector3::new(cmd.yaw.cos(), cmd.yaw.sin(), 0.0);
        let b2 = b3.cross(&b1c).normalize();
        let rd = Matrix3::from_columns(&[b2.cross(&b3), b2, b3]);
        let e_r = attitude_error(&(rd.transpose() * s.rotation));
        let w = &s.angular_velocity;
        let m = -g.k_r.component_mul(&e_r) - g.k_omega.component_mul(w) + w.cross(&(c.inertia * w));
        (thrust, m)
    }

    fn assert_finite_within_limits(c: &VelocityController, y6: &Y6, s: &State, v: Vector3<f64>) {
        let out = c.wrench(s, &VelocityCommand::new(v, 0.7));
        assert!(
            out.thrust.is_finite() && out.moment.iter().all(|x| x.is_finite()),
            "{out:?}"
        );
        assert!(out.acceleration.iter().all(|x| x.is_finite()), "{out:?}");
        let w = c.command(s, &VelocityCommand::new(v, 0.7));
        let max = y6.params().max_rotor_speed;
        assert!(
            w.iter().all(|&x| (0.0..=max).contains(&x)),
            "{w:?} for {s:?}"
        );
    }

    #[test]
    fn ordinary_states_give_the_plain_law_bit_for_bit() {
        let (c, _) = controller(GeometricGains::default(), Y6Params::default());
        for (v, w, vd) in [
            ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
            ([1.0, -2.0, 0.5], [0.3, -1.0, 2.0], [3.0, 0.0, -1.0]),
            ([40.0, 10.0, -30.0], [50.0, -20.0, 10.0], [-5.0, 5.0, 0.0]),
            ([1e-3, 0.0, 0.0], [900.0, 0.0, -900.0], [0.0, 0.0, 1e-3]),
        ] {
            let s = State {
                velocity: Vector3::from(v),
                angular_velocity: Vector3::from(w),
                rotation: tilted(),
                ..State::default()
            };
            let cmd = VelocityCommand::new(Vector3::from(vd), -0.4);
            let out = c.wrench(&s, &cmd);
            assert_eq!((out.thrust, out.moment), plain(&c, &s, &cmd));
        }
    }

    #[test]
    fn huge_angular_velocity_gives_finite_saturated_commands() {
        let (c, y6) = controller(GeometricGains::default(), Y6Params::default());
        for m in [1e150, 1e155, 1e200, 1e300, f64::MAX] {
            for dir in [
                [1.0, 0.0, 0.0],
                [0.6, -0.8, 0.0],
                [0.3, 0.5, -0.8],
                [-1.0, 1.0, 1.0],
            ] {
                let s = State {
                    angular_velocity: Vector3::from(dir) * m,
                    rotation: tilted(),
                    ..State::default()
                };
                assert_finite_within_limits(&c, &y6, &s, Vector3::zeros());
            }
        }
        // along a principal axis the gyroscopic term vanishes: the damping alone remains,
        // opposing the spin; k_omega |Omega| overflows: brought back to 1e300, direction kept
        let s = State {
            angular_velocity: Vector3::new(f64::MAX, 0.0, 0.0),
            ..State::default()
        };
        let m = c.wrench(&s, &VelocityCommand::default()).moment;
        assert_eq!(m, Vector3::new(-1e300, 0.0, 0.0));
    }

    #[test]
    fn far_moment_is_the_plain_sum_where_that_is_finite() {
        let (c, _) = controller(GeometricGains::default(), Y6Params::default());
        let e_r = Vector3::new(0.3, -0.1, 0.7);
        for w in [[1.0, 2.0, 3.0], [1e5, -3e4, 2e6], [1e100, 1e99, -1e100]] {
            let w = Vector3::from(w);
            let g = &c.gains;
            let plain = -g.k_r.component_mul(&e_r) - g.k_omega.component_mul(&w)
                + w.cross(&(c.inertia * w));
            let far = c.far_moment(&e_r, &w);
            assert!(
                (far - plain).amax() <= 1e-15 * plain.amax(),
                "{far:?} vs {plain:?}"
            );
        }
    }

    #[test]
    fn extreme_gains_and_velocities_give_finite_commands() {
        let d = GeometricGains::default();
        let weightless = Y6Params {
            gravity: 0.0,
            ..Y6Params::default()
        };
        for (gains, params) in [
            (
                GeometricGains {
                    k_v: Vector3::repeat(1e300),
                    k_r: Vector3::repeat(f64::MAX),
                    k_omega: Vector3::repeat(1e300),
                    ..d.clone()
                },
                Y6Params::default(),
            ),
            (
                GeometricGains {
                    min_vertical_acceleration: 5e-324,
                    k_v: Vector3::repeat(1e-300),
                    ..d.clone()
                },
                weightless.clone(),
            ),
            (
                GeometricGains {
                    min_vertical_acceleration: 1e-300,
                    max_tilt: std::f64::consts::FRAC_PI_2 * (1.0 - 1e-16),
                    ..d.clone()
                },
                weightless,
            ),
        ] {
            let (c, y6) = controller(gains, params);
            for (v, vd) in [
                (1e308, -1e308),
                (f64::MAX, -f64::MAX),
                (1e-300, 0.0),
                (0.0, 0.0),
                (1e200, 3.0),
            ] {
                for w in [0.0, 1e-300, 3.0, 1e160, f64::MAX] {
                    let s = State {
                        velocity: Vector3::new(v, -v, 0.5 * v),
                        angular_velocity: Vector3::new(w, -w, 0.5 * w),
                        rotation: tilted(),
                        ..State::default()
                    };
                    assert_finite_within_limits(&c, &y6, &s, Vector3::new(vd, 0.0, -vd));
                }
            }
        }
    }

    /// Velocity `v`, angular velocity `w`, attitude from the Euler angles `angles`.
    fn moving(v: [f64; 3], w: [f64; 3], angles: [f64; 3]) -> State {
        State {
            velocity: Vector3::from(v),
            angular_velocity: Vector3::from(w),
            rotation: *nalgebra::Rotation3::from_euler_angles(angles[0], angles[1], angles[2])
                .matrix(),
            ..State::default()
        }
    }

    fn magnitude() -> impl Strategy<Value = f64> {
        (prop::bool::ANY, -320.0..308.25f64)
            .prop_map(|(neg, e)| if neg { -1.0 } else { 1.0 } * 10f64.powf(e).min(f64::MAX))
    }

    proptest! {
        // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
        #![proptest_config(prop::test_runner::contextualize_config(
            ProptestConfig::with_cases(3000)
        ))]

        /// Any finite velocity, angular velocity and command (magnitudes log-uniform over the
        /// whole float range) at any attitude: finite thrust and moment, rotor speeds within
        /// the limits.
        #[test]
        fn every_finite_state_gives_finite_commands(
            v in prop::array::uniform3(magnitude()), w in prop::array::uniform3(magnitude()),
            vd in prop::array::uniform3(magnitude()), angles in prop::array::uniform3(-3.2..3.2f64),
            kv in -300.0..300.0f64, kr in -300.0..300.0f64, kw in -300.0..300.0f64,
            az in -323.0..300.0f64, zero_g in prop::bool::ANY
        ) {
            let d = GeometricGains::default();
            let gains = GeometricGains {
                k_v: Vector3::repeat(10f64.powf(kv)),
                k_r: d.k_r * 10f64.powf(kr),
                k_omega: d.k_omega * 10f64.powf(kw),
                min_vertical_acceleration: 10f64.powf(az).max(5e-324),
                ..d
            };
            let params = Y6Params {
                gravity: if zero_g { 0.0 } else { 9.81 },
                ..Y6Params::default()
            };
            let (c, y6) = controller(gains, params);
            let s = moving(v, w, angles);
            assert_finite_within_limits(&c, &y6, &s, Vector3::from(vd));
        }

        /// Where the plain case applies (one flight, or a lane of two: `crate::lanes`) it is
        /// the general law to the bit, and a lane's answer does not depend on its neighbour;
        /// states near hover to large errors, so both outcomes of the test occur.
        #[test]
        fn the_plain_case_is_the_general_law(
            v in prop::array::uniform3(-40.0..40.0f64), w in prop::array::uniform3(-30.0..30.0f64),
            vd in prop::array::uniform3(-40.0..40.0f64), angles in prop::array::uniform3(-3.2..3.2f64),
            yaw in -4.0..4.0f64, other in prop::array::uniform3(-40.0..40.0f64)
        ) {
            use crate::lanes::{F64x2, Pack};
            let (c, _) = controller(GeometricGains::default(), Y6Params::default());
            let s = moving(v, w, angles);
            let sp = Setpoint::new(VelocityCommand::new(Vector3::from(vd), yaw));
            let general = c.general_command(&s, &sp);
            let (w1, plain) = c.plain_command(
                &s.velocity, &s.rotation, &s.angular_velocity,
                &sp.command.velocity, &sp.command.acceleration, &sp.heading,
            );
            if plain {
                prop_assert_eq!(w1.map(f64::to_bits), general.map(f64::to_bits));
            }
            prop_assert_eq!(c.command_at(&s, &sp).map(f64::to_bits), general.map(f64::to_bits));
            // lane 0 this state, lane 1 another velocity
            let pair = |a: &Vector3<f64>, b: &Vector3<f64>| {
                Vector3::from_fn(|i, _| F64x2::from_lanes(|l| if l == 0 { a[i] } else { b[i] }))
            };
            let both = |x: &Vector3<f64>| pair(x, x);
            let (w2, m2) = c.plain_command(
                &pair(&s.velocity, &Vector3::from(other)),
                &s.rotation.map(F64x2::splat),
                &both(&s.angular_velocity),
                &both(&sp.command.velocity),
                &both(&sp.command.acceleration),
                &both(&sp.heading),
            );
            prop_assert_eq!(F64x2::mask_lane(m2, 0), plain);
            if plain {
                prop_assert_eq!(w2.map(|x| x.lane(0).to_bits()), general.map(f64::to_bits));
            }
        }
    }
}
