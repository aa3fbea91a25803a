//! Lockstep flights ([`Simulator::run_lockstep`], [`fly_all_until`]) against the same flights
//! flown one at a time: every lane must give the bits of its own flight, whatever the others
//! do (end early with a source error, a non-finite command or a divergence, saturate the
//! allocation, get interrupted), for every lane type and every dispatch level.

use std::cell::Cell;

use nalgebra::Vector3;

use it2fpid::control::FpidGains;
use it2fpid::control::{
    GeometricGains, SourceError, VelocityCommand, VelocityController, VelocitySource,
};
use it2fpid::lanes::{F64x2, F64x4, Lanes, Pack};
use it2fpid::sim::study::{
    fly_all_until, fly_until, reproduce_until, set_max_lanes, sweep, AxisKind, FlightSpec,
    PAPER_SETTINGS, SATURATED,
};
use it2fpid::sim::{Cancel, FlightError, LaneRun, SimConfig, SimLog, Simulator, SPLIT_EVERY};
use it2fpid::uav::{State, Y6Params, Y6};

/// Every f64 of a log, as bits (so that -0 and +0, or two NaN payloads, differ).
fn log_bits(log: &SimLog) -> Vec<u64> {
    log.series()
        .iter()
        .flat_map(|(_, v)| v.iter().map(|x| x.to_bits()))
        .collect()
}

fn state_bits(s: &State) -> Vec<u64> {
    s.position
        .iter()
        .chain(s.velocity.iter())
        .chain(s.rotation.iter())
        .chain(s.angular_velocity.iter())
        .chain(s.rotor_speeds.iter())
        .map(|x| x.to_bits())
        .collect()
}

/// A source that weaves about a velocity and can fail: an error from `fail_at`, a NaN
/// command from `nan_at`, and `boost` times the velocity from `boost_at` (a large boost
/// leaves the envelope or saturates the rotors).
#[derive(Clone, Debug)]
struct Scripted {
    v: Vector3<f64>,
    fail_at: f64,
    nan_at: f64,
    boost_at: f64,
    boost: f64,
}

impl Scripted {
    fn calm(v: Vector3<f64>) -> Self {
        Scripted {
            v,
            fail_at: f64::INFINITY,
            nan_at: f64::INFINITY,
            boost_at: f64::INFINITY,
            boost: 1.0,
        }
    }
}

impl VelocitySource for Scripted {
    fn desired_velocity(
        &mut self,
        t: f64,
        _dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SourceError> {
        if t >= self.fail_at {
            return Err(SourceError {
                t,
                message: "scripted failure".into(),
            });
        }
        let k = if t >= self.boost_at { self.boost } else { 1.0 };
        let mut v = self.v * k * (1.0 + 0.3 * (2.0 * t).sin()) - 0.2 * state.position;
        if t >= self.nan_at {
            v[1] = f64::NAN;
        }
        Ok(VelocityCommand::new(v, 0.4 * t.sin()))
    }
}

/// The default vehicle and rates, with the velocity envelope at 15 m/s (a flight can leave it
/// within seconds).
fn simulator(params: Y6Params) -> Simulator {
    let v = Y6::new(params).unwrap();
    let c = VelocityController::new(&v, GeometricGains::for_vehicle(v.params())).unwrap();
    let mut config = SimConfig::default();
    config.envelope.max_velocity = 15.0;
    Simulator::new(v, c, config).unwrap()
}

fn hover(sim: &Simulator, p: Vector3<f64>) -> State {
    State {
        position: p,
        rotor_speeds: sim.vehicle().hover_rotor_speeds().unwrap(),
        ..State::default()
    }
}

/// Each lane of a lockstep run of `sources` against `run_until` of that source alone, with
/// `stop` building a fresh interruption callback for each run; then the same with the flights
/// split off at the `m`-th poll of `split` for each `m` in [`SPLITS`] (every flight still
/// flying finished alone by `fly_rest`, each with a fresh callback: no split of these tests
/// comes between two polls of an interruption callback that counts its calls).
fn check_lanes<L: Pack>(
    sim: &Simulator,
    sources: &[Scripted],
    initial: &[State],
    duration: f64,
    stop: &dyn Fn() -> Box<dyn Fn() -> bool>,
) -> Vec<LaneRun> {
    let alone: Vec<(Simulator, Result<(), FlightError>)> = (0..sources.len())
        .map(|i| {
            let mut alone = sim.clone();
            let mut source = sources[i].clone();
            let stop_alone = stop();
            let outcome = alone
                .run_until(&mut source, &initial[i], duration, &*stop_alone)
                .map(|_| ());
            (alone, outcome)
        })
        .collect();
    let mut lanes = sources.to_vec();
    let stop_lanes = stop();
    let runs = sim
        .run_lockstep::<L, _>(&mut lanes, initial, duration, &*stop_lanes)
        .unwrap();
    same_as_alone::<L>(&runs, &alone, "whole");
    let polls = (duration / sim.config().physics_dt) as usize / SPLIT_EVERY;
    for m in SPLITS.into_iter().filter(|&m| m <= polls) {
        let mut lanes = sources.to_vec();
        let stop_lanes = stop();
        let calls = Cell::new(0);
        let split = || {
            calls.set(calls.get() + 1);
            calls.get() >= m
        };
        let mut split_runs = sim
            .run_lockstep_split::<L, _>(&mut lanes, initial, duration, &*stop_lanes, &split)
            .unwrap();
        for (source, run) in lanes.iter_mut().zip(&mut split_runs) {
            sim.fly_rest(source, run, &*stop());
            assert!(run.is_finished());
        }
        let at = format!("split at poll {m}");
        same_as_alone::<L>(&split_runs, &alone, &at);
    }
    runs
}

/// The polls of the `split` callback at which [`check_lanes`] splits its flights off: three
/// before the first interruption poll (steps 128, 384 and 896, of 1 ms, before step 1024) and
/// one at step 5120 (5.12 s), in the 8 s flights of
/// `each_lane_is_its_own_flight_however_the_others_end` after the NaN command (1.5 s) and the
/// source error (3 s) and past the 4 s boost that makes a third flight diverge.
const SPLITS: [usize; 4] = [1, 3, 7, 40];

/// Each of `runs` is the flight (simulator and outcome) of its entry in `alone`.
fn same_as_alone<L: Pack>(
    runs: &[LaneRun],
    alone: &[(Simulator, Result<(), FlightError>)],
    how: &str,
) {
    assert_eq!(runs.len(), alone.len());
    for (i, (run, (alone, outcome))) in runs.iter().zip(alone).enumerate() {
        assert_eq!(
            &run.outcome,
            outcome,
            "lane {i} of {} ({how}): outcome",
            L::N
        );
        assert_eq!(
            log_bits(&run.log),
            log_bits(alone.log()),
            "lane {i} of {} ({how}): log",
            L::N
        );
        // a flight refused before it starts has no state of its own: the lane keeps its
        // initial state, the simulator the one it had
        if !run.log.is_empty() {
            assert_eq!(
                state_bits(&run.state),
                state_bits(alone.state()),
                "lane {i} of {} ({how}): state",
                L::N
            );
        }
    }
}

fn never() -> Box<dyn Fn() -> bool> {
    Box::new(|| false)
}

/// Four flights that end in four ways at four times, in every lane type and every order.
#[test]
#[ignore = "flies minutes: run with --include-ignored"]
fn each_lane_is_its_own_flight_however_the_others_end() {
    let sim = simulator(Y6Params::default());
    let base = Vector3::new(1.0, -0.5, 0.3);
    let flights = [
        // flies the whole 8 s, saturating the rotors from 2 s (the controller's general law)
        Scripted {
            boost_at: 2.0,
            boost: 4.0,
            ..Scripted::calm(base)
        },
        // a source error at 3 s
        Scripted {
            fail_at: 3.0,
            ..Scripted::calm(-base)
        },
        // a non-finite command at 1.5 s
        Scripted {
            nan_at: 1.5,
            ..Scripted::calm(base.yx().push(0.0))
        },
        // leaves the velocity envelope (15 m/s) after 4 s
        Scripted {
            boost_at: 4.0,
            boost: 1e3,
            ..Scripted::calm(Vector3::new(0.0, 1.0, 0.0))
        },
    ];
    let initial: Vec<State> = (0..4)
        .map(|i| hover(&sim, Vector3::new(i as f64, 0.0, 2.0)))
        .collect();
    let runs = check_lanes::<F64x4>(&sim, &flights, &initial, 8.0, &never);
    // the four endings did happen (else the test proves less than it says)
    assert!(runs[0].outcome.is_ok());
    assert!(matches!(runs[1].outcome, Err(FlightError::Source(_))));
    assert!(matches!(runs[2].outcome, Err(FlightError::Param(_))));
    assert!(matches!(runs[3].outcome, Err(FlightError::Diverged(_))));
    let saturated = runs[0]
        .log
        .rotor_commands
        .iter()
        .any(|&w| w == sim.vehicle().params().max_rotor_speed);
    assert!(saturated, "the boosted flight never saturated a rotor");
    // the same flights two at a time, in both orders, and one at a time
    for pair in [[0, 1], [2, 3], [3, 0], [1, 2]] {
        let fl: Vec<Scripted> = pair.iter().map(|&i| flights[i].clone()).collect();
        let init: Vec<State> = pair.iter().map(|&i| initial[i].clone()).collect();
        check_lanes::<F64x2>(&sim, &fl, &init, 8.0, &never);
        check_lanes::<Lanes<2>>(&sim, &fl, &init, 8.0, &never);
    }
    for i in 0..4 {
        check_lanes::<Lanes<1>>(&sim, &flights[i..=i], &initial[i..=i], 8.0, &never);
        // three flights in four lanes: an empty lane
        let three: Vec<Scripted> = (0..3).map(|k| flights[(i + k) % 4].clone()).collect();
        let init: Vec<State> = (0..3).map(|k| initial[(i + k) % 4].clone()).collect();
        check_lanes::<F64x4>(&sim, &three, &init, 8.0, &never);
    }
}

/// Every dispatch level gives the same lanes (the kernels are compiled once per level).
#[test]
fn every_dispatch_level_gives_the_same_lanes() {
    let sim = simulator(Y6Params::default());
    let flights = [
        Scripted::calm(Vector3::new(2.0, 1.0, -0.5)),
        Scripted {
            boost_at: 1.0,
            boost: 12.0,
            ..Scripted::calm(Vector3::new(-1.0, 0.5, 0.5))
        },
    ];
    let initial = vec![hover(&sim, Vector3::zeros()); 2];
    for level in it2fpid::simd::Level::available() {
        it2fpid::simd::set_forced(Some(level)).unwrap();
        check_lanes::<F64x2>(&sim, &flights, &initial, 4.0, &never);
        check_lanes::<F64x4>(&sim, &flights, &initial, 4.0, &never);
    }
    it2fpid::simd::set_forced(None).unwrap();
}

/// An interruption stops every lane at the poll where the flight alone would stop.
#[test]
fn an_interruption_stops_every_lane_where_it_stops_one_flight() {
    let sim = simulator(Y6Params::default());
    let flights = [
        Scripted::calm(Vector3::new(1.0, 0.0, 0.0)),
        Scripted::calm(Vector3::new(0.0, 1.0, 0.0)),
    ];
    let initial = vec![hover(&sim, Vector3::zeros()); 2];
    // true at the third poll of each run
    let third = || -> Box<dyn Fn() -> bool> {
        let calls = Cell::new(0);
        Box::new(move || {
            calls.set(calls.get() + 1);
            calls.get() >= 3
        })
    };
    let runs = check_lanes::<F64x2>(&sim, &flights, &initial, 10.0, &third);
    for run in &runs {
        assert!(matches!(run.outcome, Err(FlightError::Interrupted { .. })));
    }
}

/// Initial states the vehicle refuses end their own lane before the loop, like `run`.
#[test]
fn an_invalid_initial_state_fails_its_lane_only() {
    let sim = simulator(Y6Params::default());
    let flights = vec![Scripted::calm(Vector3::new(1.0, 0.0, 0.0)); 3];
    let mut bad = hover(&sim, Vector3::zeros());
    bad.velocity[2] = f64::NAN;
    let initial = vec![
        hover(&sim, Vector3::zeros()),
        bad,
        hover(&sim, Vector3::zeros()),
    ];
    let runs = check_lanes::<F64x4>(&sim, &flights, &initial, 2.0, &never);
    assert!(runs[0].outcome.is_ok() && runs[1].outcome.is_err() && runs[2].outcome.is_ok());
    // a pair with one flight refused: the other flies alone from its first step
    let runs = check_lanes::<F64x2>(&sim, &flights[1..], &initial[1..], 2.0, &never);
    assert!(runs[0].outcome.is_err() && runs[1].outcome.is_ok());
    let (mut sources, one) = (flights.clone(), &initial[..1]);
    assert!(sim
        .run_lockstep::<F64x2, _>(&mut sources, one, 2.0, &|| false)
        .is_err());
    assert!(sim
        .run_lockstep::<F64x2, _>(&mut sources[..0], &[], 2.0, &|| false)
        .is_err());
}

/// `fly_all_until` (and so `reproduce`) gives `fly_until`'s flight for every spec, whatever it
/// groups: the case study's three, the saturated preset (another vehicle), a PID flight, a
/// windy flight (flown alone), for one, two and four lanes, serial and on rayon's threads.
#[test]
#[ignore = "flies minutes: run with --include-ignored"]
fn fly_all_gives_each_flight_of_fly_until() {
    let mut specs: Vec<FlightSpec> = PAPER_SETTINGS
        .iter()
        .map(|s| FlightSpec {
            fou: it2fpid::fuzzy::Fou::new_unchecked(s.alpha, s.alpha),
            ..FlightSpec::default()
        })
        .collect();
    specs.push(FlightSpec::preset(&SATURATED, PAPER_SETTINGS[0]));
    specs.push(FlightSpec {
        axis: AxisKind::Pid {
            kp: 1.0,
            ki: 0.1,
            kd: 0.2,
        },
        ..FlightSpec::default()
    });
    specs.push(FlightSpec::preset(&SATURATED, PAPER_SETTINGS[2]));
    let mut windy = FlightSpec::default();
    windy.disturbance.wind.mean = Vector3::new(2.0, 0.0, 0.0);
    specs.push(windy);
    let alone: Vec<_> = specs.iter().map(|s| fly_until(s, &|| false)).collect();
    for lanes in [1, 2, 3, 4] {
        for parallel in [false, true] {
            let all = fly_all_until(&specs, lanes, parallel, &|| false);
            for (i, (a, b)) in all.iter().zip(&alone).enumerate() {
                let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
                assert_eq!(
                    log_bits(&a.log),
                    log_bits(&b.log),
                    "spec {i}, {lanes} lanes, parallel {parallel}"
                );
                assert_eq!(a.metrics, b.metrics);
            }
        }
    }
}

/// `reproduce` and the sweep give the same flights for every lane setting.
#[test]
#[ignore = "flies minutes: run with --include-ignored"]
fn reproduce_and_sweep_are_the_same_for_every_lane_setting() {
    let base = FlightSpec::default();
    set_max_lanes(1);
    let alone = reproduce_until(&base, true, &|| false).unwrap();
    for lanes in [2, 4] {
        set_max_lanes(lanes);
        let paired = reproduce_until(&base, true, &|| false).unwrap();
        for (a, b) in paired.iter().zip(&alone) {
            assert_eq!(
                log_bits(&a.flight.log),
                log_bits(&b.flight.log),
                "{lanes} lanes"
            );
        }
    }
    // the sweep (each gain set's three flights on one thread, two in lockstep), from the
    // default grid's gains to far more aggressive ones
    let grid: Vec<FpidGains> = [
        (0.15, 3e-4, 4.5, 0.025),
        (3.0, 0.03, 20.0, 0.1),
        (30.0, 3.0, 60.0, 1.0),
    ]
    .iter()
    .map(|&(p, d, a, b)| FpidGains::new(p, d, a, b).unwrap())
    .collect();
    let rows = |lanes| {
        set_max_lanes(lanes);
        sweep(&base, &grid, false, &Cancel::new()).unwrap()
    };
    let alone = rows(1);
    assert_eq!(rows(2), alone);
    set_max_lanes(it2fpid::sim::study::DEFAULT_LANES);
}
