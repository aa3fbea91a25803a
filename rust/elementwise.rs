//! The element-wise engine behind the ufunc-style functions (`fuzzy_map`, `region`, the
//! `FuzzySystem` methods, ...): numpy's broadcasting over the operands, the cut of a call into
//! chunks (between which a long call looks at its cancel flag) and into spans (run on the
//! worker threads of [`pool`]), and the chunk kernels. It knows nothing of Python: the binding
//! hands it the operands (constants, C-order slices, or [`Strided`] views it reads row by row)
//! and the output slices, and keeps the GIL, the dtypes and the allocation of the outputs.
//!
//! * **Sizes first.** [`output_len`] counts an output the way numpy does (the product of its
//!   non-zero axis lengths, so an empty array of absurd shape is refused too) and refuses more
//!   than [`MAX_ELEMENTS`] = `isize::MAX / 8` elements, so that a float64 output fits in the
//!   most bytes Rust and numpy can allocate; the caller checks before it allocates anything.
//! * **Chunks.** A span is computed [`CHUNK`] output elements at a time: small enough to stay
//!   in cache, large enough that a look at the cancel flag between two costs nothing.
//! * **Threads, the serial bits.** A call of at least [`pool::PAR_MIN`] units of work is cut
//!   into contiguous spans of points, each computed by the same serial chunk loop on a thread of
//!   the pool, each writing only its own part of the outputs; every point is computed by the
//!   same code whichever thread runs it, so the result is the serial one bit for bit.
//! * **CPU dispatch.** [`kernel`] runs each chunk at the level of [`crate::simd::selected`]
//!   (AVX-512, AVX2, ... copies of the same loop, the same bits).
use std::ops::Range;
use std::sync::Arc;

use rayon::ThreadPool;

pub mod pool;

/// The largest element count of one output (and of one input gathered into a vector):
/// `isize::MAX / 8`, i.e. 2**60 - 1 on 64-bit, so that a float64 array of it takes at most
/// `isize::MAX` bytes, the most Rust and numpy can allocate.
pub const MAX_ELEMENTS: usize = isize::MAX as usize / 8;

/// Output elements computed between two looks at the cancel flag (and gathered at a time from
/// a strided input).
pub const CHUNK: usize = 1 << 14;

/// Chunks of fewer points run the baseline copy of the kernel without dispatch.
const DISPATCH_MIN: usize = 64;

/// Points per block when a constant input is spread into a block on the stack.
const BLOCK: usize = 128;

/// The number of elements of `shape`, saturating (a zero axis anywhere gives 0).
pub fn count(shape: &[usize]) -> usize {
    if shape.contains(&0) {
        return 0;
    }
    shape.iter().fold(1usize, |p, &d| p.saturating_mul(d))
}

/// numpy's broadcasting rule: the shape `shapes` broadcast to, or `None` if two of them have
/// different lengths, neither 1, on one axis (counted from the last).
pub fn broadcast_shape(shapes: &[&[usize]]) -> Option<Vec<usize>> {
    let nd = shapes.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut out = vec![1usize; nd];
    for s in shapes {
        for (i, &d) in s.iter().rev().enumerate() {
            let o = &mut out[nd - 1 - i];
            if *o == 1 {
                *o = d;
            } else if d != 1 && d != *o {
                return None;
            }
        }
    }
    Some(out)
}

/// An output of more than [`MAX_ELEMENTS`] elements: their count (of the non-zero axes, as
/// numpy counts), `None` when that product overflows `usize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooBig(pub Option<usize>);

/// The element count of an output of `shape`, or [`TooBig`] when the product of its non-zero
/// axis lengths exceeds [`MAX_ELEMENTS`].
pub fn output_len(shape: &[usize]) -> Result<usize, TooBig> {
    let nonzero = shape
        .iter()
        .filter(|&&d| d != 0)
        .try_fold(1usize, |p, &d| p.checked_mul(d));
    match nonzero {
        Some(n) if n <= MAX_ELEMENTS => Ok(if shape.contains(&0) { 0 } else { n }),
        n => Err(TooBig(n)),
    }
}

/// Output elements per chunk, `width` per point: the points of one chunk.
#[inline]
pub fn step(width: usize) -> usize {
    (CHUNK / width.max(1)).max(1)
}

/// One input of an element-wise kernel over a chunk: a constant, or one value per point.
#[derive(Clone, Copy, Debug)]
pub enum Src<'a> {
    /// The same value at every point.
    Scalar(f64),
    /// One value per point, in C order.
    Slice(&'a [f64]),
}

impl<'a> Src<'a> {
    /// The value at point `i`.
    #[inline(always)]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Src::Scalar(c) => *c,
            Src::Slice(s) => s[i],
        }
    }

    /// All `values` of an operand of `n` points laid out in C order as a constant (one value)
    /// or as one value per point; `None` otherwise (the operand must be read through a view).
    /// Same count and broadcastable means the same shape up to leading 1s: the same order.
    #[inline(always)]
    pub fn direct(values: &'a [f64], n: usize) -> Option<Self> {
        match values {
            &[x] => Some(Src::Scalar(x)),
            s if s.len() == n => Some(Src::Slice(s)),
            _ => None,
        }
    }
}

/// `f(start, len, slices)` over the `len` points of a chunk, every input as a slice of the
/// points `start..start + len`: the whole chunk at once when every input is a slice, else in
/// blocks of `BLOCK` (128) points with each constant spread over a block on the stack (so that the
/// kernels have one loop shape, the one the compiler vectorises).
#[inline(always)]
pub fn for_slices<const N: usize>(
    src: [Src<'_>; N],
    len: usize,
    mut f: impl FnMut(usize, usize, [&[f64]; N]),
) {
    let mut slices: [&[f64]; N] = [&[]; N];
    let all = src.iter().zip(slices.iter_mut()).all(|(s, o)| match s {
        Src::Slice(v) if v.len() >= len => {
            *o = &v[..len];
            true
        }
        _ => false,
    });
    if all {
        return f(0, len, slices);
    }
    let blocks: [[f64; BLOCK]; N] = src.map(|s| match s {
        Src::Scalar(c) => [c; BLOCK],
        Src::Slice(_) => [0.0; BLOCK],
    });
    let mut start = 0;
    while start < len {
        let l = BLOCK.min(len - start);
        let mut sl: [&[f64]; N] = [&[]; N];
        for ((o, s), b) in sl.iter_mut().zip(&src).zip(&blocks) {
            *o = match s {
                Src::Slice(v) => v.get(start..start + l).unwrap_or(&b[..l]),
                Src::Scalar(_) => &b[..l],
            };
        }
        f(start, l, sl);
        start += l;
    }
}

/// The output elements of a span of points, one slice per output array (`b` is empty when
/// there is one output). Disjoint spans can be written by different threads.
#[derive(Debug)]
pub struct Outs<'a, T> {
    /// The first output.
    pub a: &'a mut [T],
    /// The second output, empty if there is one.
    pub b: &'a mut [T],
}

impl<'a, T> Outs<'a, T> {
    /// The first `mid` elements of each output and the rest.
    pub fn split_at(self, mid: usize) -> (Outs<'a, T>, Outs<'a, T>) {
        let (a0, a1) = self.a.split_at_mut(mid.min(self.a.len()));
        let (b0, b1) = self.b.split_at_mut(mid.min(self.b.len()));
        (Outs { a: a0, b: b0 }, Outs { a: a1, b: b1 })
    }

    /// Elements `start..start + len` of each output.
    #[inline(always)]
    pub fn sub(&mut self, start: usize, len: usize) -> Outs<'_, T> {
        let a_len = self.a.len();
        let b_len = self.b.len();
        Outs {
            a: &mut self.a[start.min(a_len)..(start + len).min(a_len)],
            b: &mut self.b[start.min(b_len)..(start + len).min(b_len)],
        }
    }
}

/// What an element-wise kernel gives for one point: a value (f64, i8) or two (f64, f64).
pub trait Item: Copy + Send {
    /// The element type of the output arrays.
    type Elem: Copy + Send + Sync + Default;
    /// The number of output arrays.
    const ARRAYS: usize;
    /// The items into the outputs, in order (as many as the shorter of the two).
    fn store(out: Outs<'_, Self::Elem>, items: impl Iterator<Item = Self>);
}

impl Item for f64 {
    type Elem = f64;
    const ARRAYS: usize = 1;

    #[inline(always)]
    fn store(out: Outs<'_, f64>, items: impl Iterator<Item = f64>) {
        for (o, v) in out.a.iter_mut().zip(items) {
            *o = v;
        }
    }
}

impl Item for i8 {
    type Elem = i8;
    const ARRAYS: usize = 1;

    #[inline(always)]
    fn store(out: Outs<'_, i8>, items: impl Iterator<Item = i8>) {
        for (o, v) in out.a.iter_mut().zip(items) {
            *o = v;
        }
    }
}

impl Item for (f64, f64) {
    type Elem = f64;
    const ARRAYS: usize = 2;

    #[inline(always)]
    fn store(out: Outs<'_, f64>, items: impl Iterator<Item = (f64, f64)>) {
        for ((a, b), (x, y)) in out.a.iter_mut().zip(out.b.iter_mut()).zip(items) {
            *a = x;
            *b = y;
        }
    }
}

/// `f` over the `len` points of a chunk, into `out`.
///
/// `f` is copied into the loop (it must be `Copy`: capture values or shared references): a
/// value the loop reads through a reference could, for all the compiler knows, change with each
/// store to the output, and that alone stops it from vectorising the loop.
#[inline(always)]
pub fn fill<const N: usize, I, F>(mut out: Outs<'_, I::Elem>, src: [Src<'_>; N], len: usize, f: F)
where
    I: Item,
    F: Fn([f64; N]) -> I + Copy,
{
    // inlined, so that it is compiled for the dispatch level
    for_slices(
        src,
        len,
        #[inline(always)]
        move |start, l, s| {
            let out = out.sub(start, l);
            // one or two inputs are zipped, which lets the compiler vectorise the kernel
            match N {
                1 => {
                    let x: &[f64] = s.first().copied().unwrap_or_default();
                    I::store(out, x.iter().map(|&x| f([x; N])));
                }
                2 => {
                    let x: &[f64] = s.first().copied().unwrap_or_default();
                    let y: &[f64] = s.get(1).copied().unwrap_or_default();
                    let xy = x.iter().zip(y);
                    I::store(
                        out,
                        xy.map(|(&x, &y)| f(std::array::from_fn(|k| if k == 0 { x } else { y }))),
                    );
                }
                // the slices by value, so the loop keeps them in registers
                _ => I::store(out, (0..l).map(move |i| f(s.map(|v| v[i])))),
            }
        },
    );
}

/// The chunk kernel of `f`: [`fill`] at the CPU dispatch level of [`crate::simd::selected`]
/// (a few points run the baseline copy, not worth the look at the level).
#[inline(always)]
pub fn kernel<const N: usize, I, F>(f: F) -> impl Fn(Outs<'_, I::Elem>, [Src<'_>; N], usize) + Sync
where
    I: Item,
    F: Fn([f64; N]) -> I + Copy + Sync,
{
    #[inline(always)]
    move |out, src, len| {
        if len < DISPATCH_MIN {
            return fill(out, src, len, f);
        }
        crate::simd::dispatch(
            #[inline(always)]
            move || fill(out, src, len, f),
        )
    }
}

/// An operand that is neither a constant nor laid out in C order over the output: read row by
/// row (the last axis of the output) through a view broadcast to the output's shape.
pub trait Strided: Sync {
    /// A reader of the values of the output's points from index `first.start` of its first
    /// axis to (excluding) `first.end`, in C order.
    fn rows(&self, first: Range<usize>) -> Box<dyn Gather + '_>;
}

/// The values of a [`Strided`] operand, a chunk at a time.
pub trait Gather {
    /// Replace the contents of `buf` by the next `len` values (NaN past the end, which a
    /// caller asking for the points it has never sees).
    fn gather(&mut self, buf: &mut Vec<f64>, len: usize);
}

/// A C-order array of `shape` broadcast to the output's shape (numpy's rule; `shape` may be
/// shorter or have 1 where the output has more), as a [`Strided`] operand.
#[derive(Clone, Copy, Debug)]
pub struct Broadcast<'a> {
    values: &'a [f64],
    shape: &'a [usize],
    out: &'a [usize],
}

impl<'a> Broadcast<'a> {
    /// `values` of `shape` (C order) broadcast to `out`; `None` if they do not broadcast or
    /// the count of `values` is not that of `shape`.
    pub fn new(values: &'a [f64], shape: &'a [usize], out: &'a [usize]) -> Option<Self> {
        let fits = broadcast_shape(&[shape, out]).is_some_and(|b| b == out);
        (fits && count(shape) == values.len()).then_some(Broadcast { values, shape, out })
    }

    /// The stride of each output axis in `values` (0 on a broadcast axis).
    fn strides(&self) -> Vec<usize> {
        let pad = self.out.len() - self.shape.len();
        let mut strides = vec![0; self.out.len()];
        let mut s = 1;
        for (ax, &d) in self.shape.iter().enumerate().rev() {
            if d != 1 {
                strides[pad + ax] = s;
            }
            s *= d;
        }
        strides
    }
}

impl Strided for Broadcast<'_> {
    fn rows(&self, first: Range<usize>) -> Box<dyn Gather + '_> {
        let per_first: usize = self.out.iter().skip(1).product();
        Box::new(BroadcastRows {
            values: self.values,
            out: self.out,
            strides: self.strides(),
            pos: first.start * per_first,
            end: first.end * per_first,
        })
    }
}

/// A [`Broadcast`] read in C order from the output point `pos`.
struct BroadcastRows<'a> {
    values: &'a [f64],
    out: &'a [usize],
    strides: Vec<usize>,
    pos: usize,
    end: usize,
}

impl Gather for BroadcastRows<'_> {
    fn gather(&mut self, buf: &mut Vec<f64>, len: usize) {
        buf.clear();
        let row = self.out.last().copied().unwrap_or(1).max(1);
        while buf.len() < len && self.pos < self.end {
            // the offset in `values` of the point `pos`, axis by axis from the last
            let (mut rest, mut offset) = (self.pos, 0);
            for (&d, &s) in self.out.iter().zip(&self.strides).rev() {
                offset += (rest % d.max(1)) * s;
                rest /= d.max(1);
            }
            let k = (len - buf.len()).min(row - self.pos % row);
            match self.strides.last() {
                Some(&s) if s > 0 => buf.extend_from_slice(&self.values[offset..offset + k]),
                _ => buf.resize(buf.len() + k, self.values[offset]),
            }
            self.pos += k;
        }
        buf.resize(len, f64::NAN);
    }
}

/// One operand of a call: a constant or C-order values ([`Src`]), or a view read row by row.
#[derive(Clone, Copy)]
pub enum Operand<'a> {
    /// Read as it is at every chunk.
    Direct(Src<'a>),
    /// Gathered a chunk at a time.
    Strided(&'a dyn Strided),
}

/// Where the values of one operand come from, over a span of points.
enum Feed<'a> {
    Direct(Src<'a>),
    Strided(Box<dyn Gather + 'a>, Vec<f64>),
}

impl Feed<'_> {
    /// The values of points `start..start + len` of the span, which must follow the previous
    /// chunk's.
    #[inline]
    fn chunk(&mut self, start: usize, len: usize) -> Src<'_> {
        match self {
            Feed::Direct(Src::Scalar(v)) => Src::Scalar(*v),
            Feed::Direct(Src::Slice(s)) => Src::Slice(&s[start..start + len]),
            Feed::Strided(rows, buf) => {
                rows.gather(buf, len);
                Src::Slice(buf)
            }
        }
    }
}

/// How a call is split: the number of spans and the pool they run on (`None`: serially).
#[derive(Clone)]
pub struct Split {
    spans: usize,
    pool: Option<Arc<ThreadPool>>,
}

impl Split {
    /// One span, on the calling thread.
    pub const SERIAL: Split = Split {
        spans: 1,
        pool: None,
    };

    /// `spans` spans on `pool` (one span, or none at all, is the serial run).
    pub fn on(pool: Arc<ThreadPool>, spans: usize) -> Self {
        match spans {
            0 | 1 => Split::SERIAL,
            _ => Split {
                spans,
                pool: Some(pool),
            },
        }
    }

    /// The number of spans.
    pub fn spans(&self) -> usize {
        self.spans
    }
}

/// The operands of an element-wise call over `n` points of `shape`, and the unit it can be cut
/// at: one point when no operand needs a view, else one index of the first axis (a view is
/// cut along it).
pub struct Plan<'a, const N: usize> {
    operands: [Operand<'a>; N],
    n: usize,
    unit: usize,
}

impl<'a, const N: usize> Plan<'a, N> {
    /// The plan of `operands` over the `n` points of `shape` (their broadcast).
    pub fn new(operands: [Operand<'a>; N], shape: &[usize], n: usize) -> Self {
        let strided = operands.iter().any(|o| matches!(o, Operand::Strided(_)));
        let unit = match shape.first() {
            Some(&d0) if strided && d0 > 0 => n / d0,
            _ => 1,
        };
        Plan {
            operands,
            n,
            unit: unit.max(1),
        }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The number of units the points can be cut into.
    pub fn units(&self) -> usize {
        self.n / self.unit
    }

    /// The split of this call, `width` output elements and `cost` units of work per point
    /// (see [`pool::PAR_MIN`]), over the threads set ([`pool::num_threads`]).
    pub fn split(&self, width: usize, cost: usize) -> Split {
        let work = self.n.saturating_mul(cost);
        let spans = pool::spans(work, self.n, self.units(), pool::num_threads(), step(width));
        match spans {
            1 => Split::SERIAL,
            _ => pool::pool().map_or(Split::SERIAL, |p| Split::on(p, spans)),
        }
    }

    /// `kernel(out, chunk, len)` over every point, a chunk of at most [`CHUNK`] / `width`
    /// points at a time, in C order, the spans of `split` on its pool; `width` is the output
    /// elements per point. The chunk gives each operand as a constant or as a slice of `len`
    /// values and the outputs as the `len * width` elements of those points. False if `stop`
    /// said so between two chunks (the outputs are then partly written).
    pub fn run<T, K, S>(
        &self,
        out: Outs<'_, T>,
        width: usize,
        split: &Split,
        stop: &S,
        kernel: &K,
    ) -> bool
    where
        T: Send,
        K: Fn(Outs<'_, T>, [Src<'_>; N], usize) + Sync,
        S: Fn() -> bool + Sync,
    {
        let (n, step) = (self.n, step(width));
        let Some(pool) = &split.pool else {
            return self.run_span(0..n, out, width, step, stop, kernel);
        };
        // span boundaries at whole units, as even as they can be
        let (units, spans) = (self.units(), split.spans);
        let mut parts = Vec::with_capacity(spans);
        let mut rest = out;
        let mut start = 0;
        for k in 1..=spans {
            let end = if k == spans {
                n
            } else {
                (units * k / spans) * self.unit
            };
            let (part, tail) = rest.split_at((end - start) * width);
            parts.push((start..end, part));
            rest = tail;
            start = end;
        }
        pool.install(|| {
            use rayon::prelude::*;
            parts
                .into_par_iter()
                .map(|(span, part)| self.run_span(span, part, width, step, stop, kernel))
                .reduce(|| true, |a, b| a && b)
        })
    }

    /// `kernel` over the points `span` (whole units, or ending at `n`), `step` points at a
    /// time, writing `width` elements per point into `out` (the span's part of the outputs).
    fn run_span<T, K, S>(
        &self,
        span: Range<usize>,
        mut out: Outs<'_, T>,
        width: usize,
        step: usize,
        stop: &S,
        kernel: &K,
    ) -> bool
    where
        K: Fn(Outs<'_, T>, [Src<'_>; N], usize) + Sync,
        S: Fn() -> bool + Sync,
    {
        let unit = self.unit;
        let (start, len) = (span.start, span.end - span.start);
        let mut feeds: [Feed<'_>; N] = self.operands.map(|o| match o {
            Operand::Direct(Src::Slice(s)) => Feed::Direct(Src::Slice(&s[span.clone()])),
            Operand::Direct(s) => Feed::Direct(s),
            Operand::Strided(v) => Feed::Strided(
                v.rows(start / unit..span.end.div_ceil(unit)),
                Vec::with_capacity(len.min(step)),
            ),
        });
        let mut pos = 0;
        while pos < len {
            if stop() {
                return false;
            }
            let l = step.min(len - pos);
            let (chunk, rest) = out.split_at(l * width);
            out = rest;
            let src = feeds.each_mut().map(|f| f.chunk(pos, l));
            kernel(chunk, src, l);
            pos += l;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f` element-wise over `inputs` (values and shape each), with `split`, `width` 1.
    fn map<const N: usize>(
        inputs: [(&[f64], &[usize]); N],
        split: &Split,
        f: impl Fn([f64; N]) -> f64 + Copy + Sync,
    ) -> (Vec<usize>, Vec<f64>) {
        let shapes = inputs.map(|(_, s)| s);
        let shape = broadcast_shape(&shapes).expect("broadcast");
        let n = output_len(&shape).expect("size");
        let views = inputs.map(|(v, s)| Broadcast::new(v, s, &shape).expect("view"));
        let operands: [Operand<'_>; N] = std::array::from_fn(|i| {
            match Src::direct(inputs[i].0, n).filter(|_| inputs[i].1 == shape.as_slice()) {
                Some(s) => Operand::Direct(s),
                None if inputs[i].0.len() == 1 => Operand::Direct(Src::Scalar(inputs[i].0[0])),
                None => Operand::Strided(&views[i]),
            }
        });
        let plan = Plan::new(operands, &shape, n);
        let mut out = vec![f64::NAN; n];
        let outs = Outs {
            a: &mut out,
            b: &mut [],
        };
        assert!(plan.run(outs, 1, split, &|| false, &kernel(f)));
        (shape, out)
    }

    /// The same broadcast, index by index.
    fn naive<const N: usize>(
        inputs: [(&[f64], &[usize]); N],
        shape: &[usize],
        f: impl Fn([f64; N]) -> f64,
    ) -> Vec<f64> {
        let n = count(shape);
        (0..n)
            .map(|p| {
                f(inputs.map(|(v, s)| {
                    let (mut rest, mut offset, mut stride) = (p, 0, 1);
                    for ax in (0..shape.len()).rev() {
                        let i = rest % shape[ax];
                        rest /= shape[ax];
                        let k = ax as isize - (shape.len() - s.len()) as isize;
                        if k >= 0 {
                            let d = s[k as usize];
                            offset += (i % d) * stride;
                            stride *= d;
                        }
                    }
                    v[offset]
                }))
            })
            .collect()
    }

    #[test]
    fn shapes_broadcast_as_numpy_says() {
        assert_eq!(broadcast_shape(&[&[3, 1], &[4]]), Some(vec![3, 4]));
        assert_eq!(broadcast_shape(&[&[], &[2, 0]]), Some(vec![2, 0]));
        assert_eq!(broadcast_shape(&[&[5, 1, 2], &[7, 1]]), Some(vec![5, 7, 2]));
        assert_eq!(broadcast_shape(&[&[3], &[4]]), None);
        assert_eq!(broadcast_shape(&[]), Some(vec![]));
    }

    #[test]
    fn sizes_are_counted_before_anything_is_allocated() {
        assert_eq!(output_len(&[3, 4]), Ok(12));
        assert_eq!(output_len(&[]), Ok(1));
        assert_eq!(output_len(&[0, 5]), Ok(0));
        assert_eq!(output_len(&[MAX_ELEMENTS]), Ok(MAX_ELEMENTS));
        assert_eq!(
            output_len(&[MAX_ELEMENTS + 1]),
            Err(TooBig(Some(MAX_ELEMENTS + 1)))
        );
        // an empty array of absurd shape is refused too, as numpy does
        assert_eq!(output_len(&[0, 1 << 61, 2]), Err(TooBig(Some(1 << 62))));
        assert_eq!(output_len(&[1 << 40, 1 << 40, 1 << 40]), Err(TooBig(None)));
        assert_eq!(count(&[1 << 40, 1 << 40, 0]), 0);
        assert_eq!(count(&[1 << 40, 1 << 40]), usize::MAX);
    }

    #[test]
    fn a_broadcast_reads_as_the_naive_index_arithmetic() {
        let a: Vec<f64> = (0..6).map(f64::from).collect();
        let b: Vec<f64> = (0..4).map(|i| 10.0 * f64::from(i)).collect();
        let c = [0.5];
        let cases: [[(&[f64], &[usize]); 3]; 4] = [
            [(&a, &[2, 3]), (&b[..3], &[3]), (&c, &[])],
            [(&a, &[2, 1, 3]), (&b, &[4, 1]), (&c, &[1])],
            [(&a[..2], &[2, 1]), (&b[..3], &[1, 3]), (&c, &[1, 1])],
            [(&a, &[6]), (&a, &[6]), (&c, &[])],
        ];
        for inputs in cases {
            let f = |[x, y, z]: [f64; 3]| x + y * z;
            let (shape, got) = map(inputs, &Split::SERIAL, f);
            assert_eq!(got, naive(inputs, &shape, f), "{shape:?}");
        }
    }

    #[test]
    fn chunks_and_blocks_cover_every_point_once() {
        // more points than a chunk, and a constant spread over blocks
        let n = 3 * CHUNK + 17;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let (_, got) = map([(&x, &[n]), (&[2.0], &[])], &Split::SERIAL, |[x, y]| x * y);
        assert!(got.iter().enumerate().all(|(i, &v)| v == 2.0 * i as f64));
        // a strided operand whose rows are not a multiple of a chunk
        let rows = 5;
        let cols = CHUNK / 3 + 1;
        let col: Vec<f64> = (0..cols).map(|i| i as f64).collect();
        let row: Vec<f64> = (0..rows).map(|i| 1e6 * i as f64).collect();
        let (shape, got) = map(
            [(&row, &[rows, 1]), (&col, &[cols])],
            &Split::SERIAL,
            |[r, c]| r + c,
        );
        assert_eq!(
            got,
            naive([(&row, &[rows, 1]), (&col, &[cols])], &shape, |[r, c]| r
                + c)
        );
    }

    #[test]
    fn parallel_bits_are_the_serial_bits() {
        let pool = Arc::new(pool::build(3).expect("threads"));
        let n = 4 * CHUNK + 5;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let col: Vec<f64> = (0..641).map(|i| i as f64 / 641.0).collect();
        let row: Vec<f64> = (0..97).map(|i| (i as f64).cos()).collect();
        let f = |[a, b]: [f64; 2]| (a * b).mul_add(a, b.exp()) / (1.0 + a * a);
        for spans in [1, 2, 3, 7, 12, 97, 1000] {
            let split = Split::on(Arc::clone(&pool), spans);
            let direct = [(&x[..], &[n][..]), (&x[..], &[n][..])];
            let strided = [(&row[..], &[97, 1][..]), (&col[..], &[641][..])];
            for inputs in [direct, strided] {
                let serial = map(inputs, &Split::SERIAL, f).1;
                let parallel = map(inputs, &split, f).1;
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&serial), bits(&parallel), "{spans} spans");
            }
        }
    }

    #[test]
    fn a_stop_between_chunks_ends_the_run() {
        let n = 2 * CHUNK;
        let x = vec![1.0; n];
        let shape = [n];
        let plan = Plan::new([Operand::Direct(Src::Slice(&x))], &shape, n);
        let mut out = vec![0.0; n];
        let outs = Outs {
            a: &mut out,
            b: &mut [],
        };
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let stop = || calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= 1;
        assert!(!plan.run(outs, 1, &Split::SERIAL, &stop, &kernel(|[x]: [f64; 1]| x)));
        // the first chunk was written, the second not
        assert!(out[..CHUNK].iter().all(|&v| v == 1.0) && out[CHUNK..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn two_outputs_and_a_width_split_together() {
        let n = 3 * CHUNK;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let shape = [n];
        let plan = Plan::new([Operand::Direct(Src::Slice(&x))], &shape, n);
        let width = 4;
        let run = |split: &Split| {
            let (mut a, mut b) = (vec![0.0; n * width], vec![0.0; n * width]);
            let outs = Outs {
                a: &mut a,
                b: &mut b,
            };
            let k = |out: Outs<'_, f64>, [x]: [Src<'_>; 1], len: usize| {
                for i in 0..len {
                    for j in 0..width {
                        out.a[i * width + j] = x.at(i) + j as f64;
                        out.b[i * width + j] = x.at(i) - j as f64;
                    }
                }
            };
            assert!(plan.run(outs, width, split, &|| false, &k));
            (a, b)
        };
        let pool = Arc::new(pool::build(2).expect("threads"));
        assert_eq!(run(&Split::SERIAL), run(&Split::on(pool, 5)));
        let (a, b) = run(&Split::SERIAL);
        assert_eq!((a[4 * 7 + 3], b[4 * 7 + 3]), (10.0, 4.0));
    }
}
