//! Control allocation: wrench to rotor speeds within the motor limits, with a documented
//! saturation priority (the reasoning behind it: `docs/allocation.md`).

use nalgebra::{Matrix4, Vector4, Vector6};

use super::params::{Matrix4x6, Matrix6x4, Y6Params, NUM_ROTORS};
use crate::check;
use crate::error::{Expected, ParamError};
use crate::lanes::{mul, Real};

fn bad_layout(params: &Y6Params, why: &'static str) -> ParamError {
    ParamError::formatted(
        "rotor_positions",
        check::rows(&params.rotor_positions.transpose()),
        Expected::Custom(why.into()),
    )
}

/// Control allocation: wrench `[f; Mx; My; Mz]` (N, N m, body frame) to rotor speeds.
///
/// The unconstrained solution is the minimum-norm `w∘w = A^+ u`. When it violates the motor
/// limits, roll/pitch come first (scaled, direction kept, only if no admissible collective
/// makes room), then thrust (lowered freely, raised above the command at most to `m g`), and
/// yaw is sacrificed first; the collective then moves back toward the command as far as the
/// chosen moments allow. The reasoning and each step: `docs/allocation.md`.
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
    /// Per component, 1e3 times the largest `|[f; M]|` the rotors can produce \[N, N m\]:
    /// beyond it every request saturates the same way, so larger ones are brought back to it
    /// (roll/pitch together, direction kept) before anything can overflow.
    wrench_bound: Vector4<f64>,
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

/// Every `q_i` in `[lo, hi]` (all tested, without a branch per rotor).
#[inline]
fn inside(q: &Vector6<f64>, lo: f64, hi: f64) -> bool {
    q.iter().fold(true, |ok, &x| ok & (x >= lo) & (x <= hi))
}

/// `x.clamp(-b, b)` for a `b >= 0` known at construction, without `clamp`'s check of its
/// bounds on every call (the same comparisons, so the same result, NaN included).
#[inline(always)]
fn clamp(x: f64, b: f64) -> f64 {
    let mut x = x;
    if x < -b {
        x = -b;
    }
    if x > b {
        x = b;
    }
    x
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
    pub fn new(params: &Y6Params) -> Result<Self, ParamError> {
        let a = params.allocation_matrix();
        // The rows have different units (N and N m per (rad/s)^2), so the rank test and the
        // pseudo-inverse work on the row-equilibrated `A = D Â` (unit row norms), for which
        // `A^+ = Â^+ D^-1`: a scale of the thrust or moment coefficients changes nothing but D.
        let norms = Vector4::from_fn(|i, _| a.row(i).norm());
        if norms[3] == 0.0 {
            return Err(ParamError::new(
                "moment_coefficients",
                params.moment_coefficients.as_slice(),
                Expected::Custom(
                    "must not all be zero: no rotor could produce a yaw moment".into(),
                ),
            ));
        }
        if !(norms[1] > 0.0 && norms[2] > 0.0 && norms.iter().all(|n| n.is_finite())) {
            return Err(bad_layout(
                params,
                "rotor layout cannot produce roll and pitch moments (all rotors on an axis)",
            ));
        }
        let scaled = Matrix4::from_diagonal(&norms.map(|n| 1.0 / n)) * a;
        let sv = scaled.singular_values();
        // Written so that a NaN singular value also fails.
        let (smin, smax) = (sv.min(), sv.max());
        if smin.is_nan() || smin <= 1e-9 * smax {
            return Err(bad_layout(
                params,
                "rotor layout cannot produce independent thrust, roll, pitch and yaw (allocation matrix rank < 4)",
            ));
        }
        let inv = (scaled * scaled.transpose())
            .try_inverse()
            .ok_or_else(|| bad_layout(params, "allocation matrix A A^T is singular"))?;
        let pinv = scaled.transpose() * inv * Matrix4::from_diagonal(&norms.map(|n| 1.0 / n));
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
            wrench_bound: Vector4::from_fn(|i, _| {
                1e3 * a.row(i).iter().map(|x| x.abs()).sum::<f64>() * params.max_rotor_speed.powi(2)
            }),
        };
        for i in 0..NUM_ROTORS {
            if let Some((l, _, _)) = alloc.rotor_band(i, 0.0) {
                alloc.raise_limit = alloc.raise_limit.max(l);
            }
        }
        Ok(alloc)
    }

    /// `wrench` with each part brought within [`Allocator::wrench_bound`]: thrust and yaw
    /// clamped, roll/pitch scaled together (direction kept). Requests that large saturate every
    /// rotor anyway, so the allocation is the same; this only keeps `A^+ u` finite.
    #[inline]
    fn bounded(&self, wrench: &Vector4<f64>) -> Vector4<f64> {
        let b = &self.wrench_bound;
        let mut u = *wrench;
        u[0] = clamp(u[0], b[0]);
        u[3] = clamp(u[3], b[3]);
        // `|u_i| / b_i > 1` exactly when `|u_i| > b_i` (`b_i` positive and finite; a quotient
        // rounds monotonically, and just above `b_i` it is at least `1 + 2^-52`; NaN is false
        // both ways), so the divisions are only made when roll/pitch is brought back
        if u[1].abs() > b[1] || u[2].abs() > b[2] {
            let rp = (u[1].abs() / b[1]).max(u[2].abs() / b[2]);
            u[1] /= rp;
            u[2] /= rp;
        }
        u
    }

    /// Squared rotor-speed limits `(w_min^2, w_max^2)` \[(rad/s)^2\].
    pub fn squared_speed_limits(&self) -> (f64, f64) {
        (self.w2_min, self.w2_max)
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
    #[inline(always)]
    pub fn wrench<T: Real>(&self, rotor_speeds: &Vector6<T>) -> Vector4<T> {
        mul(
            &self.a.map(T::splat),
            &rotor_speeds.component_mul(rotor_speeds),
        )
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
    ///
    /// Inlined, with the saturating part out of line (`Allocator::saturated`): most requests
    /// of a flight are met by `A^+ u` as it is (`Allocator::plain`).
    #[inline]
    pub fn allocate(&self, wrench: &Vector4<f64>) -> Vector6<f64> {
        let (w, plain) = self.plain(wrench);
        if plain {
            return w;
        }
        self.bounded_or_saturated(wrench)
    }

    /// The common case of [`Allocator::allocate`], for one flight or lanes of several
    /// (`crate::lanes`): a request within the bounds whose `A^+ u` is inside the box.
    /// Returns the speeds and, per lane, whether that case applies; where it does not, the
    /// speeds are meaningless and [`Allocator::allocate`] must be asked. Where it does, they
    /// are `allocate`'s bits (the same operations in the same order).
    #[inline(always)]
    pub(crate) fn plain<T: Real>(&self, wrench: &Vector4<T>) -> (Vector6<T>, T::Mask) {
        let b = &self.wrench_bound;
        let c = |x: T, b: f64| {
            let x = T::select(x.lt(T::splat(-b)), T::splat(-b), x);
            T::select(x.gt(T::splat(b)), T::splat(b), x)
        };
        // `bounded` without its roll/pitch branch: only lanes that do not take it are plain
        // (a NaN moment fails both tests: the caller's finiteness check has sent it away)
        let rp_inside = T::and(
            wrench[1].abs().le(T::splat(b[1])),
            wrench[2].abs().le(T::splat(b[2])),
        );
        let u = Vector4::new(c(wrench[0], b[0]), wrench[1], wrench[2], c(wrench[3], b[3]));
        let pinv = self.pinv.map(T::splat);
        let (lo, hi) = (T::splat(self.w2_min), T::splat(self.w2_max));
        let roll_pitch = pinv.column(1) * u[1] + pinv.column(2) * u[2];
        let yaw = pinv.column(3) * u[3];
        let q = pinv.column(0) * u[0] + roll_pitch + yaw;
        let inside = q
            .iter()
            .fold(rp_inside, |ok, &x| T::and(ok, T::and(x.ge(lo), x.le(hi))));
        (q.map(T::sqrt), inside)
    }

    /// [`Allocator::allocate`] beyond [`Allocator::plain`]: a roll/pitch request brought back
    /// within the bounds, or an `A^+ u` outside the box.
    #[cold]
    #[inline(never)]
    fn bounded_or_saturated(&self, wrench: &Vector4<f64>) -> Vector6<f64> {
        let wrench = &self.bounded(wrench);
        let (lo, hi) = (self.w2_min, self.w2_max);
        let thrust_column = self.pinv.column(0);
        let roll_pitch = self.pinv.column(1) * wrench[1] + self.pinv.column(2) * wrench[2];
        let yaw = self.pinv.column(3) * wrench[3];
        let q = thrust_column * wrench[0] + roll_pitch + yaw;
        if inside(&q, lo, hi) {
            return q.map(f64::sqrt);
        }
        self.saturated(wrench, &roll_pitch, &yaw)
    }

    /// Steps 1-4 of the priority (`docs/allocation.md`) for a bounded `wrench` whose `A^+ u`
    /// (the thrust, `roll_pitch` and `yaw` parts) leaves the box.
    fn saturated(
        &self,
        wrench: &Vector4<f64>,
        roll_pitch: &Vector6<f64>,
        yaw: &Vector6<f64>,
    ) -> Vector6<f64> {
        let (lo, hi) = (self.w2_min, self.w2_max);
        let thrust_column = self.pinv.column(0);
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
        let offset = roll_pitch * s_rp + yaw * max_scale(&base, yaw, lo, hi);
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
