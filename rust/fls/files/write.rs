//! Writing a [`Tsk`] as `.fis` or `.t2fis` text, every number in a form read back exactly.
//!
//! What each format holds, and what is refused ([`FlsError::Unwritable`], naming the part):
//!
//! * `.t2fis`: every set as an upper and a lower MF with heights. A `pair` is its two MFs; a
//!   `lower_scale` / `alpha` set without lag is its upper MF twice, the lower one of height
//!   `scale` (the same bits when the upper MF's height is 1, as every constructor makes it);
//!   a set with a `LowerLag` and Mendel's uncertain-mean Gaussian have no exact form and are
//!   refused. Consequents may be intervals in their constants; a linear consequent's
//!   coefficients must be crisp (the toolbox's two linear functions are not this module's
//!   interval coefficients). The reducer is `TypeRedMethod`: the toolbox's names, and
//!   `'exact'` for [`Reducer::Exact`] (not a toolbox name).
//! * `.fis`: type-1 sets (lower MF = upper MF, height 1) and crisp consequents only; no
//!   reducer (reading one gives `exact`).
//!
//! Both: a triangle or trapezoid with an infinite foot (a shoulder) is written as MATLAB's
//! `trapmf` shoulder, `[-Inf -Inf c d]` / `[a b Inf Inf]`, which MATLAB evaluates and which
//! gives the same memberships here, bit for bit. A rule with two clauses on one input has no
//! index form and is refused. `Range` is the span of the sets' parameters (of the
//! consequents' constants for an output), as this module keeps none.
use super::{number_text, Format};
use crate::fls::reducers::Reducer;
use crate::fls::rules::{Clause, Connective, Consequent};
use crate::fls::sets::{It2Set, Kind, Mf, Shape};
use crate::fls::system::{Input, TNorm, Tsk};
use crate::fls::FlsError;

pub(super) fn unwritable(format: Format, what: String, message: impl Into<String>) -> FlsError {
    FlsError::Unwritable {
        format: format.name(),
        what,
        message: message.into(),
    }
}

/// A name as a MATLAB character vector.
pub(super) fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

pub(super) fn list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| number_text(x)).collect();
    format!("[{}]", parts.join(" "))
}

/// MATLAB's type name and parameters of a shape; infinite feet become `trapmf` shoulders.
fn matlab(shape: &Shape) -> (&'static str, Vec<f64>) {
    let inf = f64::INFINITY;
    let trap = |a: f64, b: f64, c: f64, d: f64| {
        let (a, b) = if a == -inf { (-inf, -inf) } else { (a, b) };
        let (c, d) = if d == inf { (inf, inf) } else { (c, d) };
        ("trapmf", vec![a, b, c, d])
    };
    match *shape {
        Shape::Tri { a, b, c } if a == -inf || c == inf => trap(a, b, b, c),
        Shape::Tri { a, b, c } => ("trimf", vec![a, b, c]),
        Shape::Trap { a, b, c, d } => trap(a, b, c, d),
        Shape::Gauss { mean, sigma } => ("gaussmf", vec![sigma, mean]),
        Shape::GBell { a, b, c } => ("gbellmf", vec![a, b, c]),
        Shape::Sigmoid { a, c } => ("sigmf", vec![a, c]),
    }
}

/// Finite numbers that span a shape (for `Range`).
fn span(shape: &Shape) -> Vec<f64> {
    match *shape {
        Shape::Tri { a, b, c } => vec![a, b, c],
        Shape::Trap { a, b, c, d } => vec![a, b, c, d],
        Shape::Gauss { mean, sigma } => vec![mean - sigma, mean + sigma],
        Shape::GBell { a, c, .. } => vec![c - a, c + a],
        Shape::Sigmoid { c, .. } => vec![c],
    }
}

fn range(values: impl Iterator<Item = f64>) -> String {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        (lo, hi) = (-1.0, 1.0);
    } else if lo == hi {
        (lo, hi) = (lo - 1.0, hi + 1.0);
    }
    list(&[lo, hi])
}

/// The upper and lower MFs of a set in `.t2fis`, each exactly as it evaluates.
fn t2_mfs(set: &It2Set, what: &dyn Fn() -> String) -> Result<(Mf, Mf), FlsError> {
    let upper = set.upper_mf();
    match set.kind() {
        Kind::Pair { lower } => Ok((upper, lower)),
        Kind::Scaled { scale, lag } if lag.0 == 0.0 && lag.1 == 0.0 => {
            if scale == 1.0 {
                Ok((upper, upper))
            } else if upper.height() == 1.0 {
                // lower = scale * upper: the MF of height `scale`, the same product
                let lower = Mf::new("lower", upper.shape(), scale)
                    .map_err(|e| unwritable(Format::T2fis, what(), e.to_string()))?;
                Ok((upper, lower))
            } else {
                Err(unwritable(
                    Format::T2fis,
                    what(),
                    "lower_scale on an upper MF of height below 1 has no exact form",
                ))
            }
        }
        Kind::Scaled { .. } => Err(unwritable(
            Format::T2fis,
            what(),
            "a LowerLag has no exact form in .t2fis (its lower MF is derived from the upper \
             one); use lower= or alpha=",
        )),
        Kind::GaussMean { .. } => Err(unwritable(
            Format::T2fis,
            what(),
            "Mendel's uncertain-mean Gaussian has no .t2fis MF; use gauss(mean, (lo, hi)) \
             (an uncertain sigma) or pair()",
        )),
    }
}

/// The one MF of a type-1 set in `.fis`.
pub(super) fn t1_mf(set: &It2Set, what: &dyn Fn() -> String) -> Result<Mf, FlsError> {
    let upper = set.upper_mf();
    let type1 = match set.kind() {
        Kind::Pair { lower } => lower == upper,
        Kind::Scaled { scale, lag } => scale == 1.0 && lag.0 == 0.0 && lag.1 == 0.0,
        Kind::GaussMean { .. } => false,
    };
    if !type1 {
        return Err(unwritable(
            Format::Fis,
            what(),
            "a type-2 set: .fis holds type-1 sets; write .t2fis",
        ));
    }
    if upper.height() != 1.0 {
        return Err(unwritable(
            Format::Fis,
            what(),
            format!("height {:?}: .fis MFs have height 1", upper.height()),
        ));
    }
    Ok(upper)
}

pub(super) fn mf_value(name: &str, mf: &Mf, with_height: bool) -> String {
    let (kind, mut p) = matlab(&mf.shape());
    if with_height {
        p.push(mf.height());
    }
    format!("{}:{},{}", quote(name), quote(kind), list(&p))
}

/// Bits of a consequent, to find equal ones.
fn key(c: &Consequent) -> Vec<u64> {
    let mut k = vec![c.constant.0.to_bits(), c.constant.1.to_bits()];
    for &(j, a, b) in &c.linear {
        k.extend([j as u64, a.to_bits(), b.to_bits()]);
    }
    k
}

/// An output MF's value.
fn output_mf(
    format: Format,
    c: &Consequent,
    n_inputs: usize,
    what: &dyn Fn() -> String,
) -> Result<String, FlsError> {
    if c.linear.iter().any(|t| t.1.to_bits() != t.2.to_bits()) {
        return Err(unwritable(
            format,
            what(),
            "an interval coefficient of an input has no file form (only the constant may be an \
             interval, in .t2fis)",
        ));
    }
    let (l, r) = c.constant;
    if format == Format::Fis && l.to_bits() != r.to_bits() {
        return Err(unwritable(
            format,
            what(),
            "an interval consequent: .fis holds crisp ones; write .t2fis",
        ));
    }
    let mut coefs = vec![0.0; n_inputs];
    for &(j, a, _) in &c.linear {
        coefs[j] = a;
    }
    Ok(match (format, c.linear.is_empty()) {
        (Format::Fis, true) => format!("'constant',{}", list(&[l])),
        (Format::T2fis, true) => format!("'constant',{}", list(&[l, r])),
        (Format::Fis, false) => {
            coefs.push(l);
            format!("'linear',{}", list(&coefs))
        }
        (Format::T2fis, false) => {
            let mut p = coefs.clone();
            p.push(l);
            p.extend(&coefs);
            p.push(r);
            format!("'linear',{}", list(&p))
        }
    })
}

fn reducer_name(r: Reducer) -> String {
    match r {
        Reducer::Exact => "exact".to_owned(),
        Reducer::Km => "KM".to_owned(),
        Reducer::Ekm => "EKM".to_owned(),
        Reducer::Iasc => "IASC".to_owned(),
        Reducer::Eiasc => "EIASC".to_owned(),
        Reducer::Wm => "WM".to_owned(),
        Reducer::Nt => "NT".to_owned(),
        Reducer::Bmm { m, n } => format!("BMM({},{})", number_text(m), number_text(n)),
    }
}

/// The file's text.
pub fn system(tsk: &Tsk, format: Format) -> Result<String, FlsError> {
    let inputs = tsk.inputs();
    let outputs = tsk.outputs();
    let rules = tsk.rules();
    let mut out = String::new();
    let mut line = |s: &str| {
        out.push_str(s);
        out.push('\n');
    };
    let (and, or) = match tsk.t_norm() {
        TNorm::Product => ("prod", "probor"),
        TNorm::Min => ("min", "max"),
    };
    line("[System]");
    line("Name='it2fpid'");
    line("Type='sugeno'");
    line("Version=2.0");
    line(&format!("NumInputs={}", inputs.len()));
    line(&format!("NumOutputs={}", outputs.len()));
    line(&format!("NumRules={}", rules.len()));
    line(&format!("AndMethod='{and}'"));
    line(&format!("OrMethod='{or}'"));
    line("ImpMethod='prod'");
    line("AggMethod='sum'");
    line("DefuzzMethod='wtaver'");
    if format == Format::T2fis {
        line(&format!("TypeRedMethod='{}'", reducer_name(tsk.reducer())));
    }
    for (j, input) in inputs.iter().enumerate() {
        for l in input_lines(j, input, format)? {
            line(&l);
        }
    }
    // per output, its distinct consequents in order of first use
    let mut tables: Vec<Vec<Vec<u64>>> = vec![Vec::new(); outputs.len()];
    let mut indices: Vec<Vec<usize>> = Vec::with_capacity(rules.len());
    for (o, name) in outputs.iter().enumerate() {
        line("");
        line(&format!("[Output{}]", o + 1));
        line(&format!("Name={}", quote(name)));
        let mut mfs = Vec::new();
        let mut values = Vec::new();
        for (i, r) in rules.iter().enumerate() {
            let c = &r.consequents[o];
            let k = key(c);
            if !tables[o].contains(&k) {
                let what = || format!("the consequent of output {name:?} in rule {}", i + 1);
                let v = output_mf(format, c, inputs.len(), &what)?;
                tables[o].push(k);
                mfs.push(format!("MF{n}='mf{n}':{v}", n = tables[o].len()));
                values.extend([c.constant.0, c.constant.1]);
            }
        }
        line(&format!("Range={}", range(values.into_iter())));
        line(&format!("NumMFs={}", mfs.len()));
        for m in &mfs {
            line(m);
        }
    }
    for r in rules {
        indices.push(
            (0..outputs.len())
                .map(|o| {
                    let k = key(&r.consequents[o]);
                    tables[o].iter().position(|t| *t == k).unwrap_or(0) + 1
                })
                .collect(),
        );
    }
    line("");
    line("[Rules]");
    for (i, r) in rules.iter().enumerate() {
        let l = rule_text(
            format,
            i,
            inputs,
            &r.clauses,
            r.connective,
            r.weight,
            &indices[i],
        )?;
        line(&l);
    }
    Ok(out)
}

/// The lines of input `j`'s section (`[Input{j+1}]`, its name, range and MFs), after an empty
/// line.
pub(super) fn input_lines(
    j: usize,
    input: &Input,
    format: Format,
) -> Result<Vec<String>, FlsError> {
    let mut values = Vec::new();
    let mut mfs = Vec::new();
    for (k, (name, set)) in input.sets.iter().enumerate() {
        let what = || format!("set {name:?} of input {:?}", input.name);
        match format {
            Format::T2fis => {
                let (u, l) = t2_mfs(set, &what)?;
                values.extend(span(&u.shape()));
                mfs.push(format!("MF{}U={}", k + 1, mf_value(name, &u, true)));
                mfs.push(format!("MF{}L={}", k + 1, mf_value(name, &l, true)));
            }
            Format::Fis => {
                let u = t1_mf(set, &what)?;
                values.extend(span(&u.shape()));
                mfs.push(format!("MF{}={}", k + 1, mf_value(name, &u, false)));
            }
        }
    }
    let mut lines = vec![
        String::new(),
        format!("[Input{}]", j + 1),
        format!("Name={}", quote(&input.name)),
        format!("Range={}", range(values.into_iter())),
        format!("NumMFs={}", input.sets.len()),
    ];
    lines.extend(mfs);
    Ok(lines)
}

/// Rule `i`'s index line: its clauses (one per input at most), the consequent indices
/// `cons`, the weight and the connective.
pub(super) fn rule_text(
    format: Format,
    i: usize,
    inputs: &[Input],
    clauses: &[Clause],
    connective: Connective,
    weight: f64,
    cons: &[usize],
) -> Result<String, FlsError> {
    let mut ante = vec![0i64; inputs.len()];
    for c in clauses {
        if ante[c.input] != 0 {
            return Err(unwritable(
                format,
                format!("rule {}", i + 1),
                format!(
                    "two clauses on input {:?}: the index form has one per input",
                    inputs[c.input].name
                ),
            ));
        }
        let k = c.set as i64 + 1;
        ante[c.input] = if c.negated { -k } else { k };
    }
    let ante: Vec<String> = ante.iter().map(|k| k.to_string()).collect();
    let cons: Vec<String> = cons.iter().map(|k| k.to_string()).collect();
    let conn = match connective {
        Connective::And => 1,
        Connective::Or => 2,
    };
    Ok(format!(
        "{}, {} ({}) : {conn}",
        ante.join(" "),
        cons.join(" "),
        number_text(weight)
    ))
}
