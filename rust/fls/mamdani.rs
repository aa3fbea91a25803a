//! Interval type-2 Mamdani systems: rules whose consequents are IT2 sets of the outputs
//! (`then u is HIGH`), over the same inputs, sets, rule conditions and t-norms as
//! [`super::system::Tsk`].
//!
//! Each output has a domain `[lo, hi]` and is discretised at `points` equally spaced values
//! `y_k` (both ends included). Three ways from the firing intervals `[f_l, f_u]` of the rules
//! to the output's type-reduced interval, each reduced by the system's [`Reducer`]:
//!
//! * [`Method::Centroid`]: the centroid of the aggregated output set. Rule `r` with consequent
//!   set `B` implies `[t(f_l, lower_B(y)), t(f_u, upper_B(y))]` (the t-norm `t` of the
//!   system) and the rules aggregate by the maximum; the centroid of that IT2 set sampled at
//!   the `y_k` is the type reduction of the points `y_k` with firing `[lower(y_k),
//!   upper(y_k)]` (Karnik-Mendel's centroid; with [`Reducer::Exact`] exact for the sampled
//!   set).
//! * [`Method::CentreOfSets`]: each consequent set replaced by its centroid interval `[c_l,
//!   c_r]` (computed once, on the same samples) and the rules reduced as a TSK system with
//!   those interval consequents.
//! * [`Method::Height`]: each consequent set replaced by the point where its upper MF is
//!   largest on the samples (the middle of the first run of maxima: a plateau's centre, not its
//!   edge) and reduced as a TSK system with those crisp consequents.
//!
//! The output is the midpoint of the interval (eq. 11 of the seed paper). No rule firing at a
//! point (for the centroid: an aggregated upper MF that is 0 at every sample) is
//! [`FlsError::NoRuleFires`], as for TSK systems.
use std::str::FromStr;

use super::error::FlsError;
use super::reducers::{reduce_sorted, reduce_sorted_values, Reducer};
use super::rules::{parse_set_rules, render_set_rule, Consequent, Names, Rule, SetRule};
use super::sets::It2Set;
use super::system::{
    each_point, one_point, push_fired, Input, Outputs, TNorm, Tsk, Workspace as TskWorkspace, POLL,
};
use crate::error::{Expected, ParamError, UnknownName};
use crate::fuzzy::type_reduction::{centre, Firing};

/// How a Mamdani system's rules make each output's type-reduced interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The centroid of the aggregated output set, on the samples.
    Centroid,
    /// Centre of sets: each consequent's centroid interval.
    CentreOfSets,
    /// Height: each consequent's point of largest upper membership.
    Height,
}

/// The methods' names.
pub const METHOD_NAMES: &[&str] = &["centroid", "cos", "height"];

impl FromStr for Method {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "centroid" => Ok(Method::Centroid),
            "cos" => Ok(Method::CentreOfSets),
            "height" => Ok(Method::Height),
            _ => Err(UnknownName::one_of(s, METHOD_NAMES)),
        }
    }
}

impl Method {
    /// The name [`FromStr`] reads.
    pub fn name(self) -> &'static str {
        METHOD_NAMES[self as usize]
    }
}

/// Default number of samples of an output's domain.
pub const DEFAULT_POINTS: usize = 1001;
/// Most samples of an output's domain.
pub const MAX_POINTS: usize = 1_000_000;
/// Most samples of all the output sets together (`points` times the number of output sets):
/// 16 bytes each, 256 MiB in all.
pub const MAX_SAMPLES: usize = 1 << 24;

/// An output of a Mamdani system: its name, its domain and its named IT2 sets.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The output's name, as the rules spell it.
    pub name: String,
    /// `[lo, hi]`, finite, `lo < hi`: where the output is sampled.
    pub domain: (f64, f64),
    /// `(name, set)` in order.
    pub sets: Vec<(String, It2Set)>,
}

/// What an output's sets are on its samples, computed once.
#[derive(Debug, Clone, PartialEq)]
struct Sampled {
    /// The samples `y_k`, increasing.
    y: Vec<f64>,
    /// `(lower, upper)` of set `s` at sample `k`: `mf[s * points + k]`.
    mf: Vec<(f64, f64)>,
    /// Each set's centroid interval.
    centroid: Vec<(f64, f64)>,
    /// Each set's height point.
    height: Vec<f64>,
    /// `(rule, c_l, c_r)` of the rules with a consequent for this output, by `c_l` and by
    /// `c_r` (stable: ties keep the rules' order), for the method's consequents: sorted once.
    by_left: Vec<(usize, f64, f64)>,
    by_right: Vec<(usize, f64, f64)>,
}

/// An interval type-2 Mamdani system.
#[derive(Debug, Clone, PartialEq)]
pub struct Mamdani {
    /// The antecedents, as a TSK system with zero consequents: its firing intervals are the
    /// rules'.
    antecedents: Tsk,
    outputs: Vec<Output>,
    rules: Vec<SetRule>,
    method: Method,
    points: usize,
    sampled: Vec<Sampled>,
}

/// Buffers of one evaluation call, reused from point to point.
#[derive(Debug, Clone)]
pub struct Workspace {
    tsk: TskWorkspace,
    fire: Vec<(f64, f64)>,
    agg: Vec<(f64, f64)>,
    left: Vec<Firing>,
    right: Vec<Firing>,
}

fn custom(name: String, value: String, what: &str) -> FlsError {
    ParamError::formatted(name, value, Expected::Custom(what.to_owned().into())).into()
}

/// Each variable's name and its sets' names, as the rule grammar reads them.
fn names_of<'a>(
    vars: impl Iterator<Item = (&'a String, &'a Vec<(String, It2Set)>)>,
) -> Vec<(String, Vec<String>)> {
    vars.map(|(n, sets)| (n.clone(), sets.iter().map(|s| s.0.clone()).collect()))
        .collect()
}

/// The checks of `points`, the outputs and the rule count that come before the rules are read.
fn check_outputs(
    inputs: &[Input],
    outputs: &[Output],
    points: usize,
    n_rules: usize,
) -> Result<(), FlsError> {
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(ParamError::formatted(
            "points",
            points.to_string(),
            Expected::IntegerIn(2, MAX_POINTS as u64),
        )
        .into());
    }
    if outputs.is_empty() {
        return Err(custom(
            "outputs".into(),
            "{}".into(),
            "must name at least one output",
        ));
    }
    let n_sets: usize = outputs.iter().map(|o| o.sets.len()).sum();
    if points.saturating_mul(n_sets) > MAX_SAMPLES {
        return Err(custom(
            "points".into(),
            points.to_string(),
            &format!(
                "times the {n_sets} output sets must be at most {MAX_SAMPLES} samples (the \
                 sets are sampled once, 16 bytes a sample)"
            ),
        ));
    }
    for (j, o) in outputs.iter().enumerate() {
        let here = format!("outputs[{:?}]", o.name);
        if outputs[..j].iter().any(|p| p.name == o.name) || inputs.iter().any(|i| i.name == o.name)
        {
            return Err(custom(
                "outputs".into(),
                format!("{:?}", o.name),
                "must have distinct names, none an input's",
            ));
        }
        let (lo, hi) = o.domain;
        // the width too: the samples are `lo + k (hi - lo) / (points - 1)`
        if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
            return Err(custom(
                format!("domains[{:?}]", o.name),
                format!("({lo}, {hi})"),
                "must be finite with lo < hi and a finite width hi - lo",
            ));
        }
        if o.sets.is_empty() {
            return Err(custom(here, "{}".into(), "must hold at least one set"));
        }
        for (k, (s, _)) in o.sets.iter().enumerate() {
            if o.sets[..k].iter().any(|(t, _)| t == s) {
                return Err(custom(
                    here,
                    format!("{s:?}"),
                    "must have distinct set names",
                ));
            }
        }
    }
    if n_rules == 0 {
        return Err(custom(
            "rules".into(),
            "[]".into(),
            "must hold at least one rule",
        ));
    }
    Ok(())
}

impl Mamdani {
    /// A system from rules in text (`if e is N then u is NEG`, [`super::rules`]), checked as
    /// by [`Mamdani::new`].
    pub fn from_text(
        inputs: Vec<Input>,
        outputs: Vec<Output>,
        rules: &[&str],
        t_norm: TNorm,
        reducer: Reducer,
        method: Method,
        points: usize,
    ) -> Result<Self, FlsError> {
        check_outputs(&inputs, &outputs, points, rules.len())?;
        let set_rules = parse_set_rules(
            rules,
            &Names {
                inputs: &names_of(inputs.iter().map(|i| (&i.name, &i.sets))),
            },
            &Names {
                inputs: &names_of(outputs.iter().map(|o| (&o.name, &o.sets))),
            },
        )?;
        Self::build(inputs, outputs, set_rules, t_norm, reducer, method, points)
    }

    /// A system from rules already built (a file's index rows). The inputs are checked as for
    /// [`Tsk::new`]; each output needs a distinct name (not an input's), a finite domain with
    /// `lo < hi` and at least one set, distinct set names, and every set an upper MF above 0
    /// somewhere on its domain's samples; `points` in `2..=`[`MAX_POINTS`]; every rule at
    /// least one consequent, at most one per output, each naming an existing output and set,
    /// and every output the consequent of some rule.
    pub fn new(
        inputs: Vec<Input>,
        outputs: Vec<Output>,
        rules: Vec<SetRule>,
        t_norm: TNorm,
        reducer: Reducer,
        method: Method,
        points: usize,
    ) -> Result<Self, FlsError> {
        check_outputs(&inputs, &outputs, points, rules.len())?;
        for (i, r) in rules.iter().enumerate() {
            let bad = |what: &str| custom(format!("rules[{i}]"), format!("{r:?}"), what);
            if r.consequents.is_empty() {
                return Err(bad("must have at least one consequent"));
            }
            for (k, &(o, s)) in r.consequents.iter().enumerate() {
                if outputs.get(o).is_none_or(|out| s >= out.sets.len()) {
                    return Err(bad("must name existing outputs and sets"));
                }
                if r.consequents[..k].iter().any(|c| c.0 == o) {
                    return Err(bad("must have at most one consequent per output"));
                }
            }
        }
        Self::build(inputs, outputs, rules, t_norm, reducer, method, points)
    }

    /// The system of checked outputs and rules of valid consequents: every output named by a
    /// rule, the antecedents checked by [`Tsk::new`], the sets sampled.
    fn build(
        inputs: Vec<Input>,
        outputs: Vec<Output>,
        set_rules: Vec<SetRule>,
        t_norm: TNorm,
        reducer: Reducer,
        method: Method,
        points: usize,
    ) -> Result<Self, FlsError> {
        for (k, o) in outputs.iter().enumerate() {
            if !set_rules
                .iter()
                .any(|r| r.consequents.iter().any(|c| c.0 == k))
            {
                return Err(custom(
                    format!("outputs[{:?}]", o.name),
                    "an output no rule names".into(),
                    "must be the consequent of at least one rule (else it is never defined)",
                ));
            }
        }
        let as_tsk: Vec<Rule> = set_rules
            .iter()
            .map(|r| Rule {
                clauses: r.clauses.clone(),
                connective: r.connective,
                weight: r.weight,
                consequents: vec![Consequent::constant(0.0)],
            })
            .collect();
        let antecedents = Tsk::new(inputs, vec!["_".into()], as_tsk, t_norm, reducer)?;
        let mut sampled = outputs
            .iter()
            .map(|o| sample(o, points))
            .collect::<Result<Vec<_>, _>>()?;
        for (o, smp) in sampled.iter_mut().enumerate() {
            let ends: Vec<(usize, f64, f64)> = set_rules
                .iter()
                .enumerate()
                .filter_map(|(r, rule)| {
                    let s = rule.consequents.iter().find(|c| c.0 == o)?.1;
                    Some(match method {
                        Method::Height => (r, smp.height[s], smp.height[s]),
                        _ => (r, smp.centroid[s].0, smp.centroid[s].1),
                    })
                })
                .collect();
            let (mut by_left, mut by_right) = (ends.clone(), ends);
            by_left.sort_by(|a, b| a.1.total_cmp(&b.1));
            by_right.sort_by(|a, b| a.2.total_cmp(&b.2));
            (smp.by_left, smp.by_right) = (by_left, by_right);
        }
        Ok(Mamdani {
            antecedents,
            outputs,
            rules: set_rules,
            method,
            points,
            sampled,
        })
    }

    /// The inputs.
    pub fn inputs(&self) -> &[Input] {
        self.antecedents.inputs()
    }

    /// The outputs.
    pub fn outputs(&self) -> &[Output] {
        &self.outputs
    }

    /// The rules.
    pub fn rules(&self) -> &[SetRule] {
        &self.rules
    }

    /// The rules as text that [`Mamdani::from_text`] reads back into the same rules.
    pub fn rule_texts(&self) -> Vec<String> {
        let ins = names_of(self.inputs().iter().map(|i| (&i.name, &i.sets)));
        let outs = names_of(self.outputs.iter().map(|o| (&o.name, &o.sets)));
        self.rules
            .iter()
            .map(|r| render_set_rule(r, &Names { inputs: &ins }, &Names { inputs: &outs }))
            .collect()
    }

    /// The t-norm (of `and`, and of the implication).
    pub fn t_norm(&self) -> TNorm {
        self.antecedents.t_norm()
    }

    /// The default reducer.
    pub fn reducer(&self) -> Reducer {
        self.antecedents.reducer()
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Samples per output domain.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Output `o`'s set `s`: its centroid interval on the samples and its height point.
    pub fn set_summary(&self, o: usize, s: usize) -> ((f64, f64), f64) {
        (self.sampled[o].centroid[s], self.sampled[o].height[s])
    }

    /// Work units of one point (rules, times samples for the centroid): what a caller
    /// splitting points over threads weighs them by.
    pub fn work_per_point(&self) -> usize {
        let r = self.rules.len().max(1);
        match self.method {
            Method::Centroid => r.saturating_mul(self.points),
            _ => r,
        }
    }

    /// Points between two looks at the stop flag of [`Mamdani::evaluate_into`]: [`POLL`]
    /// points' worth of a small TSK's work, at least 1.
    fn poll_every(&self) -> usize {
        (POLL * 16 / self.work_per_point()).clamp(1, POLL)
    }

    /// The buffers of one call.
    pub fn workspace(&self) -> Workspace {
        let n = self.rules.len();
        Workspace {
            tsk: self.antecedents.workspace(),
            fire: vec![(0.0, 0.0); n],
            agg: vec![(0.0, 0.0); self.points],
            left: Vec::with_capacity(n.max(self.points)),
            right: Vec::with_capacity(n),
        }
    }

    /// The firing intervals `(lower, upper)` of every rule at `x`, into `out` (one per rule).
    pub fn firing_into(&self, x: &[f64], ws: &mut Workspace, out: &mut [(f64, f64)]) {
        self.antecedents.firing_into(x, &mut ws.tsk, out);
    }

    /// `(y_l, y_r, y)` of output `o` from the firing intervals in `ws.fire`.
    fn reduce_output(
        &self,
        o: usize,
        reducer: Reducer,
        ws: &mut Workspace,
    ) -> Result<(f64, f64, f64), FlsError> {
        let Workspace {
            fire,
            agg,
            left,
            right,
            ..
        } = ws;
        left.clear();
        right.clear();
        let smp = &self.sampled[o];
        let imply = |f: f64, m: f64| match self.t_norm() {
            TNorm::Product => f * m,
            TNorm::Min => f.min(m),
        };
        let consequent = |r: &SetRule| r.consequents.iter().find(|c| c.0 == o).map(|c| c.1);
        let (l, r) = match self.method {
            Method::Centroid => {
                agg.fill((0.0, 0.0));
                for (rule, &(fl, fu)) in self.rules.iter().zip(fire.iter()) {
                    let Some(s) = consequent(rule) else { continue };
                    if fu <= 0.0 {
                        continue;
                    }
                    let mf = &smp.mf[s * self.points..(s + 1) * self.points];
                    for (a, &(ml, mu)) in agg.iter_mut().zip(mf) {
                        a.0 = a.0.max(imply(fl, ml));
                        a.1 = a.1.max(imply(fu, mu));
                    }
                }
                for (&y, &f) in smp.y.iter().zip(agg.iter()) {
                    push_fired(left, f, y);
                }
                reduce_sorted_values(reducer, left, None)?
            }
            Method::CentreOfSets | Method::Height => {
                let push = |to: &mut Vec<Firing>, r: usize, c: f64| push_fired(to, fire[r], c);
                for &(r, cl, _) in &smp.by_left {
                    push(left, r, cl);
                }
                for &(r, _, cr) in &smp.by_right {
                    push(right, r, cr);
                }
                let crisp = self.method == Method::Height;
                reduce_sorted_values(reducer, left, (!crisp).then_some(&mut right[..]))?
            }
        };
        Ok((l, r, centre(l, r)))
    }

    /// Output `o` at the point `x` with the system's own reducer, in `ws`
    /// ([`Mamdani::workspace`]): `(y_l, y_r, y)`, allocating nothing. A NaN input gives NaN;
    /// no rule firing is an error (at point 0).
    pub fn output_at(
        &self,
        x: &[f64],
        o: usize,
        ws: &mut Workspace,
    ) -> Result<(f64, f64, f64), FlsError> {
        assert!(
            x.len() == self.inputs().len() && o < self.outputs.len(),
            "output_at: wrong sizes"
        );
        if x.iter().any(|v| v.is_nan()) {
            return Ok((f64::NAN, f64::NAN, f64::NAN));
        }
        self.antecedents.firing_into(x, &mut ws.tsk, &mut ws.fire);
        self.reduce_output(o, self.reducer(), ws)
    }

    /// Every output at every point, as [`Tsk::evaluate_into`]: `xs` holds `n` points of
    /// `n_inputs` values, row-major; `out`'s slices `n * n_outputs`; `stop` is asked every
    /// [`POLL`] points. A NaN input gives NaN outputs.
    pub fn evaluate_into(
        &self,
        xs: &[f64],
        reducer: Reducer,
        out: Outputs<'_>,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), FlsError> {
        let mut ws = self.workspace();
        let (d, m) = (self.inputs().len(), self.outputs.len());
        // a point costs rules x samples: the flag is asked about as often as a TSK asks it
        each_point(xs, d, m, out, self.poll_every(), stop, |p, _, o| {
            if o == 0 {
                self.antecedents.firing_at(xs, p, &mut ws.tsk, &mut ws.fire);
            }
            self.reduce_output(o, reducer, &mut ws)
        })
    }

    /// One point, every output: `(y_l, y_r, y)` per output.
    pub fn evaluate(&self, x: &[f64], reducer: Reducer) -> Result<Vec<(f64, f64, f64)>, FlsError> {
        one_point(self.outputs.len(), |out| {
            self.evaluate_into(x, reducer, out, &|| false)
        })
    }
}

/// Output `o`'s sets on `points` samples of its domain, their centroid intervals (exact KM on
/// the samples) and height points.
fn sample(o: &Output, points: usize) -> Result<Sampled, FlsError> {
    let (lo, hi) = o.domain;
    let step = (hi - lo) / (points - 1) as f64;
    // the last sample is `hi` exactly
    let y: Vec<f64> = (0..points)
        .map(|k| {
            if k + 1 == points {
                hi
            } else {
                lo + step * k as f64
            }
        })
        .collect();
    let mut mf = Vec::with_capacity(o.sets.len() * points);
    let mut centroid = Vec::with_capacity(o.sets.len());
    let mut height = Vec::with_capacity(o.sets.len());
    for (name, set) in &o.sets {
        let start = mf.len();
        mf.extend(y.iter().map(|&v| set.eval(v)));
        let vals = &mf[start..];
        let mut fs: Vec<Firing> = y
            .iter()
            .zip(vals)
            .filter(|(_, m)| m.1 > 0.0)
            .map(|(&v, &(lower, upper))| Firing {
                lower,
                upper,
                consequent: v,
            })
            .collect();
        let (l, r) = reduce_sorted(Reducer::Exact, &mut fs, None).map_err(|_| {
            custom(
                format!("outputs[{:?}][{name:?}]", o.name),
                format!("a set on ({lo}, {hi})"),
                "must have an upper MF above 0 somewhere on its output's domain",
            )
        })?;
        centroid.push((l.y, r.y));
        let top = vals.iter().fold(0.0f64, |m, v| m.max(v.1));
        let first = vals.iter().position(|v| v.1 == top).unwrap_or(0);
        let run = vals[first..].iter().take_while(|v| v.1 == top).count();
        height.push(centre(y[first], y[first + run - 1]));
    }
    Ok(Sampled {
        y,
        mf,
        centroid,
        height,
        by_left: Vec::new(),
        by_right: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fls::sets::{Mf, Shape};

    fn tri(a: f64, b: f64, c: f64, alpha: f64) -> It2Set {
        It2Set::scaled(
            Mf::new("upper", Shape::Tri { a, b, c }, 1.0).unwrap(),
            alpha,
            (0.0, 0.0),
        )
        .unwrap()
    }

    fn system(method: Method, alpha: f64) -> Mamdani {
        let inf = f64::INFINITY;
        let inputs = vec![Input {
            name: "x".into(),
            sets: vec![
                ("lo".into(), tri(-inf, 0.0, 1.0, alpha)),
                ("hi".into(), tri(0.0, 1.0, inf, alpha)),
            ],
        }];
        let outputs = vec![Output {
            name: "u".into(),
            domain: (-1.0, 1.0),
            sets: vec![
                ("neg".into(), tri(-1.0, -0.5, 0.0, alpha)),
                ("pos".into(), tri(0.0, 0.5, 1.0, alpha)),
            ],
        }];
        Mamdani::from_text(
            inputs,
            outputs,
            &["if x is lo then u is neg", "if x is hi then u is pos"],
            TNorm::Min,
            Reducer::Exact,
            method,
            2001,
        )
        .unwrap()
    }

    #[test]
    fn symmetric_rules_give_symmetric_outputs_and_the_methods_agree_at_the_ends() {
        for method in [Method::Centroid, Method::CentreOfSets, Method::Height] {
            let s = system(method, 0.6);
            let at = |x: f64| s.evaluate(&[x], Reducer::Exact).unwrap()[0];
            // x = 0.5 fires both rules alike: the output is 0, the interval symmetric
            let (l, r, y) = at(0.5);
            assert!(
                y.abs() < 1e-12 && (l + r).abs() < 1e-12,
                "{method:?}: {l} {r} {y}"
            );
            // x = 0: only "neg" fires
            let (l, r, _) = at(0.0);
            assert!(l < 0.0 && r < 0.0, "{method:?}: {l} {r}");
            let (cl, cr) = s.set_summary(0, 0).0;
            if method == Method::CentreOfSets {
                assert_eq!((l, r), (cl, cr));
            }
            if method == Method::Height {
                assert_eq!((l, r), (-0.5, -0.5));
            }
        }
    }

    #[test]
    fn type1_centroid_is_the_weighted_mean_of_the_samples() {
        let s = system(Method::Centroid, 1.0);
        for x in [0.1, 0.37, 0.8] {
            let (l, r, y) = s.evaluate(&[x], Reducer::Exact).unwrap()[0];
            // oracle: min implication, max aggregation, sum(y mu) / sum(mu) on the samples
            let (fl, fh) = (1.0 - x, x);
            let (mut num, mut den) = (0.0, 0.0);
            for k in 0..2001 {
                let v = if k == 2000 {
                    1.0
                } else {
                    -1.0 + 2.0 / 2000.0 * k as f64
                };
                let neg = (1.0 - (v + 0.5).abs() / 0.5).max(0.0);
                let pos = (1.0 - (v - 0.5).abs() / 0.5).max(0.0);
                let mu = fl.min(neg).max(fh.min(pos));
                num += v * mu;
                den += mu;
            }
            let want = num / den;
            assert!(
                (l - want).abs() < 1e-12 && (r - want).abs() < 1e-12,
                "{x}: {l} {r} {want}"
            );
            assert!((y - want).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_systems_name_the_parameter() {
        // the error of one output `u` on `domain` with one set `a`, and `rule`
        let refused = |domain, a: It2Set, rule: &str| {
            let inputs = system(Method::Centroid, 0.5).inputs().to_vec();
            let out = Output {
                name: "u".into(),
                domain,
                sets: vec![("a".into(), a)],
            };
            let m = Mamdani::from_text(
                inputs,
                vec![out],
                &[rule],
                TNorm::Min,
                Reducer::Exact,
                Method::Centroid,
                101,
            );
            m.unwrap_err().to_string()
        };
        let e = refused(
            (1.0, -1.0),
            tri(-1.0, 0.0, 1.0, 0.5),
            "if x is lo then u is a",
        );
        assert!(e.contains("domains[\"u\"]"), "{e}");
        let e = refused(
            (-1.0, 1.0),
            tri(2.0, 3.0, 4.0, 0.5),
            "if x is lo then u is a",
        );
        assert!(e.contains("outputs[\"u\"][\"a\"]"), "{e}");
        let e = refused(
            (-1.0, 1.0),
            tri(-1.0, 0.0, 1.0, 0.5),
            "if x is lo then u is b",
        );
        assert!(e.contains("unknown set \"b\""), "{e}");
    }

    #[test]
    fn rules_render_and_read_back() {
        let s = system(Method::Height, 0.5);
        assert_eq!(
            s.rule_texts(),
            ["if x is lo then u is neg", "if x is hi then u is pos"]
        );
    }
}
