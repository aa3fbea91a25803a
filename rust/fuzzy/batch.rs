//! [`FuzzySystem::type_reduce`] over many points at once, in a form the compiler can vectorise,
//! with the bits of the one-point code.
//!
//! The one-point code branches on the data: the insertion sort of the four active rules, the
//! searches' comparisons, the choice between the common-scale and the tracked search of
//! [`super::type_reduction::km_sorted`]. Here the same operations, in the same order, are
//! written without branches, so that a loop over points runs four (AVX2) or eight (AVX-512)
//! points per instruction:
//!
//! * the segment of each input is a count of the inner cores below it (what `partition_point`
//!   returns on sorted cores), over a table padded to [`MAX_CORES`] with `+inf`;
//! * the order of the four active rules by consequent depends only on the cell `(k1, k2)` of
//!   the grid, so the stable sort of the one-point code is done once per cell, when the system
//!   is built, and each point reads its cell's order and sorted consequents;
//! * every `if` of the scan and the searches becomes a select of values already computed.
//!
//! Where both partitions have at most three cores and no cell needs its rules sorted (Table I
//! and every grid whose consequents do not decrease along either input, nor from the right set
//! of sigma1 to the upper set of sigma2), the per-cell lookups go too: each sorted position holds
//! the same rule in every cell, so the degrees are the four products as they come, and the
//! consequents are two selects of loop-invariant rows by the two segments (`fixed`; 17 % fewer
//! instructions per point, 98 -> 82 at the AVX2 level, for Table I).
//!
//! A point this form does not cover (a NaN input, the tracked search of very thin FOUs or
//! consequents beyond `2^±100`) is flagged and recomputed by the one-point code, so the result
//! is always that code's, bit for bit (the tests check it at every [`crate::simd::Level`]).
use super::sets::Partition;
#[cfg(doc)]
use super::type_reduction::centre;
use super::type_reduction::{COMMON_MAX_C, COMMON_MIN_C, COMMON_MIN_DENOMINATOR, COMMON_MIN_W};
use super::{Fou, RuleBase};

/// The most cores per input this form covers; a larger partition uses the one-point code.
pub const MAX_CORES: usize = 8;
/// Cells of the padded grid: `(MAX_CORES - 1)^2 = 49` rounded up to a power of two, so that an
/// index masked with `CELLS - 1` is provably in bounds (no bounds check to stop vectorising).
const CELLS: usize = 64;
/// Points per block: computed by the vector loop, then the flagged ones by the one-point code.
const BLOCK: usize = 256;
/// Upper degrees are at most 1; a larger maximum would need care the scale below does not take.
const MAX_W: f64 = 1.0;

/// One input's partition, padded.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    first: f64,
    last: f64,
    /// `cores[1..=n-2]`, then `+inf`: the count of those `<= s` is the segment `k` of `s`.
    inner: [f64; MAX_CORES - 2],
    /// Per segment `k`: its ends `cores[k]`, `cores[k + 1]` and the one-point code's `width`,
    /// `cores[k + 1] - cores[k]`, twice (see [`Axis::active`]); padded with the last segment.
    left: [f64; MAX_CORES - 1],
    right: [f64; MAX_CORES - 1],
    width: [f64; MAX_CORES - 1],
    width_again: [f64; MAX_CORES - 1],
}

impl Axis {
    fn new(p: &Partition) -> Option<Axis> {
        let c = p.cores();
        let n = c.len();
        if !(2..=MAX_CORES).contains(&n) {
            return None;
        }
        let mut inner = [f64::INFINITY; MAX_CORES - 2];
        inner[..n - 2].copy_from_slice(&c[1..n - 1]);
        let segment = |k: usize| {
            let k = k.min(n - 2);
            (c[k], c[k + 1], c[k + 1] - c[k])
        };
        Some(Axis {
            first: c[0],
            last: c[n - 1],
            inner,
            left: std::array::from_fn(|k| segment(k).0),
            right: std::array::from_fn(|k| segment(k).1),
            width: std::array::from_fn(|k| segment(k).2),
            width_again: std::array::from_fn(|k| segment(k).2),
        })
    }

    /// [`Partition::active`] with the first `INNER` inner cores (the rest must be `+inf`): the
    /// segment and the two upper memberships, same expressions, so the same bits.
    ///
    /// The segment's ends and width are picked by selects as the count goes. The two
    /// memberships divide by two copies of the width: with one, the compiler would turn each
    /// select of a membership into a select of numerators and a division of its own, twice
    /// the divisions (exact, but the divisions are what this loop waits on).
    #[inline(always)]
    fn active<const INNER: usize>(&self, s: f64) -> (usize, f64, f64) {
        // `s.clamp(first, last)` without its check `first <= last` (true by construction),
        // whose panic would be a second exit of the loop and stop it from vectorising
        let s = if s < self.first { self.first } else { s };
        let s = if s > self.last { self.last } else { s };
        let (mut k, mut a, mut b) = (0usize, self.left[0], self.right[0]);
        let (mut w, mut w_again) = (self.width[0], self.width_again[0]);
        for t in 0..INNER {
            let above = self.inner[t] <= s;
            k += usize::from(above);
            a = if above { self.left[t + 1] } else { a };
            b = if above { self.right[t + 1] } else { b };
            w = if above { self.width[t + 1] } else { w };
            w_again = if above {
                self.width_again[t + 1]
            } else {
                w_again
            };
        }
        (k, (b - s) / w, (s - a) / w_again)
    }
}

/// The tables of a system whose partitions have at most [`MAX_CORES`] cores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Batch {
    axis1: Axis,
    axis2: Axis,
    /// Segments of sigma1 (`n1 - 1`): the cell of `(k1, k2)` is `k2 * segments1 + k1`.
    segments1: usize,
    /// Per cell, for each sorted position `t`, the active rule there (bits `2t..2t+2`: bit 0
    /// set for the right set of sigma1, bit 1 for the upper set of sigma2), in the order of the
    /// one-point code's insertion sort.
    order: [u32; CELLS],
    /// Per cell, the consequents in that order.
    consequents: [[f64; 4]; CELLS],
    alpha1: f64,
    alpha2: f64,
    /// Both partitions have at most three cores (one inner core to look at).
    small: bool,
    /// `small`, and every cell's order is the grid's (`IDENTITY`): the rules need no sorting
    /// per point, and the consequents are picked from `corners` by the two segments.
    fixed: bool,
    /// For `fixed`: the consequents of the cell of segments `(k1, k2)` in `{0, 1}^2`, at
    /// `2 k2 + k1` (a partition of two cores has one segment, repeated).
    corners: [[f64; 4]; 4],
}

/// The order code of a cell whose active rules are sorted as they come (positions 0..4 hold
/// rules 0..4): Table I's in every cell, and any grid's whose consequents do not decrease along
/// sigma1, along sigma2, and from the right set of sigma1 to the upper set of sigma2.
const IDENTITY: u32 = 0b11_10_01_00;

impl Batch {
    /// `None` when a partition has more than [`MAX_CORES`] cores.
    pub fn new(sets1: &Partition, sets2: &Partition, rules: &RuleBase, fou: Fou) -> Option<Self> {
        let (axis1, axis2) = (Axis::new(sets1)?, Axis::new(sets2)?);
        let (segments1, segments2) = (sets1.len() - 1, sets2.len() - 1);
        let mut order = [0u32; CELLS];
        let mut consequents = [[0.0; 4]; CELLS];
        for k2 in 0..segments2 {
            for k1 in 0..segments1 {
                // the active rules in the one-point code's order (sigma2's lower set first,
                // sigma1's left set first), then its insertion sort, stable on ties
                let mut r: [(u32, f64); 4] = std::array::from_fn(|j| {
                    let (i1, i2) = (k1 + (j & 1), k2 + (j >> 1));
                    (j as u32, rules.consequent(i1, i2))
                });
                for i in 1..4 {
                    let mut j = i;
                    while j > 0 && r[j - 1].1 > r[j].1 {
                        r.swap(j - 1, j);
                        j -= 1;
                    }
                }
                let cell = k2 * segments1 + k1;
                order[cell] = r
                    .iter()
                    .enumerate()
                    .fold(0, |code, (t, &(j, _))| code | (j << (2 * t)));
                consequents[cell] = r.map(|(_, c)| c);
            }
        }
        let small = sets1.len() <= 3 && sets2.len() <= 3;
        let cells = segments1 * segments2;
        let corners = std::array::from_fn(|c| {
            let (k1, k2) = ((c & 1).min(segments1 - 1), (c >> 1).min(segments2 - 1));
            consequents[k2 * segments1 + k1]
        });
        Some(Batch {
            axis1,
            axis2,
            segments1,
            order,
            consequents,
            alpha1: fou.alpha1(),
            alpha2: fou.alpha2(),
            small,
            fixed: small && order[..cells].iter().all(|&o| o == IDENTITY),
            corners,
        })
    }

    /// Whether every cell's rules come sorted (the `fixed` form).
    #[cfg(test)]
    pub(super) fn is_fixed(&self) -> bool {
        self.fixed
    }

    /// `(yl, yr)` at one point, and whether they are the one-point code's (false: recompute).
    /// `INNER`: how many inner cores to look at, at least `n - 2` of each partition. `FIXED`:
    /// the system is `fixed` (then `INNER` is 1).
    #[inline(always)]
    fn point<const INNER: usize, const FIXED: bool>(&self, s1: f64, s2: f64) -> ((f64, f64), bool) {
        let (k1, l1, r1) = self.axis1.active::<INNER>(s1);
        let (k2, l2, r2) = self.axis2.active::<INNER>(s2);
        let (a1, a2) = (self.alpha1, self.alpha2);
        // the sorted rules' degrees; `a1 * m1` and `a2 * m2` are the same products whichever
        // rule they end up in, so they are formed once
        let (al1, ar1, al2, ar2) = (a1 * l1, a1 * r1, a2 * l2, a2 * r2);
        let (lower, upper, cons) = if FIXED {
            // rule j at position j (bit 0: right set of sigma1, bit 1: upper set of sigma2):
            // the products of the general case below for j = t, without its selects; and the
            // cell's consequents by two selects of loop-invariant rows, not a lookup per point
            let lower = [al1 * al2, ar1 * al2, al1 * ar2, ar1 * ar2];
            let upper = [l1 * l2, r1 * l2, l1 * r2, r1 * r2];
            let (above1, above2) = (k1 != 0, k2 != 0);
            // a copy, indexed by constants only: its values stay in registers, and the selects
            // are selects of values (of the rows in memory, the compiler would turn them into a
            // load from a selected address, a lookup per point again)
            let c = self.corners;
            let below = pick(above1, c[1], c[0]);
            let top = pick(above1, c[3], c[2]);
            (lower, upper, pick(above2, top, below))
        } else {
            let cell = (k2 * self.segments1 + k1) & (CELLS - 1);
            let (order, cons) = (self.order[cell], self.consequents[cell]);
            let mut lower = [0.0; 4];
            let mut upper = [0.0; 4];
            for t in 0..4 {
                let j = order >> (2 * t);
                let (right1, right2) = (j & 1 != 0, j & 2 != 0);
                let (m1, am1) = if right1 { (r1, ar1) } else { (l1, al1) };
                let (m2, am2) = if right2 { (r2, ar2) } else { (l2, al2) };
                lower[t] = am1 * am2;
                upper[t] = m1 * m2;
            }
            (lower, upper, cons)
        };
        // km_sorted's scan of the firing rules (upper > 0). The rules are sorted by consequent,
        // so the first firing one holds the smallest; a positive lower degree implies a
        // positive upper one (each factor of it is at most the upper degree's), and the
        // maxima start at 0, so those two need no test of firing.
        let (mut w_max, mut l_max) = (0.0f64, 0.0f64);
        let (mut c_min, mut c_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for t in (0..4).rev() {
            c_min = if upper[t] > 0.0 { cons[t] } else { c_min };
        }
        for t in 0..4 {
            let (lo, up, c) = (lower[t], upper[t], cons[t]);
            w_max = if up > w_max { up } else { w_max };
            l_max = if lo > l_max { lo } else { l_max };
            // the first of tied maxima, as the one-point code keeps it (0.0 and -0.0 tie)
            c_max = if up > 0.0 && c > c_max { c } else { c_max };
        }
        let single = c_min == c_max;
        let c_abs = if -c_min > c_max { -c_min } else { c_max };
        // the common scale, 2^-e for w_max in [2^(e-1), 2^e), from the bits of a normal w_max
        let biased = ((w_max.to_bits() >> 52) & 0x7ff).clamp(1, 2044);
        let scale = f64::from_bits((2045 - biased) << 52);
        // the common-scale search where the one-point code takes it with a positive lower
        // degree (l >= t > 0); its other case, every lower degree 0, is left to that code
        let common = (COMMON_MIN_W..=MAX_W).contains(&w_max)
            && (COMMON_MIN_C..=COMMON_MAX_C).contains(&c_abs)
            && l_max * scale >= COMMON_MIN_DENOMINATOR;
        // search() with the common scale. With a positive lower degree every candidate's
        // denominator is positive (the all-lower one is at least l > 0 and the walks only add
        // `upper - lower >= 0`), so each offer is taken unless the best so far is as good.
        let (mut n0, mut d0) = (0.0f64, 0.0f64);
        for t in 0..4 {
            let w = lower[t] * scale;
            n0 += w * cons[t];
            d0 += w;
        }
        let (mut left, mut right) = ((n0, d0), (n0, d0));
        let (mut n, mut d) = (n0, d0);
        for t in 0..4 {
            let w = (upper[t] - lower[t]) * scale;
            n += w * cons[t];
            d += w;
            // the one-point code keeps its best when n * bd >= bn * d
            left = if n * left.1 >= left.0 * d {
                left
            } else {
                (n, d)
            };
        }
        let (mut n, mut d) = (n0, d0);
        for t in (0..4).rev() {
            let w = (upper[t] - lower[t]) * scale;
            n += w * cons[t];
            d += w;
            right = if n * right.1 <= right.0 * d {
                right
            } else {
                (n, d)
            };
        }
        let clamp = |y: f64| {
            if y < c_min {
                c_min
            } else if y > c_max {
                c_max
            } else {
                y
            }
        };
        let (yl, yr) = (clamp(left.0 / left.1), clamp(right.0 / right.1));
        let ok = !s1.is_nan() && !s2.is_nan() && w_max > 0.0 && (single || common);
        let y = if single { (c_min, c_min) } else { (yl, yr) };
        (y, ok)
    }

    /// `out[i] = phi(s1[i], s2[i])`: the vector loop, then the flagged points by `one`.
    #[inline(always)]
    pub fn evaluate(self, s1: &[f64], s2: &[f64], out: &mut [f64], one: impl Fn(f64, f64) -> f64) {
        if self.fixed {
            self.evaluate_with::<1, true>(s1, s2, out, one)
        } else if self.small {
            self.evaluate_with::<1, false>(s1, s2, out, one)
        } else {
            self.evaluate_with::<{ MAX_CORES - 2 }, false>(s1, s2, out, one)
        }
    }

    #[inline(always)]
    fn evaluate_with<const INNER: usize, const FIXED: bool>(
        self,
        s1: &[f64],
        s2: &[f64],
        out: &mut [f64],
        one: impl Fn(f64, f64) -> f64,
    ) {
        let mut block = Block::NEW;
        for ((o, x), y) in out
            .chunks_mut(BLOCK)
            .zip(s1.chunks(BLOCK))
            .zip(s2.chunks(BLOCK))
        {
            block.fill_centre::<INNER, FIXED>(&self, x, y);
            // a copy (vectorised), then the rare flagged points
            o.copy_from_slice(&block.yl[..o.len()]);
            for (((o, &f), &x), &y) in o.iter_mut().zip(&block.ok).zip(x).zip(y) {
                if !f {
                    *o = one(x, y);
                }
            }
        }
    }

    /// `(yl[i], yr[i])` at `(s1[i], s2[i])`, as [`Self::evaluate`].
    #[inline(always)]
    pub fn type_reduce(
        self,
        s1: &[f64],
        s2: &[f64],
        yl: &mut [f64],
        yr: &mut [f64],
        one: impl Fn(f64, f64) -> (f64, f64),
    ) {
        if self.fixed {
            self.type_reduce_with::<1, true>(s1, s2, yl, yr, one)
        } else if self.small {
            self.type_reduce_with::<1, false>(s1, s2, yl, yr, one)
        } else {
            self.type_reduce_with::<{ MAX_CORES - 2 }, false>(s1, s2, yl, yr, one)
        }
    }

    #[inline(always)]
    fn type_reduce_with<const INNER: usize, const FIXED: bool>(
        self,
        s1: &[f64],
        s2: &[f64],
        yl: &mut [f64],
        yr: &mut [f64],
        one: impl Fn(f64, f64) -> (f64, f64),
    ) {
        let mut block = Block::NEW;
        let blocks = yl
            .chunks_mut(BLOCK)
            .zip(yr.chunks_mut(BLOCK))
            .zip(s1.chunks(BLOCK).zip(s2.chunks(BLOCK)));
        for ((l, r), (x, y)) in blocks {
            block.fill::<INNER, FIXED>(&self, x, y);
            let points = l.iter_mut().zip(r.iter_mut());
            let got = block.yl.iter().zip(&block.yr).zip(&block.ok);
            for (((l, r), ((&bl, &br), &f)), (&x, &y)) in points.zip(got).zip(x.iter().zip(y)) {
                (*l, *r) = if f { (bl, br) } else { one(x, y) };
            }
        }
    }
}

/// `if yes { a } else { b }`, element by element.
#[inline(always)]
fn pick(yes: bool, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let one = |a: f64, b: f64| if yes { a } else { b };
    [
        one(a[0], b[0]),
        one(a[1], b[1]),
        one(a[2], b[2]),
        one(a[3], b[3]),
    ]
}

/// The results of one block of points, kept on the stack: the vector loop stores only here,
/// where no input can be, so that nothing it reads has to be checked against its stores.
struct Block {
    yl: [f64; BLOCK],
    yr: [f64; BLOCK],
    ok: [bool; BLOCK],
}

impl Block {
    const NEW: Block = Block {
        yl: [0.0; BLOCK],
        yr: [0.0; BLOCK],
        ok: [false; BLOCK],
    };

    /// [`Batch::point`] at each `(x[i], y[i])` (at most [`BLOCK`] of them).
    #[inline(always)]
    fn fill<const INNER: usize, const FIXED: bool>(&mut self, batch: &Batch, x: &[f64], y: &[f64]) {
        let slots = self.yl.iter_mut().zip(&mut self.yr).zip(&mut self.ok);
        for (((l, r), f), (&x, &y)) in slots.zip(x.iter().zip(y)) {
            ((*l, *r), *f) = batch.point::<INNER, FIXED>(x, y);
        }
    }

    /// The centre `phi` of eq. (11) at each point, into `yl`. [`centre`] is `f64::midpoint`,
    /// which is `(yl + yr) / 2` unless an end exceeds `f64::MAX / 2` in magnitude: those
    /// points are flagged too.
    #[inline(always)]
    fn fill_centre<const INNER: usize, const FIXED: bool>(
        &mut self,
        batch: &Batch,
        x: &[f64],
        y: &[f64],
    ) {
        const HI: f64 = f64::MAX / 2.0;
        let slots = self.yl.iter_mut().zip(&mut self.ok);
        for ((phi, f), (&x, &y)) in slots.zip(x.iter().zip(y)) {
            let ((l, r), good) = batch.point::<INNER, FIXED>(x, y);
            *phi = (l + r) / 2.0;
            *f = good && l.abs() <= HI && r.abs() <= HI;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::FuzzySystem;

    /// The vector form covers the ordinary points itself (the bits are checked against the
    /// one-point code in `dispatch_tests`); what it leaves to that code is the rare case.
    #[test]
    fn the_vector_form_covers_ordinary_points_and_flags_the_rest() {
        let covered = |fou: Fou| {
            let b = Batch::new(
                &Partition::npz(),
                &Partition::npz(),
                &RuleBase::table1(),
                fou,
            )
            .unwrap();
            let sys = FuzzySystem::table1(fou);
            assert!(b.fixed, "Table I needs no sorting in any cell");
            let mut ok = 0;
            for i in 0..=120 {
                for j in 0..=120 {
                    let (x, y) = (i as f64 / 50.0 - 1.2, j as f64 / 50.0 - 1.2);
                    let (got, good) = b.point::<1, true>(x, y);
                    // the general form on the same tables: the same bits, the same flags
                    let ((l, r), g) = b.point::<1, false>(x, y);
                    let bits = |(l, r): (f64, f64)| (l.to_bits(), r.to_bits());
                    assert_eq!((bits(got), good), (bits((l, r)), g), "({x}, {y})");
                    if good {
                        assert_eq!(got, sys.type_reduce(x, y), "({x}, {y})");
                        ok += 1;
                    }
                }
            }
            ok as f64 / (121.0 * 121.0)
        };
        assert_eq!(covered(Fou::new(0.5, 0.5).unwrap()), 1.0);
        assert_eq!(covered(Fou::type1()), 1.0);
        // alpha1 alpha2 = 1e-150: the tracked search wherever the lower degrees decide
        assert!(covered(Fou::new(1e-150, 1.0).unwrap()) < 0.5);
        let b = Batch::new(
            &Partition::npz(),
            &Partition::npz(),
            &RuleBase::table1(),
            Fou::type1(),
        )
        .unwrap();
        assert!(!b.point::<1, true>(f64::NAN, 0.0).1 && !b.point::<1, true>(0.0, f64::NAN).1);
        // a cell whose rules need sorting (the corner rule (N, N) made Z: the lower-left cell
        // holds Z, N, N, Z), and a partition too large for one inner core: the general form
        let mut changed = RuleBase::table1().consequents().to_vec();
        changed[0] = 0.0;
        let rules = RuleBase::new(3, 3, changed).unwrap();
        let npz = Partition::npz();
        assert!(!Batch::new(&npz, &npz, &rules, Fou::type1()).unwrap().fixed);
        let four = Partition::uniform("cores1", 4).unwrap();
        let grid = RuleBase::new(4, 3, (0..12).map(|i| (i % 4 + i / 4) as f64).collect()).unwrap();
        assert!(!Batch::new(&four, &npz, &grid, Fou::type1()).unwrap().fixed);
        let big = Partition::uniform("cores1", MAX_CORES + 1).unwrap();
        let rules = RuleBase::new(MAX_CORES + 1, 3, vec![0.0; 3 * (MAX_CORES + 1)]).unwrap();
        assert!(Batch::new(&big, &Partition::npz(), &rules, Fou::type1()).is_none());
    }
}
