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

use nalgebra::Scalar;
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

/// Four `f64` lanes, one flight each; every operation is the `f64` one per lane.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(align(32))]
pub struct F64x4(pub [f64; LANES]);

/// Four truth values, one per lane of [`F64x4`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct M4(pub [bool; LANES]);

impl F64x4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        F64x4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, o.0);
        F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> M4 {
        let (a, b) = (self.0, o.0);
        M4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }
}

macro_rules! lane_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident) => {
        impl $Op for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $op(self, o: F64x4) -> F64x4 {
                self.zip(o, |a, b| a.$op(b))
            }
        }
        impl $OpAssign for F64x4 {
            #[inline(always)]
            fn $op_assign(&mut self, o: F64x4) {
                *self = self.zip(o, |a, b| a.$op(b));
            }
        }
    };
}
lane_op!(Add, add, AddAssign, add_assign);
lane_op!(Sub, sub, SubAssign, sub_assign);
lane_op!(Mul, mul, MulAssign, mul_assign);
lane_op!(Div, div, DivAssign, div_assign);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        self.map(|a| -a)
    }
}

impl Zero for F64x4 {
    #[inline(always)]
    fn zero() -> Self {
        F64x4([0.0; LANES])
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl One for F64x4 {
    #[inline(always)]
    fn one() -> Self {
        F64x4([1.0; LANES])
    }
}

impl Real for F64x4 {
    type Mask = M4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x4([x; LANES])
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
    fn gt(self, o: Self) -> M4 {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M4 {
        self.test(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M4 {
        self.test(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> M4 {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn is_finite(self) -> M4 {
        self.test(self, |a, _| a.is_finite())
    }
    #[inline(always)]
    fn select(m: M4, a: Self, b: Self) -> Self {
        let (m, a, b) = (m.0, a.0, b.0);
        let pick = |i: usize| if m[i] { a[i] } else { b[i] };
        F64x4([pick(0), pick(1), pick(2), pick(3)])
    }
    #[inline(always)]
    fn and(a: M4, b: M4) -> M4 {
        M4([
            a.0[0] & b.0[0],
            a.0[1] & b.0[1],
            a.0[2] & b.0[2],
            a.0[3] & b.0[3],
        ])
    }
    #[inline(always)]
    fn or(a: M4, b: M4) -> M4 {
        M4([
            a.0[0] | b.0[0],
            a.0[1] | b.0[1],
            a.0[2] | b.0[2],
            a.0[3] | b.0[3],
        ])
    }
    #[inline(always)]
    fn all(m: M4) -> bool {
        m.0[0] & m.0[1] & m.0[2] & m.0[3]
    }
}

impl F64x4 {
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
                let (va, vb) = (F64x4([a, b, a, b]), F64x4([b, a, b, a]));
                let binary: [(F64x4, fn(f64, f64) -> f64); 6] = [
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
                    assert_eq!(m.0[i], va.0[i] > vb.0[i]);
                    assert_eq!(va.ge(vb).0[i], va.0[i] >= vb.0[i]);
                    assert_eq!(va.lt(vb).0[i], va.0[i] < vb.0[i]);
                    assert_eq!(va.le(vb).0[i], va.0[i] <= vb.0[i]);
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
                assert_eq!(v.is_finite().0[i], a.is_finite());
            }
        }
        assert!(F64x4::all(M4([true; 4])) && !F64x4::all(M4([true, true, false, true])));
    }
}
