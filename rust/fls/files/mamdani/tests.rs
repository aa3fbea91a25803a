//! Mamdani `.fis` files against MATLAB's type-1 algorithm written out here, round trips, and
//! every field this reading refuses.
use super::super::{read, FileSystem, Format};
use super::{write, MATLAB_POINTS};
use crate::fls::mamdani::Method;
use crate::fls::reducers::Reducer;
use crate::fls::system::TNorm;
use crate::fls::{FlsError, Mamdani};

const TIPPER: &str = include_str!("../../../../tests/data/tipper.fis");

fn mamdani(text: &str) -> Mamdani {
    match read(text.as_bytes(), Format::Fis) {
        Ok(FileSystem::Mamdani(m)) => m,
        other => panic!("expected a Mamdani system, got {other:?}"),
    }
}

fn file_error(text: &str) -> (usize, String, String) {
    super::super::tests::file_error(text, Format::Fis)
}

fn gauss(x: f64, sigma: f64, c: f64) -> f64 {
    (-(x - c) * (x - c) / (2.0 * sigma * sigma)).exp()
}

fn trap(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    let up = if b > a { (x - a) / (b - a) } else { 1.0 };
    let down = if d > c { (d - x) / (d - c) } else { 1.0 };
    up.min(1.0).min(down).max(0.0)
}

fn tri(x: f64, a: f64, b: f64, c: f64) -> f64 {
    trap(x, a, b, b, c)
}

fn gbell(x: f64, a: f64, b: f64, c: f64) -> f64 {
    1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b))
}

/// MATLAB's type-1 Mamdani evaluation of `tipper.fis` at `(service, food)`: min for `and`,
/// max for `or`, `1 - mu` for `not`, firing times weight, min implication, max aggregation,
/// the centroid over 101 samples of each output's range.
fn matlab_tipper(service: f64, food: f64) -> [f64; 2] {
    let s = [
        gauss(service, 1.5, 0.0),
        gauss(service, 1.5, 5.0),
        gauss(service, 1.5, 10.0),
    ];
    let f = [
        trap(food, -2.0, 0.0, 1.0, 3.0),
        trap(food, 7.0, 9.0, 10.0, 12.0),
    ];
    // (firing, tip set, speed set), 0 for none
    let rules = [
        (s[0].max(f[0]), 1, 1),
        (s[1], 2, 0),
        (s[2].max(f[1]), 3, 2),
        (0.5 * (1.0 - s[0]), 0, 2),
    ];
    let tip = |k: usize, y: f64| match k {
        1 => tri(y, 0.0, 5.0, 10.0),
        2 => tri(y, 10.0, 15.0, 20.0),
        _ => tri(y, 20.0, 25.0, 30.0),
    };
    let speed = |k: usize, y: f64| match k {
        1 => trap(y, -1.0, 0.0, 0.3, 0.6),
        _ => gbell(y, 0.2, 2.0, 1.0),
    };
    let centroid = |lo: f64, hi: f64, which: usize| {
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..101 {
            let y = lo + k as f64 * (hi - lo) / 100.0;
            let mut mu: f64 = 0.0;
            for &(w, t, v) in &rules {
                let set = if which == 0 { t } else { v };
                if set > 0 {
                    let m = if which == 0 {
                        tip(set, y)
                    } else {
                        speed(set, y)
                    };
                    mu = mu.max(w.min(m));
                }
            }
            num += y * mu;
            den += mu;
        }
        num / den
    };
    [centroid(0.0, 30.0, 0), centroid(0.0, 1.0, 1)]
}

#[test]
fn a_mamdani_fis_reads_and_gives_matlabs_centroid() {
    let m = mamdani(TIPPER);
    assert_eq!(m.inputs().len(), 2);
    let names: Vec<&str> = m.outputs().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["tip", "speed"]);
    assert_eq!(m.outputs()[0].domain, (0.0, 30.0));
    assert_eq!(m.rules().len(), 4);
    assert_eq!(m.t_norm(), TNorm::Min);
    assert_eq!(m.method(), Method::Centroid);
    assert_eq!(m.points(), MATLAB_POINTS);
    assert_eq!(m.reducer(), Reducer::Exact);
    // the rule that leaves the tip out, with its weight and its "not"
    assert_eq!(
        m.rule_texts()[3],
        "if service is not poor then speed is fast with 0.5"
    );
    let mut worst: f64 = 0.0;
    for i in 0..=20 {
        for j in 0..=20 {
            let (s, f) = (i as f64 * 0.5, j as f64 * 0.5);
            let want = matlab_tipper(s, f);
            let got = m.evaluate(&[s, f], Reducer::Exact).unwrap();
            for (o, scale) in [(0, 30.0), (1, 1.0)] {
                let (l, r, y) = got[o];
                // type-1 sets: the interval is a point
                assert!((r - l).abs() <= 1e-13 * scale, "{s} {f}: {l} {r}");
                worst = worst.max((y - want[o]).abs() / scale);
            }
        }
    }
    assert!(worst <= 1e-13, "{worst:e}");
}

#[test]
fn a_mamdani_system_writes_and_reads_back_the_same_bits() {
    let a = mamdani(TIPPER);
    let text = write(&a).unwrap();
    let b = mamdani(&text);
    assert_eq!(a, b);
    assert_eq!(write(&b).unwrap(), text);
    for x in [[0.0, 0.0], [2.5, 7.5], [10.0, 10.0], [4.2, 1.1]] {
        assert_eq!(
            format!("{:?}", a.evaluate(&x, Reducer::Exact).unwrap()),
            format!("{:?}", b.evaluate(&x, Reducer::Exact).unwrap())
        );
    }
    // MATLAB's default when Type is left out
    let untyped = TIPPER.replacen("Type='mamdani'\n", "", 1);
    assert_eq!(mamdani(&untyped), a);
    // the min/max defaults of the methods left out
    let mut bare = TIPPER.to_owned();
    for line in [
        "AndMethod='min'\n",
        "OrMethod='max'\n",
        "ImpMethod='min'\n",
        "AggMethod='max'\n",
        "DefuzzMethod='centroid'\n",
    ] {
        bare = bare.replacen(line, "", 1);
    }
    assert_eq!(mamdani(&bare), a);
    // the product pair, with its implication
    let prod = TIPPER
        .replacen("AndMethod='min'", "AndMethod='prod'", 1)
        .replacen("OrMethod='max'", "OrMethod='probor'", 1)
        .replacen("ImpMethod='min'", "ImpMethod='prod'", 1);
    let p = mamdani(&prod);
    assert_eq!(p.t_norm(), TNorm::Product);
    assert_eq!(mamdani(&write(&p).unwrap()), p);
}

#[test]
fn what_a_mamdani_file_cannot_mean_here_is_refused_naming_the_line_and_the_field() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "ImpMethod='min'",
            "ImpMethod='prod'",
            "[System] ImpMethod",
            "t-norm of AndMethod",
        ),
        (
            "AggMethod='max'",
            "AggMethod='sum'",
            "[System] AggMethod",
            "only 'max'",
        ),
        (
            "DefuzzMethod='centroid'",
            "DefuzzMethod='bisector'",
            "[System] DefuzzMethod",
            "only 'centroid'",
        ),
        (
            "Type='mamdani'",
            "Type='fuzzy'",
            "[System] Type",
            "'mamdani'",
        ),
        (
            "-1 0, 0 2 (0.5) : 1",
            "-1 0, 0 -2 (0.5) : 1",
            "rule 4",
            "negated consequent",
        ),
        (
            "-1 0, 0 2 (0.5) : 1",
            "-1 0, 0 3 (0.5) : 1",
            "rule 4",
            "0..=2",
        ),
        (
            "-1 0, 0 2 (0.5) : 1",
            "-1 0, 0 0 (0.5) : 1",
            "rule 4",
            "needs a consequent",
        ),
        (
            "-1 0, 0 2 (0.5) : 1",
            "0 0, 0 2 (0.5) : 1",
            "rule 4",
            "needs a set",
        ),
        (
            "Range=[0 30]",
            "Range=[30 30]",
            "[Output1] Range",
            "lo < hi",
        ),
        (
            "MF1='cheap':'trimf',[0 5 10]",
            "MF1='cheap':'constant',[5]",
            "[Output1] MF1",
            "unknown MF type",
        ),
        (
            "MF1='cheap':'trimf',[0 5 10]",
            "MF1='cheap':'trimf',[40 45 50]",
            "system",
            "cheap",
        ),
        // no rule names the speed any more
        ("1 1, 1 1 (1) : 2", "1 1, 1 0 (1) : 2", "system", "speed"),
    ];
    for &(find, replace, field, word) in cases {
        assert!(TIPPER.contains(find), "{find:?}");
        let mut text = TIPPER.replacen(find, replace, 1);
        if replace == "1 1, 1 0 (1) : 2" {
            text = text
                .replacen("3 2, 3 2 (1) : 2", "3 2, 3 0 (1) : 2", 1)
                .replacen("-1 0, 0 2 (0.5) : 1", "-1 0, 1 0 (0.5) : 1", 1);
        }
        let (line, f, message) = file_error(&text);
        assert_eq!(f, field, "{find:?} -> {replace:?}: line {line}: {message}");
        assert!(message.contains(word), "{find:?} -> {replace:?}: {message}");
        // the line named is the line changed
        if field != "system" {
            let at = text.lines().position(|l| l.contains(replace)).unwrap();
            assert_eq!(line, at + 1, "{find:?} -> {replace:?}");
        }
    }
    // a Mamdani .t2fis is not read
    let (_, f, message) = super::super::tests::file_error(TIPPER, Format::T2fis);
    assert_eq!(f, "[System] Type");
    assert!(message.contains("not supported in .t2fis"), "{message}");
}

#[test]
fn what_a_mamdani_fis_cannot_hold_is_refused_by_name() {
    let m = mamdani(TIPPER);
    let rebuilt = |method: Method, points: usize| {
        Mamdani::from_text(
            m.inputs().to_vec(),
            m.outputs().to_vec(),
            &m.rule_texts()
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            m.t_norm(),
            Reducer::Exact,
            method,
            points,
        )
        .unwrap()
    };
    assert_eq!(rebuilt(Method::Centroid, MATLAB_POINTS), m);
    for (sys, what, word) in [
        (
            rebuilt(Method::CentreOfSets, MATLAB_POINTS),
            "method",
            "centroid",
        ),
        (rebuilt(Method::Height, MATLAB_POINTS), "method", "centroid"),
        (rebuilt(Method::Centroid, 1001), "points", "101"),
    ] {
        match write(&sys) {
            Err(FlsError::Unwritable {
                what: w, message, ..
            }) => {
                assert_eq!(w, what);
                assert!(message.contains(word), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
    match FileSystem::Mamdani(m).write(Format::T2fis) {
        Err(FlsError::Unwritable { message, .. }) => assert!(message.contains("Sugeno")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn built_rules_are_checked_against_the_outputs() {
    use crate::fls::rules::{Clause, Connective, SetRule};
    let m = mamdani(TIPPER);
    let rule = |consequents: Vec<(usize, usize)>| SetRule {
        clauses: vec![Clause {
            input: 0,
            set: 0,
            negated: false,
        }],
        connective: Connective::And,
        weight: 1.0,
        consequents,
    };
    let build = |extra: SetRule| {
        let mut rules = m.rules().to_vec();
        rules.push(extra);
        Mamdani::new(
            m.inputs().to_vec(),
            m.outputs().to_vec(),
            rules,
            TNorm::Min,
            Reducer::Exact,
            Method::Centroid,
            101,
        )
    };
    assert!(build(rule(vec![(0, 2), (1, 0)])).is_ok());
    for (bad, word) in [
        (rule(vec![]), "at least one consequent"),
        (rule(vec![(2, 0)]), "existing outputs"),
        (rule(vec![(1, 2)]), "existing outputs"),
        (
            rule(vec![(0, 0), (0, 1)]),
            "at most one consequent per output",
        ),
    ] {
        let e = build(bad).unwrap_err().to_string();
        assert!(e.contains("rules[4]") && e.contains(word), "{e}");
    }
}
