//! Several flights in lockstep: the arithmetic of the flight kernels for one flight (`f64`) or
//! several at once (a [`Pack`]: [`F64x2`], [`F64x4`], one flight per lane), so that one core
//! flies two flights in little more than the time of one.
//!
//! # Bit-identical per lane
//! The kernels (`Physics::advance`, the plain cases of the geometric controller and of the
//! allocation) are written once, generic over [`Real`], with their products spelt out
//! ([`mul`], in nalgebra's order) and everything else through nalgebra's generic code, which
//! is the same for every scalar type (its only special case, `matrixmultiply` for large
//! dynamic matrices, never applies to these fixed sizes). Every operation of a [`Pack`] is
//! the `f64` operation applied to each lane (`f64::max` is `f64::max`, a division is a
//! division, no fused multiply-add), so lane `i` of a lockstep step has the bits of the
//! scalar step of flight `i`: the same expression tree, each node rounded the same way (NaN
//! payloads aside, which Rust leaves unspecified). Where the scalar code branches, the lanes
//! either take both sides and select ([`Real::select`]) or, for the rare branches
//! (saturation, extreme values), hand the lanes that need them to the scalar code.
//! `rust/tests/lockstep.rs` checks whole flights bit for bit, and
//! `cargo run --release --example flight_digest` the digests of thirteen flights.
//!
//! # Which lanes
//! [`F64x2`] holds its two lanes in one SSE2 register (`lanes/sse2.rs`, the crate's only
//! `unsafe`), which every x86-64 CPU has, and the compiler keeps it whole. [`Lanes`] is the
//! portable form, a `[f64; N]` whose operations are loops over the lanes: inside a kernel
//! compiled for AVX2 ([`crate::simd`]) four of them can become one instruction, but the
//! compiler may also take the lanes apart, and it did so in the Python extension and not in
//! a test binary built from the same source (a few hundred shuffles more, 2026-12-17), so
//! four lanes are not the default (`crate::sim::study::DEFAULT_LANES`).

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
    /// `f64::max` per lane (NaN ignored like `f64::max`; of +0 and -0 either, as Rust allows:
    /// the kernels take it with a positive bound, so the only tie left is the thrust floor
    /// `0.1 m g` of a vehicle without gravity meeting a thrust of exactly zero, where the sign of
    /// that zero is all that could differ).
    fn max(self, other: Self) -> Self;
    /// `f64::min` per lane (see [`Real::max`]).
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
    /// True in every lane.
    fn all_true() -> Self::Mask;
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
    #[inline(always)]
    fn all_true() -> bool {
        true
    }
}

/// `N` `f64` lanes, one flight each; every operation is the `f64` one per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// Four lanes (AVX2's vector of `f64`).
pub type F64x4 = Lanes<4>;

#[cfg(target_arch = "x86_64")]
mod sse2;
#[cfg(target_arch = "x86_64")]
pub use sse2::{F64x2, M2};
/// Two lanes (elsewhere than on x86-64: plain lanes).
#[cfg(not(target_arch = "x86_64"))]
pub type F64x2 = Lanes<2>;

/// A [`Real`] of several lanes, one flight each: what a lockstep run
/// ([`crate::sim::Simulator::run_lockstep`]) packs its flights into.
pub trait Pack: Real {
    /// Number of lanes (at most [`LANES`]).
    const N: usize;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// Set lane `i` to `x`.
    fn set_lane(&mut self, i: usize, x: f64);
    /// Lane `i` is `f(i)`.
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self;
    /// Lane `i` of a mask.
    fn mask_lane(m: Self::Mask, i: usize) -> bool;
}

impl<const N: usize> Pack for Lanes<N> {
    const N: usize = N;
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        self.0[i] = x;
    }
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }
    #[inline(always)]
    fn mask_lane(m: Mask<N>, i: usize) -> bool {
        m.get(i)
    }
}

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
    #[inline(always)]
    fn all_true() -> Mask<N> {
        Mask::splat(true)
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

#[cfg(test)]
mod tests {
    use super::*;

    type Binary = fn(f64, f64) -> f64;

    /// Every operation of `L` against the `f64` one, bit for bit, on values where a sloppy
    /// implementation would differ (signed zeros, NaN, infinities, subnormals, ties).
    fn every_operation_is_the_f64_operation<L: Pack>() {
        let xs = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            1e308,
            3.0,
        ];
        // bits equal, but any NaN equals any NaN: Rust leaves the sign and payload of a NaN
        // result unspecified (the compiler may swap the operands of `x + y`, and x86 returns
        // the first operand's NaN), so not even two builds of the scalar code agree on them
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        let lanes = |a: f64, b: f64| L::from_lanes(|i| if i % 2 == 0 { a } else { b });
        for &a in &xs {
            for &b in &xs {
                let (va, vb) = (lanes(a, b), lanes(b, a));
                let binary: [(L, Binary); 6] = [
                    (va + vb, |x, y| x + y),
                    (va - vb, |x, y| x - y),
                    (va * vb, |x, y| x * y),
                    (va / vb, |x, y| x / y),
                    (Real::max(va, vb), f64::max),
                    (Real::min(va, vb), f64::min),
                ];
                for (k, (got, f)) in binary.into_iter().enumerate() {
                    for i in 0..L::N {
                        let (x, y) = (va.lane(i), vb.lane(i));
                        let want = f(x, y);
                        // `f64::max` / `min` of +0 and -0 may return either (Rust's docs: "either
                        // input may be returned non-deterministically"; two builds of this test
                        // disagreed): any zero will do there (see `Real::max`).
                        let tie = k >= 4 && x == 0.0 && y == 0.0;
                        let ok = same(got.lane(i), want) || (tie && got.lane(i) == 0.0);
                        assert!(ok, "op {k}: {a} {b} lane {i}");
                    }
                }
                let m = va.gt(vb);
                let s = L::select(m, va, vb);
                for i in 0..L::N {
                    let (x, y) = (va.lane(i), vb.lane(i));
                    assert_eq!(L::mask_lane(m, i), x > y);
                    assert_eq!(L::mask_lane(va.ge(vb), i), x >= y);
                    assert_eq!(L::mask_lane(va.lt(vb), i), x < y);
                    assert_eq!(L::mask_lane(va.le(vb), i), x <= y);
                    assert!(same(s.lane(i), if x > y { x } else { y }));
                    let both = L::and(va.gt(vb), va.lt(vb));
                    let either = L::or(va.gt(vb), va.lt(vb));
                    assert!(!L::mask_lane(both, i));
                    // not `x != y`, which is true for NaN
                    #[allow(clippy::double_comparisons)]
                    let ordered_unequal = x > y || x < y;
                    assert_eq!(L::mask_lane(either, i), ordered_unequal);
                }
            }
            let v = L::splat(a);
            for i in 0..L::N {
                assert!(same(v.sqrt().lane(i), a.sqrt()));
                assert!(same((-v).lane(i), -a));
                assert!(same(v.abs().lane(i), a.abs()));
                assert!(same(Real::clamp(v, -2.0, 2.0).lane(i), a.clamp(-2.0, 2.0)));
                assert_eq!(L::mask_lane(v.is_finite(), i), a.is_finite());
            }
            let mut w = L::splat(a);
            w.set_lane(L::N - 1, 7.0);
            assert!(same(w.lane(0), if L::N == 1 { 7.0 } else { a }) && w.lane(L::N - 1) == 7.0);
        }
        assert!(L::all(L::all_true()));
        let one_false = L::from_lanes(|i| if i == L::N - 1 { 1.0 } else { 0.0 });
        assert!(!L::all(one_false.lt(L::splat(0.5))));
        assert!(L::zero().lane(0) == 0.0 && L::one().lane(L::N - 1) == 1.0);
    }

    #[test]
    fn every_lane_operation_is_the_f64_operation() {
        every_operation_is_the_f64_operation::<F64x2>();
        every_operation_is_the_f64_operation::<F64x4>();
        every_operation_is_the_f64_operation::<Lanes<2>>();
        every_operation_is_the_f64_operation::<Lanes<1>>();
    }

    /// The hand-written matrix product is nalgebra's, bit for bit.
    #[test]
    fn mul_is_nalgebras_product() {
        let a = nalgebra::Matrix4x6::from_fn(|i, j| ((i * 7 + j * 3) as f64).sin() * 1e3);
        let b = nalgebra::Vector6::from_fn(|i, _| ((i + 1) as f64).cos() / 7.0);
        let m = nalgebra::Matrix3::from_fn(|i, j| ((i + 2 * j) as f64).tan());
        let n = nalgebra::Matrix3::from_fn(|i, j| ((3 * i + j) as f64 + 0.5).ln());
        assert_eq!(mul(&a, &b).map(f64::to_bits), (a * b).map(f64::to_bits));
        assert_eq!(mul(&m, &n).map(f64::to_bits), (m * n).map(f64::to_bits));
    }
}
