//! The DI-IT2-FPID controller of Fig. 2, as the authors use it.
//!
//! One step with error `e` and error rate `de` (per axis, eq. 21):
//! `sigma1 = sat(kp e)`, `sigma2 = sat(kd de)` (input scaling onto [-1, 1]),
//! `phi = phi(sigma1, sigma2)` (the closed-form fuzzy map, eqs. 11-17),
//! `I += phi dt` (optionally clamped), `v = ka phi + kb I`: a PD-type fuzzy term plus a PI-type
//! one, i.e. a fuzzy PID. The authors' ROS node integrates first and then forms `v`; so does this.
//! With `alpha1 = alpha2 = 1` it is the type-1 fuzzy PID; [`super::Pid`] is a conventional PID
//! with the same interface.
//!
//! Which map gives `phi` is the [`Law`]: the definition (exact KM, eq. 12, in closed form) or
//! the closed form the authors' ROS node codes ([`crate::fuzzy::authors`]); or, in place of
//! Table I, any two-input system of [`crate::fls`] ([`Fpid::with_system`], [`SystemMap`]).
use super::axis::{AxisController, AxisOptions, AxisState};
use super::map::SystemMap;
use crate::check;
use crate::error::{ParamError, UnknownName};
use crate::fuzzy::{authors, closed_form, Fou};

/// Which per-axis law the FPID flies: the paper's definition or the authors' ROS node.
///
/// Both take `e = p* - p` \[m\] (eq. 21) and `de = v* - v` \[m/s\], scale and clamp
/// them to `sigma1 = sat(kp e)`, `sigma2 = sat(kd de)` on [-1, 1], integrate `I += phi dt`
/// (forward sum, integrating before the output is formed) and output
/// `v = ka phi + kb I` \[m/s\]. They differ in `phi` only.
///
/// [`Law::Authors`] is the law of `src/DI-IT2-FLC-FM.cpp` in the public repository
/// `andriyukr/controllers`, line by line:
///
/// * `odometryCallback`, `trajectoryCallback`, `trajectoryVelocityCallback`: the measured pose
///   and velocity, the desired pose and the desired velocity, world frame, SI units (m, m/s);
/// * `run`: `error = pose_d - pose` (eq. 21) and `error_d = velocity_d - velocity`, the
///   derivative input as desired minus measured velocity (no differencing, no filter): the
///   `de` every flight here feeds its axis controllers;
/// * `run`, `bound`: `sigma1 = bound(k_p error)`, `sigma2 = bound(k_d error_d)`, `bound` the
///   clamp to [-1, 1] (`f64::clamp` here, the same for every number);
/// * `phi` with `phi1`, `phi2`, `phi3`, `omega12`, `omega23`: the node's closed form, which
///   is exact KM only where `sigma1` and `sigma2` share a sign (and on quadrant 4's `Omega2`
///   strip); [`authors::phi`] documents each piece and where it is wrong;
/// * `run`: `phi_i += phi_p * dt` with `dt = 1/100` s, the period of its `ros::Rate(100)`
///   loop; here `dt` is the sampling interval of the position loop, 0.01 s in every flight of
///   the case study (the node's exactly), and no clamp unless `integral_limit` is set (the
///   node has none);
/// * `run`: `velocity_msg = k_a phi_p + k_b phi_i` per axis x, y, z, in m/s: the velocity
///   command of the inner loop, as [`Fpid`] returns it. The node's fourth channel (yaw rate
///   `phi_p(3)`, without `k_a`) has no counterpart: the flights here hold the yaw.
///
/// The gains are read in the same units as the paper's law's (`k_p` 1/m, `k_d` s/m, `k_a`
/// m/s, `k_b` m/s^2); the node's defaults (its constructor and `cfg/setDIT2FLC.cfg`) are
/// in `docs/case_study.md`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Law {
    /// `phi` is the definition: exact KM type reduction of Table I (eq. 12) in closed form,
    /// [`closed_form::fuzzy_map_product`], valid on the whole plane.
    #[default]
    Paper,
    /// `phi` is the closed form the authors' ROS node codes, [`authors::phi`].
    Authors,
}

impl Law {
    /// The names, in the order of the variants.
    pub const NAMES: &'static [&'static str] = &["paper", "authors"];

    /// The name of this law.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// `phi(sigma1, sigma2)` under this law, `a = alpha1 alpha2`, inputs in [-1, 1].
    #[inline]
    pub fn phi(self, s1: f64, s2: f64, a: f64) -> f64 {
        match self {
            Law::Paper => closed_form::fuzzy_map_product(s1, s2, a),
            Law::Authors => authors::phi(s1, s2, a),
        }
    }
}

impl std::str::FromStr for Law {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper" => Ok(Law::Paper),
            "authors" => Ok(Law::Authors),
            _ => Err(UnknownName::one_of(s, Self::NAMES)),
        }
    }
}

/// The four gains of Fig. 2: input scalings `kp` \[1/m\] and `kd` \[s/m\] (for a position
/// loop), output scalings `ka` (PD part) and `kb` (PI part, per second) in the output's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpidGains {
    /// Error scaling \[1/m\]: `sigma1 = sat(kp e)`.
    pub kp: f64,
    /// Error-rate scaling \[s/m\]: `sigma2 = sat(kd de)`.
    pub kd: f64,
    /// PD-type output gain \[m/s\]: `v = ka phi + ...`.
    pub ka: f64,
    /// PI-type output gain \[m/s^2\]: `v = ... + kb int(phi) dt`.
    pub kb: f64,
}

impl FpidGains {
    /// Every gain finite and >= 0.
    pub fn new(kp: f64, kd: f64, ka: f64, kb: f64) -> Result<Self, ParamError> {
        Ok(FpidGains {
            kp: check::non_negative("kp", kp)?,
            kd: check::non_negative("kd", kd)?,
            ka: check::non_negative("ka", ka)?,
            kb: check::non_negative("kb", kb)?,
        })
    }
}

/// The DI-IT2-FPID of Fig. 2.
#[derive(Debug, Clone, PartialEq)]
pub struct Fpid {
    gains: FpidGains,
    fou: Fou,
    options: AxisOptions,
    law: Law,
    /// Boxed: the position loop holds three controllers by value, mostly without a system.
    system: Option<Box<SystemMap>>,
    state: AxisState,
}

impl Fpid {
    /// A controller at rest flying the paper's law; the options are validated.
    pub fn new(gains: FpidGains, fou: Fou, options: AxisOptions) -> Result<Self, ParamError> {
        options.validate()?;
        Ok(Fpid {
            gains,
            fou,
            options,
            law: Law::Paper,
            system: None,
            state: AxisState::default(),
        })
    }

    /// This controller flying `law` (its state kept).
    pub fn with_law(self, law: Law) -> Self {
        Fpid { law, ..self }
    }

    /// The law flown.
    pub fn law(&self) -> Law {
        self.law
    }

    /// This controller with `system`'s map in place of Table I's (`None`: the law's); the
    /// FOU and the law are then unused. Its state is kept.
    pub fn with_system(self, system: Option<SystemMap>) -> Self {
        Fpid {
            system: system.map(Box::new),
            ..self
        }
    }

    /// The system flown in place of Table I, if any.
    pub fn system(&self) -> Option<&SystemMap> {
        self.system.as_deref()
    }

    /// The type-1 baseline: the same structure with `alpha1 = alpha2 = 1`.
    pub fn type1(gains: FpidGains, options: AxisOptions) -> Result<Self, ParamError> {
        Fpid::new(gains, Fou::type1(), options)
    }

    /// The four gains.
    pub fn gains(&self) -> FpidGains {
        self.gains
    }

    /// The FOU parameters.
    pub fn fou(&self) -> Fou {
        self.fou
    }

    /// The integral of phi so far \[s\].
    pub fn integral(&self) -> f64 {
        self.state.integral
    }

    /// The options.
    pub fn options(&self) -> AxisOptions {
        self.options
    }

    /// The scaled inputs `(sigma1, sigma2) = (sat(kp e), sat(kd de))` on [-1, 1].
    #[inline]
    fn sigmas(&self, e: f64, de: f64) -> (f64, f64) {
        (
            (self.gains.kp * e).clamp(-1.0, 1.0),
            (self.gains.kd * de).clamp(-1.0, 1.0),
        )
    }

    /// `(sigma1, sigma2, phi)` for an error and (already filtered) rate: the fuzzy part alone.
    #[inline]
    pub fn fuzzy_part(&self, e: f64, de: f64) -> (f64, f64, f64) {
        let (s1, s2) = self.sigmas(e, de);
        let phi = match &self.system {
            Some(m) => m.phi_alone(s1, s2),
            None => self.law.phi(s1, s2, self.fou.product()),
        };
        (s1, s2, phi)
    }
}

/// The Python constructor call that makes this controller: `FuzzyPID(alpha1=0.2, alpha2=0.2,
/// kp=..., ...)`, with `alpha1=None, alpha2=None` and `system=...` when a system of
/// [`crate::fls`] is its map.
impl std::fmt::Display for Fpid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (fou, g, o) = (self.fou(), self.gains(), self.options());
        let (a1, a2, system) = match self.system() {
            Some(_) => ("None".to_owned(), "None".to_owned(), ", system=..."),
            None => (
                format!("{:?}", fou.alpha1()),
                format!("{:?}", fou.alpha2()),
                "",
            ),
        };
        write!(
            f,
            "FuzzyPID(alpha1={a1}, alpha2={a2}, kp={:?}, kd={:?}, ka={:?}, kb={:?}{o}{system})",
            g.kp, g.kd, g.ka, g.kb
        )
    }
}

impl AxisController for Fpid {
    #[inline]
    fn step(&mut self, e: f64, de: f64, dt: f64) -> f64 {
        let de = self.state.filter(de, dt, self.options.derivative_filter);
        let (s1, s2) = self.sigmas(e, de);
        let phi = match &mut self.system {
            Some(m) => m.phi(s1, s2),
            None => self.law.phi(s1, s2, self.fou.product()),
        };
        let integral = self.state.integrate(phi, dt, self.options.integral_limit);
        self.gains.ka * phi + self.gains.kb * integral
    }

    fn memory(&mut self) -> &mut AxisState {
        &mut self.state
    }

    fn state(&self) -> AxisState {
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Pid;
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
    fn the_law_chooses_phi_and_nothing_else() {
        let paper = fpid(0.5, AxisOptions::default());
        assert_eq!(paper.law(), Law::Paper);
        let mut authors = paper.clone().with_law(Law::Authors);
        // quadrant 4 (e > 0 > de), outside the node's Omega2 strip: the two maps differ
        let (e, de) = (0.15, -0.6); // sigma = (kp e, kd de) = (0.3, -0.9)
        let (s1, s2, theirs) = authors.fuzzy_part(e, de);
        assert_eq!((s1, s2), (2.0 * e, 1.5 * de));
        assert_eq!(theirs, crate::fuzzy::authors::phi(s1, s2, 0.25));
        assert!((theirs - paper.fuzzy_part(e, de).2).abs() > 0.1);
        // the same scaling, integral and output gains around it
        let v = authors.step(e, de, 0.01);
        assert!((v - (1.2 * theirs + 0.3 * theirs * 0.01)).abs() < 1e-15);
        // both inputs of one sign: the same phi (to rounding: two forms of one function)
        assert!((paper.fuzzy_part(0.2, 0.3).2 - authors.fuzzy_part(0.2, 0.3).2).abs() < 1e-15);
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
            assert!(matches!(g, Err(ParamError { name: ref n, .. }) if n == name));
        }
        let bad = AxisOptions {
            integral_limit: Some(-1.0),
            derivative_filter: None,
        };
        assert!(bad.validate().is_err());
        let mut c = fpid(0.5, AxisOptions::default());
        assert_eq!(c.try_step(0.1, 0.0, 0.0).unwrap_err().name, "dt");
        assert_eq!(c.try_step(f64::NAN, 0.0, 0.01).unwrap_err().name, "e");
        assert_eq!(c.try_step(0.0, f64::INFINITY, 0.01).unwrap_err().name, "de");
        assert_eq!(
            c.integral(),
            0.0,
            "a rejected sample leaves the state untouched"
        );
        assert!(c.try_step(0.1, 0.0, 0.01).is_ok());
        // an overflowing integral is refused and the state kept
        c.try_step(1.0, 0.0, 1e308).unwrap(); // the integral is now ~1e308
        let before = c.state();
        let e = c.try_step(1.0, 0.0, 1e308).unwrap_err();
        assert_eq!(e.name, "e, de, dt");
        assert_eq!(c.state(), before);
        let mut p = crate::control::Pid::new(1.0, 1.0, 1.0, AxisOptions::default()).unwrap();
        assert!(p.try_step(1e308, 1e308, 1e308).is_err());
        assert_eq!(p.state(), AxisState::default());
    }

    #[test]
    fn state_round_trip_continues_bit_identically() {
        let opts = AxisOptions {
            integral_limit: Some(2.0),
            derivative_filter: Some(0.05),
        };
        let mut a = fpid(0.3, opts);
        for k in 0..50 {
            a.step(0.3 - 0.01 * k as f64, -0.2, 0.01);
        }
        let mut b = fpid(0.3, opts);
        b.set_state(a.state()).unwrap();
        for k in 0..50 {
            let e = 0.1 * (k as f64).sin();
            assert_eq!(a.step(e, -e, 0.01).to_bits(), b.step(e, -e, 0.01).to_bits());
        }
        let bad = AxisState {
            integral: f64::NAN,
            rate: None,
        };
        assert_eq!(b.set_state(bad).unwrap_err().name, "integral");
    }
}
