//! Type-1 membership functions and the interval type-2 sets built from them.
//!
//! The type-1 shapes use MATLAB's parametrisation (`trimf`, `trapmf`, `gaussmf`, `gbellmf`,
//! `sigmf`), each times a height in (0, 1]; a triangle or trapezoid may have an infinite outer
//! foot, which makes it a shoulder (`tri(-inf, -1, 0)` is 1 left of -1). An IT2 set is one of
//!
//! * a *pair* of any two type-1 MFs, upper and lower, checked `lower <= upper` everywhere
//!   ([`It2Set::pair`]: exactly for two piecewise-linear MFs and for two Gaussians of one mean,
//!   on a dense stated grid otherwise);
//! * an upper MF with a lower one derived from it ([`It2Set::scaled`]): MATLAB's
//!   `LowerScale` and `LowerLag` of `fismftype2`, `lower = scale * max(0, (upper - lag) /
//!   (1 - lag))` with the lag of the side of the peak, so that the lower MF starts to rise where
//!   the upper one reaches `lag` and peaks at `scale`; lag 0 gives the paper's `lower = alpha *
//!   upper` (eq. 10 of the seed paper) with `alpha = scale`, computed as that one product;
//! * the two standard Gaussian FOUs of Mendel (2001, Sec. 3.3.4): uncertain mean (a
//!   flat-topped upper MF, the lower one the smaller of the two Gaussians) and uncertain
//!   standard deviation (the wider Gaussian over the narrower).
use std::fmt;

use super::exp::{exp_fast, exp_nonpositive, needs_libm};
use crate::error::{Expected, ParamError};

/// A type-1 membership shape, MATLAB's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// `trimf(x, [a b c])`: 0 at `a`, 1 at `b`, 0 at `c`; `a = -inf` or `c = +inf` is a shoulder.
    Tri {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// `trapmf(x, [a b c d])`: 0 at `a`, 1 on `[b, c]`, 0 at `d`; infinite outer corners make
    /// shoulders.
    Trap {
        /// Left foot.
        a: f64,
        /// Left shoulder.
        b: f64,
        /// Right shoulder.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// `gaussmf(x, [sigma mean])`: `exp(-(x - mean)^2 / (2 sigma^2))`.
    Gauss {
        /// Centre.
        mean: f64,
        /// Standard deviation, > 0.
        sigma: f64,
    },
    /// `gbellmf(x, [a b c])`: `1 / (1 + |(x - c) / a|^(2 b))`.
    GBell {
        /// Half width, > 0.
        a: f64,
        /// Slope exponent, > 0.
        b: f64,
        /// Centre.
        c: f64,
    },
    /// `sigmf(x, [a c])`: `1 / (1 + exp(-a (x - c)))`.
    Sigmoid {
        /// Slope, non-zero.
        a: f64,
        /// Crossing point (value 1/2).
        c: f64,
    },
}

/// The shapes' names, as [`Shape::from_params`] reads them.
pub const SHAPE_NAMES: &[&str] = &["tri", "trap", "gauss", "gbell", "sigmoid"];

impl Shape {
    /// A shape by name and parameters in the order of this crate's constructors (`tri(a, b,
    /// c)`, `trap(a, b, c, d)`, `gauss(mean, sigma)`, `gbell(a, b, c)`, `sigmoid(a, c)`),
    /// checked; `name` names it in errors.
    pub fn from_params(name: &str, kind: &str, p: &[f64]) -> Result<Self, ParamError> {
        let want = match kind {
            "tri" | "gbell" => 3,
            "trap" => 4,
            "gauss" | "sigmoid" => 2,
            _ => {
                return Err(ParamError::new(
                    format!("{name} kind"),
                    kind,
                    Expected::OneOf(SHAPE_NAMES),
                ))
            }
        };
        if p.len() != want {
            return Err(ParamError::new(
                format!("{name} parameters"),
                p,
                Expected::Custom(format!("{kind} takes {want} parameters").into()),
            ));
        }
        let shape = match kind {
            "tri" => Shape::Tri {
                a: p[0],
                b: p[1],
                c: p[2],
            },
            "trap" => Shape::Trap {
                a: p[0],
                b: p[1],
                c: p[2],
                d: p[3],
            },
            "gauss" => Shape::Gauss {
                mean: p[0],
                sigma: p[1],
            },
            "gbell" => Shape::GBell {
                a: p[0],
                b: p[1],
                c: p[2],
            },
            _ => Shape::Sigmoid { a: p[0], c: p[1] },
        };
        shape.check(name)
    }

    /// The name and the parameters that [`Shape::from_params`] reads back into this shape.
    pub fn params(&self) -> (&'static str, Vec<f64>) {
        match *self {
            Shape::Tri { a, b, c } => ("tri", vec![a, b, c]),
            Shape::Trap { a, b, c, d } => ("trap", vec![a, b, c, d]),
            Shape::Gauss { mean, sigma } => ("gauss", vec![mean, sigma]),
            Shape::GBell { a, b, c } => ("gbell", vec![a, b, c]),
            Shape::Sigmoid { a, c } => ("sigmoid", vec![a, c]),
        }
    }

    /// The shape's value at `x` (NaN stays NaN).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        match *self {
            // each side is its own slope, never `1 - t`, so that tiny memberships do not cancel
            // (the reasoning of `crate::fuzzy::sets::Partition::active`); the same expressions
            // as the paper's partitions, so the same bits
            Shape::Tri { a, b, c } => {
                if x.is_nan() {
                    f64::NAN
                } else if x < b {
                    rising(x, a, b)
                } else if x > b {
                    falling(x, b, c)
                } else {
                    1.0
                }
            }
            Shape::Trap { a, b, c, d } => {
                if x.is_nan() {
                    f64::NAN
                } else if x < b {
                    rising(x, a, b)
                } else if x > c {
                    falling(x, c, d)
                } else {
                    1.0
                }
            }
            Shape::Gauss { mean, sigma } => exp_nonpositive(gauss_arg(x, mean, sigma)),
            Shape::GBell { a, b, c } => 1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b)),
            Shape::Sigmoid { a, c } => 1.0 / (1.0 + (-a * (x - c)).exp()),
        }
    }

    /// Where the shape peaks (its left end of the plateau for a trapezoid, the crossing point
    /// of a sigmoid): the boundary between the two sides of `LowerLag`.
    pub fn peak(&self) -> (f64, f64) {
        match *self {
            Shape::Tri { b, .. } => (b, b),
            Shape::Trap { b, c, .. } => (b, c),
            Shape::Gauss { mean, .. } => (mean, mean),
            Shape::GBell { c, .. } => (c, c),
            Shape::Sigmoid { c, .. } => (c, c),
        }
    }

    /// Finite breakpoints (piecewise-linear shapes) for the exact check of [`It2Set::pair`].
    fn breakpoints(&self) -> Option<Vec<f64>> {
        match *self {
            Shape::Tri { a, b, c } => Some(vec![a, b, c]),
            Shape::Trap { a, b, c, d } => Some(vec![a, b, c, d]),
            _ => None,
        }
        .map(|v| v.into_iter().filter(|x| x.is_finite()).collect())
    }

    /// An interval outside of which the shape is within 1e-12 of its limits (for the grid).
    fn extent(&self) -> (f64, f64) {
        match *self {
            Shape::Tri { a, b, c } => (fin(a, b), fin(c, b)),
            Shape::Trap { a, b, c, d } => (fin(a, b), fin(d, c)),
            // exp(-z^2 / 2) < 1e-12 beyond |z| = 7.5
            Shape::Gauss { mean, sigma } => (mean - 7.5 * sigma, mean + 7.5 * sigma),
            // |z|^(2b) > 1e12 beyond |z| = 1e6^(1/b)
            Shape::GBell { a, b, c } => {
                let w = a * 1e6f64.powf(1.0 / b);
                (c - w, c + w)
            }
            // exp(-|a| t) < 1e-12 beyond |t| = 28 / |a|
            Shape::Sigmoid { a, c } => (c - 28.0 / a.abs(), c + 28.0 / a.abs()),
        }
    }

    fn check(self, name: &str) -> Result<Self, ParamError> {
        let ok = match self {
            Shape::Tri { a, b, c } => {
                b.is_finite()
                    && !a.is_nan()
                    && !c.is_nan()
                    && a <= b
                    && b <= c
                    && a < c
                    && a != f64::INFINITY
                    && c != f64::NEG_INFINITY
            }
            Shape::Trap { a, b, c, d } => {
                !a.is_nan()
                    && !b.is_nan()
                    && !c.is_nan()
                    && !d.is_nan()
                    && a <= b
                    && b <= c
                    && c <= d
                    && a < d
                    && b != f64::INFINITY
                    && c != f64::NEG_INFINITY
                    && (b.is_finite() || a == b)
                    && (c.is_finite() || c == d)
            }
            Shape::Gauss { mean, sigma } => mean.is_finite() && sigma.is_finite() && sigma > 0.0,
            Shape::GBell { a, b, c } => {
                a.is_finite() && a > 0.0 && b.is_finite() && b > 0.0 && c.is_finite()
            }
            Shape::Sigmoid { a, c } => a.is_finite() && a != 0.0 && c.is_finite(),
        };
        if ok {
            Ok(self)
        } else {
            Err(ParamError::formatted(
                name.to_owned(),
                self.to_string(),
                Expected::Custom(self.expected().into()),
            ))
        }
    }

    fn expected(&self) -> &'static str {
        match self {
            Shape::Tri { .. } => {
                "must have a <= b <= c, a < c, b finite (a = -inf or c = inf makes a shoulder)"
            }
            Shape::Trap { .. } => {
                "must have a <= b <= c <= d, a < d, b and c finite unless a = b = -inf or c = d = inf"
            }
            Shape::Gauss { .. } => "must have a finite mean and a finite sigma > 0",
            Shape::GBell { .. } => "must have finite a > 0, b > 0 and c",
            Shape::Sigmoid { .. } => "must have a finite non-zero slope a and a finite c",
        }
    }
}

/// The exponent of `gaussmf`, `-z^2 / 2` with `z = (x - mean) / sigma`.
#[inline(always)]
fn gauss_arg(x: f64, mean: f64, sigma: f64) -> f64 {
    let z = (x - mean) / sigma;
    -0.5 * z * z
}

impl Shape {
    /// [`Shape::eval`] at every `xs[i]` into `out[i]`, the same bits; a Gaussian's loops
    /// vectorise ([`super::exp`]) unless an argument lies below the fast range or is NaN
    /// (then the whole slice takes [`exp_nonpositive`], one element at a time).
    #[inline(always)]
    pub fn eval_many(&self, xs: &[f64], out: &mut [f64]) {
        match *self {
            Shape::Gauss { mean, sigma } => {
                let mut slow = false;
                for (o, &x) in out.iter_mut().zip(xs) {
                    *o = gauss_arg(x, mean, sigma);
                    slow |= needs_libm(*o);
                }
                if slow {
                    for o in out.iter_mut() {
                        *o = exp_nonpositive(*o);
                    }
                } else {
                    for o in out.iter_mut() {
                        *o = exp_fast(*o);
                    }
                }
            }
            _ => {
                for (o, &x) in out.iter_mut().zip(xs) {
                    *o = self.eval(x);
                }
            }
        }
    }
}

/// A finite stand-in for an infinite foot: the peak.
fn fin(x: f64, peak: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        peak
    }
}

/// The rising side on `[a, b)`: 0 at or left of `a`, `(x - a) / (b - a)` after; 1 everywhere
/// left of `b` for a shoulder (`a = -inf`).
#[inline(always)]
fn rising(x: f64, a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        1.0
    } else if x <= a {
        0.0
    } else {
        (x - a) / (b - a)
    }
}

/// The falling side on `(b, c]`.
#[inline(always)]
fn falling(x: f64, b: f64, c: f64) -> f64 {
    if c == f64::INFINITY {
        1.0
    } else if x >= c {
        0.0
    } else {
        (c - x) / (c - b)
    }
}

impl fmt::Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Shape::Tri { a, b, c } => write!(f, "tri({a:?}, {b:?}, {c:?})"),
            Shape::Trap { a, b, c, d } => write!(f, "trap({a:?}, {b:?}, {c:?}, {d:?})"),
            Shape::Gauss { mean, sigma } => write!(f, "gauss({mean:?}, {sigma:?})"),
            Shape::GBell { a, b, c } => write!(f, "gbell({a:?}, {b:?}, {c:?})"),
            Shape::Sigmoid { a, c } => write!(f, "sigmoid({a:?}, {c:?})"),
        }
    }
}

/// A type-1 membership function: a shape times a height in (0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mf {
    shape: Shape,
    height: f64,
}

impl Mf {
    /// A checked MF; `name` names it in errors (`"upper"`, `"lower"`).
    pub fn new(name: &str, shape: Shape, height: f64) -> Result<Self, ParamError> {
        let shape = shape.check(name)?;
        if !(height > 0.0 && height <= 1.0) {
            return Err(ParamError::new(
                format!("{name} height"),
                height,
                Expected::UnitInterval,
            ));
        }
        Ok(Mf { shape, height })
    }

    /// The shape.
    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// The height.
    pub fn height(&self) -> f64 {
        self.height
    }

    /// The membership at `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let v = self.shape.eval(x);
        if self.height == 1.0 {
            v
        } else {
            self.height * v
        }
    }

    /// [`Mf::eval`] at every `xs[i]` into `out[i]`, the same bits.
    #[inline(always)]
    pub fn eval_many(&self, xs: &[f64], out: &mut [f64]) {
        self.shape.eval_many(xs, out);
        if self.height != 1.0 {
            for v in out.iter_mut() {
                *v *= self.height;
            }
        }
    }
}

impl fmt::Display for Mf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.height == 1.0 {
            write!(f, "{}", self.shape)
        } else {
            write!(f, "{} * {:?}", self.shape, self.height)
        }
    }
}

/// How the lower MF of an [`It2Set`] is made ([`It2Set::kind`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Any lower MF, checked below the upper one.
    Pair {
        /// The lower MF.
        lower: Mf,
    },
    /// MATLAB's `LowerScale` and `LowerLag` (left and right of the peak).
    Scaled {
        /// The lower MF's height, in (0, 1].
        scale: f64,
        /// The lags left and right of the peak, each in [0, 1).
        lag: (f64, f64),
    },
    /// Mendel's Gaussian with uncertain mean in `[m1, m2]` (the upper MF's mean is unused).
    GaussMean {
        /// The left mean.
        m1: f64,
        /// The right mean.
        m2: f64,
        /// The standard deviation.
        sigma: f64,
    },
}

/// An interval type-2 fuzzy set: an upper and a lower type-1 MF, `lower <= upper` everywhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct It2Set {
    upper: Mf,
    kind: Kind,
}

/// Points of the grid on which [`It2Set::pair`] checks two MFs that have no exact check.
pub const CHECK_GRID: usize = 20_001;

impl It2Set {
    /// Whether [`It2Set::pair`] checks these two MFs on its grid of [`CHECK_GRID`] points (no
    /// exact check: not both piecewise linear, nor two Gaussians of one mean), the costly case.
    pub fn checked_on_grid(upper: &Mf, lower: &Mf) -> bool {
        let linear = upper.shape.breakpoints().is_some() && lower.shape.breakpoints().is_some();
        let gaussians = matches!(
            (upper.shape, lower.shape),
            (Shape::Gauss { mean: a, .. }, Shape::Gauss { mean: b, .. }) if a == b
        );
        !(linear || gaussians)
    }

    /// Any two type-1 MFs. `lower <= upper` is checked exactly when both are piecewise linear
    /// (at every breakpoint of either, where their difference is extreme, and at the limits)
    /// and when both are Gaussians of one mean (`sigma_l <= sigma_u`, `h_l <= h_u`); otherwise
    /// on [`CHECK_GRID`] evenly spaced points over the union of both MFs' extents (where each
    /// is within 1e-12 of its limit beyond) plus every breakpoint and both limits. A violation
    /// is a [`ParamError`] named `lower`, showing both MFs and the first point found.
    pub fn pair(upper: Mf, lower: Mf) -> Result<Self, ParamError> {
        let bad = |x: f64, l: f64, u: f64| {
            ParamError::formatted(
                "lower",
                format!("{lower} (upper {upper})"),
                Expected::Custom(
                    format!("must not exceed the upper MF: lower {l:?} > upper {u:?} at x = {x:?}")
                        .into(),
                ),
            )
        };
        let exceeds = |x: f64| {
            let (l, u) = (lower.eval(x), upper.eval(x));
            (l > u).then(|| bad(x, l, u))
        };
        if let (
            Shape::Gauss {
                mean: mu,
                sigma: su,
            },
            Shape::Gauss {
                mean: ml,
                sigma: sl,
            },
        ) = (upper.shape, lower.shape)
        {
            if mu == ml {
                return if sl <= su && lower.height <= upper.height {
                    Ok(It2Set {
                        upper,
                        kind: Kind::Pair { lower },
                    })
                } else {
                    // the widest gap is at the peak when the heights are off, in the tails otherwise
                    let x = if lower.height > upper.height {
                        mu
                    } else {
                        mu + 3.0 * sl
                    };
                    Err(bad(x, lower.eval(x), upper.eval(x)))
                };
            }
        }
        let limits = [-f64::MAX, f64::MAX, f64::NEG_INFINITY, f64::INFINITY];
        let mut points: Vec<f64> = limits.to_vec();
        match (upper.shape.breakpoints(), lower.shape.breakpoints()) {
            (Some(a), Some(b)) => {
                // piecewise linear on the union of the breakpoints: the difference is extreme
                // at a breakpoint or at a limit, and each side is a limit from the inside
                points.extend(a.iter().chain(&b));
                for &p in a.iter().chain(&b) {
                    points.extend([next_down(p), next_up(p)]);
                }
            }
            (a, b) => {
                let (u0, u1) = upper.shape.extent();
                let (l0, l1) = lower.shape.extent();
                let (lo, hi) = (u0.min(l0), u1.max(l1));
                points.extend(a.into_iter().flatten().chain(b.into_iter().flatten()));
                let n = CHECK_GRID - 1;
                points.extend((0..=n).map(|i| lo + (hi - lo) * (i as f64 / n as f64)));
            }
        }
        match points.into_iter().find_map(exceeds) {
            Some(e) => Err(e),
            None => Ok(It2Set {
                upper,
                kind: Kind::Pair { lower },
            }),
        }
    }

    /// An upper MF and a lower one derived from it, MATLAB's `LowerScale` and `LowerLag`:
    /// `lower = scale * max(0, (upper - lag) / (1 - lag))`, the left lag left of the peak and
    /// the right one right of it, `scale` in (0, 1], each lag in [0, 1). Always below the upper
    /// MF, so there is nothing to check. Lag 0 is `lower = scale * upper`, the seed paper's
    /// `alpha` (eq. 10).
    pub fn scaled(upper: Mf, scale: f64, lag: (f64, f64)) -> Result<Self, ParamError> {
        if !(scale > 0.0 && scale <= 1.0) {
            return Err(ParamError::new(
                "lower_scale",
                scale,
                Expected::UnitInterval,
            ));
        }
        for l in [lag.0, lag.1] {
            if !(0.0..1.0).contains(&l) {
                return Err(ParamError::new(
                    "lower_lag",
                    l,
                    Expected::Custom("must be in [0, 1)".into()),
                ));
            }
        }
        Ok(It2Set {
            upper,
            kind: Kind::Scaled { scale, lag },
        })
    }

    /// Mendel's Gaussian with an uncertain mean in `[m1, m2]` and standard deviation `sigma`:
    /// the upper MF is 1 on `[m1, m2]` and the nearer Gaussian outside, the lower MF the
    /// smaller of the two Gaussians (the one of `m2` left of the midpoint).
    pub fn gauss_uncertain_mean(m1: f64, m2: f64, sigma: f64) -> Result<Self, ParamError> {
        if !(m1.is_finite() && m2.is_finite() && m1 <= m2) {
            return Err(ParamError::new(
                "mean",
                (m1, m2),
                Expected::Custom("must be finite with lo <= hi".into()),
            ));
        }
        let upper = Mf::new("sigma", Shape::Gauss { mean: m1, sigma }, 1.0)?;
        Ok(It2Set {
            upper,
            kind: Kind::GaussMean { m1, m2, sigma },
        })
    }

    /// Mendel's Gaussian with an uncertain standard deviation in `[s1, s2]`: the Gaussian of
    /// `s2` over that of `s1`.
    pub fn gauss_uncertain_sigma(mean: f64, s1: f64, s2: f64) -> Result<Self, ParamError> {
        if !(s1 > 0.0 && s1 <= s2 && s2.is_finite()) {
            return Err(ParamError::new(
                "sigma",
                (s1, s2),
                Expected::Custom("must be finite with 0 < lo <= hi".into()),
            ));
        }
        let upper = Mf::new("mean", Shape::Gauss { mean, sigma: s2 }, 1.0)?;
        let lower = Mf::new("mean", Shape::Gauss { mean, sigma: s1 }, 1.0)?;
        It2Set::pair(upper, lower)
    }

    /// The upper MF (for a Gaussian with uncertain mean, the Gaussian of the left mean, whose
    /// flat top [`Self::eval`] adds).
    pub fn upper_mf(&self) -> Mf {
        self.upper
    }

    /// How the lower MF is made.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// [`It2Set::eval`] at every `xs[i]` into `(lower[i], upper[i])`, the same bits; a pair
    /// of MFs is evaluated a whole slice at a time ([`Mf::eval_many`]).
    #[inline(always)]
    pub fn eval_many(&self, xs: &[f64], lower: &mut [f64], upper: &mut [f64]) {
        match self.kind {
            Kind::Pair { lower: l } => {
                l.eval_many(xs, lower);
                self.upper.eval_many(xs, upper);
                for (l, &u) in lower.iter_mut().zip(upper.iter()) {
                    *l = l.min(u);
                }
            }
            _ => {
                for ((&x, l), u) in xs.iter().zip(lower.iter_mut()).zip(upper.iter_mut()) {
                    (*l, *u) = self.eval(x);
                }
            }
        }
    }

    /// `(lower, upper)` at `x`; NaN gives `(NaN, NaN)`.
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        match self.kind {
            Kind::Pair { lower } => {
                // a pair is checked lower <= upper when built; the min keeps it so where the
                // two differ by a rounding (two Gaussians of nearly one sigma)
                let u = self.upper.eval(x);
                (lower.eval(x).min(u), u)
            }
            Kind::Scaled { scale, lag } => {
                let u = self.upper.eval(x);
                let (p0, p1) = self.upper.shape.peak();
                let l = if x < p0 {
                    lag.0
                } else if x > p1 {
                    lag.1
                } else {
                    0.0
                };
                let t = if l == 0.0 {
                    u
                } else {
                    ((u - l) / (1.0 - l)).max(0.0)
                };
                // `scale * t` for the paper's alpha (t = u): the product its partitions form
                let low = if scale == 1.0 { t } else { scale * t };
                (low.min(u), u)
            }
            Kind::GaussMean { m1, m2, sigma } => {
                let g = |m: f64| exp_nonpositive(gauss_arg(x, m, sigma));
                let u = if x < m1 {
                    g(m1)
                } else if x > m2 {
                    g(m2)
                } else if x.is_nan() {
                    f64::NAN
                } else {
                    1.0
                };
                let l = if x <= 0.5 * (m1 + m2) { g(m2) } else { g(m1) };
                (l.min(u), u)
            }
        }
    }
}

impl fmt::Display for It2Set {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.kind {
            Kind::Pair { lower } => write!(f, "pair({}, {})", self.upper, lower),
            Kind::Scaled { scale, lag } => write!(
                f,
                "{}, lower_scale={scale:?}, lower_lag=({:?}, {:?})",
                self.upper, lag.0, lag.1
            ),
            Kind::GaussMean { m1, m2, sigma } => {
                write!(f, "gauss(({m1:?}, {m2:?}), {sigma:?})")
            }
        }
    }
}

fn next_up(x: f64) -> f64 {
    if x.is_finite() {
        x.next_up()
    } else {
        x
    }
}

fn next_down(x: f64) -> f64 {
    if x.is_finite() {
        x.next_down()
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(a: f64, b: f64, c: f64) -> Mf {
        Mf::new("upper", Shape::Tri { a, b, c }, 1.0).unwrap()
    }

    #[test]
    fn shapes_match_matlab_definitions() {
        let t = tri(-1.0, 0.0, 2.0);
        assert_eq!(
            [
                t.eval(-1.0),
                t.eval(-0.5),
                t.eval(0.0),
                t.eval(1.0),
                t.eval(3.0)
            ],
            [0.0, 0.5, 1.0, 0.5, 0.0]
        );
        let s = tri(f64::NEG_INFINITY, -1.0, 0.0);
        assert_eq!([s.eval(-7.0), s.eval(-0.25), s.eval(0.5)], [1.0, 0.25, 0.0]);
        let g = Shape::Gauss {
            mean: 1.0,
            sigma: 2.0,
        };
        assert!((g.eval(3.0) - (-0.5f64).exp()).abs() < 1e-16);
        let b = Shape::GBell {
            a: 2.0,
            b: 1.5,
            c: 0.0,
        };
        assert_eq!(b.eval(2.0), 0.5);
        let sg = Shape::Sigmoid { a: 3.0, c: 1.0 };
        assert_eq!(sg.eval(1.0), 0.5);
        let tp = Shape::Trap {
            a: 0.0,
            b: 1.0,
            c: 2.0,
            d: 4.0,
        };
        assert_eq!([tp.eval(0.5), tp.eval(1.5), tp.eval(3.0)], [0.5, 1.0, 0.5]);
        assert!(tp.eval(f64::NAN).is_nan() && t.eval(f64::NAN).is_nan());
    }

    #[test]
    fn bad_shapes_are_named() {
        let e = Mf::new(
            "upper",
            Shape::Tri {
                a: 1.0,
                b: 0.0,
                c: 2.0,
            },
            1.0,
        )
        .unwrap_err();
        assert_eq!(e.name, "upper");
        assert!(Mf::new(
            "upper",
            Shape::Gauss {
                mean: 0.0,
                sigma: 0.0
            },
            1.0
        )
        .is_err());
        assert!(Mf::new("upper", Shape::Sigmoid { a: 0.0, c: 0.0 }, 1.0).is_err());
        assert!(Mf::new(
            "upper",
            Shape::Tri {
                a: 0.0,
                b: 0.0,
                c: 0.0
            },
            1.0
        )
        .is_err());
        assert!(Mf::new("lower", tri(0.0, 1.0, 2.0).shape, 1.5).is_err());
    }

    #[test]
    fn a_lower_mf_above_the_upper_one_is_rejected() {
        let up = tri(-1.0, 0.0, 1.0);
        // wider lower triangle: above the upper one near the feet
        let low = Mf::new(
            "lower",
            Shape::Tri {
                a: -1.5,
                b: 0.0,
                c: 1.0,
            },
            0.5,
        )
        .unwrap();
        let e = It2Set::pair(up, low).unwrap_err();
        assert_eq!(e.name, "lower");
        let ok = Mf::new(
            "lower",
            Shape::Tri {
                a: -0.5,
                b: 0.0,
                c: 0.5,
            },
            0.5,
        )
        .unwrap();
        assert!(It2Set::pair(up, ok).is_ok());
        // a Gaussian lower MF under a triangle is checked on the grid: its tails stick out
        let g = Mf::new(
            "lower",
            Shape::Gauss {
                mean: 0.0,
                sigma: 0.1,
            },
            0.5,
        )
        .unwrap();
        assert!(It2Set::pair(up, g).is_err());
        // Gaussians of one mean: exactly
        let gu = Mf::new(
            "upper",
            Shape::Gauss {
                mean: 0.0,
                sigma: 1.0,
            },
            1.0,
        )
        .unwrap();
        let gl = Mf::new(
            "lower",
            Shape::Gauss {
                mean: 0.0,
                sigma: 1.2,
            },
            0.5,
        )
        .unwrap();
        assert!(It2Set::pair(gu, gl).is_err());
        assert!(It2Set::gauss_uncertain_sigma(0.0, 0.5, 1.0).is_ok());
        assert!(It2Set::gauss_uncertain_sigma(0.0, 1.5, 1.0).is_err());
    }

    #[test]
    fn scale_and_lag_follow_matlab() {
        let s = It2Set::scaled(tri(0.0, 1.0, 2.0), 0.8, (0.2, 0.5)).unwrap();
        // left: upper 0.6 -> (0.6 - 0.2) / 0.8 * 0.8 = 0.4; right: upper 0.75 -> 0.5 / 0.5 * 0.8
        let (l, u) = s.eval(0.6);
        assert!((u - 0.6).abs() < 1e-15 && (l - 0.4).abs() < 1e-15);
        let (l, _) = s.eval(1.25);
        assert!((l - 0.4).abs() < 1e-15);
        assert_eq!(s.eval(1.0), (0.8, 1.0));
        assert_eq!(s.eval(0.1).0, 0.0);
        // lag 0 is the paper's alpha * upper, the very product
        let p = It2Set::scaled(tri(-1.0, 0.0, 1.0), 0.3, (0.0, 0.0)).unwrap();
        assert_eq!(p.eval(-0.3).0, 0.3 * ((-0.3 + 1.0) / 1.0));
        assert!(It2Set::scaled(tri(-1.0, 0.0, 1.0), 0.0, (0.0, 0.0)).is_err());
        assert!(It2Set::scaled(tri(-1.0, 0.0, 1.0), 1.0, (1.0, 0.0)).is_err());
    }

    #[test]
    fn uncertain_mean_gaussian_is_mendels() {
        let s = It2Set::gauss_uncertain_mean(-0.5, 0.5, 1.0).unwrap();
        assert_eq!(s.eval(0.0).1, 1.0);
        let g = |x: f64, m: f64| (-0.5 * (x - m) * (x - m)).exp();
        let (l, u) = s.eval(-1.0);
        assert!((u - g(-1.0, -0.5)).abs() < 1e-16 && (l - g(-1.0, 0.5)).abs() < 1e-16);
        let (l, u) = s.eval(2.0);
        assert!((u - g(2.0, 0.5)).abs() < 1e-16 && (l - g(2.0, -0.5)).abs() < 1e-16);
        for i in -40..=40 {
            let (l, u) = s.eval(i as f64 / 10.0);
            assert!(l <= u);
        }
    }
}
