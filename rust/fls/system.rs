//! Interval type-2 TSK systems: any number of inputs, each with any IT2 sets; rules over them
//! ([`super::rules`]); one or more outputs with order-0 or order-1, crisp or interval
//! consequents; a t-norm; a type reducer ([`super::reducers`]).
//!
//! A rule's firing interval is its clauses' membership intervals combined by the t-norm
//! (`and`) or its dual (`or`), times its weight: with the product t-norm, `[prod l_j,
//! prod u_j]` (eq. 5 of the seed paper). Each output's type-reduced interval is computed from
//! the firing intervals and that output's consequents at the point, and the output is its
//! midpoint (eq. 11). Mamdani systems (set consequents and their centroids) are not here.
//!
//! Evaluation over many points allocates nothing per point: one [`Workspace`] per call holds
//! the memberships, the firing intervals and the sorted rules. For order-0 consequents the
//! rules are sorted by consequent once, when the system is built. Many points go in blocks:
//! each set's memberships, then each rule's firing, over every point of a block at a time
//! (loops that vectorise, at the CPU's widest level, [`crate::simd`]), then each point's type
//! reduction; the operations per point are those of one point alone, so a block gives the
//! same bits as [`Tsk::output_at`] (tested).
use std::str::FromStr;

use super::error::FlsError;
use super::reducers::{reduce_sorted_values, Reducer};
use super::rules::{parse, Connective, Consequent, Names, Rule};
use super::sets::It2Set;
use crate::error::{Expected, ParamError, UnknownName};
use crate::fuzzy::type_reduction::{centre, Firing};

mod lanes;

/// The t-norm of `and` (and, by duality, the s-norm of `or`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TNorm {
    /// `a b`; `or` is the probabilistic sum `a + b - a b`.
    Product,
    /// `min(a, b)`; `or` is `max(a, b)`.
    Min,
}

/// The t-norms' names.
pub const T_NORM_NAMES: &[&str] = &["product", "min"];

impl TNorm {
    /// The name [`FromStr`] reads.
    pub fn name(self) -> &'static str {
        match self {
            TNorm::Product => "product",
            TNorm::Min => "min",
        }
    }
}

impl FromStr for TNorm {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "product" => Ok(TNorm::Product),
            "min" => Ok(TNorm::Min),
            _ => Err(UnknownName::one_of(s, T_NORM_NAMES)),
        }
    }
}

/// An input: its name and its named sets.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The input's name, as the rules spell it.
    pub name: String,
    /// `(name, set)` in order; indices of rules given as rows count from 1 in this order.
    pub sets: Vec<(String, It2Set)>,
}

/// Buffers of one evaluation call, reused from point to point.
#[derive(Debug, Clone)]
pub struct Workspace {
    mu: Vec<(f64, f64)>,
    fire: Vec<(f64, f64)>,
    cons: Vec<(f64, f64)>,
    order: Vec<usize>,
    left: Vec<Firing>,
    right: Vec<Firing>,
    /// The block whose memberships `lower` and `upper` hold (`usize::MAX`: none yet).
    block: usize,
    /// One input's values over a block.
    column: Vec<f64>,
    /// Memberships of a block, slot-major: the block's points for slot 0, then for slot 1, ..
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Firing intervals of a block, rule-major.
    fire_lower: Vec<f64>,
    fire_upper: Vec<f64>,
    /// A block's outputs worked out eight points at a time.
    lanes: lanes::LaneWork,
}

/// The three outputs of many points, each `n * n_outputs`, row-major.
pub struct Outputs<'a> {
    /// Left ends of the type-reduced intervals.
    pub y_l: &'a mut [f64],
    /// Right ends.
    pub y_r: &'a mut [f64],
    /// The outputs, the midpoints.
    pub y: &'a mut [f64],
}

/// Points per poll of the stop flag in [`Tsk::evaluate_into`].
pub const POLL: usize = 4096;

/// Points whose memberships [`Tsk::evaluate_into`] works out together, one set over all of
/// them at a time, so that a set's loop vectorises (a Gaussian's exponential most of all).
const BLOCK: usize = 64;

/// An interval type-2 TSK system.
#[derive(Debug, Clone, PartialEq)]
pub struct Tsk {
    inputs: Vec<Input>,
    outputs: Vec<String>,
    rules: Vec<Rule>,
    t_norm: TNorm,
    reducer: Reducer,
    /// First membership slot of each input.
    offsets: Vec<usize>,
    /// Per output: rule indices sorted by the left and by the right constant (order 0 only).
    sorted: Vec<Option<(Vec<usize>, Vec<usize>)>>,
    /// Per output: every consequent crisp.
    crisp: Vec<bool>,
    /// Every rule's clauses in turn, as (membership slot, negated).
    terms: Vec<(usize, bool)>,
    /// Per rule: the end of its clauses in `terms`.
    term_ends: Vec<usize>,
}

impl Tsk {
    /// A system from rules already built. The inputs need distinct names and at least one set
    /// each, with distinct set names; every clause must name an existing input and set, every
    /// rule carry one consequent per output.
    pub fn new(
        inputs: Vec<Input>,
        outputs: Vec<String>,
        rules: Vec<Rule>,
        t_norm: TNorm,
        reducer: Reducer,
    ) -> Result<Self, FlsError> {
        let custom = |name: String, value: String, what: &'static str| -> FlsError {
            ParamError::formatted(name, value, Expected::Custom(what.into())).into()
        };
        if inputs.is_empty() {
            return Err(custom(
                "inputs".into(),
                "{}".into(),
                "must name at least one input",
            ));
        }
        for (j, input) in inputs.iter().enumerate() {
            if inputs[..j].iter().any(|i| i.name == input.name) {
                return Err(custom(
                    "inputs".into(),
                    format!("{:?}", input.name),
                    "must have distinct names",
                ));
            }
            if input.sets.is_empty() {
                return Err(custom(
                    format!("inputs[{:?}]", input.name),
                    "{}".into(),
                    "must hold at least one set",
                ));
            }
            for (k, (s, _)) in input.sets.iter().enumerate() {
                if input.sets[..k].iter().any(|(t, _)| t == s) {
                    return Err(custom(
                        format!("inputs[{:?}]", input.name),
                        format!("{s:?}"),
                        "must have distinct set names",
                    ));
                }
            }
        }
        if rules.is_empty() {
            return Err(custom(
                "rules".into(),
                "[]".into(),
                "must hold at least one rule",
            ));
        }
        if outputs.is_empty() {
            return Err(custom(
                "rules".into(),
                "no outputs".into(),
                "must assign an output",
            ));
        }
        for (i, r) in rules.iter().enumerate() {
            let ok = !r.clauses.is_empty()
                && r.clauses
                    .iter()
                    .all(|c| c.input < inputs.len() && c.set < inputs[c.input].sets.len())
                && r.consequents.len() == outputs.len()
                && r.consequents.iter().all(|c| {
                    c.constant.0 <= c.constant.1
                        && c.constant.0.is_finite()
                        && c.constant.1.is_finite()
                        && c.linear.iter().all(|&(j, a, b)| {
                            j < inputs.len() && a <= b && a.is_finite() && b.is_finite()
                        })
                })
                && (0.0..=1.0).contains(&r.weight);
            if !ok {
                return Err(custom(
                    format!("rules[{i}]"),
                    format!("{r:?}"),
                    "must name existing inputs and sets, have one finite consequent (left <= \
                     right) per output and a weight in [0, 1]",
                ));
            }
        }
        let mut offsets = Vec::with_capacity(inputs.len());
        let mut total = 0;
        for input in &inputs {
            offsets.push(total);
            total += input.sets.len();
        }
        let n_out = outputs.len();
        let crisp: Vec<bool> = (0..n_out)
            .map(|o| rules.iter().all(|r| r.consequents[o].is_crisp()))
            .collect();
        let sorted: Vec<Option<(Vec<usize>, Vec<usize>)>> = (0..n_out)
            .map(|o| {
                if rules.iter().any(|r| !r.consequents[o].linear.is_empty()) {
                    return None;
                }
                let by = |end: fn(&Consequent) -> f64| {
                    let mut idx: Vec<usize> = (0..rules.len()).collect();
                    // stable: tied rules keep their order
                    idx.sort_by(|&a, &b| {
                        end(&rules[a].consequents[o]).total_cmp(&end(&rules[b].consequents[o]))
                    });
                    idx
                };
                Some((by(|c| c.constant.0), by(|c| c.constant.1)))
            })
            .collect();
        let terms: Vec<(usize, bool)> = rules
            .iter()
            .flat_map(|r| r.clauses.iter())
            .map(|c| (offsets[c.input] + c.set, c.negated))
            .collect();
        let term_ends = rules
            .iter()
            .scan(0, |end, r| {
                *end += r.clauses.len();
                Some(*end)
            })
            .collect();
        Ok(Tsk {
            inputs,
            outputs,
            rules,
            t_norm,
            reducer,
            offsets,
            sorted,
            crisp,
            terms,
            term_ends,
        })
    }

    /// A system from rules in text ([`super::rules`]); the outputs are named by the rules.
    pub fn from_text(
        inputs: Vec<Input>,
        rules: &[&str],
        t_norm: TNorm,
        reducer: Reducer,
    ) -> Result<Self, FlsError> {
        let names: Vec<(String, Vec<String>)> = inputs
            .iter()
            .map(|i| (i.name.clone(), i.sets.iter().map(|s| s.0.clone()).collect()))
            .collect();
        if rules.is_empty() {
            return Err(ParamError::formatted(
                "rules",
                "[]".into(),
                Expected::Custom("must hold at least one rule".into()),
            )
            .into());
        }
        let (rules, outputs) = parse(rules, &Names { inputs: &names })?;
        Tsk::new(inputs, outputs, rules, t_norm, reducer)
    }

    /// The inputs.
    pub fn inputs(&self) -> &[Input] {
        &self.inputs
    }

    /// The output names.
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }

    /// The rules.
    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }

    /// The rules as text that [`Tsk::from_text`] reads back into the same rules, bit for bit
    /// ([`super::rules::render`]).
    pub fn rule_texts(&self) -> Vec<String> {
        let names: Vec<(String, Vec<String>)> = self
            .inputs
            .iter()
            .map(|i| (i.name.clone(), i.sets.iter().map(|s| s.0.clone()).collect()))
            .collect();
        let names = Names { inputs: &names };
        self.rules
            .iter()
            .map(|r| super::rules::render(r, &names, &self.outputs))
            .collect()
    }

    /// The t-norm.
    pub fn t_norm(&self) -> TNorm {
        self.t_norm
    }

    /// The default reducer.
    pub fn reducer(&self) -> Reducer {
        self.reducer
    }

    /// Whether every consequent is a constant.
    pub fn order(&self) -> usize {
        usize::from(self.sorted.iter().any(|s| s.is_none()))
    }

    /// The buffers of one call.
    pub fn workspace(&self) -> Workspace {
        let n = self.rules.len();
        let slots = self.slots();
        Workspace {
            mu: vec![(0.0, 0.0); slots],
            fire: vec![(0.0, 0.0); n],
            cons: vec![(0.0, 0.0); n],
            order: (0..n).collect(),
            left: Vec::with_capacity(n),
            right: Vec::with_capacity(n),
            block: usize::MAX,
            column: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
            fire_lower: Vec::new(),
            fire_upper: Vec::new(),
            lanes: lanes::LaneWork::default(),
        }
    }

    /// The number of sets over all inputs.
    fn slots(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0) + self.inputs.last().map_or(0, |i| i.sets.len())
    }

    /// The firing interval of every rule at the point `x` (one value per input) into
    /// `ws`; NaN in any input gives NaN intervals.
    fn fire(&self, x: &[f64], ws: &mut Workspace) {
        for (j, input) in self.inputs.iter().enumerate() {
            let base = self.offsets[j];
            for (k, (_, set)) in input.sets.iter().enumerate() {
                ws.mu[base + k] = set.eval(x[j]);
            }
        }
        self.combine(ws);
    }

    /// Points per block of [`Tsk::fire_point`]: up to [`BLOCK`], fewer for a large system, so
    /// that a block's memberships and firing stay within about 64 KiB.
    fn block_len(&self) -> usize {
        (4096 / (self.slots() + self.rules.len()).max(1)).clamp(1, BLOCK)
    }

    /// [`Tsk::fire`] at point `p` of `xs` (points of one value per input, row-major), the
    /// same bits: the memberships and firing intervals of the block of points around `p`
    /// ([`Tsk::block_len`]) are worked out at once when `p` is the first of them asked for,
    /// one set or rule over every point of the block at a time, then read from `ws`.
    pub(super) fn fire_point(&self, xs: &[f64], p: usize, ws: &mut Workspace) {
        if xs.len() == self.inputs.len() {
            // one point: no block buffers to allocate
            return self.fire(xs, ws);
        }
        self.fire_block(xs, p, ws);
        self.read_point(xs, p, ws);
    }

    /// The memberships and firing intervals of the block of `xs` (two points or more) that
    /// holds point `p`, unless `ws` has them: true if it did not.
    fn fire_block(&self, xs: &[f64], p: usize, ws: &mut Workspace) -> bool {
        let d = self.inputs.len();
        let n = self.block_len().min(xs.len() / d);
        let b = p / n;
        let fresh = ws.block != b;
        if fresh {
            let start = b * n;
            let len = n.min(xs.len() / d - start);
            self.block_buffers(n, ws);
            let points = &xs[start * d..(start + len) * d];
            crate::simd::selected().run(
                #[inline(always)]
                || {
                    self.block_memberships(points, n, len, ws);
                    self.block_firing(n, len, ws);
                },
            );
            ws.block = b;
        }
        fresh
    }

    /// The firing intervals of point `p` of `xs` into `ws.fire`, from its block's.
    fn read_point(&self, xs: &[f64], p: usize, ws: &mut Workspace) {
        let n = self.block_len().min(xs.len() / self.inputs.len());
        let i = p % n;
        for (r, f) in ws.fire.iter_mut().enumerate() {
            *f = (ws.fire_lower[r * n + i], ws.fire_upper[r * n + i]);
        }
    }

    /// `ws`'s block buffers sized for blocks of `n` points (once a call: then a no-op).
    fn block_buffers(&self, n: usize, ws: &mut Workspace) {
        ws.column.resize(n, 0.0);
        ws.lower.resize(self.slots() * n, 0.0);
        ws.upper.resize(self.slots() * n, 0.0);
        ws.fire_lower.resize(self.rules.len() * n, 0.0);
        ws.fire_upper.resize(self.rules.len() * n, 0.0);
    }

    /// The memberships of `len` points (`points`, row-major) into `ws.lower` and `ws.upper`,
    /// `n` per slot.
    #[inline(always)]
    fn block_memberships(&self, points: &[f64], n: usize, len: usize, ws: &mut Workspace) {
        let d = self.inputs.len();
        for (j, input) in self.inputs.iter().enumerate() {
            for (c, x) in ws.column.iter_mut().zip(points.iter().skip(j).step_by(d)) {
                *c = *x;
            }
            for (k, (_, set)) in input.sets.iter().enumerate() {
                let at = (self.offsets[j] + k) * n;
                set.eval_many(
                    &ws.column[..len],
                    &mut ws.lower[at..at + len],
                    &mut ws.upper[at..at + len],
                );
            }
        }
    }

    /// [`Tsk::combine`] over `len` points: the memberships in `ws.lower` and `ws.upper`, the
    /// firing intervals into `ws.fire_lower` and `ws.fire_upper`, `n` per slot or rule; the
    /// same operations in the same order, so the same bits.
    #[inline(always)]
    fn block_firing(&self, n: usize, len: usize, ws: &mut Workspace) {
        let Workspace {
            lower,
            upper,
            fire_lower,
            fire_upper,
            ..
        } = ws;
        let mut start = 0;
        for (i, (r, &end)) in self.rules.iter().zip(&self.term_ends).enumerate() {
            let terms = &self.terms[start..end];
            start = end;
            let fl = &mut fire_lower[i * n..i * n + len];
            let fu = &mut fire_upper[i * n..i * n + len];
            let slot = |s: usize| (&lower[s * n..s * n + len], &upper[s * n..s * n + len]);
            let (s, negated) = terms[0];
            let (ml, mu) = slot(s);
            for (((l, u), &a), &b) in fl.iter_mut().zip(fu.iter_mut()).zip(ml).zip(mu) {
                (*l, *u) = clause((a, b), negated);
            }
            for &(s, negated) in &terms[1..] {
                let (ml, mu) = slot(s);
                // one loop per connective and t-norm, each with its operation fixed, so that
                // it vectorises
                let mut each = |c: Connective, t: TNorm| {
                    for (((l, u), &a), &b) in fl.iter_mut().zip(fu.iter_mut()).zip(ml).zip(mu) {
                        (*l, *u) = join(c, t, (*l, *u), clause((a, b), negated));
                    }
                };
                match (r.connective, self.t_norm) {
                    (Connective::And, TNorm::Product) => each(Connective::And, TNorm::Product),
                    (Connective::And, TNorm::Min) => each(Connective::And, TNorm::Min),
                    (Connective::Or, TNorm::Product) => each(Connective::Or, TNorm::Product),
                    (Connective::Or, TNorm::Min) => each(Connective::Or, TNorm::Min),
                }
            }
            if r.weight != 1.0 {
                for (l, u) in fl.iter_mut().zip(fu.iter_mut()) {
                    (*l, *u) = (r.weight * *l, r.weight * *u);
                }
            }
        }
    }

    /// The firing intervals from the memberships in `ws.mu`.
    fn combine(&self, ws: &mut Workspace) {
        let mut start = 0;
        for ((r, f), &end) in self
            .rules
            .iter()
            .zip(ws.fire.iter_mut())
            .zip(&self.term_ends)
        {
            let term = |&(slot, negated): &(usize, bool)| clause(ws.mu[slot], negated);
            let terms = &self.terms[start..end];
            start = end;
            let (mut l, mut u) = term(&terms[0]);
            for c in &terms[1..] {
                (l, u) = join(r.connective, self.t_norm, (l, u), term(c));
            }
            if r.weight != 1.0 {
                (l, u) = (r.weight * l, r.weight * u);
            }
            *f = (l, u);
        }
    }

    /// The firing intervals `(lower, upper)` of every rule at `x`, into `out` (one per rule).
    pub fn firing_into(&self, x: &[f64], ws: &mut Workspace, out: &mut [(f64, f64)]) {
        self.fire(x, ws);
        out.copy_from_slice(&ws.fire);
    }

    /// [`Tsk::firing_into`] at point `p` of `xs` ([`Tsk::fire_point`]).
    pub(super) fn firing_at(
        &self,
        xs: &[f64],
        p: usize,
        ws: &mut Workspace,
        out: &mut [(f64, f64)],
    ) {
        self.fire_point(xs, p, ws);
        out.copy_from_slice(&ws.fire);
    }

    /// `(y_l, y_r, y)` of output `o` at the point whose firing intervals are in `ws`.
    fn reduce_output(
        &self,
        o: usize,
        x: &[f64],
        reducer: Reducer,
        ws: &mut Workspace,
    ) -> Result<(f64, f64, f64), FlsError> {
        let Workspace {
            fire,
            cons,
            order,
            left,
            right,
            ..
        } = ws;
        left.clear();
        right.clear();
        let crisp = self.crisp[o];
        let push = |to: &mut Vec<Firing>, i: usize, c: f64| push_fired(to, fire[i], c);
        match &self.sorted[o] {
            Some((by_l, by_r)) => {
                for &i in by_l {
                    push(left, i, self.rules[i].consequents[o].constant.0);
                }
                if !crisp {
                    for &i in by_r {
                        push(right, i, self.rules[i].consequents[o].constant.1);
                    }
                }
            }
            None if self.rules.len() <= FEW_RULES => {
                // the firing rules in rule order, then a stable insertion sort by consequent:
                // the order of the sort below, without the indirection
                if crisp {
                    for (i, r) in self.rules.iter().enumerate() {
                        push(left, i, r.consequents[o].crisp_at(x));
                    }
                } else {
                    for (i, r) in self.rules.iter().enumerate() {
                        let c = r.consequents[o].at(x);
                        cons[i] = c;
                        push(left, i, c.0);
                    }
                }
                sort_few(left);
                if !crisp {
                    for (i, c) in cons.iter().enumerate() {
                        push(right, i, c.1);
                    }
                    sort_few(right);
                }
            }
            None => {
                for (c, r) in cons.iter_mut().zip(&self.rules) {
                    *c = r.consequents[o].at(x);
                }
                // (consequent, index): a total order, so the unstable sort is deterministic
                // and allocates nothing
                order.sort_unstable_by(|&a, &b| cons[a].0.total_cmp(&cons[b].0).then(a.cmp(&b)));
                for &i in order.iter() {
                    push(left, i, cons[i].0);
                }
                if !crisp {
                    order
                        .sort_unstable_by(|&a, &b| cons[a].1.total_cmp(&cons[b].1).then(a.cmp(&b)));
                    for &i in order.iter() {
                        push(right, i, cons[i].1);
                    }
                }
            }
        }
        // an order-1 consequent at an infinite input (or overflowing) is not finite; the
        // constants of order 0 were checked when the system was built
        let sorted = self.sorted[o].is_some();
        if !sorted
            && left
                .iter()
                .chain(right.iter())
                .any(|f| !f.consequent.is_finite())
        {
            return Err(self.not_finite(o, x, fire));
        }
        let (l, r) = reduce_sorted_values(reducer, left, (!crisp).then_some(&mut right[..]))?;
        Ok((l, r, centre(l, r)))
    }

    /// The error naming the first firing rule whose consequent for output `o` is not finite
    /// at `x` (the reducers take finite consequents).
    #[cold]
    fn not_finite(&self, o: usize, x: &[f64], fire: &[(f64, f64)]) -> FlsError {
        let bad = self
            .rules
            .iter()
            .zip(fire)
            .enumerate()
            .find_map(|(i, (r, f))| {
                let (a, b) = r.consequents[o].at(x);
                let value = if a.is_finite() { b } else { a };
                (f.1 > 0.0 && !value.is_finite()).then_some((i, value))
            });
        let (rule, value) = bad.unwrap_or((0, f64::NAN));
        FlsError::ConsequentNotFinite {
            rule,
            value,
            point: 0,
        }
    }

    /// Every output at every point: `xs` holds `n` points of `n_inputs` values, row-major;
    /// `out`'s slices `n * n_outputs`. `stop` is asked every [`POLL`] points
    /// ([`FlsError::Interrupted`]). A point with a NaN input gives NaN outputs; the degenerate
    /// cases of [`super::reducers`] are errors naming the point.
    pub fn evaluate_into(
        &self,
        xs: &[f64],
        reducer: Reducer,
        out: Outputs<'_>,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), FlsError> {
        let mut ws = self.workspace();
        let (d, m) = (self.inputs.len(), self.outputs.len());
        // a block's outputs eight points at a time where they can be (`lanes.rs`)
        let lanes = xs.len() > d && (0..m).any(|o| self.lane_output(o, reducer));
        each_point(xs, d, m, out, POLL, stop, |p, x, o| {
            if !lanes {
                if o == 0 {
                    self.fire_point(xs, p, &mut ws);
                }
            } else {
                if o == 0 && self.fire_block(xs, p, &mut ws) {
                    self.block_reduce(xs, p, reducer, &mut ws);
                }
                if let Some(y) = self.lane_result(p, o, &ws) {
                    return Ok(y);
                }
                self.read_point(xs, p, &mut ws);
            }
            self.reduce_output(o, x, reducer, &mut ws)
        })
    }

    /// Output `o` at the point `x` (one value per input) with the system's own reducer, in
    /// `ws` ([`Tsk::workspace`]): `(y_l, y_r, y)`, allocating nothing. A NaN input gives NaN;
    /// the degenerate cases of [`super::reducers`] are errors (at point 0).
    pub fn output_at(
        &self,
        x: &[f64],
        o: usize,
        ws: &mut Workspace,
    ) -> Result<(f64, f64, f64), FlsError> {
        assert!(
            x.len() == self.inputs.len() && o < self.outputs.len(),
            "output_at: wrong sizes"
        );
        if x.iter().any(|v| v.is_nan()) {
            return Ok((f64::NAN, f64::NAN, f64::NAN));
        }
        self.fire(x, ws);
        self.reduce_output(o, x, self.reducer, ws)
    }

    /// One point, every output: `(y_l, y_r, y)` per output.
    pub fn evaluate(&self, x: &[f64], reducer: Reducer) -> Result<Vec<(f64, f64, f64)>, FlsError> {
        one_point(self.outputs.len(), |out| {
            self.evaluate_into(x, reducer, out, &|| false)
        })
    }
}

/// A clause's membership interval: `not` takes `[l, u]` to `[1 - u, 1 - l]`.
#[inline(always)]
fn clause((l, u): (f64, f64), negated: bool) -> (f64, f64) {
    if negated {
        (1.0 - u, 1.0 - l)
    } else {
        (l, u)
    }
}

/// Two firing intervals joined by `connective` under `t_norm` (eq. 5 for `and` with the
/// product).
#[inline(always)]
fn join(
    connective: Connective,
    t_norm: TNorm,
    (l, u): (f64, f64),
    (l2, u2): (f64, f64),
) -> (f64, f64) {
    match (connective, t_norm) {
        (Connective::And, TNorm::Product) => (l * l2, u * u2),
        (Connective::And, TNorm::Min) => (l.min(l2), u.min(u2)),
        (Connective::Or, TNorm::Product) => (l + l2 - l * l2, u + u2 - u * u2),
        (Connective::Or, TNorm::Min) => (l.max(l2), u.max(u2)),
    }
}

/// Rules up to which an order-1 output sorts its firing rules by insertion ([`sort_few`]).
const FEW_RULES: usize = 32;

/// Sorts `rules` by consequent in [`f64::total_cmp`]'s order, equal ones kept in their order:
/// by (consequent, position), as the index sort of [`Tsk::reduce_output`] orders them.
#[inline]
fn sort_few(rules: &mut [Firing]) {
    for i in 1..rules.len() {
        let r = rules[i];
        let mut j = i;
        while j > 0 && rules[j - 1].consequent.total_cmp(&r.consequent).is_gt() {
            rules[j] = rules[j - 1];
            j -= 1;
        }
        rules[j] = r;
    }
}

/// Adds a rule of firing `(lower, upper)` and consequent `consequent` to `to` if it fires at
/// all: the reducers take the firing rules only.
#[inline]
pub(super) fn push_fired(to: &mut Vec<Firing>, (lower, upper): (f64, f64), consequent: f64) {
    if upper > 0.0 {
        to.push(Firing {
            lower,
            upper,
            consequent,
        });
    }
}

/// The loop over points of the systems' `evaluate_into`: `xs` holds `n` points of `d` values,
/// row-major; `out`'s slices `n * m`. `stop` is asked every `poll` points
/// ([`FlsError::Interrupted`]); a point with a NaN input gives NaN outputs; else
/// `at(p, x, o)` gives output `o` of point `p`, `x`, called for `o = 0, 1, ..` in turn (so a
/// system works out what every output shares, its firing, at `o = 0`). An error names its
/// point.
pub(super) fn each_point(
    xs: &[f64],
    d: usize,
    m: usize,
    out: Outputs<'_>,
    poll: usize,
    stop: &dyn Fn() -> bool,
    mut at: impl FnMut(usize, &[f64], usize) -> Result<(f64, f64, f64), FlsError>,
) -> Result<(), FlsError> {
    let n = xs.len() / d;
    assert!(
        xs.len() == n * d
            && out.y.len() == n * m
            && out.y_l.len() == n * m
            && out.y_r.len() == n * m,
        "evaluate_into: lengths differ"
    );
    for (p, x) in xs.chunks_exact(d).enumerate() {
        if p % poll == poll - 1 && stop() {
            return Err(FlsError::Interrupted);
        }
        let nan = x.iter().any(|v| v.is_nan());
        for o in 0..m {
            let (l, r, y) = if nan {
                (f64::NAN, f64::NAN, f64::NAN)
            } else {
                at(p, x, o).map_err(|e| e.at_point(p))?
            };
            out.y_l[p * m + o] = l;
            out.y_r[p * m + o] = r;
            out.y[p * m + o] = y;
        }
    }
    Ok(())
}

/// The outputs of one point, through a system's `evaluate_into` on `m` outputs.
pub(super) fn one_point(
    m: usize,
    evaluate_into: impl FnOnce(Outputs<'_>) -> Result<(), FlsError>,
) -> Result<Vec<(f64, f64, f64)>, FlsError> {
    let (mut l, mut r, mut y) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    evaluate_into(Outputs {
        y_l: &mut l,
        y_r: &mut r,
        y: &mut y,
    })?;
    Ok((0..m).map(|o| (l[o], r[o], y[o])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fls::sets::{Mf, Shape};
    use crate::fuzzy::{Fou, FuzzySystem};

    /// N, Z, P of the paper's partitions (shoulders outside), lower = alpha * upper.
    fn npz(alpha: f64) -> Vec<(String, It2Set)> {
        let inf = f64::INFINITY;
        [
            ("N", -inf, -1.0, 0.0),
            ("Z", -1.0, 0.0, 1.0),
            ("P", 0.0, 1.0, inf),
        ]
        .into_iter()
        .map(|(n, a, b, c)| {
            let up = Mf::new("upper", Shape::Tri { a, b, c }, 1.0).unwrap();
            (n.to_owned(), It2Set::scaled(up, alpha, (0.0, 0.0)).unwrap())
        })
        .collect()
    }

    /// Table I (rust/fuzzy/rules.rs) as text: consequent clamp(i1 + i2) of N/Z/P = -1/0/1.
    pub(crate) fn table1(a1: f64, a2: f64) -> Tsk {
        let names = ["N", "Z", "P"];
        let mut rules = Vec::new();
        for (i2, s2) in names.iter().enumerate() {
            for (i1, s1) in names.iter().enumerate() {
                let c = (i1 as i32 + i2 as i32 - 2).clamp(-1, 1);
                rules.push(format!("if s1 is {s1} and s2 is {s2} then phi = {c}"));
            }
        }
        let rules: Vec<&str> = rules.iter().map(|s| s.as_str()).collect();
        let inputs = vec![
            Input {
                name: "s1".into(),
                sets: npz(a1),
            },
            Input {
                name: "s2".into(),
                sets: npz(a2),
            },
        ];
        Tsk::from_text(inputs, &rules, TNorm::Product, Reducer::Exact).unwrap()
    }

    #[test]
    fn table1_is_the_fuzzy_core_to_the_bit() {
        for (a1, a2) in [(1.0, 1.0), (0.5, 0.5), (0.2, 0.9), (1e-3, 0.7)] {
            let sys = table1(a1, a2);
            let core = FuzzySystem::table1(Fou::new(a1, a2).unwrap());
            for i in -60..=60 {
                for j in -60..=60 {
                    let (x, y) = (i as f64 / 50.0, j as f64 / 50.0);
                    let got = sys.evaluate(&[x, y], Reducer::Exact).unwrap()[0];
                    let (yl, yr) = core.type_reduce(x, y);
                    assert_eq!(
                        (got.0.to_bits(), got.1.to_bits(), got.2.to_bits()),
                        (yl.to_bits(), yr.to_bits(), core.evaluate(x, y).to_bits()),
                        "({x}, {y}) alphas ({a1}, {a2})"
                    );
                    for red in ["km", "ekm", "iasc", "eiasc"] {
                        let k = sys.evaluate(&[x, y], red.parse().unwrap()).unwrap()[0];
                        let err = (k.0 - yl).abs().max((k.1 - yr).abs());
                        assert!(err <= 1e-14, "{red} ({x}, {y}): {err:e}");
                    }
                }
            }
        }
    }

    #[test]
    fn order1_interval_and_several_outputs() {
        let inf = f64::INFINITY;
        let set = |a, b, c| {
            It2Set::scaled(
                Mf::new("upper", Shape::Tri { a, b, c }, 1.0).unwrap(),
                0.6,
                (0.0, 0.0),
            )
            .unwrap()
        };
        let inputs = vec![Input {
            name: "x".into(),
            sets: vec![
                ("lo".into(), set(-inf, 0.0, 1.0)),
                ("hi".into(), set(0.0, 1.0, inf)),
            ],
        }];
        let sys = Tsk::from_text(
            inputs,
            &[
                "if x is lo then u = 1 - x, v = [-1, 0]",
                "if x is hi then u = 2 x, v = [0, 1]",
            ],
            TNorm::Min,
            Reducer::Km,
        )
        .unwrap();
        assert_eq!(sys.outputs(), ["u", "v"]);
        assert_eq!(sys.order(), 1);
        // at x = 0 only "lo" fires: u = 1 exactly; v = [-1, 0]
        let out = sys.evaluate(&[0.0], Reducer::Km).unwrap();
        assert_eq!(out[0], (1.0, 1.0, 1.0));
        assert_eq!(out[1], (-1.0, 0.0, -0.5));
        // at x = 0.5 both fire [0.3, 0.5]: u's consequents are 0.5 and 1, so
        // y_l = (0.5 * 0.5 + 0.3 * 1) / 0.8 and y_r = (0.3 * 0.5 + 0.5 * 1) / 0.8
        let out = sys.evaluate(&[0.5], Reducer::Exact).unwrap();
        assert!((out[0].0 - 0.6875).abs() < 1e-15 && (out[0].1 - 0.8125).abs() < 1e-15);
        // NaN in, NaN out
        assert!(sys.evaluate(&[f64::NAN], Reducer::Km).unwrap()[0]
            .2
            .is_nan());
    }

    /// One input `x` of one set `z`, the triangle (-1, 0, 1), lower `alpha` x upper.
    fn x_is_z(alpha: f64) -> Vec<Input> {
        let up = Mf::new(
            "upper",
            Shape::Tri {
                a: -1.0,
                b: 0.0,
                c: 1.0,
            },
            1.0,
        )
        .unwrap();
        vec![Input {
            name: "x".into(),
            sets: vec![("z".into(), It2Set::scaled(up, alpha, (0.0, 0.0)).unwrap())],
        }]
    }

    #[test]
    fn no_rule_firing_is_an_error_naming_the_point() {
        let sys = Tsk::from_text(
            x_is_z(1.0),
            &["if x is z then u = 1"],
            TNorm::Product,
            Reducer::Exact,
        )
        .unwrap();
        let (mut a, mut b, mut c) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let e = sys
            .evaluate_into(
                &[0.5, 3.0],
                Reducer::Exact,
                Outputs {
                    y_l: &mut a,
                    y_r: &mut b,
                    y: &mut c,
                },
                &|| false,
            )
            .unwrap_err();
        assert_eq!(e, FlsError::NoRuleFires { point: 1 });
    }

    /// A first-order consequent at an infinite input (`0 x` gives NaN, `x` an infinity) is an
    /// error naming the rule and the point under every reducer, never a panic or a value that
    /// leaves the rule out; a rule that does not fire there does not count.
    #[test]
    fn a_consequent_not_finite_at_a_point_is_an_error_naming_it() {
        let inputs = x_is_z(0.5);
        // the rules, the one at fault and its value at +inf
        let cases: [(&[&str], usize, f64); 4] = [
            (&["if x is not z then u = 0 x"], 0, f64::NAN),
            (
                &["if x is not z then u = 0 x", "if x is not z then u = 1"],
                0,
                f64::NAN,
            ),
            (
                &["if x is not z then u = 1", "if x is not z then u = 0.5 x"],
                1,
                f64::INFINITY,
            ),
            (
                &[
                    "if x is not z then u = 1",
                    "if x is not z then u = [-1, 1] x",
                ],
                1,
                -f64::INFINITY,
            ),
        ];
        let reducers = [
            Reducer::Exact,
            Reducer::Km,
            Reducer::Ekm,
            Reducer::Iasc,
            Reducer::Eiasc,
            Reducer::Wm,
            Reducer::Nt,
            Reducer::Bmm { m: 0.5, n: 0.5 },
        ];
        for (rules, rule, value) in cases {
            for reducer in reducers {
                let sys = Tsk::from_text(inputs.clone(), rules, TNorm::Product, reducer).unwrap();
                let (mut a, mut b, mut c) = ([0.0; 3], [0.0; 3], [0.0; 3]);
                let out = Outputs {
                    y_l: &mut a,
                    y_r: &mut b,
                    y: &mut c,
                };
                let e = sys.evaluate_into(&[2.0, f64::INFINITY, 3.0], reducer, out, &|| false);
                match e {
                    Err(FlsError::ConsequentNotFinite {
                        rule: r,
                        value: v,
                        point: 1,
                    }) => {
                        assert_eq!((r, v.is_nan()), (rule, value.is_nan()), "{rules:?}");
                        assert!(v.is_nan() || v == value, "{rules:?} {v}");
                    }
                    e => panic!("{rules:?} {reducer:?}: {e:?}"),
                }
                let mut ws = sys.workspace();
                assert!(sys.output_at(&[f64::INFINITY], 0, &mut ws).is_err());
            }
        }
        // `z` does not fire at an infinite input: its rule's consequent does not count
        let rules = ["if x is z then u = 0.5 x", "if x is not z then u = 1"];
        for reducer in reducers {
            let sys = Tsk::from_text(inputs.clone(), &rules, TNorm::Product, reducer).unwrap();
            let mut ws = sys.workspace();
            assert_eq!(
                sys.output_at(&[f64::INFINITY], 0, &mut ws),
                Ok((1.0, 1.0, 1.0))
            );
        }
    }

    /// `n` points of `d` values: uniform on [-3, 3], with NaNs, far values (memberships
    /// below `exp(-700)`, on libm's side of `super::super::exp`) and exact set centres.
    fn points(n: usize, d: usize) -> Vec<f64> {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        (0..n * d)
            .map(|i| {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                match i % 97 {
                    13 => f64::NAN,
                    29 => 40.0,
                    41 => -1e300,
                    53 => 0.0,
                    // about -700 in the exponent of sigma 0.3 and of 0.5 at mean 0, each side
                    61 => 0.3 * 1400f64.sqrt(),
                    67 => -0.5 * 1400f64.sqrt(),
                    71 => f64::INFINITY,
                    79 => -7.5,
                    83 => 5.0,
                    89 => f64::NEG_INFINITY,
                    _ => 6.0 * u - 3.0,
                }
            })
            .collect()
    }

    /// `evaluate_into` (memberships and firing worked out a block at a time) against
    /// `output_at` (one point at a time), bit for bit, on every output.
    fn blocks_are_points(sys: &Tsk, n: usize) {
        blocks_are_these_points(sys, points(n, sys.inputs().len()));
    }

    /// [`blocks_are_points`] on the points `xs`.
    fn blocks_are_these_points(sys: &Tsk, mut xs: Vec<f64>) {
        let d = sys.inputs().len();
        let m = sys.outputs().len();
        let n = xs.len() / d;
        // a point where output_at fails (an infinite input in a first-order consequent) fails
        // the many-point call, named; the other points are compared
        let mut ws = sys.workspace();
        let fails =
            |x: &[f64], ws: &mut Workspace| (0..m).find_map(|o| sys.output_at(x, o, ws).err());
        let first = xs
            .chunks_exact(d)
            .enumerate()
            .find_map(|(p, x)| Some(fails(x, &mut ws)?.at_point(p)));
        let (mut a, mut b, mut c) = (vec![0.0; n * m], vec![0.0; n * m], vec![0.0; n * m]);
        let out = Outputs {
            y_l: &mut a,
            y_r: &mut b,
            y: &mut c,
        };
        let got = sys.evaluate_into(&xs, sys.reducer(), out, &|| false);
        assert_eq!(got.err(), first);
        if first.is_some() {
            xs = xs
                .chunks_exact(d)
                .filter(|x| fails(x, &mut ws).is_none())
                .flatten()
                .copied()
                .collect();
            let n = xs.len() / d;
            (a, b, c) = (vec![0.0; n * m], vec![0.0; n * m], vec![0.0; n * m]);
            let out = Outputs {
                y_l: &mut a,
                y_r: &mut b,
                y: &mut c,
            };
            sys.evaluate_into(&xs, sys.reducer(), out, &|| false)
                .unwrap();
        }
        let mut fire = vec![(0.0, 0.0); sys.rules().len()];
        let mut fire_at = fire.clone();
        let mut ws_at = sys.workspace();
        for (p, x) in xs.chunks_exact(d).enumerate() {
            for o in 0..m {
                let (l, r, y) = sys.output_at(x, o, &mut ws).unwrap();
                let got = (a[p * m + o], b[p * m + o], c[p * m + o]);
                assert_eq!(
                    (l.to_bits(), r.to_bits(), y.to_bits()),
                    (got.0.to_bits(), got.1.to_bits(), got.2.to_bits()),
                    "point {p} {x:?} output {o}: {:?} against {:?}",
                    (l, r, y),
                    got
                );
            }
            sys.firing_into(x, &mut ws, &mut fire);
            sys.firing_at(&xs, p, &mut ws_at, &mut fire_at);
            let bits = |f: &[(f64, f64)]| -> Vec<(u64, u64)> {
                f.iter().map(|&(l, u)| (bits(l), bits(u))).collect()
            };
            assert_eq!(bits(&fire), bits(&fire_at), "firing at point {p}");
        }
        levels_agree(sys, &xs);
    }

    /// A float's bits, every NaN as one (Rust leaves NaN payloads unspecified).
    fn bits(v: f64) -> u64 {
        if v.is_nan() {
            f64::NAN.to_bits()
        } else {
            v.to_bits()
        }
    }

    /// The block kernels compiled for every CPU level this machine has give the bits of the
    /// baseline's, block after block.
    fn levels_agree(sys: &Tsk, xs: &[f64]) {
        use crate::simd::Level;
        let d = sys.inputs().len();
        let n = sys.block_len().min(xs.len() / d);
        let lanes = (0..sys.outputs().len()).any(|o| sys.lane_output(o, sys.reducer()));
        let run = |level: Level| {
            let mut ws = sys.workspace();
            sys.block_buffers(n, &mut ws);
            let mut all = Vec::new();
            for (b, points) in xs.chunks(n * d).enumerate() {
                let len = points.len() / d;
                level.run(|| {
                    sys.block_memberships(points, n, len, &mut ws);
                    sys.block_firing(n, len, &mut ws);
                });
                for v in [&ws.lower, &ws.upper, &ws.fire_lower, &ws.fire_upper] {
                    all.extend(v.iter().map(|&x| bits(x)));
                }
                if lanes && xs.len() > d {
                    sys.block_reduce_at(level, xs, b * n, sys.reducer(), &mut ws);
                    for (&(l, r, y), &done) in ws.lanes.out.iter().zip(&ws.lanes.done) {
                        all.extend([bits(l), bits(r), bits(y), done as u64]);
                    }
                }
            }
            all
        };
        let baseline = run(Level::Baseline);
        for level in Level::available() {
            assert!(run(level) == baseline, "level {level:?}");
        }
    }

    /// `d` inputs `x0, x1, ..` of `k` sets `s0, s1, ..` each, set `i` `set(i, c)` centred at
    /// `c`, the centres evenly spaced over [-1, 1].
    fn inputs_of(d: usize, k: usize, set: impl Fn(usize, f64) -> It2Set) -> Vec<Input> {
        (0..d)
            .map(|j| Input {
                name: format!("x{j}"),
                sets: (0..k)
                    .map(|i| {
                        let c = -1.0 + 2.0 * i as f64 / (k - 1) as f64;
                        (format!("s{i}"), set(i, c))
                    })
                    .collect(),
            })
            .collect()
    }

    fn gauss_inputs(d: usize, k: usize) -> Vec<Input> {
        inputs_of(d, k, |i, c| {
            let gauss = |sigma, h| Mf::new("g", Shape::Gauss { mean: c, sigma }, h);
            let set = match i % 4 {
                0 => It2Set::gauss_uncertain_sigma(c, 0.3, 0.5),
                1 => It2Set::gauss_uncertain_mean(c - 0.1, c + 0.1, 0.4),
                // a pair whose lower MF has a height below 1
                3 => It2Set::pair(gauss(0.5, 1.0).unwrap(), gauss(0.35, 0.8).unwrap()),
                _ => It2Set::scaled(
                    Mf::new(
                        "upper",
                        Shape::Tri {
                            a: c - 0.8,
                            b: c,
                            c: c + 0.8,
                        },
                        0.9,
                    )
                    .unwrap(),
                    0.6,
                    (0.0, 0.0),
                ),
            };
            set.unwrap()
        })
    }

    #[test]
    fn a_block_of_points_gives_the_bits_of_one_point_at_a_time() {
        // two inputs, `and`/`or`/`not`, weights, order-1 crisp and interval consequents and
        // order-0 ones; a rule on `not` fires wherever the others do not
        // outputs: u order-1 crisp, v order-1 interval, w order-0 (sorted when built)
        let rules = [
            "if x0 is s0 and x1 is s1 then u = 0.5 + 0.3 x0 - 0.2 x1, v = [-0.2, 0.1], w = 1",
            "if x0 is s1 or x1 is not s2 then u = -0.4 + 0.1 x1, v = 0.3 + [0.1, 0.2] x0, w = -1",
            "if x0 is s2 and x1 is s0 then u = 1, v = -1, w = 0.5 with 0.5",
            "if x0 is not s1 then u = -0.25 x0, v = [0.5, 0.7], w = -1",
            "if x1 is s3 and x0 is s3 then u = 0.25, v = 0.3 x1, w = 0",
        ];
        for t_norm in [TNorm::Product, TNorm::Min] {
            for reducer in [Reducer::Exact, Reducer::Km, Reducer::Eiasc, Reducer::Nt] {
                let sys = Tsk::from_text(gauss_inputs(2, 4), &rules, t_norm, reducer).unwrap();
                for n in [1, 63, 64, 65, 1000] {
                    blocks_are_points(&sys, n);
                }
            }
        }
        // 344 rules over three inputs: blocks shorter than BLOCK; one crisp order-1 output
        let mut many = Vec::new();
        for i in 0..7 {
            for j in 0..7 {
                for k in 0..7 {
                    let c = (i + j + k) as f64 / 9.0 - 1.0;
                    many.push(format!(
                        "if x0 is s{i} and x1 is s{j} and x2 is not s{k} then u = {c} + 0.1 x2"
                    ));
                }
            }
        }
        // and one that fires wherever x0 is far from its sets
        many.push("if x0 is not s3 then u = 0".into());
        let many: Vec<&str> = many.iter().map(|s| s.as_str()).collect();
        let sys =
            Tsk::from_text(gauss_inputs(3, 7), &many, TNorm::Product, Reducer::Exact).unwrap();
        assert!(sys.block_len() < BLOCK);
        blocks_are_points(&sys, 300);
    }

    /// The outputs worked out eight points at a time (`lanes.rs`) keep equal consequents in
    /// rule order and -0 before +0, as the stable sort of one point does, and fall back to one
    /// point at a time where a rule does not fire or the degrees are tiny: the bits of
    /// `output_at` everywhere, most points in lanes.
    #[test]
    fn points_in_lanes_give_the_bits_of_one_point_at_a_time() {
        let gauss = |d: usize, k: usize| {
            inputs_of(d, k, |_, c| {
                It2Set::gauss_uncertain_sigma(c, 0.3, 0.5).unwrap()
            })
        };
        // u: ties, -0 and +0, slopes that cross; v: one value at every rule (every lane's
        // consequents equal); w: sixteen rules of distinct slopes (the most lanes take)
        let rules = [
            "if x0 is s0 and x1 is s0 then u = 0.5, v = 1 + 0 x0",
            "if x0 is s0 and x1 is s1 then u = -0, v = 1 + 0 x1",
            "if x0 is s1 and x1 is s0 then u = 0, v = 1 + 0 x0",
            "if x0 is s1 and x1 is s1 then u = 0.5, v = 1 + 0 x1",
            "if x0 is s2 and x1 is s0 then u = -0, v = 1 + 0 x0",
            "if x0 is s2 and x1 is s1 then u = 0.5 x0, v = 1 + 0 x1",
            "if x0 is s0 and x1 is s2 then u = -0.5 x0 + 0.5, v = 1 + 0 x0",
            "if x0 is s2 and x1 is s2 then u = 0.25 x0 - 0.25 x1, v = 1 + 0 x1",
            // fires far from every set, so that every finite point has a rule that fires
            "if x0 is not s1 then u = 0.1 x1, v = 1 + 0 x0",
        ];
        let sys = Tsk::from_text(gauss(2, 3), &rules, TNorm::Product, Reducer::Exact).unwrap();
        assert!((0..2).all(|o| sys.lane_output(o, Reducer::Exact)));
        for n in [8, 63, 64, 65, 1000] {
            blocks_are_points(&sys, n);
        }
        let mut many = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                let k = 4 * i + j;
                let clause = if k == 15 {
                    "x0 is not s1".to_string()
                } else {
                    format!("x0 is s{i} and x1 is s{j}")
                };
                let slope = (k % 5) as f64 * 0.25 - 0.5;
                let sign = if slope < 0.0 { '-' } else { '+' };
                many.push(format!(
                    "if {clause} then w = {} {sign} {} x0 - 0.5 x1",
                    0.1 * k as f64 - 0.8,
                    slope.abs()
                ));
            }
        }
        let many: Vec<&str> = many.iter().map(|s| s.as_str()).collect();
        let wide = Tsk::from_text(gauss(2, 4), &many, TNorm::Min, Reducer::Exact).unwrap();
        assert!(wide.lane_output(0, Reducer::Exact));
        blocks_are_points(&wide, 1000);
        // NaN at the first points of blocks (no call for them: the block starts at the next)
        let mut xs = points(300, 2);
        let n = sys.block_len();
        for p in [0, n, 2 * n + 1] {
            xs[2 * p] = f64::NAN;
        }
        xs[2 * n + 1] = f64::NAN;
        blocks_are_these_points(&sys, xs);
        // most points are reduced in lanes; the far ones are not
        for s in [&sys, &wide] {
            let xs = points(1024, 2);
            let mut ws = s.workspace();
            let (mut in_lanes, mut fell_back) = (0, 0);
            for p in (0..1024).step_by(s.block_len()) {
                assert!(s.fire_block(&xs, p, &mut ws));
                s.block_reduce(&xs, p, Reducer::Exact, &mut ws);
                in_lanes += ws.lanes.done.iter().filter(|&&d| d).count();
                fell_back += ws.lanes.done.iter().filter(|&&d| !d).count();
            }
            // about a fifth of `points` has a special value in one of its two coordinates
            assert!(
                4 * in_lanes >= 3 * (in_lanes + fell_back) && fell_back > 0,
                "{in_lanes} in lanes, {fell_back} not"
            );
        }
    }
}
