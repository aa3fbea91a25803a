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

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Vector3, Vector4, Vector6};

use super::disturbance::{Calm, Environment, Surroundings};
use super::error::FlightError;
use super::log::{SimLog, MAX_LOG_SAMPLES};
use crate::check;
use crate::control::{
    RateController, RatesCommand, Setpoint, VelocityCommand, VelocityController, VelocitySource,
};
use crate::error::{Expected, ParamError};
use crate::uav::dynamics::Physics;
use crate::uav::{Envelope, State, Y6};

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

impl SimConfig {
    /// Default physics step \[s\] (1 kHz).
    pub const DEFAULT_PHYSICS_DT: f64 = 1e-3;
    /// Default velocity-source (position-control) period \[s\] (100 Hz, as in the paper).
    pub const DEFAULT_CONTROL_DT: f64 = 1e-2;

    /// The attitude loop with the physics and the log at the control rate: the shape of every
    /// flight of the case study.
    pub fn with_rates(physics_dt: f64, control_dt: f64) -> Self {
        Self {
            physics_dt,
            attitude_dt: physics_dt,
            control_dt,
            log_dt: control_dt,
            envelope: Envelope::default(),
        }
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        Self::with_rates(Self::DEFAULT_PHYSICS_DT, Self::DEFAULT_CONTROL_DT)
    }
}

/// The periods of [`SimConfig`] in physics steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ratios {
    /// Physics steps per geometric-controller update.
    pub attitude: usize,
    /// Physics steps per velocity-source sample.
    pub control: usize,
    /// Physics steps per log sample.
    pub log: usize,
}

/// `period / physics_dt` as an integer >= 1, or an error if it is not (within 1e-6).
fn ratio(name: &'static str, period: f64, physics_dt: f64) -> Result<usize, ParamError> {
    check::positive(name, period)?;
    let r = period / physics_dt;
    let n = r.round();
    if n < 1.0 || (r - n).abs() > 1e-6 * n || n > MAX_STEPS {
        return Err(ParamError::new(
            name,
            period,
            Expected::Custom(
                format!("must be an integer multiple (>= 1) of physics_dt = {physics_dt}").into(),
            ),
        ));
    }
    Ok(n as usize)
}

/// Most physics steps one run may take.
pub const MAX_STEPS: f64 = 1e12;

impl SimConfig {
    /// Validated step ratios in physics steps.
    pub fn ratios(&self) -> Result<Ratios, ParamError> {
        check::positive("physics_dt", self.physics_dt)?;
        Ok(Ratios {
            attitude: ratio("attitude_dt", self.attitude_dt, self.physics_dt)?,
            control: ratio("control_dt", self.control_dt, self.physics_dt)?,
            log: ratio("log_dt", self.log_dt, self.physics_dt)?,
        })
    }

    /// Number of physics steps for `duration`: `ceil(duration / physics_dt)` (with a 1e-9
    /// relative guard so that e.g. 1.0 / 1e-3 gives exactly 1000).
    pub fn steps(&self, duration: f64) -> Result<usize, ParamError> {
        check::non_negative("duration", duration)?;
        let n = (duration / self.physics_dt * (1.0 - 1e-9)).ceil();
        if n.is_nan() || n > MAX_STEPS {
            return Err(ParamError::custom(
                "duration",
                duration,
                "needs more than 1e12 physics steps",
            ));
        }
        Ok(n as usize)
    }
}

/// Physics steps between two polls of the interrupt check of [`Simulator::run_until`]
/// (~0.2 ms of work at the default rates).
pub const INTERRUPT_EVERY: usize = 1024;

/// A flag a long study polls: set it (e.g. on Ctrl-C) and every flight stops at its next poll.
#[derive(Debug, Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    /// Not cancelled.
    pub const fn new() -> Self {
        Cancel(AtomicBool::new(false))
    }

    /// Ask every flight polling this flag to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`Cancel::cancel`] was called.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Closed-loop simulator owning the plant, the controller and the log buffers.
#[derive(Clone, Debug)]
pub struct Simulator {
    vehicle: Y6,
    controller: VelocityController,
    config: SimConfig,
    ratios: Ratios,
    state: State,
    log: SimLog,
}

impl Simulator {
    /// Validate the configuration and build a simulator (initial state: hover at origin).
    pub fn new(
        vehicle: Y6,
        controller: VelocityController,
        config: SimConfig,
    ) -> Result<Self, ParamError> {
        let ratios = config.ratios()?;
        let state = vehicle.hover_state(Vector3::zeros());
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
    pub fn log_len(&self, duration: f64) -> Result<usize, ParamError> {
        let n = self.config.steps(duration)? / self.ratios.log + 1;
        if n > MAX_LOG_SAMPLES {
            return Err(ParamError::custom(
                "duration",
                duration,
                format!("would log {n} samples, more than {MAX_LOG_SAMPLES}; increase log_dt"),
            ));
        }
        Ok(n)
    }

    /// The validated step ratios.
    pub(super) fn ratios(&self) -> Ratios {
        self.ratios
    }

    /// Clear `log` and size it for a run of `duration` (what a run does before its loop).
    pub(super) fn reserve_log(&self, log: &mut SimLog, duration: f64) -> Result<(), FlightError> {
        log.clear_and_reserve(self.log_len(duration)?)?;
        Ok(())
    }

    /// Size the log buffers for `duration` now, so that a following [`Simulator::run`] of
    /// at most that duration performs no heap allocation at all.
    pub fn reserve(&mut self, duration: f64) -> Result<(), ParamError> {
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
    ) -> Result<&SimLog, FlightError> {
        self.run_until(source, initial, duration, &|| false)
    }

    /// [`Simulator::run`] that asks `interrupted` every [`INTERRUPT_EVERY`] physics steps (well
    /// under a millisecond of work) and stops with [`FlightError::Interrupted`] when it says so:
    /// how a Ctrl-C reaches a long flight.
    pub fn run_until<S: VelocitySource + ?Sized>(
        &mut self,
        source: &mut S,
        initial: &State,
        duration: f64,
        interrupted: &dyn Fn() -> bool,
    ) -> Result<&SimLog, FlightError> {
        self.run_in(source, initial, duration, interrupted, &mut Calm)
    }

    /// [`Simulator::run_in`] through a [`Environment`], or through [`Calm`] when it has
    /// neither wind nor sensors (the loop without any of it; the same bits).
    pub fn run_through<S: VelocitySource + ?Sized>(
        &mut self,
        source: &mut S,
        initial: &State,
        duration: f64,
        interrupted: &dyn Fn() -> bool,
        environment: &mut Environment,
    ) -> Result<&SimLog, FlightError> {
        if environment.is_calm() {
            self.run_in(source, initial, duration, interrupted, &mut Calm)
        } else {
            self.run_in(source, initial, duration, interrupted, environment)
        }
    }

    /// [`Simulator::run_until`] in `environment`: the vehicle flies through its wind and the
    /// source and the controller see its measurements; the log and the envelope see the truth.
    /// Build the environment with [`crate::sim::Disturbance::environment`] for this
    /// simulator's rates.
    pub fn run_in<S: VelocitySource + ?Sized, E: Surroundings>(
        &mut self,
        source: &mut S,
        initial: &State,
        duration: f64,
        interrupted: &dyn Fn() -> bool,
        environment: &mut E,
    ) -> Result<&SimLog, FlightError> {
        self.vehicle.validate_state(initial)?;
        let n_steps = self.config.steps(duration)?;
        self.log
            .clear_and_reserve_with(self.log_len(duration)?, environment.navigates())?;
        source.reset();
        let mut state = initial.clone();
        let mut log = std::mem::take(&mut self.log);
        let carry = Carry::start(n_steps, &self.vehicle, &state);
        let flown = self.fly_from(
            source,
            &mut state,
            &mut log,
            carry,
            interrupted,
            environment,
        );
        self.state = state;
        self.log = log;
        flown?;
        Ok(&self.log)
    }

    /// The loop of [`Simulator::run_in`] from `carry` (a flight's first step, or where a
    /// lockstep run handed it back: [`crate::sim::LaneRun`]) to its end, `state` and `log`
    /// the flight's own (the log sized for the whole flight). Each step is a measurement,
    /// [`Simulator::decide`] and [`Simulator::advance`]; a [`crate::sim::Stepper`] composes the
    /// same two halves one control period at a time.
    pub(super) fn fly_from<S: VelocitySource + ?Sized, E: Surroundings>(
        &self,
        source: &mut S,
        state: &mut State,
        log: &mut SimLog,
        carry: Carry,
        interrupted: &dyn Fn() -> bool,
        environment: &mut E,
    ) -> Result<(), FlightError> {
        let fixed = self.fixed();
        let mut carry = carry;
        for k in carry.k..=carry.n_steps {
            let seen = environment.measure(k, state)?;
            self.decide(&fixed, k, seen, source, &mut carry)?;
            if self.advance(&fixed, k, state, log, &mut carry, interrupted, environment)? {
                break;
            }
        }
        Ok(())
    }

    /// What every step of a loop shares: the rates and the physics' constants (the motor decay
    /// costs two `exp`, computed once per loop, not per step).
    #[inline(always)]
    pub(super) fn fixed(&self) -> Fixed {
        let dt = self.config.physics_dt;
        let decay = self.vehicle.motor_decay(dt);
        Fixed {
            ratios: self.ratios,
            dt,
            physics: self.vehicle.physics(&decay),
            integral: self.controller.has_velocity_integral(),
            attitude_dt: self.ratios.attitude as f64 * dt,
        }
    }

    /// The first half of step `k`, given what the controllers see now (`seen`): sample the
    /// source if due (a non-finite command is an error) and update the geometric controller
    /// if due.
    #[inline(always)]
    pub(super) fn decide<S: VelocitySource + ?Sized>(
        &self,
        fixed: &Fixed,
        k: usize,
        seen: &State,
        source: &mut S,
        carry: &mut Carry,
    ) -> Result<(), FlightError> {
        let t = k as f64 * fixed.dt;
        let [ctl_in, att_in, _] = &mut carry.due;
        if *ctl_in == 0 {
            *ctl_in = fixed.ratios.control;
            let cmd = source.desired_velocity(t, self.config.control_dt, seen)?;
            if !cmd.is_finite() {
                return Err(ParamError::new(
                    format!("desired velocity command at t = {t} s"),
                    cmd.velocity.as_slice(),
                    Expected::Finite,
                )
                .into());
            }
            carry.cmd = cmd;
            carry.setpoint = Setpoint::new(cmd);
        }
        *ctl_in -= 1;
        if *att_in == 0 {
            *att_in = fixed.ratios.attitude;
            if fixed.integral {
                let sp =
                    VelocityController::with_integral(&carry.setpoint, &carry.velocity_integral);
                carry.w_cmd = self.controller.command_at(seen, &sp);
                self.controller.integrate_velocity(
                    &mut carry.velocity_integral,
                    &seen.velocity,
                    &carry.setpoint.command.velocity,
                    fixed.attitude_dt,
                );
            } else {
                carry.w_cmd = self.controller.command_at(seen, &carry.setpoint);
            }
        }
        *att_in -= 1;
        Ok(())
    }

    /// [`Simulator::decide`] with a collective thrust and body rates in place of the source
    /// and the geometric controller: the rate loop `rates` evaluated on `seen` when the
    /// controller is due, `command` checked by the caller. The source's counter runs on (the
    /// periods stay where they are); the velocity command logged and the velocity integral are
    /// left as they were.
    #[inline(always)]
    pub(super) fn decide_rates(
        &self,
        fixed: &Fixed,
        seen: &State,
        rates: &RateController,
        command: &RatesCommand,
        carry: &mut Carry,
    ) {
        let [ctl_in, att_in, _] = &mut carry.due;
        if *ctl_in == 0 {
            *ctl_in = fixed.ratios.control;
        }
        *ctl_in -= 1;
        if *att_in == 0 {
            *att_in = fixed.ratios.attitude;
            carry.w_cmd = rates.command(seen, command);
        }
        *att_in -= 1;
    }

    /// The second half of step `k`: log if due; then, unless `k` is the flight's last step
    /// (`true`: the flight is over), poll `interrupted`, integrate one physics step with the
    /// held rotor commands and check the envelope.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn advance<E: Surroundings>(
        &self,
        fixed: &Fixed,
        k: usize,
        state: &mut State,
        log: &mut SimLog,
        carry: &mut Carry,
        interrupted: &dyn Fn() -> bool,
        environment: &mut E,
    ) -> Result<bool, FlightError> {
        let dt = fixed.dt;
        let t = k as f64 * dt;
        let log_in = &mut carry.due[2];
        if *log_in == 0 {
            *log_in = fixed.ratios.log;
            log.push(t, state, &carry.cmd, &carry.w_cmd);
            if let Some(e) = environment.estimate() {
                log.push_estimate(e);
            }
        }
        *log_in -= 1;
        if k == carry.n_steps {
            return Ok(true);
        }
        if k.is_multiple_of(INTERRUPT_EVERY) && k > 0 && interrupted() {
            return Err(FlightError::Interrupted { t });
        }
        let wind = environment.wind(k, t);
        carry.wrench = fixed
            .physics
            .advance(state, &carry.w_cmd, wind.as_ref(), &carry.wrench);
        // the fast test, and the full one (the error) only when it fails
        let envelope = &self.config.envelope;
        if !envelope.contains(state) {
            envelope.check((k + 1) as f64 * dt, state)?;
        }
        carry.k = k + 1;
        Ok(false)
    }
}

/// The constants of a flight's loop ([`Simulator::fixed`]).
pub(super) struct Fixed {
    ratios: Ratios,
    /// Physics step \[s\].
    dt: f64,
    physics: Physics<f64>,
    /// Whether the controller integrates the velocity error.
    integral: bool,
    /// The attitude loop's period \[s\].
    attitude_dt: f64,
}

/// Where a flight's loop stands at the top of step `k`: what the loop of [`Simulator::run_in`]
/// carries from one step to the next besides the state, the log and the source.
#[derive(Clone, Copy, Debug)]
pub(super) struct Carry {
    /// The next step.
    pub k: usize,
    /// The flight's last step.
    pub n_steps: usize,
    /// The last sample of the source.
    pub cmd: VelocityCommand,
    /// Its set-point.
    pub setpoint: Setpoint,
    /// The held rotor-speed commands \[rad/s\].
    pub w_cmd: Vector6<f64>,
    /// The wrench of the rotor speeds at the start of step `k`, handed on by each step.
    pub wrench: Vector4<f64>,
    /// The velocity integral of the controller \[m/s^2\] (zero without one).
    pub velocity_integral: Vector3<f64>,
    /// Steps until the next source sample, controller update and log sample: counters in
    /// place of `k % every == 0` (an integer division each, every step).
    pub due: [usize; 3],
}

impl Carry {
    /// Before the first step of a flight of `n_steps` from `state`.
    pub fn start(n_steps: usize, vehicle: &Y6, state: &State) -> Self {
        let cmd = VelocityCommand::default();
        Carry {
            k: 0,
            n_steps,
            cmd,
            setpoint: Setpoint::new(cmd),
            w_cmd: state.rotor_speeds,
            wrench: vehicle.allocator().wrench(&state.rotor_speeds),
            velocity_integral: Vector3::zeros(),
            due: [0; 3],
        }
    }
}
