//! Closed-loop tests of the geometric velocity controller and the engine.

use nalgebra::{Rotation3, Vector3};

use it2fpid::control::{
    ConstantVelocity, FnSource, GeometricGains, VelocityCommand, VelocityController, VelocitySteps,
    Waypoint,
};
use it2fpid::sim::{FlightError, SimConfig, SimLog, Simulator};
use it2fpid::uav::{State, Y6Params, Y6};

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
        envelope: it2fpid::uav::Envelope {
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
        FlightError::Diverged(it2fpid::uav::Diverged { t, velocity, .. }) => {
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
    check::<it2fpid::uav::Y6>();
    check::<VelocityController>();
    check::<VelocitySteps>();
    check::<Waypoint>();
    check::<FlightError>();
}

/// Tilt of body z from vertical \[rad\] for a row-major rotation sample.
fn tilt_of(r: &[f64]) -> f64 {
    r[8].clamp(-1.0, 1.0).acos()
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// Fly `cmd` from rest at hover rotor speeds, rolled by `roll_deg` about body x.
fn fly_from_roll(roll_deg: f64, cmd: VelocityCommand, duration: f64) -> SimLog {
    let mut sim = simulator(SimConfig::default());
    let mut x0 = hover(&sim);
    x0.rotation = *Rotation3::from_axis_angle(&Vector3::x_axis(), roll_deg.to_radians()).matrix();
    sim.run(&mut ConstantVelocity(cmd), &x0, duration)
        .unwrap()
        .clone()
}

/// Recovery from a start tilted by `roll_deg` with a hover command. Returns
/// (time upright (tilt < 10 deg), last time tilt > 90 deg, altitude loss).
///
/// Checks, from the physics: the tilt falls below 10 deg within `t_up_max`; while the
/// body is tilted beyond 90 deg no thrust can point up, so the vehicle falls at least
/// as fast as in free fall: the altitude loss is >= g t90^2 / 2; the loss stays below
/// `loss_max`; the flight ends level (tilt < 0.01 deg) at rest (|v| < 1e-3 m/s) with the
/// commanded yaw (the rotation is about body x, so yaw is not disturbed by symmetry).
fn check_recovery(roll_deg: f64, t_up_max: f64, loss_max: f64) {
    let log = fly_from_roll(roll_deg, VelocityCommand::default(), 6.0);
    let (mut t_up, mut t90, mut z_min) = (None, 0.0, 0.0f64);
    for (k, t) in log.t.iter().enumerate() {
        let tilt = tilt_of(&log.rotation[9 * k..9 * k + 9]);
        if tilt > std::f64::consts::FRAC_PI_2 {
            t90 = *t;
        }
        if t_up.is_none() && tilt < 10f64.to_radians() {
            t_up = Some(*t);
        }
        z_min = z_min.min(log.position[3 * k + 2]);
    }
    let t_up = t_up.expect("never upright");
    assert!(t_up <= t_up_max, "{roll_deg} deg: upright at {t_up} s");
    let free_fall = 0.5 * 9.81 * t90 * t90;
    assert!(
        -z_min >= free_fall && -z_min < loss_max,
        "{roll_deg} deg: altitude loss {} m (free fall over t90 = {t90} s: {free_fall} m)",
        -z_min
    );
    let n = log.len();
    let r = &log.rotation[9 * (n - 1)..];
    assert!(tilt_of(r).to_degrees() < 0.01, "final tilt {}", tilt_of(r));
    assert!(r[3].atan2(r[0]).abs() < 1e-6, "yaw {}", r[3].atan2(r[0]));
    let v = Vector3::from_column_slice(&log.velocity[3 * (n - 1)..]);
    assert!(v.norm() < 1e-3, "final velocity {v}");
}

/// 120 deg roll at rest. With thrust-first saturation the controller asked for
/// `f = m a . R e3 < 0`, the allocator kept that infeasible thrust and dropped every
/// moment: the vehicle never recovered. Now the roll moment has priority. The flip is
/// limited by the roll authority at the collective cap m g (~1.6 N m / J_xx = 46 rad/s^2;
/// accelerating over half of the 110 deg and braking over the other half takes
/// 2 sqrt(1.92 / 46) = 0.41 s): measured below 10 deg at 0.37 s (still rotating), bound
/// 0.5 s. Measured altitude loss 2.22 m: beyond 90 deg (0.16 s) the collective the roll
/// moment needs pushes down on top of gravity (v_z reaches -3.1 m/s), then the
/// thrust-saturated velocity loop (net 1.08 g up at full thrust) arrests the fall; bound
/// 3 m (the free-fall lower bound is asserted as well).
#[test]
fn recovers_from_120_deg_tilt() {
    check_recovery(120.0, 0.5, 3.0);
}

/// Inverted start (180 deg roll). The CDC-2010 attitude error `sin(theta) n` vanishes
/// here; with the improved error (`sqrt(2)` at pi) and the roll-first allocation the vehicle
/// flips back: measured upright at 0.49 s (bang-bang estimate for 170 deg at 46 rad/s^2:
/// 2 sqrt(2.97 / 46) = 0.51 s), bound 0.6 s. Measured altitude loss 4.63 m: the vehicle
/// stays beyond 90 deg for 0.28 s with the roll collective pushing down, reaching
/// v_z = -5.5 m/s, which full thrust (net 1.08 g up) needs >= 5.5^2 / (2 * 10.6) = 1.4 m
/// to arrest, the velocity loop more; bound 6 m.
#[test]
fn recovers_from_inverted_start() {
    check_recovery(180.0, 0.6, 6.0);
}

/// Saturated climb (+8 m/s: a_z = 2 * 8 + 9.81 = 25.8 m/s^2, f = 33.5 N > 30.6 N
/// available) from a 30 deg roll. Thrust-first saturation kept the infeasible thrust
/// (all rotors at maximum) and dropped the moments: the tilt stayed at ~20 deg. With
/// roll/pitch first the collective gives way: the tilt never exceeds its initial 30 deg
/// (the moment points back to level from the first step and the loop is critically damped;
/// the margin 1e-9 rad is rounding only) and is below 10 deg from 0.3 s on (measured: at
/// 0.16 s). What remains is commanded: while tilted the vehicle picked up ~0.86 m/s of
/// lateral velocity, which the velocity loop cancels with atan(2 * 0.86 / 25.8) = 3.8 deg
/// of tilt. The flight ends level with velocity (0, 0, 8) m/s.
#[test]
fn saturated_climb_from_tilted_start_levels() {
    let log = fly_from_roll(
        30.0,
        VelocityCommand::new(Vector3::new(0.0, 0.0, 8.0), 0.0),
        6.0,
    );
    for (k, t) in log.t.iter().enumerate() {
        let tilt = tilt_of(&log.rotation[9 * k..9 * k + 9]);
        assert!(
            tilt <= 30f64.to_radians() + 1e-9,
            "t={t}: tilt {}",
            tilt.to_degrees()
        );
        if *t >= 0.3 {
            assert!(
                tilt < 10f64.to_radians(),
                "t={t}: tilt {}",
                tilt.to_degrees()
            );
        }
    }
    let n = log.len();
    assert!(tilt_of(&log.rotation[9 * (n - 1)..]).to_degrees() < 0.01);
    let v = Vector3::from_column_slice(&log.velocity[3 * (n - 1)..]);
    assert!((v - Vector3::new(0.0, 0.0, 8.0)).norm() < 0.01, "final {v}");
}

/// Saturated climb and forward flight [8, 0, 8] m/s from a 30 deg roll: the tilt must stay
/// within the 35 deg limit. The commanded tilt is
/// atan(2 * 8 / 25.8) = 31.8 deg < 35 deg and the roll error is removed without overshoot,
/// so the tilt must stay within the 35 deg limit with no margin at all (measured peak: the
/// initial 30 deg). Both velocity components converge.
#[test]
fn saturated_climb_and_forward_flight_respect_tilt_limit() {
    let log = fly_from_roll(
        30.0,
        VelocityCommand::new(Vector3::new(8.0, 0.0, 8.0), 0.0),
        8.0,
    );
    let max_tilt = rows(&log.rotation, 9).map(tilt_of).fold(0.0, f64::max);
    assert!(
        max_tilt <= 35f64.to_radians(),
        "tilt {}",
        max_tilt.to_degrees()
    );
    let v = Vector3::from_column_slice(&log.velocity[log.velocity.len() - 3..]);
    assert!((v - Vector3::new(8.0, 0.0, 8.0)).norm() < 0.01, "final {v}");
}

/// A 180 deg yaw command: the CDC-2010 error vanishes there and the heading never moved.
/// With the improved error the yaw loop sees |e_R| = sqrt(2). Yaw authority is small
/// (upper/lower speed split at hover thrust, ~0.24 N m / J_zz = 2.4 rad/s^2: the minimum
/// time for pi rad is 2 sqrt(pi / 2.4) = 2.3 s), so the yaw moment saturates (yaw is
/// sacrificed first): measured within 0.01 rad from 3.03 s on, no overshoot. Bounds:
/// |error| < 0.01 rad for t >= 4 s, overshoot < 0.01 rad. Roll/pitch stay exactly level
/// (< 1e-6 rad: a pure yaw moment about the symmetric body z). The vertical velocity stays
/// below 0.1 m/s (measured 0.062 m/s): at the limits the commanded thrust is exact, but
/// the upper rotors spin up (12.5 ms) faster than the lower ones spin down (25 ms), a
/// transient thrust surplus the velocity loop removes.
#[test]
fn yaw_command_of_pi_is_tracked() {
    let mut sim = simulator(SimConfig::default());
    let x0 = hover(&sim);
    let psi = std::f64::consts::PI;
    let log = sim
        .run(
            &mut ConstantVelocity(VelocityCommand::new(Vector3::zeros(), psi)),
            &x0,
            6.0,
        )
        .unwrap();
    // Direction of travel (either way round is a shortest path), then the largest error
    // past the target in that direction.
    let mut dir = 0.0;
    let mut overshoot: f64 = 0.0;
    let mut vz_max: f64 = 0.0;
    for (k, t) in log.t.iter().enumerate() {
        let r = &log.rotation[9 * k..9 * k + 9];
        let yaw = r[3].atan2(r[0]);
        let err = wrap(yaw - psi);
        if dir == 0.0 && yaw.abs() > 0.5 {
            dir = yaw.signum();
        }
        if dir != 0.0 && err.abs() < 1.0 {
            overshoot = overshoot.max(dir * err);
        }
        if *t >= 4.0 {
            assert!(err.abs() < 0.01, "t={t}: yaw error {err}");
        }
        assert!(tilt_of(r) < 1e-6, "t={t}: tilt {}", tilt_of(r));
        vz_max = vz_max.max(log.velocity[3 * k + 2].abs());
    }
    assert!(overshoot < 0.01, "overshoot {overshoot}");
    assert!(vz_max < 0.1, "vertical velocity {vz_max}");
}

/// The attitude error is `sin(theta) n` up to 90 deg (Lee CDC 2010, unchanged) and
/// `sqrt(2) sin(theta/2) n` beyond, for a rotation by theta about n: checked on both sides
/// of 90 deg, of the near-pi switch (1 + tr = 1e-6 at pi - theta ~ 1e-3) and at pi exactly;
/// the magnitude grows monotonically (the CDC error fell back to 0 at pi).
#[test]
fn attitude_error_grows_monotonically_up_to_pi() {
    use it2fpid::control::geometric::attitude_error;
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    for theta in [
        1e-6,
        0.3,
        1.0,
        std::f64::consts::FRAC_PI_2 - 1e-9,
        std::f64::consts::FRAC_PI_2 + 1e-9,
        2.0,
        3.0,
        std::f64::consts::PI - 2e-3,
        std::f64::consts::PI - 5e-4,
        std::f64::consts::PI - 1e-9,
    ] {
        let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), theta);
        let e = attitude_error(r.matrix());
        let mag = if theta <= std::f64::consts::FRAC_PI_2 {
            theta.sin()
        } else {
            std::f64::consts::SQRT_2 * (theta / 2.0).sin()
        };
        let exp = axis * mag;
        assert!((e - exp).norm() < 1e-9, "theta {theta}: {e} vs {exp}");
    }
    let mut last = 0.0;
    for k in 0..=1000 {
        let theta = std::f64::consts::PI * k as f64 / 1000.0;
        let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), theta);
        let m = attitude_error(r.matrix()).norm();
        assert!(m >= last - 1e-12, "not monotone at {theta}: {m} < {last}");
        assert!((attitude_error(r.matrix()).normalize() - axis).norm() < 1e-6 || k == 0);
        last = m;
    }
    assert!((last - std::f64::consts::SQRT_2).abs() < 1e-12, "{last}");
    // Exactly pi about z (a 180 deg yaw error): magnitude sqrt(2) along +-z.
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    let e = attitude_error(r.matrix());
    let s2 = std::f64::consts::SQRT_2;
    assert!(
        (e.norm() - s2).abs() < 1e-12 && (e.z.abs() - s2).abs() < 1e-12,
        "{e}"
    );
}
