//! [`F64x2`]: two lanes in one SSE2 register (`__m128d`), so that the compiler sees a vector
//! value and keeps it whole. With plain `[f64; 2]` lanes it is free to take the values apart
//! and put them together again along other axes, and did: the same kernel came out with a
//! few hundred shuffles in the Python extension and without them in a test binary (measured
//! with `objdump`, 2026-12-17), which made the lockstep flight slower than two flights in turn.
//!
//! # Safety
//! This is the one module of the crate with `unsafe`: the `core::arch` SSE2 intrinsics are
//! `unsafe fn`s because a CPU without SSE2 would fault on them. SSE2 is part of the x86-64
//! baseline (every x86-64 CPU has it, and the Rust target `x86_64-*` assumes it), so each call
//! below is sound wherever this module compiles (it is `#[cfg(target_arch = "x86_64")]`).
//! The only other `unsafe` operations are the unaligned load and store of a `[f64; 2]` on the
//! stack (`_mm_loadu_pd` / `_mm_storeu_pd`), whose pointers are valid for two `f64` by
//! construction.
#![allow(unsafe_code)]

use core::arch::x86_64::*;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::{One, Zero};

use super::{Pack, Real};

/// Two `f64` lanes in an SSE2 register; every operation is the `f64` one per lane.
#[derive(Clone, Copy, Debug)]
pub struct F64x2(__m128d);

/// Two truth values, all ones (true) or all zeros (false) per lane, as SSE2 compares leave them.
#[derive(Clone, Copy, Debug)]
pub struct M2(__m128d);

impl F64x2 {
    /// The two lanes.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 2] {
        let mut a = [0.0; 2];
        // SAFETY: module docs (SSE2; `a` holds two f64)
        unsafe { _mm_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }

    /// Lanes `a[0]`, `a[1]`.
    #[inline(always)]
    pub fn from_array(a: [f64; 2]) -> Self {
        // SAFETY: module docs (SSE2; `a` holds two f64)
        F64x2(unsafe { _mm_loadu_pd(a.as_ptr()) })
    }
}

impl PartialEq for F64x2 {
    fn eq(&self, other: &Self) -> bool {
        self.to_array() == other.to_array()
    }
}

impl M2 {
    #[inline(always)]
    fn bits(self) -> i32 {
        // SAFETY: module docs (SSE2)
        unsafe { _mm_movemask_pd(self.0) }
    }
}

macro_rules! sse2_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident, $intrinsic:ident) => {
        impl $Op for F64x2 {
            type Output = F64x2;
            #[inline(always)]
            fn $op(self, o: F64x2) -> F64x2 {
                // SAFETY: module docs (SSE2)
                F64x2(unsafe { $intrinsic(self.0, o.0) })
            }
        }
        impl $OpAssign for F64x2 {
            #[inline(always)]
            fn $op_assign(&mut self, o: F64x2) {
                *self = self.$op(o);
            }
        }
    };
}
sse2_op!(Add, add, AddAssign, add_assign, _mm_add_pd);
sse2_op!(Sub, sub, SubAssign, sub_assign, _mm_sub_pd);
sse2_op!(Mul, mul, MulAssign, mul_assign, _mm_mul_pd);
sse2_op!(Div, div, DivAssign, div_assign, _mm_div_pd);

impl Neg for F64x2 {
    type Output = F64x2;
    /// The sign bit flipped, as `-x` does for `f64` (NaN and zeros included).
    #[inline(always)]
    fn neg(self) -> F64x2 {
        // SAFETY: module docs (SSE2)
        F64x2(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
    }
}

impl Zero for F64x2 {
    #[inline(always)]
    fn zero() -> Self {
        F64x2::splat(0.0)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.to_array().iter().all(|x| *x == 0.0)
    }
}

impl One for F64x2 {
    #[inline(always)]
    fn one() -> Self {
        F64x2::splat(1.0)
    }
}

impl Real for F64x2 {
    type Mask = M2;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: module docs (SSE2)
        F64x2(unsafe { _mm_set1_pd(x) })
    }
    /// `sqrtpd` is IEEE's correctly rounded square root, as `f64::sqrt`.
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: module docs (SSE2)
        F64x2(unsafe { _mm_sqrt_pd(self.0) })
    }
    /// Per lane through `f64::max` itself (its NaN and signed-zero rules are the compiler's,
    /// not `maxpd`'s); rare in the kernels.
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let (a, b) = (self.to_array(), o.to_array());
        F64x2::from_array([a[0].max(b[0]), a[1].max(b[1])])
    }
    /// Per lane through `f64::min` (see [`F64x2::max`]).
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        let (a, b) = (self.to_array(), o.to_array());
        F64x2::from_array([a[0].min(b[0]), a[1].min(b[1])])
    }
    /// `f64::clamp`: below `lo` gives `lo`, above `hi` gives `hi`, the rest (NaN included) as is.
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        let (lo, hi) = (F64x2::splat(lo), F64x2::splat(hi));
        let x = F64x2::select(self.lt(lo), lo, self);
        F64x2::select(x.gt(hi), hi, x)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: module docs (SSE2)
        F64x2(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
    }
    // the ordered, quiet compares: false where either side is NaN, like `f64`'s operators
    #[inline(always)]
    fn gt(self, o: Self) -> M2 {
        // SAFETY: module docs (SSE2)
        M2(unsafe { _mm_cmpgt_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M2 {
        // SAFETY: module docs (SSE2)
        M2(unsafe { _mm_cmpge_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M2 {
        // SAFETY: module docs (SSE2)
        M2(unsafe { _mm_cmplt_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn le(self, o: Self) -> M2 {
        // SAFETY: module docs (SSE2)
        M2(unsafe { _mm_cmple_pd(self.0, o.0) })
    }
    /// `|x| < inf`: false for infinities and NaN.
    #[inline(always)]
    fn is_finite(self) -> M2 {
        self.abs().lt(F64x2::splat(f64::INFINITY))
    }
    #[inline(always)]
    fn select(m: M2, a: Self, b: Self) -> Self {
        // SAFETY: module docs (SSE2)
        F64x2(unsafe { _mm_or_pd(_mm_and_pd(m.0, a.0), _mm_andnot_pd(m.0, b.0)) })
    }
    #[inline(always)]
    fn and(a: M2, b: M2) -> M2 {
        // SAFETY: module docs (SSE2)
        M2(unsafe { _mm_and_pd(a.0, b.0) })
    }
    #[inline(always)]
    fn or(a: M2, b: M2) -> M2 {
        // SAFETY: module docs (SSE2)
        M2(unsafe { _mm_or_pd(a.0, b.0) })
    }
    #[inline(always)]
    fn all(m: M2) -> bool {
        m.bits() == 0b11
    }
    #[inline(always)]
    fn all_true() -> M2 {
        let one = F64x2::splat(1.0);
        one.le(one)
    }
}

impl Pack for F64x2 {
    const N: usize = 2;
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        let mut a = self.to_array();
        a[i] = x;
        *self = F64x2::from_array(a);
    }
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self {
        F64x2::from_array([f(0), f(1)])
    }
    #[inline(always)]
    fn mask_lane(m: M2, i: usize) -> bool {
        m.bits() & (1 << i) != 0
    }
}
