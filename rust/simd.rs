//! Runtime CPU dispatch: the same build runs its hot loops with the widest vector instructions
//! the CPU has.
//!
//! The release build targets portable x86-64, whose vectors are SSE2's two lanes. A [`Level`]
//! names a set of CPU features (the x86-64 microarchitecture levels): [`Level::run`] compiles
//! the closure it is given, and everything inlined into it, a second time with those features
//! enabled and calls that copy. The copies are made by `pulp` (the crate faer uses), whose
//! feature tokens can only be had where the CPU has the features, so this crate stays free of
//! `unsafe`.
//!
//! # Bit-identical on every level
//! Each level compiles the *same* Rust source: Rust's float semantics (IEEE 754 operations,
//! rounded one at a time, no fusing of a multiply and an add unless `mul_add` is written, no
//! reassociation) do not depend on the target features, so a wider vector or an FMA unit can
//! change how fast a kernel runs but not one bit of what it returns. The tests run each
//! available level against a plain scalar evaluation, point by point, on edge cases (signed
//! zeros, the kinks, subnormals, huge values, infinities, NaN) and on random inputs.
//!
//! Which level runs: [`Level::best`] (detected once), unless a process-wide override is set
//! with [`set_forced`] (for tests and benchmarks; it cannot select a level the CPU lacks).
use std::sync::atomic::{AtomicU8, Ordering};

/// A set of CPU features a kernel can be compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// The build's own target: portable x86-64 (SSE2 vectors of two lanes), or whatever the
    /// target of a non-x86 build is. Always available.
    Baseline,
    /// x86-64-v2: SSE3, SSSE3, SSE4.1 (blends), SSE4.2, POPCNT.
    V2,
    /// x86-64-v3: AVX and AVX2 (four lanes), FMA, BMI1/2, LZCNT.
    V3,
    /// x86-64-v4: AVX-512 F/BW/CD/DQ/VL (eight lanes, mask registers).
    V4,
}

impl Level {
    /// Every level, narrowest first.
    pub const ALL: [Level; 4] = [Level::Baseline, Level::V2, Level::V3, Level::V4];

    /// The level's name: `"baseline"`, `"v2"`, `"v3"` or `"v4"`.
    pub fn name(self) -> &'static str {
        match self {
            Level::Baseline => "baseline",
            Level::V2 => "v2",
            Level::V3 => "v3",
            Level::V4 => "v4",
        }
    }

    /// The level named `name` (see [`Level::name`]), if any.
    pub fn from_name(name: &str) -> Option<Level> {
        Level::ALL.into_iter().find(|l| l.name() == name)
    }

    /// Whether this CPU has the level's features (detected once per level, then cached).
    pub fn is_available(self) -> bool {
        match self {
            Level::Baseline => true,
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Level::V2 => pulp::x86::V2::is_available(),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Level::V3 => pulp::x86::V3::is_available(),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Level::V4 => pulp::x86::V4::is_available(),
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            _ => false,
        }
    }

    /// The levels this CPU has, narrowest first (always starts with [`Level::Baseline`]).
    pub fn available() -> Vec<Level> {
        Level::ALL
            .into_iter()
            .filter(|l| l.is_available())
            .collect()
    }

    /// The widest level this CPU has.
    pub fn best() -> Level {
        static BEST: AtomicU8 = AtomicU8::new(UNSET);
        match decode(BEST.load(Ordering::Relaxed)) {
            Some(l) => l,
            None => {
                let l = Level::available()
                    .into_iter()
                    .next_back()
                    .unwrap_or(Level::Baseline);
                BEST.store(l as u8, Ordering::Relaxed);
                l
            }
        }
    }

    /// `f()`, compiled with this level's features (and everything inlined into `f`: mark its
    /// kernels `#[inline(always)]`). A level the CPU lacks runs the baseline copy instead, so
    /// this never executes an instruction the CPU does not have.
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        match self {
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Level::V4 => match pulp::x86::V4::try_new() {
                Some(simd) => simd.vectorize(f),
                None => f(),
            },
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Level::V3 => match pulp::x86::V3::try_new() {
                Some(simd) => simd.vectorize(f),
                None => f(),
            },
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Level::V2 => match pulp::x86::V2::try_new() {
                Some(simd) => simd.vectorize(f),
                None => f(),
            },
            _ => f(),
        }
    }
}

const UNSET: u8 = u8::MAX;

fn decode(v: u8) -> Option<Level> {
    Level::ALL.get(usize::from(v)).copied()
}

/// The process-wide override of [`Level::best`] ([`UNSET`]: none).
static FORCED: AtomicU8 = AtomicU8::new(UNSET);

/// Run every dispatched kernel at `level` from now on (`None`: the best level again), for tests
/// and benchmarks. A level the CPU lacks is refused: `Err` with the level, nothing changed.
/// The results do not change (every level gives the same bits), only the speed.
pub fn set_forced(level: Option<Level>) -> Result<(), Level> {
    match level {
        Some(l) if !l.is_available() => Err(l),
        Some(l) => {
            FORCED.store(l as u8, Ordering::Relaxed);
            Ok(())
        }
        None => {
            FORCED.store(UNSET, Ordering::Relaxed);
            Ok(())
        }
    }
}

/// The level dispatched kernels run at: the override of [`set_forced`], else [`Level::best`].
#[inline]
pub fn selected() -> Level {
    decode(FORCED.load(Ordering::Relaxed)).unwrap_or_else(Level::best)
}

/// `f()` at the [`selected`] level.
#[inline(always)]
pub fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    selected().run(f)
}

/// `out[i] = f(x[i])` at `level`. Panics if the lengths differ.
///
/// `f` should capture by value (`move`): a value read through a reference in the loop may, for
/// all the compiler knows, change with every store to `out`, and that alone stops it from
/// vectorising the loop.
#[inline(always)]
pub fn map1<T>(level: Level, x: &[f64], out: &mut [T], f: impl Fn(f64) -> T) {
    assert_eq!(x.len(), out.len(), "map1: input and output lengths differ");
    level.run(
        #[inline(always)]
        move || {
            for (o, &x) in out.iter_mut().zip(x) {
                *o = f(x);
            }
        },
    )
}

/// `out[i] = f(x[i], y[i])` at `level`. Panics if the lengths differ.
#[inline(always)]
pub fn map2<T>(level: Level, x: &[f64], y: &[f64], out: &mut [T], f: impl Fn(f64, f64) -> T) {
    assert!(
        x.len() == out.len() && y.len() == out.len(),
        "map2: input and output lengths differ"
    );
    level.run(
        #[inline(always)]
        move || {
            for ((o, &x), &y) in out.iter_mut().zip(x).zip(y) {
                *o = f(x, y);
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_named_detected_and_forced() {
        for l in Level::ALL {
            assert_eq!(Level::from_name(l.name()), Some(l));
        }
        assert_eq!(Level::from_name("avx9"), None);
        let avail = Level::available();
        assert_eq!(avail[0], Level::Baseline);
        assert_eq!(*avail.last().unwrap(), Level::best());
        // a level above another implies it (the x86-64 levels nest)
        for w in Level::ALL.windows(2) {
            assert!(!w[1].is_available() || w[0].is_available());
        }
        for l in Level::ALL {
            // running at any level, available or not, computes the same thing
            assert_eq!(l.run(|| 2.0f64 * 3.0), 6.0);
        }
    }
}
