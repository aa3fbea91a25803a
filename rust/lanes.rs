//! Several flights in lockstep: the arithmetic of the flight kernels for one flight (`f64`) or
//! four at once ([`F64x4`], one flight per lane), so that one core flies the three flights of
//! the case study in about the time of one (issue "Speed near the machine's limit", item 4).
//!
//! # Bit-identical per lane
//! The kernels (`Y6::advance_parts`, the plain path of the geometric controller and of the
//! allocation) are written once, generic over [`Real`], and nalgebra runs the same generic
//! code for every scalar type (its only special case, `matrixmultiply` for large dynamic
//! matrices, never applies to these fixed sizes). Every operation of [`F64x4`] is the `f64`
//! operation applied to each lane (`f64::max` is `f64::max`, a division is a division, no
//! fused multiply-add), so lane `i` of a lockstep step has the bits of the scalar step of
//! flight `i`: the same expression tree, each node rounded the same way. Where the scalar code
//! branches, the lanes either take both sides and select ([`Real::select`]) or, for the rare
//! branches (saturation, extreme values), hand the lanes that need them to the scalar code.
//! `rust/tests/lockstep.rs` checks whole flights bit for bit.
//!
//! The lane operations are loops over `[f64; 4]`, which the compiler turns into one vector
//! instruction per operation inside a kernel compiled for AVX2 or AVX-512 ([`crate::simd`]),
//! and into two SSE2 instructions in the portable build.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{SMatrix, Scalar};
use num_traits::{One, Zero};

/// Number of lanes of [`F64x4`]: flights one lockstep run flies at once.
pub const LANES: usize = 4;

/// The scalar type of the flight kernels: `f64` (one flight) or [`F64x4`] (four).
pub trait Real:
    Scalar
    + Copy
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// Per-lane truth values: `bool` for `f64`.
    type Mask: Copy + Debug;
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// `f64::sqrt` per lane.
    fn sqrt(self) -> Self;
    /// `f64::max` per lane (NaN ignored like `f64::max`).
    fn max(self, other: Self) -> Self;
    /// `f64::min` per lane.
    fn min(self, other: Self) -> Self;
    /// `f64::clamp(self, lo, hi)` per lane (`lo <= hi`, checked by the callers once).
    fn clamp(self, lo: f64, hi: f64) -> Self;
    /// `f64::abs` per lane.
    fn abs(self) -> Self;
    /// `self > other` per lane.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other` per lane.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self < other` per lane.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other` per lane.
    fn le(self, other: Self) -> Self::Mask;
    /// `f64::is_finite` per lane.
    fn is_finite(self) -> Self::Mask;
    /// `if m { a } else { b }` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `a && b` per lane (both evaluated).
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `a || b` per lane (both evaluated).
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether every lane is true.
    fn all(m: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
}

/// `N` `f64` lanes, one flight each; every operation is the `f64` one per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// Four lanes (AVX2's vector of `f64`).
pub type F64x4 = Lanes<4>;
/// Two lanes (SSE2's vector of `f64`).
pub type F64x2 = Lanes<2>;

/// `N` truth values, one per lane of [`Lanes`], each all ones (true) or all zeros (false) as
/// a vector compare leaves it: selects and tests then stay in vector registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mask<const N: usize>([u64; N]);

impl<const N: usize> Mask<N> {
    /// `b` in every lane.
    #[inline(always)]
    pub fn splat(b: bool) -> Self {
        Mask([if b { u64::MAX } else { 0 }; N])
    }
    /// The lanes of `b`.
    #[inline(always)]
    pub fn from_bools(b: [bool; N]) -> Self {
        Mask(b.map(|b| if b { u64::MAX } else { 0 }))
    }
    /// Lane `i`.
    #[inline(always)]
    pub fn get(self, i: usize) -> bool {
        self.0[i] != 0
    }
}

/// The truth values of [`F64x4`].
pub type M4 = Mask<4>;

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Lanes([0.0; N])
    }
}

impl<const N: usize> Lanes<N> {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes(std::array::from_fn(|i| f(self.0[i])))
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Lanes(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> Mask<N> {
        Mask(std::array::from_fn(|i| {
            if f(self.0[i], o.0[i]) {
                u64::MAX
            } else {
                0
            }
        }))
    }
}

macro_rules! lane_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident) => {
        impl<const N: usize> $Op for Lanes<N> {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $op(self, o: Lanes<N>) -> Lanes<N> {
                self.zip(o, |a, b| a.$op(b))
            }
        }
        impl<const N: usize> $OpAssign for Lanes<N> {
            #[inline(always)]
            fn $op_assign(&mut self, o: Lanes<N>) {
                *self = self.zip(o, |a, b| a.$op(b));
            }
        }
    };
}
lane_op!(Add, add, AddAssign, add_assign);
lane_op!(Sub, sub, SubAssign, sub_assign);
lane_op!(Mul, mul, MulAssign, mul_assign);
lane_op!(Div, div, DivAssign, div_assign);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Lanes<N>;
    #[inline(always)]
    fn neg(self) -> Lanes<N> {
        self.map(|a| -a)
    }
}

impl<const N: usize> Zero for Lanes<N> {
    #[inline(always)]
    fn zero() -> Self {
        Lanes([0.0; N])
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl<const N: usize> One for Lanes<N> {
    #[inline(always)]
    fn one() -> Self {
        Lanes([1.0; N])
    }
}

impl<const N: usize> Real for Lanes<N> {
    type Mask = Mask<N>;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.zip(o, f64::max)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.zip(o, f64::min)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        self.map(|x| x.clamp(lo, hi))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mask<N> {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Mask<N> {
        self.test(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mask<N> {
        self.test(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Mask<N> {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn is_finite(self) -> Mask<N> {
        self.test(self, |a, _| a.is_finite())
    }
    #[inline(always)]
    fn select(m: Mask<N>, a: Self, b: Self) -> Self {
        Lanes(std::array::from_fn(|i| {
            f64::from_bits((m.0[i] & a.0[i].to_bits()) | (!m.0[i] & b.0[i].to_bits()))
        }))
    }
    #[inline(always)]
    fn and(a: Mask<N>, b: Mask<N>) -> Mask<N> {
        Mask(std::array::from_fn(|i| a.0[i] & b.0[i]))
    }
    #[inline(always)]
    fn or(a: Mask<N>, b: Mask<N>) -> Mask<N> {
        Mask(std::array::from_fn(|i| a.0[i] | b.0[i]))
    }
    #[inline(always)]
    fn all(m: Mask<N>) -> bool {
        m.0.iter().fold(u64::MAX, |a, &b| a & b) != 0
    }
}

/// The matrix product `a b` in nalgebra's order of operations (entry `(i, j)` is
/// `a_i0 b_0j + a_i1 b_1j + ...`, summed from `k = 0` up), so the same bits, but always inlined:
/// nalgebra's product is a call, and a kernel compiled for AVX2 ([`crate::simd`]) cannot take
/// a call compiled for the portable target into its own code.
#[inline(always)]
pub fn mul<T: Real, const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<T, R, K>,
    b: &SMatrix<T, K, C>,
) -> SMatrix<T, R, C> {
    let mut out = SMatrix::<T, R, C>::zeros();
    for j in 0..C {
        for i in 0..R {
            let mut s = a[(i, 0)] * b[(0, j)];
            for k in 1..K {
                s += a[(i, k)] * b[(k, j)];
            }
            out[(i, j)] = s;
        }
    }
    out
}

/// Whether `m` is diagonal (every off-diagonal entry zero), for [`mul_diagonal_or_full`].
pub fn is_diagonal(m: &nalgebra::Matrix3<f64>) -> bool {
    (0..3).all(|i| (0..3).all(|j| i == j || m[(i, j)] == 0.0))
}

/// `m x` for a 3 x 3 `m`; if `diagonal` (see [`is_diagonal`]) from the diagonal alone: the
/// full product adds the terms `m_ij x_j = 0`, which changes nothing but, where the result is
/// zero, its sign. Every use of an inertia (or its inverse) times a vector goes through here,
/// so all of them agree to the bit.
#[inline(always)]
pub fn mul_diagonal_or_full<T: Real>(
    m: &nalgebra::Matrix3<T>,
    diagonal: bool,
    x: &nalgebra::Vector3<T>,
) -> nalgebra::Vector3<T> {
    if diagonal {
        nalgebra::Vector3::new(m[(0, 0)] * x[0], m[(1, 1)] * x[1], m[(2, 2)] * x[2])
    } else {
        mul(m, x)
    }
}

impl<const N: usize> Lanes<N> {
    /// Lane `i`.
    #[inline(always)]
    pub fn lane(self, i: usize) -> f64 {
        self.0[i]
    }

    /// Set lane `i` to `x`.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, x: f64) {
        self.0[i] = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of the lanes against the `f64` one, on values where the outcome of a
    /// sloppy implementation would differ (signed zeros, NaN, infinities, ties).
    type Binary = fn(f64, f64) -> f64;

    #[test]
    fn every_lane_operation_is_the_f64_operation() {
        let xs = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            1e308,
            3.0,
        ];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for &a in &xs {
            for &b in &xs {
                let (va, vb) = (Lanes([a, b, a, b]), Lanes([b, a, b, a]));
                let binary: [(F64x4, Binary); 6] = [
                    (va + vb, |x, y| x + y),
                    (va - vb, |x, y| x - y),
                    (va * vb, |x, y| x * y),
                    (va / vb, |x, y| x / y),
                    (Real::max(va, vb), f64::max),
                    (Real::min(va, vb), f64::min),
                ];
                for (got, f) in binary {
                    for i in 0..LANES {
                        assert!(same(got.0[i], f(va.0[i], vb.0[i])), "{a} {b} lane {i}");
                    }
                }
                let m = va.gt(vb);
                let s = F64x4::select(m, va, vb);
                for i in 0..LANES {
                    assert_eq!(m.get(i), va.0[i] > vb.0[i]);
                    assert_eq!(va.ge(vb).get(i), va.0[i] >= vb.0[i]);
                    assert_eq!(va.lt(vb).get(i), va.0[i] < vb.0[i]);
                    assert_eq!(va.le(vb).get(i), va.0[i] <= vb.0[i]);
                    let want = if va.0[i] > vb.0[i] { va.0[i] } else { vb.0[i] };
                    assert!(same(s.0[i], want));
                }
            }
            let v = F64x4::splat(a);
            for i in 0..LANES {
                assert!(same(v.sqrt().0[i], a.sqrt()));
                assert!(same((-v).0[i], -a));
                assert!(same(v.abs().0[i], a.abs()));
                assert!(same(Real::clamp(v, -2.0, 2.0).0[i], a.clamp(-2.0, 2.0)));
                assert_eq!(v.is_finite().get(i), a.is_finite());
            }
        }
        assert!(F64x4::all(Mask::splat(true)));
        assert!(!F64x4::all(Mask::from_bools([true, true, false, true])));
    }
}
