//! Closed-loop tests of the geometric velocity controller and the engine.

use nalgebra::{Rotation3, Vector3};

use super::*;
use crate::control::{GeometricGains, VelocityCommand, VelocityController};
use crate::uav::{SimError, State, Y6Params, Y6};

fn simulator(config: SimConfig) -> Simulator {
    let v = Y6::new(Y6Params::default()).unwrap();
    let c = VelocityController::new(&v, GeometricGains::for_vehicle(v.params())).unwrap();
    Simulator::new(v, c, config).unwrap()
}

fn hover(sim: &Simulator) -> State {
    State {
        rotor_speeds: sim.vehicle().hover_rotor_speeds().unwrap(),
        ..State::default()
    }
}

fn rows(buf: &[f64], w: usize) -> impl Iterator<Item = &[f64]> {
    buf.chunks_exact(w)
}

/// Step of 1 m/s along `dir` at t = 0.5 s, 6 s flight logged at 100 Hz.
/// Velocity loop is first order (time constant 1/k_v = 0.5 s) behind a critically damped
/// attitude loop 8x faster, so the response must be monotone up to ~1 % overshoot and
/// settle to within 1 % by 4 s after the step (8 time constants minus the inner-loop lag).
///
/// Horizontal steps couple into the vertical axis: with `Omega_d = 0` the body lags `R_d`;
/// once the velocity error decays, `R_d` un-tilts while the body is still tilted more than
/// commanded, and `f = m a . R e3` then yields a vertical force below `m a_z`. Measured peak
/// vertical transient: 4.1-6.3 cm/s (0.2 s after the step), decaying with the vertical
/// velocity loop; bounded here by 8 % of the step. Vertical steps have no cross-coupling
/// (symmetry), bounded by 1e-9.
fn check_step(dir: Vector3<f64>) {
    let bound_across = if dir.z == 0.0 { 0.08 } else { 1e-9 };
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let mut src = VelocitySteps::new(vec![0.5], vec![VelocityCommand::new(dir, 0.0)]).unwrap();
    let log = sim.run(&mut src, &x0, 6.0).unwrap();
    let mut max_along: f64 = 0.0;
    let mut max_across: f64 = 0.0;
    for (t, v) in log.t.iter().zip(rows(&log.velocity, 3)) {
        let v = Vector3::from_column_slice(v);
        let along = v.dot(&dir);
        max_along = max_along.max(along);
        max_across = max_across.max((v - dir * along).norm());
        if *t >= 4.5 {
            assert!((along - 1.0).abs() < 0.01, "{dir}: t={t} v={v}");
        }
        if *t < 0.5 {
            assert!(v.norm() < 1e-9);
        }
    }
    assert!(
        max_along < 1.02,
        "{dir}: overshoot {:.2} %",
        100.0 * (max_along - 1.0)
    );
    assert!(max_across < bound_across, "{dir}: cross-axis {max_across}");
    let last = Vector3::from_column_slice(&log.velocity[log.velocity.len() - 3..]);
    assert!((last - dir).norm() < 1e-3, "{dir}: final {last}");
}

#[test]
fn velocity_step_plus_x() {
    check_step(Vector3::x());
}
#[test]
fn velocity_step_minus_x() {
    check_step(-Vector3::x());
}
#[test]
fn velocity_step_plus_y() {
    check_step(Vector3::y());
}
#[test]
fn velocity_step_minus_y() {
    check_step(-Vector3::y());
}
#[test]
fn velocity_step_plus_z() {
    check_step(Vector3::z());
}
#[test]
fn velocity_step_minus_z() {
    check_step(-Vector3::z());
}

/// Large step (8 m/s) saturates the tilt: the commanded tilt never exceeds 35 deg and the
/// vehicle still converges without overshoot.
#[test]
fn large_step_respects_tilt_limit() {
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let mut src = ConstantVelocity(VelocityCommand::new(Vector3::new(8.0, 0.0, 0.0), 0.0));
    let log = sim.run(&mut src, &x0, 10.0).unwrap();
    let max_tilt = rows(&log.rotation, 9)
        .map(|r| r[8].clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    // Attitude tracks the limited command with a small transient overshoot.
    assert!(
        max_tilt < 37f64.to_radians(),
        "tilt {}",
        max_tilt.to_degrees()
    );
    let vx: Vec<f64> = rows(&log.velocity, 3).map(|v| v[0]).collect();
    assert!(vx.iter().cloned().fold(0.0, f64::max) < 8.0 * 1.02);
    assert!((vx[vx.len() - 1] - 8.0).abs() < 0.01);
    let z_min = rows(&log.position, 3).map(|p| p[2]).fold(0.0, f64::min);
    assert!(z_min > -0.5, "altitude loss {z_min}");
}

/// Start rolled 30 deg (and pitched -20 deg) at rest: the attitude recovers, velocity
/// returns to zero, no divergence.
#[test]
fn holds_hover_from_tilted_start() {
    let mut sim = simulator(SimConfig::default());
    let mut x0 = hover(&sim);
    x0.rotation =
        *Rotation3::from_euler_angles(30f64.to_radians(), -20f64.to_radians(), 0.0).matrix();
    let log = sim
        .run(&mut ConstantVelocity(VelocityCommand::default()), &x0, 5.0)
        .unwrap();
    let n = log.len();
    let r_end = &log.rotation[9 * (n - 1)..];
    let tilt = r_end[8].acos().to_degrees();
    assert!(tilt < 0.01, "tilt {tilt} deg");
    let v_end = Vector3::from_column_slice(&log.velocity[3 * (n - 1)..]);
    assert!(v_end.norm() < 1e-3, "{v_end}");
    let w_end = Vector3::from_column_slice(&log.angular_velocity[3 * (n - 1)..]);
    assert!(w_end.norm() < 1e-3);
    let yaw = r_end[3].atan2(r_end[0]);
    assert!(yaw.abs() < 1e-2, "yaw {yaw}");
}

#[test]
fn yaw_command_is_tracked() {
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let log = sim
        .run(
            &mut ConstantVelocity(VelocityCommand::new(Vector3::zeros(), 1.0)),
            &x0,
            6.0,
        )
        .unwrap();
    let r = &log.rotation[log.rotation.len() - 9..];
    let yaw = r[3].atan2(r[0]);
    assert!((yaw - 1.0).abs() < 1e-3, "yaw {yaw}");
    let max_yaw = rows(&log.rotation, 9)
        .map(|r| r[3].atan2(r[0]))
        .fold(0.0, f64::max);
    assert!(max_yaw < 1.03, "yaw overshoot {max_yaw}");
}

#[test]
fn log_has_expected_shape_and_times() {
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let log = sim
        .run(&mut ConstantVelocity(VelocityCommand::default()), &x0, 1.0)
        .unwrap();
    assert_eq!(log.len(), 101);
    assert_eq!(log.position.len(), 303);
    assert_eq!(log.rotation.len(), 909);
    assert_eq!(log.rotor_speeds.len(), 606);
    for (k, t) in log.t.iter().enumerate() {
        assert_eq!(*t, k as f64 * 10.0 * 1e-3);
    }
}

#[test]
fn runs_are_deterministic() {
    let go = || {
        let mut sim = simulator(SimConfig::default());
        let x0 = hover(&sim);
        let mut src = VelocitySteps::new(
            vec![0.0, 1.0],
            vec![
                VelocityCommand::new(Vector3::new(1.0, 2.0, -0.5), 0.3),
                VelocityCommand::new(Vector3::new(-1.0, 0.0, 0.5), -0.3),
            ],
        )
        .unwrap();
        sim.run(&mut src, &x0, 3.0).unwrap().clone()
    };
    assert_eq!(go(), go());
}

#[test]
fn source_sees_control_rate_and_state() {
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let mut calls = 0usize;
    let mut src = FnSource(|t: f64, dt: f64, s: &State| {
        assert_eq!(dt, 0.01);
        assert!((t / 0.01 - (calls as f64)).abs() < 1e-9);
        assert!(s.position.iter().all(|x| x.is_finite()));
        calls += 1;
        VelocityCommand::default()
    });
    sim.run(&mut src, &x0, 1.0).unwrap();
    assert_eq!(calls, 101);
}

#[test]
fn divergence_stops_with_time_and_state() {
    let mut sim = simulator(SimConfig {
        envelope: crate::uav::Envelope {
            max_velocity: 2.0,
            ..Default::default()
        },
        ..SimConfig::default()
    });
    let x0 = hover(&sim);
    let err = sim
        .run(
            &mut ConstantVelocity(VelocityCommand::new(Vector3::new(5.0, 0.0, 0.0), 0.0)),
            &x0,
            10.0,
        )
        .unwrap_err();
    match err {
        SimError::Diverged { t, velocity, .. } => {
            assert!(t > 0.2 && t < 5.0, "t = {t}");
            assert!(Vector3::from(velocity).norm() > 2.0);
        }
        e => panic!("{e}"),
    }
    let nan = sim
        .run(
            &mut ConstantVelocity(VelocityCommand::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.0)),
            &x0,
            1.0,
        )
        .unwrap_err();
    assert!(nan.to_string().contains("desired velocity"), "{nan}");
}

#[test]
fn bad_rates_are_rejected() {
    let v = Y6::new(Y6Params::default()).unwrap();
    let c = VelocityController::new(&v, GeometricGains::default()).unwrap();
    for (cfg, name) in [
        (
            SimConfig {
                physics_dt: 0.0,
                ..Default::default()
            },
            "physics_dt",
        ),
        (
            SimConfig {
                physics_dt: f64::NAN,
                ..Default::default()
            },
            "physics_dt",
        ),
        (
            SimConfig {
                control_dt: 0.0105,
                ..Default::default()
            },
            "control_dt",
        ),
        (
            SimConfig {
                log_dt: -1.0,
                ..Default::default()
            },
            "log_dt",
        ),
    ] {
        let e = Simulator::new(v.clone(), c.clone(), cfg).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn waypoint_source_reaches_the_target() {
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let target = Vector3::new(2.0, -1.0, 1.5);
    let mut src = Waypoint::new(target, 1.0, 2.0, 0.0).unwrap();
    let log = sim.run(&mut src, &x0, 15.0).unwrap();
    let p = Vector3::from_column_slice(&log.position[log.position.len() - 3..]);
    assert!((p - target).norm() < 1e-3, "{p}");
    assert!(Waypoint::new(target, 0.0, 2.0, 0.0).is_err());
}

#[test]
fn public_types_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Simulator>();
    check::<crate::uav::Y6>();
    check::<VelocityController>();
    check::<VelocitySteps>();
    check::<Waypoint>();
    check::<SimError>();
}
