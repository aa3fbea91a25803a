//! The authors' law (`Law::Authors`, the closed form of their ROS node) flown with the gain
//! sets that node states, against the paper's law, on the eq. (22) course with a step
//! reference. `scripts/authors_gains.py` prints the same flights as the table of
//! `docs/case_study.md`.
use it2fpid::control::{FpidGains, Law};
use it2fpid::reference::ReferenceKind;
use it2fpid::sim::study::{fly, Flight, FlightSpec, PAPER_SETTINGS};

/// The node's constructor defaults (kp, kd, ka, kb).
const CONSTRUCTOR: [f64; 4] = [1.0, 0.004, 0.077, 7.336];
/// The defaults of its `cfg/setDIT2FLC.cfg`.
const CFG: [f64; 4] = [0.5, 0.1, 3.0, 0.0];
/// The "FAST" set of its launch file.
const FAST: [f64; 4] = [1.2, 0.4, 1.5, 0.0];
/// The "SLOW" set of its launch file.
const SLOW: [f64; 4] = [0.3, 0.001, 2.0, 1.0];

fn flight(g: [f64; 4], alpha: f64, law: Law) -> Flight {
    let mut spec = FlightSpec::with_alpha(alpha).unwrap();
    spec.gains = FpidGains::new(g[0], g[1], g[2], g[3]).unwrap();
    spec.course.kind = ReferenceKind::Step;
    spec.law = law;
    fly(&spec).expect("the flight completes")
}

/// Which of the course's steps end inside the 5 % band: the mean error and the half
/// peak-to-peak of the last 2 s of the hover both within 5 % of the step.
fn reached(f: &Flight) -> Vec<bool> {
    f.metrics
        .steps
        .iter()
        .map(|s| s.offset.abs() <= 0.05 * s.delta.abs() && s.residual <= 0.05 * s.delta.abs())
        .collect()
}

/// The largest commanded speed component \[m/s\].
fn max_command(f: &Flight) -> f64 {
    f.log
        .desired_velocity
        .iter()
        .fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn the_default_law_is_the_papers() {
    assert_eq!(FlightSpec::default().law, Law::Paper);
    assert_eq!("authors".parse::<Law>().unwrap(), Law::Authors);
    assert_eq!(Law::Authors.name(), "authors");
    let e = "author"
        .parse::<Law>()
        .unwrap_err()
        .named("law")
        .to_string();
    assert!(
        e.contains("law") && e.contains("author") && e.contains("paper"),
        "{e}"
    );
}

#[test]
fn the_constructor_gains_diverge_under_either_law() {
    for s in PAPER_SETTINGS {
        for law in [Law::Authors, Law::Paper] {
            let f = flight(CONSTRUCTOR, s.alpha, law);
            assert!(!f.metrics.is_stable(), "{} {law:?}", s.name);
            assert!(
                f.metrics.max_error > 100.0,
                "{} {law:?}: {}",
                s.name,
                f.metrics.max_error
            );
        }
    }
}

#[test]
fn the_cfg_defaults_reach_every_waypoint_under_either_law() {
    for s in PAPER_SETTINGS {
        for law in [Law::Authors, Law::Paper] {
            let f = flight(CFG, s.alpha, law);
            assert!(f.metrics.is_stable(), "{} {law:?}", s.name);
            assert!(reached(&f).iter().all(|&r| r), "{} {law:?}", s.name);
        }
    }
}

#[test]
fn the_pole_of_the_nodes_phi2_shows_in_the_commands_of_ps1_and_ps2() {
    // kb = 0: the command is ka phi, so |v*| <= ka exactly when |phi| <= 1
    let ka = CFG[2];
    for s in PAPER_SETTINGS {
        let theirs = max_command(&flight(CFG, s.alpha, Law::Authors));
        let ours = max_command(&flight(CFG, s.alpha, Law::Paper));
        assert!(ours <= ka, "{}: {ours}", s.name);
        if s.alpha < 0.8 {
            assert!(theirs > 10.0 * ka, "{}: {theirs}", s.name);
        } else {
            assert!(theirs <= ka, "{}: {theirs}", s.name);
        }
    }
}

#[test]
fn the_fast_set_reaches_the_10_m_legs_under_the_authors_law_only() {
    for s in PAPER_SETTINGS {
        let theirs = reached(&flight(FAST, s.alpha, Law::Authors));
        let ours = reached(&flight(FAST, s.alpha, Law::Paper));
        assert!(theirs.iter().all(|&r| r), "{}: {theirs:?}", s.name);
        // steps 2 and 4 are the 10 m y legs; the 1 m x steps are reached
        assert_eq!(ours, [true, false, true, false, true], "{}", s.name);
    }
}

#[test]
fn the_slow_set_keeps_a_limit_cycle_on_the_10_m_legs_under_either_law() {
    for s in PAPER_SETTINGS {
        for law in [Law::Authors, Law::Paper] {
            let f = flight(SLOW, s.alpha, law);
            assert!(f.metrics.is_stable(), "{} {law:?}", s.name);
            let r = reached(&f);
            assert!(!r[1] && !r[3], "{} {law:?}: {r:?}", s.name);
            let y = &f.metrics.steps[1];
            assert!(y.residual > 0.5, "{} {law:?}: {}", s.name, y.residual);
        }
    }
}
