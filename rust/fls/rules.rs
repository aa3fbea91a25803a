//! Rules of a TSK system and their text form.
//!
//! ```text
//! rule       := "if" condition "then" assignment ("," assignment)* ["with" number]
//! condition  := clause (("and" | "or") clause)*        one connective per rule
//! clause     := input "is" ["not"] set
//! assignment := output "=" sum
//! sum        := ["+" | "-"] product (("+" | "-") product)*
//! product    := coefficient ["*" input] | input
//! coefficient:= number | "[" number "," number "]"    an interval, left <= right
//! ```
//!
//! Keywords are case-insensitive; names are `[A-Za-z_][A-Za-z0-9_.]*`. An input left out of
//! the condition is a don't-care. `then u = -1` is an order-0 consequent,
//! `then u = 0.5 + 2 e - de` (the `*` may be left out) order 1, `then u = [-0.2, 0.1]` an
//! interval one (each coefficient may be an interval). Every rule must assign every output once; the outputs are
//! numbered in the order they first appear. `with w` is the rule's weight in [0, 1], which
//! multiplies both firing degrees (1 by default).
use super::error::FlsError;

/// One clause of a condition: `input is [not] set`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clause {
    /// Index of the input.
    pub input: usize,
    /// Index of the set within the input.
    pub set: usize,
    /// `is not`: the complement `[1 - upper, 1 - lower]`.
    pub negated: bool,
}

/// How the clauses of a rule combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connective {
    /// The t-norm of the system.
    And,
    /// Its dual: the probabilistic sum with the product t-norm, the maximum with the minimum.
    Or,
}

/// A consequent: an interval constant plus interval coefficients times inputs (order 1 if any).
#[derive(Debug, Clone, PartialEq)]
pub struct Consequent {
    /// `[left, right]` constant term.
    pub constant: (f64, f64),
    /// `(input, left, right)`: the coefficient interval of an input, at most one per input.
    pub linear: Vec<(usize, f64, f64)>,
}

impl Consequent {
    /// A crisp constant.
    pub fn constant(c: f64) -> Self {
        Consequent {
            constant: (c, c),
            linear: Vec::new(),
        }
    }

    /// Whether every coefficient is crisp.
    pub fn is_crisp(&self) -> bool {
        self.constant.0 == self.constant.1 && self.linear.iter().all(|&(_, a, b)| a == b)
    }

    /// A crisp consequent's value at `x` ([`Consequent::is_crisp`]): the left end of
    /// [`Consequent::at`], the same bits.
    #[inline]
    pub fn crisp_at(&self, x: &[f64]) -> f64 {
        let mut y = self.constant.0;
        for &(j, a, _) in &self.linear {
            y += a * x[j];
        }
        y
    }

    /// `[left, right]` at the point `x`: the smallest and the largest value of the consequent
    /// over its coefficient intervals (`min(a x, b x)` per input, for any sign of `x`).
    #[inline]
    pub fn at(&self, x: &[f64]) -> (f64, f64) {
        let (mut lo, mut hi) = self.constant;
        for &(j, a, b) in &self.linear {
            let (p, q) = (a * x[j], b * x[j]);
            // a select, not a branch: the order of `p` and `q` changes from point to point
            let (s, t) = if p <= q { (p, q) } else { (q, p) };
            lo += s;
            hi += t;
        }
        (lo, hi)
    }
}

/// A rule: clauses, their connective, a weight and one consequent per output.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The clauses (inputs left out are don't-cares); at least one.
    pub clauses: Vec<Clause>,
    /// How they combine.
    pub connective: Connective,
    /// In [0, 1].
    pub weight: f64,
    /// One per output, in the system's output order.
    pub consequents: Vec<Consequent>,
}

/// The names a rule may use: each input's name and its sets' names.
pub struct Names<'a> {
    /// `(input, [set, ...])` in input order.
    pub inputs: &'a [(String, Vec<String>)],
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Name(String),
    Number(f64),
    Sym(char),
}

fn tokens(text: &str) -> Result<Vec<(usize, Tok)>, String> {
    let mut out = Vec::new();
    let b: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == '_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == '_' || b[i] == '.') {
                i += 1;
            }
            out.push((s, Tok::Name(b[s..i].iter().collect())));
        } else if c.is_ascii_digit() || c == '.' {
            let s = i;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == '.'
                    || b[i] == 'e'
                    || b[i] == 'E'
                    || ((b[i] == '-' || b[i] == '+') && (b[i - 1] == 'e' || b[i - 1] == 'E')))
            {
                i += 1;
            }
            let word: String = b[s..i].iter().collect();
            let v: f64 = word
                .parse()
                .map_err(|_| format!("{word:?} at {s} is not a number"))?;
            out.push((s, Tok::Number(v)));
        } else if "=[],+-*".contains(c) {
            out.push((i, Tok::Sym(c)));
            i += 1;
        } else {
            return Err(format!("unexpected {c:?} at {i}"));
        }
    }
    Ok(out)
}

struct Parser<'a> {
    toks: Vec<(usize, Tok)>,
    pos: usize,
    len: usize,
    names: &'a Names<'a>,
}

fn keyword(t: &Tok, k: &str) -> bool {
    matches!(t, Tok::Name(n) if n.eq_ignore_ascii_case(k))
}

const KEYWORDS: &[&str] = &["if", "then", "is", "not", "and", "or", "with"];

impl Parser<'_> {
    fn at(&self) -> usize {
        self.toks.get(self.pos).map_or(self.len, |t| t.0)
    }

    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.1)
    }

    fn err<T>(&self, what: &str) -> Result<T, String> {
        match self.peek() {
            Some(t) => Err(format!(
                "expected {what} at {}, found {}",
                self.at(),
                show(t)
            )),
            None => Err(format!("expected {what} at the end")),
        }
    }

    fn expect_keyword(&mut self, k: &str) -> Result<(), String> {
        if self.peek().is_some_and(|t| keyword(t, k)) {
            self.pos += 1;
            Ok(())
        } else {
            self.err(&format!("{k:?}"))
        }
    }

    fn name(&mut self, what: &str) -> Result<(usize, String), String> {
        match self.peek() {
            Some(Tok::Name(n)) if !KEYWORDS.iter().any(|k| n.eq_ignore_ascii_case(k)) => {
                let n = n.clone();
                let at = self.at();
                self.pos += 1;
                Ok((at, n))
            }
            _ => self.err(what),
        }
    }

    fn sym(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Sym(c)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn number(&mut self) -> Result<f64, String> {
        let neg = if self.sym('-') {
            true
        } else {
            self.sym('+');
            false
        };
        match self.peek() {
            Some(&Tok::Number(v)) => {
                self.pos += 1;
                Ok(if neg { -v } else { v })
            }
            _ => self.err("a number"),
        }
    }

    fn input(&self, at: usize, name: &str) -> Result<usize, String> {
        self.names
            .inputs
            .iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| {
                let known: Vec<&str> = self.names.inputs.iter().map(|i| i.0.as_str()).collect();
                format!("unknown input {name:?} at {at}: one of {known:?}")
            })
    }

    fn clause(&mut self) -> Result<Clause, String> {
        let (at, name) = self.name("an input")?;
        let input = self.input(at, &name)?;
        self.expect_keyword("is")?;
        let negated = if self.peek().is_some_and(|t| keyword(t, "not")) {
            self.pos += 1;
            true
        } else {
            false
        };
        let (at, set_name) = self.name("a set")?;
        let sets = &self.names.inputs[input].1;
        let set = sets.iter().position(|s| *s == set_name).ok_or_else(|| {
            format!("unknown set {set_name:?} of input {name:?} at {at}: one of {sets:?}")
        })?;
        Ok(Clause {
            input,
            set,
            negated,
        })
    }

    fn coefficient(&mut self) -> Result<(f64, f64), String> {
        if self.sym('[') {
            let a = self.number()?;
            if !self.sym(',') {
                return self.err("\",\"");
            }
            let b = self.number()?;
            if !self.sym(']') {
                return self.err("\"]\"");
            }
            if a.is_nan() || b.is_nan() || a > b {
                return Err(format!("interval [{a:?}, {b:?}] must have left <= right"));
            }
            Ok((a, b))
        } else {
            match self.peek() {
                Some(&Tok::Number(v)) => {
                    self.pos += 1;
                    Ok((v, v))
                }
                _ => self.err("a number or an interval [left, right]"),
            }
        }
    }

    fn sum(&mut self) -> Result<Consequent, String> {
        let mut out = Consequent {
            constant: (0.0, 0.0),
            linear: Vec::new(),
        };
        let mut first = true;
        // the first constant term is taken as it is (so that -0.0 stays -0.0), the next added
        let mut have_constant = false;
        loop {
            let neg = if self.sym('-') {
                true
            } else if self.sym('+') || first {
                false
            } else {
                break;
            };
            first = false;
            let (coef, input) = match self.peek() {
                Some(Tok::Name(_)) => {
                    let (at, n) = self.name("an input")?;
                    ((1.0, 1.0), Some(self.input(at, &n)?))
                }
                _ => {
                    let c = self.coefficient()?;
                    self.sym('*');
                    let input = match self.peek() {
                        Some(Tok::Name(n))
                            if !KEYWORDS.iter().any(|k| n.eq_ignore_ascii_case(k)) =>
                        {
                            let (at, n) = self.name("an input")?;
                            Some(self.input(at, &n)?)
                        }
                        _ => None,
                    };
                    (c, input)
                }
            };
            let (a, b) = if neg { (-coef.1, -coef.0) } else { coef };
            match input {
                None if have_constant => {
                    out.constant.0 += a;
                    out.constant.1 += b;
                }
                None => {
                    out.constant = (a, b);
                    have_constant = true;
                }
                Some(j) => match out.linear.iter_mut().find(|t| t.0 == j) {
                    Some(t) => {
                        t.1 += a;
                        t.2 += b;
                    }
                    None => out.linear.push((j, a, b)),
                },
            }
        }
        // summed in input order, whatever the order of the text (the files write that order)
        out.linear.sort_by_key(|t| t.0);
        let finite = |v: f64| v.is_finite();
        if !(finite(out.constant.0)
            && finite(out.constant.1)
            && out.linear.iter().all(|t| finite(t.1) && finite(t.2)))
        {
            return Err("every coefficient must be finite".into());
        }
        Ok(out)
    }
}

/// `v` in Rust's shortest form that reads back to the same float (`0.1`, `1e-7`).
fn number_text(v: f64) -> String {
    format!("{v:?}")
}

/// `[a, b]`, or `a` when the ends are one value (`-0.0` and `0.0` are told apart).
fn coefficient_text(a: f64, b: f64) -> String {
    if a.to_bits() == b.to_bits() {
        number_text(a)
    } else {
        format!("[{}, {}]", number_text(a), number_text(b))
    }
}

/// A consequent in the grammar: the constant (left out when it is `0.0` and there are
/// terms), then each input's term in input order.
fn consequent_text(c: &Consequent, inputs: &[(String, Vec<String>)]) -> String {
    let mut out = String::new();
    let (a, b) = c.constant;
    let zero = a.to_bits() == 0 && b.to_bits() == 0;
    if !zero || c.linear.is_empty() {
        out.push_str(&coefficient_text(a, b));
    }
    for &(j, a, b) in &c.linear {
        let name = &inputs[j].0;
        let crisp_negative = a.to_bits() == b.to_bits() && a.is_sign_negative();
        let term = if crisp_negative {
            format!("- {} {name}", number_text(-a))
        } else {
            format!("+ {} {name}", coefficient_text(a, b))
        };
        if out.is_empty() {
            // a leading "+" is allowed; a leading "- x" negates like any other
            out.push_str(&term);
        } else {
            out.push(' ');
            out.push_str(&term);
        }
    }
    out
}

/// A rule as text that [`parse`] reads back into the same rule, bit for bit: every number in
/// its shortest form that reads back to the same float, the terms of a consequent in input
/// order, the weight written when it is not 1. `names` are the inputs' and their sets'
/// names, `outputs` the output names; both must be names of the grammar.
pub fn render(rule: &Rule, names: &Names<'_>, outputs: &[String]) -> String {
    let inputs = names.inputs;
    let then: Vec<String> = rule
        .consequents
        .iter()
        .zip(outputs)
        .map(|(c, o)| format!("{o} = {}", consequent_text(c, inputs)))
        .collect();
    rule_text(&rule.clauses, rule.connective, rule.weight, inputs, &then)
}

/// `if <clauses> then <then> [with w]`.
fn rule_text(
    clauses: &[Clause],
    connective: Connective,
    weight: f64,
    inputs: &[(String, Vec<String>)],
    then: &[String],
) -> String {
    let clauses: Vec<String> = clauses
        .iter()
        .map(|c| {
            let (input, sets) = &inputs[c.input];
            let not = if c.negated { "not " } else { "" };
            format!("{input} is {not}{}", sets[c.set])
        })
        .collect();
    let joint = match connective {
        Connective::And => " and ",
        Connective::Or => " or ",
    };
    let mut text = format!("if {} then {}", clauses.join(joint), then.join(", "));
    if weight.to_bits() != 1f64.to_bits() {
        text.push_str(&format!(" with {}", number_text(weight)));
    }
    text
}

/// Whether `name` is a name of the grammar: `[A-Za-z_][A-Za-z0-9_.]*`, not a keyword.
pub fn is_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
        && !KEYWORDS.iter().any(|k| name.eq_ignore_ascii_case(k))
}

fn show(t: &Tok) -> String {
    match t {
        Tok::Name(n) => format!("{n:?}"),
        Tok::Number(v) => format!("{v:?}"),
        Tok::Sym(c) => format!("{:?}", c.to_string()),
    }
}

/// A rule as parsed, its assignments by output name.
struct Parsed {
    clauses: Vec<Clause>,
    connective: Connective,
    weight: f64,
    assignments: Vec<(String, Consequent)>,
}

fn parse_one(text: &str, names: &Names<'_>) -> Result<Parsed, String> {
    let mut p = Parser::new(text, names)?;
    let (clauses, connective) = p.condition()?;
    let mut assignments: Vec<(String, Consequent)> = Vec::new();
    loop {
        let (at, out) = p.name("an output")?;
        if names.inputs.iter().any(|(n, _)| *n == out) {
            return Err(format!("{out:?} at {at} is an input, not an output"));
        }
        if assignments.iter().any(|(n, _)| *n == out) {
            return Err(format!("output {out:?} assigned twice (at {at})"));
        }
        if !p.sym('=') {
            return p.err("\"=\"");
        }
        assignments.push((out, p.sum()?));
        if !p.sym(',') {
            break;
        }
    }
    let weight = p.weight()?;
    Ok(Parsed {
        clauses,
        connective,
        weight,
        assignments,
    })
}

impl<'a> Parser<'a> {
    /// A parser at the start of `text`.
    fn new(text: &str, names: &'a Names<'a>) -> Result<Self, String> {
        Ok(Parser {
            toks: tokens(text)?,
            pos: 0,
            len: text.chars().count(),
            names,
        })
    }

    /// `"if" condition "then"`: the clauses and their connective (`and` for one clause).
    fn condition(&mut self) -> Result<(Vec<Clause>, Connective), String> {
        self.expect_keyword("if")?;
        let mut clauses = vec![self.clause()?];
        let mut connective = None;
        loop {
            let c = match self.peek() {
                Some(t) if keyword(t, "and") => Connective::And,
                Some(t) if keyword(t, "or") => Connective::Or,
                _ => break,
            };
            if connective.is_some_and(|k| k != c) {
                return Err(format!(
                    "\"and\" and \"or\" mixed at {}: one connective per rule",
                    self.at()
                ));
            }
            connective = Some(c);
            self.pos += 1;
            clauses.push(self.clause()?);
        }
        self.expect_keyword("then")?;
        Ok((clauses, connective.unwrap_or(Connective::And)))
    }

    /// `["with" number]` and the end of the rule: the weight (1 by default).
    fn weight(&mut self) -> Result<f64, String> {
        let mut weight = 1.0;
        if self.peek().is_some_and(|t| keyword(t, "with")) {
            self.pos += 1;
            weight = self.number()?;
            if !(0.0..=1.0).contains(&weight) {
                return Err(format!("weight {weight:?} must be in [0, 1]"));
            }
        }
        if self.peek().is_some() {
            return self.err("the end of the rule");
        }
        Ok(weight)
    }
}

/// A Mamdani rule: clauses, their connective, a weight and, per output it names, one of that
/// output's sets (`then u is HIGH`); an output it leaves out gets nothing from it.
#[derive(Debug, Clone, PartialEq)]
pub struct SetRule {
    /// The clauses (inputs left out are don't-cares); at least one.
    pub clauses: Vec<Clause>,
    /// How they combine.
    pub connective: Connective,
    /// In [0, 1].
    pub weight: f64,
    /// `(output, set)` indices, at most one per output, at least one.
    pub consequents: Vec<(usize, usize)>,
}

/// Parse Mamdani rules (`if e is N and de is Z then u is NEG, v is POS with 0.5`: the
/// grammar above with `assignment := output "is" set`) against the inputs' and the outputs'
/// names. A rule that does not parse or names an unknown input, output or set is a
/// [`FlsError::Rule`] naming it and the place.
pub fn parse_set_rules(
    texts: &[&str],
    names: &Names<'_>,
    outputs: &Names<'_>,
) -> Result<Vec<SetRule>, FlsError> {
    texts
        .iter()
        .enumerate()
        .map(|(i, text)| {
            parse_set_rule(text, names, outputs).map_err(|message| FlsError::Rule {
                index: i,
                text: (*text).to_owned(),
                message,
            })
        })
        .collect()
}

fn parse_set_rule(text: &str, names: &Names<'_>, outputs: &Names<'_>) -> Result<SetRule, String> {
    let mut p = Parser::new(text, names)?;
    let (clauses, connective) = p.condition()?;
    let mut consequents: Vec<(usize, usize)> = Vec::new();
    loop {
        let (at, out) = p.name("an output")?;
        let Some(o) = outputs.inputs.iter().position(|(n, _)| *n == out) else {
            let known: Vec<&str> = outputs.inputs.iter().map(|(n, _)| n.as_str()).collect();
            return Err(format!(
                "unknown output {out:?} at {at} (outputs: {known:?})"
            ));
        };
        if consequents.iter().any(|&(k, _)| k == o) {
            return Err(format!("output {out:?} assigned twice (at {at})"));
        }
        p.expect_keyword("is")?;
        let (at, set) = p.name("a set")?;
        let sets = &outputs.inputs[o].1;
        let Some(k) = sets.iter().position(|n| *n == set) else {
            return Err(format!(
                "unknown set {set:?} of output {out:?} at {at} (sets: {sets:?})"
            ));
        };
        consequents.push((o, k));
        if !p.sym(',') {
            break;
        }
    }
    let weight = p.weight()?;
    Ok(SetRule {
        clauses,
        connective,
        weight,
        consequents,
    })
}

/// A Mamdani rule as text that [`parse_set_rules`] reads back into the same rule.
pub fn render_set_rule(rule: &SetRule, names: &Names<'_>, outputs: &Names<'_>) -> String {
    let then: Vec<String> = rule
        .consequents
        .iter()
        .map(|&(o, k)| format!("{} is {}", outputs.inputs[o].0, outputs.inputs[o].1[k]))
        .collect();
    rule_text(
        &rule.clauses,
        rule.connective,
        rule.weight,
        names.inputs,
        &then,
    )
}

/// Parse rules against the inputs' names; returns the rules and the output names (in order of
/// first appearance). A rule that does not parse, names an unknown input or set, or leaves an
/// output unassigned is a [`FlsError::Rule`] naming it and the place.
pub fn parse(texts: &[&str], names: &Names<'_>) -> Result<(Vec<Rule>, Vec<String>), FlsError> {
    let rule_error = |index: usize, message: String| FlsError::Rule {
        index,
        text: texts[index].to_owned(),
        message,
    };
    let mut parsed = Vec::with_capacity(texts.len());
    let mut outputs: Vec<String> = Vec::new();
    for (i, t) in texts.iter().enumerate() {
        let p = parse_one(t, names).map_err(|m| rule_error(i, m))?;
        for (o, _) in &p.assignments {
            if !outputs.contains(o) {
                outputs.push(o.clone());
            }
        }
        parsed.push(p);
    }
    let mut rules = Vec::with_capacity(parsed.len());
    for (i, p) in parsed.into_iter().enumerate() {
        let mut consequents = Vec::with_capacity(outputs.len());
        for o in &outputs {
            match p.assignments.iter().find(|(n, _)| n == o) {
                Some((_, c)) => consequents.push(c.clone()),
                None => return Err(rule_error(i, format!("assigns no value to output {o:?}"))),
            }
        }
        rules.push(Rule {
            clauses: p.clauses,
            connective: p.connective,
            weight: p.weight,
            consequents,
        });
    }
    Ok((rules, outputs))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<(String, Vec<String>)> {
        let sets = vec!["N".to_owned(), "Z".to_owned(), "P".to_owned()];
        vec![("e".to_owned(), sets.clone()), ("de".to_owned(), sets)]
    }

    #[test]
    fn the_grammar_reads_every_form() {
        let n = names();
        let names = Names { inputs: &n };
        let (rules, outputs) = parse(
            &[
                "if e is N and de is not P then u = -1",
                "IF e is Z or de is Z THEN u = [-0.2, 0.1] with 0.5",
                "if de is P then u = 0.5 + 2 e - de",
                "if e is P then u = [0, 1]*e - 1e-1",
            ],
            &names,
        )
        .unwrap();
        assert_eq!(outputs, ["u"]);
        assert_eq!(rules[0].clauses.len(), 2);
        assert!(rules[0].clauses[1].negated && rules[0].clauses[1].set == 2);
        assert_eq!(rules[0].consequents[0], Consequent::constant(-1.0));
        assert_eq!(rules[1].connective, Connective::Or);
        assert_eq!(rules[1].weight, 0.5);
        assert_eq!(rules[1].consequents[0].constant, (-0.2, 0.1));
        assert_eq!(
            rules[2].clauses,
            vec![Clause {
                input: 1,
                set: 2,
                negated: false
            }]
        );
        assert_eq!(
            rules[2].consequents[0].linear,
            vec![(0, 2.0, 2.0), (1, -1.0, -1.0)]
        );
        assert_eq!(rules[2].consequents[0].at(&[1.0, 3.0]), (-0.5, -0.5));
        // an interval coefficient times a negative input swaps its ends
        assert_eq!(rules[3].consequents[0].at(&[-2.0, 0.0]), (-2.1, -0.1));
    }

    #[test]
    fn bad_rules_name_themselves_and_the_place() {
        let n = names();
        let names = Names { inputs: &n };
        for (text, needle) in [
            ("if e is Q then u = 1", "unknown set \"Q\""),
            ("if x is N then u = 1", "unknown input \"x\""),
            ("if e is N and de is N or e is P then u = 1", "mixed"),
            ("if e is N then u = [1, 0]", "left <= right"),
            ("if e is N then u = 1 with 2", "[0, 1]"),
            ("if e is N u = 1", "\"then\""),
            ("if e is N then u = 1 v", "unknown input \"v\""),
            ("if e is N then u = 1 with 0.5 e", "end of the rule"),
            ("if e is N then e = 1", "is an input"),
            ("if e is N then u = 1, u = 2", "twice"),
        ] {
            let e = parse(&[text], &names).unwrap_err();
            let m = e.to_string();
            assert!(m.contains(needle) && m.contains("rules[0]"), "{text}: {m}");
        }
        let e = parse(&["if e is N then u = 1", "if e is Z then v = 1"], &names).unwrap_err();
        assert!(matches!(e, FlsError::Rule { index: 0, .. }), "{e}");
    }
}
