//! Geometric velocity controller on SE(3).
//!
//! After T. Lee, M. Leok, N. H. McClamroch, "Geometric tracking control of a quadrotor UAV
//! on SE(3)", IEEE CDC 2010, and its extended version "Control of complex maneuvers for a
//! quadrotor UAV using geometric methods on SE(3)" (arXiv:1003.2005v4), with the
//! position loop replaced by a velocity loop and the signs rewritten for a z-up (ENU) world:
//!
//! ```text
//! a    = -k_v ∘ (v - v_d) + g e3 + a_ff                         (commanded acceleration)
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

use super::VelocityCommand;
use crate::check;
use crate::error::{Expected, ParamError};
use crate::uav::so3::vee;
use crate::uav::{Allocator, State, Y6Params, Y6};

/// Gains and limits of [`VelocityController`].
#[derive(Clone, Debug, PartialEq)]
pub struct GeometricGains {
    /// Velocity gain per world axis \[1/s\] (acceleration per unit velocity error).
    pub k_v: Vector3<f64>,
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
            allocator: vehicle.allocator().clone(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &GeometricGains {
        &self.gains
    }

    /// Thrust and moment for `state` and `cmd` (see the module equations).
    pub fn wrench(&self, state: &State, cmd: &VelocityCommand) -> ControlOutput {
        self.wrench_at(state, &Setpoint::new(*cmd))
    }

    /// [`VelocityController::wrench`] with the heading precomputed.
    pub fn wrench_at(&self, state: &State, sp: &Setpoint) -> ControlOutput {
        let cmd = &sp.command;
        let g = &self.gains;
        let mut a = -g.k_v.component_mul(&(state.velocity - cmd.velocity)) + cmd.acceleration;
        a[2] = (a[2] + self.gravity).max(g.min_vertical_acceleration);
        // Plain sqrt: libm's overflow-safe hypot is several times slower and |a| is small.
        let horizontal = (a[0] * a[0] + a[1] * a[1]).sqrt();
        let max_horizontal = a[2] * self.tan_max_tilt;
        if horizontal > max_horizontal {
            let s = max_horizontal / horizontal;
            a[0] *= s;
            a[1] *= s;
        }
        let r = &state.rotation;
        let thrust = (self.mass * a.dot(&r.column(2))).max(self.min_thrust);
        let b3 = a.normalize();
        let b1c = &sp.heading;
        // b3 has a positive z component, so it is never parallel to the horizontal b1c.
        let b2 = b3.cross(b1c).normalize();
        let b1 = b2.cross(&b3);
        let rd = Matrix3::from_columns(&[b1, b2, b3]);
        let rd_t_r = rd.transpose() * r;
        let e_r = attitude_error(&rd_t_r);
        let omega = &state.angular_velocity;
        let e_w = *omega;
        let moment = -g.k_r.component_mul(&e_r) - g.k_omega.component_mul(&e_w)
            + omega.cross(&(self.inertia * omega));
        ControlOutput {
            thrust,
            moment,
            acceleration: a,
            desired_rotation: rd,
            attitude_error: e_r,
            angular_velocity_error: e_w,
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
        let out = self.wrench_at(state, sp);
        self.allocator.allocate(&Vector4::new(
            out.thrust,
            out.moment[0],
            out.moment[1],
            out.moment[2],
        ))
    }
}
