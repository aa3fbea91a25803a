//! A fuzzy PID on any two-input system of `it2fpid::fls` (`FlightSpec::system`,
//! `Contender::system`): Table I built through `fls` flies the paper's controller, a
//! Gaussian-set system flies the course, and what cannot be a fuzzy PID's map is refused,
//! naming `system`.
use std::sync::Arc;

use it2fpid::control::SystemMap;
use it2fpid::fls::{Input, It2Set, Mf, Reducer, Shape, TNorm, Tsk};
use it2fpid::fuzzy::closed_form::fuzzy_map_product;
use it2fpid::sim::study::{
    fly, montecarlo_runs, Contender, ControllerSpec, FlightSpec, CALIBRATED, PAPER_SETTINGS,
};
use it2fpid::sim::Cancel;

/// N, Z, P of the paper's partitions (shoulders outside), `lower = alpha * upper`.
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

/// Table I: the consequent of (s1, s2) = (i, j) in N/Z/P = -1/0/1 is clamp(i + j).
fn table1_rules() -> Vec<String> {
    let names = ["N", "Z", "P"];
    let mut rules = Vec::new();
    for (i2, s2) in names.iter().enumerate() {
        for (i1, s1) in names.iter().enumerate() {
            let c = (i1 as i32 + i2 as i32 - 2).clamp(-1, 1);
            rules.push(format!("if s1 is {s1} and s2 is {s2} then phi = {c}"));
        }
    }
    rules
}

fn system(sets: impl Fn() -> Vec<(String, It2Set)>, rules: &[String]) -> Tsk {
    let inputs = vec![
        Input {
            name: "s1".into(),
            sets: sets(),
        },
        Input {
            name: "s2".into(),
            sets: sets(),
        },
    ];
    let rules: Vec<&str> = rules.iter().map(String::as_str).collect();
    Tsk::from_text(inputs, &rules, TNorm::Product, Reducer::Exact).unwrap()
}

fn map(t: Tsk) -> SystemMap {
    SystemMap::new(Arc::new(t)).unwrap()
}

/// N, Z, P as Gaussians of uncertain standard deviation, centred at -1, 0, 1.
fn gaussians() -> Vec<(String, It2Set)> {
    [("N", -1.0), ("Z", 0.0), ("P", 1.0)]
        .into_iter()
        .map(|(n, m)| {
            (
                n.to_owned(),
                It2Set::gauss_uncertain_sigma(m, 0.3, 0.5).unwrap(),
            )
        })
        .collect()
}

#[test]
fn table1_through_fls_flies_the_papers_controller() {
    // the closed form of eq. (12) and the sorted KM of the fls system agree to rounding, and
    // where the flight is not sensitive to rounding the flights agree far below any figure
    // Table II prints
    for s in PAPER_SETTINGS {
        let paper = FlightSpec::paper(s);
        let via_fls = FlightSpec {
            system: Some(map(system(|| npz(s.alpha), &table1_rules()))),
            ..paper.clone()
        };
        let m = map(system(|| npz(s.alpha), &table1_rules()));
        let mut worst = 0.0f64;
        for i in -200..=200 {
            for j in -200..=200 {
                let (x, y) = (i as f64 / 200.0, j as f64 / 200.0);
                let exact = fuzzy_map_product(x, y, s.alpha * s.alpha);
                worst = worst.max((m.phi_alone(x, y) - exact).abs());
            }
        }
        assert!(worst <= 1e-15, "{}: the maps differ by {worst:e}", s.name);
        // PS-1's flight under the default preset is sensitive to rounding (see
        // `ps1_of_the_default_preset_is_sensitive_to_rounding`): compared on the other preset
        let (paper, via_fls) = if s.name == "PS-1" {
            let calibrated = FlightSpec::preset(&CALIBRATED, s);
            let via = FlightSpec {
                system: via_fls.system.clone(),
                ..calibrated.clone()
            };
            (calibrated, via)
        } else {
            (paper, via_fls)
        };
        let (a, b) = (fly(&paper).unwrap(), fly(&via_fls).unwrap());
        let dev = a
            .log
            .position
            .iter()
            .zip(&b.log.position)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(dev < 1e-9, "{}: positions differ by {dev:e} m", s.name);
        let rel = (a.metrics.error - b.metrics.error).abs() / a.metrics.error;
        assert!(rel < 1e-9, "{}: error differs by {rel:e}", s.name);
        assert_eq!(a.metrics.is_stable(), b.metrics.is_stable());
    }
}

#[test]
fn a_system_changes_the_flight() {
    // the field is read: a Gaussian-set system flies differently from Table I, and flies
    let paper = FlightSpec::paper(PAPER_SETTINGS[1]);
    let gauss = FlightSpec {
        system: Some(map(system(gaussians, &table1_rules()))),
        ..paper.clone()
    };
    let (a, b) = (fly(&paper).unwrap(), fly(&gauss).unwrap());
    assert!(b.metrics.is_stable());
    assert!(b.metrics.error.is_finite());
    assert!(
        (a.metrics.error - b.metrics.error).abs() > 1e-3 * a.metrics.error,
        "{} against {}",
        a.metrics.error,
        b.metrics.error
    );
}

#[test]
fn what_is_not_a_fuzzy_pids_map_is_refused_naming_system() {
    // three inputs
    let inputs: Vec<Input> = ["a", "b", "c"]
        .iter()
        .map(|n| Input {
            name: (*n).into(),
            sets: npz(0.5),
        })
        .collect();
    let t = Tsk::from_text(
        inputs,
        &["if a is N and b is N and c is N then phi = -1"],
        TNorm::Product,
        Reducer::Exact,
    )
    .unwrap();
    let e = SystemMap::new(Arc::new(t)).unwrap_err().to_string();
    assert!(e.contains("system") && e.contains("3 inputs"), "{e}");
    // a gap: no rule fires where s1 > 0
    let gap = system(
        || npz(0.5),
        &[
            "if s1 is N then phi = -1".into(),
            "if s1 is Z and s2 is Z then phi = 0".into(),
        ],
    );
    let e = SystemMap::new(Arc::new(gap)).unwrap_err().to_string();
    assert!(e.contains("system") && e.contains("(0, -1)"), "{e}");
}

#[test]
fn a_contender_flies_its_system_and_a_pid_refuses_one() {
    let base = FlightSpec::paper(PAPER_SETTINGS[1]);
    let m = map(system(|| npz(PAPER_SETTINGS[1].alpha), &table1_rules()));
    let spec = |system, alpha, controller: &str| ControllerSpec {
        name: Some("x".into()),
        controller: Some(controller.into()),
        alpha,
        kp: None,
        kd: None,
        ka: None,
        kb: None,
        pid_gains: None,
        system,
    };
    let c = spec(Some(m.clone()), None, "fpid")
        .contender("controllers[0]", 0, &base)
        .unwrap();
    let paper = Contender::fuzzy("PS-2", PAPER_SETTINGS[1].alpha, base.gains).unwrap();
    let runs = montecarlo_runs(&base, &[paper, c], 0..1, false, &Cancel::new()).unwrap();
    let (a, b) = (runs[0].error.unwrap(), runs[1].error.unwrap());
    let rel = (a - b).abs() / a;
    assert!(rel < 1e-9, "{rel:e}");
    let e = spec(Some(m.clone()), None, "pid")
        .contender("controllers[1]", 1, &base)
        .unwrap_err()
        .to_string();
    assert!(e.contains("controllers[1].system"), "{e}");
    let e = spec(Some(m), Some(0.5), "fpid")
        .contender("controllers[2]", 2, &base)
        .unwrap_err()
        .to_string();
    assert!(e.contains("controllers[2].alpha"), "{e}");
}

#[test]
fn ps1_of_the_default_preset_is_sensitive_to_rounding() {
    // a relative change of a few ulps in ka: PS-2 and PS-3 (and all three under the
    // calibrated preset) move by rounding, PS-1 under the default preset by per cent. Its
    // column of the default reproduction is one draw of a chattering flight, not a figure
    // known to its printed digits (docs/case_study.md)
    let spread = |spec: &FlightSpec| {
        let errors: Vec<f64> = (0..8)
            .map(|k| {
                let mut p = spec.clone();
                p.gains.ka *= 1.0 + k as f64 * f64::EPSILON;
                fly(&p).unwrap().metrics.error
            })
            .collect();
        let (lo, hi) = errors
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &e| (l.min(e), h.max(e)));
        (hi - lo) / lo
    };
    for s in PAPER_SETTINGS {
        let default = spread(&FlightSpec::paper(s));
        let calibrated = spread(&FlightSpec::preset(&CALIBRATED, s));
        assert!(calibrated < 1e-9, "calibrated {}: {calibrated:e}", s.name);
        if s.name == "PS-1" {
            assert!(default > 1e-2, "default PS-1: {default:e}");
        } else {
            assert!(default < 1e-9, "default {}: {default:e}", s.name);
        }
    }
}

#[test]
fn a_mamdani_system_flies_as_the_map() {
    use it2fpid::fls::{Mamdani, Method, Output};
    let out = |n: &str, a, b, c| {
        let up = Mf::new("upper", Shape::Tri { a, b, c }, 1.0).unwrap();
        (n.to_owned(), It2Set::scaled(up, 0.5, (0.0, 0.0)).unwrap())
    };
    let names = ["NB", "Z", "PB"];
    let rules: Vec<String> = table1_rules()
        .iter()
        .map(|r| {
            let (head, c) = r.split_once(" then phi = ").unwrap();
            let k: i32 = c.parse().unwrap();
            format!("{head} then phi is {}", names[(k + 1) as usize])
        })
        .collect();
    let rules: Vec<&str> = rules.iter().map(String::as_str).collect();
    let inputs = vec![
        Input {
            name: "s1".into(),
            sets: npz(0.5),
        },
        Input {
            name: "s2".into(),
            sets: npz(0.5),
        },
    ];
    let outputs = vec![Output {
        name: "phi".into(),
        domain: (-1.5, 1.5),
        sets: vec![
            out("NB", -2.0, -1.0, 0.0),
            out("Z", -1.0, 0.0, 1.0),
            out("PB", 0.0, 1.0, 2.0),
        ],
    }];
    let m = Mamdani::from_text(
        inputs,
        outputs,
        &rules,
        TNorm::Product,
        Reducer::Exact,
        Method::CentreOfSets,
        301,
    )
    .unwrap();
    let spec = FlightSpec {
        system: Some(SystemMap::new(Arc::new(m)).unwrap()),
        ..FlightSpec::paper(PAPER_SETTINGS[1])
    };
    let f = fly(&spec).unwrap();
    assert!(f.metrics.is_stable() && f.metrics.error.is_finite());
}

#[test]
fn a_system_replaces_table_i_only_under_the_papers_law() {
    let spec = FlightSpec::paper(PAPER_SETTINGS[1]);
    let s = map(system(|| npz(0.5), &table1_rules()));
    let authors = FlightSpec {
        law: it2fpid::control::Law::Authors,
        ..spec.clone()
    };
    assert_eq!(authors.with_system(s.clone()).unwrap_err().name, "law");
    assert!(spec.with_system(s).unwrap().system.is_some());
}
