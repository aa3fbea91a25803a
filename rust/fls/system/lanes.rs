//! Eight points of a block at once: the consequents, the sort by consequent and the exact
//! reduction of eq. (12) of a crisp first-order output, one point per lane
//! ([`km_sorted_lanes`]), where one point alone is a chain of dependent compares.
//!
//! Lane `l` gets the bits of [`Tsk::reduce_output`] at its point: its consequents are
//! [`Consequent::crisp_at`](crate::fls::rules::Consequent::crisp_at)'s sums in their order; the
//! sort puts each rule at its rank by [`f64::total_cmp`], equal consequents in rule order, the
//! order of the stable sort of one point; and the reduction is `km_sorted`'s. A point where a rule does
//! not fire, or whose degrees need `km_sorted`'s tracked scale, is left to `reduce_output`.
use super::{Tsk, Workspace};
use crate::fls::reducers::Reducer;
use crate::fuzzy::type_reduction::centre;
use crate::fuzzy::type_reduction::lanes::{km_sorted_lanes, Lane, LANES};

/// Rules up to which an output is reduced in lanes: the ranks take `n (n - 1) / 2` compares,
/// against about `n` for the insertion sort of one point.
const LANE_RULES: usize = 16;

/// `f64::total_cmp`'s order as a signed integer's.
#[inline(always)]
fn key(c: f64) -> i64 {
    let b = c.to_bits() as i64;
    b ^ (((b >> 63) as u64) >> 1) as i64
}

/// The scratch of [`Tsk::block_reduce`], sized once a call.
#[derive(Debug, Clone, Default)]
pub(super) struct LaneWork {
    x: Vec<Lane>,
    sorted: Sorted,
    /// Per output, per point of the block: `(y_l, y_r, y)`, and whether it was reduced here.
    pub(super) out: Vec<(f64, f64, f64)>,
    pub(super) done: Vec<bool>,
    /// Points per block.
    n: usize,
}

impl Tsk {
    /// Whether output `o` is reduced in lanes under `reducer`.
    pub(super) fn lane_output(&self, o: usize, reducer: Reducer) -> bool {
        reducer == Reducer::Exact
            && self.crisp[o]
            && self.sorted[o].is_none()
            && self.rules.len() <= LANE_RULES
    }

    /// Output `o` of point `p` if [`Tsk::block_reduce`] reduced it.
    #[inline]
    pub(super) fn lane_result(
        &self,
        p: usize,
        o: usize,
        ws: &Workspace,
    ) -> Option<(f64, f64, f64)> {
        let w = &ws.lanes;
        let at = o * w.n + p % w.n.max(1);
        (w.n > 0 && w.done.get(at) == Some(&true)).then(|| w.out[at])
    }

    /// The outputs reduced in lanes ([`Tsk::lane_output`]) of the block of `xs` that point `p`
    /// starts ([`Tsk::fire_point`] has just worked out its firing), every group of
    /// [`LANES`] points of it, at the selected CPU level.
    pub(super) fn block_reduce(&self, xs: &[f64], p: usize, reducer: Reducer, ws: &mut Workspace) {
        self.block_reduce_at(crate::simd::selected(), xs, p, reducer, ws);
    }

    /// [`Tsk::block_reduce`] compiled for `level`.
    pub(super) fn block_reduce_at(
        &self,
        level: crate::simd::Level,
        xs: &[f64],
        p: usize,
        reducer: Reducer,
        ws: &mut Workspace,
    ) {
        let (d, m, nr) = (self.inputs.len(), self.outputs.len(), self.rules.len());
        let n = self.block_len().min(xs.len() / d);
        let start = p / n * n;
        let len = n.min(xs.len() / d - start);
        let w = &mut ws.lanes;
        w.n = n;
        w.out.resize(m * n, (0.0, 0.0, 0.0));
        w.done.clear();
        w.done.resize(m * n, false);
        w.x.resize(d, [0.0; LANES]);
        let (fire_lower, fire_upper) = (&ws.fire_lower, &ws.fire_upper);
        level.run(
            #[inline(always)]
            || {
                for g in (0..len / LANES).map(|g| g * LANES) {
                    for (j, col) in w.x.iter_mut().enumerate() {
                        for (l, v) in col.iter_mut().enumerate() {
                            *v = xs[(start + g + l) * d + j];
                        }
                    }
                    for o in (0..m).filter(|&o| self.lane_output(o, reducer)) {
                        let s = &mut w.sorted;
                        self.group(o, &fire_lower[g..], &fire_upper[g..], n, &w.x, s);
                        let (yl, yr, ok) =
                            km_sorted_lanes(&s.lower[..nr], &s.upper[..nr], &s.cons[..nr]);
                        for l in 0..LANES {
                            w.out[o * n + g + l] = (yl[l], yr[l], centre(yl[l], yr[l]));
                            w.done[o * n + g + l] = ok[l];
                        }
                    }
                }
            },
        );
    }

    /// One group's firing intervals (rule `r`'s at `fire[r * n + l]`) and output `o`'s
    /// consequents at `x`, sorted by consequent lane by lane, into the first `n_rules` rows of
    /// `s`.
    #[inline(always)]
    fn group(
        &self,
        o: usize,
        fire_lower: &[f64],
        fire_upper: &[f64],
        n: usize,
        x: &[Lane],
        s: &mut Sorted,
    ) {
        let nr = self.rules.len();
        let (mut cons, mut keys) = ([[0.0; LANES]; LANE_RULES], [[0i64; LANES]; LANE_RULES]);
        for (r, rule) in self.rules.iter().enumerate() {
            let c = &rule.consequents[o];
            let mut y = [c.constant.0; LANES];
            for &(j, a, _) in &c.linear {
                for l in 0..LANES {
                    y[l] += a * x[j][l];
                }
            }
            cons[r] = y;
            keys[r] = y.map(key);
        }
        // each rule's place in the stable order: the rules before it with a consequent no
        // greater, and those after it with a smaller one
        let mut rank = [[0usize; LANES]; LANE_RULES];
        for r in 0..nr {
            for q in r + 1..nr {
                for l in 0..LANES {
                    let first = (keys[q][l] < keys[r][l]) as usize;
                    rank[r][l] += first;
                    rank[q][l] += 1 - first;
                }
            }
        }
        for (r, rank) in rank.iter().enumerate().take(nr) {
            let (lo, up) = (&fire_lower[r * n..], &fire_upper[r * n..]);
            for (l, &k) in rank.iter().enumerate() {
                s.lower[k][l] = lo[l];
                s.upper[k][l] = up[l];
                s.cons[k][l] = cons[r][l];
            }
        }
    }
}

/// A group's rules sorted by consequent, lane by lane.
#[derive(Debug, Clone, Default)]
struct Sorted {
    lower: [Lane; LANE_RULES],
    upper: [Lane; LANE_RULES],
    cons: [Lane; LANE_RULES],
}
