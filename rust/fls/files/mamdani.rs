//! Type-1 Mamdani systems in MATLAB's `.fis` (`Type='mamdani'`, also MATLAB's default when
//! `Type` is left out), read into and written from a [`Mamdani`] whose sets are type-1
//! (lower MF = upper MF, so that every firing and every aggregated membership is a point and
//! the type-reduced interval is the type-1 centroid).
//!
//! What MATLAB's `evalfis` does and this reading keeps: the `and` and `or` of `AndMethod` /
//! `OrMethod` (the dual pairs `'min'`/`'max'` and `'prod'`/`'probor'`), the implication of
//! `ImpMethod`, which must be the same t-norm (a [`Mamdani`] implies by its t-norm),
//! aggregation by `AggMethod='max'`, and `DefuzzMethod='centroid'` on [`MATLAB_POINTS`]
//! equally spaced samples of the output's `Range` (`evalfis`'s default `NumSamplePoints`).
//! Refused by name: another implication, `'sum'` or `'probor'` aggregation, the other
//! defuzzifications (`'bisector'`, `'mom'`, `'lom'`, `'som'`) and a negated consequent
//! (a negative index). A consequent index 0 leaves that output out of the rule.
//!
//! Where the answers differ: when no rule fires at a point, MATLAB returns the middle of the
//! output's range with a warning; here it is [`FlsError::NoRuleFires`].
use super::syntax::error;
use super::write::{input_lines, list, mf_value, quote, rule_text, t1_mf, unwritable};
use super::{identifier, Format};
use crate::fls::mamdani::{Method, Output};
use crate::fls::reducers::Reducer;
use crate::fls::rules::{Clause, Connective, SetRule};
use crate::fls::system::{Input, TNorm};
use crate::fls::{FlsError, Mamdani};

/// The samples of each output's range: MATLAB's `evalfis` default (`NumSamplePoints`), the
/// `points` of a Mamdani system read from a `.fis` and the only one a `.fis` can hold (it
/// keeps no sample count).
pub const MATLAB_POINTS: usize = 101;

/// A rule line read against the inputs: its line, its consequent indices (one per output,
/// unchecked), its clauses, connective and weight.
pub(super) struct IndexRule {
    pub line: usize,
    pub consequents: Vec<i64>,
    pub clauses: Vec<Clause>,
    pub connective: Connective,
    pub weight: f64,
}

/// The system of the inputs read, the outputs read (named as in the file: made names of the
/// rule grammar here) and the rule lines; a fault of a rule's consequents is a file error
/// naming its line.
pub(super) fn read(
    inputs: Vec<Input>,
    mut outputs: Vec<Output>,
    lines: Vec<IndexRule>,
    t_norm: TNorm,
) -> Result<Mamdani, FlsError> {
    let mut taken: Vec<String> = inputs.iter().map(|i| i.name.clone()).collect();
    for (k, o) in outputs.iter_mut().enumerate() {
        o.name = identifier(&o.name, &format!("output{}", k + 1), &taken);
        taken.push(o.name.clone());
    }
    let mut rules = Vec::with_capacity(lines.len());
    for (i, rule) in lines.into_iter().enumerate() {
        let at = |m: String| error(rule.line, &format!("rule {}", i + 1), m);
        let mut consequents = Vec::new();
        for (o, &k) in rule.consequents.iter().enumerate() {
            let sets = outputs[o].sets.len();
            if k < 0 {
                return Err(at(format!(
                    "consequent {k} of output {} ({:?}): a negated consequent (1 - MF) is not \
                     implemented",
                    o + 1,
                    outputs[o].name
                )));
            }
            if k as usize > sets {
                return Err(at(format!(
                    "consequent {k} of output {} ({:?}) must be in 0..={sets} (0: none)",
                    o + 1,
                    outputs[o].name
                )));
            }
            if k > 0 {
                consequents.push((o, k as usize - 1));
            }
        }
        if consequents.is_empty() {
            return Err(at(
                "every consequent index is 0: a rule needs a consequent".to_owned()
            ));
        }
        rules.push(SetRule {
            clauses: rule.clauses,
            connective: rule.connective,
            weight: rule.weight,
            consequents,
        });
    }
    Mamdani::new(
        inputs,
        outputs,
        rules,
        t_norm,
        Reducer::Exact,
        Method::Centroid,
        MATLAB_POINTS,
    )
}

/// `m` as the text of a `.fis` file. Refused ([`FlsError::Unwritable`], naming the part): a
/// method other than the centroid, a sample count other than [`MATLAB_POINTS`], a type-2 set
/// or one of height below 1, two clauses on one input. The reducer is not written (a type-1
/// system read back gets `exact`).
pub fn write(m: &Mamdani) -> Result<String, FlsError> {
    let format = Format::Fis;
    if m.method() != Method::Centroid {
        return Err(unwritable(
            format,
            "method".to_owned(),
            format!(
                "{:?}: a Mamdani .fis holds the centroid (DefuzzMethod='centroid')",
                m.method().name()
            ),
        ));
    }
    if m.points() != MATLAB_POINTS {
        return Err(unwritable(
            format,
            "points".to_owned(),
            format!(
                "{}: a .fis holds no sample count, and MATLAB samples each output at \
                 {MATLAB_POINTS} points",
                m.points()
            ),
        ));
    }
    let (and, or, imp) = match m.t_norm() {
        TNorm::Product => ("prod", "probor", "prod"),
        TNorm::Min => ("min", "max", "min"),
    };
    let inputs = m.inputs();
    let outputs = m.outputs();
    let mut lines = vec![
        "[System]".to_owned(),
        "Name='it2fpid'".to_owned(),
        "Type='mamdani'".to_owned(),
        "Version=2.0".to_owned(),
        format!("NumInputs={}", inputs.len()),
        format!("NumOutputs={}", outputs.len()),
        format!("NumRules={}", m.rules().len()),
        format!("AndMethod='{and}'"),
        format!("OrMethod='{or}'"),
        format!("ImpMethod='{imp}'"),
        "AggMethod='max'".to_owned(),
        "DefuzzMethod='centroid'".to_owned(),
    ];
    for (j, input) in inputs.iter().enumerate() {
        lines.extend(input_lines(j, input, format)?);
    }
    for (o, out) in outputs.iter().enumerate() {
        lines.extend([
            String::new(),
            format!("[Output{}]", o + 1),
            format!("Name={}", quote(&out.name)),
            format!("Range={}", list(&[out.domain.0, out.domain.1])),
            format!("NumMFs={}", out.sets.len()),
        ]);
        for (k, (name, set)) in out.sets.iter().enumerate() {
            let what = || format!("set {name:?} of output {:?}", out.name);
            let mf = t1_mf(set, &what)?;
            lines.push(format!("MF{}={}", k + 1, mf_value(name, &mf, false)));
        }
    }
    lines.extend([String::new(), "[Rules]".to_owned()]);
    for (i, r) in m.rules().iter().enumerate() {
        let mut cons = vec![0; outputs.len()];
        for &(o, s) in &r.consequents {
            cons[o] = s + 1;
        }
        lines.push(rule_text(
            format,
            i,
            inputs,
            &r.clauses,
            r.connective,
            r.weight,
            &cons,
        )?);
    }
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests;
