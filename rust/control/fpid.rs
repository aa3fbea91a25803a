//! The DI-IT2-FPID controller of Fig. 2, as the authors use it, and its two baselines.
//!
//! One step with error `e` and error rate `de` (per axis, eq. 21):
//! `sigma1 = sat(kp e)`, `sigma2 = sat(kd de)` (input scaling onto [-1, 1]),
//! `phi = phi(sigma1, sigma2)` (the closed-form fuzzy map, eqs. 11-17),
//! `I += phi dt` (optionally clamped), `v = ka phi + kb I`: a PD-type fuzzy term plus a PI-type
//! one, i.e. a fuzzy PID. The authors' ROS node integrates first and then forms `v`; so does this.
//! With `alpha1 = alpha2 = 1` it is the type-1 fuzzy PID; [`Pid`] is a conventional PID with
//! the same interface.
use crate::fuzzy::{closed_form, Fou};
use crate::uav::SimError;

fn invalid(name: &str, value: f64, reason: &str) -> SimError {
    SimError::InvalidParameter {
        name: name.to_owned(),
        value: format!("{value}"),
        reason: reason.to_owned(),
    }
}

/// A gain must be finite and non-negative.
fn check_gain(name: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "must be finite and >= 0"))
    }
}

/// Check a controller step `dt` \[s\]: finite and positive.
pub fn check_step(dt: f64) -> Result<f64, SimError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(invalid("dt", dt, "must be finite and > 0"))
    }
}

/// The four gains of Fig. 2: input scalings `kp` \[1/m\] and `kd` \[s/m\] (for a position
/// loop), output scalings `ka` (PD part) and `kb` (PI part, per second) in the output's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpidGains {
    pub kp: f64,
    pub kd: f64,
    pub ka: f64,
    pub kb: f64,
}

impl FpidGains {
    /// Every gain finite and >= 0.
    pub fn new(kp: f64, kd: f64, ka: f64, kb: f64) -> Result<Self, SimError> {
        Ok(FpidGains {
            kp: check_gain("kp", kp)?,
            kd: check_gain("kd", kd)?,
            ka: check_gain("ka", ka)?,
            kb: check_gain("kb", kb)?,
        })
    }
}

/// Options common to [`Fpid`] and [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisOptions {
    /// Anti-windup: the integral state is clamped to `[-limit, limit]` (Fpid: the integral of phi,
    /// in seconds; Pid: the integral of the error). `None`: no clamp.
    pub integral_limit: Option<f64>,
    /// Time constant \[s\] of a first-order low-pass on the error rate. `None`: unfiltered.
    pub derivative_filter: Option<f64>,
}

impl AxisOptions {
    pub fn validate(&self) -> Result<(), SimError> {
        if let Some(l) = self.integral_limit {
            if !(l.is_finite() && l >= 0.0) {
                return Err(invalid("integral_limit", l, "must be finite and >= 0"));
            }
        }
        if let Some(tau) = self.derivative_filter {
            if !(tau.is_finite() && tau > 0.0) {
                return Err(invalid("derivative_filter", tau, "must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// A single-axis controller stepped at a fixed sampling interval: `(e, de, dt) -> v`.
pub trait AxisController {
    /// One sample. `dt` \[s\] must be positive and finite (checked by the callers that take
    /// it from users; the closed loop validates its rate once).
    fn step(&mut self, e: f64, de: f64, dt: f64) -> f64;
    /// Clear the integral and filter states.
    fn reset(&mut self);
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct AxisState {
    integral: f64,
    rate: Option<f64>,
}

impl AxisState {
    /// Low-pass the error rate when a filter is set (backward Euler, exact for constants).
    #[inline]
    fn filter(&mut self, de: f64, dt: f64, tau: Option<f64>) -> f64 {
        match (tau, self.rate) {
            (Some(tau), Some(prev)) => {
                let r = prev + dt / (tau + dt) * (de - prev);
                self.rate = Some(r);
                r
            }
            (Some(_), None) => {
                self.rate = Some(de);
                de
            }
            (None, _) => de,
        }
    }

    #[inline]
    fn integrate(&mut self, x: f64, dt: f64, limit: Option<f64>) -> f64 {
        self.integral += x * dt;
        if let Some(l) = limit {
            self.integral = self.integral.clamp(-l, l);
        }
        self.integral
    }
}

/// The DI-IT2-FPID of Fig. 2.
#[derive(Debug, Clone, PartialEq)]
pub struct Fpid {
    gains: FpidGains,
    fou: Fou,
    options: AxisOptions,
    state: AxisState,
}

impl Fpid {
    pub fn new(gains: FpidGains, fou: Fou, options: AxisOptions) -> Result<Self, SimError> {
        options.validate()?;
        Ok(Fpid {
            gains,
            fou,
            options,
            state: AxisState::default(),
        })
    }

    /// The type-1 baseline: the same structure with `alpha1 = alpha2 = 1`.
    pub fn type1(gains: FpidGains, options: AxisOptions) -> Result<Self, SimError> {
        Fpid::new(gains, Fou::type1(), options)
    }

    pub fn gains(&self) -> FpidGains {
        self.gains
    }

    pub fn fou(&self) -> Fou {
        self.fou
    }

    /// The integral of phi so far \[s\].
    pub fn integral(&self) -> f64 {
        self.state.integral
    }

    /// `(sigma1, sigma2, phi)` for an error and (already filtered) rate: the fuzzy part alone.
    #[inline]
    pub fn fuzzy_part(&self, e: f64, de: f64) -> (f64, f64, f64) {
        let s1 = (self.gains.kp * e).clamp(-1.0, 1.0);
        let s2 = (self.gains.kd * de).clamp(-1.0, 1.0);
        (
            s1,
            s2,
            closed_form::fuzzy_map_product(s1, s2, self.fou.product()),
        )
    }
}

impl AxisController for Fpid {
    #[inline]
    fn step(&mut self, e: f64, de: f64, dt: f64) -> f64 {
        let de = self.state.filter(de, dt, self.options.derivative_filter);
        let (_, _, phi) = self.fuzzy_part(e, de);
        let integral = self.state.integrate(phi, dt, self.options.integral_limit);
        self.gains.ka * phi + self.gains.kb * integral
    }

    fn reset(&mut self) {
        self.state = AxisState::default();
    }
}

/// A conventional PID, `v = kp e + ki int(e) dt + kd de`, with the same interface and options.
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    kp: f64,
    ki: f64,
    kd: f64,
    options: AxisOptions,
    state: AxisState,
}

impl Pid {
    pub fn new(kp: f64, ki: f64, kd: f64, options: AxisOptions) -> Result<Self, SimError> {
        options.validate()?;
        Ok(Pid {
            kp: check_gain("kp", kp)?,
            ki: check_gain("ki", ki)?,
            kd: check_gain("kd", kd)?,
            options,
            state: AxisState::default(),
        })
    }
}

impl AxisController for Pid {
    #[inline]
    fn step(&mut self, e: f64, de: f64, dt: f64) -> f64 {
        let de = self.state.filter(de, dt, self.options.derivative_filter);
        let integral = self.state.integrate(e, dt, self.options.integral_limit);
        self.kp * e + self.ki * integral + self.kd * de
    }

    fn reset(&mut self) {
        self.state = AxisState::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn fpid(alpha: f64, opts: AxisOptions) -> Fpid {
        Fpid::new(
            FpidGains::new(2.0, 1.5, 1.2, 0.3).unwrap(),
            Fou::new(alpha, alpha).unwrap(),
            opts,
        )
        .unwrap()
    }

    #[test]
    fn zero_error_gives_zero_output() {
        let mut c = fpid(0.5, AxisOptions::default());
        for _ in 0..100 {
            assert_eq!(c.step(0.0, 0.0, 0.01), 0.0);
        }
        assert_eq!(c.integral(), 0.0);
    }

    proptest! {
        #[test]
        fn odd_symmetry(e in -5.0..5.0f64, de in -5.0..5.0f64, alpha in 0.05..=1.0f64, n in 1..50usize) {
            let (mut a, mut b) = (fpid(alpha, AxisOptions::default()), fpid(alpha, AxisOptions::default()));
            for _ in 0..n {
                let (va, vb) = (a.step(e, de, 0.01), b.step(-e, -de, 0.01));
                prop_assert!((va + vb).abs() <= 1e-12 * (1.0 + va.abs()));
            }
        }

        #[test]
        fn inputs_saturate(e in 0.5..100.0f64, de in 0.7..100.0f64) {
            // kp e >= 1 and kd de >= 1: the fuzzy part sits at the corner, phi = 1
            let c = fpid(0.3, AxisOptions::default());
            let (s1, s2, phi) = c.fuzzy_part(e, de);
            prop_assert_eq!((s1, s2), (1.0, 1.0));
            prop_assert_eq!(phi, 1.0);
        }
    }

    #[test]
    fn output_is_ka_phi_plus_kb_integral() {
        let mut c = fpid(0.5, AxisOptions::default());
        let (_, _, phi) = c.fuzzy_part(0.2, -0.1);
        let v1 = c.step(0.2, -0.1, 0.01);
        assert!((v1 - (1.2 * phi + 0.3 * phi * 0.01)).abs() < 1e-15);
        let v2 = c.step(0.2, -0.1, 0.01);
        assert!((v2 - (1.2 * phi + 0.3 * 2.0 * phi * 0.01)).abs() < 1e-15);
        c.reset();
        assert_eq!(c.integral(), 0.0);
    }

    #[test]
    fn integral_clamp_limits_windup() {
        let opts = AxisOptions {
            integral_limit: Some(0.05),
            derivative_filter: None,
        };
        let mut c = fpid(0.5, opts);
        let mut v = 0.0;
        for _ in 0..1000 {
            v = c.step(10.0, 0.0, 0.01); // phi saturated along sigma1 = 1
        }
        assert_eq!(c.integral(), 0.05);
        let (_, _, phi) = c.fuzzy_part(10.0, 0.0);
        assert!((v - (1.2 * phi + 0.3 * 0.05)).abs() < 1e-15);
    }

    #[test]
    fn derivative_filter_is_a_unit_gain_low_pass() {
        let opts = AxisOptions {
            integral_limit: None,
            derivative_filter: Some(0.05),
        };
        let mut s = AxisState::default();
        let first = s.filter(0.0, 0.01, opts.derivative_filter);
        assert_eq!(first, 0.0);
        let mut r = 0.0;
        for _ in 0..2000 {
            r = s.filter(1.0, 0.01, opts.derivative_filter);
        }
        assert!((r - 1.0).abs() < 1e-12);
        // one step toward a unit step moves by dt / (tau + dt)
        let mut s = AxisState::default();
        s.filter(0.0, 0.01, Some(0.05));
        assert!((s.filter(1.0, 0.01, Some(0.05)) - 0.01 / 0.06).abs() < 1e-15);
    }

    #[test]
    fn type1_baseline_is_alpha_one() {
        let g = FpidGains::new(2.0, 1.5, 1.2, 0.3).unwrap();
        let mut a = Fpid::type1(g, AxisOptions::default()).unwrap();
        let mut b = fpid(1.0, AxisOptions::default());
        assert_eq!(a.step(0.3, 0.1, 0.01), b.step(0.3, 0.1, 0.01));
    }

    #[test]
    fn pid_baseline_is_textbook() {
        let mut p = Pid::new(2.0, 0.5, 0.1, AxisOptions::default()).unwrap();
        let v = p.step(1.0, -2.0, 0.1);
        assert!((v - (2.0 + 0.5 * 0.1 - 0.2)).abs() < 1e-15);
    }

    #[test]
    fn bad_gains_and_options_are_named() {
        for (i, bad) in [-1.0, f64::NAN, f64::INFINITY].into_iter().enumerate() {
            let g = match i {
                0 => FpidGains::new(bad, 1.0, 1.0, 1.0),
                1 => FpidGains::new(1.0, 1.0, bad, 1.0),
                _ => FpidGains::new(1.0, 1.0, 1.0, bad),
            };
            let name = ["kp", "ka", "kb"][i];
            assert!(matches!(g, Err(SimError::InvalidParameter { name: ref n, .. }) if n == name));
        }
        let bad = AxisOptions {
            integral_limit: Some(-1.0),
            derivative_filter: None,
        };
        assert!(bad.validate().is_err());
        assert!(
            check_step(0.0).is_err() && check_step(f64::NAN).is_err() && check_step(0.01).is_ok()
        );
    }
}
