//! Reading `.fis` and `.t2fis` files into a [`FileSystem`]: the sections and their fields
//! checked one by one, each error naming its line and field. What is below is the Sugeno
//! reading; a Mamdani `.fis` shares the inputs and the rules' antecedents and is read on in
//! [`super::mamdani`].
//!
//! What is read (the rest of a field's meaning is in `docs/fls.md`, "Files"):
//!
//! * `[System]`: `Type` must be `'sugeno'` (or, in a `.fis`, `'mamdani'`, also MATLAB's
//!   default when `Type` is left out); `NumInputs`, `NumOutputs`, `NumRules` are checked against the
//!   sections and the rule lines; `AndMethod`/`OrMethod` `'prod'`/`'probor'` or `'min'`/`'max'`
//!   give the t-norm; `DefuzzMethod` must be `'wtaver'`; `.t2fis`'s `TypeRedMethod` names the
//!   reducer. `Name`, `Version`, `ImpMethod`, `AggMethod` and `.t2fis`'s `outputType` are
//!   read and not used.
//! * `[InputN]`: `Name`, `Range` (read, not used: the sets are evaluated everywhere),
//!   `NumMFs` and the MF lines: `MFk` in `.fis`, `MFkU` and `MFkL` in `.t2fis` (the upper MF
//!   names the set; the last parameter is the MF's height).
//! * `[OutputN]`: `Name`, `Range` (not used), `NumMFs`, `MFk` lines of type `'constant'` or
//!   `'linear'`; `.t2fis`'s `CrispInterval` is not used.
//! * `[Rules]`: one line per rule, the MATLAB index form.
use super::mamdani::IndexRule;
use super::syntax::{self, error, field, shown, Document, Section};
use super::{
    identifier, FileSystem, Format, MAX_GRID_SETS, MAX_INPUTS, MAX_MFS, MAX_OUTPUTS, MAX_RULES,
    MAX_SETS,
};
use crate::fls::mamdani::Output;
use crate::fls::reducers::Reducer;
use crate::fls::rules::{Clause, Connective, Consequent, Rule};
use crate::fls::sets::{It2Set, Mf, Shape};
use crate::fls::system::{Input, TNorm, Tsk};
use crate::fls::FlsError;

/// MATLAB's MF types that this module has no shape for.
const OTHER_MF_TYPES: &[&str] = &[
    "gauss2mf", "dsigmf", "psigmf", "pimf", "smf", "zmf", "linsmf", "linzmf",
];

/// The MF types read, as MATLAB names them.
const MF_TYPES: &[&str] = &["trimf", "trapmf", "gaussmf", "gbellmf", "sigmf"];

/// The `[System]` keys of the formats: MATLAB's `.fis` holds the first 11, the toolbox's
/// `.t2fis` also its type reducer and output type.
static SYSTEM_KEYS: [&str; 13] = [
    "Name",
    "Type",
    "Version",
    "NumInputs",
    "NumOutputs",
    "NumRules",
    "AndMethod",
    "OrMethod",
    "ImpMethod",
    "AggMethod",
    "DefuzzMethod",
    "TypeRedMethod",
    "outputType",
];

/// The `[System]` keys each format may hold.
fn system_keys(format: Format) -> &'static [&'static str] {
    match format {
        Format::Fis => &SYSTEM_KEYS[..11],
        Format::T2fis => &SYSTEM_KEYS,
    }
}

/// The reducer of a `.t2fis` `TypeRedMethod`: the toolbox's names (`'Karnik-Mendel'`, `'KM'`,
/// `'EKM'`, `'IASC'`, `'EIASC'`, `'WM'`, `'NT'`, `'BMM(m,n)'`) and this crate's (`'exact'`,
/// `'km'`, ...).
pub fn reducer(v: &str) -> Result<Reducer, String> {
    let upper = v.to_ascii_uppercase();
    if upper == "KARNIK-MENDEL" {
        return Ok(Reducer::Km);
    }
    if let Some(args) = upper.strip_prefix("BMM(").and_then(|r| r.strip_suffix(')')) {
        let (m, n) = args
            .split_once(',')
            .ok_or_else(|| format!("{} must be BMM(m,n)", shown(v)))?;
        let (m, n) = (syntax::number(m.trim())?, syntax::number(n.trim())?);
        return Reducer::bmm(m, n).map_err(|e| e.to_string());
    }
    if upper == "EODS" {
        return Err(
            "'EODS' is not implemented here: one of 'Karnik-Mendel', 'KM', 'EKM', \
                    'IASC', 'EIASC', 'WM', 'NT', 'BMM(m,n)', 'exact'"
                .to_owned(),
        );
    }
    v.to_ascii_lowercase().parse::<Reducer>().map_err(|_| {
        format!(
            "{} is not one of 'Karnik-Mendel', 'KM', 'EKM', 'IASC', 'EIASC', 'WM', 'NT', \
             'BMM(m,n)', 'exact'",
            shown(v)
        )
    })
}

/// A quoted value of an entry.
fn quoted(s: &Section<'_>, key: &str) -> Result<(usize, String), FlsError> {
    let e = s.need(key)?;
    let v = syntax::string(e.value).map_err(|m| error(e.line, &field(s.name, key), m))?;
    Ok((e.line, v))
}

/// An integer entry in `lo..=hi`.
fn count(s: &Section<'_>, key: &str, lo: usize, hi: usize) -> Result<(usize, usize), FlsError> {
    let e = s.need(key)?;
    let n = syntax::integer(e.value, lo, hi).map_err(|m| error(e.line, &field(s.name, key), m))?;
    Ok((e.line, n))
}

/// A `Range=[lo hi]` entry, checked and not used.
fn range(s: &Section<'_>) -> Result<(), FlsError> {
    range_values(s).map(|_| ())
}

/// A Mamdani output's `Range=[lo hi]`: its domain, `lo < hi`.
fn domain(s: &Section<'_>) -> Result<(f64, f64), FlsError> {
    let (lo, hi) = range_values(s)?;
    if lo < hi && (hi - lo).is_finite() {
        return Ok((lo, hi));
    }
    let e = s.need("Range")?;
    Err(error(
        e.line,
        &field(s.name, "Range"),
        format!(
            "{} must be [lo hi] with lo < hi: a Mamdani output is sampled on it",
            shown(e.value)
        ),
    ))
}

/// A `Range=[lo hi]` entry's two numbers, finite, `lo <= hi`.
fn range_values(s: &Section<'_>) -> Result<(f64, f64), FlsError> {
    let e = s.need("Range")?;
    let at = |m: String| error(e.line, &field(s.name, "Range"), m);
    let r = syntax::numbers(e.value).map_err(at)?;
    if r.len() != 2 || !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
        return Err(at(format!(
            "{} must be [lo hi], finite, lo <= hi",
            shown(e.value)
        )));
    }
    Ok((r[0], r[1]))
}

/// The keys a variable section may hold: its fixed keys and its MF lines.
fn check_keys(
    s: &Section<'_>,
    fixed: &[&str],
    mf_keys: &str,
    mf_key: &dyn Fn(&str) -> bool,
) -> Result<(), FlsError> {
    for e in &s.entries {
        if !fixed.contains(&e.key) && !mf_key(e.key) {
            return Err(error(
                e.line,
                &field(s.name, e.key),
                format!(
                    "unknown field: [{}] holds {fixed:?} and the MF lines {mf_keys}",
                    s.name
                ),
            ));
        }
    }
    Ok(())
}

/// A type-1 MF from MATLAB's type name and parameters; `.t2fis` has a height after them.
fn matlab_mf(kind: &str, p: &[f64], with_height: bool) -> Result<Mf, String> {
    let (name, want) = match kind {
        "trimf" => ("tri", 3),
        "trapmf" => ("trap", 4),
        "gaussmf" => ("gauss", 2),
        "gbellmf" => ("gbell", 3),
        "sigmf" => ("sigmoid", 2),
        k if OTHER_MF_TYPES.contains(&k) => {
            return Err(format!(
                "MF type {k:?} is not implemented here: one of {MF_TYPES:?}"
            ))
        }
        k => return Err(format!("unknown MF type {k:?}: one of {MF_TYPES:?}")),
    };
    let n = want + usize::from(with_height);
    if p.len() != n {
        let tail = if with_height { " and a height" } else { "" };
        return Err(format!(
            "{kind} takes {want} parameters{tail} ({n} numbers), got {}",
            p.len()
        ));
    }
    let height = if with_height { p[want] } else { 1.0 };
    // MATLAB's gaussmf is [sigma mean]; this crate's order is (mean, sigma)
    let params: Vec<f64> = if kind == "gaussmf" {
        vec![p[1], p[0]]
    } else {
        p[..want].to_vec()
    };
    let shape = Shape::from_params(kind, name, &params).map_err(|e| e.to_string())?;
    Mf::new("MF", shape, height).map_err(|e| e.to_string())
}

/// An input's sets, named for the rule grammar.
fn input(
    s: &Section<'_>,
    format: Format,
    taken_sets: &mut usize,
    grid_sets: &mut usize,
) -> Result<(String, Vec<(String, It2Set)>), FlsError> {
    let (_, raw) = quoted(s, "Name")?;
    range(s)?;
    let (line, n) = count(s, "NumMFs", 1, MAX_MFS)?;
    *taken_sets += n;
    if *taken_sets > MAX_SETS {
        return Err(error(
            line,
            &field(s.name, "NumMFs"),
            format!("more than {MAX_SETS} input sets in all"),
        ));
    }
    let mf_index = |k: &str| -> Option<usize> {
        let body = k.strip_prefix("MF")?;
        let body = match format {
            Format::Fis => body,
            Format::T2fis => body.strip_suffix(['U', 'L'])?,
        };
        body.parse()
            .ok()
            .filter(|i| (1..=n).contains(i) && body.chars().all(|c| c.is_ascii_digit()))
    };
    let mf_keys = match format {
        Format::Fis => format!("MF1..MF{n}"),
        Format::T2fis => format!("MF1U, MF1L..MF{n}U, MF{n}L"),
    };
    check_keys(s, &["Name", "Range", "NumMFs"], &mf_keys, &|k| {
        mf_index(k).is_some()
    })?;
    let mut sets: Vec<(String, It2Set)> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    for k in 1..=n {
        let (set_name, set) = match format {
            Format::Fis => {
                let key = format!("MF{k}");
                let e = s.need(&key)?;
                let at = |m: String| error(e.line, &field(s.name, &key), m);
                let (name, kind, p) = syntax::mf(e.value).map_err(at)?;
                let upper = matlab_mf(&kind, &p, false).map_err(at)?;
                let set = It2Set::scaled(upper, 1.0, (0.0, 0.0)).map_err(|e| at(e.to_string()))?;
                (name, set)
            }
            Format::T2fis => {
                let (ku, kl) = (format!("MF{k}U"), format!("MF{k}L"));
                let (eu, el) = (s.need(&ku)?, s.need(&kl)?);
                let at_u = |m: String| error(eu.line, &field(s.name, &ku), m);
                let at_l = |m: String| error(el.line, &field(s.name, &kl), m);
                let (name, kind, p) = syntax::mf(eu.value).map_err(at_u)?;
                let upper = matlab_mf(&kind, &p, true).map_err(at_u)?;
                let (_, kind, p) = syntax::mf(el.value).map_err(at_l)?;
                let lower = matlab_mf(&kind, &p, true).map_err(at_l)?;
                if It2Set::checked_on_grid(&upper, &lower) {
                    *grid_sets += 1;
                    if *grid_sets > MAX_GRID_SETS {
                        return Err(at_l(format!(
                            "more than {MAX_GRID_SETS} sets of curved MFs of different shapes \
                             or centres, whose lower MF is checked on a grid"
                        )));
                    }
                }
                let set = It2Set::pair(upper, lower).map_err(|e| {
                    at_l(format!(
                        "the lower MF {} {} ({ku} is the upper MF)",
                        e.value, e.expected
                    ))
                })?;
                (name, set)
            }
        };
        let name = identifier(&set_name, &format!("mf{k}"), &names);
        names.push(name.clone());
        sets.push((name, set));
    }
    Ok((raw, sets))
}

/// An output's consequents (one per MF) and its name.
fn output(
    s: &Section<'_>,
    format: Format,
    n_inputs: usize,
) -> Result<(String, Vec<Consequent>), FlsError> {
    let (_, raw) = quoted(s, "Name")?;
    range(s)?;
    let (_, n) = count(s, "NumMFs", 1, MAX_MFS)?;
    let mf_index = |k: &str| -> Option<usize> {
        let body = k.strip_prefix("MF")?;
        body.parse()
            .ok()
            .filter(|i| (1..=n).contains(i) && body.chars().all(|c| c.is_ascii_digit()))
    };
    let fixed: &[&str] = match format {
        Format::Fis => &["Name", "Range", "NumMFs"],
        Format::T2fis => &["Name", "Range", "NumMFs", "CrispInterval"],
    };
    check_keys(s, fixed, &format!("MF1..MF{n}"), &|k| mf_index(k).is_some())?;
    let mut out = Vec::new();
    for k in 1..=n {
        let key = format!("MF{k}");
        let e = s.need(&key)?;
        let at = |m: String| error(e.line, &field(s.name, &key), m);
        let (_, kind, p) = syntax::mf(e.value).map_err(at)?;
        let (want_c, want_l) = match format {
            Format::Fis => (1, n_inputs + 1),
            Format::T2fis => (2, 2 * (n_inputs + 1)),
        };
        let c = match kind.as_str() {
            "constant" => {
                if p.len() != want_c {
                    return Err(at(format!(
                        "a constant takes {want_c} number{}, got {}",
                        if want_c == 1 { "" } else { "s ([left right])" },
                        p.len()
                    )));
                }
                let (l, r) = (p[0], p[want_c - 1]);
                Consequent {
                    constant: (l, r),
                    linear: Vec::new(),
                }
            }
            "linear" => {
                if p.len() != want_l {
                    return Err(at(format!(
                        "a linear consequent of {n_inputs} inputs takes {want_l} numbers, got {}",
                        p.len()
                    )));
                }
                let (left, right) = match format {
                    Format::Fis => (&p[..], &p[..]),
                    Format::T2fis => p.split_at(n_inputs + 1),
                };
                let mut linear = Vec::new();
                for j in 0..n_inputs {
                    let (a, b) = (left[j], right[j]);
                    if a.to_bits() != b.to_bits() {
                        return Err(at(format!(
                            "the left and right coefficients of input {} differ ({a:?}, {b:?}): \
                             only a common coefficient with an interval constant is read",
                            j + 1
                        )));
                    }
                    if a != 0.0 {
                        linear.push((j, a, a));
                    }
                }
                Consequent {
                    constant: (left[n_inputs], right[n_inputs]),
                    linear,
                }
            }
            k if MF_TYPES.contains(&k) || OTHER_MF_TYPES.contains(&k) => {
                return Err(at(match format {
                    Format::T2fis => format!(
                        "an output MF of type {k:?} makes a Mamdani system: Mamdani systems \
                         are not supported in .t2fis (Sugeno outputs are 'constant' or \
                         'linear')"
                    ),
                    Format::Fis => format!(
                        "an output MF of type {k:?} is a Mamdani output, in a file of \
                         Type='sugeno' (Sugeno outputs are 'constant' or 'linear')"
                    ),
                }))
            }
            k => {
                return Err(at(format!(
                    "unknown output MF type {k:?}: 'constant' or 'linear'"
                )))
            }
        };
        let (l, r) = c.constant;
        let finite = l.is_finite() && r.is_finite() && c.linear.iter().all(|t| t.1.is_finite());
        if !finite {
            return Err(at("every parameter must be finite".to_owned()));
        }
        if l > r {
            return Err(at(format!(
                "the left end {l:?} exceeds the right end {r:?}"
            )));
        }
        out.push(c);
    }
    Ok((raw, out))
}

/// The t-norm of `AndMethod` and `OrMethod`.
fn t_norm(s: &Section<'_>) -> Result<TNorm, FlsError> {
    let (and_line, and) = match s.get("AndMethod") {
        Some(_) => quoted(s, "AndMethod")?,
        None => (s.line, "min".to_owned()),
    };
    let (or_line, or) = match s.get("OrMethod") {
        Some(_) => quoted(s, "OrMethod")?,
        None => (s.line, "max".to_owned()),
    };
    let t = match and.as_str() {
        "prod" => TNorm::Product,
        "min" => TNorm::Min,
        other => {
            return Err(error(
                and_line,
                &field("System", "AndMethod"),
                format!("{other:?} must be 'prod' or 'min'"),
            ))
        }
    };
    let dual = match t {
        TNorm::Product => "probor",
        TNorm::Min => "max",
    };
    if or != dual {
        return Err(error(
            or_line,
            &field("System", "OrMethod"),
            format!("{or:?} with AndMethod {and:?}: only the dual pairs 'prod'/'probor' and 'min'/'max' are implemented"),
        ));
    }
    Ok(t)
}

/// Whether `[System]` makes a Mamdani system: `Type='mamdani'` (MATLAB's default when `Type` is
/// left out) in a `.fis`; `.t2fis` holds Sugeno systems only.
fn is_mamdani(sys: &Section<'_>, format: Format) -> Result<bool, FlsError> {
    let Some(_) = sys.get("Type") else {
        return match format {
            Format::Fis => Ok(true),
            Format::T2fis => Err(error(
                sys.line,
                &field("System", "Type"),
                "no Type= line: MATLAB's default is 'mamdani', and Mamdani systems are not \
                 supported in .t2fis (a type-1 Mamdani .fis is read)",
            )),
        };
    };
    let (line, t) = quoted(sys, "Type")?;
    if t.eq_ignore_ascii_case("mamdani") {
        return match format {
            Format::Fis => Ok(true),
            Format::T2fis => Err(error(
                line,
                &field("System", "Type"),
                "'mamdani': Mamdani systems are not supported in .t2fis, only 'sugeno' (a \
                 type-1 Mamdani .fis is read)",
            )),
        };
    }
    if t != "sugeno" {
        let want = match format {
            Format::Fis => "'sugeno' or 'mamdani'",
            Format::T2fis => "'sugeno'",
        };
        return Err(error(
            line,
            &field("System", "Type"),
            format!("{t:?} must be {want}"),
        ));
    }
    Ok(false)
}

/// A quoted `[System]` entry, `default` when it is left out, with its line.
fn quoted_or(s: &Section<'_>, key: &str, default: &str) -> Result<(usize, String), FlsError> {
    match s.get(key) {
        Some(_) => quoted(s, key),
        None => Ok((s.line, default.to_owned())),
    }
}

/// The implication and the aggregation of a Mamdani `[System]`: `ImpMethod` (default
/// `'min'`) must be the t-norm of `AndMethod`, `AggMethod` (default `'max'`) `'max'`,
/// `DefuzzMethod` (default `'centroid'`) `'centroid'`.
fn mamdani_methods(sys: &Section<'_>, t_norm: TNorm) -> Result<(), FlsError> {
    let and = match t_norm {
        TNorm::Min => "min",
        TNorm::Product => "prod",
    };
    let (line, imp) = quoted_or(sys, "ImpMethod", "min")?;
    if imp != and {
        return Err(error(
            line,
            &field("System", "ImpMethod"),
            format!(
                "{imp:?} with AndMethod {and:?}: the implication must be the t-norm of \
                 AndMethod ({and:?}), the only one implemented"
            ),
        ));
    }
    let (line, agg) = quoted_or(sys, "AggMethod", "max")?;
    if agg != "max" {
        return Err(error(
            line,
            &field("System", "AggMethod"),
            format!("{agg:?}: only 'max' is implemented"),
        ));
    }
    let (line, d) = quoted_or(sys, "DefuzzMethod", "centroid")?;
    if d != "centroid" {
        return Err(error(
            line,
            &field("System", "DefuzzMethod"),
            format!(
                "{d:?}: only 'centroid' is implemented (not 'bisector', 'mom', 'lom' or 'som')"
            ),
        ));
    }
    Ok(())
}

/// The `[Rules]` lines, as many as `NumRules` (on line `counted_at`) says.
fn rule_lines<'a>(
    doc: &'a Document<'a>,
    n_rules: usize,
    counted_at: usize,
) -> Result<&'a [(usize, &'a str)], FlsError> {
    let rules_section = doc
        .section("Rules")
        .ok_or_else(|| error(doc.end, "[Rules]", "no [Rules] section"))?;
    if rules_section.lines.len() != n_rules {
        let line = rules_section.lines.get(n_rules).map_or(doc.end, |l| l.0);
        return Err(error(
            line,
            "[Rules]",
            format!(
                "{} rule lines, but NumRules={n_rules} (line {counted_at})",
                rules_section.lines.len()
            ),
        ));
    }
    Ok(&rules_section.lines)
}

/// A rule line's index form read against the inputs (`n_out` consequent indices, unchecked).
fn rule_line(
    (line, text): (usize, &str),
    i: usize,
    inputs: &[Input],
    n_out: usize,
) -> Result<IndexRule, FlsError> {
    let name = format!("rule {}", i + 1);
    let at = |m: String| error(line, &name, m);
    let r = syntax::rule(text).map_err(at)?;
    let n_in = inputs.len();
    if r.antecedent.len() != n_in {
        return Err(at(format!(
            "{} antecedent indices, one per input ({n_in}) expected",
            r.antecedent.len()
        )));
    }
    if r.consequent.len() != n_out {
        return Err(at(format!(
            "{} consequent indices, one per output ({n_out}) expected",
            r.consequent.len()
        )));
    }
    if !(0.0..=1.0).contains(&r.weight) {
        return Err(at(format!("weight {:?} must be in [0, 1]", r.weight)));
    }
    let connective = match r.connective {
        1 => Connective::And,
        2 => Connective::Or,
        c => return Err(at(format!("connective {c} must be 1 (and) or 2 (or)"))),
    };
    let mut clauses = Vec::new();
    for (j, &k) in r.antecedent.iter().enumerate() {
        if k == 0 {
            continue;
        }
        let sets = inputs[j].sets.len();
        let set = k.unsigned_abs() as usize;
        if set > sets {
            return Err(at(format!(
                "set {k} of input {} ({:?}), which has {sets}",
                j + 1,
                inputs[j].name
            )));
        }
        clauses.push(Clause {
            input: j,
            set: set - 1,
            negated: k < 0,
        });
    }
    if clauses.is_empty() {
        return Err(at(
            "every antecedent index is 0: a rule needs a set".to_owned()
        ));
    }
    Ok(IndexRule {
        line,
        consequents: r.consequent,
        clauses,
        connective,
        weight: r.weight,
    })
}

/// The whole system.
pub fn system(text: &str, format: Format) -> Result<FileSystem, FlsError> {
    let doc: Document<'_> = syntax::document(text)?;
    let sys = doc
        .section("System")
        .ok_or_else(|| error(1, "[System]", "no [System] section"))?;
    // the type first: it decides what the other fields mean
    let mamdani = is_mamdani(sys, format)?;
    let keys = system_keys(format);
    for e in &sys.entries {
        if !keys.contains(&e.key) {
            let hint = if format == Format::Fis
                && (e.key.starts_with("TypeReduction") || e.key == "TypeRedMethod")
            {
                ": a type-2 .fis (MATLAB's sugfistype2) is not read; .t2fis is".to_owned()
            } else {
                format!(": [System] holds {keys:?}")
            };
            return Err(error(
                e.line,
                &field("System", e.key),
                format!("unknown field{hint}"),
            ));
        }
    }
    for key in ["Name", "ImpMethod", "AggMethod", "outputType"] {
        if sys.get(key).is_some() {
            quoted(sys, key)?;
        }
    }
    if let Some(e) = sys.get("Version") {
        syntax::number(e.value).map_err(|m| error(e.line, &field("System", "Version"), m))?;
    }
    let (_, n_in) = count(sys, "NumInputs", 1, MAX_INPUTS)?;
    let (_, n_out) = count(sys, "NumOutputs", 1, MAX_OUTPUTS)?;
    let (rules_line, n_rules) = count(sys, "NumRules", 1, MAX_RULES)?;
    let t_norm = t_norm(sys)?;
    if mamdani {
        mamdani_methods(sys, t_norm)?;
    } else if sys.get("DefuzzMethod").is_some() {
        let (line, d) = quoted(sys, "DefuzzMethod")?;
        if d != "wtaver" {
            return Err(error(
                line,
                &field("System", "DefuzzMethod"),
                format!("{d:?}: only 'wtaver' (the weighted average) is implemented"),
            ));
        }
    }
    let reducer = match (format, sys.get("TypeRedMethod")) {
        (Format::T2fis, Some(_)) => {
            let (line, r) = quoted(sys, "TypeRedMethod")?;
            reducer(&r).map_err(|m| error(line, &field("System", "TypeRedMethod"), m))?
        }
        // the toolbox's default
        (Format::T2fis, None) => Reducer::Km,
        // type-1: every reducer is the weighted average; the exact one
        (Format::Fis, _) => Reducer::Exact,
    };
    // every section is one of those the counts call for
    for s in &doc.sections {
        let ok = match s.name {
            "System" | "Rules" => true,
            n => {
                let num = |p: &str| {
                    n.strip_prefix(p)
                        .filter(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()))
                        .and_then(|d| d.parse::<usize>().ok())
                };
                num("Input").is_some_and(|i| (1..=n_in).contains(&i))
                    || num("Output").is_some_and(|i| (1..=n_out).contains(&i))
            }
        };
        if !ok {
            return Err(s.error(format!(
                "unknown section: the file holds [System], [Input1]..[Input{n_in}], \
                 [Output1]..[Output{n_out}] and [Rules]"
            )));
        }
    }
    let missing = |name: String| error(doc.end, &name, format!("no {name} section"));
    let mut inputs: Vec<Input> = Vec::new();
    let mut input_names: Vec<String> = Vec::new();
    let (mut total_sets, mut grid_sets) = (0, 0);
    for j in 1..=n_in {
        let name = format!("Input{j}");
        let s = doc
            .section(&name)
            .ok_or_else(|| missing(format!("[{name}]")))?;
        let (raw, sets) = input(s, format, &mut total_sets, &mut grid_sets)?;
        let id = identifier(&raw, &format!("input{j}"), &input_names);
        input_names.push(id.clone());
        inputs.push(Input { name: id, sets });
    }
    if mamdani {
        let outputs = (1..=n_out)
            .map(|k| {
                let name = format!("Output{k}");
                let s = doc
                    .section(&name)
                    .ok_or_else(|| missing(format!("[{name}]")))?;
                let (name, sets) = input(s, Format::Fis, &mut 0, &mut 0)?;
                let domain = domain(s)?;
                Ok(Output { name, domain, sets })
            })
            .collect::<Result<Vec<_>, FlsError>>()?;
        let lines = rule_lines(&doc, n_rules, rules_line)?
            .iter()
            .enumerate()
            .map(|(i, &line)| rule_line(line, i, &inputs, n_out))
            .collect::<Result<Vec<_>, _>>()?;
        let m = super::mamdani::read(inputs, outputs, lines, t_norm).map_err(|e| match e {
            e @ FlsError::File { .. } => e,
            e => error(doc.end, "system", e.to_string()),
        })?;
        return Ok(FileSystem::Mamdani(m));
    }
    let mut outputs: Vec<String> = Vec::new();
    let mut consequents: Vec<Vec<Consequent>> = Vec::new();
    for k in 1..=n_out {
        let name = format!("Output{k}");
        let s = doc
            .section(&name)
            .ok_or_else(|| missing(format!("[{name}]")))?;
        let (raw, cons) = output(s, format, n_in)?;
        let taken: Vec<String> = input_names.iter().chain(&outputs).cloned().collect();
        outputs.push(identifier(&raw, &format!("output{k}"), &taken));
        consequents.push(cons);
    }
    let lines = rule_lines(&doc, n_rules, rules_line)?;
    let mut rules = Vec::with_capacity(n_rules);
    for (i, &line) in lines.iter().enumerate() {
        let IndexRule {
            consequents: indices,
            clauses,
            connective,
            weight,
            ..
        } = rule_line(line, i, &inputs, n_out)?;
        let mut cons = Vec::with_capacity(n_out);
        for (o, &k) in indices.iter().enumerate() {
            let mfs = consequents[o].len();
            if k < 1 || k as usize > mfs {
                return Err(error(
                    line.0,
                    &format!("rule {}", i + 1),
                    format!(
                        "consequent {k} of output {} ({:?}) must be in 1..={mfs} (a Sugeno rule \
                         sets every output; 0 and negative indices are Mamdani's)",
                        o + 1,
                        outputs[o]
                    ),
                ));
            }
            cons.push(consequents[o][k as usize - 1].clone());
        }
        rules.push(Rule {
            clauses,
            connective,
            weight,
            consequents: cons,
        });
    }
    Tsk::new(inputs, outputs, rules, t_norm, reducer)
        .map(FileSystem::Tsk)
        .map_err(|e| error(doc.end, "system", e.to_string()))
}
