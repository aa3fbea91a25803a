//! Multi-rate closed loop: physics at `physics_dt`, the geometric velocity controller at
//! `attitude_dt`, the [`VelocitySource`] (outer loop) at `control_dt`, logging at `log_dt`.
//!
//! All rates are integer multiples of the physics step and are scheduled by integer step
//! counters, so sample times are exact (`t_k = k * physics_dt`) and runs are deterministic.
//! Log buffers are sized before the loop; the loop itself performs no heap allocation
//! (verified by `rust/tests/alloc_free.rs`).
//!
//! Sequence at step `k` (state at `t_k`): sample the source if due, evaluate the
//! controller if due, log if due, then integrate one physics step with the held rotor
//! commands and check the [`Envelope`].

use nalgebra::{Vector3, Vector6};

use crate::control::{Setpoint, VelocityCommand, VelocityController};
use crate::uav::dynamics::check_dt;
use crate::uav::{Envelope, SimError, State, Y6};

/// Outer loop producing the velocity set-point.
///
/// Called every `control_dt` with the current time `t` \[s\], the sampling interval `dt`
/// \[s\] (for integrators/differentiators in e.g. a PID position controller) and the full
/// state (position and velocity in the world frame are what a position controller needs).
pub trait VelocitySource {
    /// Velocity command for time `t`. Errors stop the simulation and are returned as is.
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SimError>;

    /// Called once at the start of every run (clear integrators here).
    fn reset(&mut self) {}
}

impl<S: VelocitySource + ?Sized> VelocitySource for &mut S {
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SimError> {
        (**self).desired_velocity(t, dt, state)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// A constant velocity command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantVelocity(pub VelocityCommand);

impl VelocitySource for ConstantVelocity {
    fn desired_velocity(&mut self, _: f64, _: f64, _: &State) -> Result<VelocityCommand, SimError> {
        Ok(self.0)
    }
}

/// Piecewise-constant schedule: command `k` is active for `times[k] <= t < times[k+1]`;
/// before `times[0]` the command is hover ([`VelocityCommand::default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct VelocitySteps {
    times: Vec<f64>,
    commands: Vec<VelocityCommand>,
}

impl VelocitySteps {
    /// `times` must be finite and strictly increasing, commands finite, lengths equal.
    pub fn new(times: Vec<f64>, commands: Vec<VelocityCommand>) -> Result<Self, SimError> {
        let bad = |name: &str, v: String, reason: &str| SimError::InvalidParameter {
            name: name.to_owned(),
            value: v,
            reason: reason.to_owned(),
        };
        if times.len() != commands.len() {
            return Err(bad(
                "velocities",
                format!("{} rows", commands.len()),
                "must have one row per switching time",
            ));
        }
        if !times.iter().all(|t| t.is_finite()) || times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad(
                "times",
                format!("{times:?}"),
                "must be finite and strictly increasing",
            ));
        }
        if let Some(k) = commands.iter().position(|c| !c.is_finite()) {
            return Err(bad(
                &format!("velocities[{k}]"),
                format!("{:?}", commands[k]),
                "must be finite",
            ));
        }
        Ok(Self { times, commands })
    }
}

impl VelocitySource for VelocitySteps {
    fn desired_velocity(&mut self, t: f64, _: f64, _: &State) -> Result<VelocityCommand, SimError> {
        let k = self.times.partition_point(|&ti| ti <= t);
        Ok(if k == 0 {
            VelocityCommand::default()
        } else {
            self.commands[k - 1]
        })
    }
}

/// Proportional waypoint law, the simplest position loop: `v_d = sat(k_p (p* - p))` with the
/// saturation on `|v_d| <= max_speed` (direction preserved), fixed yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Target position, world \[m\].
    pub target: Vector3<f64>,
    /// Position gain `k_p` \[1/s\].
    pub gain: f64,
    /// Speed limit \[m/s\].
    pub max_speed: f64,
    /// Desired yaw \[rad\].
    pub yaw: f64,
}

impl Waypoint {
    /// Validated waypoint law (`gain > 0`, `max_speed > 0`, all finite).
    pub fn new(
        target: Vector3<f64>,
        gain: f64,
        max_speed: f64,
        yaw: f64,
    ) -> Result<Self, SimError> {
        let bad = |name: &str, v: String| SimError::InvalidParameter {
            name: name.to_owned(),
            value: v,
            reason: "must be finite (gain, max_speed: > 0)".to_owned(),
        };
        if !target.iter().all(|x| x.is_finite()) {
            return Err(bad("position", format!("{:?}", target.as_slice())));
        }
        for (name, x) in [("gain", gain), ("max_speed", max_speed)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(name, format!("{x}")));
            }
        }
        if !yaw.is_finite() {
            return Err(bad("yaw", format!("{yaw}")));
        }
        Ok(Self {
            target,
            gain,
            max_speed,
            yaw,
        })
    }
}

impl VelocitySource for Waypoint {
    fn desired_velocity(&mut self, _: f64, _: f64, s: &State) -> Result<VelocityCommand, SimError> {
        let mut v = (self.target - s.position) * self.gain;
        let n = v.norm();
        if n > self.max_speed {
            v *= self.max_speed / n;
        }
        Ok(VelocityCommand::new(v, self.yaw))
    }
}

/// Adapter turning a closure `FnMut(t, dt, &State) -> VelocityCommand` into a source.
pub struct FnSource<F>(pub F);

impl<F: FnMut(f64, f64, &State) -> VelocityCommand> VelocitySource for FnSource<F> {
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SimError> {
        Ok((self.0)(t, dt, state))
    }
}

/// Rates and envelope of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Physics (RK4) step \[s\]. Default 1e-3 (1 kHz).
    pub physics_dt: f64,
    /// Geometric-controller period \[s\], a multiple of `physics_dt`. Default 1e-3: flight
    /// controllers run attitude loops at 0.5-1 kHz.
    pub attitude_dt: f64,
    /// Velocity-source period \[s\], a multiple of `physics_dt`. Default 1e-2 (100 Hz).
    pub control_dt: f64,
    /// Logging period \[s\], a multiple of `physics_dt`. Default 1e-2.
    pub log_dt: f64,
    /// Divergence envelope.
    pub envelope: Envelope,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            physics_dt: 1e-3,
            attitude_dt: 1e-3,
            control_dt: 1e-2,
            log_dt: 1e-2,
            envelope: Envelope::default(),
        }
    }
}

/// `period / physics_dt` as an integer >= 1, or an error if it is not (within 1e-6).
fn ratio(name: &str, period: f64, physics_dt: f64) -> Result<usize, SimError> {
    check_dt(name, period)?;
    let r = period / physics_dt;
    let n = r.round();
    if n < 1.0 || (r - n).abs() > 1e-6 * n || n > 1e12 {
        return Err(SimError::InvalidParameter {
            name: name.to_owned(),
            value: format!("{period}"),
            reason: format!("must be an integer multiple (>= 1) of physics_dt = {physics_dt}"),
        });
    }
    Ok(n as usize)
}

impl SimConfig {
    /// Validated step ratios `(attitude, control, log)` in physics steps.
    pub fn ratios(&self) -> Result<(usize, usize, usize), SimError> {
        check_dt("physics_dt", self.physics_dt)?;
        Ok((
            ratio("attitude_dt", self.attitude_dt, self.physics_dt)?,
            ratio("control_dt", self.control_dt, self.physics_dt)?,
            ratio("log_dt", self.log_dt, self.physics_dt)?,
        ))
    }

    /// Number of physics steps for `duration`: `ceil(duration / physics_dt)` (with a 1e-9
    /// relative guard so that e.g. 1.0 / 1e-3 gives exactly 1000).
    pub fn steps(&self, duration: f64) -> Result<usize, SimError> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SimError::InvalidParameter {
                name: "duration".to_owned(),
                value: format!("{duration}"),
                reason: "must be finite and >= 0".to_owned(),
            });
        }
        let n = (duration / self.physics_dt * (1.0 - 1e-9)).ceil();
        if n > 1e12 {
            return Err(SimError::InvalidParameter {
                name: "duration".to_owned(),
                value: format!("{duration}"),
                reason: "needs more than 1e12 physics steps".to_owned(),
            });
        }
        Ok(n as usize)
    }
}

/// Upper bound on the samples of one log (10^7 samples of 35 f64 = 280 B each = 2.8 GB): a
/// guard against
/// accidental gigantic allocations, e.g. a duration typed in milliseconds.
pub const MAX_LOG_SAMPLES: usize = 10_000_000;

/// Logged time series, flat row-major buffers (`n` samples).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimLog {
    /// Sample times \[s\], `n`.
    pub t: Vec<f64>,
    /// Positions \[m\], `n x 3`.
    pub position: Vec<f64>,
    /// Velocities \[m/s\], `n x 3`.
    pub velocity: Vec<f64>,
    /// Rotations body->world, `n x 3 x 3`, row-major (`R[i][j]` at `9k + 3i + j`).
    pub rotation: Vec<f64>,
    /// Body angular velocities \[rad/s\], `n x 3`.
    pub angular_velocity: Vec<f64>,
    /// Rotor speeds \[rad/s\], `n x 6`.
    pub rotor_speeds: Vec<f64>,
    /// Rotor-speed commands in force at the sample \[rad/s\], `n x 6`.
    pub rotor_commands: Vec<f64>,
    /// Desired velocity in force at the sample \[m/s\], `n x 3`.
    pub desired_velocity: Vec<f64>,
    /// Desired yaw in force at the sample \[rad\], `n`.
    pub desired_yaw: Vec<f64>,
}

impl SimLog {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn clear_and_reserve(&mut self, n: usize) -> Result<(), SimError> {
        for (v, w) in [
            (&mut self.t, 1),
            (&mut self.position, 3),
            (&mut self.velocity, 3),
            (&mut self.rotation, 9),
            (&mut self.angular_velocity, 3),
            (&mut self.rotor_speeds, 6),
            (&mut self.rotor_commands, 6),
            (&mut self.desired_velocity, 3),
            (&mut self.desired_yaw, 1),
        ] {
            v.clear();
            v.try_reserve_exact(n * w)
                .map_err(|e| SimError::InvalidParameter {
                    name: "duration".to_owned(),
                    value: format!("{n} log samples"),
                    reason: format!("log buffers cannot be allocated ({e}); increase log_dt"),
                })?;
        }
        Ok(())
    }

    fn push(&mut self, t: f64, s: &State, cmd: &VelocityCommand, w_cmd: &Vector6<f64>) {
        self.t.push(t);
        self.position.extend_from_slice(s.position.as_slice());
        self.velocity.extend_from_slice(s.velocity.as_slice());
        for i in 0..3 {
            for j in 0..3 {
                self.rotation.push(s.rotation[(i, j)]);
            }
        }
        self.angular_velocity
            .extend_from_slice(s.angular_velocity.as_slice());
        self.rotor_speeds
            .extend_from_slice(s.rotor_speeds.as_slice());
        self.rotor_commands.extend_from_slice(w_cmd.as_slice());
        self.desired_velocity
            .extend_from_slice(cmd.velocity.as_slice());
        self.desired_yaw.push(cmd.yaw);
    }
}

/// Closed-loop simulator owning the plant, the controller and the log buffers.
#[derive(Clone, Debug)]
pub struct Simulator {
    vehicle: Y6,
    controller: VelocityController,
    config: SimConfig,
    ratios: (usize, usize, usize),
    state: State,
    log: SimLog,
}

impl Simulator {
    /// Validate the configuration and build a simulator (initial state: hover at origin).
    pub fn new(
        vehicle: Y6,
        controller: VelocityController,
        config: SimConfig,
    ) -> Result<Self, SimError> {
        let ratios = config.ratios()?;
        let state = State {
            rotor_speeds: vehicle
                .hover_rotor_speeds()
                .unwrap_or_else(|_| Vector6::zeros()),
            ..State::default()
        };
        Ok(Self {
            vehicle,
            controller,
            config,
            ratios,
            state,
            log: SimLog::default(),
        })
    }

    /// The plant.
    pub fn vehicle(&self) -> &Y6 {
        &self.vehicle
    }

    /// The controller.
    pub fn controller(&self) -> &VelocityController {
        &self.controller
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The state at the end of the last run.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The log of the last run (partial up to the failure if the run failed).
    pub fn log(&self) -> &SimLog {
        &self.log
    }

    /// Take the log out of the simulator (leaving an empty one).
    pub fn take_log(&mut self) -> SimLog {
        std::mem::take(&mut self.log)
    }

    /// Number of log samples a run of `duration` produces (at most [`MAX_LOG_SAMPLES`]).
    pub fn log_len(&self, duration: f64) -> Result<usize, SimError> {
        let n = self.config.steps(duration)? / self.ratios.2 + 1;
        if n > MAX_LOG_SAMPLES {
            return Err(SimError::InvalidParameter {
                name: "duration".to_owned(),
                value: format!("{duration}"),
                reason: format!(
                    "would log {n} samples, more than {MAX_LOG_SAMPLES}; increase log_dt"
                ),
            });
        }
        Ok(n)
    }

    /// Size the log buffers for `duration` now, so that a following [`Simulator::run`] of
    /// at most that duration performs no heap allocation at all.
    pub fn reserve(&mut self, duration: f64) -> Result<(), SimError> {
        let n = self.log_len(duration)?;
        self.log.clear_and_reserve(n)
    }

    /// Fly from `initial` for `duration` seconds with `source` as the outer loop.
    ///
    /// On error (divergence, invalid command, source failure) the log holds the samples up
    /// to the failure and [`Simulator::state`] the offending state.
    pub fn run<S: VelocitySource + ?Sized>(
        &mut self,
        source: &mut S,
        initial: &State,
        duration: f64,
    ) -> Result<&SimLog, SimError> {
        self.vehicle.validate_state(initial)?;
        let n_steps = self.config.steps(duration)?;
        let (att_every, ctl_every, log_every) = self.ratios;
        self.log.clear_and_reserve(self.log_len(duration)?)?;
        self.state = initial.clone();
        source.reset();
        let dt = self.config.physics_dt;
        let decay = self.vehicle.motor_decay(dt);
        let mut cmd = VelocityCommand::default();
        let mut setpoint = Setpoint::new(cmd);
        let mut w_cmd = self.state.rotor_speeds;
        for k in 0..=n_steps {
            let t = k as f64 * dt;
            if k % ctl_every == 0 {
                cmd = source.desired_velocity(t, self.config.control_dt, &self.state)?;
                if !cmd.is_finite() {
                    return Err(SimError::InvalidParameter {
                        name: format!("desired velocity command at t = {t} s"),
                        value: format!("{cmd:?}"),
                        reason: "must be finite".to_owned(),
                    });
                }
                setpoint = Setpoint::new(cmd);
            }
            if k % att_every == 0 {
                w_cmd = self.controller.command_at(&self.state, &setpoint);
            }
            if k % log_every == 0 {
                self.log.push(t, &self.state, &cmd, &w_cmd);
            }
            if k == n_steps {
                break;
            }
            self.vehicle.step_with(&mut self.state, &w_cmd, &decay);
            self.config
                .envelope
                .check((k + 1) as f64 * dt, &self.state)?;
        }
        Ok(&self.log)
    }
}
