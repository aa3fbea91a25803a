//! The file formats against hand computations, the paper's system, writing and reading back, every
//! broken-file case and a fuzz target (random bytes and mutations of valid files).
use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::*;
use crate::fls::reducers::Reducer;
use crate::fls::sets::{It2Set, Mf, Shape};
use crate::fls::system::{Input, TNorm};
use crate::fuzzy::{Fou, FuzzySystem};

const PD: &str = include_str!("../../../tests/data/it2_pd.t2fis");
const TIPPER: &str = include_str!("../../../tests/data/tipper.fis");

/// The Sugeno system of a file (these tests' files are Sugeno's but for the Mamdani ones).
fn read(bytes: &[u8], format: Format) -> Result<Tsk, FlsError> {
    super::read(bytes, format).map(|s| match s {
        FileSystem::Tsk(t) => t,
        FileSystem::Mamdani(m) => panic!("a Mamdani system: {m:?}"),
    })
}

const TSK1: &str = include_str!("../../../tests/data/tsk1.fis");

fn tri(x: f64, a: f64, b: f64, c: f64) -> f64 {
    if x <= a || x >= c {
        0.0
    } else if x <= b {
        (x - a) / (b - a)
    } else {
        (c - x) / (c - b)
    }
}

/// The type-reduced interval by its definition: the least and the largest weighted mean over
/// every choice of each rule's degree in its interval (the extremes are at the ends).
fn brute(f: &[(f64, f64)], c: &[(f64, f64)]) -> (f64, f64) {
    let n = f.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for mask in 0..1u32 << n {
        let w: Vec<f64> = (0..n)
            .map(|i| if mask >> i & 1 == 1 { f[i].1 } else { f[i].0 })
            .collect();
        let s: f64 = w.iter().sum();
        if s == 0.0 {
            continue;
        }
        let l: f64 = w.iter().zip(c).map(|(w, c)| w * c.0).sum::<f64>() / s;
        let r: f64 = w.iter().zip(c).map(|(w, c)| w * c.1).sum::<f64>() / s;
        lo = lo.min(l);
        hi = hi.max(r);
    }
    (lo, hi)
}

#[test]
fn the_toolbox_style_example_reads_and_gives_the_hand_computed_interval() {
    let sys = read(PD.as_bytes(), Format::T2fis).unwrap();
    assert_eq!(sys.reducer(), Reducer::Km);
    assert_eq!(sys.inputs()[0].name, "e");
    assert_eq!(sys.outputs(), ["u"]);
    let (e, de) = (0.3, -0.2);
    // the file's triangles, (upper, lower) of N, Z, P of each input
    let me = [
        (tri(e, -2.0, -1.0, 0.2), 0.6 * tri(e, -1.5, -1.0, -0.2)),
        (tri(e, -0.8, 0.0, 0.8), 0.8 * tri(e, -0.4, 0.0, 0.4)),
        (tri(e, -0.2, 1.0, 2.0), 0.6 * tri(e, 0.2, 1.0, 1.5)),
    ];
    let md = [
        (tri(de, -2.0, -1.0, 0.1), 0.5 * tri(de, -1.8, -1.0, -0.3)),
        (tri(de, -1.0, 0.0, 1.0), 0.9 * tri(de, -0.5, 0.0, 0.5)),
        (tri(de, -0.1, 1.0, 2.0), 0.5 * tri(de, 0.3, 1.0, 1.8)),
    ];
    let cons = [
        (-1.0, -0.9),
        (-0.6, -0.4),
        (-0.05, 0.05),
        (0.4, 0.6),
        (0.9, 1.0),
    ];
    let mut f = Vec::new();
    let mut c = Vec::new();
    for (i, mi) in me.iter().enumerate() {
        for (j, mj) in md.iter().enumerate() {
            f.push((mi.1 * mj.1, mi.0 * mj.0));
            c.push(cons[i + j]);
        }
    }
    let (yl, yr) = brute(&f, &c);
    let got = sys.evaluate(&[e, de], Reducer::Exact).unwrap()[0];
    assert!(
        (got.0 - yl).abs() < 1e-12 && (got.1 - yr).abs() < 1e-12,
        "{got:?} vs {yl}, {yr}"
    );
    let km = sys.evaluate(&[e, de], Reducer::Km).unwrap()[0];
    assert!((km.2 - (yl + yr) / 2.0).abs() < 1e-12);
}

#[test]
fn the_fis_example_gives_the_hand_computed_output() {
    let sys = read(TSK1.as_bytes(), Format::Fis).unwrap();
    assert_eq!(sys.reducer(), Reducer::Exact);
    let (s, food): (f64, f64) = (5.0, 5.0);
    let p = (-(s * s) / (2.0 * 1.5 * 1.5)).exp();
    // rule 1: poor or rancid (rancid is 0 at 5); rule 2: not poor, weight 0.5, output
    // 1 * s + 0.5 * food + 10; rule 3: good and delicious (delicious is 0 at 5)
    let (w1, w2) = (p, 0.5 * (1.0 - p));
    let want = (w1 * 5.0 + w2 * (s + 0.5 * food + 10.0)) / (w1 + w2);
    let got = sys.evaluate(&[s, food], Reducer::Exact).unwrap()[0].2;
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
}

/// Table I of the seed paper over shoulders N, Z, P with lower = alpha * upper.
fn table1(a1: f64, a2: f64) -> Tsk {
    let inf = f64::INFINITY;
    let npz = |alpha: f64| -> Vec<(String, It2Set)> {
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
    };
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
fn the_papers_system_written_and_read_gives_the_fuzzy_cores_bits() {
    for (format, (a1, a2)) in [
        (Format::T2fis, (0.5, 0.5)),
        (Format::T2fis, (0.2, 0.9)),
        (Format::Fis, (1.0, 1.0)),
    ] {
        let text = write(&table1(a1, a2), format).unwrap();
        let sys = read(text.as_bytes(), format).unwrap();
        let core = FuzzySystem::table1(Fou::new(a1, a2).unwrap());
        for i in -60..=60 {
            for j in -60..=60 {
                let (x, y) = (i as f64 / 50.0, j as f64 / 50.0);
                let got = sys.evaluate(&[x, y], Reducer::Exact).unwrap()[0];
                assert_eq!(
                    got.2.to_bits(),
                    core.evaluate(x, y).to_bits(),
                    "{format:?} ({x}, {y})"
                );
            }
        }
    }
}

fn same_outputs(a: &Tsk, b: &Tsk) {
    assert_eq!(a.reducer(), b.reducer());
    let d = a.inputs().len();
    for p in 0..200 {
        let x: Vec<f64> = (0..d)
            .map(|j| ((p * 7 + j * 13) % 41) as f64 / 10.0 - 2.0)
            .collect();
        let (ra, rb) = (a.evaluate(&x, a.reducer()), b.evaluate(&x, b.reducer()));
        match (ra, rb) {
            (Ok(u), Ok(v)) => {
                for (u, v) in u.iter().zip(&v) {
                    assert_eq!(
                        (u.0.to_bits(), u.1.to_bits(), u.2.to_bits()),
                        (v.0.to_bits(), v.1.to_bits(), v.2.to_bits()),
                        "{x:?}"
                    );
                }
            }
            (Err(u), Err(v)) => assert_eq!(u, v),
            (u, v) => panic!("{x:?}: {u:?} vs {v:?}"),
        }
    }
}

#[test]
fn read_write_read_keeps_every_bit_and_the_text() {
    for (text, format) in [(PD, Format::T2fis), (TSK1, Format::Fis)] {
        let a = read(text.as_bytes(), format).unwrap();
        let written = write(&a, format).unwrap();
        let b = read(written.as_bytes(), format).unwrap();
        same_outputs(&a, &b);
        assert_eq!(write(&b, format).unwrap(), written);
    }
    // a type-1 .fis system is also a .t2fis one
    let a = read(TSK1.as_bytes(), Format::Fis).unwrap();
    let b = read(write(&a, Format::T2fis).unwrap().as_bytes(), Format::T2fis).unwrap();
    same_outputs(&a, &b);
    // every reducer's name
    for red in ["exact", "km", "ekm", "iasc", "eiasc", "wm", "nt"] {
        let r: Reducer = red.parse().unwrap();
        let sys = table1(0.5, 0.7);
        let sys = Tsk::new(
            sys.inputs().to_vec(),
            sys.outputs().to_vec(),
            sys.rules().to_vec(),
            TNorm::Min,
            r,
        )
        .unwrap();
        let back = read(
            write(&sys, Format::T2fis).unwrap().as_bytes(),
            Format::T2fis,
        )
        .unwrap();
        assert_eq!(back.reducer(), r);
        assert_eq!(back.t_norm(), TNorm::Min);
    }
    let bmm = Reducer::bmm(0.9, 0.3).unwrap();
    let sys = table1(0.5, 0.7);
    let sys = Tsk::new(
        sys.inputs().to_vec(),
        sys.outputs().to_vec(),
        sys.rules().to_vec(),
        TNorm::Product,
        bmm,
    )
    .unwrap();
    let text = write(&sys, Format::T2fis).unwrap();
    assert!(text.contains("TypeRedMethod='BMM(0.9,0.3)'"), "{text}");
    assert_eq!(read(text.as_bytes(), Format::T2fis).unwrap().reducer(), bmm);
}

/// The line, field and message of the file error `text` gives (shared with the Mamdani tests).
pub(super) fn file_error(text: &str, format: Format) -> (usize, String, String) {
    match read(text.as_bytes(), format) {
        Err(FlsError::File {
            line,
            field,
            message,
        }) => (line, field, message),
        other => panic!("expected a file error, got {other:?} for\n{text}"),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    1 + text
        .lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} not in the file"))
}

#[test]
fn every_broken_file_names_its_line_and_field() {
    let cases: &[(&str, &str, &str, &str)] = &[
        // (find, replace with, field, a word of the message)
        (
            "NumMFs=3\nMF1U='N':'trimf',[-2 -1 0.2 1]",
            "NumMFs=4\nMF1U='N':'trimf',[-2 -1 0.2 1]",
            "[Input1] MF4U",
            "no MF4U",
        ),
        (
            "'trimf',[-0.8 0 0.8 1]",
            "'spline',[-0.8 0 0.8 1]",
            "[Input1] MF2U",
            "unknown MF type",
        ),
        (
            "'trimf',[-0.8 0 0.8 1]",
            "'pimf',[-0.8 0 0.8 1]",
            "[Input1] MF2U",
            "not implemented",
        ),
        (
            "'trimf',[-0.8 0 0.8 1]",
            "'trimf',[-0.8 0 0.8]",
            "[Input1] MF2U",
            "4 numbers",
        ),
        (
            "'trimf',[-0.8 0 0.8 1]",
            "'trimf',[-0.8 zero 0.8 1]",
            "[Input1] MF2U",
            "not a number",
        ),
        (
            "'trimf',[-0.8 0 0.8 1]",
            "'trimf',[-0.8 NaN 0.8 1]",
            "[Input1] MF2U",
            "not a number",
        ),
        (
            "'trimf',[-0.4 0 0.4 0.8]",
            "'trimf',[-0.9 0 0.4 0.8]",
            "[Input1] MF2L",
            "must not exceed the upper MF",
        ),
        (
            "'trimf',[-0.4 0 0.4 0.8]",
            "'trimf',[-0.4 0 0.4 1.5]",
            "[Input1] MF2L",
            "height",
        ),
        (
            "'trimf',[-0.8 0 0.8 1]",
            "'trimf',[0.8 0 -0.8 1]",
            "[Input1] MF2U",
            "a <= b <= c",
        ),
        ("2 2, 3 (1) : 1", "2 4, 3 (1) : 1", "rule 5", "has 3"),
        ("2 2, 3 (1) : 1", "2 2, 6 (1) : 1", "rule 5", "1..=5"),
        ("2 2, 3 (1) : 1", "2 2, 0 (1) : 1", "rule 5", "Mamdani"),
        ("2 2, 3 (1) : 1", "0 0, 3 (1) : 1", "rule 5", "needs a set"),
        (
            "2 2, 3 (1) : 1",
            "2 2 1, 3 (1) : 1",
            "rule 5",
            "3 antecedent",
        ),
        ("2 2, 3 (1) : 1", "2 2, 3 (1.5) : 1", "rule 5", "[0, 1]"),
        (
            "2 2, 3 (1) : 1",
            "2 2, 3 (1) : 3",
            "rule 5",
            "1 (and) or 2 (or)",
        ),
        ("2 2, 3 (1) : 1", "2 2 3 (1) : 1", "rule 5", "expected"),
        ("NumRules=9", "NumRules=8", "[Rules]", "NumRules=8"),
        (
            "NumRules=9",
            "NumRules=nine",
            "[System] NumRules",
            "whole number",
        ),
        ("NumInputs=2", "NumInputs=3", "[Input3]", "no [Input3]"),
        ("NumInputs=2", "NumInputs=1", "[Input2]", "unknown section"),
        (
            "Type='sugeno'",
            "Type='mamdani'",
            "[System] Type",
            "Mamdani systems are not supported",
        ),
        ("Type='sugeno'", "Type='tsk'", "[System] Type", "'sugeno'"),
        (
            "Type='sugeno'\n",
            "",
            "[System] Type",
            "Mamdani systems are not supported",
        ),
        (
            "AndMethod='prod'",
            "AndMethod='min'",
            "[System] OrMethod",
            "dual",
        ),
        (
            "DefuzzMethod='wtaver'",
            "DefuzzMethod='wtsum'",
            "[System] DefuzzMethod",
            "wtaver",
        ),
        (
            "TypeRedMethod='Karnik-Mendel'",
            "TypeRedMethod='EODS'",
            "[System] TypeRedMethod",
            "EODS",
        ),
        (
            "TypeRedMethod='Karnik-Mendel'",
            "TypeRedMethod='BMM(0.9)'",
            "[System] TypeRedMethod",
            "BMM(m,n)",
        ),
        (
            "Version=2.0",
            "Version=2.0\nColour='red'",
            "[System] Colour",
            "unknown field",
        ),
        ("Name='e'", "Name='e'\nName='x'", "[Input1] Name", "twice"),
        ("Name='e'", "Name=e", "[Input1] Name", "quote"),
        (
            "Range=[-1 1]\nNumMFs=3\nMF1U='N'",
            "Range=[1 -1]\nNumMFs=3\nMF1U='N'",
            "[Input1] Range",
            "lo <= hi",
        ),
        ("[Input2]", "[Input1]", "[Input1]", "second [Input1]"),
        ("[Output1]", "[Output 1]", "section", "section header"),
        (
            "'constant',[-1 -0.9]",
            "'constant',[-0.9 -1]",
            "[Output1] MF1",
            "exceeds the right end",
        ),
        (
            "'constant',[-1 -0.9]",
            "'constant',[-1]",
            "[Output1] MF1",
            "2 numbers",
        ),
        (
            "'constant',[-1 -0.9]",
            "'trimf',[-1 -0.9 0]",
            "[Output1] MF1",
            "Mamdani systems are not supported",
        ),
        (
            "'constant',[-1 -0.9]",
            "'linear',[1 2 5 1 2 4]",
            "[Output1] MF1",
            "exceeds",
        ),
        (
            "'constant',[-1 -0.9]",
            "'linear',[1 2 3 1 5 4]",
            "[Output1] MF1",
            "differ",
        ),
        (
            "'constant',[-1 -0.9]",
            "'constant',[-Inf -0.9]",
            "[Output1] MF1",
            "finite",
        ),
    ];
    for &(find, replace, field, word) in cases {
        assert!(PD.contains(find), "{find:?}");
        let text = PD.replacen(find, replace, 1);
        let (line, f, message) = file_error(&text, Format::T2fis);
        assert_eq!(f, field, "{find:?} -> {replace:?}: line {line}: {message}");
        assert!(message.contains(word), "{find:?} -> {replace:?}: {message}");
        // the line is the one changed, or a header, or the end for something missing
        assert!(line >= 1 && line <= text.lines().count() + 1, "{line}");
        let shown = FlsError::File {
            line,
            field: f.clone(),
            message: message.clone(),
        }
        .to_string();
        assert!(
            shown.starts_with(&format!("line {line}: invalid {f}: ")),
            "{shown}"
        );
    }
    // the lines named are the lines at fault
    let bad = PD.replacen("'trimf',[-0.4 0 0.4 0.8]", "'trimf',[-0.9 0 0.4 0.8]", 1);
    assert_eq!(
        file_error(&bad, Format::T2fis).0,
        line_of(&bad, "[-0.9 0 0.4 0.8]")
    );
    let bad = PD.replacen("2 2, 3 (1) : 1", "2 4, 3 (1) : 1", 1);
    assert_eq!(file_error(&bad, Format::T2fis).0, line_of(&bad, "2 4, 3"));
    let bad = PD.replacen("Type='sugeno'", "Type='mamdani'", 1);
    assert_eq!(file_error(&bad, Format::T2fis).0, line_of(&bad, "mamdani"));
    // truncated: each prefix that cuts a section off names what is missing
    let cut = &PD[..PD.find("[Output1]").unwrap()];
    let (line, field, _) = file_error(cut, Format::T2fis);
    assert_eq!(
        (line, field.as_str()),
        (cut.lines().count() + 1, "[Output1]")
    );
    // .fis: a type-2 field, a height, two numbers for a constant
    for (find, replace, field) in [
        (
            "DefuzzMethod='wtaver'",
            "TypeReductionMethod='karnikmendel'",
            "[System] TypeReductionMethod",
        ),
        ("[1.5 0]", "[1.5 0 1]", "[Input1] MF1"),
        ("'constant',[5]", "'constant',[5 6]", "[Output1] MF1"),
        ("[1 0.5 10]", "[1 0.5]", "[Output1] MF2"),
    ] {
        let text = TSK1.replacen(find, replace, 1);
        assert_eq!(file_error(&text, Format::Fis).1, field, "{replace}");
    }
    let (_, _, m) = file_error(
        &TSK1.replacen(
            "DefuzzMethod='wtaver'",
            "TypeReductionMethod='karnikmendel'",
            1,
        ),
        Format::Fis,
    );
    assert!(m.contains("type-2 .fis"), "{m}");
    // not UTF-8, and too large
    let mut bytes = PD.as_bytes().to_vec();
    bytes[PD.find("[Input2]").unwrap()] = 0xff;
    match read(&bytes, Format::T2fis) {
        Err(FlsError::File { line, field, .. }) => {
            assert_eq!((line, field.as_str()), (line_of(PD, "[Input2]"), "text"))
        }
        other => panic!("{other:?}"),
    }
    let big = vec![b' '; MAX_BYTES + 1];
    assert!(matches!(
        read(&big, Format::T2fis),
        Err(FlsError::File { .. })
    ));
}

#[test]
fn systems_a_format_cannot_hold_are_refused_by_name() {
    let up = |a, b, c| Mf::new("upper", Shape::Tri { a, b, c }, 1.0).unwrap();
    let sys = |set: It2Set, rule: &str| {
        Tsk::from_text(
            vec![Input {
                name: "x".into(),
                sets: vec![
                    ("a".into(), set),
                    (
                        "b".into(),
                        It2Set::scaled(up(0.0, 1.0, 2.0), 1.0, (0.0, 0.0)).unwrap(),
                    ),
                ],
            }],
            &[rule, "if x is b then y = 1"],
            TNorm::Product,
            Reducer::Km,
        )
        .unwrap()
    };
    let t1 = It2Set::scaled(up(-1.0, 0.0, 1.0), 1.0, (0.0, 0.0)).unwrap();
    for (s, rule, format, word) in [
        (
            It2Set::scaled(up(-1.0, 0.0, 1.0), 0.5, (0.2, 0.2)).unwrap(),
            "if x is a then y = 0",
            Format::T2fis,
            "LowerLag",
        ),
        (
            It2Set::gauss_uncertain_mean(-0.5, 0.5, 1.0).unwrap(),
            "if x is a then y = 0",
            Format::T2fis,
            "uncertain-mean",
        ),
        (
            It2Set::scaled(up(-1.0, 0.0, 1.0), 0.5, (0.0, 0.0)).unwrap(),
            "if x is a then y = 0",
            Format::Fis,
            "type-2",
        ),
        (t1, "if x is a then y = [0, 1]", Format::Fis, "interval"),
        (
            t1,
            "if x is a then y = [0, 1] x",
            Format::T2fis,
            "interval coefficient",
        ),
        (
            t1,
            "if x is a and x is not b then y = 0",
            Format::T2fis,
            "two clauses",
        ),
    ] {
        match write(&sys(s, rule), format) {
            Err(e @ FlsError::Unwritable { .. }) => {
                assert!(e.to_string().contains(word), "{e}")
            }
            other => panic!("{rule}: {other:?}"),
        }
    }
}

#[test]
fn names_become_names_of_the_rule_grammar() {
    let text = PD
        .replacen("Name='e'", "Name='error (deg)'", 1)
        .replacen("MF1U='N'", "MF1U='x1-N'", 1)
        .replacen("MF2U='Z'", "MF2U='x1-N'", 1)
        .replacen("Name='u'", "Name='if'", 1);
    let sys = read(text.as_bytes(), Format::T2fis).unwrap();
    assert_eq!(sys.inputs()[0].name, "error__deg_");
    let sets: Vec<&str> = sys.inputs()[0].sets.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(sets, ["x1_N", "mf2", "P"]);
    assert_eq!(sys.outputs(), ["if_"]);
    assert_eq!(identifier("", "input1", &[]), "input1");
    assert_eq!(identifier("3d", "x", &[]), "_3d");
    assert_eq!(identifier("a", "a", &["a".into(), "a_2".into()]), "a_3");
}

/// A valid file mutated: cut, bytes changed or inserted, lines doubled, dropped or swapped.
fn mutate(text: &str, ops: &[(u8, usize, u8)]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for &(op, at, byte) in ops {
        if bytes.is_empty() {
            break;
        }
        let at = at % bytes.len();
        match op % 6 {
            0 => bytes.truncate(at),
            1 => bytes[at] = byte,
            2 => bytes.insert(at, byte),
            5 => {
                // two lines swapped
                let mut lines: Vec<Vec<u8>> =
                    bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
                let n = lines.len();
                lines.swap(at % n, (at / 7 + byte as usize) % n);
                bytes = lines.join(&b'\n');
            }
            3 | 4 => {
                let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
                let k = at % lines.len();
                let mut out: Vec<&[u8]> = Vec::new();
                for (i, l) in lines.iter().enumerate() {
                    if i != k || op % 6 == 3 {
                        out.push(l);
                    }
                    if i == k && op % 6 == 3 {
                        out.push(l);
                    }
                }
                bytes = out.join(&b'\n');
            }
            _ => unreachable!(),
        }
    }
    bytes
}

/// Reading never panics and answers quickly.
fn answers(bytes: &[u8]) {
    for format in [Format::T2fis, Format::Fis] {
        let start = Instant::now();
        let r = super::read(bytes, format);
        let took = start.elapsed();
        assert!(took < Duration::from_secs(2), "{took:?}");
        if let Ok(sys) = r {
            // what reads also writes or refuses, and evaluates
            let _ = sys.write(format);
            let x = vec![0.25; sys.inputs().len()];
            let _ = sys.evaluate(&x, Reducer::Exact);
        }
    }
}

#[test]
fn mutated_files_read_or_fail_and_some_still_read() {
    // a fixed stream of mutations: some files must still read (the fuzz gets past the first
    // checks), none may panic or take long
    let paper = write(&table1(0.5, 0.5), Format::T2fis).unwrap();
    let texts = [PD, TSK1, paper.as_str(), TIPPER];
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut ok, mut err, mut mamdani) = (0, 0, 0);
    for _ in 0..4000 {
        let text = texts[(next() % 4) as usize];
        let ops: Vec<(u8, usize, u8)> = (0..1 + next() % 3)
            .map(|_| (next() as u8, next() as usize, next() as u8))
            .collect();
        let bytes = mutate(text, &ops);
        answers(&bytes);
        match super::read(&bytes, Format::T2fis).or_else(|_| super::read(&bytes, Format::Fis)) {
            Ok(FileSystem::Mamdani(_)) => mamdani += 1,
            Ok(_) => ok += 1,
            Err(FlsError::File { .. }) => err += 1,
            Err(e) => panic!("not a file error: {e:?}"),
        }
    }
    eprintln!("mutated files: {ok} Sugeno and {mamdani} Mamdani read, {err} refused");
    assert!(
        ok > 30 && mamdani > 10 && err > 1000,
        "{ok} Sugeno and {mamdani} Mamdani read, {err} refused"
    );
}

/// A `.t2fis` of `n_in` inputs of `n_mf` sets each, of the MF type `kind` (upper and lower
/// MFs of different widths and, for curved ones, the grid check), and `n_rules` rules.
fn large(n_in: usize, n_mf: usize, n_rules: usize, kind: &str) -> String {
    let mut s = format!(
        "[System]\nType='sugeno'\nNumInputs={n_in}\nNumOutputs=1\nNumRules={n_rules}\n\
         AndMethod='prod'\nOrMethod='probor'\n"
    );
    for j in 1..=n_in {
        s += &format!("[Input{j}]\nName='x{j}'\nRange=[-1 1]\nNumMFs={n_mf}\n");
        for k in 1..=n_mf {
            let c = k as f64 / 100.0;
            let (u, l) = match kind {
                "gbellmf" => (format!("[1 2 {c} 1]"), format!("[0.5 2 {c} 0.5]")),
                _ => (
                    format!("[{} {c} {} 1]", c - 1.0, c + 1.0),
                    format!("[{} {c} {} 0.5]", c - 0.5, c + 0.5),
                ),
            };
            s += &format!("MF{k}U='m{k}':'{kind}',{u}\nMF{k}L='m{k}':'{kind}',{l}\n");
        }
    }
    s += "[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\nMF1='c':'constant',[0 1]\n[Rules]\n";
    for _ in 0..n_rules {
        s += &format!("{}, 1 (1) : 1\n", vec!["1"; n_in].join(" "));
    }
    s
}

#[test]
fn files_at_the_limits_read_in_bounded_time_and_beyond_them_are_refused() {
    for (text, limit) in [
        (large(64, 64, 1, "trimf"), Duration::from_secs(2)),
        (
            large(4, MAX_GRID_SETS / 4, 1, "gbellmf"),
            Duration::from_secs(5),
        ),
        (large(2, 2, MAX_RULES, "trimf"), Duration::from_secs(2)),
    ] {
        let start = Instant::now();
        read(text.as_bytes(), Format::T2fis).unwrap();
        assert!(start.elapsed() < limit, "{:?}", start.elapsed());
    }
    for (text, field, word) in [
        (
            large(4, MAX_GRID_SETS / 4 + 1, 1, "gbellmf"),
            "[Input4] MF126L",
            "checked on a grid",
        ),
        (large(65, 1, 1, "trimf"), "[System] NumInputs", "1..=64"),
        (
            large(5, MAX_MFS, 1, "trimf"),
            "[Input5] NumMFs",
            "more than 4096",
        ),
        (
            large(1, MAX_MFS + 1, 1, "trimf"),
            "[Input1] NumMFs",
            "1..=1024",
        ),
        (
            large(1, 1, MAX_RULES + 1, "trimf"),
            "[System] NumRules",
            "1..=100000",
        ),
    ] {
        let (_, f, m) = file_error(&text, Format::T2fis);
        assert!(f == field && m.contains(word), "{f}: {m}");
    }
}

proptest! {
    // PROPTEST_CASES overrides the count (the fast CI tier runs fewer)
    #![proptest_config(prop::test_runner::contextualize_config(ProptestConfig::with_cases(512)))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        answers(&bytes);
        // random bytes after a valid header, to get past the first checks
        let mut b = b"[System]\nType='sugeno'\n".to_vec();
        b.extend(&bytes);
        answers(&b);
    }

    #[test]
    fn mutated_files_never_panic(
        which in 0usize..3,
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<u8>()), 1..6),
    ) {
        let paper = write(&table1(0.5, 0.5), Format::T2fis).unwrap();
        let text = [PD, TSK1, paper.as_str()][which];
        answers(&mutate(text, &ops));
    }

    #[test]
    fn mutated_numbers_never_panic(
        which in 0usize..2,
        at in any::<usize>(),
        word in prop_oneof![
            Just("Inf"), Just("-Inf"), Just("NaN"), Just("1e308"), Just("-1e309"),
            Just("0"), Just("-0"), Just("5e-324"), Just("99999999999999999999"), Just("-1"),
            Just("1,"), Just(""), Just("[]"), Just("'"), Just("1e-400"),
        ],
    ) {
        // a number of the file replaced by an extreme one
        let text = [PD, TSK1][which];
        let spots: Vec<usize> = text
            .char_indices()
            .filter(|&(i, c)| c.is_ascii_digit() && !text[..i].ends_with(|p: char| p.is_ascii_digit() || p == '.'))
            .map(|(i, _)| i)
            .collect();
        let i = spots[at % spots.len()];
        let end = i + text[i..].find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(0);
        let mutated = format!("{}{word}{}", &text[..i], &text[end..]);
        answers(mutated.as_bytes());
    }
}
