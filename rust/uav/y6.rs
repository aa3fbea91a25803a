//! Y6 coaxial tricopter: parameters, rotor layout, control allocation and motor limits.
//!
//! Rotor order (index `i`): `[0, 1]` = upper/lower rotor on the front-left arm (60 deg),
//! `[2, 3]` = upper/lower on the tail arm (180 deg), `[4, 5]` = upper/lower on the
//! front-right arm (300 deg); angles are measured from `+x_body` towards `+y_body`.
//! Upper rotors spin counter-clockwise seen from above (`d = +1`), lower rotors clockwise
//! (`d = -1`), the usual "Y6B" arrangement in which yaw is controlled by the speed
//! difference between the upper and lower layer and roll/pitch by the per-arm total thrust.

use nalgebra::{Matrix3, Matrix4, SMatrix, Vector3, Vector4, Vector6};

use super::dynamics::SimError;

/// Number of rotors of the Y6.
pub const NUM_ROTORS: usize = 6;

/// Allocation (effectiveness) matrix type: squared rotor speeds -> `[f; Mx; My; Mz]`.
pub type Matrix4x6 = SMatrix<f64, 4, 6>;
/// Pseudo-inverse of the allocation matrix: `[f; Mx; My; Mz]` -> squared rotor speeds.
pub type Matrix6x4 = SMatrix<f64, 6, 4>;

/// Default parameter values and their sources.
pub mod defaults {
    /// Vehicle mass \[kg\]. RotorS `firefly.xacro` (AscTec Firefly), `mass = 1.5`.
    pub const MASS: f64 = 1.5;
    /// Principal inertia about body x \[kg m^2\]. RotorS `firefly.xacro`, `body_inertia ixx`.
    pub const IXX: f64 = 0.034_756_3;
    /// Principal inertia about body y \[kg m^2\]. RotorS `firefly.xacro`, `body_inertia iyy`.
    pub const IYY: f64 = 0.045_892_9;
    /// Principal inertia about body z \[kg m^2\]. RotorS `firefly.xacro`, `body_inertia izz`.
    pub const IZZ: f64 = 0.0977;
    /// Arm length, centre to rotor axis \[m\]. RotorS `firefly.xacro`, `arm_length = 0.215`.
    pub const ARM_LENGTH: f64 = 0.215;
    /// Half of the vertical distance between the upper and lower rotor discs \[m\].
    /// Illustrative value (typical Y6 frames use 5-7 cm motor-to-motor); it has no effect on
    /// the moments because every thrust vector is parallel to `z_body`.
    pub const COAXIAL_HALF_SEPARATION: f64 = 0.03;
    /// Rotor thrust coefficient `k_f` \[N/(rad/s)^2\]. RotorS `firefly.xacro`,
    /// `motor_constant = 8.54858e-06`.
    pub const THRUST_COEFFICIENT: f64 = 8.548_58e-6;
    /// Ratio `k_m / k_f` \[m\]. RotorS `firefly.xacro`, `moment_constant = 0.016`.
    pub const MOMENT_CONSTANT: f64 = 0.016;
    /// Fractional thrust loss of a lower (wake-immersed) coaxial rotor at equal speed.
    /// Vendors and coaxial-rotor tests quote 25-35 %; 30 % is the middle of that band.
    pub const LOWER_ROTOR_THRUST_LOSS: f64 = 0.30;
    /// Motor time constant for spin-up \[s\]. RotorS `firefly.xacro`, `time_constant_up`.
    pub const MOTOR_TIME_CONSTANT_UP: f64 = 0.0125;
    /// Motor time constant for spin-down \[s\]. RotorS `firefly.xacro`, `time_constant_down`.
    pub const MOTOR_TIME_CONSTANT_DOWN: f64 = 0.025;
    /// Minimum rotor speed \[rad/s\]. RotorS clamps rotor speed to `[0, max]`; real ESCs idle
    /// at roughly 10 % of the maximum, set `min_rotor_speed` accordingly if needed.
    pub const MIN_ROTOR_SPEED: f64 = 0.0;
    /// Maximum rotor speed \[rad/s\]. RotorS `firefly.xacro`, `max_rot_velocity = 838`.
    pub const MAX_ROTOR_SPEED: f64 = 838.0;
    /// Gravitational acceleration \[m/s^2\] (RotorS/Gazebo worlds use 9.81).
    pub const GRAVITY: f64 = 9.81;
    /// Linear translational drag coefficient \[N s/m\] (`F = -c v`); off by default.
    pub const LINEAR_DRAG: f64 = 0.0;
}

/// Physical parameters of a Y6 (or any six-rotor vehicle with body-z thrust axes).
///
/// The model (see [`crate::uav::dynamics`]):
/// rotor `i` produces thrust `k_f,i w_i^2` along `+z_body` at `r_i` (body frame) and a
/// reaction moment `-d_i k_m,i w_i^2` about `z_body`.
#[derive(Clone, Debug, PartialEq)]
pub struct Y6Params {
    /// Mass \[kg\].
    pub mass: f64,
    /// Inertia tensor about the centre of mass, body frame \[kg m^2\] (symmetric positive definite).
    pub inertia: Matrix3<f64>,
    /// Rotor hub positions in the body frame, one column per rotor \[m\].
    pub rotor_positions: SMatrix<f64, 3, 6>,
    /// Spin sign per rotor: `+1` counter-clockwise seen from above, `-1` clockwise.
    pub rotor_directions: Vector6<f64>,
    /// Thrust coefficient per rotor, lower-rotor loss included \[N/(rad/s)^2\].
    pub thrust_coefficients: Vector6<f64>,
    /// Drag-moment coefficient per rotor \[N m/(rad/s)^2\].
    pub moment_coefficients: Vector6<f64>,
    /// First-order motor time constant when speeding up \[s\].
    pub motor_time_constant_up: f64,
    /// First-order motor time constant when slowing down \[s\].
    pub motor_time_constant_down: f64,
    /// Lower rotor-speed limit \[rad/s\].
    pub min_rotor_speed: f64,
    /// Upper rotor-speed limit \[rad/s\].
    pub max_rotor_speed: f64,
    /// Gravitational acceleration, acting along `-z_world` \[m/s^2\].
    pub gravity: f64,
    /// Linear drag coefficient, force `-c v` in the world frame \[N s/m\].
    pub linear_drag: f64,
}

impl Default for Y6Params {
    /// A ~1.5 kg Y6 built from the RotorS AscTec Firefly numbers (see [`defaults`]).
    ///
    /// Lower rotors keep the upper rotors' drag-moment coefficient
    /// `k_m = 0.016 m * k_f(upper)`: the wake-immersed rotor absorbs about the same torque at
    /// equal speed but converts it into less thrust (it is less efficient), so the thrust
    /// loss is applied to `k_f` only. With this choice the yaw-neutral hover has equal upper
    /// and lower speeds.
    fn default() -> Self {
        use defaults::*;
        let mut rotor_positions = SMatrix::<f64, 3, 6>::zeros();
        let mut rotor_directions = Vector6::zeros();
        let mut thrust_coefficients = Vector6::zeros();
        let mut moment_coefficients = Vector6::zeros();
        for arm in 0..3 {
            let angle = (60.0 + 120.0 * arm as f64).to_radians();
            let (s, c) = angle.sin_cos();
            for (layer, (z, dir, kf)) in [
                (COAXIAL_HALF_SEPARATION, 1.0, THRUST_COEFFICIENT),
                (
                    -COAXIAL_HALF_SEPARATION,
                    -1.0,
                    THRUST_COEFFICIENT * (1.0 - LOWER_ROTOR_THRUST_LOSS),
                ),
            ]
            .into_iter()
            .enumerate()
            {
                let i = 2 * arm + layer;
                rotor_positions.set_column(i, &Vector3::new(ARM_LENGTH * c, ARM_LENGTH * s, z));
                rotor_directions[i] = dir;
                thrust_coefficients[i] = kf;
                moment_coefficients[i] = MOMENT_CONSTANT * THRUST_COEFFICIENT;
            }
        }
        Self {
            mass: MASS,
            inertia: Matrix3::from_diagonal(&Vector3::new(IXX, IYY, IZZ)),
            rotor_positions,
            rotor_directions,
            thrust_coefficients,
            moment_coefficients,
            motor_time_constant_up: MOTOR_TIME_CONSTANT_UP,
            motor_time_constant_down: MOTOR_TIME_CONSTANT_DOWN,
            min_rotor_speed: MIN_ROTOR_SPEED,
            max_rotor_speed: MAX_ROTOR_SPEED,
            gravity: GRAVITY,
            linear_drag: LINEAR_DRAG,
        }
    }
}

fn invalid(name: impl Into<String>, value: impl std::fmt::Debug, reason: &str) -> SimError {
    SimError::InvalidParameter {
        name: name.into(),
        value: format!("{value:?}"),
        reason: reason.to_owned(),
    }
}

/// `[[row 0], [row 1], ...]` (the Python/numpy reading order, unlike nalgebra's
/// column-major `Debug`).
pub(crate) fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> String {
    let r: Vec<Vec<f64>> = (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect();
    format!("{r:?}")
}

fn invalid_matrix<const R: usize, const C: usize>(
    name: &str,
    m: &SMatrix<f64, R, C>,
    reason: &str,
) -> SimError {
    SimError::InvalidParameter {
        name: name.to_owned(),
        value: rows(m),
        reason: reason.to_owned(),
    }
}

fn check_positive(name: &str, x: f64) -> Result<(), SimError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, x, "must be finite and > 0"))
    }
}

fn check_non_negative(name: &str, x: f64) -> Result<(), SimError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(invalid(name, x, "must be finite and >= 0"))
    }
}

impl Y6Params {
    /// Check every parameter; the error names the first offending one and its value.
    pub fn validate(&self) -> Result<(), SimError> {
        check_positive("mass", self.mass)?;
        let j = &self.inertia;
        if !j.iter().all(|x| x.is_finite()) {
            return Err(invalid_matrix("inertia", j, "must be finite"));
        }
        let asym = (j - j.transpose()).amax();
        if asym > 1e-12 * j.amax() {
            return Err(invalid_matrix("inertia", j, "must be symmetric"));
        }
        if j.cholesky().is_none() {
            return Err(invalid_matrix("inertia", j, "must be positive definite"));
        }
        if !self.rotor_positions.iter().all(|x| x.is_finite()) {
            return Err(invalid_matrix(
                "rotor_positions",
                &self.rotor_positions.transpose(),
                "must be finite",
            ));
        }
        for i in 0..NUM_ROTORS {
            let d = self.rotor_directions[i];
            if d != 1.0 && d != -1.0 {
                return Err(invalid(
                    format!("rotor_directions[{i}]"),
                    d,
                    "must be +1 (CCW seen from above) or -1 (CW)",
                ));
            }
            check_positive(
                &format!("thrust_coefficients[{i}]"),
                self.thrust_coefficients[i],
            )?;
            check_non_negative(
                &format!("moment_coefficients[{i}]"),
                self.moment_coefficients[i],
            )?;
        }
        check_positive("motor_time_constant_up", self.motor_time_constant_up)?;
        check_positive("motor_time_constant_down", self.motor_time_constant_down)?;
        check_non_negative("min_rotor_speed", self.min_rotor_speed)?;
        check_positive("max_rotor_speed", self.max_rotor_speed)?;
        if self.max_rotor_speed <= self.min_rotor_speed {
            return Err(invalid(
                "max_rotor_speed",
                self.max_rotor_speed,
                "must exceed min_rotor_speed",
            ));
        }
        check_non_negative("gravity", self.gravity)?;
        check_non_negative("linear_drag", self.linear_drag)?;
        Ok(())
    }

    /// Allocation matrix `A` with `[f; Mx; My; Mz] = A (w∘w)`.
    ///
    /// Column `i` is `[k_f,i; k_f,i y_i; -k_f,i x_i; -d_i k_m,i]`: the moment of a thrust
    /// `k_f w^2 e3` applied at `r_i` is `r_i x (k_f w^2 e3) = k_f w^2 (y_i, -x_i, 0)`.
    pub fn allocation_matrix(&self) -> Matrix4x6 {
        let mut a = Matrix4x6::zeros();
        for i in 0..NUM_ROTORS {
            let kf = self.thrust_coefficients[i];
            let r = self.rotor_positions.column(i);
            a[(0, i)] = kf;
            a[(1, i)] = kf * r[1];
            a[(2, i)] = -kf * r[0];
            a[(3, i)] = -self.rotor_directions[i] * self.moment_coefficients[i];
        }
        a
    }

    /// Total thrust at maximum rotor speed divided by weight (dimensionless).
    /// For the defaults: `3 * (1 + 0.7) * 8.54858e-6 * 838^2 / (1.5 * 9.81) = 2.08`
    /// (30.6 N available for 14.7 N weight, lower-rotor loss included); hover needs
    /// 580.96 rad/s on every rotor, 69 % of the maximum.
    pub fn thrust_to_weight(&self) -> f64 {
        self.thrust_coefficients.sum() * self.max_rotor_speed.powi(2) / (self.mass * self.gravity)
    }
}

/// Control allocation: wrench `[f; Mx; My; Mz]` (N, N m, body frame) to rotor speeds.
///
/// The unconstrained solution is the minimum-norm `w∘w = A^+ u` with
/// `A^+ = A^T (A A^T)^{-1}` computed once at construction, split into its thrust, roll/pitch
/// and yaw parts `q = f c_f + q_rp + q_yaw` (`c_f` = first column of `A^+`). When `q`
/// violates the squared-speed box `[w_min^2, w_max^2]`, roll/pitch come before thrust
/// (PX4-style, attitude before altitude) and yaw is sacrificed first:
/// 1. **roll/pitch** `q_rp` are kept exactly whenever some admissible collective `f'`
///    puts `f' c_f + q_rp` inside the box; otherwise `q_rp` is scaled (direction kept) by
///    the largest factor `s_rp` in `[0, 1]` for which one exists. Admissible collectives
///    are `f' <= f_up = max(f, m g, f_idle)`: the collective may always be *lowered*
///    (a climb command beyond the maximum thrust gives way to the moments), but it is
///    *raised* above the command only up to the hover thrust `m g` (`f_idle` = least
///    collective keeping every rotor at `w_min` with no moment). Raising it up to `m g`
///    restores full authority when the command is tiny or negative (`m a . R e3 <= 0`
///    when tilted beyond 90 deg: a maximal roll moment needs one side at full speed and
///    the other stopped, i.e. half the maximum thrust, about `m g` for `T/W ~ 2`); raising
///    it further would turn every short moment transient at hover (a 1 m/s velocity step
///    saturates the tail rotor at zero for ~20 ms) into a vertical kick;
/// 2. **thrust** is then clamped into the band `[f_lo, f_hi]` of collectives that leave
///    room for `s_rp q_rp`: exact when it lies inside, else the nearest band edge
///    (`f_lo <= f_up` by construction of `s_rp`);
/// 3. **yaw** gets what is left: the yaw part is scaled by the largest factor in `[0, 1]`
///    that keeps every rotor within limits at the thrust and roll/pitch chosen above;
/// 4. the **collective** then moves toward the command as far as the chosen roll/pitch and
///    yaw parts allow (yaw may have opened room on the rotor that bound it in step 2):
///    thrust never gets worse than in step 2 and yaw is unchanged, so whenever anything was
///    cut some rotor ends at a limit (tested by `allocation_round_trip`).
///
/// A final element-wise clamp only removes rounding.
#[derive(Clone, Debug, PartialEq)]
pub struct Allocator {
    a: Matrix4x6,
    pinv: Matrix6x4,
    w2_min: f64,
    w2_max: f64,
    /// `1 / c_f,i` for rotors whose squared speed the collective moves (`|c_f,i|` above
    /// `1e-9 max |c_f|`), `0` for the others (their limits must be met by the moments alone).
    inv_thrust_column: Vector6<f64>,
    /// `max(m g, f_idle)` \[N\]: the collective is raised above the command at most to this.
    raise_limit: f64,
}

/// Largest `s` in `[0, 1]` with `lo <= base + s dir <= hi` element-wise, assuming `base` is
/// inside the box.
fn max_scale(base: &Vector6<f64>, dir: &Vector6<f64>, lo: f64, hi: f64) -> f64 {
    let mut s: f64 = 1.0;
    for i in 0..NUM_ROTORS {
        let d = dir[i];
        if d > 0.0 {
            s = s.min((hi - base[i]) / d);
        } else if d < 0.0 {
            s = s.min((lo - base[i]) / d);
        }
    }
    s.max(0.0)
}

fn inside(q: &Vector6<f64>, lo: f64, hi: f64) -> bool {
    q.iter().all(|&x| x >= lo && x <= hi)
}

/// Tighten `s_max` so that the affine constraint `a + b s >= 0` holds on `[0, s_max]`.
#[inline]
fn limit_scale(s_max: &mut f64, a: f64, b: f64) {
    if a < 0.0 {
        *s_max = 0.0; // infeasible even at s = 0: nothing better than dropping the moment
    } else if b < 0.0 {
        *s_max = s_max.min(-a / b);
    }
}

impl Allocator {
    /// Build the allocator; fails if `A` does not have full row rank 4.
    pub fn new(params: &Y6Params) -> Result<Self, SimError> {
        let a = params.allocation_matrix();
        let sv = a.singular_values();
        let (smax, smin) = (sv.max(), sv.min());
        // Written so that a NaN singular value also fails.
        if smin.is_nan() || smin <= 1e-9 * smax {
            return Err(invalid_matrix(
                "rotor_positions",
                &params.rotor_positions.transpose(),
                "rotor layout cannot produce independent thrust, roll, pitch and yaw (allocation matrix rank < 4)",
            ));
        }
        let aat: Matrix4<f64> = a * a.transpose();
        let inv = aat.try_inverse().ok_or_else(|| {
            invalid_matrix(
                "rotor_positions",
                &params.rotor_positions.transpose(),
                "allocation matrix A A^T is singular",
            )
        })?;
        let pinv = a.transpose() * inv;
        let c = pinv.column(0);
        let tiny = 1e-9 * c.amax();
        let inv_thrust_column = c.map(|x| if x.abs() > tiny { 1.0 / x } else { 0.0 });
        let mut alloc = Self {
            a,
            pinv,
            w2_min: params.min_rotor_speed.powi(2),
            w2_max: params.max_rotor_speed.powi(2),
            inv_thrust_column,
            raise_limit: params.mass * params.gravity,
        };
        for i in 0..NUM_ROTORS {
            if let Some((l, _, _)) = alloc.rotor_band(i, 0.0) {
                alloc.raise_limit = alloc.raise_limit.max(l);
            }
        }
        Ok(alloc)
    }

    /// The allocation matrix `A` (`[f; M] = A (w∘w)`).
    pub fn matrix(&self) -> &Matrix4x6 {
        &self.a
    }

    /// The pseudo-inverse `A^+ = A^T (A A^T)^{-1}`.
    pub fn pseudo_inverse(&self) -> &Matrix6x4 {
        &self.pinv
    }

    /// Wrench `[f; Mx; My; Mz]` (N, N m) produced by rotor speeds `w` (rad/s).
    #[inline]
    pub fn wrench(&self, rotor_speeds: &Vector6<f64>) -> Vector4<f64> {
        self.a * rotor_speeds.component_mul(rotor_speeds)
    }

    /// Unconstrained squared rotor speeds `A^+ u` (may be negative or exceed limits).
    #[inline]
    pub fn squared_speeds_unconstrained(&self, wrench: &Vector4<f64>) -> Vector6<f64> {
        self.pinv * wrench
    }

    /// Collective band `[f_lo, f_hi]` for which `f c_f + s q_rp` is inside the box, written
    /// per rotor as `f in [l_i + s m_i, u_i + s m_i]` with `m_i = -q_rp,i / c_f,i`.
    /// Returns `(l, u, m)` for rotor `i` (`None` if the collective does not move that rotor).
    #[inline]
    fn rotor_band(&self, i: usize, rp: f64) -> Option<(f64, f64, f64)> {
        let k = self.inv_thrust_column[i];
        if k == 0.0 {
            return None;
        }
        let (l, u) = if k > 0.0 {
            (self.w2_min * k, self.w2_max * k)
        } else {
            (self.w2_max * k, self.w2_min * k)
        };
        Some((l, u, -rp * k))
    }

    /// Rotor speeds (rad/s) realising `wrench`, within limits, with the documented priority.
    pub fn allocate(&self, wrench: &Vector4<f64>) -> Vector6<f64> {
        let (lo, hi) = (self.w2_min, self.w2_max);
        let thrust_column = self.pinv.column(0);
        let roll_pitch = self.pinv.column(1) * wrench[1] + self.pinv.column(2) * wrench[2];
        let yaw = self.pinv.column(3) * wrench[3];
        let q = thrust_column * wrench[0] + roll_pitch + yaw;
        if inside(&q, lo, hi) {
            return q.map(f64::sqrt);
        }
        // 1. Largest roll/pitch scale s for which an admissible collective exists: every
        //    lower band edge must stay below every upper one, l_i + s m_i <= u_j + s m_j,
        //    and below f_up; the rotors the collective cannot move must satisfy
        //    lo <= s q_rp,i <= hi.
        let f_up = wrench[0].max(self.raise_limit);
        let mut s_rp: f64 = 1.0;
        for i in 0..NUM_ROTORS {
            match self.rotor_band(i, roll_pitch[i]) {
                Some((li, _, mi)) => {
                    limit_scale(&mut s_rp, f_up - li, -mi);
                    for j in 0..NUM_ROTORS {
                        if let Some((_, uj, mj)) = self.rotor_band(j, roll_pitch[j]) {
                            limit_scale(&mut s_rp, uj - li, mj - mi);
                        }
                    }
                }
                None => {
                    limit_scale(&mut s_rp, -lo, roll_pitch[i]);
                    limit_scale(&mut s_rp, hi, -roll_pitch[i]);
                }
            }
        }
        // 2. Clamp the collective into the band that leaves room for s_rp q_rp.
        let (mut f_lo, mut f_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..NUM_ROTORS {
            if let Some((l, u, m)) = self.rotor_band(i, roll_pitch[i]) {
                f_lo = f_lo.max(l + s_rp * m);
                f_hi = f_hi.min(u + s_rp * m);
            }
        }
        // `max` then `min` (not `clamp`, which panics on an empty band from rounding).
        let f = wrench[0].max(f_lo).min(f_hi);
        let f = if f.is_finite() { f } else { 0.0 };
        let base = thrust_column * f + roll_pitch * s_rp;
        // 3. Yaw gets what is left.
        let offset = roll_pitch * s_rp + yaw * max_scale(&base, &yaw, lo, hi);
        // 4. With yaw settled, the collective comes as close to the request as the final
        //    roll/pitch and yaw parts allow: yaw can open room on the rotor that bound the
        //    collective in step 2. `f` itself lies in this band, so thrust never gets worse
        //    and yaw is unchanged; afterwards some rotor is at a limit (or nothing was cut).
        let (mut g_lo, mut g_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..NUM_ROTORS {
            if let Some((l, u, m)) = self.rotor_band(i, offset[i]) {
                g_lo = g_lo.max(l + m);
                g_hi = g_hi.min(u + m);
            }
        }
        let f = if g_lo <= g_hi {
            wrench[0].max(g_lo).min(g_hi)
        } else {
            f
        };
        let q = thrust_column * f + offset;
        q.map(|x| x.clamp(lo, hi).sqrt())
    }
}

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
    pub fn new(params: Y6Params) -> Result<Self, SimError> {
        params.validate()?;
        let allocator = Allocator::new(&params)?;
        let inertia_inv = params
            .inertia
            .try_inverse()
            .ok_or_else(|| invalid_matrix("inertia", &params.inertia, "must be invertible"))?;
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

    /// Rotor speeds (rad/s) producing thrust `m g` and zero moment, i.e. hover.
    ///
    /// Returns an error when hover needs a rotor outside `[min, max]` (infeasible hover).
    pub fn hover_rotor_speeds(&self) -> Result<Vector6<f64>, SimError> {
        let u = Vector4::new(self.params.mass * self.params.gravity, 0.0, 0.0, 0.0);
        let q = self.allocator.squared_speeds_unconstrained(&u);
        let (lo, hi) = (self.allocator.w2_min, self.allocator.w2_max);
        if let Some(i) = q.iter().position(|&x| x < lo || x > hi) {
            return Err(invalid(
                format!("hover rotor speed [{i}]"),
                q[i].max(0.0).sqrt(),
                "hover is infeasible within [min_rotor_speed, max_rotor_speed]",
            ));
        }
        Ok(q.map(f64::sqrt))
    }
}
